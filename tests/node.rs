//! The ROS 2 node over real DDS: ros2-client on both ends, and Eclipse Cyclone DDS as an
//! independent peer. Every test here opens DDS participants, so it only runs inside a private
//! network namespace (the project's test script makes one); elsewhere it skips.

mod common;

use common::dds::*;
use common::*;
use serde_json::Value;
use signbot::interfaces::signbot::PerformSignResponse;
use signbot::ros::{self, ClientOptions};
use std::io::BufReader;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// Held by the tests that load the machine most (the soak's fast node keeps a core busy; the
/// load test starts nine participants), so they do not starve each other's DDS discovery.
static HEAVY: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn performs_signs_lists_them_and_refuses_bad_requests() {
    if !isolated() {
        return;
    }
    let node = Node::start(11, &[], None);
    let list = ros::call_list(&node.client()).unwrap();
    for s in ["above", "snow", "father", "mother", "yes"] {
        assert!(list.names.iter().any(|n| n == s), "{:?}", list.names);
    }
    let r = node.perform(&["father"], 1.0);
    assert!(r.success, "{r:?}");
    assert_eq!(r.scores.len(), 1);
    assert!(r.score > 590.0 && r.scores[0].steps > 500, "{r:?}");
    assert!(r.duration > 2.5, "{r:?}");
    // The node loaded the shipped policy at start and plays the sign with it.
    assert_eq!(r.scores[0].controller, "policy", "{r:?}");
    let many: Vec<&str> = std::iter::repeat_n("yes", 10_000).collect();
    for (signs, speed, expect) in [
        (vec!["nosuchsign"], 1.0, "no sign `nosuchsign`"),
        (vec!["../etc/passwd"], 1.0, "not a sign name"),
        (vec![], 1.0, "names no signs"),
        (many, 1.0, "10000 signs requested"),
        (vec!["yes"], 0.0, "speed 0"),
        (vec!["yes"], -1.0, "speed -1"),
    ] {
        let r = node.perform(&signs, speed);
        assert!(!r.success && r.message.contains(expect), "{expect}: {r:?}");
    }
    // Still working, and a sentence plays sign after sign.
    let r = node.perform(&["mother", "yes"], 1.5);
    assert!(r.success, "{r:?}");
    let names: Vec<&str> = r.scores.iter().map(|s| s.sign.as_str()).collect();
    assert_eq!(names, ["mother", "yes"]);
    // Policies learned the sign at its own pace; other speeds are retargeted.
    assert!(r.scores.iter().all(|s| s.controller == "retarget"), "{r:?}");
    // A fingerspelled name after a sign: one score per letter, in order.
    let r = node.perform(&["father", "J-O-H-N"], 1.0);
    assert!(r.success, "{r:?}");
    let names: Vec<&str> = r.scores.iter().map(|s| s.sign.as_str()).collect();
    assert_eq!(names, ["father", "fs-j", "fs-o", "fs-h", "fs-n"]);
    for (signs, expect) in [
        (vec!["J--N"], "empty letter at position 2"),
        (vec!["fs-"], "nothing to spell"),
    ] {
        let r = node.perform(&signs, 1.0);
        assert!(!r.success && r.message.contains(expect), "{expect}: {r:?}");
    }
    // The command-line client spells too.
    let mut call = Command::new(env!("CARGO_BIN_EXE_signbot"));
    call.args(["call", "perform", "fs-HI", "--json"]);
    let r = run_peer(call, node.domain, "signbot call");
    let names: Vec<&str> = r["scores"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["sign"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["fs-h", "fs-i"], "{r}");
}

#[test]
fn one_request_at_a_time() {
    if !isolated() {
        return;
    }
    let node = Node::start(12, &[], None);
    // Both clients discover the node first, then ask at the same moment: whichever request
    // arrives second is refused as busy, the other is performed.
    let clients: Vec<ros::NodeClient> = ["first", "second"]
        .iter()
        .map(|n| ros::NodeClient::connect(&node.client(), n).unwrap())
        .collect();
    let barrier = std::sync::Arc::new(std::sync::Barrier::new(2));
    let callers: Vec<_> = clients
        .into_iter()
        .zip(["snow", "yes"])
        .map(|(c, sign)| {
            let barrier = barrier.clone();
            std::thread::spawn(move || {
                barrier.wait();
                c.perform(&[sign.to_string()], 1.0).unwrap()
            })
        })
        .collect();
    let results: Vec<PerformSignResponse> =
        callers.into_iter().map(|c| c.join().unwrap()).collect();
    assert_eq!(
        results.iter().filter(|r| r.success).count(),
        1,
        "{results:?}"
    );
    let refused = results.iter().find(|r| !r.success).unwrap();
    assert!(refused.message.contains("busy"), "{refused:?}");
}

#[test]
fn joint_states_name_every_joint_and_parameters_are_visible() {
    if !isolated() {
        return;
    }
    let node = Node::start(13, &[], None);
    let mut got = Vec::new();
    ros::echo_joint_states(&node.client(), 3, |m| got.push(m.clone())).unwrap();
    let m = std::sync::Arc::new(signbot::model::Model::signbot());
    for js in &got {
        assert_eq!(js.name, m.dof_names());
        assert_eq!(js.position.len(), m.ndofs());
        assert_eq!(js.velocity.len(), m.ndofs());
        assert_eq!(js.effort.len(), m.ndofs());
    }
    let t = |js: &signbot::interfaces::JointState| {
        js.header.stamp.sec as f64 + js.header.stamp.nanosec as f64 * 1e-9
    };
    assert!(t(&got[1]) > t(&got[0]), "stamps advance");
    // ros2 param sees the node's parameters through the standard services.
    let names = list_parameters(node.domain);
    for p in [
        "sim.physics_hz",
        "sim.root_offset",
        "body.pd.shoulder.kp",
        "perform.max_speed",
        "node.joint_state_rate",
        "joints",
    ] {
        assert!(names.iter().any(|n| n == p), "{p} missing from {names:?}");
    }
    // `fast` is the one parameter a running node takes: the loop then runs ahead of real
    // time, and back (the ticks /diagnostics reports over two seconds: ~480 in real time).
    let opts = node.client();
    let mut client = ros::NodeClient::connect(&opts, "param_setter").unwrap();
    let span = |opts: &ClientOptions| {
        let s = ros::watch_loop(opts, Duration::from_secs(2)).unwrap();
        s.last().unwrap().tick - s.first().unwrap().tick
    };
    client
        .set_parameter("fast", ros2_client::ParameterValue::Boolean(true))
        .unwrap();
    let fast = span(&opts);
    client
        .set_parameter("fast", ros2_client::ParameterValue::Boolean(false))
        .unwrap();
    let real = span(&opts);
    eprintln!("ticks in 2 s: fast {fast}, real time {real}");
    // Both spans cover the same two seconds of wall time, so their ratio is the speed-up
    // (unpaced, the loop ran 134× real time here: 32,160 ticks against 240); 4× leaves a wide margin for a loaded
    // machine, where a fixed tick count would flake. Real time spans at least one report.
    assert!(
        real >= 240 && fast >= 4 * real,
        "fast {fast} ticks, real time {real}: unpaced is not several times real time"
    );
    for (name, value, expect) in [
        (
            "fast",
            ros2_client::ParameterValue::Integer(1),
            "parameter 'fast' is Bool, not Integer",
        ),
        (
            "sim.physics_hz",
            ros2_client::ParameterValue::Double(100.0),
            "read when the node starts",
        ),
    ] {
        let e = client.set_parameter(name, value).unwrap_err().to_string();
        assert!(e.contains(expect), "{name}: {e}");
    }
}

/// `rcl_interfaces/ListParameters` on /signbot, as `ros2 param list` calls it.
fn list_parameters(domain: u16) -> Vec<String> {
    use ros2_client::dds::ServiceMapping;
    use ros2_client::rcl_interfaces::{ListParametersRequest, ListParametersResponse};
    use ros2_client::{Name, ServiceTypeName};
    let mut node = test_node(domain, "param_test");
    let qos = ros::service_qos();
    let client = node
        .create_client::<ListParametersRequest, ListParametersResponse>(
            ServiceMapping::Enhanced,
            &Name::new("/signbot", "list_parameters").unwrap(),
            &ServiceTypeName::new("rcl_interfaces", "ListParameters"),
            qos.clone(),
            qos,
        )
        .unwrap();
    futures::executor::block_on(client.wait_for_service(&node));
    let id = client
        .send_request(ListParametersRequest {
            prefixes: vec![],
            depth: 0,
        })
        .unwrap();
    let r = futures::executor::block_on(client.async_receive_response(id)).unwrap();
    r.result.names
}

/// A ROS 2 node of the test's own on `domain`, spinning on a thread.
fn test_node(domain: u16, name: &str) -> ros2_client::Node {
    use ros2_client::dds::Context;
    use ros2_client::{NodeName, NodeOptions};
    let env = ros::DdsEnv {
        domain_id: domain,
        localhost_only: false,
    };
    let ctx = Context::from_domain_participant(ros::participant(&env).unwrap()).unwrap();
    let mut node = ctx
        .new_node(NodeName::new("/", name).unwrap(), NodeOptions::new())
        .unwrap();
    let spinner = node.spinner().unwrap();
    std::thread::spawn(move || futures::executor::block_on(spinner.spin()));
    node
}

fn cyclone(domain: u16, args: &[&str]) -> Value {
    let mut cmd = Command::new("python3");
    cmd.arg(root().join("tests/fixtures/cyclone_peer.py"))
        .args(args);
    run_peer(cmd, domain, &format!("cyclone peer {args:?}"))
}

#[test]
fn a_cyclone_dds_peer_reads_topics_and_calls_the_service() {
    if !isolated() || !have_python_modules("python3", "cyclonedds", "pip package cyclonedds") {
        return;
    }
    let dir = scratch("cyclone");
    let config = dir.join("cyclone.yaml");
    std::fs::write(
        &config,
        "signbot:\n  ros__parameters:\n    node:\n      service_mapping: cyclone\n",
    )
    .unwrap();
    let node = Node::start(14, &[], Some(&config));
    let js = cyclone(node.domain, &["joint_states"]);
    let names: Vec<String> = serde_json::from_value(js["names"].clone()).unwrap();
    assert_eq!(names, signbot::model::Model::signbot().dof_names());
    assert_eq!(js["positions"], names.len());
    // A late joiner still gets the latched description.
    let d = cyclone(node.domain, &["description"]);
    assert_eq!(d["robot"], true);
    assert!(d["start"].as_str().unwrap().starts_with("<?xml"));
    assert_eq!(
        d["length"].as_u64().unwrap() as usize,
        signbot::model::SIGNBOT_URDF.len()
    );
    let r = cyclone(node.domain, &["perform", "yes"]);
    assert_eq!(r["success"], true, "{r}");
    assert!(r["score"].as_f64().unwrap() > 500.0, "{r}");
    assert_eq!(r["signs"][0], "yes");
    // Malformed requests off the network are dropped (they carry no answerable request);
    // oversized ones are refused with the reason; the node goes on serving.
    let g = cyclone(node.domain, &["garbage"]);
    // The fixture sends 4 hand-made and 60 random undecodable requests; the node counts
    // each one it drops in /diagnostics (they arrive on another writer than the answered
    // ones, so the count may still be catching up when the answers are in).
    assert_eq!(g["malformed"], 64, "{g}");
    let deadline = std::time::Instant::now() + Duration::from_secs(30);
    loop {
        let seen = ros::watch_loop(&node.client(), Duration::from_secs(1)).unwrap();
        let dropped = seen.last().unwrap().dropped_requests;
        assert!(
            dropped <= 64,
            "{dropped} requests dropped, 64 were undecodable"
        );
        if dropped == 64 {
            break;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the node reports {dropped} dropped requests, 64 were sent"
        );
    }
    let answers = g["answers"].as_array().unwrap();
    for (i, expect) in ["1000000 bytes is too long", "100000 signs requested"]
        .iter()
        .enumerate()
    {
        let a = &answers[i];
        assert!(
            a["success"] == false && a["message"].as_str().unwrap().contains(expect),
            "{expect}: {g}"
        );
    }
    assert_eq!(answers[2]["success"], true, "{g}");
    assert_eq!(g["extra"].as_array().unwrap().len(), 0, "{g}");
}

#[test]
fn serving_with_record_writes_one_message_per_tick() {
    if !isolated() {
        return;
    }
    let dir = scratch("serve_bag").join("bag");
    let out = Command::new(env!("CARGO_BIN_EXE_signbot"))
        .args(["serve", "--fast", "--ticks", "720", "--record", s(&dir)])
        .env("ROS_DOMAIN_ID", "15")
        .current_dir(root())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta = std::fs::read_to_string(dir.join("metadata.yaml")).unwrap();
    assert!(meta.contains("name: /joint_states"), "{meta}");
    // Per-topic counts come first; the file list repeats totals after them.
    let per_topic: Vec<u64> = meta
        .lines()
        .filter(|l| l.starts_with("      message_count:"))
        .map(|l| l.split(':').nth(1).unwrap().trim().parse().unwrap())
        .take(5)
        .collect();
    // Three tick topics with 720 messages each, /diagnostics at its rate (1 Hz: ticks 240,
    // 480, 720), and the description once.
    assert_eq!(per_topic, [720, 720, 720, 3, 1], "{meta}");
}

/// A client of the node's `~/perform` action on `me`, with the node's QoS.
fn perform_action_client(
    me: &mut ros2_client::Node,
) -> ros2_client::action::ActionClient<
    signbot::interfaces::signbot::PerformGoal,
    signbot::interfaces::signbot::PerformResult,
    signbot::interfaces::signbot::PerformFeedback,
> {
    use ros2_client::action::ActionClientQosPolicies;
    use ros2_client::{ActionTypeName, Name};
    let sq = ros::service_qos();
    let qos = ActionClientQosPolicies {
        goal_service: sq.clone(),
        result_service: sq.clone(),
        cancel_service: sq.clone(),
        feedback_subscription: sq,
        status_subscription: ros::latched_qos(),
    };
    me.create_action_client(
        ros2_client::dds::ServiceMapping::Enhanced,
        &Name::new("/signbot", "perform").unwrap(),
        &ActionTypeName::new("signbot_msgs", "Perform"),
        qos,
    )
    .unwrap()
}

#[test]
fn the_perform_action_gives_feedback_results_and_can_be_canceled() {
    use ros2_client::action_msgs::{CancelGoalResponseEnum, GoalStatusEnum};
    use signbot::interfaces::signbot::PerformGoal;
    if !isolated() {
        return;
    }
    let node = Node::start(16, &[], None);
    let mut me = test_node(node.domain, "action_test");
    let client = perform_action_client(&mut me);
    let wait = Duration::from_secs(30);
    ros::with_timeout(client.goal_client().wait_for_service(&me), wait).expect("goal service");
    ros::with_timeout(client.result_client().wait_for_service(&me), wait).expect("result service");
    ros::with_timeout(client.cancel_client().wait_for_service(&me), wait).expect("cancel service");
    let goal = |signs: &[&str]| PerformGoal {
        signs: signs.iter().map(|s| s.to_string()).collect(),
        speed: 1.0,
    };

    // A goal runs to completion with feedback.
    let (id, accepted) = ros::with_timeout(client.async_send_goal(goal(&["yes"])), wait)
        .unwrap()
        .unwrap();
    assert!(accepted.accepted);
    use futures::StreamExt;
    let fb = ros::with_timeout(Box::pin(client.feedback_stream(id)).next(), wait)
        .flatten()
        .unwrap()
        .unwrap();
    assert!(fb.progress >= 0.0 && fb.progress <= 1.0, "{fb:?}");
    let (status, result) =
        ros::with_timeout(client.async_request_result(id), Duration::from_secs(60))
            .unwrap()
            .unwrap();
    assert_eq!(status, GoalStatusEnum::Succeeded, "{result:?}");
    assert!(
        result.success && result.scores.len() == 1 && result.scores[0].sign == "yes",
        "{result:?}"
    );

    // A sentence is canceled partway: back to idle, the result says canceled.
    let (id, accepted) =
        ros::with_timeout(client.async_send_goal(goal(&["father", "mother"])), wait)
            .unwrap()
            .unwrap();
    assert!(accepted.accepted);
    // While it runs, another goal is rejected.
    let (_, second) = ros::with_timeout(client.async_send_goal(goal(&["snow"])), wait)
        .unwrap()
        .unwrap();
    assert!(!second.accepted, "one goal at a time");
    let mut feedback = Box::pin(client.feedback_stream(id));
    loop {
        let f = ros::with_timeout(feedback.next(), wait)
            .flatten()
            .unwrap()
            .unwrap();
        if f.current_sign == "father" {
            break;
        }
    }
    let cancel = ros::with_timeout(
        client.async_cancel_goal(id, ros2_client::builtin_interfaces::Time::ZERO),
        wait,
    )
    .unwrap()
    .unwrap();
    assert_eq!(cancel.return_code, CancelGoalResponseEnum::None);
    let (status, result) =
        ros::with_timeout(client.async_request_result(id), Duration::from_secs(60))
            .unwrap()
            .unwrap();
    assert_eq!(status, GoalStatusEnum::Canceled, "{result:?}");
    assert!(
        !result.success && result.message.contains("stopped after"),
        "{result:?}"
    );
    // A spelled word as a goal: one result score per letter.
    let (id, accepted) = ros::with_timeout(client.async_send_goal(goal(&["B-O-B"])), wait)
        .unwrap()
        .unwrap();
    assert!(accepted.accepted);
    let (status, result) =
        ros::with_timeout(client.async_request_result(id), Duration::from_secs(60))
            .unwrap()
            .unwrap();
    assert_eq!(status, GoalStatusEnum::Succeeded, "{result:?}");
    let names: Vec<&str> = result.scores.iter().map(|s| s.sign.as_str()).collect();
    assert_eq!(names, ["fs-b", "fs-o", "fs-b"], "{result:?}");
    // The node is idle again and takes new work.
    let r = node.perform(&["yes"], 2.0);
    assert!(r.success, "{r:?}");
}

#[test]
fn node_and_client_in_one_process() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    if !isolated() {
        return;
    }
    let model = std::sync::Arc::new(signbot::model::Model::signbot());
    let config = signbot::config::Config::default();
    let shutdown = Arc::new(AtomicBool::new(false));
    let flag = shutdown.clone();
    let server = std::thread::spawn(move || {
        let opts = ros::ServeOptions {
            domain_id: Some(17),
            ..Default::default()
        };
        ros::serve(
            &model,
            &config,
            &opts,
            &mut ros::SystemClock::default(),
            flag,
        )
    });
    let client = ClientOptions {
        domain_id: Some(17),
        discovery_timeout: Duration::from_secs(20),
        timeout: Duration::from_secs(60),
        ..ClientOptions::default()
    };
    let r = ros::call_perform(&client, &["yes".to_string()], 2.0).unwrap();
    assert!(r.success && r.scores[0].steps > 200, "{r:?}");
    shutdown.store(true, Ordering::Relaxed);
    server.join().unwrap().unwrap();
}

