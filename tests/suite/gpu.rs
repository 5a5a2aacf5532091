//! The GPU backend against the CPU references (issue 8), on whatever adapter wgpu finds
//! (lavapipe in CI). Without an adapter these tests skip with a message, unless
//! `BOGIEOPT_REQUIRE_GPU=1` (set by `.ci/run`), which makes a missing adapter a failure.
#![cfg(feature = "gpu")]

use bogieopt::batch::gpu::{self, Mapping};
use bogieopt::batch::{evaluate, Backend, Evaluator, GpuOptions, Precision};
use bogieopt::params::{Geometry, Params};
use bogieopt::sim::{Candidate, Outcome};
use std::sync::Arc;

use crate::common;
use crate::common::{bits, profile_batch};

/// A GPU evaluator at `precision` on the process's one device (`common::gpu_context`,
/// injected with `Evaluator::with_gpu_runner`), or None (skip) where no adapter exists.
fn gpu_evaluator(precision: Precision) -> Option<Evaluator> {
    let ctx = common::gpu_context()?;
    Some(
        Evaluator::with_gpu_runner(gpu::GpuRunner::new(ctx), precision, Some(2))
            .expect("precision checked by the caller"),
    )
}

/// Whether the adapter offers f64 shaders (callers have checked that one exists); f64
/// tests ask this before [`gpu_evaluator`]`(Precision::F64)`.
fn has_f64() -> bool {
    common::gpu_context().expect("checked by the caller").has_f64
}

/// 12 candidates (the GPU pads to 64 lanes, the CPU SIMD layouts to 16): the five
/// scenarios at several speeds, dampers and seeds, in both contact geometries, and one
/// flange-less P5 lane that leaves the rails in its curve and must fail alone.
fn mixed_batch() -> Vec<Candidate> {
    let mut p = Params::defaults();
    p.track.run_in = 20.0;
    p.track.length = 40.0;
    let paper = Arc::new(p.clone());
    p.contact.geometry = Geometry::Conicity;
    let cone = Arc::new(p);
    let mut no_flange = (*paper).clone();
    no_flange.flange.stiffness = 0.0;
    no_flange.flange.damping = 0.0;
    no_flange.track.run_in = 100.0;
    let scen = ["P1", "P2", "P3", "P4", "P5"];
    let mut v = Vec::new();
    for k in 0..11usize {
        let params = if k % 3 == 2 { cone.clone() } else { paper.clone() };
        let mut c = Candidate::new(params, scen[k % 5]).unwrap();
        c.speed = c.scenario.speed * (0.6 + 0.07 * k as f64);
        c.dampers = [5e4 * (1.0 + (k % 10) as f64), 1e3 * (k as f64 * 37.0 % 11.0), 5e5 - 4e4 * (k % 10) as f64];
        c.seed = 1 + (k as u64 % 3);
        v.push(c);
    }
    v.insert(4, Candidate::new(Arc::new(no_flange), "P5").unwrap());
    v
}

/// `cands` on shorter tracks (`run_in` and `length` in m): for the tests whose fact
/// (bit identity across batch shapes, mappings, precisions) does not depend on how far a
/// lane runs, since lavapipe runs every shader invocation on the CPU, padding included.
fn shortened(cands: Vec<Candidate>, run_in: f64, length: f64) -> Vec<Candidate> {
    cands
        .into_iter()
        .map(|mut c| {
            let mut p = (*c.params).clone();
            p.track.run_in = p.track.run_in.min(run_in);
            p.track.length = length;
            c.params = Arc::new(p);
            c
        })
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(1e-300)
}

