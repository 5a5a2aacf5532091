//! Shader checks that need no device: every kernel module parses and validates with naga
//! in both precisions, and the host's uniform struct matches its WGSL declaration.
#![cfg(feature = "gpu")]

use bogieopt::batch::gpu::layout::StepParams;
use bogieopt::batch::gpu::shaders::{
    step_module, GeometryVariant, VehicleVariant, GEOMETRY_FILES, KERNEL_FILES, MAPPING_FILES, STEP_FILE,
};
use bogieopt::batch::gpu::{Mapping, Precision};
use bogieopt::contact::fastsim::Grid;
use bogieopt::params::Bound;

fn validate(source: &str, f64: bool) -> Result<naga::Module, String> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| e.emit_to_string(source))?;
    let caps = if f64 { naga::valid::Capabilities::FLOAT64 } else { naga::valid::Capabilities::empty() };
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
        .validate(&module)
        .map_err(|e| e.emit_to_string(source))?;
    Ok(module)
}

#[test]
fn step_module_validates_in_f32_and_f64_for_both_bounds_and_odd_grids() {
    for (nx, ny, bound) in [(10, 10, Bound::Parabolic), (7, 3, Bound::Elliptic), (1, 1, Bound::Parabolic)] {
        let g = Grid::new(nx, ny, bound);
        for map in [Mapping::Lane, Mapping::Strips] {
            for geo in [GeometryVariant::Constant, GeometryVariant::Profile] {
                for veh in [VehicleVariant::Wheelset, VehicleVariant::Bogie] {
                    validate(&step_module(Precision::F32, map, &g, geo, veh), false)
                        .unwrap_or_else(|e| panic!("f32 {map:?} {geo:?} {veh:?} {nx}x{ny}: {e}"));
                    validate(&step_module(Precision::F64, map, &g, geo, veh), true)
                        .unwrap_or_else(|e| panic!("f64 {map:?} {geo:?} {veh:?} {nx}x{ny}: {e}"));
                }
            }
        }
    }
}

#[test]
fn f64_variant_needs_the_float64_capability() {
    // The f64 module really is f64 (the alias substitution took effect): without the
    // capability naga rejects it.
    let g = Grid::new(10, 10, Bound::Parabolic);
    assert!(validate(
        &step_module(Precision::F64, Mapping::Lane, &g, GeometryVariant::Constant, VehicleVariant::Wheelset),
        false
    )
    .is_err());
}

#[test]
fn every_kernel_file_is_part_of_the_module() {
    let g = Grid::new(10, 10, Bound::Parabolic);
    for (k, map) in [Mapping::Lane, Mapping::Strips].into_iter().enumerate() {
        for (gi, geo) in [GeometryVariant::Constant, GeometryVariant::Profile].into_iter().enumerate() {
            let src = step_module(Precision::F32, map, &g, geo, VehicleVariant::Bogie);
            for (name, text) in KERNEL_FILES.iter().chain([&GEOMETRY_FILES[gi], &MAPPING_FILES[k], &STEP_FILE]) {
                assert!(src.contains(text), "{name} missing from the {map:?} {geo:?} module");
            }
            assert!(!src.contains(MAPPING_FILES[1 - k].1), "{map:?} module holds the other mapping");
            assert!(!src.contains(GEOMETRY_FILES[1 - gi].1), "{geo:?} module holds the other geometry");
        }
    }
}

#[test]
fn step_params_layout_matches_wgsl() {
    let g = Grid::new(10, 10, Bound::Parabolic);
    let m = validate(
        &step_module(Precision::F32, Mapping::Lane, &g, GeometryVariant::Constant, VehicleVariant::Wheelset),
        false,
    )
    .unwrap();
    let (_, ty) = m.types.iter().find(|(_, t)| t.name.as_deref() == Some("StepParams")).expect("StepParams in WGSL");
    let naga::TypeInner::Struct { members, span } = &ty.inner else { panic!("StepParams is not a struct") };
    assert_eq!(*span as usize, std::mem::size_of::<StepParams>());
    let rust: [(&str, usize); 4] = [
        ("padded", std::mem::offset_of!(StepParams, padded)),
        ("n_start", std::mem::offset_of!(StepParams, n_start)),
        ("n_count", std::mem::offset_of!(StepParams, n_count)),
        ("record_every", std::mem::offset_of!(StepParams, record_every)),
    ];
    assert_eq!(members.len(), rust.len());
    for (mem, (name, off)) in members.iter().zip(rust) {
        assert_eq!(mem.name.as_deref(), Some(name));
        assert_eq!(mem.offset as usize, off, "{name}");
    }
}
