//! The integration tests, one binary: each file of this folder is a module (one link
//! of the library instead of one per file; `cargo test --release NAME` filters by
//! module path, e.g. `parity::` or `gpu::`).

mod bogie;
mod cli;
mod common;
mod critical_speed;
mod dynamics;
mod en15302;
mod evaluator;
mod f32_twin;
mod fastsim;
mod fastsim_saturation;
mod flange_friction;
mod geometry_mbench;
mod gpu;
mod gpu_shaders;
mod gpu_twins;
mod hardening;
mod hertz_kalker;
mod layers;
mod maxwell;
mod optimize;
mod optimizer;
mod parity;
mod profile_geometry;
mod properties;
mod regression;
mod robust_route;
mod slurm_array;
mod stability;
mod study;
mod track_signal;
