//! The node against eProsima Fast DDS, the middleware of ROS 2's default RMW
//! (rmw_fastrtps_cpp), for both distributions signbot builds for.
//!
//! The peer (`tests/fixtures/fastdds/peer.cpp`) is C++ on Debian's Fast DDS 2.9, with types
//! generated the way ROS 2 makes them: `.msg`/`.srv` → `.idl` by rosidl_adapter, `.idl` → C++ by
//! fastddsgen with ROS 2's DDS names. Its standard message files come from the schemas signbot
//! writes into bags, and `signbot_msgs` from `msgs/`, so a field signbot got wrong on the wire
//! shows up as a peer that reads garbage or nothing. The Jazzy test runs this crate's binary;
//! the Humble one runs a `--features humble` build named by `SIGNBOT_HUMBLE_BIN` (the project's
//! test script builds it).

mod common;

use common::dds::*;
use common::*;
use serde_json::Value;
use signbot::interfaces::topics::topics;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;

/// The interface files of every type the node publishes or serves, as a tree of ROS packages
/// (`PKG/msg/Name.msg`, `PKG/srv/Name.srv`), into `dir`.
fn write_interfaces(dir: &Path) {
    let _ = std::fs::remove_dir_all(dir);
    for t in topics("signbot") {
        if t.ros_type.starts_with("signbot_msgs/") {
            continue; // from msgs/, below
        }
        let schema = signbot::interfaces::schema(t.ros_type).expect("every topic has a schema");
        // The schema is the type's definition, then each type it uses after a line of `=`
        // and `MSG: pkg/Type`.
        let mut name = t.ros_type.replace("/msg/", "/");
        for (i, part) in schema.split(&"=".repeat(80)).enumerate() {
            let text = if i == 0 {
                part.to_string()
            } else {
                let (head, body) = part.trim_start_matches('\n').split_once('\n').unwrap();
                name = head.strip_prefix("MSG: ").unwrap().to_string();
                body.to_string()
            };
            let (pkg, ty) = name.split_once('/').unwrap();
            let d = dir.join(pkg).join("msg");
            std::fs::create_dir_all(&d).unwrap();
            std::fs::write(d.join(format!("{ty}.msg")), text).unwrap();
        }
    }
    for kind in ["msg", "srv"] {
        let d = dir.join("signbot_msgs").join(kind);
        std::fs::create_dir_all(&d).unwrap();
        for f in std::fs::read_dir(root().join("msgs").join(kind)).unwrap() {
            let f = f.unwrap().path();
            std::fs::copy(&f, d.join(f.file_name().unwrap())).unwrap();
        }
    }
}

/// Every file under `dir`, path and contents, in order: what the built peer depends on.
fn fingerprint(dir: &Path, out: &mut Vec<u8>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for e in entries {
        if e.is_dir() {
            fingerprint(&e, out);
        } else {
            out.extend(e.to_string_lossy().as_bytes());
            out.extend(std::fs::read(&e).unwrap());
        }
    }
}

/// The folder holding `peer-humble` and `peer-jazzy`, built once (and again only when the
/// interfaces, the peer or its build script change); `None` if Fast DDS is not installed.
fn peers() -> Option<&'static Path> {
    static BUILT: OnceLock<Option<PathBuf>> = OnceLock::new();
    BUILT
        .get_or_init(|| {
            for (tool, package) in [
                ("fastddsgen", "fastddsgen"),
                ("g++", "g++"),
                ("check_urdf", "liburdfdom-tools"),
            ] {
                if !have_tool(tool, package) {
                    return None;
                }
            }
            if !Path::new("/usr/include/fastdds/dds/domain/DomainParticipant.hpp").exists()
                || !have_python_modules(
                    "/usr/bin/python3",
                    "rosidl_adapter.parser, em",
                    "python3-rosidl and python3-empy",
                )
            {
                skip("libfastrtps-dev is not installed (the README test command installs it)");
                return None;
            }
            let out = root().join("target/fastdds-peer");
            let msg = out.join("msg");
            write_interfaces(&msg);
            let mut inputs = Vec::new();
            fingerprint(&msg, &mut inputs);
            fingerprint(&root().join("tests/fixtures/fastdds"), &mut inputs);
            let stamp = out.join("inputs");
            let fresh = std::fs::read(&stamp).is_ok_and(|s| s == inputs)
                && out.join("peer-humble").is_file()
                && out.join("peer-jazzy").is_file();
            if !fresh {
                let status = Command::new(root().join("tests/fixtures/fastdds/build.sh"))
                    .args([&msg, &out])
                    .stdout(Stdio::null())
                    .status()
                    .unwrap();
                assert!(status.success(), "building the Fast DDS peer failed");
                std::fs::write(&stamp, inputs).unwrap();
            }
            Some(out)
        })
        .as_deref()
}

