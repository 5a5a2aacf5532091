//! Parsers for the compound flag values (`--grid 10x10`, `--damping 1e5,1e3,1e5`).

/// `NXxNY`, e.g. `10x10`.
pub fn parse_grid(s: &str) -> Result<(usize, usize), String> {
    let (a, b) = s.split_once(['x', 'X']).ok_or_else(|| format!("`{s}` is not a grid: write NXxNY, e.g. 10x10"))?;
    let p = |t: &str| -> Result<usize, String> {
        let n: usize = t.trim().parse().map_err(|_| format!("`{t}` in grid `{s}` is not a whole number"))?;
        if !(1..=400).contains(&n) {
            return Err(format!("grid size {n} in `{s}` is outside 1..=400"));
        }
        Ok(n)
    };
    Ok((p(a)?, p(b)?))
}

/// `CX,CY,CZ` in N s/m, each finite and >= 0.
pub fn parse_damping(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("`{s}` needs three values CX,CY,CZ in N s/m, e.g. 1e5,1e3,1e5"));
    }
    let mut d = [0.0; 3];
    for (i, (p, name)) in parts.iter().zip(["CX", "CY", "CZ"]).enumerate() {
        let v: f64 = p.trim().parse().map_err(|_| format!("{name} = `{p}` is not a number"))?;
        if !v.is_finite() || v < 0.0 {
            return Err(format!("{name} = {p} is not allowed: dampers are finite and >= 0 N s/m"));
        }
        d[i] = v;
    }
    Ok(d)
}

/// A finite positive number.
pub fn parse_positive(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("{s} is not allowed: the value must be finite and > 0"))
    }
}

/// A finite non-negative number.
pub fn parse_non_negative(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("{s} is not allowed: the value must be finite and >= 0"))
    }
}

/// A seed: a whole number 0..=2^64 − 1.
pub fn parse_seed(s: &str) -> Result<u64, String> {
    s.trim().parse::<u64>().map_err(|_| format!("{s} is not allowed: a seed is a whole number 0..={}", u64::MAX))
}

/// A finite number.
pub fn parse_finite(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{s} is not allowed: the value must be finite"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn grids_and_dampers() {
        assert_eq!(parse_grid("10x20").unwrap(), (10, 20));
        assert!(parse_grid("0x5").unwrap_err().contains("outside"));
        assert!(parse_grid("10").is_err());
        assert_eq!(parse_damping("1e5,1e3,1e5").unwrap(), [1e5, 1e3, 1e5]);
        assert!(parse_damping("1e5,-1,1e5").unwrap_err().contains("CY"));
        assert!(parse_damping("1e5,nan,1e5").unwrap_err().contains("CY"));
        assert!(parse_damping("1,2").is_err());
    }
}
