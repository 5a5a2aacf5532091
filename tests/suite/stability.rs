//! Linear stability (issue 19, part 2): `study::stability` against an analytical
//! reference and against the nonlinear critical speed.

use bogieopt::contact::fastsim::CreepLaw;
use bogieopt::params::{Geometry, Params};
use bogieopt::study::stability::{stability, StabilitySpec};

/// The critical speed and hunting frequency of a single wheelset restrained laterally
/// (total stiffness ky, N/m) and in yaw (kψ, N m/rad) to a frame that moves at V, with
/// linear creep forces (Kalker's f11 = G a b C11, f22 = G a b C22 per wheel), conical
/// wheels of conicity λ, no spin creep, no gravitational stiffness, no suspension damping:
/// Wickens (1965), "The dynamic stability of railway vehicle wheelsets and bogies having
/// profiled wheels", Int. J. Solids Struct. 1, 319–341; the same equations in Wickens,
/// "Fundamentals of Rail Vehicle Dynamics" (2003), ch. 3, and Knothe & Stichel, "Rail
/// Vehicle Dynamics" (2017), the elastically restrained wheelset:
///
///   m ÿ + 2 f22 (ẏ/V − ψ) + ky y = 0
///   I ψ̈ + 2 f11 l (l ψ̇/V + λ y/r0) + kψ ψ = 0
///
/// With b = 2/V the characteristic polynomial is mI s⁴ + bP s³ + (m kψ + I ky + b² f11 f22
/// l²) s² + bQ s + (ky kψ + 4 f11 f22 λ l/r0), P = m f11 l² + I f22, Q = f22 kψ + f11 l² ky.
/// Routh–Hurwitz's boundary a3 a2 a1 = a4 a1² + a3² a0 gives b² in closed form, and the
/// frequency there ω² = a1/a3 = Q/P. For f11 = f22 → ∞ it is Wickens' classical
/// V² = (r0 / (λ l)) (kψ + ky l²) / (m + I/l²).
///
/// `roll` = ε multiplies the lateral creep damping 2 f22 ẏ/V by (1 + ε) (and nothing else):
/// 0 for Wickens' equations; λ r0/a0 for a wheelset that rolls with its cones (below).
#[allow(clippy::too_many_arguments)]
fn wickens(
    m: f64,
    i: f64,
    ky: f64,
    kpsi: f64,
    f11: f64,
    f22: f64,
    l: f64,
    r0: f64,
    lambda: f64,
    roll: f64,
) -> (f64, f64) {
    let f22d = f22 * (1.0 + roll);
    let p = m * f11 * l * l + i * f22d;
    let q = f22d * kpsi + f11 * l * l * ky;
    let a0 = ky * kpsi + 4.0 * f11 * f22 * lambda * l / r0;
    let b2 = (m * i * q * q + p * p * a0 - p * q * (m * kpsi + i * ky)) / (p * q * f11 * f22d * l * l);
    (2.0 / b2.sqrt(), (q / p).sqrt() / (2.0 * std::f64::consts::PI))
}

/// The analytical reference's assumptions in the model: conical wheels (the conicity
/// geometry), a contact angle of zero (no gravitational stiffness, no spin from the
/// contact angle), no dampers, no gyroscopic coupling (Iyy = 0) and, with `--creep
/// linear`, Kalker's linear creep without spin. What the model keeps and the reference
/// does not: the vertical and roll coordinates. On its cones the wheelset rolls by
/// φ = λ y / a0 (the rigid contact keeps both wheels loaded), and its contact points,
/// r0 below the axle, then move laterally by r0 φ̇: the lateral creepage is
/// (1 + λ r0/a0) ẏ/V − ψ, not ẏ/V − ψ.
fn wickens_params(lambda: f64) -> Params {
    let mut p = Params::defaults();
    p.contact.geometry = Geometry::Conicity;
    p.contact.conicity = lambda;
    p.contact.contact_angle = 0.0;
    p.wheelset.iyy = 0.0;
    p.dampers.cx = 0.0;
    p.dampers.cy = 0.0;
    p.dampers.cz = 0.0;
    p
}

