//! Linear stability (issue 19, part 2): the model linearised about its equilibrium on
//! ideal track, its eigenvalues against speed, and the linear critical speed where the
//! least damped mode's damping ratio crosses zero.
//!
//! The state is x = (q, q̇) with q = (x, y, z, ψ, φ) (`dynamics::State`). The equilibrium
//! is the quasi-static solution (`dynamics::steady`, q̇ = 0; on tangent track and
//! symmetric wheels the centre), the Jacobian A = ∂ẋ/∂x a central difference of the same
//! right-hand side the integrator uses (`rhs_f64`), so FASTSIM's creep forces enter with
//! their own linear coefficients; the eigenvalues are those of A (nalgebra's real Schur
//! form). A mode's damping ratio is ζ = −Re λ / |λ| and its frequency |Im λ| / 2π; the
//! mode shape (an eigenvector by inverse iteration) names its dominant coordinate.

use super::StudyError;
use crate::contact::fastsim::{CreepLaw, Grid};
use crate::contact::fastsim::{LinearCreep, Outlined};
use crate::dynamics::bogie::{bogie_motion, BogieLanes, BogieScalars, BogieState};
use crate::dynamics::steady::{derivative, newton, Site};
use crate::dynamics::{contact_sums, ModelLanes, ModelScalars, ProfileTable, State, TrackSample};
use crate::params::{Geometry, Model, Params};
use crate::sim::Candidate;
use nalgebra::{Complex, DMatrix, DVector};
use std::sync::Arc;

/// The wheelset model's coordinates, in `dynamics::State` order.
pub const COORDINATES: [&str; 5] = ["longitudinal", "lateral", "vertical", "yaw", "roll"];

/// The bogie model's coordinates, in `BogieState::to_vec` order: the frame, then the
/// leading and the trailing wheelset.
pub const BOGIE_COORDINATES: [&str; 15] = [
    "frame lateral",
    "frame vertical",
    "frame roll",
    "frame pitch",
    "frame yaw",
    "leading longitudinal",
    "leading lateral",
    "leading vertical",
    "leading yaw",
    "leading roll",
    "trailing longitudinal",
    "trailing lateral",
    "trailing vertical",
    "trailing yaw",
    "trailing roll",
];

/// Central-difference steps of the wheelset's coordinates (m, m, m, rad, rad) and rates
/// (/s). Small enough that FASTSIM stays in its adhesion (linear) range, large enough that
/// rounding of the forces (~1e-16 of 1e5 N) stays below 1e-8 of the coefficients.
const WHEELSET_STEPS: [f64; 10] = [1e-7, 1e-7, 1e-9, 1e-8, 1e-8, 1e-6, 1e-6, 1e-8, 1e-7, 1e-7];
/// The frame's (y, z, roll, pitch, yaw, then their rates): on soft springs, not on Hertz.
const FRAME_STEPS: [f64; 10] = [1e-7, 1e-7, 1e-8, 1e-8, 1e-8, 1e-6, 1e-6, 1e-7, 1e-7, 1e-7];

/// Largest acceleration (m/s², rad/s²) left at an equilibrium that is accepted.
pub const EQUILIBRIUM_TOL: f64 = 1e-9;

/// What to analyse: the scenario's vehicle and curve (on ideal track), the dampers and the
/// speeds. The model is the parameters' `vehicle.model`.
#[derive(Clone, Debug)]
pub struct StabilitySpec {
    pub scenario: String,
    /// (Cx, Cy, Cz) per axle box, N s/m; None: the parameter file's (the paper's d0).
    pub dampers: Option<[f64; 3]>,
    /// Speeds, m/s, ascending.
    pub speeds: Vec<f64>,
    /// The tangential law: FASTSIM (the model's) or Kalker's linear theory without spin
    /// (the classical analysis's).
    pub creep: CreepLaw,
}

