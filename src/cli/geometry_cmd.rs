//! `bogieopt geometry`: one rigid contact-geometry evaluation of a wheelset on the track, the
//! whole table (`--table`), its plot (`--plot`), and the equivalent conicity against
//! amplitude (`--conicity`, EN 15302's method by default). SI units throughout.

use super::args::{parse_finite, parse_positive};
use super::usage;
use crate::geometry::conicity::{self, ConicityError, DeltaR, Method, Oscillation};
use crate::geometry::kernel::PairSource;
use crate::geometry::{
    plot::{conicity_png, geometry_png},
    ContactPoint, DeltaRDefinition, GeometryParams, GeometryTable, ProfileKind, ProfilePair,
};
use crate::io::{check_writable, write_atomic};
use clap::{Args, ValueEnum};
use serde_json::json;
use std::path::PathBuf;

/// `--method`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// EN 15302's integration method (its annex), the standard's own.
    En15302,
    /// Harmonic linearisation of Δr about y = 0 (first Fourier coefficient).
    Harmonic,
}

/// `--delta-r`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DeltaRArg {
    /// EN 15302's: the wheelset translated without roll, each wheel at its own least gap.
    Standard,
    /// With the wheelset's roll, both wheels touching (as the kernel's tables).
    Rolled,
}

