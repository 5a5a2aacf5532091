//! The bogie model in the batch kernels (issue 19, part 1): the step loop's integration
//! against an independent scalar RK4 of the same right-hand side, the fixed-frame limit
//! (each wheelset the wheelset model's; the trailing one a wheelbase behind), the
//! quasi-static curving of the integration against the Newton equilibrium, and backend
//! parity (SIMD f64 = scalar bit for bit, f32 within 1e-3).

use bogieopt::batch::{Backend, Evaluator};
use bogieopt::params::{Geometry, Model, Params, VerticalLevel};
use bogieopt::sim::Candidate;
use std::sync::Arc;

use crate::common::{assert_backends_agree, trace};

fn bogie(geometry: Geometry) -> Params {
    let mut p = Params::defaults();
    p.contact.geometry = geometry;
    p.vehicle.model = Model::Bogie;
    p
}

fn ideal(p: &mut Params) {
    p.track.vertical = VerticalLevel::Name("ideal".into());
    p.track.lateral_amplitude = 0.0;
}

/// The batch kernel's bogie (one loop over both wheelsets, the RK4 over the bodies the
/// model has) against `rk4_bogie_f64`, a separate RK4 over the state as one vector of the
/// same right-hand side: from the kernel's own initial state (2 mm lateral shift, ideal
/// tangent track at 30 m/s, d0), the two agree to 1e-10 m on every wheelset's and the
/// frame's lateral displacement over 1 s (2000 steps; rounding alone differs), in the
/// conicity and profile geometries, with rigid dampers and with Maxwell dampers (series
/// stiffness 2e7 / 5e6 / 5e6 N/m: their states too, to 1e-6 N).
#[test]
fn kernel_integration_is_the_reference_rk4_of_the_bogie() {
    use bogieopt::dynamics::bogie::{rk4_bogie_f64, BogieLanes, BogieState};
    use bogieopt::dynamics::ModelLanes;
    for (geometry, maxwell) in
        [(Geometry::Conicity, false), (Geometry::Profile, false), (Geometry::Conicity, true), (Geometry::Profile, true)]
    {
        let mut p = bogie(geometry);
        if maxwell {
            (p.dampers.series_kx, p.dampers.series_ky, p.dampers.series_kz) = (2e7, 5e6, 5e6);
        }
        ideal(&mut p);
        p.track.run_in = 0.0;
        p.track.length = 30.0;
        p.integration.initial_lateral = 0.002;
        p.integration.record_interval = p.integration.dt;
        let mut c = Candidate::new(Arc::new(p.clone()), "P1").unwrap();
        c.speed = 30.0;
        let (o, rows) = trace(&c);
        assert!(o.status.is_ok(), "{}", o.status.label());
        let start = &rows[0];
        let mut st = BogieState::<f64>::zero();
        st.wheelsets = [start.state, start.trailing];
        st.frame_q.copy_from_slice(&start.frame[..5]);
        st.frame_v.copy_from_slice(&start.frame[5..]);
        let model = bogieopt::sim::model_scalars(&c).unwrap();
        let m = ModelLanes::<f64>::gather(std::slice::from_ref(&model));
        let b = BogieLanes::<f64>::splat(&bogieopt::sim::setup::bogie_scalars(&p));
        let table = (geometry == Geometry::Profile).then(|| bogieopt::sim::setup::profile_table(&p).unwrap());
        let grid = bogieopt::sim::grid(&p);
        let mut worst: f64 = 0.0;
        let (mut worst_d, mut peak_d): (f64, f64) = (0.0, 0.0);
        for (k, row) in rows.iter().enumerate().take(2001) {
            if k > 0 {
                st = rk4_bogie_f64(&m, &b, &grid, table.as_deref(), &st, p.integration.dt);
            }
            assert!((row.t - k as f64 * p.integration.dt).abs() < 1e-12);
            for (a, b) in [
                (row.state.q[1], st.wheelsets[0].q[1]),
                (row.trailing.q[1], st.wheelsets[1].q[1]),
                (row.frame[0], st.frame_q[0]),
            ] {
                worst = worst.max((a - b).abs());
            }
            for i in 0..5 {
                worst_d = worst_d.max((row.state.d[i] - st.wheelsets[0].d[i]).abs());
                worst_d = worst_d.max((row.trailing.d[i] - st.wheelsets[1].d[i]).abs());
                peak_d = peak_d.max(row.state.d[i].abs());
            }
        }
        let amplitude = rows.iter().map(|r| r.state.q[1].abs()).fold(0.0, f64::max);
        eprintln!(
            "{geometry:?} (Maxwell {maxwell}): largest difference {worst:.3e} m over 1 s (amplitude {amplitude:.3e} m); damper states {worst_d:.3e} N of {peak_d:.3e} N"
        );
        assert!(amplitude > 1e-3 && worst < 1e-10, "{geometry:?}: {worst}");
        assert!(worst_d < 1e-6, "{geometry:?}: damper states differ by {worst_d} N");
        assert_eq!(peak_d > 1.0, maxwell, "the states act only with series stiffness ({peak_d} N)");
    }
}

