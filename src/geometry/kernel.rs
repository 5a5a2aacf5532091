//! From the rigid contact geometry of a profile pair to the kernel's [`ProfileTable`]
//! (`crate::dynamics::profile`), and the process-wide cache that builds it once per pair.

use super::contact::{GeometryError, GeometryParams, ProfilePair};
use super::table::{self as gt, GeometryTable};
use crate::contact::fastsim::Flexibility;
use crate::contact::kalker::kalker_coefficients;
use crate::dynamics::profile::{q, slot, ProfileTable, FIELDS, PHI0, Z0};
use std::sync::{Arc, Mutex, OnceLock};

/// Half range (m) and spacing (m) of the kernel table: y − y_r from −12 to +12 mm every
/// 0.1 mm, the range of issue 10.
pub const Y_MAX: f64 = 0.012;
pub const DY: f64 = 1e-4;

/// A gap below this (m) counts as touching when the flange start is located.
const TOUCH: f64 = 1e-7;

/// The kernel table of `pair` from its geometry table `g` (zero yaw).
///
/// Hertz constants of a contact whose curvatures give no ellipse (NaN in `g`) are taken
/// from the nearest node of the same slot that has one, so the kernel never meets a NaN;
/// such nodes lie only where the slot's gap is large (it carries no load there).
pub fn kernel_table(pair: &ProfilePair, g: &GeometryTable) -> Result<ProfileTable, GeometryError> {
    let n = g.n;
    let centre = n / 2;
    // The kernel's r0: the centred wheelset's rolling radius, the mean of the two wheels'
    // (they differ on an asymmetric wheelset; each slot's DR is measured from this one r0).
    let r_centre = 0.5 * (g.at(centre, gt::R_LEFT) + g.at(centre, gt::R_RIGHT));
    let (z_c, roll_c) = (g.at(centre, gt::Z), g.at(centre, gt::ROLL));
    let shear = pair.params.youngs_modulus / (2.0 * (1.0 + pair.params.poisson));
    let mut fields = vec![0.0; n * FIELDS];
    for k in 0..n {
        let u = g.node_y(k);
        let out = &mut fields[k * FIELDS..(k + 1) * FIELDS];
        out[Z0] = g.at(k, gt::Z) - z_c;
        out[PHI0] = g.at(k, gt::ROLL) - roll_c;
        for wheel in 0..2 {
            for region in 0..2 {
                let src = |quantity| g.at(k, gt::slot(wheel, region, quantity));
                let dst = |quantity| slot(wheel, region, quantity);
                let delta = src(gt::q::CONTACT_ANGLE);
                out[dst(q::GAP)] = src(gt::q::GAP);
                out[dst(q::DR)] = src(gt::q::ROLLING_RADIUS) - r_centre;
                out[dst(q::COS)] = delta.cos();
                out[dst(q::SIN)] = delta.sin();
                out[dst(q::ARM)] = src(gt::q::CONTACT_Y) - u;
            }
        }
    }
    // Hertz and FASTSIM constants per slot, NaN-free (nearest valid node).
    for wheel in 0..2 {
        for region in 0..2 {
            let a1 = |k: usize| g.at(k, gt::slot(wheel, region, gt::q::HERTZ_A1));
            let valid: Vec<usize> = (0..n).filter(|&k| a1(k).is_finite() && a1(k) > 0.0).collect();
            if valid.is_empty() {
                return Err(GeometryError::Profile(format!(
                    "no Hertz ellipse anywhere in the {} {} contact",
                    ["left", "right"][wheel],
                    ["tread", "flange"][region]
                )));
            }
            for k in 0..n {
                let j = *valid.iter().min_by_key(|&&j| j.abs_diff(k)).expect("not empty");
                let at = |quantity| g.at(j, gt::slot(wheel, region, quantity));
                let (a1, b1, kh) = (at(gt::q::HERTZ_A1), at(gt::q::HERTZ_B1), at(gt::q::HERTZ_K));
                let c = kalker_coefficients(a1, b1, pair.params.poisson)
                    .map_err(|e| GeometryError::Profile(format!("Kalker coefficients at node {j}: {e}")))?;
                let flex = Flexibility::new(c.c11, c.c22, c.c23, shear, a1 / b1);
                let out = &mut fields[k * FIELDS..(k + 1) * FIELDS];
                out[slot(wheel, region, q::A1)] = a1;
                out[slot(wheel, region, q::B1)] = b1;
                out[slot(wheel, region, q::K)] = kh;
                out[slot(wheel, region, q::L1)] = flex.l1_per_a;
                out[slot(wheel, region, q::L2)] = flex.l2_per_a;
                out[slot(wheel, region, q::L3)] = flex.l3_per_a;
            }
        }
    }
    // Flange start: the first shift (either side) at which a flange candidate touches.
    let touching = |k: usize, wheel: usize| g.at(k, gt::slot(wheel, 1, gt::q::GAP)) < TOUCH;
    let left = (centre..n).find(|&k| touching(k, 0)).map(|k| g.node_y(k));
    let right = (0..=centre).rev().find(|&k| touching(k, 1)).map(|k| -g.node_y(k));
    let flange_start = match (left, right) {
        (Some(l), Some(r)) => l.min(r),
        _ => return Err(GeometryError::Profile(format!("no flange contact within ±{} mm", Y_MAX * 1e3))),
    };
    // The steepest flange angle (Nadal's limit). On S1002/UIC60 it is where the flange
    // first touches (1.223 rad at 6.3 mm); beyond it the rigid contact runs up the flange
    // (0.68 rad at 12 mm) as the wheel climbs. The derailment limit is the end of the table:
    // a wheel that has climbed that far has left the geometry the kernel knows.
    let angle = (centre..n).map(|k| g.at(k, gt::DELTA_LEFT)).fold(f64::MIN, f64::max);
    let climb = g.node_y(n - 1);
    Ok(ProfileTable { y0: g.y0, inv_dy: 1.0 / g.dy, n, fields, r_centre, flange_start, climb, flange_angle: angle })
}