#[derive(Args, Debug)]
pub struct GeometryArgs {
    /// Lateral shift of the wheelset relative to the track, y − y_r, m (positive to the left).
    #[arg(long, value_name = "M", default_value = "0", value_parser = parse_finite, allow_hyphen_values = true)]
    pub shift: f64,
    /// Yaw angle of the wheelset, rad (positive turns the front to the left).
    #[arg(long, value_name = "RAD", default_value = "0", value_parser = parse_finite, allow_hyphen_values = true)]
    pub yaw: f64,
    /// Wheel profile of both wheels: SIMPACK .prw, or plain `y z` columns in mm with z up
    /// (the EN 15302 reference files). Default: the embedded S1002 of the Manchester benchmark.
    #[arg(long, value_name = "FILE")]
    pub wheel: Option<PathBuf>,
    /// Left wheel's profile when the two differ (default: --wheel).
    #[arg(long, value_name = "FILE")]
    pub wheel_left: Option<PathBuf>,
    /// Right wheel's profile when the two differ (default: --wheel).
    #[arg(long, value_name = "FILE")]
    pub wheel_right: Option<PathBuf>,
    /// Rail profile, SIMPACK .prr or plain columns (default: the embedded UIC60, already inclined 1:40).
    #[arg(long, value_name = "FILE")]
    pub rail: Option<PathBuf>,
    /// Track gauge, m, measured 14 mm below the rail top (default 1.435).
    #[arg(long, value_name = "M", value_parser = parse_positive, allow_hyphen_values = true)]
    pub gauge: Option<f64>,
    /// Flange-back spacing of the wheelset, m (default 1.360).
    #[arg(long, value_name = "M", value_parser = parse_positive, allow_hyphen_values = true)]
    pub flange_back: Option<f64>,
    /// Inclination applied to the rail profile as read, rad (default 0: the embedded rail is
    /// already inclined 1:40; give 0.025 for an upright rail file).
    #[arg(long, value_name = "RAD", value_parser = parse_finite, allow_hyphen_values = true)]
    pub rail_incline: Option<f64>,
    /// Nominal rolling radius at the tape circle of both wheels, m (default 0.46).
    #[arg(long, value_name = "M", value_parser = parse_positive, allow_hyphen_values = true)]
    pub radius: Option<f64>,
    /// Left wheel's nominal rolling radius, m (default: --radius; 918 mm wheel: 0.459).
    #[arg(long, value_name = "M", value_parser = parse_positive, allow_hyphen_values = true)]
    pub radius_left: Option<f64>,
    /// Right wheel's nominal rolling radius, m (default: --radius).
    #[arg(long, value_name = "M", value_parser = parse_positive, allow_hyphen_values = true)]
    pub radius_right: Option<f64>,
    /// Write the whole table (y from −12 to +12 mm every 0.1 mm, zero yaw) as CSV, SI units.
    #[arg(long, value_name = "FILE.csv")]
    pub table: Option<PathBuf>,
    /// Plot the rolling-radius difference and the contact angles against y (PNG).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Equivalent conicity tan γe against amplitude (printed; with --json in the JSON).
    #[arg(long)]
    pub conicity: bool,
    /// Amplitudes of --conicity, m, comma list (default 0.0005 to 0.0075 every 0.0005).
    #[arg(long, value_name = "M,M,...", value_delimiter = ',', value_parser = parse_positive, allow_hyphen_values = true)]
    pub amplitudes: Option<Vec<f64>>,
    /// Conicity method: en15302 (the standard's integration method) or harmonic.
    #[arg(long, value_enum, default_value = "en15302")]
    pub method: MethodArg,
    /// Definition of Δr for --conicity: standard (EN 15302: no roll) or rolled (the kernel's).
    #[arg(long = "delta-r", value_enum, default_value = "standard")]
    pub delta_r: DeltaRArg,
    /// Lateral range of Δr for --conicity, m (±; the standard's amplitudes need about ±0.012).
    #[arg(long, value_name = "M", default_value = "0.015", value_parser = parse_positive, allow_hyphen_values = true)]
    pub dr_range: f64,
    /// Sampling step of Δr for --conicity, m (EN 15302 tabulates it every 0.1 mm).
    #[arg(long, value_name = "M", default_value = "0.0001", value_parser = parse_positive, allow_hyphen_values = true)]
    pub dr_step: f64,
    /// Write the conicity curve as CSV (amplitude, tan_gamma_e, turning points; SI units).
    #[arg(long, value_name = "FILE.csv")]
    pub conicity_csv: Option<PathBuf>,
    /// Plot Δr against y beside tan γe against amplitude (PNG).
    #[arg(long, value_name = "FILE.png")]
    pub conicity_plot: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

fn point_json(p: &ContactPoint) -> serde_json::Value {
    json!({"contact_angle": p.contact_angle, "rolling_radius": p.rolling_radius,
        "contact_x": p.track.x, "contact_y": p.track.y, "contact_z": p.track.z,
        "rail_u": p.rail_u, "wheel_t": p.wheel_t, "gap": p.gap,
        "curvature_a": p.curv_a, "curvature_b": p.curv_b})
}

/// The profile pair the arguments name (usage errors name the flag).
fn pair(a: &GeometryArgs) -> anyhow::Result<ProfilePair> {
    let read = |p: &Option<PathBuf>, kind: ProfileKind, flag: &'static str| {
        PairSource::profile(p.as_deref(), kind, flag).map_err(|e| usage(e.to_string()))
    };
    let mut params = GeometryParams::default();
    if let Some(g) = a.gauge {
        params.gauge = g;
    }
    if let Some(f) = a.flange_back {
        params.flange_back_spacing = f;
    }
    if let Some(r) = a.rail_incline {
        params.rail_incline = r;
    }
    if let Some(r) = a.radius {
        params.nominal_radius = r;
    }
    // The flange backs lie inside the gauge (as `[profiles]` checks).
    if !(params.flange_back_spacing >= params.gauge - 0.2 && params.flange_back_spacing <= params.gauge - 0.02) {
        return Err(usage(format!(
            "--flange-back: {} m is not allowed with --gauge {} m (between gauge − 0.2 and gauge − 0.02 m)",
            params.flange_back_spacing, params.gauge
        )));
    }
    let rail = read(&a.rail, ProfileKind::Rail, "--rail")?;
    let both = read(&a.wheel, ProfileKind::Wheel, "--wheel")?;
    let left = match &a.wheel_left {
        Some(_) => Some(read(&a.wheel_left, ProfileKind::Wheel, "--wheel-left")?),
        None => None,
    };
    let right = match &a.wheel_right {
        Some(_) => Some(read(&a.wheel_right, ProfileKind::Wheel, "--wheel-right")?),
        None => None,
    };
    let radius = [a.radius_left.unwrap_or(params.nominal_radius), a.radius_right.unwrap_or(params.nominal_radius)];
    let (lflag, rflag) = (
        if a.wheel_left.is_some() { "--wheel-left" } else { "--wheel" },
        if a.wheel_right.is_some() { "--wheel-right" } else { "--wheel" },
    );
    let bad = |e: crate::geometry::GeometryError| {
        let msg = e.to_string();
        // Name the flag (the library names its field or the profile).
        let flag = if msg.starts_with("wheel profile") {
            Some("--wheel")
        } else if msg.starts_with("left wheel profile") {
            Some(lflag)
        } else if msg.starts_with("right wheel profile") {
            Some(rflag)
        } else if msg.starts_with("rail profile") {
            Some("--rail")
        } else {
            None
        };
        let msg = msg.replace("`radius_left`", "--radius-left").replace("`radius_right`", "--radius-right");
        usage(match flag {
            Some(f) => format!("{f}: {msg}"),
            None => msg,
        })
    };
    if left.is_none() && right.is_none() && radius[0] == radius[1] {
        params.nominal_radius = radius[0];
        return ProfilePair::new(&both, &rail, params).map_err(bad);
    }
    let l = left.as_ref().unwrap_or(&both);
    let r = right.as_ref().unwrap_or(&both);
    ProfilePair::asymmetric([l, r], &rail, params, radius).map_err(bad)
}

