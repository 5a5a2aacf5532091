//! The lockstep batch evaluator: N candidates as structure-of-arrays, integrated in
//! chunks of one lane value each, chunks spread over threads with rayon.
//!
//! The optimiser and the studies see only [`evaluate`] (candidates in, outcomes out, in
//! input order); they know no physics.

pub mod isa;

use crate::contact::fastsim::Grid;
use crate::dynamics::model::MODEL_FIELDS;
use crate::dynamics::{ModelScalars, State, PHI, Z};
use crate::objectives::signal::SafetySettings;
use crate::sim::{self, Candidate, Outcome, SimError};
use crate::track::TrackRealisation;
use rayon::prelude::*;
use std::collections::HashMap;

pub use isa::Isa;

/// Which instantiation of the generic kernel runs a batch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Backend {
    /// f64 at lane width 1: the reference.
    Scalar,
    /// f64, 8 lanes (`F64x8`), instruction set chosen at run time.
    Simd,
    /// f32, 16 lanes (`F32x16`); objectives within 1e-3 relative of the reference.
    SimdF32,
}

impl Backend {
    pub fn width(self) -> usize {
        match self {
            Backend::Scalar => 1,
            Backend::Simd => 8,
            Backend::SimdF32 => 16,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Backend::Scalar => "scalar",
            Backend::Simd => "simd",
            Backend::SimdF32 => "simd-f32",
        }
    }
}

impl std::str::FromStr for Backend {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "scalar" => Ok(Backend::Scalar),
            "simd" => Ok(Backend::Simd),
            "simd-f32" => Ok(Backend::SimdF32),
            _ => Err(format!("unknown backend `{s}` (allowed: scalar, simd, simd-f32)")),
        }
    }
}

/// Host-side description of one lane before it is written into a [`Batch`].
#[derive(Clone, Debug)]
pub struct LaneSetup {
    pub model: ModelScalars,
    /// Index into [`Batch::tracks`].
    pub track: usize,
    /// Evaluation window [n0, n1) and the last step + 1 (the run continues past the window
    /// by a tail so the zero-phase shift-force filter has no edge effect inside it).
    pub n0: u64,
    pub n1: u64,
    pub n_end: u64,
    pub initial: State<f64>,
    pub safety_limit: f64,
}

impl LaneSetup {
    /// Window from run-in and evaluated length (m) at the lane's speed; the initial state
    /// at static equilibrium on the rails' actual heights.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: ModelScalars,
        track: &TrackRealisation,
        track_index: usize,
        run_in: f64,
        length: f64,
        dt: f64,
        tail: f64,
        safety_limit: f64,
    ) -> Self {
        let n0 = (run_in / model.speed / dt).round() as u64;
        let n1 = (((run_in + length) / model.speed / dt).round() as u64).max(n0 + 1);
        let (zl, _) = track.z[0].eval(0.0);
        let (zr, _) = track.z[1].eval(0.0);
        let mut initial = State::<f64>::zero();
        initial.q[Z] = 0.5 * (zl + zr);
        initial.q[PHI] = (zl - zr) / (2.0 * model.a0);
        LaneSetup { model, track: track_index, n0, n1, n_end: n1 + (tail / dt).ceil() as u64, initial, safety_limit }
    }
}

