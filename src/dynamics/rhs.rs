//! Right-hand side of the equations of motion (SPEC §5; docs/model.md §3–5).
//!
//! Frames: track frame x forward, y left, z up; wheel i ∈ {L, R} with σ_L = +1, σ_R = −1,
//! nominal contact point at (0, σ a0, −r0) from the wheelset centre, contact normal on the
//! wheel n_i = (0, −σ sin δ0, cos δ0), contact lateral axis (0, cos δ0, σ sin δ0).

use super::profile::{q as pq, slot, Lookup, PHI0, Z0};
use super::{ModelLanes, State, PHI, PSI, X, Y, Z};
use crate::contact::fastsim::{wear_number, CreepForces, Grid, Solver, TangentialProblem};
use crate::lane::Lane;

/// Track geometry under the wheelset at arc position s, per lane.
#[derive(Clone, Copy, Debug)]
pub struct TrackSample<L: Lane> {
    /// Vertical irregularity of the left/right rail (m) and its slope d/ds (–).
    pub z: [L; 2],
    pub dz: [L; 2],
    /// Lateral alignment (m) and its slope.
    pub y: L,
    pub dy: L,
}

/// Everything the objectives, the trace and the failure checks need from one RHS call.
#[derive(Clone, Copy, Debug)]
pub struct Outputs<L: Lane> {
    pub xi: [L; 2],
    pub eta: [L; 2],
    pub spin: [L; 2],
    /// Normal force per wheel, N.
    pub normal: [L; 2],
    /// Creep forces on each wheel, contact frame.
    pub creep: [CreepForces<L>; 2],
    /// Wear number T_γ per wheel, N (tread and flange).
    pub wear: [L; 2],
    /// The flange's part of `wear`, N (flange friction in the paper and conicity
    /// geometries, the flange contact's creep work in the profile geometry).
    pub flange_wear: [L; 2],
    /// Flange overlap beyond the gap (m, > 0 in contact) and flange force on the wheelset (N).
    pub flange_overlap: [L; 2],
    pub flange_force: [L; 2],
    /// Shift force ΣY: lateral track-frame force of both wheels ON the track, N.
    pub sum_y: L,
    /// Accelerations (ẍ, ÿ, z̈) in the track frame, m/s².
    pub accel: [L; 3],
    /// Y/Q per wheel (–): the track-frame lateral force of the rail on the wheel towards
    /// the track centre (the direction in which that wheel's flange climbs) over the
    /// vertical force, the latter floored at [`YQ_FLOOR`] of the static wheel load.
    pub yq: [L; 2],
}

impl<L: Lane> Outputs<L> {
    /// Every output zero.
    #[inline(always)]
    pub fn zero() -> Self {
        let zero = L::zero();
        Outputs {
            xi: [zero; 2],
            eta: [zero; 2],
            spin: [zero; 2],
            normal: [zero; 2],
            creep: [CreepForces { fx: zero, fy: zero, mz: zero }; 2],
            wear: [zero; 2],
            flange_wear: [zero; 2],
            flange_overlap: [zero; 2],
            flange_force: [zero; 2],
            sum_y: zero,
            accel: [zero; 3],
            yq: [zero; 2],
        }
    }
}

/// Floor of Q in Y/Q, as a fraction of the static normal load per wheel: below it a wheel
/// is nearly unloaded and its Y/Q says nothing about climbing.
pub const YQ_FLOOR: f64 = 0.1;

/// Y/Q of wheel σ from its track-frame lateral and vertical forces on the wheelset.
#[inline(always)]
fn y_over_q<L: Lane>(m: &ModelLanes<L>, s: L, fy: L, fz: L) -> L {
    -(s * fy) / fz.max(m.n_ref * L::splat(YQ_FLOOR))
}

/// Floor of the Hertz load ratio N/N_ref (paper geometry) and of N as a multiple of N_ref
/// (profile geometry) under the ellipse's cube-root scaling: keeps the flexibilities
/// finite when contact is lost (the traction bound is then 0).
pub const HERTZ_FLOOR: f64 = 1e-12;

