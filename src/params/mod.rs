//! Parameters and operating scenarios: the embedded defaults (paper Tables 1 and 3, SPEC
//! decisions) merged with an optional user TOML, then validated field by field.
//!
//! Every value is SI (kg, m, s, N, Pa, rad) except the cant, given in degrees as in
//! the paper's Table 3.

pub mod amplitude;
pub mod limits;
mod validate;

use serde::{Deserialize, Serialize};
use std::path::Path;

pub use validate::ParamError;

/// The embedded default parameter file (also printed by `bogieopt defaults`).
pub const DEFAULTS_TOML: &str = include_str!("defaults.toml");

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Params {
    pub wheelset: Wheelset,
    pub suspension: Suspension,
    pub dampers: Dampers,
    pub contact: Contact,
    pub flange: Flange,
    pub track: Track,
    pub integration: Integration,
    pub safety: Safety,
    /// The profile pair of `contact.geometry = "profile"` (issue 10).
    #[serde(default)]
    pub profiles: Profiles,
    /// Which vehicle model runs (issue 19). Left out of the serialised set at its default
    /// (the paper's wheelset), so that parameter hashes of earlier files still match.
    #[serde(default, skip_serializing_if = "Vehicle::is_default")]
    pub vehicle: Vehicle,
    /// The bogie of `vehicle.model = "bogie"`; left out of the serialised set at its
    /// defaults, as `vehicle`.
    #[serde(default, skip_serializing_if = "Bogie::is_default")]
    pub bogie: Bogie,
    pub scenario: Vec<Scenario>,
}

/// The vehicle model.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    /// The paper's: one wheelset on springs and dampers to a frame held on the track.
    #[default]
    Wheelset,
    /// Two wheelsets in a free bogie frame, the primary suspension between them, the
    /// secondary from the frame to a carbody held on the track (`dynamics::bogie`).
    Bogie,
}

impl std::str::FromStr for Model {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "wheelset" => Ok(Model::Wheelset),
            "bogie" => Ok(Model::Bogie),
            _ => Err(format!("unknown vehicle model `{s}` (allowed: wheelset, bogie)")),
        }
    }
}

