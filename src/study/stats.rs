//! Statistics of a distribution over realisations: mean, sample standard deviation,
//! percentiles (numpy's default linear method), a 95 % Student-t confidence interval of the
//! mean, and a binomial proportion with its Wilson score interval.
//!
//! Everything is computed from the values in realisation order, so a result depends only on
//! the values and their order, never on how they were batched.

use crate::objectives::signal::percentile;

/// z of the two-sided 95 % normal interval, Φ⁻¹(0.975).
pub const Z95: f64 = 1.959_963_984_540_054;

/// Summary of one objective over the realisations that ran to the end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Distribution {
    pub n: u64,
    pub mean: f64,
    /// Sample standard deviation (divisor n − 1); NaN for n < 2.
    pub std: f64,
    pub p5: f64,
    pub p50: f64,
    pub p95: f64,
    /// 95 % confidence interval of the mean, mean ± t(0.975, n − 1)·std/√n; NaN for n < 2.
    pub ci95: [f64; 2],
}

/// Compensated (Neumaier) sum in the given order.
pub fn sum(x: &[f64]) -> f64 {
    let (mut s, mut c) = (0.0f64, 0.0f64);
    for &v in x {
        let t = s + v;
        if s.abs() >= v.abs() {
            c += (s - t) + v;
        } else {
            c += (v - t) + s;
        }
        s = t;
    }
    s + c
}

/// The distribution of `x` (finite values; the caller leaves failed realisations out).
pub fn distribution(x: &[f64]) -> Distribution {
    let n = x.len();
    if n == 0 {
        let nan = f64::NAN;
        return Distribution { n: 0, mean: nan, std: nan, p5: nan, p50: nan, p95: nan, ci95: [nan, nan] };
    }
    let mean = sum(x) / n as f64;
    let (std, ci95) = if n >= 2 {
        let dev: Vec<f64> = x.iter().map(|v| (v - mean) * (v - mean)).collect();
        let std = (sum(&dev) / (n - 1) as f64).sqrt();
        let h = student_t_975(n as u64 - 1) * std / (n as f64).sqrt();
        (std, [mean - h, mean + h])
    } else {
        (f64::NAN, [f64::NAN, f64::NAN])
    };
    let mut sorted = x.to_vec();
    // Unstable is exact here: values equal under total_cmp have equal bits.
    sorted.sort_unstable_by(f64::total_cmp);
    Distribution {
        n: n as u64,
        mean,
        std,
        p5: percentile(&sorted, 5.0),
        p50: percentile(&sorted, 50.0),
        p95: percentile(&sorted, 95.0),
        ci95,
    }
}

/// The 0.975 quantile of Student's t with `df` degrees of freedom: exact for df = 1, 2
/// (closed forms), the tabulated values for df = 3, 4, otherwise the Cornish–Fisher
/// expansion in 1/df of Abramowitz & Stegun 26.7.5 (four terms), within 1e-3 of the tables
/// from df = 5 on and exact in the limit.
pub fn student_t_975(df: u64) -> f64 {
    match df {
        0 => f64::NAN,
        1 => 12.706_204_736_174_7,  // tan(0.475 π)
        2 => 4.302_652_729_749_464, // (2p − 1)/sqrt(2 p (1 − p)) at p = 0.975
        3 => 3.182_446_305,         // tables (the expansion is 4e-3 low here)
        4 => 2.776_445_105,
        _ => {
            let z = Z95;
            let n = df as f64;
            let z2 = z * z;
            let g1 = (z2 + 1.0) * z / 4.0;
            let g2 = ((5.0 * z2 + 16.0) * z2 + 3.0) * z / 96.0;
            let g3 = (((3.0 * z2 + 19.0) * z2 + 17.0) * z2 - 15.0) * z / 384.0;
            let g4 = ((((79.0 * z2 + 776.0) * z2 + 1482.0) * z2 - 1920.0) * z2 - 945.0) * z / 92160.0;
            z + g1 / n + g2 / (n * n) + g3 / (n * n * n) + g4 / (n * n * n * n)
        }
    }
}

