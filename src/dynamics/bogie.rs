//! The bogie (issue 19, `vehicle.model = "bogie"`): two wheelsets in a free frame, the
//! paper's primary springs and dampers at the four axle boxes between them, and a
//! secondary suspension from the frame to a carbody held on the track (docs/model.md §10).
//!
//! Coordinates, each body in the track frame at its own arc position (x forward, y left,
//! z up; the curve to the left for κ > 0):
//! * the frame: [y, z, φ (roll), χ (pitch, about y), ψ (yaw)] ([`FRAME_Y`] …); it runs at
//!   the forward speed, its centre at arc position s;
//! * wheelset j (0 leading at s + a, 1 trailing at s − a, a the semi-wheelbase): today's
//!   [x, y, z, ψ, φ] ([`State`]) relative to the track at its own position, so each
//!   wheelset's contact is the wheelset model's, unchanged.
//!
//! Axle box (j, σ) sits on the frame at (a_j, σ b_s, 0): the frame's centre of mass at axle
//! height. In the frame's track frame the track centre at s + a_j lies at (a_j, κ a_j²/2)
//! and turns by κ a_j, so the box deflections are
//! `Δx = x_j − σ b_s (ψ_j + κ a_j − ψ_f)`, `Δy = y_j − y_f − a_j ψ_f + κ a_j²/2`,
//! `Δz = z_j + σ b_s φ_j − z_f − σ b_s φ_f + a_j χ_f`, springs Kx, Ky, Kz and dampers Cx, Cy,
//! Cz per box as in the wheelset model. The frame takes the reactions; its longitudinal
//! force goes to the drive. The secondary suspension (per side at ±b_2, frame to a carbody
//! on the track centre line and along its tangent at the bogie centre) gives
//! `−2K_y2 y_f − 2C_y2 ẏ_f`, `−2K_z2 z_f − 2C_z2 ż_f`, roll `−2 b_2² (K_z2 φ_f + C_z2 φ̇_f)`,
//! yaw `−2 b_2² K_x2 ψ_f − C_ψ ψ̇_f`, and carries 2W − m_f g statically (each wheelset's
//! load W comes through its primary, as in the wheelset model).

use super::rhs::{contact_sums, damper_sums, wheelset_motion, Outputs, TrackSample};
use super::{Lookup, ModelLanes, State, PHI, PSI, X, Y, Z};
use crate::contact::fastsim::{Grid, Solver};
use crate::lane::Lane;

/// Indices into the frame's coordinates.
pub const FRAME_Y: usize = 0;
pub const FRAME_Z: usize = 1;
pub const FRAME_ROLL: usize = 2;
pub const FRAME_PITCH: usize = 3;
pub const FRAME_YAW: usize = 4;

/// The frame's coordinate names, in order.
pub const FRAME_COORDINATES: [&str; 5] = ["lateral", "vertical", "roll", "pitch", "yaw"];

/// Longitudinal position of wheelset j on the frame as a multiple of the semi-wheelbase:
/// the leading one ahead.
pub const WHEELSET_SIDE: [f64; 2] = [1.0, -1.0];

/// The bogie's per-candidate constants beyond the wheelset's (which both wheelsets share).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct BogieScalars {
    pub frame_mass: f64,
    pub frame_ixx: f64,
    pub frame_iyy: f64,
    pub frame_izz: f64,
    /// a, m.
    pub semi_wheelbase: f64,
    /// Secondary totals over the two sides: 2K_x2, 2K_y2, 2K_z2 (N/m), 2C_y2, 2C_z2 (N s/m).
    pub kx2s: f64,
    pub ky2s: f64,
    pub kz2s: f64,
    pub cy2s: f64,
    pub cz2s: f64,
    /// b_2², m².
    pub arm2s: f64,
    /// C_ψ, N m s/rad.
    pub yaw_damping: f64,
}

