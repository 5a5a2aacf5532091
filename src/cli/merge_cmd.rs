//! `bogieopt merge`: joins the shard files of one `map` or `montecarlo` run into what the
//! unsharded run writes. The logic (and its refusals) is in `study::merge`.

use super::montecarlo_cmd::print_summary;
use super::study_io::{cli_err, map_charts, montecarlo_charts, Sink};
use super::usage;
use crate::study::{self, montecarlo::Values, record, RowWriter};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The shard files, as the shards wrote them with --output (CSV or JSON, any order).
    #[arg(value_name = "SHARD_FILE", required = true)]
    pub files: Vec<PathBuf>,
    /// Write the merged rows here (atomically): JSON if the name ends in .json, CSV otherwise.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// JSON on standard output: a map's rows, a Monte Carlo's summary.
    #[arg(long)]
    pub json: bool,
    /// Write the study's charts (PNG and SVG) into this folder.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
}

pub fn run(a: MergeArgs) -> anyhow::Result<()> {
    let start = std::time::Instant::now();
    // Shards are read and parsed in parallel (order kept): 1000 shards of 1000 rows in
    // about a second on two cores (results/benchmarks.md).
    use rayon::prelude::*;
    if let Some(dir) = &a.plots {
        crate::io::check_folder(dir, "--plots")?;
    }
    if let Some(p) = &a.output {
        crate::io::check_writable(p, "--output")?;
    }
    // What merge reads in all is capped, not only each file: the regular files' sizes are
    // summed first; anything else (a fifo, a device) is read one at a time from what is
    // left of the budget.
    let cap = crate::io::STUDY_BYTES_MAX;
    let sizes: Vec<Option<u64>> =
        a.files.iter().map(|p| std::fs::metadata(p).ok().filter(|m| m.is_file()).map(|m| m.len())).collect();
    let known: u64 = sizes.iter().flatten().sum();
    if known > cap {
        return Err(usage(format!(
            "the {} shard files hold {known} bytes, more than merge reads ({cap} bytes, about 10 million rows): merge them in groups, or shard the study less finely",
            a.files.len()
        )));
    }
    let read = |p: &PathBuf, max: u64| -> anyhow::Result<((String, record::StudyFile), u64)> {
        let name = p.display().to_string();
        let text = crate::io::read_to_string_capped(p, max).map_err(|e| usage(format!("cannot read {name}: {e}")))?;
        let f = record::parse_study_file(&name, &text).map_err(cli_err)?;
        Ok(((name, f), text.len() as u64))
    };
    let files = if sizes.iter().all(|s| s.is_some()) {
        a.files.par_iter().map(|p| read(p, cap).map(|r| r.0)).collect::<anyhow::Result<Vec<_>>>()?
    } else {
        let mut left = cap - known;
        let mut out = Vec::with_capacity(a.files.len());
        for (p, size) in a.files.iter().zip(&sizes) {
            let (file, len) = read(p, size.unwrap_or(left))?;
            if size.is_none() {
                left = left.saturating_sub(len);
            }
            out.push(file);
        }
        out
    };
    let shards = files.len();
    let merged = study::merge::merge(files).map_err(cli_err)?;
    let kind = merged.header.kind.clone();
    let mc = kind == "montecarlo";
    let mut values = Values::default();
    if mc {
        merged.rows.iter().for_each(|r| values.push(r));
    }
    // A map's rows go to --output or standard output; a Monte Carlo's to --output only.
    let summary = mc.then(|| values.summary());
    if a.output.is_some() || !mc {
        let (format, sink) = Sink::open(a.output.as_deref(), a.json)?;
        let mut w = RowWriter::new(sink, format, &merged.header)?;
        for r in &merged.rows {
            w.push(r)?;
        }
        w.finish(summary.as_ref().map(|s| s.to_json()).as_ref())?.commit()?;
    }
    if let Some(s) = &summary {
        print_summary(&merged.header, s, None, a.json);
    }
    crate::errln!(
        "merged {shards} shards of a {kind} of {} points in {:.2} s",
        merged.header.total,
        start.elapsed().as_secs_f64()
    );
    if let Some(dir) = &a.plots {
        if mc {
            montecarlo_charts(dir, &values)?;
        } else if let Some(spec) = study::MapSpec::from_header(&merged.header) {
            map_charts(dir, &spec, &merged.rows)?;
        }
    }
    // The command ends here: leave a million rows' memory to the process exit instead of
    // freeing each string (a tenth of the merge's time at 10^6 rows).
    std::mem::forget(merged);
    std::mem::forget(values);
    Ok(())
}
