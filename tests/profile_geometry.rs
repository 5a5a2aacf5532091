//! The `profile` geometry in the kernel (issue 10): S1002 wheels on UIC60 1:40 rails through
//! the kernel's contact table. Checked against facts that do not come from the kernel:
//! the rigid geometry of the Manchester benchmark (issue 10's independent values), the
//! quasi-static lateral balance of a wheelset on coned contacts, and the other backends.

use bogieopt::batch::{evaluate, Backend};
use bogieopt::contact::fastsim::Grid;
use bogieopt::dynamics::profile::{q, slot};
use bogieopt::dynamics::{rhs, ModelLanes, ModelScalars, ProfileTable, State, TrackSample, PHI, Y, Z};
use bogieopt::params::{Geometry, Params};
use bogieopt::sim::{self, Candidate};
use std::sync::Arc;

mod common;
use common::bits;

fn profile_params() -> Params {
    let mut p = Params::defaults();
    p.contact.geometry = Geometry::Profile;
    p
}

fn model(p: &Params, speed: f64) -> (ModelScalars, Arc<ProfileTable>, Grid) {
    let mut c = Candidate::new(Arc::new(p.clone()), "P1").unwrap();
    c.speed = speed;
    let m = sim::model_scalars(&c).unwrap();
    (m, sim::setup::profile_table(p).unwrap(), sim::grid(p))
}

const IDEAL: TrackSample<f64> = TrackSample { z: [0.0; 2], dz: [0.0; 2], y: 0.0, dy: 0.0 };

fn accel(
    m: &ModelScalars,
    t: &ProfileTable,
    g: &Grid,
    st: &State<f64>,
) -> ([f64; 5], bogieopt::dynamics::Outputs<f64>) {
    let ml = ModelLanes::<f64>::gather(std::slice::from_ref(m));
    let (d, out) = rhs(&ml, g, Some(t), &IDEAL, st);
    (d.v, out)
}

/// The wheelset at lateral shift `u` with z and φ solved for vertical and roll balance
/// (Newton, finite-difference Jacobian), zero rates.
fn balanced(m: &ModelScalars, t: &ProfileTable, g: &Grid, u: f64) -> (State<f64>, [f64; 5]) {
    let mut st = State::<f64>::zero();
    st.q[Y] = u;
    st.q[Z] = t.at(bogieopt::dynamics::profile::Z0, u);
    st.q[PHI] = t.at(bogieopt::dynamics::profile::PHI0, u);
    for _ in 0..30 {
        let a = accel(m, t, g, &st).0;
        let r = [a[2], a[4]];
        if r[0].abs() < 1e-9 && r[1].abs() < 1e-9 {
            break;
        }
        let h = [1e-9, 1e-8];
        let mut jac = [[0.0; 2]; 2];
        for (j, (idx, hj)) in [(Z, h[0]), (PHI, h[1])].into_iter().enumerate() {
            let mut sp = st;
            sp.q[idx] += hj;
            let ap = accel(m, t, g, &sp).0;
            jac[0][j] = (ap[2] - a[2]) / hj;
            jac[1][j] = (ap[4] - a[4]) / hj;
        }
        let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
        st.q[Z] -= (jac[1][1] * r[0] - jac[0][1] * r[1]) / det;
        st.q[PHI] -= (jac[0][0] * r[1] - jac[1][0] * r[0]) / det;
    }
    let a = accel(m, t, g, &st).0;
    (st, a)
}

/// The centred wheelset: the kernel starts from the rigid benchmark point (issue 10's
/// independent rigid zero-yaw values: contact angle 0.0243 rad, contact point 753.25 mm
/// from the track centre; rolling radius near CONTACT's 459.93 mm), flange contact begins
/// between 5 and 7 mm of shift, and at rest on ideal track every acceleration vanishes
/// (z = 0 is the static equilibrium).
#[test]
fn centred_wheelset_sits_on_the_benchmark_point_in_static_equilibrium() {
    let p = profile_params();
    let (m, t, g) = model(&p, 30.0);
    let delta0 = m.sin_d0.atan2(m.cos_d0);
    assert!((delta0 - 0.0243).abs() < 5e-4, "contact angle {delta0}");
    assert!((m.a0 - 0.75325).abs() < 2e-4, "contact point {} m from the centre", m.a0);
    assert!((m.r0 - 0.45993).abs() < 2e-4, "rolling radius {}", m.r0);
    assert!(t.flange_start > 0.005 && t.flange_start < 0.007, "flange start {}", t.flange_start);
    assert!(t.climb > t.flange_start && t.climb <= 0.0121, "climb {}", t.climb);
    assert!(t.flange_angle > 1.0 && t.flange_angle < 1.3, "flange angle {}", t.flange_angle);
    let (a, out) = accel(&m, &t, &g, &State::zero());
    let n_static = p.static_axle_load() / (2.0 * m.cos_d0);
    // Lateral, yaw and roll vanish by symmetry. The normal forces carry the load exactly;
    // what is left vertically are the spin creep forces' vertical components,
    // 2 Fy sin δ0 with |Fy| ≤ μN, so |a_z| ≤ 2 μ N sin δ0 / m.
    assert!(a[Y].abs() < 1e-9 && a[3].abs() < 1e-9 && a[PHI].abs() < 1e-9, "{a:?}");
    let bound = 2.0 * p.contact.mu * n_static * m.sin_d0 / m.mass;
    assert!(a[Z].abs() <= bound, "{a:?} (bound {bound})");
    for i in 0..2 {
        assert!((out.normal[i] / n_static - 1.0).abs() < 1e-9, "wheel {i}: N {} vs {n_static}", out.normal[i]);
        assert_eq!(out.flange_force[i], 0.0);
    }
}

