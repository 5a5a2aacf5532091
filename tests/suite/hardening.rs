//! Issue 11: the command line as a hostile or careless user meets it. No input may hang,
//! exhaust memory, destroy a checkpoint or replace a file it should not touch; every user
//! error exits 2 with a message naming the flag or field and the value.
//!
//! Kills at a precise moment use the test hook `BOGIEOPT_TEST_ABORT_AFTER=NAME[#K]`
//! (abort right after the K-th write of NAME; `NAME.tmp`: after its temporary is written,
//! before the rename) and `BOGIEOPT_TEST_FAIL_WRITE=NAME` (the write fails as on a full disk).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The binary under test; `BOGIEOPT_TEST_BIN` runs these tests against another build (how
/// they were checked to fail on the main from before issue 11).
fn bin() -> String {
    std::env::var("BOGIEOPT_TEST_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_bogieopt").to_string())
}

/// `bogieopt` with its test hooks on (`examples/hooked.rs`, which `cargo test` builds beside
/// the binary): the shipped binary ignores `BOGIEOPT_TEST_*`.
fn hooked_bin() -> String {
    let b = Path::new(env!("CARGO_BIN_EXE_bogieopt"));
    let p = b.parent().unwrap().join("examples").join("hooked");
    assert!(p.exists(), "{} is built by `cargo test` (examples/hooked.rs)", p.display());
    p.to_string_lossy().to_string()
}

/// Runs bogieopt with `env`, killing it after `limit`; None if it had to be killed (it hung).
/// With a test hook in `env`, the hooked build runs.
fn run_env(args: &[&str], env: &[(&str, &str)], limit: Duration) -> Option<Output> {
    let hooked = env.iter().any(|(k, _)| k.starts_with("BOGIEOPT_TEST_"));
    let mut cmd = Command::new(if hooked { hooked_bin() } else { bin() });
    cmd.args(args).stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
    cmd.env_remove("BOGIEOPT_TEST_ABORT_AFTER").env_remove("BOGIEOPT_TEST_FAIL_WRITE");
    for (k, v) in env {
        cmd.env(k, v);
    }
    let mut child = cmd.spawn().expect("run bogieopt");
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return Some(child.wait_with_output().unwrap());
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn run(args: &[&str]) -> Output {
    run_env(args, &[], Duration::from_secs(120)).expect("bogieopt ended within 120 s")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bogieopt-harden-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Runs `bogieopt CMD` (split by the shell) with its standard output into `reader`, a shell
/// command that closes the pipe early; the exit status and standard error of bogieopt
/// (kept in files of `d`).
fn into_closed_pipe(d: &Path, cmd: &str, reader: &str) -> (String, String) {
    let (err, rc) = (d.join("err"), d.join("rc"));
    let script = format!("( {} {cmd} 2>{}; echo $? >{} ) | {reader}", bin(), s(&err), s(&rc));
    let o = Command::new("sh").arg("-c").arg(&script).output().unwrap();
    assert!(o.status.success());
    (std::fs::read_to_string(&rc).unwrap().trim().to_string(), std::fs::read_to_string(&err).unwrap())
}

/// Asserts a user error: exit 2 within `limit`, the message naming every needle.
fn assert_user_error(args: &[&str], needles: &[&str], limit: Duration) -> Output {
    let o = run_env(args, &[], limit).unwrap_or_else(|| panic!("{args:?} still ran after {limit:?}"));
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    for n in needles {
        assert!(e.contains(n), "{args:?}: `{e}` lacks `{n}`");
    }
    assert!(!e.contains("panicked"), "{args:?}: {e}");
    o
}

const ONE_ROW: &str = "scenario,cx,cy,cz,speed,seed\nP5,1e5,1e3,1e5,25,1\n";

/// A short optimisation (seconds): P5, 4 members, 3 generations on 10 m of track.
fn opt_args(out: &Path) -> Vec<String> {
    ["optimize", "--scenario", "P5", "--pop", "4", "--generations", "3", "--length", "10", "--run-in", "5", "--out"]
        .iter()
        .map(|a| a.to_string())
        .chain([s(out).to_string()])
        .collect()
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(|a| a.as_str()).collect()
}

/// Leaves `dir` as a run killed in the middle of its optimisation (after its 2nd checkpoint).
fn interrupted_run(dir: &Path) {
    let a = opt_args(dir);
    let o = run_env(&strs(&a), &[("BOGIEOPT_TEST_ABORT_AFTER", "checkpoint.json#2")], Duration::from_secs(120))
        .expect("ends");
    assert!(!o.status.success(), "the hook aborts the run");
    let ck: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("checkpoint.json")).unwrap()).unwrap();
    assert!(ck["scenarios"][0]["current"].is_object(), "killed mid-optimisation");
    assert!(!dir.join("summary.json").exists());
}

fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

// ---- 1, 13: a step below one ulp; upper limits ----

#[test]
fn speed_step_below_one_ulp_and_huge_populations_are_refused_at_once() {
    let d = tmpdir("ulp");
    let out = d.join("D");
    let o = assert_user_error(
        &[
            "optimize",
            "--scenario",
            "P5",
            "--length",
            "10",
            "--pop",
            "8",
            "--generations",
            "1",
            "--dv",
            "1e-300",
            "--wear-max",
            "1",
            "--out",
            s(&out),
        ],
        &["--dv", "1e-300"],
        Duration::from_secs(20),
    );
    drop(o);
    assert!(!out.exists(), "a refused command creates no folder");
    assert_user_error(
        &["optimize", "--pop", "1000001", "--out", s(&out)],
        &["--pop", "1000001", "10000"],
        Duration::from_secs(20),
    );
    assert_user_error(
        &["optimize", "--generations", "100000000", "--out", s(&out)],
        &["--generations"],
        Duration::from_secs(20),
    );
    assert_user_error(
        &["optimize", "--hv-stall", "0", "--out", s(&out)],
        &["--hv-stall", "0"],
        Duration::from_secs(20),
    );
}

// ---- 2, 9, 13: a rejected command never touches an interrupted run; checkpoints are validated ----

