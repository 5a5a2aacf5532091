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
        stability_margin: None,
        stability_threshold: None,
    }
}

/// The bits of every number of an outcome (objectives, diagnostics, steps), for
/// bit-identity checks.
pub fn bits(o: &Outcome) -> [u64; 9] {
    [
        o.wear.to_bits(),
        o.comfort.to_bits(),
        o.safety.to_bits(),
        o.max_lateral_displacement.to_bits(),
        o.flange_contact_fraction.to_bits(),
        o.peak_flange_force.to_bits(),
        o.instability_rms.to_bits(),
        o.max_y_over_q.to_bits(),
        o.steps,
    ]
}

/// Nine profile-geometry candidates (issue 10): P1, P3, P5 at 20–40 m/s on 40 m of
/// irregular track after 20 m of run-in, varied dampers and seeds; three (k % 4 == 1)
/// start on the flange (8 mm initial shift, no run-in), so the flange contacts carry load
/// inside the window and the flange's FASTSIM runs in some chunks and not in others.
pub fn profile_batch() -> Vec<bogieopt::sim::Candidate> {
    use bogieopt::params::{Geometry, Params};
    use bogieopt::sim::Candidate;
    use std::sync::Arc;
    let mut p = Params::defaults();
    p.contact.geometry = Geometry::Profile;
    p.track.run_in = 20.0;
    p.track.length = 40.0;
    let mut on_flange = p.clone();
    on_flange.track.run_in = 0.0;
    on_flange.integration.initial_lateral = 0.008;
    let (p, on_flange) = (Arc::new(p), Arc::new(on_flange));
    (0..9usize)
        .map(|k| {
            let params = if k % 4 == 1 { on_flange.clone() } else { p.clone() };
            let mut c = Candidate::new(params, ["P1", "P3", "P5"][k % 3]).unwrap();
            c.speed = [20.0, 30.0, 40.0][k / 3];
            c.dampers = [1e5 + 4e4 * k as f64, 1e3 * (k as f64 * 7.0 % 5.0), 1e5];
            c.seed = 1 + k as u64 % 2;
            c
        })
        .collect()
}

/// The test process's one GPU device (opened once, shared by every GPU test through
/// `Evaluator::with_gpu_runner`), on `BOGIEOPT_ADAPTER` if set; None (the caller skips)
/// where no adapter exists, a panic instead under `BOGIEOPT_REQUIRE_GPU=1` (CI).
#[cfg(feature = "gpu")]
pub fn gpu_context() -> Option<bogieopt::batch::gpu::GpuContext> {
    use bogieopt::batch::gpu::{self, GpuContext};
    static CTX: std::sync::OnceLock<Option<GpuContext>> = std::sync::OnceLock::new();
    CTX.get_or_init(|| match GpuContext::open(std::env::var("BOGIEOPT_ADAPTER").ok().as_deref()) {
        Ok(c) => {
            eprintln!("GPU tests on {} (f64 shaders: {})", c.info.name, c.has_f64);
            Some(c)
        }
        Err(e) if gpu::gpu_required() => panic!("BOGIEOPT_REQUIRE_GPU=1 but no usable adapter: {e}"),
        Err(e) => {
            eprintln!("skipping GPU tests (set BOGIEOPT_REQUIRE_GPU=1 to make this a failure): {e}");
            None
        }
    })
    .clone()
}

/// Seeded random draws for the property tests: each test runs a fixed number of cases
/// from its own ChaCha8 stream, so every run checks the same cases and a failure names its
/// case's values (the assertions print them). Replaces proptest (issue 18: its regex and
/// random-number dependencies cost the test build about 40 s of compile).
pub struct Draw(rand_chacha::ChaCha8Rng);

impl Draw {
    pub fn new(seed: u64) -> Draw {
        use rand::SeedableRng;
        Draw(rand_chacha::ChaCha8Rng::seed_from_u64(seed))
    }
    /// Uniform in [lo, hi).
    pub fn f(&mut self, lo: f64, hi: f64) -> f64 {
        use rand::Rng;
        self.0.gen_range(lo..hi)
    }
    /// Uniform integer in [lo, hi).
    pub fn u(&mut self, lo: usize, hi: usize) -> usize {
        use rand::Rng;
        self.0.gen_range(lo..hi)
    }
}

/// Candidate `c` run alone on the scalar reference with its trace (every record interval).
pub fn trace(c: &bogieopt::sim::Candidate) -> (Outcome, Vec<bogieopt::sim::TraceRow>) {
    let mut rows = Vec::new();
    let mut ev = bogieopt::batch::Evaluator::new(Backend::Scalar, Some(1)).unwrap();
    let o = ev.trace(c, Some(&mut |r: &bogieopt::sim::TraceRow| rows.push(*r))).unwrap();
    (o, rows)
}

/// `cands` on the scalar reference (every one must run to its end) against SIMD f64 and
/// f32 under every instruction set: SIMD f64 the same bits in every number (the bogie's
/// per-body numbers included), the f32 backend ok and within 1e-3 on Γw, Γc and the
/// leading wheelset's Γw part where there is one (Γs within 1e-3 or 1 N).
pub fn assert_backends_agree(cands: &[bogieopt::sim::Candidate], what: &str) {
    use bogieopt::batch::{Evaluator, Isa};
    let scalar = Evaluator::new(Backend::Scalar, Some(1)).unwrap().evaluate(cands, None).unwrap();
    assert!(
        scalar.iter().all(|o| o.status.is_ok()),
        "{what}: {:?}",
        scalar.iter().map(|o| o.status.label()).collect::<Vec<_>>()
    );
    let lead = |o: &Outcome| o.bogie.as_ref().map_or(o.wear, |b| b.wheelsets[0].wear.unwrap());
    for isa in Isa::available() {
        let simd = Evaluator::with_isa(Backend::Simd, isa, Some(2)).unwrap().evaluate(cands, None).unwrap();
        for (i, (a, b)) in scalar.iter().zip(&simd).enumerate() {
            assert_eq!(bits(a), bits(b), "{what} {isa:?} lane {i}");
            assert_eq!(a.bogie, b.bogie, "{what} {isa:?} lane {i}");
        }
        let f32s = Evaluator::with_isa(Backend::SimdF32, isa, Some(2)).unwrap().evaluate(cands, None).unwrap();
        for (i, (a, b)) in scalar.iter().zip(&f32s).enumerate() {
            assert!(b.status.is_ok(), "{what} f32 lane {i}: {}", b.status.label());
            for (name, x, y, floor) in [
                ("wear", a.wear, b.wear, 0.0),
                ("comfort", a.comfort, b.comfort, 0.0),
                ("leading wear", lead(a), lead(b), 0.0),
                ("safety", a.safety, b.safety, 1.0),
            ] {
                assert!((x - y).abs() <= (1e-3 * x.abs()).max(floor), "{what} {isa:?} lane {i} {name}: {x} vs {y}");
            }
        }
    }
}
