//! Shared pieces of the study commands (`map`, `montecarlo`, `merge`): the run options
//! they share with `batch`, a streaming atomic file, the evaluator with its progress bar,
//! and the chart files.

use super::run_options::ExecOptions;
use super::run_options::RunOptions;
use super::usage;
use crate::batch::Backend;
use crate::sim::{Candidate, Outcome, SimError};
use crate::study::{self, StudyError};
use clap::Args;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The `batch` run options except the two that a map takes as factors (`--irregularity`,
/// `--lateral-amplitude`); they mean what they mean for `batch`.
#[derive(Args, Debug, Clone, Default)]
pub struct MapRunOptions {
    /// Parameter file (TOML) overriding the embedded defaults; see `bogieopt defaults`.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Vertical profiles of the two rails: independent or alike.
    #[arg(long, value_name = "independent|alike")]
    pub rails: Option<String>,
    /// Contact geometry: paper (constant r0, δ0), conicity (r_i = r0 + σλ(y − y_r)) or
    /// profile (S1002 on UIC60 1:40 contact tables, tread and flange contact).
    #[arg(long, value_name = "paper|conicity|profile")]
    pub geometry: Option<String>,
    /// RK4 time step, s.
    #[arg(long, value_name = "S", value_parser = super::args::parse_positive)]
    pub dt: Option<f64>,
    /// Vehicle model: wheelset (the paper's: one wheelset on a frame held on the track) or
    /// bogie (two wheelsets in a free frame on a secondary suspension, `[bogie]`; CPU
    /// backends).
    #[arg(long, value_name = "wheelset|bogie")]
    pub model: Option<String>,
    /// FASTSIM grid NXxNY (elements per strip x strips).
    #[arg(long, value_name = "NXxNY", value_parser = super::args::parse_grid)]
    pub grid: Option<(usize, usize)>,
    /// FASTSIM traction bound: parabolic or elliptic.
    #[arg(long, value_name = "parabolic|elliptic")]
    pub bound: Option<String>,
    /// Evaluated track length L_s after the run-in, m.
    #[arg(long, value_name = "M", value_parser = super::args::parse_positive)]
    pub length: Option<f64>,
    /// Run-in length excluded from the objectives, m.
    #[arg(long, value_name = "M", value_parser = super::args::parse_non_negative)]
    pub run_in: Option<f64>,
}

impl MapRunOptions {
    pub fn params(&self) -> anyhow::Result<crate::params::Params> {
        RunOptions {
            config: self.config.clone(),
            irregularity: None,
            lateral_amplitude: None,
            rails: self.rails.clone(),
            geometry: self.geometry.clone(),
            model: self.model.clone(),
            dt: self.dt,
            grid: self.grid,
            bound: self.bound.clone(),
            length: self.length,
            run_in: self.run_in,
        }
        .params()
    }
}

/// Sharding, blocking and outputs, shared by `map` and `montecarlo`.
#[derive(Args, Debug, Clone)]
pub struct StudyOptions {
    /// Evaluate only shard I of N (I = 1..N): the points j with j mod N = I − 1.
    /// Join the shards' --output files with `bogieopt merge`.
    #[arg(long, value_name = "I/N", allow_hyphen_values = true)]
    pub shard: Option<study::Shard>,
    /// Candidates per evaluator call (changes speed and memory only, never the numbers).
    #[arg(long, value_name = "N", default_value_t = study::DEFAULT_BLOCK, value_parser = parse_block)]
    pub block: usize,
    /// Write the charts (PNG and SVG) into this folder.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
}

fn parse_block(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if (1..=1 << 24).contains(&n) => Ok(n),
        _ => Err(format!("{s} is not allowed: block is a whole number 1..=16777216")),
    }
}

/// A study error as the CLI reports it (user errors exit with status 2).
pub fn cli_err(e: StudyError) -> anyhow::Error {
    if e.is_usage() {
        usage(e.to_string())
    } else {
        anyhow::Error::new(e)
    }
}

/// The most points a command keeps in memory for its charts or statistics: a map with
/// `--plots` keeps every row (about 200 B), a Monte Carlo shard every realisation's
/// Γw, Γc, Γs (32 B). Larger studies split into `--shard`s (and the charts of a map are
/// drawn by `merge --plots`, which reads the rows back).
pub const MAX_KEPT_POINTS: u64 = 10_000_000;

/// Refuses a study whose `points` (of a shard) would be kept in memory beyond
/// [`MAX_KEPT_POINTS`], naming `flag`, what is kept and the way out.
pub fn check_kept(points: u64, flag: &str, why: &str, remedy: &str) -> anyhow::Result<()> {
    if points > MAX_KEPT_POINTS {
        return Err(usage(format!(
            "{flag}: {points} points would be kept in memory ({why}); at most {MAX_KEPT_POINTS:e} per run: {remedy}"
        )));
    }
    Ok(())
}

