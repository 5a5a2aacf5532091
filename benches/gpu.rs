//! GPU backend benchmarks: candidate-steps/s of the f32 (and, where offered, f64) step
//! kernel against batch size 64 … 65 536, for both candidate-to-invocation mappings, beside the CPU SIMD f64 backend on the same
//! candidates in the same run; the bogie against the wheelset model on the same candidates
//! (issue 19, group `gpu_model`); and the upload, dispatch and readback overheads on their own.
//!
//! Runs unchanged on a real GPU (`BOGIEOPT_ADAPTER=NAME|INDEX` picks one). Without an
//! adapter it prints why and measures nothing. `BOGIEOPT_BENCH_QUICK=1` (CI, lavapipe)
//! keeps to batches of 64 and 256 and short measurements.

use bogieopt::batch::build::{build_batch, DEFAULT_TRACK_CACHE_BYTES};
use bogieopt::batch::gpu::{GpuContext, GpuRunner, Mapping, Precision};
use bogieopt::batch::{Backend, Evaluator, TrackCache};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::sync::Arc;
use std::time::Duration;

#[path = "common/mod.rs"]
mod common;
use common::{candidates, candidates_of};

fn quick() -> bool {
    std::env::var("BOGIEOPT_BENCH_QUICK").is_ok()
}

fn runner() -> Option<GpuRunner> {
    match GpuContext::open(std::env::var("BOGIEOPT_ADAPTER").ok().as_deref()) {
        Ok(ctx) => {
            eprintln!("GPU bench on {} ({:?}, {:?})", ctx.info.name, ctx.info.backend, ctx.info.device_type);
            Some(GpuRunner::new(ctx))
        }
        Err(e) => {
            eprintln!("GPU bench skipped: {e}");
            None
        }
    }
}

fn bench_gpu(c: &mut Criterion) {
    let Some(mut r) = runner() else { return };
    let mut g = c.benchmark_group("gpu_step");
    g.sample_size(10);
    if quick() {
        g.measurement_time(Duration::from_secs(1)).warm_up_time(Duration::from_millis(200));
    }
    let sizes: &[usize] = if quick() { &[64, 256] } else { &[64, 256, 1024, 4096, 16384, 65536] };
    let mut precisions = vec![Precision::F32];
    if r.ctx.has_f64 {
        precisions.push(Precision::F64);
    }
    let mut cache = TrackCache::new(DEFAULT_TRACK_CACHE_BYTES);
    let mut cpu = Evaluator::new(Backend::Simd, None).unwrap();
    for &n in sizes {
        let cands = candidates(n);
        let lane_batch = build_batch(&cands, Mapping::Lane.lanes_per_group(), &mut cache).unwrap();
        let strip_batch = build_batch(&cands, Mapping::Strips.lanes_per_group(), &mut cache).unwrap();
        g.throughput(Throughput::Elements(lane_batch.total_steps()));
        // Both candidate-to-invocation mappings in f32 (the better one is the default,
        // `Mapping::Lane`, on every device measured so far), f64 with the default mapping.
        for (p, map) in precisions.iter().map(|&p| (p, Mapping::Lane)).chain([(Precision::F32, Mapping::Strips)]) {
            r.mapping = map;
            let batch = if map == Mapping::Lane { &lane_batch } else { &strip_batch };
            g.bench_with_input(BenchmarkId::new(format!("gpu-{}-{}", p.name(), map.name()), n), batch, |bch, b| {
                bch.iter(|| r.run(b, p, None).unwrap())
            });
        }
        r.mapping = Mapping::Lane;
        // The CPU figure beside it (its throughput no longer grows past a few chunks per
        // thread, so the largest batches are skipped to keep the run short).
        if n <= 4096 {
            g.bench_with_input(BenchmarkId::new("cpu-simd-f64", n), &cands, |bch, c| {
                bch.iter(|| cpu.evaluate(c, None).unwrap())
            });
        }
    }
    g.finish();

    // The bogie against the wheelset model (issue 19): the same candidates, a candidate-step
    // of the bogie being one step of both wheelsets and the frame; the CPU SIMD f64
    // figure of each beside it.
    let mut mg = c.benchmark_group("gpu_model");
    mg.sample_size(10);
    if quick() {
        mg.measurement_time(Duration::from_secs(1)).warm_up_time(Duration::from_millis(200));
    }
    let model_sizes: &[usize] = if quick() { &[64] } else { &[1024, 16384] };
    for &n in model_sizes {
        for model in [bogieopt::params::Model::Wheelset, bogieopt::params::Model::Bogie] {
            let name = format!("{model:?}").to_lowercase();
            let cands = candidates_of(n, bogieopt::params::Geometry::Paper, model);
            let batch = build_batch(&cands, Mapping::Lane.lanes_per_group(), &mut cache).unwrap();
            mg.throughput(Throughput::Elements(batch.total_steps()));
            for &p in &precisions {
                mg.bench_with_input(BenchmarkId::new(format!("{name}-gpu-{}", p.name()), n), &batch, |bch, b| {
                    bch.iter(|| r.run(b, p, None).unwrap())
                });
            }
            if n <= 4096 {
                mg.bench_with_input(BenchmarkId::new(format!("{name}-cpu-simd-f64"), n), &cands, |bch, c| {
                    bch.iter(|| cpu.evaluate(c, None).unwrap())
                });
            }
        }
    }
    mg.finish();

    // Overheads on their own, from the runner's own timers (iter_custom sums one phase).
    let mut o = c.benchmark_group("gpu_overhead");
    o.sample_size(10);
    if quick() {
        o.measurement_time(Duration::from_secs(1)).warm_up_time(Duration::from_millis(200));
    }
    let n = if quick() { 256 } else { 16384 };
    let mut short = candidates(n);
    for cand in &mut short {
        let mut p = (*cand.params).clone();
        p.track.length = 0.5;
        cand.params = Arc::new(p);
    }
    let batch = build_batch(&short, Mapping::Lane.lanes_per_group(), &mut cache).unwrap();
    type Phase = fn(&bogieopt::batch::gpu::runner::RunStats) -> Duration;
    let phases: [(&str, Phase); 3] = [
        ("upload", |s| s.upload),
        ("dispatch-per-call", |s| s.dispatch / s.dispatches.max(1) as u32),
        ("final-readback", |s| s.final_readback),
    ];
    for (name, phase) in phases {
        o.bench_function(BenchmarkId::new(name, n), |bch| {
            bch.iter_custom(|iters| {
                let mut t = Duration::ZERO;
                for _ in 0..iters {
                    r.run(&batch, Precision::F32, None).unwrap();
                    t += phase(&r.stats);
                }
                t
            })
        });
    }
    o.finish();
}

criterion_group!(benches, bench_gpu);
criterion_main!(benches);
