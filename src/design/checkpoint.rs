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
    Ok(())
}