/// [`BogieScalars`] in a lane type, with the reciprocals.
#[derive(Clone, Copy, Debug)]
pub struct BogieLanes<L: Lane> {
    pub inv_mass: L,
    pub inv_ixx: L,
    pub inv_iyy: L,
    pub inv_izz: L,
    pub a: L,
    pub kx2s: L,
    pub ky2s: L,
    pub kz2s: L,
    pub cy2s: L,
    pub cz2s: L,
    pub arm2s: L,
    pub yaw_damping: L,
}

impl<L: Lane> BogieLanes<L> {
    /// The bogie of each lane from its model constants (the batch kernels' form).
    #[inline(always)]
    pub fn from_model(m: &ModelLanes<L>) -> Self {
        let one = L::splat(1.0);
        BogieLanes {
            inv_mass: one / m.frame_mass,
            inv_ixx: one / m.frame_ixx,
            inv_iyy: one / m.frame_iyy,
            inv_izz: one / m.frame_izz,
            a: m.semi_wheelbase,
            kx2s: m.sec_kx2,
            ky2s: m.sec_ky2,
            kz2s: m.sec_kz2,
            cy2s: m.sec_cy2,
            cz2s: m.sec_cz2,
            arm2s: m.sec_arm2,
            yaw_damping: m.yaw_damping,
        }
    }

    /// Every lane the same bogie.
    pub fn splat(b: &BogieScalars) -> Self {
        let one = L::splat(1.0);
        BogieLanes {
            inv_mass: one / L::splat(b.frame_mass),
            inv_ixx: one / L::splat(b.frame_ixx),
            inv_iyy: one / L::splat(b.frame_iyy),
            inv_izz: one / L::splat(b.frame_izz),
            a: L::splat(b.semi_wheelbase),
            kx2s: L::splat(b.kx2s),
            ky2s: L::splat(b.ky2s),
            kz2s: L::splat(b.kz2s),
            cy2s: L::splat(b.cy2s),
            cz2s: L::splat(b.cz2s),
            arm2s: L::splat(b.arm2s),
            yaw_damping: L::splat(b.yaw_damping),
        }
    }
}

/// The bogie's state: the frame's coordinates and rates, and each wheelset's [`State`].
#[derive(Clone, Copy, Debug)]
pub struct BogieState<L: Lane> {
    pub frame_q: [L; 5],
    pub frame_v: [L; 5],
    pub wheelsets: [State<L>; 2],
}

/// What a batch's step loop integrates: the bogie's bodies or the first wheelset alone,
/// and the dampers' Maxwell states or not (both uniform over a batch: `layout::Batch`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shape {
    pub bogie: bool,
    pub maxwell: bool,
}

/// Coordinates of the whole bogie: 5 of the frame and 5 per wheelset.
pub const BOGIE_COORDINATES: usize = 15;

impl<L: Lane> BogieState<L> {
    pub fn zero() -> Self {
        BogieState { frame_q: [L::zero(); 5], frame_v: [L::zero(); 5], wheelsets: [State::zero(); 2] }
    }

    /// `self + h · d`.
    #[inline(always)]
    pub fn axpy(&self, h: L, d: &BogieState<L>) -> BogieState<L> {
        let mut r = *self;
        for i in 0..5 {
            r.frame_q[i] = self.frame_q[i] + h * d.frame_q[i];
            r.frame_v[i] = self.frame_v[i] + h * d.frame_v[i];
        }
        for j in 0..2 {
            r.wheelsets[j] = self.wheelsets[j].axpy(h, &d.wheelsets[j]);
        }
        r
    }