/// One eigenvalue (of a complex pair, the one with Im ≥ 0).
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// λ = re + i im, 1/s.
    pub re: f64,
    pub im: f64,
    /// ζ = −re / |λ| (1 for λ = 0).
    pub damping_ratio: f64,
    /// |im| / 2π, Hz.
    pub frequency_hz: f64,
    /// Amplitude of each coordinate in the mode (the model's coordinate list; angles times
    /// the length that turns them into a displacement: a0 for rolls and wheelset yaw, the
    /// semi-wheelbase for the frame's pitch and yaw), the largest 1.
    pub shape: Vec<f64>,
    /// Index of the largest entry of `shape`.
    pub dominant: usize,
    /// The coordinate names `shape` follows.
    pub coordinates: &'static [&'static str],
}

impl Mode {
    pub fn dominant_name(&self) -> &'static str {
        self.coordinates[self.dominant]
    }
}

/// The analysis at one speed.
#[derive(Clone, Debug)]
pub struct SpeedPoint {
    pub speed: f64,
    /// The equilibrium coordinates (m, rad; the model's list) and the largest acceleration
    /// left there.
    pub equilibrium: Vec<f64>,
    pub residual: f64,
    /// Every mode, least damped first.
    pub modes: Vec<Mode>,
}

impl SpeedPoint {
    pub fn least_damped(&self) -> &Mode {
        &self.modes[0]
    }
}

/// The result over the speed range.
#[derive(Clone, Debug)]
pub struct Stability {
    pub points: Vec<SpeedPoint>,
    /// Lowest speed where a stable design's least damping ratio crosses zero, refined by
    /// bisection to 1e-6 relative; None when stable over the range or already unstable at
    /// its lowest speed (then `unstable_at_lowest`).
    pub critical_speed: Option<f64>,
    /// The least damped mode at the critical speed (its frequency is the linear hunting
    /// frequency).
    pub critical_mode: Option<Mode>,
    pub unstable_at_lowest: bool,
    /// The first speed at which no quasi-static equilibrium was found (the analysis stops
    /// there), if any.
    pub no_equilibrium_from: Option<f64>,
    /// The model's coordinate names (of `equilibrium` and the mode shapes).
    pub coordinates: &'static [&'static str],
}

/// The linear system at one speed.
#[derive(Clone, Debug)]
pub struct Linearised {
    pub equilibrium: Vec<f64>,
    pub residual: f64,
    /// A, row-major (2n × 2n for n coordinates): ẋ ≈ A (x − x_eq).
    pub jacobian: Vec<Vec<f64>>,
    /// Per coordinate, the length that turns it into a displacement (1 for lengths).
    pub scale: Vec<f64>,
    pub coordinates: &'static [&'static str],
}

/// The right-hand side of a model evaluated alone: x = (q, q̇) ↦ ẋ.
type Rhs<'a> = Box<dyn Fn(&[f64]) -> Vec<f64> + 'a>;

/// A model evaluated alone on ideal track ([`Rhs`]), with its central-difference steps,
/// shape scales and coordinate names.
struct System<'a> {
    f: Rhs<'a>,
    steps: Vec<f64>,
    scale: Vec<f64>,
    coordinates: &'static [&'static str],
}

/// The model's constants at `speed` with the spec's dampers, and the profile table when
/// the geometry is `profile`.
pub fn setup(
    spec: &StabilitySpec,
    base: &Params,
    speed: f64,
) -> Result<(ModelScalars, Grid, Option<Arc<ProfileTable>>), StudyError> {
    let mut p = base.clone();
    // Constant speed, no disturbance: the linearisation is about the equilibrium.
    p.integration.speed_ramp = 0.0;
    p.integration.initial_lateral = 0.0;
    let params = Arc::new(p);
    let mut c = Candidate::new(params.clone(), &spec.scenario)?;
    if let Some(d) = spec.dampers {
        c.dampers = d;
    }
    c.speed = speed;
    let model = crate::sim::setup::model_scalars(&c)?;
    let table = match params.contact.geometry {
        Geometry::Profile => Some(crate::sim::setup::profile_table(&params)?),
        _ => None,
    };
    Ok((model, crate::sim::grid(&params), table))
}