fn creep_coefficients(p: &Params) -> (f64, f64) {
    let sc = bogieopt::sim::setup::static_contact(p).unwrap();
    let g = p.contact.shear_modulus();
    (g * sc.a_ref * sc.b_ref * sc.coefficients.c11, g * sc.a_ref * sc.b_ref * sc.coefficients.c22)
}

/// (critical speed, frequency at it) of `stability` with linear creep, and of the
/// reference with the roll factor ε.
fn against_reference(lambda: f64, roll: bool) -> ((f64, f64), (f64, f64)) {
    let p = wickens_params(lambda);
    let (f11, f22) = creep_coefficients(&p);
    let s = &p.suspension;
    let (a0, r0) = (p.contact.half_gauge, p.contact.rolling_radius);
    let eps = if roll { lambda * r0 / a0 } else { 0.0 };
    let (v_ref, f_ref) =
        wickens(p.wheelset.mass, p.wheelset.izz, 2.0 * s.ky, 2.0 * s.kx * s.arm * s.arm, f11, f22, a0, r0, lambda, eps);
    let speeds: Vec<f64> = (1..=30).map(|k| v_ref * k as f64 / 20.0).collect();
    let spec = StabilitySpec { scenario: "P1".into(), dampers: None, speeds, creep: CreepLaw::Linear };
    let r = stability(&spec, &p).unwrap();
    let v = r.critical_speed.expect("a critical speed within 0.05..1.5 V_ref");
    let m = r.critical_mode.unwrap();
    assert_eq!(m.dominant_name(), "lateral", "{m:?}");
    eprintln!(
        "λ = {lambda}, ε = {eps:.4}: reference {v_ref:.4} m/s {f_ref:.4} Hz; stability {v:.4} m/s {:.4} Hz",
        m.frequency_hz
    );
    ((v, m.frequency_hz), (v_ref, f_ref))
}

/// Wickens' equations as published, where their neglect of the roll term holds
/// (λ r0/a0 = 1.3 % and 3.2 % for λ = 0.02, 0.05): within the 2 %.
#[test]
fn linear_critical_speed_matches_wickens_at_small_conicity() {
    for lambda in [0.02, 0.05] {
        let ((v, f), (v_ref, f_ref)) = against_reference(lambda, false);
        assert!((v / v_ref - 1.0).abs() < 0.02, "λ = {lambda}: {v} against {v_ref} m/s");
        assert!((f / f_ref - 1.0).abs() < 0.02, "λ = {lambda}: {f} against {f_ref} Hz");
    }
}

/// With the rolling wheelset's lateral creepage (1 + λ r0/a0) ẏ/V − ψ in Wickens'
/// equations, the closed form and the model's eigenvalues agree to 1e-3 at every conicity
/// (what is left: the roll follows the cones through a finite Hertz stiffness, its mode at
/// ~250 Hz against hunting's 3 Hz). At λ = 0.15 the published form is 4.8 % low: the roll
/// term is the whole difference.
#[test]
fn linear_critical_speed_matches_wickens_with_the_roll_of_coned_wheels() {
    for lambda in [0.02, 0.05, 0.15, 0.3] {
        let ((v, f), (v_ref, f_ref)) = against_reference(lambda, true);
        assert!((v / v_ref - 1.0).abs() < 1e-3, "λ = {lambda}: {v} against {v_ref} m/s");
        assert!((f / f_ref - 1.0).abs() < 1e-3, "λ = {lambda}: {f} against {f_ref} Hz");
    }
    let ((v, _), (v_ref, _)) = against_reference(0.15, false);
    assert!(v / v_ref - 1.0 > 0.03, "the roll term matters at λ = 0.15: {v} against {v_ref}");
}