/// A paired comparison of two designs on the same realisations: the differences
/// d_k = a_k − b_k over the realisations where both ran (NaN marks one that failed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Paired {
    /// Pairs compared.
    pub n: u64,
    /// Mean, sample standard deviation and standard error of d.
    pub mean: f64,
    pub std: f64,
    pub se: f64,
    /// 95 % Student-t interval of the mean difference.
    pub ci95: [f64; 2],
    /// Pairs where b is lower than a (design b "won").
    pub b_lower: u64,
    /// Paired t statistic mean/se and its two-sided p-value (Student's t, n − 1 degrees of
    /// freedom); NaN below two pairs or where every difference is the same.
    pub t: f64,
    pub p_two_sided: f64,
}

/// The differences a_k − b_k of the pairs where both ran (finite), in order: what
/// [`paired`] summarises.
pub fn differences(a: &[f64], b: &[f64]) -> Vec<f64> {
    assert_eq!(a.len(), b.len(), "paired values come in pairs");
    a.iter().zip(b).filter(|(x, y)| x.is_finite() && y.is_finite()).map(|(x, y)| x - y).collect()
}

/// The paired comparison of `a` against `b` (equal lengths, realisation by realisation).
pub fn paired(a: &[f64], b: &[f64]) -> Paired {
    let d = differences(a, b);
    let n = d.len();
    let nf = n as f64;
    let mean = if n > 0 { sum(&d) / nf } else { f64::NAN };
    let std = if n > 1 {
        let dev: Vec<f64> = d.iter().map(|x| (x - mean) * (x - mean)).collect();
        (sum(&dev) / (nf - 1.0)).sqrt()
    } else {
        f64::NAN
    };
    let se = std / nf.sqrt();
    let h = student_t_975(n.saturating_sub(1) as u64) * se;
    let t = if se > 0.0 { mean / se } else { f64::NAN };
    Paired {
        n: n as u64,
        mean,
        std,
        se,
        ci95: [mean - h, mean + h],
        b_lower: d.iter().filter(|x| **x > 0.0).count() as u64,
        t,
        p_two_sided: student_t_two_sided_p(t, nf - 1.0),
    }
}

/// P(|T| ≥ |t|) for Student's t with `df` degrees of freedom: the regularised incomplete
/// beta function I_x(df/2, 1/2) at x = df/(df + t²) (Abramowitz & Stegun 26.7.1, 26.5.27).
pub fn student_t_two_sided_p(t: f64, df: f64) -> f64 {
    if !(t.is_finite() && df >= 1.0) {
        return f64::NAN;
    }
    beta_regularized(0.5 * df, 0.5, df / (df + t * t))
}

/// ln Γ(x), x > 0: Lanczos (g = 7, nine coefficients; ~1e-15 relative).
fn ln_gamma(x: f64) -> f64 {
    // The coefficients as published (Godfrey's g = 7 set), digits beyond f64 kept so that
    // they can be checked against the source.
    #[allow(clippy::excessive_precision)]
    const G: [f64; 9] = [
        0.999_999_999_999_809_93,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_13,
        -176.615_029_162_140_59,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_571_6e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1 − x) = π / sin(πx).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (i, g) in G.iter().enumerate().skip(1) {
        a += g / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The regularised incomplete beta function I_x(a, b) by its continued fraction (modified
/// Lentz), on the side of x where it converges fast.
fn beta_regularized(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front = (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    if x > (a + 1.0) / (a + b + 2.0) {
        return 1.0 - beta_regularized(b, a, 1.0 - x);
    }
    const TINY: f64 = 1e-300;
    let (mut c, mut d) = (1.0, 1.0 - (a + b) * x / (a + 1.0));
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut f = d;
    for m in 1..300 {
        let m = m as f64;
        for k in 0..2 {
            let num = if k == 0 {
                m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m))
            } else {
                -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0))
            };
            d = 1.0 + num * d;
            if d.abs() < TINY {
                d = TINY;
            }
            c = 1.0 + num / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            f *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-15 {
            break;
        }
    }
    front * f / a
}

/// A proportion x/n with its two-sided 95 % Wilson score interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proportion {
    pub count: u64,
    pub n: u64,
    pub estimate: f64,
    pub ci95: [f64; 2],
}

