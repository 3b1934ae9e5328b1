//! The `.pose` reader against pose-format, the reference implementation: files it writes, and
//! every real file of spoken-to-signed's fingerspelling lexicon as it reads them.

mod common;

use common::*;
use serde_json::Value;
use sha2::{Digest, Sha256};
use signbot::motion::pose::{Component, PoseFile, Version};
use std::path::Path;

/// Runs the fixture in `mode`; None to skip when `modules` cannot be imported.
fn fixture(mode: &str, dir: &Path, modules: &str, package: &str) -> Option<Value> {
    if !have_tool("python3", "python3") || !have_python_modules("python3", modules, package) {
        return None;
    }
    Some(fixture_json("pose_fixture.py", &[mode, s(dir)]))
}

fn sha256_f32(values: &[f32]) -> String {
    let mut h = Sha256::new();
    for v in values {
        h.update(v.to_le_bytes());
    }
    hex(&h.finalize())
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn sum(values: &[f32]) -> f64 {
    values.iter().map(|&v| v as f64).sum()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

/// Checks what both readers must agree on; components are compared by `component`.
fn compare(name: &str, pose: &PoseFile, want: &Value, component: impl Fn(&Component, &Value)) {
    assert_eq!(pose.version, Version::V0_2, "{name}");
    assert_eq!(want["version"], 0.2, "{name}");
    for (got, key) in [
        (pose.width as u64, "width"),
        (pose.height as u64, "height"),
        (pose.depth as u64, "depth"),
        (pose.frames as u64, "frames"),
        (pose.people as u64, "people"),
        (pose.points as u64, "points"),
        (pose.dims as u64, "dims"),
    ] {
        assert_eq!(Some(got), want[key].as_u64(), "{name}: {key}");
    }
    // pose-format holds fps as the f32 it read, widened.
    assert_eq!(Some(pose.fps), want["fps"].as_f64(), "{name}: fps");
    let components = want["components"].as_array().unwrap();
    assert_eq!(
        pose.components.len(),
        components.len(),
        "{name}: components"
    );
    for (c, w) in pose.components.iter().zip(components) {
        assert_eq!(c.name, w["name"].as_str().unwrap(), "{name}");
        assert_eq!(
            c.format,
            w["format"].as_str().unwrap(),
            "{name}: {}",
            c.name
        );
        component(c, w);
    }
    assert_eq!(sha256_f32(&pose.data), want["data_sha256"], "{name}: data");
    assert_eq!(
        sha256_f32(&pose.confidence),
        want["confidence_sha256"],
        "{name}: confidence"
    );
    assert!(
        close(sum(&pose.data), want["data_sum"].as_f64().unwrap()),
        "{name}"
    );
    let conf = want["confidence_sum"].as_f64().unwrap();
    assert!(close(sum(&pose.confidence), conf), "{name}");
    let missing = pose.confidence.iter().filter(|&&c| c == 0.0).count();
    assert_eq!(Some(missing as u64), want["missing"].as_u64(), "{name}");
}

fn component_in_full(c: &Component, w: &Value) {
    let points: Vec<&str> = w["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_str().unwrap())
        .collect();
    assert_eq!(c.points, points, "{}", c.name);
    let pairs = |key: &str| -> Vec<Vec<u64>> {
        w[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| {
                l.as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_u64().unwrap())
                    .collect()
            })
            .collect()
    };
    let limbs: Vec<Vec<u64>> = c
        .limbs
        .iter()
        .map(|&(a, b)| vec![a as u64, b as u64])
        .collect();
    assert_eq!(limbs, pairs("limbs"), "{}", c.name);
    let colors: Vec<Vec<u64>> = c
        .colors
        .iter()
        .map(|rgb| rgb.iter().map(|&v| v as u64).collect())
        .collect();
    assert_eq!(colors, pairs("colors"), "{}", c.name);
}

fn component_digest(c: &Component, w: &Value) {
    assert_eq!(
        Some(c.points.len() as u64),
        w["points"].as_u64(),
        "{}",
        c.name
    );
    let names = hex(&Sha256::digest(c.points.join("\n").as_bytes()));
    assert_eq!(names, w["points_sha256"], "{}: point names", c.name);
    let mut limbs = Sha256::new();
    for &(a, b) in &c.limbs {
        limbs.update(a.to_le_bytes());
        limbs.update(b.to_le_bytes());
    }
    assert_eq!(
        hex(&limbs.finalize()),
        w["limbs_sha256"],
        "{}: limbs",
        c.name
    );
    let mut colors = Sha256::new();
    for v in c.colors.iter().flatten() {
        colors.update(v.to_le_bytes());
    }
    assert_eq!(
        hex(&colors.finalize()),
        w["colors_sha256"],
        "{}: colours",
        c.name
    );
}

#[test]
fn reads_what_pose_format_writes() {
    let dir = scratch("pose_written");
    let Some(want) = fixture("write", &dir, "pose_format", "pose-format (pip)") else {
        return;
    };
    let files = want.as_object().unwrap();
    assert_eq!(files.len(), 2);
    for (name, want) in files {
        let path = dir.join(name);
        let pose = PoseFile::load(&path).unwrap();
        compare(name, &pose, want, component_in_full);
        for sample in want["samples"].as_array().unwrap() {
            let s: Vec<&Value> = sample.as_array().unwrap().iter().collect();
            let (f, p, i) = (
                s[0].as_u64().unwrap() as usize,
                s[1].as_u64().unwrap() as usize,
                s[2].as_u64().unwrap() as usize,
            );
            let xyz: Vec<f32> = s[3]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap() as f32)
                .collect();
            assert_eq!(pose.point(f, p, i), Some(&xyz[..]), "{name} {f} {p} {i}");
            assert_eq!(pose.confidence(f, p, i), s[4].as_f64().map(|c| c as f32));
        }
        // Our writer gives back pose-format's bytes.
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(pose.to_bytes_v02().unwrap(), bytes, "{name}");
    }
    let pose = PoseFile::load(&dir.join("two_components.pose")).unwrap();
    assert_eq!(pose.point_index("HAND", "THUMB_TIP"), Some(5));
    assert_eq!(pose.fps, 29.97f32 as f64);
    let e = PoseFile::load(&dir.join("absent.pose")).unwrap_err();
    assert!(e.to_string().contains("absent.pose"), "{e}");
}

#[test]
fn reads_every_file_of_the_fingerspelling_lexicon_like_pose_format() {
    let dir = scratch("pose_lexicon");
    let Some(want) = fixture(
        "lexicon",
        &dir,
        "pose_format, spoken_to_signed",
        "pose-format and spoken-to-signed==0.4.0 (pip, --no-deps)",
    ) else {
        return;
    };
    let root = Path::new(want["root"].as_str().unwrap());
    let files = want["files"].as_object().unwrap();
    if want["package_version"] == "0.4.0" {
        assert_eq!(
            files.len(),
            600,
            "spoken-to-signed 0.4.0 ships 600 .pose files"
        );
    }
    // The fixture saw every file there is, and every file the index lists.
    let found = files_one_below(root, "pose");
    assert_eq!(found, files.keys().cloned().collect::<Vec<_>>());
    for listed in want["listed"].as_array().unwrap() {
        assert!(files.contains_key(listed.as_str().unwrap()), "{listed}");
    }
    let start = std::time::Instant::now();
    for (name, want) in files {
        let bytes = std::fs::read(root.join(name)).unwrap();
        let pose = PoseFile::read(&bytes, name).unwrap();
        compare(name, &pose, want, component_digest);
        assert!(pose.to_bytes_v02().unwrap() == bytes, "{name}: rewritten");
    }
    eprintln!(
        "read and compared {} files in {:.2} s",
        files.len(),
        start.elapsed().as_secs_f64()
    );

    let rewritten = &want["rewritten"];
    let pose = PoseFile::load(&dir.join("rewritten.pose")).unwrap();
    compare("rewritten.pose", &pose, rewritten, component_in_full);
    let names: Vec<&str> = pose.components.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["RIGHT_HAND_LANDMARKS", "POSE_LANDMARKS"]);
    // Its frames are every other frame of the original, components reordered.
    let from = rewritten["from"].as_str().unwrap();
    let original = PoseFile::load(&root.join(from)).unwrap();
    let (hand, _) = original.component("RIGHT_HAND_LANDMARKS").unwrap();
    let (body, _) = original.component("POSE_LANDMARKS").unwrap();
    assert_eq!(pose.frames, original.frames.div_ceil(2));
    for f in 0..pose.frames {
        for i in 0..21 {
            assert_eq!(pose.point(f, 0, i), original.point(2 * f, 0, hand + i));
        }
        for i in 0..33 {
            assert_eq!(pose.point(f, 0, 21 + i), original.point(2 * f, 0, body + i));
            let c = original.confidence(2 * f, 0, body + i);
            assert_eq!(pose.confidence(f, 0, 21 + i), c);
        }
    }
}
