//! The options shared by the commands that run candidates: [`RunOptions`] (what is run:
//! parameter overrides) and [`ExecOptions`] (how: backend, threads, GPU adapter).

use super::args::{parse_grid, parse_non_negative, parse_positive};
use super::usage;
use crate::batch::{Backend, Evaluator, GpuOptions, Precision};
use crate::params::{Bound, Params, Rails, VerticalLevel};
use clap::Args;
use std::path::PathBuf;

/// Options shared by every command that runs simulations; each overrides the parameter
/// file (embedded defaults or --config).
#[derive(Args, Debug, Clone, Default)]
pub struct RunOptions {
    /// Parameter file (TOML) overriding the embedded defaults; see `bogieopt defaults`.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Vertical irregularity level: ideal, low, high, paper, or A in rad·m (paper Eq. 2).
    #[arg(long, value_name = "LEVEL", allow_hyphen_values = true)]
    pub irregularity: Option<String>,
    /// Lateral alignment amplitude A_y, m (samples uniform in [-A_y, A_y]; 0 = none).
    #[arg(long, value_name = "M", value_parser = parse_non_negative, allow_hyphen_values = true)]
    pub lateral_amplitude: Option<f64>,
    /// Vertical profiles of the two rails: independent or alike.
    #[arg(long, value_name = "independent|alike")]
    pub rails: Option<String>,
    /// Contact geometry: paper (constant r0, δ0), conicity (r_i = r0 + σλ(y − y_r),
    /// λ = contact.conicity, default 0.15) or profile (S1002 on UIC60 1:40 contact tables,
    /// tread and flange contact from the profiles).
    #[arg(long, value_name = "paper|conicity|profile")]
    pub geometry: Option<String>,
    /// Vehicle model: wheelset (the paper's: one wheelset on a frame held on the track) or
    /// bogie (two wheelsets in a free frame on a secondary suspension, `[bogie]`; CPU
    /// backends).
    #[arg(long, value_name = "wheelset|bogie")]
    pub model: Option<String>,
    /// RK4 time step, s.
    #[arg(long, value_name = "S", value_parser = parse_positive, allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// FASTSIM grid NXxNY (elements per strip x strips).
    #[arg(long, value_name = "NXxNY", value_parser = parse_grid, allow_hyphen_values = true)]
    pub grid: Option<(usize, usize)>,
    /// FASTSIM traction bound: parabolic or elliptic.
    #[arg(long, value_name = "parabolic|elliptic")]
    pub bound: Option<String>,
    /// Evaluated track length L_s after the run-in, m.
    #[arg(long, value_name = "M", value_parser = parse_positive, allow_hyphen_values = true)]
    pub length: Option<f64>,
    /// Run-in length excluded from the objectives, m.
    #[arg(long, value_name = "M", value_parser = parse_non_negative, allow_hyphen_values = true)]
    pub run_in: Option<f64>,
}

impl RunOptions {
    /// Parameters after the file and the flags, validated.
    pub fn params(&self) -> anyhow::Result<Params> {
        let mut p = Params::load(self.config.as_deref())?;
        if let Some(v) = &self.irregularity {
            crate::track::parse_vertical(v).map_err(|e| usage(format!("--irregularity: {e}")))?;
            p.track.vertical = VerticalLevel::Name(v.clone());
        }
        if let Some(v) = self.lateral_amplitude {
            p.track.lateral_amplitude = v;
        }
        if let Some(v) = &self.rails {
            p.track.rails = v.parse::<Rails>().map_err(|e| usage(format!("--rails: {e}")))?;
        }
        if let Some(g) = &self.geometry {
            p.contact.geometry = g.parse().map_err(|e| usage(format!("--geometry: {e}")))?;
        }
        if let Some(m) = &self.model {
            p.vehicle.model = m.parse().map_err(|e| usage(format!("--model: {e}")))?;
        }
        if let Some(v) = self.dt {
            p.integration.dt = v;
            // Keep the shift-force record interval a whole number of steps >= dt.
            p.integration.record_interval = p.integration.record_interval.max(v);
        }
        if let Some((nx, ny)) = self.grid {
            p.contact.grid_nx = nx;
            p.contact.grid_ny = ny;
        }
        if let Some(b) = &self.bound {
            p.contact.bound = b.parse::<Bound>().map_err(|e| usage(format!("--bound: {e}")))?;
        }
        if let Some(v) = self.length {
            p.track.length = v;
        }
        if let Some(v) = self.run_in {
            p.track.run_in = v;
        }
        p.validate()?;
        Ok(p)
    }
}

