//! `bogieopt optimize`: the paper's damper optimisation with the maximum-speed search.

use super::args::{parse_non_negative, parse_positive};
use super::optimize_check::{check_settings, Origin};
use super::run_options::ExecOptions;
use super::run_options::RunOptions;
use super::usage;
use crate::batch::{Backend, Evaluator};
use crate::design::ensemble::{compare_route, parse_route, Robust, RobustStat, RouteComparison};
use crate::design::problem::ObjectiveSet;
use crate::design::procedure::{
    self, Algorithm, Checkpoint, OptimizeSettings, ScenarioResult, SpeedMode, PAPER_TABLE_4, ROUTE_ENTRY,
};
use crate::design::seeds::fmt_opt;
use crate::io::write_atomic;
use clap::Args;
use serde_json::json;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct OptimizeArgs {
    /// Scenario P1..P5, or `all` (paper Table 3).
    #[arg(long, default_value = "all")]
    pub scenario: String,
    /// Population size (the paper used 20).
    #[arg(long, default_value_t = 20, allow_hyphen_values = true)]
    pub pop: usize,
    /// Generations per optimisation at one speed.
    #[arg(long, default_value_t = 30, allow_hyphen_values = true)]
    pub generations: usize,
    /// Stop early when the hypervolume has changed by < 1e-4 (relative) over K generations.
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub hv_stall: Option<usize>,
    /// Optimiser: nsga2 (default) or gamultiobj (MATLAB-like, as the paper used).
    #[arg(long, default_value = "nsga2", value_name = "nsga2|gamultiobj")]
    pub algorithm: String,
    /// Starting speed for the search, m/s (default: each scenario's Table 3 speed).
    #[arg(long, value_name = "M_PER_S", value_parser = parse_positive, allow_hyphen_values = true)]
    pub vmax: Option<f64>,
    /// Speed step of the paper's search, m/s.
    #[arg(long, default_value_t = 5.0, value_parser = parse_positive, allow_hyphen_values = true)]
    pub dv: f64,
    /// Lowest speed the search tries, m/s.
    #[arg(long, default_value_t = 5.0, value_parser = parse_positive, allow_hyphen_values = true)]
    pub vmin: f64,
    /// Stability margin of the speed search: a design counts at speed V only if it is
    /// stable at this multiple of V (EN 14363 checks 1.1 × the admissible speed): a 5 mm
    /// lateral disturbance on ideal tangent track, 500 m settling, and over the next 100 m
    /// the wheelset no longer reaches the flange (max |y| at most the flange clearance:
    /// `critical-speed --method grid --threshold` at flange.gap, or the profile pair's first
    /// flange contact). 0: no check (the paper's procedure).
    #[arg(long, value_name = "FACTOR", default_value_t = 1.1, value_parser = parse_non_negative, allow_hyphen_values = true)]
    pub stability_margin: f64,
    /// The stability check's amplitude threshold, m: a design whose max |y| after settling
    /// exceeds it hunts. Default: the flange clearance of the geometry (flange to flange
    /// is hunting; a smaller cycle that stays on the tread is not). 5e-4 is the grid
    /// method's default threshold of `critical-speed`.
    #[arg(long, value_name = "M", value_parser = parse_positive, allow_hyphen_values = true)]
    pub stability_threshold: Option<f64>,
    /// Speed search: step (the paper's loop) or bisect (faster; 0.5 m/s tolerance).
    #[arg(long, default_value = "step", value_name = "step|bisect")]
    pub speed_search: String,
    /// Objectives: wear (the paper) or wear,comfort,safety (a 3-objective front).
    #[arg(long, default_value = "wear")]
    pub objectives: String,
    /// Admissible comfort Γc, m/s² (default: unbounded).
    #[arg(long, value_name = "M_PER_S2", value_parser = parse_positive, allow_hyphen_values = true)]
    pub comfort_max: Option<f64>,
    /// Admissible safety Γs, N (default: Prud'homme α(10 kN + 2Q0/3)).
    #[arg(long, value_name = "N", value_parser = parse_positive, allow_hyphen_values = true)]
    pub safety_max: Option<f64>,
    /// Admissible wear Γw, N (default: unbounded).
    #[arg(long, value_name = "N", value_parser = parse_positive, allow_hyphen_values = true)]
    pub wear_max: Option<f64>,
    /// Seed of the optimiser (with --seeds: the first of K).
    #[arg(long, default_value_t = 1, value_parser = super::args::parse_seed, allow_hyphen_values = true)]
    pub seed: u64,
    /// Optimiser noise: run the whole optimisation K times, with optimiser seeds --seed ..
    /// --seed + K − 1 (the same track), each into DIR/seed-N/, and write the spread of V*,
    /// d*, Γw(d*) and Γ_rel over the seeds to DIR/seeds.md and DIR/seeds.json. Rerun the
    /// same command to continue: finished seeds are kept, an interrupted one resumes.
    #[arg(long, value_name = "K", allow_hyphen_values = true, conflicts_with = "resume")]
    pub seeds: Option<String>,
    /// Seed of the track irregularities (one realisation shared by all candidates).
    #[arg(long, value_name = "N", value_parser = super::args::parse_seed, allow_hyphen_values = true)]
    pub track_seed: Option<u64>,
    /// Robust objectives: Γw, Γc, Γs of each design over K track realisations
    /// (realisations 0..K of --track-seed) instead of one. Costs K runs per design.
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub robust: Option<usize>,
    /// Statistic of --robust over the K realisations: mean, or p95 (95th percentile).
    #[arg(long, value_enum, default_value = "mean", value_name = "mean|p95")]
    pub robust_stat: RobustStat,
    /// Route-wide optimisation: one passive design minimising the weighted wear
    /// Σ w_i Γw_i / Σ w_i over these scenarios (e.g. P1:3,P5:1; weights are shares of the
    /// route), comfort and safety within limits on every one. Runs each scenario's own
    /// optimisation beside it and writes route.md / route.json comparing the passive
    /// design with switching to each scenario's optimum (a semi-active damper).
    #[arg(long, value_name = "P1:W1,P2:W2,...")]
    pub route: Option<String>,
    /// Output folder (front.csv, population.csv, history.csv, summary.json, table4.md,
    /// figure3.png, checkpoint.json).
    #[arg(long, default_value = "results/optimize", value_name = "DIR")]
    pub out: PathBuf,
    /// Continue the interrupted run in DIR (its checkpoint holds all settings).
    #[arg(long, value_name = "DIR", conflicts_with = "out")]
    pub resume: Option<PathBuf>,
    #[command(flatten)]
    pub exec: ExecOptions,
    #[command(flatten)]
    pub run: RunOptions,
    /// The flags given on the command line (argument ids), filled in by `cli::main`.
    #[arg(skip)]
    pub explicit: Vec<String>,
}

