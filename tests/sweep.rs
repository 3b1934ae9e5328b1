//! `signbot sweep` end to end: a small sweep (2 signs × 2 seeds, short budgets) run here with
//! `--local`, and on a real one-node Slurm cluster (Debian's slurm-wlm and munge, started and
//! stopped by tests/fixtures/slurm_cluster.sh) with a failed task resubmitted alone.

mod common;

use common::{have_tool, root, s, scratch, signbot, signbot_json, signbot_ok, skip};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// Two signs × two seeds of a few hundred samples each (a warm-up rollout and one update).
const TINY: &str = "name: tiny\nsigns: [yes, fs-a]\nseeds: 2\ntimesteps: 512\n\
                    grid:\n  train.ppo.n_steps: [128]\n  train.ppo.batch_size: [128]\n\
                    slurm: {time: '00:10:00', mem: 1G, cpus_per_task: 1}\n";

fn write_sweep(dir: &Path, text: &str) -> PathBuf {
    let f = dir.join("tiny.yaml");
    std::fs::write(&f, text).unwrap();
    f
}

fn table(dir: &Path) -> Value {
    signbot_ok(&["sweep", "collect", s(dir)]);
    serde_json::from_str(&std::fs::read_to_string(dir.join("table.json")).unwrap()).unwrap()
}

/// Sign → the scores of its finished seeds, from a collected table.
fn scores(t: &Value) -> Vec<(String, Vec<f64>)> {
    t["tables"][0]["table"]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let sc = r["scores"].as_array().unwrap();
            (
                r["sign"].as_str().unwrap().to_string(),
                sc.iter().map(|v| v.as_f64().unwrap()).collect(),
            )
        })
        .collect()
}

#[test]
fn a_local_sweep_trains_every_run_and_counts_each_once() {
    let work = scratch("sweep-local");
    let file = write_sweep(&work, TINY);
    let dir = work.join("out");
    let out = signbot_ok(&["sweep", s(&file), "--dir", s(&dir), "--local"]);
    assert!(out.contains("all 4 runs finished"), "{out}");
    let t = table(&dir);
    assert_eq!(
        (t["planned"].as_u64(), t["finished"].as_u64()),
        (Some(4), Some(4))
    );
    let first = scores(&t);
    assert_eq!(first.len(), 2, "{t}");
    assert_eq!((first[0].0.as_str(), first[1].0.as_str()), ("yes", "fs-a"));
    assert!(first.iter().all(|(_, sc)| sc.len() == 2), "{first:?}");
    assert_eq!(t["best"].as_array().unwrap().len(), 2);
    let md = std::fs::read_to_string(dir.join("table.md")).unwrap();
    assert!(
        md.starts_with("# Sweep `tiny`: 4 of 4 runs finished"),
        "{md}"
    );

    // Task 0 finishing a second time (as a requeued task would) replaces its run, byte for
    // byte the same policy, and still counts once.
    let run0 = dir.join("runs/0000-yes-signbot-c00-s0");
    let onnx = std::fs::read(run0.join("policy.onnx")).unwrap();
    let again = Command::new("bash")
        .arg(dir.join("sweep.sbatch"))
        .arg("0")
        .output()
        .unwrap();
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    assert_eq!(std::fs::read(run0.join("policy.onnx")).unwrap(), onnx);
    let t2 = table(&dir);
    assert_eq!(t2["finished"].as_u64(), Some(4));
    assert_eq!(scores(&t2), first);

    // Planning it again keeps the results and runs nothing.
    let out = signbot_ok(&["sweep", s(&file), "--dir", s(&dir), "--local"]);
    assert!(out.contains("4 run(s) already finished"), "{out}");
    assert!(!out.contains("[1/"), "{out}");

    // A different sweep cannot reuse the folder.
    let other = write_sweep(&work, &TINY.replace("seeds: 2", "seeds: 3"));
    let o = signbot(&["sweep", s(&other), "--dir", s(&dir)]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("already holds a different sweep"),
        "{err}"
    );

    // A run whose folder went missing is listed, not counted.
    std::fs::remove_dir_all(dir.join("runs/0003-fs-a-signbot-c00-s1")).unwrap();
    let t3 = table(&dir);
    assert_eq!(t3["finished"].as_u64(), Some(3));
    assert_eq!(t3["unfinished"][0]["index"].as_u64(), Some(3));
    let md = std::fs::read_to_string(dir.join("table.md")).unwrap();
    assert!(
        md.contains("(1 of 2)")
            && md.contains("- run 3 (`0003-fs-a-signbot-c00-s1`): not finished"),
        "{md}"
    );
}

