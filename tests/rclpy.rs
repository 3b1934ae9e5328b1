//! Real ROS 2 against `signbot serve`: rclpy on rmw_fastrtps_cpp from PyPI's ROS 2 wheels, Jazzy
//! and Kilted, with `signbot_msgs` built from `msgs/` by rosidl (`scripts/ros2-env`, which
//! `./scripts/test` runs and names in SIGNBOT_ROS2_JAZZY and SIGNBOT_ROS2_KILTED). The peer,
//! `tests/fixtures/rclpy_peer.py`, asks what `ros2 node info`, `ros2 topic`, `ros2 service
//! call`, `ros2 action send_goal` and `ros2 param` would; these tests check its answers.
//! Not covered: rclcpp and the `ros2` CLI itself (neither is on PyPI).

mod common;

use common::dds::*;
use common::*;
use serde_json::{json, Value};
use std::path::PathBuf;
use std::process::{Command, Stdio};

/// The venv `scripts/ros2-env` made for `distro`, from SIGNBOT_ROS2_<DISTRO>; `None` (a skip,
/// or a failure under SIGNBOT_REQUIRE_TOOLS) where there is none.
fn ros2_env(distro: &str) -> Option<PathBuf> {
    let var = format!("SIGNBOT_ROS2_{}", distro.to_uppercase());
    match std::env::var_os(&var).map(PathBuf::from) {
        Some(dir) if dir.join("bin/python").is_file() => Some(dir),
        _ => {
            skip(&format!(
                "{var} does not name a venv made by `scripts/ros2-env DIR --distro {distro}` (./scripts/test makes one)"
            ));
            None
        }
    }
}

/// The peer's command in mode `args` with `env`'s Python, on `domain`. The wheels' Python
/// restarts itself with its library path unless told it has; nothing of another venv leaks in.
fn peer(env: &std::path::Path, domain: u16, args: &[&str]) -> Command {
    let mut cmd = Command::new(env.join("bin/python"));
    cmd.arg(root().join("tests/fixtures/rclpy_peer.py"))
        .args(args)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env_remove("_ROS_WHEELS_BOOTSTRAP_COMPLETE")
        .env_remove("LD_LIBRARY_PATH")
        .env_remove("PYTHONPATH")
        .env_remove("RMW_IMPLEMENTATION");
    cmd
}

fn run(env: &std::path::Path, domain: u16, mode: &str) -> Value {
    let v = run_peer(
        peer(env, domain, &[mode]),
        domain,
        &format!("rclpy peer {mode}"),
    );
    assert_eq!(v["rmw"], "rmw_fastrtps_cpp", "{mode}: {v}");
    v
}

/// `[name, [type]]` pairs as the peer lists them.
fn endpoints(pairs: &[(&str, &str)]) -> Vec<Value> {
    pairs.iter().map(|(n, t)| json!([n, [t]])).collect()
}

