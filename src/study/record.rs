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
///
/// EN 14363's instability rms of ΣY (limit: half of `safety_limit_N`), the largest 2 m-mean
/// Y/Q and Nadal's limit (NaN where the geometry has no flange profile), and the flange's
/// part of Γw (`Outcome::wear_flange`; 0 with a frictionless flange).
pub const OUT_COLS: [&str; 12] = [
    "wear_N",
    "comfort_m_s2",
    "safety_N",
    "safety_limit_N",
    "status",
    "max_lateral_displacement_m",
    "flange_contact_fraction",
    "peak_flange_force_N",
    "instability_rms_N",
    "max_y_over_q",
    "nadal_limit",
    "wear_flange_N",
];

/// The bogie's own result columns, (Python name, `batch` CSV name): `batch` appends them to
/// [`OUT_COLS`] when the model is the bogie, Python's `evaluate` returns them by the names
/// without units. Each wheelset's (lead, trail) part of Γw, its flange's part and its Γs;
/// each body's largest |y| and its mean yaw over the window, relative to the track under it
/// (a wheelset's mean angle of attack).
pub const BOGIE_COLS: [(&str, &str); 12] = [
    ("lead_wear", "lead_wear_N"),
    ("trail_wear", "trail_wear_N"),
    ("lead_wear_flange", "lead_wear_flange_N"),
    ("trail_wear_flange", "trail_wear_flange_N"),
    ("lead_safety", "lead_safety_N"),
    ("trail_safety", "trail_safety_N"),
    ("lead_max_y", "lead_max_y_m"),
    ("trail_max_y", "trail_max_y_m"),
    ("frame_max_y", "frame_max_y_m"),
    ("lead_mean_yaw", "lead_mean_yaw_rad"),
    ("trail_mean_yaw", "trail_mean_yaw_rad"),
    ("frame_mean_yaw", "frame_mean_yaw_rad"),
];

/// The values of [`BOGIE_COLS`] for one outcome: NaN throughout for a wheelset model's,
/// NaN for the parts a failed run has not.
pub fn bogie_values(o: &Outcome) -> [f64; 12] {
    let Some(b) = o.bogie.as_deref() else { return [f64::NAN; 12] };
    let [lead, trail] = &b.wheelsets;
    let nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
    [
        nan(lead.wear),
        nan(trail.wear),
        nan(lead.wear_flange),
        nan(trail.wear_flange),
        nan(lead.safety),
        nan(trail.safety),
        lead.y.max,
        trail.y.max,
        b.frame.y.max,
        lead.yaw.mean,
        trail.yaw.mean,
        b.frame.yaw.mean,
    ]
}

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
    fnv1a64_update(0xcbf2_9ce4_8422_2325, bytes)
}

/// FNV-1a 64 continued from the hash `h` over `bytes`.
pub fn fnv1a64_update(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The end of a study file (CSV: a last line `# bogieopt-end {check JSON}`; JSON: the
/// `"check"` member): how many rows it holds and a hash of the header and of every row as
/// written. `merge` refuses a file whose rows or header were edited after
/// the study wrote it, or that was cut short (a hash against accidents, not a signature).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Check {
    pub rows: u64,
    pub fnv1a: String,
}

/// The first line of a CSV study file, before its header JSON.
pub const CSV_HEAD: &str = "# bogieopt-study ";
/// The last line of a CSV study file, before its [`Check`] JSON.
pub const CSV_END: &str = "# bogieopt-end ";

/// The running hash of a study file's contents: seeded by the whole header (kind, id,
/// shard, point count, columns, spec), fed
/// each row's text (its CSV line, or its JSON object as written) and a newline.
#[derive(Clone, Copy, Debug)]
struct ContentHash {
    h: u64,
    rows: u64,
}

impl ContentHash {
    fn new(header: &Header) -> ContentHash {
        let h = serde_json::to_string(header).expect("header serialises");
        ContentHash { h: fnv1a64_update(fnv1a64(h.as_bytes()), b"\n"), rows: 0 }
    }
    fn push(&mut self, text: &str) {
        self.h = fnv1a64_update(fnv1a64_update(self.h, text.as_bytes()), b"\n");
        self.rows += 1;
    }
    fn check(&self) -> Check {
        Check { rows: self.rows, fnv1a: format!("{:016x}", self.h) }
    }
}

/// One point's inputs and results. The row keeps its CSV line (inputs as texts, in
/// `Header::columns` order, then the results in [`OUT_COLS`] order) beside the parsed
/// numbers: a CSV file is written and merged by copying lines, one allocation per row, so
/// that `merge` of 10^6 rows costs the reading, not float formatting.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    line: String,
    /// Number of input fields at the start of `line`.
    inputs: usize,
    pub wear: f64,
    pub comfort: f64,
    pub safety: f64,
    pub safety_limit: f64,
    ok: bool,
    pub max_lateral_displacement: f64,
    pub flange_contact_fraction: f64,
    pub peak_flange_force: f64,
    pub instability_rms: f64,
    pub max_y_over_q: f64,
    pub nadal_limit: f64,
    pub wear_flange: f64,
}