/// A `signbot mock-robot` child process on its own DDS domain, killed on drop.
struct MockRobot {
    child: Child,
    _stdout: BufReader<std::process::ChildStdout>,
}

impl MockRobot {
    /// A mock GR1T2.
    fn start(domain: u16, args: &[&str]) -> MockRobot {
        MockRobot::start_body("gr1t2", domain, args)
    }

    /// A mock of `body`.
    fn start_body(body: &str, domain: u16, args: &[&str]) -> MockRobot {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_signbot"));
        cmd.args(["--body", body, "mock-robot"])
            .args(args)
            .stderr(Stdio::piped());
        let (child, stdout) = start_ready(cmd, domain, "mock robot");
        MockRobot {
            child,
            _stdout: stdout,
        }
    }
}

impl Drop for MockRobot {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn stamp_s(m: &signbot::interfaces::JointState) -> f64 {
    m.header.stamp.sec as f64 + m.header.stamp.nanosec as f64 * 1e-9
}

#[test]
fn the_mock_robot_follows_commands_and_its_fault_mode_stops_the_states() {
    use ros2_client::MessageTypeName;
    use signbot::interfaces::{Float64MultiArray, JointState};
    if !isolated() {
        return;
    }
    let domain = 23;
    let _robot = MockRobot::start(domain, &["--lag", "0.02", "--ticks", "24000"]);
    let mut me = test_node(domain, "mock_test");
    let qos = ros2_client::QosProfile::publisher_default();
    let commands_topic = me
        .create_topic(
            &ros2_client::Name::new("/forward_position_controller", "commands").unwrap(),
            MessageTypeName::new("std_msgs", "Float64MultiArray"),
            &qos,
        )
        .unwrap();
    let commands = me
        .create_publisher::<Float64MultiArray>(&commands_topic, None)
        .unwrap();
    let states_topic = me
        .create_topic(
            &ros2_client::Name::new("/", "joint_states").unwrap(),
            MessageTypeName::new("sensor_msgs", "JointState"),
            &qos,
        )
        .unwrap();
    let states = me
        .create_subscription::<JointState>(&states_topic, None)
        .unwrap();
    let model = signbot::model::Model::body("gr1t2").unwrap();
    let elbow = model.dof("right_elbow_pitch_joint").unwrap();
    let mut target = model.zero_pose();
    target[elbow] = -1.0;
    // Command until the state shows the elbow there (each message is one tick of 1/240 s).
    let deadline = std::time::Instant::now() + Duration::from_secs(30);
    let reached = loop {
        assert!(
            std::time::Instant::now() < deadline,
            "the elbow never reached -1"
        );
        commands
            .publish(Float64MultiArray {
                data: target.clone(),
                ..Default::default()
            })
            .unwrap();
        match ros::with_timeout(states.async_take(), Duration::from_millis(100)) {
            Some(Ok((m, _))) if (m.position[elbow] + 1.0).abs() < 1e-3 => break m,
            Some(Ok((m, _))) => assert_eq!(m.name, model.dof_names()),
            _ => {}
        }
    };
    assert_eq!(reached.name.len(), 56);

    // Fault mode: the states stop after 3 s (time enough for discovery) while the mock keeps
    // running for 4 s more.
    let domain = 18;
    let mut robot = MockRobot::start(domain, &["--fault-after", "3", "--ticks", "1680"]);
    let mut me = test_node(domain, "mock_fault_test");
    let states_topic = me
        .create_topic(
            &ros2_client::Name::new("/", "joint_states").unwrap(),
            MessageTypeName::new("sensor_msgs", "JointState"),
            &qos,
        )
        .unwrap();
    let states = me
        .create_subscription::<JointState>(&states_topic, None)
        .unwrap();
    let mut stamps = Vec::new();
    // Until the mock exits (1680 ticks = 7 s), collect what arrives.
    loop {
        match ros::with_timeout(states.async_take(), Duration::from_millis(200)) {
            Some(Ok((m, _))) => stamps.push(stamp_s(&m)),
            _ => {
                if robot.child.try_wait().unwrap().is_some() {
                    break;
                }
            }
        }
    }
    let out = robot.child.stderr.take().map(|mut e| {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut e, &mut s).unwrap();
        s
    });
    let log = out.unwrap_or_default();
    assert!(
        !stamps.is_empty(),
        "no joint states before the fault: {log}"
    );
    let span = stamps.last().unwrap() - stamps[0];
    assert!(
        span <= 3.0 + 1e-6,
        "states for {span} s, past the fault time: {log}"
    );
    assert!(log.contains("fault mode: joint states stop"), "{log}");
    assert!(log.contains("1680 ticks, 720 joint states"), "{log}");
}