const CHECKPOINT: &str = "checkpoint.json";
/// Every file `optimize` writes into its folder.
const OUTPUTS: [&str; 10] = [
    CHECKPOINT,
    "front.csv",
    "population.csv",
    "history.csv",
    "summary.json",
    "timings.json",
    "table4.md",
    "figure3.png",
    "route.md",
    "route.json",
];
/// Flags that may accompany `--resume`: they change how, not what, is computed (results
/// are identical on any thread count).
const RESUME_SAFE: [&str; 1] = ["threads"];

/// Reads and validates the checkpoint of `dir` as strictly as the command line.
pub fn read_checkpoint(dir: &Path) -> anyhow::Result<Checkpoint> {
    let path = dir.join(CHECKPOINT);
    if dir.is_dir() && !path.exists() {
        // A run killed in the few milliseconds between taking its folder and writing its
        // first checkpoint leaves nothing to resume (or this is not an optimize folder).
        return Err(usage(format!(
            "--resume: {} holds no {CHECKPOINT}: the run there stopped before it began, or the folder is not an optimize output; start it again with the same command and --out {}",
            dir.display(),
            dir.display()
        )));
    }
    let text = crate::io::read_to_string_capped(&path, crate::io::CHECKPOINT_BYTES_MAX)
        .map_err(|e| usage(format!("--resume: cannot read {}: {e}", path.display())))?;
    let ck: Checkpoint = serde_json::from_str(&text)
        .map_err(|e| usage(format!("--resume: {} is not a checkpoint: {e}", path.display())))?;
    if ck.version != crate::design::procedure::CHECKPOINT_VERSION {
        crate::design::checkpoint::check_consistent(&ck)
            .map_err(|e| usage(format!("--resume: {}: {e}", path.display())))?;
    }
    check_settings(&ck.settings, &ck.params, Origin::Checkpoint(&path))?;
    crate::design::checkpoint::check_consistent(&ck)
        .map_err(|e| usage(format!("--resume: {}: {e}", path.display())))?;
    Ok(ck)
}