/// Where a study's rows go: an atomic file (format from its name) or standard output
/// (JSON with `--json`, CSV otherwise). A reader that closes standard output early (`|
/// head`) ends the output quietly, as every command's standard output does
/// (`io::print_stdout`): the rest is discarded and the command exits 0.
pub enum Sink {
    File(crate::io::OutputFile),
    Stdout(QuietStdout),
}

/// Buffered standard output that drops everything after the reader has gone.
pub struct QuietStdout {
    out: BufWriter<std::io::Stdout>,
    closed: bool,
}

impl QuietStdout {
    fn new() -> QuietStdout {
        QuietStdout { out: BufWriter::new(std::io::stdout()), closed: false }
    }
    fn quiet<T>(&mut self, r: std::io::Result<T>, ok: T) -> std::io::Result<T> {
        match r {
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
                self.closed = true;
                Ok(ok)
            }
            // Any other failure (a full disk behind a redirect) names where it happened.
            Err(e) => Err(std::io::Error::new(e.kind(), format!("cannot write standard output: {e}"))),
            r => r,
        }
    }
}

impl Write for QuietStdout {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.closed {
            return Ok(buf.len());
        }
        let r = self.out.write(buf);
        self.quiet(r, buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        if self.closed {
            return Ok(());
        }
        let r = self.out.flush();
        self.quiet(r, ())
    }
}

impl Sink {
    pub fn open(path: Option<&Path>, json: bool) -> anyhow::Result<(study::Format, Sink)> {
        Ok(match path {
            Some(p) => {
                // The same checks as every other command's output (a folder, a read-only
                // file, a missing folder: exit 2 naming --output), before any row.
                crate::io::check_writable(p, "--output")?;
                (study::Format::of_path(p), Sink::File(crate::io::OutputFile::create(p)?))
            }
            None => (if json { study::Format::Json } else { study::Format::Csv }, Sink::Stdout(QuietStdout::new())),
        })
    }
    /// Renames the file into place (or flushes standard output).
    pub fn commit(self) -> anyhow::Result<()> {
        match self {
            Sink::File(f) => f.commit(),
            Sink::Stdout(mut s) => Ok(s.flush()?),
        }
    }
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Sink::File(f) => f.write(buf),
            Sink::Stdout(s) => s.write(buf),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Sink::File(f) => f.flush(),
            Sink::Stdout(s) => s.flush(),
        }
    }
}

/// The evaluator of a study command: the command's one long-lived [`Evaluator`] (thread
/// pool, track cache) on the chosen backend and threads, with a progress bar over `points`
/// (position, rate and ETA on standard error; advanced within a block by its steps).
#[allow(clippy::type_complexity)] // an impl-Trait closure cannot be named by a type alias
pub fn evaluator(
    exec: &ExecOptions,
    backend: Backend,
    points: u64,
) -> anyhow::Result<(indicatif::ProgressBar, impl FnMut(&[Candidate]) -> Result<Vec<Outcome>, SimError>)> {
    let bar = super::progress::bar(points, "points");
    let b = bar.clone();
    let mut ev = crate::batch::Evaluator::with_gpu(backend, exec.threads, exec.gpu())?;
    let mut done = 0u64;
    let eval = move |c: &[Candidate]| {
        let n = c.len() as f64;
        let base = done;
        let tick = |p: crate::batch::Progress| {
            b.set_position(base + (p.steps_done as f64 / p.steps_total.max(1) as f64 * n) as u64)
        };
        let r = ev.evaluate(c, Some(&tick));
        done += c.len() as u64;
        b.set_position(done);
        r
    };
    Ok((bar, eval))
}

/// Writes `name`.png and `name`.svg into `dir`.
pub fn write_chart(dir: &Path, name: &str, chart: anyhow::Result<(Vec<u8>, String)>) -> anyhow::Result<()> {
    let (png, svg) = chart?;
    std::fs::create_dir_all(dir).map_err(|e| usage(format!("cannot create {}: {e}", dir.display())))?;
    crate::io::write_atomic(&dir.join(format!("{name}.png")), &png)?;
    crate::io::write_atomic(&dir.join(format!("{name}.svg")), svg.as_bytes())?;
    crate::errln!("wrote {}", dir.join(format!("{name}.png|svg")).display());
    Ok(())
}