/// Floor of the flange friction's bound μ_f P (N) in its ratio u = |F_lin| / (μ_f P): a
/// lane that does not rub (P = 0) divides by it, and its force is masked to zero.
pub const FLANGE_CAP_FLOOR: f64 = 1e-30;

const SIGMA: [f64; 2] = [1.0, -1.0];

/// Time derivative of `st` at arc position s = V t + x, and the outputs at that state.
/// `geo`: the chunk's lookup in the `profile` geometry's table (one table per batch, so
/// the branch is the same for every lane); `None` for the paper and conicity geometries.
/// `solver` runs FASTSIM (the kernel's outlined instantiation, see [`Solver`]).
#[inline(always)]
pub fn rhs<L: Lane>(
    m: &ModelLanes<L>,
    grid: &Grid,
    geo: Option<&mut Lookup<'_, L>>,
    tr: &TrackSample<L>,
    st: &State<L>,
    solver: impl Solver,
) -> (State<L>, Outputs<L>) {
    let (mut sums, mut out) = contact_sums(m, grid, geo, tr, st, solver);
    let dd = ground_suspension(m, st, &mut sums);
    let d = wheelset_motion(m, st, &sums, &mut out);
    (State { d: dd, ..d }, out)
}

/// The wheelset model's primary suspension, between the wheelset and the driven bogie
/// frame held on the track (two axle boxes), added to the forces `sums`.
#[inline(always)]
pub fn ground_suspension<L: Lane>(m: &ModelLanes<L>, st: &State<L>, sums: &mut [L; 5]) -> [L; 5] {
    let [x, y, z, psi, phi] = st.q;
    let [vx, vy, vz, vpsi, vphi] = st.v;
    let (c, dd) = damper_sums(m, st, [vx, vy, vz, vphi, vpsi]);
    sums[0] -= m.kx2 * x + c[0];
    sums[1] -= m.ky2 * y + c[1];
    sums[2] -= m.kz2 * z + c[2];
    sums[3] -= m.arm2 * (m.kz2 * phi + c[3]);
    sums[4] -= m.arm2 * (m.kx2 * psi + c[4]);
    dd
}

/// The primary dampers' sums [2Cx g_x, 2Cy g_y, 2Cz g_z, 2Cz g_φ, 2Cx g_ψ] for the
/// relative rates `g` = [ẋ, ẏ, ż, φ̇, ψ̇] across them (the moments' b_s² applied by the
/// caller), and the time derivative of the Maxwell states `st.d`.
///
/// A damper with series stiffness k (a Maxwell element: the damper c behind the spring k,
/// per box) transmits the force F with Ḟ = k (v − F/c); summed over the two boxes of a
/// pair, each sum D obeys Ḋ = r (C g − D) with r = k/c, its relaxation rate
/// (`ModelField::maxwell_rate_*`, 0 for a rigid damper: the paper's, whose sum is C g).
/// A rigid damper's terms are the products of before, bit for bit.
#[inline(always)]
pub fn damper_sums<L: Lane>(m: &ModelLanes<L>, st: &State<L>, g: [L; 5]) -> ([L; 5], [L; 5]) {
    let zero = L::zero();
    let coeff = [m.cx2, m.cy2, m.cz2, m.cz2, m.cx2];
    let mut c = [zero; 5];
    let mut dd = [zero; 5];
    // A uniform branch: without a Maxwell damper in the chunk, the rigid products alone.
    let any = L::or(m.maxwell_rate_x.gt(zero), L::or(m.maxwell_rate_y.gt(zero), m.maxwell_rate_z.gt(zero)));
    if !L::any(any) {
        for k in 0..5 {
            c[k] = coeff[k] * g[k];
        }
        return (c, dd);
    }
    let rate = [m.maxwell_rate_x, m.maxwell_rate_y, m.maxwell_rate_z, m.maxwell_rate_z, m.maxwell_rate_x];
    for k in 0..5 {
        let rigid = coeff[k] * g[k];
        let series = rate[k].gt(zero);
        c[k] = L::select(series, st.d[k], rigid);
        dd[k] = L::select(series, rate[k] * (rigid - st.d[k]), zero);
    }
    (c, dd)
}