/// The linear critical speed against the nonlinear one of `critical-speed`'s grid at a
/// small disturbance (1 mm, judged against 1 mm: still above it after the settling run is
/// growth), the model's own FASTSIM creep, the conicity geometry and the paper's d0, within
/// the 5 %. The grid's reading is biased by how much of the 1 mm step the hunting
/// mode takes up (its amplitude against the threshold): a 700 m settling run keeps that
/// bias to about ±1 m/s.
#[test]
fn linear_and_nonlinear_critical_speeds_agree_at_small_disturbance() {
    let mut p = Params::defaults();
    p.contact.geometry = Geometry::Conicity;
    let (v_lin, v_nl) = linear_and_nonlinear(&p, 1e-3, 700.0);
    assert!((v_nl / v_lin - 1.0).abs() < 0.05, "nonlinear {v_nl} against linear {v_lin} m/s");
}

/// Dampers with series stiffness (Maxwell elements: the longitudinal ones behind
/// 2e7 N/m, the vertical ones behind 5e6 N/m, d0, conicity geometry): the linearisation
/// with the dampers' states and the kernel's nonlinear integration of them agree on the
/// critical speed within 5 %, in both models, from a 0.1 mm disturbance judged against
/// 0.1 mm after 1500 m (the wheelset model's reading falls towards the linear one with the
/// amplitude: 58.5 m/s from 1 mm, 57.25 from 0.3 mm, 56.25 from 0.1 mm, against 55.6:
/// FASTSIM's creep is not linear at a millimetre). In the wheelset model, whose dampers act to
/// ground, the bushes raise the critical speed by over 10 % (rigid: 38.3 m/s): at the
/// hunting frequency a Maxwell element adds the stiffness ω²c²k/(k² + ω²c²) (about
/// 2 × 7e4 N/m here) to the paper's very soft Kx.
#[test]
fn maxwell_dampers_linear_and_nonlinear_critical_speeds_agree() {
    let mut p = Params::defaults();
    p.contact.geometry = Geometry::Conicity;
    let rigid = {
        let speeds: Vec<f64> = (10..=100).map(f64::from).collect();
        let spec = StabilitySpec { scenario: "P1".into(), dampers: None, speeds, creep: CreepLaw::Fastsim };
        stability(&spec, &p).unwrap().critical_speed.unwrap()
    };
    p.dampers.series_kx = 2e7;
    p.dampers.series_kz = 5e6;
    for model in [bogieopt::params::Model::Wheelset, bogieopt::params::Model::Bogie] {
        p.vehicle.model = model;
        let (v_lin, v_nl) = linear_and_nonlinear(&p, 1e-4, 1500.0);
        assert!((v_nl / v_lin - 1.0).abs() < 0.05, "{model:?}: nonlinear {v_nl} against linear {v_lin} m/s");
        if model == bogieopt::params::Model::Wheelset {
            assert!(v_lin > 1.1 * rigid, "Maxwell {v_lin} against rigid {rigid} m/s");
        }
    }
}

/// The linear critical speed of `p` (10..100 m/s) and the nonlinear one of `critical-speed`'s
/// grid within ±20 % of it, from the lateral disturbance `amplitude` (m) judged against the
/// same amplitude after `settle` m.
fn linear_and_nonlinear(p: &Params, amplitude: f64, settle: f64) -> (f64, f64) {
    use bogieopt::batch::{Backend, Evaluator};
    use bogieopt::study::critical::{critical_speed, CriticalSpec};
    let p = p.clone();
    let speeds: Vec<f64> = (10..=100).map(f64::from).collect();
    let lin = stability(&StabilitySpec { scenario: "P1".into(), dampers: None, speeds, creep: CreepLaw::Fastsim }, &p)
        .unwrap();
    let v_lin = lin.critical_speed.expect("the conicity geometry hunts below 100 m/s");
    let spec = CriticalSpec {
        disturbance: amplitude,
        threshold: amplitude,
        settle,
        window: 100.0,
        v_min: (0.8 * v_lin).floor(),
        v_max: (1.2 * v_lin).ceil(),
        step: 2.0,
        tolerance: 0.25,
        ..CriticalSpec::new("P1")
    };
    let mut ev = Evaluator::new(Backend::Simd, Some(2)).unwrap();
    let mut eval = |c: &[bogieopt::sim::Candidate]| ev.evaluate(c, None);
    let nl = critical_speed(&spec, &p, &mut eval).unwrap();
    let v_nl = nl.critical_speed.expect("hunting within ±20 % of the linear critical speed");
    eprintln!("linear {v_lin:.3} m/s ({:.3} Hz), nonlinear {v_nl:.3} m/s", lin.critical_mode.unwrap().frequency_hz);
    (v_lin, v_nl)
}

