//! Reader of SIMPACK wheel (`.prw`) and rail (`.prr`) profile files.
//!
//! The format (SIMPACK's "Rail-Wheel Profile", version 1) is line based: `!` starts a comment,
//! `header.begin … header.end` holds `version` and `type` (0 rail, 1 wheel),
//! `spline.begin … spline.end` holds processing keys (`key = value`) and the data block
//! `point.begin … point.end`, one point per line: lateral `y`, vertical `z` and an optional
//! weight, in the file's length unit (`units.len.f` = length unit per metre, 1000 for mm).
//!
//! The processing keys are applied in SIMPACK's numbered order: (2) `shift.y`, `shift.z`,
//! (3) `rotate` about `x`, (4) `bound.*` (only when min < max), (5) `mirror.y`, `mirror.z`,
//! (6) `inversion` (order of the points), (7) the unit factors. `point.dist.min` and
//! `approx.smooth` are recorded; smoothing is the spline's job ([`super::spline`]).
//!
//! The result is a [`Profile`] in metres in the *profile frame* used by the whole module:
//! `u` lateral, positive towards the field side (away from the track centre), `z` positive
//! DOWNWARDS (SIMPACK's and CONTACT's convention; for a rail z = 0 is its highest point,
//! for a wheel z = 0 is the tape circle and the flange tip has z ≈ +28 mm). Points are
//! returned in increasing `u`; a profile whose `u` is not strictly monotone (an undercut)
//! cannot be a single-valued contact surface and is rejected, naming the line.

use std::fmt;

/// Which body a profile describes (SIMPACK `header.type`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProfileKind {
    Rail,
    Wheel,
}

impl fmt::Display for ProfileKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ProfileKind::Rail => "rail",
            ProfileKind::Wheel => "wheel",
        })
    }
}

/// A profile as read: points in metres, profile frame (u field-positive, z down), u increasing.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    pub kind: ProfileKind,
    /// Lateral coordinates (m), strictly increasing.
    pub u: Vec<f64>,
    /// Vertical coordinates (m), positive downwards.
    pub z: Vec<f64>,
    /// Point weights (1 where the file gives none).
    pub weight: Vec<f64>,
    /// `comment` from the file, if any.
    pub comment: String,
    /// `approx.smooth` from the file (recorded, not applied).
    pub smooth: f64,
}

/// A malformed profile file: names the line (1-based), the field and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    #[error("{source_name}: line {line}: field `{field}` = `{text}`: {allowed}")]
    Field { source_name: String, line: usize, field: String, text: String, allowed: String },
    #[error("{source_name}: line {line}: {message}")]
    Line { source_name: String, line: usize, message: String },
    #[error("{source_name}: {message}")]
    File { source_name: String, message: String },
}

struct Keys {
    version: Option<i64>,
    kind: Option<ProfileKind>,
    shift_y: f64,
    shift_z: f64,
    rotate: f64,
    bound: [f64; 4],
    mirror_y: bool,
    mirror_z: bool,
    inversion: bool,
    len_factor: f64,
    ang_factor: f64,
    comment: String,
    smooth: f64,
}

