//! Equivalent conicity tan γe(ŷ) of a rolling-radius difference function Δr(y), by two
//! methods (`docs/geometry.md` §Equivalent conicity states both and which output uses which):
//!
//! - [`en15302`]: the method of EN 15302:2008+A1:2010 (its annex's integration of the Δr
//!   function, as the reference values of its cases E1–E9 are computed). The wheelset is
//!   taken to move as the nonlinear Klingel oscillator `y'' = −Δr(y)/(e r0)` (per distance
//!   travelled), whose first integral is `y'² = (2/(e r0)) (C − S(y))` with
//!   `S(y) = ∫ Δr dy`. An oscillation of amplitude ŷ runs between the turning points
//!   `y_l < y_r` with `S(y_l) = S(y_r) = C` and `y_r − y_l = 2ŷ`; its wavelength
//!   `λ = 2 √(e r0 / 2) ∫_{y_l}^{y_r} dy/√(C − S)` is set equal to Klingel's
//!   `λ = 2π √(e r0 / (2 tan γe))`, so that
//!   `tan γe = (π / ∫_{y_l}^{y_r} dy/√(C − S(y)))²` and `e r0` cancels.
//!   For a cone (`Δr = 2 y tan γ`) it returns `tan γ` at every amplitude. The oscillation
//!   is centred on the minimum of S, the equilibrium where Δr = 0, so an asymmetric
//!   wheelset (whose Δr(0) ≠ 0) is handled as the standard does.
//! - [`harmonic_linearisation`]: the first Fourier coefficient of Δr(ŷ sin θ) about y = 0
//!   (describing-function linearisation). It agrees with the standard's method on smooth
//!   Δr and departs from it where Δr jumps (flange contact, EN 15302 E2–E4 at 2–3 mm).

use std::f64::consts::PI;

/// Points of the θ quadrature of [`harmonic_linearisation`] (midpoint rule, exact for
/// trigonometric polynomials of lower degree; Δr is piecewise smooth, so the error falls as 1/N²).
pub const N_THETA: usize = 2048;

/// Points of the quadrature of the EN 15302 period integral (midpoint rule in the angle
/// `t` of `y = y_l + ŷ (1 − cos t)`, which removes the inverse-square-root end points).
pub const N_PERIOD: usize = 4096;

/// Equivalent conicity by harmonic linearisation at amplitude `amplitude` (m, > 0) of the
/// rolling-radius difference `dr` (m, of y in m), about y = 0:
/// `tan γe(ŷ) = 1/(2π ŷ) ∫₀^{2π} Δr(ŷ sin θ) sin θ dθ`.
pub fn harmonic_linearisation(dr: impl Fn(f64) -> f64, amplitude: f64) -> f64 {
    let mut s = 0.0;
    for i in 0..N_THETA {
        let th = (i as f64 + 0.5) * 2.0 * PI / N_THETA as f64;
        s += dr(amplitude * th.sin()) * th.sin();
    }
    s * (2.0 * PI / N_THETA as f64) / (2.0 * PI * amplitude)
}

/// Which conicity method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// EN 15302's integration method ([`en15302`]).
    En15302,
    /// Harmonic linearisation ([`harmonic_linearisation`]).
    Harmonic,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::En15302 => "en15302",
            Method::Harmonic => "harmonic",
        }
    }
}

/// A rolling-radius difference function sampled on a uniform grid, linear between nodes
/// (the form EN 15302 tabulates, 0.1 mm apart). SI units: y and Δr in m.
#[derive(Clone, Debug, PartialEq)]
pub struct DeltaR {
    /// `y` of node 0 (m).
    pub y0: f64,
    /// Node spacing (m).
    pub dy: f64,
    /// Δr at the nodes (m).
    pub dr: Vec<f64>,
    /// `∫_{y0}^{y_k} Δr dy` at the nodes (m²), exact for the linear interpolant.
    cum: Vec<f64>,
}