pub fn run(a: OptimizeArgs) -> anyhow::Result<()> {
    if let Some(k) = &a.seeds {
        return run_seeds(&a, k);
    }
    // Everything is validated before the output folder is touched, so a rejected command
    // never overwrites the checkpoint of an interrupted run.
    let (ck, dir, flag) = match &a.resume {
        Some(dir) => {
            let other: Vec<String> = a
                .explicit
                .iter()
                .filter(|f| f.as_str() != "resume" && !RESUME_SAFE.contains(&f.as_str()))
                .map(|f| format!("--{}", f.replace('_', "-")))
                .collect();
            if !other.is_empty() {
                return Err(usage(format!(
                    "--resume continues a run with the settings of its checkpoint; {} cannot change them (allowed with --resume: --threads)",
                    other.join(", ")
                )));
            }
            let mut ck = read_checkpoint(dir)?;
            if let Some(t) = a.exec.threads {
                ck.settings.threads = Some(t);
            }
            crate::errln!("resuming {} ({} scenario(s))", dir.display(), ck.scenarios.len());
            (ck, dir.clone(), "--resume")
        }
        None => {
            let params = a.run.params()?;
            let s = settings(&a)?;
            check_settings(&s, &params, Origin::Flags)?;
            (Checkpoint::new(s, params), a.out.clone(), "--out")
        }
    };
    let (ck, _route, written) = execute(ck, &dir, flag, true)?;
    let results: Vec<&ScenarioResult> = ck.scenarios.iter().filter_map(|s| s.result.as_ref()).collect();
    crate::io::print_stdout(&table4_markdown(&results))?;
    crate::errln!("wrote {}/{{{}}}", dir.display(), written.join(", "));
    Ok(())
}

