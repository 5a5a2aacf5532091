//! Host-side setup of one candidate: from parameters, scenario, dampers and speed to the
//! numbers the kernel needs (Hertz at the static load, Kalker flexibilities, windows).

use crate::contact::fastsim::Flexibility;
use crate::contact::{hertz, kalker};
use crate::dynamics::{ModelScalars, ProfileTable};
use crate::params::{Geometry, ParamError, Params, Scenario};
use std::sync::Arc;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum SimError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error("contact setup failed: {0}")]
    Contact(String),
    #[error("track setup failed: {0}")]
    Track(String),
    #[error("a batch needs at least one candidate")]
    Empty,
    #[error("candidates of one batch must share `{field}` (lockstep): {a} vs {b}")]
    Mismatch { field: &'static str, a: String, b: String },
    #[error("backend: {0}")]
    Backend(String),
    /// The GPU backend cannot start here (no adapter, unknown `--adapter`, no f64): a user
    /// error, reported before any work.
    #[error("{0}")]
    GpuSetup(String),
    /// [`crate::batch::request_cancel`] was called (Ctrl-C in the Python package): the
    /// evaluation stopped between two blocks.
    #[error("interrupted")]
    Cancelled,
}

/// One run to evaluate: its own parameters, scenario, dampers, speed and track realisation.
#[derive(Clone, Debug)]
pub struct Candidate {
    pub params: Arc<Params>,
    pub scenario: Scenario,
    /// (Cx, Cy, Cz), N s/m per axle box.
    pub dampers: [f64; 3],
    /// Forward speed V, m/s.
    pub speed: f64,
    /// Seed and realisation index of the track irregularities.
    pub seed: u64,
    pub realisation: u64,
}

impl Candidate {
    /// The candidate with the scenario's own speed and the paper's initial dampers.
    pub fn new(params: Arc<Params>, scenario: &str) -> Result<Candidate, SimError> {
        let sc = params.scenario(scenario)?.clone();
        let d = &params.dampers;
        Ok(Candidate {
            dampers: [d.cx, d.cy, d.cz],
            speed: sc.speed,
            seed: params.track.seed,
            realisation: 0,
            scenario: sc,
            params,
        })
    }

    /// Checks the per-candidate inputs, naming the field.
    pub fn validate(&self) -> Result<(), SimError> {
        use crate::params::ParamError as E;
        let d = &self.params.dampers;
        for (name, v) in ["cx", "cy", "cz"].iter().zip(self.dampers) {
            if !(v.is_finite() && v >= d.lower && v <= d.upper) {
                return Err(E::Invalid {
                    field: format!("damping.{name}"),
                    value: crate::params::fmt_num(v),
                    allowed: format!("{} <= value <= {} N s/m", d.lower, d.upper),
                }
                .into());
            }
        }
        if !(self.speed.is_finite() && self.speed > 0.0 && self.speed <= 150.0) {
            return Err(E::Invalid {
                field: "speed".into(),
                value: crate::params::fmt_num(self.speed),
                allowed: "0 < value <= 150 m/s".into(),
            }
            .into());
        }
        crate::params::limits::check_run(&self.params, self.speed)?;
        // The track's random stream is realisation · 8 + purpose (`track::rng`).
        if self.realisation >= 1 << 61 {
            return Err(E::Invalid {
                field: "realisation".into(),
                value: self.realisation.to_string(),
                allowed: "a whole number below 2^61 = 2305843009213693952".into(),
            }
            .into());
        }
        let i = &self.params.integration;
        if i.speed_ramp != 0.0 {
            let t_end = self.steps() as f64 * i.dt;
            let v_end = self.speed + i.speed_ramp * (t_end - i.ramp_start / self.speed).max(0.0);
            if !(v_end >= 1.0) {
                return Err(E::Invalid {
                    field: "integration.speed_ramp".into(),
                    value: crate::params::fmt_num(i.speed_ramp),
                    allowed: format!(
                        "a ramp that keeps the speed at 1 m/s or more: from {} m/s over this {:.1} s run it ends at {v_end:.2} m/s",
                        self.speed, t_end
                    ),
                }
                .into());
            }
        }
        Ok(())
    }

    /// RK4 steps the run takes: to the end of the window plus the filter tail (the
    /// `LaneSetup` formula).
    pub fn steps(&self) -> u64 {
        let p = &self.params;
        let t = &p.track;
        crate::layout::window_steps(self.speed, t.run_in, t.length, p.integration.dt, crate::sim::tail_time(p)).2
    }