/// Γw, Γc, Γs within `tol` relative (Γs also passes within `abs_safety` N: a tangent lane's
/// Γs can be tiny beside its 47.8 kN limit).
fn assert_close(what: &str, refs: &[Outcome], got: &[Outcome], tol: f64, abs_safety: f64) {
    assert_eq!(refs.len(), got.len());
    let mut worst = 0.0f64;
    for (i, (a, b)) in refs.iter().zip(got).enumerate() {
        assert_eq!(a.status.is_ok(), b.status.is_ok(), "{what} lane {i}: {} vs {}", a.status.label(), b.status.label());
        if !a.status.is_ok() {
            continue;
        }
        assert_eq!(a.steps, b.steps, "{what} lane {i}");
        for (name, x, y) in [("wear", a.wear, b.wear), ("comfort", a.comfort, b.comfort)] {
            assert!(rel(x, y) < tol, "{what} lane {i} {name}: {x} vs {y} (rel {:.2e})", rel(x, y));
        }
        let (x, y) = (a.safety, b.safety);
        assert!(rel(x, y) < tol || (x - y).abs() < abs_safety, "{what} lane {i} safety: {x} vs {y}");
        // Y/Q comes from the kernel's own accumulator (Γs and the instability rms from the
        // shift-force records the host reads back).
        let (q, r) = (a.max_y_over_q, b.max_y_over_q);
        assert!(rel(q, r) < tol, "{what} lane {i} Y/Q: {q} vs {r}");
        // The flange's part of Γw (flange friction; the profile's flange contact): zero on
        // both, or within the tolerance.
        let (f, g) = (a.wear_flange, b.wear_flange);
        assert!((f == 0.0 && g == 0.0) || rel(f, g) < tol, "{what} lane {i} flange wear: {f} vs {g}");
        worst = worst.max(rel(a.wear, b.wear)).max(rel(a.comfort, b.comfort)).max(rel(x, y));
    }
    eprintln!("{what}: largest relative difference of Γw, Γc, Γs {worst:.2e} (allowed {tol:.0e})");
}

#[test]
fn gpu_f32_matches_the_f64_reference_within_1e3_and_fails_only_the_derailing_lane() {
    let Some(mut ev) = gpu_evaluator(Precision::F32) else { return };
    let cands = mixed_batch();
    let reference = evaluate(&cands, Backend::Scalar, Some(2), None).unwrap();
    let twin = evaluate(&cands, Backend::ScalarF32, Some(2), None).unwrap();
    let got = ev.evaluate(&cands, None).unwrap();
    let failed: Vec<usize> = got.iter().enumerate().filter(|(_, o)| !o.status.is_ok()).map(|(i, _)| i).collect();
    assert_eq!(failed, vec![4], "{:?}", got.iter().map(|o| o.status.label()).collect::<Vec<_>>());
    assert!(got[4].status.label().contains("derailed"), "{}", got[4].status.label());
    assert!(got[4].wear.is_nan() && got[4].safety.is_nan());
    assert_close("gpu f32 vs scalar f64", &reference, &got, 1e-3, 1.0);
    assert_close("gpu f32 vs cpu f32 twin", &twin, &got, 1e-3, 1.0);
    eprintln!("stats: {:?}", ev.gpu_runner().unwrap().stats);
}

#[test]
fn gpu_f64_matches_the_scalar_reference_within_1e9() {
    if gpu_evaluator(Precision::F32).is_none() {
        return;
    }
    if !has_f64() {
        let opts = GpuOptions { adapter: std::env::var("BOGIEOPT_ADAPTER").ok(), precision: Precision::F64 };
        let err = Evaluator::with_gpu(Backend::Gpu, Some(2), opts).unwrap_err();
        eprintln!("skipping: no SHADER_F64 ({err})");
        assert!(err.to_string().contains("SHADER_F64"), "{err}");
        return;
    }
    let mut ev = gpu_evaluator(Precision::F64).unwrap();
    let cands = mixed_batch();
    let reference = evaluate(&cands, Backend::Scalar, Some(2), None).unwrap();
    let got = ev.evaluate(&cands, None).unwrap();
    for (a, b) in reference.iter().zip(&got) {
        assert_eq!(a.status, b.status);
    }
    assert_close("gpu f64 vs scalar f64", &reference, &got, 1e-9, 0.0);
}

