//! `bogieopt batch --input FILE.csv`: evaluate any set of candidates in one batch.

use super::run_options::{ExecOptions, RunOptions};
use super::usage;
use crate::batch::{Backend, Progress};
use crate::params::Params;
use crate::sim::{Candidate, Outcome};
// The result columns, the same in `batch` output and the study files.
use crate::study::record::{bogie_values, BOGIE_COLS, OUT_COLS};
use clap::Args;
use serde_json::json;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Args, Debug)]
pub struct BatchArgs {
    /// CSV with columns scenario,cx,cy,cz,speed,seed (N s/m, m/s), optionally realisation
    /// and any parameter by its dotted path (e.g. contact.mu, track.lateral_amplitude).
    #[arg(long, value_name = "FILE.csv")]
    pub input: PathBuf,
    /// Write the results here (atomically) instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// JSON {"results": [...]} in input order instead of CSV.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub exec: ExecOptions,
    #[command(flatten)]
    pub run: RunOptions,
}

const REQUIRED: [&str; 6] = ["scenario", "cx", "cy", "cz", "speed", "seed"];

/// Header, the raw fields of every row, and the candidates they describe.
pub type ParsedInput = (Vec<String>, Vec<Vec<String>>, Vec<Candidate>);

/// The records of a CSV text with their line numbers, one at a time: RFC 4180 via the
/// `csv` crate (quoted fields, CRLF line ends), a UTF-8 byte-order mark ignored, blank
/// lines and lines starting with `#` skipped, fields trimmed.
fn records(text: &str) -> impl Iterator<Item = anyhow::Result<(u64, Vec<String>)>> + '_ {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    rdr.into_records().filter_map(|r| match r {
        Err(e) => {
            let line = e.position().map(|p| format!("line {}: ", p.line())).unwrap_or_default();
            Some(Err(usage(format!("{line}malformed CSV: {e}"))))
        }
        Ok(r) if r.iter().all(|f| f.is_empty()) => None,
        Ok(r) => Some(Ok((r.position().map(|p| p.line()).unwrap_or(0), r.iter().map(|f| f.to_string()).collect()))),
    })
}

/// Parses the CSV into candidates; errors name the line and the column.
pub fn parse_candidates(text: &str, base: &Arc<Params>) -> anyhow::Result<ParsedInput> {
    let mut recs = records(text);
    let (hline, cols) =
        recs.next().ok_or_else(|| usage("input CSV is empty: it needs a header scenario,cx,cy,cz,speed,seed"))??;
    let lines = recs.collect::<anyhow::Result<Vec<_>>>()?;
    parse_rows(hline, cols, lines.into_iter(), base)
}

/// The candidates of a table already split into fields: the header `cols` (on line
/// `hline`) and rows with their line numbers, as [`parse_candidates`] reads them from a
/// CSV (the Python package passes its columns here); errors name the line and the column.
pub fn parse_rows(
    hline: u64,
    cols: Vec<String>,
    lines: impl Iterator<Item = (u64, Vec<String>)>,
    base: &Arc<Params>,
) -> anyhow::Result<ParsedInput> {
    let mut parser = RowParser::new(hline, cols, base.clone())?;
    let mut rows = Vec::new();
    let mut cands = Vec::new();
    for (ln, fields) in lines {
        cands.push(parser.parse(ln, &fields)?);
        rows.push(fields);
    }
    if cands.is_empty() {
        return Err(usage("input CSV has a header but no candidate rows"));
    }
    Ok((parser.cols, rows, cands))
}

/// Reads rows of a batch table one at a time against its checked header: each row's
/// candidate, checked, and in lockstep with the first row's.
pub struct RowParser {
    cols: Vec<String>,
    extra: Vec<(usize, String)>,
    base: Arc<Params>,
    cache: HashMap<Vec<(String, String)>, Arc<Params>>,
    first: Option<Arc<Params>>,
}

impl RowParser {
    /// Checks the header `cols` (on line `hline`): named, unique, the required columns.
    pub fn new(hline: u64, cols: Vec<String>, base: Arc<Params>) -> anyhow::Result<RowParser> {
        for (i, c) in cols.iter().enumerate() {
            if c.is_empty() {
                return Err(usage(format!("line {hline}: column {} of the header has no name", i + 1)));
            }
            if let Some(j) = cols[..i].iter().position(|o| o == c) {
                return Err(usage(format!(
                    "line {hline}: column `{c}` appears twice in the header (columns {} and {}); each column once",
                    j + 1,
                    i + 1
                )));
            }
        }
        for r in REQUIRED {
            if !cols.iter().any(|c| c == r) {
                return Err(usage(format!(
                    "line {hline}: the header lacks column `{r}` (required: {})",
                    REQUIRED.join(",")
                )));
            }
        }
        let extra: Vec<(usize, String)> = cols
            .iter()
            .enumerate()
            .filter(|(_, c)| !REQUIRED.contains(&c.as_str()) && c.as_str() != "realisation")
            .map(|(i, c)| (i, c.clone()))
            .collect();
        Ok(RowParser { cols, extra, base, cache: HashMap::new(), first: None })
    }

