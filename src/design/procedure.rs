//! The paper's procedure (§2.3, SPEC §8) for one or more scenarios: at a speed, optimise
//! the dampers; if no feasible design exists, lower the speed (step of ΔV, or bisection)
//! and repeat. d* is the feasible member of minimum Γw in the final front (with the
//! stability check, `OptimizeSettings::stability_margin`, the feasible member stable at
//! the margin × the speed; a speed where none is stable is infeasible). Every
//! generation ends with an atomic checkpoint, so an interrupted run resumes to the same
//! result as an uninterrupted one.

use super::ensemble::{Ensemble, Robust, RouteLeg};
use super::lockstep::Gate;
use super::problem::{DamperProblem, ObjectiveSet, Thresholds};
use crate::batch::{Backend, EvaluateCandidates, Evaluator, GpuOptions};
use crate::optim::exact;
use crate::optim::{
    hypervolume, search_max_speed, Gamultiobj, GamultiobjSettings, GamultiobjState, MutationScale, Nsga2,
    Nsga2Settings, Nsga2State, Optimizer, SpeedSearch, SpeedSearchMode, SpeedTrial,
};
use crate::params::Params;
use crate::sim::Candidate;
use serde::{Deserialize, Serialize};
use std::sync::{Arc, Mutex};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algorithm {
    Nsga2,
    Gamultiobj,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SpeedMode {
    Step,
    Bisect,
}

/// Everything that defines an optimisation run (stored in the checkpoint).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OptimizeSettings {
    pub scenarios: Vec<String>,
    pub algorithm: Algorithm,
    pub population: usize,
    pub generations: usize,
    /// Stop a run early when the hypervolume changes by less than `hv_stall_tolerance`
    /// (relative) over this many generations; None = always run `generations`.
    pub hv_stall_generations: Option<usize>,
    pub hv_stall_tolerance: f64,
    /// Seed of the optimiser's random draws.
    pub seed: u64,
    /// Seed of the track irregularity realisation (the same track for every candidate).
    pub track_seed: u64,
    pub objectives: ObjectiveSet,
    pub wear_max: Option<f64>,
    pub comfort_max: Option<f64>,
    /// N; None = the Prud'homme limit of the parameters.
    pub safety_max: Option<f64>,
    /// Starting speed, m/s; None = each scenario's Table 3 speed.
    pub vmax: Option<f64>,
    pub dv: f64,
    pub v_min: f64,
    pub speed_search: SpeedMode,
    /// Bisection tolerance, m/s.
    pub bisect_tolerance: f64,
    pub backend: Backend,
    pub threads: Option<usize>,
    /// Adapter and precision of the `gpu` backend (absent in checkpoints from before it).
    #[serde(default)]
    pub gpu: GpuOptions,
    /// Robust objectives over K realisations (`--robust K --robust-stat`); None: one.
    #[serde(default)]
    pub robust: Option<Robust>,
    /// Route-wide optimisation (`--route P1:w1,P2:w2`): the entry [`ROUTE_ENTRY`] of
    /// `scenarios` optimises one design for the weighted wear over these legs.
    #[serde(default)]
    pub route: Option<Vec<RouteLeg>>,
    /// The speed search's stability check (issue 19): a design counts at speed V only if
    /// it is stable at this margin × V (EN 14363: 1.1), judged as `critical-speed`'s grid
    /// method judges a speed (`sim::setup::StabilityProbe`). None: no check (also the
    /// checkpoints written before it existed).
    #[serde(default)]
    pub stability_margin: Option<f64>,
    /// The check's amplitude threshold, m: a probe whose max |y| after settling exceeds it
    /// hunts. None: the flange clearance of the design's geometry
    /// (`StabilityProbe::to_the_flange`; also the checkpoints written before it existed).
    #[serde(default)]
    pub stability_threshold: Option<f64>,
}

/// Name of the route-wide entry among `OptimizeSettings::scenarios`.
pub const ROUTE_ENTRY: &str = "route";

impl OptimizeSettings {
    /// The scenario whose parameters and speed an entry uses: its own, or for the route
    /// entry its first leg's (the route's speed is read as the first leg's speed).
    pub fn scenario_of<'a>(&'a self, entry: &'a str) -> &'a str {
        match &self.route {
            Some(legs) if entry == ROUTE_ENTRY => &legs[0].scenario,
            _ => entry,
        }
    }
}