/// `cands` on the GPU against their `reference`: f32 (on `ev`, the f32 evaluator the
/// caller opened, or skipped without) within 1e-3, Γs also within 1 N, and f64 within
/// 1e-9 where the adapter has it.
fn assert_gpu_matches(mut ev: Evaluator, what: &str, cands: &[Candidate], reference: &[Outcome]) {
    let got = ev.evaluate(cands, None).unwrap();
    assert_close(&format!("gpu f32 {what} vs scalar f64"), reference, &got, 1e-3, 1.0);
    drop(ev);
    if has_f64() {
        let mut ev = gpu_evaluator(Precision::F64).unwrap();
        let got = ev.evaluate(cands, None).unwrap();
        assert_close(&format!("gpu f64 {what} vs scalar f64"), reference, &got, 1e-9, 0.0);
    }
}

/// The profile geometry on the GPU: f32 within 1e-3 of the f64 reference, f64 (where the
/// adapter has it) within 1e-9, as for the constant geometries.
#[test]
fn gpu_profile_geometry_matches_the_reference() {
    let Some(ev) = gpu_evaluator(Precision::F32) else { return };
    // The three lanes that start on the flange are there from t = 0 (no run-in).
    let cands = shortened(profile_batch(), 10.0, 20.0);
    let reference = evaluate(&cands, Backend::Scalar, Some(2), None).unwrap();
    assert!(reference.iter().any(|o| o.flange_contact_fraction > 0.0), "some lane reaches the flange");
    // Its FASTSIM work is the flange's part of Γw, which the GPU reported as 0 before.
    assert!(reference.iter().any(|o| o.wear_flange > 0.0), "some lane's flange does creep work");
    assert_gpu_matches(ev, "profile", &cands, &reference);
}

/// Flange friction (issue 19: `flange.mu` > 0 in the paper and conicity geometries) on the
/// GPU: f32 within 1e-3 and f64 within 1e-9 of the scalar reference, Γw and its flange
/// part (`wear_flange`) included; the mixed batch's flanging lanes rub.
#[test]
fn gpu_flange_friction_matches_the_reference() {
    let Some(ev) = gpu_evaluator(Precision::F32) else { return };
    let cands: Vec<Candidate> = mixed_batch()
        .into_iter()
        .map(|mut c| {
            Arc::make_mut(&mut c.params).flange.mu = 0.15;
            c
        })
        .collect();
    let reference = evaluate(&cands, Backend::Scalar, Some(2), None).unwrap();
    let rubbing = reference.iter().filter(|o| o.status.is_ok() && o.wear_flange > 0.0).count();
    assert!(rubbing >= 3, "the curve lanes rub: {rubbing}");
    let frictionless = evaluate(&mixed_batch(), Backend::Scalar, Some(2), None).unwrap();
    assert!(
        reference.iter().zip(&frictionless).any(|(a, b)| a.status.is_ok() && a.wear != b.wear),
        "friction changes Γw"
    );
    assert_gpu_matches(ev, "flange friction", &cands, &reference);
}

/// Dampers with series stiffness (Maxwell elements, issue 19) on the GPU: the mixed batch
/// with bushes of 2e6 N/m behind every damper (c/k of 25–250 ms for Cx and Cz, 0–5 ms for
/// Cy, where Cy < 1e3 N s/m falls under the rigid rule c/k < dt) and, for half the lanes,
/// flange friction: f32 within 1e-3 and f64 within 1e-9 of the scalar reference; the
/// bushes change Γw.
#[test]
fn gpu_maxwell_dampers_match_the_reference() {
    let Some(ev) = gpu_evaluator(Precision::F32) else { return };
    let cands: Vec<Candidate> = mixed_batch()
        .into_iter()
        .enumerate()
        .map(|(k, mut c)| {
            let p = Arc::make_mut(&mut c.params);
            p.dampers.series_kx = 2e6;
            p.dampers.series_ky = 2e6;
            p.dampers.series_kz = 2e6;
            if k % 2 == 0 {
                p.flange.mu = 0.15;
            }
            c
        })
        .collect();
    let reference = evaluate(&cands, Backend::Scalar, Some(2), None).unwrap();
    let rigid = evaluate(&mixed_batch(), Backend::Scalar, Some(2), None).unwrap();
    let changed = reference.iter().zip(&rigid).filter(|(a, b)| a.status.is_ok() && a.wear != b.wear).count();
    assert!(changed >= 8, "the bushes change Γw: {changed} lanes");
    assert_gpu_matches(ev, "Maxwell", &cands, &reference);
}