    /// The candidate of the row `fields` on line `ln`.
    pub fn parse(&mut self, ln: u64, fields: &[String]) -> anyhow::Result<Candidate> {
        let cols = &self.cols;
        if fields.len() != cols.len() {
            return Err(usage(format!("line {ln}: {} fields, the header has {}", fields.len(), cols.len())));
        }
        let idx = |name: &str| cols.iter().position(|c| c == name);
        let get = |name: &str| &fields[idx(name).unwrap()];
        let num = |name: &str| -> anyhow::Result<f64> {
            let t = get(name);
            t.parse::<f64>().map_err(|_| usage(format!("line {ln}, column `{name}`: `{t}` is not a number")))
        };
        let overrides: Vec<(String, String)> =
            self.extra.iter().map(|(i, c)| (c.clone(), fields[*i].clone())).collect();
        let params = match self.cache.get(&overrides) {
            Some(p) => p.clone(),
            None => {
                let p = Arc::new(self.base.with_overrides(&overrides).map_err(|e| usage(format!("line {ln}: {e}")))?);
                // A batch has few distinct parameter sets; a table of many keeps memory flat.
                if self.cache.len() >= 1024 {
                    self.cache.clear();
                }
                self.cache.insert(overrides, p.clone());
                p
            }
        };
        let mut c =
            Candidate::new(params, get("scenario")).map_err(|e| usage(format!("line {ln}, column `scenario`: {e}")))?;
        c.dampers = [num("cx")?, num("cy")?, num("cz")?];
        c.speed = num("speed")?;
        let seed = get("seed");
        c.seed = seed
            .parse()
            .map_err(|_| usage(format!("line {ln}, column `seed`: `{seed}` is not a whole number >= 0")))?;
        if let Some(i) = idx("realisation") {
            let t = &fields[i];
            c.realisation = t
                .parse()
                .map_err(|_| usage(format!("line {ln}, column `realisation`: `{t}` is not a whole number >= 0")))?;
        }
        c.validate().map_err(|e| usage(format!("line {ln}: {e}")))?;
        // One batch runs in lockstep: these settings must agree on every row.
        match &self.first {
            Some(first) => {
                if let Some((field, x, y)) = crate::batch::build::lockstep_mismatch(first, &c.params) {
                    return Err(usage(format!(
                        "line {ln}: `{field}` = {y}, but the first row has {x}: the rows of one batch run in lockstep and must share it"
                    )));
                }
            }
            None => self.first = Some(c.params.clone()),
        }
        Ok(c)
    }
}

/// Rows of a batch evaluated together: the evaluator streams each block through its
/// backend in its own blocks; the table's rows are parsed and the results written one
/// block at a time, so memory does not grow with the number of rows.
const ROWS_PER_BLOCK: usize = 4096;

