//! FrankMocap import end to end: pickles written by Python in FrankMocap's structure are read
//! in Rust, mapped onto the body, gaps filled, and evaluated; damaged files fail clearly.

mod common;

use common::*;
use serde_json::Value;
use signbot::model::Model;
use signbot::motion::frankmocap::MEAN_HAND;
use signbot::motion::Clip;
use std::path::Path;
use std::process::Command;

/// Writes the fixture with pickle `protocol`; returns the expected values, or None to skip.
fn fixture(dir: &Path, protocol: u32) -> Option<Value> {
    if !have_tool("python3", "python3") {
        return None;
    }
    let numpy = Command::new("python3")
        .args(["-c", "import numpy"])
        .status()
        .unwrap();
    if !numpy.success() {
        skip("numpy is not installed (pip install numpy; the README test command installs it)");
        return None;
    }
    let protocol = protocol.to_string();
    Some(fixture_json(
        "frankmocap_fixture.py",
        &[s(dir), "--protocol", &protocol],
    ))
}

#[test]
fn imports_every_pickle_protocol_and_fills_the_gaps() {
    let m = std::sync::Arc::new(Model::signbot());
    for protocol in [2, 3, 4, 5] {
        let dir = scratch(&format!("frankmocap_p{protocol}"));
        let Some(want) = fixture(&dir, protocol) else {
            return;
        };
        let clip_path = dir.join("clip.json");
        signbot_ok(&[
            "import",
            "frankmocap",
            s(&dir),
            "-o",
            s(&clip_path),
            "--smooth",
            "0",
        ]);
        let clip = Clip::load(&clip_path).unwrap().conform(&m, "clip").unwrap();
        assert_eq!(clip.len(), 30, "protocol {protocol}");
        let elbow = m.dof("right_elbow_joint").unwrap();
        let index = m.dof("right_index_prox_joint").unwrap();
        let inter = m.dof("left_index_inter_joint").unwrap();
        let expected = want["right_elbow"].as_array().unwrap();
        for (k, frame) in clip.frames.iter().enumerate() {
            // Frames 10–12 and 20 had no person: linear between neighbours is exact here, as
            // the fixture's motion is linear in time.
            let e = expected[k].as_f64().unwrap();
            assert!(
                (frame[elbow] - e).abs() < 1e-5,
                "protocol {protocol} frame {k}: elbow {} vs {e}",
                frame[elbow]
            );
            let i = want["right_index_prox_added"][k].as_f64().unwrap() + MEAN_HAND.0[1];
            assert!(
                (frame[index] - i).abs() < 1e-5,
                "frame {k}: index {} vs {i}",
                frame[index]
            );
            assert!((frame[inter] - (0.3 + MEAN_HAND.0[2])).abs() < 1e-5);
            // Arms hang: shoulders at zero.
            let sh = frame[m.dof("right_shoulder_flexion_joint").unwrap()];
            assert!(sh.abs() < 1e-5, "shoulder {sh}");
        }
    }
}

#[test]
fn imported_clip_evaluates_end_to_end() {
    let dir = scratch("frankmocap_eval");
    if fixture(&dir, 4).is_none() {
        return;
    }
    let clip = dir.join("clip.json");
    let out = signbot(&[
        "import",
        "frankmocap",
        s(&dir.join("mocap")),
        "-o",
        s(&clip),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("[10, 11, 12, 20]"),
        "reports the missing frames: {err}"
    );
    assert!(err.contains("frame 25: right hand not detected"), "{err}");
    let e: Value =
        serde_json::from_str(&signbot_ok(&["evaluate", "--motion", s(&clip), "--json"])).unwrap();
    let score = e["score"].as_f64().unwrap();
    assert!(score > 1950.0, "{e}");
}

#[test]
fn damaged_frankmocap_files_fail_clearly() {
    let dir = scratch("frankmocap_bad");
    if fixture(&dir, 4).is_none() {
        return;
    }
    let mocap = dir.join("mocap");
    let file = mocap.join("00005_prediction_result.pkl");
    let bytes = std::fs::read(&file).unwrap();
    let run = || {
        let out = signbot(&[
            "import",
            "frankmocap",
            s(&dir),
            "-o",
            s(&dir.join("x.json")),
        ]);
        assert_eq!(out.status.code(), Some(1));
        String::from_utf8_lossy(&out.stderr).to_string()
    };
    // Truncated.
    std::fs::write(&file, &bytes[..bytes.len() / 2]).unwrap();
    let err = run();
    assert!(
        err.contains("00005_prediction_result.pkl: pickle: byte") && err.contains("ends early"),
        "{err}"
    );
    // Not a FrankMocap prediction.
    std::fs::write(&file, b"\x80\x04}\x94.").unwrap();
    let err = run();
    assert!(
        err.contains("00005_prediction_result.pkl: pred_output_list: missing"),
        "{err}"
    );
    // A body pose of the wrong shape: rewrite frame 5 with Python.
    if have_tool("python3", "python3") {
        let status = Command::new("python3")
            .args([
                "-c",
                "import pickle,sys,numpy as np\nsys.path.insert(0,'tests/fixtures')\nimport frankmocap_fixture as f\nd=f.frame(5,30)\nd['pred_output_list'][0]['pred_body_pose']=np.zeros((1,69),dtype=np.float32)\npickle.dump(d,open(sys.argv[1],'wb'))",
                s(&file),
            ])
            .current_dir(root())
            .status()
            .unwrap();
        assert!(status.success());
        let err = run();
        assert!(err.contains("pred_output_list[0].pred_body_pose: expected an array of shape [1, 72], found [1, 69]"), "{err}");
    }
    assert!(!dir.join("x.json").exists(), "nothing written on error");
    let empty = scratch("frankmocap_empty");
    let out = signbot(&[
        "import",
        "frankmocap",
        s(&empty),
        "-o",
        s(&empty.join("x.json")),
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("no NNNNN_prediction_result.pkl files"));
}