    /// Track length the run needs: run-in + evaluated length + the filter tail
    /// (`tail_time` at this speed) + 10 m of margin for x and the last RK4 stage, m.
    pub fn track_length(&self) -> f64 {
        let p = &self.params;
        p.track.run_in + p.track.length + self.speed * crate::sim::tail_time(p) + 10.0
    }
}

/// How a design's stability at one speed is judged (the grid method of `critical-speed`
/// and the speed search's check, issue 19): ideal track, no lateral irregularity, every
/// body shifted laterally by `disturbance` at t = 0, `settle` m run before a judged
/// `window` m; stable where the run survives and max |y| in the window stays below
/// `threshold`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilityProbe {
    /// m.
    pub disturbance: f64,
    /// m.
    pub settle: f64,
    /// m.
    pub window: f64,
    /// m.
    pub threshold: f64,
}

impl Default for StabilityProbe {
    /// 5 mm disturbance, 500 m settling, 100 m judged, 0.5 mm threshold.
    fn default() -> Self {
        StabilityProbe { disturbance: 0.005, settle: 500.0, window: 100.0, threshold: 5e-4 }
    }
}

impl StabilityProbe {
    /// The parameters of a probe run: `base` on ideal track, no lateral irregularity,
    /// run-in = settle, length = window, the disturbance at t = 0.
    pub fn params(&self, base: &Params) -> Params {
        let mut p = base.clone();
        p.track.vertical = crate::params::VerticalLevel::Name("ideal".into());
        p.track.lateral_amplitude = 0.0;
        p.track.run_in = self.settle;
        p.track.length = self.window;
        p.integration.initial_lateral = self.disturbance;
        p
    }

    /// The probe of design `c` at `speed` on tangent track (EN 14363 judges stability on
    /// straight track): its parameters, model, geometry and dampers.
    pub fn candidate(&self, c: &Candidate, speed: f64) -> Candidate {
        let scenario = Scenario { radius: f64::INFINITY, cant_deg: 0.0, ..c.scenario.clone() };
        Candidate { params: Arc::new(self.params(&c.params)), scenario, speed, ..c.clone() }
    }

    /// The speed search's probe (`optimize --stability-margin`): hunting is a motion that
    /// still reaches the flange after settling, i.e. a threshold at the flange clearance
    /// of `p`'s geometry (the paper and conicity geometries' `flange.gap`, the profile
    /// pair's first flange-contact shift). A smaller motion that persists, like the
    /// profile geometry's residual cycle below its critical speed (docs/model.md §9),
    /// is not hunting (the 0.5 mm of `critical-speed`'s grid sits inside that cycle).
    pub fn to_the_flange(p: &Params) -> Result<StabilityProbe, SimError> {
        Ok(StabilityProbe { threshold: flange_clearance(p)?, ..StabilityProbe::default() })
    }

    /// Whether outcome `o` of a probe run is stable.
    pub fn stable(&self, o: &crate::sim::Outcome) -> bool {
        o.status.is_ok() && o.max_lateral_displacement <= self.threshold
    }
}

/// Normal-contact reference quantities shared by the model and the tests.
#[derive(Clone, Copy, Debug)]
pub struct StaticContact {
    /// Static normal load per wheel (W + m g)/(2 cos δ0), N.
    pub n_ref: f64,
    pub a_ref: f64,
    pub b_ref: f64,
    pub delta_stat: f64,
    pub k_hertz: f64,
    pub coefficients: kalker::CreepCoefficients,
}

pub fn static_contact(p: &Params) -> Result<StaticContact, SimError> {
    let c = &p.contact;
    let n_ref = p.static_axle_load() / (2.0 * c.contact_angle.cos());
    let (ca, cb) = c.curvature_sums();
    let e = hertz::hertz_ellipse(n_ref, ca, cb, c.youngs_modulus, c.poisson)
        .map_err(|e| SimError::Contact(e.to_string()))?;
    let k_hertz = n_ref / e.approach.powf(1.5);
    let coefficients =
        kalker::kalker_coefficients(e.a, e.b, c.poisson).map_err(|e| SimError::Contact(e.to_string()))?;
    Ok(StaticContact { n_ref, a_ref: e.a, b_ref: e.b, delta_stat: e.approach, k_hertz, coefficients })
}

