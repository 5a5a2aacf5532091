//! Objectives over an ensemble of runs per design: robust optimisation (the statistic of
//! Γw, Γc, Γs over K track realisations, `optimize --robust K --robust-stat`) and route-wide
//! optimisation (one passive design judged by the weighted wear over several scenarios,
//! `optimize --route P1:w1,P2:w2`).
//!
//! Both are an [`EvaluateCandidates`] wrapped around the one below it: each design the
//! optimiser asks for becomes (legs × realisations) candidates, evaluated in the same
//! batch, and comes back as one aggregated [`Outcome`]. The optimiser, the speed search and
//! the checkpoints see nothing else, so they need no change.
//!
//! Aggregation, per design:
//! - per leg, over its K realisations: Γw, Γc, Γs each by the statistic (mean, or the
//!   95th percentile by linear interpolation between order statistics); a design with any
//!   failed run is failed (its first failure is reported);
//! - over the legs: Γw = Σ w_i Γw_i / Σ w_i (the route's weighted wear), Γc and Γs the
//!   largest leg value, so that the thresholds hold on every leg; the diagnostics (lateral
//!   displacement, flange fraction and force) are the largest leg value too.
//!
//! Speeds: the candidate's speed is read as the speed of the first leg; every leg runs at
//! the same fraction of its own Table 3 speed (`leg speed = V × V_i / V_1`), so the speed
//! search of the route lowers all sections' speeds together.

use crate::batch::EvaluateCandidates;
use crate::params::Params;
use crate::sim::{Candidate, Outcome, SimError, Status};
use serde::{Deserialize, Serialize};

/// Statistic of the robust objectives over the K realisations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum RobustStat {
    Mean,
    P95,
}

impl RobustStat {
    pub fn name(self) -> &'static str {
        match self {
            RobustStat::Mean => "mean",
            RobustStat::P95 => "p95",
        }
    }

    /// The statistic of `v` (non-empty).
    pub fn of(self, v: &[f64]) -> f64 {
        match self {
            RobustStat::Mean => v.iter().sum::<f64>() / v.len() as f64,
            RobustStat::P95 => {
                let mut s = v.to_vec();
                s.sort_by(f64::total_cmp);
                let pos = 0.95 * (s.len() - 1) as f64;
                let (lo, frac) = (pos.floor() as usize, pos - pos.floor());
                let hi = (lo + 1).min(s.len() - 1);
                s[lo] + frac * (s[hi] - s[lo])
            }
        }
    }
}

/// Robust objectives: K realisations per design (indices r0 .. r0 + K of the design's seed).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Robust {
    pub realisations: usize,
    pub stat: RobustStat,
}

/// One section of a route: a scenario and its weight (share of the route, e.g. km).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RouteLeg {
    pub scenario: String,
    pub weight: f64,
}

/// The largest weight of a route leg: weights are relative (P1:3,P5:1), and a weight
/// beyond this would overflow the weighted wear (1e308 × Γw).
pub const MAX_ROUTE_WEIGHT: f64 = 1e6;

/// Parses `P1:3,P5:1` (weights > 0, finite, at most [`MAX_ROUTE_WEIGHT`]; a scenario at
/// most once). The names and their count ([`check_route`]) are checked by the caller
/// against the parameters, the names first.
pub fn parse_route(s: &str) -> Result<Vec<RouteLeg>, String> {
    let mut legs: Vec<RouteLeg> = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, w) =
            part.split_once(':').ok_or_else(|| format!("`{part}` is not SCENARIO:WEIGHT (e.g. --route P1:3,P5:1)"))?;
        let weight: f64 = w.trim().parse().map_err(|_| format!("weight `{w}` of {name} is not a number"))?;
        legs.push(RouteLeg { scenario: name.trim().to_string(), weight });
    }
    check_legs(&legs)?;
    Ok(legs)
}

/// Each leg's weight (finite, > 0, at most [`MAX_ROUTE_WEIGHT`]) and each scenario once.
fn check_legs(legs: &[RouteLeg]) -> Result<(), String> {
    for (k, l) in legs.iter().enumerate() {
        if !(l.weight > 0.0 && l.weight <= MAX_ROUTE_WEIGHT) {
            return Err(format!(
                "weight {} of {} is not allowed: weights are relative, > 0 and at most {MAX_ROUTE_WEIGHT:e}",
                if l.weight.abs() >= 1e6 { format!("{:e}", l.weight) } else { crate::params::fmt_num(l.weight) },
                l.scenario
            ));
        }
        if legs[..k].iter().any(|o| o.scenario == l.scenario) {
            return Err(format!("{} appears twice", l.scenario));
        }
    }
    Ok(())
}

