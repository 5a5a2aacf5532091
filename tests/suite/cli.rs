//! The command line as a user meets it: JSON fields, exit status 2 with a message naming
//! the field for bad input, nothing half-written, batch rows in input order.

use std::path::PathBuf;
use std::process::{Command, Output};

fn bogieopt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bogieopt")).args(args).output().expect("run bogieopt")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bogieopt-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn simulate_json_has_the_documented_fields() {
    let o = bogieopt(&["simulate", "--scenario", "P4", "--length", "30", "--run-in", "10", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in
        ["wear", "comfort", "safety", "safety_limit", "status", "max_lateral_displacement", "flange_contact_fraction"]
    {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    for k in ["dt", "grid", "speed", "damping", "seed"] {
        assert!(v.get(k).is_some(), "missing echo {k}");
    }
    assert_eq!(v["speed"], 30.0);
    assert_eq!(v["grid"], "10x10");
    assert_eq!(v["status"], "ok");
    assert!((v["safety_limit"].as_f64().unwrap() - 47_794.0).abs() < 1.0);
}

#[test]
fn contact_follows_contacts_sign_convention_and_hertz_mode() {
    let o = bogieopt(&[
        "contact", "--a", "0.00427", "--b", "0.01109", "--normal", "56700", "--xi", "1e-6", "--eta", "0", "--spin",
        "0", "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let fx = v["fx"].as_f64().unwrap();
    // Linear theory: Fx = −G a b C11 ξ (×1.005 at 10 strips); G = 210 GPa / 2.56.
    let lin = -8.203125e10 * 0.00427 * 0.01109 * v["c11"].as_f64().unwrap() * 1e-6 * 1.005;
    assert!(fx < 0.0 && (fx / lin - 1.0).abs() < 2e-3, "fx {fx} vs {lin}");
    let o = bogieopt(&["contact", "--hertz", "--normal", "56715", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((v["a"].as_f64().unwrap() - 4.27e-3).abs() < 0.02e-3);
    assert!((v["b"].as_f64().unwrap() - 11.09e-3).abs() < 0.02e-3);
}

#[test]
fn bad_input_exits_2_naming_the_field() {
    let d = tmpdir("bad");
    let bad_toml = d.join("bad.toml");
    std::fs::write(&bad_toml, "[contact\nmu = 0.2\n").unwrap();
    let neg_toml = d.join("neg.toml");
    std::fs::write(&neg_toml, "[flange]\ngap = -1\n").unwrap();
    let flange_toml = d.join("flange.toml");
    std::fs::write(&flange_toml, "[bogie]\nflange_mu = 2\n").unwrap();
    let gauge_toml = d.join("gauge.toml");
    std::fs::write(&gauge_toml, "[profiles]\ngauge = 3.0\n").unwrap();
    let ramp_toml = d.join("ramp.toml");
    std::fs::write(&ramp_toml, "[integration]\nspeed_ramp = 0.5\n").unwrap();
    let wheel_toml = d.join("wheel.toml");
    std::fs::write(&wheel_toml, "[profiles]\nwheel = \"no/such.prw\"\n").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["simulate", "--config", gauge_toml.to_str().unwrap()], "profiles.gauge"),
        (vec!["simulate", "--config", ramp_toml.to_str().unwrap()], "integration.speed_ramp"),
        (vec!["simulate", "--geometry", "profile", "--config", wheel_toml.to_str().unwrap()], "profiles.wheel"),
        (vec!["critical-speed", "--ramp", "0"], "--ramp"),
        (vec!["critical-speed", "--ramp", "0.02"], "--ramp"),
        (vec!["simulate", "--damping", "-1,1e3,1e5"], "CX"),
        (vec!["simulate", "--damping", "1e5,NaN,1e5"], "CY"),
        (vec!["simulate", "--damping", "1e5,1e3,9e5"], "damping.cz"),
        (vec!["simulate", "--scenario", "P9"], "P9"),
        (vec!["simulate", "--grid", "0x10"], "grid"),
        (vec!["simulate", "--speed", "-3"], "-3"),
        (vec!["simulate", "--irregularity", "medium"], "medium"),
        (vec!["simulate", "--config", bad_toml.to_str().unwrap()], "TOML"),
        (vec!["simulate", "--config", neg_toml.to_str().unwrap()], "flange.gap"),
        (vec!["simulate", "--backend", "cuda"], "cuda"),
        (vec!["simulate", "--precision", "f64"], "--precision"),
        (vec!["simulate", "--adapter", "0"], "--adapter"),
        (vec!["optimize", "--pop", "2", "--out", d.to_str().unwrap()], "--pop"),
        (vec!["optimize", "--stability-threshold", "0.1", "--out", d.to_str().unwrap()], "--stability-threshold"),
        (vec!["optimize", "--stability-threshold", "-1e-3", "--out", d.to_str().unwrap()], "--stability-threshold"),
        (vec!["simulate", "--config", flange_toml.to_str().unwrap()], "bogie.flange_mu"),
    ];
    for (args, needle) in cases {
        let o = bogieopt(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: `{}` lacks `{needle}`", stderr(&o));
    }
}

/// `simulate --plots DIR`: the trace chart as PNG and SVG, every body of the model named
/// in it (the bogie: both wheelsets and the frame) with the flange clearance and the
/// evaluated window; only with the scalar reference (it records the trace), and not into
/// a file (exit 2 before any work, naming the flag).
#[test]
fn simulate_plots_the_trace_of_every_body() {
    let d = tmpdir("simulate-plots");
    for (model, bodies) in
        [("wheelset", vec!["wheelset"]), ("bogie", vec!["leading wheelset", "trailing wheelset", "frame"])]
    {
        let dir = d.join(model);
        let o = bogieopt(&[
            "simulate",
            "--scenario",
            "P3",
            "--model",
            model,
            "--length",
            "20",
            "--run-in",
            "5",
            "--plots",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let png = std::fs::read(dir.join("trace.png")).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "a PNG");
        let svg = std::fs::read_to_string(dir.join("trace.svg")).unwrap();
        for label in bodies.iter().chain(&["flange clearance", "evaluated window", "wear number"]) {
            assert!(svg.contains(label), "{model}: no {label} in the chart");
        }
        assert_eq!(svg.contains("trailing wheelset"), model == "bogie");
    }
    let o = bogieopt(&["simulate", "--backend", "simd", "--plots", d.join("x").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--plots") && stderr(&o).contains("scalar"), "{}", stderr(&o));
    let file = d.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let o = bogieopt(&["simulate", "--plots", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--plots"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x", "the file is left alone");
}

/// `batch --model bogie` appends the bogie's per-body columns (`study::record::BOGIE_COLS`):
/// the wheelsets' parts of Γw add up to `wear_N` bit for bit, the larger wheelset's Γs is
/// `safety_N`, the larger wheelset's max |y| is `max_lateral_displacement_m`, and each
/// row agrees with the same candidate's `--json` bodies; the wheelset model's CSV has
/// none of these columns.
#[test]
fn batch_csv_of_the_bogie_carries_each_bodys_numbers() {
    let d = tmpdir("batch-bogie");
    let input = d.join("in.csv");
    std::fs::write(&input, "scenario,cx,cy,cz,speed,seed\nP3,1e5,1e3,1e5,30,1\nP1,2e5,5e3,1e5,40,2\n").unwrap();
    let run = |extra: &[&str]| {
        let o = bogieopt(
            &[&["batch", "--input", input.to_str().unwrap(), "--length", "20", "--run-in", "5"], extra].concat(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        String::from_utf8(o.stdout).unwrap()
    };
    let csv = run(&["--model", "bogie"]);
    let lines: Vec<&str> = csv.lines().collect();
    let head: Vec<&str> = lines[0].split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}: {head:?}"));
    let json: serde_json::Value = serde_json::from_str(&run(&["--model", "bogie", "--json"])).unwrap();
    for (i, line) in lines[1..].iter().enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let x = |name: &str| f[col(name)].parse::<f64>().unwrap();
        assert_eq!(x("lead_wear_N") + x("trail_wear_N"), x("wear_N"), "row {i}");
        assert_eq!(x("lead_wear_flange_N") + x("trail_wear_flange_N"), x("wear_flange_N"), "row {i}");
        assert_eq!(x("lead_safety_N").max(x("trail_safety_N")), x("safety_N"), "row {i}");
        assert_eq!(x("lead_max_y_m").max(x("trail_max_y_m")), x("max_lateral_displacement_m"), "row {i}");
        let r = &json["results"][i];
        assert_eq!(x("trail_wear_N"), r["wheelsets"][1]["wear"].as_f64().unwrap(), "row {i}");
        assert_eq!(x("lead_mean_yaw_rad"), r["wheelsets"][0]["yaw"]["mean"].as_f64().unwrap(), "row {i}");
        assert_eq!(x("frame_max_y_m"), r["frame"]["y"]["max"].as_f64().unwrap(), "row {i}");
        assert!(x("frame_max_y_m") > 0.0, "row {i}: the frame moves");
    }
    let wheelset = run(&[]);
    assert!(!wheelset.lines().next().unwrap().contains("lead_wear_N"), "{wheelset}");
}

#[test]
fn batch_keeps_input_order_reports_bad_rows_and_writes_atomically() {
    let d = tmpdir("batch");
    let input = d.join("in.csv");
    std::fs::write(&input, "scenario,cx,cy,cz,speed,seed,contact.mu\nP2,1e5,1e3,1e5,40,1,0.15\nP1,2e5,0,1e5,50,2,0.3\nP5,1e5,1e3,0,20,1,0.15\n").unwrap();
    let out = d.join("out.csv");
    let o = bogieopt(&[
        "batch",
        "--input",
        input.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--length",
        "20",
        "--run-in",
        "5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows.len(), 4);
    assert!(rows[1].starts_with("P2,") && rows[2].starts_with("P1,") && rows[3].starts_with("P5,"), "{text}");
    // Tangent track wears least; every row ran.
    let wear = |r: &str| r.split(',').nth(7).unwrap().parse::<f64>().unwrap();
    assert!(wear(rows[2]) < wear(rows[1]) && wear(rows[2]) < wear(rows[3]));
    // JSON mode, same order.
    let o = bogieopt(&[
        "batch",
        "--input",
        input.to_str().unwrap(),
        "--json",
        "--length",
        "20",
        "--run-in",
        "5",
        "--backend",
        "scalar",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["results"].as_array().unwrap().len(), 3);
    assert_eq!(v["results"][1]["input"]["scenario"], "P1");
    // A malformed row names its line and column, exits 2 and writes nothing.
    std::fs::write(&input, "scenario,cx,cy,cz,speed,seed\nP2,1e5,1e3,1e5,40,1\nP1,abc,0,1e5,50,2\n").unwrap();
    let out2 = d.join("out2.csv");
    let o = bogieopt(&["batch", "--input", input.to_str().unwrap(), "--output", out2.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("line 3") && stderr(&o).contains("cx"), "{}", stderr(&o));
    assert!(!out2.exists());
    std::fs::write(&input, "scenario,cx,cy,cz,speed,seed,contact.muu\nP2,1e5,1e3,1e5,40,1,0.2\n").unwrap();
    let o = bogieopt(&["batch", "--input", input.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("contact.muu"), "{}", stderr(&o));
}

#[test]
fn trace_is_written_whole() {
    let d = tmpdir("trace");
    let t = d.join("trace.csv");
    let o =
        bogieopt(&["simulate", "--scenario", "P3", "--length", "20", "--run-in", "0", "--trace", t.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&t).unwrap();
    let header = text.lines().next().unwrap();
    for c in ["t_s", "y_m", "psi_rad", "xi_L", "N_R_N", "Fx_L_N", "Fy_R_N", "Tgamma_L_N", "sumY_N"] {
        assert!(header.split(',').any(|h| h == c), "missing column {c}");
    }
    // 20 m + 0.3 s tail at 40 m/s, a row every 2 ms: 0.8 s / 2 ms = 400 rows.
    let rows = text.lines().count() - 1;
    assert!((395..=405).contains(&rows), "{rows} rows");
    // No temporary files left beside it.
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(left.is_empty());
}

/// A killed `optimize` resumes from its last checkpoint to the result of an uninterrupted
/// run (bit for bit: the summaries' designs and objectives are equal).
#[test]
fn killed_optimize_resumes_to_the_same_result() {
    let d = tmpdir("resume");
    let (a, b) = (d.join("straight"), d.join("killed"));
    let args = |out: &PathBuf| -> Vec<String> {
        [
            "optimize",
            "--scenario",
            "P4",
            "--pop",
            "4",
            "--generations",
            "40",
            "--length",
            "10",
            "--run-in",
            "5",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([out.to_str().unwrap().to_string()])
        .collect()
    };
    let o = Command::new(env!("CARGO_BIN_EXE_bogieopt")).args(args(&a)).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let mut child = Command::new(env!("CARGO_BIN_EXE_bogieopt"))
        .args(args(&b))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until a checkpoint from the middle of the run exists, then kill the process.
    let ck = b.join("checkpoint.json");
    let start = std::time::Instant::now();
    let mut killed_mid_run = false;
    while start.elapsed().as_secs() < 60 {
        if let Ok(text) = std::fs::read_to_string(&ck) {
            let v: serde_json::Value = match serde_json::from_str(&text) {
                Ok(v) => v,
                Err(_) => panic!("a checkpoint is never half-written"),
            };
            let gen = v["scenarios"][0]["current"]["state"]["Nsga2"]["generation"].as_u64();
            if gen.is_some_and(|g| g >= 3) {
                child.kill().unwrap();
                killed_mid_run = true;
                break;
            }
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let _ = child.wait();
    assert!(killed_mid_run, "the run ended before it could be interrupted; lengthen it");
    assert!(!b.join("summary.json").exists());
    let o = bogieopt(&["optimize", "--resume", b.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let read = |p: &PathBuf| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p.join("summary.json")).unwrap()).unwrap()
    };
    let (sa, sb) = (read(&a), read(&b));
    for k in ["v_max", "d_star", "initial", "optimized", "improvement_percent"] {
        assert_eq!(sa[k], sb[k], "{k}");
    }
    // The front, the final population and the per-generation history (issue 20: a
    // resumed history neither repeats nor loses the generation it resumed at).
    for f in ["front.csv", "population.csv", "history.csv"] {
        assert_eq!(std::fs::read_to_string(a.join(f)).unwrap(), std::fs::read_to_string(b.join(f)).unwrap(), "{f}");
    }
}

/// Issue 20 (what Python's `optimize` returns): `history.csv` has one row per generation
/// 0..=G at every speed tried, NSGA-II evaluating one population per generation, and
/// the least feasible Γw never rising (NSGA-II is elitist: the feasible member of least
/// Γw is in the first front and survives); `population.csv` holds the final population at
/// V*, whose rank-0 members are the designs of `front.csv`, in order, with every
/// constraint g ≤ 0 exactly where `front.csv` calls the design feasible.
#[test]
fn optimize_writes_the_final_population_and_the_history() {
    let d = tmpdir("population");
    let (pop, gens) = (6usize, 4usize);
    let (p, g) = (pop.to_string(), gens.to_string());
    let o = bogieopt(&[
        "optimize",
        "--scenario",
        "P4",
        "--pop",
        &p,
        "--generations",
        &g,
        "--length",
        "10",
        "--run-in",
        "5",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = |f: &str| -> (Vec<String>, Vec<Vec<String>>) {
        let t = std::fs::read_to_string(d.join(f)).unwrap();
        let mut lines = t.lines();
        let head = lines.next().unwrap().split(',').map(String::from).collect();
        (head, lines.map(|l| l.split(',').map(String::from).collect()).collect())
    };
    let (hh, hist) = table("history.csv");
    let col = |h: &[String], n: &str| h.iter().position(|c| c == n).unwrap_or_else(|| panic!("no column {n}"));
    let (gc, ec, bc, sc) =
        (col(&hh, "generation"), col(&hh, "evaluations"), col(&hh, "best_wear_N"), col(&hh, "speed_m_s"));
    let mut speeds: Vec<&str> = hist.iter().map(|r| r[sc].as_str()).collect();
    speeds.dedup();
    assert!(!speeds.is_empty());
    for v in &speeds {
        let rows: Vec<&Vec<String>> = hist.iter().filter(|r| &r[sc] == v).collect();
        assert_eq!(rows.len(), gens + 1, "speed {v}: generations 0..={gens}");
        let mut last = f64::INFINITY;
        for (k, r) in rows.iter().enumerate() {
            assert_eq!(r[gc].parse::<usize>().unwrap(), k);
            assert_eq!(r[ec].parse::<usize>().unwrap(), pop * (k + 1), "one population per generation");
            let w: f64 = r[bc].parse().unwrap();
            if w.is_finite() {
                assert!(w <= last, "speed {v} generation {k}: best Γw rose from {last} to {w}");
                last = w;
            }
        }
    }
    let (ph, popu) = table("population.csv");
    let (fh, front) = table("front.csv");
    assert_eq!(popu.len(), pop, "the final population");
    let rank = col(&ph, "rank");
    let first: Vec<&Vec<String>> = popu.iter().filter(|r| r[rank] == "0").collect();
    assert_eq!(first.len(), front.len());
    let gcols: Vec<usize> = ph.iter().enumerate().filter(|(_, c)| c.starts_with("g_")).map(|(i, _)| i).collect();
    assert_eq!(gcols.len(), 2, "safety and instability (no wear or comfort maximum given)");
    for (m, f) in first.iter().zip(&front) {
        assert_eq!(m[2..5], f[2..5], "the same dampers");
        let ok = gcols.iter().all(|&k| m[k].parse::<f64>().unwrap() <= 0.0);
        let status_ok = f[col(&fh, "status")] == "ok";
        assert_eq!(ok && status_ok, f[col(&fh, "feasible")] == "true", "{m:?} / {f:?}");
        // The objective the optimiser minimised is the front's Γw.
        assert_eq!(m[col(&ph, "f_wear_N")], f[col(&fh, "wear_N")]);
    }
}

/// `geometry --conicity` (issue 22) on the EN 15302 case E5 (R-UIC 519-A wheels of 920 and
/// 918 mm on the S-UIC 519-A rail, plain-column files): the JSON curve at the default
/// amplitudes (0.5 to 7.5 mm) by the standard's method, within the standard's tolerance of
/// its tabulated reference at 3 mm (0.261, ±0.05; `tests/data/en15302/ben_E5.dat`), the CSV
/// and the chart; bad values exit 2 naming the flag before anything is written.
#[test]
fn geometry_conicity_of_an_asymmetric_reference_case() {
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/en15302");
    let (wheel, rail) = (data.join("RUIC519A.dat"), data.join("SUIC519A.dat"));
    let d = tmpdir("conicity");
    let (csv, png) = (d.join("c.csv"), d.join("c.png"));
    let args = |extra: &[&str]| {
        let mut v: Vec<String> = ["geometry", "--wheel", wheel.to_str().unwrap(), "--rail", rail.to_str().unwrap()]
            .iter()
            .map(|s| s.to_string())
            .collect();
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let run = |extra: &[&str]| {
        let a = args(extra);
        bogieopt(&a.iter().map(|s| s.as_str()).collect::<Vec<_>>())
    };
    let o = run(&[
        "--radius-left",
        "0.459",
        "--radius-right",
        "0.46",
        "--conicity",
        "--json",
        "--conicity-csv",
        csv.to_str().unwrap(),
        "--conicity-plot",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &v["conicity"];
    assert_eq!((c["method"].as_str(), c["delta_r"].as_str()), (Some("en15302"), Some("standard")));
    let pts = c["points"].as_array().unwrap();
    assert_eq!(pts.len(), 15);
    let at3 = pts.iter().find(|p| (p["amplitude"].as_f64().unwrap() - 0.003).abs() < 1e-12).unwrap();
    let t = at3["tan_gamma_e"].as_f64().unwrap();
    assert!((t - 0.261).abs() <= 0.05, "{t}");
    // The smaller left wheel: the oscillation is centred left of the track centre.
    assert!(c["equilibrium"].as_f64().unwrap() > 1e-3, "{c}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("amplitude,tan_gamma_e,y_left,y_right,centre\n") && text.lines().count() == 16, "{text}");
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    for (extra, flag) in [
        (vec!["--radius-left", "-1", "--conicity"], "--radius-left"),
        (vec!["--radius-left", "0.9", "--conicity"], "--radius-left"),
        (vec!["--amplitudes", "0.001,0", "--conicity"], "--amplitudes"),
        (vec!["--amplitudes", "0.02", "--conicity"], "--amplitudes"),
        (vec!["--wheel-left", "/nonexistent/w.dat", "--conicity"], "--wheel-left"),
        (vec!["--conicity-csv", "/nonexistent/x.csv"], "--conicity-csv"),
        (vec!["--conicity-plot", d.to_str().unwrap()], "--conicity-plot"),
        (vec!["--flange-back", "1.5"], "--flange-back"),
    ] {
        let o = run(&extra);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(flag), "{extra:?}: {}", stderr(&o));
    }
}

/// `stability`: the JSON's critical speed lies where the CSV's least damping ratio
/// (rank 0) changes sign, its mode is the one at that speed, the chart is written; bad
/// speeds, creep laws and scenarios exit 2 naming the flag, before any file is written.
#[test]
fn stability_outputs_agree_and_bad_input_is_refused() {
    let d = tmpdir("stability");
    let csv = d.join("modes.csv");
    let plots = d.join("plots");
    let o = bogieopt(&[
        "stability",
        "--geometry",
        "conicity",
        "--speeds",
        "lin:20:60:9",
        "--json",
        "--output",
        csv.to_str().unwrap(),
        "--plots",
        plots.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let vc = v["critical_speed"].as_f64().expect("the conicity geometry hunts below 60 m/s");
    assert_eq!(v["points"].as_array().unwrap().len(), 9);
    assert_eq!(v["units"]["critical_speed"], "m/s");
    let text = std::fs::read_to_string(&csv).unwrap();
    let least: Vec<(f64, f64)> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[1] == "0")
        .map(|f| (f[0].parse().unwrap(), f[4].parse().unwrap()))
        .collect();
    assert_eq!(least.len(), 9);
    let i = least.iter().position(|&(_, z)| z < 0.0).expect("unstable at 60 m/s");
    assert!(i > 0 && least[i - 1].0 < vc && vc < least[i].0, "{vc} outside {:?} .. {:?}", least[i - 1], least[i]);
    assert!(v["critical_mode"]["damping_ratio"].as_f64().unwrap().abs() < 1e-4);
    let png = std::fs::read(plots.join("stability.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    // The bogie: 15 coordinates in every shape and the CSV's header, named by body.
    let o = bogieopt(&[
        "stability",
        "--model",
        "bogie",
        "--geometry",
        "conicity",
        "--speeds",
        "20,40",
        "--json",
        "--output",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["model"], "bogie");
    let shape = v["points"][0]["least_damped"]["shape"].as_object().unwrap();
    assert_eq!(shape.len(), 15);
    assert!(shape.contains_key("frame yaw") && shape.contains_key("trailing roll"));
    let header = std::fs::read_to_string(&csv).unwrap().lines().next().unwrap().to_string();
    assert_eq!(header.split(',').count(), 7 + 15, "{header}");
    assert!(header.contains("shape_leading_lateral"));
    for (args, flag) in [
        (vec!["--speeds", "30,20"], "--speeds"),
        (vec!["--speeds", "lin:0:10:3"], "--speeds"),
        (vec!["--speeds", "0"], "--speeds"),
        (vec!["--creep", "quadratic"], "--creep"),
        (vec!["--scenario", "P9"], "P9"),
        (vec!["--geometry", "cone"], "--geometry"),
        (vec!["--model", "train"], "--model"),
    ] {
        let out = d.join("bad.csv");
        let mut a = vec!["stability", "--output", out.to_str().unwrap()];
        a.extend(args.iter().copied());
        let o = bogieopt(&a);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(flag), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?} wrote its output");
    }
}

/// Issue 21: `optimize --seeds K` runs the optimisation with K optimiser seeds, each the
/// run that `--seed N` alone gives (the same d*, bit for bit), and reports their spread:
/// the mean and sample sd of Γw(d*) equal a hand computation over the seeds' summaries.
/// A rerun keeps the finished seeds; a seed folder of another run and K = 0 are refused.
#[test]
fn optimize_seeds_reports_the_spread_of_the_seeds_runs() {
    let d = tmpdir("seeds");
    let common =
        ["optimize", "--scenario", "P4", "--pop", "4", "--generations", "3", "--length", "10", "--run-in", "5"];
    let out = d.join("noise");
    let with = |extra: &[&str]| -> Vec<String> { common.iter().chain(extra).map(|s| s.to_string()).collect() };
    let args = with(&["--seeds", "3", "--seed", "4", "--out", out.to_str().unwrap()]);
    let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let o = bogieopt(&a);
    assert!(o.status.success(), "{}", stderr(&o));
    let json =
        |p: PathBuf| -> serde_json::Value { serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap() };
    let seeds = json(out.join("seeds.json"));
    assert_eq!(seeds["seeds"], serde_json::json!([4, 5, 6]));
    let sp = &seeds["scenarios"][0];
    assert_eq!(sp["scenario"], "P4");
    // Seed 5 alone, in its own folder: the same run as seed-5/.
    let alone = d.join("alone");
    let args5 = with(&["--seed", "5", "--out", alone.to_str().unwrap()]);
    let o = bogieopt(&args5.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(json(alone.join("summary.json"))["d_star"], json(out.join("seed-5/summary.json"))["d_star"]);
    // The spread by hand from the three summaries.
    let wears: Vec<f64> = (4..=6)
        .filter_map(|s| json(out.join(format!("seed-{s}/summary.json")))["optimized"]["wear"].as_f64())
        .collect();
    assert_eq!(sp["feasible"].as_u64(), Some(wears.len() as u64));
    assert!(wears.len() >= 2, "at least two seeds find a feasible design: {wears:?}");
    let n = wears.len() as f64;
    let mean = wears.iter().sum::<f64>() / n;
    let sd = (wears.iter().map(|w| (w - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let w = &sp["wear"];
    assert!((w["mean"].as_f64().unwrap() - mean).abs() <= 1e-12 * mean, "{w} vs {mean}");
    assert!((w["std"].as_f64().unwrap() - sd).abs() <= 1e-9 * mean + 1e-15, "{w} vs {sd}");
    let md = std::fs::read_to_string(out.join("seeds.md")).unwrap();
    assert!(md.contains("| P4 | 5 |"), "{md}");
    // A rerun keeps every finished seed: the same spread.
    let before = std::fs::read_to_string(out.join("seeds.json")).unwrap();
    let o = bogieopt(&a);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(out.join("seeds.json")).unwrap(), before);
    // Another run's folder in the way, and K = 0: exit 2 naming the flag, before any work.
    let mut other = with(&["--seeds", "3", "--seed", "4", "--out", out.to_str().unwrap()]);
    other[4] = "6".into(); // --pop 6
    assert_eq!(other[3], "--pop");
    let o = bogieopt(&other.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--seeds") && stderr(&o).contains("seed-4"), "{}", stderr(&o));
    for k in ["0", "-1", "x", "1001"] {
        let bad = with(&["--seeds", k, "--out", d.join("bad").to_str().unwrap()]);
        let o = bogieopt(&bad.iter().map(|s| s.as_str()).collect::<Vec<_>>());
        assert_eq!(o.status.code(), Some(2), "--seeds {k}: {}", stderr(&o));
        assert!(stderr(&o).contains(&format!("--seeds {k}")), "{}", stderr(&o));
    }
}
