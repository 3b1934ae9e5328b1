//! The MediaPipe Holistic importer (`signbot import pose`) on real signers' keypoints, the
//! 600 files of spoken-to-signed's fingerspelling lexicon, and through the CLI on damaged
//! files; and the ASL alphabet `policies/fs-a` … `fs-z` that `scripts/fingerspelling` makes
//! from that lexicon.

mod common;

use common::*;
use nalgebra::{Point3, Vector3};
use signbot::model::Model;
use signbot::motion::handshape::{FINGER_NAMES, HANDSHAPES};
use signbot::motion::holistic::{self, Options, Placement, Report, HAND_POINTS};
use signbot::motion::pose::{Component, PoseFile, Version};
use signbot::motion::Clip;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const PACKAGE: &str = "spoken-to-signed==0.4.0 (pip install --no-deps)";

/// spoken-to-signed's `assets/fingerspelling_lexicon`, or `None` (skipping) if it is not
/// installed. The counts and the alphabet below are those of version 0.4.0.
fn lexicon() -> Option<PathBuf> {
    if !have_tool("python3", "python3")
        || !have_python_modules("python3", "spoken_to_signed", PACKAGE)
    {
        return None;
    }
    let code = "import spoken_to_signed, os, importlib.metadata as m; \
         print(m.version('spoken-to-signed')); \
         print(os.path.join(os.path.dirname(spoken_to_signed.__file__), 'assets', 'fingerspelling_lexicon'))";
    let text = String::from_utf8(python(&["-c".as_ref(), code.as_ref()])).unwrap();
    let (version, path) = text.trim().split_once('\n').unwrap();
    assert_eq!(version, "0.4.0", "these tests need {PACKAGE}");
    Some(PathBuf::from(path))
}

/// Every `.pose` file of the lexicon, relative to it (`lang/name.pose`), sorted.
fn pose_files(root: &Path) -> Vec<String> {
    files_one_below(root, "pose")
}

/// The ASL letters of `data.csv` (path,spoken_language,signed_language,start,end,words,...)
/// as (letter, path), in file order, as `scripts/fingerspelling` reads them.
fn asl_letters(root: &Path) -> Vec<(char, String)> {
    let csv = std::fs::read_to_string(root.join("data.csv")).unwrap();
    let letters: Vec<(char, String)> = csv
        .lines()
        .skip(1)
        .filter_map(|line| {
            let cols: Vec<&str> = line.split(',').collect();
            (cols.get(2) == Some(&"ase")).then(|| {
                let word = cols[5].to_lowercase();
                assert_eq!(word.len(), 1, "unexpected ASL entry {line}");
                (word.chars().next().unwrap(), cols[0].to_owned())
            })
        })
        .collect();
    assert_eq!(letters.len(), 26);
    letters
}

/// An import's clip and report, or its error as text.
type Imported = Result<(Clip, Report), String>;

