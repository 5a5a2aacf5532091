//! Maximum admissible speed search (paper §2.3, SPEC §8), physics-free.
//!
//! The caller supplies `run_at(v)`, which runs a whole optimisation at speed `v` and
//! says whether a feasible design exists. Two strategies:
//! * [`SpeedSearchMode::Step`] — the paper's loop: start at `v_start`, lower by `dv`
//!   until a feasible design exists or `v_min` is passed. Speeds tried are exactly
//!   `v_start - k dv` (computed, not accumulated, so no drift).
//! * [`SpeedSearchMode::Bisect`] — assumes feasibility is monotone in speed: try
//!   `v_start`; if infeasible, bisect `[v_min, v_start]` until the bracket is narrower
//!   than `tolerance`; the answer is the highest speed whose run was feasible, so the
//!   answer is always backed by a run of its own (its outcome is the design to use).
//!   The one bracket end never run, `v_min`, is confirmed with a run when every
//!   midpoint failed. Costs about `log2((v_start - v_min) / tolerance) + 2` runs instead of up
//!   to `(v_start - v_min) / dv + 1`.

use super::OptimError;

/// What one optimisation at one speed found.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedTrial<T = ()> {
    /// Whether the optimisation found a feasible design.
    pub feasible: bool,
    /// Whatever the caller wants to keep from the run (e.g. the Pareto front).
    pub outcome: T,
}

/// One run of the search: the speed and what it found.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedRecord<T = ()> {
    pub speed: f64,
    pub trial: SpeedTrial<T>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpeedSearchMode {
    /// Lower by `dv` until feasible (the paper).
    Step,
    /// Bisect to `tolerance`, then confirm.
    Bisect { tolerance: f64 },
}

/// Search settings (speeds in the caller's unit, e.g. m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedSearch {
    pub v_start: f64,
    /// Step of [`SpeedSearchMode::Step`] (SPEC default 5 m/s).
    pub dv: f64,
    pub v_min: f64,
    pub mode: SpeedSearchMode,
}

/// Result of a search.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedSearchResult<T = ()> {
    /// The highest speed with a feasible run; `None` if no speed down to `v_min` was.
    pub max_admissible_speed: Option<f64>,
    /// Index into `trail` of the run that established it.
    pub best: Option<usize>,
    /// Every run, in the order made.
    pub trail: Vec<SpeedRecord<T>>,
}

impl<T> SpeedSearchResult<T> {
    /// The speeds tried, in order.
    pub fn speeds(&self) -> Vec<f64> {
        self.trail.iter().map(|r| r.speed).collect()
    }
    /// The run at the maximum admissible speed.
    pub fn best_record(&self) -> Option<&SpeedRecord<T>> {
        self.best.map(|i| &self.trail[i])
    }
}

/// Most speeds [`SpeedSearchMode::Step`] may try: a step below one ulp of the speed would
/// otherwise never move the search.
pub const MAX_STEP_TRIALS: usize = 10_000;

impl SpeedSearch {
    pub fn validate(&self) -> Result<(), OptimError> {
        for (field, value) in [("v_start", self.v_start), ("v_min", self.v_min)] {
            if !value.is_finite() {
                return Err(OptimError::OutOfRange { field, value, allowed: "a finite speed" });
            }
        }
        if self.v_min > self.v_start {
            return Err(OptimError::OutOfRange { field: "v_min", value: self.v_min, allowed: "<= v_start" });
        }
        if !(self.dv.is_finite() && self.dv > 0.0) {
            return Err(OptimError::OutOfRange { field: "dv", value: self.dv, allowed: "a finite number > 0" });
        }
        if self.mode == SpeedSearchMode::Step && !((self.v_start - self.v_min) / self.dv < MAX_STEP_TRIALS as f64) {
            return Err(OptimError::OutOfRange {
                field: "dv",
                value: self.dv,
                allowed: "a step giving at most 10000 speeds from v_start down to v_min",
            });
        }
        if let SpeedSearchMode::Bisect { tolerance } = self.mode {
            if !(tolerance.is_finite() && tolerance > 0.0) {
                return Err(OptimError::OutOfRange {
                    field: "tolerance",
                    value: tolerance,
                    allowed: "a finite number > 0",
                });
            }
        }
        Ok(())
    }
}