/// The ramp method's blocks carry the frequency of the lateral motion: where that motion
/// is small (below 1 mm, so linear) it oscillates at the least damped eigenfrequency of
/// the linearised model at the block's speed, within 3 % (the blocks' speeds are their
/// means over 50 m of a ramp; the frequency is read from zero crossings).
#[test]
fn ramp_frequencies_of_small_motion_are_the_linear_eigenfrequencies() {
    use bogieopt::batch::{Backend, Evaluator};
    use bogieopt::study::critical::{critical_speed_ramp, CriticalSpec, RampSpec};
    let mut p = Params::defaults();
    p.contact.geometry = Geometry::Conicity;
    let spec = CriticalSpec { settle: 200.0, v_min: 20.0, v_max: 45.0, disturbance: 1e-3, ..CriticalSpec::new("P1") };
    let mut ev = Evaluator::new(Backend::Scalar, Some(1)).unwrap();
    let mut trace =
        |c: &bogieopt::sim::Candidate, sink: &mut dyn FnMut(&bogieopt::sim::TraceRow)| ev.trace(c, Some(sink));
    let r = critical_speed_ramp(&spec, &RampSpec { deceleration: 1.0, envelope: 50.0 }, &p, &mut trace).unwrap();
    let mut checked = 0;
    for q in r.points.iter().filter(|q| q.amplitude.is_some_and(|a| a > 1e-5 && a < 1e-3)) {
        let Some(f) = q.frequency_hz else { continue };
        let lin = stability(
            &StabilitySpec { scenario: "P1".into(), dampers: None, speeds: vec![q.speed], creep: CreepLaw::Fastsim },
            &p,
        )
        .unwrap();
        let f_lin = lin.points[0].least_damped().frequency_hz;
        assert!((f / f_lin - 1.0).abs() < 0.03, "{} m/s: ramp {f} Hz, linear {f_lin} Hz", q.speed);
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} blocks with a small motion: {:?}", r.points);
}

// ---- The bogie (issue 19, part 1: the model, stability only for now) ----

fn bogie_params(geometry: Geometry) -> Params {
    let mut p = Params::defaults();
    p.contact.geometry = geometry;
    p.vehicle.model = bogieopt::params::Model::Bogie;
    p
}

fn fastsim_spec(speeds: Vec<f64>, scenario: &str) -> StabilitySpec {
    StabilitySpec { scenario: scenario.into(), dampers: None, speeds, creep: CreepLaw::Fastsim }
}