/// Gravitational stiffness: a wheelset shifted by u, held at vertical and roll balance
/// without friction, is pushed back by its normal forces alone, and the push is the
/// quasi-static coned-contact value −(W/2)(tan δ_L − tan δ_R) with the contact angles
/// of the rigid geometry table (host side, not the kernel's): within 5 % up to 2 mm, and
/// 8 % beyond, where the roll moment of the lateral force moves a few per cent of the
/// load from one wheel to the other (the formula takes equal loads).
#[test]
fn gravitational_stiffness_restores_with_the_rigid_contact_angles() {
    let p = profile_params();
    let (mut m, t, g) = model(&p, 30.0);
    m.mu = 1e-12;
    let pair = bogieopt::geometry::benchmark_pair();
    let gt = bogieopt::geometry::GeometryTable::build(&pair, 0.012, 1e-4, 0.0).unwrap();
    use bogieopt::geometry::table::{DELTA_LEFT, DELTA_RIGHT};
    let w = p.static_axle_load();
    for u in [0.001, 0.002, 0.004, -0.003] {
        let (st, a) = balanced(&m, &t, &g, u);
        assert!(a[Z].abs() < 1e-6 && a[PHI].abs() < 1e-6, "balance at {u}: {a:?}");
        // Lateral contact force: m a_y plus what the suspension takes (2 Ky y).
        let fy = m.mass * a[Y] + m.ky2 * st.q[Y];
        let (dl, dr) = (gt.interp(DELTA_LEFT, u), gt.interp(DELTA_RIGHT, u));
        let expected = -0.5 * w * (dl.tan() - dr.tan());
        assert!(fy * u.signum() < 0.0, "not restoring at {u}: {fy} N");
        let tol = if u.abs() <= 0.002 { 0.05 } else { 0.08 };
        assert!((fy / expected - 1.0).abs() < tol, "u {u}: {fy} N vs {expected} N");
    }
}

/// Beyond the flange start the flange contact of the profile carries the wheelset: at
/// 8 mm the left flange pushes it back with a lateral force of the order of the axle load
/// times tan of the flange angle, the right flange stays free; at 3 mm no flange touches.
#[test]
fn flange_contact_comes_from_the_profile() {
    let p = profile_params();
    let (mut m, t, g) = model(&p, 30.0);
    m.mu = 1e-12;
    let w = p.static_axle_load();
    let (_, a3) = balanced(&m, &t, &g, 0.003);
    let out3 = accel(&m, &t, &g, &balanced(&m, &t, &g, 0.003).0).1;
    assert!(a3[Z].abs() < 1e-6);
    assert_eq!(out3.flange_force, [0.0, 0.0]);
    let (st8, a8) = balanced(&m, &t, &g, 0.008);
    assert!(a8[Z].abs() < 1e-6 && a8[PHI].abs() < 1e-6, "{a8:?}");
    let out8 = accel(&m, &t, &g, &st8).1;
    assert!(out8.flange_force[0] < -0.2 * w, "left flange {} N (axle load {w} N)", out8.flange_force[0]);
    assert!(out8.flange_force[0] > -2.0 * w * t.flange_angle.tan());
    assert_eq!(out8.flange_force[1], 0.0);
    assert!(out8.flange_overlap[0] > 0.0 && out8.flange_overlap[1] < 0.0);
    // The tread and flange slots of the left wheel at 8 mm: the flange touches (gap 0).
    assert!(t.at(slot(0, 1, q::GAP), 0.008) < 1e-6);
}

/// The profile geometry through the evaluator: SIMD f64 equals the scalar reference bit
/// for bit, f32 within 1e-3, on short runs with irregularities at several speeds and
/// dampers; three start on the flange (8 mm initial shift), so the flange contact's
/// FASTSIM runs in some chunks and not in others.
#[test]
fn profile_geometry_backends_agree() {
    let cands = common::profile_batch();
    let scalar = evaluate(&cands, Backend::Scalar, Some(1), None).unwrap();
    let simd = evaluate(&cands, Backend::Simd, Some(2), None).unwrap();
    let f32s = evaluate(&cands, Backend::SimdF32, Some(2), None).unwrap();
    for (i, (a, b)) in scalar.iter().zip(&simd).enumerate() {
        assert!(a.status.is_ok(), "lane {i}: {}", a.status.label());
        assert_eq!(bits(a), bits(b), "lane {i}: scalar {a:?}\nsimd {b:?}");
    }
    for (i, (a, b)) in scalar.iter().zip(&f32s).enumerate() {
        for (x, y) in [(a.wear, b.wear), (a.comfort, b.comfort), (a.safety, b.safety)] {
            assert!((x - y).abs() <= 1e-3 * x.abs(), "lane {i}: f64 {x} vs f32 {y}");
        }
    }
    assert!(scalar.iter().any(|o| o.flange_contact_fraction > 0.0), "some lane reaches the flange");
}

/// A batch mixing the profile geometry with another is refused, naming the field.
#[test]
fn profile_and_paper_lanes_do_not_share_a_batch() {
    let a = Candidate::new(Arc::new(profile_params()), "P1").unwrap();
    let b = Candidate::new(Arc::new(Params::defaults()), "P1").unwrap();
    let e = evaluate(&[a, b], Backend::Simd, Some(1), None).unwrap_err().to_string();
    assert!(e.contains("contact.geometry"), "{e}");
}
