//! Field-by-field validation with errors that name the field, the value and the range.

use super::{fmt_num, Params, VerticalLevel};
use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum ParamError {
    #[error("invalid value for `{field}`: {value} (allowed: {allowed})")]
    Invalid { field: String, value: String, allowed: String },
    #[error("malformed TOML in {origin}: {message}")]
    Toml { origin: String, message: String },
    #[error("cannot read {path}: {message}")]
    Io { path: String, message: String },
}

/// Checks `lo <(=) v <(=) hi` and finiteness.
pub(crate) fn check(field: &str, v: f64, lo: f64, lo_incl: bool, hi: f64, hi_incl: bool) -> Result<(), ParamError> {
    let ok_lo = if lo_incl { v >= lo } else { v > lo };
    let ok_hi = if hi_incl { v <= hi } else { v < hi };
    if v.is_finite() && ok_lo && ok_hi {
        return Ok(());
    }
    let l = if lo_incl { "<=" } else { "<" };
    let h = if hi_incl { "<=" } else { "<" };
    let allowed = match (lo.is_finite(), hi.is_finite()) {
        (true, true) => format!("{lo} {l} value {h} {hi}"),
        (true, false) => format!("finite, {lo} {l} value"),
        (false, true) => format!("finite, value {h} {hi}"),
        (false, false) => "a finite number".to_string(),
    };
    Err(ParamError::Invalid { field: field.into(), value: fmt_num(v), allowed })
}

pub(crate) fn positive(field: &str, v: f64) -> Result<(), ParamError> {
    check(field, v, 0.0, false, f64::INFINITY, false)
}

pub(crate) fn non_negative(field: &str, v: f64) -> Result<(), ParamError> {
    check(field, v, 0.0, true, f64::INFINITY, false)
}