/// 12 bogie candidates (issue 19): the five scenarios at several speeds, dampers and
/// seeds in `geometry`, flange friction on (the bogie's default), every third lane with
/// a 3.0 m wheelbase beside the benchmark's 2.6 m (the trailing wheelset's track delay is
/// per lane; in the profile geometry these start 7 mm off centre, on the flange), every fourth with Maxwell bushes, and in the paper geometry one
/// flange-less P5 lane that leaves the rails in its curve and must fail alone, naming
/// its wheelset.
fn bogie_batch(geometry: Geometry) -> Vec<Candidate> {
    let mut p = Params::defaults();
    p.vehicle.model = bogieopt::params::Model::Bogie;
    p.contact.geometry = geometry;
    p.track.run_in = 10.0;
    p.track.length = 20.0;
    let mut long = p.clone();
    long.bogie.semi_wheelbase = 1.5;
    if geometry == Geometry::Profile {
        // On the flange from t = 0 (no run-in): the short track's profile lanes reach it so.
        long.integration.initial_lateral = 0.007;
        long.track.run_in = 0.0;
    }
    let mut bushed = p.clone();
    (bushed.dampers.series_kx, bushed.dampers.series_ky, bushed.dampers.series_kz) = (2e7, 5e6, 5e6);
    let (p, long, bushed) = (Arc::new(p), Arc::new(long), Arc::new(bushed));
    let scen = ["P1", "P2", "P3", "P4", "P5"];
    let mut v: Vec<Candidate> = (0..11usize)
        .map(|k| {
            let params = match (k % 3, k % 4) {
                (2, _) => long.clone(),
                (_, 3) => bushed.clone(),
                _ => p.clone(),
            };
            let mut c = Candidate::new(params, scen[k % 5]).unwrap();
            c.speed = c.scenario.speed * (0.5 + 0.05 * k as f64);
            c.dampers = [5e4 * (1.0 + (k % 10) as f64), 1e3 * (k as f64 * 37.0 % 11.0), 5e5 - 4e4 * (k % 10) as f64];
            c.seed = 1 + (k as u64 % 3);
            c
        })
        .collect();
    if geometry == Geometry::Paper {
        let mut no_flange = Params::defaults();
        no_flange.vehicle.model = bogieopt::params::Model::Bogie;
        no_flange.contact.geometry = geometry;
        no_flange.flange.stiffness = 0.0;
        no_flange.flange.damping = 0.0;
        no_flange.track.run_in = 100.0;
        no_flange.track.length = 20.0;
        v.insert(4, Candidate::new(Arc::new(no_flange), "P5").unwrap());
    }
    v
}

/// The bogie's own numbers (docs/model.md §10): each wheelset's Γw and Γs and every
/// body's largest |y| within `tol` (Γs also within `abs_safety` N), failures of the same
/// body and cause.
fn assert_bodies_close(what: &str, refs: &[Outcome], got: &[Outcome], tol: f64, abs_safety: f64) {
    for (i, (a, b)) in refs.iter().zip(got).enumerate() {
        // The failure's body and cause (its value and step may differ in the last digits).
        let cause = |o: &Outcome| o.status.label().replace(|c: char| c.is_ascii_digit() || c == '.', "");
        assert_eq!(cause(a), cause(b), "{what} lane {i}");
        if !a.status.is_ok() {
            continue;
        }
        let (x, y) = (a.bogie.as_ref().unwrap(), b.bogie.as_ref().expect("a bogie outcome"));
        let bodies = x.wheelsets.iter().chain([&x.frame]).zip(y.wheelsets.iter().chain([&y.frame]));
        for (k, (p, q)) in bodies.enumerate() {
            let (m, n) = (p.y.max, q.y.max);
            assert!(rel(m, n) < tol, "{what} lane {i} body {k} max |y|: {m} vs {n}");
            if let (Some(m), Some(n)) = (p.wear, q.wear) {
                assert!(rel(m, n) < tol, "{what} lane {i} wheelset {k} Γw: {m} vs {n}");
            }
            if let (Some(m), Some(n)) = (p.safety, q.safety) {
                assert!(rel(m, n) < tol || (m - n).abs() < abs_safety, "{what} lane {i} wheelset {k} Γs: {m} vs {n}");
            }
        }
    }
}

