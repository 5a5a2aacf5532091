//! Monte Carlo over track irregularity realisations: one design (scenario, dampers, speed)
//! on realisations k = 0..N of one seed. Realisation k is exactly the `batch` row with that
//! `seed` and `realisation = k` (the track is a function of (seed, k) alone).

use super::record::{Header, Row};
use super::shard::Shard;
use super::stats::{self, Distribution, Proportion, RunningPoint};
use super::{stream, StudyError};

use crate::params::Params;
use crate::sim::{Candidate, Outcome, SimError};
use serde_json::{json, Value};
use std::sync::Arc;

/// The input columns of a Monte Carlo row (`batch` names).
pub const COLUMNS: [&str; 7] = ["scenario", "cx", "cy", "cz", "speed", "seed", "realisation"];

#[derive(Clone, Debug, PartialEq)]
pub struct MonteCarloSpec {
    pub scenario: String,
    /// (Cx, Cy, Cz), N s/m; None = the parameter file's d0.
    pub dampers: Option<[f64; 3]>,
    /// m/s; None = the scenario's speed.
    pub speed: Option<f64>,
    /// None = the parameter file's track.seed.
    pub seed: Option<u64>,
    pub realisations: u64,
}

/// A validated Monte Carlo study.
pub struct MonteCarloStudy {
    template: Candidate,
    pub realisations: u64,
    /// The backend label ([`crate::batch::Backend::label`]) the header records.
    pub engine: String,
    header: Header,
}

impl MonteCarloStudy {
    pub fn new(spec: &MonteCarloSpec, base: Params, engine: &str) -> Result<MonteCarloStudy, StudyError> {
        if spec.realisations == 0 || spec.realisations >= 1 << 61 {
            return Err(StudyError::Invalid {
                flag: "--realisations".into(),
                value: spec.realisations.to_string(),
                allowed: "a whole number 1 <= N < 2^61".into(),
            });
        }
        let hash = super::params_hash(&base);
        let mut c = Candidate::new(Arc::new(base), &spec.scenario)?;
        if let Some(d) = spec.dampers {
            c.dampers = d;
        }
        if let Some(v) = spec.speed {
            c.speed = v;
        }
        if let Some(s) = spec.seed {
            c.seed = s;
        }
        c.validate()?;
        let spec_json = json!({"scenario": c.scenario.name, "damping": c.dampers, "speed": c.speed, "seed": c.seed,
            "realisations": spec.realisations, "backend": engine, "params_fnv1a": hash});
        let header = Header::new(
            "montecarlo",
            spec_json,
            Shard::ALL,
            spec.realisations,
            COLUMNS.iter().map(|c| c.to_string()).collect(),
        );
        Ok(MonteCarloStudy { template: c, realisations: spec.realisations, engine: engine.to_string(), header })
    }

    pub fn header(&self, shard: Shard) -> Header {
        self.header.with_shard(shard)
    }

    /// The candidate of realisation k.
    pub fn candidate(&self, k: u64) -> Candidate {
        let mut c = self.template.clone();
        c.realisation = k;
        c
    }

    pub fn input(&self, k: u64) -> Vec<String> {
        let c = &self.template;
        vec![
            c.scenario.name.clone(),
            c.dampers[0].to_string(),
            c.dampers[1].to_string(),
            c.dampers[2].to_string(),
            c.speed.to_string(),
            c.seed.to_string(),
            k.to_string(),
        ]
    }

    /// Streams the realisations of `shard` through `eval` in blocks; every row goes to
    /// `sink` (in realisation order) and into the returned values.
    pub fn run<E, S>(&self, shard: Shard, block: usize, eval: &mut E, mut sink: S) -> Result<Values, StudyError>
    where
        E: FnMut(&[Candidate]) -> Result<Vec<Outcome>, SimError>,
        S: FnMut(u64, &Row) -> Result<(), StudyError>,
    {
        let mut values = Values::default();
        stream(
            self.realisations,
            shard,
            block,
            |k| self.candidate(k),
            eval,
            |k, _c, o| {
                let row = Row::new(self.input(k), o);
                values.push(&row);
                sink(k, &row)
            },
        )?;
        Ok(values)
    }
}