impl Model {
    pub fn name(self) -> &'static str {
        match self {
            Model::Wheelset => "wheelset",
            Model::Bogie => "bogie",
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Vehicle {
    pub model: Model,
}

impl Vehicle {
    fn is_default(&self) -> bool {
        *self == Vehicle::default()
    }
}

/// Bogie frame and secondary suspension (`vehicle.model = "bogie"`): the Manchester
/// benchmark vehicle 1 (Iwnicki 1998) where a source confirms it, see defaults.toml and
/// docs/research/bogie_parameters.md. Per side where a value is a spring or damper.
// No container `default`: serde would build `Bogie::default()` before reading each table,
// and the default is itself read from the embedded `[bogie]` (a user's table is merged onto
// it, so every field is present).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Bogie {
    /// Frame mass, kg, and its roll, pitch and yaw inertias, kg m².
    pub frame_mass: f64,
    pub frame_ixx: f64,
    pub frame_iyy: f64,
    pub frame_izz: f64,
    /// Half the wheelbase, m: the wheelsets at ±semi_wheelbase from the frame centre.
    pub semi_wheelbase: f64,
    /// Secondary suspension per side, frame to carbody: longitudinal, lateral, vertical
    /// stiffness (N/m), lateral and vertical damping (N s/m), lateral semi-spacing (m).
    pub secondary_kx: f64,
    pub secondary_ky: f64,
    pub secondary_kz: f64,
    pub secondary_cy: f64,
    pub secondary_cz: f64,
    pub secondary_arm: f64,
    /// Yaw damping of the frame against the carbody, N m s/rad (0: no yaw damper).
    pub yaw_damping: f64,
    /// Flange friction coefficient of the bogie's wheels in the paper and conicity
    /// geometries (the wheelset model's is `flange.mu`).
    pub flange_mu: f64,
}

impl Default for Bogie {
    /// The embedded file's `[bogie]` (parsed once per process: `is_default` runs whenever
    /// a parameter set is serialised).
    fn default() -> Self {
        static DEFAULT: std::sync::OnceLock<Bogie> = std::sync::OnceLock::new();
        DEFAULT
            .get_or_init(|| {
                #[derive(Deserialize)]
                struct Only {
                    bogie: Bogie,
                }
                let v: toml::Value = toml::from_str(DEFAULTS_TOML).expect("embedded defaults parse");
                let t = v.get("bogie").cloned().expect("the embedded defaults have [bogie]");
                Only { bogie: t.try_into().expect("the embedded [bogie] parses") }.bogie
            })
            .clone()
    }
}

impl Bogie {
    fn is_default(&self) -> bool {
        *self == Bogie::default()
    }
}

/// The wheel and rail profiles of the `profile` geometry and how they are mounted. The
/// two wheels of the wheelset may differ (a worn, asymmetric wheelset): `wheel_left`,
/// `wheel_right`, `radius_left` and `radius_right`. Those four are left out of the
/// serialised set while they hold their defaults, so that parameter hashes of files
/// written before they existed still match.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Profiles {
    /// Wheel profile of both wheels, SIMPACK `.prw` or plain `y z` columns in mm (z up);
    /// empty: the embedded S1002 (Manchester benchmark).
    pub wheel: String,
    /// Left wheel's profile; empty: `wheel`.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub wheel_left: String,
    /// Right wheel's profile; empty: `wheel`.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub wheel_right: String,
    /// SIMPACK rail profile (`.prr`) or plain columns; empty: the embedded UIC60, already inclined 1:40.
    pub rail: String,
    /// Nominal rolling radius at the left wheel's tape circle, m.
    #[serde(skip_serializing_if = "is_nominal_radius")]
    pub radius_left: f64,
    /// Nominal rolling radius at the right wheel's tape circle, m.
    #[serde(skip_serializing_if = "is_nominal_radius")]
    pub radius_right: f64,
    /// Track gauge, m, measured 14 mm below the rail top.
    pub gauge: f64,
    /// Wheelset flange-back spacing, m.
    pub flange_back_spacing: f64,
    /// Inclination applied to the rail profile as read, rad (0 for the embedded rail, which
    /// is inclined already; 0.025 (1:40) for an upright rail file).
    pub rail_incline: f64,
}

/// The default nominal rolling radius of the profile geometry (m): the tape circle of the
/// new S1002 wheel of the Manchester benchmark.
pub const PROFILE_NOMINAL_RADIUS: f64 = 0.46;

fn is_nominal_radius(r: &f64) -> bool {
    *r == PROFILE_NOMINAL_RADIUS
}

