//! `bogieopt montecarlo`: distributions of Γw, Γc, Γs over track realisations of one
//! design. The logic is in `study::montecarlo`.

use super::args::{parse_damping, parse_positive};
use super::run_options::ExecOptions;
use super::run_options::RunOptions;
use super::study_io::{cli_err, evaluator, montecarlo_charts, Sink, StudyOptions};
use super::usage;
use crate::batch::Backend;
use crate::study::{self, MonteCarloSpec, MonteCarloStudy, RowWriter, Shard};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct MonteCarloArgs {
    /// Operating scenario (paper Table 3): P1 tangent, P2..P5 curves.
    #[arg(long, default_value = "P1")]
    pub scenario: String,
    /// Dampers CX,CY,CZ per axle box, N s/m (default: the paper's d0 1e5,1e3,1e5).
    #[arg(long, value_name = "CX,CY,CZ", value_parser = parse_damping, allow_hyphen_values = true)]
    pub damping: Option<[f64; 3]>,
    /// Forward speed, m/s (default: the scenario's speed).
    #[arg(long, value_name = "M_PER_S", value_parser = parse_positive, allow_hyphen_values = true)]
    pub speed: Option<f64>,
    /// Number of track realisations N (realisation indices 0..N).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub realisations: u64,
    /// Seed of the realisations (default: the parameter file's track.seed). Realisation k is
    /// the `batch` row with this seed and realisation = k.
    #[arg(long, value_name = "SEED", allow_hyphen_values = true)]
    pub seed: Option<u64>,
    /// A second design CX,CY,CZ (N s/m) run on the same realisations: the summary adds the
    /// paired difference of Γw (this design minus that one: mean, sd, se, 95 % CI), the
    /// fraction of realisations where the compared design wears less, and a paired t-test.
    /// Its rows are not written. Needs the whole study (no --shard).
    #[arg(long, value_name = "CX,CY,CZ", value_parser = parse_damping, allow_hyphen_values = true)]
    pub compare: Option<[f64; 3]>,
    /// Write one row per realisation here (atomically, streamed): JSON if the name ends in
    /// .json (with the summary), CSV otherwise.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub study: StudyOptions,
    #[command(flatten)]
    pub exec: ExecOptions,
    #[command(flatten)]
    pub run: RunOptions,
}

pub fn run(a: MonteCarloArgs) -> anyhow::Result<()> {
    let base = a.run.params()?;
    let backend = a.exec.backend(Backend::Simd)?;
    let spec = MonteCarloSpec {
        scenario: a.scenario.clone(),
        dampers: a.damping,
        speed: a.speed,
        seed: a.seed,
        realisations: a.realisations,
    };
    let label = backend.label(a.exec.gpu().precision);
    let mc = MonteCarloStudy::new(&spec, base.clone(), &label).map_err(cli_err)?;
    let shard = a.study.shard.unwrap_or(Shard::ALL);
    // The compared design: checked (and the whole-study rule) before any output is touched.
    let compared = match a.compare {
        Some(d) if shard != Shard::ALL => {
            return Err(usage(format!(
                "--compare {},{},{}: the paired comparison needs the whole study (no --shard)",
                d[0], d[1], d[2]
            )))
        }
        Some(d) => Some((
            d,
            MonteCarloStudy::new(&MonteCarloSpec { dampers: Some(d), ..spec.clone() }, base, &label)
                .map_err(cli_err)?,
        )),
        None => None,
    };
    let header = mc.header(shard);
    let n = shard.len_of(mc.realisations);
    super::study_io::check_kept(
        n,
        "--realisations",
        "Γw, Γc, Γs of every realisation, for the quantiles and --compare",
        "split the study with --shard",
    )?;
    // The chart folder and the whole-study rule are checked before any output is touched.
    if let Some(dir) = &a.study.plots {
        if shard != Shard::ALL {
            return Err(usage("--plots needs the whole study: draw the charts with `bogieopt merge --plots DIR`"));
        }
        crate::io::check_folder(dir, "--plots")?;
    }
    let mut writer = match &a.output {
        Some(p) => {
            let (format, sink) = Sink::open(Some(p), false)?;
            Some(RowWriter::new(sink, format, &header)?)
        }
        None => None,
    };
    let start = std::time::Instant::now();
    let (bar, mut eval) = evaluator(&a.exec, backend, if compared.is_some() { 2 * n } else { n })?;
    let values = mc
        .run(shard, a.study.block, &mut eval, |_k, r| match writer.as_mut() {
            Some(w) => w.push(r).map_err(|e| study::StudyError::Io(e.to_string())),
            None => Ok(()),
        })
        .map_err(cli_err)?;
    let (paired, other_wear) = match &compared {
        Some((d, other)) => {
            let b = other.run(shard, a.study.block, &mut eval, |_k, _r| Ok(())).map_err(cli_err)?;
            (Some((*d, study::stats::paired(&values.wear_all, &b.wear_all))), b.wear_all)
        }
        None => (None, Vec::new()),
    };
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let summary = values.summary();
    let mut summary_json = summary.to_json();
    if let Some((d, p)) = &paired {
        summary_json["compare"] = study::montecarlo::compare_json(*d, p);
    }
    if let Some(w) = writer {
        w.finish(Some(&summary_json))?.commit()?;
    }
    print_summary(&header, &summary, paired.as_ref(), a.json);
    crate::errln!("{n} realisations (shard {shard} of {}), {wall:.2} s on backend {}", mc.realisations, backend.name());
    if let Some(dir) = &a.study.plots {
        montecarlo_charts(dir, &values)?;
        if let Some((d, p)) = &paired {
            super::study_io::compare_chart(dir, &values.wear_all, &other_wear, p, *d)?;
        }
    }
    Ok(())
}

/// The summary on standard output: a table, or JSON with the study header added (and the
/// `--compare` block where one was run).
pub fn print_summary(
    header: &study::Header,
    s: &study::montecarlo::Summary,
    paired: Option<&([f64; 3], study::stats::Paired)>,
    json: bool,
) {
    if json {
        let mut v = s.to_json();
        if let Some((d, p)) = paired {
            v["compare"] = study::montecarlo::compare_json(*d, p);
        }
        v["study"] = serde_json::to_value(header).expect("header serialises");
        crate::outln!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        crate::out!("{}", s.to_text());
        if let Some((d, p)) = paired {
            crate::outln!(
                "  against {:e},{:e},{:e} N s/m on the same {} realisations: Γw difference {:.6} N (sd {:.6}, se {:.6}, 95 % CI [{:.6}, {:.6}]), compared design lower on {} of {}, paired t {:.3}, p = {:.3e}",
                d[0], d[1], d[2], p.n, p.mean, p.std, p.se, p.ci95[0], p.ci95[1], p.b_lower, p.n, p.t, p.p_two_sided
            );
        }
    }
}
