//! End to end: DeepMimic files written here are imported with the CLI and evaluated under
//! ideal retargeting; the authors' tuning motion scores like the paper's retargeting.

mod common;

use common::*;
use serde_json::{json, Value};
use std::f64::consts::TAU;

/// Quaternion (w, x, y, z) for `angle` about a unit axis.
fn quat(axis: [f64; 3], angle: f64) -> [f64; 4] {
    let (s, c) = (angle / 2.0).sin_cos();
    [c, axis[0] * s, axis[1] * s, axis[2] * s]
}

/// A smooth looping DeepMimic clip: 2 s at 30 fps, arms raised and waving, head nodding.
fn deepmimic_clip(columns: usize) -> Value {
    let n = 60;
    let frames: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let p = TAU * i as f64 / n as f64;
            let mut f = vec![1.0 / 30.0, 0.0, 0.9, 0.0];
            f.extend([1.0, 0.0, 0.0, 0.0]); // root
            f.extend(quat([0.0, 1.0, 0.0], 0.1 * p.sin())); // chest twist
            f.extend(quat([0.0, 0.0, 1.0], 0.15 * p.cos())); // neck nod
            f.extend([1.0, 0.0, 0.0, 0.0, -0.1, 1.0, 0.0, 0.0, 0.0]); // right hip, knee, ankle
                                                                      // Right shoulder: forward raise (about DeepMimic +Z) with a sideways swing (about X).
            let q = quat([0.0, 0.0, 1.0], 0.9 + 0.3 * p.sin());
            let r = quat([1.0, 0.0, 0.0], -0.3 * p.cos());
            f.extend(mul(q, r));
            f.push(1.2 + 0.4 * p.sin()); // right elbow
            if columns == 76 {
                f.push(0.3 * p.cos()); // right wrist
                for k in 0..15 {
                    f.push(0.6 + 0.4 * (p + k as f64 * 0.3).sin());
                }
            }
            f.extend([1.0, 0.0, 0.0, 0.0, -0.1, 1.0, 0.0, 0.0, 0.0]); // left leg
            f.extend(quat([0.0, 0.0, 1.0], 0.5 + 0.2 * p.cos())); // left shoulder
            f.push(0.8 + 0.3 * p.cos()); // left elbow
            if columns == 76 {
                f.push(-0.2 * p.sin());
                for k in 0..15 {
                    f.push(0.5 + 0.3 * (p - k as f64 * 0.2).cos());
                }
            }
            assert_eq!(f.len(), columns);
            f
        })
        .collect();
    json!({"Loop": "wrap", "Frames": frames})
}

fn mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

fn import_and_evaluate(columns: usize) -> Value {
    let dir = scratch(&format!("deepmimic{columns}"));
    let src = dir.join("wave.txt");
    std::fs::write(&src, deepmimic_clip(columns).to_string()).unwrap();
    let clip = dir.join("wave.json");
    let msg = signbot_ok(&["import", "deepmimic", s(&src), "-o", s(&clip)]);
    assert!(msg.contains("60 frames"), "{msg}");
    let saved: Value = serde_json::from_str(&std::fs::read_to_string(&clip).unwrap()).unwrap();
    assert_eq!(saved["format"], "signbot-clip");
    assert_eq!(
        saved["joints"].as_array().unwrap().len(),
        signbot::model::Model::signbot().ndofs()
    );
    retarget_motion(&clip)
}

#[test]
fn body_clip_imports_and_retargets() {
    let e = import_and_evaluate(44);
    assert_eq!(e["steps"], 2000);
    let score = e["score"].as_f64().unwrap();
    assert!(score > 1900.0 && score <= 2000.0, "{e}");
    for term in [
        "pose_body",
        "pose_hand",
        "vel_body",
        "vel_hand",
        "end_effector",
        "root",
    ] {
        let v = e["terms"][term].as_f64().unwrap();
        assert!(v > 0.9 && v <= 1.0, "{term}: {v}");
    }
}

#[test]
fn both_engines_score_the_same_clip_alike() {
    let dir = scratch("engines");
    let src = dir.join("wave.txt");
    std::fs::write(&src, deepmimic_clip(76).to_string()).unwrap();
    let score = |engine: &str| -> f64 {
        let out = signbot_ok(&[
            "evaluate",
            "--motion",
            s(&src),
            "--engine",
            engine,
            "--json",
        ]);
        let e: Value = serde_json::from_str(&out).unwrap();
        e["score"].as_f64().unwrap()
    };
    let (a, r) = (score("articulated"), score("rapier"));
    assert!(a > 1900.0 && r > 1900.0, "articulated {a}, rapier {r}");
    assert!((a - r).abs() < 20.0, "articulated {a} vs rapier {r}");
}