/// One evaluated design.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Member {
    #[serde(with = "exact::vec")]
    pub dampers: Vec<f64>,
    #[serde(with = "exact::scalar")]
    pub wear: f64,
    #[serde(with = "exact::scalar")]
    pub comfort: f64,
    #[serde(with = "exact::scalar")]
    pub safety: f64,
    pub feasible: bool,
    pub status: String,
    /// Stable at the stability margin × the speed (None: not checked, as for members
    /// that fail the objective thresholds or runs without the check).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stable: Option<bool>,
}

/// One generation of an optimisation, for the history: what the progress bar shows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationStat {
    pub generation: usize,
    /// Designs evaluated so far at this speed.
    pub evaluations: usize,
    /// Feasible members of the population.
    pub feasible: usize,
    pub population: usize,
    /// Least Γw of the feasible members, N.
    #[serde(with = "exact::option")]
    pub best_wear: Option<f64>,
    /// Hypervolume of the feasible members' objectives against the speed's reference point
    /// (1.1 × the worst feasible objective of the first generation that had one).
    #[serde(with = "exact::scalar")]
    pub hypervolume: f64,
}

/// A member of the final population as the optimiser holds it: the dampers x, the
/// objective vector f it minimises, the constraint values g (≤ 0 satisfied, each
/// normalised by its threshold: [wear_max,] [comfort_max,] safety, instability) and its
/// constrained non-domination rank (0: the front).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PopulationMember {
    #[serde(with = "exact::vec")]
    pub x: Vec<f64>,
    #[serde(with = "exact::vec")]
    pub f: Vec<f64>,
    #[serde(with = "exact::vec")]
    pub g: Vec<f64>,
    pub rank: usize,
    /// Why its run failed, if it did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failed: Option<String>,
}

/// The result of one optimisation at one speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    #[serde(with = "exact::scalar")]
    pub speed: f64,
    pub feasible: bool,
    /// Final non-dominated members (feasible and not), with their objectives.
    pub front: Vec<Member>,
    /// The feasible front member of minimum Γw.
    pub best: Option<Member>,
    pub generations: usize,
    pub evaluations: usize,
    #[serde(with = "exact::scalar")]
    pub seconds: f64,
    #[serde(with = "exact::scalar")]
    pub optimiser_seconds: f64,
    /// The final population (empty in checkpoints of earlier versions).
    #[serde(default)]
    pub population: Vec<PopulationMember>,
    /// One entry per generation, the initial population's first.
    #[serde(default)]
    pub history: Vec<GenerationStat>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum OptState {
    Nsga2(Nsga2State),
    Gamultiobj(GamultiobjState),
}

/// The optimisation running at one speed when the checkpoint was written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InProgress {
    #[serde(with = "exact::scalar")]
    pub speed: f64,
    pub state: OptState,
    #[serde(with = "exact::scalar")]
    pub seconds: f64,
    #[serde(with = "exact::scalar")]
    pub optimiser_seconds: f64,
    /// The generations so far.
    #[serde(default)]
    pub history: Vec<GenerationStat>,
    /// The hypervolume's reference point, once chosen (kept so that a resumed run's
    /// history is the uninterrupted one's).
    #[serde(default, with = "exact::opt_vec")]
    pub hv_reference: Option<Vec<f64>>,
}

/// Objective triple of one design.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Objectives {
    pub wear: f64,
    pub comfort: f64,
    pub safety: f64,
}

/// Table 4 row and Figure 3 bar of one scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScenarioResult {
    pub scenario: String,
    /// Maximum admissible speed found, m/s (None: no feasible design down to v_min).
    pub v_max: Option<f64>,
    pub d_star: Option<[f64; 3]>,
    pub initial: Option<Objectives>,
    pub optimized: Option<Objectives>,
    /// Γ_rel = (Γ(d0) − Γ(d*)) / Γ(d0) × 100 for wear, comfort, safety.
    pub improvement_percent: Option<Objectives>,
    pub speeds_tried: Vec<f64>,
    pub evaluations: usize,
    pub seconds: f64,
    /// Median optimiser time per generation outside the batch evaluations, s.
    pub optimiser_seconds_per_generation: f64,
    /// The speed at which d* was checked stable (the stability margin × V*), m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stable_at: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScenarioProgress {
    pub name: String,
    pub trials: Vec<TrialRecord>,
    pub current: Option<InProgress>,
    pub result: Option<ScenarioResult>,
}