/// A frame that cannot move (mass and inertias 1e12, secondary springs 1e15 N/m) on the
/// paper's irregular tangent track: the leading wheelset runs as the wheelset model does
/// (its Γw part and max |y| within 1e-6), the frame does not accelerate (Γc, taken on the
/// frame at the axle boxes, below 1e-6 of the wheelset model's, which is the wheelset's),
/// and the trailing wheelset, on the same track a wheelbase later, repeats the leading
/// one's lateral motion 2a/V later once the start has died out: over the last quarter of
/// 640 m (the two starts differ, and their difference decays by about half every 1.6 s),
/// within 1e-3 of the motion's range.
#[test]
fn fixed_frame_leading_wheelset_is_the_wheelset_model_and_the_trailing_one_follows() {
    let mut p = bogie(Geometry::Conicity);
    let b = &mut p.bogie;
    (b.frame_mass, b.frame_ixx, b.frame_iyy, b.frame_izz) = (1e12, 1e12, 1e12, 1e12);
    (b.secondary_kx, b.secondary_ky, b.secondary_kz) = (1e15, 1e15, 1e15);
    p.track.run_in = 40.0;
    p.track.length = 600.0;
    p.integration.record_interval = p.integration.dt;
    p.contact.conicity = 0.05;
    // Flange friction on in both models (the bogie's default; the wheelset model's is 0).
    p.flange.mu = p.bogie.flange_mu;
    let wheelbase = 2.0 * p.bogie.semi_wheelbase;
    let mut c = Candidate::new(Arc::new(p.clone()), "P1").unwrap();
    // 2a / V = 0.1 s: a whole number of steps.
    c.speed = wheelbase / 0.1;
    let (o, rows) = trace(&c);
    let mut w = p.clone();
    w.vehicle.model = Model::Wheelset;
    let single = Candidate { params: Arc::new(w), ..c.clone() };
    let s = Evaluator::new(Backend::Scalar, Some(1)).unwrap().evaluate(&[single], None).unwrap().remove(0);
    assert!(o.status.is_ok() && s.status.is_ok());
    let bodies = o.bogie.as_ref().expect("a bogie outcome");
    let lead = &bodies.wheelsets[0];
    eprintln!(
        "leading Γw {:.6} N, wheelset model {:.6} N; max |y| {:.6e} / {:.6e} m; Γc bogie {:.3e}, wheelset {:.3e} m/s²",
        lead.wear.unwrap(),
        s.wear,
        lead.y.max,
        s.max_lateral_displacement,
        o.comfort,
        s.comfort
    );
    assert!((lead.wear.unwrap() / s.wear - 1.0).abs() < 1e-6);
    assert!((lead.y.max / s.max_lateral_displacement - 1.0).abs() < 1e-6);
    assert!(o.comfort < 1e-6 * s.comfort, "{} against {}", o.comfort, s.comfort);
    // The trailing wheelset against the leading one 0.1 s (200 steps) earlier, over the
    // run's last quarter.
    let lag = (0.1 / p.integration.dt).round() as usize;
    let from = 3 * rows.len() / 4;
    let (mut worst, mut range): (f64, f64) = (0.0, 0.0);
    for k in from..rows.len() {
        worst = worst.max((rows[k].trailing.q[1] - rows[k - lag].state.q[1]).abs());
        range = range.max(rows[k].state.q[1].abs());
    }
    eprintln!("trailing vs leading 2a/V earlier: {worst:.3e} m of {range:.3e} m");
    assert!(range > 1e-4 && worst < 1e-3 * range, "{worst} of {range}");
}