/// Imports `files` (relative to `root`) in-process on two threads.
fn import_all(
    model: &Model,
    root: &Path,
    files: &[String],
    opts: &Options,
) -> Vec<(String, Imported)> {
    let mut out: Vec<(usize, String, Imported)> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..2)
            .map(|w| {
                s.spawn(move || {
                    files
                        .iter()
                        .enumerate()
                        .filter(|(i, _)| i % 2 == w)
                        .map(|(i, f)| {
                            let r = holistic::import_file(model, &root.join(f), opts)
                                .map_err(|e| e.to_string());
                            (i, f.clone(), r)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    out.sort_by_key(|r| r.0);
    out.into_iter().map(|(_, f, r)| (f, r)).collect()
}

/// Frames in which `side`'s hand has all 21 points, and how many of those have a point more
/// than the picture's size outside it.
fn hand_frames(pose: &PoseFile, side: &str) -> (usize, usize) {
    let (first, _) = pose
        .component(&format!("{}_HAND_LANDMARKS", side.to_uppercase()))
        .unwrap();
    let size = pose.width.max(pose.height) as f32;
    let (mut complete, mut outliers) = (0, 0);
    for f in 0..pose.frames {
        let points = first..first + 21;
        if points
            .clone()
            .all(|i| pose.confidence(f, 0, i).unwrap() > 0.0)
        {
            complete += 1;
            let far = |v: f32| v < -size || v > 2.0 * size;
            outliers += usize::from(points.into_iter().any(|i| {
                let p = pose.point(f, 0, i).unwrap();
                far(p[0]) || far(p[1])
            }));
        }
    }
    (complete, outliers)
}

/// Every value of every frame finite and inside its joint's limits.
fn check_limits(model: &Model, name: &str, clip: &Clip) {
    assert_eq!(clip.joints, model.dof_names(), "{name}");
    for (f, q) in clip.frames.iter().enumerate() {
        for (v, dof) in q.iter().zip(model.dofs()) {
            assert!(
                v.is_finite() && *v >= dof.lower && *v <= dof.upper,
                "{name}: frame {f}: {} = {v} outside [{}, {}]",
                dof.name,
                dof.lower,
                dof.upper
            );
        }
    }
}

#[test]
fn every_real_file_imports_within_the_joint_limits() {
    let Some(root) = lexicon() else { return };
    let files = pose_files(&root);
    assert_eq!(
        files.len(),
        600,
        "spoken-to-signed 0.4.0 ships 600 .pose files"
    );
    let model = std::sync::Arc::new(Model::signbot());
    let start = Instant::now();
    let results = import_all(&model, &root, &files, &Options::default());
    let took = start.elapsed().as_secs_f64();
    let (mut frames, mut dropped) = (0, 0);
    let mut with_outliers: Vec<&str> = Vec::new();
    let mut worst_wrist = (0.0, String::new());
    let mut worst_turn = (0.0, String::new());
    let (mut wrists, mut turns) = (Vec::new(), Vec::new());
    for (name, r) in &results {
        let (clip, report) = r.as_ref().unwrap_or_else(|e| panic!("{name}: {e}"));
        check_limits(&model, name, clip);
        assert_eq!(
            (report.frames, report.trimmed),
            (clip.frames.len(), (0, 0)),
            "{name}"
        );
        frames += clip.frames.len();
        let sides: Vec<&str> = report.hands.iter().map(|h| h.side).collect();
        // ASL's letters have only the right hand, Irish's only the left.
        if name.starts_with("ase/") {
            assert_eq!(sides, ["right"], "{name}");
        }
        if name.starts_with("ise/") {
            assert_eq!(sides, ["left"], "{name}");
        }
        // Hands with points far outside the picture (two gss files have coordinates in the
        // thousands in a 500-pixel video) are estimation errors: no such frame is imported.
        let pose = PoseFile::load(&root.join(name)).unwrap();
        for h in &report.hands {
            let (complete, outliers) = hand_frames(&pose, h.side);
            assert!(
                h.detected <= complete - outliers,
                "{name}: {} hand imported in {} frames of {complete}, {outliers} of them far outside the picture",
                h.side,
                h.detected
            );
            dropped += outliers;
            if outliers > 0 {
                with_outliers.push(name);
            }
            wrists.push(h.wrist_error_m);
            turns.push(h.orientation_error_deg);
            if h.wrist_error_m > worst_wrist.0 {
                worst_wrist = (h.wrist_error_m, format!("{name} {}", h.side));
            }
            if h.orientation_error_deg > worst_turn.0 {
                worst_turn = (h.orientation_error_deg, format!("{name} {}", h.side));
            }
        }
    }
    assert!(dropped > 0, "the gss outliers were not seen");
    assert!(
        with_outliers.len() == 2 && with_outliers.iter().all(|n| n.starts_with("gss/")),
        "hands far outside the picture in {with_outliers:?}"
    );
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (median_wrist, median_turn) = (median(&mut wrists), median(&mut turns));
    eprintln!(
        "imported {} files ({frames} frames) in {took:.1} s on 2 threads, {dropped} hand frames far outside the picture left out; worst wrist miss {:.1} mm ({}), worst hand orientation miss {:.1}° ({}); over the {} hands, median misses {:.1} mm and {:.1}°",
        results.len(),
        worst_wrist.0 * 1e3,
        worst_wrist.1,
        worst_turn.0,
        worst_turn.1,
        wrists.len(),
        median_wrist * 1e3,
        median_turn
    );
    // Where the signer's hand is placed as recorded, signbot's arm cannot always reach it
    // or turn its hand as the signer's, and the keypoints themselves are estimates. Measured
    // over the 676 hands: worst wrist miss 554.5 mm (gss/fs-stsac418fb13dce8b253c46824b350b6927
    // right, the file whose hand is far outside the picture in 144 of its 258 frames: the
    // frames kept are poor estimates too; the next worst is 302.5 mm), worst orientation miss
    // 138.2° (cse/fs-stsd917535fbdcfc791d4f67c5d99cb1f8a left; next 131.0°); medians 32.2 mm
    // and 10.4°. Bounds: the worsts about 10% above what was measured (600 mm, 150°), so a
    // solver that diverges on some file fails; the medians 25% above (40 mm, 13°), so a
    // regression on most files fails even where no single file gets worse than the worst.
    assert!(
        worst_wrist.0 < 0.6,
        "worst wrist miss {:.1} mm ({})",
        worst_wrist.0 * 1e3,
        worst_wrist.1
    );
    assert!(
        worst_turn.0 < 150.0,
        "worst hand orientation miss {:.1}° ({})",
        worst_turn.0,
        worst_turn.1
    );
    assert!(
        median_wrist < 0.04 && median_turn < 13.0,
        "median misses {:.1} mm and {median_turn:.1}°",
        median_wrist * 1e3
    );
}

#[test]
fn the_asl_letters_import_trimmed_and_in_the_neutral_place() {
    let Some(root) = lexicon() else { return };
    let letters = asl_letters(&root);
    let z = letters.iter().find(|(c, _)| *c == 'z').unwrap().1.clone();
    let files: Vec<String> = letters.into_iter().map(|(_, f)| f).collect();
    let model = std::sync::Arc::new(Model::signbot());
    let opts = Options {
        trim: true,
        placement: Placement::Neutral,
        ..Options::default()
    };
    let start = Instant::now();
    let results = import_all(&model, &root, &files, &opts);
    let (mut cut, mut worst) = (0, (0.0f64, 0.0f64));
    let (mut untrimmed, mut others) = (Vec::new(), (0.0f64, 0.0f64));
    for (name, r) in &results {
        let (clip, report) = r.as_ref().unwrap_or_else(|e| panic!("{name}: {e}"));
        check_limits(&model, name, clip);
        let total = PoseFile::load(&root.join(name)).unwrap().frames;
        assert_eq!(
            clip.frames.len() + report.trimmed.0 + report.trimmed.1,
            total,
            "{name}"
        );
        // At least 0.4 s of each letter stays (measured: C, N and O keep the fewest, 18
        // frames, 0.68 s).
        assert!(clip.duration() >= 0.4, "{name}: {report:?}");
        cut += report.trimmed.0 + report.trimmed.1;
        if report.trimmed.0 == 0 || report.trimmed.1 == 0 {
            untrimmed.push(name.as_str());
        }
        let h = &report.hands[0];
        worst = (
            worst.0.max(h.wrist_error_m),
            worst.1.max(h.orientation_error_deg),
        );
        if *name != z {
            others = (
                others.0.max(h.wrist_error_m),
                others.1.max(h.orientation_error_deg),
            );
        }
    }
    // The recordings start with the hand rising into view and end with it dropping: trim
    // cuts 172 frames, and every letter but Z loses frames at both ends (measured: H loses
    // 3 and 1; Z none).
    assert!(cut >= 150, "trim cut only {cut} frames");
    assert_eq!(untrimmed, [z.as_str()], "letters not trimmed at both ends");
    // In the neutral place the arm reaches every letter's hand but Z's end: measured worst
    // 61.5 mm and 21.0° (Z, whose last stroke turns the hand to the forearm roll's and the
    // wrist deviation's limits); every other letter within 5 mm and 2° (measured: X, 4.6 mm
    // and 1.5°).
    assert!(worst.0 < 0.075 && worst.1 < 25.0, "{worst:?}");
    assert!(others.0 < 0.005 && others.1 < 2.0, "{others:?}");
    eprintln!(
        "26 ASL letters trimmed and placed in {:.1} s; trim cut {cut} frames; worst wrist miss {:.1} mm, hand orientation miss {:.1}°",
        start.elapsed().as_secs_f64(),
        worst.0 * 1e3,
        worst.1
    );
}

/// The alphabet as committed: (letter, clip), a to z.
fn alphabet() -> Vec<(char, Clip)> {
    ('a'..='z')
        .map(|c| {
            let path = root().join(format!("policies/fs-{c}/clip.json"));
            (c, Clip::load(&path).unwrap())
        })
        .collect()
}

#[test]
fn the_alphabet_is_what_scripts_fingerspelling_makes_now() {
    let Some(root) = lexicon() else { return };
    // The options below are the script's.
    let script = std::fs::read_to_string(common::root().join("scripts/fingerspelling")).unwrap();
    assert!(
        script.contains(r#"import pose "$path" --trim --place neutral"#),
        "scripts/fingerspelling changed its options: change this test with it"
    );
    let dir = scratch("holistic_alphabet");
    for (letter, path) in asl_letters(&root) {
        let name = format!("fs-{letter}");
        let out = dir.join(format!("{name}.json"));
        // From the lexicon folder, as the script runs it, so `source` names `ase/...`.
        let run = Command::new(env!("CARGO_BIN_EXE_signbot"))
            .args(["import", "pose", &path, "--trim", "--place", "neutral"])
            .args(["--name", &name, "-o", s(&out)])
            .current_dir(&root)
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{path}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let now = Clip::load(&out).unwrap();
        let committed =
            Clip::load(&common::root().join(format!("policies/{name}/clip.json"))).unwrap();
        let regenerate = "run scripts/fingerspelling and commit policies/fs-*";
        assert_eq!(
            (&now.name, now.fps, now.loop_mode, &now.joints, &now.source),
            (
                &committed.name,
                committed.fps,
                committed.loop_mode,
                &committed.joints,
                &committed.source
            ),
            "{name}: {regenerate}"
        );
        assert_eq!(
            now.frames.len(),
            committed.frames.len(),
            "{name}: {regenerate}"
        );
        for (f, (a, b)) in now.frames.iter().zip(&committed.frames).enumerate() {
            for (j, (x, y)) in a.iter().zip(b).enumerate() {
                assert!(
                    (x - y).abs() <= 1e-9,
                    "{name}: frame {f}: {}: {x} now, {y} committed: {regenerate}",
                    now.joints[j]
                );
            }
        }
    }
}

/// Fingertips of the right hand relative to the wrist (`right_hand_link` origin) in pose
/// `q`: in body axes, or in the hand's own frame.
fn tips(model: &Model, q: &[f64], in_hand: bool) -> Vec<Vector3<f64>> {
    let poses = model.link_poses(q);
    let hand = poses[model.link("right_hand_link").unwrap()];
    FINGER_NAMES
        .iter()
        .map(|f| {
            let tip = poses[model.link(&format!("right_{f}_tip")).unwrap()]
                .translation
                .vector;
            if in_hand {
                hand.inverse_transform_point(&Point3::from(tip)).coords
            } else {
                tip - hand.translation.vector
            }
        })
        .collect()
}

/// Pose at fraction `t` (0..=1) of the clip.
fn at(clip: &Clip, t: f64) -> Vec<f64> {
    clip.pose(t * clip.duration())
}

#[test]
fn every_letter_looks_different_from_every_other() {
    // Letters that share a handshape differ by orientation (G/Q, K/P) or by movement (I/J,
    // D/Z): fingertips relative to the wrist in body axes, at 9 moments of each clip.
    let model = std::sync::Arc::new(Model::signbot());
    let letters: Vec<(char, Vec<Vec<Vector3<f64>>>)> = alphabet()
        .iter()
        .map(|(c, clip)| {
            let moments = (0..9)
                .map(|k| tips(&model, &at(clip, k as f64 / 8.0), false))
                .collect();
            (*c, moments)
        })
        .collect();
    let mut closest = (f64::INFINITY, ' ', ' ');
    for (i, (a, ta)) in letters.iter().enumerate() {
        for (b, tb) in &letters[i + 1..] {
            let most = ta
                .iter()
                .zip(tb)
                .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).norm()))
                .fold(0.0, f64::max);
            if most < closest.0 {
                closest = (most, *a, *b);
            }
            // Measured closest: E and S, 2.5 cm (before the fixes of this test's commit:
            // U and V, 2.4 cm).
            assert!(
                most >= 0.015,
                "{a} and {b}: no fingertip differs by 1.5 cm ({most:.4} m)"
            );
        }
    }
    eprintln!(
        "closest letters: {} and {}, {:.1} cm apart at most",
        closest.1,
        closest.2,
        closest.0 * 100.0
    );
}

#[test]
fn letters_named_after_handshapes_take_those_handshapes() {
    // At the middle of the letter, fingertips in the hand frame against the authored shape on
    // the zero pose. Measured: means 1.5 (O) to 4.3 cm (C), worst tip 6.4 cm (L's thumb: the
    // signer's thumb is not signbot's); bounds 4.5 and 7.5 cm. The thumb is the worst tip of
    // every letter. The nearest shape is sought among the chart's 13 (the library's first):
    // of ASL-LEX's finer classes added after them, T is as near a signer's A as A is (2.3
    // against 2.7 cm), closer than these recordings tell shapes apart.
    let model = std::sync::Arc::new(Model::signbot());
    let authored: Vec<(&str, Vec<Vector3<f64>>)> = HANDSHAPES[..13]
        .iter()
        .map(|h| {
            let mut q = model.zero_pose();
            h.apply(&model, "right", &mut q);
            (h.name, tips(&model, &q, true))
        })
        .collect();
    let mean = |a: &[Vector3<f64>], b: &[Vector3<f64>]| {
        a.iter().zip(b).map(|(p, q)| (p - q).norm()).sum::<f64>() / a.len() as f64
    };
    for (letter, clip) in alphabet() {
        let name = letter.to_ascii_uppercase().to_string();
        let Some((_, want)) = authored.iter().find(|(n, _)| *n == name) else {
            continue;
        };
        let got = tips(&model, &at(&clip, 0.5), true);
        let distances: Vec<f64> = got.iter().zip(want).map(|(p, q)| (p - q).norm()).collect();
        let nearest = authored
            .iter()
            .min_by(|a, b| mean(&got, &a.1).total_cmp(&mean(&got, &b.1)))
            .unwrap();
        eprintln!(
            "{name}: mean {:.1} cm, tips {:.1?} cm, nearest authored shape {} ({:.1} cm)",
            mean(&got, want) * 100.0,
            distances.iter().map(|d| d * 100.0).collect::<Vec<_>>(),
            nearest.0,
            mean(&got, &nearest.1) * 100.0
        );
        assert!(mean(&got, want) <= 0.045, "{name}");
        assert!(distances.iter().all(|&d| d <= 0.075), "{name}");
        assert!(
            distances[1..].iter().all(|&d| d < distances[0]),
            "{name}: the thumb ({:?}) is not the worst tip: {distances:?}",
            FINGER_NAMES[0]
        );
        assert_eq!(nearest.0, name, "{name}: nearest authored handshape");
    }
}

/// The largest distance between two positions of the most-moving fingertip over the clip
/// (body axes, world frame).
fn tip_travel(model: &Model, clip: &Clip) -> f64 {
    let poses: Vec<Vec<Vector3<f64>>> = clip
        .frames
        .iter()
        .map(|q| {
            let p = model.link_poses(q);
            FINGER_NAMES
                .iter()
                .map(|f| {
                    p[model.link(&format!("right_{f}_tip")).unwrap()]
                        .translation
                        .vector
                })
                .collect()
        })
        .collect();
    (0..5)
        .map(|t| {
            let mut span = 0.0f64;
            for a in &poses {
                for b in &poses {
                    span = span.max((a[t] - b[t]).norm());
                }
            }
            span
        })
        .fold(0.0, f64::max)
}

#[test]
fn j_and_z_carry_their_movement() {
    let model = std::sync::Arc::new(Model::signbot());
    let clips = alphabet();
    let travel = |c: char| tip_travel(&model, &clips[(c as u8 - b'a') as usize].1);
    let (i, j, d, z) = (travel('i'), travel('j'), travel('d'), travel('z'));
    eprintln!(
        "most-moving fingertip travels: I {:.1} cm, J {:.1} cm, D {:.1} cm, Z {:.1} cm",
        i * 100.0,
        j * 100.0,
        d * 100.0,
        z * 100.0
    );
    // Measured: J 22.3 and Z 48.3 cm against I 1.8 and D 3.8 cm (a held letter still sways).
    // Bounds: J and Z over 12 cm, I and D under 7 cm, and at least 3 times their twin.
    assert!(j > 0.12 && z > 0.12, "J {j} m, Z {z} m");
    assert!(i < 0.07 && d < 0.07, "I {i} m, D {d} m");
    assert!(j > 3.0 * i && z > 3.0 * d, "J {j} vs I {i}, Z {z} vs D {d}");
}

/// A small importable file: shoulders and a flat right hand, fingers up, in 3 frames; the
/// left hand never detected.
fn synthetic() -> PoseFile {
    let component = |name: &str, points: Vec<String>| Component {
        name: name.into(),
        format: "XYZC".into(),
        points,
        limbs: vec![],
        colors: vec![],
    };
    let hand: Vec<String> = HAND_POINTS.iter().map(|p| p.to_string()).collect();
    let components = vec![
        component(
            "POSE_LANDMARKS",
            vec!["LEFT_SHOULDER".into(), "RIGHT_SHOULDER".into()],
        ),
        component("RIGHT_HAND_LANDMARKS", hand.clone()),
        component("LEFT_HAND_LANDMARKS", hand),
    ];
    let (mut data, mut confidence) = (Vec::new(), Vec::new());
    for f in 0..3 {
        // The signer's left shoulder is on the image's right.
        for p in [[740.0, 300.0, 0.0], [540.0, 300.0, 0.0]] {
            data.extend(p);
            confidence.push(1.0);
        }
        // Wrist, then thumb and four fingers of 4 points each, rising from the palm.
        let wrist = [560.0 + f as f32, 420.0, 0.0];
        data.extend(wrist);
        for (k, dx) in [-30.0f32, -18.0, -4.0, 8.0, 20.0].iter().enumerate() {
            let base = if k == 0 { 20.0 } else { 50.0 };
            for j in 0..4 {
                let up = base + 12.0 * j as f32;
                data.extend([wrist[0] + dx, wrist[1] - up, -0.01 * j as f32]);
            }
        }
        confidence.extend([1.0; 21]);
        data.extend([0.0; 63]);
        confidence.extend([0.0; 21]);
    }
    PoseFile {
        version: Version::V0_2,
        width: 1280,
        height: 720,
        depth: 0,
        components,
        fps: 25.0,
        frames: 3,
        people: 1,
        points: 44,
        dims: 3,
        data,
        confidence,
    }
}

#[test]
fn the_cli_refuses_bad_files_and_options_naming_file_and_field_and_writes_nothing() {
    let dir = scratch("holistic_cli");
    let out = dir.join("out.json");
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    };
    let bytes = synthetic().to_bytes_v02().unwrap();
    let good = write("good.pose", &bytes);
    // The undamaged file imports: the errors below come from the damage.
    signbot_ok(&["import", "pose", s(&good), "-o", s(&out)]);
    assert!(Clip::load(&out).is_ok());
    std::fs::remove_file(&out).unwrap();

    let cut = write("cut.pose", &bytes[..bytes.len() - 7]);
    let mut v = bytes.clone();
    v[..4].copy_from_slice(&0.3f32.to_le_bytes());
    let version = write("version.pose", &v);
    let mut nobody = synthetic();
    (nobody.people, nobody.data, nobody.confidence) = (0, vec![], vec![]);
    let nobody = write("nobody.pose", &nobody.to_bytes_v02().unwrap());
    let absent = dir.join("absent.pose");
    // The last frame of confidences (44 points × 4 bytes) is the one cut short.
    let frame = 44 * 4;
    let cases: Vec<(Vec<&str>, &Path, String)> = vec![
        (
            vec![],
            &cut,
            format!(
                "file: byte {}: truncated in body.confidence (frame 2 of 3): need {frame} bytes, {} left",
                bytes.len() - frame,
                frame - 7
            ),
        ),
        (vec![], &version, "file: byte 0: header.version: 0.3 is not a .pose version".into()),
        (vec![], &nobody, "people: the file holds no people".into()),
        (
            vec!["--hand", "left"],
            &good,
            "LEFT_HAND_LANDMARKS: the left hand is never detected: all-zero (confidence 0) in all 3 frame(s)".into(),
        ),
        (
            vec!["--hand", "both"],
            &good,
            "LEFT_HAND_LANDMARKS: the left hand is never detected".into(),
        ),
        (vec!["--depth", "0.9"], &good, "depth: 0.9 m is not between 0.05 and 0.6".into()),
        (vec!["--fps", "0"], &good, "fps: 0 is not a frame rate".into()),
        (vec![], &absent, "file: ".into()),
    ];
    for (extra, file, want) in cases {
        let mut args = vec!["import", "pose", s(file), "-o", s(&out)];
        args.extend(extra.iter().copied());
        let run = signbot(&args);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{args:?}: {stderr}");
        let prefix = format!("error: {}: {want}", file.display());
        assert!(
            stderr.contains(&prefix),
            "{args:?}:\n{stderr}\nwanted {prefix}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    // Nothing half-written either.
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.ends_with(".pose"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn the_cli_refuses_the_missing_hand_of_a_real_recording() {
    // ASL's letters are right-handed: the left hand is all-zero in every frame.
    let Some(root) = lexicon() else { return };
    let (_, a) = &asl_letters(&root)[0];
    let file = root.join(a);
    let out = scratch("holistic_cli_asl").join("a.json");
    let run = signbot(&["import", "pose", s(&file), "--hand", "left", "-o", s(&out)]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    let frames = PoseFile::load(&file).unwrap().frames;
    let want = format!(
        "error: {}: LEFT_HAND_LANDMARKS: the left hand is never detected: all-zero (confidence 0) in all {frames} frame(s)",
        file.display()
    );
    assert!(stderr.contains(&want), "{stderr}");
    assert!(!out.exists());
    // The right hand imports.
    signbot_ok(&["import", "pose", s(&file), "--hand", "right", "-o", s(&out)]);
    assert!(Clip::load(&out).is_ok());
}