/// The contact constants of the centred wheelset the kernel starts from: the paper's
/// (r0, a0, δ0, Hertz at the static load) or, in the `profile` geometry, those of the
/// profile table at y − y_r = 0, with its flange start and climb limit.
struct CentreContact {
    r0: f64,
    a0: f64,
    delta0: f64,
    k_hertz: f64,
    delta_stat: f64,
    a_ref: f64,
    b_ref: f64,
    n_ref: f64,
    flex: Flexibility,
    flange_gap: f64,
    derail_overlap: f64,
    nadal_limit: f64,
}

fn centre_contact(p: &Params) -> Result<CentreContact, SimError> {
    let ct = &p.contact;
    if ct.geometry == Geometry::Profile {
        use crate::dynamics::profile::{q, slot};
        let t = profile_table(p)?;
        let at = |quantity| t.at(slot(0, 0, quantity), 0.0);
        let delta0 = at(q::SIN).atan2(at(q::COS));
        let n_ref = p.static_axle_load() / (2.0 * delta0.cos());
        let k_hertz = at(q::K);
        let scale = n_ref.cbrt();
        return Ok(CentreContact {
            r0: t.r_centre,
            a0: at(q::ARM),
            delta0,
            k_hertz,
            delta_stat: (n_ref / k_hertz).powf(2.0 / 3.0),
            a_ref: at(q::A1) * scale,
            b_ref: at(q::B1) * scale,
            n_ref,
            flex: Flexibility { l1_per_a: at(q::L1), l2_per_a: at(q::L2), l3_per_a: at(q::L3) },
            flange_gap: t.flange_start,
            derail_overlap: t.climb - t.flange_start,
            nadal_limit: t.nadal_limit(ct.mu),
        });
    }
    let sc = static_contact(p)?;
    let k = &sc.coefficients;
    Ok(CentreContact {
        r0: ct.rolling_radius,
        a0: ct.half_gauge,
        delta0: ct.contact_angle,
        k_hertz: sc.k_hertz,
        delta_stat: sc.delta_stat,
        a_ref: sc.a_ref,
        b_ref: sc.b_ref,
        n_ref: sc.n_ref,
        flex: Flexibility::new(k.c11, k.c22, k.c23, ct.shear_modulus(), sc.a_ref / sc.b_ref),
        flange_gap: p.flange.gap,
        derail_overlap: p.flange.derail_overlap,
        nadal_limit: NO_NADAL_LIMIT,
    })
}

/// The lateral shift of the wheelset relative to the track at which its flange first
/// touches, m: `flange.gap` in the paper and conicity geometries, the profile pair's
/// first rigid flange contact (`ProfileTable::flange_start`) in the profile geometry.
pub fn flange_clearance(p: &Params) -> Result<f64, SimError> {
    Ok(centre_contact(p)?.flange_gap)
}

/// The Nadal limit of a geometry without a flange profile: never reached (finite, so that
/// it survives f32 and the comparisons stay plain).
pub const NO_NADAL_LIMIT: f64 = 1e30;

