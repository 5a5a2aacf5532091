//! WGSL sources: the kernel files of `kernels/` joined into one module behind a prelude
//! generated here (WGSL has no `#include`).
//!
//! The prelude carries everything that must match the host exactly: the precision (`alias
//! real = f32;` or `f64`, the one substitution that makes both variants from one source),
//! the buffer row indices (model fields from `ModelScalars::FIELDS`, state and status rows
//! from [`super::layout`]), the workgroup size and the FASTSIM grid. The grid's numbers are
//! computed in f64 as `Grid` and the CPU kernel compute them and written with Rust's
//! shortest round-trip formatting, so a literal converts to `real` exactly as `L::splat` does.
//!
//! GPU compilers may contract `a * b + c` into a fused multiply-add (naga emits no
//! `NoContraction`); that changes the last bits, which is why the f64 variant is compared
//! with the scalar reference at 1e-9 relative and not bit for bit.

use super::context::{Mapping, Precision};
use super::layout;
use crate::contact::fastsim::Grid;
use crate::dynamics::ModelScalars;

/// The kernel files, in the order they are joined (each mirrors one Rust kernel file).
/// One of [`MAPPING_FILES`] comes between them and `step.wgsl`.
pub const KERNEL_FILES: [(&str, &str); 9] = [
    ("bindings.wgsl", include_str!("../../../kernels/bindings.wgsl")),
    ("lane.wgsl", include_str!("../../../kernels/lane.wgsl")),
    ("track.wgsl", include_str!("../../../kernels/track.wgsl")),
    ("fastsim.wgsl", include_str!("../../../kernels/fastsim.wgsl")),
    ("model.wgsl", include_str!("../../../kernels/model.wgsl")),
    ("rhs.wgsl", include_str!("../../../kernels/rhs.wgsl")),
    ("bogie.wgsl", include_str!("../../../kernels/bogie.wgsl")),
    ("rk4.wgsl", include_str!("../../../kernels/rk4.wgsl")),
    ("accumulate.wgsl", include_str!("../../../kernels/accumulate.wgsl")),
];

/// The entry file, last.
pub const STEP_FILE: (&str, &str) = ("step.wgsl", include_str!("../../../kernels/step.wgsl"));

/// The mapping files: how candidates map onto invocations (`lane_index`, `is_writer`,
/// `creep_forces`).
pub const MAPPING_FILES: [(&str, &str); 2] = [
    ("creep_lane.wgsl", include_str!("../../../kernels/creep_lane.wgsl")),
    ("creep_strips.wgsl", include_str!("../../../kernels/creep_strips.wgsl")),
];

/// The geometry files: the profile variant's table lookup and contact (binding 9), or the
/// stub of the paper and conicity variants; [`GeometryVariant`] picks one.
pub const GEOMETRY_FILES: [(&str, &str); 2] = [
    ("profile_none.wgsl", include_str!("../../../kernels/profile_none.wgsl")),
    ("profile.wgsl", include_str!("../../../kernels/profile.wgsl")),
];

/// Which contact geometry a step module is compiled for: the paper and conicity
/// geometries share one variant (λ is a model field), the profile geometry has its own
/// (`GEOMETRY_PROFILE`, the table at binding 9).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GeometryVariant {
    Constant = 0,
    Profile = 1,
}

/// Which vehicle model a step module is compiled for (`Batch::bogie`, one per batch): the
/// paper's wheelset on a frame held on the track, or the bogie (`VEHICLE_BOGIE` and
/// `WHEELSETS` in the prelude; kernels/rk4.wgsl and step.wgsl branch on them at compile
/// time).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VehicleVariant {
    Wheelset = 0,
    Bogie = 1,
}

impl VehicleVariant {
    /// The variant of a batch.
    pub fn of(bogie: bool) -> Self {
        if bogie {
            VehicleVariant::Bogie
        } else {
            VehicleVariant::Wheelset
        }
    }

    /// Wheelsets the model integrates (ΣY records per block).
    pub fn wheelsets(self) -> usize {
        match self {
            VehicleVariant::Wheelset => 1,
            VehicleVariant::Bogie => 2,
        }
    }
}