#[test]
fn rejected_commands_leave_an_interrupted_run_resumable() {
    let d = tmpdir("reject");
    let dir = d.join("D");
    interrupted_run(&dir);
    let ck_path = dir.join("checkpoint.json");
    let before = std::fs::read(&ck_path).unwrap();
    let base: Vec<String> =
        ["optimize", "--scenario", "P5", "--pop", "20", "--generations", "8", "--length", "100", "--out", s(&dir)]
            .iter()
            .map(|a| a.to_string())
            .collect();
    let with =
        |extra: &[&str]| -> Vec<String> { base.iter().cloned().chain(extra.iter().map(|e| e.to_string())).collect() };
    // A start speed above the model's 150 m/s, and a lowest speed whose run would need
    // 4e305 steps (the search would also have reached 0 m/s).
    assert_user_error(&strs(&with(&["--vmax", "1e6"])), &["--vmax", "1e6", "150"], Duration::from_secs(20));
    assert_user_error(
        &strs(&with(&["--vmin", "1e-300", "--wear-max", "1"])),
        &["--vmin", "1e-300"],
        Duration::from_secs(20),
    );
    assert_eq!(std::fs::read(&ck_path).unwrap(), before, "the interrupted run's checkpoint is untouched");
    // --resume refuses flags that would change the run, accepts --threads.
    assert_user_error(
        &["optimize", "--resume", s(&dir), "--pop", "8"],
        &["--pop", "--resume"],
        Duration::from_secs(20),
    );
    assert_eq!(std::fs::read(&ck_path).unwrap(), before);
    let o = run(&["optimize", "--resume", s(&dir), "--threads", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("summary.json").exists());
}

#[test]
fn edited_checkpoints_are_refused_naming_the_field() {
    let d = tmpdir("ckedit");
    let dir = d.join("D");
    interrupted_run(&dir);
    let text = std::fs::read_to_string(dir.join("checkpoint.json")).unwrap();
    let ck: serde_json::Value = serde_json::from_str(&text).unwrap();
    type Edit = fn(&mut serde_json::Value);
    let cases: Vec<(Edit, &[&str])> = vec![
        (|v| v["settings"]["threads"] = 100000.into(), &["settings.threads", "100000"]),
        (|v| v["settings"]["population"] = 0.into(), &["settings.population", "0"]),
        (|v| v["settings"]["population"] = 1.into(), &["settings.population", "1"]),
        (|v| v["settings"]["generations"] = 0.into(), &["settings.generations", "0"]),
        (|v| v["settings"]["dv"] = (-5.0).into(), &["settings.dv", "-5"]),
        (|v| v["version"] = 99.into(), &["version", "99"]),
        (|v| v["settings"]["scenarios"] = serde_json::json!(["P4"]), &["scenarios", "P4", "P5"]),
        (|v| v["settings"]["population"] = 6.into(), &["population = 4 in the saved state but 6"]),
    ];
    for (k, (edit, needles)) in cases.into_iter().enumerate() {
        let copy = d.join(format!("edit{k}"));
        std::fs::create_dir_all(&copy).unwrap();
        let mut v = ck.clone();
        edit(&mut v);
        std::fs::write(copy.join("checkpoint.json"), serde_json::to_string(&v).unwrap()).unwrap();
        assert_user_error(&["optimize", "--resume", s(&copy)], needles, Duration::from_secs(30));
    }
}

// ---- 3: outputs never replace what they point at ----

#[cfg(unix)]
#[test]
fn output_follows_symlinks_and_streams_into_fifos() {
    let d = tmpdir("links");
    let input = d.join("one.csv");
    std::fs::write(&input, ONE_ROW).unwrap();
    let args = |out: &Path| -> Vec<String> {
        ["batch", "--input", s(&input), "--length", "5", "--run-in", "1", "--backend", "scalar", "--output", s(out)]
            .iter()
            .map(|a| a.to_string())
            .collect()
    };
    let written = through_link_and_fifo(&d, &args);
    assert!(written.starts_with("scenario,cx,cy,cz,speed,seed,wear_N"), "{written}");
}

/// Runs `args(path)` with `path` a symbolic link (the target is replaced, the link stays a
/// link, no temporary is left) and then a fifo (streamed into, still a fifo afterwards,
/// carrying the same bytes); returns the bytes written.
fn through_link_and_fifo(d: &Path, args: &dyn Fn(&Path) -> Vec<String>) -> String {
    use std::os::unix::fs::FileTypeExt;
    let target = d.join("target.csv");
    std::fs::write(&target, "old\n").unwrap();
    let link = d.join("link.csv");
    std::os::unix::fs::symlink("target.csv", &link).unwrap();
    let o = run(&strs(&args(&link)));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link stays a link");
    let written = std::fs::read_to_string(&target).unwrap();
    assert!(temporaries(d).is_empty(), "{:?}", temporaries(d));
    let fifo = d.join("pipe");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let f2 = fifo.clone();
    let reader = std::thread::spawn(move || std::fs::read_to_string(&f2).unwrap());
    let o = run(&strs(&args(&fifo)));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(reader.join().unwrap(), written, "the fifo carried the same bytes");
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(), "still a fifo");
    written
}

// ---- 4: every size that drives memory or steps is bounded ----

#[test]
fn sizes_that_drive_memory_or_steps_are_bounded() {
    let d = tmpdir("limits");
    let cfg = |name: &str, text: &str| -> String {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let c = [
        cfg("ts9.toml", "[track]\ntable_spacing = 1e-9\n"),
        cfg("ts6.toml", "[track]\ntable_spacing = 1e-6\n"),
        cfg("ls9.toml", "[track]\nlateral_spacing = 1e-9\n"),
        cfg("ls6.toml", "[track]\nlateral_spacing = 1e-6\n"),
        cfg("ss9.toml", "[safety]\nsample_spacing = 1e-9\n"),
        cfg("ss6.toml", "[safety]\nsample_spacing = 1e-6\n"),
        cfg("fc6.toml", "[safety]\ncutoff_hz = 1e-6\n"),
        cfg("nyq.toml", "[safety]\ncutoff_hz = 1e6\n"),
    ];
    let limit = Duration::from_secs(20);
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (vec!["simulate", "--length", "1e12"], vec!["track.length", "1e12"]),
        (vec!["simulate", "--run-in", "1e12"], vec!["track.run_in", "1e12", "1e7"]),
        (vec!["simulate", "--dt", "1e-9"], vec!["integration.dt", "1e-9", "1e7"]),
        (vec!["simulate", "--speed", "1e-300"], vec!["speed", "1e-300"]),
        (vec!["simulate", "--config", &c[0]], vec!["track.table_spacing", "1e-9", "2e6"]),
        (vec!["simulate", "--config", &c[1]], vec!["track.table_spacing", "1e-6"]),
        (vec!["simulate", "--config", &c[2]], vec!["track.lateral_spacing", "1e-9"]),
        (vec!["simulate", "--config", &c[3]], vec!["track.lateral_spacing", "1e-6"]),
        (vec!["simulate", "--config", &c[4]], vec!["safety.sample_spacing", "1e-9"]),
        (vec!["simulate", "--config", &c[5]], vec!["safety.sample_spacing", "1e-6"]),
        (vec!["simulate", "--config", &c[6]], vec!["safety.cutoff_hz", "1e-6", "1e7"]),
        (vec!["simulate", "--config", &c[7]], vec!["safety.cutoff_hz", "Nyquist", "250"]),
    ];
    for (args, needles) in &cases {
        assert_user_error(args, needles, limit);
    }
    // The same values as batch columns: the row is named, no row runs.
    let input = d.join("in.csv");
    for (col, val, needle) in [
        ("track.table_spacing", "1e-9", "track.table_spacing"),
        ("track.lateral_spacing", "1e-6", "track.lateral_spacing"),
        ("safety.sample_spacing", "1e-9", "safety.sample_spacing"),
        ("safety.cutoff_hz", "1e-6", "safety.cutoff_hz"),
        ("integration.dt", "1e-9", "integration.dt"),
        ("track.length", "1e12", "track.length"),
    ] {
        std::fs::write(&input, format!("scenario,cx,cy,cz,speed,seed,{col}\nP5,1e5,1e3,1e5,25,1,{val}\n")).unwrap();
        assert_user_error(&["batch", "--input", s(&input)], &["line 2", needle, val], limit);
    }
    // Many distinct seeds no longer meet a batch-memory refusal: the evaluator streams
    // candidates in blocks (each block's tables and records are checked against the
    // batch-memory limit) and its track cache is bounded, so memory does not grow with
    // the number of rows (tests/evaluator.rs, `track_cache_stays_bounded`).
}

// ---- 5: results reproducible byte for byte, resume bit-exact after a kill in the final writes ----