/// Curving (P3, R = 1000 m, ideal track, conicity geometry, 15 m/s, d0): the integration
/// settles on the quasi-static equilibrium that Newton finds for the bogie's right-hand
/// side (`study::stability`): the window means of every body's y and yaw within 0.1 % (or
/// 1 nm / 1 nrad) of it (the 400 m run leaves a transient of about 1e-5 of it).
#[test]
fn curving_integration_settles_on_the_newton_equilibrium() {
    use bogieopt::contact::fastsim::CreepLaw;
    use bogieopt::study::stability::{bogie_scalars, linearise_bogie, setup, StabilitySpec};
    let mut p = bogie(Geometry::Conicity);
    ideal(&mut p);
    p.track.run_in = 300.0;
    p.track.length = 100.0;
    let v = 15.0;
    let mut c = Candidate::new(Arc::new(p.clone()), "P3").unwrap();
    c.speed = v;
    let o = Evaluator::new(Backend::Simd, Some(2)).unwrap().evaluate(&[c], None).unwrap().remove(0);
    assert!(o.status.is_ok(), "{}", o.status.label());
    let bodies = o.bogie.unwrap();
    let spec = StabilitySpec { scenario: "P3".into(), dampers: None, speeds: vec![v], creep: CreepLaw::Fastsim };
    let (model, grid, _) = setup(&spec, &p, v).unwrap();
    let site = bogieopt::dynamics::steady::Site { grid: &grid, table: None, creep: CreepLaw::Fastsim };
    let eq = linearise_bogie(&model, &bogie_scalars(&p), &site).unwrap().equilibrium;
    // Equilibrium order: frame [y, z, roll, pitch, yaw], wheelset 0 [x, y, z, ψ, φ], wheelset 1.
    let pairs = [
        ("leading y", bodies.wheelsets[0].y.mean, eq[6], 1e-9),
        ("leading yaw", bodies.wheelsets[0].yaw.mean, eq[8], 1e-9),
        ("trailing y", bodies.wheelsets[1].y.mean, eq[11], 1e-9),
        ("trailing yaw", bodies.wheelsets[1].yaw.mean, eq[13], 1e-9),
        ("frame y", bodies.frame.y.mean, eq[0], 1e-9),
        ("frame yaw", bodies.frame.yaw.mean, eq[4], 1e-9),
    ];
    for (name, run, newton, floor) in pairs {
        eprintln!("{name}: integration {run:.6e}, Newton {newton:.6e}");
        assert!((run - newton).abs() < (1e-3 * newton.abs()).max(floor), "{name}: {run} against {newton}");
    }
}

/// 10 bogie candidates (P1–P5, speeds, dampers, seeds, two wheelbases side by side in a
/// chunk; paper and profile geometries in two batches): SIMD f64 equals the scalar
/// reference (one lane at a time) bit for bit under every instruction
/// set, including each body's numbers; the f32 backends within 1e-3 on Γw, Γc and the
/// leading wheelset's Γw part (Γs within 1e-3 or 1 N).
#[test]
fn bogie_backends_agree() {
    for geometry in [Geometry::Paper, Geometry::Profile] {
        let mut p = bogie(geometry);
        p.track.run_in = 20.0;
        p.track.length = 40.0;
        let mut long = p.clone();
        long.bogie.semi_wheelbase = 1.5;
        let (p, long) = (Arc::new(p), Arc::new(long));
        let cands: Vec<Candidate> = (0..10usize)
            .map(|k| {
                // Every third candidate a longer wheelbase, in the same chunks as the others.
                let params = if k % 3 == 2 { long.clone() } else { p.clone() };
                let mut c = Candidate::new(params, ["P1", "P2", "P3", "P4", "P5"][k % 5]).unwrap();
                c.speed = [20.0, 30.0][k / 5];
                c.dampers = [1e5 + 4e4 * k as f64, 1e3 * (k as f64 * 7.0 % 5.0), 1e5];
                c.seed = 1 + k as u64 % 3;
                c
            })
            .collect();
        assert_backends_agree(&cands, &format!("{geometry:?}"));
    }
}