/// Backend and threads, shared by the commands that run batches.
#[derive(Args, Debug, Clone)]
pub struct ExecOptions {
    /// Kernel backend: scalar (f64 reference), scalar-f32 (f32 twin of the GPU shader),
    /// simd (f64, 8 lanes), simd-f32 (16 lanes) or gpu (wgpu compute shaders, see
    /// --precision, --adapter, `bogieopt gpu-info`).
    /// Default: scalar for `simulate`, simd for the batch commands.
    #[arg(long, value_enum)]
    pub backend: Option<Backend>,
    /// Arithmetic of --backend gpu: f32 (every adapter) or f64 (adapters with SHADER_F64).
    /// The CPU backends name their precision themselves (simd, simd-f32).
    #[arg(long, value_enum, value_name = "P")]
    pub precision: Option<Precision>,
    /// GPU adapter for --backend gpu: its index or part of its name, as `bogieopt gpu-info`
    /// lists them (default: the first discrete, integrated, virtual, then CPU device).
    #[arg(long, value_name = "NAME|INDEX")]
    pub adapter: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N", value_parser = parse_threads, allow_hyphen_values = true)]
    pub threads: Option<usize>,
}

fn parse_threads(s: &str) -> Result<usize, String> {
    let v = parse_positive(s)?;
    if v.fract() != 0.0 || v > 1024.0 {
        return Err(format!("{s} is not allowed: threads is a whole number 1..=1024"));
    }
    Ok(v as usize)
}

impl ExecOptions {
    /// The backend (`default` where none was given); --precision and --adapter only with
    /// --backend gpu.
    pub fn backend(&self, default: Backend) -> anyhow::Result<Backend> {
        let b = self.backend.unwrap_or(default);
        if b != Backend::Gpu {
            if let Some(p) = self.precision {
                return Err(usage(format!(
                    "--precision {} applies to --backend gpu; the CPU backends name their precision \
                     (simd or scalar for f64, simd-f32 or scalar-f32 for f32)",
                    p.name()
                )));
            }
            if let Some(a) = &self.adapter {
                return Err(usage(format!("--adapter {a} applies to --backend gpu (backend here: {})", b.name())));
            }
        }
        Ok(b)
    }

    /// The GPU adapter and precision given (defaults: the preferred adapter, f32).
    pub fn gpu(&self) -> GpuOptions {
        GpuOptions { adapter: self.adapter.clone(), precision: self.precision.unwrap_or_default() }
    }

    /// The command's one evaluator.
    pub fn evaluator(&self, default: Backend) -> anyhow::Result<Evaluator> {
        Ok(Evaluator::with_gpu(self.backend(default)?, self.threads, self.gpu())?)
    }
}

/// The bogie model's bodies of an outcome as JSON fields (`wheelsets`, leading first, and
/// `frame`: mean and max |·| of y (m) and yaw (rad), each wheelset's Γw part (N), its share,
/// Γs and instability rms (N); NaN as null) added to `v`, and the vehicle model's name.
pub fn add_bodies_json(v: &mut serde_json::Value, o: &crate::sim::Outcome) {
    v["model"] = serde_json::json!(if o.bogie.is_some() { "bogie" } else { "wheelset" });
    if let Some(b) = &o.bogie {
        v["wheelsets"] = serde_json::json!(b.wheelsets);
        v["frame"] = serde_json::json!(b.frame);
    }
}