/// What makes a route, from the command line or a checkpoint: at least two legs, each
/// scenario once, weights as [`parse_route`] takes them (the names are checked against
/// the parameters by the caller, before this).
pub fn check_route(legs: &[RouteLeg]) -> Result<(), String> {
    check_legs(legs)?;
    if legs.len() < 2 {
        let names: Vec<&str> = legs.iter().map(|l| l.scenario.as_str()).collect();
        return Err(format!(
            "the route names {} scenario(s) ({}): a route has at least two",
            legs.len(),
            names.join(", ")
        ));
    }
    Ok(())
}

/// One leg of a route as the ensemble runs it.
struct Leg {
    leg: RouteLeg,
    /// The leg's Table 3 speed over the first leg's, V_i / V_1.
    ratio: f64,
    /// The leg's candidate (its scenario's parameters), built once.
    template: Candidate,
}

/// An ensemble evaluator over `inner`; see the module documentation.
pub struct Ensemble<'a> {
    inner: &'a mut dyn EvaluateCandidates,
    robust: Option<Robust>,
    /// The route's legs, or none.
    legs: Vec<Leg>,
}

impl<'a> Ensemble<'a> {
    pub fn new(
        inner: &'a mut dyn EvaluateCandidates,
        robust: Option<Robust>,
        route: Option<&[RouteLeg]>,
        params: std::sync::Arc<Params>,
    ) -> Result<Ensemble<'a>, SimError> {
        let mut legs = Vec::new();
        if let Some(route) = route {
            let v1 = params.scenario(&route[0].scenario)?.speed;
            for l in route {
                let template = Candidate::new(params.clone(), &l.scenario)?;
                legs.push(Leg { leg: l.clone(), ratio: template.scenario.speed / v1, template });
            }
        }
        Ok(Ensemble { inner, robust, legs })
    }

    /// The speed of each leg when the route runs at `v` (the first leg's speed), m/s.
    pub fn leg_speeds(&self, v: f64) -> Vec<f64> {
        self.legs.iter().map(|l| v * l.ratio).collect()
    }

    /// Runs per design.
    fn runs(&self) -> usize {
        self.legs.len().max(1) * self.k()
    }
    fn k(&self) -> usize {
        self.robust.map_or(1, |r| r.realisations)
    }

    /// The candidates of design `c`: leg-major, realisation-minor.
    fn expand(&self, c: &Candidate, out: &mut Vec<Candidate>) {
        let k = self.k() as u64;
        if self.legs.is_empty() {
            out.extend((0..k).map(|r| Candidate { realisation: c.realisation + r, ..c.clone() }));
            return;
        }
        for l in &self.legs {
            let base = Candidate { dampers: c.dampers, speed: c.speed * l.ratio, seed: c.seed, ..l.template.clone() };
            out.extend((0..k).map(|r| Candidate { realisation: c.realisation + r, ..base.clone() }));
        }
    }

    /// Per design, the outcome of each leg (one leg without a route), each the statistic
    /// over its realisations.
    pub fn evaluate_legs(&mut self, cands: &[Candidate]) -> Result<Vec<Vec<Outcome>>, SimError> {
        let mut all = Vec::with_capacity(cands.len() * self.runs());
        for c in cands {
            self.expand(c, &mut all);
        }
        let outs = self.inner.evaluate_candidates(&all)?;
        let k = self.k();
        Ok(outs
            .chunks(self.runs())
            .map(|design| design.chunks(k).map(|r| self.over_realisations(r)).collect())
            .collect())
    }

    /// One outcome from the runs of one leg: the statistic over its realisations.
    fn over_realisations(&self, runs: &[Outcome]) -> Outcome {
        let stat = self.robust.map_or(RobustStat::Mean, |r| r.stat);
        let of = |f: fn(&Outcome) -> f64| stat.of(&runs.iter().map(f).collect::<Vec<_>>());
        aggregate(runs, [of(|o| o.wear), of(|o| o.wear_flange)], of(|o| o.comfort), of(|o| o.safety))
    }

    /// One outcome from the leg outcomes of one design: weighted wear, worst comfort and
    /// safety.
    fn over_legs(&self, legs: &[Outcome]) -> Outcome {
        if legs.len() == 1 {
            return legs[0].clone();
        }
        let wsum: f64 = self.legs.iter().map(|l| l.leg.weight).sum();
        let weighted =
            |f: fn(&Outcome) -> f64| legs.iter().zip(&self.legs).map(|(o, l)| l.leg.weight * f(o)).sum::<f64>() / wsum;
        let wear = [weighted(|o| o.wear), weighted(|o| o.wear_flange)];
        aggregate(legs, wear, max_of(legs, |o| o.comfort), max_of(legs, |o| o.safety))
    }
}

