//! Learned policies end to end: `signbot train` writes a policy and its contract, the
//! contract refuses every kind of mismatch, onnxruntime agrees with tract on the file, and
//! the performer (the node's loop) plays a sign through its policy.

mod common;

use common::*;
use serde_json::Value;
use signbot::config::Config;
use signbot::model::Model;
use signbot::motion::library;
use signbot::perform::{Performer, Request};
use signbot::policy::{Policy, PolicyError};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// A parameters file with a training budget of a few seconds and a signs folder of its own.
fn quick_config(dir: &Path) -> PathBuf {
    let signs = dir.join("signs");
    std::fs::create_dir_all(&signs).unwrap();
    let path = dir.join("quick.yaml");
    std::fs::write(
        &path,
        format!(
            "signbot:\n  ros__parameters:\n    perform: {{signs_dir: {}}}\n    train:\n      total_timesteps: 768\n      eval_every: 1\n      ppo: {{n_steps: 128, batch_size: 64, n_epochs: 2, net_arch: {{pi: [32], vf: [32]}}, action_head_gain: 0.5}}\n",
            s(&signs)
        ),
    )
    .unwrap();
    path
}

/// Trains `yes` once through the CLI (shared by the tests); returns (config, signs dir).
fn trained() -> &'static (PathBuf, PathBuf) {
    static ONCE: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    ONCE.get_or_init(|| {
        let dir = scratch("policy-train");
        let config = quick_config(&dir);
        let signs = dir.join("signs");
        let out = train_yes(&config, &signs);
        assert!(out.contains("yes: policy"), "{out}");
        (config, signs)
    })
}

/// `signbot --config CONFIG train --sign yes --signs SIGNS --quiet`; returns its output.
fn train_yes(config: &Path, signs: &Path) -> String {
    signbot_ok(&[
        "--config",
        s(config),
        "train",
        "--sign",
        "yes",
        "--signs",
        s(signs),
        "--quiet",
    ])
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

#[test]
fn train_writes_the_policy_its_contract_and_the_learning_curve() {
    let (_, signs) = trained();
    let dir = signs.join("yes");
    for f in [
        "policy.onnx",
        "policy.yaml",
        "training.csv",
        "training.png",
        "sign.toml",
    ] {
        assert!(dir.join(f).is_file(), "{f} written");
    }
    let csv = std::fs::read_to_string(dir.join("training.csv")).unwrap();
    assert!(csv.lines().count() >= 3, "one row per update:\n{csv}");
    let contract: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(dir.join("policy.yaml")).unwrap()).unwrap();
    assert_eq!(contract["sign"].as_str(), Some("yes"));
    let n = Model::signbot().ndofs();
    assert_eq!(
        contract["observation"]["size"].as_u64(),
        Some(2 + 4 * n as u64)
    );
    assert_eq!(contract["action"]["joints"].as_sequence().unwrap().len(), n);
    assert_eq!(contract["results"]["steps"].as_u64(), Some(2000));
    assert_eq!(contract["training"]["ppo"]["n_steps"].as_u64(), Some(128));
}

