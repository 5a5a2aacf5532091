//! Validation of an optimisation's settings, the same for the command line and for a
//! checkpoint read by `--resume` (which a user may have edited): every value in range,
//! every size bounded, before the output folder is touched.

use super::usage;
use crate::design::procedure::{OptimizeSettings, SpeedMode, ROUTE_ENTRY};
use crate::optim::speed_search::MAX_STEP_TRIALS;
use crate::params::limits::{self, fmt};
use crate::params::Params;

/// Largest population: one generation is one batch of this many runs.
pub const MAX_POPULATION: usize = 10_000;
/// Most realisations per design of `--robust` (each costs one run per design).
pub const MAX_ROBUST: usize = 1000;
/// Most generations per optimisation at one speed.
pub const MAX_GENERATIONS: usize = 100_000;
/// Most worker threads.
pub const MAX_THREADS: usize = 1024;
/// Highest speed a run may have, m/s (as `Candidate::validate`).
pub const MAX_SPEED: f64 = 150.0;

/// Where the settings came from, to name each value as the user wrote it.
#[derive(Clone, Copy, Debug)]
pub enum Origin<'a> {
    /// Command-line flags: errors name `--pop`, `--dv`, ...
    Flags,
    /// A checkpoint file: errors name `settings.population` in that file.
    Checkpoint(&'a std::path::Path),
}

impl Origin<'_> {
    fn name(&self, flag: &str, field: &str) -> String {
        match self {
            Origin::Flags => flag.to_string(),
            Origin::Checkpoint(p) => format!("{}: settings.{field}", p.display()),
        }
    }
}