fn max_of(parts: &[Outcome], f: fn(&Outcome) -> f64) -> f64 {
    parts.iter().map(f).fold(f64::MIN, f64::max)
}

/// The outcome of a group of runs with the given objectives (`wear`: Γw and its flange
/// part, by the same statistic): the first failed run if any failed, else the objectives
/// with the worst diagnostics of the group and its total steps.
fn aggregate(parts: &[Outcome], wear: [f64; 2], comfort: f64, safety: f64) -> Outcome {
    if let Some(bad) = parts.iter().find(|o| !o.status.is_ok()) {
        return bad.clone();
    }
    Outcome {
        wear: wear[0],
        wear_flange: wear[1],
        comfort,
        safety,
        safety_limit: parts[0].safety_limit,
        status: Status::Ok,
        max_lateral_displacement: max_of(parts, |o| o.max_lateral_displacement),
        flange_contact_fraction: max_of(parts, |o| o.flange_contact_fraction),
        peak_flange_force: max_of(parts, |o| o.peak_flange_force),
        instability_rms: max_of(parts, |o| o.instability_rms),
        max_y_over_q: max_of(parts, |o| o.max_y_over_q),
        nadal_limit: parts[0].nadal_limit,
        steps: parts.iter().map(|o| o.steps).sum(),
        // Per-body parts of a group are not aggregated.
        bogie: None,
    }
}

impl EvaluateCandidates for Ensemble<'_> {
    fn evaluate_candidates(&mut self, cands: &[Candidate]) -> Result<Vec<Outcome>, SimError> {
        Ok(self.evaluate_legs(cands)?.iter().map(|legs| self.over_legs(legs)).collect())
    }

    fn evaluate_runs(&mut self, cands: &[Candidate]) -> Result<Vec<Outcome>, SimError> {
        self.inner.evaluate_runs(cands)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p95_interpolates_between_order_statistics() {
        // 21 values 0..20: the 95th percentile is at position 19 exactly.
        let v: Vec<f64> = (0..21).rev().map(|i| i as f64).collect();
        assert_eq!(RobustStat::P95.of(&v), 19.0);
        assert_eq!(RobustStat::Mean.of(&v), 10.0);
        // Two values: 0.95 of the way from the smaller to the larger.
        assert!((RobustStat::P95.of(&[1.0, 3.0]) - 2.9).abs() < 1e-15);
        assert_eq!(RobustStat::P95.of(&[7.0]), 7.0);
    }

    #[test]
    fn routes_parse_and_bad_ones_say_why() {
        let r = parse_route("P1:3, P5:1").unwrap();
        assert_eq!(
            r,
            vec![RouteLeg { scenario: "P1".into(), weight: 3.0 }, RouteLeg { scenario: "P5".into(), weight: 1.0 }]
        );
        let one = parse_route("P1:3").unwrap();
        assert!(check_route(&one).unwrap_err().contains("at least two"));
        for (bad, why) in [
            ("P1:1e308,P2:1e308", "at most 1e6"),
            ("P1:3,P1:2", "twice"),
            ("P1:0,P2:1", "> 0"),
            ("P1:x,P2:1", "not a number"),
            ("P1,P2:1", "SCENARIO:WEIGHT"),
            ("P1:nan,P2:1", "> 0"),
        ] {
            let e = parse_route(bad).unwrap_err();
            assert!(e.contains(why), "{bad}: {e}");
        }
    }
}

/// One design choice of a route comparison and the wear it gives on every leg.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RouteChoice {
    /// `d0`, `route d*` or `d* of P1` …
    pub name: String,
    pub dampers: [f64; 3],
    /// Γw on each leg (route order), N; NaN where the run failed.
    pub wear: Vec<f64>,
    /// Whether comfort and safety hold on each leg (and the run succeeded).
    pub feasible: Vec<bool>,
    /// Σ w_i Γw_i / Σ w_i, N.
    pub weighted_wear: f64,
}

/// The route-wide design beside switching between the legs' own optima.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RouteComparison {
    pub legs: Vec<RouteLeg>,
    /// Speed of each leg, m/s: the route's maximum admissible speed V* scaled by the leg's
    /// Table 3 speed ratio (all choices are compared at these speeds).
    pub speeds: Vec<f64>,
    pub choices: Vec<RouteChoice>,
    /// Switching: each leg run with its own d* (a semi-active damper), weighted wear, N.
    pub switched_weighted_wear: Option<f64>,
    /// (passive route d* − switched) / passive route d* × 100.
    pub switching_gain_percent: Option<f64>,
}