/// Runs the peer of `distro` with `args` on `domain`; its one JSON line.
fn peer(dir: &Path, distro: &str, domain: u16, args: &[&str]) -> Value {
    let mut cmd = Command::new(dir.join(format!("peer-{distro}")));
    cmd.args(args);
    run_peer(cmd, domain, &format!("fastdds peer {args:?}"))
}

/// Asserts that a reply was matched to its request as rmw_fastrtps_cpp matches it: related
/// to the caller's reply reader, with the request's sequence number.
fn assert_correlated(r: &Value) {
    assert_eq!(r["related"]["writer"], r["reader"], "{r}");
    assert_eq!(r["related"]["seq"], r["request"]["seq"], "{r}");
    assert!(r["request"]["seq"].as_i64().unwrap() >= 1, "{r}");
}

fn strings(v: &Value) -> Vec<String> {
    serde_json::from_value(v.clone()).unwrap()
}

/// Everything the peer checks against one node: `bin` built for `distro`.
fn fast_dds_peer_against(bin: &Path, distro: &str, domain: u16) {
    let Some(dir) = peers() else { return };
    let scratch = scratch(&format!("fastdds-{distro}"));
    let config = scratch.join("node.yaml");
    std::fs::write(
        &config,
        "signbot:\n  ros__parameters:\n    node:\n      publish_tf: true\n",
    )
    .unwrap();
    let node = Node::start_binary(bin, domain, &[], Some(&config));
    let dofs = signbot::model::Model::signbot().dof_names();

    // Every topic, read by a peer that joins after the node started.
    let t = peer(dir, distro, domain, &["topics", "--tf"]);
    let js = &t["joint_states"];
    assert!(js["count"].as_u64().unwrap() >= 20, "{t}");
    assert_eq!(strings(&js["names"]), dofs, "{t}");
    assert_eq!(js["lengths_ok"], js["count"], "{t}");
    assert_eq!(js["increasing"], true, "{t}");
    let c = &t["commands"];
    assert!(c["count"].as_u64().unwrap() >= 20, "{t}");
    assert_eq!(c["data"].as_u64().unwrap() as usize, dofs.len(), "{t}");
    assert_eq!(c["dim"][0]["label"], "joints", "{t}");
    assert_eq!(
        c["dim"][0]["size"].as_u64().unwrap() as usize,
        dofs.len(),
        "{t}"
    );
    let j = &t["joint_trajectory"];
    assert!(j["count"].as_u64().unwrap() >= 20, "{t}");
    assert_eq!(strings(&j["joint_names"]), dofs, "{t}");
    assert_eq!(
        (j["points"].as_u64(), j["positions"].as_u64()),
        (Some(1), Some(dofs.len() as u64)),
        "{t}"
    );
    assert_eq!(j["increasing"], true, "{t}");
    let d = &t["diagnostics"];
    assert!(d["count"].as_u64().unwrap() >= 2, "{t}");
    assert!(
        strings(&d["names"]).contains(&"signbot: control loop".to_string()),
        "{t}"
    );
    assert_eq!(d["increasing"], true, "{t}");
    let s = &t["status"];
    assert!(s["count"].as_u64().unwrap() >= 5, "{t}");
    assert_eq!(strings(&s["phases"]), ["idle"], "{t}");
    let r = &t["robot_description"];
    assert_eq!(
        r["count"], 1,
        "the latched description reaches a late joiner once: {t}"
    );
    assert_eq!(
        r["length"].as_u64().unwrap() as usize,
        signbot::model::SIGNBOT_URDF.len(),
        "{t}"
    );
    assert!(r["start"].as_str().unwrap().starts_with("<?xml"), "{t}");
    assert_eq!(r["robot"], true, "{t}");
    let tf = &t["tf"];
    assert!(
        tf["count"].as_u64().unwrap() >= 5 && tf["transforms"].as_u64().unwrap() > 0,
        "{t}"
    );
    assert_eq!(tf["increasing"], true, "{t}");
    // One participant wrote them all, and ros_discovery_info (decoded with this
    // distribution's Gid) lists the node and its /joint_states writer, as `ros2 node list` and
    // `ros2 node info` read them.
    let prefix = |topic: &str| t[topic]["writer"].as_str().unwrap()[..24].to_string();
    for topic in [
        "commands",
        "joint_trajectory",
        "diagnostics",
        "status",
        "robot_description",
        "tf",
    ] {
        assert_eq!(prefix(topic), prefix("joint_states"), "{topic}: {t}");
    }
    assert_eq!(strings(&t["discovery"]["nodes"]), ["/|signbot"], "{t}");
    assert_eq!(t["discovery"]["joint_states_writer_listed"], true, "{t}");
    // Read with the other distribution's layout, the same samples name no node (they fail
    // to decode, or decode to garbage): the check above can fail.
    let other = if distro == "jazzy" { "humble" } else { "jazzy" };
    let o = peer(dir, other, domain, &["topics", "--seconds", "5"]);
    assert!(o["joint_states"]["count"].as_u64().unwrap() > 0, "{o}");
    assert_eq!(o["discovery"]["nodes"], Value::Array(vec![]), "{o}");
    assert_eq!(o["discovery"]["joint_states_writer_listed"], false, "{o}");

    // Services, with rmw_fastrtps_cpp's request/reply mapping.
    let l = peer(dir, distro, domain, &["call", "list"]);
    assert_correlated(&l);
    for sign in ["above", "snow", "father", "mother", "yes"] {
        assert!(strings(&l["names"]).iter().any(|n| n == sign), "{l}");
    }
    let p = peer(dir, distro, domain, &["call", "perform", "yes"]);
    assert_correlated(&p);
    assert_eq!(
        (&p["success"], strings(&p["signs"])),
        (&Value::Bool(true), vec!["yes".to_string()]),
        "{p}"
    );
    assert!(p["score"].as_f64().unwrap() > 500.0, "{p}");

    // Two callers at the same moment: each reply reaches the caller it answers. One performs
    // its own sign; the other hears "busy". Both read both replies (every client on a service
    // does) and keep only their own.
    let callers: Vec<_> = ["father", "mother"]
        .iter()
        .map(|sign| {
            let mut child = Command::new(dir.join(format!("peer-{distro}")))
                .args(["call", "perform", sign, "--go"])
                .env("ROS_DOMAIN_ID", domain.to_string())
                .stdin(Stdio::piped())
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            let mut stdout = BufReader::new(child.stdout.take().unwrap());
            let mut line = String::new();
            stdout.read_line(&mut line).unwrap();
            assert_eq!(
                line.trim(),
                "ready",
                "peer calling {sign} did not match the service"
            );
            (sign.to_string(), child, stdout)
        })
        .collect();
    for (_, child, _) in &callers {
        writeln!(child.stdin.as_ref().unwrap(), "go").unwrap();
    }
    let mut replies = Vec::new();
    for (sign, mut child, mut stdout) in callers {
        let mut line = String::new();
        stdout.read_line(&mut line).unwrap();
        let status = child.wait().unwrap();
        assert!(status.success(), "peer calling {sign} failed");
        let r: Value = serde_json::from_str(&line).unwrap_or_else(|e| panic!("{e}: {line}"));
        assert_correlated(&r);
        replies.push((sign, r));
    }
    let winners: Vec<_> = replies
        .iter()
        .filter(|(_, r)| r["success"] == true)
        .collect();
    assert_eq!(winners.len(), 1, "{replies:?}");
    let (sign, won) = winners[0];
    assert_eq!(
        strings(&won["signs"]),
        std::slice::from_ref(sign),
        "the reply went to the wrong caller: {replies:?}"
    );
    assert!(
        won["foreign"].as_u64().unwrap() >= 1,
        "the winner read the loser's reply too: {won}"
    );
    let (_, lost) = replies.iter().find(|(_, r)| r["success"] == false).unwrap();
    assert!(
        lost["message"].as_str().unwrap().starts_with("busy"),
        "{lost}"
    );
    assert_ne!(won["reader"], lost["reader"]);
    drop(node);
}

#[test]
fn a_fast_dds_peer_reads_every_topic_and_calls_the_services_of_this_build() {
    if !isolated() {
        return;
    }
    let distro = if cfg!(feature = "jazzy") {
        "jazzy"
    } else {
        "humble"
    };
    fast_dds_peer_against(Path::new(env!("CARGO_BIN_EXE_signbot")), distro, 41);
}

#[test]
fn a_fast_dds_peer_reads_every_topic_and_calls_the_services_humble() {
    if !isolated() {
        return;
    }
    let Some(bin) = std::env::var_os("SIGNBOT_HUMBLE_BIN") else {
        skip(
            "SIGNBOT_HUMBLE_BIN does not name a `--features humble` build (scripts/test makes one)",
        );
        return;
    };
    fast_dds_peer_against(Path::new(&bin), "humble", 42);
}