/// The bogie's constants from the parameters' `[bogie]` (one mapping, `sim::setup`'s).
pub use crate::sim::setup::bogie_scalars;

/// Central-difference step of a Maxwell damper state (a force, N; it enters linearly).
const DAMPER_STEP: f64 = 1e-3;

/// The Maxwell damper states (`State::d` indices, in [x, y, z, φ, ψ] order) that the
/// model integrates: those of the dampers with a series stiffness. They follow the
/// coordinates and rates in the state vector, per wheelset (a rigid damper's state is
/// constant at 0 in the kernel and would add a zero eigenvalue here).
fn maxwell(model: &ModelScalars) -> Vec<usize> {
    let rate = model.maxwell_rates();
    (0..5).filter(|&k| rate[k] > 0.0).collect()
}

fn wheelset_system<'a>(model: &ModelScalars, site: Site<'a>) -> System<'a> {
    let m = ModelLanes::<f64>::gather(std::slice::from_ref(model));
    let a0 = model.a0;
    let mut steps = WHEELSET_STEPS.to_vec();
    let dampers = maxwell(model);
    steps.extend(dampers.iter().map(|_| DAMPER_STEP));
    System {
        f: Box::new(move |x: &[f64]| {
            let mut s = State::zero();
            s.q.copy_from_slice(&x[..5]);
            s.v.copy_from_slice(&x[5..10]);
            for (i, &k) in dampers.iter().enumerate() {
                s.d[k] = x[10 + i];
            }
            let d = derivative(&m, &site, &s);
            d.q.iter().chain(d.v.iter()).copied().chain(dampers.iter().map(|&k| d.d[k])).collect()
        }),
        steps,
        scale: vec![1.0, 1.0, 1.0, a0, a0],
        coordinates: &COORDINATES,
    }
}

fn bogie_system<'a>(model: &ModelScalars, bogie: &BogieScalars, site: Site<'a>) -> System<'a> {
    let m = ModelLanes::<f64>::gather(std::slice::from_ref(model));
    let b = BogieLanes::<f64>::splat(bogie);
    let (a0, a) = (model.a0, bogie.semi_wheelbase);
    let tr = TrackSample { z: [0.0; 2], dz: [0.0; 2], y: 0.0, dy: 0.0 };
    let mut steps = FRAME_STEPS[..5].to_vec();
    steps.extend_from_slice(&WHEELSET_STEPS[..5]);
    steps.extend_from_slice(&WHEELSET_STEPS[..5]);
    steps.extend_from_slice(&FRAME_STEPS[5..]);
    steps.extend_from_slice(&WHEELSET_STEPS[5..]);
    steps.extend_from_slice(&WHEELSET_STEPS[5..]);
    let dampers = maxwell(model);
    steps.extend(dampers.iter().chain(&dampers).map(|_| DAMPER_STEP));
    let n = 2 * crate::dynamics::bogie::BOGIE_COORDINATES;
    let wheelset_scale = [1.0, 1.0, 1.0, a0, a0];
    let mut scale = vec![1.0, 1.0, a0, a, a];
    scale.extend_from_slice(&wheelset_scale);
    scale.extend_from_slice(&wheelset_scale);
    // A wheelset's contact depends on its own state alone: the last few are kept, so that
    // a perturbation of the frame or of the other wheelset runs no FASTSIM (the Jacobian's
    // 60 columns take 42 contact evaluations instead of 240).
    type Contact = ([f64; 5], crate::dynamics::Outputs<f64>);
    let cache: std::cell::RefCell<Vec<([u64; 10], Contact)>> = std::cell::RefCell::new(Vec::new());
    System {
        f: Box::new(move |x: &[f64]| {
            let mut st = BogieState::from_vec(&x[..n]);
            let nd = dampers.len();
            for (i, &k) in dampers.iter().enumerate() {
                st.wheelsets[0].d[k] = x[n + i];
                st.wheelsets[1].d[k] = x[n + nd + i];
            }
            let contact = |w: &State<f64>| -> Contact {
                let mut key = [0u64; 10];
                for i in 0..5 {
                    key[i] = w.q[i].to_bits();
                    key[5 + i] = w.v[i].to_bits();
                }
                if let Some((_, c)) = cache.borrow().iter().find(|(k, _)| *k == key) {
                    return *c;
                }
                let mut look = site.table.map(|t| t.lookup::<f64>());
                let c = match site.creep {
                    CreepLaw::Fastsim => contact_sums(&m, site.grid, look.as_mut(), &tr, w, Outlined),
                    CreepLaw::Linear => contact_sums(&m, site.grid, look.as_mut(), &tr, w, LinearCreep),
                };
                let mut cache = cache.borrow_mut();
                if cache.len() >= 8 {
                    cache.remove(0);
                }
                cache.push((key, c));
                c
            };
            let contacts = [contact(&st.wheelsets[0]), contact(&st.wheelsets[1])];
            let d = bogie_motion(&m, &b, &st, contacts).0;
            let mut out = d.to_vec();
            for w in &d.wheelsets {
                out.extend(dampers.iter().map(|&k| w.d[k]));
            }
            out
        }),
        steps,
        scale,
        coordinates: &BOGIE_COORDINATES,
    }
}

