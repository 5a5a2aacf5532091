//! Dampers with series stiffness (issue 19: Maxwell elements, one state per damper sum;
//! docs/model.md §5): a damper behind a very soft spring transmits nothing, a spring too
//! stiff for the step leaves the rigid damper's bits, the backends agree with the states
//! in the loop (SIMD f64 = scalar bit for bit, f32 within 1e-3), bad values name the field
//! and the GPU refuses them. The linear and nonlinear critical speeds with them are in
//! `stability::maxwell_dampers_linear_and_nonlinear_critical_speeds_agree`.

use bogieopt::batch::{Backend, Evaluator};
use bogieopt::params::{Geometry, Model, Params};
use bogieopt::sim::{Candidate, Outcome};
use std::sync::Arc;

use crate::common::{assert_backends_agree, bits};

fn run(p: Params, scenario: &str, dampers: [f64; 3]) -> Outcome {
    run_at(p, scenario, dampers, None)
}

fn run_at(p: Params, scenario: &str, dampers: [f64; 3], speed: Option<f64>) -> Outcome {
    let mut c = Candidate::new(Arc::new(p), scenario).unwrap();
    c.dampers = dampers;
    if let Some(v) = speed {
        c.speed = v;
    }
    let o = Evaluator::new(Backend::Scalar, Some(1)).unwrap().evaluate(&[c], None).unwrap().remove(0);
    assert!(o.status.is_ok(), "{}", o.status.label());
    o
}

fn short(model: Model, geometry: Geometry) -> Params {
    let mut p = Params::defaults();
    p.vehicle.model = model;
    p.contact.geometry = geometry;
    p.track.run_in = 20.0;
    p.track.length = 200.0;
    p
}

/// A lateral damper of 1e5 N s/m behind a 1 N/m spring carries at most k times the
/// lateral travel (about 5e-3 N against the primary springs' kN, 5e-6 of them): the run
/// is the run without that damper, within 1e-4 (Γw, Γc, Γs, max |y|; measured up to
/// 3e-5, on the profiles, whose contact-point jumps amplify the difference), on irregular
/// track at 25 m/s (below hunting, where a run would amplify any difference) in both
/// models, conicity and profile geometries.
#[test]
fn a_damper_behind_a_very_soft_spring_transmits_nothing() {
    for model in [Model::Wheelset, Model::Bogie] {
        for geometry in [Geometry::Conicity, Geometry::Profile] {
            let p = short(model, geometry);
            let none = run_at(p.clone(), "P1", [1e5, 0.0, 1e5], Some(25.0));
            let mut soft = p;
            soft.dampers.series_ky = 1.0;
            let behind = run_at(soft, "P1", [1e5, 1e5, 1e5], Some(25.0));
            for (name, a, b) in [
                ("wear", none.wear, behind.wear),
                ("comfort", none.comfort, behind.comfort),
                ("safety", none.safety, behind.safety),
                ("max |y|", none.max_lateral_displacement, behind.max_lateral_displacement),
            ] {
                let rel = (a - b).abs() / a.abs();
                eprintln!("{model:?} {geometry:?} {name}: {a} / {b} ({rel:.1e})");
                assert!(rel <= 1e-4, "{model:?} {geometry:?} {name}: {a} without, {b} behind 1 N/m");
            }
        }
    }
}

/// A series spring so stiff that the relaxation time c/k is below the step acts as the
/// rigid damper (`sim::setup::maxwell_rate`): the same bits as without it.
#[test]
fn a_series_spring_stiffer_than_the_step_resolves_is_the_rigid_damper() {
    let p = short(Model::Bogie, Geometry::Paper);
    let rigid = run(p.clone(), "P3", [1e5, 1e4, 1e5]);
    let mut stiff = p.clone();
    // c/k = 1e5 / 2.1e8 < dt = 5e-4 s for Cx, Cz; 1e4 / 2.1e8 for Cy.
    (stiff.dampers.series_kx, stiff.dampers.series_ky, stiff.dampers.series_kz) = (2.1e8, 2.1e8, 2.1e8);
    let same = run(stiff, "P3", [1e5, 1e4, 1e5]);
    assert_eq!(bits(&rigid), bits(&same));
    // Just inside the step (c/k = 2 dt for Cx, Cz) the elements act: other numbers.
    let mut acting = p;
    (acting.dampers.series_kx, acting.dampers.series_kz) = (1e8, 1e8);
    assert_ne!(bits(&rigid), bits(&run(acting, "P3", [1e5, 1e4, 1e5])));
}

/// Ten candidates of each model with Maxwell dampers (scenarios, speeds, dampers, seeds;
/// paper and profile geometries): SIMD f64 equals the scalar reference bit for bit under
/// every instruction set, the f32 backends within 1e-3 on Γw and Γc (Γs within 1e-3 or
/// 1 N).
#[test]
fn maxwell_backends_agree() {
    for (model, geometry) in [(Model::Wheelset, Geometry::Paper), (Model::Bogie, Geometry::Profile)] {
        let mut p = short(model, geometry);
        p.track.length = 40.0;
        (p.dampers.series_kx, p.dampers.series_ky, p.dampers.series_kz) = (2e7, 5e6, 5e6);
        let p = Arc::new(p);
        let cands: Vec<Candidate> = (0..10usize)
            .map(|k| {
                let mut c = Candidate::new(p.clone(), ["P1", "P2", "P3", "P4", "P5"][k % 5]).unwrap();
                c.speed = [20.0, 30.0][k / 5];
                c.dampers = [1e5 + 4e4 * k as f64, 1e3 + 1e4 * (k as f64 * 7.0 % 5.0), 1e5];
                c.seed = 1 + k as u64 % 3;
                c
            })
            .collect();
        assert_backends_agree(&cands, &format!("{model:?}"));
    }
}

/// A negative series stiffness names the field; the GPU kernels have rigid dampers and
/// refuse a candidate with series stiffness before any work.
#[test]
fn bad_series_stiffness_names_the_field() {
    for path in ["dampers.series_kx", "dampers.series_ky", "dampers.series_kz"] {
        let e = Params::defaults().with_overrides(&[(path.into(), "-1".into())]).unwrap_err().to_string();
        assert!(e.contains(path) && e.contains("-1"), "{e}");
    }
}
// The wheelset model's Maxwell dampers on the GPU: `gpu::gpu_maxwell_dampers_match_the_reference`.