/// The checkpoint format this program writes and reads.
pub const CHECKPOINT_VERSION: u32 = 1;

/// The whole run's state, written after every generation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    pub version: u32,
    pub settings: OptimizeSettings,
    /// The parameters, as TOML (JSON has no `inf`, which tangent track's radius is).
    #[serde(with = "params_as_toml")]
    pub params: Params,
    pub scenarios: Vec<ScenarioProgress>,
}

/// What the caller sees after every generation (for a progress bar).
pub struct GenerationReport<'a> {
    pub scenario: &'a str,
    pub speed: f64,
    pub generation: usize,
    pub generations: usize,
    pub best_wear: Option<f64>,
    pub feasible: usize,
    pub population: usize,
    pub hypervolume: f64,
}

impl Checkpoint {
    pub fn new(settings: OptimizeSettings, params: Params) -> Checkpoint {
        let scenarios = settings
            .scenarios
            .iter()
            .map(|n| ScenarioProgress { name: n.clone(), trials: vec![], current: None, result: None })
            .collect();
        Checkpoint { version: CHECKPOINT_VERSION, settings, params, scenarios }
    }

    pub fn done(&self) -> bool {
        self.scenarios.iter().all(|s| s.result.is_some())
    }
}

/// Thresholds of a run.
pub fn thresholds(s: &OptimizeSettings, p: &Params) -> Thresholds {
    Thresholds {
        wear_max: s.wear_max,
        comfort_max: s.comfort_max,
        safety_max: s.safety_max.unwrap_or_else(|| crate::sim::safety_limit(p)),
    }
}

enum AnyOpt {
    Nsga2(Nsga2),
    Gamultiobj(Gamultiobj),
}

impl AnyOpt {
    fn step(&mut self, p: &mut DamperProblem) {
        match self {
            AnyOpt::Nsga2(o) => o.step(p),
            AnyOpt::Gamultiobj(o) => o.step(p),
        }
    }
    fn done(&self) -> bool {
        match self {
            AnyOpt::Nsga2(o) => o.done(),
            AnyOpt::Gamultiobj(o) => o.done(),
        }
    }
    fn state(&self) -> OptState {
        match self {
            AnyOpt::Nsga2(o) => OptState::Nsga2(o.state().clone()),
            AnyOpt::Gamultiobj(o) => OptState::Gamultiobj(o.state().clone()),
        }
    }
    fn population(&self) -> &[crate::optim::Individual] {
        match self {
            AnyOpt::Nsga2(o) => o.population(),
            AnyOpt::Gamultiobj(o) => o.population(),
        }
    }
    fn generation(&self) -> usize {
        match self {
            AnyOpt::Nsga2(o) => o.generation(),
            AnyOpt::Gamultiobj(o) => o.generation(),
        }
    }
    fn evaluations(&self) -> usize {
        match self {
            AnyOpt::Nsga2(o) => o.evaluations(),
            AnyOpt::Gamultiobj(o) => o.evaluations(),
        }
    }
}

pub(crate) fn nsga2_settings(s: &OptimizeSettings) -> Nsga2Settings {
    Nsga2Settings {
        population: s.population,
        max_generations: s.generations,
        seed: s.seed,
        hv_stall: s.hv_stall_generations.map(|g| crate::optim::HvStall {
            tolerance: s.hv_stall_tolerance,
            generations: g,
            reference: None,
        }),
        ..Nsga2Settings::default()
    }
}

pub(crate) fn gamultiobj_settings(s: &OptimizeSettings) -> GamultiobjSettings {
    GamultiobjSettings {
        population: s.population,
        max_generations: s.generations,
        seed: s.seed,
        // MATLAB's absolute mutation steps (~1 N s/m) do nothing on a 0..5e5 range
        // (SPEC §8); steps scaled to the bound range are the one deliberate deviation.
        mutation_scale: MutationScale::BoundRange,
        ..GamultiobjSettings::default()
    }
}