/// The wheel–rail forces on one wheelset at state `st` (in its own track frame):
/// [Fx, Fy, Fz, Mx, Mz] (track frame, about the wheelset centre) and the outputs, with
/// `sum_y` set (the shift force ΣY: creep, normal and flange parts on the track).
#[inline(always)]
pub fn contact_sums<L: Lane>(
    m: &ModelLanes<L>,
    grid: &Grid,
    geo: Option<&mut Lookup<'_, L>>,
    tr: &TrackSample<L>,
    st: &State<L>,
    solver: impl Solver,
) -> ([L; 5], Outputs<L>) {
    let [_, y, _, _, _] = st.q;
    let [_, vy, _, _, _] = st.v;
    let zero = L::zero();
    let v = m.speed;
    let mut out = Outputs::zero();
    let rel_y = y - tr.y;
    let rel_vy = vy - v * tr.dy;
    let mut sums = [zero; 5];
    match geo {
        Some(t) => profile_wheels(m, grid, t, tr, st, rel_y, rel_vy, &mut sums, &mut out, solver),
        None => paper_wheels(m, grid, tr, st, rel_y, rel_vy, &mut sums, &mut out, solver),
    }
    // ΣY before the suspension terms: creep, normal and flange parts, as a force on the track.
    out.sum_y = -sums[1];
    (sums, out)
}

/// The wheelset's equations of motion in its track frame under the total forces `sums`
/// = [Fx, Fy, Fz, Mx, Mz] (contact and suspension; the load W and gravity are added here):
/// the time derivative of `st`; the translational accelerations go into `out.accel`.
#[inline(always)]
pub fn wheelset_motion<L: Lane>(m: &ModelLanes<L>, st: &State<L>, sums: &[L; 5], out: &mut Outputs<L>) -> State<L> {
    let [_, y, _, _, _] = st.q;
    let [_, vy, _, vpsi, vphi] = st.v;
    let [fx_sum, fy_sum, fz_sum, mx_sum, mz_sum] = *sums;
    let v = m.speed;
    let kappa = m.curvature;
    // Track-frame yaw rate of the moving frame about its normal axis: κ V cos φ_t.
    let yaw_rate_track = kappa * v * m.cos_cant;
    let one = L::splat(1.0);
    let ky = one - kappa * y;
    let ax = (fx_sum * m.inv_mass + L::splat(2.0) * kappa * v * vy) / ky;
    let ay = fy_sum * m.inv_mass + m.gravity * m.sin_cant - kappa * v * v * m.cos_cant;
    let az = (fz_sum - m.load) * m.inv_mass - m.gravity * m.cos_cant - kappa * v * v * m.sin_cant;
    let aphi = (mx_sum + m.iyy_omega * (vpsi + yaw_rate_track)) * m.inv_ixx;
    let apsi = (mz_sum - m.iyy_omega * vphi) * m.inv_izz;
    out.accel = [ax, ay, az];
    let mut d = State::zero();
    d.q = st.v;
    d.v[X] = ax;
    d.v[Y] = ay;
    d.v[Z] = az;
    d.v[PSI] = apsi;
    d.v[PHI] = aphi;
    d
}

