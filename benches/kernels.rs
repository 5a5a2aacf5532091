//! Kernel benchmarks: the FASTSIM contact kernel in contact cells/s and the full RK4 step
//! in candidate-steps/s, for the scalar f64 reference and the SIMD f64/f32 backends, on
//! 1 and 2 threads and batch sizes 1, 64, 1024 and 4096.
//!
//! `track_realisation` times one rail's vertical table for the paper's series (1000
//! harmonics, Ωu = 2π rad/m) over 700 m at h = 0.1 m: the inverse-FFT path against the
//! phasor recurrence it replaced.
//!
//! `testbank` runs the regression testbank of `tests/data/regression/` end to end.
//!
//! `signal` times the host's per-lane finish on a 15 000-sample shift-force record: Γs
//! against EN 14363's instability rms.
//!
//! `model` runs the same candidates in the wheelset and the bogie model (issue 19).
//!
//! `BOGIEOPT_BENCH_QUICK=1` (CI) shortens every measurement and skips the large batches.

use bogieopt::batch::build::{build_batch, TrackCache};
use bogieopt::batch::{cpu, isa, Backend, CpuKernel, Isa};
use bogieopt::contact::fastsim::{Flexibility, Grid, TangentialProblem};
use bogieopt::lane::simd::{F32x16, F64x8};
use bogieopt::lane::Lane;
use bogieopt::params::{Bound, Params};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::sync::Arc;
use std::time::Duration;

#[path = "common/mod.rs"]
mod common;
use common::candidates;

fn quick() -> bool {
    std::env::var("BOGIEOPT_BENCH_QUICK").is_ok()
}

/// 64 contact problems at wheelset-like creepages (some saturated), as lane values.
fn problems<L: Lane>(count: usize) -> Vec<TangentialProblem<L>> {
    let (a, b) = (4.27e-3, 11.09e-3);
    let f = Flexibility::new(3.64, 2.87, 0.82, 8.2e10, a / b);
    (0..count / L::WIDTH)
        .map(|k| {
            let v = |base: f64, span: f64| {
                L::from_fn(|l| base + span * (((k * L::WIDTH + l) * 7919 % 101) as f64 / 101.0 - 0.5))
            };
            let aa = v(a, 1e-3);
            TangentialProblem {
                a: aa,
                b: v(b, 2e-3),
                normal: v(56_700.0, 20_000.0),
                xi: v(0.0, 4e-3),
                eta: v(0.0, 3e-3),
                spin: v(0.0, 0.2),
                mu: L::splat(0.15),
                l1: aa * L::splat(f.l1_per_a),
                l2: aa * L::splat(f.l2_per_a),
                l3: aa * L::splat(f.l3_per_a),
            }
        })
        .collect()
}

fn bench_contact(c: &mut Criterion) {
    let mut g = c.benchmark_group("contact");
    if quick() {
        g.sample_size(10).measurement_time(Duration::from_millis(500)).warm_up_time(Duration::from_millis(200));
    }
    let isa = Isa::detect();
    for n in [10usize, 20] {
        let grid = Grid::new(n, n, Bound::Parabolic);
        let count = 256;
        g.throughput(Throughput::Elements((count * grid.cells()) as u64));
        let p1 = problems::<f64>(count);
        g.bench_with_input(BenchmarkId::new("scalar-f64", format!("{n}x{n}")), &p1, |bch, p| {
            bch.iter(|| isa::fastsim_many(Isa::Baseline, &grid, p))
        });
        let p8 = problems::<F64x8>(count);
        g.bench_with_input(BenchmarkId::new(format!("simd-f64-{}", isa.name()), format!("{n}x{n}")), &p8, |bch, p| {
            bch.iter(|| isa::fastsim_many(isa, &grid, p))
        });
        let p16 = problems::<F32x16>(count);
        g.bench_with_input(BenchmarkId::new(format!("simd-f32-{}", isa.name()), format!("{n}x{n}")), &p16, |bch, p| {
            bch.iter(|| isa::fastsim_many(isa, &grid, p))
        });
    }
    g.finish();
}