impl Row {
    pub fn new(input: Vec<String>, o: &Outcome) -> Row {
        let v = [o.wear, o.comfort, o.safety, o.safety_limit];
        let w = [
            o.max_lateral_displacement,
            o.flange_contact_fraction,
            o.peak_flange_force,
            o.instability_rms,
            o.max_y_over_q,
            o.nadal_limit.unwrap_or(f64::NAN),
            o.wear_flange,
        ];
        // `ok` or `failed: reason` (commas turned into `;` so the CSV stays one field).
        Row::assemble(&input, v, &o.status.label().replace(',', ";"), w)
    }

    /// A row from its input texts, its first four results, its status and its last seven.
    fn assemble(input: &[String], v: [f64; 4], status: &str, w: [f64; 7]) -> Row {
        let mut line = input.join(",");
        line.push_str(&format!(",{},{},{},{},{status}", v[0], v[1], v[2], v[3]));
        for x in w {
            line.push_str(&format!(",{x}"));
        }
        Row {
            line,
            inputs: input.len(),
            wear: v[0],
            comfort: v[1],
            safety: v[2],
            safety_limit: v[3],
            ok: status == "ok",
            max_lateral_displacement: w[0],
            flange_contact_fraction: w[1],
            peak_flange_force: w[2],
            instability_rms: w[3],
            max_y_over_q: w[4],
            nadal_limit: w[5],
            wear_flange: w[6],
        }
    }

    /// Parses one CSV line of a study with `inputs` input columns; the error says which
    /// field is wrong.
    pub fn from_csv(line: &str, inputs: usize) -> Result<Row, String> {
        let ncols = inputs + OUT_COLS.len();
        let mut f = [""; OUT_COLS.len()];
        // One pass over the bytes (a study file is ASCII where it matters: commas separate).
        let (mut count, mut start) = (0usize, 0usize);
        for (i, &b) in line.as_bytes().iter().chain([&b',']).enumerate() {
            if b == b',' {
                if count >= inputs && count < ncols {
                    f[count - inputs] = &line[start..i.min(line.len())];
                }
                count += 1;
                start = i + 1;
            }
        }
        if count != ncols {
            return Err(format!("{count} fields, the study has {ncols}"));
        }
        let n = |i: usize| -> Result<f64, String> {
            f[i].parse::<f64>().map_err(|_| format!("`{}` ({}) is not a number", f[i], OUT_COLS[i]))
        };
        Ok(Row {
            line: line.to_string(),
            inputs,
            wear: n(0)?,
            comfort: n(1)?,
            safety: n(2)?,
            safety_limit: n(3)?,
            ok: f[4] == "ok",
            max_lateral_displacement: n(5)?,
            flange_contact_fraction: n(6)?,
            peak_flange_force: n(7)?,
            instability_rms: n(8)?,
            max_y_over_q: n(9)?,
            nadal_limit: n(10)?,
            wear_flange: n(11)?,
        })
    }

    /// The input texts, in `Header::columns` order.
    pub fn input(&self) -> impl Iterator<Item = &str> {
        self.line.split(',').take(self.inputs)
    }

    /// `ok` or `failed: reason`.
    pub fn status(&self) -> &str {
        self.line.split(',').nth(self.inputs + 4).unwrap_or("")
    }

