//! The wgpu compute backend (cargo feature `gpu`, on by default).
//!
//! - [`context`]: adapters, `--adapter` selection, `gpu-info`, the device.
//! - [`layout`]: buffer rows shared with the shaders, the uniform block, the batch adapter.
//! - [`shaders`]: `kernels/*.wgsl` joined behind a generated prelude (f32 or f64).
//! - [`runner`]: upload, K-step dispatches, readback, host-side finish.
//!
//! The CPU kernels are the reference; the shaders mirror them file by file.

pub mod context;
pub mod layout;
pub mod runner;
pub mod shaders;

pub use context::{GpuContext, GpuError, Mapping, Precision};
pub use runner::GpuRunner;

use crate::batch::build::build_batch;
use crate::batch::TrackCache;
use crate::sim::run::finish;
use crate::sim::{Candidate, Outcome, SimError};

/// Whether tests must fail (not skip) without an adapter: `BOGIEOPT_REQUIRE_GPU=1` (CI).
pub fn gpu_required() -> bool {
    std::env::var("BOGIEOPT_REQUIRE_GPU").map(|v| v == "1").unwrap_or(false)
}

/// Errors of a GPU evaluation.
#[derive(Debug, thiserror::Error)]
pub enum GpuEvalError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Gpu(#[from] GpuError),
}

/// Evaluates `cands` on the runner's device; outcomes in input order. What
/// `Evaluator::evaluate` does for a CPU backend, with the runner in place of `cpu::run`:
/// build the batch at the mapping's width, run, finish each lane on the host.
pub fn evaluate(
    runner: &mut GpuRunner,
    cache: &mut TrackCache,
    cands: &[Candidate],
    precision: Precision,
) -> Result<Vec<Outcome>, GpuEvalError> {
    for c in cands {
        c.validate()?;
    }
    let batch = build_batch(cands, runner.mapping.lanes_per_group(), cache)?;
    let bufs = runner.run(&batch, precision, None)?;
    let mut out: Vec<Option<Outcome>> = vec![None; batch.len];
    for lane in 0..batch.len {
        out[batch.order[lane]] = Some(finish(&bufs, &batch, lane));
    }
    Ok(out.into_iter().map(|o| o.expect("every lane evaluated")).collect())
}