/// The `profile` geometry's kernel table for `p` (`[profiles]` and the elastic constants;
/// built once per process and pair).
pub fn profile_table(p: &Params) -> Result<Arc<ProfileTable>, SimError> {
    use crate::geometry::GeometryError;
    crate::geometry::kernel::pair_kernel_table(&pair_source(p)).map_err(|e| match e {
        // A file the user named: a parameter error (exit status 2), naming the field.
        GeometryError::File { field, path, message } => SimError::Param(crate::params::ParamError::Invalid {
            field: field.into(),
            value: path,
            allowed: format!("a readable profile file, SIMPACK or plain `y z` columns in mm ({message})"),
        }),
        // A parameter of the pair out of its range: name it under `profiles`.
        GeometryError::Param { field, value, allowed } => SimError::Param(crate::params::ParamError::Invalid {
            field: format!("profiles.{field}"),
            value: crate::params::fmt_num(value),
            allowed,
        }),
        // The pair as mounted has no usable contact (e.g. flange backs too far inside the
        // rails): the `[profiles]` values are the cause, so a parameter error naming them.
        // A profile that cannot be used (its span, its flange): the file's field.
        GeometryError::Profile(m)
            if ["wheel profile", "left wheel profile", "right wheel profile", "rail profile"]
                .iter()
                .any(|w| m.starts_with(w)) =>
        {
            let pr = &p.profiles;
            let (field, value) = if m.starts_with("rail") {
                ("profiles.rail", pr.rail.clone())
            } else if m.starts_with("left") && !pr.wheel_left.is_empty() {
                ("profiles.wheel_left", pr.wheel_left.clone())
            } else if m.starts_with("right") && !pr.wheel_right.is_empty() {
                ("profiles.wheel_right", pr.wheel_right.clone())
            } else {
                ("profiles.wheel", pr.wheel.clone())
            };
            SimError::Param(crate::params::ParamError::Invalid {
                field: field.into(),
                value: if value.is_empty() { "(the embedded profile)".into() } else { value },
                allowed: format!("a usable profile: {m}"),
            })
        }
        e @ (GeometryError::Profile(_) | GeometryError::NoContact { .. }) => {
            let pr = &p.profiles;
            SimError::Param(crate::params::ParamError::Invalid {
                field: "profiles.gauge, profiles.flange_back_spacing".into(),
                value: format!("{} m, {} m", crate::params::fmt_num(pr.gauge), crate::params::fmt_num(pr.flange_back_spacing)),
                allowed: format!(
                    "a mounting of the wheel and rail profiles that gives wheel–rail contact with a flange (the pair here: {e})"
                ),
            })
        }
    })
}

/// The profile pair `p` names.
pub fn pair_source(p: &Params) -> crate::geometry::kernel::PairSource {
    let pr = &p.profiles;
    let file = |s: &str| (!s.is_empty()).then(|| std::path::PathBuf::from(s));
    let wheel = |own: &str, field: &'static str| match file(own) {
        Some(f) => Some((f, field)),
        None => file(&pr.wheel).map(|f| (f, "profiles.wheel")),
    };
    crate::geometry::kernel::PairSource {
        wheels: [wheel(&pr.wheel_left, "profiles.wheel_left"), wheel(&pr.wheel_right, "profiles.wheel_right")],
        rail: file(&pr.rail),
        radius: [pr.radius_left, pr.radius_right],
        gauge: pr.gauge,
        flange_back_spacing: pr.flange_back_spacing,
        rail_incline: pr.rail_incline,
        youngs_modulus: p.contact.youngs_modulus,
        poisson: p.contact.poisson,
    }
}

/// The bogie's constants from the parameters' `[bogie]` (the per-side secondary values
/// doubled to totals over the two sides, its arm squared).
pub fn bogie_scalars(p: &Params) -> crate::dynamics::bogie::BogieScalars {
    let b = &p.bogie;
    crate::dynamics::bogie::BogieScalars {
        frame_mass: b.frame_mass,
        frame_ixx: b.frame_ixx,
        frame_iyy: b.frame_iyy,
        frame_izz: b.frame_izz,
        semi_wheelbase: b.semi_wheelbase,
        kx2s: 2.0 * b.secondary_kx,
        ky2s: 2.0 * b.secondary_ky,
        kz2s: 2.0 * b.secondary_kz,
        cy2s: 2.0 * b.secondary_cy,
        cz2s: 2.0 * b.secondary_cz,
        arm2s: b.secondary_arm * b.secondary_arm,
        yaw_damping: b.yaw_damping,
    }
}