/// The two wheels in the `profile` geometry (docs/geometry.md, "Kernel"): per wheel a tread
/// and a flange contact, each with its own rolling radius, contact angle, arm, Hertz
/// ellipse and FASTSIM flexibilities from the table at u = y − y_r. The penetration of a
/// contact is the vertical approach of the wheel past the rigid-contact configuration
/// (z0(u), φ0(u)) less the contact's own gap, along its normal, so two-point contact and
/// the flange come from the profiles, and the normal forces, tilted by contact angles that
/// differ between the wheels, give the gravitational stiffness. The flange contact's
/// FASTSIM runs only when some lane of the batch touches there (a uniform branch; a lane
/// not touching adds exact zeros either way).
///
/// `sums` = [Fx, Fy, Fz, Mx, Mz] on the wheelset, track frame.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn profile_wheels<L: Lane>(
    m: &ModelLanes<L>,
    grid: &Grid,
    t: &mut Lookup<'_, L>,
    tr: &TrackSample<L>,
    st: &State<L>,
    u: L,
    du: L,
    sums: &mut [L; 5],
    out: &mut Outputs<L>,
    solver: impl Solver,
) {
    let [_, y, z, psi, phi] = st.q;
    let [vx, vy, vz, vpsi, vphi] = st.v;
    let zero = L::zero();
    let v = m.speed;
    let kappa = m.curvature;
    let yaw_rate_track = kappa * v * m.cos_cant;
    // The rows under every lane are held by the lookup (refreshed for lanes that moved to
    // another node); fields are interpolated where they are used.
    let at = t.locate(u);
    let (z0, dz0) = t.sample(&at, Z0);
    let (phi0, dphi0) = t.sample(&at, PHI0);
    // Deviation from the rigid-contact configuration, and its rate.
    let dz = z - z0;
    let dphi = phi - phi0;
    let dz_rate = vz - dz0 * du;
    let dphi_rate = vphi - dphi0 * du;
    // Static vertical approach of the centred wheelset (z = 0 is static equilibrium).
    let approach = m.delta_stat / m.cos_d0;
    let floor = m.n_ref * L::splat(HERTZ_FLOOR);
    // Contact j = 2·wheel + region. Three phases, so that FASTSIM has one call site (the
    // kernel is instantiated per lane type and ISA: four inlined copies per RHS would
    // multiply its code).
    let mut probs = [TangentialProblem::unloaded(m.mu); 4];
    let mut geom = [[zero; 4]; 4]; // cos, sin, arm, r per contact
    let mut touch = [L::mask_splat(false); 4];
    let mut solve = [true; 4];
    for j in 0..4 {
        let (i, region) = (j / 2, j % 2);
        let s = L::splat(SIGMA[i]);
        let f = |quantity| slot(i, region, quantity);
        let (gap, dgap) = t.sample(&at, f(pq::GAP));
        let cos = t.value(&at, f(pq::COS));
        let arm = t.value(&at, f(pq::ARM));
        let lift = dz + arm * dphi - tr.z[i] + gap;
        let lift_rate = dz_rate + arm * dphi_rate - v * tr.dz[i] + dgap * du;
        let pen = (approach - lift) * cos;
        touch[j] = pen.gt(zero);
        if region == 1 {
            out.flange_overlap[i] = s * u - L::splat(t.table().flange_start);
            // The flange's FASTSIM only where some lane touches there (a uniform branch).
            if !L::any(touch[j]) {
                solve[j] = false;
                continue;
            }
        }
        let sin = t.value(&at, f(pq::SIN));
        let dr = t.value(&at, f(pq::DR));
        let k_hertz = t.value(&at, f(pq::K));
        let n_el = k_hertz * pen.max(zero).powf_3_2();
        let normal = L::select(touch[j], (n_el + m.c_normal * (-lift_rate * cos)).max(zero), zero);
        let scale = normal.max(floor).cbrt();
        let a = t.value(&at, f(pq::A1)) * scale;
        let b = t.value(&at, f(pq::B1)) * scale;
        let r = m.r0 + dr;
        // Creepages: the wheel's material velocity at its contact point against the rail's,
        // in the contact plane (the vertical part is the wheel point's own: on the flange,
        // where the constraint makes the wheel climb, it carries most of η).
        let xi = vx * m.inv_speed - kappa * y - arm * (vpsi * m.inv_speed + kappa * m.cos_cant) - dr * m.inv_r0;
        let vz_point = vz + arm * vphi - v * tr.dz[i];
        let eta = ((vy - v * psi + r * vphi) * cos + s * sin * vz_point) * m.inv_speed;
        let spin = (vpsi + yaw_rate_track) * cos * m.inv_speed + phi * cos * m.inv_r0 - s * sin * m.inv_r0;
        probs[j] = TangentialProblem {
            a,
            b,
            normal,
            xi,
            eta,
            spin,
            mu: m.mu,
            l1: a * t.value(&at, f(pq::L1)),
            l2: a * t.value(&at, f(pq::L2)),
            l3: a * t.value(&at, f(pq::L3)),
        };
        geom[j] = [cos, sin, arm, r];
    }
    let mut forces = [CreepForces { fx: zero, fy: zero, mz: zero }; 4];
    solver.fastsim_all(grid, &probs, &solve, &mut forces);
    for j in 0..4 {
        if solve[j] {
            let c = forces[j];
            forces[j] = CreepForces {
                fx: L::select(touch[j], c.fx, zero),
                fy: L::select(touch[j], c.fy, zero),
                mz: L::select(touch[j], c.mz, zero),
            };
        }
    }
    for i in 0..2 {
        let s = L::splat(SIGMA[i]);
        let mut wear = zero;
        let mut normal_sum = zero;
        let (mut fy_wheel, mut fz_wheel) = (zero, zero);
        for region in 0..2 {
            let j = 2 * i + region;
            if !solve[j] {
                continue;
            }
            let (c, p) = (forces[j], &probs[j]);
            let [cos, sin, arm, r] = geom[j];
            let fy_t = c.fy * cos - s * p.normal * sin;
            let fz_t = s * c.fy * sin + p.normal * cos;
            sums[0] += c.fx;
            sums[1] += fy_t;
            sums[2] += fz_t;
            fy_wheel += fy_t;
            fz_wheel += fz_t;
            sums[3] += arm * fz_t + r * fy_t;
            sums[4] += -arm * c.fx + cos * c.mz;
            let work = wear_number(&c, p.xi, p.eta, p.spin);
            wear += work;
            normal_sum += p.normal;
            if region == 0 {
                out.xi[i] = p.xi;
                out.eta[i] = p.eta;
                out.spin[i] = p.spin;
                out.creep[i] = c;
            } else {
                out.flange_force[i] = fy_t;
                out.flange_wear[i] = work;
            }
        }
        out.normal[i] = normal_sum;
        out.wear[i] = wear;
        out.yq[i] = y_over_q(m, s, fy_wheel, fz_wheel);
    }
}

