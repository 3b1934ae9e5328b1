//! The five shipped signs: they compile, make the movements their citation forms describe
//! (checked by forward kinematics), and track well under ideal retargeting.

mod common;

use common::*;
use nalgebra::Vector3;
use serde_json::Value;
use signbot::model::Model;
use signbot::motion::handshape;
use signbot::motion::sign::{CompileReport, Sign};
use signbot::motion::Clip;

fn compile(name: &str) -> (Model, Clip, CompileReport) {
    let model = Model::signbot();
    let path = root().join(format!("policies/{name}/sign.toml"));
    let sign = Sign::load(&path).unwrap();
    assert_eq!(sign.gloss.to_lowercase(), name);
    assert!(sign.wlasl.is_some(), "{name} names its WLASL id");
    let (clip, report) = sign.compile(&model, &path.display().to_string()).unwrap();
    (model, clip, report)
}

fn site(model: &Model, clip: &Clip, t: f64, link: &str) -> Vector3<f64> {
    model.link_poses(&clip.pose(t))[model.link(link).unwrap()]
        .translation
        .vector
}

/// Mid-times of the holds of keys whose label starts with `key`.
fn holds(report: &CompileReport, key: &str) -> Vec<(f64, f64)> {
    report
        .keys
        .iter()
        .filter(|(label, _, _)| label.contains(&format!("\"{key}\"")))
        .map(|(_, a, l)| (*a, *l))
        .collect()
}

fn assert_handshape(model: &Model, clip: &Clip, t: f64, side: &str, shape: &str) {
    let q = clip.pose(t);
    for (d, v) in handshape::find(shape).unwrap().joints(model, side) {
        assert!(
            (q[d] - v).abs() < 1e-6,
            "{} is not the {shape} value at t={t}",
            model.dofs()[d].name
        );
    }
}

fn thumb_taps(name: &str, place: &str) {
    let (m, clip, report) = compile(name);
    let taps = holds(&report, "tap");
    assert_eq!(taps.len(), 2, "{name} taps twice");
    for (arrive, leave) in &taps {
        for t in [*arrive, (arrive + leave) / 2.0, *leave] {
            let gap = (site(&m, &clip, t, "right_thumb_tip") - site(&m, &clip, t, place)).norm();
            assert!(
                gap <= 0.02,
                "{name}: thumb tip {gap:.3} m from the {place} at t={t:.2}"
            );
            assert_handshape(&m, &clip, t, "right", "5");
        }
        // The fingers point up and the palm faces the signer's left.
        let poses = m.link_poses(&clip.pose(*arrive));
        let hand = poses[m.link("right_hand_link").unwrap()].rotation;
        let fingers = hand * -Vector3::z();
        let palm = hand * Vector3::y();
        assert!(fingers.z > 0.8, "{name}: fingers point up ({fingers:?})");
        assert!(palm.y > 0.7, "{name}: palm faces left ({palm:?})");
    }
    // Between the taps the thumb leaves the contact point.
    let between = (taps[0].1 + taps[1].0) / 2.0;
    let gap =
        (site(&m, &clip, between, "right_thumb_tip") - site(&m, &clip, between, place)).norm();
    assert!(
        gap > 0.025,
        "{name}: the thumb lifts between taps ({gap:.3} m)"
    );
}

#[test]
fn father_taps_the_forehead_with_the_thumb() {
    thumb_taps("father", "forehead");
}

#[test]
fn mother_taps_the_chin_with_the_thumb() {
    thumb_taps("mother", "chin");
}

#[test]
fn yes_nods_an_s_hand_at_the_wrist_twice() {
    let (m, clip, report) = compile("yes");
    let w = m.dof("right_wrist_flexion_joint").unwrap();
    let nods = holds(&report, "nod");
    assert_eq!(nods.len(), 2);
    for (a, _) in &nods {
        assert_handshape(&m, &clip, *a, "right", "S");
    }
    // Count the flexions: the wrist passes 0.5 rad going down, then comes back up, twice.
    let dt = 1.0 / 240.0;
    let (mut down, mut flexed) = (0, false);
    for k in 0..(report.duration / dt) as usize {
        let q = clip.pose(k as f64 * dt)[w];
        if !flexed && q > 0.5 {
            down += 1;
            flexed = true;
        } else if flexed && q < 0.0 {
            flexed = false;
        }
    }
    assert_eq!(down, 2, "the wrist flexes twice");
    // The fist is held at about shoulder height, in front of the body.
    let (a, _) = nods[0];
    let wrist = site(&m, &clip, a, "right_hand_link");
    let shoulder = site(&m, &clip, a, "right_shoulder_flexion_link");
    assert!(
        (wrist.z - shoulder.z).abs() < 0.1 && wrist.x > shoulder.x + 0.2,
        "{wrist:?} vs {shoulder:?}"
    );
}