    /// The row's CSV line (without the newline).
    pub fn csv(&self) -> &str {
        &self.line
    }

    pub fn is_ok(&self) -> bool {
        self.ok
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
        columns.iter().zip(r.input()).map(|(c, v)| (c.clone(), json!(v))).collect();
    json!({"input": input, "wear": num(r.wear), "comfort": num(r.comfort), "safety": num(r.safety),
        "safety_limit": num(r.safety_limit), "status": r.status(),
        "max_lateral_displacement": num(r.max_lateral_displacement),
        "flange_contact_fraction": num(r.flange_contact_fraction), "peak_flange_force": num(r.peak_flange_force),
        "instability_rms": num(r.instability_rms), "instability_limit": num(0.5 * r.safety_limit),
        "max_y_over_q": num(r.max_y_over_q), "nadal_limit": num(r.nadal_limit), "wear_flange": num(r.wear_flange)})
}

/// Writes a study file row by row (streaming: nothing is kept).
pub struct RowWriter<W: Write> {
    w: W,
    format: Format,
    columns: Vec<String>,
    hash: ContentHash,
}

impl<W: Write> RowWriter<W> {
    pub fn new(mut w: W, format: Format, header: &Header) -> std::io::Result<RowWriter<W>> {
        let h = serde_json::to_string(header).expect("header serialises");
        match format {
            Format::Csv => {
                writeln!(w, "{CSV_HEAD}{h}")?;
                let mut cols = header.columns.clone();
                cols.extend(OUT_COLS.iter().map(|c| c.to_string()));
                writeln!(w, "{}", cols.join(","))?;
            }
            Format::Json => write!(w, "{{\"study\":{h},\n\"results\":[")?,
        }
        Ok(RowWriter { w, format, columns: header.columns.clone(), hash: ContentHash::new(header) })
    }

    pub fn push(&mut self, r: &Row) -> std::io::Result<()> {
        match self.format {
            Format::Csv => {
                writeln!(self.w, "{}", r.csv())?;
                self.hash.push(r.csv());
            }
            Format::Json => {
                let sep = if self.hash.rows == 0 { "\n" } else { ",\n" };
                let text = row_json(&self.columns, r).to_string();
                write!(self.w, "{sep}{text}")?;
                self.hash.push(&text);
            }
        }
        Ok(())
    }

