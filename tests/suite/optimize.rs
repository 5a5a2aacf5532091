//! The paper's procedure end to end on a short track: d* is feasible and no worse than
//! the initial guess, the speed search lowers V when nothing is feasible, and an
//! interrupted run resumes to exactly the result of an uninterrupted one.

use bogieopt::design::procedure::{run, Checkpoint};
use bogieopt::params::Params;

use crate::common::settings;

fn params() -> Params {
    let mut p = Params::defaults();
    p.track.run_in = 10.0;
    p.track.length = 30.0;
    p
}

#[test]
fn optimum_is_feasible_and_no_worse_than_the_initial_guess() {
    let mut ck = Checkpoint::new(settings(&["P5"]), params());
    run(&mut ck, |_| Ok(()), |_| {}).unwrap();
    let r = ck.scenarios[0].result.clone().unwrap();
    assert_eq!(r.v_max, Some(25.0), "the Table 3 speed is admissible (Γs far below Prud'homme)");
    let (i, o) = (r.initial.unwrap(), r.optimized.unwrap());
    // The initial guess is a member of the first population and NSGA-II is elitist.
    assert!(o.wear <= i.wear, "Γw(d*) {} > Γw(d0) {}", o.wear, i.wear);
    assert!(o.safety <= bogieopt::sim::safety_limit(&params()));
    let d = r.d_star.unwrap();
    assert!(d.iter().all(|v| (0.0..=5e5).contains(v)));
    assert_eq!(r.speeds_tried, vec![25.0]);
}

#[test]
fn speed_search_lowers_the_speed_until_feasible() {
    // On tangent track Γc grows with speed (0.87 m/s² at 40 m/s, 0.35 at 25 with d0): a
    // 0.3 m/s² limit forces the search down from 40 m/s in steps of 5.
    let mut s = settings(&["P5"]);
    s.scenarios = vec!["P1".into()];
    s.vmax = Some(40.0);
    s.comfort_max = Some(0.3);
    s.generations = 1;
    s.population = 4;
    let mut ck = Checkpoint::new(s, params());
    run(&mut ck, |_| Ok(()), |_| {}).unwrap();
    let r = ck.scenarios[0].result.clone().unwrap();
    assert!(r.speeds_tried.len() >= 2, "speeds {:?}", r.speeds_tried);
    for w in r.speeds_tried.windows(2) {
        assert!((w[0] - w[1] - 5.0).abs() < 1e-12, "steps of ΔV = 5 m/s: {:?}", r.speeds_tried);
    }
    if let Some(v) = r.v_max {
        assert_eq!(Some(&v), r.speeds_tried.last());
        assert!(r.optimized.unwrap().comfort <= 0.3);
    }
}

#[test]
fn resume_gives_the_uninterrupted_result() {
    let mut straight = Checkpoint::new(settings(&["P5"]), params());
    run(&mut straight, |_| Ok(()), |_| {}).unwrap();
    // Interrupt after the third checkpoint (mid-run), as a killed process would leave it.
    let mut saved: Option<String> = None;
    let mut count = 0;
    let mut ck = Checkpoint::new(settings(&["P5"]), params());
    let r = run(
        &mut ck,
        |c| {
            count += 1;
            saved = Some(serde_json::to_string(c)?);
            if count == 3 {
                anyhow::bail!("interrupted");
            }
            Ok(())
        },
        |_| {},
    );
    assert!(r.is_err());
    let mut resumed: Checkpoint = serde_json::from_str(&saved.unwrap()).unwrap();
    assert!(resumed.scenarios[0].current.is_some(), "interrupted mid-optimisation");
    run(&mut resumed, |_| Ok(()), |_| {}).unwrap();
    let a = straight.scenarios[0].result.clone().unwrap();
    let b = resumed.scenarios[0].result.clone().unwrap();
    assert_eq!(a.d_star, b.d_star);
    assert_eq!(a.optimized, b.optimized);
    assert_eq!(a.initial, b.initial);
    assert_eq!(straight.scenarios[0].trials[0].front, resumed.scenarios[0].trials[0].front);
}