/// `const VEHICLE_BOGIE` and `WHEELSETS` for `vehicle`.
pub fn vehicle_constants(vehicle: VehicleVariant) -> String {
    format!(
        "const VEHICLE_BOGIE: bool = {};\nconst WHEELSETS: u32 = {}u;\n",
        vehicle == VehicleVariant::Bogie,
        vehicle.wheelsets()
    )
}

/// `const PROFILE_*` lines: the profile table's header length, fields per node and field
/// indices, from `crate::dynamics::profile`.
pub fn profile_constants(variant: GeometryVariant) -> String {
    use crate::dynamics::profile::{q, FIELDS, PHI0, Z0};
    let mut s = format!("const GEOMETRY_PROFILE: bool = {};\n", variant == GeometryVariant::Profile);
    s += &format!("const PROFILE_HEADER: u32 = {}u;\n", PROFILE_HEADER);
    s += &format!(
        "const PROFILE_FIELDS: u32 = {FIELDS}u;\nconst PROFILE_Z0: u32 = {Z0}u;\nconst PROFILE_PHI0: u32 = {PHI0}u;\n"
    );
    let qs = [
        ("GAP", q::GAP),
        ("DR", q::DR),
        ("COS", q::COS),
        ("SIN", q::SIN),
        ("ARM", q::ARM),
        ("A1", q::A1),
        ("B1", q::B1),
        ("K", q::K),
        ("L1", q::L1),
        ("L2", q::L2),
        ("L3", q::L3),
        ("COUNT", q::COUNT),
    ];
    for (n, v) in qs {
        s += &format!("const PQ_{n}: u32 = {v}u;\n");
    }
    s
}

pub use layout::PROFILE_HEADER;

/// Entry point of the step kernel.
pub const ENTRY: &str = "run_steps";

/// The generated `ModelRaw` struct and its loader, over the `MF_*` indices of
/// `crate::layout::wgsl_constants`.
pub fn model_constants() -> String {
    let mut s = String::from("struct ModelRaw {\n");
    for f in ModelScalars::FIELDS {
        s += &format!("    {f}: real,\n");
    }
    s += "}\n\nfn model_raw(i: u32, pad: u32) -> ModelRaw {\n    return ModelRaw(\n";
    for f in ModelScalars::FIELDS {
        s += &format!("        model[MF_{} * pad + i],\n", f.to_uppercase());
    }
    s += "    );\n}\n";
    s
}

fn real_array(name: &str, v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("var<private> {name}: array<real, {}> = array<real, {}>({});\n", v.len(), v.len(), items.join(", "))
}

/// The FASTSIM grid and guards as constants: the same f64 numbers `fastsim` splats into
/// its lanes (the creep guard is the one of the precision's lane type).
pub fn grid_constants(g: &Grid, precision: Precision) -> String {
    use crate::contact::fastsim::{creep_guard, INCREMENT_GUARD, TAU_FLOOR};
    let inv_nx = 1.0 / g.nx as f64;
    // Midpoint of the marched interval: 1 − inv_nx/2 for the first (half) step, then 1 − 2k/nx.
    let xm_frac: Vec<f64> =
        (0..g.nx).map(|k| if k == 0 { 1.0 - 0.5 * inv_nx } else { 1.0 - 2.0 * k as f64 * inv_nx }).collect();
    let xc_frac: Vec<f64> = (0..g.nx).map(|k| 1.0 - (2 * k + 1) as f64 / g.nx as f64).collect();
    let guard = match precision {
        Precision::F32 => creep_guard::<f32>(),
        Precision::F64 => creep_guard::<f64>(),
    };
    let mut s = format!("const NX: u32 = {}u;\nconst NY: u32 = {}u;\n", g.nx, g.ny);
    s += &format!("const GRID_PEAK: real = {:?};\n", g.peak);
    s += &format!("const GRID_DY_FRAC: real = {:?};\n", 2.0 / g.ny as f64);
    s += &format!("const GRID_STEP_FRAC: real = {:?};\n", 2.0 * inv_nx);
    s += &format!("const FASTSIM_CREEP_GUARD: real = {guard:?};\n");
    s += &format!("const FASTSIM_INCREMENT_GUARD: real = {INCREMENT_GUARD:?};\n");
    s += &format!("const FASTSIM_TAU_FLOOR: real = {TAU_FLOOR:?};\n");
    s += &real_array("GRID_YHAT", &g.yhat);
    s += &real_array("GRID_SHAT", &g.shat);
    s += &real_array("GRID_SHAPE", &g.shape);
    s += &real_array("GRID_SHAPE_SQ", &g.shape_sq);
    s += &real_array("GRID_XM_FRAC", &xm_frac);
    s += &real_array("GRID_XC_FRAC", &xc_frac);
    s
}