#[test]
fn serving_a_robot_performs_a_sentence_and_its_watchdog_stops_a_dead_one() {
    use ros2_client::MessageTypeName;
    use signbot::interfaces::DiagnosticArray;
    if !isolated() {
        return;
    }
    // A live robot (the mock, with a 20 ms lag): the sentence plays on it, and /diagnostics
    // reports how closely its measured joints follow the reference.
    let domain = 19;
    let _robot = MockRobot::start(domain, &["--lag", "0.02"]);
    let node = Node::start(domain, &["--plant", "ros", "--body", "gr1t2"], None);
    let mut me = test_node(domain, "robot_diagnostics");
    let topic = me
        .create_topic(
            &ros2_client::Name::new("/", "diagnostics").unwrap(),
            MessageTypeName::new("diagnostic_msgs", "DiagnosticArray"),
            &ros2_client::QosProfile::publisher_default(),
        )
        .unwrap();
    let diagnostics = me
        .create_subscription::<DiagnosticArray>(&topic, None)
        .unwrap();
    let r = node.perform_when_ready(&["father", "J-O-H-N"]);
    assert!(r.success, "{r:?}");
    let names: Vec<&str> = r.scores.iter().map(|s| s.sign.as_str()).collect();
    assert_eq!(names, ["father", "fs-j", "fs-o", "fs-h", "fs-n"]);
    // Scored on the robot's measured joints: a 20 ms lag costs little. Retargeting plays it
    // (`robot.use_policies` is off by default).
    assert_eq!(r.scores[0].controller, "retarget", "{r:?}");
    assert!(r.scores[0].mean_reward > 0.8, "{r:?}");
    let status = match ros::with_timeout(diagnostics.async_take(), Duration::from_secs(5)) {
        Some(Ok((m, _))) => m.status[0].clone(),
        Some(Err(e)) => panic!("{e:?}"),
        None => panic!("no /diagnostics"),
    };
    assert!(
        status.hardware_id.contains("robot: states /joint_states"),
        "{status:?}"
    );
    let tracking: f64 = status
        .values
        .iter()
        .find(|kv| kv.key == "tracking_error_rad")
        .map(|kv| kv.value.parse().unwrap())
        .unwrap();
    assert!(tracking.is_finite() && tracking < 0.5, "{tracking}");
    // A robot cannot be run ahead of time.
    let e = ros::NodeClient::connect(&node.client(), "robot_param_setter")
        .unwrap()
        .set_parameter("fast", ros2_client::ParameterValue::Boolean(true))
        .unwrap_err()
        .to_string();
    assert!(e.contains("a robot lives in real time"), "{e}");

    // A robot whose joint states stop 8 s after it starts: the request in progress ends with
    // the watchdog's error, found within its 0.1 s timeout (and a tick).
    let domain = 20;
    let _robot = MockRobot::start(domain, &["--fault-after", "8"]);
    let node = Node::start(domain, &["--plant", "ros", "--body", "gr1t2"], None);
    let r = node.perform_when_ready(&["father", "snow", "mother", "above", "yes", "father"]);
    assert!(!r.success, "{r:?}");
    let age: f64 = r
        .message
        .split("no joint state from the robot for ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{r:?}"));
    assert!(age > 0.1 && age <= 0.1 + 2.0 / 240.0 + 1e-9, "{r:?}");
    // While the states stay away, requests are refused with the reason.
    let again = node.perform(&["yes"], 1.0);
    assert!(
        !again.success && again.message.contains("not ready"),
        "{again:?}"
    );
}

