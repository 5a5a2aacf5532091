//! Optimiser noise as a figure of its own (`optimize --seeds K`): the same optimisation
//! run with K optimiser seeds, and the spread of what it finds, so that a gain between two
//! designs can be read against what a different seed alone changes.
//!
//! The spread is over the seeds whose run found a feasible design. Γw(d*) of different
//! seeds is comparable only at one speed: where the seeds' V* differ, the spread says so
//! (`speeds`) and mixes the speed search's steps into it.

use super::procedure::ScenarioResult;
use crate::study::stats::distribution;
use serde::Serialize;

/// One seed's outcome for one scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeedOutcome {
    pub seed: u64,
    pub v_max: Option<f64>,
    pub d_star: Option<[f64; 3]>,
    /// Γw(d*) at V*, N.
    pub wear: Option<f64>,
    /// Γ_rel^W, %.
    pub wear_gain_percent: Option<f64>,
    /// A route's gain of switching over the passive route design, %.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub switching_gain_percent: Option<f64>,
}

/// Summary statistics of one quantity over the seeds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Spread {
    pub n: u64,
    pub mean: f64,
    /// Sample standard deviation over the seeds (divisor n − 1); NaN below two seeds.
    pub std: f64,
    pub min: f64,
    pub max: f64,
    /// std / |mean| × 100; NaN below two seeds.
    pub std_percent_of_mean: f64,
}

impl Spread {
    /// The spread of `x` (finite values only); None when none is.
    pub fn of(x: &[f64]) -> Option<Spread> {
        let x: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
        if x.is_empty() {
            return None;
        }
        let d = distribution(&x);
        let (n, mean, std) = (d.n, d.mean, d.std);
        let min = x.iter().copied().fold(f64::INFINITY, f64::min);
        let max = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Some(Spread { n, mean, std, min, max, std_percent_of_mean: 100.0 * std / mean.abs() })
    }
}

/// The spread of one scenario's optimisation over the seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScenarioSpread {
    pub scenario: String,
    pub seeds: Vec<SeedOutcome>,
    /// Seeds with a feasible d*.
    pub feasible: u64,
    /// The distinct V* the seeds found, m/s, ascending.
    pub speeds: Vec<f64>,
    /// Γw(d*), N.
    pub wear: Option<Spread>,
    /// Γ_rel^W, %.
    pub wear_gain_percent: Option<Spread>,
    /// Each damper of d*, N s/m.
    pub d_star: [Option<Spread>; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    pub switching_gain_percent: Option<Spread>,
}

/// The spread of every scenario: `runs[i]` is seed `seeds[i]`'s results (in any scenario
/// order) and its route's switching gain, if it has a route.
pub fn spread(seeds: &[u64], runs: &[(Vec<ScenarioResult>, Option<f64>)], route_entry: &str) -> Vec<ScenarioSpread> {
    let mut names: Vec<String> = Vec::new();
    for (results, _) in runs {
        for r in results {
            if !names.contains(&r.scenario) {
                names.push(r.scenario.clone());
            }
        }
    }
    names
        .into_iter()
        .map(|name| {
            let outcomes: Vec<SeedOutcome> = seeds
                .iter()
                .zip(runs)
                .filter_map(|(&seed, (results, switching))| {
                    let r = results.iter().find(|r| r.scenario == name)?;
                    let feasible = r.d_star.is_some();
                    Some(SeedOutcome {
                        seed,
                        v_max: r.v_max,
                        d_star: r.d_star,
                        wear: r.optimized.filter(|_| feasible).map(|o| o.wear),
                        wear_gain_percent: r.improvement_percent.filter(|_| feasible).map(|o| o.wear),
                        switching_gain_percent: if name == route_entry { *switching } else { None },
                    })
                })
                .collect();
            let ok: Vec<&SeedOutcome> = outcomes.iter().filter(|o| o.d_star.is_some()).collect();
            let mut speeds: Vec<f64> = ok.iter().filter_map(|o| o.v_max).collect();
            speeds.sort_by(f64::total_cmp);
            speeds.dedup();
            let of = |f: &dyn Fn(&SeedOutcome) -> Option<f64>| {
                Spread::of(&ok.iter().filter_map(|o| f(o)).collect::<Vec<_>>())
            };
            ScenarioSpread {
                scenario: name.clone(),
                feasible: ok.len() as u64,
                speeds,
                wear: of(&|o| o.wear),
                wear_gain_percent: of(&|o| o.wear_gain_percent),
                d_star: [0, 1, 2].map(|k| of(&|o: &SeedOutcome| o.d_star.map(|d| d[k]))),
                switching_gain_percent: of(&|o| o.switching_gain_percent),
                seeds: outcomes,
            }
        })
        .collect()
}

/// A table cell: `v` to `prec` decimals, `–` where there is none (or it is not finite).
pub fn fmt_opt(v: Option<f64>, prec: usize) -> String {
    v.filter(|x| x.is_finite()).map(|x| format!("{x:.prec$}")).unwrap_or_else(|| "–".into())
}