impl DeltaR {
    /// From node values `dr` (m) at `y0 + k dy`. Needs at least two finite nodes.
    pub fn new(y0: f64, dy: f64, dr: Vec<f64>) -> Result<Self, String> {
        if dr.len() < 2 || !(dy > 0.0 && dy.is_finite()) || !y0.is_finite() {
            return Err(format!("a Δr table needs >= 2 nodes and a spacing > 0 (got {} nodes, dy = {dy})", dr.len()));
        }
        if let Some(k) = dr.iter().position(|v| !v.is_finite()) {
            return Err(format!("Δr at node {k} is {}", dr[k]));
        }
        let mut cum = Vec::with_capacity(dr.len());
        cum.push(0.0);
        for w in dr.windows(2) {
            let last = *cum.last().expect("not empty");
            cum.push(last + 0.5 * dy * (w[0] + w[1]));
        }
        Ok(Self { y0, dy, dr, cum })
    }

    /// Samples `f` (Δr in m of y in m) every `dy` from 0 outwards to ±`y_max`; each side
    /// stops before the first shift where `f` fails (a wheel leaves its rail), so the
    /// table covers the largest range around 0 that has a contact.
    pub fn sample<E>(y_max: f64, dy: f64, f: impl Fn(f64) -> Result<f64, E> + Sync) -> Result<Self, E>
    where
        E: Send,
    {
        use rayon::prelude::*;
        let half = (y_max / dy).round() as i64;
        let vals: Vec<(i64, Result<f64, E>)> = (-half..=half).into_par_iter().map(|k| (k, f(k as f64 * dy))).collect();
        let centre = half as usize;
        let ok = |i: usize| vals[i].1.is_ok();
        if !ok(centre) {
            let (_, e) = vals.into_iter().nth(centre).expect("centre node");
            return Err(e.expect_err("failed"));
        }
        let mut hi = centre;
        while hi + 1 < vals.len() && ok(hi + 1) {
            hi += 1;
        }
        let mut lo = centre;
        while lo > 0 && ok(lo - 1) {
            lo -= 1;
        }
        let dr: Vec<f64> = vals[lo..=hi].iter().map(|(_, v)| *v.as_ref().ok().expect("checked")).collect();
        Ok(Self::new(vals[lo].0 as f64 * dy, dy, dr).expect("finite samples on a valid grid"))
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.dr.len()
    }

    pub fn is_empty(&self) -> bool {
        self.dr.is_empty()
    }

    /// `y` of the last node (m).
    pub fn y_end(&self) -> f64 {
        self.y0 + (self.len() - 1) as f64 * self.dy
    }

    /// `y` of node `k` (m).
    pub fn node_y(&self, k: usize) -> f64 {
        self.y0 + k as f64 * self.dy
    }

    fn locate(&self, y: f64) -> (usize, f64) {
        let x = ((y - self.y0) / self.dy).clamp(0.0, (self.len() - 1) as f64);
        let k = (x as usize).min(self.len() - 2);
        (k, (x - k as f64) * self.dy)
    }

    /// Δr at `y` (m), linear between nodes, clamped at the ends.
    pub fn value(&self, y: f64) -> f64 {
        let (k, u) = self.locate(y);
        self.dr[k] + (self.dr[k + 1] - self.dr[k]) * u / self.dy
    }

    /// `S(y) = ∫_{y0}^{y} Δr dy` (m²), exact for the linear interpolant.
    pub fn integral(&self, y: f64) -> f64 {
        let (k, u) = self.locate(y);
        self.cum[k] + self.dr[k] * u + (self.dr[k + 1] - self.dr[k]) * u * u / (2.0 * self.dy)
    }

    /// The equilibrium: where S is least (Δr crosses zero from below), m. On a flat zone
    /// (Δr ≡ 0 over an interval) its middle.
    pub fn equilibrium(&self) -> f64 {
        let n = self.len();
        let kmin = (0..n).min_by(|&a, &b| self.cum[a].total_cmp(&self.cum[b])).expect("not empty");
        // Nodes tied (within rounding) with the least S: a flat zone; take its middle.
        let tol = 1e-15 * self.cum.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-30);
        let (mut a, mut b) = (kmin, kmin);
        while a > 0 && self.cum[a - 1] - self.cum[kmin] <= tol {
            a -= 1;
        }
        while b + 1 < n && self.cum[b + 1] - self.cum[kmin] <= tol {
            b += 1;
        }
        if b > a {
            return 0.5 * (self.node_y(a) + self.node_y(b));
        }
        // Refine in the segment where the linear Δr changes sign next to the node.
        let k = kmin;
        let cross = |j: usize| {
            let (d0, d1) = (self.dr[j], self.dr[j + 1]);
            (d0 < 0.0 && d1 >= 0.0).then(|| self.node_y(j) + self.dy * (-d0 / (d1 - d0)))
        };
        if k > 0 {
            if let Some(y) = cross(k - 1) {
                return y;
            }
        }
        if k + 1 < n {
            if let Some(y) = cross(k) {
                return y;
            }
        }
        self.node_y(k)
    }
}