/// Parses a SIMPACK profile. `source_name` is used in error messages (a file name, or
/// "embedded S1002"); `expect` checks `header.type` when given.
pub fn parse_simpack(text: &str, source_name: &str, expect: Option<ProfileKind>) -> Result<Profile, ProfileError> {
    let name = source_name.to_string();
    let field_err = |line: usize, field: &str, text: &str, allowed: &str| ProfileError::Field {
        source_name: name.clone(),
        line,
        field: field.to_string(),
        text: text.to_string(),
        allowed: allowed.to_string(),
    };
    let mut k = Keys {
        version: None,
        kind: None,
        shift_y: 0.0,
        shift_z: 0.0,
        rotate: 0.0,
        bound: [1.0, 0.0, 1.0, 0.0],
        mirror_y: false,
        mirror_z: false,
        inversion: false,
        len_factor: 1.0,
        ang_factor: 1.0,
        comment: String::new(),
        smooth: 0.0,
    };
    #[derive(PartialEq)]
    enum Sec {
        Top,
        Header,
        Spline,
        Points,
    }
    let mut sec = Sec::Top;
    let mut saw_points = false;
    let mut raw: Vec<(f64, f64, f64, usize)> = Vec::new();
    for (i, full) in text.lines().enumerate() {
        let ln = i + 1;
        // Strip comments, but not inside a quoted string (comments of `comment = '...'`).
        let line = strip_comment(full).trim();
        if line.is_empty() {
            continue;
        }
        let lower = line.to_ascii_lowercase();
        match lower.as_str() {
            "header.begin" => {
                sec = Sec::Header;
                continue;
            }
            "header.end" | "spline.end" => {
                sec = Sec::Top;
                continue;
            }
            "spline.begin" => {
                sec = Sec::Spline;
                continue;
            }
            "point.begin" => {
                if sec != Sec::Spline {
                    return Err(ProfileError::Line {
                        source_name: name,
                        line: ln,
                        message: "`point.begin` outside `spline.begin … spline.end`".into(),
                    });
                }
                sec = Sec::Points;
                saw_points = true;
                continue;
            }
            "point.end" => {
                sec = Sec::Spline;
                continue;
            }
            _ => {}
        }
        match sec {
            Sec::Points => {
                let cols: Vec<&str> = line.split_whitespace().collect();
                if cols.len() < 2 || cols.len() > 3 {
                    return Err(ProfileError::Line {
                        source_name: name,
                        line: ln,
                        message: format!("a point needs 2 or 3 numbers (y z [weight]), found {}: `{line}`", cols.len()),
                    });
                }
                let names = ["y", "z", "weight"];
                let mut v = [0.0, 0.0, 1.0];
                for (j, c) in cols.iter().enumerate() {
                    v[j] = c
                        .parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| field_err(ln, names[j], c, "a finite number"))?;
                }
                if !(v[2] > 0.0) {
                    return Err(field_err(ln, "weight", cols[2], "> 0"));
                }
                raw.push((v[0], v[1], v[2], ln));
            }
            Sec::Header | Sec::Spline => {
                let Some((key, val)) = line.split_once('=') else {
                    return Err(ProfileError::Line {
                        source_name: name,
                        line: ln,
                        message: format!("expected `key = value`, found `{line}`"),
                    });
                };
                let key = key.trim().to_ascii_lowercase();
                let val = val.trim();
                let num = |allowed: &str| -> Result<f64, ProfileError> {
                    val.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| field_err(ln, &key, val, allowed))
                };
                let flag = || -> Result<bool, ProfileError> {
                    match val {
                        "0" => Ok(false),
                        "1" => Ok(true),
                        _ => Err(field_err(ln, &key, val, "0 or 1")),
                    }
                };
                match (sec == Sec::Header, key.as_str()) {
                    (true, "version") => {
                        let v = num("1")?;
                        if v != 1.0 {
                            return Err(field_err(ln, &key, val, "1 (the only version this reader knows)"));
                        }
                        k.version = Some(1);
                    }
                    (true, "type") => {
                        k.kind = Some(match val {
                            "0" => ProfileKind::Rail,
                            "1" => ProfileKind::Wheel,
                            _ => return Err(field_err(ln, &key, val, "0 (rail) or 1 (wheel)")),
                        })
                    }
                    (false, "shift.y") => k.shift_y = num("a finite number")?,
                    (false, "shift.z") => k.shift_z = num("a finite number")?,
                    (false, "rotate") => k.rotate = num("a finite number")?,
                    (false, "bound.y.min") => k.bound[0] = num("a finite number")?,
                    (false, "bound.y.max") => k.bound[1] = num("a finite number")?,
                    (false, "bound.z.min") => k.bound[2] = num("a finite number")?,
                    (false, "bound.z.max") => k.bound[3] = num("a finite number")?,
                    (false, "mirror.y") => k.mirror_y = flag()?,
                    (false, "mirror.z") => k.mirror_z = flag()?,
                    (false, "inversion") => k.inversion = flag()?,
                    (false, "units.len.f") => {
                        k.len_factor = num("a finite number > 0")?;
                        if !(k.len_factor > 0.0) {
                            return Err(field_err(ln, &key, val, "> 0 (length unit per metre, 1000 for mm)"));
                        }
                    }
                    (false, "units.ang.f") => {
                        k.ang_factor = num("a finite number > 0")?;
                        if !(k.ang_factor > 0.0) {
                            return Err(field_err(ln, &key, val, "> 0 (angle unit per radian)"));
                        }
                    }
                    (false, "approx.smooth") => k.smooth = num("a finite number >= 0")?,
                    (false, "comment") => k.comment = val.trim_matches('\'').to_string(),
                    (false, "point.dist.min") => {
                        num("a finite number")?;
                    }
                    // Informational keys SIMPACK writes; their values do not change the points.
                    (false, "file" | "file.mtime" | "type" | "units.len" | "units.ang") => {}
                    (true, _) => {
                        return Err(field_err(ln, &key, val, "a header key: `version` or `type`"));
                    }
                    (false, _) => {
                        return Err(field_err(
                            ln,
                            &key,
                            val,
                            "a known spline key (shift.y/z, rotate, bound.*, mirror.y/z, inversion, units.*, approx.smooth, comment, file)",
                        ));
                    }
                }
            }
            Sec::Top => {
                return Err(ProfileError::Line {
                    source_name: name,
                    line: ln,
                    message: format!("unexpected `{line}` outside the header and spline blocks"),
                });
            }
        }
    }
    if sec == Sec::Points {
        return Err(ProfileError::File { source_name: name, message: "`point.begin` without `point.end`".into() });
    }
    if k.version.is_none() {
        return Err(ProfileError::File {
            source_name: name,
            message: "missing `header.begin … version = 1 … header.end`".into(),
        });
    }
    let Some(kind) = k.kind else {
        return Err(ProfileError::File {
            source_name: name,
            message: "missing header field `type` (0 rail, 1 wheel)".into(),
        });
    };
    if let Some(e) = expect {
        if e != kind {
            return Err(ProfileError::File {
                source_name: name,
                message: format!("header `type` says {kind} profile, a {e} profile is needed here"),
            });
        }
    }
    if !saw_points || raw.len() < 4 {
        return Err(ProfileError::File {
            source_name: name,
            message: format!("needs at least 4 points in `point.begin … point.end`, found {}", raw.len()),
        });
    }
    // SIMPACK order: shift, rotate, bounds, mirror, inversion, units.
    let angle = k.rotate / k.ang_factor;
    let (sa, ca) = angle.sin_cos();
    let bounded_y = k.bound[0] < k.bound[1];
    let bounded_z = k.bound[2] < k.bound[3];
    let mut pts: Vec<(f64, f64, f64, usize)> = Vec::with_capacity(raw.len());
    for &(y, z, w, ln) in &raw {
        let (y, z) = (y + k.shift_y, z + k.shift_z);
        let (y, z) = (ca * y - sa * z, sa * y + ca * z);
        if (bounded_y && !(k.bound[0]..=k.bound[1]).contains(&y))
            || (bounded_z && !(k.bound[2]..=k.bound[3]).contains(&z))
        {
            continue;
        }
        let y = if k.mirror_y { -y } else { y };
        let z = if k.mirror_z { -z } else { z };
        pts.push((y / k.len_factor, z / k.len_factor, w, ln));
    }
    if k.inversion {
        pts.reverse();
    }
    if pts.len() < 4 {
        return Err(ProfileError::File {
            source_name: name,
            message: format!("only {} points left inside bound.y/bound.z, at least 4 needed", pts.len()),
        });
    }
    // The contact search treats the profile as a graph z(u): u must be strictly monotone.
    let increasing = pts[pts.len() - 1].0 > pts[0].0;
    if !increasing {
        pts.reverse();
    }
    for w in pts.windows(2) {
        if !(w[1].0 > w[0].0) {
            return Err(ProfileError::Line {
                source_name: name,
                line: w[1].3,
                message: format!(
                    "lateral coordinate y = {} does not continue the strictly monotone order of the previous point (line {}, y = {}): a profile with an undercut or a repeated point cannot be a contact surface",
                    w[1].0 * k.len_factor,
                    w[0].3,
                    w[0].0 * k.len_factor
                ),
            });
        }
    }
    Ok(Profile {
        kind,
        u: pts.iter().map(|p| p.0).collect(),
        z: pts.iter().map(|p| p.1).collect(),
        weight: pts.iter().map(|p| p.2).collect(),
        comment: k.comment,
        smooth: k.smooth,
    })
}