/// With `robot.use_policies: true` the node plays a robot body's policy
/// (`<signs>/<sign>/<body>/`) on that robot; signs without one are retargeted, and a body
/// with none plays every sign by retargeting.
#[test]
fn robots_play_their_policies_when_use_policies_is_on() {
    if !isolated() {
        return;
    }
    let dir = scratch("robot_policies");
    // No robot policy ships (none beat retargeting through the servo's inverse: README), so
    // a short training writes one for GR1T2's FATHER into the sign's folder (which, holding
    // the sign, gets no copy of it).
    let signs = dir.join("signs");
    let father = signs.join("father");
    std::fs::create_dir_all(&father).unwrap();
    std::fs::copy(
        root().join("policies/father/sign.toml"),
        father.join("sign.toml"),
    )
    .unwrap();
    let trained = father.join("gr1t2");
    train_gr1t2_father(&trained);
    let config = dir.join("use_policies.yaml");
    std::fs::write(
        &config,
        format!(
            "signbot:\n  ros__parameters:\n    robot:\n      use_policies: true\n    \
             perform:\n      signs_dir: {}\n",
            s(&signs)
        ),
    )
    .unwrap();
    for (body, domain, signs, controllers) in [
        (
            "gr1t2",
            27,
            ["father", "yes", "snow"],
            ["policy", "retarget", "retarget"],
        ),
        (
            "g1",
            28,
            ["father", "yes", "above"],
            ["retarget", "retarget", "retarget"],
        ),
    ] {
        let _robot = MockRobot::start_body(body, domain, &["--lag", "0.02"]);
        let node = Node::start(domain, &["--plant", "ros", "--body", body], Some(&config));
        let r = node.perform_when_ready(&signs);
        assert!(r.success, "{body}: {r:?}");
        let played: Vec<(&str, &str)> = r
            .scores
            .iter()
            .map(|s| (s.sign.as_str(), s.controller.as_str()))
            .collect();
        let expected: Vec<(&str, &str)> = signs.into_iter().zip(controllers).collect();
        assert_eq!(played, expected, "{body}: {r:?}");
        for s in &r.scores {
            assert!(
                s.steps > 300 && s.mean_reward.is_finite() && s.mean_reward > 0.0,
                "{body}: {s:?}"
            );
        }
    }
}