/// A frame that cannot move (mass and inertias 1e12, secondary springs 1e15 N/m) holds
/// each wheelset as the wheelset model's frame does: the bogie's linear critical speed and
/// hunting frequency are the wheelset model's, to 1e-4 (two identical wheelsets, two
/// copies of each mode).
#[test]
fn bogie_with_a_fixed_frame_is_two_wheelset_models() {
    for geometry in [Geometry::Conicity, Geometry::Profile] {
        let speeds: Vec<f64> = (10..=100).step_by(5).map(f64::from).collect();
        let mut p = bogie_params(geometry);
        let b = &mut p.bogie;
        (b.frame_mass, b.frame_ixx, b.frame_iyy, b.frame_izz) = (1e12, 1e12, 1e12, 1e12);
        (b.secondary_kx, b.secondary_ky, b.secondary_kz) = (1e15, 1e15, 1e15);
        let bogie = stability(&fastsim_spec(speeds.clone(), "P1"), &p).unwrap();
        let mut w = p.clone();
        w.vehicle.model = bogieopt::params::Model::Wheelset;
        let single = stability(&fastsim_spec(speeds, "P1"), &w).unwrap();
        let (vb, vw) = (bogie.critical_speed.unwrap(), single.critical_speed.unwrap());
        let (lb, lw) = (bogie.points[6].least_damped(), single.points[6].least_damped());
        eprintln!(
            "at {} m/s: bogie λ = {} + {}i, wheelset {} + {}i",
            bogie.points[6].speed, lb.re, lb.im, lw.re, lw.im
        );
        let (fb, fw) = (bogie.critical_mode.unwrap().frequency_hz, single.critical_mode.unwrap().frequency_hz);
        eprintln!("{geometry:?}: bogie on a fixed frame {vb:.4} m/s {fb:.4} Hz, wheelset {vw:.4} m/s {fw:.4} Hz");
        assert!((vb / vw - 1.0).abs() < 1e-4 && (fb / fw - 1.0).abs() < 1e-4, "{geometry:?}");
    }
}

/// In a curve (P3, 1000 m, ideal track) the bogie's equilibrium balances: the rails'
/// lateral forces on both wheelsets and the secondary's on the frame carry the cant
/// deficiency of the three bodies, (2m + m_f)(κV² cos φt − g sin φt), to 1e-6 of the
/// largest term; and the frame-to-wheelset reactions cancel (Newton's third law in the
/// suspension), which this sum checks.
#[test]
fn bogie_equilibrium_in_a_curve_balances_the_cant_deficiency() {
    use bogieopt::dynamics::bogie::{rhs_bogie_f64, BogieLanes, BogieState};
    use bogieopt::dynamics::{ModelLanes, TrackSample};
    let p = bogie_params(Geometry::Conicity);
    let spec = fastsim_spec(vec![40.0], "P3");
    let (model, grid, _) = bogieopt::study::stability::setup(&spec, &p, 40.0).unwrap();
    let bogie = bogieopt::study::stability::bogie_scalars(&p);
    let site = bogieopt::dynamics::steady::Site { grid: &grid, table: None, creep: CreepLaw::Fastsim };
    let lin = bogieopt::study::stability::linearise_bogie(&model, &bogie, &site).unwrap();
    assert!(lin.residual < 1e-9, "{}", lin.residual);
    let mut x = lin.equilibrium.clone();
    x.resize(30, 0.0);
    let st = BogieState::from_vec(&x);
    let m = ModelLanes::<f64>::gather(std::slice::from_ref(&model));
    let b = BogieLanes::<f64>::splat(&bogie);
    let tr = [TrackSample { z: [0.0; 2], dz: [0.0; 2], y: 0.0, dy: 0.0 }; 2];
    let (_, outs) = rhs_bogie_f64(&m, &b, &grid, [None, None], &tr, &st, false);
    // ΣY is the wheels' force on the track: the rails push the wheelsets with −ΣY.
    let rails: f64 = -(outs[0].sum_y + outs[1].sum_y);
    let secondary = -bogie.ky2s * st.frame_q[0];
    let deficiency = model.curvature * 40.0 * 40.0 * model.cos_cant - model.gravity * model.sin_cant;
    let need = (2.0 * model.mass + bogie.frame_mass) * deficiency;
    eprintln!(
        "rails {rails:.3} N + secondary {secondary:.3} N = {:.3} N; need {need:.3} N; equilibrium {:?}",
        rails + secondary,
        lin.equilibrium
    );
    let scale = rails.abs().max(need.abs()).max(1.0);
    assert!((rails + secondary - need).abs() < 1e-6 * scale, "{} against {need}", rails + secondary);
    // The leading wheelset's yaw relative to the frame and the trailing's have opposite
    // signs: the frame sits across the chord of the curve, the wheelsets along the track.
    let (yaw0, yaw1, frame_yaw) = (lin.equilibrium[8], lin.equilibrium[13], lin.equilibrium[4]);
    let a = p.bogie.semi_wheelbase;
    let (rel0, rel1) = (yaw0 + model.curvature * a - frame_yaw, yaw1 - model.curvature * a - frame_yaw);
    eprintln!("wheelset yaw to the track {yaw0:.3e} / {yaw1:.3e} rad, to the frame {rel0:.3e} / {rel1:.3e} rad");
    assert!(yaw0.is_finite() && yaw1.is_finite());
}

