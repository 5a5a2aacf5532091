//! Equivalent conicity by harmonic linearisation of the rolling-radius difference (EN 15302,
//! the "harmonic linearisation" method, as used for the standard's tan γe(ŷ) curves).
//!
//! For a wheelset oscillating as `y = ŷ sin θ`, the first Fourier coefficient of
//! `Δr(y) = r_L − r_R` defines the equivalent conicity
//! `tan γe(ŷ) = 1/(2π ŷ) ∫₀^{2π} Δr(ŷ sin θ) sin θ dθ`
//! (for a cone of half-angle γ, `Δr = 2 y tan γ` and the formula returns `tan γ` exactly).

use std::f64::consts::PI;

/// Points of the θ quadrature (midpoint rule, exact for trigonometric polynomials of lower
/// degree; Δr is piecewise smooth, so the error falls as 1/N²).
pub const N_THETA: usize = 2048;

/// Equivalent conicity at amplitude `amplitude` (m, > 0) of the rolling-radius difference `dr`.
pub fn equivalent_conicity(dr: impl Fn(f64) -> f64, amplitude: f64) -> f64 {
    let mut s = 0.0;
    for i in 0..N_THETA {
        let th = (i as f64 + 0.5) * 2.0 * PI / N_THETA as f64;
        s += dr(amplitude * th.sin()) * th.sin();
    }
    s * (2.0 * PI / N_THETA as f64) / (2.0 * PI * amplitude)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cone_has_its_own_conicity_at_every_amplitude() {
        for &amp in &[0.001, 0.003, 0.008] {
            let l = equivalent_conicity(|y| 2.0 * 0.15 * y, amp);
            assert!((l - 0.15).abs() < 1e-12, "{l}");
        }
    }

    #[test]
    fn a_cubic_term_follows_its_first_harmonic() {
        // Δr = 2 c y³: first harmonic of sin³ is 3/4 sin, so tan γe = (3/4) c ŷ².
        let c = 1000.0;
        let l = equivalent_conicity(|y| 2.0 * c * y * y * y, 0.004);
        assert!((l - 0.75 * c * 0.004 * 0.004).abs() < 1e-12, "{l}");
    }
}
