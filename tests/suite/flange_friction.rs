//! Flange friction in the paper and conicity geometries (issue 19; docs/model.md §4.5):
//! the friction law's two limits (Kalker's linear creep at small creepage, Coulomb's μ_f P
//! in sliding), the flange's creep work in steady curving (full sliding at the flange's
//! rolling-radius slip), its part of Γw, the models' defaults, validation and the GPU
//! refusal.

use crate::common::trace;
use bogieopt::batch::{Backend, Evaluator};
use bogieopt::contact::fastsim::{CreepForces, Grid, LinearCreep, Solver, TangentialProblem};
use bogieopt::dynamics::{flange_friction, ModelLanes};
use bogieopt::params::{Geometry, Model, Params, VerticalLevel};
use bogieopt::sim::setup::{flange_friction as flange_mu, model_scalars};
use bogieopt::sim::Candidate;
use std::sync::Arc;

fn params(model: Model) -> Params {
    let mut p = Params::defaults();
    p.vehicle.model = model;
    p
}

fn lanes(p: &Params, scenario: &str) -> ModelLanes<f64> {
    let c = Candidate::new(Arc::new(p.clone()), scenario).unwrap();
    ModelLanes::<f64>::gather(std::slice::from_ref(&model_scalars(&c).unwrap()))
}

/// The law's limits. At small creepage (u = |F_lin|/(μ_f P) = 1e-4) the force is Kalker's
/// linear one of the Hertz ellipse at that load: the same as the tread's linear creep
/// solver gives for an ellipse of the paper's a, b scaled by (P/N_ref)^(1/3), within
/// u/3 (the law's first correction). In sliding (u ≫ 3) |F| = μ_f P to rounding, opposed
/// to the slip, whatever its direction; the work is |F| |s|. |F| grows monotonically with
/// the creepage and reaches μ_f P at u = 3 (Vermeulen & Johnson's cubic meets its cap).
#[test]
fn flange_friction_is_linear_creep_at_small_slip_and_coulomb_in_sliding() {
    let p = params(Model::Bogie);
    let m = lanes(&p, "P3");
    let push = 20e3;
    let cap = m.flange_mu * push;
    assert_eq!(m.flange_mu, 0.15);
    // The tread's linear creep at the same load: a, b ∝ N^(1/3).
    let scale = (push / m.n_ref).cbrt();
    let (a, b) = (m.a_ref * scale, m.b_ref * scale);
    let prob = |xi: f64, eta: f64| TangentialProblem {
        a,
        b,
        normal: push,
        xi,
        eta,
        spin: 0.0,
        mu: m.flange_mu,
        l1: a * m.l1_per_a,
        l2: a * m.l2_per_a,
        l3: a * m.l3_per_a,
    };
    let linear = |xi: f64, eta: f64| {
        let mut out = [CreepForces { fx: 0.0, fy: 0.0, mz: 0.0 }];
        LinearCreep.fastsim_all(
            &Grid::new(4, 4, bogieopt::params::Bound::Parabolic),
            &[prob(xi, eta)],
            &[true],
            &mut out,
        );
        out[0]
    };
    let f11 = -linear(1.0, 0.0).fx;
    let f22 = -linear(0.0, 1.0).fy;
    assert!(f11 > 0.0 && f22 > 0.0);
    let xi_small = 1e-4 * cap / f11;
    let f = flange_friction(&m, push, xi_small, 0.0);
    eprintln!("f11 {f11:.4e} N, f22 {f22:.4e} N; small slip {xi_small:.3e}: fx {:.6e} N", f.fx);
    assert!((f.fx / (-f11 * xi_small) - 1.0).abs() < 1e-4, "{} against {}", f.fx, -f11 * xi_small);
    let f = flange_friction(&m, push, 0.0, xi_small * f11 / f22);
    assert!((f.fz / (-f11 * xi_small) - 1.0).abs() < 1e-4);
    // Sliding, in several directions.
    for (xi, zeta) in [(-0.036, 0.0), (0.02, 0.0), (-0.03, 0.01), (0.0, -0.05)] {
        let f = flange_friction(&m, push, xi, zeta);
        let mag = f.fx.hypot(f.fz);
        let slip = f64::hypot(xi, zeta);
        assert!((mag / cap - 1.0).abs() < 1e-12, "|F| {mag} against μP {cap}");
        // Opposed to the slip: F = −μP s/|s| (the creep coefficients differ a little, so
        // the direction holds to their ratio at this u; within 1 %).
        assert!((f.fx * xi + f.fz * zeta) / (mag * slip) < -0.99);
        assert!((f.wear / (cap * slip) - 1.0).abs() < 1e-2, "work {} against μP|s| {}", f.wear, cap * slip);
    }
    // Monotone in the creepage up to the cap, reached at u = 3.
    let mut last = 0.0;
    for k in 1..=400 {
        let xi = -(k as f64) * 0.01 * cap / f11;
        let mag = flange_friction(&m, push, xi, 0.0).fx.abs();
        assert!(mag >= last - 1e-9 * cap && mag <= cap * (1.0 + 1e-12), "at u = {}: {mag}", k as f64 * 0.01);
        last = mag;
    }
    let at3 = flange_friction(&m, push, -3.0 * cap / f11, 0.0).fx;
    assert!((at3 / cap - 1.0).abs() < 1e-12);
    // No load, no friction; no friction coefficient, no force.
    let f = flange_friction(&m, 0.0, -0.036, 0.0);
    assert_eq!((f.fx, f.fz, f.wear), (0.0, 0.0, 0.0));
}