/// The conicity curve: (amplitude, result) per amplitude.
type Curve = Vec<(f64, Result<Oscillation, ConicityError>)>;

fn conicity_curve(dr: &DeltaR, method: Method, amplitudes: &[f64]) -> Curve {
    amplitudes
        .iter()
        .map(|&amp| {
            let r = match method {
                Method::En15302 => conicity::en15302(dr, amp),
                Method::Harmonic => {
                    if amp <= -dr.y0 && amp <= dr.y_end() {
                        let t = conicity::harmonic_linearisation(|y| dr.value(y), amp);
                        Ok(Oscillation { tan_gamma_e: t, y_left: -amp, y_right: amp, centre: 0.0 })
                    } else {
                        Err(ConicityError::OutOfRange { amplitude: amp, y0: dr.y0, y1: dr.y_end() })
                    }
                }
            };
            (amp, r)
        })
        .collect()
}

fn curve_csv(curve: &Curve) -> String {
    let mut s = String::from("amplitude,tan_gamma_e,y_left,y_right,centre\n");
    for (amp, r) in curve {
        match r {
            Ok(o) => {
                s.push_str(&format!("{amp:e},{:e},{:e},{:e},{:e}\n", o.tan_gamma_e, o.y_left, o.y_right, o.centre))
            }
            Err(_) => s.push_str(&format!("{amp:e},,,,\n")),
        }
    }
    s
}