/// `signbot identify` on the mock GR1T2, whose joints follow their commands through a 20 ms
/// lag and not the description's servo: it finds a kinematic robot with that lag, writes a
/// parameters file the node loads, and retargeting through the fitted servo plays YES on the
/// robot far closer than through the description's (0.288 -> 0.996 in README's matrix).
#[test]
fn identifying_the_mock_robot_finds_its_lag_and_retargeting_through_it_plays_closer() {
    if !isolated() {
        return;
    }
    let domain = 47;
    let _robot = MockRobot::start(domain, &["--lag", "0.02"]);
    let fit = scratch("identify").join("fit.yaml");
    let out = Command::new(env!("CARGO_BIN_EXE_signbot"))
        .args(["--body", "gr1t2", "identify", "--signs", "yes", "--json"])
        .arg("--out")
        .arg(&fit)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .current_dir(root())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let seen: Value = serde_json::from_slice(&out.stdout).unwrap();
    let lag = seen["servo"]["kinematic_lag_s"].as_f64().unwrap_or(-1.0);
    assert!((0.016..0.024).contains(&lag), "{seen}");
    let config = std::fs::read_to_string(&fit).unwrap();
    assert!(config.contains("kinematic_lag_s:"), "{config}");
    let mut played = Vec::new();
    for config in [None, Some(fit.as_path())] {
        let node = Node::start(domain, &["--plant", "ros", "--body", "gr1t2"], config);
        let r = node.perform_when_ready(&["yes"]);
        assert!(r.success, "{r:?}");
        played.push(r.scores[0].mean_reward);
    }
    assert!(
        played[1] > 0.95 && played[1] > played[0] + 0.1,
        "{played:?}"
    );
}

