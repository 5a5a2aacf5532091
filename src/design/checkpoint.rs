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

/// The results a checkpoint carries (each trial's front and best member, each finished
/// scenario's V* and d*): speeds within (0, 150] m/s, dampers three finite values within
/// the parameters' bounds, so that an edited checkpoint cannot put them into
/// `summary.json` and `front.csv`.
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
    }
    Ok(())
}
