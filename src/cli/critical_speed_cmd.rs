//! `bogieopt critical-speed`: the nonlinear critical speed of a wheelset disturbed
//! laterally on ideal track (hunting), by default on the real S1002/UIC60 profiles. The
//! search is in `study::critical`.

use super::args::{parse_damping, parse_finite, parse_positive};
use super::batch_cmd::ExecOptions;
use super::output::write_atomic;
use super::study_io::{cli_err, evaluator, write_chart};
use super::usage;
use crate::batch::Backend;
use crate::study::critical::{critical_speed, CriticalSpec};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct CriticalSpeedArgs {
    /// Operating scenario whose vehicle and curve are used (P1: tangent track).
    #[arg(long, default_value = "P1")]
    pub scenario: String,
    /// Dampers CX,CY,CZ per axle box, N s/m (default: the paper's d0 1e5,1e3,1e5).
    #[arg(long, value_name = "CX,CY,CZ", value_parser = parse_damping, allow_hyphen_values = true)]
    pub damping: Option<[f64; 3]>,
    /// Contact geometry: profile (S1002 on UIC60 1:40, the default here), conicity or paper
    /// (the paper's constant geometry cannot hunt).
    #[arg(long, value_name = "profile|conicity|paper", default_value = "profile")]
    pub geometry: String,
    /// Lateral displacement of the wheelset at t = 0, m.
    #[arg(long, value_name = "M", default_value_t = 0.005, value_parser = parse_finite, allow_hyphen_values = true)]
    pub disturbance: f64,
    /// Lowest speed of the coarse grid, m/s.
    #[arg(long, value_name = "M_PER_S", default_value_t = 10.0, value_parser = parse_positive)]
    pub v_min: f64,
    /// Highest speed of the coarse grid, m/s.
    #[arg(long, value_name = "M_PER_S", default_value_t = 100.0, value_parser = parse_positive)]
    pub v_max: f64,
    /// Spacing of the coarse grid, m/s.
    #[arg(long, value_name = "M_PER_S", default_value_t = 2.5, value_parser = parse_positive)]
    pub step: f64,
    /// Settling run before the judged window, m.
    #[arg(long, value_name = "M", default_value_t = 500.0, value_parser = parse_finite)]
    pub settle: f64,
    /// Judged window after settling, m.
    #[arg(long, value_name = "M", default_value_t = 100.0, value_parser = parse_positive)]
    pub window: f64,
    /// Largest |y| in the window that still counts as returned to the centre, m.
    #[arg(long, value_name = "M", default_value_t = 5e-4, value_parser = parse_positive)]
    pub threshold: f64,
    /// Width of the final bracket around the critical speed, m/s.
    #[arg(long, value_name = "M_PER_S", default_value_t = 0.25, value_parser = parse_positive)]
    pub tolerance: f64,
    /// Parameter file (TOML) overriding the embedded defaults; see `bogieopt defaults`.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Every speed evaluated, as CSV (speed_m_s, max_lateral_m, flange_contact_fraction,
    /// hunting, status), written atomically.
    #[arg(long, value_name = "FILE.csv")]
    pub output: Option<PathBuf>,
    /// Write the chart (largest |y| against speed) as PNG and SVG into this folder.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub exec: ExecOptions,
}

pub fn run(a: CriticalSpeedArgs) -> anyhow::Result<()> {
    let mut base = crate::params::Params::load(a.config.as_deref())?;
    base.contact.geometry = a.geometry.parse().map_err(|e| usage(format!("--geometry: {e}")))?;
    let spec = CriticalSpec {
        scenario: a.scenario.clone(),
        dampers: a.damping,
        disturbance: a.disturbance,
        v_min: a.v_min,
        v_max: a.v_max,
        step: a.step,
        settle: a.settle,
        window: a.window,
        threshold: a.threshold,
        tolerance: a.tolerance,
    };
    crate::study::critical::run_params(&spec, &base).map_err(cli_err)?;
    let backend = a.exec.backend(Backend::Simd)?;
    let start = std::time::Instant::now();
    let grid = ((a.v_max - a.v_min) / a.step) as u64 + 1;
    let (bar, mut eval) = evaluator(&a.exec, backend, grid + 14)?;
    let r = critical_speed(&spec, &base, &mut eval).map_err(cli_err)?;
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    if let Some(p) = &a.output {
        let mut s = String::from("speed_m_s,max_lateral_m,flange_contact_fraction,hunting,status\n");
        for q in &r.points {
            s += &format!(
                "{},{},{},{},{}\n",
                q.speed,
                q.max_lateral,
                q.flange_contact_fraction,
                q.hunting,
                q.status.replace(',', ";")
            );
        }
        write_atomic(p, s.as_bytes())?;
    }
    if a.json {
        let pts: Vec<_> = r
            .points
            .iter()
            .map(|q| {
                json!({"speed": q.speed, "max_lateral": if q.max_lateral.is_finite() { json!(q.max_lateral) } else { json!(null) },
                    "flange_contact_fraction": q.flange_contact_fraction, "hunting": q.hunting, "status": q.status})
            })
            .collect();
        let v = json!({"critical_speed": r.critical_speed, "stable_below": r.stable_below,
            "scenario": a.scenario, "geometry": a.geometry, "disturbance": a.disturbance,
            "threshold": a.threshold, "settle": a.settle, "window": a.window, "points": pts,
            "units": {"critical_speed": "m/s", "stable_below": "m/s", "disturbance": "m", "threshold": "m",
                "settle": "m", "window": "m", "max_lateral": "m"}});
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        match (r.critical_speed, r.stable_below) {
            (Some(v), Some(s)) => println!("critical speed {v:.2} m/s (stable at {s:.2} m/s, hunting from {v:.2} m/s)"),
            (Some(v), None) => println!("hunting already at the lowest speed tried, {v:.2} m/s: lower --v-min"),
            (None, Some(s)) => println!("no hunting up to {s:.2} m/s: raise --v-max"),
            (None, None) => println!("no speed evaluated"),
        }
    }
    eprintln!("{} speeds in {wall:.2} s on backend {}", r.points.len(), backend.name());
    if let Some(dir) = &a.plots {
        let title =
            format!("Hunting of a wheelset disturbed by {} mm ({}, {})", a.disturbance * 1e3, a.scenario, a.geometry);
        write_chart(dir, "critical_speed", crate::report::study_plots::critical_speed(&r, a.threshold, &title))?;
    }
    Ok(())
}
