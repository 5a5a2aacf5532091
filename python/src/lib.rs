//! `bogieopt._native`: the Rust side of the Python package. Thin: every function hands its
//! arguments to the library as the command line would (the same parsers, validation and
//! messages), runs the work with the GIL released on a worker thread, and returns NumPy
//! arrays or strings. The Python layer (`bogieopt/__init__.py`) turns user inputs into
//! these calls and files into arrays.
//!
//! While the work runs, the calling thread polls every 50 ms: it reports progress to the
//! Python callback and checks for Ctrl-C (`KeyboardInterrupt`), which stops the
//! evaluation before its next block (`bogieopt::batch::request_cancel`).

use bogieopt::batch::{Backend, Progress};
use bogieopt::cli::batch_cmd::parse_rows;
use bogieopt::cli::run_options::{ExecOptions, RunOptions};
use bogieopt::sim::Outcome;
use bogieopt::study::record::{bogie_values, BOGIE_COLS};
use clap::Parser;
use numpy::PyArray1;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

/// The options of `evaluate`: exactly the `batch` command's (`--length`, `--backend`, …).
#[derive(Parser, Debug)]
#[command(name = "evaluate", no_binary_name = true)]
struct EvalArgs {
    #[command(flatten)]
    exec: ExecOptions,
    #[command(flatten)]
    run: RunOptions,
}

/// An error of bogieopt: `ValueError` for bad input (exit status 2 on the command line),
/// `RuntimeError` otherwise, with the command line's message.
fn py_err(code: i32, message: String) -> PyErr {
    let m = message.strip_prefix("error: ").unwrap_or(&message).to_string();
    if code == 2 {
        PyValueError::new_err(m)
    } else {
        PyRuntimeError::new_err(m)
    }
}

fn anyhow_err(e: anyhow::Error) -> PyErr {
    if matches!(e.downcast_ref::<bogieopt::sim::SimError>(), Some(bogieopt::sim::SimError::Cancelled)) {
        return PyKeyboardInterrupt::new_err("interrupted");
    }
    // The command line's classification: bad input is ValueError (exit status 2).
    py_err(bogieopt::cli::exit_code(&e), format!("{e:#}"))
}

/// Runs `work` on a worker thread with the GIL released; meanwhile polls Ctrl-C and calls
/// `progress(done, total)` with the counters `work` updates. On Ctrl-C the evaluation is
/// asked to stop and `KeyboardInterrupt` is raised once the worker has returned.
fn run_detached<T: Send>(
    py: Python<'_>,
    counters: &(AtomicU64, AtomicU64),
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    let finished = AtomicBool::new(false);
    let progress = progress.map(|p| p.clone().unbind());
    bogieopt::batch::clear_cancel();
    let mut interrupted: Option<PyErr> = None;
    let out = py.detach(|| {
        std::thread::scope(|s| {
            let h = s.spawn(|| {
                let r = work();
                finished.store(true, Ordering::SeqCst);
                r
            });
            let mut last = u64::MAX;
            while !finished.load(Ordering::SeqCst) {
                std::thread::sleep(std::time::Duration::from_millis(50));
                if interrupted.is_some() {
                    continue;
                }
                Python::attach(|py| {
                    if let Err(e) = py.check_signals() {
                        bogieopt::batch::request_cancel();
                        interrupted = Some(e);
                        return;
                    }
                    if let Some(p) = &progress {
                        let (d, t) = (counters.0.load(Ordering::Relaxed), counters.1.load(Ordering::Relaxed));
                        if d != last && t > 0 {
                            last = d;
                            if let Err(e) = p.call1(py, (d, t)) {
                                bogieopt::batch::request_cancel();
                                interrupted = Some(e);
                            }
                        }
                    }
                });
            }
            h.join().expect("the worker thread does not panic")
        })
    });
    bogieopt::batch::clear_cancel();
    if let Some(e) = interrupted {
        return Err(e);
    }
    // The last count, so that a bar ends at its total.
    if let Some(p) = &progress {
        let (d, t) = (counters.0.load(Ordering::Relaxed), counters.1.load(Ordering::Relaxed));
        if t > 0 {
            p.call1(py, (d, t))?;
        }
    }
    Ok(out)
}

/// Runs the bogieopt command line `argv` (without the program name) in this process:
/// returns (exit status, standard output, error message). The GIL is released.
#[pyfunction]
#[pyo3(signature = (argv, progress=None))]
fn run_cli(py: Python<'_>, argv: Vec<String>, progress: Option<&Bound<'_, PyAny>>) -> PyResult<(i32, String, String)> {
    let counters = (AtomicU64::new(0), AtomicU64::new(0));
    let (r, out) = run_detached(py, &counters, progress, || {
        let args = std::iter::once("bogieopt".to_string()).chain(argv);
        // A panic in a command must not cross into Python.
        bogieopt::io::capture_stdout(|| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| bogieopt::cli::run_args(args)))
        })
    })?;
    match r {
        Ok(Ok(())) => Ok((0, out, String::new())),
        Ok(Err(e)) => {
            if e.message == "error: interrupted" {
                return Err(PyKeyboardInterrupt::new_err("interrupted"));
            }
            Ok((e.code, out, e.message))
        }
        Err(_) => Err(PyRuntimeError::new_err("bogieopt panicked (a bug: please report it with the inputs)")),
    }
}

