//! `bogieopt batch --input FILE.csv`: evaluate any set of candidates in one batch.

use super::run_options::{ExecOptions, RunOptions};
use super::usage;
use crate::batch::{Backend, Progress};
use crate::io::write_atomic;
use crate::params::Params;
use crate::sim::{Candidate, Outcome};
// The result columns, the same in `batch` output and the study files.
use crate::study::record::OUT_COLS;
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

/// The records of a CSV text with their line numbers: RFC 4180 via the `csv` crate (quoted
/// fields, CRLF line ends), a UTF-8 byte-order mark ignored, blank lines and lines starting
/// with `#` skipped, fields trimmed.
fn records(text: &str) -> anyhow::Result<Vec<(u64, Vec<String>)>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let mut out = Vec::new();
    for r in rdr.records() {
        let r = r.map_err(|e| {
            let line = e.position().map(|p| format!("line {}: ", p.line())).unwrap_or_default();
            usage(format!("{line}malformed CSV: {e}"))
        })?;
        if r.iter().all(|f| f.is_empty()) {
            continue;
        }
        let line = r.position().map(|p| p.line()).unwrap_or(0);
        out.push((line, r.iter().map(|f| f.to_string()).collect()));
    }
    Ok(out)
}

/// Parses the CSV into candidates; errors name the line and the column.
pub fn parse_candidates(text: &str, base: &Arc<Params>) -> anyhow::Result<ParsedInput> {
    let recs = records(text)?;
    let mut lines = recs.into_iter();
    let (hline, cols) =
        lines.next().ok_or_else(|| usage("input CSV is empty: it needs a header scenario,cx,cy,cz,speed,seed"))?;
    parse_rows(hline, cols, lines, base)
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
    let idx = |name: &str| cols.iter().position(|c| c == name);
    let extra: Vec<(usize, String)> = cols
        .iter()
        .enumerate()
        .filter(|(_, c)| !REQUIRED.contains(&c.as_str()) && c.as_str() != "realisation")
        .map(|(i, c)| (i, c.clone()))
        .collect();
    let mut cache: HashMap<Vec<(String, String)>, Arc<Params>> = HashMap::new();
    let mut rows = Vec::new();
    let mut cands: Vec<Candidate> = Vec::new();
    for (ln, fields) in lines {
        if fields.len() != cols.len() {
            return Err(usage(format!("line {ln}: {} fields, the header has {}", fields.len(), cols.len())));
        }
        let get = |name: &str| &fields[idx(name).unwrap()];
        let num = |name: &str| -> anyhow::Result<f64> {
            let t = get(name);
            t.parse::<f64>().map_err(|_| usage(format!("line {ln}, column `{name}`: `{t}` is not a number")))
        };
        let overrides: Vec<(String, String)> = extra.iter().map(|(i, c)| (c.clone(), fields[*i].clone())).collect();
        let params = match cache.get(&overrides) {
            Some(p) => p.clone(),
            None => {
                let p = Arc::new(base.with_overrides(&overrides).map_err(|e| usage(format!("line {ln}: {e}")))?);
                cache.insert(overrides.clone(), p.clone());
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
        if let Some(first) = cands.first() {
            if let Some((field, x, y)) = crate::batch::build::lockstep_mismatch(&first.params, &c.params) {
                return Err(usage(format!(
                    "line {ln}: `{field}` = {y}, but the first row has {x}: the rows of one batch run in lockstep and must share it"
                )));
            }
        }
        rows.push(fields);
        cands.push(c);
    }
    if cands.is_empty() {
        return Err(usage("input CSV has a header but no candidate rows"));
    }
    Ok((cols, rows, cands))
}

pub fn run(a: BatchArgs) -> anyhow::Result<()> {
    let base = Arc::new(a.run.params()?);
    let mut evaluator = a.exec.evaluator(Backend::Simd)?;
    let backend = evaluator.backend();
    let text = crate::io::read_to_string_capped(&a.input, crate::io::BATCH_BYTES_MAX)
        .map_err(|e| usage(format!("--input: cannot read {}: {e}", a.input.display())))?;
    let (cols, rows, cands) = parse_candidates(&text, &base)?;
    if let Some(p) = &a.output {
        crate::io::check_writable(p, "--output")?;
    }
    let bar = super::progress::bar(cands.iter().map(|c| c.steps()).sum(), "steps");
    let tick = |p: Progress| bar.set_position(p.steps_done);
    let start = std::time::Instant::now();
    let outs = evaluator.evaluate(&cands, Some(&tick))?;
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let text = if a.json { results_json(&cols, &rows, &outs, backend, wall) } else { results_csv(&cols, &rows, &outs) };
    match &a.output {
        Some(p) => write_atomic(p, text.as_bytes())?,
        None => crate::io::print_stdout(&text)?,
    }
    let failed = outs.iter().filter(|o| !o.status.is_ok()).count();
    crate::errln!("{} candidates, {} failed, {:.2} s on backend {}", outs.len(), failed, wall, backend.name());
    Ok(())
}

pub fn results_csv(cols: &[String], rows: &[Vec<String>], outs: &[Outcome]) -> String {
    let mut w = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(Vec::new());
    let header: Vec<&str> = cols.iter().map(|c| c.as_str()).chain(OUT_COLS).collect();
    w.write_record(&header).expect("in-memory CSV");
    for (r, o) in rows.iter().zip(outs) {
        let res = [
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
        ];
        w.write_record(r.iter().map(|f| f.as_str()).chain(res.iter().map(|f| f.as_str()))).expect("in-memory CSV");
    }
    String::from_utf8(w.into_inner().expect("in-memory CSV")).expect("UTF-8 in, UTF-8 out")
}

pub fn results_json(cols: &[String], rows: &[Vec<String>], outs: &[Outcome], backend: Backend, wall: f64) -> String {
    let results: Vec<serde_json::Value> = rows
        .iter()
        .zip(outs)
        .map(|(r, o)| {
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
        })
        .collect();
    serde_json::to_string_pretty(&json!({"results": results, "backend": backend.name(), "wall_time_s": wall})).unwrap()
        + "\n"
}