/// Starts or resumes the optimiser of one speed.
fn make_optimizer(
    s: &OptimizeSettings,
    problem: &mut DamperProblem,
    resume: Option<&OptState>,
) -> anyhow::Result<AnyOpt> {
    let d = &problem.base.params.dampers;
    let seeds = vec![vec![d.cx, d.cy, d.cz]];
    Ok(match (s.algorithm, resume) {
        (Algorithm::Nsga2, Some(OptState::Nsga2(st))) => {
            AnyOpt::Nsga2(Nsga2::from_state(nsga2_settings(s), st.clone())?)
        }
        (Algorithm::Gamultiobj, Some(OptState::Gamultiobj(st))) => {
            AnyOpt::Gamultiobj(Gamultiobj::from_state(gamultiobj_settings(s), st.clone())?)
        }
        (Algorithm::Nsga2, None) => {
            let mut o = Nsga2::new(nsga2_settings(s), problem)?;
            o.initialize(problem, &seeds)?;
            AnyOpt::Nsga2(o)
        }
        (Algorithm::Gamultiobj, None) => {
            let mut o = Gamultiobj::new(gamultiobj_settings(s), problem)?;
            o.initialize(problem, &seeds)?;
            AnyOpt::Gamultiobj(o)
        }
        _ => anyhow::bail!("checkpoint holds a state of another algorithm than the settings name"),
    })
}

fn base_candidate(params: &Arc<Params>, s: &OptimizeSettings, scenario: &str, speed: f64) -> anyhow::Result<Candidate> {
    let mut c = Candidate::new(params.clone(), scenario)?;
    c.speed = speed;
    c.seed = s.track_seed;
    Ok(c)
}

/// Members of the final non-dominated set with all three objectives. The optimiser keeps
/// only the objectives it minimises, so the front is evaluated once more (one batch; the
/// simulation is deterministic, so these are the values the optimiser saw).
fn front_members(opt: &AnyOpt, problem: &mut DamperProblem) -> anyhow::Result<Vec<Member>> {
    let xs: Vec<Vec<f64>> = opt.population().iter().filter(|m| m.rank == 0).map(|m| m.x.clone()).collect();
    if xs.is_empty() {
        return Ok(vec![]);
    }
    let cands = problem.candidates(&xs);
    let outs = problem.eval.evaluate_candidates(&cands)?;
    Ok(xs
        .iter()
        .zip(&outs)
        .map(|(x, o)| Member {
            dampers: x.clone(),
            wear: o.wear,
            comfort: o.comfort,
            safety: o.safety,
            feasible: problem.thresholds.satisfied(o),
            status: o.status.label(),
            stable: None,
        })
        .collect())
}

/// The highest speed a stability probe runs at, m/s (`Candidate::validate`'s bound).
const MAX_PROBE_SPEED: f64 = 150.0;

/// The speed at which designs run at `v` are checked for stability under `margin`.
pub fn probe_speed(margin: f64, v: f64) -> f64 {
    (margin * v).min(MAX_PROBE_SPEED)
}

/// Marks each feasible member of `front` stable or not at `speed` (one batch of
/// `StabilityProbe` runs of `base` with the member's dampers), hunting beyond `threshold`
/// (m; None: the flange clearance).
fn mark_stability(
    front: &mut [Member],
    base: &Candidate,
    speed: f64,
    threshold: Option<f64>,
    eval: &mut dyn EvaluateCandidates,
) -> anyhow::Result<()> {
    use crate::sim::setup::StabilityProbe;
    let probe = match threshold {
        Some(threshold) => StabilityProbe { threshold, ..StabilityProbe::default() },
        None => StabilityProbe::to_the_flange(&base.params)?,
    };
    let judged: Vec<usize> = (0..front.len()).filter(|&i| front[i].feasible).collect();
    if judged.is_empty() {
        return Ok(());
    }
    let cands: Vec<Candidate> = judged
        .iter()
        .map(|&i| {
            let d = &front[i].dampers;
            probe.candidate(&Candidate { dampers: [d[0], d[1], d[2]], ..base.clone() }, speed)
        })
        .collect();
    // Each probe is one run on tangent track (not a robust or route ensemble of it).
    let outs = eval.evaluate_runs(&cands)?;
    for (&i, o) in judged.iter().zip(&outs) {
        front[i].stable = Some(probe.stable(o));
    }
    Ok(())
}

/// Runs (or resumes) everything in `ck` on an evaluator of its settings' backend and
/// threads; see [`run_with`].
pub fn run(
    ck: &mut Checkpoint,
    save: impl FnMut(&Checkpoint) -> anyhow::Result<()> + Send,
    report: impl FnMut(&GenerationReport) + Send,
) -> anyhow::Result<()> {
    let mut evaluator = Evaluator::with_gpu(ck.settings.backend, ck.settings.threads, ck.settings.gpu.clone())?;
    run_with(ck, &mut evaluator, save, report)
}

