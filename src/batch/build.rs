//! From candidates to a [`Batch`]: the lockstep settings checked, the model constants of
//! every candidate, and the track realisations from a bounded cache (missing ones built
//! in parallel).

use crate::layout::{Batch, LaneSetup, TrackTables};
use crate::params::{Rails, Track};
use crate::sim::{self, Candidate, SimError};
use crate::track::TrackRealisation;
use rayon::prelude::*;
use std::collections::{HashMap, VecDeque};
use std::sync::Arc;

/// What defines a track realisation: every track parameter that shapes the tables, the
/// seed and the realisation index (f64 parameters by their bits). The length is not part
/// of it: a realisation is the same function of s however far it is tabulated.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct TrackKey {
    pub vertical_amplitude: u64,
    pub harmonics: usize,
    pub omega_u: u64,
    pub table_spacing: u64,
    pub lateral_amplitude: u64,
    pub lateral_spacing: u64,
    pub rails_alike: bool,
    pub seed: u64,
    pub realisation: u64,
}

impl TrackKey {
    pub fn new(t: &Track, seed: u64, realisation: u64) -> Result<TrackKey, SimError> {
        let amp = crate::track::parse_vertical(&t.vertical.as_text()).map_err(SimError::Track)?;
        Ok(TrackKey {
            vertical_amplitude: amp.value().to_bits(),
            harmonics: t.harmonics,
            omega_u: t.omega_u.to_bits(),
            table_spacing: t.table_spacing.to_bits(),
            lateral_amplitude: t.lateral_amplitude.to_bits(),
            lateral_spacing: t.lateral_spacing.to_bits(),
            rails_alike: t.rails == Rails::Alike,
            seed,
            realisation,
        })
    }
}

/// Realisations kept between batches, bounded by their table memory: the oldest are
/// dropped first once `capacity_bytes` is exceeded (never one the current batch uses).
#[derive(Debug)]
pub struct TrackCache {
    entries: HashMap<TrackKey, (Arc<TrackRealisation>, f64)>,
    fifo: VecDeque<TrackKey>,
    bytes: usize,
    capacity_bytes: usize,
    /// Realisations built since the cache was made (for tests and reports).
    pub built: u64,
}

/// Default bound of the track cache: 256 MiB of tables (≈ 800 realisations of 700 m).
pub const DEFAULT_TRACK_CACHE_BYTES: usize = 256 << 20;

fn table_bytes(t: &TrackRealisation) -> usize {
    16 * (t.z[0].len() + t.z[1].len() + t.y.len())
}

