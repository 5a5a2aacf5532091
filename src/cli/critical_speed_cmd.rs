//! `bogieopt critical-speed`: the nonlinear critical speed of a wheelset disturbed
//! laterally on ideal track (hunting), by default on the real S1002/UIC60 profiles: by
//! GENSYS's speed ramp (default) or by a bracketed grid of constant-speed lanes. Both are in
//! `study::critical`.

use super::args::{parse_damping, parse_finite, parse_positive};
use super::run_options::ExecOptions;
use super::study_io::{cli_err, evaluator, write_chart};
use super::usage;
use crate::batch::Backend;
use crate::io::write_atomic;
use crate::study::critical::{critical_speed, critical_speed_ramp, ramp_candidate, CriticalSpec, RampSpec};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Runs from the disturbed state at --v-max, held for --settle m, then the speed falls
    /// to --v-min (GENSYS) at --ramp, --ramp/2 and --ramp/4 m/s²; each reads where |y| last
    /// exceeds --threshold, and the three readings are extrapolated to a ramp of zero.
    /// Runs on the scalar reference (--backend, --precision and --adapter are refused).
    Ramp,
    /// Every speed a constant-speed lane from the disturbance, judged over --window m
    /// after --settle m; a coarse grid every --step, then brackets narrowed to --tolerance.
    Grid,
}

