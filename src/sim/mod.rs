//! Candidate setup (host), the resumable lockstep step loop (generic over the lane type)
//! and the host-side finish (Γs, status). It sees the batch only through `crate::layout`.

pub mod run;
pub mod setup;

pub use run::{finish, run_steps, TraceRow};
pub use setup::{model_scalars, Candidate, SimError};

use serde::Serialize;

/// How a lane ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Status {
    /// Ran the whole window.
    Ok,
    /// Diverged or derailed; the objectives of this lane are not valid.
    Failed { reason: String, time: f64 },
}

impl Status {
    pub fn is_ok(&self) -> bool {
        matches!(self, Status::Ok)
    }
    pub fn label(&self) -> String {
        match self {
            Status::Ok => "ok".into(),
            Status::Failed { reason, .. } => format!("failed: {reason}"),
        }
    }
}

/// The objective vector of one candidate and the facts an engineer checks beside it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Outcome {
    /// Γw, N (paper Eq. 6), tread and flange.
    pub wear: f64,
    /// The flange's part of Γw: Eq. 6's rms taken over the flange's creep work alone (N; 0
    /// with a frictionless flange). Not additive: Γw ≤ its tread part + this.
    pub wear_flange: f64,
    /// Γc, m/s² (paper Eq. 4).
    pub comfort: f64,
    /// Γs, N (20 Hz, 0.5 m, 2 m mean, 0.15/99.85 percentiles).
    pub safety: f64,
    /// Prud'homme limit α(10 kN + 2Q0/3), N.
    pub safety_limit: f64,
    pub status: Status,
    /// max |y| over the window, m.
    pub max_lateral_displacement: f64,
    /// Fraction of window time with either flange in contact.
    pub flange_contact_fraction: f64,
    /// Peak flange force over the window, N.
    pub peak_flange_force: f64,
    /// EN 14363's instability measure: the largest rms of ΣY (band-passed f0 ± 2 Hz) over
    /// sliding 100 m windows, N; admissible up to half the Prud'homme limit.
    pub instability_rms: f64,
    /// Largest Y/Q of either wheel over the window (low-passed over 2 m of track), –.
    pub max_y_over_q: f64,
    /// Nadal's Y/Q limit at the flange angle (None where the geometry has no flange
    /// profile); a lane beyond it fails as a derailment risk.
    pub nadal_limit: Option<f64>,
    /// RK4 steps integrated.
    pub steps: u64,
    /// The bogie model's bodies (None in the wheelset model).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bogie: Option<Box<BogieOutcome>>,
}

/// The mean and the largest magnitude of one coordinate over the evaluated window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Motion {
    pub mean: f64,
    /// max |value|.
    pub max: f64,
}

/// One body of the bogie over the window: lateral displacement y (m) and yaw ψ (rad)
/// relative to the track under it; for a wheelset its part of Γw (N) and of the whole,
/// its Γs (N) and instability rms (N) (None for the frame).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BodyOutcome {
    pub y: Motion,
    pub yaw: Motion,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wear: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wear_share: Option<f64>,
    /// The flange's part of `wear`: the rms over the window and the wheels of the flange's
    /// creep work alone, N.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wear_flange: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub safety: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub instability_rms: Option<f64>,
}

/// The bogie's bodies: the wheelsets, leading first, and the frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BogieOutcome {
    pub wheelsets: [BodyOutcome; 2],
    pub frame: BodyOutcome,
}

use crate::contact::fastsim::Grid;
use crate::objectives::signal::{prudhomme_limit, SafetySettings};
use crate::params::Params;

/// The Γs pipeline settings of `p`.
pub fn safety_settings(p: &Params) -> SafetySettings {
    let s = &p.safety;
    SafetySettings {
        cutoff_hz: s.cutoff_hz,
        order: s.filter_order,
        sample_spacing_m: s.sample_spacing,
        mean_length_m: s.mean_length,
        lower_pct: s.lower_percentile,
        upper_pct: s.upper_percentile,
        instability_band_hz: s.instability_band_hz,
        instability_f_min: s.instability_f_min,
        instability_f_max: s.instability_f_max,
        instability_length_m: s.instability_length,
        instability_step_m: s.instability_step,
    }
}

/// The admissible Γs of `p` (Prud'homme), N.
pub fn safety_limit(p: &Params) -> f64 {
    prudhomme_limit(p.static_axle_load(), p.safety.prudhomme_alpha)
}

/// Steps averaged into one stored shift-force sample.
pub fn record_every(p: &Params) -> u64 {
    ((p.integration.record_interval / p.integration.dt).round() as u64).max(1)
}

/// The FASTSIM grid of `p`.
pub fn grid(p: &Params) -> Grid {
    Grid::new(p.contact.grid_nx, p.contact.grid_ny, p.contact.bound)
}

/// Time simulated past the window so the 20 Hz zero-phase filter has settled there:
/// the signal pipeline's edge pad, 6 cutoff periods (0.3 s at 20 Hz), s.
pub fn tail_time(p: &Params) -> f64 {
    crate::objectives::signal::EDGE_PAD_CUTOFF_PERIODS / p.safety.cutoff_hz
}