/// The two wheels in the paper and conicity geometries: one contact per wheel at the
/// nominal point (constant δ0, arm a0; the conicity geometry's rolling radius
/// r0 + σλ(y − y_r)), and the flange as a one-sided spring-damper.
///
/// `sums` = [Fx, Fy, Fz, Mx, Mz] on the wheelset, track frame.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn paper_wheels<L: Lane>(
    m: &ModelLanes<L>,
    grid: &Grid,
    tr: &TrackSample<L>,
    st: &State<L>,
    rel_y: L,
    rel_vy: L,
    sums: &mut [L; 5],
    out: &mut Outputs<L>,
    solver: impl Solver,
) {
    let [_, y, z, psi, phi] = st.q;
    let [vx, vy, vz, vpsi, vphi] = st.v;
    let zero = L::zero();
    let v = m.speed;
    let kappa = m.curvature;
    let yaw_rate_track = kappa * v * m.cos_cant;
    // Two phases around one FASTSIM call for both wheels (`Solver::fastsim_all`): the
    // problems, then the forces.
    let mut probs = [TangentialProblem::unloaded(m.mu); 2];
    for i in 0..2 {
        let s = L::splat(SIGMA[i]);
        let sa0 = s * m.a0;
        // Normal problem: penetration along the contact normal and its rate. In the
        // conicity geometry the rolling radius r0 + σλ(y − y_r) also lifts the wheel
        // (λ = 0 in the paper's geometry, where these terms vanish exactly).
        let cone = s * m.conicity;
        let lift = z + sa0 * phi - tr.z[i] - cone * rel_y;
        let lift_rate = vz + sa0 * vphi - v * tr.dz[i] - cone * rel_vy;
        let delta = m.delta_stat - lift * m.cos_d0;
        let delta_rate = -lift_rate * m.cos_d0;
        let dpos = delta.max(zero);
        let n_el = m.k_hertz * dpos.powf_3_2();
        let in_contact = delta.gt(zero);
        let normal = L::select(in_contact, (n_el + m.c_normal * delta_rate).max(zero), zero);
        // Hertz ellipse scaled from the reference load: a, b ∝ N^{1/3}. A floor keeps the
        // flexibilities finite when contact is lost (the traction bound is then 0).
        let scale = (normal * m.inv_n_ref).max(L::splat(HERTZ_FLOOR)).cbrt();
        let a = m.a_ref * scale;
        let b = m.b_ref * scale;
        // Creepages (paper geometry: constant r0, δ0).
        let xi =
            vx * m.inv_speed - kappa * y - sa0 * (vpsi * m.inv_speed + kappa * m.cos_cant) - cone * rel_y * m.inv_r0;
        let eta = ((vy - v * psi + m.r0 * vphi) * m.cos_d0 + s * m.sin_d0 * lift_rate) * m.inv_speed;
        let spin =
            (vpsi + yaw_rate_track) * m.cos_d0 * m.inv_speed + phi * m.cos_d0 * m.inv_r0 - s * m.sin_d0 * m.inv_r0;
        probs[i] = TangentialProblem {
            a,
            b,
            normal,
            xi,
            eta,
            spin,
            mu: m.mu,
            l1: a * m.l1_per_a,
            l2: a * m.l2_per_a,
            l3: a * m.l3_per_a,
        };
    }
    let mut creep = [CreepForces { fx: zero, fy: zero, mz: zero }; 2];
    solver.fastsim_all(grid, &probs, &[true; 2], &mut creep);
    for i in 0..2 {
        let s = L::splat(SIGMA[i]);
        let sa0 = s * m.a0;
        let (f, p) = (creep[i], &probs[i]);
        let (normal, xi, eta, spin) = (p.normal, p.xi, p.eta, p.spin);
        // Contact-frame forces into the track frame.
        let fy_t = f.fy * m.cos_d0 - s * normal * m.sin_d0;
        let fz_t = s * f.fy * m.sin_d0 + normal * m.cos_d0;
        // Flange: a one-sided spring-damper on the wheel–rail relative lateral position;
        // the left flange touches when the wheelset moves left, the right when it moves right.
        let overlap = s * rel_y - m.flange_gap;
        let overlap_rate = s * rel_vy;
        let push = (m.flange_k * overlap + m.flange_c * overlap_rate).max(zero);
        let touching = overlap.gt(zero);
        let flange = L::select(touching, -s * push, zero);
        let fy_wheel = fy_t + flange;
        let mut wear = wear_number(&f, xi, eta, spin);
        let (mut fx_wheel, mut fz_wheel) = (f.fx, fz_t);
        let mut mx = sa0 * fz_t + m.r0 * fy_wheel;
        // Flange friction (a uniform branch: only where some lane has it and touches; a
        // batch without it computes what it did before, bit for bit).
        let rubbing = L::and(touching, m.flange_mu.gt(zero));
        if L::any(rubbing) {
            let zeta = (vz + sa0 * vphi - v * tr.dz[i]) * m.inv_speed;
            let ff = flange_friction(m, L::select(rubbing, push, zero), xi - m.flange_dr * m.inv_r0, zeta);
            fx_wheel += ff.fx;
            fz_wheel += ff.fz;
            mx += sa0 * ff.fz;
            wear += ff.wear;
            out.flange_wear[i] = ff.wear;
        }
        sums[0] += fx_wheel;
        sums[1] += fy_wheel;
        sums[2] += fz_wheel;
        sums[3] += mx;
        sums[4] += -sa0 * fx_wheel + m.cos_d0 * f.mz;
        out.xi[i] = xi;
        out.eta[i] = eta;
        out.spin[i] = spin;
        out.normal[i] = normal;
        out.wear[i] = wear;
        out.creep[i] = f;
        out.flange_overlap[i] = overlap;
        out.flange_force[i] = flange;
        out.yq[i] = y_over_q(m, s, fy_wheel, fz_wheel);
    }
}

