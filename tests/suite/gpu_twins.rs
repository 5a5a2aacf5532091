//! Each WGSL kernel against its CPU twin on its own (issue 18): FASTSIM alone, the
//! right-hand side alone and one RK4 step, run through `kernels/twin.wgsl` on the test
//! process's device (lavapipe in CI) and compared with the `f32` lanes (the shader's twin:
//! the same operations in the same order) and, at f64, with the f64 reference.
//!
//! Why not bit for bit: naga emits no `NoContraction`, so a device's compiler may fuse a
//! multiply and an add (one rounding instead of two); where the operations are otherwise the
//! same, that leaves differences of a few ulps of the quantities involved. The f32 bound is
//! 16 f32 ulps (1.19e-7 each) of each quantity's largest value over the set. On lavapipe
//! (llvmpipe, LLVM 15) FASTSIM and the right-hand side agree bit for bit (0 ulp) and one
//! RK4 step within 0.1 ulp of the largest (measured 2026-12-17; 1.1 ulp in ẏ since the
//! twins carry flange friction and Maxwell states, and the bogie's bodies within 0.6 ulp,
//! measured 2026-12-24). At f64 the shader refines
//! `rsqrt` and `cbrt` to f64 rounding while the CPU's `rsqrt_f64` is within 4e-11: measured
//! up to 1.4e-11 of the largest force, bound 1e-10.
#![cfg(feature = "gpu")]

use bogieopt::batch::build::{build_batch, TrackCache};
use bogieopt::batch::gpu::{twin, GpuContext, Precision};
use bogieopt::batch::{Backend, CpuKernel, Isa, RunBuffers};
use bogieopt::contact::fastsim::{fastsim_outlined, CreepForces, Flexibility, Grid, TangentialProblem};
use bogieopt::contact::kalker::kalker_coefficients;
use bogieopt::dynamics::bogie::BogieState;
use bogieopt::dynamics::{rhs_f32, rhs_f64, ModelLanes, ModelScalars, State, TrackSample};
use bogieopt::layout::state as sf;
use bogieopt::params::{Bound, Geometry, Params};
use bogieopt::sim::{model_scalars, Candidate};
use std::sync::Arc;

use crate::common;

/// One f32 ulp at 1.
const ULP32: f64 = f32::EPSILON as f64;
/// The bounds of the module documentation, as fractions of a quantity's largest value.
const TOL32: f64 = 16.0 * ULP32;
const TOL64: f64 = 1e-10;

fn device() -> Option<GpuContext> {
    common::gpu_context()
}

