//! Every motion file that PyPI's pybullet ships in `pybullet_data/data/motions` (DeepMimic's
//! humanoid clips, its walker variations and a quadruped's walk) through the DeepMimic
//! importer and, for the humanoid ones, ideal retargeting.
//!
//! The bounds come from measuring these clips. Eight of them reach where the model's
//! shoulders (twist ±1.6 rad, abduction up to 1.6) or chest cannot follow: arms overhead
//! with the palms turned, a roll, a cartwheel. There even the best equivalent joint angles
//! miss by up to 0.9 rad (dance_a's left shoulder), and the importer accepts up to about
//! 1.3 rad for a while rather than jump between solutions; so a bound like 0.1 rad holds
//! only for the other clips, where nothing beyond 0.05 rad is clamped.

mod common;

use common::*;
use nalgebra::{Quaternion, UnitQuaternion};
use serde_json::Value;
use signbot::model::Model;
use signbot::motion::deepmimic;
use std::path::{Path, PathBuf};

/// Clips that reach beyond the model's limits, with the lowest retargeting score accepted
/// (measured: backflip 1684, cartwheel 1929, dance_a 1617, dance_b 1945, punch 1988, roll
/// 1796, spin 1952, spinkick 1538; before branch choice and ramps dance_a scored 1416,
/// dance_b 1785, spinkick 1585). The bounds leave room for the physics' sensitivity: a
/// change in the last bit of a value moves these scores by up to 25.
const BEYOND_LIMITS: [(&str, f64); 8] = [
    ("humanoid3d_backflip", 1600.0),
    ("humanoid3d_cartwheel", 1850.0),
    ("humanoid3d_dance_a", 1525.0),
    ("humanoid3d_dance_b", 1850.0),
    ("humanoid3d_punch", 1900.0),
    ("humanoid3d_roll", 1700.0),
    ("humanoid3d_spin", 1875.0),
    ("humanoid3d_spinkick", 1450.0),
];
/// Largest clamp and rotation error there (measured: clamp 1.335 rad, dance_a's left
/// shoulder twist; rotation 1.171 rad, dance_a's left shoulder; before, 7.1 and 3.1).
const BEYOND_BOUND: f64 = 1.4;
/// Largest clamp and rotation error in the other clips (measured 0.043 rad, crawl's chest).
const WITHIN_BOUND: f64 = 0.05;
/// Lowest retargeting score of the other clips (measured 1819, run).
const WITHIN_SCORE: f64 = 1750.0;

/// pybullet_data's motions folder, or `None` (skipping) where pybullet is not installed.
fn motions_dir() -> Option<PathBuf> {
    if !have_python_modules("python3", "pybullet_data", "pybullet (PyPI)") {
        return None;
    }
    let out = std::process::Command::new("python3")
        .args([
            "-c",
            "import pybullet_data; print(pybullet_data.getDataPath())",
        ])
        .output()
        .expect("python3 runs");
    let dir = PathBuf::from(String::from_utf8(out.stdout).unwrap().trim()).join("data/motions");
    assert!(dir.is_dir(), "{} is missing", dir.display());
    Some(dir)
}

/// The `.txt` files in `dir` and its subfolders.
fn motion_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            out.extend(motion_files(&p));
        } else if p.extension().is_some_and(|e| e == "txt") {
            out.push(p);
        }
    }
    out.sort();
    out
}

/// Largest angle (rad) between the clip's chest, neck and shoulder rotations and the
/// source's quaternions, frame by frame.
fn worst_rotation_error(model: &Model, frames: &[Value], clip: &signbot::motion::Clip) -> f64 {
    let mut worst: f64 = 0.0;
    for (group, column) in [
        ("chest", 8),
        ("neck", 12),
        ("right_shoulder", 25),
        ("left_shoulder", 39),
    ] {
        let g = model.groups().iter().position(|g| g.name == group).unwrap();
        let kin = &model.group_kinematics()[g];
        for (src, q) in frames.iter().zip(&clip.frames) {
            let v: Vec<f64> = (column..column + 4)
                .map(|c| src[c].as_f64().unwrap())
                .collect();
            // DeepMimic (x, y, z) is our (x, −z, y).
            let want = UnitQuaternion::new_normalize(Quaternion::new(v[0], v[1], -v[3], v[2]));
            worst = worst.max(kin.rotation(q).angle_to(&want));
        }
    }
    worst
}

#[test]
fn every_pybullet_motion_imports_or_is_refused_clearly() {
    let Some(dir) = motions_dir() else {
        return;
    };
    let model = std::sync::Arc::new(Model::signbot());
    let scratch = scratch("pybullet_motions");
    let (mut humanoids, mut refused) = (Vec::new(), Vec::new());
    for path in motion_files(&dir) {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(&path).unwrap();
        let source: Value = serde_json::from_str(&text).unwrap();
        let frames = source["Frames"].as_array().unwrap();
        let values = frames[0].as_array().unwrap().len();
        if values != deepmimic::BODY_COLUMNS && values != deepmimic::WHOLE_BODY_COLUMNS {
            let out = signbot(&["import", "deepmimic", s(&path), "-o", s(&scratch.join("x"))]);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(1), "{name}: {err}");
            assert!(err.contains(s(&path)), "{err}");
            assert!(
                err.contains(&format!("has {values} values; expected 44")),
                "{err}"
            );
            assert!(err.contains("not a humanoid"), "{err}");
            assert!(!err.contains("panicked"), "{err}");
            refused.push(name);
            continue;
        }
        let (clip, report) = deepmimic::import_file(&model, &path)
            .unwrap_or_else(|e| panic!("{name} does not import: {e}"));
        let beyond = BEYOND_LIMITS.iter().find(|(n, _)| *n == name);
        let bound = if beyond.is_some() {
            BEYOND_BOUND
        } else {
            WITHIN_BOUND
        };
        let clamp = report.clamped.iter().map(|c| c.2).fold(0.0, f64::max);
        assert!(
            clamp < bound,
            "{name}: clamped up to {clamp} rad: {report:?}"
        );
        // Resampled clips have other frame times than their source: compared where not.
        let mut rotation = f64::NAN;
        if report.resampled.is_none() {
            assert_eq!(report.frames, frames.len(), "{name}");
            rotation = worst_rotation_error(&model, frames, &clip);
            assert!(rotation < bound, "{name}: rotations off by {rotation} rad");
        }
        let e = retarget_motion(&path);
        let score = e["score"].as_f64().unwrap();
        let floor = beyond.map_or(WITHIN_SCORE, |b| b.1);
        eprintln!(
            "{name}: {} frames at {:.1} fps, {} normalised, clamp {clamp:.3}, rotation error \
             {rotation:.3}, jumps {:?}, score {score:.1}",
            report.frames, clip.fps, report.normalised, report.jumps
        );
        assert!(score >= floor && score <= 2000.0, "{name}: score {score}");
        humanoids.push(name);
    }
    // pybullet 3.2 ships 15 humanoid3d clips, five walker variations and laikago_walk.
    let clips = humanoids.iter().filter(|n| n.starts_with("humanoid3d_"));
    assert_eq!(clips.count(), 15, "{humanoids:?}");
    assert!(refused.contains(&"laikago_walk".to_string()), "{refused:?}");
    for (name, _) in BEYOND_LIMITS {
        assert!(humanoids.iter().any(|n| n == name), "{name} missing");
    }
}