/// Friction at the flange of the paper and conicity geometries: the force on the wheel
/// (longitudinal `fx`, vertical `fz`, track frame) and its creep work `wear` (N).
pub struct FlangeFriction<L: Lane> {
    pub fx: L,
    pub fz: L,
    pub wear: L,
}

/// Friction of a flange pressed against the rail with the force `push` (N, ≥ 0; the
/// paper geometry's flange is a vertical face, so its contact plane is x–z), sliding with
/// the longitudinal creepage `xi` (the flange contact point's, at the radius r0 + Δr_f)
/// and the vertical one `zeta` (docs/model.md §4.5). Kalker's linear creep coefficients
/// G a b c11 and G a b c22 of the tread's Hertz ellipse scaled to the flange load, and
/// the saturation of Vermeulen & Johnson (1964): |F| = μ_f P (u − u²/3 + u³/27) for
/// u = |F_lin|/(μ_f P) < 3, μ_f P beyond. No spin. The work is `|fx ξ + fz ζ|`, paper
/// Eq. 7's form.
#[inline(always)]
pub fn flange_friction<L: Lane>(m: &ModelLanes<L>, push: L, xi: L, zeta: L) -> FlangeFriction<L> {
    let zero = L::zero();
    let cap = m.flange_mu * push;
    let scale = (push * m.inv_n_ref).max(L::splat(HERTZ_FLOOR)).cbrt();
    // (8/3) a b: with the FASTSIM flexibility L1 = a l1_per_a = 8a/(3 G c11),
    // G a b c11 = (8/3) a b / l1_per_a (likewise c22).
    let ab = L::splat(8.0 / 3.0) * m.a_ref * m.b_ref * scale * scale;
    let lin_x = ab / m.l1_per_a * xi;
    let lin_z = ab / m.l2_per_a * zeta;
    let lin = (lin_x * lin_x + lin_z * lin_z).sqrt();
    let u = lin / cap.max(L::splat(FLANGE_CAP_FLOOR));
    let three = L::splat(3.0);
    let third = L::splat(1.0 / 3.0);
    let ratio = L::select(u.lt(three), L::splat(1.0) - u * third + u * u * L::splat(1.0 / 27.0), L::splat(1.0) / u);
    let on = cap.gt(zero);
    let fx = L::select(on, -(ratio * lin_x), zero);
    let fz = L::select(on, -(ratio * lin_z), zero);
    FlangeFriction { fx, fz, wear: (fx * xi + fz * zeta).abs() }
}