    /// `self + h · d` over the bodies the model has: all three in the bogie, the first
    /// wheelset alone otherwise (the rest copied from `self`); the dampers' states only
    /// where the batch has Maxwell dampers.
    #[inline(always)]
    pub fn axpy_bodies(&self, h: L, d: &BogieState<L>, shape: Shape) -> BogieState<L> {
        let mut r = *self;
        r.wheelsets[0] = self.wheelsets[0].axpy_with(h, &d.wheelsets[0], shape.maxwell);
        if shape.bogie {
            r.wheelsets[1] = self.wheelsets[1].axpy_with(h, &d.wheelsets[1], shape.maxwell);
            for i in 0..5 {
                r.frame_q[i] = self.frame_q[i] + h * d.frame_q[i];
                r.frame_v[i] = self.frame_v[i] + h * d.frame_v[i];
            }
        }
        r
    }

    /// `self += w · d` over the bodies the model has (see [`BogieState::axpy_bodies`]).
    #[inline(always)]
    pub fn add_scaled(&mut self, w: L, d: &BogieState<L>, shape: Shape) {
        let add = |a: &mut [L; 5], b: &[L; 5]| {
            for i in 0..5 {
                a[i] += w * b[i];
            }
        };
        let bodies = if shape.bogie { 2 } else { 1 };
        for j in 0..bodies {
            add(&mut self.wheelsets[j].q, &d.wheelsets[j].q);
            add(&mut self.wheelsets[j].v, &d.wheelsets[j].v);
            if shape.maxwell {
                add(&mut self.wheelsets[j].d, &d.wheelsets[j].d);
            }
        }
        if shape.bogie {
            add(&mut self.frame_q, &d.frame_q);
            add(&mut self.frame_v, &d.frame_v);
        }
    }

    /// Lanes whose every component (of the bodies the model has) is finite.
    #[inline(always)]
    pub fn finite(&self, shape: Shape) -> L::Mask {
        let mut m = self.wheelsets[0].finite_with(shape.maxwell);
        if shape.bogie {
            m = L::and(m, self.wheelsets[1].finite_with(shape.maxwell));
            for i in 0..5 {
                m = L::and(m, L::and(self.frame_q[i].is_finite(), self.frame_v[i].is_finite()));
            }
        }
        m
    }

    /// Per-lane select of whole states (of the bodies the model has; the rest from `b`).
    #[inline(always)]
    pub fn select(mask: L::Mask, a: &BogieState<L>, b: &BogieState<L>, shape: Shape) -> BogieState<L> {
        let mut r = *b;
        r.wheelsets[0] = State::select_with(mask, &a.wheelsets[0], &b.wheelsets[0], shape.maxwell);
        if shape.bogie {
            r.wheelsets[1] = State::select_with(mask, &a.wheelsets[1], &b.wheelsets[1], shape.maxwell);
            for i in 0..5 {
                r.frame_q[i] = L::select(mask, a.frame_q[i], b.frame_q[i]);
                r.frame_v[i] = L::select(mask, a.frame_v[i], b.frame_v[i]);
            }
        }
        r
    }

    /// The coordinates (frame first, then wheelset 0 and 1) and rates as one vector of
    /// 2 × [`BOGIE_COORDINATES`]: q then q̇.
    pub fn to_vec(&self) -> Vec<L> {
        let mut q = Vec::with_capacity(2 * BOGIE_COORDINATES);
        q.extend_from_slice(&self.frame_q);
        for w in &self.wheelsets {
            q.extend_from_slice(&w.q);
        }
        q.extend_from_slice(&self.frame_v);
        for w in &self.wheelsets {
            q.extend_from_slice(&w.v);
        }
        q
    }

    /// The inverse of [`BogieState::to_vec`].
    pub fn from_vec(x: &[L]) -> Self {
        assert_eq!(x.len(), 2 * BOGIE_COORDINATES);
        let n = BOGIE_COORDINATES;
        let mut s = BogieState::zero();
        s.frame_q.copy_from_slice(&x[0..5]);
        s.frame_v.copy_from_slice(&x[n..n + 5]);
        for j in 0..2 {
            s.wheelsets[j].q.copy_from_slice(&x[5 + 5 * j..10 + 5 * j]);
            s.wheelsets[j].v.copy_from_slice(&x[n + 5 + 5 * j..n + 10 + 5 * j]);
        }
        s
    }
}

