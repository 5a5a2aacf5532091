//! Run-time choice of the instruction set, once per batch.
//!
//! The generic step loop (`sim::run::run_steps`) and everything under it are
//! `#[inline(always)]`, so instantiating it inside a `#[target_feature]` function compiles
//! the whole kernel for that instruction set. This does not rely on `-C target-cpu`:
//! a default build carries AVX-512, AVX2 and baseline versions and picks one at run time.
//! No fused multiply-add is introduced (Rust never contracts `a * b + c`), so every
//! version gives the same bits.

use super::Backend;
use crate::lane::simd::{F32x16, F64x8};
use crate::lane::Lane;
use crate::layout::{Batch, ChunkBuffers};
use crate::sim::run::run_steps as kernel;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    Avx512,
    Avx2,
    Baseline,
}

impl Isa {
    /// The best instruction set this CPU offers (BOGIEOPT_ISA=avx512|avx2|baseline forces one
    /// no better than that).
    pub fn detect() -> Isa {
        #[allow(unused_mut)]
        let mut best = Isa::Baseline;
        #[cfg(target_arch = "x86_64")]
        {
            if is_x86_feature_detected!("avx512f")
                && is_x86_feature_detected!("avx512dq")
                && is_x86_feature_detected!("avx512vl")
            {
                best = Isa::Avx512;
            } else if is_x86_feature_detected!("avx2") {
                best = Isa::Avx2;
            }
        }
        match std::env::var("BOGIEOPT_ISA").as_deref() {
            Ok("baseline") => Isa::Baseline,
            Ok("avx2") if best == Isa::Avx512 => Isa::Avx2,
            _ => best,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Isa::Avx512 => "avx512",
            Isa::Avx2 => "avx2",
            Isa::Baseline => "baseline",
        }
    }
}

/// Integrates steps [n_from, n_to) of the chunk at lane `base` with `backend`'s lane type
/// under `isa`; returns whether the chunk has work left (see `sim::run::run_steps`).
pub fn run_steps(
    isa: Isa,
    backend: Backend,
    batch: &Batch,
    base: usize,
    buf: &mut ChunkBuffers,
    n_from: u64,
    n_to: u64,
) -> bool {
    match backend {
        // The reference is the plain build: no dispatch, so it is what every other
        // instantiation is checked against.
        Backend::Scalar => kernel::<f64>(batch, base, buf, n_from, n_to, None),
        Backend::ScalarF32 => kernel::<f32>(batch, base, buf, n_from, n_to, None),
        Backend::Simd => dispatch::<F64x8>(isa, batch, base, buf, n_from, n_to),
        Backend::SimdF32 => dispatch::<F32x16>(isa, batch, base, buf, n_from, n_to),
        Backend::Gpu => unreachable!("the GPU backend runs whole batches on the device, not CPU chunks"),
    }
}

fn dispatch<L: Lane>(isa: Isa, batch: &Batch, base: usize, buf: &mut ChunkBuffers, n_from: u64, n_to: u64) -> bool {
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `Isa::detect` only returns Avx512/Avx2 when the CPU has those features.
        Isa::Avx512 => unsafe { run_avx512::<L>(batch, base, buf, n_from, n_to) },
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { run_avx2::<L>(batch, base, buf, n_from, n_to) },
        _ => kernel::<L>(batch, base, buf, n_from, n_to, None),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,avx,sse4.2,fma,bmi1,bmi2")]
unsafe fn run_avx512<L: Lane>(batch: &Batch, base: usize, buf: &mut ChunkBuffers, n_from: u64, n_to: u64) -> bool {
    kernel::<L>(batch, base, buf, n_from, n_to, None)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,avx,sse4.2,fma,bmi1,bmi2")]
unsafe fn run_avx2<L: Lane>(batch: &Batch, base: usize, buf: &mut ChunkBuffers, n_from: u64, n_to: u64) -> bool {
    kernel::<L>(batch, base, buf, n_from, n_to, None)
}

/// Benchmark/driver entry for the contact kernel alone: solves every problem of `probs`
/// (one lane value each) under `isa`, returning the summed forces (so nothing is elided).
pub fn fastsim_many<L: Lane>(
    isa: Isa,
    grid: &crate::contact::fastsim::Grid,
    probs: &[crate::contact::fastsim::TangentialProblem<L>],
) -> L {
    #[inline(always)]
    fn body<L: Lane>(
        grid: &crate::contact::fastsim::Grid,
        probs: &[crate::contact::fastsim::TangentialProblem<L>],
    ) -> L {
        let mut acc = L::zero();
        for p in probs {
            let f = crate::contact::fastsim::fastsim(grid, p);
            acc += f.fx + f.fy + f.mz;
        }
        acc
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,avx,sse4.2,fma,bmi1,bmi2")]
    unsafe fn avx512<L: Lane>(
        grid: &crate::contact::fastsim::Grid,
        probs: &[crate::contact::fastsim::TangentialProblem<L>],
    ) -> L {
        body(grid, probs)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,avx,sse4.2,fma,bmi1,bmi2")]
    unsafe fn avx2<L: Lane>(
        grid: &crate::contact::fastsim::Grid,
        probs: &[crate::contact::fastsim::TangentialProblem<L>],
    ) -> L {
        body(grid, probs)
    }
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as in `dispatch`.
        Isa::Avx512 => unsafe { avx512(grid, probs) },
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { avx2(grid, probs) },
        _ => body(grid, probs),
    }
}