/// Checks every setting of `s` against `p`; errors are user errors (exit 2) naming the
/// flag (or checkpoint field), the value and the allowed range.
pub fn check_settings(s: &OptimizeSettings, p: &Params, origin: Origin) -> anyhow::Result<()> {
    let n = |flag: &str, field: &str| origin.name(flag, field);
    let bad = |flag: &str, field: &str, v: String, allowed: String| {
        Err(usage(format!("{}: {v} is not allowed ({allowed})", n(flag, field))))
    };
    if s.scenarios.is_empty() {
        return bad("--scenario", "scenarios", "[]".into(), "at least one scenario".into());
    }
    if let Some(legs) = &s.route {
        for l in legs {
            p.scenario(&l.scenario).map_err(|e| usage(format!("{}: {e}", n("--route", "route"))))?;
        }
        crate::design::ensemble::check_route(legs).map_err(|e| usage(format!("{}: {e}", n("--route", "route"))))?;
        let names: Vec<&str> = legs.iter().map(|l| l.scenario.as_str()).chain([ROUTE_ENTRY]).collect();
        if s.scenarios.iter().map(String::as_str).ne(names.iter().copied()) {
            return bad("--route", "scenarios", format!("{:?}", s.scenarios), format!("{names:?} for this route"));
        }
    }
    if let Some(r) = &s.robust {
        if !(2..=MAX_ROBUST).contains(&r.realisations) {
            return bad("--robust", "robust.realisations", r.realisations.to_string(), format!("2..={MAX_ROBUST}"));
        }
    }
    for (k, entry) in s.scenarios.iter().enumerate() {
        let name = s.scenario_of(entry);
        p.scenario(name).map_err(|e| usage(format!("{}: {e}", n("--scenario", "scenarios"))))?;
        if s.scenarios[..k].iter().any(|o| o.eq_ignore_ascii_case(entry)) {
            return bad("--scenario", "scenarios", entry.clone(), "each scenario once".into());
        }
    }
    if let Some(m) = s.stability_margin {
        if !(m.is_finite() && (1.0..=2.0).contains(&m)) {
            return bad(
                "--stability-margin",
                "stability_margin",
                crate::params::fmt_num(m),
                "0 (no check) or 1 <= value <= 2".into(),
            );
        }
    }
    if let Some(t) = s.stability_threshold {
        if !(t.is_finite() && (1e-5..=0.05).contains(&t)) {
            return bad(
                "--stability-threshold",
                "stability_threshold",
                crate::params::fmt_num(t),
                "1e-5 <= value <= 0.05 (m)".into(),
            );
        }
    }
    if !(4..=MAX_POPULATION).contains(&s.population) {
        return bad("--pop", "population", s.population.to_string(), format!("4..={MAX_POPULATION}"));
    }
    if !(1..=MAX_GENERATIONS).contains(&s.generations) {
        return bad("--generations", "generations", s.generations.to_string(), format!("1..={MAX_GENERATIONS}"));
    }
    if let Some(g) = s.hv_stall_generations {
        if !(1..=MAX_GENERATIONS).contains(&g) {
            return bad(
                "--hv-stall",
                "hv_stall_generations",
                g.to_string(),
                format!("1..={MAX_GENERATIONS} generations"),
            );
        }
    }
    if !(s.hv_stall_tolerance.is_finite() && s.hv_stall_tolerance >= 0.0) {
        return bad("--hv-stall", "hv_stall_tolerance", fmt(s.hv_stall_tolerance), "finite and >= 0".into());
    }
    for (flag, field, v) in [
        ("--wear-max", "wear_max", s.wear_max),
        ("--comfort-max", "comfort_max", s.comfort_max),
        ("--safety-max", "safety_max", s.safety_max),
    ] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                return bad(flag, field, fmt(v), "finite and > 0".into());
            }
        }
    }
    let speed_ok = |v: f64| v.is_finite() && v > 0.0 && v <= MAX_SPEED;
    if !speed_ok(s.v_min) {
        return bad("--vmin", "v_min", fmt(s.v_min), format!("0 < value <= {MAX_SPEED} m/s"));
    }
    if let Some(v) = s.vmax {
        if !speed_ok(v) {
            return bad("--vmax", "vmax", fmt(v), format!("0 < value <= {MAX_SPEED} m/s"));
        }
        if v < s.v_min {
            return bad("--vmax", "vmax", format!("{} m/s", fmt(v)), format!("at least --vmin = {} m/s", fmt(s.v_min)));
        }
    }
    if !(s.dv.is_finite() && s.dv > 0.0) {
        return bad("--dv", "dv", fmt(s.dv), "finite and > 0 m/s".into());
    }
    if !(s.bisect_tolerance.is_finite() && s.bisect_tolerance > 0.0) {
        return bad("--speed-search", "bisect_tolerance", fmt(s.bisect_tolerance), "finite and > 0 m/s".into());
    }
    if let Some(t) = s.threads {
        if !(1..=MAX_THREADS).contains(&t) {
            return bad("--threads", "threads", t.to_string(), format!("1..={MAX_THREADS}"));
        }
    }
    // Every speed the search can try: from v_start down to v_min, each run bounded.
    for entry in &s.scenarios {
        let sc = p.scenario(s.scenario_of(entry))?;
        let v_start = s.vmax.unwrap_or(sc.speed);
        let v_min = s.v_min.min(v_start);
        if s.speed_search == SpeedMode::Step && !((v_start - v_min) / s.dv < MAX_STEP_TRIALS as f64) {
            return bad(
                "--dv",
                "dv",
                format!("{} m/s", fmt(s.dv)),
                format!(
                    "a step giving at most {MAX_STEP_TRIALS} speeds from {} m/s down to {} m/s on {}, i.e. >= {} m/s",
                    fmt(v_start),
                    fmt(v_min),
                    sc.name,
                    fmt((v_start - v_min) / (MAX_STEP_TRIALS - 1) as f64)
                ),
            );
        }
        for (flag, field, v) in [("--vmax", "vmax", v_start), ("--vmin", "v_min", v_min)] {
            let at = |e: crate::params::ParamError| {
                usage(format!("{} = {} m/s on {}: {e}", n(flag, field), fmt(v), sc.name))
            };
            let run = limits::check_run(p, v).map_err(at)?;
            // One generation is one batch of `population` runs on one track.
            let lanes = vec![run; s.population];
            limits::check_batch(limits::track_bytes(p, run.track_length), 1, &lanes).map_err(at)?;
        }
    }
    Ok(())
}
