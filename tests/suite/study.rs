//! The studies as a user runs them: `montecarlo` realisation k is the `batch` row with
//! that seed and realisation; the same numbers on any block size and thread count; shards
//! merged give the unsharded file byte for byte (CSV and JSON); `merge` refuses missing,
//! duplicate and foreign shards; bad factor values exit with status 2 naming the flag.
//! Runs are short (tens of metres of track) to keep the test quick.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bogieopt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bogieopt")).args(args).output().expect("run bogieopt")
}

fn ok(args: &[&str]) -> Output {
    let o = bogieopt(args);
    assert!(o.status.success(), "bogieopt {}: {}", args.join(" "), String::from_utf8_lossy(&o.stderr));
    o
}

fn refused(args: &[&str]) -> String {
    let o = bogieopt(args);
    assert_eq!(
        o.status.code(),
        Some(2),
        "bogieopt {} should exit 2: {}",
        args.join(" "),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bogieopt-study-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// A small map: 2 levels x 2 speeds x 3 Cy = 12 points on 25 m of track.
const MAP: &[&str] =
    &["map", "--irregularity", "low,high", "--speed", "20,40", "--cy", "0,1e4,1e5", "--length", "25", "--run-in", "5"];

#[test]
fn montecarlo_realisation_k_is_the_batch_row_with_that_seed_and_realisation() {
    let d = tmpdir("mc-batch");
    let mc = d.join("mc.csv");
    let common = ["--scenario", "P2", "--length", "20", "--run-in", "5"];
    let mut args = vec!["montecarlo", "--realisations", "3", "--seed", "7", "--damping", "2e5,3e4,5e4", "--output"];
    let mcs = s(&mc);
    args.push(&mcs);
    args.extend(common);
    ok(&args);
    let input = d.join("in.csv");
    let speed = "50"; // P2's speed (paper Table 3)
    let mut rows = String::from("scenario,cx,cy,cz,speed,seed,realisation\n");
    for k in 0..3 {
        rows.push_str(&format!("P2,200000,30000,50000,{speed},7,{k}\n"));
    }
    std::fs::write(&input, rows).unwrap();
    let o = ok(&["batch", "--input", &s(&input), "--length", "20", "--run-in", "5"]);
    let batch = String::from_utf8(o.stdout).unwrap();
    let batch_rows: Vec<&str> = batch.lines().skip(1).collect();
    let mc_text = read(&mc);
    let mc_rows: Vec<&str> = mc_text.lines().skip(2).filter(|l| !l.starts_with('#')).collect();
    assert_eq!(mc_rows.len(), 3);
    // Same columns, same order, same shortest round-trip numbers: equal text is equal bits.
    assert_eq!(mc_text.lines().nth(1).unwrap(), batch.lines().next().unwrap(), "header columns");
    for k in 0..3 {
        assert_eq!(mc_rows[k], batch_rows[k], "realisation {k}");
    }
    // And the realisations differ from each other (the track really changes with k).
    assert_ne!(mc_rows[0].split(',').nth(7), mc_rows[1].split(',').nth(7));
}

#[test]
fn montecarlo_numbers_do_not_depend_on_block_size_or_threads() {
    let d = tmpdir("mc-blocks");
    let (a, b) = (d.join("a.json"), d.join("b.json"));
    let base = ["montecarlo", "--realisations", "10", "--length", "15", "--run-in", "5", "--json"];
    let run = |out: &Path, block: &str, threads: &str, backend: &str| {
        let mut v: Vec<&str> = base.to_vec();
        let o = s(out);
        v.extend(["--block", block, "--threads", threads, "--backend", backend, "--output", &o]);
        String::from_utf8(ok(&v).stdout).unwrap()
    };
    let sa = run(&a, "3", "1", "simd");
    let sb = run(&b, "10", "2", "simd");
    assert_eq!(read(&a), read(&b), "per-realisation rows");
    assert_eq!(sa, sb, "summary");
    let v: serde_json::Value = serde_json::from_str(&sa).unwrap();
    for k in ["wear", "comfort", "safety"] {
        for f in ["mean", "std", "p5", "p50", "p95"] {
            assert!(v[k][f].is_number(), "{k}.{f}");
        }
        let (lo, hi, m) =
            (v[k]["ci95"][0].as_f64().unwrap(), v[k]["ci95"][1].as_f64().unwrap(), v[k]["mean"].as_f64().unwrap());
        assert!(lo < m && m < hi, "{k}: the mean lies inside its interval");
        assert!(v[k]["p5"].as_f64().unwrap() <= v[k]["p50"].as_f64().unwrap());
    }
    let p = v["exceedance_probability"].as_f64().unwrap();
    let ci = &v["exceedance_probability_ci95"];
    assert!(ci[0].as_f64().unwrap() <= p && p <= ci[1].as_f64().unwrap());
    // The f32 backend gives its own numbers, but the same ones on any block size too.
    let (c, e) = (d.join("c.csv"), d.join("e.csv"));
    run(&c, "4", "2", "simd-f32");
    run(&e, "10", "1", "simd-f32");
    assert_eq!(read(&c), read(&e));
}

#[test]
fn map_shards_merge_into_the_unsharded_file_byte_for_byte() {
    let d = tmpdir("map-merge");
    for ext in ["csv", "json"] {
        let whole = d.join(format!("whole.{ext}"));
        let mut v = MAP.to_vec();
        let w = s(&whole);
        v.extend(["--output", &w]);
        ok(&v);
        let mut shards = Vec::new();
        // Out of order on the command line on purpose.
        for i in [3, 1, 2] {
            let f = d.join(format!("shard{i}.{ext}"));
            let mut v = MAP.to_vec();
            let (sh, fs) = (format!("{i}/3"), s(&f));
            v.extend(["--shard", &sh, "--output", &fs, "--block", "2"]);
            ok(&v);
            shards.push(fs);
        }
        let merged = d.join(format!("merged.{ext}"));
        let m = s(&merged);
        let mut args = vec!["merge", "--output", &m];
        args.extend(shards.iter().map(|x| x.as_str()));
        ok(&args);
        assert_eq!(read(&merged), read(&whole), "{ext}");
        // Shards written as CSV merge into the unsharded JSON too (the numbers round-trip).
        if ext == "json" {
            let m2 = d.join("from_csv.json");
            let m2s = s(&m2);
            let csvs: Vec<String> = (1..=3).map(|i| s(&d.join(format!("shard{i}.csv")))).collect();
            let mut args = vec!["merge", "--output", &m2s];
            args.extend(csvs.iter().map(|x| x.as_str()));
            ok(&args);
            assert_eq!(read(&m2), read(&whole));
        }
    }
    // The whole map is the 12 points in the documented order: cy fastest, then speed.
    let t = read(&d.join("whole.csv"));
    let rows: Vec<Vec<&str>> =
        t.lines().skip(2).filter(|l| !l.starts_with('#')).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 12);
    assert_eq!((rows[1][2], rows[1][4], rows[1][6]), ("10000", "20", "low"));
    assert_eq!((rows[3][2], rows[3][4], rows[3][6]), ("0", "40", "low"));
    assert_eq!(rows[6][6], "high");
}

#[test]
fn montecarlo_shards_merge_into_the_unsharded_run() {
    let d = tmpdir("mc-merge");
    let base = ["montecarlo", "--realisations", "7", "--length", "15", "--run-in", "5", "--json"];
    let whole = d.join("whole.csv");
    let mut v = base.to_vec();
    let w = s(&whole);
    v.extend(["--output", &w]);
    let summary = String::from_utf8(ok(&v).stdout).unwrap();
    let mut files = Vec::new();
    for i in 1..=2 {
        let f = s(&d.join(format!("s{i}.csv")));
        let mut v = base.to_vec();
        let sh = format!("{i}/2");
        v.extend(["--shard", &sh, "--output", &f]);
        ok(&v);
        files.push(f);
    }
    let merged = s(&d.join("merged.csv"));
    let o = ok(&["merge", "--json", "--output", &merged, &files[1], &files[0]]);
    assert_eq!(read(Path::new(&merged)), read(&whole));
    assert_eq!(String::from_utf8(o.stdout).unwrap(), summary, "the merged summary is the unsharded one");
}

#[test]
fn merge_refuses_missing_duplicate_foreign_and_truncated_shards() {
    let d = tmpdir("refuse");
    let mk = |name: &str, shard: &str, extra: &[&str]| -> String {
        let f = s(&d.join(name));
        let mut v = MAP.to_vec();
        v.extend(["--shard", shard, "--output", &f]);
        v.extend(extra);
        ok(&v);
        f
    };
    let a = mk("a.csv", "1/2", &[]);
    let b = mk("b.csv", "2/2", &[]);
    let e = refused(&["merge", &a]);
    assert!(e.contains("missing 1 of 2 shards: 2/2"), "{e}");
    let e = refused(&["merge", &a, &b, &a]);
    assert!(e.contains("both shard 1/2"), "{e}");
    let other = mk("other.csv", "2/2", &["--dt", "0.00025"]);
    let e = refused(&["merge", &a, &other]);
    assert!(e.contains("different studies") && e.contains("params_fnv1a"), "{e}");
    let three = mk("three.csv", "2/3", &[]);
    let e = refused(&["merge", &a, &three]);
    assert!(e.contains("shard of 2") && e.contains("2/3"), "{e}");
    let cut = d.join("cut.csv");
    let text = read(Path::new(&b));
    let keep: Vec<&str> = text.lines().collect();
    // The last row cut, the end check kept; and the end check cut too.
    let (rows, end) = (&keep[..keep.len() - 2], keep[keep.len() - 1]);
    std::fs::write(&cut, rows.join("\n") + "\n" + end + "\n").unwrap();
    let e = refused(&["merge", &a, &s(&cut)]);
    assert!(e.contains("counts 6 rows, the file holds 5"), "{e}");
    std::fs::write(&cut, rows.join("\n") + "\n").unwrap();
    let e = refused(&["merge", &a, &s(&cut)]);
    assert!(e.contains("has no end check"), "{e}");
    // Issue 21: a hand-edited result, and a shard of another study relabelled with this
    // study's id (its rows kept), are refused; before, both merged.
    let edited = d.join("edited.csv");
    let row = keep[3];
    let fields: Vec<&str> = row.split(',').collect();
    let wear = fields[8];
    let forged_row = row.replacen(&format!(",{wear},"), &format!(",{},", wear.parse::<f64>().unwrap() * 0.9), 1);
    assert_ne!(forged_row, row);
    std::fs::write(&edited, text.replacen(row, &forged_row, 1)).unwrap();
    let e = refused(&["merge", &a, &s(&edited)]);
    assert!(e.contains("edited.csv") && e.contains("do not match its end check"), "{e}");
    let relabelled = d.join("relabelled.csv");
    let id_of = |t: &str| t.split("\"id\":\"").nth(1).unwrap()[..16].to_string();
    let other_text = read(Path::new(&other));
    std::fs::write(&relabelled, other_text.replacen(&id_of(&other_text), &id_of(&text), 1)).unwrap();
    let e = refused(&["merge", &a, &s(&relabelled)]);
    assert!(e.contains("is not the hash of its spec"), "{e}");
    let junk = d.join("junk.csv");
    std::fs::write(&junk, "scenario,cx\nP1,1\n").unwrap();
    assert!(refused(&["merge", &s(&junk)]).contains("bogieopt-study"));
}

#[test]
fn bad_study_input_names_the_flag_and_exits_2() {
    let e = refused(&["map", "--cy", "log:0:1e5:3"]);
    assert!(e.contains("--cy") && e.contains("LO > 0"), "{e}");
    let e = refused(&["map", "--cx", "1e5,9e5"]);
    assert!(e.contains("--cx 900000") && e.contains("500000"), "{e}");
    let e = refused(&["map", "--irregularity", "ideal,bumpy"]);
    assert!(e.contains("--irregularity bumpy"), "{e}");
    let e = refused(&["map", "--shard", "5/4"]);
    assert!(e.contains("--shard") && e.contains("1 <= I <= N"), "{e}");
    let e = refused(&["montecarlo", "--realisations", "0"]);
    assert!(e.contains("--realisations 0"), "{e}");
    let e = refused(&["montecarlo", "--realisations", "3", "--scenario", "P7"]);
    assert!(e.contains("P7"), "{e}");
}

#[test]
fn map_plots_and_json_rows_have_the_batch_shape() {
    let d = tmpdir("plots");
    let mut v = MAP.to_vec();
    let p = s(&d);
    v.extend(["--plots", &p, "--json"]);
    let o = ok(&v);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = &j["results"][0];
    for k in ["scenario", "cx", "cy", "cz", "speed", "seed", "track.vertical", "track.lateral_amplitude"] {
        assert!(r["input"][k].is_string(), "input.{k}");
    }
    assert!(r["wear"].is_number() && r["status"] == "ok");
    assert_eq!(j["study"]["total"], 12);
    for f in ["figure2.png", "figure2.svg"] {
        assert!(std::fs::metadata(d.join(f)).unwrap().len() > 1000, "{f}");
    }
    // Two factors varying: a heat map with the optimum marked.
    let o = ok(&[
        "map",
        "--irregularity",
        "high",
        "--speed",
        "40",
        "--cx",
        "1e4,1e5",
        "--cy",
        "0,1e5",
        "--length",
        "15",
        "--plots",
        &p,
    ]);
    let min_line = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(min_line.contains("lowest Γw"), "{min_line}");
    let svg = read(&d.join("heatmap.svg"));
    assert!(svg.contains("min Γw"), "the optimum is marked");
}

/// `montecarlo --compare` (issue 21): the paired difference of Γw against a second design
/// on the same realisations is the realisation-by-realisation difference of the two
/// designs' own runs (their CSVs), its mean, sd and count of wins recomputed here by hand;
/// the p-value is that of the paired t statistic; `--shard` with it is refused.
#[test]
fn montecarlo_compare_is_the_paired_difference_of_the_two_runs() {
    let d = tmpdir("mc-compare");
    let common = ["montecarlo", "--scenario", "P1", "--realisations", "6", "--length", "40", "--run-in", "10"];
    let run = |damping: &str, out: &Path, extra: &[&str]| -> Output {
        let mut args: Vec<String> = common.iter().map(|a| a.to_string()).collect();
        args.extend(["--damping", damping, "--output", &s(out), "--json"].iter().map(|a| a.to_string()));
        args.extend(extra.iter().map(|a| a.to_string()));
        ok(&args.iter().map(|a| a.as_str()).collect::<Vec<_>>())
    };
    let (a, b) = ("1e5,1e3,1e5", "5e5,2.411e4,4.896e4");
    let wear = |p: &Path| -> Vec<f64> {
        let text = read(p);
        let mut lines = text.lines().filter(|l| !l.starts_with('#'));
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let k = head.iter().position(|c| *c == "wear_N").unwrap();
        lines.map(|l| l.split(',').nth(k).unwrap().parse().unwrap()).collect()
    };
    run(b, &d.join("b.csv"), &[]);
    let plots = d.join("plots");
    let o = run(a, &d.join("a.csv"), &["--compare", b, "--plots", &s(&plots)]);
    // The chart of the differences beside the study's own.
    assert!(std::fs::metadata(plots.join("compare.png")).unwrap().len() > 1000);
    let svg = read(&plots.join("compare.svg"));
    assert!(svg.contains("paired") && svg.contains("95 % CI"), "the chart is labelled");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &v["compare"];
    let (wa, wb) = (wear(&d.join("a.csv")), wear(&d.join("b.csv")));
    let diff: Vec<f64> = wa.iter().zip(&wb).map(|(x, y)| x - y).collect();
    let n = diff.len() as f64;
    let mean = diff.iter().sum::<f64>() / n;
    let sd = (diff.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let won = diff.iter().filter(|x| **x > 0.0).count() as u64;
    eprintln!("{c}");
    assert_eq!(c["pairs"].as_u64(), Some(6));
    let got = |k: &str| c["wear_difference"][k].as_f64().unwrap();
    assert!((got("mean") - mean).abs() <= 1e-12 * mean.abs().max(1e-12), "{} vs {mean}", got("mean"));
    assert!((got("std") - sd).abs() <= 1e-9 * sd.max(1e-12), "{} vs {sd}", got("std"));
    assert_eq!(c["compared_lower"].as_u64(), Some(won));
    let t = mean / (sd / n.sqrt());
    assert!((c["paired_t"].as_f64().unwrap() - t).abs() <= 1e-9 * t.abs());
    let p = c["p_two_sided"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&p));
    let e = refused(&["montecarlo", "--realisations", "4", "--compare", b, "--shard", "1/2"]);
    assert!(e.contains("--compare") && e.contains("--shard"), "{e}");
}

/// `map --compare` (issue 21): each point's paired comparison over the seeds is the
/// seed-by-seed difference between the map's rows and a map of the compared design alone
/// (its own run, read from its CSV), mean, sd and wins recomputed here; the table has one
/// row per point without its seed, and `--shard` with it is refused.
#[test]
fn map_compare_pairs_each_point_with_the_compared_design_over_the_seeds() {
    let d = tmpdir("map-compare");
    let common = ["map", "--cy", "0,1e4", "--speed", "20,30", "--irregularity", "low", "--seed", "1,2,3"];
    let tail = ["--length", "25", "--run-in", "5"];
    let b = "2e5,3e4,5e4";
    let rows = |p: &Path| -> Vec<Vec<String>> {
        read(p)
            .lines()
            .filter(|l| !l.starts_with('#'))
            .skip(1)
            .map(|l| l.split(',').map(String::from).collect())
            .collect()
    };
    let (map, cmp, reference) = (d.join("map.csv"), d.join("cmp.csv"), d.join("ref.csv"));
    let mut args: Vec<&str> = common.iter().chain(&tail).copied().collect();
    let (m, c, pl) = (s(&map), s(&cmp), s(&d.join("plots")));
    args.extend(["--output", &m, "--compare", b, "--compare-output", &c, "--plots", &pl]);
    let o = ok(&args);
    assert!(String::from_utf8_lossy(&o.stderr).contains("wears less in the mean"));
    assert!(d.join("plots/compare.svg").exists());
    let r = s(&reference);
    let mut args: Vec<&str> = ["map", "--cx", "2e5", "--cy", "3e4", "--cz", "5e4", "--speed", "20,30"].to_vec();
    args.extend(["--irregularity", "low", "--seed", "1,2,3"]);
    args.extend(tail);
    args.extend(["--output", &r]);
    ok(&args);
    let (m, rf, table) = (rows(&map), rows(&reference), rows(&cmp));
    // Map columns: scenario,cx,cy,cz,speed,seed,...; wear_N is column 8.
    assert_eq!(table.len(), 4, "one row per (cy, speed)");
    for t in &table {
        let (cy, speed) = (&t[2], &t[4]);
        let diffs: Vec<f64> = ["1", "2", "3"]
            .iter()
            .map(|seed| {
                let a = m.iter().find(|r| &r[2] == cy && &r[4] == speed && &r[5] == seed).unwrap();
                let b = rf.iter().find(|r| &r[4] == speed && &r[5] == seed).unwrap();
                a[8].parse::<f64>().unwrap() - b[8].parse::<f64>().unwrap()
            })
            .collect();
        let mean = diffs.iter().sum::<f64>() / 3.0;
        let sd = (diffs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
        let got = |k: usize| t[k].parse::<f64>().unwrap();
        assert_eq!(t[7], "3", "three pairs");
        assert!((got(8) - mean).abs() <= 1e-12 * mean.abs().max(1e-9), "cy {cy} v {speed}: {} vs {mean}", got(8));
        assert!((got(9) - sd).abs() <= 1e-9 * sd.max(1e-9), "{} vs {sd}", got(9));
        assert_eq!(t[13].parse::<u64>().unwrap(), diffs.iter().filter(|x| **x > 0.0).count() as u64);
    }
    let e = refused(&["map", "--compare", b, "--shard", "1/2"]);
    assert!(e.contains("--compare") && e.contains("--shard"), "{e}");
    let e = refused(&["map", "--compare", "1e5,1e3,9e9"]);
    assert!(e.contains("--compare") && e.contains("9000000000"), "{e}");
}
