//! Checking a checkpoint before resuming it: it is read from a file a user may have edited,
//! so it is validated as strictly as the command line (see `cli::optimize_check` for the
//! settings) and everything it holds must agree with its own settings.

use super::procedure::{gamultiobj_settings, nsga2_settings, Algorithm, Checkpoint, OptState, CHECKPOINT_VERSION};
use crate::optim::{Gamultiobj, Nsga2};

/// Checks the parts of `ck` the settings do not cover: the format version, the scenario
/// list against `settings.scenarios`, and each saved optimiser state against the settings
/// (algorithm, seed, population). Errors name the checkpoint field and both values.
pub fn check_consistent(ck: &Checkpoint) -> Result<(), String> {
    if ck.version != CHECKPOINT_VERSION {
        return Err(format!(
            "version = {}: this program reads checkpoint version {CHECKPOINT_VERSION} only",
            ck.version
        ));
    }
    let names: Vec<&str> = ck.scenarios.iter().map(|s| s.name.as_str()).collect();
    let want: Vec<&str> = ck.settings.scenarios.iter().map(|s| s.as_str()).collect();
    if names != want {
        return Err(format!(
            "scenarios = [{}] but settings.scenarios = [{}]: they must name the same scenarios in the same order",
            names.join(", "),
            want.join(", ")
        ));
    }
    let s = &ck.settings;
    for (k, sp) in ck.scenarios.iter().enumerate() {
        let Some(cur) = &sp.current else { continue };
        let r = match (&cur.state, s.algorithm) {
            (OptState::Nsga2(st), Algorithm::Nsga2) => Nsga2::from_state(nsga2_settings(s), st.clone()).map(|_| ()),
            (OptState::Gamultiobj(st), Algorithm::Gamultiobj) => {
                Gamultiobj::from_state(gamultiobj_settings(s), st.clone()).map(|_| ())
            }
            (st, a) => {
                let held = match st {
                    OptState::Nsga2(_) => "Nsga2",
                    OptState::Gamultiobj(_) => "Gamultiobj",
                };
                return Err(format!(
                    "scenarios[{k}] ({}).current.state holds a {held} state but settings.algorithm = {a:?}",
                    sp.name
                ));
            }
        };
        r.map_err(|e| format!("scenarios[{k}] ({}).current: {e}", sp.name))?;
        if !(cur.speed.is_finite() && cur.speed > 0.0 && cur.speed <= 150.0) {
            return Err(format!(
                "scenarios[{k}] ({}).current.speed = {}: allowed 0 < speed <= 150 m/s",
                sp.name, cur.speed
            ));
        }
    }
    check_results(ck)
}

/// The results a checkpoint carries (each trial's front, best member, population and
/// history, each finished scenario's V*, d*, Γ and Γ_rel): speeds within (0, 150] m/s,
/// dampers three finite values within the parameters' bounds, objectives finite and >= 0,
/// and d*, Γ(d*) and Γ_rel as the trial at V* gives them, so that an edited checkpoint
/// cannot put them into `summary.json`, `front.csv`, `population.csv` or `history.csv`.
fn check_results(ck: &Checkpoint) -> Result<(), String> {
    let (lo, hi) = (ck.params.dampers.lower, ck.params.dampers.upper);
    let speed_ok = |v: f64| v.is_finite() && v > 0.0 && v <= 150.0;
    let dampers_ok = |d: &[f64]| d.len() == 3 && d.iter().all(|&c| c.is_finite() && c >= lo && c <= hi);
    let bad_dampers = |at: String, d: &[f64]| {
        let text = d.iter().map(|c| format!("{c:e}")).collect::<Vec<_>>().join(", ");
        format!("{at} = [{text}]: allowed three dampers within dampers.lower..dampers.upper = {lo:e}..{hi:e} N s/m")
    };
    for (k, sp) in ck.scenarios.iter().enumerate() {
        let at = |what: &str| format!("scenarios[{k}] ({}).{what}", sp.name);
        for (t, trial) in sp.trials.iter().enumerate() {
            if !speed_ok(trial.speed) {
                return Err(format!(
                    "{} = {}: allowed 0 < speed <= 150 m/s",
                    at(&format!("trials[{t}].speed")),
                    trial.speed
                ));
            }
            for (i, m) in trial.front.iter().chain(trial.best.iter()).enumerate() {
                if !dampers_ok(&m.dampers) {
                    return Err(bad_dampers(at(&format!("trials[{t}] member {i}.dampers")), &m.dampers));
                }
            }
            for (i, m) in trial.population.iter().enumerate() {
                if !dampers_ok(&m.x) {
                    return Err(bad_dampers(at(&format!("trials[{t}].population[{i}].x")), &m.x));
                }
            }
        }
        let Some(r) = &sp.result else { continue };
        for (what, v) in [("result.v_max", r.v_max), ("result.stable_at", r.stable_at)] {
            if let Some(v) = v {
                if !speed_ok(v) {
                    return Err(format!("{} = {v}: allowed 0 < speed <= 150 m/s", at(what)));
                }
            }
        }
        if let Some(d) = &r.d_star {
            if !dampers_ok(d) {
                return Err(bad_dampers(at("result.d_star"), d));
            }
        }
        check_result_agrees(r, sp, &at)?;
    }
    Ok(())
}