#[test]
fn snow_drifts_down_with_wiggling_fingers() {
    let (m, clip, report) = compile("snow");
    let (_, start, _) = report.keys[0].clone();
    let (_, end, _) = report.keys[1].clone();
    for side in ["right", "left"] {
        let palm = format!("{side}_palm");
        let (top, bottom) = (site(&m, &clip, start, &palm), site(&m, &clip, end, &palm));
        assert!(
            bottom.z < top.z - 0.05,
            "{side} hand moves down: {} -> {}",
            top.z,
            bottom.z
        );
        // Palms face down.
        let hand =
            m.link_poses(&clip.pose(start))[m.link(&format!("{side}_hand_link")).unwrap()].rotation;
        let normal = hand
            * if side == "right" {
                Vector3::y()
            } else {
                -Vector3::y()
            };
        assert!(normal.z < -0.8, "{side} palm faces down ({normal:?})");
        // 5-hand spread at the top; fingers oscillate while falling.
        assert_handshape(&m, &clip, start, side, "5");
        let d = m.dof(&format!("{side}_middle_prox_joint")).unwrap();
        let samples: Vec<f64> = (0..200)
            .map(|k| clip.pose(start + (end - start) * k as f64 / 199.0)[d])
            .collect();
        let turns = samples
            .windows(3)
            .filter(|w| (w[1] - w[0]) * (w[2] - w[1]) < 0.0)
            .count();
        assert!(turns >= 6, "{side} fingers wiggle: {turns} turns");
    }
}

#[test]
fn above_raises_the_dominant_hand_over_the_other() {
    let (m, clip, report) = compile("above");
    let (_, stacked, _) = report.keys[0].clone();
    let (_, risen, _) = report.keys[1].clone();
    for t in [stacked, (stacked + risen) / 2.0, risen] {
        let (r, l) = (
            site(&m, &clip, t, "right_palm"),
            site(&m, &clip, t, "left_palm"),
        );
        assert!(
            r.z > l.z + 0.03,
            "right above left at t={t}: {} vs {}",
            r.z,
            l.z
        );
        assert_handshape(&m, &clip, t, "right", "B");
        assert_handshape(&m, &clip, t, "left", "B");
    }
    let rise = site(&m, &clip, risen, "right_palm").z - site(&m, &clip, stacked, "right_palm").z;
    assert!(rise > 0.15, "the right hand rises {rise} m");
    let left_moves =
        (site(&m, &clip, risen, "left_palm") - site(&m, &clip, stacked, "left_palm")).norm();
    assert!(left_moves < 0.005, "the base hand stays ({left_moves} m)");
}

#[test]
fn every_sign_compiles_with_the_cli_and_retargets_well() {
    let dir = scratch("signs");
    for name in ["above", "snow", "father", "mother", "yes"] {
        let out = dir.join(format!("{name}.json"));
        let file = root().join(format!("policies/{name}/sign.toml"));
        signbot_ok(&["sign", "compile", s(&file), "-o", s(&out)]);
        let clip = Clip::load(&out).unwrap();
        assert!(clip.matches(&Model::signbot()));
        let json = signbot_ok(&[
            "evaluate",
            "--sign",
            name,
            "--controller",
            "retarget",
            "--json",
        ]);
        let e: Value = serde_json::from_str(&json).unwrap();
        let score = e["score"].as_f64().unwrap();
        eprintln!("{name}: retargeting score {score:.1}");
        assert!(score >= 1950.0, "{name}: {score}");
    }
}

#[test]
fn renders_a_sign_to_gif_and_sheet() {
    let dir = scratch("render");
    let (gif, png) = (dir.join("yes.gif"), dir.join("yes.png"));
    signbot_ok(&[
        "render",
        "--sign",
        "yes",
        "--out",
        s(&gif),
        "--sheet",
        s(&png),
        "--fps",
        "10",
    ]);
    assert_eq!(&std::fs::read(&gif).unwrap()[..6], b"GIF89a");
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
}

#[test]
fn bad_sign_files_name_the_key_and_field() {
    let dir = scratch("bad_signs");
    let father = std::fs::read_to_string(root().join("policies/father/sign.toml")).unwrap();
    let cases = [
        (
            father.replace("\"5\"", "\"Q7\""),
            "key 1 (\"approach\") (pass 1), right.handshape: unknown handshape `Q7`",
        ),
        (
            father.replace("after = 0.2", "after = 0"),
            "key 2 (\"tap\"), after",
        ),
        (
            father.replace("location = \"forehead\"", "location = \"knee\""),
            "right.location: unknown location `knee`",
        ),
        (father.replace("hold = 0.15", "hold = \"long\""), "hold"),
        (father.replace("times = 2", "times = 0"), "repeat"),
    ];
    for (i, (text, expect)) in cases.iter().enumerate() {
        let p = dir.join(format!("bad{i}.toml"));
        std::fs::write(&p, text).unwrap();
        let out = signbot(&["sign", "compile", s(&p), "-o", s(&dir.join("x.json"))]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(
            err.contains(&format!("bad{i}.toml")) && err.contains(expect),
            "case {i}: {err}"
        );
        assert!(!dir.join("x.json").exists(), "nothing written on error");
    }
    for bad in ["../etc/passwd", "FATHER", "nosuchsign"] {
        let out = signbot(&["evaluate", "--sign", bad]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains(bad), "{err}");
    }
}