pub fn run(a: BatchArgs) -> anyhow::Result<()> {
    let base = Arc::new(a.run.params()?);
    let mut evaluator = a.exec.evaluator(Backend::Simd)?;
    let backend = evaluator.backend();
    let text = crate::io::read_to_string_capped(&a.input, crate::io::BATCH_BYTES_MAX)
        .map_err(|e| usage(format!("--input: cannot read {}: {e}", a.input.display())))?;
    // Pass 1: every row checked (and the work counted) before any output is touched.
    let (hline, cols) = records(&text)
        .next()
        .ok_or_else(|| usage("input CSV is empty: it needs a header scenario,cx,cy,cz,speed,seed"))??;
    let mut parser = RowParser::new(hline, cols.clone(), base.clone())?;
    let (mut total, mut rows, mut bogie) = (0u64, 0usize, false);
    for r in records(&text).skip(1) {
        let (ln, fields) = r?;
        let c = parser.parse(ln, &fields)?;
        total += c.steps();
        // One vehicle model per run (a lockstep field): the first row's.
        bogie |= rows == 0 && c.params.vehicle.model == crate::params::Model::Bogie;
        rows += 1;
    }
    if rows == 0 {
        return Err(usage("input CSV has a header but no candidate rows"));
    }
    let (_, sink) = super::study_io::Sink::open(a.output.as_deref(), a.json)?;
    let mut out = std::io::BufWriter::new(sink);
    // Pass 2: block by block, results written as they come, in input order.
    use std::io::Write;
    let start = std::time::Instant::now();
    if a.json {
        write!(out, "{{\n  \"backend\": {},\n  \"results\": [\n", json!(backend.name()))?;
    } else {
        let body_cols = BOGIE_COLS.iter().map(|c| c.1).take(if bogie { BOGIE_COLS.len() } else { 0 });
        out.write_all(csv_line(cols.iter().map(|c| c.as_str()).chain(OUT_COLS).chain(body_cols)).as_bytes())?;
    }
    let bar = super::progress::bar(total, "steps");
    let mut parser = RowParser::new(hline, cols.clone(), base.clone())?;
    let (mut done, mut failed, mut first) = (0u64, 0usize, true);
    let mut recs = records(&text).skip(1).peekable();
    while recs.peek().is_some() {
        let mut fields = Vec::with_capacity(ROWS_PER_BLOCK);
        let mut cands = Vec::with_capacity(ROWS_PER_BLOCK);
        for r in recs.by_ref().take(ROWS_PER_BLOCK) {
            let (ln, f) = r?;
            cands.push(parser.parse(ln, &f)?);
            fields.push(f);
        }
        let tick = |p: Progress| bar.set_position(done + p.steps_done);
        let outs = evaluator.evaluate(&cands, Some(&tick))?;
        done += cands.iter().map(|c| c.steps()).sum::<u64>();
        for (r, o) in fields.iter().zip(&outs) {
            failed += usize::from(!o.status.is_ok());
            if a.json {
                let v = result_json(&cols, r, o);
                let pretty = serde_json::to_string_pretty(&v).expect("JSON of numbers and strings");
                let indented: Vec<String> = pretty.lines().map(|l| format!("    {l}")).collect();
                write!(out, "{}{}", if first { "" } else { ",\n" }, indented.join("\n"))?;
            } else {
                let mut fields: Vec<String> = result_fields(o).into();
                if bogie {
                    fields.extend(bogie_values(o).iter().map(|v| v.to_string()));
                }
                out.write_all(
                    csv_line(r.iter().map(|f| f.as_str()).chain(fields.iter().map(|f| f.as_str()))).as_bytes(),
                )?;
            }
            first = false;
        }
    }
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    if a.json {
        write!(out, "\n  ],\n  \"wall_time_s\": {}\n}}\n", json!(wall))?;
    }
    out.into_inner().map_err(|e| anyhow::anyhow!("cannot write the results: {}", e.error()))?.commit()?;
    crate::errln!("{rows} candidates, {failed} failed, {wall:.2} s on backend {}", backend.name());
    Ok(())
}

/// One CSV record (RFC 4180 quoting where a field needs it) with its line end.
fn csv_line<'a>(fields: impl Iterator<Item = &'a str>) -> String {
    let mut w = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(Vec::new());
    w.write_record(fields).expect("in-memory CSV");
    String::from_utf8(w.into_inner().expect("in-memory CSV")).expect("UTF-8 in, UTF-8 out")
}

/// The result columns of one outcome, in [`OUT_COLS`] order, as `batch` writes them.
fn result_fields(o: &Outcome) -> [String; 12] {
    [
        o.wear.to_string(),
        o.comfort.to_string(),
        o.safety.to_string(),
        o.safety_limit.to_string(),
        o.status.label().replace(',', ";"),
        o.max_lateral_displacement.to_string(),
        o.flange_contact_fraction.to_string(),
        o.peak_flange_force.to_string(),
        o.instability_rms.to_string(),
        o.max_y_over_q.to_string(),
        o.nadal_limit.unwrap_or(f64::NAN).to_string(),
        o.wear_flange.to_string(),
    ]
}

/// The JSON object of one row: its inputs and results (the `batch --json` row).
fn result_json(cols: &[String], r: &[String], o: &Outcome) -> serde_json::Value {
    let input: serde_json::Map<String, serde_json::Value> =
        cols.iter().zip(r).map(|(c, v)| (c.clone(), json!(v))).collect();
    let f = |v: f64| if v.is_finite() { json!(v) } else { serde_json::Value::Null };
    let mut v = json!({"input": input, "wear": f(o.wear), "comfort": f(o.comfort), "safety": f(o.safety),
        "safety_limit": o.safety_limit, "status": o.status.label(),
        "max_lateral_displacement": o.max_lateral_displacement,
        "flange_contact_fraction": o.flange_contact_fraction, "peak_flange_force": o.peak_flange_force,
        "instability_rms": f(o.instability_rms), "instability_limit": 0.5 * o.safety_limit,
        "max_y_over_q": f(o.max_y_over_q), "nadal_limit": o.nadal_limit, "wear_flange": f(o.wear_flange)});
    if o.bogie.is_some() {
        super::run_options::add_bodies_json(&mut v, o);
    }
    v
}
