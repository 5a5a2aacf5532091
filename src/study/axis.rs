//! Factor values from the command line: comma lists (`0,1e3,1e4`) and ranges
//! `lin:LO:HI:N` (N evenly spaced values, both ends included) or `log:LO:HI:N`
//! (N values evenly spaced in log10, both ends included, LO > 0).

/// Largest number of values one range may expand to (a map is a product of several).
pub const MAX_VALUES: usize = 100_000;

/// Parses a list or a range of numbers for factor `name` (used in the error messages).
/// Errors name the factor, the text and what is allowed.
pub fn parse_values(name: &str, text: &str) -> Result<Vec<f64>, String> {
    let t = text.trim();
    let bad = |why: String| format!("--{name} `{text}`: {why}");
    if let Some(rest) =
        t.strip_prefix("lin:").map(|r| ("lin", r)).or_else(|| t.strip_prefix("log:").map(|r| ("log", r)))
    {
        let (kind, body) = rest;
        let parts: Vec<&str> = body.split(':').collect();
        if parts.len() != 3 {
            return Err(bad(format!("a range is {kind}:LO:HI:N, e.g. {kind}:1e3:1e5:5")));
        }
        let num = |s: &str, what: &str| -> Result<f64, String> {
            let v: f64 = s.trim().parse().map_err(|_| bad(format!("{what} `{s}` is not a number")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(bad(format!("{what} {s} must be finite")))
            }
        };
        let lo = num(parts[0], "LO")?;
        let hi = num(parts[1], "HI")?;
        let n: usize = parts[2]
            .trim()
            .parse()
            .map_err(|_| bad(format!("N `{}` is not a whole number 1..={MAX_VALUES}", parts[2])))?;
        if n == 0 || n > MAX_VALUES {
            return Err(bad(format!("N = {n} is outside 1..={MAX_VALUES}")));
        }
        if n == 1 && lo != hi {
            return Err(bad("N = 1 needs LO = HI (a single value)".into()));
        }
        if kind == "log" && !(lo > 0.0 && hi > 0.0) {
            return Err(bad("a log range needs LO > 0 and HI > 0 (use a comma list to include 0)".into()));
        }
        return Ok((0..n)
            .map(|i| {
                // Ends exact: value i = LO + (HI − LO) i/(N − 1), the last one HI itself.
                if i + 1 == n {
                    return hi;
                }
                let f = i as f64 / (n - 1) as f64;
                if kind == "lin" {
                    lo + (hi - lo) * f
                } else {
                    10f64.powf(lo.log10() + (hi.log10() - lo.log10()) * f)
                }
            })
            .collect());
    }
    let vals: Vec<f64> = t
        .split(',')
        .map(|s| {
            let s = s.trim();
            let v: f64 = s
                .parse()
                .map_err(|_| bad(format!("`{s}` is not a number (write a comma list or lin:LO:HI:N / log:LO:HI:N)")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(bad(format!("{s} must be finite")))
            }
        })
        .collect::<Result<_, _>>()?;
    Ok(vals)
}

/// A comma list of words (scenario names, irregularity levels), each trimmed, none empty.
pub fn parse_words(name: &str, text: &str) -> Result<Vec<String>, String> {
    let v: Vec<String> = text.split(',').map(|s| s.trim().to_string()).collect();
    if v.iter().any(|s| s.is_empty()) {
        return Err(format!("--{name} `{text}`: an empty entry in the comma list"));
    }
    Ok(v)
}

/// A comma list of whole numbers >= 0 (seeds).
pub fn parse_seeds(name: &str, text: &str) -> Result<Vec<u64>, String> {
    text.split(',')
        .map(|s| {
            let s = s.trim();
            s.parse::<u64>().map_err(|_| format!("--{name} `{text}`: `{s}` is not a whole number >= 0"))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_both_ends_and_space_evenly() {
        assert_eq!(parse_values("cy", "lin:0:1e5:5").unwrap(), vec![0.0, 25_000.0, 50_000.0, 75_000.0, 1e5]);
        let l = parse_values("cy", "log:1e3:1e5:3").unwrap();
        assert_eq!(l[0], 1e3);
        assert_eq!(l[2], 1e5);
        assert!((l[1] - 1e4).abs() < 1e-9 * 1e4, "{}", l[1]);
        assert_eq!(parse_values("cx", "0, 1e3,1e4").unwrap(), vec![0.0, 1e3, 1e4]);
        assert_eq!(parse_values("cx", "lin:7:7:1").unwrap(), vec![7.0]);
    }

    #[test]
    fn bad_ranges_name_the_flag_and_the_rule() {
        let e = parse_values("cy", "log:0:1e5:3").unwrap_err();
        assert!(e.contains("--cy") && e.contains("LO > 0"), "{e}");
        assert!(parse_values("cz", "lin:1:2").unwrap_err().contains("lin:LO:HI:N"));
        assert!(parse_values("cz", "lin:1:2:0").unwrap_err().contains("outside"));
        assert!(parse_values("cz", "1,x").unwrap_err().contains("`x`"));
        assert!(parse_values("cz", "1,inf").unwrap_err().contains("finite"));
        assert!(parse_words("scenario", "P1,,P2").is_err());
        assert!(parse_seeds("seed", "1,-2").unwrap_err().contains("-2"));
    }
}