#[test]
fn whole_body_clip_imports_and_retargets() {
    let e = import_and_evaluate(76);
    let score = e["score"].as_f64().unwrap();
    assert!(score > 1900.0 && score <= 2000.0, "{e}");
    // The hands move in this clip, so their errors are not zero.
    assert!(e["errors"]["pose_hand"].as_f64().unwrap() > 0.0);
}

#[test]
fn tuning_motion_scores_like_the_papers_retargeting() {
    let Some(path) = shared_data("tuning_motion_whole.json") else {
        return;
    };
    let e = retarget_motion(&path);
    let score = e["score"].as_f64().unwrap();
    // The paper's retargeting scores its sign clips 1954–1976; README gives this clip's
    // 1974.0 under signbot's defaults. Pinned to 0.5 so that a change shows here.
    assert!(
        (score - 1974.0).abs() <= 0.5,
        "tuning clip {score:.2}, README 1974.0: {e}"
    );
}

/// Every row of README's ablation table is what `scripts/paper-ablation` prints today: the
/// paper profile, each difference from the authors' environment switched back in turn, and
/// signbot's defaults, on the tuning clip and the five signs (60 evaluations).
#[test]
fn readme_ablation_table_is_what_the_ablation_script_prints() {
    let Some(motion) = shared_data("tuning_motion_whole.json") else {
        return;
    };
    if !have_python_modules("python3", "yaml", "PyPI pyyaml") {
        return;
    }
    let table = String::from_utf8(python(&[
        root().join("scripts/paper-ablation").as_os_str(),
        "--signbot".as_ref(),
        env!("CARGO_BIN_EXE_signbot").as_ref(),
        "--motion".as_ref(),
        motion.as_os_str(),
    ]))
    .unwrap();
    let rows: Vec<&str> = table.lines().skip(2).collect();
    assert_eq!(rows.len(), 10, "{table}");
    assert!(
        rows[0].starts_with("| paper profile (`config/paper.yaml`) | 1752.8 |"),
        "{table}"
    );
    assert!(
        rows[9].starts_with("| wrists as end effectors = signbot's defaults | 1974.0 |"),
        "{table}"
    );
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    for row in rows {
        assert!(
            readme.lines().any(|l| l == row),
            "README's ablation table lacks this row as the script prints it:\n{row}"
        );
    }
}

/// The paper profile reproduces the authors' environment on their clip: their own code
/// (tfederico/MimicTest on PyBullet) scores it 1727.4; within 2% is the bar. The
/// per-step trace adds up to the printed score, one row per step.
#[test]
fn paper_profile_scores_the_tuning_motion_like_the_authors_environment() {
    let Some(path) = shared_data("tuning_motion_whole.json") else {
        return;
    };
    let dir = scratch("paper-profile");
    let trace = dir.join("trace.csv");
    let profile = root().join("config/paper.yaml");
    let out = signbot_ok(&[
        "--config",
        profile.to_str().unwrap(),
        "evaluate",
        "--motion",
        path.to_str().unwrap(),
        "--controller",
        "retarget",
        "--trace",
        trace.to_str().unwrap(),
        "--json",
    ]);
    let e: Value = serde_json::from_str(&out).unwrap();
    let score = e["score"].as_f64().unwrap();
    assert!(
        (score / 1727.4 - 1.0).abs() <= 0.02,
        "paper profile {score:.1}, authors 1727.4"
    );
    // And README's figure for it, pinned, so a drift inside the 2% shows.
    assert!(
        (score - 1752.8).abs() <= 0.5,
        "paper profile {score:.2}, README 1752.8"
    );
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let total = header.iter().position(|h| *h == "total").unwrap();
    let rows: Vec<f64> = lines
        .map(|l| l.split(',').nth(total).unwrap().parse().unwrap())
        .collect();
    assert_eq!(rows.len(), 2000);
    let sum: f64 = rows.iter().sum();
    assert!(
        (sum - score).abs() < 1e-6,
        "trace sums to {sum}, score {score}"
    );
}