/// [`rhs`] at lane width 1 in f64 (the reference) with the outlined FASTSIM: the library's
/// one instantiation for code that evaluates the right-hand side alone (the steady-state
/// solver, tests), so that none compiles the kernel again.
#[inline(never)]
pub fn rhs_f64(
    m: &ModelLanes<f64>,
    grid: &Grid,
    geo: Option<&mut Lookup<'_, f64>>,
    tr: &TrackSample<f64>,
    st: &State<f64>,
) -> (State<f64>, Outputs<f64>) {
    rhs(m, grid, geo, tr, st, crate::contact::fastsim::Outlined)
}

/// [`rhs`] in f32 at lane width 1 (the shader's twin), as [`rhs_f64`].
#[inline(never)]
pub fn rhs_f32(
    m: &ModelLanes<f32>,
    grid: &Grid,
    geo: Option<&mut Lookup<'_, f32>>,
    tr: &TrackSample<f32>,
    st: &State<f32>,
) -> (State<f32>, Outputs<f32>) {
    rhs(m, grid, geo, tr, st, crate::contact::fastsim::Outlined)
}

/// [`rhs_f64`] with Kalker's linear creep law without spin instead of FASTSIM
/// ([`crate::contact::fastsim::LinearCreep`]): the linear-stability analysis's
/// `--creep linear`.
#[inline(never)]
pub fn rhs_f64_linear(
    m: &ModelLanes<f64>,
    grid: &Grid,
    geo: Option<&mut Lookup<'_, f64>>,
    tr: &TrackSample<f64>,
    st: &State<f64>,
) -> (State<f64>, Outputs<f64>) {
    rhs(m, grid, geo, tr, st, crate::contact::fastsim::LinearCreep)
}