#[test]
fn evaluate_scores_the_file_as_the_contract_says() {
    let (config, signs) = trained();
    let out = signbot_ok(&[
        "--config",
        s(config),
        "evaluate",
        "--sign",
        "yes",
        "--signs",
        s(signs),
        "--controller",
        "policy",
        "--json",
    ]);
    let eval: Value = serde_json::from_str(&out).unwrap();
    let text = std::fs::read_to_string(signs.join("yes/policy.yaml")).unwrap();
    let contract: serde_yaml::Value = serde_yaml::from_str(&text).unwrap();
    assert_eq!(eval["controller"], "policy");
    assert_eq!(eval["steps"], 2000);
    // Same file, same simulator, no randomness: the same number (to float printing).
    let (a, b) = (
        eval["score"].as_f64().unwrap(),
        contract["results"]["score"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 1e-9 * b.abs(), "{a} vs {b}");
}

#[test]
fn a_lexicon_signs_policy_folder_holds_the_policy_alone_and_the_node_plays_it() {
    let dir = scratch("policy-lexicon-sign");
    let config = quick_config(&dir);
    let signs = dir.join("signs");
    let run = |rest: &[&str]| {
        let a: Vec<&str> = ["--config", s(&config)]
            .into_iter()
            .chain(rest.iter().copied())
            .collect();
        signbot_ok(&a)
    };
    // WATER is compiled from ASL-LEX and carried by the binary: its folder gets the policy
    // and its curves, and no copy of the sign (the contract's hash pins the text).
    let out = run(&["train", "--sign", "water", "--signs", s(&signs), "--quiet"]);
    assert!(out.contains("water: policy"), "{out}");
    let mut files: Vec<String> = std::fs::read_dir(signs.join("water"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(
        files,
        ["policy.onnx", "policy.yaml", "training.csv", "training.png"]
    );
    let contract: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(signs.join("water/policy.yaml")).unwrap())
            .unwrap();
    assert_eq!(
        contract["reference"]["sign_file"].as_str(),
        Some("built-in lexicon/asl-lex/water/sign.toml")
    );
    let builtin = library::source(&signs, "water").unwrap();
    assert!(builtin.in_lexicon(), "{}", builtin.origin);
    assert_eq!(
        contract["reference"]["sign_sha256"].as_str(),
        Some(signbot::policy::contract::sha256_hex(builtin.text.as_bytes()).as_str())
    );
    // The performer finds the policy beside the built-in sign, by any of its names.
    let perform: Value = serde_json::from_str(&run(&["perform", "water", "--json"])).unwrap();
    assert_eq!(perform["signs"][0]["sign"], "water");
    assert_eq!(perform["signs"][0]["controller"], "policy");
    // A hand-written WATER in the folder overrides the lexicon's, and the policy, trained
    // on the lexicon's, is refused for it, naming the field.
    std::fs::write(signs.join("water/sign.toml"), library::BUILTIN[0].2).unwrap();
    let a = [
        "--config",
        s(&config),
        "evaluate",
        "--sign",
        "water",
        "--signs",
        s(&signs),
        "--controller",
        "policy",
    ];
    let out = signbot(&a);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("reference.sign_sha256"),
        "{err}"
    );
}

#[test]
fn a_sign_folder_with_only_a_recorded_clip_trains_evaluates_and_performs() {
    let dir = scratch("policy-clip-sign");
    let config = quick_config(&dir);
    let signs = dir.join("signs");
    // A recorded clip (a real signer's J, as shipped) under a new name, no sign.toml.
    std::fs::create_dir_all(signs.join("hook")).unwrap();
    let clip_text = std::fs::read_to_string(root().join("policies/fs-j/clip.json")).unwrap();
    std::fs::write(signs.join("hook/clip.json"), &clip_text).unwrap();
    let args = |rest: &[&str]| -> Vec<String> {
        ["--config", s(&config)]
            .iter()
            .chain(rest)
            .map(|a| a.to_string())
            .collect()
    };
    let run = |rest: &[&str]| {
        let a = args(rest);
        signbot_ok(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let out = run(&["train", "--sign", "hook", "--signs", s(&signs), "--quiet"]);
    assert!(out.contains("hook: policy"), "{out}");
    assert!(
        !signs.join("hook/sign.toml").exists(),
        "no sign file is made up"
    );
    let contract: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(signs.join("hook/policy.yaml")).unwrap())
            .unwrap();
    assert_eq!(
        contract["reference"]["sign_file"].as_str(),
        Some("clip.json")
    );
    assert_eq!(
        contract["reference"]["sign_sha256"].as_str(),
        Some(signbot::policy::contract::sha256_hex(clip_text.as_bytes()).as_str())
    );
    let eval: Value = serde_json::from_str(&run(&[
        "evaluate",
        "--sign",
        "hook",
        "--signs",
        s(&signs),
        "--controller",
        "policy",
        "--json",
    ]))
    .unwrap();
    let (a, b) = (
        eval["score"].as_f64().unwrap(),
        contract["results"]["score"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 1e-9 * b.abs(), "{a} vs {b}");
    // The performer plays it through its policy; the sign list shows where it came from.
    let perform: Value = serde_json::from_str(&run(&["perform", "hook", "--json"])).unwrap();
    assert_eq!(perform["signs"][0]["sign"], "hook");
    assert_eq!(perform["signs"][0]["controller"], "policy");
    let list = run(&["sign", "list", "--signs", s(&signs)]);
    assert!(
        list.lines()
            .any(|l| l.starts_with("hook") && l.contains("hook/clip.json")),
        "{list}"
    );
    // Editing the clip makes its policy refuse, naming the field.
    std::fs::write(
        signs.join("hook/clip.json"),
        clip_text.replacen("fs-j", "hook", 1),
    )
    .unwrap();
    let a = args(&[
        "evaluate",
        "--sign",
        "hook",
        "--signs",
        s(&signs),
        "--controller",
        "policy",
    ]);
    let out = signbot(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("reference.sign_sha256"),
        "{err}"
    );
    // Both files in one folder: refused, naming the folder.
    std::fs::write(signs.join("hook/sign.toml"), library::BUILTIN[0].2).unwrap();
    let a = args(&["evaluate", "--sign", "hook", "--signs", s(&signs)]);
    let out = signbot(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success()
            && err.contains("both sign.toml and clip.json")
            && err.contains("hook"),
        "{err}"
    );
}

#[test]
fn the_performer_plays_the_sign_through_its_policy() {
    let (config, signs) = trained();
    let cfg = Config::load(config).unwrap();
    let model = std::sync::Arc::new(Model::signbot());
    let mut p = Performer::new(&model, &cfg.sim, &cfg.reward, &cfg.perform).unwrap();
    p.request(&Request {
        signs: vec!["yes".into(), "father".into()],
        speed: 1.0,
    })
    .unwrap();
    let ticks = p.run_to_idle(20_000).unwrap();
    let outcome = p.take_finished().pop().expect("finished");
    assert!(outcome.success, "{}", outcome.message);
    let controllers: Vec<&str> = outcome
        .signs
        .iter()
        .map(|s| s.controller.as_str())
        .collect();
    // `father` has no policy in this folder.
    assert_eq!(controllers, ["policy", "retarget"]);
    assert!(outcome.signs[0].mean_reward > 0.9, "{:?}", outcome.signs[0]);
    let policy_ticks = ticks.iter().filter(|t| t.policy).count();
    assert_eq!(policy_ticks as u64, outcome.signs[0].steps);
    // Another speed is not the timing the policy learned: retargeting plays it.
    p.request(&Request {
        signs: vec!["yes".into()],
        speed: 1.5,
    })
    .unwrap();
    p.run_to_idle(20_000).unwrap();
    assert_eq!(p.take_finished()[0].signs[0].controller, "retarget");
    // And the CLI's offline performance reports it too.
    let out = signbot_ok(&["--config", s(config), "perform", "yes", "--json"]);
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["signs"][0]["controller"], "policy", "{v}");
    let _ = signs;
}

fn load(dir: &Path, physics_hz: f64, sign_text: &str) -> Result<Policy, PolicyError> {
    Policy::load(dir, &Model::signbot(), physics_hz, sign_text)
}

#[test]
fn every_mismatch_with_the_contract_is_refused_by_name() {
    let (_, signs) = trained();
    let text = library::source(signs, "yes").unwrap().text;
    let good = signs.join("yes");
    load(&good, 240.0, &text).expect("the trained policy loads");
    let case = |name: &str, edit: &dyn Fn(&Path)| -> String {
        let d = scratch(&format!("policy-bad-{name}"));
        copy_dir(&good, &d);
        edit(&d);
        let e = load(&d, 240.0, &text).expect_err(name).to_string();
        assert!(e.contains("policy"), "{e}: names the file");
        e
    };
    let yaml_edit = |from: &'static str, to: &'static str| {
        move |d: &Path| {
            let p = d.join("policy.yaml");
            let t = std::fs::read_to_string(&p).unwrap();
            assert!(t.contains(from), "{from} in the contract");
            std::fs::write(&p, t.replacen(from, to, 1)).unwrap();
        }
    };
    let e = case("hash", &|d: &Path| {
        let p = d.join("policy.onnx");
        let mut b = std::fs::read(&p).unwrap();
        let last = b.len() - 1;
        b[last] ^= 1;
        std::fs::write(&p, b).unwrap();
    });
    assert!(e.contains("onnx.sha256"), "{e}");
    let e = case(
        "joints",
        &yaml_edit("- right_elbow_joint", "- right_knee_joint"),
    );
    assert!(
        e.contains("action.joints[") && e.contains("right_knee_joint"),
        "{e}"
    );
    let e = case("size", &yaml_edit("size: 242", "size: 238"));
    assert!(e.contains("observation.size"), "{e}");
    let e = case("mode", &yaml_edit("mode: residual", "mode: sideways"));
    assert!(e.contains("mode") && e.contains("sideways"), "{e}");
    let e = case(
        "unknown",
        &yaml_edit("format: signbot-policy", "format: signbot-policy\nsigns: 3"),
    );
    assert!(e.contains("unknown field `signs`"), "{e}");
    let e = case("missing", &|d: &Path| {
        std::fs::remove_file(d.join("policy.onnx")).unwrap()
    });
    assert!(e.contains("policy.onnx"), "{e}");
    // The same files, checked against a different world.
    let e = load(&good, 120.0, &text).unwrap_err().to_string();
    assert!(e.contains("rates.physics_hz"), "{e}");
    let e = load(&good, 240.0, &format!("{text}\n# edited\n"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("reference.sign_sha256"), "{e}");
    // A policy of another body: a robot's, or signbot's own body with an edited description.
    let gr1t2 = Model::body("gr1t2").unwrap();
    let e = Policy::load(&good, &gr1t2, 240.0, &text)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("body") && e.contains("`gr1t2`") && e.contains("trained on `signbot`"),
        "{e}"
    );
    let edited = Model::from_parts(
        &signbot::model::SIGNBOT_BODY.replace("max_torque: 60.0", "max_torque: 59.0"),
        "edited.body.yaml",
        signbot::model::SIGNBOT_URDF,
        "signbot.urdf",
    )
    .unwrap();
    let e = Policy::load(&good, &edited, 240.0, &text)
        .unwrap_err()
        .to_string();
    assert!(e.contains("body") && e.contains("hash"), "{e}");
}

#[test]
fn a_broken_policy_makes_the_request_be_refused_and_the_performer_carries_on() {
    let (config, signs) = trained();
    let dir = scratch("policy-refused");
    copy_dir(&signs.join("yes"), &dir.join("yes"));
    let p = dir.join("yes/policy.onnx");
    let mut b = std::fs::read(&p).unwrap();
    b[10] ^= 0x55;
    std::fs::write(&p, b).unwrap();
    let mut cfg = Config::load(config).unwrap();
    cfg.perform.signs_dir = dir.clone();
    let model = std::sync::Arc::new(Model::signbot());
    let mut perf = Performer::new(&model, &cfg.sim, &cfg.reward, &cfg.perform).unwrap();
    let e = perf
        .request(&Request {
            signs: vec!["yes".into()],
            speed: 1.0,
        })
        .unwrap_err()
        .to_string();
    assert!(e.contains("yes") && e.contains("onnx.sha256"), "{e}");
    assert!(!perf.busy());
    perf.request(&Request {
        signs: vec!["father".into()],
        speed: 1.0,
    })
    .expect("other signs still play");
    // With policies switched off, even the broken one plays (through retargeting).
    cfg.perform.use_policies = false;
    let mut perf = Performer::new(&model, &cfg.sim, &cfg.reward, &cfg.perform).unwrap();
    perf.request(&Request {
        signs: vec!["yes".into()],
        speed: 1.0,
    })
    .expect("retargeting needs no policy");
}

/// pip's onnxruntime (independent of tract) runs the exported file to 1e-5 of tract.
#[test]
fn onnxruntime_agrees_with_tract() {
    let (_, signs) = trained();
    if !have_python_modules("python3", "onnxruntime, numpy", "pip package onnxruntime") {
        return;
    }
    let text = library::source(signs, "yes").unwrap().text;
    let policy = load(&signs.join("yes"), 240.0, &text).unwrap();
    let n = policy.contract().observation.size;
    // Deterministic pseudo-random observations, large enough to hit both clips.
    let mut x = 12345u64;
    let mut rows = Vec::new();
    for _ in 0..16 {
        let row: Vec<f32> = (0..n)
            .map(|_| {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((x >> 40) as f32 / (1u64 << 24) as f32 - 0.5) * 6.0
            })
            .collect();
        rows.push(row);
    }
    let dir = scratch("policy-ort");
    let input = dir.join("rows.json");
    std::fs::write(&input, serde_json::json!({ "rows": rows }).to_string()).unwrap();
    let onnx = signs.join("yes/policy.onnx");
    let v = fixture_json("onnx_check.py", &[s(&onnx), s(&input)]);
    assert_eq!(v["inputs"][0]["name"], "observation");
    assert_eq!(v["outputs_meta"][0]["name"], "action");
    let mut worst = 0.0f64;
    for (r, row) in rows.iter().enumerate() {
        let mut a = vec![0.0f32; Model::signbot().ndofs()];
        policy.run(row, &mut a).unwrap();
        for (i, want) in a.iter().enumerate() {
            let got = v["outputs"][r][i].as_f64().unwrap();
            worst = worst.max((got - *want as f64).abs());
        }
    }
    assert!(worst < 1e-5, "largest difference {worst}");
}

#[test]
fn the_seeds_table_trains_each_seed_and_reports_mean_and_spread() {
    let (config, signs) = trained();
    let out_dir = scratch("policy-seeds");
    let out = signbot_ok(&[
        "--config",
        s(config),
        "evaluate",
        "--sign",
        "yes",
        "--signs",
        s(signs),
        "--controller",
        "policy",
        "--seeds",
        "2",
        "--out-dir",
        s(&out_dir),
        "--json",
    ]);
    let table: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(table["seeds"], 2);
    let row = &table["rows"][0];
    assert_eq!(row["sign"], "yes");
    let scores: Vec<f64> = row["scores"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(scores.len(), 2);
    // Seed 0 with the same settings is the run `trained()` shipped: training repeats exactly.
    let contract: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(signs.join("yes/policy.yaml")).unwrap())
            .unwrap();
    let shipped = contract["results"]["score"].as_f64().unwrap();
    assert!(
        (scores[0] - shipped).abs() < 1e-9 * shipped,
        "{scores:?} vs {shipped}"
    );
    assert_ne!(scores[0], scores[1], "another seed learns another policy");
    let mean = (scores[0] + scores[1]) / 2.0;
    let std = ((scores[0] - mean).powi(2) + (scores[1] - mean).powi(2)).sqrt();
    assert!((row["mean"].as_f64().unwrap() - mean).abs() < 1e-9);
    assert!((row["std"].as_f64().unwrap() - std).abs() < 1e-9);
    assert_eq!(row["paper_policy_mean"].as_f64(), Some(1780.0));
    let md = std::fs::read_to_string(out_dir.join("table.md")).unwrap();
    let line = md.lines().find(|l| l.starts_with("| yes |")).unwrap();
    assert!(line.contains(&format!("{mean:.1} ± {std:.1}")), "{md}");
    assert!(
        line.contains("1967"),
        "paper's retargeting beside ours: {md}"
    );
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("table.json")).unwrap())
            .unwrap();
    assert_eq!(json, table);
}