/// Time derivative of the bogie at `st`; `tr[j]` is the track under wheelset j (the
/// trailing one sees the leading one's track a wheelbase later), `geo[j]` its lookup in
/// the profile geometry's table (None in the paper and conicity geometries). Returns the
/// outputs of each wheelset's contact.
#[inline(always)]
pub fn rhs_bogie<L: Lane>(
    m: &ModelLanes<L>,
    b: &BogieLanes<L>,
    grid: &Grid,
    geo: [Option<&mut Lookup<'_, L>>; 2],
    tr: &[TrackSample<L>; 2],
    st: &BogieState<L>,
    solver: impl Solver,
) -> (BogieState<L>, [Outputs<L>; 2]) {
    let [g0, g1] = geo;
    let c0 = contact_sums(m, grid, g0, &tr[0], &st.wheelsets[0], solver);
    let c1 = contact_sums(m, grid, g1, &tr[1], &st.wheelsets[1], solver);
    bogie_motion(m, b, st, [c0, c1])
}

/// The bogie's equations of motion given each wheelset's contact forces and outputs
/// (`dynamics::contact_sums` at that wheelset's state): the suspension, the reactions
/// on the frame and every body's accelerations.
#[inline(always)]
pub fn bogie_motion<L: Lane>(
    m: &ModelLanes<L>,
    b: &BogieLanes<L>,
    st: &BogieState<L>,
    contacts: [([L; 5], Outputs<L>); 2],
) -> (BogieState<L>, [Outputs<L>; 2]) {
    let zero = L::zero();
    let [yf, zf, phif, chif, psif] = st.frame_q;
    let [vyf, vzf, vphif, vchif, vpsif] = st.frame_v;
    let kappa = m.curvature;
    let half = L::splat(0.5);
    // Forces and moments on the frame: [Fy, Fz, Mx, My, Mz].
    let mut ff = [zero; 5];
    let mut d = BogieState::zero();
    let mut outs = [contacts[0].1, contacts[1].1];
    for j in 0..2 {
        let w = &st.wheelsets[j];
        let aj = L::splat(WHEELSET_SIDE[j]) * b.a;
        let mut sums = contacts[j].0;
        // Box deflections summed over the two sides (see the module's equations).
        let dx = w.q[X];
        let dvx = w.v[X];
        let dy = w.q[Y] - yf - aj * psif + half * kappa * aj * aj;
        let dvy = w.v[Y] - vyf - aj * vpsif;
        let dz = w.q[Z] - zf + aj * chif;
        let dvz = w.v[Z] - vzf + aj * vchif;
        let dphi = w.q[PHI] - phif;
        let dvphi = w.v[PHI] - vphif;
        let dpsi = w.q[PSI] + kappa * aj - psif;
        let dvpsi = w.v[PSI] - vpsif;
        let (c, dd) = damper_sums(m, w, [dvx, dvy, dvz, dvphi, dvpsi]);
        let fx = -(m.kx2 * dx + c[0]);
        let fy = -(m.ky2 * dy + c[1]);
        let fz = -(m.kz2 * dz + c[2]);
        let mx = -(m.arm2 * (m.kz2 * dphi + c[3]));
        let mz = -(m.arm2 * (m.kx2 * dpsi + c[4]));
        sums[0] += fx;
        sums[1] += fy;
        sums[2] += fz;
        sums[3] += mx;
        sums[4] += mz;
        d.wheelsets[j] = State { d: dd, ..wheelset_motion(m, w, &sums, &mut outs[j]) };
        // Reactions on the frame: the forces at (a_j, ·, 0) and the box pairs' moments.
        ff[0] -= fy;
        ff[1] -= fz;
        ff[2] -= mx;
        ff[3] += aj * fz;
        ff[4] -= mz + aj * fy;
    }
    // Secondary suspension to the carbody on the track.
    ff[0] -= b.ky2s * yf + b.cy2s * vyf;
    ff[1] -= b.kz2s * zf + b.cz2s * vzf;
    ff[2] -= b.arm2s * (b.kz2s * phif + b.cz2s * vphif);
    ff[4] -= b.arm2s * b.kx2s * psif + b.yaw_damping * vpsif;
    let v = m.speed;
    d.frame_q = st.frame_v;
    d.frame_v[FRAME_Y] = ff[0] * b.inv_mass + m.gravity * m.sin_cant - kappa * v * v * m.cos_cant;
    // The static balance 2W − m_f g − (2W − m_f g) = 0 on level track: gravity's part along
    // the track's z beyond m_f g and the curve's vertical term remain.
    d.frame_v[FRAME_Z] = ff[1] * b.inv_mass + m.gravity - m.gravity * m.cos_cant - kappa * v * v * m.sin_cant;
    d.frame_v[FRAME_ROLL] = ff[2] * b.inv_ixx;
    d.frame_v[FRAME_PITCH] = ff[3] * b.inv_iyy;
    d.frame_v[FRAME_YAW] = ff[4] * b.inv_izz;
    (d, outs)
}

/// [`rhs_bogie`] at lane width 1 in f64 with the outlined FASTSIM, or Kalker's linear law
/// without spin (`linear`): the library's instantiation for code that evaluates the
/// bogie alone (the stability analysis, the scalar integration of the tests).
#[inline(never)]
pub fn rhs_bogie_f64(
    m: &ModelLanes<f64>,
    b: &BogieLanes<f64>,
    grid: &Grid,
    geo: [Option<&mut Lookup<'_, f64>>; 2],
    tr: &[TrackSample<f64>; 2],
    st: &BogieState<f64>,
    linear: bool,
) -> (BogieState<f64>, [Outputs<f64>; 2]) {
    if linear {
        rhs_bogie(m, b, grid, geo, tr, st, crate::contact::fastsim::LinearCreep)
    } else {
        rhs_bogie(m, b, grid, geo, tr, st, crate::contact::fastsim::Outlined)
    }
}

/// One classical RK4 step of the bogie on ideal track (f64, width 1): the scalar
/// integration the tests compare the linear analysis with.
pub fn rk4_bogie_f64(
    m: &ModelLanes<f64>,
    b: &BogieLanes<f64>,
    grid: &Grid,
    table: Option<&super::ProfileTable>,
    st: &BogieState<f64>,
    dt: f64,
) -> BogieState<f64> {
    let tr = [TrackSample { z: [0.0; 2], dz: [0.0; 2], y: 0.0, dy: 0.0 }; 2];
    let f = |s: &BogieState<f64>| {
        let mut l0 = table.map(|t| t.lookup::<f64>());
        let mut l1 = table.map(|t| t.lookup::<f64>());
        rhs_bogie_f64(m, b, grid, [l0.as_mut(), l1.as_mut()], &tr, s, false).0
    };
    let k1 = f(st);
    let k2 = f(&st.axpy(0.5 * dt, &k1));
    let k3 = f(&st.axpy(0.5 * dt, &k2));
    let k4 = f(&st.axpy(dt, &k3));
    let (x, d1, d2, d3, d4) = (st.to_vec(), k1.to_vec(), k2.to_vec(), k3.to_vec(), k4.to_vec());
    let next: Vec<f64> = (0..x.len()).map(|i| x[i] + dt / 6.0 * (d1[i] + 2.0 * d2[i] + 2.0 * d3[i] + d4[i])).collect();
    let mut r = BogieState::from_vec(&next);
    // The dampers' Maxwell states (not in the coordinate vector), by the same rule.
    for j in 0..2 {
        let k = [&k1, &k2, &k3, &k4].map(|s| s.wheelsets[j].d);
        for i in 0..5 {
            r.wheelsets[j].d[i] = st.wheelsets[j].d[i] + dt / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
        }
    }
    r
}
