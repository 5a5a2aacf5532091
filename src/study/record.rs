//! Study files: the rows a `map` or `montecarlo` writes with `--output`, in CSV or JSON,
//! headed by the study's identity so that `merge` can check its shards.
//!
//! CSV: a first line `# bogieopt-study {header JSON}`, then the column line, then one row
//! per point in study order (a shard: its own points, in study order). The columns are the
//! `batch` columns: the inputs (as `batch` names them) then the results (as `batch` writes
//! them). JSON: `{"study": header, "results": [row, ...]}` with one row per line, each row
//! shaped as a `batch --json` result; a Monte Carlo file adds `"summary"`.
//!
//! Every number is written in Rust's shortest round-trip form, so reading a file back gives
//! the same bits and a merged file equals the unsharded one byte for byte.

use super::shard::Shard;
use super::StudyError;
use crate::sim::Outcome;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::io::Write;

/// The result columns, as `batch` writes them.
pub const OUT_COLS: [&str; 8] = [
    "wear_N",
    "comfort_m_s2",
    "safety_N",
    "safety_limit_N",
    "status",
    "max_lateral_displacement_m",
    "flange_contact_fraction",
    "peak_flange_force_N",
];

/// What a study file says about the study it belongs to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// `map` or `montecarlo`.
    pub kind: String,
    /// FNV-1a 64 of `spec` (hex): equal ids, equal studies.
    pub id: String,
    /// Which shard this file holds.
    pub shard: String,
    /// Points (realisations) in the whole study.
    pub total: u64,
    /// The input columns of every row.
    pub columns: Vec<String>,
    /// Everything that determines the numbers: factors, backend, a hash of the parameters.
    pub spec: Value,
}

impl Header {
    pub fn new(kind: &str, spec: Value, shard: Shard, total: u64, columns: Vec<String>) -> Header {
        let id = format!("{:016x}", fnv1a64(spec.to_string().as_bytes()));
        Header { kind: kind.into(), id, shard: shard.to_string(), total, columns, spec }
    }
    pub fn shard(&self) -> Result<Shard, String> {
        self.shard.parse()
    }
    pub fn with_shard(&self, shard: Shard) -> Header {
        Header { shard: shard.to_string(), ..self.clone() }
    }
}

/// FNV-1a, 64 bit: a stable hash (unlike `std`'s, which may change between releases).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// One point's inputs (texts, in `Header::columns` order) and results.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub input: Vec<String>,
    pub wear: f64,
    pub comfort: f64,
    pub safety: f64,
    pub safety_limit: f64,
    /// `ok` or `failed: reason` (commas turned into `;` so the CSV stays one field).
    pub status: String,
    pub max_lateral_displacement: f64,
    pub flange_contact_fraction: f64,
    pub peak_flange_force: f64,
}

impl Row {
    pub fn new(input: Vec<String>, o: &Outcome) -> Row {
        Row {
            input,
            wear: o.wear,
            comfort: o.comfort,
            safety: o.safety,
            safety_limit: o.safety_limit,
            status: o.status.label().replace(',', ";"),
            max_lateral_displacement: o.max_lateral_displacement,
            flange_contact_fraction: o.flange_contact_fraction,
            peak_flange_force: o.peak_flange_force,
        }
    }
    pub fn is_ok(&self) -> bool {
        self.status == "ok"
    }
}

/// CSV or JSON.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Csv,
    Json,
}

impl Format {
    /// JSON for a path ending in `.json`, CSV otherwise.
    pub fn of_path(p: &std::path::Path) -> Format {
        if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("json")) {
            Format::Json
        } else {
            Format::Csv
        }
    }
}