pub fn run(a: GeometryArgs) -> anyhow::Result<()> {
    if !(a.shift.abs() <= 0.02) {
        return Err(usage(format!("--shift: {} m is not allowed (|shift| <= 0.02 m)", a.shift)));
    }
    if !(a.yaw.abs() <= 0.05) {
        return Err(usage(format!("--yaw: {} rad is not allowed (|yaw| <= 0.05 rad)", a.yaw)));
    }
    if !(a.dr_range <= 0.03) {
        return Err(usage(format!("--dr-range: {} m is not allowed (<= 0.03 m)", a.dr_range)));
    }
    if !(a.dr_step <= 0.001 && a.dr_step * 2.0 <= a.dr_range) {
        return Err(usage(format!(
            "--dr-step: {} m is not allowed (<= 0.001 m and at most half of --dr-range)",
            a.dr_step
        )));
    }
    let amplitudes = a.amplitudes.clone().unwrap_or_else(conicity::default_amplitudes);
    if amplitudes.is_empty() || amplitudes.len() > 10_000 {
        return Err(usage(format!("--amplitudes: {} values are not allowed (1 to 10000)", amplitudes.len())));
    }
    if let Some(&bad) = amplitudes.iter().find(|&&v| v > a.dr_range) {
        return Err(usage(format!("--amplitudes: {bad} m is not allowed (<= --dr-range, {} m)", a.dr_range)));
    }
    let want_conicity = a.conicity || a.conicity_csv.is_some() || a.conicity_plot.is_some();
    // Every output is checked before any work (a folder, a missing folder, a read-only file).
    for (p, flag) in [
        (&a.table, "--table"),
        (&a.plot, "--plot"),
        (&a.conicity_csv, "--conicity-csv"),
        (&a.conicity_plot, "--conicity-plot"),
    ] {
        if let Some(p) = p {
            check_writable(p, flag)?;
        }
    }
    let pair = pair(&a)?;
    // No contact at a shift is a user error: the shift or the mounting (gauge, flange
    // backs) puts a wheel beside its rail.
    let s = pair.solve(a.shift, a.yaw, 0.0).map_err(|e| {
        usage(format!(
            "--shift {} m, --yaw {} rad: {e} (with the gauge {} m and the flange backs {} m: a smaller --shift, or a mounting that puts the wheels on the rails)",
            a.shift,
            a.yaw,
            a.gauge.unwrap_or(GeometryParams::default().gauge),
            a.flange_back.unwrap_or(GeometryParams::default().flange_back_spacing)
        ))
    })?;
    let wheel_json = |w: &crate::geometry::WheelContact| {
        let mut v = point_json(w.active());
        v["two_point"] = json!(w.two_point(1e-6));
        v["tread"] = w.tread.as_ref().map(point_json).unwrap_or(serde_json::Value::Null);
        v["flange"] = w.flange.as_ref().map(point_json).unwrap_or(serde_json::Value::Null);
        v
    };
    let mut out = json!({"shift": a.shift, "yaw": a.yaw, "roll": s.roll, "z": s.z,
        "left": wheel_json(&s.left), "right": wheel_json(&s.right),
        "radius": {"left": pair.radius[0], "right": pair.radius[1]},
        "units": {"angles": "rad", "lengths": "m", "curvatures": "1/m"},
        "frame": "track: x forward, y left, z up; z = axle height above the rail tops minus the mean nominal radius"});
    let mut texts: Vec<String> = Vec::new();
    if a.table.is_some() || a.plot.is_some() {
        let t0 = std::time::Instant::now();
        let tab = GeometryTable::build(&pair, 0.012, 1e-4, 0.0)?;
        out["table_build_s"] = json!(t0.elapsed().as_secs_f64());
        if let Some(p) = &a.table {
            write_atomic(p, tab.to_csv().as_bytes())?;
        }
        if let Some(p) = &a.plot {
            let png = geometry_png(&tab, 900, 700)?;
            write_atomic(p, &png)?;
        }
    }
    if want_conicity {
        let def = match a.delta_r {
            DeltaRArg::Standard => DeltaRDefinition::Standard,
            DeltaRArg::Rolled => DeltaRDefinition::Rolled,
        };
        let method = match a.method {
            MethodArg::En15302 => Method::En15302,
            MethodArg::Harmonic => Method::Harmonic,
        };
        let dr = pair.delta_r(def, a.dr_range, a.dr_step)?;
        let curve = conicity_curve(&dr, method, &amplitudes);
        let points: Vec<_> = curve
            .iter()
            .map(|(amp, r)| match r {
                Ok(o) => json!({"amplitude": amp, "tan_gamma_e": o.tan_gamma_e, "y_left": o.y_left,
                    "y_right": o.y_right, "centre": o.centre}),
                Err(e) => json!({"amplitude": amp, "tan_gamma_e": null, "error": e.to_string()}),
            })
            .collect();
        out["conicity"] = json!({"method": method.name(), "delta_r": def.name(),
            "equilibrium": dr.equilibrium(), "delta_r_range": [dr.y0, dr.y_end()], "delta_r_step": dr.dy,
            "points": points});
        texts.push(format!(
            "  equivalent conicity ({}, Δr {}; equilibrium y = {:+.3} mm):",
            match method {
                Method::En15302 => "EN 15302 method",
                Method::Harmonic => "harmonic linearisation",
            },
            def.name(),
            dr.equilibrium() * 1e3
        ));
        for (amp, r) in &curve {
            match r {
                Ok(o) => texts.push(format!("    ŷ {:5.2} mm: tan γe {:.4}", amp * 1e3, o.tan_gamma_e)),
                Err(_) => texts.push(format!("    ŷ {:5.2} mm: out of the Δr range", amp * 1e3)),
            }
        }
        if let Some(p) = &a.conicity_csv {
            write_atomic(p, curve_csv(&curve).as_bytes())?;
        }
        if let Some(p) = &a.conicity_plot {
            let pts: Vec<(f64, f64)> =
                curve.iter().filter_map(|(a, r)| r.as_ref().ok().map(|o| (*a, o.tan_gamma_e))).collect();
            let title = format!("tan γe ({}, Δr {})", method.name(), def.name());
            let png = conicity_png(&dr, &pts, &title, 1100, 480)?;
            write_atomic(p, &png)?;
        }
    }
    if a.json {
        crate::io::print_stdout(&(serde_json::to_string_pretty(&out)? + "\n"))?;
    } else {
        let mut text =
            format!("shift {:+.4} m, yaw {:+.4} rad: roll {:+.6e} rad, z {:+.6e} m\n", a.shift, a.yaw, s.roll, s.z);
        for (name, w) in [("left", &s.left), ("right", &s.right)] {
            let p = w.active();
            text.push_str(&format!(
                "  {name:5}: contact angle {:.5} rad, rolling radius {:.6} m, contact y {:+.6} m, z {:+.6e} m{}\n",
                p.contact_angle,
                p.rolling_radius,
                p.track.y,
                p.track.z,
                if w.two_point(1e-6) { " (two-point contact)" } else { "" }
            ));
        }
        for t in texts {
            text.push_str(&t);
            text.push('\n');
        }
        crate::io::print_stdout(&text)?;
    }
    Ok(())
}