#[test]
fn a_short_soak_answers_every_request_and_records_every_tick() {
    if !isolated() {
        return;
    }
    // Resident-memory growth allowed over the soak (%).
    const GROWTH: f64 = 2.0;
    let _heavy = HEAVY.lock().unwrap_or_else(|e| e.into_inner());
    // The shortened CI version of `signbot soak` (README, Reliability, has the 1,000 run).
    let dir = scratch("soak").join("bag");
    let v: Value = serde_json::from_str(&signbot_ok(&[
        "soak",
        "--performances",
        "20",
        "--record",
        s(&dir),
        "--domain",
        "21",
        "--window",
        "2",
        "--json",
    ]))
    .unwrap();
    assert_eq!(v["answered"], 20, "{v}");
    // Before and after, in real time, a client sent 2,000 requests at 1 kHz: every one was
    // answered (each performed or refused as busy), and the loop stayed in real time (about
    // 480 ticks in the two seconds; fast mode runs tens of thousands).
    for when in ["loop_before", "loop_after"] {
        let c = &v[when];
        let f = &c["flood"];
        assert_eq!(f["sent"], 2000, "{when}: {c}");
        assert_eq!(f["answered"], 2000, "{when}: {c}");
        assert_eq!(f["unanswered"], 0, "{when}: {c}");
        assert_eq!(f["other"].as_array().unwrap().len(), 0, "{when}: {c}");
        let performed = f["performed"].as_u64().unwrap();
        assert!(performed >= 1, "{when}: {c}");
        assert_eq!(f["busy"].as_u64().unwrap() + performed, 2000, "{when}: {c}");
        // /diagnostics reports every 240th tick (1 Hz at 240 Hz), so the reports span exactly
        // 240 ticks per interval: a lost report or a loop off its rate shows here.
        let (ticks, reports) = (c["ticks"].as_u64().unwrap(), c["reports"].as_u64().unwrap());
        assert!(reports >= 2, "{when}: {c}");
        assert_eq!(ticks, (reports - 1) * 240, "{when}: {c}");
        // Real time, not fast mode (tens of thousands of ticks a second): the loop's own
        // measured rate, median of its one-second windows, within 2% of 240 Hz.
        let median = c["rate_hz"][0].as_f64().unwrap();
        assert!((median / 240.0 - 1.0).abs() <= 0.02, "{when}: {c}");
    }
    assert_eq!(v["failed"].as_array().unwrap().len(), 0, "{v}");
    // Every tenth request gets a stop a few ms in (one that lands after a short request
    // has finished stops nothing).
    let (performed, stopped) = (
        v["performed"].as_u64().unwrap(),
        v["stopped"].as_u64().unwrap(),
    );
    assert!(performed + stopped == 20 && stopped <= 2, "{v}");
    let ticks = v["ticks"].as_u64().unwrap();
    assert!(ticks > 1000, "{v}");
    for t in v["bag_messages"].as_array().unwrap() {
        let (topic, n) = (t[0].as_str().unwrap(), t[1].as_u64().unwrap());
        let want = match topic {
            "/robot_description" => 1,
            "/diagnostics" => ticks / 240,
            _ => ticks,
        };
        assert_eq!(n, want, "{topic}");
    }
    // Memory stays flat: from the 2nd to the 20th performance the node's resident set grows
    // by at most GROWTH% (README's 1,000-performance soaks: at most +0.17%).
    let (tenth, end) = (
        v["rss_kib_at_tenth"].as_u64().unwrap(),
        v["rss_kib_at_end"].as_u64().unwrap(),
    );
    eprintln!(
        "soak: RSS {tenth} -> {end} KiB, loops {} / {}",
        v["loop_before"], v["loop_after"]
    );
    assert!(tenth > 10_000, "{v}");
    assert!(
        end as f64 <= tenth as f64 * (1.0 + GROWTH / 100.0),
        "RSS {tenth} KiB after 2 performances, {end} KiB after 20: {v}"
    );
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

#[test]
fn under_load_one_of_eight_callers_wins_the_rest_hear_busy_first_and_twenty_subscribers_get_states()
{
    use ros2_client::MessageTypeName;
    use signbot::interfaces::JointState;
    if !isolated() {
        return;
    }
    let _heavy = HEAVY.lock().unwrap_or_else(|e| e.into_inner());
    let node = Node::start(22, &[], None);
    // Nine participants discovering each other while other tests run: time enough.
    let opts = ClientOptions {
        discovery_timeout: Duration::from_secs(90),
        ..node.client()
    };
    // Eight clients, each its own participant, asking for FATHER at the same moment. The
    // participants are created one after another: created at the same instant in one
    // process, some never discovered the node (seen twice in CI runs here; not investigated).
    let clients: Vec<ros::NodeClient> = (0..8)
        .map(|i| ros::NodeClient::connect(&opts, &format!("load_{i}")).unwrap())
        .collect();
    let barrier = std::sync::Arc::new(std::sync::Barrier::new(8));
    let callers: Vec<_> = clients
        .into_iter()
        .map(|c| {
            let barrier = barrier.clone();
            std::thread::spawn(move || {
                barrier.wait();
                let r = c.perform(&["father".to_string()], 1.0).unwrap();
                (r, std::time::Instant::now())
            })
        })
        .collect();
    // Meanwhile twenty subscribers on /joint_states.
    let mut me = test_node(22, "load_subscribers");
    let topic = me
        .create_topic(
            &ros2_client::Name::new("/", "joint_states").unwrap(),
            MessageTypeName::new("sensor_msgs", "JointState"),
            &ros2_client::QosProfile::publisher_default(),
        )
        .unwrap();
    let subs: Vec<_> = (0..20)
        .map(|_| me.create_subscription::<JointState>(&topic, None).unwrap())
        .collect();
    let answers: Vec<_> = callers.into_iter().map(|c| c.join().unwrap()).collect();
    let winners: Vec<_> = answers.iter().filter(|(r, _)| r.success).collect();
    assert_eq!(winners.len(), 1, "{answers:?}");
    let won_at = winners[0].1;
    for (r, at) in answers.iter().filter(|(r, _)| !r.success) {
        assert!(r.message.contains("busy"), "{r:?}");
        // Refused at once, not queued behind the performance.
        assert!(
            *at < won_at,
            "a busy answer came after the performance: {r:?}"
        );
    }
    for (i, sub) in subs.iter().enumerate() {
        match ros::with_timeout(sub.async_take(), Duration::from_secs(10)) {
            Some(Ok((m, _))) => assert_eq!(m.name.len(), 60),
            other => panic!("subscriber {i} got no joint state: {other:?}"),
        }
    }
    // And the node still serves.
    assert!(node.perform(&["yes"], 1.0).success);
}

#[test]
fn an_action_client_that_vanishes_mid_goal_leaves_the_node_serving() {
    use signbot::interfaces::signbot::PerformGoal;
    if !isolated() {
        return;
    }
    let node = Node::start(24, &[], None);
    {
        let mut gone = test_node(node.domain, "vanishing_client");
        let client = perform_action_client(&mut gone);
        let wait = Duration::from_secs(30);
        ros::with_timeout(client.goal_client().wait_for_service(&gone), wait)
            .expect("goal service");
        let goal = PerformGoal {
            signs: vec!["father".into()],
            speed: 1.0,
        };
        let (_, accepted) = ros::with_timeout(client.async_send_goal(goal), wait)
            .unwrap()
            .unwrap();
        assert!(accepted.accepted);
        // Gone: the client and its node drop here, the result never collected.
    }
    // The goal plays out; then the node takes new work (busy until then, never wedged).
    let deadline = std::time::Instant::now() + Duration::from_secs(30);
    loop {
        let r = node.perform(&["yes"], 1.0);
        if r.success {
            break;
        }
        assert!(r.message.contains("busy"), "{r:?}");
        assert!(std::time::Instant::now() < deadline, "still busy: {r:?}");
    }
}

#[test]
fn a_full_disk_stops_the_recording_not_the_node() {
    use ros2_client::MessageTypeName;
    use signbot::interfaces::DiagnosticArray;
    if !isolated() {
        return;
    }
    if !Path::new("/dev/full").exists() {
        skip("/dev/full is absent");
        return;
    }
    let dir = scratch("disk_full").join("bag");
    let dir_s = s(&dir).to_owned();
    let node = Node::start(25, &["--record", &dir_s, "--split", "1"], None);
    // The second file of the bag lands on a device that is always full.
    std::os::unix::fs::symlink("/dev/full", dir.join("bag_1.mcap")).unwrap();
    let mut me = test_node(node.domain, "disk_full_diagnostics");
    let topic = me
        .create_topic(
            &ros2_client::Name::new("/", "diagnostics").unwrap(),
            MessageTypeName::new("diagnostic_msgs", "DiagnosticArray"),
            &ros2_client::QosProfile::publisher_default(),
        )
        .unwrap();
    let diagnostics = me
        .create_subscription::<DiagnosticArray>(&topic, None)
        .unwrap();
    // FATHER takes longer than the 1 s split: the recorder hits the full disk meanwhile.
    let r = node.perform(&["father"], 1.0);
    assert!(r.success, "{r:?}");
    let deadline = std::time::Instant::now() + Duration::from_secs(10);
    let error = loop {
        assert!(
            std::time::Instant::now() < deadline,
            "no recorder error in /diagnostics"
        );
        if let Some(Ok((m, _))) =
            ros::with_timeout(diagnostics.async_take(), Duration::from_secs(2))
        {
            if let Some(st) = m.status.iter().find(|s| s.name == "signbot: recorder") {
                break st.clone();
            }
        }
    };
    assert_eq!(error.level, 2, "{error:?}");
    assert!(error.message.contains("recording stopped"), "{error:?}");
    // Performances go on, and the file finished before the failure stays listed and readable.
    assert!(node.perform(&["yes"], 1.0).success);
    drop(node);
    let meta = std::fs::read_to_string(dir.join("metadata.yaml")).unwrap();
    assert!(meta.contains("bag_0.mcap"), "{meta}");
    let bytes = std::fs::read(dir.join("bag_0.mcap")).unwrap();
    let n = mcap::MessageStream::new(&bytes).unwrap().count();
    assert!(n > 3 * 200, "only {n} messages in the finished file");
}

#[test]
fn bad_requests_over_the_network_are_refused_with_the_reason() {
    use ros2_client::ParameterValue as P;
    if !isolated() {
        return;
    }
    // Each refusal as a caller sees it; docs/bad-input-network.md is generated here
    // (SIGNBOT_BLESS=1 rewrites it) and checked on every run.
    let node = Node::start(26, &[], None);
    let mut client = ros::NodeClient::connect(&node.client(), "bad_requests").unwrap();
    let word = |n: usize| {
        (0..n)
            .map(|i| ((b'A' + (i % 26) as u8) as char).to_string())
            .collect::<Vec<_>>()
            .join("-")
    };
    let strings = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let perform_cases: Vec<(&str, Vec<String>, f64, &str)> = vec![
        (
            "an unknown sign",
            strings(&["nosuchsign"]),
            1.0,
            "no sign `nosuchsign`",
        ),
        (
            "a sign name that is a path",
            strings(&["../etc/passwd"]),
            1.0,
            "not a sign name",
        ),
        ("no signs", vec![], 1.0, "names no signs"),
        (
            "100,000 signs",
            vec!["yes".into(); 100_000],
            1.0,
            "100000 signs requested",
        ),
        (
            "a word of 65 letters",
            vec![word(65)],
            1.0,
            "65 signs requested",
        ),
        (
            "a name of 1,000,000 bytes",
            vec!["a".repeat(1_000_000)],
            1.0,
            "1000000 bytes is too long",
        ),
        (
            "a digit in a spelled word",
            strings(&["fs-J0HN"]),
            1.0,
            "cannot be fingerspelled",
        ),
        ("speed 0", strings(&["yes"]), 0.0, "speed 0 is not in"),
        (
            "speed NaN",
            strings(&["yes"]),
            f64::NAN,
            "speed NaN is not in",
        ),
        (
            "speed 10⁹",
            strings(&["yes"]),
            1e9,
            "speed 1000000000 is not in",
        ),
    ];
    let mut table = String::from(
        "# Bad requests over the network\n\nGenerated by `tests/node.rs` \
         (`SIGNBOT_BLESS=1 ./scripts/test --test node bad_requests`); every run checks that each \
         request still gets this answer from a running node, and that the node then performs a \
         request as before. Undecodable requests (cut short, strings or sequences claiming 2³¹ \
         elements, random bytes) carry no request id to answer: the node logs and drops them and \
         goes on serving (`a_cyclone_dds_peer_reads_topics_and_calls_the_service`).\n\n\
         | bad request | sent to | what the caller gets |\n|---|---|---|\n",
    );
    let cell = |t: &str| t.replace('|', "\\|").replace('`', "'");
    for (what, signs, speed, expect) in perform_cases {
        let r = client.perform(&signs, speed).unwrap();
        assert!(!r.success && r.message.contains(expect), "{what}: {r:?}");
        assert!(
            r.message.len() < 400,
            "{what}: a long answer: {}",
            r.message.len()
        );
        table.push_str(&format!(
            "| {what} | `~/perform_sign` | `success: false`, {} |\n",
            cell(&r.message)
        ));
    }
    for (what, name, value, expect) in [
        (
            "`fast` set to a number",
            "fast",
            P::Integer(1),
            "keeps its type",
        ),
        (
            "a start-up parameter changed",
            "sim.physics_hz",
            P::Double(100.0),
            "read when the node starts",
        ),
        (
            "an unknown parameter",
            "no_such_parameter",
            P::Boolean(true),
            "no_such_parameter",
        ),
    ] {
        let e = client.set_parameter(name, value).unwrap_err().to_string();
        assert!(e.contains(expect), "{what}: {e}");
        let shown = e.strip_prefix("ROS 2: ").unwrap_or(&e);
        table.push_str(&format!(
            "| {what} | `~/set_parameters` | `successful: false`, {} |\n",
            cell(shown)
        ));
    }
    // Nothing was lost: the node performs as before.
    let r = client.perform(&strings(&["yes"]), 1.0).unwrap();
    assert!(r.success, "{r:?}");
    let path = root().join("docs/bad-input-network.md");
    if std::env::var_os("SIGNBOT_BLESS").is_some() {
        std::fs::write(&path, &table).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert_eq!(
        committed, table,
        "docs/bad-input-network.md is out of date: run SIGNBOT_BLESS=1 ./scripts/test --test node bad_requests"
    );
}