fn bench_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    g.sample_size(10);
    if quick() {
        g.measurement_time(Duration::from_secs(1)).warm_up_time(Duration::from_millis(200));
    }
    let sizes: &[usize] = if quick() { &[1, 64] } else { &[1, 64, 1024, 4096] };
    for &n in sizes {
        let cands = candidates(n);
        for backend in [Backend::Scalar, Backend::Simd, Backend::SimdF32] {
            let kernel = CpuKernel::new(backend, Isa::detect()).unwrap();
            let batch = build_batch(&cands, kernel.width, &mut TrackCache::new(1 << 30)).unwrap();
            let steps = batch.total_steps();
            g.throughput(Throughput::Elements(steps));
            for threads in [1usize, 2] {
                if backend == Backend::Scalar && n >= 1024 && threads == 1 && quick() {
                    continue;
                }
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                g.bench_with_input(BenchmarkId::new(format!("{}-t{threads}", backend.name()), n), &batch, |bch, b| {
                    bch.iter(|| cpu::run(&pool, &kernel, b, None, 0, steps))
                });
            }
        }
    }
    g.finish();
}

/// The bogie against the wheelset model (issue 19 target: a bogie candidate-step at most
/// 2.2× a wheelset candidate-step, SIMD f64): the same 64 candidates (P1..P5) in each
/// model, paper and profile geometries, 2 threads, with the scalar reference beside them.
fn bench_model(c: &mut Criterion) {
    use bogieopt::params::{Geometry, Model};
    let mut g = c.benchmark_group("model");
    g.sample_size(10);
    if quick() {
        g.measurement_time(Duration::from_secs(1)).warm_up_time(Duration::from_millis(200));
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    for geometry in [Geometry::Paper, Geometry::Profile] {
        for model in [Model::Wheelset, Model::Bogie] {
            let cands = common::candidates_of(64, geometry, model);
            for backend in [Backend::Scalar, Backend::Simd] {
                let kernel = CpuKernel::new(backend, Isa::detect()).unwrap();
                let batch = build_batch(&cands, kernel.width, &mut TrackCache::new(1 << 30)).unwrap();
                let steps = batch.total_steps();
                g.throughput(Throughput::Elements(steps));
                let name = format!("{}-{}-{}", model.name(), format!("{geometry:?}").to_lowercase(), backend.name());
                g.bench_with_input(BenchmarkId::new(name, 64), &batch, |bch, b| {
                    bch.iter(|| cpu::run(&pool, &kernel, b, None, 0, steps))
                });
            }
        }
    }
    g.finish();
}

/// The cost of the profile geometry's table lookup (issue 10 target: at most +20 % per
/// candidate-step against the constant geometry), same candidates, same run. `P1` is
/// tangent track (the flange contact's FASTSIM stays skipped), `mixed` P1..P5 (curves put
/// some lanes on the flange, so a chunk then runs a third FASTSIM problem).
fn bench_geometry(c: &mut Criterion) {
    use bogieopt::params::Geometry;
    let mut g = c.benchmark_group("geometry");
    g.sample_size(10);
    if quick() {
        g.measurement_time(Duration::from_secs(2)).warm_up_time(Duration::from_millis(300));
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let isa = Isa::detect();
    for (name, tangent) in [("P1", true), ("mixed", false)] {
        for geometry in [Geometry::Paper, Geometry::Profile] {
            let mut cands = common::candidates_on(64, geometry);
            if tangent {
                let p1 = cands[0].scenario.clone();
                cands.iter_mut().for_each(|c| {
                    c.scenario = p1.clone();
                    c.speed = p1.speed;
                });
            }
            for backend in [Backend::Simd, Backend::SimdF32] {
                let kernel = CpuKernel::new(backend, isa).unwrap();
                let batch = build_batch(&cands, kernel.width, &mut TrackCache::new(1 << 30)).unwrap();
                let steps = batch.total_steps();
                g.throughput(Throughput::Elements(steps));
                let id = BenchmarkId::new(
                    format!("{name}-{}-{}", backend.name(), format!("{geometry:?}").to_lowercase()),
                    64,
                );
                g.bench_with_input(id, &batch, |bch, b| bch.iter(|| cpu::run(&pool, &kernel, b, None, 0, steps)));
            }
        }
    }
    // The table of one profile pair from the files' text: parsing, splines, the rigid
    // geometry's 241 nodes (two half-sweeps on two threads), the kernel table (target:
    // under 50 ms).
    g.bench_function("table_build", |b| {
        use bogieopt::geometry::{default_rail, default_wheel, kernel, GeometryParams, GeometryTable, ProfilePair};
        b.iter(|| {
            let pair = ProfilePair::new(&default_wheel(), &default_rail(), GeometryParams::default()).unwrap();
            let t = GeometryTable::build(&pair, kernel::Y_MAX, kernel::DY, 0.0).unwrap();
            kernel::kernel_table(&pair, &t).unwrap()
        })
    });
    g.finish();
}

fn bench_track(c: &mut Criterion) {
    use bogieopt::track::irregularity::{HarmonicProfile, VerticalPsd, DEFAULT_HARMONICS, DEFAULT_OMEGA_U};
    use bogieopt::track::rng::{realisation_rng, Purpose};
    let mut g = c.benchmark_group("track_realisation");
    if quick() {
        g.sample_size(10).measurement_time(Duration::from_millis(500)).warm_up_time(Duration::from_millis(200));
    }
    let psd = VerticalPsd::new(0.7930e-6);
    let mut rng = realisation_rng(1, 0, Purpose::VerticalLeft);
    let prof = HarmonicProfile::draw(&psd, DEFAULT_HARMONICS, DEFAULT_OMEGA_U, &mut rng);
    g.bench_function("fft-700m", |b| b.iter(|| prof.tabulate(700.0, 0.1)));
    g.bench_function("recurrence-700m", |b| b.iter(|| prof.tabulate_recurrence(700.0, 0.1)));
    g.finish();
}

/// The regression testbank (`tests/data/regression/cases.csv`: a dozen whole 600 m runs,
/// P1–P5, both geometries, one diverging lane), end to end through a fresh `Evaluator` per
/// iteration (thread pool, track realisations, run, finish), per CPU backend on 2 threads.
fn bench_testbank(c: &mut Criterion) {
    use bogieopt::batch::Evaluator;
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data/regression/cases.csv"))
        .expect("the testbank");
    let base = Arc::new(Params::defaults());
    let (_, _, cands) = bogieopt::cli::batch_cmd::parse_candidates(&text, &base).expect("testbank parses");
    let steps: u64 = cands.iter().map(|c| c.steps()).sum();
    let mut g = c.benchmark_group("testbank");
    g.sample_size(10).throughput(Throughput::Elements(steps));
    if quick() {
        g.measurement_time(Duration::from_secs(1)).warm_up_time(Duration::from_millis(200));
    }
    for backend in [Backend::Scalar, Backend::Simd, Backend::SimdF32] {
        g.bench_function(BenchmarkId::new(backend.name(), cands.len()), |b| {
            b.iter(|| Evaluator::new(backend, Some(2)).unwrap().evaluate(&cands, None).unwrap())
        });
    }
    g.finish();
}

/// The host's per-lane finish path on a shift-force record: Γs (Prud'homme's 2 m means
/// and percentile) against EN 14363's instability rms (dominant frequency, FFT band-pass,
/// sliding 100 m windows), on a 30 s record at the 2 ms record interval (15 000 samples:
/// a 1.8 km run at 60 m/s), a 5 Hz hunting component over a slow wander and noise.
fn bench_signal(c: &mut Criterion) {
    use bogieopt::objectives::signal::{
        band_pass, dominant_frequency, instability_rms, safety_objective, SafetySettings,
    };
    let (dt, v, n) = (0.002, 60.0, 15_000usize);
    let x: Vec<f64> = (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            let noise = ((k * 7919 % 1009) as f64 / 1009.0 - 0.5) * 2e3;
            8e3 * (2.0 * std::f64::consts::PI * 0.3 * t).sin()
                + 3e3 * (2.0 * std::f64::consts::PI * 5.0 * t).sin()
                + noise
        })
        .collect();
    let s = SafetySettings::default();
    let mut g = c.benchmark_group("signal");
    g.sample_size(20).throughput(Throughput::Elements(n as u64));
    if quick() {
        g.measurement_time(Duration::from_secs(1)).warm_up_time(Duration::from_millis(200));
    }
    g.bench_function("safety_objective-15000", |b| b.iter(|| safety_objective(&x, dt, v, 2.0, 30.0, &s)));
    g.bench_function("instability_rms-15000", |b| b.iter(|| instability_rms(&x, dt, v, 2.0, 30.0, &s)));
    // Its two spectral parts: f0 from the 4x zero-padded periodogram of the window, and the
    // band-pass of the whole record (forward and inverse FFT at 2x padding).
    let fs = 1.0 / dt;
    g.bench_function("dominant_frequency-14000", |b| b.iter(|| dominant_frequency(&x[1000..], fs, 2.5, 15.0)));
    g.bench_function("band_pass-15000", |b| b.iter(|| band_pass(&x, fs, 3.0, 7.0)));
    g.finish();
}

criterion_group!(
    benches,
    bench_contact,
    bench_step,
    bench_model,
    bench_geometry,
    bench_track,
    bench_testbank,
    bench_signal
);
criterion_main!(benches);