/// Largest |a − b| over the set, as a fraction of the set's largest |a| (the quantity's
/// scale): a relative bound that a near-zero entry does not blow up.
fn scaled_error(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// 60 tangential problems: the paper's wheel–rail contact from adhesion to full sliding, in
/// every creepage direction, with spin, on three axis ratios and loads from 1 kN to 200 kN.
fn problems() -> Vec<TangentialProblem<f64>> {
    let mut v = Vec::new();
    for (k, &(ratio, load)) in [(0.6, 8e4), (1.0, 1e3), (1.8, 2e5)].iter().enumerate() {
        let a = 6e-3 * (load / 8e4f64).cbrt();
        let b = a / ratio;
        let c = kalker_coefficients(a, b, 0.28).expect("in range");
        let f = Flexibility::new(c.c11, c.c22, c.c23, 8.0e10, a / b);
        for j in 0..20 {
            let s = 10f64.powf(-5.0 + 0.2 * j as f64);
            let dir = j as f64 * 0.7 + k as f64;
            v.push(TangentialProblem {
                a,
                b,
                normal: load,
                xi: s * dir.cos(),
                eta: s * dir.sin(),
                spin: 20.0 * s * (dir * 1.3).sin(),
                mu: 0.3,
                l1: a * f.l1_per_a,
                l2: a * f.l2_per_a,
                l3: a * f.l3_per_a,
            });
        }
    }
    v
}

fn forces(v: &[CreepForces<f64>]) -> [Vec<f64>; 3] {
    [v.iter().map(|f| f.fx).collect(), v.iter().map(|f| f.fy).collect(), v.iter().map(|f| f.mz).collect()]
}

#[test]
fn fastsim_shader_matches_its_cpu_twins() {
    let Some(ctx) = device() else { return };
    let probs = problems();
    for bound in [Bound::Parabolic, Bound::Elliptic] {
        let grid = Grid::new(10, 10, bound);
        // f32: the twin rounds every input to f32 on entry (`Lane::splat`), as the upload does.
        let cpu: Vec<CreepForces<f64>> = probs
            .iter()
            .map(|p| {
                let q = TangentialProblem::<f32> {
                    a: p.a as f32,
                    b: p.b as f32,
                    normal: p.normal as f32,
                    xi: p.xi as f32,
                    eta: p.eta as f32,
                    spin: p.spin as f32,
                    mu: p.mu as f32,
                    l1: p.l1 as f32,
                    l2: p.l2 as f32,
                    l3: p.l3 as f32,
                };
                let f = fastsim_outlined(&grid, &q);
                CreepForces { fx: f.fx as f64, fy: f.fy as f64, mz: f.mz as f64 }
            })
            .collect();
        let gpu = twin::fastsim(&ctx, Precision::F32, &grid, &probs).unwrap();
        for (name, (a, b)) in ["Fx", "Fy", "Mz"].iter().zip(forces(&cpu).iter().zip(forces(&gpu).iter())) {
            let e = scaled_error(a, b);
            eprintln!("FASTSIM f32 {bound:?} {name}: {:.1} ulp of the largest", e / ULP32);
            assert!(e < TOL32, "FASTSIM f32 {bound:?} {name}: {e:e} of the largest value");
        }
        if ctx.has_f64 {
            let cpu: Vec<_> = probs.iter().map(|p| fastsim_outlined(&grid, p)).collect();
            let gpu = twin::fastsim(&ctx, Precision::F64, &grid, &probs).unwrap();
            for (name, (a, b)) in ["Fx", "Fy", "Mz"].iter().zip(forces(&cpu).iter().zip(forces(&gpu).iter())) {
                let e = scaled_error(a, b);
                eprintln!("FASTSIM f64 {bound:?} {name}: {e:.2e} of the largest");
                assert!(e < TOL64, "FASTSIM f64 {bound:?} {name}: {e:e}");
            }
        }
    }
}

/// Models of the five scenarios in both constant geometries, at a spread of speeds and
/// dampers (the paper's ModelScalars, as every backend gets them).
fn models() -> (Vec<Candidate>, Vec<ModelScalars>) {
    let mut p = Params::defaults();
    p.track.run_in = 0.0;
    p.track.length = 10.0;
    p.track.vertical = bogieopt::params::VerticalLevel::Name("ideal".into());
    p.track.lateral_amplitude = 0.0;
    let paper = Arc::new(p.clone());
    p.contact.geometry = Geometry::Conicity;
    let cone = Arc::new(p);
    // The second half with flange friction (issue 19), which the states on the flange use.
    let rubbing = |a: &Arc<Params>| {
        let mut q = (**a).clone();
        q.flange.mu = 0.15;
        // A 3 mm clearance puts the last three states (3.4–5.2 mm) on the flange.
        q.flange.gap = 3e-3;
        Arc::new(q)
    };
    let (paper_f, cone_f) = (rubbing(&paper), rubbing(&cone));
    let mut cands = Vec::new();
    for k in 0..10usize {
        let params = match (k % 2 == 0, k >= 5) {
            (true, false) => paper.clone(),
            (false, false) => cone.clone(),
            (true, true) => paper_f.clone(),
            (false, true) => cone_f.clone(),
        };
        // Every third lane with damper bushes (Maxwell states, issue 19).
        let params = if k % 3 == 0 {
            let mut q = (*params).clone();
            (q.dampers.series_kx, q.dampers.series_ky, q.dampers.series_kz) = (2e6, 2e6, 2e6);
            Arc::new(q)
        } else {
            params
        };
        let mut c = Candidate::new(params, ["P1", "P2", "P3", "P4", "P5"][k % 5]).unwrap();
        c.speed = c.scenario.speed * (0.7 + 0.05 * k as f64);
        c.dampers = [1e5 + 3e4 * k as f64, 1e3 + 4e3 * k as f64, 5e4];
        cands.push(c);
    }
    let ms = cands.iter().map(|c| model_scalars(c).unwrap()).collect();
    (cands, ms)
}

/// States around the static equilibrium: lateral shifts up to 8 mm (on the flange beyond
/// 7 mm), yaw, roll, bounce and rates, and nonzero track samples.
fn states_and_tracks(n: usize) -> (Vec<State<f64>>, Vec<TrackSample<f64>>) {
    let mut st = Vec::new();
    let mut tr = Vec::new();
    for i in 0..n {
        let s = i as f64 / n as f64;
        st.push(State {
            q: [1e-4 * s, 8e-3 * (s - 0.3), -2e-5 * s, 3e-3 * (0.5 - s), 1e-3 * s],
            v: [1e-3, 0.05 * (0.5 - s), 0.01 * s, 0.02 * s, -0.01],
            // Damper force sums (N; used where a lane has bushes, ignored where not).
            d: [300.0 * s, -150.0, 80.0 * s, 40.0, -25.0 * s],
        });
        tr.push(TrackSample { z: [1e-3 * s, -5e-4], dz: [1e-3, -2e-3 * s], y: 1e-3 * (0.5 - s), dy: 5e-4 });
    }
    (st, tr)
}

/// The state's 15 rows: q, v, then the damper states d.
fn state_rows(v: &[State<f64>]) -> Vec<Vec<f64>> {
    (0..15)
        .map(|c| {
            v.iter()
                .map(|s| match c {
                    0..5 => s.q[c],
                    5..10 => s.v[c - 5],
                    _ => s.d[c - 10],
                })
                .collect()
        })
        .collect()
}

fn to_f32_state(s: &State<f64>) -> State<f32> {
    State { q: s.q.map(|x| x as f32), v: s.v.map(|x| x as f32), d: s.d.map(|x| x as f32) }
}

#[test]
fn rhs_shader_matches_its_cpu_twins() {
    let Some(ctx) = device() else { return };
    let (cands, ms) = models();
    let grid = bogieopt::sim::grid(&cands[0].params);
    let (states, tracks) = states_and_tracks(ms.len());
    let names = ["ẍ", "ÿ", "z̈", "ψ̈", "φ̈"];
    // f32 twin: the derivative and the outputs, the inputs rounded to f32 on entry.
    let mut cpu_d = Vec::new();
    let mut cpu_sum_y = Vec::new();
    let mut rubbing = 0;
    for i in 0..ms.len() {
        let m = ModelLanes::<f32>::gather(std::slice::from_ref(&ms[i]));
        let t = &tracks[i];
        let tr =
            TrackSample::<f32> { z: t.z.map(|x| x as f32), dz: t.dz.map(|x| x as f32), y: t.y as f32, dy: t.dy as f32 };
        let (d, out) = rhs_f32(&m, &grid, None, &tr, &to_f32_state(&states[i]));
        cpu_d.push(State { q: d.q.map(|x| x as f64), v: d.v.map(|x| x as f64), d: d.d.map(|x| x as f64) });
        cpu_sum_y.push(out.sum_y as f64);
        rubbing += out.flange_wear.iter().filter(|w| **w > 0.0).count();
    }
    assert!(rubbing >= 2, "some states rub their flange (flange friction in the twins): {rubbing}");
    let gpu = twin::rhs(&ctx, Precision::F32, &grid, &ms, &tracks, &states).unwrap();
    let gpu_d: Vec<State<f64>> = gpu.iter().map(|o| o.d).collect();
    let (a, b) = (state_rows(&cpu_d), state_rows(&gpu_d));
    for c in 5..10 {
        let e = scaled_error(&a[c], &b[c]);
        eprintln!("rhs f32 {}: {:.1} ulp of the largest", names[c - 5], e / ULP32);
        assert!(e < TOL32, "rhs f32 {}: {e:e}", names[c - 5]);
    }
    // The damper states' rates (zero where a lane has rigid dampers, on both).
    for c in 10..15 {
        let e = scaled_error(&a[c], &b[c]);
        eprintln!("rhs f32 Ḋ{}: {:.1} ulp of the largest", c - 10, e / ULP32);
        assert!(e < TOL32, "rhs f32 Ḋ{}: {e:e}", c - 10);
    }
    assert!(a[10].iter().any(|x| *x != 0.0), "some lanes have Maxwell dampers");
    for c in 0..5 {
        assert_eq!(a[c], b[c], "rhs f32: q̇ is v, exactly");
    }
    let e = scaled_error(&cpu_sum_y, &gpu.iter().map(|o| o.sum_y).collect::<Vec<_>>());
    assert!(e < TOL32, "rhs f32 ΣY: {e:e}");
    if ctx.has_f64 {
        let cpu: Vec<State<f64>> = (0..ms.len())
            .map(|i| {
                let m = ModelLanes::<f64>::gather(std::slice::from_ref(&ms[i]));
                rhs_f64(&m, &grid, None, &tracks[i], &states[i]).0
            })
            .collect();
        let gpu = twin::rhs(&ctx, Precision::F64, &grid, &ms, &tracks, &states).unwrap();
        let (a, b) = (state_rows(&cpu), state_rows(&gpu.iter().map(|o| o.d).collect::<Vec<_>>()));
        for c in 5..15 {
            let e = scaled_error(&a[c], &b[c]);
            eprintln!("rhs f64 row {c}: {e:.2e} of the largest");
            assert!(e < TOL64, "rhs f64 row {c}: {e:e}");
        }
    }
}

/// One RK4 step of `cands` (each displaced 2–6 mm at t = 0 on ideal track: the track
/// samples are then exact zeros on both sides, the shader sampling the track in `real`,
/// the CPU in f64) on the f32 CPU twin (the scalar-f32 kernel's step loop) and on the
/// device: every body's state after the step, CPU then GPU.
fn one_rk4_step(ctx: &GpuContext, mut cands: Vec<Candidate>) -> (Vec<BogieState<f64>>, Vec<BogieState<f64>>) {
    for (k, c) in cands.iter_mut().enumerate() {
        let mut p = (*c.params).clone();
        p.integration.initial_lateral = 2e-3 + 4e-4 * k as f64;
        c.params = Arc::new(p);
    }
    let kernel = CpuKernel::new(Backend::ScalarF32, Isa::Baseline).unwrap();
    let batch = build_batch(&cands, 1, &mut TrackCache::new(1 << 28)).unwrap();
    let mut bufs = RunBuffers::new(&batch);
    for (c, mut buf) in bufs.chunks_mut(&batch).into_iter().enumerate() {
        (kernel.run)(&batch, c, &mut buf, 0, 1);
    }
    let wheelset = |i: usize, [q, v, d]: [usize; 3]| State {
        q: std::array::from_fn(|c| bufs.get(q + c, i)),
        v: std::array::from_fn(|c| bufs.get(v + c, i)),
        d: std::array::from_fn(|c| bufs.get(d + c, i)),
    };
    let cpu: Vec<BogieState<f64>> = (0..batch.len)
        .map(|i| {
            let mut b = BogieState::zero();
            b.wheelsets[0] = wheelset(i, [sf::Q, sf::V, sf::DAMPER]);
            if batch.bogie {
                b.wheelsets[1] = wheelset(i, [sf::Q_TRAIL, sf::V_TRAIL, sf::DAMPER_TRAIL]);
                b.frame_q = std::array::from_fn(|c| bufs.get(sf::FRAME_Q + c, i));
                b.frame_v = std::array::from_fn(|c| bufs.get(sf::FRAME_V + c, i));
            }
            b
        })
        .collect();
    (cpu, twin::rk4_step(ctx, Precision::F32, &batch).unwrap())
}

/// Each state row of a body against its scale over the set (a position's is mostly its
/// start: one step moves it by about a thousandth, so an ulp of the result is the bound
/// there).
fn assert_rows_within_tol32(what: &str, a: &[Vec<f64>], b: &[Vec<f64>]) {
    for c in 0..a.len() {
        let e = scaled_error(&a[c], &b[c]);
        eprintln!("rk4 f32 {what} row {c}: {:.1} ulp of the largest", e / ULP32);
        assert!(e < TOL32, "rk4 f32 {what} row {c}: {e:e} of the largest");
    }
}

#[test]
fn rk4_step_shader_matches_its_cpu_twin() {
    let Some(ctx) = device() else { return };
    let (cands, _) = models();
    let (cpu, gpu) = one_rk4_step(&ctx, cands);
    let lead = |v: &[BogieState<f64>]| v.iter().map(|b| b.wheelsets[0]).collect::<Vec<_>>();
    let (a, b) = (state_rows(&lead(&cpu)), state_rows(&lead(&gpu)));
    assert_rows_within_tol32("wheelset", &a, &b);
    assert!(a[10..].iter().flatten().any(|x| *x != 0.0), "the Maxwell lanes' damper states moved");
    assert!(gpu.iter().all(|v| v.frame_q.iter().chain(&v.frame_v).all(|x| *x == 0.0)), "no frame in this model");
}

/// The bogie (kernels/bogie.wgsl through rk4.wgsl's RK4 over the `Vehicle`): one step of
/// the twins' candidates in the bogie model (flange friction on, the rubbing half on the
/// flange, Maxwell bushes where the twins have them), every body's every state row within
/// the f32 bound of its CPU twin.
#[test]
fn bogie_rk4_step_shader_matches_its_cpu_twin() {
    let Some(ctx) = device() else { return };
    let (cands, _) = models();
    let cands: Vec<Candidate> = cands
        .into_iter()
        .map(|mut c| {
            Arc::make_mut(&mut c.params).vehicle.model = bogieopt::params::Model::Bogie;
            c
        })
        .collect();
    let (cpu, gpu) = one_rk4_step(&ctx, cands);
    for j in 0..2 {
        let body = |v: &[BogieState<f64>]| v.iter().map(|b| b.wheelsets[j]).collect::<Vec<_>>();
        let (a, b) = (state_rows(&body(&cpu)), state_rows(&body(&gpu)));
        assert_rows_within_tol32(&format!("wheelset {j}"), &a, &b);
        assert!(a[10..].iter().flatten().any(|x| *x != 0.0), "wheelset {j}: the Maxwell lanes' damper states moved");
    }
    let frame = |v: &[BogieState<f64>]| -> Vec<Vec<f64>> {
        (0..10).map(|c| v.iter().map(|b| if c < 5 { b.frame_q[c] } else { b.frame_v[c - 5] }).collect()).collect()
    };
    let (a, b) = (frame(&cpu), frame(&gpu));
    assert!(a[5..].iter().flatten().any(|x| *x != 0.0), "the frame moves in the step");
    assert_rows_within_tol32("frame", &a, &b);
}