/// Where a kernel table's profile pair comes from: files (None: the embedded S1002 or
/// UIC60 1:40), one per wheel (`[left, right]`), the wheels' nominal radii, and the
/// mounting and elastic constants.
#[derive(Clone, Debug, PartialEq)]
pub struct PairSource {
    /// Wheel profile files `[left, right]`, each with the parameter field that named it.
    pub wheels: [Option<(std::path::PathBuf, &'static str)>; 2],
    pub rail: Option<std::path::PathBuf>,
    /// Nominal rolling radii at the tape circles `[left, right]` (m).
    pub radius: [f64; 2],
    pub gauge: f64,
    pub flange_back_spacing: f64,
    pub rail_incline: f64,
    pub youngs_modulus: f64,
    pub poisson: f64,
}

impl PairSource {
    /// The embedded pair at the Manchester benchmark settings.
    pub fn benchmark(youngs_modulus: f64, poisson: f64) -> PairSource {
        let g = GeometryParams::default();
        PairSource {
            wheels: [None, None],
            rail: None,
            radius: [g.nominal_radius; 2],
            gauge: g.gauge,
            flange_back_spacing: g.flange_back_spacing,
            rail_incline: g.rail_incline,
            youngs_modulus,
            poisson,
        }
    }

    /// Reads the profile file `path` names for `field` (None: the embedded one of `kind`).
    pub fn profile(
        path: Option<&std::path::Path>,
        kind: super::ProfileKind,
        field: &'static str,
    ) -> Result<super::Profile, GeometryError> {
        match path {
            None if kind == super::ProfileKind::Wheel => Ok(super::default_wheel()),
            None => Ok(super::default_rail()),
            Some(p) => {
                let name = p.display().to_string();
                let file = |message: String| GeometryError::File { field, path: name.clone(), message };
                let text = crate::io::read_to_string_capped(p, crate::io::PROFILE_BYTES_MAX)
                    .map_err(|e| file(format!("cannot read it: {e}")))?;
                super::parse_profile(&text, &name, kind).map_err(|e| file(e.to_string()))
            }
        }
    }

    /// The profile pair (splines placed on the track).
    pub fn pair(&self) -> Result<ProfilePair, GeometryError> {
        let params = GeometryParams {
            youngs_modulus: self.youngs_modulus,
            poisson: self.poisson,
            gauge: self.gauge,
            flange_back_spacing: self.flange_back_spacing,
            rail_incline: self.rail_incline,
            ..GeometryParams::default()
        };
        let wheel = |w: &Option<(std::path::PathBuf, &'static str)>| {
            PairSource::profile(
                w.as_ref().map(|(p, _)| p.as_path()),
                super::ProfileKind::Wheel,
                w.as_ref().map_or("profiles.wheel", |(_, f)| f),
            )
        };
        let left = wheel(&self.wheels[0])?;
        let rail = PairSource::profile(self.rail.as_deref(), super::ProfileKind::Rail, "profiles.rail")?;
        if self.wheels[0] == self.wheels[1] {
            let params = GeometryParams { nominal_radius: self.radius[0], ..params };
            if self.radius[0] == self.radius[1] {
                return ProfilePair::new(&left, &rail, params);
            }
            return ProfilePair::asymmetric([&left, &left], &rail, params, self.radius);
        }
        let right = wheel(&self.wheels[1])?;
        ProfilePair::asymmetric([&left, &right], &rail, params, self.radius)
    }
}

/// The kernel table of the embedded S1002/UIC60 pair (Manchester benchmark settings)
/// with Young's modulus `youngs_modulus` (Pa) and Poisson ratio `poisson`.
pub fn benchmark_kernel_table(youngs_modulus: f64, poisson: f64) -> Result<Arc<ProfileTable>, GeometryError> {
    pair_kernel_table(&PairSource::benchmark(youngs_modulus, poisson))
}

/// The kernel table of `src`, built once per process and source (files are read once:
/// the cache is keyed by their paths) and shared.
pub fn pair_kernel_table(src: &PairSource) -> Result<Arc<ProfileTable>, GeometryError> {
    type Cache = Mutex<Vec<(PairSource, Arc<ProfileTable>)>>;
    static CACHE: OnceLock<Cache> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
    let lookup = || {
        let held = cache.lock().unwrap_or_else(|e| e.into_inner());
        held.iter().find(|(k, _)| k == src).map(|(_, t)| t.clone())
    };
    if let Some(t) = lookup() {
        return Ok(t);
    }
    // Built outside the lock: the build runs on rayon, and a rayon worker blocked on this
    // lock (another candidate's setup in the same pool) would never run the build's jobs,
    // a deadlock. Concurrent first users may each build the (identical) table; the first
    // stored is the one every caller gets.
    let pair = src.pair()?;
    let g = GeometryTable::build(&pair, Y_MAX, DY, 0.0)?;
    let t = Arc::new(kernel_table(&pair, &g)?);
    let mut held = cache.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, first)) = held.iter().find(|(k, _)| k == src) {
        return Ok(first.clone());
    }
    held.push((src.clone(), t.clone()));
    Ok(t)
}
