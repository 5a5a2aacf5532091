//! The damper design problem as a batch objective function: candidates (Cx, Cy, Cz) in,
//! objective and constraint vectors out, one batch per generation. This adapter is the
//! only place where the physics-free optimiser meets the simulator.

use crate::batch::EvaluateCandidates;
use crate::optim::{BatchProblem, Evaluation};
use crate::sim::{Candidate, Outcome};
use serde::{Deserialize, Serialize};

/// Which objectives the optimiser minimises.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObjectiveSet {
    /// Γw alone (the paper's Eq. 8a), comfort and safety as thresholds.
    Wear,
    /// (Γw, Γc, Γs) as a three-objective front, thresholds still applied.
    WearComfortSafety,
}

impl std::str::FromStr for ObjectiveSet {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.replace(' ', "").as_str() {
            "wear" => Ok(ObjectiveSet::Wear),
            "wear,comfort,safety" => Ok(ObjectiveSet::WearComfortSafety),
            _ => Err(format!("unknown objectives `{s}` (allowed: wear, wear,comfort,safety)")),
        }
    }
}

/// Admissible maxima (paper Eq. 8): Γw ≤ wear_max, Γc ≤ comfort_max, Γs ≤ safety_max.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Thresholds {
    pub wear_max: Option<f64>,
    pub comfort_max: Option<f64>,
    /// N; the Prud'homme limit by default.
    pub safety_max: f64,
}

impl Thresholds {
    /// Constraint values g ≤ 0 when satisfied, normalised by the threshold so that
    /// violations of different units compare.
    pub fn constraints(&self, o: &Outcome) -> Vec<f64> {
        let mut g = Vec::with_capacity(3);
        if let Some(w) = self.wear_max {
            g.push((o.wear - w) / w);
        }
        if let Some(c) = self.comfort_max {
            g.push((o.comfort - c) / c);
        }
        g.push((o.safety - self.safety_max) / self.safety_max);
        // EN 14363's instability criterion shares the limit: rms ΣY ≤ Γs_max / 2.
        g.push((2.0 * o.instability_rms - self.safety_max) / self.safety_max);
        g
    }
    pub fn count(&self) -> usize {
        2 + self.wear_max.is_some() as usize + self.comfort_max.is_some() as usize
    }
    pub fn satisfied(&self, o: &Outcome) -> bool {
        o.status.is_ok() && self.constraints(o).iter().all(|g| *g <= 0.0)
    }
}

/// Damper design at one speed on one scenario.
pub struct DamperProblem<'a> {
    /// Everything but the dampers: parameters, scenario, speed, track seed.
    pub base: Candidate,
    pub objectives: ObjectiveSet,
    pub thresholds: Thresholds,
    /// Where the candidates go: the command's evaluator, or a lockstep participant.
    pub eval: &'a mut dyn EvaluateCandidates,
    /// Wall time spent in `evaluate`, s.
    pub eval_seconds: f64,
}

impl DamperProblem<'_> {
    pub fn candidates(&self, xs: &[Vec<f64>]) -> Vec<Candidate> {
        xs.iter().map(|x| Candidate { dampers: [x[0], x[1], x[2]], ..self.base.clone() }).collect()
    }

    /// The objective vector of an outcome.
    pub fn objective_vector(&self, o: &Outcome) -> Vec<f64> {
        match self.objectives {
            ObjectiveSet::Wear => vec![o.wear],
            ObjectiveSet::WearComfortSafety => vec![o.wear, o.comfort, o.safety],
        }
    }
}

impl BatchProblem for DamperProblem<'_> {
    fn n_var(&self) -> usize {
        3
    }
    fn n_obj(&self) -> usize {
        match self.objectives {
            ObjectiveSet::Wear => 1,
            ObjectiveSet::WearComfortSafety => 3,
        }
    }
    fn n_con(&self) -> usize {
        self.thresholds.count()
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let d = &self.base.params.dampers;
        (vec![d.lower; 3], vec![d.upper; 3])
    }
    fn evaluate(&mut self, xs: &[Vec<f64>]) -> Vec<Evaluation> {
        let start = std::time::Instant::now();
        let cands = self.candidates(xs);
        // Candidates come from within the validated bounds, so a setup error here is a bug
        // in the caller's parameters; report every candidate as failed rather than panic.
        let outs = match self.eval.evaluate_candidates(&cands) {
            Ok(o) => o,
            Err(e) => {
                self.eval_seconds += start.elapsed().as_secs_f64();
                return xs.iter().map(|_| Evaluation::failure(format!("setup: {e}"))).collect();
            }
        };
        self.eval_seconds += start.elapsed().as_secs_f64();
        outs.iter()
            .map(|o| {
                if o.status.is_ok() {
                    Evaluation::new(self.objective_vector(o), self.thresholds.constraints(o))
                } else {
                    Evaluation::failure(o.status.label())
                }
            })
            .collect()
    }
}
