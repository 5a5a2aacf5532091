//! `bogieopt map`: a full-factorial map of the dampers, speeds, irregularity and more
//! (paper Figure 2 by default). The logic is in `study::map`.

use super::run_options::ExecOptions;
use super::study_io::{cli_err, evaluator, map_charts, MapRunOptions, Sink, StudyOptions};
use super::usage;
use crate::batch::Backend;
use crate::study::{self, axis, MapSpec, MapStudy, Row, RowWriter, Shard};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct MapArgs {
    /// Longitudinal dampers Cx per axle box, N s/m: a comma list (1e4,1e5) or a range
    /// lin:LO:HI:N / log:LO:HI:N (default 1e5).
    #[arg(long, value_name = "LIST|RANGE", allow_hyphen_values = true)]
    pub cx: Option<String>,
    /// Lateral dampers Cy, N s/m, list or range (default: the paper's d1..d4 = 0,1e3,1e4,1e5).
    #[arg(long, value_name = "LIST|RANGE", allow_hyphen_values = true)]
    pub cy: Option<String>,
    /// Vertical dampers Cz, N s/m, list or range (default 1e5).
    #[arg(long, value_name = "LIST|RANGE", allow_hyphen_values = true)]
    pub cz: Option<String>,
    /// Speeds, m/s, comma list (default 20,30,40,50,60).
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub speed: Option<String>,
    /// Vertical irregularity levels, comma list of ideal|low|high|paper|A (rad m)
    /// (default ideal,low,high).
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub irregularity: Option<String>,
    /// Lateral alignment amplitudes A_y, m, comma list (default 0: none).
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub lateral_amplitude: Option<String>,
    /// Scenarios (paper Table 3), comma list (default P1).
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub scenario: Option<String>,
    /// Track seeds, comma list (default: the parameter file's track.seed).
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub seed: Option<String>,
    /// Write the rows here (atomically): JSON if the name ends in .json, CSV otherwise.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Print JSON rows ({"study": ..., "results": [...]}) instead of CSV on standard output.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub study: StudyOptions,
    #[command(flatten)]
    pub exec: ExecOptions,
    #[command(flatten)]
    pub run: MapRunOptions,
}

/// The map's factors: Figure 2's, overridden by each flag given.
pub fn spec_of(a: &MapArgs, base: &crate::params::Params) -> anyhow::Result<MapSpec> {
    let mut s = MapSpec::figure2(base);
    if let Some(t) = &a.cx {
        s.cx = axis::parse_values("cx", t).map_err(usage)?;
    }
    if let Some(t) = &a.cy {
        s.cy = axis::parse_values("cy", t).map_err(usage)?;
    }
    if let Some(t) = &a.cz {
        s.cz = axis::parse_values("cz", t).map_err(usage)?;
    }
    if let Some(t) = &a.speed {
        s.speed = axis::parse_values("speed", t).map_err(usage)?;
    }
    if let Some(t) = &a.lateral_amplitude {
        s.lateral_amplitude = axis::parse_values("lateral-amplitude", t).map_err(usage)?;
    }
    if let Some(t) = &a.irregularity {
        s.irregularity = axis::parse_words("irregularity", t).map_err(usage)?;
    }
    if let Some(t) = &a.scenario {
        s.scenario = axis::parse_words("scenario", t).map_err(usage)?;
    }
    if let Some(t) = &a.seed {
        s.seed = axis::parse_seeds("seed", t).map_err(usage)?;
    }
    Ok(s)
}

pub fn run(a: MapArgs) -> anyhow::Result<()> {
    let base = a.run.params()?;
    let backend = a.exec.backend(Backend::Simd)?;
    let map = MapStudy::new(spec_of(&a, &base)?, &base, &backend.label(a.exec.gpu().precision)).map_err(cli_err)?;
    let shard = a.study.shard.unwrap_or(Shard::ALL);
    let header = map.header(shard);
    let n = shard.len_of(map.total());
    let keep = a.study.plots.is_some();
    if keep && shard != Shard::ALL {
        return Err(usage(
            "--plots needs the whole map: draw the charts with `bogieopt merge --plots DIR` after the shards",
        ));
    }
    if let Some(dir) = &a.study.plots {
        super::study_io::check_kept(
            n,
            "--plots",
            "every row, for the charts",
            "leave out --plots (the rows still stream to the output) or map fewer points (--shard parts draw no charts)",
        )?;
        crate::io::check_folder(dir, "--plots")?;
    }
    let (format, sink) = Sink::open(a.output.as_deref(), a.json)?;
    let mut w = RowWriter::new(sink, format, &header)?;
    let mut rows: Vec<Row> = Vec::new();
    let mut best: Option<Row> = None;
    let start = std::time::Instant::now();
    let (bar, mut eval) = evaluator(&a.exec, backend, n)?;
    map.run(shard, a.study.block, &mut eval, |_j, r| {
        w.push(&r).map_err(|e| study::StudyError::Io(e.to_string()))?;
        if r.is_ok() && best.as_ref().is_none_or(|b| r.wear < b.wear) {
            best = Some(r.clone());
        }
        if keep {
            rows.push(r);
        }
        Ok(())
    })
    .map_err(cli_err)?;
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    w.finish(None)?.commit()?;
    crate::errln!(
        "{n} points (shard {shard} of a {}-point map), {wall:.2} s on backend {}",
        map.total(),
        backend.name()
    );
    if let Some(b) = best {
        crate::errln!(
            "lowest Γw = {} N at {}",
            b.wear,
            describe(&header.columns, &b.input().map(str::to_string).collect::<Vec<_>>())
        );
    }
    if let Some(dir) = &a.study.plots {
        map_charts(dir, &map.spec, &rows)?;
    }
    Ok(())
}

pub fn describe(cols: &[String], vals: &[String]) -> String {
    cols.iter().zip(vals).map(|(c, v)| format!("{c}={v}")).collect::<Vec<_>>().join(" ")
}