#[test]
fn degenerate_training_budgets_are_refused_before_anything_is_written() {
    let out_dir = scratch("train-zero").join("yes");
    for timesteps in ["0", "4095"] {
        let out = signbot(&[
            "train",
            "--sign",
            "yes",
            "--timesteps",
            timesteps,
            "--out",
            s(&out_dir),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{timesteps}: {err}");
        assert!(
            err.contains("train.total_timesteps must be at least 8192")
                && err.contains(&format!("got {timesteps}")),
            "{timesteps}: {err}"
        );
        assert!(
            !out_dir.exists(),
            "{timesteps}: wrote {}",
            out_dir.display()
        );
    }
}

#[test]
fn a_policy_that_emits_nan_mid_sign_makes_the_body_hold_and_the_next_request_works() {
    use signbot::config::{NetArch, PpoConfig};
    use signbot::policy::contract::Results;
    use signbot::train::export::{export, RunFacts};
    use signbot::train::ppo::Agent;
    use signbot::train::rng::Rng;
    let model = std::sync::Arc::new(Model::signbot());
    let cfg = Config::default();
    let source = library::source(Path::new("policies"), "yes").unwrap();
    let (clip, _) = source.clip(&model).unwrap();
    let n = model.ndofs();
    let n_obs = signbot::imitation::env::obs_size(n, 0);
    let ppo = PpoConfig {
        net_arch: NetArch {
            pi: vec![4],
            vf: vec![4],
        },
        ..PpoConfig::default()
    };
    let mut agent = Agent::new(n_obs, n, &ppo, &mut Rng::new(1));
    for l in &mut agent.policy.layers {
        l.w.iter_mut().for_each(|w| *w = 0.0);
        l.b.iter_mut().for_each(|b| *b = 0.0);
    }
    // Two hidden units step from -1 to +1 when the phase's sine passes 0.5 (a twelfth into
    // the sign); the first action then sums 2 × 3e38 (overflowing to +inf) with a bias of
    // -inf: NaN from there on, a finite -1 before.
    let hidden = &mut agent.policy.layers[0];
    for unit in 0..2 {
        hidden.w[unit * n_obs] = 1000.0;
        hidden.b[unit] = -500.0;
    }
    let out = &mut agent.policy.layers[1];
    out.w[0] = 3e38;
    out.w[1] = 3e38;
    out.b[0] = f32::NEG_INFINITY;
    let results = Results {
        score: 0.0,
        retarget_score: 0.0,
        robots: Vec::new(),
        initial_score: 0.0,
        final_score: 0.0,
        steps: 0,
        samples: 0,
        wall_s: 0.0,
        best_update: 0,
        seed: 0,
    };
    let (onnx, contract) = export(
        &agent,
        &model,
        RunFacts {
            sign: "yes",
            sign_text: &source.text,
            sign_file: "sign.toml",
            clip: &clip,
            env: &cfg.train.env,
            physics_hz: cfg.sim.physics_hz,
            training: serde_yaml::Value::Null,
            results,
        },
    );
    let signs = scratch("policy-nan");
    let dir = signs.join("yes");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("sign.toml"), &source.text).unwrap();
    std::fs::write(dir.join("policy.onnx"), onnx).unwrap();
    std::fs::write(dir.join("policy.yaml"), contract.to_yaml()).unwrap();
    let mut perform = cfg.perform.clone();
    perform.signs_dir = signs.clone();
    let mut p = Performer::new(&model, &cfg.sim, &cfg.reward, &perform).unwrap();
    p.request(&Request {
        signs: vec!["yes".into()],
        speed: 1.0,
    })
    .unwrap();
    let records = p.run_to_idle(20_000).unwrap();
    let outcome = p.take_finished().pop().expect("finished");
    assert!(!outcome.success, "{outcome:?}");
    assert!(
        outcome.message.starts_with("fault: "),
        "{}",
        outcome.message
    );
    // It faulted inside the sign, after the policy had played some steps.
    let played = records.iter().filter(|r| r.policy).count();
    assert!(
        played > 8,
        "the policy played {played} ticks before the fault"
    );
    // The body held: every command after the fault is the same finite pose.
    let at = records.iter().position(|r| r.fault.is_some()).unwrap();
    let held = records[at].command.clone();
    assert!(held.iter().all(|v| v.is_finite()));
    for _ in 0..50 {
        assert_eq!(p.tick().unwrap().command, held);
    }
    // And the next request (a sign without a policy) plays.
    p.stop();
    p.run_to_idle(20_000).unwrap();
    p.take_finished();
    p.request(&Request {
        signs: vec!["father".into()],
        speed: 1.0,
    })
    .unwrap();
    p.run_to_idle(20_000).unwrap();
    let next = p.take_finished().pop().unwrap();
    assert!(next.success, "{next:?}");
}

/// Training improves on where it starts when there is room to: under the paper profile,
/// whose retargeting leaves YES at 1804.9 (README's ablation table), a short run beats its
/// untrained policy, which is exactly that retargeting (residual actions start at zero on
/// the profile's own targets, `train.env.base`). The profile is honoured inside training:
/// the contract's scores are the profile's, and `evaluate` under it reproduces them.
#[test]
fn training_under_the_paper_profile_beats_its_starting_policy() {
    // Environment samples (40 s here), and the gain over the start they must earn: seed 0
    // earns +9.4 (1804.9 -> 1814.3; 40,960 samples earned +1.0, 2M earn +26.7).
    const SAMPLES: u64 = 204_800;
    const GAIN: f64 = 5.0;
    let dir = scratch("paper-train");
    let signs = dir.join("signs");
    std::fs::create_dir_all(&signs).unwrap();
    let text = std::fs::read_to_string(root().join("config/paper.yaml")).unwrap();
    let mut profile: serde_yaml::Value = serde_yaml::from_str(&text).unwrap();
    let params = &mut profile["signbot"]["ros__parameters"];
    params["train"]["total_timesteps"] = SAMPLES.into();
    params["perform"] = serde_yaml::from_str(&format!("{{signs_dir: {}}}", s(&signs))).unwrap();
    let config = dir.join("paper-short.yaml");
    std::fs::write(&config, serde_yaml::to_string(&profile).unwrap()).unwrap();
    train_yes(&config, &signs);
    let contract: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(signs.join("yes/policy.yaml")).unwrap())
            .unwrap();
    let r = &contract["results"];
    let (score, initial, retarget) = (
        r["score"].as_f64().unwrap(),
        r["initial_score"].as_f64().unwrap(),
        r["retarget_score"].as_f64().unwrap(),
    );
    assert!(
        (retarget - 1804.9).abs() <= 0.05,
        "retargeting under the profile {retarget}, README 1804.9"
    );
    assert!(
        (initial - retarget).abs() < 1e-9,
        "untrained {initial} vs retargeting {retarget}"
    );
    assert!(
        score >= initial + GAIN,
        "{SAMPLES} samples: {initial:.2} -> {score:.2}, less than +{GAIN}"
    );
    let e = signbot_json(&[
        "--config",
        s(&config),
        "evaluate",
        "--sign",
        "yes",
        "--signs",
        s(&signs),
        "--controller",
        "policy",
        "--json",
    ]);
    let evaluated = e["score"].as_f64().unwrap();
    assert!(
        (evaluated - score).abs() < 1e-6 * score,
        "evaluate under the profile {evaluated}, the contract {score}"
    );
}

