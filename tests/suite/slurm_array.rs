//! Scale-out on a real Slurm: a 4-task job array of a small map (the array task id is the
//! shard), merged, equals the unsharded run byte for byte.
//!
//! Needs a running cluster: `tests/slurm/cluster.sh start` (what `.ci/run` does) starts a
//! single-node Slurm on localhost. Outside CI the test is skipped when no cluster answers;
//! with `BOGIEOPT_REQUIRE_SLURM=1` (set by `.ci/run`) or `CI=true` a missing cluster fails.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_bogieopt");
/// 2 levels x 2 speeds x 2 Cy = 8 points on 15 m of track: 2 points per task.
const MAP: &str = "map --irregularity low,high --speed 20,40 --cy 0,1e5 --length 15 --run-in 5";

fn slurm_conf() -> Option<PathBuf> {
    let p =
        std::env::var_os("SLURM_CONF").map(PathBuf::from).unwrap_or_else(|| "/tmp/bogieopt-slurm/slurm.conf".into());
    p.exists().then_some(p)
}

/// The node's state as `sinfo` reports it, if a cluster answers.
fn node_state(conf: &Path) -> Option<String> {
    let o = Command::new("sinfo").args(["-h", "-N", "-o", "%t"]).env("SLURM_CONF", conf).output().ok()?;
    o.status.success().then(|| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

#[test]
fn a_slurm_job_array_of_a_map_merges_into_the_unsharded_run() {
    let required = std::env::var("BOGIEOPT_REQUIRE_SLURM").is_ok_and(|v| v == "1")
        || std::env::var("CI").is_ok_and(|v| v == "true");
    let conf = slurm_conf();
    let state = conf.as_deref().and_then(node_state);
    let (Some(conf), Some(state)) = (conf, state) else {
        assert!(!required, "no Slurm cluster answers (start one with tests/slurm/cluster.sh start)");
        eprintln!(
            "skipped: no Slurm cluster (tests/slurm/cluster.sh start; BOGIEOPT_REQUIRE_SLURM=1 makes this a failure)"
        );
        return;
    };
    assert!(state.contains("idle") || state.contains("mix") || state.contains("alloc"), "node state `{state}`");

    let dir = std::env::temp_dir().join(format!("bogieopt-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let d = dir.display();
    // The script of docs/cluster.md, with this map and this binary.
    let script = format!(
        "#!/bin/bash\n\
         #SBATCH --job-name=bogieopt-map\n\
         #SBATCH --array=1-4\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={d}/slurm-%A_%a.out\n\
         set -euo pipefail\n\
         {BIN} {MAP} --threads 1 \\\n  --shard \"$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT\" \\\n  --output {d}/shard-$SLURM_ARRAY_TASK_ID.csv\n"
    );
    let job = dir.join("map.sbatch");
    std::fs::write(&job, script).unwrap();
    let o = Command::new("sbatch")
        .args(["--wait", "--chdir", dir.to_str().unwrap(), job.to_str().unwrap()])
        .env("SLURM_CONF", &conf)
        .output()
        .expect("run sbatch");
    let logs = || {
        std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().starts_with("slurm-"))
            .map(|e| std::fs::read_to_string(e.path()).unwrap_or_default())
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert!(
        o.status.success(),
        "sbatch: {} {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
        logs()
    );

    let shards: Vec<String> = (1..=4).map(|i| dir.join(format!("shard-{i}.csv")).display().to_string()).collect();
    let merged = dir.join("merged.csv");
    let mut args = vec!["merge".to_string(), "--output".into(), merged.display().to_string()];
    args.extend(shards);
    let m = Command::new(BIN).args(&args).output().unwrap();
    assert!(m.status.success(), "merge: {}", String::from_utf8_lossy(&m.stderr));

    let whole = dir.join("whole.csv");
    let mut a: Vec<String> = MAP.split(' ').map(String::from).collect();
    a.extend(["--output".into(), whole.display().to_string()]);
    let w = Command::new(BIN).args(&a).output().unwrap();
    assert!(w.status.success(), "{}", String::from_utf8_lossy(&w.stderr));
    let (mt, wt) = (std::fs::read_to_string(&merged).unwrap(), std::fs::read_to_string(&whole).unwrap());
    assert_eq!(mt.lines().count(), 2 + 8 + 1, "header, columns, 8 points and the end check");
    assert!(mt.lines().last().unwrap().starts_with("# bogieopt-end"), "{mt}");
    assert_eq!(mt, wt, "the merged job array equals the unsharded run byte for byte");
    let _ = std::fs::remove_dir_all(&dir);
}