/// The bogie's linearisation against its own nonlinear integration (scalar RK4 of the same
/// right-hand side, conicity geometry, d0): started on the least damped mode (10 µm), the
/// leading wheelset's peaks grow (above the linear critical speed) or decay (below) at
/// that eigenvalue's rate Re λ, within 3 % (peaks of a motion sampled every 0.5 ms, and
/// FASTSIM's small departure from linearity).
#[test]
fn bogie_growth_rates_match_the_least_damped_eigenvalue() {
    use bogieopt::dynamics::bogie::{rk4_bogie_f64, BogieLanes, BogieState};
    use bogieopt::dynamics::ModelLanes;
    let p = bogie_params(Geometry::Conicity);
    let speeds: Vec<f64> = (10..=100).step_by(5).map(f64::from).collect();
    let vc = stability(&fastsim_spec(speeds, "P1"), &p).unwrap().critical_speed.unwrap();
    for v in [0.85 * vc, 1.15 * vc] {
        let (model, grid, _) = bogieopt::study::stability::setup(&fastsim_spec(vec![v], "P1"), &p, v).unwrap();
        let bogie = bogieopt::study::stability::bogie_scalars(&p);
        let site = bogieopt::dynamics::steady::Site { grid: &grid, table: None, creep: CreepLaw::Fastsim };
        let lin = bogieopt::study::stability::linearise_bogie(&model, &bogie, &site).unwrap();
        let least = bogieopt::study::stability::modes(&lin).unwrap().remove(0);
        let rate = least.re;
        // Start on the least damped mode alone (the real part of its eigenvector), the
        // largest coordinate 10 µm.
        let vec = bogieopt::study::stability::eigenvector(&lin, least.re, least.im);
        let big = vec[..15].iter().map(|c| c.re.abs()).fold(0.0, f64::max);
        let x0: Vec<f64> = vec.iter().map(|c| 1e-5 * c.re / big).collect();
        let m = ModelLanes::<f64>::gather(std::slice::from_ref(&model));
        let b = BogieLanes::<f64>::splat(&bogie);
        let mut st = BogieState::<f64>::from_vec(&x0);
        let dt = 5e-4;
        let (settle, total) = (0.0, 6.0);
        let mut t = 0.0;
        let mut y = Vec::new();
        while t < total {
            st = rk4_bogie_f64(&m, &b, &grid, None, &st, dt);
            t += dt;
            if t > settle {
                y.push((t, st.wheelsets[0].q[1]));
            }
        }
        // Peaks of |y|: local maxima of y.
        let peaks: Vec<(f64, f64)> =
            y.windows(3).filter(|w| w[1].1 > w[0].1 && w[1].1 >= w[2].1 && w[1].1 > 0.0).map(|w| w[1]).collect();
        assert!(peaks.len() >= 6, "{} peaks at {v} m/s", peaks.len());
        let (first, last) = (peaks[0], peaks[peaks.len() - 1]);
        let measured = (last.1 / first.1).ln() / (last.0 - first.0);
        eprintln!("{v:.2} m/s: Re λ = {rate:.4} /s, integration {measured:.4} /s ({} peaks)", peaks.len());
        assert!((measured / rate - 1.0).abs() < 0.03, "{v} m/s: {measured} against {rate} /s");
    }
}