/// Runs (or resumes, `flag` = `--resume`) the optimisation of `ck` in `dir` and writes its
/// outputs there; returns the finished checkpoint, the route comparison of a route run
/// and the names written. `show`: a progress bar per scenario and the route table on
/// standard error.
fn execute(
    mut ck: Checkpoint,
    dir: &Path,
    flag: &str,
    show: bool,
) -> anyhow::Result<(Checkpoint, Option<RouteComparison>, Vec<&'static str>)> {
    let dir = dir.to_path_buf();
    if let Ok(m) = std::fs::metadata(&dir) {
        if !m.is_dir() {
            return Err(usage(format!("{flag}: {} is not a folder", dir.display())));
        }
    }
    std::fs::create_dir_all(&dir).map_err(|e| usage(format!("{flag}: cannot create {}: {e}", dir.display())))?;
    let _lock = super::lock::FolderLock::acquire(&dir, flag)?;
    // Temporaries of a killed run (the lock says no live run owns them).
    crate::io::remove_stale_temporaries(&dir)
        .map_err(|e| usage(format!("{flag}: cannot clean {}: {e}", dir.display())))?;
    for f in OUTPUTS {
        crate::io::check_writable(&dir.join(f), flag)?;
    }
    let ck_path = dir.join(CHECKPOINT);
    // A new run's checkpoint before any work, so that a run killed before its first
    // generation ends is resumable too (`--resume` starts it from the beginning).
    if flag == "--out" {
        write_atomic(&ck_path, serde_json::to_string(&ck)?.as_bytes())?;
    }
    // One progress bar per scenario: they run in lockstep.
    let multi = indicatif::MultiProgress::new();
    let style = indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} gen  {msg}")
        .expect("template")
        .progress_chars("=> ");
    let bars: std::collections::HashMap<String, indicatif::ProgressBar> = ck
        .scenarios
        .iter()
        .filter(|e| show && e.result.is_none())
        .map(|e| {
            let b = multi.add(indicatif::ProgressBar::new(0));
            b.set_style(style.clone());
            b.set_message(format!("{} waiting", e.name));
            (e.name.clone(), b)
        })
        .collect();
    let mut evaluator = Evaluator::with_gpu(ck.settings.backend, ck.settings.threads, ck.settings.gpu.clone())?;
    let start = std::time::Instant::now();
    procedure::run_with(
        &mut ck,
        &mut evaluator,
        |c| write_atomic(&ck_path, serde_json::to_string(c)?.as_bytes()),
        |r| {
            let Some(bar) = bars.get(r.scenario) else { return };
            bar.set_length(r.generations as u64);
            bar.set_position(r.generation as u64);
            bar.set_message(format!(
                "{} V={} m/s  best Γw={}  feasible {}/{}  HV={:.4e}",
                r.scenario,
                r.speed,
                r.best_wear.map(|w| format!("{w:.3} N")).unwrap_or_else(|| "-".into()),
                r.feasible,
                r.population,
                r.hypervolume
            ));
        },
    )?;
    for b in bars.values() {
        b.finish_and_clear();
    }
    let mut written = write_outputs(&dir, &ck, start.elapsed().as_secs_f64())?;
    let route = route_comparison(&ck, &mut evaluator)?;
    if let Some(cmp) = &route {
        write_atomic(&dir.join("route.md"), cmp.markdown().as_bytes())?;
        write_atomic(&dir.join("route.json"), serde_json::to_string_pretty(&cmp)?.as_bytes())?;
        written.extend(["route.md", "route.json"]);
        if show {
            crate::err!("{}", cmp.markdown());
        }
    }
    Ok((ck, route, written))
}

/// Largest K of `--seeds`.
const SEEDS_MAX: u64 = 1000;