impl TrackCache {
    pub fn new(capacity_bytes: usize) -> TrackCache {
        TrackCache { entries: HashMap::new(), fifo: VecDeque::new(), bytes: 0, capacity_bytes, built: 0 }
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Table memory held, bytes.
    pub fn bytes(&self) -> usize {
        self.bytes
    }

    /// The realisations of `wanted` (key, track parameters, length needed in m), built
    /// in parallel where missing or too short, in the order asked.
    fn get_all(&mut self, wanted: &[(TrackKey, &Track, f64)]) -> Result<Vec<Arc<TrackRealisation>>, SimError> {
        // Round lengths up to 50 m so that nearby lengths share one build.
        let round = |l: f64| (l / 50.0).ceil() * 50.0;
        let missing: Vec<usize> = (0..wanted.len())
            .filter(|&i| self.entries.get(&wanted[i].0).is_none_or(|(_, len)| *len < wanted[i].2))
            .collect();
        let built: Vec<Result<TrackRealisation, SimError>> = missing
            .par_iter()
            .map(|&i| {
                let (k, t, len) = &wanted[i];
                TrackRealisation::build(t, k.seed, k.realisation, round(*len)).map_err(SimError::Track)
            })
            .collect();
        for (&i, b) in missing.iter().zip(built) {
            let t = b?;
            let len = round(wanted[i].2);
            let key = wanted[i].0.clone();
            self.bytes += table_bytes(&t);
            if let Some((old, _)) = self.entries.insert(key.clone(), (Arc::new(t), len)) {
                self.bytes -= table_bytes(&old);
            } else {
                self.fifo.push_back(key);
            }
            self.built += 1;
        }
        let out: Vec<Arc<TrackRealisation>> = wanted.iter().map(|w| self.entries[&w.0].0.clone()).collect();
        // Evict the oldest beyond the bound; `out` keeps this batch's realisations alive.
        while self.bytes > self.capacity_bytes {
            let Some(k) = self.fifo.pop_front() else { break };
            if let Some((t, _)) = self.entries.remove(&k) {
                self.bytes -= table_bytes(&t);
            }
        }
        Ok(out)
    }
}

/// Checks that `cands` share the lockstep settings (dt, record interval, FASTSIM grid and
/// bound, safety pipeline), naming the first field that differs.
pub fn check_lockstep(cands: &[Candidate]) -> Result<(), SimError> {
    let first = cands.first().ok_or(SimError::Empty)?;
    let p0 = &first.params;
    for c in cands {
        if Arc::ptr_eq(&c.params, p0) {
            continue;
        }
        if let Some((field, a, b)) = lockstep_mismatch(p0, &c.params) {
            return Err(SimError::Mismatch { field, a, b });
        }
    }
    Ok(())
}

/// The first setting that two candidates' parameters of one batch must share and do not
/// (the field, its value in `p0`, in `p`): the step, the record interval, the FASTSIM
/// grid and bound, the Γs pipeline, the vehicle model and, for the profile geometry, its
/// contact table (the profiles and elastic constants).
pub fn lockstep_mismatch(
    p0: &crate::params::Params,
    p: &crate::params::Params,
) -> Option<(&'static str, String, String)> {
    let same = |field: &'static str, a: String, b: String| (a != b).then_some((field, a, b));
    let geometry = |p: &crate::params::Params| match p.contact.geometry {
        crate::params::Geometry::Profile => "profile".to_string(),
        g => format!("{g:?}").to_lowercase(),
    };
    let (g0, g) = (geometry(p0), geometry(p));
    let table = |p: &crate::params::Params| format!("{:?}", sim::setup::pair_source(p));
    same("integration.dt", p0.integration.dt.to_string(), p.integration.dt.to_string())
        .or_else(|| {
            same(
                "integration.record_interval",
                p0.integration.record_interval.to_string(),
                p.integration.record_interval.to_string(),
            )
        })
        .or_else(|| same("contact.grid_nx", p0.contact.grid_nx.to_string(), p.contact.grid_nx.to_string()))
        .or_else(|| same("contact.grid_ny", p0.contact.grid_ny.to_string(), p.contact.grid_ny.to_string()))
        .or_else(|| same("contact.bound", format!("{:?}", p0.contact.bound), format!("{:?}", p.contact.bound)))
        .or_else(|| same("safety", format!("{:?}", p0.safety), format!("{:?}", p.safety)))
        .or_else(|| same("vehicle.model", p0.vehicle.model.name().into(), p.vehicle.model.name().into()))
        // One contact table per batch: the profile geometry, its profiles and constants.
        .or_else(|| {
            if g0 != g && (g0 == "profile" || g == "profile") {
                Some(("contact.geometry", g0.clone(), g.clone()))
            } else {
                None
            }
        })
        .or_else(|| {
            (g0 == "profile" && table(p0) != table(p)).then(|| {
                (
                    "profiles",
                    "one profile pair and elastic constants".into(),
                    "another ([profiles] or contact.* differ)".into(),
                )
            })
        })
}

/// Lays `cands` out for lane width `width`, taking track realisations from `cache`.
pub fn build_batch(cands: &[Candidate], width: usize, cache: &mut TrackCache) -> Result<Batch, SimError> {
    check_lockstep(cands)?;
    let p0 = &cands[0].params;
    let models = cands.par_iter().map(sim::model_scalars).collect::<Result<Vec<_>, _>>()?;
    // Distinct realisations in order of first use, each over the longest stretch any of
    // its candidates needs.
    let mut index: HashMap<TrackKey, usize> = HashMap::new();
    let mut wanted: Vec<(TrackKey, &Track, f64)> = Vec::new();
    let mut owner: Vec<&crate::params::Params> = Vec::new();
    let mut track_of = Vec::with_capacity(cands.len());
    for c in cands {
        let key = TrackKey::new(&c.params.track, c.seed, c.realisation)?;
        let idx = *index.entry(key.clone()).or_insert_with(|| {
            wanted.push((key, &c.params.track, 0.0));
            owner.push(&c.params);
            wanted.len() - 1
        });
        wanted[idx].2 = wanted[idx].2.max(c.track_length());
        track_of.push(idx);
    }
    // Refuse a batch whose tables and records would not fit (issue 11), before building.
    {
        use crate::params::limits;
        let tables = wanted.iter().zip(&owner).map(|((_, _, len), p)| limits::track_bytes(p, *len)).sum();
        let runs: Vec<_> = cands.iter().map(|c| limits::run_size(&c.params, c.speed)).collect();
        limits::check_batch(tables, wanted.len(), &runs)?;
    }
    let tracks = cache.get_all(&wanted)?;
    let profile = match p0.contact.geometry {
        crate::params::Geometry::Profile => Some(sim::setup::profile_table(p0)?),
        _ => None,
    };
    // The initial disturbance: a lateral shift, on the rigid contact in the profile geometry.
    let offset = |p: &crate::params::Params| {
        let y = p.integration.initial_lateral;
        match &profile {
            Some(t) if y != 0.0 => {
                use crate::dynamics::profile::{PHI0, Z0};
                [y, t.at(Z0, y), t.at(PHI0, y)]
            }
            _ => [y, 0.0, 0.0],
        }
    };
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
                offset(p),
            )
        })
        .collect();
    let mut batch = Batch::new(
        &lanes,
        TrackTables::from_realisations(tracks.iter().map(|t| &**t)),
        width,
        dt,
        sim::record_every(p0),
        sim::grid(p0),
        sim::safety_settings(p0),
    );
    batch.profile = profile;
    Ok(batch)
}
