//! Cubic Hermite interpolation of a track profile tabulated on a uniform grid.
//!
//! The irregularity generators evaluate their (expensive) analytic profiles once, on a grid,
//! storing both the value and its exact derivative at each node. The dynamics then needs the
//! profile and its arc-length derivative at arbitrary `s` every step (the derivative times the
//! speed is the rail's vertical or lateral velocity). Cubic Hermite interpolation with the
//! exact nodal slopes is C¹ and its error is `h⁴/384 · max|f''''|` for the value (and
//! `O(h³)` for the slope), independent of any smoothing choice.
//!
//! Reproducibility: [`HermiteTable::eval`] is plain f64 arithmetic (`+ − × ÷`, `floor`,
//! `min`/`max`, one comparison turned into a 0/1 factor). Rust never contracts `a*b+c` into an
//! FMA unless asked, so the result is bit-identical whichever code calls it: the scalar
//! reference, a SIMD kernel calling it once per lane, or a test. Do not introduce `mul_add`
//! here (it is also a slow libm call in builds without the `fma` target feature).

/// A profile `f(s)` tabulated at `s_k = s0 + k h`, `k = 0..value.len()`, with its derivative.
///
/// Invariants (checked by [`HermiteTable::new`]; public fields are for inspection and for
/// copying to GPU buffers): `h > 0` and finite, `value.len() == slope.len() >= 2`.
/// Units: `s0`, `h` in m; `value` in the profile's unit (m); `slope` in that unit per m.
#[derive(Debug, Clone, PartialEq)]
pub struct HermiteTable {
    /// Arc length of the first node, m.
    pub s0: f64,
    /// Node spacing, m.
    pub h: f64,
    /// Profile value at each node.
    pub value: Vec<f64>,
    /// Exact derivative d(value)/ds at each node.
    pub slope: Vec<f64>,
}

impl HermiteTable {
    /// A table from its parts.
    ///
    /// # Panics
    /// If `h` is not positive and finite, `s0` is not finite, the lengths differ, or there are
    /// fewer than two nodes (one cubic segment is the least a table can hold).
    pub fn new(s0: f64, h: f64, value: Vec<f64>, slope: Vec<f64>) -> Self {
        assert!(s0.is_finite(), "HermiteTable: s0 = {s0} must be finite");
        assert!(h.is_finite() && h > 0.0, "HermiteTable: spacing h = {h} m must be positive and finite");
        assert_eq!(value.len(), slope.len(), "HermiteTable: value and slope lengths differ");
        assert!(value.len() >= 2, "HermiteTable: needs at least two nodes, got {}", value.len());
        Self { s0, h, value, slope }
    }

    /// The profile of ideal track: `eval` returns exactly `(0.0, 0.0)` for every finite `s`
    /// (all products are `0 × finite`). Two nodes spanning `[0, length]` suffice.
    pub fn zero(length: f64) -> Self {
        let h = if length.is_finite() && length > 0.0 { length } else { 1.0 };
        Self::new(0.0, h, vec![0.0; 2], vec![0.0; 2])
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.value.len()
    }

    /// Always false: a table has at least two nodes.
    pub fn is_empty(&self) -> bool {
        self.value.is_empty()
    }

    /// Arc length of the last node, m.
    pub fn s_end(&self) -> f64 {
        self.s0 + (self.len() - 1) as f64 * self.h
    }

    /// Value and derivative d/ds at arc length `s` (m).
    ///
    /// Outside `[s0, s_end]` the profile is clamped: the end value, with zero slope. That is a
    /// continuous (though not C¹) extension which keeps a lane that overruns the table finite
    /// and quiet; build tables with some margin beyond the simulated distance so it never
    /// matters. At exactly `s_end` the slope is the last node's slope. A non-finite `s` gives
    /// NaN in both outputs (`s − s` is added), so a lane whose state blew up stays visibly
    /// failed instead of reading a clamped, finite rail.
    ///
    /// Branch-light: the segment index comes from a clamped `floor`, and the out-of-range
    /// zeroing of the slope is a multiplication by a 0/1 factor, so there is no data-dependent
    /// control flow apart from bounds checks that cannot fail.
    #[inline(always)]
    pub fn eval(&self, s: f64) -> (f64, f64) {
        let (i, u, inside) = segment(self.s0, self.h, self.value.len(), s);
        let nodes = [self.value[i], self.slope[i], self.value[i + 1], self.slope[i + 1]];
        interpolate(nodes, self.h, u, inside, s)
    }
}

/// The segment of `s` in a table of `len` nodes from `s0` at spacing `h`: node index i
/// (≤ len − 2), local coordinate u ∈ [0, 1] of the clamped position, and 1 inside
/// [s0, s_end] or 0 outside (the slope is zeroed there). Branch-light: a clamped `floor`.
#[inline(always)]
pub fn segment(s0: f64, h: f64, len: usize, s: f64) -> (usize, f64, f64) {
    let last = (len - 1) as f64;
    let t = (s - s0) / h;
    let inside = ((t >= 0.0) & (t <= last)) as u8 as f64;
    let tc = t.max(0.0).min(last);
    // Segment [i, i+1] with i <= len-2, so that tc = last lies at u = 1 of the last segment.
    let fi = tc.floor().min(last - 1.0);
    (fi as usize, tc - fi, inside)
}

