//! One cached scalar FFT planner per thread, shared by the track realisations
//! (`track::irregularity`) and the shift-force spectra (`objectives::signal`). Plans (the
//! twiddles) are cached per size, so a thread that builds many realisations or finishes
//! many lanes of one length plans once. The scalar planner's plain f64 arithmetic does not
//! depend on the CPU, so the numbers are the same on every machine.

use rustfft::FftPlannerScalar;
use std::cell::RefCell;

thread_local! {
    static PLANNER: RefCell<FftPlannerScalar<f64>> = RefCell::new(FftPlannerScalar::new());
}

/// Runs `f` with this thread's planner.
pub fn with_planner<R>(f: impl FnOnce(&mut FftPlannerScalar<f64>) -> R) -> R {
    PLANNER.with(|p| f(&mut p.borrow_mut()))
}