/// An objective value a run can have produced: finite and >= 0 (Γw, Γc, Γs are rms
/// values), or NaN where `may_fail` and the run failed.
fn objective_ok(v: f64, may_fail: bool) -> bool {
    (v.is_finite() && v >= 0.0) || (may_fail && v.is_nan())
}

/// The objectives of every front, best and population member and of the history, and a
/// finished scenario's d*, Γ(d*) and Γ_rel against the trial they came from, so that an
/// edited value cannot reach `summary.json`, `front.csv`, `population.csv` or
/// `history.csv`.
fn check_result_agrees(
    r: &super::procedure::ScenarioResult,
    sp: &super::procedure::ScenarioProgress,
    at: &dyn Fn(&str) -> String,
) -> Result<(), String> {
    let bad = |what: String, v: f64, allowed: &str| Err(format!("{what} = {v:e}: allowed {allowed}"));
    for (t, trial) in sp.trials.iter().enumerate() {
        for (i, m) in trial.front.iter().chain(trial.best.iter()).enumerate() {
            let failed = m.status != "ok";
            for (name, v) in [("wear", m.wear), ("comfort", m.comfort), ("safety", m.safety)] {
                if !objective_ok(v, failed) {
                    return bad(
                        at(&format!("trials[{t}] member {i}.{name}")),
                        v,
                        "a finite value >= 0 (NaN only for a failed run)",
                    );
                }
            }
        }
        for (i, m) in trial.population.iter().enumerate() {
            if m.failed.is_none() {
                if let Some(&v) = m.f.iter().find(|v| !objective_ok(**v, false)) {
                    return bad(at(&format!("trials[{t}].population[{i}].f")), v, "finite values >= 0");
                }
                if let Some(&v) = m.g.iter().find(|v| !v.is_finite()) {
                    return bad(at(&format!("trials[{t}].population[{i}].g")), v, "finite values");
                }
            }
        }
        for (i, h) in trial.history.iter().enumerate() {
            if let Some(w) = h.best_wear {
                if !objective_ok(w, false) {
                    return bad(at(&format!("trials[{t}].history[{i}].best_wear")), w, "a finite value >= 0");
                }
            }
            if !(h.hypervolume.is_finite() && h.hypervolume >= 0.0) {
                return bad(at(&format!("trials[{t}].history[{i}].hypervolume")), h.hypervolume, "a finite value >= 0");
            }
        }
    }
    for (what, o) in [("initial", r.initial), ("optimized", r.optimized)] {
        if let Some(o) = o {
            for (name, v) in [("wear", o.wear), ("comfort", o.comfort), ("safety", o.safety)] {
                // d0 may fail at V* (its Γ is then NaN); d* ran to the end.
                if !objective_ok(v, what == "initial") {
                    return bad(at(&format!("result.{what}.{name}")), v, "a finite value >= 0");
                }
            }
        }
    }
    // d* and Γ(d*) are the best member of the trial at V*; Γ_rel follows from Γ(d0), Γ(d*).
    let trial = sp.trials.iter().find(|t| Some(t.speed) == r.v_max);
    let best = trial.and_then(|t| t.best.as_ref());
    match (r.d_star, best) {
        (None, None) => {}
        (Some(d), Some(b)) if b.dampers == d => {
            if let Some(o) = r.optimized {
                if (o.wear, o.comfort, o.safety) != (b.wear, b.comfort, b.safety) {
                    return Err(format!(
                        "{} = ({}, {}, {}) but the best design of the trial at V* has ({}, {}, {}): they must be equal",
                        at("result.optimized"),
                        o.wear,
                        o.comfort,
                        o.safety,
                        b.wear,
                        b.comfort,
                        b.safety
                    ));
                }
            }
        }
        (d, b) => {
            let show = |d: Option<&[f64]>| d.map_or("none".to_string(), |d| format!("{d:?}"));
            return Err(format!(
                "{} = {} but the best design of the trial at result.v_max is {}: they must be the same",
                at("result.d_star"),
                show(d.as_ref().map(|d| &d[..])),
                show(b.map(|b| &b.dampers[..]))
            ));
        }
    }
    if let (Some(i), Some(o), Some(g)) = (r.initial, r.optimized, r.improvement_percent) {
        let rel = |a: f64, b: f64| (a - b) / a * 100.0;
        let want = [rel(i.wear, o.wear), rel(i.comfort, o.comfort), rel(i.safety, o.safety)];
        let got = [g.wear, g.comfort, g.safety];
        if want.iter().zip(&got).any(|(w, g)| w.to_bits() != g.to_bits() && !(w.is_nan() && g.is_nan())) {
            return Err(format!(
                "{} = {got:?} but (initial − optimized) / initial × 100 = {want:?}: they must be equal",
                at("result.improvement_percent")
            ));
        }
    }
    Ok(())
}