fn f64_array<'py>(py: Python<'py>, outs: &[Outcome], f: impl Fn(&Outcome) -> f64) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, outs.iter().map(f).collect())
}

/// Evaluates candidates given as a table: `header` names the columns (those of `batch`'s
/// CSV: scenario, cx, cy, cz, speed, seed, optional realisation and dotted parameters),
/// `rows` the fields as text. `options` are `batch`'s flags (`--length`, `--backend`, …).
/// Returns a dict of the output columns as NumPy arrays (`status` as a list of str), in
/// input order. `block` bounds the candidates per streamed block (Ctrl-C stops between blocks).
#[pyfunction]
#[pyo3(signature = (header, rows, options, block=None, progress=None))]
fn evaluate<'py>(
    py: Python<'py>,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
    options: Vec<String>,
    block: Option<usize>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let args = EvalArgs::try_parse_from(&options).map_err(|e| py_err(2, e.render().to_string().trim().to_string()))?;
    let base = Arc::new(args.run.params().map_err(anyhow_err)?);
    // The header is line 1, each row its line after it (as in a CSV of the same table).
    let lines = rows.into_iter().enumerate().map(|(i, r)| (i as u64 + 2, r));
    let (_, _, cands) = parse_rows(1, header, lines, &base).map_err(anyhow_err)?;
    let mut evaluator = args.exec.evaluator(Backend::Simd).map_err(anyhow_err)?;
    if let Some(b) = block {
        evaluator.block_candidates = b.max(1);
    }
    let total: u64 = cands.iter().map(|c| c.steps()).sum();
    let counters = (AtomicU64::new(0), AtomicU64::new(total));
    let outs = run_detached(py, &counters, progress, || {
        let tick = |p: Progress| counters.0.store(p.steps_done, Ordering::Relaxed);
        evaluator.evaluate(&cands, Some(&tick))
    })?
    .map_err(|e| anyhow_err(e.into()))?;
    let d = PyDict::new(py);
    d.set_item("wear", f64_array(py, &outs, |o| o.wear))?;
    d.set_item("comfort", f64_array(py, &outs, |o| o.comfort))?;
    d.set_item("safety", f64_array(py, &outs, |o| o.safety))?;
    d.set_item("safety_limit", f64_array(py, &outs, |o| o.safety_limit))?;
    d.set_item("status", outs.iter().map(|o| o.status.label()).collect::<Vec<_>>())?;
    d.set_item("ok", PyArray1::from_vec(py, outs.iter().map(|o| o.status.is_ok()).collect::<Vec<bool>>()))?;
    d.set_item("max_lateral_displacement", f64_array(py, &outs, |o| o.max_lateral_displacement))?;
    d.set_item("flange_contact_fraction", f64_array(py, &outs, |o| o.flange_contact_fraction))?;
    d.set_item("peak_flange_force", f64_array(py, &outs, |o| o.peak_flange_force))?;
    d.set_item("instability_rms", f64_array(py, &outs, |o| o.instability_rms))?;
    d.set_item("instability_limit", f64_array(py, &outs, |o| 0.5 * o.safety_limit))?;
    d.set_item("max_y_over_q", f64_array(py, &outs, |o| o.max_y_over_q))?;
    d.set_item("nadal_limit", f64_array(py, &outs, |o| o.nadal_limit.unwrap_or(f64::NAN)))?;
    d.set_item("wear_flange", f64_array(py, &outs, |o| o.wear_flange))?;
    // The bogie's per-body numbers (`batch`'s extra columns), by their Python names.
    if outs.iter().any(|o| o.bogie.is_some()) {
        let values: Vec<[f64; 12]> = outs.iter().map(bogie_values).collect();
        for (k, (name, _)) in BOGIE_COLS.iter().enumerate() {
            d.set_item(*name, PyArray1::from_vec(py, values.iter().map(|v| v[k]).collect::<Vec<f64>>()))?;
        }
    }
    d.set_item("backend", evaluator.describe())?;
    Ok(d)
}

/// The embedded parameter file (TOML text).
#[pyfunction]
fn defaults_toml() -> &'static str {
    bogieopt::params::DEFAULTS_TOML
}

/// The version of the bogieopt library this package was built from.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run_cli, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(defaults_toml, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    Ok(())
}