/// What a Monte Carlo keeps per realisation: Γw, Γc, Γs of those that ran to the end (three
/// f64), and counts.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Values {
    pub wear: Vec<f64>,
    pub comfort: Vec<f64>,
    pub safety: Vec<f64>,
    pub realisations: u64,
    pub failed: u64,
    /// Realisations with Γs above the Prud'homme limit or that failed (derailed/diverged).
    pub exceeded: u64,
    pub safety_limit: f64,
    /// Γw of every realisation in order, NaN where it failed (the pairs of `--compare`).
    pub wear_all: Vec<f64>,
}

impl Values {
    pub fn push(&mut self, r: &Row) {
        self.realisations += 1;
        self.safety_limit = r.safety_limit;
        self.wear_all.push(if r.is_ok() { r.wear } else { f64::NAN });
        if r.is_ok() {
            self.wear.push(r.wear);
            self.comfort.push(r.comfort);
            self.safety.push(r.safety);
            if r.safety > r.safety_limit {
                self.exceeded += 1;
            }
        } else {
            self.failed += 1;
            self.exceeded += 1;
        }
    }

    pub fn summary(&self) -> Summary {
        let (wear, (comfort, safety)) = rayon::join(
            || stats::distribution(&self.wear),
            || rayon::join(|| stats::distribution(&self.comfort), || stats::distribution(&self.safety)),
        );
        Summary {
            realisations: self.realisations,
            failed: self.failed,
            wear,
            comfort,
            safety,
            exceedance: stats::wilson(self.exceeded, self.realisations),
            safety_limit: self.safety_limit,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub realisations: u64,
    pub failed: u64,
    pub wear: Distribution,
    pub comfort: Distribution,
    pub safety: Distribution,
    pub exceedance: Proportion,
    pub safety_limit: f64,
}

fn num(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

fn dist_json(d: &Distribution) -> Value {
    json!({"n": d.n, "mean": num(d.mean), "std": num(d.std), "p5": num(d.p5), "p50": num(d.p50), "p95": num(d.p95),
        "ci95": [num(d.ci95[0]), num(d.ci95[1])]})
}

impl Summary {
    /// The `--json` summary (units: Γw N, Γc m/s², Γs N).
    pub fn to_json(&self) -> Value {
        json!({
            "realisations": self.realisations,
            "failed": self.failed,
            "wear": dist_json(&self.wear),
            "comfort": dist_json(&self.comfort),
            "safety": dist_json(&self.safety),
            "safety_limit": num(self.safety_limit),
            "exceedances": self.exceedance.count,
            "exceedance_probability": num(self.exceedance.estimate),
            "exceedance_probability_ci95": [num(self.exceedance.ci95[0]), num(self.exceedance.ci95[1])],
            "exceedance_interval": "Wilson score, 95 %; a failed (derailed or diverged) realisation counts as an exceedance",
            "units": {"wear": "N", "comfort": "m/s^2", "safety": "N"},
        })
    }

    /// A short table for a terminal.
    pub fn to_text(&self) -> String {
        let mut s = format!("{} realisations, {} failed\n", self.realisations, self.failed);
        s.push_str(&format!(
            "  {:<14} {:>12} {:>12} {:>12} {:>12} {:>12}   {}\n",
            "", "mean", "std", "p5", "p50", "p95", "95 % CI of the mean"
        ));
        for (name, d) in [("wear Γw N", &self.wear), ("comfort Γc m/s²", &self.comfort), ("safety Γs N", &self.safety)]
        {
            s.push_str(&format!(
                "  {:<14} {:>12.6} {:>12.6} {:>12.6} {:>12.6} {:>12.6}   [{:.6}, {:.6}]\n",
                name, d.mean, d.std, d.p5, d.p50, d.p95, d.ci95[0], d.ci95[1]
            ));
        }
        let e = &self.exceedance;
        s.push_str(&format!(
            "  P(Γs > {:.1} N) = {:.6} ({} of {}), 95 % Wilson interval [{:.6}, {:.6}]\n",
            self.safety_limit, e.estimate, e.count, e.n, e.ci95[0], e.ci95[1]
        ));
        s
    }
}

/// The running mean of Γw with its interval, for the convergence plot.
pub fn convergence(values: &[f64]) -> Vec<RunningPoint> {
    stats::convergence(values, 200)
}

/// The `--compare` block of a Monte Carlo summary: design `a` (the study's) against `b`
/// on the same realisations, Γw in N (differences a − b: positive where b wears less).
pub fn compare_json(b: [f64; 3], p: &stats::Paired) -> Value {
    json!({
        "damping": b,
        "pairs": p.n,
        "wear_difference": {"mean": num(p.mean), "std": num(p.std), "se": num(p.se),
            "ci95": [num(p.ci95[0]), num(p.ci95[1])]},
        "compared_lower": p.b_lower,
        "compared_lower_fraction": num(p.b_lower as f64 / p.n as f64),
        "paired_t": num(p.t),
        "p_two_sided": num(p.p_two_sided),
        "test": "paired t-test on the Gamma_w differences (study design minus compared design) over the realisations where both ran",
        "units": {"wear_difference": "N"},
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Status;

    fn fake(c: &Candidate) -> Outcome {
        // A synthetic outcome that is a function of the realisation only.
        let k = c.realisation as f64;
        Outcome {
            wear: k,
            wear_flange: 0.0,
            comfort: 1.0,
            safety: if c.realisation.is_multiple_of(10) { 2e5 } else { 1.0 },
            safety_limit: 1e5,
            status: Status::Ok,
            max_lateral_displacement: 0.0,
            flange_contact_fraction: 0.0,
            peak_flange_force: 0.0,
            instability_rms: 0.0,
            max_y_over_q: 0.0,
            nadal_limit: None,
            steps: 1,
            bogie: None,
        }
    }

    #[test]
    fn a_million_realisations_stream_in_bounded_blocks() {
        let p = Params::defaults();
        let spec = MonteCarloSpec {
            scenario: "P1".into(),
            dampers: None,
            speed: None,
            seed: Some(3),
            realisations: 1_000_000,
        };
        let mc = MonteCarloStudy::new(&spec, p, "simd").unwrap();
        let mut largest = 0usize;
        let mut calls = 0usize;
        let mut eval = |c: &[Candidate]| -> Result<Vec<Outcome>, SimError> {
            largest = largest.max(c.len());
            calls += 1;
            Ok(c.iter().map(fake).collect())
        };
        let mut next = 0u64;
        let v = mc
            .run(Shard::ALL, 4096, &mut eval, |k, _| {
                assert_eq!(k, next, "rows in realisation order");
                next += 1;
                Ok(())
            })
            .unwrap();
        assert_eq!(largest, 4096);
        assert_eq!(calls, 1_000_000usize.div_ceil(4096));
        let s = v.summary();
        // wear = k for k = 0..1e6: mean (N − 1)/2 exactly; 1 in 10 exceeds the limit.
        assert_eq!(s.wear.mean, 499_999.5);
        assert_eq!(s.exceedance.count, 100_000);
        assert!(s.exceedance.ci95[0] < 0.1 && 0.1 < s.exceedance.ci95[1]);
    }

    #[test]
    fn summary_is_independent_of_block_size_and_shards() {
        let p = Params::defaults();
        let spec = MonteCarloSpec { scenario: "P1".into(), dampers: None, speed: None, seed: None, realisations: 1000 };
        let mc = MonteCarloStudy::new(&spec, p, "simd").unwrap();
        let mut eval = |c: &[Candidate]| -> Result<Vec<Outcome>, SimError> { Ok(c.iter().map(fake).collect()) };
        let a = mc.run(Shard::ALL, 7, &mut eval, |_, _| Ok(())).unwrap();
        let b = mc.run(Shard::ALL, 1000, &mut eval, |_, _| Ok(())).unwrap();
        assert_eq!(a, b);
        let e = MonteCarloStudy::new(&MonteCarloSpec { realisations: 0, ..spec }, Params::defaults(), "simd")
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("--realisations 0"), "{e}");
    }
}
