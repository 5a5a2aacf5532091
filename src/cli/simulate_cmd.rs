//! `bogieopt simulate`: one run.

use super::args::{parse_damping, parse_positive};
use super::run_options::RunOptions;
use super::usage;
use crate::io::write_atomic;
use crate::sim::{Candidate, Outcome, TraceRow};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// Operating scenario (paper Table 3): P1 tangent, P2..P5 curves.
    #[arg(long, default_value = "P1")]
    pub scenario: String,
    /// Dampers CX,CY,CZ per axle box, N s/m (default: the paper's initial guess 1e5,1e3,1e5).
    #[arg(long, value_name = "CX,CY,CZ", value_parser = parse_damping, allow_hyphen_values = true)]
    pub damping: Option<[f64; 3]>,
    /// Forward speed, m/s (default: the scenario's speed from Table 3).
    #[arg(long, value_name = "M_PER_S", value_parser = parse_positive, allow_hyphen_values = true)]
    pub speed: Option<f64>,
    /// Seed of the track irregularity realisation.
    #[arg(long, value_parser = super::args::parse_seed, allow_hyphen_values = true)]
    pub seed: Option<u64>,
    /// Write the time series (every record_interval) to this CSV file.
    #[arg(long, value_name = "FILE.csv")]
    pub trace: Option<PathBuf>,
    /// Write the run's trace as a chart (PNG and SVG) into this folder: the lateral
    /// displacement (mm) and yaw (mrad) of every body and the wheels' wear numbers (N)
    /// against the distance run (m), the flange clearance marked. Records the scalar
    /// reference run, as --trace.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub exec: super::run_options::ExecOptions,
    #[command(flatten)]
    pub run: RunOptions,
}

pub fn run(a: SimulateArgs) -> anyhow::Result<()> {
    let params = Arc::new(a.run.params()?);
    let mut c = Candidate::new(params.clone(), &a.scenario)?;
    if let Some(d) = a.damping {
        c.dampers = d;
    }
    if let Some(v) = a.speed {
        c.speed = v;
    }
    if let Some(s) = a.seed {
        c.seed = s;
    }
    c.validate()?;
    if let Some(path) = &a.trace {
        crate::io::check_writable(path, "--trace")?;
    }
    if let Some(dir) = &a.plots {
        crate::io::check_folder(dir, "--plots")?;
    }
    let start = Instant::now();
    let mut rows: Vec<TraceRow> = Vec::new();
    let mut evaluator = a.exec.evaluator(crate::batch::Backend::Scalar)?;
    let traced = a.trace.is_some() || a.plots.is_some();
    let outcome = if traced {
        if evaluator.backend() != crate::batch::Backend::Scalar {
            let flag = if a.trace.is_some() { "--trace" } else { "--plots" };
            return Err(usage(format!("{flag} records the scalar reference run: use it with --backend scalar")));
        }
        let mut push = |r: &TraceRow| rows.push(*r);
        evaluator.trace(&c, Some(&mut push))?
    } else {
        evaluator.evaluate(std::slice::from_ref(&c), None)?.remove(0)
    };
    let wall = start.elapsed().as_secs_f64();
    let bogie = c.params.vehicle.model == crate::params::Model::Bogie;
    if let Some(path) = &a.trace {
        write_atomic(path, trace_csv(&rows, bogie).as_bytes())?;
    }
    if let Some(dir) = &a.plots {
        // The clearance to the flange (m), where there is a flange (the profiles' own, or
        // the flange spring's gap unless it has no stiffness).
        let p = &c.params;
        let flanged = p.contact.geometry == crate::params::Geometry::Profile || p.flange.stiffness > 0.0;
        let gap = if flanged { crate::sim::setup::flange_clearance(p).ok() } else { None };
        let title = format!(
            "{} at {} m/s, dampers {:.3e} / {:.3e} / {:.3e} N s/m, {}, {:?} geometry, seed {}: {}",
            c.scenario.name,
            c.speed,
            c.dampers[0],
            c.dampers[1],
            c.dampers[2],
            if bogie { "bogie" } else { "wheelset" },
            c.params.contact.geometry,
            c.seed,
            outcome.status.label()
        );
        let t = &c.params.track;
        let window = (t.run_in, t.run_in + t.length);
        let chart = crate::report::study_plots::trace(&rows, bogie, gap, window, &title);
        super::study_io::write_chart(dir, "trace", chart)?;
    }
    if a.json {
        crate::outln!("{}", serde_json::to_string_pretty(&outcome_json(&c, &outcome, wall))?);
    } else {
        print_table(&c, &outcome, wall);
    }
    Ok(())
}