/// The EN 15302 oscillation of one amplitude.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oscillation {
    /// Equivalent conicity tan γe.
    pub tan_gamma_e: f64,
    /// Turning points (m).
    pub y_left: f64,
    pub y_right: f64,
    /// Centre `(y_l + y_r)/2` (m).
    pub centre: f64,
}

/// Why an amplitude has no EN 15302 conicity.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ConicityError {
    #[error("amplitude {0} m is not allowed (finite and > 0)")]
    Amplitude(f64),
    #[error("amplitude {amplitude} m needs Δr beyond the table ({y0} to {y1} m): turning points out of range")]
    OutOfRange { amplitude: f64, y0: f64, y1: f64 },
}

/// Equivalent conicity at amplitude `amplitude` (m) by EN 15302's method (module docs).
///
/// The left turning point is found by bisection of `S(y_l) − S(y_l + 2ŷ)` on
/// `[y_m − 2ŷ, y_m]` (`y_m` the equilibrium), where it changes sign. Where the well is
/// flat over the whole oscillation (`C = S(y_m)`: Δr ≡ 0 between the turning points, as
/// on E4's flat treads below 1.7 mm), the wavelength is infinite and tan γe = 0.
pub fn en15302(dr: &DeltaR, amplitude: f64) -> Result<Oscillation, ConicityError> {
    if !(amplitude > 0.0 && amplitude.is_finite()) {
        return Err(ConicityError::Amplitude(amplitude));
    }
    let ym = dr.equilibrium();
    let (lo, hi) = (dr.y0, dr.y_end());
    let span = 2.0 * amplitude;
    let out = || ConicityError::OutOfRange { amplitude, y0: lo, y1: hi };
    let g = |yl: f64| dr.integral(yl) - dr.integral(yl + span);
    let (mut a, mut b) = (ym - span, ym);
    if a < lo - 1e-12 || b + span > hi + 1e-12 {
        // The bracket leaves the table; the root may still lie inside it.
        a = a.max(lo);
        b = b.min(hi - span);
        if !(b >= a) || g(a) < 0.0 || g(b) > 0.0 {
            return Err(out());
        }
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if g(m) > 0.0 {
            a = m;
        } else {
            b = m;
        }
        if b - a <= 1e-15 {
            break;
        }
    }
    let yl = 0.5 * (a + b);
    let yr = yl + span;
    let c = 0.5 * (dr.integral(yl) + dr.integral(yr));
    let s_min = dr.integral(ym);
    // C above the well's bottom by less than rounding: the flat-zone case.
    let scale = dr.dr.iter().fold(0.0f64, |m, v| m.max(v.abs())) * span;
    let osc = |t| Oscillation { tan_gamma_e: t, y_left: yl, y_right: yr, centre: 0.5 * (yl + yr) };
    if !(c - s_min > 1e-12 * scale.max(1e-30)) {
        return Ok(osc(0.0));
    }
    // ∫ dy / √(C − S) with y = y_l + ŷ (1 − cos t), dy = ŷ sin t dt, t in (0, π).
    let h = PI / N_PERIOD as f64;
    let mut sum = 0.0;
    for i in 0..N_PERIOD {
        let t = (i as f64 + 0.5) * h;
        let y = yl + amplitude * (1.0 - t.cos());
        let gap = (c - dr.integral(y)).max(f64::MIN_POSITIVE);
        sum += amplitude * t.sin() / gap.sqrt();
    }
    let integral = sum * h;
    Ok(osc((PI / integral).powi(2)))
}