/// The kernels' own constants, from the Rust items the CPU kernels use: the Y/Q floor and
/// filter length, the Hertz floor, the bit-level estimates of the f32 `rsqrt` and `cbrt`,
/// and the Newton steps that refine them in f64 (none in f32, where they are the CPU f32
/// lanes' functions themselves).
pub fn kernel_constants(precision: Precision) -> String {
    use crate::dynamics::rhs::{FLANGE_CAP_FLOOR, HERTZ_FLOOR, YQ_FLOOR};
    use crate::lane::scalar_f32::{CBRT_F32_B1, RSQRT_F32_MAGIC};
    use crate::sim::run::YQ_FILTER_LENGTH;
    let newton = match precision {
        Precision::F32 => 0,
        Precision::F64 => 2,
    };
    let mut s = format!("const YQ_FLOOR: real = {YQ_FLOOR:?};\n");
    s += &format!("const YQ_FILTER_LENGTH: real = {YQ_FILTER_LENGTH:?};\n");
    s += &format!("const HERTZ_FLOOR: real = {HERTZ_FLOOR:?};\n");
    s += &format!("const FLANGE_CAP_FLOOR: real = {FLANGE_CAP_FLOOR:?};\n");
    s += &format!("const CBRT_F32_B1: u32 = {CBRT_F32_B1}u;\n");
    s += &format!("const RSQRT_F32_MAGIC: u32 = {RSQRT_F32_MAGIC}u;\n");
    s += &format!("const RSQRT_REAL_NEWTON: u32 = {newton}u;\nconst CBRT_REAL_NEWTON: u32 = {newton}u;\n");
    s
}

/// The generated prelude for `precision`, `mapping`, `grid`, the geometry and the vehicle.
pub fn prelude(
    precision: Precision,
    mapping: Mapping,
    grid: &Grid,
    geometry: GeometryVariant,
    vehicle: VehicleVariant,
) -> String {
    let mut s = format!("// Generated by src/batch/gpu/shaders.rs: do not edit.\nalias real = {};\n", precision.name());
    s += &format!("const WORKGROUP_SIZE: u32 = {}u;\n", mapping.workgroup_size());
    s += &format!("const STRIP_UNITS: u32 = {}u;\n", 2 * grid.ny);
    s += &crate::layout::wgsl_constants();
    s += &layout::wgsl_constants();
    s += &model_constants();
    s += &grid_constants(grid, precision);
    s += &kernel_constants(precision);
    s += &profile_constants(geometry);
    s += &vehicle_constants(vehicle);
    s
}

/// The whole step module: prelude, the kernel files, the geometry file, the mapping file,
/// the entry file.
pub fn step_module(
    precision: Precision,
    mapping: Mapping,
    grid: &Grid,
    geometry: GeometryVariant,
    vehicle: VehicleVariant,
) -> String {
    let mut s = prelude(precision, mapping, grid, geometry, vehicle);
    let files =
        KERNEL_FILES.iter().chain([&GEOMETRY_FILES[geometry as usize], &MAPPING_FILES[mapping as usize], &STEP_FILE]);
    for (name, text) in files {
        s += &format!("\n// ---- kernels/{name} ----\n");
        s += text;
    }
    s
}