/// The bogie (issue 19) on the GPU in the paper, conicity and profile geometries: f32
/// within 1e-3 and f64 (where the adapter has it) within 1e-9 of the scalar reference,
/// the objectives, every body's numbers and the failing lane's message (its wheelset
/// named) alike.
#[test]
fn gpu_bogie_matches_the_reference() {
    if gpu_evaluator(Precision::F32).is_none() {
        return;
    }
    for geometry in [Geometry::Paper, Geometry::Conicity, Geometry::Profile] {
        let cands = bogie_batch(geometry);
        let reference = evaluate(&cands, Backend::Scalar, Some(2), None).unwrap();
        if geometry == Geometry::Paper {
            let failed: Vec<usize> =
                reference.iter().enumerate().filter(|(_, o)| !o.status.is_ok()).map(|(i, _)| i).collect();
            assert_eq!(failed, vec![4], "{geometry:?}");
            assert!(reference[4].status.label().contains("wheelset"), "{}", reference[4].status.label());
        }
        assert!(reference.iter().any(|o| o.wear_flange > 0.0), "{geometry:?}: some lane's flange does creep work");
        let mut precisions = vec![(Precision::F32, 1e-3, 1.0)];
        if has_f64() {
            precisions.push((Precision::F64, 1e-9, 0.0));
        }
        for (p, tol, abs_safety) in precisions {
            let mut ev = gpu_evaluator(p).unwrap();
            let got = ev.evaluate(&cands, None).unwrap();
            let what = format!("gpu {} bogie {geometry:?} vs scalar f64", p.name());
            assert_close(&what, &reference, &got, tol, abs_safety);
            assert_bodies_close(&what, &reference, &got, tol, abs_safety);
        }
    }
}