/// The amplitudes of `geometry --conicity` by default: 0.5 to 7.5 mm every 0.5 mm (m).
pub fn default_amplitudes() -> Vec<f64> {
    (1..=15).map(|k| k as f64 * 0.5e-3).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(f: impl Fn(f64) -> f64, y_max: f64, dy: f64) -> DeltaR {
        let n = (2.0 * y_max / dy).round() as usize + 1;
        DeltaR::new(-y_max, dy, (0..n).map(|k| f(-y_max + k as f64 * dy)).collect()).unwrap()
    }

    #[test]
    fn a_cone_has_its_own_conicity_at_every_amplitude() {
        for &amp in &[0.001, 0.003, 0.008] {
            let l = harmonic_linearisation(|y| 2.0 * 0.15 * y, amp);
            assert!((l - 0.15).abs() < 1e-12, "{l}");
        }
        // EN 15302: Δr linear, so the table is exact; the only error is the quadrature's.
        let dr = table(|y| 2.0 * 0.15 * y, 0.01, 1e-4);
        for &amp in &[0.001, 0.003, 0.0045] {
            let o = en15302(&dr, amp).unwrap();
            assert!((o.tan_gamma_e - 0.15).abs() < 1e-6 * 0.15, "{o:?}");
            assert!(o.centre.abs() < 1e-12 && (o.y_right - o.y_left - 2.0 * amp).abs() < 1e-15, "{o:?}");
        }
    }

    #[test]
    fn a_radius_offset_moves_the_oscillation_not_the_conicity() {
        // Δr = Δr0 + 2 λ y: the same cone, its equilibrium at −Δr0 / (2λ).
        let (lam, dr0) = (0.1, 4e-4);
        let dr = table(|y| dr0 + 2.0 * lam * y, 0.012, 1e-4);
        assert!((dr.equilibrium() + dr0 / (2.0 * lam)).abs() < 1e-12, "{}", dr.equilibrium());
        let o = en15302(&dr, 0.004).unwrap();
        assert!((o.tan_gamma_e - lam).abs() < 1e-6 * lam, "{o:?}");
        assert!((o.centre + dr0 / (2.0 * lam)).abs() < 1e-12, "{o:?}");
    }

    #[test]
    fn a_cubic_term_follows_its_first_harmonic() {
        // Δr = 2 c y³: first harmonic of sin³ is 3/4 sin, so tan γe = (3/4) c ŷ².
        let c = 1000.0;
        let l = harmonic_linearisation(|y| 2.0 * c * y * y * y, 0.004);
        assert!((l - 0.75 * c * 0.004 * 0.004).abs() < 1e-12, "{l}");
    }

    #[test]
    fn the_integration_method_of_a_cubic_matches_its_closed_form() {
        // Δr = 2 c y³: S = c y⁴/2, C = c ŷ⁴/2, ∫_{−ŷ}^{ŷ} dy/√(C − S) = √(2/c)/ŷ · ∫_{−1}^{1} du/√(1 − u⁴)
        // and ∫_{−1}^{1} du/√(1 − u⁴) = 2 · 1.311028777146… (the lemniscate constant ϖ/2).
        let c = 1000.0;
        let amp = 0.004;
        let dr = table(|y| 2.0 * c * y * y * y, 0.01, 1e-5);
        let i = (2.0 / c).sqrt() / amp * 2.0 * 1.311_028_777_146_059_9;
        let want = (PI / i).powi(2);
        let o = en15302(&dr, amp).unwrap();
        // The table is linear between nodes 10 µm apart: S is off by O(dy²) relative.
        assert!((o.tan_gamma_e - want).abs() < 1e-4 * want, "{} vs {want}", o.tan_gamma_e);
        // It differs from the first harmonic (0.75 c ŷ² = 0.012 here): the two methods are not one.
        assert!((want - 0.75 * c * amp * amp).abs() > 1e-4, "{want}");
    }

    #[test]
    fn a_flat_well_has_no_conicity_and_out_of_range_is_refused() {
        // Δr ≡ 0 for |y| ≤ 2 mm, then a step: amplitudes inside the flat zone give 0.
        let dr = table(|y| if y.abs() <= 0.002 { 0.0 } else { y.signum() * 2e-3 }, 0.01, 1e-4);
        assert!(dr.equilibrium().abs() < 1e-12);
        assert_eq!(en15302(&dr, 0.0015).unwrap().tan_gamma_e, 0.0);
        let above = en15302(&dr, 0.0025).unwrap().tan_gamma_e;
        assert!(above > 0.0 && above.is_finite(), "{above}");
        assert!(matches!(en15302(&dr, 0.02), Err(ConicityError::OutOfRange { .. })));
        assert!(matches!(en15302(&dr, -1.0), Err(ConicityError::Amplitude(_))));
    }
}