/// x successes in n trials; the Wilson (1927) score interval, which unlike the Wald
/// interval keeps its coverage at 0 or n successes (0/n gives [0, z²/(n + z²)]).
pub fn wilson(count: u64, n: u64) -> Proportion {
    if n == 0 {
        return Proportion { count, n, estimate: f64::NAN, ci95: [f64::NAN, f64::NAN] };
    }
    let (x, nf, z) = (count as f64, n as f64, Z95);
    let p = x / nf;
    let z2n = z * z / nf;
    let centre = (p + z2n / 2.0) / (1.0 + z2n);
    let half = z / (1.0 + z2n) * (p * (1.0 - p) / nf + z2n / (4.0 * nf)).sqrt();
    Proportion { count, n, estimate: p, ci95: [(centre - half).max(0.0), (centre + half).min(1.0)] }
}

/// One point of a convergence curve: the running mean of the first `n` values and its
/// 95 % interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunningPoint {
    pub n: u64,
    pub mean: f64,
    pub ci95: [f64; 2],
}

/// Running mean and interval of `x` after 2, …, len values, at about `points` sample sizes
/// spaced evenly in log(n) (always including the last). Welford's update in order.
pub fn convergence(x: &[f64], points: usize) -> Vec<RunningPoint> {
    let len = x.len();
    let mut marks: Vec<usize> = (0..points.max(2))
        .map(|i| {
            let f = i as f64 / (points.max(2) - 1) as f64;
            ((len.max(2) as f64).powf(f).round() as usize).clamp(2, len.max(2))
        })
        .collect();
    marks.dedup();
    let mut out = Vec::with_capacity(marks.len());
    let (mut mean, mut m2) = (0.0f64, 0.0f64);
    let mut next = 0;
    for (i, &v) in x.iter().enumerate() {
        let k = (i + 1) as f64;
        let d = v - mean;
        mean += d / k;
        m2 += d * (v - mean);
        if next < marks.len() && i + 1 == marks[next] {
            let n = (i + 1) as u64;
            let h = student_t_975(n - 1) * (m2 / (k - 1.0)).sqrt() / k.sqrt();
            out.push(RunningPoint { n, mean, ci95: [mean - h, mean + h] });
            next += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {

    /// Student's t two-sided p-values against the tables (0.05 at the tabulated 0.975
    /// quantiles of df = 4, 10, 30; the Cauchy case df = 1: P(|T| > 1) = 1/2 exactly).
    #[test]
    fn t_p_values_match_the_tables() {
        for (t, df, p) in [(2.776_445_105, 4.0, 0.05), (2.228_138_852, 10.0, 0.05), (2.042_272_456, 30.0, 0.05)] {
            let got = student_t_two_sided_p(t, df);
            assert!((got - p).abs() < 1e-8, "t {t} df {df}: {got}");
        }
        assert!((student_t_two_sided_p(1.0, 1.0) - 0.5).abs() < 1e-12);
        assert!((student_t_two_sided_p(0.0, 7.0) - 1.0).abs() < 1e-12);
        assert!(student_t_two_sided_p(-3.0, 9.0) == student_t_two_sided_p(3.0, 9.0));
    }

    /// A paired comparison by hand: a = (3, 5, 4, 6, 7), b = (2, 5, 3, 4, 6): d = (1, 0, 1,
    /// 2, 1), mean 1, sample variance (0 + 1 + 0 + 1 + 0)/4 = 0.5, se = sqrt(0.5/5) = 0.31623,
    /// t = 3.1623 on 4 df, two-sided p = 0.03411 (tables), b lower in 4 of 5; a failed
    /// realisation (NaN) drops its pair.
    #[test]
    fn paired_differences_by_hand() {
        let p = paired(&[3.0, 5.0, 4.0, 6.0, 7.0, f64::NAN], &[2.0, 5.0, 3.0, 4.0, 6.0, 1.0]);
        assert_eq!((p.n, p.b_lower), (5, 4));
        assert!((p.mean - 1.0).abs() < 1e-15 && (p.std - 0.5f64.sqrt()).abs() < 1e-15);
        assert!((p.se - 0.1f64.sqrt()).abs() < 1e-15);
        assert!((p.t - 10f64.sqrt()).abs() < 1e-12);
        assert!((p.p_two_sided - 0.034_109).abs() < 2e-6, "{}", p.p_two_sided);
        let h = 2.776_445_105 * 0.1f64.sqrt();
        assert!((p.ci95[0] - (1.0 - h)).abs() < 1e-9 && (p.ci95[1] - (1.0 + h)).abs() < 1e-9);
    }

    use super::*;

    #[test]
    fn t_quantiles_match_the_tables() {
        // Two-sided 95 % critical values of Student's t (e.g. Abramowitz & Stegun Table 26.10,
        // NIST/SEMATECH e-Handbook 1.3.6.7.2), 3 decimals.
        for (df, t) in
            [(1, 12.706), (2, 4.303), (3, 3.182), (4, 2.776), (5, 2.571), (10, 2.228), (30, 2.042), (120, 1.980)]
        {
            let got = student_t_975(df);
            assert!((got - t).abs() < 1e-3, "df {df}: {got} vs table {t}");
        }
        assert!((student_t_975(1_000_000) - 1.95996).abs() < 1e-5);
    }

    #[test]
    fn wilson_intervals_match_newcombe_1998() {
        // Newcombe, Statistics in Medicine 17 (1998) 857-872, Table II, method 3 (score
        // interval without continuity correction), 4 decimals.
        for (x, n, lo, hi) in
            [(81, 263, 0.2553, 0.3662), (15, 148, 0.0624, 0.1605), (0, 20, 0.0, 0.1611), (1, 29, 0.0061, 0.1718)]
        {
            let p = wilson(x, n);
            assert!((p.ci95[0] - lo).abs() < 6e-5 && (p.ci95[1] - hi).abs() < 6e-5, "{x}/{n}: {:?}", p.ci95);
            assert_eq!(p.estimate, x as f64 / n as f64);
        }
    }

    #[test]
    fn distribution_of_known_data() {
        // 1..=100: mean 50.5, sample variance n(n+1)/12 = 841.666..., numpy percentile
        // (linear) p5 = 5.95, p50 = 50.5, p95 = 95.05.
        let x: Vec<f64> = (1..=100).map(f64::from).collect();
        let d = distribution(&x);
        assert_eq!(d.mean, 50.5);
        assert!((d.std - (100.0f64 * 101.0 / 12.0).sqrt()).abs() < 1e-12);
        assert!((d.p5 - 5.95).abs() < 1e-12 && d.p50 == 50.5 && (d.p95 - 95.05).abs() < 1e-12, "{d:?}");
        let h = d.ci95[1] - d.mean;
        assert!((h - student_t_975(99) * d.std / 10.0).abs() < 1e-12 && (d.mean - d.ci95[0] - h).abs() < 1e-12);
        // The compensated sum keeps 1 + 1e-16 + ... exact where a naive sum loses it.
        let tiny = [1.0, 1e-16, 1e-16, 1e-16, 1e-16];
        assert_eq!(sum(&tiny), 1.0 + 4e-16);
        assert!(distribution(&[3.0]).std.is_nan());
    }

    #[test]
    fn convergence_ends_at_the_full_mean() {
        let x: Vec<f64> = (0..1000).map(|i| ((i * 7919) % 1000) as f64).collect();
        let c = convergence(&x, 30);
        let last = c.last().unwrap();
        let d = distribution(&x);
        assert_eq!(last.n, 1000);
        assert!((last.mean - d.mean).abs() < 1e-9 && (last.ci95[1] - d.ci95[1]).abs() < 1e-9);
        assert!(c.windows(2).all(|w| w[0].n < w[1].n) && c[0].n == 2);
    }
}