#[derive(Args, Debug)]
pub struct CriticalSpeedArgs {
    /// Search method: ramp (GENSYS's speed ramp, three rates) or grid (lockstep lanes at
    /// constant speeds, bracketed).
    #[arg(long, value_enum, default_value = "ramp")]
    pub method: Method,
    /// Deceleration of the ramp method's fastest ramp, m/s² (it also runs a half and a
    /// quarter of it, and extrapolates the three readings to a ramp of zero).
    #[arg(long, value_name = "M_PER_S2", default_value_t = 0.5, value_parser = parse_positive)]
    pub ramp: f64,
    /// Track length of one block of the ramp method's envelope (the largest |y| per block), m.
    #[arg(long, value_name = "M", default_value_t = 50.0, value_parser = parse_positive)]
    pub envelope: f64,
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
    /// Vehicle model: wheelset (the paper's) or bogie (two wheelsets in a free frame,
    /// `[bogie]`; both wheelsets and the frame are displaced by --disturbance).
    #[arg(long, value_name = "wheelset|bogie")]
    pub model: Option<String>,
    /// Lateral displacement of the wheelset at t = 0, m.
    #[arg(long, value_name = "M", default_value_t = 0.005, value_parser = parse_finite, allow_hyphen_values = true)]
    pub disturbance: f64,
    /// Lowest speed: of the coarse grid, or where the ramp ends, m/s.
    #[arg(long, value_name = "M_PER_S", default_value_t = 10.0, value_parser = parse_positive)]
    pub v_min: f64,
    /// Highest speed: of the coarse grid, or where the ramp starts, m/s.
    #[arg(long, value_name = "M_PER_S", default_value_t = 100.0, value_parser = parse_positive)]
    pub v_max: f64,
    /// Spacing of the coarse grid (grid method), m/s.
    #[arg(long, value_name = "M_PER_S", default_value_t = 2.5, value_parser = parse_positive)]
    pub step: f64,
    /// Settling run: before the judged window (grid), or at --v-max before the ramp, m.
    #[arg(long, value_name = "M", default_value_t = 500.0, value_parser = parse_finite)]
    pub settle: f64,
    /// Judged window after settling (grid method), m.
    #[arg(long, value_name = "M", default_value_t = 100.0, value_parser = parse_positive)]
    pub window: f64,
    /// Largest |y| that still counts as returned to the centre, m.
    #[arg(long, value_name = "M", default_value_t = 5e-4, value_parser = parse_positive)]
    pub threshold: f64,
    /// Width of the final bracket around the critical speed (grid method), m/s.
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
    if let Some(m) = &a.model {
        base.vehicle.model = m.parse().map_err(|e| usage(format!("--model: {e}")))?;
    }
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
    let ramp = RampSpec { deceleration: a.ramp, envelope: a.envelope };
    // Outputs are checked before the runs (before: a missing folder failed after them).
    if let Some(p) = &a.output {
        crate::io::check_writable(p, "--output")?;
    }
    if let Some(dir) = &a.plots {
        crate::io::check_folder(dir, "--plots")?;
    }
    // The ramp runs on the scalar reference: a backend asked for is refused, not ignored.
    if a.method == Method::Ramp {
        for (flag, given) in [
            ("--backend", a.exec.backend.is_some()),
            ("--precision", a.exec.precision.is_some()),
            ("--adapter", a.exec.adapter.is_some()),
        ] {
            if given {
                return Err(usage(format!(
                    "{flag}: the ramp method runs on the scalar reference (one lane whose speed changes); use --method grid to choose a backend"
                )));
            }
        }
    }
    let start = std::time::Instant::now();
    let (r, backend) = match a.method {
        Method::Grid => {
            crate::study::critical::run_params(&spec, &base).map_err(cli_err)?;
            let backend = a.exec.backend(Backend::Simd)?;
            let grid = ((a.v_max - a.v_min) / a.step) as u64 + 1;
            let (bar, mut eval) = evaluator(&a.exec, backend, grid + 14)?;
            let r = critical_speed(&spec, &base, &mut eval).map_err(cli_err)?;
            bar.finish_and_clear();
            (r, backend)
        }
        Method::Ramp => {
            // Three ramps (a, a/2, a/4): the bar counts simulated seconds over all three.
            let mut total = 0.0;
            for r in ramp.rates() {
                let c = ramp_candidate(&spec, &r, &base).map_err(cli_err)?;
                total += c.steps() as f64 * c.params.integration.dt;
            }
            let bar = super::progress::bar(total.ceil() as u64, "s simulated");
            let every = base.integration.record_interval;
            let mut ev = crate::batch::Evaluator::new(Backend::Scalar, Some(1))?;
            let mut trace = |c: &crate::sim::Candidate, sink: &mut dyn FnMut(&crate::sim::TraceRow)| {
                let mut tick = 0u32;
                let mut feed = |row: &crate::sim::TraceRow| {
                    tick = tick.wrapping_add(1);
                    if tick.is_multiple_of(4096) {
                        bar.inc((4096.0 * every).round() as u64);
                    }
                    sink(row)
                };
                ev.trace(c, Some(&mut feed))
            };
            let r = critical_speed_ramp(&spec, &ramp, &base, &mut trace).map_err(cli_err)?;
            bar.finish_and_clear();
            (r, Backend::Scalar)
        }
    };
    let wall = start.elapsed().as_secs_f64();
    // The linear critical speed of the same design beside it (the centred equilibrium's
    // eigenvalues, `bogieopt stability`; milliseconds): a nonlinear reading far below it is
    // a small-amplitude motion the threshold counted, not the loss of linear stability.
    let linear = {
        let n = ((a.v_max - a.v_min).ceil() as usize + 1).clamp(2, 1000);
        let speeds = (0..n).map(|k| a.v_min + (a.v_max - a.v_min) * k as f64 / (n - 1) as f64).collect();
        let spec = crate::study::stability::StabilitySpec {
            scenario: a.scenario.clone(),
            dampers: a.damping,
            speeds,
            creep: Default::default(),
        };
        match crate::study::stability::stability(&spec, &base) {
            Ok(s) => s.critical_speed.map(|v| (v, s.critical_mode.map(|m| m.frequency_hz).unwrap_or(f64::NAN))),
            Err(e) => {
                crate::errln!("(no linear critical speed: {e})");
                None
            }
        }
    };
    let frequency = r.frequency_at_critical();
    if let Some(p) = &a.output {
        // Grid: one row per speed evaluated. Ramp: one row per envelope block (its mean
        // speed and largest |y|; the flange fraction is not tracked, NaN).
        // The ramp's rows also carry the block's amplitude and frequency (empty for the grid).
        let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
        let mut s =
            String::from("speed_m_s,max_lateral_m,flange_contact_fraction,hunting,status,amplitude_m,frequency_hz\n");
        for q in &r.points {
            s += &format!(
                "{},{},{},{},{},{},{}\n",
                q.speed,
                q.max_lateral,
                q.flange_contact_fraction,
                q.hunting,
                q.status.replace(',', ";"),
                opt(q.amplitude),
                opt(q.frequency_hz)
            );
        }
        write_atomic(p, s.as_bytes())?;
    }
    if !a.json && !r.ramp_readings.is_empty() {
        for (d, v) in &r.ramp_readings {
            match v {
                Some(v) => crate::outln!("ramp {d} m/s²: |y| last above the threshold at {v:.2} m/s"),
                None => crate::outln!("ramp {d} m/s²: no hunting after the settling run"),
            }
        }
        let slowest = r.ramp_readings.last().and_then(|(_, v)| *v);
        if r.stable_below.is_some() && r.critical_speed != slowest {
            crate::outln!("extrapolated to a ramp of zero (Aitken's Δ² of the three readings):");
        } else if r.stable_below.is_some() {
            crate::outln!("the readings do not converge geometrically: the slowest ramp's reading stands:");
        }
    }
    if a.json {
        let pts: Vec<_> = r
            .points
            .iter()
            .map(|q| {
                json!({"speed": q.speed, "max_lateral": if q.max_lateral.is_finite() { json!(q.max_lateral) } else { json!(null) },
                    "flange_contact_fraction": q.flange_contact_fraction, "hunting": q.hunting, "status": q.status,
                    "amplitude": q.amplitude.filter(|v| v.is_finite()), "frequency_hz": q.frequency_hz})
            })
            .collect();
        let method = match a.method {
            Method::Ramp => json!({"name": "ramp", "deceleration": a.ramp, "envelope": a.envelope}),
            Method::Grid => json!({"name": "grid", "step": a.step, "tolerance": a.tolerance}),
        };
        let v = json!({"critical_speed": r.critical_speed, "stable_below": r.stable_below,
            "hunting_frequency_hz": frequency,
            "linear_critical_speed": linear.map(|l| l.0), "linear_frequency_hz": linear.map(|l| l.1),
            "method": method, "ramp_readings": r.ramp_readings.iter().map(|(d, v)| json!({"deceleration": d, "speed": v})).collect::<Vec<_>>(),
            "v_min": a.v_min, "v_max": a.v_max, "scenario": a.scenario, "geometry": a.geometry, "disturbance": a.disturbance,
            "threshold": a.threshold, "settle": a.settle, "window": a.window, "points": pts,
            "units": {"critical_speed": "m/s", "stable_below": "m/s", "linear_critical_speed": "m/s",
                "hunting_frequency_hz": "Hz", "amplitude": "m (half peak-to-peak of y per ramp block)", "disturbance": "m", "threshold": "m",
                "settle": "m", "window": "m", "max_lateral": "m", "deceleration": "m/s^2", "envelope": "m"}});
        crate::outln!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        match (r.critical_speed, r.stable_below) {
            (Some(v), Some(s)) if a.method == Method::Ramp => {
                crate::outln!("critical speed {v:.2} m/s (the slowest ramp's motion had died by {s:.2} m/s)")
            }
            (Some(v), Some(s)) => {
                crate::outln!("critical speed {v:.2} m/s (stable at {s:.2} m/s, hunting from {v:.2} m/s)")
            }
            (Some(v), None) => crate::outln!("hunting already at the lowest speed tried, {v:.2} m/s: lower --v-min"),
            (None, Some(s)) => crate::outln!("no hunting up to {s:.2} m/s: raise --v-max"),
            (None, None) => crate::outln!("no speed evaluated"),
        }
        if let Some(f) = frequency {
            crate::outln!("hunting frequency just above it: {f:.2} Hz");
        }
        match linear {
            Some((v, f)) => crate::outln!(
                "linear critical speed of the centred equilibrium (`bogieopt stability`): {v:.2} m/s at {f:.2} Hz"
            ),
            None => crate::outln!("the centred equilibrium is linearly stable from {} to {} m/s", a.v_min, a.v_max),
        }
    }
    match a.method {
        Method::Grid => crate::errln!("{} speeds in {wall:.2} s on backend {}", r.points.len(), backend.name()),
        Method::Ramp => crate::errln!("three ramp runs in {wall:.2} s on the scalar reference"),
    }
    if let Some(dir) = &a.plots {
        let title =
            format!("Hunting of a wheelset disturbed by {} mm ({}, {})", a.disturbance * 1e3, a.scenario, a.geometry);
        let envelope = (a.method == Method::Ramp).then_some(a.envelope);
        let chart = crate::report::study_plots::critical_speed(&r, a.threshold, envelope, linear.map(|l| l.0), &title);
        write_chart(dir, "critical_speed", chart)?;
    }
    Ok(())
}