    /// Closes the file with its [`Check`] (`summary` goes into a JSON file only) and
    /// returns the writer.
    pub fn finish(mut self, summary: Option<&Value>) -> std::io::Result<W> {
        let check = serde_json::to_string(&self.hash.check()).expect("check serialises");
        match self.format {
            Format::Csv => writeln!(self.w, "{CSV_END}{check}")?,
            Format::Json => match summary {
                Some(s) => write!(self.w, "\n],\n\"summary\":{s},\n\"check\":{check}}}\n")?,
                None => write!(self.w, "\n],\n\"check\":{check}}}\n")?,
            },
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
        let mut hash = ContentHash::new(&header);
        for (i, r) in results.iter().enumerate() {
            hash.push(&r.to_string());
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
                        .ok_or_else(|| bad(format!("result {i}: input `{c}` is missing")))
                        .and_then(|v| {
                            // A study's rows are comma-separated lines (unquoted, so that
                            // `merge` copies them): a comma or line break would split one.
                            if v.contains([',', '\n', '\r']) {
                                Err(bad(format!(
                                    "result {i}: input `{c}` = {v:?} holds a comma or a line break, which no study value has"
                                )))
                            } else {
                                Ok(v.to_string())
                            }
                        })
                })
                .collect::<Result<Vec<_>, _>>()?;
            let status = r
                .get("status")
                .and_then(|s| s.as_str())
                .ok_or_else(|| bad(format!("result {i}: `status` is missing")))?
                .to_string();
            let v = [f("wear")?, f("comfort")?, f("safety")?, f("safety_limit")?];
            let w = [
                f("max_lateral_displacement")?,
                f("flange_contact_fraction")?,
                f("peak_flange_force")?,
                f("instability_rms")?,
                f("max_y_over_q")?,
                f("nadal_limit")?,
                f("wear_flange")?,
            ];
            rows.push(Row::assemble(&input, v, &status, w));
        }
        let check = match v.get("check") {
            Some(c) => {
                Some(serde_json::from_value::<Check>(c.clone()).map_err(|e| bad(format!("damaged \"check\" ({e})")))?)
            }
            None => None,
        };
        verify(name, &header, check, hash)?;
        return Ok(StudyFile { header, format: Format::Json, rows });
    }
    let mut lines = text.lines().enumerate();
    let (_, first) = lines.next().ok_or_else(|| bad("is empty".into()))?;
    let h = first.strip_prefix(CSV_HEAD).ok_or_else(|| {
        bad("does not start with `# bogieopt-study`: it was not written by `map` or `montecarlo --output`".into())
    })?;
    let header: Header = serde_json::from_str(h).map_err(|e| bad(format!("damaged study header ({e})")))?;
    let mut rows = Vec::with_capacity(header.shard().map_or(0, |s| s.len_of(header.total)).min(1 << 20) as usize);
    let mut hash = ContentHash::new(&header);
    let mut seen_columns = false;
    let mut check: Option<(usize, Check)> = None;
    for (ln, line) in lines {
        if let Some(c) = line.strip_prefix(CSV_END) {
            let c: Check =
                serde_json::from_str(c).map_err(|e| bad(format!("line {}: damaged end line ({e})", ln + 1)))?;
            check = Some((ln, c));
            continue;
        }
        if line.trim().is_empty() || line.starts_with('#') {
            continue;
        }
        if let Some((end, _)) = check {
            return Err(bad(format!(
                "line {}: rows after the end line (line {}): merge only files as a study wrote them",
                ln + 1,
                end + 1
            )));
        }
        if !seen_columns {
            seen_columns = true;
            continue;
        }
        rows.push(Row::from_csv(line, header.columns.len()).map_err(|e| bad(format!("line {}: {e}", ln + 1)))?);
        hash.push(line);
    }
    verify(name, &header, check.map(|c| c.1), hash)?;
    Ok(StudyFile { header, format: Format::Csv, rows })
}

