//! The nonlinear critical speed (issue 10): with the real S1002/UIC60 profiles the paper's
//! soft primary suspension hunts above some speed; with the paper's constant geometry
//! (no rolling-radius difference) nothing can hunt (SPEC §13).

use bogieopt::batch::{Backend, Evaluator};
use bogieopt::params::{Geometry, Params};
use bogieopt::study::critical::{critical_speed, critical_speed_ramp, Critical, CriticalSpec, RampSpec};

fn search(geometry: Geometry) -> bogieopt::study::critical::Critical {
    let mut p = Params::defaults();
    p.contact.geometry = geometry;
    // A shorter settling run than the command's default keeps the test cheap; 300 m is
    // still 20 s at 15 m/s and tens of hunting wavelengths at every speed.
    let spec =
        CriticalSpec { settle: 300.0, window: 60.0, v_min: 15.0, step: 5.0, tolerance: 1.0, ..CriticalSpec::new("P1") };
    let mut ev = Evaluator::new(Backend::Simd, Some(2)).unwrap();
    let mut eval = |c: &[bogieopt::sim::Candidate]| ev.evaluate(c, None);
    critical_speed(&spec, &p, &mut eval).unwrap()
}

/// On the S1002/UIC60 profiles the lateral motion left after settling grows with speed
/// (the creep damping of the wheelset falls as 1/V while the profiles' rolling-radius
/// difference feeds it), so the search finds a speed at which it crosses the threshold
/// and brackets it to the tolerance. (No flange-to-flange limit cycle appears up to
/// 100 m/s with the paper's strongly damped primary suspension: results/profile/.)
#[test]
fn profile_geometry_loses_stability_as_speed_rises() {
    let r = search(Geometry::Profile);
    let (v, s) = (r.critical_speed.expect("unstable within 15..100 m/s"), r.stable_below.expect("stable at 15 m/s"));
    assert!(v > 15.0 && v < 100.0 && v - s <= 1.0, "bracket {s} .. {v}");
    let grid: Vec<_> = r.points.iter().filter(|q| (q.speed - 15.0) % 5.0 == 0.0).collect();
    assert_eq!(grid.len(), 18);
    for w in grid.windows(2) {
        assert!(w[1].max_lateral >= 0.99 * w[0].max_lateral, "{:?} then {:?}", w[0], w[1]);
    }
    eprintln!("critical speed {v} m/s, stable at {s} m/s");
}

/// The conicity geometry (λ = 0.15) hunts on tangent track from about 35–40 m/s (issue 10's
/// measurement on main: Γw rises from 1.3 N to 8.9 N at 60 m/s).
#[test]
fn conicity_geometry_hunts_between_30_and_50_m_s() {
    let r = search(Geometry::Conicity);
    let v = r.critical_speed.expect("hunting within 15..100 m/s");
    assert!(v > 30.0 && v < 50.0, "critical speed {v} m/s");
}

#[test]
fn paper_geometry_cannot_hunt() {
    let r = search(Geometry::Paper);
    assert_eq!(r.critical_speed, None, "{:?}", r.points);
    assert!(r.points.iter().all(|q| q.max_lateral < 5e-4));
}

/// GENSYS's method: scalar runs from the disturbed state at `v_max`, 300 m to settle, then
/// the speed falls to 25 m/s at `deceleration` and at a half and a quarter of it.
fn ramp(geometry: Geometry, v_max: f64, deceleration: f64) -> Critical {
    ramp_to(geometry, v_max, 25.0, deceleration)
}

fn ramp_to(geometry: Geometry, v_max: f64, v_min: f64, deceleration: f64) -> Critical {
    let mut p = Params::defaults();
    p.contact.geometry = geometry;
    let spec = CriticalSpec { settle: 300.0, v_min, v_max, ..CriticalSpec::new("P1") };
    let mut ev = Evaluator::new(Backend::Scalar, Some(1)).unwrap();
    let mut trace =
        |c: &bogieopt::sim::Candidate, sink: &mut dyn FnMut(&bogieopt::sim::TraceRow)| ev.trace(c, Some(sink));
    critical_speed_ramp(&spec, &RampSpec { deceleration, envelope: 50.0 }, &p, &mut trace).unwrap()
}

/// The conicity geometry (λ = 0.15) hunts from about 35–40 m/s (issue 10's measurement). A
/// single ramp reads a speed that lags the one at which the hunting dies (the motion takes
/// time to decay): the readings rise as the ramp slows, and their extrapolation to a ramp
/// of zero lies above the slowest reading and within 35–45 m/s. (The grid method's 300 m
/// settling run counts a slowly decaying motion as hunting, so it reads lower: both are
/// printed.)
#[test]
fn conicity_ramp_readings_converge_to_the_critical_speed() {
    let r = ramp(Geometry::Conicity, 50.0, 0.5);
    let v: Vec<f64> = r.ramp_readings.iter().map(|(_, v)| v.expect("hunting at 50 m/s")).collect();
    assert!(v[0] < v[1] && v[1] < v[2], "readings {v:?} rise as the ramp slows");
    let c = r.critical_speed.unwrap();
    assert!(c > v[2] && c > 35.0 && c < 45.0, "extrapolated {c} m/s from {v:?}");
    assert!(r.stable_below.is_some_and(|s| s < v[2]), "{:?}", r.stable_below);
    let grid = search(Geometry::Conicity).critical_speed.unwrap();
    eprintln!("conicity: ramp readings {v:?} m/s, extrapolated {c} m/s; grid {grid} m/s");
}

/// The paper geometry cannot hunt: the disturbance dies while the speed is still held at
/// v_max, so the ramp finds no critical speed and reports the start speed stable.
#[test]
fn paper_geometry_ramp_finds_no_hunting() {
    let r = ramp(Geometry::Paper, 60.0, 2.0);
    assert_eq!(r.critical_speed, None, "{:?}", r.points);
    assert!(r.stable_below.is_some_and(|s| s > 55.0), "{:?}", r.stable_below);
}

/// A ramp that ends while the wheelset still hunts has read the end of the ramp, not where
/// the hunting dies: the result says so (no stable speed, a critical speed at the ramp's
/// end) instead of extrapolating. Conicity geometry from 45 to 36 m/s at 2, 1, 0.5 m/s²:
/// the flange-to-flange cycle outlives the fast ramps.
#[test]
fn a_ramp_that_ends_hunting_is_not_extrapolated() {
    let r = ramp_to(Geometry::Conicity, 45.0, 36.0, 2.0);
    assert_eq!(r.stable_below, None, "{:?}", r.ramp_readings);
    let v = r.critical_speed.expect("hunting at 45 m/s");
    assert!(v < 37.0, "reads the ramp's end, 36 m/s: {v} ({:?})", r.ramp_readings);
}

/// A ramp whose disturbed run fails before the ramp begins (the bogie with d0 on the
/// profiles derails at once from a 5 mm shift at 60 m/s) has no reading: the command says
/// so naming --v-max, exit 2, instead of reporting --v-max as the critical speed.
#[test]
fn a_ramp_that_fails_before_it_begins_names_v_max() {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_bogieopt"))
        .args(["critical-speed", "--model", "bogie", "--v-max", "60", "--settle", "200", "--json"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("--v-max") && e.contains("before the ramp began") && e.contains("derailed"), "{e}");
}
