//! The one long-lived evaluator of a command run: it owns the thread pool, the track
//! cache and the backend choice; candidates in, outcomes out, in input order.

use super::build::{build_batch, check_lockstep, TrackCache, DEFAULT_TRACK_CACHE_BYTES};
use super::{cpu, isa, Backend, CpuKernel, GpuOptions, Isa};
use crate::layout::RunBuffers;
use crate::sim::run::{chunk_end, finish};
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

/// Candidates per streamed block on the GPU backend (64 workgroups of 64). The host keeps
/// every lane's shift-force record until the block is finished (≈ 230 kB per P5 candidate),
/// so this bounds the host memory of a block to about 1 GB; a data-centre GPU would be
/// better filled by 16 384 or more, which needs Γs finished while the records stream back
/// (see `results/benchmarks.md`, GPU section). `block_candidates` may be raised.
pub const GPU_BLOCK_CANDIDATES: usize = 4096;

/// What runs an evaluator's batches, resolved once when it is made: a CPU kernel (a
/// function pointer to one instantiation of the step loop) or a device with its runner.
enum Engine {
    Cpu(CpuKernel),
    /// The device, its pipelines and buffers.
    #[cfg(feature = "gpu")]
    Gpu(Box<super::gpu::GpuRunner>),
}

/// See the module documentation.
pub struct Evaluator {
    backend: Backend,
    gpu_options: GpuOptions,
    engine: Engine,
    threads: usize,
    pool: rayon::ThreadPool,
    cache: TrackCache,
    /// Candidates per streamed block.
    pub block_candidates: usize,
}