/// Runs (or resumes) everything in `ck` on `evaluator`. The scenarios still to do run
/// in lockstep, each on its own thread with its own optimiser and speed search, their
/// generations pooled into one evaluator batch (`lockstep::Gate`); each scenario's results
/// are those it would have alone. `save` is called with the checkpoint after every
/// generation of any scenario; `report` after every generation for progress display.
pub fn run_with(
    ck: &mut Checkpoint,
    evaluator: &mut Evaluator,
    save: impl FnMut(&Checkpoint) -> anyhow::Result<()> + Send,
    report: impl FnMut(&GenerationReport) + Send,
) -> anyhow::Result<()> {
    let params = Arc::new(ck.params.clone());
    let s = ck.settings.clone();
    let th = thresholds(&s, &params);
    let todo: Vec<usize> = (0..ck.scenarios.len()).filter(|&i| ck.scenarios[i].result.is_none()).collect();
    if todo.is_empty() {
        return Ok(());
    }
    let entries: Vec<ScenarioProgress> = todo.iter().map(|&i| ck.scenarios[i].clone()).collect();
    let shared = Mutex::new((ck, save, report));
    let gate = Gate::new(evaluator, todo.len());
    let results: Vec<anyhow::Result<()>> = std::thread::scope(|sc| {
        let handles: Vec<_> = todo
            .iter()
            .zip(entries)
            .enumerate()
            .map(|(id, (&si, mut entry))| {
                let (gate, shared, params, s, th) = (&gate, &shared, &params, &s, &th);
                sc.spawn(move || -> anyhow::Result<()> {
                    let mut participant = gate.participant(id);
                    let route = s.route.as_deref().filter(|_| entry.name == ROUTE_ENTRY);
                    let mut ensemble;
                    let eval: &mut dyn EvaluateCandidates = if s.robust.is_some() || route.is_some() {
                        ensemble = Ensemble::new(&mut participant, s.robust, route, params.clone())?;
                        &mut ensemble
                    } else {
                        &mut participant
                    };
                    let mut save_entry = |e: &ScenarioProgress| -> anyhow::Result<()> {
                        let mut g = shared.lock().map_err(|_| anyhow::anyhow!("checkpoint lock poisoned"))?;
                        let (ck, save, _) = &mut *g;
                        ck.scenarios[si] = e.clone();
                        save(ck)
                    };
                    let mut report = |r: &GenerationReport| {
                        if let Ok(mut g) = shared.lock() {
                            (g.2)(r);
                        }
                    };
                    run_scenario(&mut entry, params, s, th, eval, &mut save_entry, &mut report)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|_| Err(anyhow::anyhow!("a scenario thread panicked"))))
            .collect()
    });
    results.into_iter().collect()
}

/// One scenario's procedure: the speed search, an optimisation per speed, then d0 and
/// d* at the maximum admissible speed. `entry` is this scenario's checkpoint entry.
fn run_scenario(
    entry: &mut ScenarioProgress,
    params: &Arc<Params>,
    s: &OptimizeSettings,
    th: &Thresholds,
    eval: &mut dyn EvaluateCandidates,
    save: &mut dyn FnMut(&ScenarioProgress) -> anyhow::Result<()>,
    report: &mut dyn FnMut(&GenerationReport),
) -> anyhow::Result<()> {
    {
        let name = s.scenario_of(&entry.name).to_string();
        let sc = params.scenario(&name)?.clone();
        let v_start = s.vmax.unwrap_or(sc.speed);
        let search = SpeedSearch {
            v_start,
            dv: s.dv,
            v_min: s.v_min.min(v_start),
            mode: match s.speed_search {
                SpeedMode::Step => SpeedSearchMode::Step,
                SpeedMode::Bisect => SpeedSearchMode::Bisect { tolerance: s.bisect_tolerance },
            },
        };
        let mut failure: Option<anyhow::Error> = None;
        let result = search_max_speed(&search, |v| -> SpeedTrial<TrialRecord> {
            let infeasible = |v: f64| SpeedTrial {
                feasible: false,
                outcome: TrialRecord {
                    speed: v,
                    feasible: false,
                    front: vec![],
                    best: None,
                    generations: 0,
                    evaluations: 0,
                    seconds: 0.0,
                    optimiser_seconds: 0.0,
                    population: vec![],
                    history: vec![],
                },
            };
            if failure.is_some() {
                return infeasible(v);
            }
            // A speed already finished before an interruption: replay its record.
            if let Some(t) = entry.trials.iter().find(|t| t.speed == v) {
                return SpeedTrial { feasible: t.feasible, outcome: t.clone() };
            }
            match run_speed(entry, params, s, th, v, &mut *eval, &mut *save, &mut *report) {
                Ok(t) => SpeedTrial { feasible: t.feasible, outcome: t },
                Err(e) => {
                    failure = Some(e);
                    infeasible(v)
                }
            }
        })?;
        if let Some(e) = failure {
            return Err(e);
        }
        // Initial and optimised designs at the maximum admissible speed. d* was evaluated
        // with the final front (results do not depend on batch composition), so only d0
        // needs a run at V*.
        let best = result.best.map(|i| result.trail[i].trial.outcome.clone());
        let d0 = [params.dampers.cx, params.dampers.cy, params.dampers.cz];
        let (initial, optimized, d_star) = match best.as_ref().and_then(|t| t.best.clone().map(|b| (t.speed, b))) {
            Some((v, b)) => {
                let base = base_candidate(params, s, &name, v)?;
                let outs = eval.evaluate_candidates(&[Candidate { dampers: d0, ..base }])?;
                let o0 = Objectives { wear: outs[0].wear, comfort: outs[0].comfort, safety: outs[0].safety };
                let ostar = Objectives { wear: b.wear, comfort: b.comfort, safety: b.safety };
                (Some(o0), Some(ostar), Some([b.dampers[0], b.dampers[1], b.dampers[2]]))
            }
            None => (None, None, None),
        };
        let rel = |a: f64, b: f64| (a - b) / a * 100.0;
        let improvement = match (initial, optimized) {
            (Some(i), Some(o)) => Some(Objectives {
                wear: rel(i.wear, o.wear),
                comfort: rel(i.comfort, o.comfort),
                safety: rel(i.safety, o.safety),
            }),
            _ => None,
        };
        let trials = &entry.trials;
        let gens: usize = trials.iter().map(|t| t.generations.max(1)).sum();
        entry.result = Some(ScenarioResult {
            scenario: entry.name.clone(),
            v_max: result.max_admissible_speed,
            d_star,
            initial,
            optimized,
            improvement_percent: improvement,
            speeds_tried: result.speeds(),
            evaluations: trials.iter().map(|t| t.evaluations).sum(),
            seconds: trials.iter().map(|t| t.seconds).sum(),
            optimiser_seconds_per_generation: trials.iter().map(|t| t.optimiser_seconds).sum::<f64>() / gens as f64,
            stable_at: s.stability_margin.zip(result.max_admissible_speed).map(|(m, v)| probe_speed(m, v)),
        });
        save(entry)?;
    }
    Ok(())
}

/// One optimisation at speed v (resumed from the checkpoint if it was in progress).
#[allow(clippy::too_many_arguments)]
fn run_speed(
    entry: &mut ScenarioProgress,
    params: &Arc<Params>,
    s: &OptimizeSettings,
    th: &Thresholds,
    v: f64,
    eval: &mut dyn EvaluateCandidates,
    save: &mut dyn FnMut(&ScenarioProgress) -> anyhow::Result<()>,
    report: &mut dyn FnMut(&GenerationReport),
) -> anyhow::Result<TrialRecord> {
    let name = entry.name.clone();
    let mut problem = DamperProblem {
        base: base_candidate(params, s, s.scenario_of(&name), v)?,
        objectives: s.objectives,
        thresholds: *th,
        eval,
        eval_seconds: 0.0,
    };
    let resume = entry.current.as_ref().filter(|c| c.speed == v).cloned();
    let start = std::time::Instant::now();
    let (prev_seconds, prev_opt) = resume.as_ref().map(|r| (r.seconds, r.optimiser_seconds)).unwrap_or((0.0, 0.0));
    let mut opt = make_optimizer(s, &mut problem, resume.as_ref().map(|r| &r.state))?;
    // Hypervolume reference for the progress display and the history: 1.1 × the worst
    // feasible objective of the first population that has a feasible member (fixed once
    // chosen for this speed, and kept in the checkpoint).
    let mut reference: Option<Vec<f64>> = resume.as_ref().and_then(|r| r.hv_reference.clone());
    let mut history: Vec<GenerationStat> = resume.map(|r| r.history).unwrap_or_default();
    loop {
        let feasible: Vec<Vec<f64>> =
            opt.population().iter().filter(|m| m.is_feasible()).map(|m| m.evaluation.objectives.clone()).collect();
        if reference.is_none() && !feasible.is_empty() {
            let n = feasible[0].len();
            reference = Some((0..n).map(|k| 1.1 * feasible.iter().map(|f| f[k]).fold(f64::MIN, f64::max)).collect());
        }
        let hv = reference.as_ref().map(|r| hypervolume(&feasible, r)).unwrap_or(0.0);
        let best_wear = feasible.iter().map(|f| f[0]).fold(None, |a: Option<f64>, w| Some(a.map_or(w, |a| a.min(w))));
        // A resumed run starts at the generation its checkpoint recorded last: once only.
        if history.last().is_none_or(|h| h.generation < opt.generation()) {
            history.push(GenerationStat {
                generation: opt.generation(),
                evaluations: opt.evaluations(),
                feasible: feasible.len(),
                population: opt.population().len(),
                best_wear,
                hypervolume: hv,
            });
        }
        let seconds = prev_seconds + start.elapsed().as_secs_f64();
        let opt_seconds = prev_opt + (start.elapsed().as_secs_f64() - problem.eval_seconds).max(0.0);
        entry.current = Some(InProgress {
            speed: v,
            state: opt.state(),
            seconds,
            optimiser_seconds: opt_seconds,
            history: history.clone(),
            hv_reference: reference.clone(),
        });
        save(entry)?;
        report(&GenerationReport {
            scenario: &name,
            speed: v,
            generation: opt.generation(),
            generations: s.generations,
            best_wear,
            feasible: feasible.len(),
            population: opt.population().len(),
            hypervolume: hv,
        });
        if opt.done() {
            break;
        }
        opt.step(&mut problem);
    }
    let mut front = front_members(&opt, &mut problem)?;
    if let Some(margin) = s.stability_margin {
        let speed = probe_speed(margin, v);
        mark_stability(&mut front, &problem.base, speed, s.stability_threshold, &mut *problem.eval)?;
    }
    // d*: the feasible (and, with the check, stable) member of least Γw.
    let best = front
        .iter()
        .filter(|m| m.feasible && m.stable != Some(false))
        .min_by(|a, b| {
            a.wear
                .total_cmp(&b.wear)
                .then_with(|| a.dampers.partial_cmp(&b.dampers).unwrap_or(std::cmp::Ordering::Equal))
        })
        .cloned();
    let cur = entry.current.take().expect("set above");
    let population = opt
        .population()
        .iter()
        .map(|m| PopulationMember {
            x: m.x.clone(),
            f: m.evaluation.objectives.clone(),
            g: m.evaluation.constraints.clone(),
            rank: m.rank,
            failed: m.evaluation.failed.clone(),
        })
        .collect();
    let record = TrialRecord {
        speed: v,
        feasible: best.is_some(),
        front,
        best,
        generations: opt.generation(),
        evaluations: opt.evaluations(),
        seconds: cur.seconds,
        optimiser_seconds: cur.optimiser_seconds,
        population,
        history: cur.history,
    };
    entry.trials.push(record.clone());
    save(entry)?;
    Ok(record)
}

/// The paper's Table 4 (relative improvement, %), for comparison in reports.
pub const PAPER_TABLE_4: [(&str, [f64; 3]); 5] = [
    ("P1", [0.72, -0.27, -0.82]),
    ("P2", [1.04, -1.41, -1.06]),
    ("P3", [1.50, 32.09, 47.12]),
    ("P4", [5.76, -30.78, -15.91]),
    ("P5", [11.23, -39.71, -33.74]),
];

mod params_as_toml {
    use crate::params::Params;
    use serde::de::Error as _;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(p: &Params, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&toml::to_string(p).map_err(serde::ser::Error::custom)?)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Params, D::Error> {
        let text = String::deserialize(d)?;
        let p: Params = toml::from_str(&text).map_err(D::Error::custom)?;
        p.validate().map_err(D::Error::custom)?;
        Ok(p)
    }
}