fn ideal_curve(model: Model, mu: f64) -> Candidate {
    let mut p = params(model);
    p.track.vertical = VerticalLevel::Name("ideal".into());
    p.track.lateral_amplitude = 0.0;
    p.track.run_in = 100.0;
    p.track.length = 200.0;
    p.integration.record_interval = p.integration.dt;
    p.bogie.flange_mu = mu;
    p.flange.mu = mu;
    Candidate::new(Arc::new(p), "P3").unwrap()
}

/// Steady curving of the bogie (P3, R = 1000 m, ideal track, 40 m/s, d0): both wheelsets
/// press their outer (right) flange on the rail. There the flange point, at the rolling
/// radius r0 + Δr_f, slides back by V Δr_f/r0 (Δr_f/r0 = 0.037, far past the law's
/// u = 3), so its creep work is μ_f P |ξ − Δr_f/r0| with P the flange force: checked on
/// every step of the trace's last half to 1e-6. The leading wheelset's reported flange
/// part of Γw is the rms of that work over the window (within 1e-3: the trace samples
/// and the window's steps differ by the window's edges); Γw with friction exceeds Γw
/// without and its flange part, and without friction the flange part is exactly 0.
#[test]
fn flange_slides_at_mu_p_in_steady_curving_and_its_work_enters_gamma_w() {
    let c = ideal_curve(Model::Bogie, 0.15);
    let (o, rows) = trace(&c);
    assert!(o.status.is_ok(), "{:?}", o.status);
    let p = &c.params;
    let slip = p.flange.radius_offset / lanes(p, "P3").r0;
    let mut sq = 0.0;
    let half = rows.len() / 2;
    for r in &rows[half..] {
        for (out, name) in [(&r.out, "leading"), (&r.trailing_out, "trailing")] {
            let force = out.flange_force[1].abs();
            assert!(force > 1e3, "{name} outer flange at {} s: {force} N", r.t);
            assert_eq!(out.flange_force[0], 0.0, "the inner flange is off the rail");
            let expect = 0.15 * force * (out.xi[1] - slip).abs();
            assert!(
                (out.flange_wear[1] / expect - 1.0).abs() < 1e-6,
                "{name} at {}: {} vs {expect}",
                r.t,
                out.flange_wear[1]
            );
            assert_eq!(out.flange_wear[0], 0.0);
        }
        sq += 0.5 * r.out.flange_wear[1].powi(2);
    }
    let rms = (sq / (rows.len() - half) as f64).sqrt();
    let lead = &o.bogie.as_ref().unwrap().wheelsets[0];
    eprintln!(
        "Γw {:.3} N, flange part {:.3} N (leading {:.3}, trace {rms:.3}); leading yaw {:.3} mrad",
        o.wear,
        o.wear_flange,
        lead.wear_flange.unwrap(),
        lead.yaw.mean * 1e3
    );
    assert!((lead.wear_flange.unwrap() / rms - 1.0).abs() < 1e-3);
    let without = Evaluator::new(Backend::Scalar, Some(1)).unwrap().evaluate(&[ideal_curve(Model::Bogie, 0.0)], None);
    let without = without.unwrap().remove(0);
    assert_eq!(without.wear_flange, 0.0);
    // Both parts of a wheel's work are ≥ 0, so the flange's rms cannot exceed the whole's.
    assert!(o.wear > without.wear && o.wear >= o.wear_flange, "{} against {}", o.wear, without.wear);
}

/// The defaults: the wheelset model's flange is frictionless (the paper's study, whose
/// numbers the regression testbank holds bit for bit), the bogie's has the paper's μ, the
/// profile geometry never reads it (its flange contact has FASTSIM at contact.mu). A
/// wheelset model in the same curve touches the flange and reports a flange part of 0.
#[test]
fn defaults_leave_the_wheelset_model_frictionless() {
    let mut p = params(Model::Wheelset);
    assert_eq!(flange_mu(&p), 0.0);
    p.vehicle.model = Model::Bogie;
    assert_eq!(flange_mu(&p), 0.15);
    p.contact.geometry = Geometry::Profile;
    assert_eq!(flange_mu(&p), 0.0);
    let c = ideal_curve(Model::Wheelset, 0.0);
    let o = Evaluator::new(Backend::Simd, Some(1)).unwrap().evaluate(&[c], None).unwrap().remove(0);
    assert!(o.flange_contact_fraction > 0.9 && o.wear_flange == 0.0, "{o:?}");
}

/// Bad values name the field, the value and what is allowed.
#[test]
fn bad_flange_friction_names_the_field() {
    for (path, value) in
        [("flange.mu", "-0.1"), ("flange.mu", "1.5"), ("bogie.flange_mu", "nan"), ("flange.radius_offset", "0.2")]
    {
        let e = Params::defaults().with_overrides(&[(path.into(), value.into())]).unwrap_err().to_string();
        assert!(e.contains(path) && e.contains("value"), "{path} = {value}: {e}");
    }
}

// The wheelset model's flange friction on the GPU: `gpu::gpu_flange_friction_matches_the_reference`.