/// `--seeds K`: the optimisation with optimiser seeds --seed .. --seed + K − 1, each in
/// DIR/seed-N (a finished one is kept, an interrupted one resumed, one with other
/// settings refused before any work), then their spread in DIR/seeds.{md,json}.
fn run_seeds(a: &OptimizeArgs, k: &str) -> anyhow::Result<()> {
    let k: u64 = k.trim().parse().ok().filter(|k| (1..=SEEDS_MAX).contains(k)).ok_or_else(|| {
        usage(format!("--seeds {k}: not allowed: a whole number of optimiser seeds, 1 <= K <= {SEEDS_MAX}"))
    })?;
    let last = a.seed.checked_add(k - 1).filter(|l| *l < 1 << 63).ok_or_else(|| {
        usage(format!("--seeds {k} from --seed {}: the last seed passes 2^63; choose a smaller --seed", a.seed))
    })?;
    let params = a.run.params()?;
    let base = settings(a)?;
    check_settings(&base, &params, Origin::Flags)?;
    let dir = a.out.clone();
    if let Ok(m) = std::fs::metadata(&dir) {
        if !m.is_dir() {
            return Err(usage(format!("--out: {} is not a folder", dir.display())));
        }
    }
    std::fs::create_dir_all(&dir).map_err(|e| usage(format!("--out: cannot create {}: {e}", dir.display())))?;
    let _lock = super::lock::FolderLock::acquire(&dir, "--out")?;
    for f in ["seeds.md", "seeds.json"] {
        crate::io::check_writable(&dir.join(f), "--out")?;
    }
    // Every seed's folder is checked before any work: a checkpoint there must be this
    // seed's run (same settings and parameters), which is then continued or kept.
    let mut plan = Vec::new();
    for seed in a.seed..=last {
        let sub = dir.join(format!("seed-{seed}"));
        let s = OptimizeSettings { seed, ..base.clone() };
        let ck_path = sub.join(CHECKPOINT);
        let ck = if ck_path.exists() {
            let ck = read_checkpoint(&sub)?;
            // The thread count changes how, not what, is computed.
            if (OptimizeSettings { threads: s.threads, ..ck.settings.clone() }) != s || ck.params != params {
                return Err(usage(format!(
                    "--seeds: {} holds a run with other settings or parameters than seed {seed} of this command: choose another --out, or remove that folder",
                    sub.display()
                )));
            }
            Some(ck)
        } else {
            None
        };
        plan.push((seed, sub, s, ck));
    }
    let bar = super::progress::bar(k, "optimiser seeds");
    let mut runs = Vec::new();
    let start = std::time::Instant::now();
    for (seed, sub, s, ck) in plan {
        bar.set_message(format!("seed {seed}"));
        let (ck, flag) = match ck {
            Some(ck) => (ck, "--resume"),
            None => (Checkpoint::new(s, params.clone()), "--out"),
        };
        let (ck, route, _) = execute(ck, &sub, flag, false)?;
        let results: Vec<ScenarioResult> = ck.scenarios.iter().filter_map(|s| s.result.clone()).collect();
        runs.push((results, route.and_then(|r| r.switching_gain_percent)));
        bar.inc(1);
    }
    bar.finish_and_clear();
    let seeds: Vec<u64> = (a.seed..=last).collect();
    let spreads = crate::design::seeds::spread(&seeds, &runs, ROUTE_ENTRY);
    let mut md =
        format!("# Optimiser noise: {k} optimiser seeds ({} – {last}), track seed {}\n\n", a.seed, base.track_seed);
    md.push_str(&crate::design::seeds::markdown(&spreads));
    let json = json!({
        "seeds": seeds,
        "scenarios": spreads,
        "settings": OptimizeSettings { seed: a.seed, ..base },
        "note": "each seed's run is in seed-N/; spreads are over the seeds with a feasible design (sample sd, divisor n - 1)",
        "units": {"v_max": "m/s", "d_star": "N s/m", "wear": "N", "wear_gain_percent": "%", "switching_gain_percent": "%"},
    });
    write_atomic(&dir.join("seeds.md"), md.as_bytes())?;
    write_atomic(&dir.join("seeds.json"), (serde_json::to_string_pretty(&json)? + "\n").as_bytes())?;
    crate::io::print_stdout(&md)?;
    crate::errln!(
        "{k} seeds in {:.1} s; wrote {}/{{seeds.md, seeds.json, seed-{}/ .. seed-{last}/}}",
        start.elapsed().as_secs_f64(),
        dir.display(),
        a.seed
    );
    Ok(())
}