impl Params {
    pub fn validate(&self) -> Result<(), ParamError> {
        let w = &self.wheelset;
        positive("wheelset.mass", w.mass)?;
        positive("wheelset.ixx", w.ixx)?;
        non_negative("wheelset.iyy", w.iyy)?;
        positive("wheelset.izz", w.izz)?;
        non_negative("wheelset.load", w.load)?;
        positive("wheelset.gravity", w.gravity)?;
        let s = &self.suspension;
        positive("suspension.kx", s.kx)?;
        positive("suspension.ky", s.ky)?;
        positive("suspension.kz", s.kz)?;
        positive("suspension.arm", s.arm)?;
        let b = &self.bogie;
        positive("bogie.frame_mass", b.frame_mass)?;
        positive("bogie.frame_ixx", b.frame_ixx)?;
        positive("bogie.frame_iyy", b.frame_iyy)?;
        positive("bogie.frame_izz", b.frame_izz)?;
        check("bogie.semi_wheelbase", b.semi_wheelbase, 0.0, false, 5.0, true)?;
        for (f, v) in [
            ("bogie.secondary_kx", b.secondary_kx),
            ("bogie.secondary_ky", b.secondary_ky),
            ("bogie.secondary_kz", b.secondary_kz),
            ("bogie.secondary_cy", b.secondary_cy),
            ("bogie.secondary_cz", b.secondary_cz),
            ("bogie.yaw_damping", b.yaw_damping),
        ] {
            non_negative(f, v)?;
        }
        positive("bogie.secondary_arm", b.secondary_arm)?;
        check("bogie.flange_mu", b.flange_mu, 0.0, true, 1.0, true)?;
        let d = &self.dampers;
        non_negative("dampers.lower", d.lower)?;
        check("dampers.upper", d.upper, d.lower, false, f64::INFINITY, false)?;
        for (f, v) in [("dampers.cx", d.cx), ("dampers.cy", d.cy), ("dampers.cz", d.cz)] {
            check(f, v, d.lower, true, d.upper, true)?;
        }
        for (f, v) in
            [("dampers.series_kx", d.series_kx), ("dampers.series_ky", d.series_ky), ("dampers.series_kz", d.series_kz)]
        {
            non_negative(f, v)?;
        }
        let c = &self.contact;
        check("contact.mu", c.mu, 0.0, false, 2.0, true)?;
        positive("contact.youngs_modulus", c.youngs_modulus)?;
        check("contact.poisson", c.poisson, 0.0, true, 0.5, false)?;
        positive("contact.half_gauge", c.half_gauge)?;
        positive("contact.rolling_radius", c.rolling_radius)?;
        check("contact.contact_angle", c.contact_angle, -0.5, true, 0.5, true)?;
        positive("contact.rail_crown_radius", c.rail_crown_radius)?;
        check("contact.wheel_lateral_radius", c.wheel_lateral_radius, f64::NEG_INFINITY, false, f64::INFINITY, false)?;
        let (_, b) = c.curvature_sums();
        if !(b > 0.0) {
            return Err(ParamError::Invalid {
                field: "contact.wheel_lateral_radius".into(),
                value: fmt_num(c.wheel_lateral_radius),
                allowed: format!(
                    "a radius that keeps the lateral curvature sum 1/R_rail + 1/R_wheel positive (|R_wheel| > R_rail = {} for a concave tread)",
                    c.rail_crown_radius
                ),
            });
        }
        check("contact.damping_ratio", c.damping_ratio, 0.0, true, 2.0, true)?;
        for (f, n) in [("contact.grid_nx", c.grid_nx), ("contact.grid_ny", c.grid_ny)] {
            check(f, n as f64, 1.0, true, 400.0, true)?;
        }
        check("contact.conicity", c.conicity, 0.0, true, 0.5, true)?;
        let fl = &self.flange;
        positive("flange.gap", fl.gap)?;
        non_negative("flange.stiffness", fl.stiffness)?;
        non_negative("flange.damping", fl.damping)?;
        positive("flange.derail_overlap", fl.derail_overlap)?;
        check("flange.mu", fl.mu, 0.0, true, 1.0, true)?;
        check("flange.radius_offset", fl.radius_offset, 0.0, true, 0.05, true)?;
        let t = &self.track;
        non_negative("track.run_in", t.run_in)?;
        positive("track.length", t.length)?;
        if let Err(e) = super::amplitude::parse_vertical(&t.vertical.as_text()) {
            return Err(ParamError::Invalid {
                field: "track.vertical".into(),
                value: t.vertical.as_text(),
                allowed: e,
            });
        }
        if let VerticalLevel::Value(v) = t.vertical {
            non_negative("track.vertical", v)?;
        }
        check("track.harmonics", t.harmonics as f64, 3.0, true, 1e6, true)?;
        positive("track.omega_u", t.omega_u)?;
        check("track.table_spacing", t.table_spacing, 0.0, false, 1.0, true)?;
        non_negative("track.lateral_amplitude", t.lateral_amplitude)?;
        positive("track.lateral_spacing", t.lateral_spacing)?;
        let i = &self.integration;
        check("integration.dt", i.dt, 0.0, false, 0.01, true)?;
        check("integration.record_interval", i.record_interval, i.dt, true, 0.02, true)?;
        check("integration.initial_lateral", i.initial_lateral, -0.012, true, 0.012, true)?;
        check("integration.speed_ramp", i.speed_ramp, -10.0, true, 0.0, true)?;
        check("integration.ramp_start", i.ramp_start, 0.0, true, 1e6, true)?;
        let pr = &self.profiles;
        check("profiles.gauge", pr.gauge, 1.0, true, 1.7, true)?;
        check("profiles.flange_back_spacing", pr.flange_back_spacing, pr.gauge - 0.2, true, pr.gauge - 0.02, true)?;
        check("profiles.rail_incline", pr.rail_incline, -0.1, true, 0.1, true)?;
        check("profiles.radius_left", pr.radius_left, 0.2, true, 0.8, true)?;
        check("profiles.radius_right", pr.radius_right, 0.2, true, 0.8, true)?;
        let sf = &self.safety;
        positive("safety.cutoff_hz", sf.cutoff_hz)?;
        check("safety.instability_band_hz", sf.instability_band_hz, 0.0, false, 10.0, true)?;
        check("safety.instability_f_min", sf.instability_f_min, 0.0, false, 100.0, true)?;
        check("safety.instability_f_max", sf.instability_f_max, sf.instability_f_min, false, 100.0, true)?;
        check("safety.instability_length", sf.instability_length, 0.0, false, 1e4, true)?;
        check("safety.instability_step", sf.instability_step, 0.0, false, sf.instability_length, true)?;
        if sf.filter_order == 0 || !sf.filter_order.is_multiple_of(2) || sf.filter_order > 12 {
            return Err(ParamError::Invalid {
                field: "safety.filter_order".into(),
                value: sf.filter_order.to_string(),
                allowed: "an even order 2..=12".into(),
            });
        }
        positive("safety.sample_spacing", sf.sample_spacing)?;
        check("safety.mean_length", sf.mean_length, sf.sample_spacing, true, f64::INFINITY, false)?;
        check("safety.lower_percentile", sf.lower_percentile, 0.0, true, 100.0, true)?;
        check("safety.upper_percentile", sf.upper_percentile, sf.lower_percentile, true, 100.0, true)?;
        positive("safety.prudhomme_alpha", sf.prudhomme_alpha)?;
        if self.scenario.is_empty() {
            return Err(ParamError::Invalid {
                field: "scenario".into(),
                value: "[]".into(),
                allowed: "at least one [[scenario]]".into(),
            });
        }
        for (k, sc) in self.scenario.iter().enumerate() {
            let f = |n: &str| format!("scenario[{k}] ({}).{n}", sc.name);
            if !(sc.radius > 0.0) {
                return Err(ParamError::Invalid {
                    field: f("radius"),
                    value: fmt_num(sc.radius),
                    allowed: "a radius > 0 m, or inf for tangent track".into(),
                });
            }
            check(&f("cant_deg"), sc.cant_deg, -20.0, true, 20.0, true)?;
            check(&f("speed"), sc.speed, 0.0, false, 150.0, true)?;
        }
        super::limits::check_params(self)?;
        Ok(())
    }
}