#[test]
fn results_are_byte_identical_after_a_kill_during_the_final_writes() {
    let d = tmpdir("final");
    let a = d.join("A");
    let o = run(&strs(&opt_args(&a)));
    assert!(o.status.success(), "{}", stderr(&o));
    let files = ["summary.json", "front.csv", "table4.md"];
    let read = |dir: &Path, f: &str| std::fs::read(dir.join(f)).unwrap();
    for (k, kill) in ["front.csv", "summary.json", "table4.md", "figure3.png.tmp"].iter().enumerate() {
        let b = d.join(format!("B{k}"));
        let o =
            run_env(&strs(&opt_args(&b)), &[("BOGIEOPT_TEST_ABORT_AFTER", kill)], Duration::from_secs(120)).unwrap();
        assert!(!o.status.success(), "killed after {kill}");
        let o = run(&["optimize", "--resume", s(&b)]);
        assert!(o.status.success(), "{}", stderr(&o));
        for f in files {
            assert!(read(&a, f) == read(&b, f), "{f} differs after a kill after {kill} and --resume");
        }
        assert!(temporaries(&b).is_empty(), "left {:?}", temporaries(&b));
    }
    // Resuming a finished folder rewrites the same bytes; the timings live apart.
    let o = run(&["optimize", "--resume", s(&a)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let b0 = d.join("B0");
    for f in files {
        assert!(read(&a, f) == read(&b0, f), "{f} differs after --resume of a finished run");
    }
    let t: serde_json::Value = serde_json::from_slice(&read(&a, "timings.json")).unwrap();
    assert!(t["wall_time_s"].as_f64().unwrap() >= 0.0);
    let sm: serde_json::Value = serde_json::from_slice(&read(&a, "summary.json")).unwrap();
    assert!(sm.get("wall_time_s").is_none() && sm["scenarios"][0].get("seconds").is_none());
}

// ---- 6: an exclusive lock on --out ----

#[test]
fn a_second_run_into_a_locked_folder_is_refused() {
    let d = tmpdir("lock");
    let dir = d.join("D");
    std::fs::create_dir_all(&dir).unwrap();
    // Hold the lock as a live run would.
    let f =
        std::fs::OpenOptions::new().create(true).truncate(false).write(true).open(dir.join(".bogieopt.lock")).unwrap();
    f.try_lock().unwrap();
    assert_user_error(&strs(&opt_args(&dir)), &["in use", s(&dir)], Duration::from_secs(20));
    assert!(!dir.join("checkpoint.json").exists(), "the second run wrote nothing");
    drop(f);
    let o = run(&strs(&opt_args(&dir)));
    assert!(o.status.success(), "unlocked: {}", stderr(&o));
}

// ---- 7: no leftovers, no lies ----

#[test]
fn temporaries_are_removed_and_nothing_stale_is_claimed() {
    let d = tmpdir("leftover");
    // Killed between writing a temporary and its rename: the temporary stays; --resume
    // removes it.
    let dir = d.join("D");
    let o = run_env(
        &strs(&opt_args(&dir)),
        &[("BOGIEOPT_TEST_ABORT_AFTER", "checkpoint.json.tmp#3")],
        Duration::from_secs(120),
    )
    .unwrap();
    assert!(!o.status.success());
    assert_eq!(temporaries(&dir).len(), 1, "{:?}", temporaries(&dir));
    let o = run(&["optimize", "--resume", s(&dir)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
    // A write that fails as on a full disk leaves no temporary and the old file intact.
    let input = d.join("one.csv");
    std::fs::write(&input, ONE_ROW).unwrap();
    let out = d.join("out.csv");
    std::fs::write(&out, "old\n").unwrap();
    let o = run_env(
        &["batch", "--input", s(&input), "--length", "5", "--run-in", "1", "--output", s(&out)],
        &[("BOGIEOPT_TEST_FAIL_WRITE", "out.csv")],
        Duration::from_secs(60),
    )
    .unwrap();
    assert!(!o.status.success());
    assert!(stderr(&o).contains(s(&out)), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old\n");
    assert!(temporaries(&d).is_empty(), "{:?}", temporaries(&d));
    // Nothing feasible: no figure claimed, the stale one of an earlier run removed.
    let nf = d.join("NF");
    std::fs::create_dir_all(&nf).unwrap();
    std::fs::write(nf.join("figure3.png"), "stale").unwrap();
    let mut a = opt_args(&nf);
    a.extend(["--wear-max", "1e-9", "--vmax", "25", "--vmin", "20"].iter().map(|x| x.to_string()));
    let o = run(&strs(&a));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!nf.join("figure3.png").exists(), "stale figure removed");
    let e = stderr(&o);
    assert!(!e.contains("figure3.png,") && !e.contains("figure3.png}"), "{e}");
}

// ---- 8: output paths are checked before computing ----

#[test]
fn unwritable_outputs_are_refused_before_any_work() {
    let d = tmpdir("paths");
    let input = d.join("one.csv");
    std::fs::write(&input, ONE_ROW).unwrap();
    let missing = d.join("nodir").join("x.csv");
    let file = d.join("plain");
    std::fs::write(&file, "x").unwrap();
    let under_file = file.join("x.csv");
    let limit = Duration::from_secs(10);
    // The full-length run would take seconds; the refusal comes first.
    assert_user_error(&["batch", "--input", s(&input), "--output", s(&missing)], &["--output", s(&missing)], limit);
    assert_user_error(
        &["batch", "--input", s(&input), "--output", s(&under_file)],
        &["--output", s(&under_file)],
        limit,
    );
    assert_user_error(&["batch", "--input", s(&input), "--output", s(&d)], &["--output", "folder"], limit);
    assert_user_error(&["simulate", "--trace", s(&missing)], &["--trace", s(&missing)], limit);
    assert_user_error(&strs(&opt_args(&file.join("D"))), &["--out"], limit);
    // A folder that takes no new file, whoever runs the test (root ignores permission bits,
    // not a file system that refuses to create files): /proc.
    let proc_out = Path::new("/proc/bogieopt-test.csv");
    if Path::new("/proc/self").exists() {
        assert_user_error(&["batch", "--input", s(&input), "--output", s(proc_out)], &["--output", s(proc_out)], limit);
        assert_user_error(&strs(&opt_args(Path::new("/proc/bogieopt-test-out"))), &["--out"], limit);
    }
    // A read-only folder (mode 555), where permissions apply (not as root).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let ro = d.join("readonly");
        std::fs::create_dir_all(&ro).unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
        if std::fs::write(ro.join("probe"), "x").is_err() {
            let target = ro.join("x.csv");
            assert_user_error(
                &["batch", "--input", s(&input), "--output", s(&target)],
                &["--output", s(&target)],
                limit,
            );
        } else {
            let _ = std::fs::remove_file(ro.join("probe"));
            eprintln!("running with permission bits ignored (root): the read-only folder case is covered by /proc");
        }
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    // A name of 249 characters is a valid name: its temporary must fit too.
    let long = d.join("x".repeat(245) + ".csv");
    let o = run(&["batch", "--input", s(&input), "--length", "5", "--run-in", "1", "--output", s(&long)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&long).unwrap().starts_with("scenario,"));
}

// ---- 10: exit statuses and messages ----

#[test]
fn batch_user_errors_exit_2_naming_the_column_and_value() {
    let d = tmpdir("batcherr");
    let input = d.join("in.csv");
    let limit = Duration::from_secs(20);
    for (col, a, b) in [("integration.dt", "0.0005", "0.001"), ("contact.grid_nx", "10", "12")] {
        std::fs::write(
            &input,
            format!("scenario,cx,cy,cz,speed,seed,{col}\nP5,1e5,1e3,1e5,25,1,{a}\nP5,1e5,1e3,1e5,25,1,{b}\n"),
        )
        .unwrap();
        assert_user_error(&["batch", "--input", s(&input), "--length", "5"], &["line 3", col, b], limit);
    }
    for (col, val) in [("contact.mu", "abc"), ("contact.grid_nx", "2.5"), ("contact.bound", "nope")] {
        std::fs::write(&input, format!("scenario,cx,cy,cz,speed,seed,{col}\nP5,1e5,1e3,1e5,25,1,{val}\n")).unwrap();
        let o = assert_user_error(&["batch", "--input", s(&input)], &["line 2", col, val], limit);
        assert!(!stderr(&o).contains("malformed TOML"), "{}", stderr(&o));
    }
}

#[test]
fn a_closed_pipe_ends_batch_quietly() {
    let d = tmpdir("pipe");
    let input = d.join("in.csv");
    let mut text = String::from("scenario,cx,cy,cz,speed,seed\n");
    for k in 0..2000 {
        text.push_str(&format!("P5,1e5,1e3,1e5,25,{}\n", k % 2));
    }
    std::fs::write(&input, text).unwrap();
    let mut child = Command::new(bin())
        .args(["batch", "--input", s(&input), "--length", "1", "--run-in", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // `| head -1`: read one line, close the pipe.
    {
        use std::io::BufRead;
        let mut r = std::io::BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        r.read_line(&mut line).unwrap();
        assert!(line.starts_with("scenario,"));
    }
    let o = child.wait_with_output().unwrap();
    let e = stderr(&o);
    assert!(!e.contains("panicked"), "{e}");
    assert_eq!(o.status.code(), Some(0), "{e}");
}

// ---- 11: negative numbers get the option's own message ----

#[test]
fn negative_numbers_are_values_refused_by_their_option() {
    let limit = Duration::from_secs(20);
    for (flag, val) in [
        ("--dt", "-1e-4"),
        ("--seed", "-3"),
        ("--length", "-1"),
        ("--run-in", "-1"),
        ("--threads", "-1"),
        ("--lateral-amplitude", "-1"),
        ("--irregularity", "-1"),
    ] {
        let o = assert_user_error(&["simulate", flag, val], &[flag, val], limit);
        assert!(!stderr(&o).contains("unexpected argument"), "{flag}: {}", stderr(&o));
    }
}

// ---- 12: CSV read as CSV ----

#[test]
fn csv_duplicates_are_refused_and_spreadsheet_csv_is_read() {
    let d = tmpdir("csv");
    let input = d.join("in.csv");
    let limit = Duration::from_secs(20);
    for header in ["scenario,cx,cy,cz,speed,seed,cx", "scenario,cx,cy,cz,speed,seed,contact.mu,contact.mu"] {
        let extra = header.matches(',').count() - 5;
        std::fs::write(&input, format!("{header}\nP5,1e5,1e3,1e5,25,1{}\n", ",0.2".repeat(extra))).unwrap();
        assert_user_error(&["batch", "--input", s(&input)], &["twice"], limit);
    }
    // A spreadsheet's export: byte-order mark, quoted fields, CRLF. Same result as plain.
    let plain = d.join("plain.csv");
    std::fs::write(&plain, "scenario,cx,cy,cz,speed,seed,contact.mu\nP5,1e5,1e3,1e5,25,1,0.2\n").unwrap();
    std::fs::write(
        &input,
        "\u{feff}\"scenario\",\"cx\",cy,cz,speed,seed,\"contact.mu\"\r\n\"P5\",\"1e5\",1e3,1e5,25,1,\"0.2\"\r\n",
    )
    .unwrap();
    let go = |p: &Path| run(&["batch", "--input", s(p), "--length", "5", "--run-in", "1", "--backend", "scalar"]);
    let (a, b) = (go(&plain), go(&input));
    assert!(a.status.success() && b.status.success(), "{} {}", stderr(&a), stderr(&b));
    assert_eq!(String::from_utf8_lossy(&a.stdout), String::from_utf8_lossy(&b.stdout));
}

// ---- issue 21 (second pass): one value must not hang, allocate without bound or panic ----

#[test]
fn a_bracket_tolerance_below_the_float_spacing_is_refused() {
    // Before: `--tolerance 1e-15` looped for ever (the bracket reached the float spacing).
    assert_user_error(
        &["critical-speed", "--method", "grid", "--tolerance", "1e-15"],
        &["--tolerance", "1e-6"],
        Duration::from_secs(20),
    );
}

#[test]
fn a_shard_header_with_a_huge_count_is_refused_without_allocating_by_it() {
    // Before: `1/100000000` allocated a slot per shard (4.8 GB, then abort) and
    // `1/18446744073709551615` panicked with "capacity overflow".
    // Such shards are real: `map --shard 1/N` of a small map writes one (an edited header
    // is refused by its end check before this).
    let d = tmpdir("merge-count");
    for n in ["100000000", "18446744073709551615"] {
        let f = d.join(format!("s{n}.csv"));
        let sh = format!("1/{n}");
        let o = run(&[
            "map",
            "--cy",
            "0,1e3",
            "--speed",
            "20",
            "--length",
            "5",
            "--run-in",
            "0",
            "--shard",
            &sh,
            "--output",
            s(&f),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(std::fs::read_to_string(&f).unwrap().contains(&format!("\"shard\":\"{sh}\"")));
        assert_user_error(&["merge", s(&f), "--output", s(&d.join("m.csv"))], &["missing", n], Duration::from_secs(20));
    }
}

#[test]
fn a_profile_with_a_far_point_or_a_wrong_unit_is_refused() {
    // Before: one point at 1e7 mm asked for a 4 GB graph, units.len.f = 1e-3 for 51.8 GB,
    // 1e-100 panicked with an index out of bounds; also through `[profiles]`.
    let d = tmpdir("far-point");
    let s1002 = bogieopt::geometry::S1002_PRW;
    let far = d.join("far.prw");
    std::fs::write(&far, s1002.replacen("point.end", "-1.0e7 0.0\n    point.end", 1)).unwrap();
    let units = |f: &str| s1002.replace("units.len.f    = +1.000000000000000e+03", &format!("units.len.f    = {f}"));
    let (milli, tiny) = (d.join("milli.prw"), d.join("tiny.prw"));
    std::fs::write(&milli, units("1e-3")).unwrap();
    std::fs::write(&tiny, units("1e-100")).unwrap();
    for f in [&far, &milli, &tiny] {
        assert_user_error(&["geometry", "--wheel", s(f)], &["--wheel", "span"], Duration::from_secs(20));
        let cfg = d.join("p.toml");
        std::fs::write(&cfg, format!("[profiles]\nwheel = {:?}\n", s(f))).unwrap();
        assert_user_error(
            &["simulate", "--geometry", "profile", "--length", "5", "--config", s(&cfg)],
            &["profiles.wheel", "span"],
            Duration::from_secs(20),
        );
    }
}

#[test]
fn a_batch_realisation_beyond_the_stream_space_is_a_user_error() {
    // Before: a realisation >= 2^61 panicked in src/track/rng.rs.
    let d = tmpdir("realisation");
    let input = d.join("in.csv");
    std::fs::write(&input, "scenario,cx,cy,cz,speed,seed,realisation\nP1,1e5,1e3,1e5,25,1,2305843009213693952\n")
        .unwrap();
    assert_user_error(
        &["batch", "--input", s(&input), "--length", "5"],
        &["realisation", "2^61"],
        Duration::from_secs(20),
    );
}

#[test]
fn negative_values_of_study_flags_get_their_options_message() {
    // Before: clap's "unexpected argument '-1'", naming no option.
    let limit = Duration::from_secs(20);
    for (args, flag) in [
        (vec!["map", "--shard", "-1/4"], "--shard"),
        (vec!["map", "--seed", "-1"], "--seed"),
        (vec!["montecarlo", "--seed", "-1"], "--seed"),
        (vec!["geometry", "--gauge", "-1"], "--gauge"),
    ] {
        let o = assert_user_error(&args, &[flag], limit);
        assert!(!stderr(&o).contains("unexpected argument"), "{args:?}: {}", stderr(&o));
    }
    // A one-leg route names its scenario (before: "names 1 scenario(s)").
    assert_user_error(&["optimize", "--route", "P9:1"], &["--route", "P9"], limit);
}

#[test]
fn profiles_that_leave_no_flange_contact_name_their_fields() {
    // Before: allowed `[profiles]` values failed later with exit 1, "no flange contact
    // within ±12 mm", naming no field.
    let d = tmpdir("profiles-mount");
    let cfg = d.join("p.toml");
    std::fs::write(&cfg, "[profiles]\ngauge = 1.5\nflange_back_spacing = 1.36\n").unwrap();
    assert_user_error(
        &["simulate", "--geometry", "profile", "--length", "5", "--config", s(&cfg)],
        &["profiles.gauge", "profiles.flange_back_spacing"],
        Duration::from_secs(60),
    );
}

#[cfg(unix)]
#[test]
fn a_closed_pipe_or_a_full_disk_on_standard_output_does_not_panic() {
    // Before: "failed printing to stdout: Broken pipe" panics in geometry, simulate,
    // contact, defaults, … and a panic on /dev/full.
    let d = tmpdir("pipes");
    for cmd in [
        "defaults",
        "geometry --conicity",
        "contact --a 0.006 --b 0.004 --normal 50000 --xi 0.001",
        "simulate --length 5 --run-in 0",
        // The audit's second look: these held already, untested until now.
        "geometry",
        "montecarlo --realisations 2 --length 5 --run-in 0",
        "critical-speed --method grid --geometry conicity --v-min 20 --v-max 30 --step 10 --tolerance 5 --settle 20 --window 20",
    ] {
        let (rc, e) = into_closed_pipe(&d, cmd, "(exec 0<&-; sleep 0.5)");
        assert_eq!(rc, "0", "{cmd}: {e}");
        assert!(!e.contains("panicked"), "{cmd}: {e}");
    }
    if Path::new("/dev/full").exists() {
        let o =
            Command::new(bin()).arg("defaults").stdout(std::fs::File::create("/dev/full").unwrap()).output().unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{e}");
        assert!(e.contains("standard output") && !e.contains("panicked"), "{e}");
        // Standard error on a full disk: the messages are lost, the command is not (a
        // panic exits 101). Before: "failed printing to stderr" panics.
        let input = d.join("one.csv");
        std::fs::write(&input, ONE_ROW).unwrap();
        for args in [
            vec!["batch", "--input", s(&input), "--length", "5", "--run-in", "0"],
            vec!["map", "--cy", "0", "--speed", "20", "--length", "5", "--run-in", "0"],
        ] {
            let o = Command::new(bin())
                .args(&args)
                .stdout(Stdio::null())
                .stderr(std::fs::File::create("/dev/full").unwrap())
                .status()
                .unwrap();
            assert_eq!(o.code(), Some(0), "{args:?}");
        }
    }
}

#[test]
fn chart_folders_and_outputs_are_checked_before_the_work() {
    // Before: `--plots notadir` computed, replaced --output, then exited 2 (map,
    // montecarlo, merge, critical-speed); `montecarlo --shard 1/2 --plots` refused after the
    // computation with the output replaced; `critical-speed --output missing/x.csv` ran 31 s
    // and exited 1; `geometry --table o.csv --plot /nonexistent/p.png` wrote the table
    // first; the ramp accepted --backend gpu, --precision f64 and --adapter and ignored them.
    let d = tmpdir("before-work");
    let notadir = d.join("notadir");
    std::fs::write(&notadir, "a file").unwrap();
    let out = d.join("o.csv");
    std::fs::write(&out, "old").unwrap();
    let limit = Duration::from_secs(10);
    assert_user_error(
        &[
            "map",
            "--cy",
            "0,1e3",
            "--speed",
            "20",
            "--length",
            "5",
            "--run-in",
            "0",
            "--output",
            s(&out),
            "--plots",
            s(&notadir),
        ],
        &["--plots", "not a folder"],
        limit,
    );
    assert_user_error(
        &["montecarlo", "--realisations", "2", "--length", "5", "--output", s(&out), "--plots", s(&notadir)],
        &["--plots"],
        limit,
    );
    assert_user_error(
        &[
            "montecarlo",
            "--realisations",
            "2",
            "--length",
            "5",
            "--shard",
            "1/2",
            "--output",
            s(&out),
            "--plots",
            s(&d),
        ],
        &["--plots", "whole study"],
        limit,
    );
    assert_user_error(&["merge", s(&out), "--plots", s(&notadir)], &["--plots", "not a folder"], limit);
    assert_user_error(&["critical-speed", "--plots", s(&notadir)], &["--plots", "not a folder"], limit);
    assert_user_error(&["critical-speed", "--output", s(&d.join("missing/x.csv"))], &["--output", "missing"], limit);
    for flag in [["--backend", "gpu"], ["--precision", "f64"], ["--adapter", "bogus"]] {
        assert_user_error(&["critical-speed", flag[0], flag[1]], &[flag[0], "--method grid"], limit);
    }
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old", "no output was touched");
    let table = d.join("t.csv");
    assert_user_error(&["geometry", "--table", s(&table), "--plot", "/nonexistent/p.png"], &["--plot"], limit);
    assert!(!table.exists(), "the table was not written before the refusal");
}

#[test]
fn a_map_speed_beyond_the_run_limits_is_refused_before_any_row() {
    // Before: `map --speed 20,0.001 --block 1` checked the run limits per block: it printed
    // the 20 m/s rows, then exited 2. Now every speed is checked before the work, and the
    // output is not touched.
    let d = tmpdir("map-slow-speed");
    let out = d.join("o.csv");
    let args = [
        "map",
        "--cy",
        "0,1e3",
        "--speed",
        "20,0.001",
        "--block",
        "1",
        "--length",
        "5",
        "--run-in",
        "0",
        "--output",
        s(&out),
    ];
    let o =
        assert_user_error(&args, &["--speed", "0.001", "a speed whose run the limits allow"], Duration::from_secs(20));
    assert!(o.stdout.is_empty(), "rows were printed: {}", String::from_utf8_lossy(&o.stdout));
    assert!(!out.exists(), "the output was written");
}

// ---- issue 21, 1: the study commands' outputs follow the same rules as `batch`'s ----

/// `map`, `montecarlo` and `merge` write `--output` through `io::OutputFile`: a symbolic
/// link is followed and stays a link, a fifo is streamed into and stays a fifo,
/// `/dev/null` stays a device, a file's mode is kept, no temporary is left; a read-only
/// file, a folder and a missing folder are refused (exit 2 naming `--output`) before any
/// work, the old file intact.
#[test]
fn study_outputs_follow_links_stream_into_fifos_keep_modes_and_refuse_early() {
    use std::os::unix::fs::{FileTypeExt, PermissionsExt};
    let d = tmpdir("study-outputs");
    let map = |out: &Path, extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = ["map", "--cy", "0,1e3", "--speed", "20", "--irregularity", "low", "--length", "50"]
            .iter()
            .map(|a| a.to_string())
            .collect();
        v.extend(["--run-in", "10", "--output", s(out)].iter().map(|a| a.to_string()));
        v.extend(extra.iter().map(|a| a.to_string()));
        v
    };
    let mc = |out: &Path| -> Vec<String> {
        [
            "montecarlo",
            "--realisations",
            "2",
            "--length",
            "50",
            "--run-in",
            "10",
            "--scenario",
            "P5",
            "--output",
            s(out),
        ]
        .iter()
        .map(|a| a.to_string())
        .collect()
    };
    // Two shards of the map, for merge.
    let (s1, s2) = (d.join("s1.csv"), d.join("s2.csv"));
    for (f, sh) in [(&s1, "1/2"), (&s2, "2/2")] {
        let o = run(&strs(&map(f, &["--shard", sh])));
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let merge = |out: &Path| -> Vec<String> {
        ["merge", s(&s1), s(&s2), "--output", s(out)].iter().map(|a| a.to_string()).collect()
    };
    type Args<'a> = Box<dyn Fn(&Path) -> Vec<String> + 'a>;
    let commands: Vec<(&str, Args)> =
        vec![("map", Box::new(|p: &Path| map(p, &[]))), ("montecarlo", Box::new(mc)), ("merge", Box::new(merge))];
    for (name, args) in &commands {
        let sub = d.join(name);
        std::fs::create_dir_all(&sub).unwrap();
        // A regular file first: the reference bytes.
        let plain = sub.join("plain.csv");
        let o = run(&strs(&args(&plain)));
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let reference = std::fs::read_to_string(&plain).unwrap();
        assert!(reference.lines().count() >= 3, "{name}: {reference}");
        // A symbolic link and a fifo: the same bytes as the regular file.
        assert_eq!(through_link_and_fifo(&sub, &**args), reference, "{name}: through the link and the fifo");
        // /dev/null stays a character device.
        let o = run(&strs(&args(Path::new("/dev/null"))));
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
        // A mode-600 file keeps its mode.
        let private = sub.join("private.csv");
        std::fs::write(&private, "old\n").unwrap();
        std::fs::set_permissions(&private, std::fs::Permissions::from_mode(0o600)).unwrap();
        let o = run(&strs(&args(&private)));
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert_eq!(std::fs::metadata(&private).unwrap().permissions().mode() & 0o777, 0o600, "{name}");
        assert_eq!(std::fs::read_to_string(&private).unwrap(), reference);
        // Refused before any work, the old file intact: read-only, a folder, a missing folder.
        let ro = sub.join("readonly.csv");
        std::fs::write(&ro, "old\n").unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
        let limit = Duration::from_secs(20);
        assert_user_error(&strs(&args(&ro)), &["--output", "read-only"], limit);
        assert_eq!(std::fs::read_to_string(&ro).unwrap(), "old\n", "{name}");
        assert_user_error(&strs(&args(&sub)), &["--output"], limit);
        assert_user_error(&strs(&args(&sub.join("nodir").join("x.csv"))), &["--output"], limit);
        assert!(temporaries(&sub).is_empty(), "{name}: {:?}", temporaries(&sub));
    }
}

// ---- issue 21, second pass (tenth session): capped reads, quiet study pipes, named
// lockstep mismatches, route weights and names, study values with commas ----

/// Before: `--config`, `batch --input` and a checkpoint naming `/dev/zero` read until the
/// memory ran out ("out of memory" after some GB). Now each read stops at its cap
/// (`io::CONFIG_BYTES_MAX`, `BATCH_BYTES_MAX`, `CHECKPOINT_BYTES_MAX`) with exit 2, naming
/// the file and the limit.
#[test]
fn reads_of_devices_and_huge_files_stop_at_their_caps() {
    if !Path::new("/dev/zero").exists() {
        return;
    }
    let limit = Duration::from_secs(30);
    assert_user_error(&["simulate", "--config", "/dev/zero"], &["/dev/zero", "longer than"], limit);
    assert_user_error(&["batch", "--input", "/dev/zero"], &["/dev/zero", "longer than"], limit);
    let d = tmpdir("zero-checkpoint");
    std::os::unix::fs::symlink("/dev/zero", d.join("checkpoint.json")).unwrap();
    assert_user_error(&["optimize", "--resume", s(&d)], &["--resume", "longer than"], limit);
}

/// Before: `map | head -1` and `merge | head -1` ended with "Broken pipe (os error 32)",
/// exit 1, where every other command ends quietly. Now they exit 0 without a message.
#[test]
fn a_closed_pipe_ends_map_and_merge_quietly() {
    let d = tmpdir("study-pipes");
    let shard = d.join("all.csv");
    let map = "map --cy 0,1e3,1e4,1e5 --speed 20,30,40,50,60 --irregularity ideal --length 5 --run-in 0";
    let o = Command::new(bin()).args(map.split(' ')).args(["--output", s(&shard)]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    for cmd in [map.to_string(), format!("merge {}", s(&shard))] {
        let (rc, e) = into_closed_pipe(&d, &cmd, "head -c 1 >/dev/null");
        assert_eq!(rc, "0", "{cmd}: {e}");
        assert!(!e.contains("Broken pipe") && !e.contains("panicked"), "{cmd}: {e}");
    }
}

/// Before: a `batch` whose rows mixed `contact.geometry` paper and profile was refused
/// without a line number and with a Rust `Debug` dump of the profile source. Now the
/// message names the line and the field, and no internal value.
#[test]
fn a_batch_mixing_geometries_names_the_line() {
    let d = tmpdir("mixed-geometry");
    let input = d.join("in.csv");
    std::fs::write(
        &input,
        "scenario,cx,cy,cz,speed,seed,contact.geometry\nP1,1e5,1e3,1e5,20,1,paper\nP1,1e5,1e3,1e5,20,1,profile\n",
    )
    .unwrap();
    let o = assert_user_error(
        &["batch", "--input", s(&input), "--length", "5", "--run-in", "0"],
        &["line 3", "contact.geometry", "profile", "paper"],
        Duration::from_secs(30),
    );
    assert!(!stderr(&o).contains("PairSource"), "{}", stderr(&o));
}

/// Before: `--route P1:1e308,P2:1e308` ran and wrote NaN weighted wear with d* = d0, and
/// `--route P9:1` complained about the count, not the name. Now weights are relative
/// and capped (1e6) and the names are checked first.
#[test]
fn route_weights_are_bounded_and_names_checked_first() {
    let d = tmpdir("route");
    let out = d.join("o");
    let limit = Duration::from_secs(30);
    assert_user_error(
        &["optimize", "--route", "P1:1e308,P2:1e308", "--out", s(&out)],
        &["--route", "1e308", "1e6"],
        limit,
    );
    let o = assert_user_error(&["optimize", "--route", "P9:1", "--out", s(&out)], &["--route", "P9"], limit);
    assert!(!stderr(&o).contains("at least two"), "{}", stderr(&o));
}

/// Before: a JSON shard whose input held a comma merged into a CSV that `merge` then
/// refused ("21 fields, the study has 20"). Now the JSON shard is refused, naming the
/// value.
#[test]
fn a_study_value_with_a_comma_is_refused() {
    let d = tmpdir("comma");
    let shard = d.join("s.json");
    let o = Command::new(bin())
        .args([
            "map",
            "--cy",
            "0",
            "--speed",
            "20",
            "--irregularity",
            "ideal",
            "--length",
            "5",
            "--run-in",
            "0",
            "--output",
            s(&shard),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&shard).unwrap().replace("\"ideal\"", "\"low,x\"");
    std::fs::write(&shard, text).unwrap();
    assert_user_error(&["merge", s(&shard)], &["low,x", "comma"], Duration::from_secs(30));
}

/// Before: a run killed before its first checkpoint (the first ~50 ms: the parameters,
/// the tables, the first generation) left a folder that `--resume` refused ("cannot read
/// checkpoint.json"). Now a new run writes its checkpoint before any work: killed right
/// after that write, the run resumes from the beginning to the bytes of an uninterrupted
/// one.
#[test]
fn a_run_killed_before_its_first_generation_resumes() {
    let d = tmpdir("first-checkpoint");
    let (a, b) = (d.join("A"), d.join("B"));
    let o = run(&strs(&opt_args(&a)));
    assert!(o.status.success(), "{}", stderr(&o));
    let o =
        run_env(&strs(&opt_args(&b)), &[("BOGIEOPT_TEST_ABORT_AFTER", "checkpoint.json#1")], Duration::from_secs(120))
            .unwrap();
    assert!(!o.status.success(), "the hook aborts the run");
    let ck: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(b.join("checkpoint.json")).unwrap()).unwrap();
    assert!(
        ck["scenarios"][0]["result"].is_null() && ck["scenarios"][0]["trials"].as_array().is_none_or(|t| t.is_empty())
    );
    let o = run(&["optimize", "--resume", s(&b)]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["summary.json", "front.csv", "table4.md"] {
        assert!(std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(), "{f} differs");
    }
}

/// Before: `--output /dev/stdout` into a pipe was refused ("cannot write /dev/stdout: No
/// such file or directory … /proc/self/fd/.bogieopt-pipe:[N]….tmp"): the link was followed
/// by name to `pipe:[N]`. Now it streams into the pipe, for every command that writes a
/// study, a batch or a table.
#[test]
fn output_to_dev_stdout_streams_into_a_pipe() {
    if !Path::new("/dev/stdout").exists() {
        return;
    }
    let d = tmpdir("dev-stdout");
    let input = d.join("one.csv");
    std::fs::write(&input, ONE_ROW).unwrap();
    for cmd in [
        "map --cy 0 --speed 20 --irregularity ideal --length 5 --run-in 0 --output /dev/stdout".to_string(),
        format!("batch --input {} --length 5 --run-in 0 --output /dev/stdout", s(&input)),
        "geometry --table /dev/stdout".to_string(),
    ] {
        let script = format!("{} {cmd} | wc -c", bin());
        let o = Command::new("sh").arg("-c").arg(&script).output().unwrap();
        let bytes: u64 = String::from_utf8_lossy(&o.stdout).trim().parse().unwrap();
        assert!(o.status.success() && bytes > 10, "{cmd}: {bytes} bytes; {}", stderr(&o));
    }
}

/// Before: `critical-speed --damping 1e300,…` was blamed on `--ramp`, and `--ramp 1e-12`
/// or `--method grid --window 1e12` named the internal `track.length /
/// safety.sample_spacing`. Now a bad damper names the damper, and a run too long names
/// the flag that made it so.
#[test]
fn critical_speed_names_the_setting_at_fault() {
    let limit = Duration::from_secs(30);
    let o = assert_user_error(&["critical-speed", "--damping", "1e300,1e300,1e300"], &["damping.cx"], limit);
    assert!(!stderr(&o).contains("--ramp"), "{}", stderr(&o));
    let o = assert_user_error(&["critical-speed", "--ramp", "1e-12"], &["--ramp", "raise --ramp"], limit);
    assert!(stderr(&o).starts_with("error: --ramp"), "{}", stderr(&o));
    let o = assert_user_error(&["critical-speed", "--method", "grid", "--window", "1e12"], &["--window"], limit);
    assert!(stderr(&o).starts_with("error: --window"), "{}", stderr(&o));
}

/// Before: `montecarlo --realisations 1e12` and a 3e10-point `map --plots` were accepted
/// and kept every realisation's (every row's) numbers in memory until it ran out. Now a
/// run that would keep more than 1e7 points is refused at once, naming the flag and the
/// way out (`--shard`).
#[test]
fn studies_that_would_keep_too_many_points_are_refused_at_once() {
    let d = tmpdir("kept");
    let limit = Duration::from_secs(20);
    assert_user_error(
        &["montecarlo", "--realisations", "1000000000000", "--length", "5", "--run-in", "0"],
        &["--realisations", "1000000000000", "--shard"],
        limit,
    );
    let plots = d.join("plots");
    assert_user_error(
        &[
            "map",
            "--cx",
            "lin:1e4:1e5:100000",
            "--cy",
            "lin:0:1e3:100000",
            "--speed",
            "20",
            "--length",
            "5",
            "--run-in",
            "0",
            "--output",
            "/dev/null",
            "--plots",
            s(&plots),
        ],
        &["--plots", "points would be kept", "--shard"],
        limit,
    );
    assert!(!plots.exists(), "nothing made before the refusal");
}

/// Before: an edited checkpoint's results (`v_max = 1e9`, a d* damper of 1e300) passed
/// into `summary.json` and `front.csv`; only the settings were checked. Now `--resume`
/// refuses them before any file is written, naming the field.
#[test]
fn edited_checkpoint_results_are_refused_naming_the_field() {
    let d = tmpdir("ckresults");
    let dir = d.join("D");
    let o = run(&strs(&opt_args(&dir)));
    assert!(o.status.success(), "{}", stderr(&o));
    let ck: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("checkpoint.json")).unwrap()).unwrap();
    assert!(ck["scenarios"][0]["result"].is_object());
    type Edit = fn(&mut serde_json::Value);
    let cases: Vec<(Edit, &[&str])> = vec![
        (|v| v["scenarios"][0]["result"]["v_max"] = 1e9.into(), &["result.v_max", "1000000000"]),
        (|v| v["scenarios"][0]["result"]["d_star"][2] = 1e300.into(), &["result.d_star", "1e300"]),
        (|v| v["scenarios"][0]["result"]["d_star"][0] = (-7.0).into(), &["result.d_star", "-7e0"]),
        // Issue 21 (second look): the objectives and the agreement of d*, Γ(d*), Γ_rel with
        // the trial at V*; the population and history of issue 20.
        (|v| v["scenarios"][0]["result"]["optimized"]["wear"] = (-5.0).into(), &["result.optimized.wear", "-5"]),
        (|v| v["scenarios"][0]["result"]["optimized"]["wear"] = 1e300.into(), &["result.optimized", "must be equal"]),
        (|v| v["scenarios"][0]["result"]["improvement_percent"]["wear"] = 1e9.into(), &["result.improvement_percent"]),
        (
            |v| v["scenarios"][0]["result"]["d_star"] = serde_json::json!([2e5, 2e5, 2e5]),
            &["result.d_star", "best design"],
        ),
        (|v| v["scenarios"][0]["trials"][0]["front"][0]["wear"] = "-1e300".into(), &["member 0.wear", "-1e300"]),
        (|v| v["scenarios"][0]["trials"][0]["population"][0]["x"][0] = "1e300".into(), &["population[0].x", "1e300"]),
        (|v| v["scenarios"][0]["trials"][0]["history"][0]["best_wear"] = "-1e300".into(), &["history[0].best_wear"]),
    ];
    for (k, (edit, needles)) in cases.into_iter().enumerate() {
        let copy = d.join(format!("edit{k}"));
        std::fs::create_dir_all(&copy).unwrap();
        let mut v = ck.clone();
        edit(&mut v);
        std::fs::write(copy.join("checkpoint.json"), serde_json::to_string(&v).unwrap()).unwrap();
        assert_user_error(&["optimize", "--resume", s(&copy)], needles, Duration::from_secs(30));
        assert!(!copy.join("summary.json").exists() && !copy.join("front.csv").exists());
    }
}

/// Before: the test hooks worked in the shipped binary: a stray `BOGIEOPT_TEST_FAIL_WRITE`
/// or `BOGIEOPT_TEST_ABORT_AFTER` failed a write or aborted a run. Now only the hooked
/// build (`examples/hooked.rs`) honours them.
#[test]
fn the_shipped_binary_ignores_the_test_hooks() {
    let d = tmpdir("hooks");
    let input = d.join("one.csv");
    std::fs::write(&input, ONE_ROW).unwrap();
    let out = d.join("out.csv");
    let args = ["batch", "--input", s(&input), "--length", "5", "--run-in", "0", "--output", s(&out)];
    for (k, v) in [("BOGIEOPT_TEST_FAIL_WRITE", "out.csv"), ("BOGIEOPT_TEST_ABORT_AFTER", "out.csv")] {
        let _ = std::fs::remove_file(&out);
        let o = Command::new(bin()).args(args).env(k, v).output().unwrap();
        assert!(o.status.success() && out.exists(), "{k}: {}", stderr(&o));
        // The hooked build does what the variable says.
        let o = Command::new(hooked_bin()).args(args).env(k, v).output().unwrap();
        assert!(!o.status.success(), "{k}: the hooked build ignored it");
    }
}

/// Before: `batch` read, parsed and evaluated every row before writing any (a million rows
/// held 560 MB and printed nothing for 40 s). Now it checks every row first (a bad row
/// still writes nothing), then evaluates and writes block by block (4096 rows): with 6000
/// rows the first result line arrives while the second block still runs, and every row
/// comes out in input order.
#[test]
fn batch_streams_its_results_block_by_block() {
    use std::io::BufRead;
    let d = tmpdir("stream");
    let input = d.join("in.csv");
    let mut text = String::from("scenario,cx,cy,cz,speed,seed\n");
    for k in 0..6000 {
        text.push_str(&format!("P1,1e5,{},1e5,60,1\n", k));
    }
    std::fs::write(&input, text).unwrap();
    let mut child = Command::new(bin())
        .args(["batch", "--input", s(&input), "--length", "1", "--run-in", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut r = std::io::BufReader::new(child.stdout.take().unwrap());
    let (mut header, mut first) = (String::new(), String::new());
    r.read_line(&mut header).unwrap();
    r.read_line(&mut first).unwrap();
    assert!(header.starts_with("scenario,cx,cy,cz,speed,seed,wear_N") && first.starts_with("P1,1e5,0,1e5,60,1,"));
    let running = child.try_wait().unwrap().is_none();
    let rest: Vec<String> = r.lines().map(|l| l.unwrap()).collect();
    assert!(child.wait().unwrap().success());
    assert!(running, "the first result came only when the whole batch was done");
    assert_eq!(rest.len(), 5999);
    for (k, l) in rest.iter().enumerate() {
        assert!(l.starts_with(&format!("P1,1e5,{},1e5,60,1,", k + 1)), "row {}: {l}", k + 1);
    }
}

/// Before: `geometry --flange-back 1.235 --shift 0.0052` (flange backs at the edge of
/// their range) ended with exit 1, "no rigid contact found", naming no flag. Now it is a
/// user error naming the shift and the mounting.
#[test]
fn geometry_without_contact_names_the_shift_and_the_mounting() {
    assert_user_error(
        &["geometry", "--flange-back", "1.235", "--shift", "0.0052"],
        &["--shift 0.0052", "no rigid contact", "flange backs 1.235"],
        Duration::from_secs(20),
    );
}

/// Before: `map` and `merge` with standard output on a full disk said "No space left on
/// device", naming nothing. Now the message names standard output (exit 1, no panic).
#[test]
fn a_full_disk_on_a_studys_standard_output_is_named() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let o = Command::new(bin())
        .args(["map", "--cy", "0", "--speed", "20", "--irregularity", "ideal", "--length", "5", "--run-in", "0"])
        .stdout(std::fs::File::create("/dev/full").unwrap())
        .output()
        .unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("standard output") && !e.contains("panicked"), "{e}");
}

/// Before: a killed `map --output` left its full-size temporary beside the output forever.
/// Now a run killed after writing its rows (before the rename) leaves the old output
/// intact and its temporary behind, and the next write of that output removes it.
#[test]
fn a_killed_studys_temporary_is_removed_by_the_next_run() {
    let d = tmpdir("stale-temporary");
    let out = d.join("out.csv");
    std::fs::write(&out, "old\n").unwrap();
    let args = [
        "map",
        "--cy",
        "0,1e3",
        "--speed",
        "20",
        "--irregularity",
        "low",
        "--length",
        "20",
        "--run-in",
        "5",
        "--output",
        s(&out),
    ];
    let temps = || -> Vec<String> {
        std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .filter(|n| n.starts_with(".bogieopt-out.csv.") && n.ends_with(".tmp"))
            .collect()
    };
    let o = run_env(&args, &[("BOGIEOPT_TEST_ABORT_AFTER", "out.csv.tmp")], Duration::from_secs(120)).unwrap();
    assert!(!o.status.success(), "the hook aborts: {}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old\n", "the old output is intact");
    let left = temps();
    assert_eq!(left.len(), 1, "the killed run left its temporary: {left:?}");
    assert!(std::fs::read_to_string(d.join(&left[0])).unwrap().contains("# bogieopt-end"), "with every row");
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(temps().is_empty(), "the next run removed it: {:?}", temps());
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("# bogieopt-study"));
}

/// Second look at issue 21 (an audit of main after the first fixes):
/// - `--output /dev/stdout` with standard output on a regular file (`> f`, `>> f`) replaced
///   the file, losing what the script had written before; now it writes through the
///   process's own standard output, after what is there;
/// - a full disk while a study's rows stream out named the hidden temporary; now the output;
/// - `--plots` in a folder that cannot take a new entry failed after the work (naming no
///   flag); now before it, naming `--plots`;
/// - `--compare-output` naming the `--output` file overwrote the rows;
/// - `--resume` of a folder without a checkpoint (a run killed in its first milliseconds);
/// - `critical-speed --settle 1e9` and `--v-min 0.001` named internal parameters.
#[test]
fn the_second_look_at_outputs_and_messages() {
    use std::os::unix::fs::PermissionsExt;
    let d = tmpdir("second-look");
    let map = ["map", "--cy", "0,1e3", "--speed", "20", "--irregularity", "low", "--length", "5", "--run-in", "1"];
    // /dev/stdout into a file the shell opened: after BEFORE, before AFTER, nothing replaced.
    for (redirect, keep) in [(">", false), (">>", true)] {
        let f = d.join(format!("grp{}.txt", redirect.len()));
        std::fs::write(&f, "OLD\n").unwrap();
        let script = format!(
            "{{ echo BEFORE; {} {} --output /dev/stdout; echo AFTER; }} {redirect} {}",
            bin(),
            map.join(" "),
            s(&f)
        );
        let o = Command::new("sh").args(["-c", &script]).output().unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        let text = std::fs::read_to_string(&f).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let first = if keep { 1 } else { 0 };
        assert_eq!(keep, lines[0] == "OLD", "{redirect}: {text}");
        assert_eq!(lines[first], "BEFORE", "{text}");
        assert!(lines[first + 1].starts_with("# bogieopt-study"), "{text}");
        assert_eq!(*lines.last().unwrap(), "AFTER", "{text}");
    }
    // A full disk while the rows stream out: the output named, the old file intact, no
    // temporary left.
    let out = d.join("out.csv");
    std::fs::write(&out, "old\n").unwrap();
    let mut args: Vec<&str> = map.to_vec();
    args.extend(["--output", s(&out)]);
    let o = run_env(&args, &[("BOGIEOPT_TEST_FAIL_WRITE", "out.csv#rows")], Duration::from_secs(60)).unwrap();
    let e = stderr(&o);
    assert!(!o.status.success() && e.contains(s(&out)) && e.contains("No space left"), "{e}");
    assert!(!e.contains(".tmp"), "the temporary is not named: {e}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old\n");
    assert!(std::fs::read_dir(&d).unwrap().all(|e| !e.unwrap().file_name().to_string_lossy().ends_with(".tmp")));
    // --plots in a folder that takes no new entry (as root only /proc refuses one).
    let ro = d.join("ro");
    std::fs::create_dir_all(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    let plots = if std::fs::write(ro.join("probe"), "x").is_ok() {
        "/proc/bogieopt-plots".into()
    } else {
        s(&ro.join("pl")).to_string()
    };
    let mut args: Vec<&str> = map.to_vec();
    args.extend(["--output", s(&out), "--plots", &plots]);
    assert_user_error(&args, &["--plots", "cannot create"], Duration::from_secs(30));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old\n", "refused before the output was touched");
    // --compare-output on the --output file, also by another name.
    let mut args: Vec<&str> = map.to_vec();
    let other_name = format!("{}/./out.csv", s(&d));
    args.extend(["--output", s(&out), "--compare", "1e5,1e3,1e5", "--compare-output", &other_name]);
    assert_user_error(&args, &["--compare-output", "--output"], Duration::from_secs(30));
    // --resume of a folder without a checkpoint.
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert_user_error(
        &["optimize", "--resume", s(&empty)],
        &["holds no checkpoint.json", "--out"],
        Duration::from_secs(30),
    );
    // critical-speed settings named by their flags.
    assert_user_error(&["critical-speed", "--settle", "1e9"], &["--settle", "1e6"], Duration::from_secs(30));
    let e = assert_user_error(
        &["critical-speed", "--method", "grid", "--v-min", "0.001", "--v-max", "1"],
        &["--v-min 0.001", "raise --v-min"],
        Duration::from_secs(30),
    );
    assert!(stderr(&e).starts_with("error: --v-min"), "{}", stderr(&e));
    // Devices read as profiles and shards stop at their caps.
    assert_user_error(&["geometry", "--wheel", "/dev/zero"], &["/dev/zero"], Duration::from_secs(30));
    assert_user_error(&["merge", "/dev/zero"], &["/dev/zero", "longer than"], Duration::from_secs(60));
    // A folder, `.` and a read-only file as the output of critical-speed and geometry:
    // refused before any work, naming the flag.
    let ro_file = d.join("ro.csv");
    std::fs::write(&ro_file, "x").unwrap();
    std::fs::set_permissions(&ro_file, std::fs::Permissions::from_mode(0o444)).unwrap();
    for out in [s(&d), ".", s(&ro_file)] {
        assert_user_error(&["critical-speed", "--output", out], &["--output"], Duration::from_secs(10));
        assert_user_error(&["geometry", "--table", out], &["--table"], Duration::from_secs(10));
        assert_user_error(&["geometry", "--plot", out], &["--plot"], Duration::from_secs(10));
    }
    assert_eq!(std::fs::read_to_string(&ro_file).unwrap(), "x");
}