fn settings(a: &OptimizeArgs) -> anyhow::Result<OptimizeSettings> {
    let route = match &a.route {
        Some(r) => Some(parse_route(r).map_err(|e| usage(format!("--route: {e}")))?),
        None => None,
    };
    let scenarios: Vec<String> = if let Some(legs) = &route {
        if a.explicit.iter().any(|f| f == "scenario") {
            return Err(usage("--route names its scenarios itself: leave out --scenario"));
        }
        legs.iter().map(|l| l.scenario.clone()).chain([ROUTE_ENTRY.to_string()]).collect()
    } else if a.scenario.eq_ignore_ascii_case("all") {
        ["P1", "P2", "P3", "P4", "P5"].iter().map(|s| s.to_string()).collect()
    } else {
        vec![a.scenario.to_uppercase()]
    };
    Ok(OptimizeSettings {
        scenarios,
        algorithm: match a.algorithm.as_str() {
            "nsga2" => Algorithm::Nsga2,
            "gamultiobj" => Algorithm::Gamultiobj,
            o => return Err(usage(format!("--algorithm: unknown `{o}` (allowed: nsga2, gamultiobj)"))),
        },
        population: a.pop,
        generations: a.generations,
        hv_stall_generations: a.hv_stall,
        hv_stall_tolerance: 1e-4,
        seed: a.seed,
        track_seed: a.track_seed.unwrap_or(1),
        objectives: a.objectives.parse::<ObjectiveSet>().map_err(|e| usage(format!("--objectives: {e}")))?,
        wear_max: a.wear_max,
        comfort_max: a.comfort_max,
        safety_max: a.safety_max,
        vmax: a.vmax,
        dv: a.dv,
        v_min: a.vmin,
        speed_search: match a.speed_search.as_str() {
            "step" => SpeedMode::Step,
            "bisect" => SpeedMode::Bisect,
            o => return Err(usage(format!("--speed-search: unknown `{o}` (allowed: step, bisect)"))),
        },
        bisect_tolerance: 0.5,
        backend: a.exec.backend(Backend::Simd)?,
        threads: a.exec.threads,
        gpu: a.exec.gpu(),
        robust: a.robust.map(|k| Robust { realisations: k, stat: a.robust_stat }),
        route,
        stability_margin: (a.stability_margin != 0.0).then_some(a.stability_margin),
        stability_threshold: a.stability_threshold,
    })
}

/// Our Table 4 beside the paper's.
pub fn table4_markdown(results: &[&ScenarioResult]) -> String {
    let mut s = String::from(
        "| Case | V* (m/s) | d* = (Cx, Cy, Cz) N·s/m | Γw d0 → d* (N) | Γ_rel^W % | Γ_rel^S % | Γ_rel^C % | paper Γ_rel^W / ^S / ^C % |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in results {
        let paper = PAPER_TABLE_4
            .iter()
            .find(|(n, _)| *n == r.scenario)
            .map(|(_, v)| format!("{:.2} / {:.2} / {:.2}", v[0], v[1], v[2]));
        let d = r
            .d_star
            .map(|d| format!("{:.3e}, {:.3e}, {:.3e}", d[0], d[1], d[2]))
            .unwrap_or_else(|| "none feasible".into());
        let w = match (r.initial, r.optimized) {
            (Some(i), Some(o)) => format!("{:.3} → {:.3}", i.wear, o.wear),
            _ => "–".into(),
        };
        let imp = r.improvement_percent;
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.scenario,
            fmt_opt(r.v_max, 1),
            d,
            w,
            fmt_opt(imp.map(|i| i.wear), 2),
            fmt_opt(imp.map(|i| i.safety), 2),
            fmt_opt(imp.map(|i| i.comfort), 2),
            paper.unwrap_or_else(|| "–".into())
        ));
    }
    s
}