/// Evaluates `choices` (name, dampers) on every leg at `v_route` (the first leg's speed
/// at the route's V*), with `robust` objectives if given, through `eval`. `leg_optima[i]`
/// names the choice that is leg i's own optimum (for the switched wear), if it has one.
#[allow(clippy::too_many_arguments)]
pub fn compare_route(
    eval: &mut dyn EvaluateCandidates,
    params: std::sync::Arc<Params>,
    legs: &[RouteLeg],
    robust: Option<Robust>,
    seed: u64,
    v_route: f64,
    choices: &[(String, [f64; 3])],
    leg_optima: &[Option<usize>],
    thresholds: &super::problem::Thresholds,
) -> Result<RouteComparison, SimError> {
    // Each choice as a route design at the route's speed: the ensemble runs it on every leg
    // (at V × V_i/V_1), as the optimiser's evaluations did.
    let mut first = Candidate::new(params.clone(), &legs[0].scenario)?;
    first.speed = v_route;
    first.seed = seed;
    let cands: Vec<Candidate> = choices.iter().map(|(_, d)| Candidate { dampers: *d, ..first.clone() }).collect();
    let mut ensemble = Ensemble::new(eval, robust, Some(legs), params)?;
    let speeds = ensemble.leg_speeds(v_route);
    let outs = ensemble.evaluate_legs(&cands)?;
    let wsum: f64 = legs.iter().map(|l| l.weight).sum();
    let weighted = |w: &[f64]| legs.iter().zip(w).map(|(l, x)| l.weight * x).sum::<f64>() / wsum;
    let result: Vec<RouteChoice> = choices
        .iter()
        .zip(&outs)
        .map(|((name, d), per_leg)| {
            let wear: Vec<f64> = per_leg.iter().map(|o| if o.status.is_ok() { o.wear } else { f64::NAN }).collect();
            RouteChoice {
                name: name.clone(),
                dampers: *d,
                weighted_wear: weighted(&wear),
                feasible: per_leg.iter().map(|o| thresholds.satisfied(o)).collect(),
                wear,
            }
        })
        .collect();
    let switched: Option<Vec<f64>> = leg_optima.iter().enumerate().map(|(i, j)| j.map(|j| result[j].wear[i])).collect();
    let switched_weighted_wear = switched.map(|w| weighted(&w));
    let passive = result.iter().find(|c| c.name == "route d*").map(|c| c.weighted_wear);
    let switching_gain_percent = match (passive, switched_weighted_wear) {
        (Some(p), Some(s)) => Some((p - s) / p * 100.0),
        _ => None,
    };
    Ok(RouteComparison { legs: legs.to_vec(), speeds, choices: result, switched_weighted_wear, switching_gain_percent })
}

impl RouteComparison {
    /// The comparison as a Markdown table.
    pub fn markdown(&self) -> String {
        let mut s = String::from("| design | Cx, Cy, Cz (N s/m) |");
        for (l, v) in self.legs.iter().zip(&self.speeds) {
            s += &format!(" Γw {} at {:.1} m/s (w {}) |", l.scenario, v, l.weight);
        }
        s += " weighted Γw (N) |\n|---|---|";
        s += &"---|".repeat(self.legs.len() + 1);
        s += "\n";
        for c in &self.choices {
            s += &format!("| {} | {:.4e}, {:.4e}, {:.4e} |", c.name, c.dampers[0], c.dampers[1], c.dampers[2]);
            for (w, ok) in c.wear.iter().zip(&c.feasible) {
                s += &format!(" {w:.4}{} |", if *ok { "" } else { " (infeasible)" });
            }
            s += &format!(" {:.4} |\n", c.weighted_wear);
        }
        match (self.switched_weighted_wear, self.switching_gain_percent) {
            (Some(w), Some(g)) => {
                s += &format!(
                    "\nSwitching to each leg's own d* (a semi-active damper): weighted Γw {w:.4} N, \
                     {g:.2} % below the best single passive design (route d*).\n"
                )
            }
            _ => s += "\nSwitching: not every leg has a feasible optimum, so no switched wear.\n",
        }
        s += "\nAll designs are compared at the route's speeds (the route's V* scaled by each \
              leg's Table 3 speed ratio); a leg's own d* was optimised at that leg's own V*.\n";
        s
    }
}
