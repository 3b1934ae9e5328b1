//! Offline performances recorded as rosbag2 bags, read back by two independent readers
//! (rosbags, and mcap with mcap-ros2-support).

mod common;

use common::*;
use serde_json::Value;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn read(dir: &std::path::Path, distro: &str) -> Value {
    fixture_json("read_bag.py", &[s(dir), distro])
}

/// Recorded every tick; `/diagnostics` at its published rate (1 Hz: every 240th tick).
const TICK_TOPICS: [&str; 3] = [
    "/joint_states",
    "/signbot/commands",
    "/signbot/joint_trajectory",
];

#[test]
fn a_recorded_performance_has_one_message_per_tick_on_every_topic() {
    if !have_bag_readers() {
        return;
    }
    for distro in ["jazzy", "humble"] {
        let dir = scratch(&format!("bag_{distro}")).join("father");
        let out = signbot(&[
            "perform",
            "father",
            "--record",
            s(&dir),
            "--distro",
            distro,
            "--epoch-ns",
            "1000000000000",
            "--json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let outcome: Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(outcome["success"], true);
        let err = String::from_utf8_lossy(&out.stderr);
        let ticks: u64 = err
            .split_whitespace()
            .skip_while(|w| *w != "recorded")
            .nth(1)
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("{err}"));
        let meta = std::fs::read_to_string(dir.join("metadata.yaml")).unwrap();
        assert!(
            meta.contains(if distro == "jazzy" {
                "version: 9"
            } else {
                "version: 5"
            }),
            "{meta}"
        );
        let bag = read(&dir, distro);
        for topic in TICK_TOPICS {
            assert_eq!(bag["rosbags"][topic], ticks, "{distro} {topic} (rosbags)");
            assert_eq!(bag["mcap"][topic], ticks, "{distro} {topic} (mcap)");
        }
        assert_eq!(bag["rosbags"]["/diagnostics"], ticks / 240, "{distro}");
        assert_eq!(bag["mcap"]["/diagnostics"], ticks / 240, "{distro}");
        assert_eq!(bag["rosbags"]["/robot_description"], 1);
        // Every chunk zstd-compressed; Jazzy's metadata says so.
        let chunks = bag["chunk_compression"].as_array().unwrap();
        assert!(
            !chunks.is_empty() && chunks.iter().all(|c| c == "zstd"),
            "{bag}"
        );
        if distro == "jazzy" {
            assert_eq!(bag["custom_data"]["mcap_chunk_compression"], "zstd");
        }
        assert_eq!(
            bag["names"].as_array().unwrap().len(),
            signbot::model::Model::signbot().ndofs()
        );
        assert_eq!(bag["first_command"]["label"], "joints");
        // Stamps advance by exactly one physics step (1/240 s) per tick.
        let stamps: Vec<u64> = bag["stamps"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap())
            .collect();
        assert_eq!(stamps[0], 1_000_000_000_000 + 4_166_667);
        for w in stamps.windows(2) {
            let d = w[1] - w[0];
            assert!((4_166_666..=4_166_667).contains(&d), "{d}");
        }
    }
}

#[test]
fn a_killed_recorder_leaves_a_readable_bag() {
    if !have_bag_readers() {
        return;
    }
    let dir = scratch("bag_killed").join("long");
    let signs: Vec<&str> = std::iter::repeat_n("snow", 40).collect();
    let mut args = vec!["perform"];
    args.extend(&signs);
    args.extend(["--record", s(&dir), "--split", "1"]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_signbot"))
        .args(&args)
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait until at least two flushes are on disk, then kill without warning.
    let meta = dir.join("metadata.yaml");
    let started = Instant::now();
    let flushed = loop {
        let count = std::fs::read_to_string(&meta)
            .ok()
            .and_then(|m| {
                m.lines()
                    .find(|l| {
                        l.trim_start().starts_with("message_count:") && l.starts_with("      ")
                    })
                    .and_then(|l| l.split(':').nth(1)?.trim().parse::<u64>().ok())
            })
            .unwrap_or(0);
        if count >= 480 {
            break count;
        }
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no flush seen"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the performance ended before it was killed"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    child.kill().unwrap();
    child.wait().unwrap();
    let bag = read(&dir, "jazzy");
    let js = bag["rosbags"]["/joint_states"].as_u64().unwrap();
    assert!(js >= flushed, "rosbags read {js}, metadata had {flushed}");
    for topic in TICK_TOPICS {
        assert_eq!(bag["rosbags"][topic].as_u64().unwrap(), js, "{topic}");
    }
}

#[test]
fn recording_refuses_an_existing_bag_and_bad_requests_fail_cleanly() {
    let dir = scratch("bag_exists");
    std::fs::write(dir.join("keep.txt"), "recorded earlier").unwrap();
    let out = signbot(&["perform", "yes", "--record", s(&dir)]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("already exists"));
    assert_eq!(
        std::fs::read_to_string(dir.join("keep.txt")).unwrap(),
        "recorded earlier"
    );
    for (args, expect) in [
        (vec!["perform", "../etc/passwd"], "not a sign name"),
        (vec!["perform", "yes", "--speed", "0"], "speed 0"),
        (vec!["perform", "yes", "--speed=-2"], "speed -2"),
        (vec!["perform", "nosuchsign"], "no sign `nosuchsign`"),
    ] {
        let out = signbot(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: {err}");
    }
}

fn have_bag_readers() -> bool {
    have_python_modules(
        "python3",
        "rosbags, mcap, mcap_ros2",
        "pip packages rosbags, mcap and mcap-ros2-support",
    )
}

/// Every message of a bag, in file order: (topic, log time, publish time, bytes).
fn messages(dir: &std::path::Path) -> Vec<(String, u64, u64, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    // bag_0.mcap, bag_1.mcap, ...: by the number, not the text.
    files.sort_by_key(|p| {
        let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
        stem.rsplit('_').next().unwrap().parse::<u64>().unwrap()
    });
    let mut all = Vec::new();
    for f in files {
        let bytes = std::fs::read(&f).unwrap();
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            all.push((
                m.channel.topic.clone(),
                m.log_time,
                m.publish_time,
                m.data.into_owned(),
            ));
        }
    }
    all
}

#[test]
fn the_same_performance_records_the_same_messages() {
    let run = |name: &str| {
        let dir = scratch(name).join("bag");
        let out = signbot(&[
            "perform",
            "yes",
            "B-O-B",
            "--record",
            s(&dir),
            "--epoch-ns",
            "1700000000000000000",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        messages(&dir)
    };
    let (a, b) = (run("same-a"), run("same-b"));
    assert_eq!(a.len(), b.len());
    assert!(a.len() > 3 * 1000, "only {} messages", a.len());
    let mut diagnostics = 0;
    for (x, y) in a.iter().zip(&b) {
        assert_eq!((&x.0, x.1, x.2), (&y.0, y.1, y.2), "topic and times");
        if x.0 == "/diagnostics" {
            // Loop rate and inference latency are measured on the wall clock.
            diagnostics += 1;
        } else {
            assert!(x.3 == y.3, "{} at {} differs", x.0, x.1);
        }
    }
    assert!(diagnostics > 4, "{diagnostics} diagnostics");
}

#[test]
fn a_performance_on_a_robot_records_the_robots_joints() {
    if !have_bag_readers() {
        return;
    }
    let dir = scratch("bag_gr1t2").join("father-john");
    let out = signbot(&[
        "perform",
        "father",
        "J-O-H-N",
        "--body",
        "gr1t2",
        "--record",
        s(&dir),
        "--json",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let outcome: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(outcome["success"], true, "{outcome}");
    let bag = read(&dir, "jazzy");
    let gr1t2 = signbot::model::Model::body("gr1t2").unwrap();
    let names: Vec<String> = bag["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_owned())
        .collect();
    assert_eq!(names, gr1t2.dof_names());
    assert!(names.iter().any(|n| n == "R_thumb_proximal_yaw_joint"));
}
