//! The batch evaluator: the one long-lived [`Evaluator`] that the optimiser, the studies
//! and the CLI hold. Candidates in, outcomes out, in input order; the backend is matched
//! once per batch, at one switch point ([`Evaluator::evaluate`]).
//!
//! - `build.rs`: candidates → [`Batch`] (validation of the lockstep settings, model
//!   constants, the bounded track-realisation cache, built in parallel);
//! - `cpu.rs`: the CPU backends (rayon over chunks, run-time ISA dispatch in `isa.rs`),
//!   each an instantiation of the one generic step loop `sim::run::run_steps`;
//! - `evaluator.rs`: the switch point, blocks of candidates streamed through it.

pub mod build;
pub mod cpu;
pub mod evaluator;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod isa;

pub use crate::layout::{Batch, LaneSetup, RunBuffers};
pub use build::{TrackCache, TrackKey};
pub use evaluator::{Evaluator, Progress};
pub use isa::{CpuKernel, Isa, KernelFn};

use crate::sim::{Candidate, Outcome, SimError, TraceRow};

/// Which instantiation of the generic kernel runs a batch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Backend {
    /// f64 at lane width 1: the reference.
    Scalar,
    /// f32 at lane width 1 (`impl Lane for f32`): the CPU twin of the GPU shader; the
    /// 16-lane f32 backend's bits, one lane at a time.
    ScalarF32,
    /// f64, 8 lanes (`F64x8`), instruction set chosen at run time.
    Simd,
    /// f32, 16 lanes (`F32x16`); objectives within 1e-3 relative of the reference.
    SimdF32,
    /// The wgpu compute shaders of `kernels/` (cargo feature `gpu`), at `--precision`
    /// (f32 by default) on `--adapter`.
    Gpu,
}

/// Arithmetic of the GPU backend's shaders.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Precision {
    /// f32 everywhere (every adapter): objectives within 1e-3 relative of the f64 reference.
    #[default]
    F32,
    /// f64 (adapters offering SHADER_F64): within 1e-9 relative of the scalar reference.
    F64,
}

impl Precision {
    pub fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }
}

/// Where and how the GPU backend runs (ignored by the CPU backends).
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct GpuOptions {
    /// Adapter by index or by a case-insensitive part of its name (`gpu-info` lists them);
    /// None: the first discrete, integrated, virtual, then CPU device.
    #[serde(default)]
    pub adapter: Option<String>,
    #[serde(default)]
    pub precision: Precision,
}

impl Backend {
    /// The name a study records for the numbers of this backend at GPU precision
    /// `precision` (ignored by the CPU backends): `gpu-f32` and `gpu-f64` differ, so
    /// `merge` refuses to join their shards.
    pub fn label(self, precision: Precision) -> String {
        match self {
            Backend::Gpu => format!("gpu-{}", precision.name()),
            b => b.name().to_string(),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Backend::Scalar => "scalar",
            Backend::ScalarF32 => "scalar-f32",
            Backend::Simd => "simd",
            Backend::SimdF32 => "simd-f32",
            Backend::Gpu => "gpu",
        }
    }
}

impl std::str::FromStr for Backend {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        <Backend as clap::ValueEnum>::from_str(s, false).map_err(|_| {
            let all: Vec<String> =
                <Backend as clap::ValueEnum>::value_variants().iter().map(|b| b.name().to_string()).collect();
            format!("unknown backend `{s}` (allowed: {})", all.join(", "))
        })
    }
}

/// One-shot convenience: evaluates `cands` on a fresh [`Evaluator`]. Long-running
/// callers hold one evaluator instead (its thread pool and track cache persist).
pub fn evaluate(
    cands: &[Candidate],
    backend: Backend,
    threads: Option<usize>,
    progress: Option<&(dyn Fn(Progress) + Sync)>,
) -> Result<Vec<Outcome>, SimError> {
    Evaluator::new(backend, threads)?.evaluate(cands, progress)
}

/// Simulates one candidate with the scalar f64 reference kernel (lane width 1).
/// `trace` receives the state and outputs every `record_interval`.
pub fn simulate_one(c: &Candidate, trace: Option<&mut dyn FnMut(&TraceRow)>) -> Result<Outcome, SimError> {
    Evaluator::new(Backend::Scalar, Some(1))?.trace(c, trace)
}

/// Anything that turns candidates into outcomes (in input order): the [`Evaluator`]
/// itself, or a handle that pools several callers' candidates into one evaluator batch
/// (`crate::design::lockstep`). The optimiser's problem adapters and the studies take
/// this, so they never know which.
pub trait EvaluateCandidates {
    fn evaluate_candidates(&mut self, cands: &[Candidate]) -> Result<Vec<Outcome>, SimError>;

    /// Each candidate run as it is: what [`EvaluateCandidates::evaluate_candidates`] does
    /// for a plain evaluator; an ensemble (robust or route objectives) passes the runs to
    /// its inner evaluator instead of expanding them (the speed search's stability probes).
    fn evaluate_runs(&mut self, cands: &[Candidate]) -> Result<Vec<Outcome>, SimError> {
        self.evaluate_candidates(cands)
    }
}

impl EvaluateCandidates for Evaluator {
    fn evaluate_candidates(&mut self, cands: &[Candidate]) -> Result<Vec<Outcome>, SimError> {
        self.evaluate(cands, None)
    }
}

static CANCEL: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Asks every running evaluation of this process to stop before its next block
/// ([`crate::sim::SimError::Cancelled`]); the Python package calls it on Ctrl-C.
pub fn request_cancel() {
    CANCEL.store(true, std::sync::atomic::Ordering::SeqCst);
}

/// Clears a cancellation request (before a new evaluation starts).
pub fn clear_cancel() {
    CANCEL.store(false, std::sync::atomic::Ordering::SeqCst);
}

/// Whether a cancellation was requested.
pub fn cancel_requested() -> bool {
    CANCEL.load(std::sync::atomic::Ordering::Relaxed)
}