/// The quasi-static equilibrium on ideal track: `dynamics::steady::newton` on the
/// system's accelerations at zero rates.
fn equilibrium(sys: &System, start: Option<&[f64]>) -> (Vec<f64>, f64, usize) {
    let n = sys.scale.len();
    let acc = |q: &[f64]| -> Vec<f64> {
        // At rest every damper state is 0 (its rate C g − D vanishes with g and D).
        let mut x = q.to_vec();
        x.resize(sys.steps.len(), 0.0);
        (sys.f)(&x)[n..2 * n].to_vec()
    };
    newton(&acc, &sys.steps[..n], start, EQUILIBRIUM_TOL)
}

fn linearise_system(sys: &System, speed: f64, start: Option<&[f64]>) -> Result<Linearised, StudyError> {
    let (q, residual, iterations) = equilibrium(sys, start);
    if !(residual <= EQUILIBRIUM_TOL * 1e3) {
        return Err(StudyError::Io(format!(
            "no equilibrium found at {speed} m/s: an acceleration of {residual:.3e} is left after {iterations} Newton iterations"
        )));
    }
    let order = sys.steps.len();
    let mut x0 = q.clone();
    x0.resize(order, 0.0);
    let mut jac = vec![vec![0.0; order]; order];
    for j in 0..order {
        let (mut xp, mut xm) = (x0.clone(), x0.clone());
        xp[j] += sys.steps[j];
        xm[j] -= sys.steps[j];
        let (fp, fm) = ((sys.f)(&xp), (sys.f)(&xm));
        for i in 0..order {
            jac[i][j] = (fp[i] - fm[i]) / (2.0 * sys.steps[j]);
        }
    }
    Ok(Linearised { equilibrium: q, residual, jacobian: jac, scale: sys.scale.clone(), coordinates: sys.coordinates })
}

/// Equilibrium and Jacobian of the wheelset model.
pub fn linearise(model: &ModelScalars, site: &Site) -> Result<Linearised, StudyError> {
    linearise_system(&wheelset_system(model, *site), model.speed, None)
}

/// Equilibrium and Jacobian of the bogie model.
pub fn linearise_bogie(model: &ModelScalars, bogie: &BogieScalars, site: &Site) -> Result<Linearised, StudyError> {
    linearise_system(&bogie_system(model, bogie, *site), model.speed, None)
}