/// EN 14363's instability criterion is a safety constraint beside Γs, with half of Γs's
/// limit (issue 10): an outcome whose rms ΣY exceeds half the Prud'homme limit is
/// infeasible even though its Γs is well inside the limit, so the optimiser's constrained
/// domination and the speed search, which read feasibility from these constraints, see it.
#[test]
fn instability_beyond_half_the_prudhomme_limit_is_infeasible() {
    use bogieopt::design::problem::Thresholds;
    use bogieopt::sim::{Outcome, Status};
    let limit = bogieopt::sim::safety_limit(&params());
    let t = Thresholds { wear_max: None, comfort_max: None, safety_max: limit };
    let mut o = Outcome {
        wear: 2.0,
        wear_flange: 0.0,
        comfort: 1.0,
        safety: 0.2 * limit,
        safety_limit: limit,
        status: Status::Ok,
        max_lateral_displacement: 0.004,
        flange_contact_fraction: 0.0,
        peak_flange_force: 0.0,
        instability_rms: 0.45 * limit,
        max_y_over_q: 0.2,
        nadal_limit: Some(1.85),
        steps: 1,
        bogie: None,
    };
    assert_eq!(t.constraints(&o).len(), t.count());
    assert!(t.satisfied(&o), "{:?}", t.constraints(&o));
    o.instability_rms = 0.55 * limit;
    assert!(!t.satisfied(&o), "{:?}", t.constraints(&o));
    let g = t.constraints(&o);
    assert!((g[1] - 0.1).abs() < 1e-12, "normalised violation 2 rms / limit - 1 = 0.1: {g:?}");
}

fn params_conicity() -> Params {
    let mut p = params();
    p.contact.geometry = bogieopt::params::Geometry::Conicity;
    p
}

/// The speed search respects stability (issue 19, part 4). The conicity geometry (λ = 0.15)
/// on P1 from 80 m/s (dampers to ground stabilise: with Cx high the wheelset model is
/// stable well past d0's nonlinear critical speed of about 39 m/s). With the check
/// (margin 1.1), every design the search keeps is stable at 1.1 V, judged independently
/// by `critical-speed`'s grid test at that one speed with the search's criterion (after
/// settling the motion no longer reaches the flange: threshold `flange.gap`); designs the
/// check rejected exist (the check acts); and the speed found is no higher than without
/// the check; a stricter threshold (0.5 mm) gives no higher a speed.
#[test]
fn speed_search_keeps_only_designs_stable_at_the_margin() {
    use bogieopt::batch::{Backend, Evaluator};
    use bogieopt::study::critical::{critical_speed, CriticalSpec};
    let p = params_conicity();
    let mut s = settings(&["P1"]);
    s.vmax = Some(80.0);
    s.dv = 10.0;
    s.population = 6;
    s.generations = 2;
    s.stability_margin = Some(1.1);
    let mut ck = Checkpoint::new(s.clone(), p.clone());
    run(&mut ck, |_| Ok(()), |_| {}).unwrap();
    let r = ck.scenarios[0].result.clone().unwrap();
    let trials = &ck.scenarios[0].trials;
    let rejected = trials.iter().flat_map(|t| &t.front).filter(|m| m.stable == Some(false)).count();
    eprintln!("V* = {:?}, d* = {:?}, speeds {:?}, {rejected} members rejected", r.v_max, r.d_star, r.speeds_tried);
    assert!(rejected > 0, "the check rejected nothing: {:?}", trials.iter().map(|t| &t.front).collect::<Vec<_>>());
    let (v, d) = (r.v_max.expect("a stable design at some speed"), r.d_star.unwrap());
    assert_eq!(r.stable_at, Some(1.1 * v));
    // The grid method's test at 1.1 V*: one constant-speed lane from the 5 mm disturbance.
    let spec = CriticalSpec {
        dampers: Some(d),
        v_min: 1.1 * v - 0.5,
        v_max: 1.1 * v,
        step: 0.5,
        threshold: p.flange.gap,
        ..CriticalSpec::new("P1")
    };
    let mut ev = Evaluator::new(Backend::Simd, Some(2)).unwrap();
    let c = critical_speed(&spec, &p, &mut |c: &[_]| ev.evaluate(c, None)).unwrap();
    let top = c.points.iter().find(|q| (q.speed - 1.1 * v).abs() < 1e-9).expect("1.1 V* evaluated");
    assert!(!top.hunting, "d* {d:?} hunts at {} m/s: {:?}", 1.1 * v, top);
    // Without the check the search stops at the same speed or a higher one.
    let mut ck0 =
        Checkpoint::new(bogieopt::design::procedure::OptimizeSettings { stability_margin: None, ..s.clone() }, p);
    run(&mut ck0, |_| Ok(()), |_| {}).unwrap();
    let v0 = ck0.scenarios[0].result.clone().unwrap().v_max.unwrap();
    eprintln!("without the check: V* = {v0}");
    assert!(v0 >= v);
    // A threshold inside the motion that the default's flange criterion lets settle (the
    // grid method's 0.5 mm) judges the same probes more strictly: no higher a speed.
    let strict = bogieopt::design::procedure::OptimizeSettings { stability_threshold: Some(5e-4), ..s };
    let mut ck1 = Checkpoint::new(strict, params_conicity());
    run(&mut ck1, |_| Ok(()), |_| {}).unwrap();
    let v1 = ck1.scenarios[0].result.clone().unwrap().v_max.unwrap();
    eprintln!("with a 0.5 mm threshold: V* = {v1}");
    assert!(v1 <= v);
}