/// What a GPU run hands back is what a CPU run does (`GpuRunner::run`'s `RunBuffers`):
/// every state field of every lane at the end of the run, every body's final positions
/// and rates included, within 1e-9 of the scalar kernel's at f64 (1e-3 of each row's
/// largest value at f32), for the bogie batch (the Kahan compensations and the unfinished
/// ΣY blocks aside).
#[test]
fn gpu_run_buffers_hold_every_field_of_the_cpus() {
    use bogieopt::batch::build::{build_batch, TrackCache};
    use bogieopt::batch::{CpuKernel, Isa, RunBuffers};
    use bogieopt::layout::state as sf;
    let Some(ctx) = common::gpu_context() else { return };
    let cands = shortened(bogie_batch(Geometry::Conicity), 5.0, 10.0);
    let mut cache = TrackCache::new(1 << 28);
    let kernel = CpuKernel::new(Backend::Scalar, Isa::Baseline).unwrap();
    let cpu_batch = build_batch(&cands, 1, &mut cache).unwrap();
    let mut cpu = RunBuffers::new(&cpu_batch);
    for (c, mut buf) in cpu.chunks_mut(&cpu_batch).into_iter().enumerate() {
        (kernel.run)(&cpu_batch, c, &mut buf, 0, cpu_batch.n_end[c]);
    }
    let mut runner = gpu::GpuRunner::new(ctx.clone());
    let gpu_batch = build_batch(&cands, runner.mapping.lanes_per_group(), &mut cache).unwrap();
    assert_eq!(cpu_batch.order, gpu_batch.order, "the same lanes in the same order");
    let mut precisions = vec![(Precision::F32, 1e-3)];
    if ctx.has_f64 {
        precisions.push((Precision::F64, 1e-9));
    }
    for (p, tol) in precisions {
        let got = runner.run(&gpu_batch, p, None).unwrap();
        for k in 0..sf::FIELDS {
            // A Kahan sum's compensation is its rounding error: no two precisions share it.
            // A ΣY block sum at the end is a block the run never completes, which the CPU
            // keeps (its loop stops at the lane's end) and the device clears at the block's
            // end (it steps on to the batch's longest lane): no record reads either.
            let name = sf::NAMES[k];
            if name.ends_with("_c") || name.contains("_c_") || name.starts_with("sy_block") {
                continue;
            }
            let a: Vec<f64> = (0..cands.len()).map(|i| cpu.get(k, i)).collect();
            let b: Vec<f64> = (0..cands.len()).map(|i| got.get(k, i)).collect();
            let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let worst = a.iter().zip(&b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            assert!(worst <= tol * scale, "{} state field {k} ({name}): {worst:e} of {scale:e}", p.name());
        }
        // The leading wheelset's final position is not its initial one (it moved).
        assert!((0..cands.len()).any(|i| got.get(sf::Q + 1, i) != cpu_batch.initial[cpu_batch.padded + i]));
    }
}

/// A speed ramp (the critical-speed runs) on the GPU: the same lanes as the mixed batch,
/// each slowing at 1.5 m/s² after 10 m, within the tolerances of constant-speed lanes.
#[test]
fn gpu_speed_ramp_matches_the_reference() {
    let Some(ev) = gpu_evaluator(Precision::F32) else { return };
    let mut cands = mixed_batch();
    cands.remove(4);
    for c in &mut cands {
        let p = Arc::make_mut(&mut c.params);
        p.integration.speed_ramp = -1.5;
        p.integration.ramp_start = 10.0;
    }
    let reference = evaluate(&cands, Backend::Scalar, Some(2), None).unwrap();
    let constant = evaluate(&mixed_batch(), Backend::Scalar, Some(2), None).unwrap();
    assert!(reference[0].wear != constant[0].wear, "the ramp changes the run");
    assert_gpu_matches(ev, "ramp", &cands, &reference);
}

/// An outcome's numbers as bits, the bogie's per-body numbers included (Debug prints an
/// f64 as its shortest round trip: equal strings are equal bits).
fn all_bits(o: &Outcome) -> ([u64; 9], String) {
    (bits(o), format!("{:?}", o.bogie))
}

/// The wheelset model's mixed batch and the bogie's (paper geometry), on short tracks.
fn both_models() -> [Vec<Candidate>; 2] {
    [shortened(mixed_batch(), 5.0, 15.0), shortened(bogie_batch(Geometry::Paper), 5.0, 15.0)]
}

#[test]
fn a_candidate_gives_the_same_bits_whatever_its_batch_and_dispatch_size() {
    let Some(mut ev) = gpu_evaluator(Precision::F32) else { return };
    for cands in both_models() {
        let all = ev.evaluate(&cands, None).unwrap();
        for i in [0usize, 5, 11] {
            let alone = ev.evaluate(&cands[i..i + 1], None).unwrap();
            assert_eq!(all_bits(&alone[0]), all_bits(&all[i]), "candidate {i} alone");
        }
        let mut rev = cands.clone();
        rev.reverse();
        let back = ev.evaluate(&rev, None).unwrap();
        for (i, o) in back.iter().enumerate() {
            assert_eq!(all_bits(o), all_bits(&all[cands.len() - 1 - i]), "reversed position {i}");
        }
        // Resuming after every record block (K = record_every steps) changes nothing: the
        // bogie's frame, trailing wheelset and per-body sums round-trip through the state rows.
        ev.gpu_runner().unwrap().fixed_blocks = Some(1);
        let short = ev.evaluate(&cands[..3], None).unwrap();
        for i in 0..3 {
            assert_eq!(all_bits(&short[i]), all_bits(&all[i]), "K = 1 block, candidate {i}");
        }
        ev.gpu_runner().unwrap().fixed_blocks = None;
    }
}

#[test]
fn strip_parallel_mapping_gives_the_one_invocation_numbers() {
    // The workgroup mapping adds the same strip forces in the same order, so on one device
    // it reproduces the one-invocation mapping bit for bit, in either vehicle model, and
    // in the bogie's profile geometry (four contacts per wheelset, the flange's included).
    let Some(mut ev) = gpu_evaluator(Precision::F32) else { return };
    let profile = shortened(bogie_batch(Geometry::Profile), 5.0, 15.0);
    for cands in both_models().into_iter().chain([profile]) {
        let cands: Vec<Candidate> = cands.into_iter().take(6).collect();
        ev.gpu_runner().unwrap().mapping = Mapping::Lane;
        let lane = ev.evaluate(&cands, None).unwrap();
        ev.gpu_runner().unwrap().mapping = Mapping::Strips;
        let strips = ev.evaluate(&cands, None).unwrap();
        for (i, (a, b)) in lane.iter().zip(&strips).enumerate() {
            assert_eq!(a.status, b.status, "candidate {i}");
            assert_eq!(all_bits(a), all_bits(b), "candidate {i}: lane {a:?}\nstrips {b:?}");
        }
    }
}

#[test]
fn gpu_info_lists_adapters_or_says_what_to_install_with_status_2() {
    let bin = env!("CARGO_BIN_EXE_bogieopt");
    // The Vulkan loader reads its driver list from these variables: pointing them at a file
    // that does not exist hides every driver, as on a machine with none installed.
    let none = std::process::Command::new(bin)
        .arg("gpu-info")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&none.stderr);
    assert_eq!(none.status.code(), Some(2), "{err}");
    assert!(err.contains("no GPU adapter") && err.contains("mesa-vulkan-drivers"), "{err}");
    if gpu_evaluator(Precision::F32).is_none() {
        return;
    }
    let some = std::process::Command::new(bin).arg("gpu-info").output().unwrap();
    let out = String::from_utf8_lossy(&some.stdout);
    assert!(some.status.success(), "{}", String::from_utf8_lossy(&some.stderr));
    assert!(out.contains("adapter 0:") && out.contains("f64 shaders (SHADER_F64): "), "{out}");
}

