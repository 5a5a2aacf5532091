//! The one long-lived evaluator of a command run: it owns the thread pool, the track
//! cache and the backend choice; candidates in, outcomes out, in input order.

use super::build::{build_batch, check_lockstep, TrackCache, DEFAULT_TRACK_CACHE_BYTES};
use super::{cpu, Backend, Isa};
use crate::layout::RunBuffers;
use crate::sim::run::{chunk_end, finish, run_steps};
use crate::sim::{Candidate, Outcome, SimError, TraceRow};
use rayon::prelude::*;

/// Work done so far in an [`Evaluator::evaluate`] call, in candidate-steps (RK4 steps
/// summed over candidates).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    pub steps_done: u64,
    pub steps_total: u64,
}

/// Candidates per block streamed through the backend: bounds a call's memory (the
/// shift-force records, ≈ 230 kB per P5 candidate at the defaults) whatever the number
/// of candidates.
pub const DEFAULT_BLOCK_CANDIDATES: usize = 2048;

/// See the module documentation.
pub struct Evaluator {
    backend: Backend,
    threads: usize,
    pool: rayon::ThreadPool,
    isa: Isa,
    cache: TrackCache,
    /// Candidates per streamed block.
    pub block_candidates: usize,
}

impl std::fmt::Debug for Evaluator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Evaluator")
            .field("backend", &self.backend)
            .field("threads", &self.threads)
            .field("isa", &self.isa)
            .finish()
    }
}

impl Evaluator {
    /// An evaluator on `backend` with `threads` workers (None: one per core).
    pub fn new(backend: Backend, threads: Option<usize>) -> Result<Evaluator, SimError> {
        Self::with_track_cache(backend, threads, DEFAULT_TRACK_CACHE_BYTES)
    }

    /// As [`Evaluator::new`], with a track cache bounded to `cache_bytes` of tables.
    pub fn with_track_cache(
        backend: Backend,
        threads: Option<usize>,
        cache_bytes: usize,
    ) -> Result<Evaluator, SimError> {
        let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| SimError::Backend(format!("cannot start {threads} worker threads: {e}")))?;
        Ok(Evaluator {
            backend,
            threads,
            pool,
            isa: Isa::detect(),
            cache: TrackCache::new(cache_bytes),
            block_candidates: DEFAULT_BLOCK_CANDIDATES,
        })
    }

    pub fn backend(&self) -> Backend {
        self.backend
    }
    pub fn threads(&self) -> usize {
        self.threads
    }
    pub fn isa(&self) -> Isa {
        self.isa
    }
    pub fn track_cache(&self) -> &TrackCache {
        &self.cache
    }

    /// Evaluates every candidate; outcomes in input order. A diverging lane is reported
    /// in its own outcome (status failed, objectives NaN) and never affects the others.
    /// Every candidate is checked before any work starts; candidates stream through the
    /// backend in blocks of `block_candidates`.
    pub fn evaluate(
        &mut self,
        cands: &[Candidate],
        progress: Option<&(dyn Fn(Progress) + Sync)>,
    ) -> Result<Vec<Outcome>, SimError> {
        check_lockstep(cands)?;
        for c in cands {
            c.validate()?;
        }
        let total: u64 = cands.iter().map(|c| c.steps()).sum();
        let mut done = 0u64;
        let mut out = Vec::with_capacity(cands.len());
        for block in cands.chunks(self.block_candidates.max(1)) {
            let batch = build_batch(block, self.backend.width(), &mut self.cache)?;
            // The switch point: one match per batch.
            let bufs = match self.backend {
                Backend::Scalar | Backend::ScalarF32 | Backend::Simd | Backend::SimdF32 => {
                    cpu::run(&self.pool, self.isa, self.backend, &batch, progress, done, total)
                }
            };
            done += batch.total_steps();
            let sorted: Vec<Outcome> =
                self.pool.install(|| (0..batch.len).into_par_iter().map(|i| finish(&bufs, &batch, i)).collect());
            let mut by_input: Vec<Option<Outcome>> = vec![None; batch.len];
            for (lane, o) in sorted.into_iter().enumerate() {
                by_input[batch.order[lane]] = Some(o);
            }
            out.extend(by_input.into_iter().map(|o| o.expect("every lane evaluated")));
        }
        Ok(out)
    }

    /// One candidate on the scalar f64 reference, with `trace` receiving the state and
    /// outputs every `record_interval` (whatever this evaluator's backend).
    pub fn trace(&mut self, c: &Candidate, trace: Option<&mut dyn FnMut(&TraceRow)>) -> Result<Outcome, SimError> {
        c.validate()?;
        let batch = build_batch(std::slice::from_ref(c), 1, &mut self.cache)?;
        let mut bufs = RunBuffers::new(&batch);
        {
            let mut chunks = bufs.chunks_mut(&batch);
            run_steps::<f64>(&batch, 0, &mut chunks[0], 0, chunk_end(&batch, 0), trace);
        }
        Ok(finish(&bufs, &batch, 0))
    }
}