fn num(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

/// The JSON object of one row (the shape of a `batch --json` result).
pub fn row_json(columns: &[String], r: &Row) -> Value {
    let input: serde_json::Map<String, Value> =
        columns.iter().zip(&r.input).map(|(c, v)| (c.clone(), json!(v))).collect();
    json!({"input": input, "wear": num(r.wear), "comfort": num(r.comfort), "safety": num(r.safety),
        "safety_limit": num(r.safety_limit), "status": r.status,
        "max_lateral_displacement": num(r.max_lateral_displacement),
        "flange_contact_fraction": num(r.flange_contact_fraction), "peak_flange_force": num(r.peak_flange_force)})
}

/// One CSV line of a row (without the newline).
pub fn row_csv(r: &Row) -> String {
    let mut s = r.input.join(",");
    s.push_str(&format!(
        ",{},{},{},{},{},{},{},{}",
        r.wear,
        r.comfort,
        r.safety,
        r.safety_limit,
        r.status,
        r.max_lateral_displacement,
        r.flange_contact_fraction,
        r.peak_flange_force
    ));
    s
}

/// Writes a study file row by row (streaming: nothing is kept).
pub struct RowWriter<W: Write> {
    w: W,
    format: Format,
    columns: Vec<String>,
    rows: u64,
}

impl<W: Write> RowWriter<W> {
    pub fn new(mut w: W, format: Format, header: &Header) -> std::io::Result<RowWriter<W>> {
        let h = serde_json::to_string(header).expect("header serialises");
        match format {
            Format::Csv => {
                writeln!(w, "# bogieopt-study {h}")?;
                let mut cols = header.columns.clone();
                cols.extend(OUT_COLS.iter().map(|c| c.to_string()));
                writeln!(w, "{}", cols.join(","))?;
            }
            Format::Json => write!(w, "{{\"study\":{h},\n\"results\":[")?,
        }
        Ok(RowWriter { w, format, columns: header.columns.clone(), rows: 0 })
    }

    pub fn push(&mut self, r: &Row) -> std::io::Result<()> {
        match self.format {
            Format::Csv => writeln!(self.w, "{}", row_csv(r))?,
            Format::Json => {
                let sep = if self.rows == 0 { "\n" } else { ",\n" };
                write!(self.w, "{sep}{}", row_json(&self.columns, r))?
            }
        }
        self.rows += 1;
        Ok(())
    }

    /// Closes the file (`summary` goes into a JSON file only) and returns the writer.
    pub fn finish(mut self, summary: Option<&Value>) -> std::io::Result<W> {
        if self.format == Format::Json {
            match summary {
                Some(s) => write!(self.w, "\n],\n\"summary\":{s}}}\n")?,
                None => write!(self.w, "\n]}}\n")?,
            }
        }
        self.w.flush()?;
        Ok(self.w)
    }
}

/// A study file read back: its header and rows.
#[derive(Clone, Debug)]
pub struct StudyFile {
    pub header: Header,
    pub format: Format,
    pub rows: Vec<Row>,
}

/// Parses a study file (CSV or JSON, told apart by the first character). `name` is used in
/// the errors.
pub fn parse_study_file(name: &str, text: &str) -> Result<StudyFile, StudyError> {
    let bad = |msg: String| StudyError::Merge(format!("{name}: {msg}"));
    let trimmed = text.trim_start();
    if trimmed.starts_with('{') {
        let v: Value = serde_json::from_str(trimmed).map_err(|e| bad(format!("not a study JSON file ({e})")))?;
        let header: Header = serde_json::from_value(v.get("study").cloned().unwrap_or(Value::Null))
            .map_err(|_| bad("has no \"study\" header: it was not written by `map` or `montecarlo --output`".into()))?;
        let results =
            v.get("results").and_then(|r| r.as_array()).ok_or_else(|| bad("has no \"results\" array".into()))?;
        let mut rows = Vec::with_capacity(results.len());
        for (i, r) in results.iter().enumerate() {
            let f = |k: &str| -> Result<f64, StudyError> {
                match r.get(k) {
                    Some(Value::Null) => Ok(f64::NAN),
                    Some(x) => x.as_f64().ok_or_else(|| bad(format!("result {i}: `{k}` is not a number"))),
                    None => Err(bad(format!("result {i}: `{k}` is missing"))),
                }
            };
            let input = header
                .columns
                .iter()
                .map(|c| {
                    r.get("input")
                        .and_then(|inp| inp.get(c))
                        .and_then(|x| x.as_str())
                        .map(str::to_string)
                        .ok_or_else(|| bad(format!("result {i}: input `{c}` is missing")))
                })
                .collect::<Result<Vec<_>, _>>()?;
            let status = r
                .get("status")
                .and_then(|s| s.as_str())
                .ok_or_else(|| bad(format!("result {i}: `status` is missing")))?
                .to_string();
            rows.push(Row {
                input,
                wear: f("wear")?,
                comfort: f("comfort")?,
                safety: f("safety")?,
                safety_limit: f("safety_limit")?,
                status,
                max_lateral_displacement: f("max_lateral_displacement")?,
                flange_contact_fraction: f("flange_contact_fraction")?,
                peak_flange_force: f("peak_flange_force")?,
            });
        }
        return Ok(StudyFile { header, format: Format::Json, rows });
    }
    let mut lines = text.lines().enumerate();
    let (_, first) = lines.next().ok_or_else(|| bad("is empty".into()))?;
    let h = first.strip_prefix("# bogieopt-study ").ok_or_else(|| {
        bad("does not start with `# bogieopt-study`: it was not written by `map` or `montecarlo --output`".into())
    })?;
    let header: Header = serde_json::from_str(h).map_err(|e| bad(format!("damaged study header ({e})")))?;
    let ncols = header.columns.len() + OUT_COLS.len();
    let mut rows = Vec::new();
    let mut seen_columns = false;
    for (ln, line) in lines {
        if line.trim().is_empty() || line.starts_with('#') {
            continue;
        }
        if !seen_columns {
            seen_columns = true;
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != ncols {
            return Err(bad(format!("line {}: {} fields, the study has {ncols}", ln + 1, f.len())));
        }
        let k = header.columns.len();
        let n = |i: usize| -> Result<f64, StudyError> {
            f[k + i].parse::<f64>().map_err(|_| bad(format!("line {}: `{}` is not a number", ln + 1, f[k + i])))
        };
        rows.push(Row {
            input: f[..k].iter().map(|s| s.to_string()).collect(),
            wear: n(0)?,
            comfort: n(1)?,
            safety: n(2)?,
            safety_limit: n(3)?,
            status: f[k + 4].to_string(),
            max_lateral_displacement: n(5)?,
            flange_contact_fraction: n(6)?,
            peak_flange_force: n(7)?,
        });
    }
    Ok(StudyFile { header, format: Format::Csv, rows })
}