/// `--backend gpu` on the command line: the same run as the f64 reference to the f32
/// accuracy (and to 1e-9 with `--precision f64` where the adapter has it); an adapter that
/// does not exist is a user error naming `--adapter`.
#[test]
fn simulate_with_backend_gpu_matches_the_reference() {
    if gpu_evaluator(Precision::F32).is_none() {
        return;
    }
    let bin = env!("CARGO_BIN_EXE_bogieopt");
    let run = |extra: &[&str]| -> serde_json::Value {
        let o = std::process::Command::new(bin)
            .args(["simulate", "--scenario", "P3", "--length", "30", "--run-in", "10", "--json"])
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{extra:?}: {}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    // Either vehicle model; the bogie's JSON carries each body's numbers too.
    for model in ["wheelset", "bogie"] {
        let reference = run(&["--backend", "scalar", "--model", model]);
        let mut cases = vec![(vec!["--backend", "gpu", "--model", model], 1e-3)];
        if has_f64() {
            cases.push((vec!["--backend", "gpu", "--precision", "f64", "--model", model], 1e-9));
        }
        for (args, tol) in cases {
            let got = run(&args);
            let mut keys = vec!["/wear", "/comfort", "/safety"];
            if model == "bogie" {
                keys.extend(["/wheelsets/0/wear", "/wheelsets/1/safety", "/frame/y/max"]);
            }
            for k in keys {
                let (a, b) = (got.pointer(k), reference.pointer(k));
                let (a, b) = (a.and_then(|v| v.as_f64()).expect(k), b.and_then(|v| v.as_f64()).expect(k));
                assert!(rel(a, b) < tol, "{args:?} {k}: {a} vs {b}");
            }
        }
    }
    let o = std::process::Command::new(bin)
        .args(["simulate", "--backend", "gpu", "--adapter", "no-such-adapter"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("--adapter") && e.contains("no-such-adapter"), "{e}");
}