impl std::fmt::Debug for Evaluator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Evaluator")
            .field("backend", &self.backend)
            .field("threads", &self.threads)
            .field("isa", &self.isa())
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
        Self::with_options(backend, threads, cache_bytes, GpuOptions::default())
    }

    /// An evaluator on `backend`, with the GPU adapter and precision of `gpu` (used by
    /// [`Backend::Gpu`] only). For the GPU backend the device is opened here, once: no
    /// adapter, an unknown `--adapter` or f64 on an adapter without SHADER_F64 is an error
    /// ([`SimError::GpuSetup`], a user error) before any work.
    pub fn with_gpu(backend: Backend, threads: Option<usize>, gpu: GpuOptions) -> Result<Evaluator, SimError> {
        Self::with_options(backend, threads, DEFAULT_TRACK_CACHE_BYTES, gpu)
    }

    /// An evaluator running CPU backend `backend` under instruction set `isa` (the tests
    /// check every instruction set the CPU offers this way); an error for the GPU backend
    /// and for an instruction set the CPU lacks.
    pub fn with_isa(backend: Backend, isa: Isa, threads: Option<usize>) -> Result<Evaluator, SimError> {
        let kernel = CpuKernel::new(backend, isa).map_err(SimError::Backend)?;
        Self::assemble(backend, threads, DEFAULT_TRACK_CACHE_BYTES, GpuOptions::default(), Engine::Cpu(kernel))
    }

    /// A GPU evaluator on an already opened device (`runner`), at `precision`: tests open
    /// the device once and hand a runner on a clone of it to each evaluator.
    #[cfg(feature = "gpu")]
    pub fn with_gpu_runner(
        runner: super::gpu::GpuRunner,
        precision: super::Precision,
        threads: Option<usize>,
    ) -> Result<Evaluator, SimError> {
        runner.ctx.check_precision(precision).map_err(|e| SimError::GpuSetup(e.to_string()))?;
        let options = GpuOptions { adapter: Some(runner.ctx.info.name.clone()), precision };
        Self::assemble(Backend::Gpu, threads, DEFAULT_TRACK_CACHE_BYTES, options, Engine::Gpu(Box::new(runner)))
    }

    fn with_options(
        backend: Backend,
        threads: Option<usize>,
        cache_bytes: usize,
        gpu_options: GpuOptions,
    ) -> Result<Evaluator, SimError> {
        let engine = match backend {
            #[cfg(feature = "gpu")]
            Backend::Gpu => {
                let ctx = super::gpu::GpuContext::open(gpu_options.adapter.as_deref())
                    .and_then(|c| c.check_precision(gpu_options.precision).map(|()| c))
                    .map_err(|e| SimError::GpuSetup(e.to_string()))?;
                Engine::Gpu(Box::new(super::gpu::GpuRunner::new(ctx)))
            }
            #[cfg(not(feature = "gpu"))]
            Backend::Gpu => {
                return Err(SimError::GpuSetup(
                    "this build has no GPU backend: rebuild with the default cargo feature `gpu` \
                     (cargo build --release), or use a CPU backend (--backend simd)"
                        .into(),
                ))
            }
            cpu => Engine::Cpu(CpuKernel::new(cpu, Isa::detect()).map_err(SimError::Backend)?),
        };
        Self::assemble(backend, threads, cache_bytes, gpu_options, engine)
    }

    fn assemble(
        backend: Backend,
        threads: Option<usize>,
        cache_bytes: usize,
        gpu_options: GpuOptions,
        engine: Engine,
    ) -> Result<Evaluator, SimError> {
        let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| SimError::Backend(format!("cannot start {threads} worker threads: {e}")))?;
        let block_candidates = match engine {
            Engine::Cpu(_) => DEFAULT_BLOCK_CANDIDATES,
            #[cfg(feature = "gpu")]
            Engine::Gpu(_) => GPU_BLOCK_CANDIDATES,
        };
        Ok(Evaluator {
            backend,
            gpu_options,
            engine,
            threads,
            pool,
            cache: TrackCache::new(cache_bytes),
            block_candidates,
        })
    }

    pub fn backend(&self) -> Backend {
        self.backend
    }
    pub fn gpu_options(&self) -> &GpuOptions {
        &self.gpu_options
    }
    /// The GPU runner (device, pipelines, last run's timings) of a `gpu` evaluator.
    #[cfg(feature = "gpu")]
    pub fn gpu_runner(&mut self) -> Option<&mut super::gpu::GpuRunner> {
        match &mut self.engine {
            Engine::Gpu(r) => Some(r),
            Engine::Cpu(_) => None,
        }
    }
    /// One line naming what runs the batches: the backend, and for the GPU the adapter,
    /// precision and mapping.
    pub fn describe(&self) -> String {
        match &self.engine {
            #[cfg(feature = "gpu")]
            Engine::Gpu(g) => {
                format!(
                    "gpu ({}, {}, {} mapping)",
                    g.ctx.info.name,
                    self.gpu_options.precision.name(),
                    g.mapping.name()
                )
            }
            Engine::Cpu(k) => {
                format!("{} ({} threads, {:?}, {} lanes)", self.backend.name(), self.threads, k.isa, k.width)
            }
        }
    }
    /// Lanes per chunk (CPU) or candidates per workgroup (GPU) of this evaluator's batches.
    pub fn width(&self) -> usize {
        match &self.engine {
            #[cfg(feature = "gpu")]
            Engine::Gpu(g) => g.mapping.lanes_per_group(),
            Engine::Cpu(k) => k.width,
        }
    }
    pub fn threads(&self) -> usize {
        self.threads
    }
    /// The instruction set of the CPU kernel (baseline for the GPU backend, whose host
    /// side is plain code).
    pub fn isa(&self) -> Isa {
        match &self.engine {
            Engine::Cpu(k) => k.isa,
            #[cfg(feature = "gpu")]
            Engine::Gpu(_) => Isa::Baseline,
        }
    }
    /// The CPU kernel (None for the GPU backend).
    pub fn cpu_kernel(&self) -> Option<&CpuKernel> {
        match &self.engine {
            Engine::Cpu(k) => Some(k),
            #[cfg(feature = "gpu")]
            Engine::Gpu(_) => None,
        }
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
            if super::cancel_requested() {
                return Err(SimError::Cancelled);
            }
            let batch = build_batch(block, self.width(), &mut self.cache)?;
            // The switch point: one match per batch.
            let bufs = match &mut self.engine {
                Engine::Cpu(k) => cpu::run(&self.pool, k, &batch, progress, done, total),
                #[cfg(feature = "gpu")]
                Engine::Gpu(runner) => {
                    Self::run_gpu(runner, self.gpu_options.precision, &batch, progress, done, total)?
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

    /// One batch on the device; progress in candidate-steps between dispatches.
    #[cfg(feature = "gpu")]
    fn run_gpu(
        runner: &mut super::gpu::GpuRunner,
        precision: super::Precision,
        batch: &crate::layout::Batch,
        progress: Option<&(dyn Fn(Progress) + Sync)>,
        done: u64,
        total: u64,
    ) -> Result<RunBuffers, SimError> {
        let tick = |n: u64, _: u64| {
            if let Some(p) = progress {
                let d: u64 = batch.n_end[..batch.len].iter().map(|&e| e.min(n)).sum();
                p(Progress { steps_done: done + d, steps_total: total });
            }
        };
        runner.run(batch, precision, Some(&tick)).map_err(|e| SimError::Backend(e.to_string()))
    }

    /// One candidate on the scalar f64 reference, with `trace` receiving the state and
    /// outputs every `record_interval` (whatever this evaluator's backend).
    pub fn trace(&mut self, c: &Candidate, trace: Option<&mut dyn FnMut(&TraceRow)>) -> Result<Outcome, SimError> {
        c.validate()?;
        let batch = build_batch(std::slice::from_ref(c), 1, &mut self.cache)?;
        let mut bufs = RunBuffers::new(&batch);
        {
            let mut chunks = bufs.chunks_mut(&batch);
            isa::scalar_f64(&batch, 0, &mut chunks[0], 0, chunk_end(&batch, 0), trace);
        }
        Ok(finish(&bufs, &batch, 0))
    }
}