/// The JSON object of one outcome, echoing the settings actually used.
pub fn outcome_json(c: &Candidate, o: &Outcome, wall: f64) -> serde_json::Value {
    let p = &c.params;
    let mut v = json!({
        "scenario": c.scenario.name,
        "wear": finite_or_null(o.wear),
        "comfort": finite_or_null(o.comfort),
        "safety": finite_or_null(o.safety),
        "safety_limit": o.safety_limit,
        "status": o.status.label(),
        "max_lateral_displacement": o.max_lateral_displacement,
        "flange_contact_fraction": o.flange_contact_fraction,
        "peak_flange_force": o.peak_flange_force,
        "instability_rms": finite_or_null(o.instability_rms),
        "instability_limit": 0.5 * o.safety_limit,
        "max_y_over_q": finite_or_null(o.max_y_over_q),
        "nadal_limit": o.nadal_limit,
        "steps": o.steps,
        "dt": p.integration.dt,
        "grid": format!("{}x{}", p.contact.grid_nx, p.contact.grid_ny),
        "bound": p.contact.bound,
        "geometry": p.contact.geometry,
        "speed": c.speed,
        "damping": c.dampers,
        "seed": c.seed,
        "irregularity": p.track.vertical.as_text(),
        "lateral_amplitude": p.track.lateral_amplitude,
        "rails": p.track.rails,
        "run_in": p.track.run_in,
        "length": p.track.length,
        "wall_time_s": wall,
        "speed_ramp": p.integration.speed_ramp,
        "units": {"wear": "N", "comfort": "m/s^2", "safety": "N", "instability_rms": "N", "max_y_over_q": "-", "max_lateral_displacement": "m", "speed": "m/s", "speed_ramp": "m/s^2", "damping": "N s/m", "dt": "s", "y": "m", "yaw": "rad"},
    });
    v["wear_flange"] = finite_or_null(o.wear_flange);
    v["units"]["wear_flange"] = json!("N");
    v["flange_mu"] = json!(crate::sim::setup::flange_friction(p));
    super::run_options::add_bodies_json(&mut v, o);
    v
}

fn finite_or_null(v: f64) -> serde_json::Value {
    if v.is_finite() {
        json!(v)
    } else {
        serde_json::Value::Null
    }
}

