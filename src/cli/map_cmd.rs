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
    /// A second design CX,CY,CZ (N s/m) run at every scenario, track, seed and speed of the
    /// map: each point's Γw minus that design's on the same track, paired over the seeds
    /// (mean, sd, se, 95 % CI, how many seeds the compared design wore less on, a paired
    /// t-test) per point without its seed. A summary on standard error, the table in
    /// --compare-output, the chart of the mean difference in --plots (compare.png). Its
    /// rows are not written. Needs the whole map (no --shard).
    #[arg(long, value_name = "CX,CY,CZ", value_parser = super::args::parse_damping, allow_hyphen_values = true)]
    pub compare: Option<[f64; 3]>,
    /// Write the --compare table here (atomically): JSON if the name ends in .json, CSV
    /// otherwise.
    #[arg(long, value_name = "FILE", requires = "compare")]
    pub compare_output: Option<PathBuf>,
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
    // The compared design: checked (and the whole-map rule) before any output is touched.
    let compared = match a.compare {
        Some(b) if shard != Shard::ALL => {
            return Err(usage(format!(
                "--compare {},{},{}: the paired comparison needs the whole map (no --shard)",
                b[0], b[1], b[2]
            )))
        }
        Some(b) => {
            super::study_io::check_kept(
                n,
                "--compare",
                "Γw of every point, for the pairs",
                "map fewer points, or compare designs with montecarlo --compare",
            )?;
            Some((b, map.compared(b, &base).map_err(cli_err)?))
        }
        None => None,
    };
    if let Some(p) = &a.compare_output {
        let c = crate::io::check_writable(p, "--compare-output")?;
        if let Some(o) = &a.output {
            let out = crate::io::destination(o).map_err(|e| usage(format!("--output: {e:#}")))?;
            if crate::io::same_destination(&out, &c) {
                return Err(usage(format!(
                    "--compare-output {} is the file of --output: give the comparison table a file of its own",
                    p.display()
                )));
            }
        }
    }
    let (format, sink) = Sink::open(a.output.as_deref(), a.json)?;
    let mut w = RowWriter::new(sink, format, &header)?;
    let mut rows: Vec<Row> = Vec::new();
    let mut best: Option<Row> = None;
    let start = std::time::Instant::now();
    let extra = compared.as_ref().map_or(0, |(_, c)| c.total());
    let (bar, mut eval) = evaluator(&a.exec, backend, n + extra)?;
    let mut wear: Vec<f64> = Vec::new();
    map.run(shard, a.study.block, &mut eval, |_j, r| {
        w.push(&r).map_err(|e| study::StudyError::Io(e.to_string()))?;
        if compared.is_some() {
            wear.push(if r.is_ok() { r.wear } else { f64::NAN });
        }
        if r.is_ok() && best.as_ref().is_none_or(|b| r.wear < b.wear) {
            best = Some(r.clone());
        }
        if keep {
            rows.push(r);
        }
        Ok(())
    })
    .map_err(cli_err)?;
    let comparison = match &compared {
        Some((b, other)) => {
            let mut reference = Vec::with_capacity(other.total() as usize);
            other
                .run(Shard::ALL, a.study.block, &mut eval, |_j, r| {
                    reference.push(if r.is_ok() { r.wear } else { f64::NAN });
                    Ok(())
                })
                .map_err(cli_err)?;
            Some(study::map::compare(&map.spec, &wear, &reference, *b))
        }
        None => None,
    };
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    w.finish(None)?.commit()?;
    if let (Some(c), Some(p)) = (&comparison, &a.compare_output) {
        let text = match study::Format::of_path(p) {
            study::Format::Json => serde_json::to_string_pretty(&c.json())? + "\n",
            study::Format::Csv => c.csv(),
        };
        crate::io::write_atomic(p, text.as_bytes())?;
    }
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
    if let Some(c) = &comparison {
        crate::errln!("{}", compare_summary(c));
    }
    if let Some(dir) = &a.study.plots {
        map_charts(dir, &map.spec, &rows)?;
        if let Some(c) = &comparison {
            super::study_io::map_compare_chart(dir, c)?;
        }
    }
    Ok(())
}

/// The comparison in a few lines: where the compared design wears less, how surely.
fn compare_summary(c: &study::map::MapComparison) -> String {
    let b = c.design;
    let groups = c.paired.len();
    let lower = c.paired.iter().filter(|p| p.mean > 0.0).count();
    let surely = c.paired.iter().filter(|p| p.ci95[0] > 0.0).count();
    let surely_not = c.paired.iter().filter(|p| p.ci95[1] < 0.0).count();
    let mut s = format!(
        "against {:e},{:e},{:e} N s/m on the same tracks ({} seed(s) per point): the compared design wears less in the mean at {lower} of {groups} points",
        b[0], b[1], b[2], c.seeds
    );
    if c.seeds >= 2 {
        s.push_str(&format!(
            "; the 95 % CI of Γw(point) − Γw(compared) lies above zero at {surely} and below zero at {surely_not}"
        ));
    }
    let best =
        c.paired.iter().enumerate().filter(|(_, p)| p.mean.is_finite()).min_by(|x, y| x.1.mean.total_cmp(&y.1.mean));
    if let Some((g, p)) = best {
        s.push_str(&format!(
            "\n  largest gain over the compared design: {:.6} N at {}",
            -p.mean,
            describe(&study::map::GROUP_COLUMNS.iter().map(|c| c.to_string()).collect::<Vec<_>>(), &c.input(g as u64))
        ));
    }
    s
}

pub fn describe(cols: &[String], vals: &[String]) -> String {
    cols.iter().zip(vals).map(|(c, v)| format!("{c}={v}")).collect::<Vec<_>>().join(" ")
}