/// Reads a profile file in either format: SIMPACK (`.prw`/`.prr`, recognised by its
/// `header.begin` line) or plain columns ([`parse_columns`]).
pub fn parse_profile(text: &str, source_name: &str, kind: ProfileKind) -> Result<Profile, ProfileError> {
    if text.lines().any(|l| strip_comment(l).trim().eq_ignore_ascii_case("header.begin")) {
        parse_simpack(text, source_name, Some(kind))
    } else {
        parse_columns(text, source_name, kind)
    }
}

/// Reads a plain two-column profile: whitespace-separated pairs `y z` in millimetres, `y`
/// lateral and positive towards the field side (the wheel's flange and the rail's gauge
/// face at negative `y`), `z` positive UPWARDS; `#` or `!` starts a comment. This is the
/// layout of the EN 15302 / UIC 519 reference profiles as published (`RUIC519A.dat`,
/// `SUIC519A.dat`; `tests/data/en15302/README.md`): for a wheel `y = 0` is the tape
/// circle, `z = 0` its radius, and the radius is `r0 − z`; for a rail `z = 0` is the
/// level of the rail top the gauge is measured from. No point is moved: the profile frame
/// is the file's, with `z` turned downwards.
pub fn parse_columns(text: &str, source_name: &str, kind: ProfileKind) -> Result<Profile, ProfileError> {
    let name = source_name.to_string();
    let mut vals: Vec<(f64, usize)> = Vec::new();
    for (i, full) in text.lines().enumerate() {
        let line = full.split(['#', '!']).next().unwrap_or("");
        for tok in line.split(|c: char| c.is_whitespace() || c == ',' || c == ';').filter(|t| !t.is_empty()) {
            let v: f64 = tok.parse().map_err(|_| ProfileError::Field {
                source_name: name.clone(),
                line: i + 1,
                field: if vals.len().is_multiple_of(2) { "y".into() } else { "z".into() },
                text: tok.to_string(),
                allowed: "a number (mm)".into(),
            })?;
            if !v.is_finite() || v.abs() > 1e4 {
                return Err(ProfileError::Field {
                    source_name: name.clone(),
                    line: i + 1,
                    field: if vals.len().is_multiple_of(2) { "y".into() } else { "z".into() },
                    text: tok.to_string(),
                    allowed: "a finite coordinate within ±10 m (given in mm)".into(),
                });
            }
            vals.push((v, i + 1));
        }
    }
    if !vals.len().is_multiple_of(2) {
        return Err(ProfileError::File {
            source_name: name,
            message: format!("{} numbers: a plain profile holds pairs `y z` (mm)", vals.len()),
        });
    }
    let mut pts: Vec<(f64, f64, usize)> = vals.chunks(2).map(|p| (p[0].0 * 1e-3, -p[1].0 * 1e-3, p[0].1)).collect();
    if pts.len() < 4 {
        return Err(ProfileError::File {
            source_name: name,
            message: format!("{} points: at least 4 needed (a plain profile is pairs `y z` in mm)", pts.len()),
        });
    }
    if pts[pts.len() - 1].0 < pts[0].0 {
        pts.reverse();
    }
    for w in pts.windows(2) {
        if !(w[1].0 > w[0].0) {
            return Err(ProfileError::Line {
                source_name: name,
                line: w[1].2,
                message: format!(
                    "y = {} mm does not continue the strictly monotone order of the previous point (line {}, y = {} mm): a profile with an undercut or a repeated point cannot be a contact surface",
                    w[1].0 * 1e3,
                    w[0].2,
                    w[0].0 * 1e3
                ),
            });
        }
    }
    Ok(Profile {
        kind,
        u: pts.iter().map(|p| p.0).collect(),
        z: pts.iter().map(|p| p.1).collect(),
        weight: vec![1.0; pts.len()],
        comment: String::new(),
        smooth: 0.0,
    })
}