/// The modes of a linear system, least damped first (one of each complex pair).
pub fn modes(lin: &Linearised) -> Result<Vec<Mode>, StudyError> {
    let order = lin.jacobian.len();
    let a = DMatrix::from_fn(order, order, |i, j| lin.jacobian[i][j]);
    if a.iter().any(|v| !v.is_finite()) {
        return Err(StudyError::Io("the Jacobian has a non-finite entry".into()));
    }
    let schur = nalgebra::Schur::try_new(a.clone(), 1e-14, 10_000)
        .ok_or_else(|| StudyError::Io("the eigenvalue iteration did not converge".into()))?;
    let ac = a.map(|v| Complex::new(v, 0.0));
    let mut out = Vec::new();
    for l in schur.complex_eigenvalues().iter() {
        if l.im < 0.0 {
            continue;
        }
        let shape = mode_shape(&ac, *l, &lin.scale);
        let dominant = (0..shape.len()).max_by(|&i, &j| shape[i].total_cmp(&shape[j])).unwrap_or(0);
        let norm = l.norm();
        out.push(Mode {
            re: l.re,
            im: l.im,
            damping_ratio: if norm > 0.0 { -l.re / norm } else { 1.0 },
            frequency_hz: l.im / (2.0 * std::f64::consts::PI),
            shape,
            dominant,
            coordinates: lin.coordinates,
        });
    }
    out.sort_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio).then(a.frequency_hz.total_cmp(&b.frequency_hz)));
    Ok(out)
}

/// The eigenvector of `lin`'s Jacobian for the eigenvalue λ = re + i·im (the whole state:
/// coordinates, then rates), of unit norm.
pub fn eigenvector(lin: &Linearised, re: f64, im: f64) -> Vec<Complex<f64>> {
    let order = lin.jacobian.len();
    let a = DMatrix::from_fn(order, order, |i, j| Complex::new(lin.jacobian[i][j], 0.0));
    inverse_iteration(&a, Complex::new(re, im)).iter().copied().collect()
}

fn inverse_iteration(a: &DMatrix<Complex<f64>>, l: Complex<f64>) -> DVector<Complex<f64>> {
    let order = a.nrows();
    let shift = l + Complex::new(1e-9 * l.norm().max(1.0), 1e-9 * l.norm().max(1.0));
    let m = a - DMatrix::<Complex<f64>>::identity(order, order) * shift;
    let lu = m.lu();
    let mut v = DVector::from_element(order, Complex::new(1.0, 0.0));
    for _ in 0..2 {
        match lu.solve(&v) {
            Some(w) => {
                let n = w.norm();
                if !(n.is_finite() && n > 0.0) {
                    break;
                }
                v = w / Complex::new(n, 0.0);
            }
            None => break,
        }
    }
    v
}

/// The coordinate part of the eigenvector of λ (two steps of inverse iteration with a
/// slightly shifted λ), as magnitudes times `scale`, the largest 1.
fn mode_shape(a: &DMatrix<Complex<f64>>, l: Complex<f64>, scale: &[f64]) -> Vec<f64> {
    let v = inverse_iteration(a, l);
    let mut shape: Vec<f64> = scale.iter().enumerate().map(|(i, s)| v[i].norm() * s).collect();
    let max = shape.iter().copied().fold(0.0, f64::max);
    if max > 0.0 {
        shape.iter_mut().for_each(|s| *s /= max);
    }
    shape
}

/// The analysis at one speed, of the parameters' `vehicle.model`.
pub fn at_speed(spec: &StabilitySpec, base: &Params, speed: f64) -> Result<SpeedPoint, StudyError> {
    at_speed_from(spec, base, speed, None)
}

/// [`at_speed`] with the equilibrium's Newton iteration started from `start` (a nearby
/// speed's) when that is nearer than the centre.
pub fn at_speed_from(
    spec: &StabilitySpec,
    base: &Params,
    speed: f64,
    start: Option<&[f64]>,
) -> Result<SpeedPoint, StudyError> {
    let (model, grid, table) = setup(spec, base, speed)?;
    let site = Site { grid: &grid, table: table.as_deref(), creep: spec.creep };
    let lin = match base.vehicle.model {
        Model::Wheelset => linearise_system(&wheelset_system(&model, site), speed, start)?,
        Model::Bogie => linearise_system(&bogie_system(&model, &bogie_scalars(base), site), speed, start)?,
    };
    let modes = modes(&lin)?;
    Ok(SpeedPoint { speed, equilibrium: lin.equilibrium, residual: lin.residual, modes })
}