/// N candidates in structure-of-arrays form.
///
/// Memory layout (all `Vec`s have `padded` lanes, `padded` a multiple of `width`):
/// - `model[k * padded + i]`: model constant k (order of `ModelScalars::FIELDS`) of lane i;
/// - `initial[c * padded + i]`: initial state component c of lane i, c = 0..5 the
///   positions (x, y, z, ψ, φ), c = 5..10 their rates;
/// - `n0[i]`, `n1[i]`, `n_end[i]`: window and end in steps; `track[i]`: index into
///   `tracks` (realisations are shared by lanes with the same track parameters and seed);
/// - lanes `len..padded` are padding: copies of lane `len − 1`, masked out of results.
///
/// A chunk is lanes [c·width, (c+1)·width). The buffers upload to a GPU as they are.
#[derive(Clone, Debug)]
pub struct Batch {
    pub len: usize,
    pub padded: usize,
    pub width: usize,
    pub model: Vec<f64>,
    pub initial: Vec<f64>,
    pub n0: Vec<u64>,
    pub n1: Vec<u64>,
    pub n_end: Vec<u64>,
    pub track: Vec<usize>,
    pub safety_limit: Vec<f64>,
    pub tracks: Vec<TrackRealisation>,
    pub dt: f64,
    pub record_every: u64,
    pub grid: Grid,
    pub safety: SafetySettings,
    /// `order[i]`: input index of lane i. Lanes are sorted by run length (longest first)
    /// so that a chunk's lanes finish together; results are returned in input order.
    pub order: Vec<usize>,
}

impl Batch {
    /// Lays `lanes` out for lane width `width`, padding with copies of the last lane.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        lanes: &[LaneSetup],
        tracks: Vec<TrackRealisation>,
        width: usize,
        dt: f64,
        record_every: u64,
        grid: Grid,
        safety: SafetySettings,
    ) -> Batch {
        assert!(!lanes.is_empty(), "a batch needs at least one lane");
        let len = lanes.len();
        let padded = len.div_ceil(width) * width;
        let lane = |i: usize| &lanes[i.min(len - 1)];
        let mut model = vec![0.0; MODEL_FIELDS * padded];
        let mut initial = vec![0.0; 10 * padded];
        for i in 0..padded {
            let l = lane(i);
            l.model.write_soa(&mut model, padded, i);
            for c in 0..5 {
                initial[c * padded + i] = l.initial.q[c];
                initial[(5 + c) * padded + i] = l.initial.v[c];
            }
        }
        Batch {
            len,
            padded,
            width,
            model,
            initial,
            n0: (0..padded).map(|i| lane(i).n0).collect(),
            n1: (0..padded).map(|i| lane(i).n1).collect(),
            n_end: (0..padded).map(|i| lane(i).n_end).collect(),
            track: (0..padded).map(|i| lane(i).track).collect(),
            safety_limit: (0..padded).map(|i| lane(i).safety_limit).collect(),
            tracks,
            dt,
            record_every,
            grid,
            safety,
            order: (0..len).collect(),
        }
    }

    /// Builds the batch of `cands` (validated) for `backend`. Candidates must share the
    /// lockstep settings (dt, record interval, FASTSIM grid and bound, safety pipeline);
    /// everything else may differ per candidate. Track realisations are built once per
    /// distinct (track parameters, seed, realisation, length).
    pub fn from_candidates(cands: &[Candidate], backend: Backend) -> Result<Batch, SimError> {
        let first = cands.first().ok_or(SimError::Empty)?;
        let p0 = &first.params;
        for c in cands {
            let p = &c.params;
            let same = |field: &'static str, a: String, b: String| {
                if a == b {
                    Ok(())
                } else {
                    Err(SimError::Mismatch { field, a, b })
                }
            };
            same("integration.dt", p0.integration.dt.to_string(), p.integration.dt.to_string())?;
            same(
                "integration.record_interval",
                p0.integration.record_interval.to_string(),
                p.integration.record_interval.to_string(),
            )?;
            same(
                "contact.grid",
                format!("{}x{}", p0.contact.grid_nx, p0.contact.grid_ny),
                format!("{}x{}", p.contact.grid_nx, p.contact.grid_ny),
            )?;
            same("contact.bound", format!("{:?}", p0.contact.bound), format!("{:?}", p.contact.bound))?;
            same("safety", format!("{:?}", p0.safety), format!("{:?}", p.safety))?;
        }
        // Distinct track realisations, keyed by their defining inputs (not by length: a
        // realisation is the same function of s however far it is tabulated), each built
        // once over the longest stretch any of its candidates needs.
        let mut keys: HashMap<String, usize> = HashMap::new();
        let mut first_of: Vec<(usize, f64)> = Vec::new(); // (a candidate using it, length)
        let mut track_of = Vec::with_capacity(cands.len());
        let mut models = Vec::with_capacity(cands.len());
        for (ci, c) in cands.iter().enumerate() {
            models.push(sim::model_scalars(c)?);
            let key = format!("{:?}|{}|{}", c.params.track, c.seed, c.realisation);
            let idx = *keys.entry(key).or_insert_with(|| {
                first_of.push((ci, 0.0));
                first_of.len() - 1
            });
            first_of[idx].1 = first_of[idx].1.max(c.track_length());
            track_of.push(idx);
        }
        // Refuse a batch whose tables and records would not fit (issue 11), before building.
        {
            use crate::params::limits;
            let tables = first_of.iter().map(|&(ci, len)| limits::track_bytes(&cands[ci].params, len)).sum();
            let runs: Vec<_> = cands.iter().map(|c| limits::run_size(&c.params, c.speed)).collect();
            limits::check_batch(tables, first_of.len(), &runs)?;
        }
        let tracks = first_of
            .iter()
            .map(|&(ci, len)| {
                let c = &cands[ci];
                TrackRealisation::build(&c.params.track, c.seed, c.realisation, len).map_err(SimError::Track)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let dt = p0.integration.dt;
        let lanes: Vec<LaneSetup> = cands
            .iter()
            .zip(models)
            .zip(&track_of)
            .map(|((c, m), &t)| {
                let p = &c.params;
                LaneSetup::new(
                    m,
                    &tracks[t],
                    t,
                    p.track.run_in,
                    p.track.length,
                    dt,
                    sim::tail_time(p),
                    sim::safety_limit(p),
                )
            })
            .collect();
        Ok(Batch::new(
            &lanes,
            tracks,
            backend.width(),
            dt,
            sim::record_every(p0),
            sim::grid(p0),
            sim::safety_settings(p0),
        ))
    }

    pub fn chunks(&self) -> usize {
        self.padded / self.width
    }
}