/// Writes front, summary, timings, table and figure; returns the names written. The
/// results files hold no timings, so two identical runs (or a resumed one) write them byte
/// for byte the same; the times go to `timings.json`.
/// For a route run: the route's d*, d0 and every leg's own d* on every leg at the route's
/// speeds (None without a route, or when the route has no feasible design).
fn route_comparison(ck: &Checkpoint, eval: &mut Evaluator) -> anyhow::Result<Option<RouteComparison>> {
    let Some(legs) = &ck.settings.route else { return Ok(None) };
    let result = |name: &str| ck.scenarios.iter().find(|e| e.name == name).and_then(|e| e.result.as_ref());
    let Some(route) = result(ROUTE_ENTRY) else { return Ok(None) };
    let (Some(v), Some(d)) = (route.v_max, route.d_star) else { return Ok(None) };
    let p = &ck.params;
    let mut choices = vec![("route d*".to_string(), d), ("d0".to_string(), [p.dampers.cx, p.dampers.cy, p.dampers.cz])];
    let mut optima = Vec::new();
    for l in legs {
        match result(&l.scenario).and_then(|r| r.d_star) {
            Some(ds) => {
                optima.push(Some(choices.len()));
                choices.push((format!("d* of {}", l.scenario), ds));
            }
            None => optima.push(None),
        }
    }
    let th = procedure::thresholds(&ck.settings, p);
    let params = std::sync::Arc::new(p.clone());
    let s = &ck.settings;
    Ok(Some(compare_route(eval, params, legs, s.robust, s.track_seed, v, &choices, &optima, &th)?))
}

/// The trial whose population and front a scenario reports: the one at V*, else the last.
fn reported_trial(sp: &procedure::ScenarioProgress) -> Option<&procedure::TrialRecord> {
    let v = sp.result.as_ref().and_then(|r| r.v_max);
    sp.trials.iter().find(|t| Some(t.speed) == v).or_else(|| sp.trials.last())
}

/// population.csv: the optimiser's final population at each scenario's V* as it holds it:
/// x, the objectives f it minimised, the constraints g (≤ 0 satisfied, normalised by their
/// thresholds) and the rank (0: the front).
fn population_csv(ck: &Checkpoint) -> String {
    let th = procedure::thresholds(&ck.settings, &ck.params);
    let mut g_names: Vec<&str> = Vec::new();
    if th.wear_max.is_some() {
        g_names.push("g_wear");
    }
    if th.comfort_max.is_some() {
        g_names.push("g_comfort");
    }
    g_names.extend(["g_safety", "g_instability"]);
    let f_names: &[&str] = match ck.settings.objectives {
        ObjectiveSet::Wear => &["f_wear_N"],
        ObjectiveSet::WearComfortSafety => &["f_wear_N", "f_comfort_m_s2", "f_safety_N"],
    };
    let mut csv = format!(
        "scenario,speed_m_s,cx_N_s_m,cy_N_s_m,cz_N_s_m,{},{},rank,failed\n",
        f_names.join(","),
        g_names.join(",")
    );
    for sp in &ck.scenarios {
        let Some(t) = reported_trial(sp) else { continue };
        for m in &t.population {
            let nums = |v: &[f64], n: usize| -> String {
                (0..n).map(|k| v.get(k).map_or("NaN".to_string(), |x| x.to_string())).collect::<Vec<_>>().join(",")
            };
            csv.push_str(&format!(
                "{},{},{},{},{},{},{}\n",
                sp.name,
                t.speed,
                nums(&m.x, 3),
                nums(&m.f, f_names.len()),
                nums(&m.g, g_names.len()),
                m.rank,
                m.failed.as_deref().unwrap_or("").replace([',', '\n'], ";")
            ));
        }
    }
    csv
}

/// history.csv: every generation of every speed the search tried, in the order run.
fn history_csv(ck: &Checkpoint) -> String {
    let mut csv =
        String::from("scenario,speed_m_s,generation,evaluations,feasible,population,best_wear_N,hypervolume\n");
    for sp in &ck.scenarios {
        for t in &sp.trials {
            for h in &t.history {
                csv.push_str(&format!(
                    "{},{},{},{},{},{},{},{}\n",
                    sp.name,
                    t.speed,
                    h.generation,
                    h.evaluations,
                    h.feasible,
                    h.population,
                    h.best_wear.map_or("NaN".to_string(), |w| w.to_string()),
                    h.hypervolume
                ));
            }
        }
    }
    csv
}