/// Everything of the node a ROS 2 user reaches from rclpy, against one `signbot serve`.
fn the_node_from_rclpy(distro: &str, domain: u16) {
    if !isolated() {
        return;
    }
    let Some(env) = ros2_env(distro) else {
        return;
    };
    let node = Node::start(domain, &[], None);

    // ros2 node info /signbot: every publisher, service and action server with its type.
    let g = run(&env, domain, "graph");
    assert!(
        g["nodes"].as_array().unwrap().contains(&json!("/signbot")),
        "{g}"
    );
    let publishers = endpoints(&[
        ("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray"),
        ("/joint_states", "sensor_msgs/msg/JointState"),
        ("/parameter_events", "rcl_interfaces/msg/ParameterEvent"),
        ("/robot_description", "std_msgs/msg/String"),
        ("/rosout", "rcl_interfaces/msg/Log"),
        ("/signbot/commands", "std_msgs/msg/Float64MultiArray"),
        (
            "/signbot/joint_trajectory",
            "trajectory_msgs/msg/JointTrajectory",
        ),
        (
            "/signbot/perform/_action/feedback",
            "signbot_msgs/action/Perform_FeedbackMessage",
        ),
        (
            "/signbot/perform/_action/status",
            "action_msgs/msg/GoalStatusArray",
        ),
        ("/signbot/status", "signbot_msgs/msg/Status"),
    ]);
    assert_eq!(g["publishers"].as_array().unwrap(), &publishers, "{g}");
    assert_eq!(g["subscribers"], json!([]), "{g}");
    let mut services = endpoints(&[
        ("/signbot/list_signs", "signbot_msgs/srv/ListSigns"),
        (
            "/signbot/perform/_action/cancel_goal",
            "action_msgs/srv/CancelGoal",
        ),
        (
            "/signbot/perform/_action/get_result",
            "signbot_msgs/action/Perform_GetResult",
        ),
        (
            "/signbot/perform/_action/send_goal",
            "signbot_msgs/action/Perform_SendGoal",
        ),
        ("/signbot/perform_sign", "signbot_msgs/srv/PerformSign"),
        ("/signbot/stop", "std_srvs/srv/Trigger"),
    ]);
    for p in [
        "DescribeParameters",
        "GetParameterTypes",
        "GetParameters",
        "ListParameters",
        "SetParameters",
        "SetParametersAtomically",
    ] {
        let snake: String = p
            .chars()
            .enumerate()
            .flat_map(|(i, c)| {
                let lead = (i > 0 && c.is_uppercase()).then_some('_');
                lead.into_iter().chain(c.to_lowercase())
            })
            .collect();
        services.push(json!([
            format!("/signbot/{snake}"),
            [format!("rcl_interfaces/srv/{p}")]
        ]));
    }
    services.sort_by_key(|v| v[0].as_str().unwrap().to_owned());
    assert_eq!(g["services"].as_array().unwrap(), &services, "{g}");
    assert_eq!(
        g["action_servers"],
        json!([["/signbot/perform", ["signbot_msgs/action/Perform"]]]),
        "{g}"
    );

    // ros2 topic echo / hz: /joint_states with rclpy's default QoS, the description latched.
    let t = run(&env, domain, "topics");
    let dofs = signbot::model::Model::signbot().ndofs();
    assert_eq!(
        (t["names"].as_u64(), t["positions"].as_u64()),
        (Some(dofs as u64), Some(dofs as u64)),
        "{t}"
    );
    assert_eq!(t["stamps_increasing"], true, "{t}");
    // node.joint_state_rate is 60 Hz. By the stamps (the node's clock: every 4th tick of
    // 240 Hz) within 2%; by arrival on this machine, which may be loaded, within 10%.
    let stamp_rate = t["stamp_rate_hz"].as_f64().unwrap();
    assert!((stamp_rate / 60.0 - 1.0).abs() <= 0.02, "{t}");
    let arrival = t["arrival_rate_hz"].as_f64().unwrap();
    assert!((arrival / 60.0 - 1.0).abs() <= 0.10, "{t}");
    assert!(
        t["joint_states"].as_u64().unwrap() >= 150,
        "3 s at 60 Hz: {t}"
    );
    assert!(t["status_messages"].as_u64().unwrap() > 0, "{t}");
    assert_eq!(
        t["description_length"].as_u64().unwrap() as usize,
        signbot::model::SIGNBOT_URDF.len(),
        "{t}"
    );
    assert_eq!(t["description_robot"], true, "{t}");

    // ros2 service call with the generated signbot_msgs types.
    let s = run(&env, domain, "services");
    let names: Vec<&str> = s["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    for sign in ["above", "snow", "father", "mother", "yes", "fs-a", "fs-z"] {
        assert!(names.contains(&sign), "{sign}: {s}");
    }
    assert_eq!(s["sources"].as_u64().unwrap() as usize, names.len(), "{s}");
    let yes = &s["yes"];
    assert_eq!(yes["success"], true, "{s}");
    assert_eq!(
        yes["scores"],
        json!([{"sign": "yes", "controller": "policy", "steps": yes["scores"][0]["steps"]}]),
        "{s}"
    );
    assert!(yes["scores"][0]["steps"].as_u64().unwrap() > 400, "{s}");
    assert!(yes["score"].as_f64().unwrap() > 400.0, "{s}");
    assert!(
        s["unknown"]["success"] == false
            && s["unknown"]["message"]
                .as_str()
                .unwrap()
                .contains("no sign `nosuchsign`"),
        "{s}"
    );
    let second = &s["second_while_busy"];
    // Refused with what the node is doing: FATHER, or blending into it (it once said
    // "returning to idle" while blending in).
    let busy = second["message"].as_str().unwrap();
    assert!(
        second["success"] == false
            && busy.starts_with("busy performing request")
            && (busy.contains("(`father`)") || busy.contains("(`blending into father`)")),
        "{s}"
    );
    // Refused at once, not queued behind the performance.
    assert_eq!(second["first_done"], false, "{s}");
    assert_eq!(s["father"]["success"], true, "{s}");
    assert_eq!(
        s["stop_idle"],
        json!({"success": false, "message": "nothing to stop"}),
        "{s}"
    );

    // ros2 action send_goal --feedback, a cancel, a goal while busy.
    let a = run(&env, domain, "action");
    assert_eq!(a["accepted"], true, "{a}");
    // action_msgs/GoalStatus: 4 succeeded, 5 canceled.
    assert_eq!(
        a["result"],
        json!({"status": 4, "success": true, "signs": ["yes"]}),
        "{a}"
    );
    // node.feedback_rate is 10 Hz over YES's ~3 s.
    assert!(a["feedback"].as_u64().unwrap() >= 10, "{a}");
    assert_eq!(a["feedback_progress_ok"], true, "{a}");
    assert!(
        a["feedback_signs"]
            .as_array()
            .unwrap()
            .contains(&json!("yes")),
        "{a}"
    );
    assert_eq!(a["sentence_accepted"], true, "{a}");
    assert_eq!(a["while_busy_accepted"], false, "{a}");
    assert_eq!(a["cancel_return_code"], 0, "{a}");
    assert_eq!(a["canceling"], 1, "{a}");
    assert_eq!(a["canceled"]["status"], 5, "{a}");
    assert_eq!(a["canceled"]["success"], false, "{a}");
    assert!(
        a["canceled"]["message"]
            .as_str()
            .unwrap()
            .starts_with("stopped after 1 of 2 sign(s)"),
        "{a}"
    );
    assert_eq!(
        a["after"],
        json!({"accepted": true, "status": 4, "success": true}),
        "{a}"
    );

    // ros2 param list / get / set.
    let p = run(&env, domain, "params");
    let listed: Vec<&str> = p["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    for name in [
        "fast",
        "sim.physics_hz",
        "node.joint_state_rate",
        "joints",
        "body.name",
        "body.pd.shoulder.kp",
        "robot.use_policies",
        "use_sim_time",
    ] {
        assert!(listed.contains(&name), "{name}: {p}");
    }
    let v = &p["values"];
    // rcl_interfaces/ParameterType: 1 bool, 3 double, 4 string, 9 string array.
    assert_eq!(
        (&v["fast"]["type"], &v["fast"]["bool"]),
        (&json!(1), &json!(false)),
        "{p}"
    );
    assert_eq!(
        (&v["sim.physics_hz"]["type"], &v["sim.physics_hz"]["double"]),
        (&json!(3), &json!(240.0)),
        "{p}"
    );
    assert_eq!(v["node.joint_state_rate"]["double"], 60.0, "{p}");
    assert_eq!(
        (&v["joints"]["type"], &v["joints"]["strings"]),
        (&json!(9), &json!(dofs)),
        "{p}"
    );
    assert_eq!(
        (&v["body.name"]["type"], &v["body.name"]["string"]),
        (&json!(4), &json!("signbot")),
        "{p}"
    );
    for name in ["fast", "sim.physics_hz", "joints", "body.name"] {
        assert_eq!(
            p["describe"][name]["type"], v[name]["type"],
            "{name} described with another type: {p}"
        );
    }
    // Read-only as the set rules say: only `fast` may change on a simulated body.
    for name in [
        "sim.physics_hz",
        "node.joint_state_rate",
        "joints",
        "body.name",
    ] {
        assert_eq!(p["describe"][name]["read_only"], true, "{name}: {p}");
    }
    assert_eq!(p["describe"]["fast"]["read_only"], false, "{p}");
    for name in ["fast", "sim.physics_hz", "joints", "body.name"] {
        let about = p["describe"][name]["description"].as_str().unwrap();
        assert!(!about.is_empty(), "{name} undescribed: {p}");
    }
    assert!(
        p["describe"]["sim.physics_hz"]["description"]
            .as_str()
            .unwrap()
            .contains("section `sim`"),
        "{p}"
    );
    let types: Vec<&Value> = [
        "fast",
        "sim.physics_hz",
        "node.joint_state_rate",
        "joints",
        "body.name",
    ]
    .iter()
    .map(|n| &v[n]["type"])
    .collect();
    assert_eq!(
        p["types"].as_array().unwrap().iter().collect::<Vec<_>>(),
        types,
        "{p}"
    );
    // `--param-prefixes sim` with depth 1: sim's own keys; depth 1 alone: undotted names.
    let under_sim = p["under_sim"].as_array().unwrap();
    assert!(under_sim.contains(&json!("sim.physics_hz")), "{p}");
    assert!(
        under_sim
            .iter()
            .all(|n| n.as_str().unwrap().starts_with("sim.")),
        "{p}"
    );
    assert_eq!(p["top"], json!(["fast", "joints", "use_sim_time"]), "{p}");
    let sets = &p["sets"];
    assert_eq!(sets["use_sim_time"]["successful"], false, "{p}");
    assert_eq!(sets["atomic_refused"]["successful"], false, "{p}");
    assert!(
        sets["atomic_refused"]["reason"]
            .as_str()
            .unwrap()
            .contains("`sim.physics_hz` is read when the node starts"),
        "{p}"
    );
    assert_eq!(sets["fast_true"]["successful"], true, "{p}");
    assert_eq!(sets["fast_false"]["successful"], true, "{p}");
    assert_eq!(sets["fast_integer"]["successful"], false, "{p}");
    assert!(
        sets["fast_integer"]["reason"]
            .as_str()
            .unwrap()
            .contains("parameter 'fast' is Bool, not Integer"),
        "{p}"
    );
    assert_eq!(sets["physics_hz"]["successful"], false, "{p}");
    assert!(
        sets["physics_hz"]["reason"]
            .as_str()
            .unwrap()
            .contains("read when the node starts"),
        "{p}"
    );
    assert_eq!(
        p["after"],
        json!({"fast": false, "sim.physics_hz": 240.0}),
        "{p}"
    );
    // README's rclpy example, as written there.
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let example = readme
        .split("```python\n# DIR/bin/python call.py\n")
        .nth(1)
        .and_then(|rest| rest.split("```").next())
        .expect("README's rclpy example");
    let script = scratch(&format!("rclpy-readme-{distro}")).join("call.py");
    std::fs::write(&script, example).unwrap();
    let mut cmd = Command::new(env.join("bin/python"));
    cmd.arg(&script)
        .env_remove("_ROS_WHEELS_BOOTSTRAP_COMPLETE")
        .env_remove("LD_LIBRARY_PATH");
    let out = cmd
        .env("ROS_DOMAIN_ID", domain.to_string())
        .output()
        .unwrap();
    let printed = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && printed.starts_with("performed father fs-j fs-o fs-h fs-n [('father', 'policy'), ('fs-j', 'retarget'), ('fs-o', 'retarget')"),
        "README's example printed {printed}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // And the node still serves a Rust client after all of it.
    let r = node.perform(&["yes"], 2.0);
    assert!(r.success, "{r:?}");
}

