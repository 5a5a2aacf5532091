//! Fixtures shared by the integration tests (each test file includes this module; not
//! every file uses every item).
#![allow(dead_code)]

use bogieopt::batch::Backend;
use bogieopt::design::problem::ObjectiveSet;
use bogieopt::design::procedure::{Algorithm, OptimizeSettings, SpeedMode};
use bogieopt::sim::Outcome;

/// A small optimisation on `scenarios`: NSGA-II, population 6, 3 generations, the paper's
/// Γw objective, SIMD f64 on 2 threads, optimiser seed 3, track seed 1. Tests override
/// fields with struct-update syntax.
pub fn settings(scenarios: &[&str]) -> OptimizeSettings {
    OptimizeSettings {
        scenarios: scenarios.iter().map(|s| s.to_string()).collect(),
        algorithm: Algorithm::Nsga2,
        population: 6,
        generations: 3,
        hv_stall_generations: None,
        hv_stall_tolerance: 1e-4,
        seed: 3,
        track_seed: 1,
        objectives: ObjectiveSet::Wear,
        wear_max: None,
        comfort_max: None,
        safety_max: None,
        vmax: None,
        dv: 5.0,
        v_min: 5.0,
        speed_search: SpeedMode::Step,
        bisect_tolerance: 0.5,
        backend: Backend::Simd,
        threads: Some(2),
        gpu: Default::default(),
        robust: None,
        route: None,
    }
}

/// The bits of every number of an outcome (objectives, diagnostics, steps), for
/// bit-identity checks.
pub fn bits(o: &Outcome) -> [u64; 7] {
    [
        o.wear.to_bits(),
        o.comfort.to_bits(),
        o.safety.to_bits(),
        o.max_lateral_displacement.to_bits(),
        o.flange_contact_fraction.to_bits(),
        o.peak_flange_force.to_bits(),
        o.steps,
    ]
}