fn print_table(c: &Candidate, o: &Outcome, wall: f64) {
    let p = &c.params;
    crate::outln!(
        "scenario {} | V = {} m/s | Cx, Cy, Cz = {:e}, {:e}, {:e} N s/m | seed {} | dt {} s | grid {}x{}",
        c.scenario.name,
        c.speed,
        c.dampers[0],
        c.dampers[1],
        c.dampers[2],
        c.seed,
        p.integration.dt,
        p.contact.grid_nx,
        p.contact.grid_ny
    );
    crate::outln!("  status                  {}", o.status.label());
    crate::outln!("  wear     Γw             {:.4} N", o.wear);
    if o.wear_flange > 0.0 {
        crate::outln!("           flange's part  {:.4} N   (rms of the flange's creep work alone)", o.wear_flange);
    }
    crate::outln!("  comfort  Γc             {:.4} m/s²", o.comfort);
    crate::outln!("  safety   Γs             {:.1} N   (limit {:.1} N)", o.safety, o.safety_limit);
    crate::outln!(
        "  instability rms ΣY      {:.1} N   (EN 14363 limit {:.1} N)",
        o.instability_rms,
        0.5 * o.safety_limit
    );
    if let Some(limit) = o.nadal_limit {
        crate::outln!("  Y/Q (2 m mean)          {:.3}     (Nadal limit {limit:.3})", o.max_y_over_q);
    } else {
        crate::outln!("  Y/Q (2 m mean)          {:.3}     (no flange profile: Nadal not assessed)", o.max_y_over_q);
    }
    crate::outln!("  max |y|                 {:.4} mm", o.max_lateral_displacement * 1e3);
    if let Some(b) = &o.bogie {
        let names = ["leading wheelset", "trailing wheelset", "frame"];
        for (name, body) in names.iter().zip(b.wheelsets.iter().chain([&b.frame])) {
            crate::outln!(
                "  {name:<17}       y mean {:+.3} mm, max |y| {:.3} mm; yaw mean {:+.3} mrad, max |yaw| {:.3} mrad",
                body.y.mean * 1e3,
                body.y.max * 1e3,
                body.yaw.mean * 1e3,
                body.yaw.max * 1e3
            );
            if let (Some(w), Some(share), Some(sf)) = (body.wear, body.wear_share, body.safety) {
                crate::outln!(
                    "                          Γw {w:.4} N ({:.1} % of the bogie's; flange's part {:.4} N), Γs {sf:.1} N",
                    share * 100.0,
                    body.wear_flange.unwrap_or(0.0)
                );
            }
        }
    }
    crate::outln!(
        "  flange contact          {:.1} % of the window, peak {:.1} N",
        o.flange_contact_fraction * 100.0,
        o.peak_flange_force
    );
    crate::outln!("  {} steps in {:.2} s", o.steps, wall);
}

/// CSV of trace rows; columns in SI units, wheel L then R. In the bogie model (`bogie`)
/// the wheelset columns are the leading wheelset's, followed by the trailing wheelset's
/// coordinates, wear numbers and ΣY (`trail_*`) and the frame's coordinates (`frame_*`).
pub fn trace_csv(rows: &[TraceRow], bogie: bool) -> String {
    let mut s = String::from(
        "t_s,s_m,x_m,y_m,z_m,psi_rad,phi_rad,xi_L,xi_R,eta_L,eta_R,spin_L_per_m,spin_R_per_m,N_L_N,N_R_N,Fx_L_N,Fx_R_N,Fy_L_N,Fy_R_N,Mz_L_Nm,Mz_R_Nm,Tgamma_L_N,Tgamma_R_N,flange_L_N,flange_R_N,sumY_N",
    );
    if bogie {
        s.push_str(",trail_x_m,trail_y_m,trail_z_m,trail_psi_rad,trail_phi_rad,trail_Tgamma_L_N,trail_Tgamma_R_N,trail_sumY_N,frame_y_m,frame_z_m,frame_roll_rad,frame_pitch_rad,frame_yaw_rad");
    }
    s.push('\n');
    for r in rows {
        let o = &r.out;
        let q = &r.state.q;
        let vals = [
            r.t,
            r.s,
            q[0],
            q[1],
            q[2],
            q[3],
            q[4],
            o.xi[0],
            o.xi[1],
            o.eta[0],
            o.eta[1],
            o.spin[0],
            o.spin[1],
            o.normal[0],
            o.normal[1],
            o.creep[0].fx,
            o.creep[1].fx,
            o.creep[0].fy,
            o.creep[1].fy,
            o.creep[0].mz,
            o.creep[1].mz,
            o.wear[0],
            o.wear[1],
            o.flange_force[0],
            o.flange_force[1],
            o.sum_y,
        ];
        let mut vals = vals.to_vec();
        if bogie {
            let (t, to) = (&r.trailing.q, &r.trailing_out);
            vals.extend_from_slice(&[t[0], t[1], t[2], t[3], t[4], to.wear[0], to.wear[1], to.sum_y]);
            vals.extend_from_slice(&r.frame[..5]);
        }
        let line: Vec<String> = vals.iter().map(|v| format!("{v:.9e}")).collect();
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}