#[test]
fn a_robots_policy_states_its_history_and_a_different_one_is_refused() {
    // A GR1T2 policy for FATHER (a short training: no robot policy ships) observes three
    // past policy periods.
    let model = Model::body("gr1t2").unwrap();
    let good = scratch("robot-policy").join("gr1t2");
    train_gr1t2_father(&good);
    let text = std::fs::read_to_string(root().join("policies/father/sign.toml")).unwrap();
    let policy = Policy::load(&good, &model, 240.0, &text).expect("the trained policy loads");
    let c = policy.contract();
    let n = model.ndofs();
    assert_eq!(c.observation.history_steps, 3);
    assert_eq!(c.observation.size, 2 + 4 * n + 2 * 3 * n);
    let names: Vec<&str> = c
        .observation
        .layout
        .iter()
        .map(|b| b.name.as_str())
        .collect();
    assert_eq!(
        &names[5..],
        ["tracking_error_history", "action_history"],
        "{names:?}"
    );
    // The robots it was chosen on, both controllers scored on each.
    let robots: Vec<&str> = c.results.robots.iter().map(|r| r.robot.as_str()).collect();
    assert_eq!(robots, ["described", "stiff", "soft", "lag"]);
    for (edit, what) in [
        ("history_steps: 3", "history_steps: 2"),
        ("  history_steps: 3\n", ""),
    ] {
        let d = scratch(&format!("policy-history-{}", what.len()));
        copy_dir(&good, &d);
        let p = d.join("policy.yaml");
        let t = std::fs::read_to_string(&p).unwrap();
        assert!(t.contains(edit), "{edit}");
        std::fs::write(&p, t.replacen(edit, what, 1)).unwrap();
        let e = Policy::load(&d, &model, 240.0, &text)
            .unwrap_err()
            .to_string();
        assert!(e.contains("observation.size"), "{what:?}: {e}");
    }
}