fn write_outputs(dir: &Path, ck: &Checkpoint, wall: f64) -> anyhow::Result<Vec<&'static str>> {
    let results: Vec<&ScenarioResult> = ck.scenarios.iter().filter_map(|s| s.result.as_ref()).collect();
    // front.csv: every final-front member of the run at each scenario's V*.
    let mut csv = String::from(
        "scenario,speed_m_s,cx_N_s_m,cy_N_s_m,cz_N_s_m,wear_N,comfort_m_s2,safety_N,feasible,stable,status\n",
    );
    for sp in &ck.scenarios {
        if let Some(t) = reported_trial(sp) {
            for m in &t.front {
                csv.push_str(&format!(
                    "{},{},{},{},{},{},{},{},{},{},{}\n",
                    sp.name,
                    t.speed,
                    m.dampers[0],
                    m.dampers[1],
                    m.dampers[2],
                    m.wear,
                    m.comfort,
                    m.safety,
                    m.feasible,
                    m.stable.map_or("unchecked", |b| if b { "true" } else { "false" }),
                    m.status.replace(',', ";")
                ));
            }
        }
    }
    let mut written = vec!["front.csv", "population.csv", "history.csv", "summary.json", "timings.json", "table4.md"];
    write_atomic(&dir.join("front.csv"), csv.as_bytes())?;
    write_atomic(&dir.join("population.csv"), population_csv(ck).as_bytes())?;
    write_atomic(&dir.join("history.csv"), history_csv(ck).as_bytes())?;
    const TIMINGS: [&str; 2] = ["seconds", "optimiser_seconds_per_generation"];
    let scen: Vec<serde_json::Value> = results
        .iter()
        .map(|r| {
            let mut v = serde_json::to_value(r).expect("serialise");
            if let Some(o) = v.as_object_mut() {
                for k in TIMINGS {
                    o.remove(k);
                }
            }
            v
        })
        .collect();
    let mut summary = json!({
        "scenarios": scen,
        "settings": ck.settings,
        "units": {"v_max": "m/s", "d_star": "N s/m", "wear": "N", "comfort": "m/s^2", "safety": "N", "improvement_percent": "%"},
    });
    if let [one] = results.as_slice() {
        for k in ["v_max", "d_star", "initial", "optimized", "improvement_percent"] {
            summary[k] = serde_json::to_value(one).expect("serialise")[k].clone();
        }
    }
    write_atomic(&dir.join("summary.json"), (serde_json::to_string_pretty(&summary)? + "\n").as_bytes())?;
    let timings = json!({
        "wall_time_s": wall,
        "note": "wall time of the last invocation (a resumed run counts only its own part); per scenario: seconds of all its optimisations and the median optimiser time per generation outside the batch evaluations",
        "scenarios": results.iter().map(|r| json!({"scenario": r.scenario, "seconds": r.seconds,
            "optimiser_seconds_per_generation": r.optimiser_seconds_per_generation})).collect::<Vec<_>>(),
        "units": {"wall_time_s": "s", "seconds": "s", "optimiser_seconds_per_generation": "s"},
    });
    write_atomic(&dir.join("timings.json"), (serde_json::to_string_pretty(&timings)? + "\n").as_bytes())?;
    let mut md = String::from("# Table 4: relative improvement of the objectives, ours beside the paper's\n\n");
    md.push_str(&table4_markdown(&results));
    md.push_str("\nΓ_rel = (Γ(d0) − Γ(d*)) / Γ(d0) × 100 %, d0 = (1e5, 1e3, 1e5) N·s/m, both evaluated at V*.\n");
    write_atomic(&dir.join("table4.md"), md.as_bytes())?;
    let fig = dir.join("figure3.png");
    if crate::report::write_figure3(&fig, &results)? {
        written.push("figure3.png");
    } else {
        // Nothing feasible: no figure, and no stale one from an earlier run beside these results.
        match std::fs::remove_file(&fig) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(anyhow::anyhow!("cannot remove the stale {}: {e}", fig.display()))
            }
            _ => {}
        }
        crate::errln!("no scenario has a feasible design: no figure3.png");
    }
    Ok(written)
}