/// The daemons of one test cluster, stopped when dropped (also when the test fails).
struct Cluster {
    dir: PathBuf,
    conf: String,
}

impl Cluster {
    fn script() -> PathBuf {
        root().join("tests/fixtures/slurm_cluster.sh")
    }

    fn start(dir: &Path) -> Cluster {
        let out = Command::new(Self::script())
            .args(["start", s(dir), "2"])
            .output()
            .unwrap();
        let cluster = Cluster {
            dir: dir.to_owned(),
            conf: String::from_utf8_lossy(&out.stdout).trim().to_string(),
        };
        assert!(
            out.status.success(),
            "the test cluster did not start:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        cluster
    }

    /// Runs signbot with SLURM_CONF pointing at this cluster.
    fn run(&self, args: &[&str]) -> std::process::Output {
        Command::new(env!("CARGO_BIN_EXE_signbot"))
            .args(args)
            .env("SLURM_CONF", &self.conf)
            .current_dir(root())
            .output()
            .unwrap()
    }

    /// [`Self::run`]'s stdout, failing the test with stderr if signbot fails.
    fn signbot(&self, args: &[&str]) -> String {
        let out = self.run(args);
        assert!(
            out.status.success(),
            "signbot {args:?} failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    }

    /// Polls `sweep status` until no run is pending or running (at most `limit`).
    fn settle(&self, dir: &Path, limit: Duration) -> Value {
        let start = Instant::now();
        loop {
            let v: Value =
                serde_json::from_str(&self.signbot(&["sweep", "status", s(dir), "--json"]))
                    .unwrap();
            let counts = v["counts"].as_object().unwrap();
            if counts.keys().all(|k| k == "done" || k == "failed") {
                return v;
            }
            assert!(
                start.elapsed() < limit,
                "runs still queued after {limit:?}: {v}\n{}",
                std::fs::read_to_string(self.dir.join("slurmctld.log")).unwrap_or_default()
            );
            std::thread::sleep(Duration::from_millis(200));
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new(Self::script())
            .args(["stop", s(&self.dir)])
            .status();
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// Real root (not a user namespace's): the daemons need it.
fn real_root() -> bool {
    std::fs::read_to_string("/proc/self/uid_map")
        .map(|m| m.split_whitespace().take(3).collect::<Vec<_>>() == ["0", "0", "4294967295"])
        .unwrap_or(false)
}

#[test]
fn a_sweep_runs_on_a_real_slurm_cluster_and_a_failed_task_is_resubmitted_alone() {
    let tools = [
        ("slurmctld", "slurm-wlm"),
        ("slurmd", "slurm-wlm"),
        ("sbatch", "slurm-wlm"),
        ("munged", "munge"),
    ];
    if !tools.iter().all(|(t, p)| have_tool(t, p)) {
        return;
    }
    if !real_root() {
        skip("the test cluster's daemons need real root, not a user namespace's (CI runs as root)");
        return;
    }
    let work = scratch("sweep-slurm");
    // A short path: munged's socket lives there (Unix socket paths stop at 108 bytes).
    let cluster =
        Cluster::start(&std::env::temp_dir().join(format!("signbot-slurm-{}", std::process::id())));
    let file = write_sweep(&work, TINY);
    let dir = work.join("out");
    cluster.signbot(&["sweep", s(&file), "--dir", s(&dir)]);
    // Run 3 cannot write its folder: its task fails.
    let blocked = dir.join("runs/0003-fs-a-signbot-c00-s1");
    std::fs::write(&blocked, "not a folder").unwrap();
    let out = cluster.signbot(&["sweep", "submit", s(&dir)]);
    assert!(out.contains("4 run(s), array tasks 0-3"), "{out}");

    let v = cluster.settle(&dir, Duration::from_secs(300));
    let runs = v["runs"].as_array().unwrap();
    let states: Vec<&str> = runs.iter().map(|r| r["state"].as_str().unwrap()).collect();
    assert_eq!(states, ["done", "done", "done", "failed"], "{v}");
    let job = runs[0]["job"].as_u64().unwrap();
    assert_eq!(runs[3]["job"].as_u64(), Some(job));
    for task in 0..4 {
        assert!(
            dir.join(format!("logs/{job}_{task}.out")).exists(),
            "task {task}'s log"
        );
    }
    // Submitting everything again is refused; only the failed run is resubmitted.
    let again = cluster.run(&["sweep", "submit", s(&dir)]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("already submitted"));
    std::fs::remove_file(&blocked).unwrap();
    let out = cluster.signbot(&["sweep", "submit", s(&dir), "--failed"]);
    assert!(out.contains("1 run(s), array tasks 3"), "{out}");
    let v = cluster.settle(&dir, Duration::from_secs(300));
    let runs = v["runs"].as_array().unwrap();
    assert!(runs.iter().all(|r| r["state"] == "done"), "{v}");
    let rerun = runs[3]["job"].as_u64().unwrap();
    assert_ne!(rerun, job);
    assert_eq!(runs[0]["job"].as_u64(), Some(job));
    let jobs = std::fs::read_to_string(dir.join("jobs.tsv")).unwrap();
    assert_eq!(jobs, format!("{job}\t0-3\n{rerun}\t3\n"));

    let t = table(&dir);
    assert_eq!(t["finished"].as_u64(), Some(4));
    assert!(scores(&t).iter().all(|(_, sc)| sc.len() == 2), "{t}");
    // The same runs here give the same policies: Slurm ran exactly `signbot train`.
    let local = work.join("local");
    signbot_ok(&["sweep", s(&file), "--dir", s(&local), "--local"]);
    assert_eq!(
        scores(&signbot_json(&["sweep", "collect", s(&local), "--json"])),
        scores(&t)
    );
}

#[test]
fn every_shipped_sweep_file_plans() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("config"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("sweep-")
        })
        .collect();
    for d in std::fs::read_dir(root().join("docs/results")).unwrap() {
        let f = d.unwrap().path().join("sweep.yaml");
        if f.is_file() {
            files.push(f);
        }
    }
    assert!(files.len() >= 2, "{files:?}");
    let work = scratch("sweep-shipped");
    for (k, f) in files.iter().enumerate() {
        // Signs × seeds × bodies, as the file lists them (none of them has a grid).
        let y: serde_yaml::Value =
            serde_yaml::from_str(&std::fs::read_to_string(f).unwrap()).unwrap();
        let count = |v: &serde_yaml::Value| v.as_sequence().map_or(1, |l| l.len());
        let seeds = y["seeds"]
            .as_u64()
            .map_or_else(|| count(&y["seeds"]), |n| n as usize);
        let runs = count(&y["signs"]) * seeds * count(&y["bodies"]);
        let dir = work.join(k.to_string());
        let out = signbot_ok(&["sweep", s(f), "--dir", s(&dir)]);
        assert!(
            out.contains(&format!("{runs} runs")),
            "{}: {out}",
            f.display()
        );
        let script = std::fs::read_to_string(dir.join("sweep.sbatch")).unwrap();
        assert!(
            script.contains(&format!("#SBATCH --array=0-{}\n", runs - 1)),
            "{script}"
        );
        assert_eq!(script.matches(" train --sign ").count(), runs);
    }
}