/// The seeds table (Markdown): one line per scenario and seed, then the spread.
pub fn markdown(spreads: &[ScenarioSpread]) -> String {
    let mut s = String::from(
        "| Case | seed | V* (m/s) | d* = (Cx, Cy, Cz) N·s/m | Γw(d*) (N) | Γ_rel^W % |\n|---|---|---|---|---|---|\n",
    );
    for sp in spreads {
        for o in &sp.seeds {
            let d = o
                .d_star
                .map(|d| format!("{:.3e}, {:.3e}, {:.3e}", d[0], d[1], d[2]))
                .unwrap_or_else(|| "none feasible".into());
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} |\n",
                sp.scenario,
                o.seed,
                fmt_opt(o.v_max, 1),
                d,
                fmt_opt(o.wear, 4),
                fmt_opt(o.wear_gain_percent, 2)
            ));
        }
    }
    s.push_str("\nSpread over the seeds with a feasible design (mean, sample sd, min – max):\n\n");
    s.push_str("| Case | feasible | V* (m/s) | Γw(d*) (N) | sd / mean | Γ_rel^W % | Cx | Cy | Cz |\n|---|---|---|---|---|---|---|---|---|\n");
    for sp in spreads {
        let w = |x: &Option<Spread>, prec: usize| {
            x.map(|x| {
                format!(
                    "{} ± {} ({} – {})",
                    fmt_opt(Some(x.mean), prec),
                    fmt_opt(Some(x.std), prec),
                    fmt_opt(Some(x.min), prec),
                    fmt_opt(Some(x.max), prec)
                )
            })
            .unwrap_or_else(|| "–".into())
        };
        let d = |k: usize| sp.d_star[k].map(|x| format!("{:.3e} – {:.3e}", x.min, x.max)).unwrap_or_else(|| "–".into());
        let speeds: Vec<String> = sp.speeds.iter().map(|v| format!("{v}")).collect();
        s.push_str(&format!(
            "| {} | {} of {} | {} | {} | {} % | {} | {} | {} | {} |\n",
            sp.scenario,
            sp.feasible,
            sp.seeds.len(),
            if speeds.is_empty() { "–".into() } else { speeds.join(", ") },
            w(&sp.wear, 4),
            fmt_opt(sp.wear.map(|x| x.std_percent_of_mean), 2),
            w(&sp.wear_gain_percent, 2),
            d(0),
            d(1),
            d(2)
        ));
        if let Some(g) = sp.switching_gain_percent {
            s.push_str(&format!(
                "\nRoute: switching gain over the passive route design {} ± {} % (min {} %, max {} %) over {} seeds.\n",
                fmt_opt(Some(g.mean), 3),
                fmt_opt(Some(g.std), 3),
                fmt_opt(Some(g.min), 3),
                fmt_opt(Some(g.max), 3),
                g.n
            ));
        }
    }
    if spreads.iter().any(|sp| sp.speeds.len() > 1) {
        s.push_str("\nWhere the seeds' V* differ, Γw(d*) mixes the speed search's steps into the spread.\n");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::procedure::Objectives;

    fn result(name: &str, v: f64, d: Option<[f64; 3]>, wear: f64, gain: f64) -> ScenarioResult {
        let o = |w: f64| Objectives { wear: w, comfort: 1.0, safety: 1000.0 };
        ScenarioResult {
            scenario: name.into(),
            v_max: Some(v),
            d_star: d,
            initial: Some(o(2.0)),
            optimized: Some(o(wear)),
            improvement_percent: Some(o(gain)),
            speeds_tried: vec![v],
            evaluations: 10,
            seconds: 1.0,
            optimiser_seconds_per_generation: 0.0,
            stable_at: None,
        }
    }

    /// The spread against a hand computation: Γw(d*) = 1.0, 1.2, 1.1 over three seeds has
    /// mean 1.1, sd sqrt(((−0.1)² + 0.1² + 0)/2) = 0.1, so 9.09 % of the mean; a seed
    /// without a feasible design is listed and left out of the spread.
    #[test]
    fn the_spread_over_seeds_is_the_hand_computed_one() {
        let d = |cy: f64| Some([5e5, cy, 1e5]);
        let runs = vec![
            (vec![result("P1", 60.0, d(1e4), 1.0, 50.0)], None),
            (vec![result("P1", 60.0, d(3e4), 1.2, 40.0)], None),
            (vec![result("P1", 60.0, None, f64::NAN, f64::NAN)], None),
            (vec![result("P1", 60.0, d(2e4), 1.1, 45.0)], None),
        ];
        let sp = spread(&[1, 2, 3, 4], &runs, "route");
        assert_eq!(sp.len(), 1);
        let s = &sp[0];
        assert_eq!((s.seeds.len(), s.feasible), (4, 3));
        assert_eq!(s.speeds, vec![60.0]);
        let w = s.wear.unwrap();
        assert!((w.mean - 1.1).abs() < 1e-12 && (w.std - 0.1).abs() < 1e-12, "{w:?}");
        assert!((w.std_percent_of_mean - 100.0 * 0.1 / 1.1).abs() < 1e-9);
        assert_eq!((w.min, w.max), (1.0, 1.2));
        let g = s.wear_gain_percent.unwrap();
        assert!((g.mean - 45.0).abs() < 1e-12 && (g.std - 5.0).abs() < 1e-12, "{g:?}");
        assert_eq!((s.d_star[1].unwrap().min, s.d_star[1].unwrap().max), (1e4, 3e4));
        assert!(s.switching_gain_percent.is_none());
        let md = markdown(&sp);
        assert!(md.contains("| P1 | 3 | 60.0 | none feasible | – | – |"), "{md}");
        assert!(md.contains("3 of 4"), "{md}");
    }
}
