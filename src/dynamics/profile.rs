//! The `profile` contact geometry as the kernel sees it: one flat table over the lateral
//! shift u = y − y_r of the wheelset against the track, sampled by linear interpolation on
//! a uniform grid (no search, the same operations in every lane type and in WGSL).
//!
//! The table is built on the host from the rigid contact geometry of a profile pair
//! (`crate::geometry::kernel`), once per pair, and shared by every lane of a batch.
//!
//! # Layout
//! `fields[k * FIELDS + f]` is field `f` at node `k`, `u_k = y0 + k / inv_dy`. Fields:
//!
//! | index | name | unit | meaning |
//! |---|---|---|---|
//! | 0 | `Z0` | m | rigid axle height over the rail tops, relative to the centred wheelset |
//! | 1 | `PHI0` | rad | rigid roll (positive lifts the left wheel) |
//! | 2 + 11·s + q | slot `s`, quantity `q` | | `s = 2·wheel + region` (wheel 0 left, 1 right; region 0 tread, 1 flange) |
//!
//! Slot quantities ([`q`]): `GAP` (m, the vertical gap of this contact candidate when
//! the wheelset sits in rigid contact: 0 for the touching one), `DR` (rolling radius minus
//! the centred rolling radius, m), `COS`, `SIN` (of the contact angle, positive leaning
//! towards the track centre on both wheels), `ARM` (lateral position of the contact point
//! relative to the wheelset centre, track frame, m: about +0.75 left, −0.75 right),
//! `A1`, `B1` (Hertz semi-axes per N^{1/3}, m N^-1/3), `K` (Hertz stiffness, N m^-3/2) and
//! `L1`, `L2`, `L3` (FASTSIM flexibilities per unit semi-axis a, from Kalker's
//! coefficients at this ellipse's a/b). A slot without a candidate (no flange region at
//! this shift) has a large gap and its wheel's touching values, so nothing is NaN.

use crate::lane::Lane;

/// Global fields before the slots.
pub const Z0: usize = 0;
pub const PHI0: usize = 1;
/// Quantities per slot.
pub mod q {
    pub const GAP: usize = 0;
    pub const DR: usize = 1;
    pub const COS: usize = 2;
    pub const SIN: usize = 3;
    pub const ARM: usize = 4;
    pub const A1: usize = 5;
    pub const B1: usize = 6;
    pub const K: usize = 7;
    pub const L1: usize = 8;
    pub const L2: usize = 9;
    pub const L3: usize = 10;
    pub const COUNT: usize = 11;
}
/// Fields per node.
pub const FIELDS: usize = 2 + 4 * q::COUNT;

/// Field index of quantity `quantity` of `wheel` (0 left, 1 right) and `region` (0 tread,
/// 1 flange).
pub const fn slot(wheel: usize, region: usize, quantity: usize) -> usize {
    2 + (2 * wheel + region) * q::COUNT + quantity
}

/// The kernel's contact-geometry table of one profile pair (layout in the module docs),
/// with the host-side facts the setup needs.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileTable {
    /// u of node 0 (m).
    pub y0: f64,
    /// 1 / node spacing (1/m).
    pub inv_dy: f64,
    /// Number of nodes (≥ 2).
    pub n: usize,
    /// `n * FIELDS` values, node-major.
    pub fields: Vec<f64>,
    /// Rolling radius of the centred wheelset (m): the kernel's r0.
    pub r_centre: f64,
    /// Shift at which rigid flange contact begins, m (> 0; the same on both sides).
    pub flange_start: f64,
    /// The kernel's derailment limit, m: the end of the table (12 mm), where the contact
    /// has run far up the flange (the wheel has climbed).
    pub climb: f64,
    /// Steepest flange contact angle (rad), for Nadal's limit.
    pub flange_angle: f64,
}

/// Where lanes sit in a [`ProfileTable`]: the lower node of each lane and the weight of
/// the upper one.
#[derive(Clone, Copy, Debug)]
pub struct Located<L: Lane> {
    pub k: [usize; 16],
    pub w: L,
}

impl ProfileTable {
    /// Node and weight for shift `u` per lane: `x = clamp((u − y0) inv_dy, 0, n − 1)`,
    /// `k = min(floor x, n − 2)`, `w = x − k` (computed per lane in f64; a NaN shift
    /// lands on node 0 and the NaN state fails the lane anyway).
    #[inline(always)]
    pub fn locate<L: Lane>(&self, u: L) -> Located<L> {
        let mut k = [0usize; 16];
        let mut w = [0.0f64; 16];
        let top = (self.n - 1) as f64;
        for l in 0..L::WIDTH {
            let x = ((u.extract(l) - self.y0) * self.inv_dy).clamp(0.0, top);
            let x = if x.is_nan() { 0.0 } else { x };
            let kl = (x as usize).min(self.n - 2);
            k[l] = kl;
            w[l] = x - kl as f64;
        }
        Located { k, w: L::from_fn(|l| w[l]) }
    }

    /// Field `f` at the located shifts and its slope d/du: `v = lo + (hi − lo) w`,
    /// `dv/du = (hi − lo) inv_dy`.
    #[inline(always)]
    pub fn sample<L: Lane>(&self, at: &Located<L>, f: usize) -> (L, L) {
        let lo = L::from_fn(|l| self.fields[at.k[l] * FIELDS + f]);
        let hi = L::from_fn(|l| self.fields[(at.k[l] + 1) * FIELDS + f]);
        let d = hi - lo;
        (lo + d * at.w, d * L::splat(self.inv_dy))
    }

    /// Field `f` at the located shifts (value only).
    #[inline(always)]
    pub fn value<L: Lane>(&self, at: &Located<L>, f: usize) -> L {
        self.sample(at, f).0
    }

    /// Field `f` at shift `u` (host side, f64).
    pub fn at(&self, f: usize, u: f64) -> f64 {
        self.value(&self.locate(u), f)
    }

    /// Nadal's limit `(tan δ − μ)/(1 + μ tan δ)` at the steepest flange angle.
    pub fn nadal_limit(&self, mu: f64) -> f64 {
        let t = self.flange_angle.tan();
        (t - mu) / (1.0 + mu * t)
    }
}
