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

/// Where lanes sit in a [`ProfileTable`]: the weight of the upper node per lane (the
/// nodes themselves are held by the [`Lookup`] that located them).
#[derive(Clone, Copy, Debug)]
pub struct Located<L: Lane> {
    pub w: L,
}

/// A chunk's view of a [`ProfileTable`]: the two table rows around each lane's shift, held
/// as lane values (`lo[f]`, `hi[f]`: field `f` at the lower and upper node of every lane)
/// and kept across RK4 stages and steps. A lane's shift moves by about a tenth of the node
/// spacing per step, so most stages find every lane on the node it had and sample with
/// vector loads only; a lane that moved to another node has its two rows copied in
/// (all fields, scalar), instead of gathering every field of every lane per stage
/// (two scalar loads per lane per field: most of the lookup's cost with 8–16 lanes).
/// The values are exactly those of the table rounded to the lane's precision, so the
/// results are the same bits as a lookup without the rows.
#[derive(Clone, Debug)]
pub struct Lookup<'a, L: Lane> {
    table: &'a ProfileTable,
    /// Lower node held per lane; `usize::MAX`: none yet.
    k: [usize; 16],
    lo: [L; FIELDS],
    hi: [L; FIELDS],
}

impl<'a, L: Lane> Lookup<'a, L> {
    /// The table this lookup samples.
    #[inline(always)]
    pub fn table(&self) -> &'a ProfileTable {
        self.table
    }

    /// Node and weight for shift `u` per lane: `x = clamp((u − y0) inv_dy, 0, n − 1)`,
    /// `k = min(floor x, n − 2)`, `w = x − k` (computed per lane in f64; a NaN shift
    /// lands on node 0 and the NaN state fails the lane anyway). Lanes now on another node
    /// than the one held get its rows.
    #[inline(always)]
    pub fn locate(&mut self, u: L) -> Located<L> {
        let t = self.table;
        let mut w = [0.0f64; 16];
        let top = (t.n - 1) as f64;
        for l in 0..L::WIDTH {
            let x = ((u.extract(l) - t.y0) * t.inv_dy).clamp(0.0, top);
            let x = if x.is_nan() { 0.0 } else { x };
            let kl = (x as usize).min(t.n - 2);
            w[l] = x - kl as f64;
            if kl != self.k[l] {
                self.k[l] = kl;
                let rows = &t.fields[kl * FIELDS..(kl + 2) * FIELDS];
                for f in 0..FIELDS {
                    self.lo[f].set(l, rows[f]);
                    self.hi[f].set(l, rows[FIELDS + f]);
                }
            }
        }
        Located { w: L::from_fn(|l| w[l]) }
    }

    /// Field `f` at the located shifts and its slope d/du: `v = lo + (hi − lo) w`,
    /// `dv/du = (hi − lo) inv_dy`.
    #[inline(always)]
    pub fn sample(&self, at: &Located<L>, f: usize) -> (L, L) {
        let (lo, hi) = (self.lo[f], self.hi[f]);
        let d = hi - lo;
        (lo + d * at.w, d * L::splat(self.table.inv_dy))
    }

    /// Field `f` at the located shifts (value only).
    #[inline(always)]
    pub fn value(&self, at: &Located<L>, f: usize) -> L {
        self.sample(at, f).0
    }
}

impl ProfileTable {
    /// A lookup holding no rows yet (the step loop makes one per chunk and run).
    #[inline(always)]
    pub fn lookup<L: Lane>(&self) -> Lookup<'_, L> {
        Lookup { table: self, k: [usize::MAX; 16], lo: [L::zero(); FIELDS], hi: [L::zero(); FIELDS] }
    }

    /// Field `f` at shift `u` (host side, f64).
    pub fn at(&self, f: usize, u: f64) -> f64 {
        let mut lk = self.lookup::<f64>();
        let at = lk.locate(u);
        lk.value(&at, f)
    }

    /// Nadal's limit `(tan δ − μ)/(1 + μ tan δ)` at the steepest flange angle.
    pub fn nadal_limit(&self, mu: f64) -> f64 {
        let t = self.flange_angle.tan();
        (t - mu) / (1.0 + mu * t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lane::simd::{F32x16, F64x8};

    /// A synthetic table: field f at node k is sin(0.7 f + 0.37 k) (no two rows alike).
    fn table() -> ProfileTable {
        let n = 41;
        let fields = (0..n * FIELDS).map(|i| (0.7 * (i % FIELDS) as f64 + 0.37 * (i / FIELDS) as f64).sin()).collect();
        ProfileTable {
            y0: -0.002,
            inv_dy: 1e4,
            n,
            fields,
            r_centre: 0.46,
            flange_start: 0.0015,
            climb: 0.002,
            flange_angle: 1.0,
        }
    }

    /// Linear interpolation of field `f` at shift `u` in precision `T`, written out from
    /// the layout (the same operations the lookup documents), per lane.
    fn expected<T: Lane>(t: &ProfileTable, f: usize, u: f64) -> (f64, f64) {
        // The shift as a lane of precision T holds it.
        let u = T::splat(u).extract(0);
        let x = ((u - t.y0) * t.inv_dy).clamp(0.0, (t.n - 1) as f64);
        let k = (x as usize).min(t.n - 2);
        let (lo, hi) = (T::splat(t.fields[k * FIELDS + f]), T::splat(t.fields[(k + 1) * FIELDS + f]));
        let d = hi - lo;
        ((lo + d * T::splat(x - k as f64)).extract(0), (d * T::splat(t.inv_dy)).extract(0))
    }

    /// Lanes wander across nodes (each its own way, some standing still, some leaving the
    /// table at both ends) while one lookup keeps its rows: every stage's value and slope
    /// equal the interpolation of the table written out per lane, bit for bit, in both
    /// precisions — the rows held never go stale.
    fn held_rows_stay_exact<L: Lane, T: Lane>() {
        let t = table();
        let mut lk = t.lookup::<L>();
        let mut u = [0.0f64; 16];
        for step in 0..400 {
            for (l, ul) in u.iter_mut().enumerate().take(L::WIDTH) {
                // Speeds from standing (lane 0) to 3 nodes per step; the range overshoots
                // the table's ±2 mm.
                let rate = 3e-4 * l as f64 / L::WIDTH as f64;
                *ul = 2.6e-3 * (rate * step as f64 * 37.0 + l as f64).sin();
            }
            let at = lk.locate(L::from_fn(|l| u[l]));
            for f in [Z0, PHI0, slot(0, 0, q::GAP), slot(1, 1, q::L3), FIELDS - 1] {
                let (v, dv) = lk.sample(&at, f);
                for (l, &ul) in u.iter().enumerate().take(L::WIDTH) {
                    let (ev, edv) = expected::<T>(&t, f, ul);
                    assert_eq!((v.extract(l), dv.extract(l)), (ev, edv), "step {step}, lane {l}, field {f}");
                }
            }
        }
    }

    #[test]
    fn held_rows_stay_exact_f64x8() {
        held_rows_stay_exact::<F64x8, f64>();
    }

    #[test]
    fn held_rows_stay_exact_f32x16() {
        held_rows_stay_exact::<F32x16, f32>();
    }

    #[test]
    fn held_rows_stay_exact_scalar() {
        held_rows_stay_exact::<f64, f64>();
        held_rows_stay_exact::<f32, f32>();
    }
}