/// Checks the speeds: at least one, each finite, positive and at most 150 m/s, ascending.
pub fn check_speeds(speeds: &[f64]) -> Result<(), StudyError> {
    let bad = |v: f64, allowed: &str| StudyError::Invalid {
        flag: "--speeds".into(),
        value: crate::params::fmt_num(v),
        allowed: allowed.into(),
    };
    if speeds.is_empty() {
        return Err(StudyError::Invalid {
            flag: "--speeds".into(),
            value: "(none)".into(),
            allowed: "one speed or more".into(),
        });
    }
    for (i, &v) in speeds.iter().enumerate() {
        if !(v.is_finite() && v > 0.0 && v <= 150.0) {
            return Err(bad(v, "0 < speed <= 150 m/s"));
        }
        if i > 0 && !(v > speeds[i - 1]) {
            return Err(bad(v, "speeds in ascending order, each once"));
        }
    }
    Ok(())
}

/// The analysis over the spec's speeds and the linear critical speed.
pub fn stability(spec: &StabilitySpec, base: &Params) -> Result<Stability, StudyError> {
    check_speeds(&spec.speeds)?;
    let mut points: Vec<SpeedPoint> = Vec::with_capacity(spec.speeds.len());
    let mut no_equilibrium_from = None;
    for &v in &spec.speeds {
        let start = points.last().map(|p| p.equilibrium.clone());
        match at_speed_from(spec, base, v, start.as_deref()) {
            Ok(p) => points.push(p),
            // In a curve, beyond some speed the quasi-static state may not exist (the
            // flange's kink, saturated creep): the analysis ends there.
            Err(StudyError::Io(e)) if !points.is_empty() && e.starts_with("no equilibrium") => {
                no_equilibrium_from = Some(v);
                break;
            }
            Err(e) => return Err(e),
        }
    }
    let unstable = |p: &SpeedPoint| p.least_damped().damping_ratio < 0.0;
    let unstable_at_lowest = unstable(&points[0]);
    let mut critical_speed = None;
    let mut critical_mode = None;
    if !unstable_at_lowest {
        if let Some(i) = points.iter().position(unstable) {
            // The least damping ratio's zero between the two speeds, to 1e-7 relative:
            // regula falsi with Illinois' halving, and a bisection whenever two steps have
            // not halved the bracket (ζ_min(V) has a kink where two modes trade places,
            // as a bogie's two wheelsets' do).
            let (mut lo, mut hi) = (points[i - 1].speed, points[i].speed);
            let (mut zlo, mut zhi) =
                (points[i - 1].least_damped().damping_ratio, points[i].least_damped().damping_ratio);
            let mut mode = points[i].least_damped().clone();
            let mut side = 0i8;
            let mut iterations = 0;
            let mut width_before = [hi - lo; 2];
            while hi - lo > 1e-7 * hi && iterations < 100 {
                iterations += 1;
                let mut mid = (lo * zhi - hi * zlo) / (zhi - zlo);
                if !(mid > lo && mid < hi) || hi - lo > 0.5 * width_before[0] {
                    mid = 0.5 * (lo + hi);
                }
                width_before = [width_before[1], hi - lo];
                let p = at_speed_from(spec, base, mid, Some(&points[i - 1].equilibrium))?;
                let z = p.least_damped().damping_ratio;
                if z < 0.0 {
                    hi = mid;
                    zhi = z;
                    mode = p.least_damped().clone();
                    if side == 1 {
                        zlo *= 0.5;
                    }
                    side = 1;
                } else {
                    lo = mid;
                    zlo = z;
                    if side == -1 {
                        zhi *= 0.5;
                    }
                    side = -1;
                }
                if z == 0.0 {
                    lo = mid;
                    hi = mid;
                }
            }
            critical_speed = Some(0.5 * (lo + hi));
            critical_mode = Some(mode);
        }
    }
    let coordinates = match base.vehicle.model {
        Model::Wheelset => &COORDINATES[..],
        Model::Bogie => &BOGIE_COORDINATES[..],
    };
    Ok(Stability { points, critical_speed, critical_mode, unstable_at_lowest, no_equilibrium_from, coordinates })
}
