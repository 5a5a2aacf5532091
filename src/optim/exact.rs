//! Bit-exact serde encoding of `f64` for checkpoints.
//!
//! Why not plain JSON numbers: serde_json's default float parser is "best effort"
//! (exact round trips need its `float_roundtrip` feature, which this crate does not
//! enable), and JSON has no `inf`/`NaN`, which crowding distances and failed
//! evaluations legitimately hold. A resumed run must continue *bit for bit*, so every
//! `f64` in an optimiser state is written as the string Rust's `{:?}` gives (the
//! shortest decimal that round-trips: `"0.1"`, `"1e-300"`, `"inf"`, `"-0.0"`) and read
//! back with `str::parse::<f64>`, which is correctly rounded. The strings stay
//! readable in a checkpoint file.

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Newtype carrying the exact encoding; used for the element type of sequences.
#[derive(Clone, Copy, Debug)]
struct Exact(f64);

impl Serialize for Exact {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&format!("{:?}", self.0))
    }
}

impl<'de> Deserialize<'de> for Exact {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        text.parse::<f64>().map(Exact).map_err(|_| D::Error::custom(format!("{text:?} is not a floating-point number")))
    }
}

/// `#[serde(with = "exact::scalar")]` for one `f64`.
pub mod scalar {
    use super::*;
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        Exact(*v).serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Exact::deserialize(d).map(|e| e.0)
    }
}

/// `#[serde(with = "exact::vec")]` for `Vec<f64>`.
pub mod vec {
    use super::*;
    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|x| Exact(*x)))
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Vec::<Exact>::deserialize(d).map(|v| v.into_iter().map(|e| e.0).collect())
    }
}

/// `#[serde(with = "exact::vec2")]` for `Vec<Vec<f64>>`.
pub mod vec2 {
    use super::*;
    pub fn serialize<S: Serializer>(v: &[Vec<f64>], s: S) -> Result<S::Ok, S::Error> {
        let rows: Vec<Vec<Exact>> = v.iter().map(|r| r.iter().map(|x| Exact(*x)).collect()).collect();
        rows.serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec<f64>>, D::Error> {
        Vec::<Vec<Exact>>::deserialize(d).map(|v| v.into_iter().map(|r| r.into_iter().map(|e| e.0).collect()).collect())
    }
}

/// `#[serde(with = "exact::option")]` for `Option<f64>`.
pub mod option {
    use super::*;
    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        v.map(Exact).serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        Option::<Exact>::deserialize(d).map(|v| v.map(|e| e.0))
    }
}

/// `#[serde(with = "exact::opt_vec")]` for `Option<Vec<f64>>`.
pub mod opt_vec {
    use super::*;
    pub fn serialize<S: Serializer>(v: &Option<Vec<f64>>, s: S) -> Result<S::Ok, S::Error> {
        v.as_ref().map(|v| v.iter().map(|x| Exact(*x)).collect::<Vec<_>>()).serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<f64>>, D::Error> {
        Option::<Vec<Exact>>::deserialize(d).map(|v| v.map(|v| v.into_iter().map(|e| e.0).collect()))
    }
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    #[derive(Serialize, Deserialize, PartialEq, Debug)]
    struct Probe {
        #[serde(with = "super::vec")]
        v: Vec<f64>,
        #[serde(with = "super::scalar")]
        s: f64,
    }

    #[test]
    fn awkward_values_round_trip_bit_for_bit() {
        let v = vec![
            0.1,
            1.0 / 3.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            0.30000000000000004,
            123456.789e-17,
        ];
        let p = Probe { v: v.clone(), s: 2.0f64.sqrt() };
        let text = serde_json::to_string(&p).unwrap();
        let back: Probe = serde_json::from_str(&text).unwrap();
        for (a, b) in v.iter().zip(&back.v) {
            assert_eq!(a.to_bits(), b.to_bits(), "{a:?} came back as {b:?}");
        }
        assert_eq!(back.s.to_bits(), 2.0f64.sqrt().to_bits());
    }
}