/// dora-style golden check: the built-in wave under retargeting reproduces the recorded
/// result. Set SIGNBOT_BLESS=1 to record a new one after an intended change.
#[test]
fn builtin_wave_matches_golden_output() {
    let out = signbot_ok(&["evaluate", "--json"]);
    let got: Value = serde_json::from_str(&out).unwrap();
    let path = root().join("tests/golden/wave_retarget.json");
    if std::env::var_os("SIGNBOT_BLESS").is_some() {
        std::fs::write(&path, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
    }
    let want: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(got["steps"], want["steps"]);
    // The golden is a pin at full precision: the engine is deterministic (its AVX2 path
    // gives the same numbers), so any change to physics or reward shows here. (Checked at
    // 1e-6 on the score and 1e-9 on the terms only, it had drifted unseen since it was
    // recorded: errors by up to 4e-8 relative, the score by 5e-9.)
    let close = |g: f64, w: f64| (g - w).abs() <= 1e-12 * w.abs().max(1e-3);
    let (g, w) = (
        got["score"].as_f64().unwrap(),
        want["score"].as_f64().unwrap(),
    );
    assert!(close(g, w), "score {g} differs from the golden {w}");
    for field in ["terms", "errors"] {
        let want = want[field].as_object().unwrap();
        assert_eq!(
            got[field].as_object().unwrap().len(),
            want.len(),
            "{field}: {got}"
        );
        for (k, v) in want {
            let gv = got[field][k].as_f64().unwrap();
            let wv = v.as_f64().unwrap();
            assert!(close(gv, wv), "{field}.{k}: {gv} vs the golden {wv}");
        }
    }
    for field in ["min_reward", "physics_hz"] {
        let (g, w) = (got[field].as_f64().unwrap(), want[field].as_f64().unwrap());
        assert!(close(g, w), "{field}: {g} vs the golden {w}");
    }
    assert_eq!(
        (&got["clip"], &got["controller"]),
        (&want["clip"], &want["controller"])
    );
}

#[test]
fn bad_motion_files_fail_cleanly() {
    let dir = scratch("bad_motion");
    let cases = [
        (
            "short.txt",
            json!({"Loop": "wrap", "Frames": [[0.033, 0, 0.9]]}).to_string(),
            "expected 44",
        ),
        (
            "empty.txt",
            json!({"Loop": "wrap", "Frames": []}).to_string(),
            "no frames",
        ),
        ("broken.txt", "{\"Frames\": [[1, 2,".to_string(), "line 1"),
        (
            "other.json",
            json!({"hello": 1}).to_string(),
            "neither a signbot clip",
        ),
    ];
    for (name, text, expect) in cases {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let out = signbot(&["evaluate", "--motion", s(&p)]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name}: {err}");
        assert!(err.contains(name) && err.contains(expect), "{name}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let out = signbot(&["evaluate", "--motion", "/nonexistent/clip.json"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/clip.json"));
}

#[test]
fn bench_reports_the_physics_rate() {
    let out = signbot_ok(&["bench", "--steps", "200", "--updates", "1", "--json"]);
    let b: Value = serde_json::from_str(&out).unwrap();
    assert!(b["physics_steps_per_s"].as_f64().unwrap() > 0.0);
    // Three timed runs by default, the median reported, pinned to a CPU.
    let mut runs: Vec<f64> = b["physics_steps_per_s_runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(runs.len(), 3, "{b}");
    runs.sort_by(f64::total_cmp);
    assert_eq!(b["physics_steps_per_s"].as_f64(), Some(runs[1]));
    let spread = (runs[2] - runs[0]) / runs[1];
    assert!(
        (b["spread"].as_f64().unwrap() - spread).abs() < 1e-12,
        "{b}"
    );
    assert!(b["pinned_cpu"].is_u64(), "{b}");
    assert!(b["mean_tracking_error_rad"].as_f64().unwrap() < 0.05, "{b}");
    assert_eq!(b["dofs"], signbot::model::Model::signbot().ndofs());
    assert_eq!(b["steps"], 200);
    assert!(
        b["training"]["samples_per_s"].as_f64().unwrap() > 0.0,
        "{b}"
    );
    assert!(
        b["inference"]["tract_median_us"].as_f64().unwrap() > 0.0,
        "{b}"
    );
    let l = &b["closed_loop"];
    assert_eq!(l["signs"].as_array().unwrap().len(), 5);
    assert!(l["real_time_factor"].as_f64().unwrap() > 0.0, "{b}");
    // Every one of the five signs has a shipped policy, and it plays the sign.
    assert_eq!(l["by_policy"], 5, "{b}");
    // The same ticks recorded twice (inline and on the recorder's thread) into one bag size.
    let r = &b["recording"];
    assert_eq!(r["ticks"], l["ticks"], "{b}");
    for how in ["inline", "threaded"] {
        let t = |k: &str| r[how][k].as_f64().unwrap();
        assert!(
            0.0 < t("median_us") && t("median_us") <= t("p99_us") && t("p99_us") <= t("max_us"),
            "{how}: {b}"
        );
    }
    let seconds = r["ticks"].as_f64().unwrap() * r["period_us"].as_f64().unwrap() * 1e-6;
    let mb = r["bytes"].as_f64().unwrap() / 1e6;
    assert!(mb > 0.1, "{b}");
    assert!(
        (r["mb_per_s"].as_f64().unwrap() - mb / seconds).abs() < 1e-9,
        "{b}"
    );
}