/// Evaluates every candidate; outcomes in input order. A diverging lane is reported in
/// its own outcome (status failed, objectives NaN) and never affects the others.
/// `threads`: None = rayon's default pool. `progress` is called once per finished chunk.
pub fn evaluate(
    cands: &[Candidate],
    backend: Backend,
    threads: Option<usize>,
    progress: Option<&(dyn Fn() + Sync)>,
) -> Result<Vec<Outcome>, SimError> {
    let batch = Batch::from_candidates(cands, backend)?;
    Ok(run_batch(&batch, backend, threads, progress))
}

/// Integrates a prepared batch (the kernel part of [`evaluate`]).
pub fn run_batch(
    batch: &Batch,
    backend: Backend,
    threads: Option<usize>,
    progress: Option<&(dyn Fn() + Sync)>,
) -> Vec<Outcome> {
    assert_eq!(batch.width, backend.width(), "batch laid out for another lane width");
    let isa = Isa::detect();
    let work = || -> Vec<Outcome> {
        let per_chunk: Vec<Vec<Outcome>> = (0..batch.chunks())
            .into_par_iter()
            .map(|c| {
                let base = c * batch.width;
                let raw = isa::run_chunk(isa, backend, batch, base);
                if let Some(p) = progress {
                    p();
                }
                raw.iter().enumerate().map(|(l, r)| sim::run::finish(r, batch, base + l)).collect()
            })
            .collect();
        let mut sorted: Vec<Option<Outcome>> = per_chunk.into_iter().flatten().take(batch.len).map(Some).collect();
        let mut out: Vec<Option<Outcome>> = vec![None; batch.len];
        for (lane, &input) in batch.order.iter().enumerate() {
            out[input] = sorted[lane].take();
        }
        out.into_iter().map(|o| o.expect("every lane evaluated")).collect()
    };
    match threads {
        None => work(),
        Some(n) => rayon::ThreadPoolBuilder::new().num_threads(n.max(1)).build().expect("thread pool").install(work),
    }
}