/// Refuses a study file whose header id is not its spec's hash, that has no end check,
/// or whose rows and header do not hash to its check.
fn verify(name: &str, header: &Header, check: Option<Check>, hash: ContentHash) -> Result<(), StudyError> {
    let bad = |msg: String| StudyError::Merge(format!("{name}: {msg}"));
    let id = format!("{:016x}", fnv1a64(header.spec.to_string().as_bytes()));
    if header.id != id {
        return Err(bad(format!(
            "its study id {} is not the hash of its spec ({id}): the header was edited; merge only files as a study wrote them",
            header.id
        )));
    }
    let Some(check) = check else {
        return Err(bad(
            "has no end check (a CSV's last line `# bogieopt-end`, a JSON file's \"check\"): cut short, or written by an older bogieopt (run the shard again)".into(),
        ));
    };
    let got = hash.check();
    if check.rows != got.rows {
        return Err(bad(format!(
            "its end check counts {} rows, the file holds {}: rows were added or removed after the study wrote it",
            check.rows, got.rows
        )));
    }
    if check.fnv1a != got.fnv1a {
        return Err(bad(format!(
            "its rows or header do not match its end check (hash {} written, {} read): the file was edited after the study wrote it; run the shard again",
            check.fnv1a, got.fnv1a
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(status: &str, wear: f64) -> Row {
        let input = vec!["P1".to_string(), "1e5".to_string(), "low".to_string()];
        Row::assemble(&input, [wear, 1.25, 3000.5, 47794.0], status, [0.004, 0.1, 0.0, 120.5, 0.03, 1.35, 0.0])
    }

    /// A row read back from its CSV line is the same row: the same bits in every number,
    /// the same input texts and status, for an ok row and a failed one.
    #[test]
    fn csv_line_round_trips() {
        for r in [row("ok", 1.2345678901234567), row("failed: derailed (flange force 1e6 N; step 4)", f64::MAX)] {
            let back = Row::from_csv(r.csv(), 3).unwrap();
            assert_eq!(back, r);
            assert_eq!(back.wear.to_bits(), r.wear.to_bits());
            assert_eq!(back.input().collect::<Vec<_>>(), ["P1", "1e5", "low"]);
            assert_eq!(back.status(), r.status());
            assert_eq!(back.is_ok(), r.status() == "ok");
        }
    }

    #[test]
    fn bad_csv_lines_name_the_field() {
        let e = Row::from_csv("P1,1e5,low,1.2,x,3,4,ok,5,6,7,8,9,10,0", 3).unwrap_err();
        assert!(e.contains("`x` (comfort_m_s2) is not a number"), "{e}");
        let e = Row::from_csv("P1,1e5,1.2,1,3,4,ok,5,6,7,8,9,10,0", 3).unwrap_err();
        assert!(e.contains("14 fields, the study has 15"), "{e}");
        let e = Row::from_csv("P1,1e5,low,1.2,1,3,4,ok,5,6,7,8,y,10,0", 3).unwrap_err();
        assert!(e.contains("`y` (max_y_over_q) is not a number"), "{e}");
        let e = Row::from_csv("P1,1e5,low,1.2,1,3,4,ok,5,6,7,8,9,10,z", 3).unwrap_err();
        assert!(e.contains("`z` (wear_flange_N) is not a number"), "{e}");
    }

    fn file(format: Format) -> String {
        let h = Header::new(
            "map",
            json!({"cy": [0.0, 1e3], "backend": "simd"}),
            Shard { index: 1, count: 2 },
            4,
            vec!["scenario".into(), "cx".into(), "track.vertical".into()],
        );
        let mut w = RowWriter::new(Vec::new(), format, &h).unwrap();
        for r in [row("ok", 1.5), row("failed: derailed", f64::NAN)] {
            w.push(&r).unwrap();
        }
        String::from_utf8(w.finish(None).unwrap()).unwrap()
    }

    /// Issue 21: a study file reads back whole, and `merge` refuses one whose rows or
    /// header were edited after the study wrote it (one digit of a result, a status, a
    /// row dropped, the point count, the study id), or that has lost its end check.
    #[test]
    fn an_edited_study_file_is_refused() {
        for format in [Format::Csv, Format::Json] {
            let text = file(format);
            let f = parse_study_file("s", &text).unwrap();
            assert_eq!(f.rows.len(), 2);
            assert_eq!(f.rows[0], row("ok", 1.5));
            let edits: Vec<(String, &str)> = vec![
                (text.replacen("1.5", "1.4", 1), "do not match its end check"),
                (text.replacen("derailed", "ok", 1), "do not match its end check"),
                (text.replacen("\"total\":4", "\"total\":6", 1), "do not match its end check"),
                (text.replacen("\"backend\":\"simd\"", "\"backend\":\"scalar\"", 1), "is not the hash of its spec"),
                (text.replacen("\"rows\":2", "\"rows\":3", 1), "counts 3 rows, the file holds 2"),
            ];
            for (edited, want) in edits {
                assert_ne!(edited, text);
                let e = parse_study_file("s", &edited).unwrap_err().to_string();
                assert!(e.contains(want), "{format:?}: {e}");
            }
            let cut: String = match format {
                Format::Csv => text.lines().filter(|l| !l.starts_with(CSV_END)).map(|l| format!("{l}\n")).collect(),
                Format::Json => text.replacen(",\n\"check\":", ",\n\"other\":", 1),
            };
            let e = parse_study_file("s", &cut).unwrap_err().to_string();
            assert!(e.contains("has no end check"), "{format:?}: {e}");
        }
        // CSV: a row dropped, and a row after the end line.
        let text = file(Format::Csv);
        let lines: Vec<&str> = text.lines().collect();
        let dropped = [lines[0], lines[1], lines[3], lines[4]].join("\n");
        let e = parse_study_file("s", &dropped).unwrap_err().to_string();
        assert!(e.contains("counts 2 rows, the file holds 1"), "{e}");
        let after = format!("{text}{}\n", lines[2]);
        let e = parse_study_file("s", &after).unwrap_err().to_string();
        assert!(e.contains("rows after the end line"), "{e}");
    }
}
