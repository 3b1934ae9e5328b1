//! The ROS interface package: its files parse with ROS's own parser (rosidl), and the Rust
//! types serialise exactly as those files define them (decoded by rosbags from the files).

mod common;

use common::*;
use serde_json::{json, Value};
use signbot::interfaces::signbot::*;
use signbot::interfaces::to_cdr;
use std::process::Command;

#[test]
fn interface_files_parse_with_rosidl() {
    if !have_python_modules(
        "/usr/bin/python3",
        "rosidl_adapter.parser",
        "Debian package python3-rosidl",
    ) {
        return;
    }
    let script = r#"
import sys, os
from rosidl_adapter.parser import parse_message_file, parse_service_file, parse_action_file
base = sys.argv[1]
n = 0
for kind, parse in (("msg", parse_message_file), ("srv", parse_service_file), ("action", parse_action_file)):
    for f in sorted(os.listdir(os.path.join(base, kind))):
        spec = parse("signbot_msgs", os.path.join(base, kind, f))
        n += 1
print(n)
"#;
    let out = Command::new("/usr/bin/python3")
        .args(["-c", script, s(&root().join("msgs"))])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).trim(),
        "5",
        "2 msg, 2 srv, 1 action"
    );
    let pkg = std::fs::read_to_string(root().join("msgs/package.xml")).unwrap();
    assert!(pkg.contains("<name>signbot_msgs</name>") && pkg.contains("rosidl_interface_packages"));
    let cmake = std::fs::read_to_string(root().join("msgs/CMakeLists.txt")).unwrap();
    for f in [
        "msg/SignScore.msg",
        "msg/Status.msg",
        "srv/PerformSign.srv",
        "srv/ListSigns.srv",
        "action/Perform.action",
    ] {
        assert!(cmake.contains(f), "{f} not generated");
    }
}

#[test]
fn rust_types_serialise_as_the_interface_files_define() {
    if !have_tool("python3", "python3") {
        return;
    }
    let dir = scratch("cdr");
    let score = SignScore {
        sign: "father".into(),
        controller: "policy".into(),
        score: 598.75,
        steps: 600,
        mean_reward: 0.998,
    };
    let cases: Vec<(&str, Vec<u8>, Value)> = vec![
        (
            "signbot_msgs/srv/PerformSign_Request",
            to_cdr(&PerformSignRequest {
                signs: vec!["father".into(), "yes".into()],
                speed: 1.5,
            }),
            json!({"signs": ["father", "yes"], "speed": 1.5}),
        ),
        (
            "signbot_msgs/srv/PerformSign_Response",
            to_cdr(&PerformSignResponse {
                success: true,
                message: "performed father".into(),
                score: 598.75,
                duration: 3.25,
                scores: vec![score.clone()],
            }),
            json!({"success": true, "message": "performed father", "score": 598.75, "duration": 3.25,
                   "scores": [{"sign": "father", "controller": "policy", "score": 598.75, "steps": 600, "mean_reward": 0.998}]}),
        ),
        (
            "signbot_msgs/srv/ListSigns_Response",
            to_cdr(&ListSignsResponse {
                names: vec!["a".into(), "bb".into()],
                sources: vec!["x".into(), "built in".into()],
            }),
            json!({"names": ["a", "bb"], "sources": ["x", "built in"]}),
        ),
        (
            "signbot_msgs/msg/Status",
            to_cdr(&Status {
                phase: "signing".into(),
                request_id: 7,
                sign: "yes".into(),
                sign_index: 1,
                progress: 0.5,
                tracking_error: 0.01,
                fault: "".into(),
            }),
            json!({"phase": "signing", "request_id": 7, "sign": "yes", "sign_index": 1, "progress": 0.5,
                   "tracking_error": 0.01, "fault": ""}),
        ),
        (
            "signbot_msgs/action/Perform_Result",
            to_cdr(&PerformResult {
                success: false,
                message: "stopped".into(),
                scores: vec![score],
                duration: 1.0,
            }),
            json!({"success": false, "message": "stopped", "duration": 1.0,
                   "scores": [{"sign": "father", "controller": "policy", "score": 598.75, "steps": 600, "mean_reward": 0.998}]}),
        ),
        (
            "signbot_msgs/action/Perform_Feedback",
            to_cdr(&PerformFeedback {
                current_sign: "snow".into(),
                sign_index: 2,
                progress: 0.25,
                tracking_error: 0.003,
            }),
            json!({"current_sign": "snow", "sign_index": 2, "progress": 0.25, "tracking_error": 0.003}),
        ),
    ];
    let mut args = vec![s(&root().join("msgs")).to_string()];
    for (i, (ty, bytes, _)) in cases.iter().enumerate() {
        let f = dir.join(format!("{i}.cdr"));
        std::fs::write(&f, bytes).unwrap();
        args.push(ty.to_string());
        args.push(s(&f).to_string());
    }
    let out = Command::new("python3")
        .arg(root().join("tests/fixtures/decode_cdr.py"))
        .args(&args)
        .output()
        .unwrap();
    if !out.status.success()
        && String::from_utf8_lossy(&out.stderr).contains("No module named 'rosbags'")
    {
        skip("pip package rosbags is not installed (the README test command installs it)");
        return;
    }
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let decoded: Vec<Value> = serde_json::from_slice(&out.stdout).unwrap();
    for ((ty, _, want), got) in cases.iter().zip(&decoded) {
        for (k, v) in want.as_object().unwrap() {
            assert_eq!(&got[k], v, "{ty}.{k}: {got}");
        }
        assert_eq!(
            got.as_object().unwrap().len(),
            want.as_object().unwrap().len(),
            "{ty}: {got}"
        );
    }
    // The DDS type names ROS uses.
    assert_eq!(
        signbot::interfaces::dds_type_name("signbot_msgs/srv/PerformSign_Request"),
        "signbot_msgs::srv::dds_::PerformSign_Request_"
    );
}

#[test]
fn launch_file_and_rviz_config_are_well_formed() {
    let rviz: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(root().join("config/signbot.rviz")).unwrap())
            .unwrap();
    let displays = &rviz["Visualization Manager"]["Displays"];
    let model = displays
        .as_sequence()
        .unwrap()
        .iter()
        .find(|d| d["Class"] == "rviz_default_plugins/RobotModel")
        .unwrap();
    assert_eq!(model["Description Topic"]["Value"], "/robot_description");
    assert_eq!(
        model["Description Topic"]["Durability Policy"],
        "Transient Local"
    );
    assert_eq!(
        rviz["Visualization Manager"]["Global Options"]["Fixed Frame"],
        "world"
    );
    if have_tool("python3", "python3") {
        let launch = root().join("config/signbot.launch.py");
        let out = Command::new("python3")
            .args(["-c", "import ast,sys; t=ast.parse(open(sys.argv[1]).read()); print(any(isinstance(n, ast.FunctionDef) and n.name == 'generate_launch_description' for n in t.body))", s(&launch)])
            .output()
            .unwrap();
        assert_eq!(
            String::from_utf8_lossy(&out.stdout).trim(),
            "True",
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