/// Runs the search; see the module documentation.
pub fn search_max_speed<T, F>(search: &SpeedSearch, mut run_at: F) -> Result<SpeedSearchResult<T>, OptimError>
where
    F: FnMut(f64) -> SpeedTrial<T>,
{
    search.validate()?;
    let mut trail: Vec<SpeedRecord<T>> = Vec::new();
    let mut run = |v: f64, trail: &mut Vec<SpeedRecord<T>>| -> bool {
        let trial = run_at(v);
        let ok = trial.feasible;
        trail.push(SpeedRecord { speed: v, trial });
        ok
    };
    let found = |trail: &Vec<SpeedRecord<T>>, i: usize| Some((trail[i].speed, i));
    let mut best: Option<(f64, usize)> = None;
    match search.mode {
        SpeedSearchMode::Step => {
            // Tolerate rounding so that e.g. 60 - 8 * 5 still reaches v_min = 20.
            let slack = 1e-9 * search.dv;
            let mut k = 0usize;
            loop {
                let v = search.v_start - k as f64 * search.dv;
                if v < search.v_min - slack || k >= MAX_STEP_TRIALS {
                    break;
                }
                // Never below the valid range, even by rounding.
                let v = v.max(search.v_min);
                if trail.last().is_some_and(|r| r.speed <= v) {
                    break; // the step no longer moves the speed (below one ulp)
                }
                if run(v, &mut trail) {
                    best = found(&trail, trail.len() - 1);
                    break;
                }
                k += 1;
            }
        }
        SpeedSearchMode::Bisect { tolerance } => {
            if run(search.v_start, &mut trail) {
                best = found(&trail, 0);
            } else {
                // Invariant: `hi` ran infeasible; `lo` ran feasible once `lo_run` is set,
                // before that it is v_min, not yet run.
                let (mut lo, mut hi) = (search.v_min, search.v_start);
                let mut lo_run: Option<usize> = None;
                while hi - lo > tolerance {
                    let mid = 0.5 * (lo + hi);
                    if run(mid, &mut trail) {
                        lo = mid;
                        lo_run = Some(trail.len() - 1);
                    } else {
                        hi = mid;
                    }
                }
                match lo_run {
                    Some(i) => best = found(&trail, i),
                    // Every midpoint failed: confirm v_min itself (unless it is v_start).
                    None if lo < hi && run(lo, &mut trail) => best = found(&trail, trail.len() - 1),
                    None => {}
                }
            }
        }
    }
    Ok(SpeedSearchResult { max_admissible_speed: best.map(|b| b.0), best: best.map(|b| b.1), trail })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_mode_follows_the_papers_grid() {
        let s = SpeedSearch { v_start: 60.0, dv: 5.0, v_min: 20.0, mode: SpeedSearchMode::Step };
        let r = search_max_speed(&s, |v| SpeedTrial { feasible: v <= 37.3, outcome: () }).unwrap();
        assert_eq!(r.speeds(), vec![60.0, 55.0, 50.0, 45.0, 40.0, 35.0]);
        assert_eq!(r.max_admissible_speed, Some(35.0));
        let r = search_max_speed(&s, |_| SpeedTrial { feasible: false, outcome: () }).unwrap();
        assert_eq!(r.max_admissible_speed, None);
        assert_eq!(r.trail.len(), 9);
    }

    #[test]
    fn step_mode_never_leaves_the_range_nor_stalls() {
        // 25 − 5 k reaches 0 at k = 5: with v_min = 1e-300 the last speed is v_min itself,
        // never 0 m/s.
        let s = SpeedSearch { v_start: 25.0, dv: 5.0, v_min: 1e-300, mode: SpeedSearchMode::Step };
        let r = search_max_speed(&s, |v| SpeedTrial { feasible: false, outcome: v }).unwrap();
        assert_eq!(r.speeds(), vec![25.0, 20.0, 15.0, 10.0, 5.0, 1e-300]);
        // A step below one ulp of the speed is refused, not looped on.
        let s = SpeedSearch { v_start: 25.0, dv: 1e-300, v_min: 5.0, mode: SpeedSearchMode::Step };
        assert!(search_max_speed(&s, |_| SpeedTrial { feasible: false, outcome: () }).is_err());
    }
}