/// The kernel constants of candidate `c`.
pub fn model_scalars(c: &Candidate) -> Result<ModelScalars, SimError> {
    c.validate()?;
    let p = &c.params;
    let cc = centre_contact(p)?;
    let ct = &p.contact;
    let w = &p.wheelset;
    // Normal damping: a fraction of critical for one wheel's contact mode, using the
    // linearised Hertz stiffness 1.5 K_H δ^{1/2} and half the wheelset mass.
    let k_lin = 1.5 * cc.k_hertz * cc.delta_stat.sqrt();
    let c_normal = ct.damping_ratio * 2.0 * (k_lin * 0.5 * w.mass).sqrt();
    let flex = cc.flex;
    let s = &p.suspension;
    let cant = c.scenario.cant_rad();
    Ok(ModelScalars {
        mass: w.mass,
        ixx: w.ixx,
        izz: w.izz,
        iyy_omega: w.iyy * c.speed / cc.r0,
        load: w.load,
        gravity: w.gravity,
        kx2: 2.0 * s.kx,
        ky2: 2.0 * s.ky,
        kz2: 2.0 * s.kz,
        cx2: 2.0 * c.dampers[0],
        cy2: 2.0 * c.dampers[1],
        cz2: 2.0 * c.dampers[2],
        maxwell_rate_x: maxwell_rate(p.dampers.series_kx, c.dampers[0], p.integration.dt),
        maxwell_rate_y: maxwell_rate(p.dampers.series_ky, c.dampers[1], p.integration.dt),
        maxwell_rate_z: maxwell_rate(p.dampers.series_kz, c.dampers[2], p.integration.dt),
        arm2: s.arm * s.arm,
        speed: c.speed,
        curvature: c.scenario.curvature(),
        cos_cant: cant.cos(),
        sin_cant: cant.sin(),
        a0: cc.a0,
        r0: cc.r0,
        cos_d0: cc.delta0.cos(),
        sin_d0: cc.delta0.sin(),
        k_hertz: cc.k_hertz,
        delta_stat: cc.delta_stat,
        c_normal,
        a_ref: cc.a_ref,
        b_ref: cc.b_ref,
        n_ref: cc.n_ref,
        mu: ct.mu,
        l1_per_a: flex.l1_per_a,
        l2_per_a: flex.l2_per_a,
        l3_per_a: flex.l3_per_a,
        conicity: ct.effective_conicity(),
        flange_gap: cc.flange_gap,
        flange_k: p.flange.stiffness,
        flange_mu: flange_friction(p),
        flange_dr: p.flange.radius_offset,
        flange_c: p.flange.damping,
        derail_overlap: cc.derail_overlap,
        speed_ramp: p.integration.speed_ramp,
        ramp_start: p.integration.ramp_start / c.speed,
        nadal_limit: cc.nadal_limit,
        ..bogie_fields(p)
    })
}

/// The relaxation rate k/c (1/s) of a damper c (N s/m) behind its series stiffness k
/// (N/m; 0: none): 0, a rigid damper, where k or c is 0 or where the relaxation time c/k
/// is below the step `dt` (its spring then cuts the damping only above k/(2π c) ≥
/// 1/(2π dt), 318 Hz at 0.5 ms, outside the model's band, and the explicit RK4 would
/// need a shorter step for it).
pub fn maxwell_rate(k: f64, c: f64, dt: f64) -> f64 {
    if k <= 0.0 || c <= 0.0 || k * dt > c {
        return 0.0;
    }
    k / c
}

/// Whether any damper of `p` has a series stiffness (a Maxwell element).
pub fn has_series_stiffness(p: &Params) -> bool {
    let d = &p.dampers;
    d.series_kx > 0.0 || d.series_ky > 0.0 || d.series_kz > 0.0
}

/// The flange friction coefficient of the paper and conicity geometries' flange:
/// `bogie.flange_mu` in the bogie model, `flange.mu` in the wheelset model (0 by default:
/// the paper's study). The profile geometry's flange contact has its own FASTSIM at
/// `contact.mu` and never reads it (0).
pub fn flange_friction(p: &Params) -> f64 {
    match (p.contact.geometry, p.vehicle.model) {
        (crate::params::Geometry::Profile, _) => 0.0,
        (_, crate::params::Model::Bogie) => p.bogie.flange_mu,
        (_, crate::params::Model::Wheelset) => p.flange.mu,
    }
}

/// The model constants' vehicle fields: `wheelsets` and, in the bogie model, the bogie's
/// (zero in the wheelset model, which never reads them).
fn bogie_fields(p: &Params) -> ModelScalars {
    if p.vehicle.model != crate::params::Model::Bogie {
        return ModelScalars { wheelsets: 1.0, ..ModelScalars::default() };
    }
    let b = bogie_scalars(p);
    ModelScalars {
        wheelsets: 2.0,
        frame_mass: b.frame_mass,
        frame_ixx: b.frame_ixx,
        frame_iyy: b.frame_iyy,
        frame_izz: b.frame_izz,
        semi_wheelbase: b.semi_wheelbase,
        sec_kx2: b.kx2s,
        sec_ky2: b.ky2s,
        sec_kz2: b.kz2s,
        sec_cy2: b.cy2s,
        sec_cz2: b.cz2s,
        sec_arm2: b.arm2s,
        yaw_damping: b.yaw_damping,
        ..ModelScalars::default()
    }
}