/// Charts of a whole map: Figure 2 style when its factors allow, a heat map when exactly
/// two factors vary.
pub fn map_charts(dir: &Path, spec: &study::MapSpec, rows: &[study::Row]) -> anyhow::Result<()> {
    use crate::report::study_plots as sp;
    let mut any = false;
    if let Some(f) = study::map::figure2(spec, rows) {
        let title = format!("Wear Γw against the damper set ({}), one line per speed", spec.scenario.join(","));
        write_chart(dir, "figure2", sp::figure2(&f, &title))?;
        any = true;
    }
    if let Some(h) = study::map::heatmap(spec, rows) {
        let title = format!("Wear Γw (N) over {} and {}", h.y_name, h.x_name);
        write_chart(dir, "heatmap", sp::heatmap(&h, &title))?;
        any = true;
    }
    if !any {
        crate::errln!("no chart for this map: Figure 2 needs speeds, irregularity levels and at most one damper varying; a heat map needs exactly two factors varying");
    }
    Ok(())
}

/// The chart of `map --compare`: the mean paired difference Γw(point) − Γw(compared) per
/// point (over its seeds), as a Figure 2 or a heat map where the map's shape allows one
/// (`compare.png` / `compare.svg`).
pub fn map_compare_chart(dir: &Path, c: &study::map::MapComparison) -> anyhow::Result<()> {
    use crate::report::study_plots as sp;
    let means = c.means();
    let b = c.design;
    let against = format!("({:e}, {:e}, {:e})", b[0], b[1], b[2]);
    if let Some(f) = study::map::figure2_of(&c.groups, &means, "mean Γw(point) − Γw(compared) (N)") {
        let title = format!("Γw difference against {against}, mean over {} seed(s)", c.seeds);
        return write_chart(dir, "compare", sp::figure2(&f, &title));
    }
    if let Some(h) = study::map::heatmap_of(&c.groups, &means, "ΔΓw") {
        let title = format!("mean Γw difference (N) against {against} over {} and {}", h.y_name, h.x_name);
        return write_chart(dir, "compare", sp::heatmap(&h, &title));
    }
    crate::errln!("no chart of --compare for this map: it needs the shape of Figure 2 or exactly two factors varying besides the seed");
    Ok(())
}

/// Charts of a Monte Carlo: histograms of Γw, Γc, Γs and the convergence of mean Γw.
pub fn montecarlo_charts(dir: &Path, v: &study::montecarlo::Values) -> anyhow::Result<()> {
    use crate::report::study_plots as sp;
    let s = v.summary();
    let marks = |d: &study::stats::Distribution| {
        vec![("mean".to_string(), d.mean), ("p5".to_string(), d.p5), ("p95".to_string(), d.p95)]
    };
    let mut safety_marks = marks(&s.safety);
    safety_marks.push(("Prud'homme limit".into(), s.safety_limit));
    let panels = [
        sp::HistPanel {
            values: &v.wear,
            title: format!("wear Γw, {} realisations", s.wear.n),
            x_desc: "Γw (N)".into(),
            marks: marks(&s.wear),
        },
        sp::HistPanel {
            values: &v.comfort,
            title: "comfort Γc".into(),
            x_desc: "Γc (m/s²)".into(),
            marks: marks(&s.comfort),
        },
        sp::HistPanel { values: &v.safety, title: "safety Γs".into(), x_desc: "Γs (N)".into(), marks: safety_marks },
    ];
    write_chart(dir, "histogram", sp::histograms(&panels))?;
    let c = study::montecarlo::convergence(&v.wear);
    write_chart(dir, "convergence", sp::convergence(&c, "Running mean of Γw over realisations", "mean Γw (N)"))?;
    Ok(())
}

/// The chart of `--compare`: the histogram of the paired Γw differences (the study's
/// design minus the compared one, realisation by realisation, where both ran) with their
/// mean, its 95 % interval and zero marked: `compare.png` / `compare.svg`.
pub fn compare_chart(
    dir: &Path,
    a: &[f64],
    b: &[f64],
    p: &study::stats::Paired,
    compared: [f64; 3],
) -> anyhow::Result<()> {
    use crate::report::study_plots as sp;
    let d = study::stats::differences(a, b);
    let panel = sp::HistPanel {
        values: &d,
        title: format!("paired Γw differences, {} pairs; compared lower on {}", p.n, p.b_lower),
        x_desc: format!("Γw(study) − Γw({:e}, {:e}, {:e}) (N)", compared[0], compared[1], compared[2]),
        marks: vec![
            ("mean".into(), p.mean),
            ("95 % CI low".into(), p.ci95[0]),
            ("95 % CI high".into(), p.ci95[1]),
            ("zero".into(), 0.0),
        ],
    };
    write_chart(dir, "compare", sp::histograms(&[panel]))
}