fn strip_comment(line: &str) -> &str {
    let mut in_quote = false;
    for (i, c) in line.char_indices() {
        match c {
            '\'' => in_quote = !in_quote,
            '!' if !in_quote => return &line[..i],
            _ => {}
        }
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINI: &str = "  header.begin\n    version = 1\n    type = 0\n  header.end\n  spline.begin\n    units.len.f = 1000 ! mm\n    point.begin\n -2 0.1\n -1 0.02\n 0 0\n 1 0.02\n 2 0.1\n    point.end\n  spline.end\n";

    #[test]
    fn reads_a_minimal_rail_in_metres() {
        let p = parse_simpack(MINI, "mini", Some(ProfileKind::Rail)).unwrap();
        assert_eq!(p.u, vec![-0.002, -0.001, 0.0, 0.001, 0.002]);
        assert_eq!(p.z[1], 0.02e-3);
    }

    #[test]
    fn names_line_and_field_of_a_bad_number() {
        let bad = MINI.replace(" 1 0.02\n", " 1 0.0x2\n");
        let e = parse_simpack(&bad, "mini", None).unwrap_err().to_string();
        assert!(e.contains("line 11") && e.contains("`z`") && e.contains("0.0x2"), "{e}");
        let bad = MINI.replace("type = 0", "type = 7");
        let e = parse_simpack(&bad, "mini", None).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("`type`") && e.contains("0 (rail) or 1 (wheel)"), "{e}");
    }

    #[test]
    fn rejects_an_undercut_and_the_wrong_kind() {
        let bad = MINI.replace(" 1 0.02\n", " -1.5 0.02\n");
        let e = parse_simpack(&bad, "mini", None).unwrap_err().to_string();
        assert!(e.contains("line 11") && e.contains("monotone"), "{e}");
        let e = parse_simpack(MINI, "mini", Some(ProfileKind::Wheel)).unwrap_err().to_string();
        assert!(e.contains("wheel profile is needed"), "{e}");
    }
}