#[test]
fn rclpy_jazzy_sees_and_drives_the_node() {
    the_node_from_rclpy("jazzy", 30);
}

#[test]
fn rclpy_kilted_sees_and_drives_the_node() {
    the_node_from_rclpy("kilted", 31);
}

/// `signbot --body gr1t2 serve --plant ros` over an rclpy robot under ros2_control's topics:
/// the robot publishes /joint_states and follows the forward controller's commands; the node
/// performs a sentence on it, scored on the robot's measured joints.
fn a_robot_in_rclpy(distro: &str, domain: u16) {
    if !isolated() {
        return;
    }
    let Some(env) = ros2_env(distro) else {
        return;
    };
    let dir = scratch(&format!("rclpy-robot-{distro}"));
    let model = signbot::model::Model::body("gr1t2").unwrap();
    let joints = dir.join("joints.json");
    std::fs::write(&joints, serde_json::to_string(&model.dof_names()).unwrap()).unwrap();
    let mut cmd = peer(&env, domain, &["robot", s(&joints)]);
    cmd.stderr(Stdio::piped());
    let robot = start_peer(cmd, domain, "the rclpy robot");
    // This robot has no servo: it takes each command as its position. So it is retargeted
    // as such (no lead, no servo inverse: those are for the described servo, README).
    let config = dir.join("no-servo.yaml");
    std::fs::write(
        &config,
        "signbot:\n  ros__parameters:\n    retarget: {servo_lead: false}\n",
    )
    .unwrap();
    let node = Node::start(
        domain,
        &["--plant", "ros", "--body", "gr1t2"],
        Some(&config),
    );
    let r = node.perform_when_ready(&["father", "fs-HI"]);
    assert!(r.success, "{r:?}");
    let names: Vec<&str> = r.scores.iter().map(|s| s.sign.as_str()).collect();
    assert_eq!(names, ["father", "fs-h", "fs-i"], "{r:?}");
    // Scored on the robot's measured joints, which are the last command it got, one state
    // period (4 ms) and the DDS hops behind: close tracking (0.89 and more seen here), as
    // the mock robot with its 20 ms lag (> 0.8).
    for sc in &r.scores {
        assert!(
            sc.controller == "retarget" && sc.mean_reward > 0.8,
            "{sc:?}"
        );
    }
    drop(node);
    let seen = robot.stop(libc::SIGUSR1, "the rclpy robot");
    assert_eq!(seen["bad_length"], 0, "{seen}");
    // Every tick's command reached it (at 240 Hz over the 4+ s performed), and none of the
    // trajectory controller's (robot.command is forward by default).
    assert!(seen["commands"].as_u64().unwrap() > 240 * 4, "{seen}");
    assert_eq!(seen["trajectories"], 0, "{seen}");
}