impl Default for Profiles {
    fn default() -> Self {
        Profiles {
            wheel: String::new(),
            wheel_left: String::new(),
            wheel_right: String::new(),
            rail: String::new(),
            radius_left: PROFILE_NOMINAL_RADIUS,
            radius_right: PROFILE_NOMINAL_RADIUS,
            gauge: 1.435,
            flange_back_spacing: 1.360,
            rail_incline: 0.0,
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Wheelset {
    pub mass: f64,
    pub ixx: f64,
    pub iyy: f64,
    pub izz: f64,
    pub load: f64,
    pub gravity: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Suspension {
    pub kx: f64,
    pub ky: f64,
    pub kz: f64,
    pub arm: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Dampers {
    pub cx: f64,
    pub cy: f64,
    pub cz: f64,
    pub lower: f64,
    pub upper: f64,
    /// Series stiffness of each longitudinal, lateral and vertical damper (its rubber
    /// bushes; a Maxwell element), N/m; 0: none (a rigid damper, the paper's).
    pub series_kx: f64,
    pub series_ky: f64,
    pub series_kz: f64,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Bound {
    /// Kalker's FASTSIM traction bound `2N/(πab)(1 − x²/a² − y²/b²)`.
    Parabolic,
    /// Hertz's pressure `3N/(2πab) sqrt(1 − x²/a² − y²/b²)`.
    Elliptic,
}

impl std::str::FromStr for Bound {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "parabolic" => Ok(Bound::Parabolic),
            "elliptic" => Ok(Bound::Elliptic),
            _ => Err(format!("unknown traction bound `{s}` (allowed: parabolic, elliptic)")),
        }
    }
}

/// Wheel–rail contact geometry (SPEC §5).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Geometry {
    /// Constant rolling radius r0 and contact angle δ0 (the paper).
    Paper,
    /// Conical treads: rolling radius r_i = r0 + σ_i λ (y − y_r), which adds
    /// −σ_i λ (y − y_r)/r0 to ξ_i and lifts the wheel by σ_i λ (y − y_r) (roll coupling).
    Conicity,
    /// Real profiles: S1002 wheels on UIC60 1:40 rails (the embedded Manchester benchmark
    /// pair), contact tables over y − y_r with two-point (tread and flange) contact; the
    /// `[flange]` spring is not used (docs/geometry.md).
    Profile,
}

impl std::str::FromStr for Geometry {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "paper" => Ok(Geometry::Paper),
            "conicity" => Ok(Geometry::Conicity),
            "profile" => Ok(Geometry::Profile),
            _ => Err(format!("unknown geometry `{s}` (allowed: paper, conicity, profile)")),
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    pub mu: f64,
    pub youngs_modulus: f64,
    pub poisson: f64,
    pub half_gauge: f64,
    pub rolling_radius: f64,
    pub contact_angle: f64,
    pub rail_crown_radius: f64,
    pub wheel_lateral_radius: f64,
    pub damping_ratio: f64,
    pub grid_nx: usize,
    pub grid_ny: usize,
    pub bound: Bound,
    pub geometry: Geometry,
    /// Equivalent conicity λ of the conicity geometry (–).
    pub conicity: f64,
}

impl Contact {
    /// λ as the kernel uses it: the conicity in the conicity geometry, 0 in the paper's.
    pub fn effective_conicity(&self) -> f64 {
        match self.geometry {
            Geometry::Paper | Geometry::Profile => 0.0,
            Geometry::Conicity => self.conicity,
        }
    }
    /// Shear modulus G = E / (2 (1 + ν)).
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson))
    }
    /// Curvature sums (A along the rolling direction, B lateral), 1/m.
    pub fn curvature_sums(&self) -> (f64, f64) {
        (0.5 / self.rolling_radius, 0.5 * (1.0 / self.rail_crown_radius + 1.0 / self.wheel_lateral_radius))
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Flange {
    pub gap: f64,
    pub stiffness: f64,
    pub damping: f64,
    pub derail_overlap: f64,
    /// Flange friction coefficient in the wheelset model (paper and conicity geometries;
    /// 0: the paper's frictionless flange). The bogie's is `bogie.flange_mu`.
    pub mu: f64,
    /// Rolling radius of the flange contact above the tread's nominal one, m: the flange
    /// point slides back by V Δr_f / r0.
    pub radius_offset: f64,
}

/// Vertical irregularity level as written in TOML: a name or a number A (rad m).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum VerticalLevel {
    Name(String),
    Value(f64),
}

impl VerticalLevel {
    pub fn as_text(&self) -> String {
        match self {
            VerticalLevel::Name(s) => s.clone(),
            VerticalLevel::Value(v) => format!("{v:e}"),
        }
    }
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Rails {
    /// Independent vertical realisations for the left and right rails (default).
    Independent,
    /// Both rails share one vertical profile (lateral dynamics then stay unexcited).
    Alike,
}

impl std::str::FromStr for Rails {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "independent" => Ok(Rails::Independent),
            "alike" => Ok(Rails::Alike),
            _ => Err(format!("unknown rails option `{s}` (allowed: independent, alike)")),
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Track {
    pub run_in: f64,
    pub length: f64,
    pub vertical: VerticalLevel,
    pub harmonics: usize,
    pub omega_u: f64,
    pub table_spacing: f64,
    pub lateral_amplitude: f64,
    pub lateral_spacing: f64,
    pub rails: Rails,
    pub seed: u64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Integration {
    pub dt: f64,
    pub record_interval: f64,
    /// Lateral displacement of the wheelset at t = 0 (m; 0: centred). The disturbance of
    /// `bogieopt critical-speed`; in the profile geometry z and φ start on the rigid
    /// contact at that shift.
    #[serde(default)]
    pub initial_lateral: f64,
    /// Speed ramp dV/dt (m/s², ≤ 0; 0: constant speed), from `ramp_start` on. The ramp of
    /// `bogieopt critical-speed --method ramp`. With a ramp, run-in and length still set the
    /// run's duration at the initial speed (distance / V0), and Γs resamples the shift
    /// force at V0: those objectives describe a constant-speed run only.
    #[serde(default)]
    pub speed_ramp: f64,
    /// Track distance at the initial speed after which the ramp starts, m.
    #[serde(default)]
    pub ramp_start: f64,
}

/// A number as an error message shows it (NaN spelled out); used by `validate` and
/// `limits`, which import each other's nothing.
pub(crate) fn fmt_num(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else {
        format!("{v}")
    }
}

/// Length of the odd-reflection pad of the safety objective's zero-phase filter
/// (`objectives::signal::safety_objective`), in periods of the cutoff: 6/fc = 0.3 s at
/// 20 Hz, over which the slowest pole of an order-4 Butterworth (time constant
/// 1/(2π fc sin(π/8)) = 21 ms) decays by e^-14. A run continues this long past its window.
pub const EDGE_PAD_CUTOFF_PERIODS: f64 = 6.0;

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Safety {
    pub cutoff_hz: f64,
    pub filter_order: usize,
    pub sample_spacing: f64,
    pub mean_length: f64,
    pub lower_percentile: f64,
    pub upper_percentile: f64,
    pub prudhomme_alpha: f64,
    /// EN 14363 instability criterion: the rms of ΣY, band-passed f0 ± `instability_band_hz`
    /// around its dominant frequency f0 in [`instability_f_min`, `instability_f_max`] Hz,
    /// over sliding windows of `instability_length` m every `instability_step` m, against
    /// half the Prud'homme limit.
    #[serde(default = "defaults::instability_band_hz")]
    pub instability_band_hz: f64,
    #[serde(default = "defaults::instability_f_min")]
    pub instability_f_min: f64,
    #[serde(default = "defaults::instability_f_max")]
    pub instability_f_max: f64,
    #[serde(default = "defaults::instability_length")]
    pub instability_length: f64,
    #[serde(default = "defaults::instability_step")]
    pub instability_step: f64,
}

/// Defaults of fields added after parameter files and checkpoints were first written.
mod defaults {
    pub fn instability_band_hz() -> f64 {
        2.0
    }
    pub fn instability_f_min() -> f64 {
        2.5
    }
    pub fn instability_f_max() -> f64 {
        15.0
    }
    pub fn instability_length() -> f64 {
        100.0
    }
    pub fn instability_step() -> f64 {
        10.0
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    /// Curve radius, m; `inf` for tangent track. Positive: a left-hand curve.
    pub radius: f64,
    /// Cant (super-elevation) angle, degrees; raises the outer (right) rail.
    pub cant_deg: f64,
    /// Starting (paper's maximum admissible) speed, m/s.
    pub speed: f64,
}

impl Scenario {
    /// Curvature κ = 1/R, 1/m (0 on tangent track).
    pub fn curvature(&self) -> f64 {
        if self.radius.is_infinite() {
            0.0
        } else {
            1.0 / self.radius
        }
    }
    pub fn cant_rad(&self) -> f64 {
        self.cant_deg.to_radians()
    }
}

impl Params {
    /// The embedded defaults (validated in a test).
    pub fn defaults() -> Params {
        toml::from_str(DEFAULTS_TOML).expect("embedded defaults parse")
    }

    /// Defaults overridden by the TOML text `user` (any subset of fields), validated.
    pub fn from_override(user: &str, origin: &str) -> Result<Params, ParamError> {
        let mut base: toml::Value = toml::from_str(DEFAULTS_TOML).expect("embedded defaults parse");
        let over: toml::Value = toml::from_str(user)
            .map_err(|e| ParamError::Toml { origin: origin.to_string(), message: e.to_string() })?;
        merge(&mut base, over);
        let p: Params = base
            .try_into()
            .map_err(|e: toml::de::Error| ParamError::Toml { origin: origin.to_string(), message: e.to_string() })?;
        p.validate()?;
        Ok(p)
    }

    /// Loads `path` over the defaults, or the defaults alone when `path` is None.
    pub fn load(path: Option<&Path>) -> Result<Params, ParamError> {
        match path {
            None => Ok(Params::defaults()),
            Some(p) => {
                let text = crate::io::read_to_string_capped(p, crate::io::CONFIG_BYTES_MAX)
                    .map_err(|e| ParamError::Io { path: p.display().to_string(), message: e.to_string() })?;
                Params::from_override(&text, &p.display().to_string())
            }
        }
    }

    /// A copy with dotted-path overrides applied, e.g. `("contact.mu", "0.3")`, validated.
    /// Each value is read as the type of the field it replaces (a number, a whole number, a
    /// boolean, a name; `track.vertical` takes a name or a number); a value of the wrong
    /// type is an error naming the field, the value and the type wanted.
    pub fn with_overrides(&self, overrides: &[(String, String)]) -> Result<Params, ParamError> {
        let mut v = toml::Value::try_from(self).expect("params serialise");
        // The fields the serialised set leaves out at their defaults can be overridden too.
        if let Some(t) = v.get_mut("profiles").and_then(|t| t.as_table_mut()) {
            let pr = &self.profiles;
            t.insert("wheel_left".into(), toml::Value::String(pr.wheel_left.clone()));
            t.insert("wheel_right".into(), toml::Value::String(pr.wheel_right.clone()));
            t.insert("radius_left".into(), toml::Value::Float(pr.radius_left));
            t.insert("radius_right".into(), toml::Value::Float(pr.radius_right));
        }
        // The vehicle and bogie tables too (left out at their defaults).
        if let Some(t) = v.as_table_mut() {
            for (name, table) in [
                ("vehicle", toml::Value::try_from(&self.vehicle).expect("vehicle serialises")),
                ("bogie", toml::Value::try_from(&self.bogie).expect("bogie serialises")),
            ] {
                t.entry(name).or_insert(table);
            }
        }
        for (path, text) in overrides {
            let keys: Vec<&str> = path.split('.').collect();
            let invalid = |allowed: String| ParamError::Invalid { field: path.clone(), value: text.clone(), allowed };
            let unknown = || {
                invalid(
                    "a parameter path such as contact.mu or track.lateral_amplitude (see `bogieopt defaults`)".into(),
                )
            };
            if keys.len() != 2 || keys[0] == "scenario" {
                return Err(unknown());
            }
            let table = v.get_mut(keys[0]).and_then(|t| t.as_table_mut()).ok_or_else(unknown)?;
            let old = table.get(keys[1]).ok_or_else(unknown)?;
            let t = text.trim();
            let new = match old {
                toml::Value::Float(_) => toml::Value::Float(
                    t.parse::<f64>().map_err(|_| invalid("a number (SI units, see `bogieopt defaults`)".into()))?,
                ),
                toml::Value::Integer(_) => {
                    toml::Value::Integer(t.parse::<i64>().map_err(|_| invalid("a whole number".into()))?)
                }
                toml::Value::Boolean(_) => {
                    toml::Value::Boolean(t.parse::<bool>().map_err(|_| invalid("true or false".into()))?)
                }
                // Names; `track.vertical` also takes a number A in rad m.
                _ => match t.parse::<f64>() {
                    Ok(f) if path == "track.vertical" => toml::Value::Float(f),
                    _ => toml::Value::String(t.to_string()),
                },
            };
            table.insert(keys[1].to_string(), new);
            // A name the field does not know (e.g. contact.bound = nope): say which field.
            if let Err(e) = v.clone().try_into::<Params>() {
                let msg = e.to_string();
                let first =
                    msg.lines().find(|l| l.contains("unknown variant") || l.contains("expected")).unwrap_or(&msg);
                return Err(invalid(first.trim().trim_start_matches("= ").to_string()));
            }
        }
        let p: Params = v
            .try_into()
            .map_err(|e: toml::de::Error| ParamError::Toml { origin: "overrides".into(), message: e.to_string() })?;
        p.validate()?;
        Ok(p)
    }

    /// Looks a scenario up by name (case-insensitive).
    pub fn scenario(&self, name: &str) -> Result<&Scenario, ParamError> {
        self.scenario.iter().find(|s| s.name.eq_ignore_ascii_case(name)).ok_or_else(|| ParamError::Invalid {
            field: "scenario".into(),
            value: name.into(),
            allowed: format!("one of {}", self.scenario.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ")),
        })
    }

    /// Static axle load 2Q0 = W + m g, N.
    pub fn static_axle_load(&self) -> f64 {
        self.wheelset.load + self.wheelset.mass * self.wheelset.gravity
    }
}

/// Recursive TOML merge: tables merge key by key, anything else (arrays included) is
/// replaced by the override.
fn merge(base: &mut toml::Value, over: toml::Value) {
    match (base, over) {
        (toml::Value::Table(b), toml::Value::Table(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(bv) => merge(bv, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_match_table_1() {
        let p = Params::defaults();
        p.validate().unwrap();
        assert_eq!(p.wheelset.mass, 1568.0);
        assert_eq!(p.suspension.kx, 1.35e5);
        assert_eq!(p.scenario.len(), 5);
        assert_eq!(p.scenario("p5").unwrap().radius, 350.0);
        // Prud'homme basis: 2Q0 = 98 kN + 1568 kg * 9.81 m/s^2.
        assert!((p.static_axle_load() - 113_382.08).abs() < 1e-6);
    }

    #[test]
    fn override_replaces_only_given_fields() {
        let p = Params::from_override("[contact]\nmu = 0.3\n", "test").unwrap();
        assert_eq!(p.contact.mu, 0.3);
        assert_eq!(p.contact.poisson, 0.28);
    }

    #[test]
    fn bad_values_name_the_field() {
        let e = Params::from_override("[contact]\nmu = -0.1\n", "t").unwrap_err().to_string();
        assert!(e.contains("contact.mu") && e.contains("-0.1"), "{e}");
        let e = Params::from_override("[dampers]\ncx = nan\n", "t").unwrap_err().to_string();
        assert!(e.contains("dampers.cx") && e.contains("NaN"), "{e}");
        let e = Params::from_override("[contact]\ngrid_nx = 0\n", "t").unwrap_err().to_string();
        assert!(e.contains("contact.grid_nx"), "{e}");
        let e = Params::from_override("[contact]\nmue = 1\n", "t").unwrap_err().to_string();
        assert!(e.contains("mue"), "{e}");
        let e = Params::from_override("[contact\n", "t").unwrap_err().to_string();
        assert!(e.contains("TOML"), "{e}");
        let e = Params::defaults().scenario("P9").unwrap_err().to_string();
        assert!(e.contains("P9") && e.contains("P1"), "{e}");
    }
}