/// Value and d/ds on one segment from its end nodes `[p0, slope0, p1, slope1]`, spacing h,
/// local coordinate u; `inside` (0/1) multiplies the slope; a non-finite `s` poisons both.
#[inline(always)]
pub fn interpolate(nodes: [f64; 4], h: f64, u: f64, inside: f64, s: f64) -> (f64, f64) {
    let [p0, d0, p1, d1] = nodes;
    let m0 = d0 * h;
    let m1 = d1 * h;

    let u2 = u * u;
    let u3 = u2 * u;
    // Hermite basis on [0, 1].
    let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
    let h10 = u3 - 2.0 * u2 + u;
    let h01 = 3.0 * u2 - 2.0 * u3;
    let h11 = u3 - u2;
    let value = h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1;

    // Their derivatives with respect to u; d/ds = (1/h) d/du.
    let d00 = 6.0 * u2 - 6.0 * u;
    let d10 = 3.0 * u2 - 4.0 * u + 1.0;
    let d01 = 6.0 * u - 6.0 * u2;
    let d11 = 3.0 * u2 - 2.0 * u;
    let slope = (d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1) / h;

    // 0 for finite s, NaN otherwise (min/max above discard NaN).
    #[allow(clippy::eq_op)] // deliberate: s − s is the branch-free finiteness probe
    let poison = s - s;
    (value + poison, slope * inside + poison)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(s) = 0.3 - 1.2 s + 0.7 s^2 - 0.25 s^3 and its derivative.
    fn cubic(s: f64) -> (f64, f64) {
        (0.3 - 1.2 * s + 0.7 * s * s - 0.25 * s * s * s, -1.2 + 1.4 * s - 0.75 * s * s)
    }

    fn cubic_table(s0: f64, h: f64, n: usize) -> HermiteTable {
        let (v, d): (Vec<f64>, Vec<f64>) = (0..n).map(|k| cubic(s0 + k as f64 * h)).unzip();
        HermiteTable::new(s0, h, v, d)
    }

    #[test]
    fn reproduces_a_cubic() {
        // Hermite interpolation is exact for cubics: only rounding remains (values are O(10)).
        let t = cubic_table(-1.0, 0.25, 17);
        for j in 0..=400 {
            let s = -1.0 + 4.0 * j as f64 / 400.0;
            let (v, d) = t.eval(s);
            let (ve, de) = cubic(s);
            assert!((v - ve).abs() < 1e-13, "value at {s}: {v} vs {ve}");
            assert!((d - de).abs() < 1e-12, "slope at {s}: {d} vs {de}");
        }
    }

    #[test]
    fn nodes_are_reproduced_exactly() {
        let t = cubic_table(0.0, 0.1, 11);
        for k in 0..11 {
            let (v, d) = t.eval(t.s0 + k as f64 * t.h);
            // At u = 0 the basis is (1, 0, 0, 0); at the last node u = 1 gives (0, 0, 1, 0).
            assert!((v - t.value[k]).abs() <= 1e-15 * t.value[k].abs().max(1.0));
            assert!((d - t.slope[k]).abs() <= 1e-14 * t.slope[k].abs().max(1.0));
        }
    }

    #[test]
    fn clamps_outside_with_zero_slope() {
        let t = cubic_table(0.0, 0.5, 5);
        assert_eq!(t.eval(-3.0), (t.value[0], 0.0));
        assert_eq!(t.eval(2.0 + 1e-9), (t.value[4], 0.0));
        assert_eq!(t.eval(1e9), (t.value[4], 0.0));
        let (_, d_end) = t.eval(2.0);
        assert!((d_end - t.slope[4]).abs() < 1e-14);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (v, d) = t.eval(bad);
            assert!(v.is_nan() && d.is_nan());
        }
    }

    #[test]
    fn zero_table_is_exactly_zero() {
        let z = HermiteTable::zero(600.0);
        for s in [-5.0, 0.0, 1.234, 300.0, 600.0, 1e6] {
            assert_eq!(z.eval(s), (0.0, 0.0));
        }
    }

    #[test]
    fn continuity_across_nodes() {
        // Value and slope are continuous at an interior node (the table is C^1).
        let t = HermiteTable::new(0.0, 1.0, vec![0.0, 1.0, -1.0, 0.5], vec![2.0, -3.0, 0.0, 1.0]);
        let eps = 1e-9;
        let (vl, dl) = t.eval(1.0 - eps);
        let (vr, dr) = t.eval(1.0 + eps);
        assert!((vl - vr).abs() < 1e-8);
        assert!((dl - dr).abs() < 1e-7);
    }
}