#[test]
fn a_robot_in_rclpy_jazzy_performs_under_the_node() {
    a_robot_in_rclpy("jazzy", 32);
}

#[test]
fn a_robot_in_rclpy_kilted_performs_under_the_node() {
    a_robot_in_rclpy("kilted", 33);
}

/// A robot signbot did not simulate (`benches/mujoco_robot.py`: MuJoCo on the body's URDF,
/// gravity on, a position servo per joint at 1 kHz with the description's armature, friction
/// and latencies, `/joint_states` at the servo's state rate) under `serve --plant ros`, over
/// rclpy.
fn a_mujoco_robot(body: &str, domain: u16) {
    let _alone = MUJOCO.lock().unwrap_or_else(|e| e.into_inner());
    let Some(robot) = start_mujoco_robot(body, "nominal", domain) else {
        return;
    };
    let node = Node::start(domain, &["--plant", "ros", "--body", body], None);
    let r = node.perform_when_ready(&["father"]);
    drop(node);
    let seen = robot.stop(libc::SIGTERM, "the MuJoCo robot");
    eprintln!("{body}: {r:?}\n{seen}");
    assert!(r.success, "{r:?}");
    // Scored on MuJoCo's joints, which sag under gravity and lag their servos: 0.89 (GR1T2)
    // and 0.91 (G1) by retargeting here, the two robots at once on a machine also building.
    // Below 0.5 the robot is not following (a servo with no force left: 10⁻¹⁷ before the
    // hands' zero URDF effort limit was lifted).
    let sc = &r.scores[0];
    assert!(
        sc.controller == "retarget" && sc.mean_reward > 0.5,
        "{sc:?}"
    );
    assert_eq!(seen["refused"], 0, "{seen}");
    // Commands flow at the node's tick rate (853 and 995 seen over the 3.5–4 s performed
    // with that load); 480 is two seconds' worth.
    assert!(seen["commands"].as_u64().unwrap() > 240 * 2, "{seen}");
}

/// Held while a MuJoCo robot runs: each steps in real time at 1 kHz in Python, and two at
/// once beside the node on two cores fell behind (63% of one's steps late, its joint states
/// stalled past the node's 0.1 s watchdog).
static MUJOCO: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// `benches/mujoco_robot.py` for `body` with servo `profile` on `domain`; `None` where the
/// test cannot run here (no network namespace, no Jazzy venv with MuJoCo).
fn start_mujoco_robot(body: &str, profile: &str, domain: u16) -> Option<Peer> {
    if !isolated() {
        return None;
    }
    let python = ros2_env("jazzy")?.join("bin/python");
    if !have_python_modules(s(&python), "mujoco", "mujoco (PyPI)") {
        return None;
    }
    let mut cmd = Command::new(&python);
    cmd.arg(root().join("benches/mujoco_robot.py"))
        .args(["--body", body, "--profile", profile])
        .args(["--signbot", env!("CARGO_BIN_EXE_signbot")])
        .env_remove("_ROS_WHEELS_BOOTSTRAP_COMPLETE")
        .env_remove("LD_LIBRARY_PATH")
        .stderr(Stdio::piped());
    Some(start_peer(cmd, domain, "the MuJoCo robot"))
}

/// `signbot identify` on the stiff MuJoCo GR1T2 (3× the description's gains, MuJoCo's own
/// servo and physics): it finds a PD servo about three times as stiff as described (2.89 to
/// 3.08 in the matrix runs behind README) that predicts the robot better than the description.
#[test]
fn identifying_a_stiff_mujoco_gr1t2_finds_it_stiffer() {
    let _alone = MUJOCO.lock().unwrap_or_else(|e| e.into_inner());
    let Some(robot) = start_mujoco_robot("gr1t2", "stiff", 36) else {
        return;
    };
    let out = Command::new(env!("CARGO_BIN_EXE_signbot"))
        .args(["--body", "gr1t2", "identify", "--signs", "father", "--json"])
        .env("ROS_DOMAIN_ID", "36")
        .current_dir(root())
        .output()
        .unwrap();
    let seen = robot.stop(libc::SIGTERM, "the MuJoCo robot");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}\n{seen}");
    let fit: Value = serde_json::from_slice(&out.stdout).unwrap();
    let servo = &fit["servo"];
    assert!(servo["kinematic_lag_s"].is_null(), "{fit}");
    let gain = servo["gain"].as_f64().unwrap();
    assert!((2.0..4.5).contains(&gain), "{fit}");
    let (rms, described) = (&fit["fit"]["rms_rad"], &fit["fit"]["described_rms_rad"]);
    assert!(
        rms.as_f64().unwrap() < described.as_f64().unwrap() / 2.0,
        "{fit}"
    );
}

#[test]
fn a_mujoco_gr1t2_performs_under_the_node() {
    a_mujoco_robot("gr1t2", 34);
}

#[test]
fn a_mujoco_g1_performs_under_the_node() {
    a_mujoco_robot("g1", 35);
}
