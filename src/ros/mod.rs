//! The ROS 2 node: the performer's closed loop with topics, services, an action and
//! parameters, on ros2-client (pure Rust, RustDDS).
//!
//! | name | kind | type |
//! |---|---|---|
//! | `/joint_states` | topic out | `sensor_msgs/JointState`, every URDF joint, at `node.joint_state_rate` |
//! | `/robot_description` | topic out, latched | `std_msgs/String` (reliable, transient local, depth 1) |
//! | `/<node>/commands` | topic out | `std_msgs/Float64MultiArray`, PD targets in the order of parameter `joints`, every tick |
//! | `/<node>/joint_trajectory` | topic out | `trajectory_msgs/JointTrajectory`, the same as one point due one tick ahead |
//! | `/diagnostics` | topic out | `diagnostic_msgs/DiagnosticArray` at `node.diagnostics_rate` |
//! | `/<node>/status` | topic out | `signbot_msgs/Status` at `node.status_rate` |
//! | `/tf` | topic out | `tf2_msgs/TFMessage`, only with `node.publish_tf` (else use robot_state_publisher) |
//! | `/<node>/perform_sign` | service | `signbot_msgs/PerformSign` (answered when back at idle) |
//! | `/<node>/list_signs` | service | `signbot_msgs/ListSigns` |
//! | `/<node>/stop` | service | `std_srvs/Trigger` |
//! | `/<node>/perform` | action | `signbot_msgs/Perform` (feedback at `node.feedback_rate`; cancel stops) |
//!
//! One request at a time: a request while another runs is refused (the service answers
//! `success: false`, the action rejects the goal). The loop runs at the physics rate, paced in
//! real time by an injected [`Clock`] unless `fast` is set.

mod client;
mod clock;
mod env;

pub use crate::config::{Mapping, NodeConfig};
pub use client::{call_list, call_perform, echo_joint_states, with_timeout, ClientOptions};
pub use clock::{Clock, SystemClock};
pub use env::{participant, DdsEnv};

impl From<Mapping> for ServiceMapping {
    fn from(m: Mapping) -> Self {
        match m {
            Mapping::Enhanced => ServiceMapping::Enhanced,
            Mapping::Cyclone => ServiceMapping::Cyclone,
        }
    }
}

use crate::config::{Config, NODE_NAME};
use crate::interfaces::convert::{LoopStats, TickMessages};
use crate::interfaces::signbot::*;
use crate::interfaces::*;
use crate::model::Model;
use crate::perform::{Outcome, Performer, Phase, Request, TickRecord};
use crate::record::{Distro, Recorder, TopicNames};
use ros2_client::action::{ActionServer, ActionServerQosPolicies};
use ros2_client::action_msgs::{
    CancelGoalResponse, CancelGoalResponseEnum, GoalId, GoalInfo, GoalStatus, GoalStatusArray,
    GoalStatusEnum,
};
use ros2_client::dds::{Context, Node, Publisher, Server, ServiceMapping};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{
    ActionTypeName, MessageTypeName, Name, NodeName, NodeOptions, ParameterValue, QosProfile,
    RmwRequestId, ServiceTypeName,
};
use serde::Deserialize;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

macro_rules! ros_message {
    ($($t:ty),*) => { $(impl ros2_client::Message for $t {})* };
}
ros_message!(
    JointState,
    Float64MultiArray,
    JointTrajectory,
    DiagnosticArray,
    StringMsg,
    TFMessage,
    Status,
    PerformSignRequest,
    PerformSignResponse,
    ListSignsRequest,
    ListSignsResponse,
    PerformResult,
    PerformFeedback,
    TriggerResponse
);

/// How to run the node.
#[derive(Clone, Debug, Default)]
pub struct ServeOptions {
    /// Run as fast as possible instead of in real time.
    pub fast: bool,
    /// Record every tick into this new bag folder (flavour, split interval in s).
    pub record: Option<(PathBuf, Distro, f64)>,
    /// Stop after this many ticks (for tests and scripted runs).
    pub max_ticks: Option<u64>,
    /// DDS domain, overriding `ROS_DOMAIN_ID`.
    pub domain_id: Option<u16>,
}

/// Errors starting or running the node.
#[derive(Debug, thiserror::Error)]
pub enum RosError {
    /// DDS or ROS entity creation failed.
    #[error("ROS 2: {0}")]
    Ros(String),
    /// The environment is wrong (e.g. ROS_DOMAIN_ID).
    #[error("{0}")]
    Env(String),
    /// A node setting is out of range.
    #[error("invalid node config: {0}")]
    Config(#[from] crate::config::Invalid),
    /// The performer failed.
    #[error(transparent)]
    Perform(#[from] crate::perform::PerformError),
    /// The recorder failed.
    #[error(transparent)]
    Record(#[from] crate::record::RecordError),
}

fn ros<E: std::fmt::Debug>(what: &str) -> impl FnOnce(E) -> RosError + '_ {
    move |e| RosError::Ros(format!("{what}: {e:?}"))
}

/// Topic QoS: reliable, volatile, keep last `depth`, never blocking the control loop.
fn data_qos(depth: usize) -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Fail)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// `/robot_description` QoS: reliable, transient local, keep last 1 (latched).
pub fn latched_qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

/// Service QoS, as ROS 2's default for services.
pub fn service_qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

fn parameters(
    options: NodeOptions,
    config: &Config,
    model: &Model,
    started: Arc<AtomicBool>,
) -> NodeOptions {
    // Every config value, flattened to `section.key` as ros2 param shows nested YAML.
    let mut value = serde_json::to_value(config).expect("configs serialise");
    // Training settings do not affect playback.
    if let Some(m) = value.as_object_mut() {
        m.remove("train");
    }
    let mut flat = Vec::new();
    flatten("", &value, &mut flat);
    let mut options = options;
    for (name, v) in flat {
        options = options.declare_parameter(&name, v);
    }
    // The body's actuators, from its description.
    options = options.declare_parameter("body.name", ParameterValue::String(model.name.clone()));
    for (class, pd) in model.gains() {
        for (key, v) in [("kp", pd.kp), ("kd", pd.kd), ("max_torque", pd.max_torque)] {
            options = options.declare_parameter(
                &format!("body.pd.{}.{key}", class.key()),
                ParameterValue::Double(v),
            );
        }
    }
    options
        .declare_parameter(
            "joints",
            ParameterValue::StringArray(model.dof_names()),
        )
        .parameter_validator(Box::new(move |name, _| {
            // Declaring at start-up is fine; changing later is not.
            if started.load(Ordering::Relaxed) {
                Err(format!(
                    "`{name}` is read when the node starts: put it in the parameters file and restart"
                ))
            } else {
                Ok(())
            }
        }))
}

fn flatten(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, ParameterValue)>) {
    use serde_json::Value as J;
    let key = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        J::Object(m) => {
            for (k, x) in m {
                flatten(&key(k), x, out);
            }
        }
        J::Bool(b) => out.push((prefix.into(), ParameterValue::Boolean(*b))),
        J::Number(n) if n.is_i64() || n.is_u64() => out.push((
            prefix.into(),
            ParameterValue::Integer(n.as_i64().unwrap_or(i64::MAX)),
        )),
        J::Number(n) => out.push((
            prefix.into(),
            ParameterValue::Double(n.as_f64().unwrap_or(0.0)),
        )),
        J::String(s) => out.push((prefix.into(), ParameterValue::String(s.clone()))),
        J::Array(a) if a.iter().all(|x| x.is_string()) => out.push((
            prefix.into(),
            ParameterValue::StringArray(
                a.iter()
                    .filter_map(|x| x.as_str().map(String::from))
                    .collect(),
            ),
        )),
        _ => {}
    }
}

struct Publishers {
    joint_states: Publisher<JointState>,
    commands: Publisher<Float64MultiArray>,
    trajectory: Publisher<JointTrajectory>,
    diagnostics: Publisher<DiagnosticArray>,
    status: Publisher<Status>,
    tf: Option<Publisher<TFMessage>>,
    /// Kept alive so late joiners get the latched description.
    _description: Publisher<StringMsg>,
}

struct Servers {
    perform: Server<PerformSignRequest, PerformSignResponse>,
    list: Server<ListSignsRequest, ListSignsResponse>,
    stop: Server<TriggerRequest, TriggerResponse>,
    action: ActionServer<PerformGoal, PerformResult, PerformFeedback>,
}

/// Who is waiting for a request's outcome.
enum Waiter {
    Service(RmwRequestId),
    Goal(GoalId),
}

struct GoalRecord {
    info: GoalInfo,
    status: GoalStatusEnum,
    result: Option<PerformResult>,
    waiting: Vec<RmwRequestId>,
}

fn publisher<M: serde::Serialize>(
    node: &mut Node,
    name: &Name,
    pkg: &str,
    ty: &str,
    qos: QosProfile,
) -> Result<Publisher<M>, RosError> {
    let topic = node
        .create_topic(name, MessageTypeName::new(pkg, ty), &qos)
        .map_err(ros("creating a topic"))?;
    node.create_publisher(&topic, None)
        .map_err(ros("creating a publisher"))
}

fn name(ns: &str, base: &str) -> Result<Name, RosError> {
    Name::new(ns, base).map_err(ros("a name"))
}

/// Runs the node until `shutdown` is set (or `max_ticks`).
pub fn serve(
    model: &Arc<Model>,
    config: &Config,
    opts: &ServeOptions,
    clock: &dyn Clock,
    shutdown: Arc<AtomicBool>,
) -> Result<(), RosError> {
    config.node.validate()?;
    let mapping = config.node.service_mapping.into();
    let mut env = DdsEnv::from_env().map_err(RosError::Env)?;
    if let Some(d) = opts.domain_id {
        env.domain_id = d;
    }
    let context = Context::from_domain_participant(participant(&env).map_err(RosError::Env)?)
        .map_err(ros("creating the DDS context"))?;
    let started = Arc::new(AtomicBool::new(false));
    let options = parameters(
        NodeOptions::new()
            .enable_rosout(true)
            .start_parameter_services(true),
        config,
        model,
        started.clone(),
    );
    let mut node = context
        .new_node(
            NodeName::new("/", NODE_NAME).map_err(ros("node name"))?,
            options,
        )
        .map_err(ros("creating the node"))?;
    started.store(true, Ordering::Relaxed);
    let spinner = node.spinner().map_err(ros("starting the spinner"))?;
    std::thread::Builder::new()
        .name("ros-spinner".into())
        .spawn(move || futures::executor::block_on(spinner.spin()))
        .map_err(|e| RosError::Ros(format!("spawning the spinner: {e}")))?;

    let private = format!("/{NODE_NAME}");
    let pubs = Publishers {
        joint_states: publisher(
            &mut node,
            &name("/", "joint_states")?,
            "sensor_msgs",
            "JointState",
            data_qos(10),
        )?,
        commands: publisher(
            &mut node,
            &name(&private, "commands")?,
            "std_msgs",
            "Float64MultiArray",
            data_qos(10),
        )?,
        trajectory: publisher(
            &mut node,
            &name(&private, "joint_trajectory")?,
            "trajectory_msgs",
            "JointTrajectory",
            data_qos(10),
        )?,
        diagnostics: publisher(
            &mut node,
            &name("/", "diagnostics")?,
            "diagnostic_msgs",
            "DiagnosticArray",
            data_qos(10),
        )?,
        status: publisher(
            &mut node,
            &name(&private, "status")?,
            "signbot_msgs",
            "Status",
            data_qos(10),
        )?,
        tf: if config.node.publish_tf {
            Some(publisher(
                &mut node,
                &name("/", "tf")?,
                "tf2_msgs",
                "TFMessage",
                data_qos(100),
            )?)
        } else {
            None
        },
        _description: publisher(
            &mut node,
            &name("/", "robot_description")?,
            "std_msgs",
            "String",
            latched_qos(),
        )?,
    };
    pubs._description
        .publish(StringMsg {
            data: model.urdf().to_string(),
        })
        .map_err(ros("publishing /robot_description"))?;
    let sq = service_qos();
    let action_qos = ActionServerQosPolicies {
        goal_service: sq.clone(),
        result_service: sq.clone(),
        cancel_service: sq.clone(),
        feedback_publisher: data_qos(1),
        status_publisher: latched_qos(),
    };
    let servers = Servers {
        perform: node
            .create_server(
                mapping,
                &name(&private, "perform_sign")?,
                &ServiceTypeName::new("signbot_msgs", "PerformSign"),
                sq.clone(),
                sq.clone(),
            )
            .map_err(ros("creating ~/perform_sign"))?,
        list: node
            .create_server(
                mapping,
                &name(&private, "list_signs")?,
                &ServiceTypeName::new("signbot_msgs", "ListSigns"),
                sq.clone(),
                sq.clone(),
            )
            .map_err(ros("creating ~/list_signs"))?,
        stop: node
            .create_server(
                mapping,
                &name(&private, "stop")?,
                &ServiceTypeName::new("std_srvs", "Trigger"),
                sq.clone(),
                sq,
            )
            .map_err(ros("creating ~/stop"))?,
        action: node
            .create_action_server(
                mapping,
                &name(&private, "perform")?,
                &ActionTypeName::new("signbot_msgs", "Perform"),
                action_qos,
            )
            .map_err(ros("creating ~/perform"))?,
    };

    let mut performer = Performer::new(model, &config.sim, &config.reward, &config.perform)?;
    performer.set_measure_latency(true);
    // Every sign was compiled, and every policy loaded and checked, when the performer was
    // made, not in the middle of a request.
    for (sign, entry) in performer.lexicon().entries() {
        match (&entry.clip, &entry.policy) {
            (Err(e), _) | (_, Err(e)) => {
                tracing::error!("sign `{sign}`: requests will be refused: {e}")
            }
            (Ok(_), Ok(Some(_))) => tracing::info!("sign `{sign}`: learned policy"),
            (Ok(_), Ok(None)) => tracing::debug!("sign `{sign}`: retargeting (no policy)"),
        }
    }
    let dt = performer.dt();
    let messages = TickMessages::new(model, dt);
    let epoch = clock.epoch_ns();
    let stamp = |tick: u64| epoch + (tick as f64 * dt * 1e9).round() as u64;
    let mut recorder = match &opts.record {
        Some((dir, distro, split)) => Some(Recorder::create(
            dir,
            *distro,
            &TopicNames::for_node(NODE_NAME),
            messages.clone(),
            model.urdf(),
            stamp(0),
            (split / dt).round().max(1.0) as u64,
        )?),
        None => None,
    };
    let every = |hz: f64| ((1.0 / (hz * dt)).round() as u64).max(1);
    let (js_every, diag_every, status_every, fb_every) = (
        every(config.node.joint_state_rate),
        every(config.node.diagnostics_rate),
        every(config.node.status_rate),
        every(config.node.feedback_rate),
    );

    let mut waiting: HashMap<u64, Waiter> = HashMap::new();
    let mut goals: Vec<GoalRecord> = Vec::new();
    let mut last_fault = String::new();
    let mut stats = LoopStats {
        rate_hz: 1.0 / dt,
        overruns: 0,
    };
    let started = clock.now();
    let mut window = (started, 0u64);
    tracing::info!(
        "node /{NODE_NAME} ready: {} joints, {} Hz physics, {} mode, domain {}{}",
        model.ndofs(),
        1.0 / dt,
        if opts.fast { "fast" } else { "real-time" },
        env.domain_id,
        if env.localhost_only {
            ", localhost only"
        } else {
            ""
        }
    );
    println!("ready");
    use std::io::Write;
    let _ = std::io::stdout().flush();

    while !shutdown.load(Ordering::Relaxed) {
        if opts.max_ticks.is_some_and(|m| performer.ticks() >= m) {
            break;
        }
        let now_ns = stamp(performer.ticks());
        handle_requests(&servers, &mut performer, &mut waiting, &mut goals, now_ns)?;
        let record = performer.tick()?;
        let tick = record.tick;
        if let Some(f) = &record.fault {
            last_fault = f.clone();
        }
        let m = messages.build(&record, stamp(tick), &stats);
        if tick % js_every == 0 {
            let _ = pubs.joint_states.publish(m.joint_state.clone());
            if let Some(tf) = &pubs.tf {
                let _ = tf.publish(transforms(model, &record, stamp(tick)));
            }
        }
        let _ = pubs.commands.publish(m.commands.clone());
        let _ = pubs.trajectory.publish(m.trajectory.clone());
        if tick % diag_every == 0 {
            let _ = pubs.diagnostics.publish(m.diagnostics.clone());
        }
        if tick % status_every == 0 {
            let _ = pubs.status.publish(status(&record, &last_fault));
        }
        if tick % fb_every == 0 {
            if let Some(Waiter::Goal(goal)) = record.request.and_then(|r| waiting.get(&r)) {
                let _ = servers.action.send_feedback(*goal, feedback(&record));
            }
        }
        if let Some(rec) = &mut recorder {
            rec.record(&record, stamp(tick), &stats)?;
        }
        for outcome in performer.take_finished() {
            answer(&servers, &mut waiting, &mut goals, &outcome)?;
        }
        // Pacing.
        let now = clock.now();
        if now.saturating_sub(window.0) >= Duration::from_secs(1) {
            stats.rate_hz = (tick - window.1) as f64 / (now - window.0).as_secs_f64();
            window = (now, tick);
        }
        if !opts.fast {
            let deadline = started + Duration::from_secs_f64(tick as f64 * dt);
            if now > deadline + Duration::from_secs_f64(dt) {
                stats.overruns += 1;
            } else if deadline > now {
                std::thread::sleep(deadline - now);
            }
        }
    }
    // Whoever still waits gets an answer.
    performer.stop();
    if let Some(rec) = recorder {
        let dir = rec.finish()?;
        tracing::info!("bag written to {}", dir.display());
    }
    for (_, w) in waiting.drain() {
        if let Waiter::Service(id) = w {
            let _ = servers.perform.send_response(
                id,
                PerformSignResponse::refused("the node is shutting down"),
            );
        }
    }
    Ok(())
}

fn status(r: &TickRecord, fault: &str) -> Status {
    Status {
        phase: format!("{:?}", r.phase).to_lowercase(),
        request_id: r.request.unwrap_or(0),
        sign: r.sign.as_ref().map(|s| s.1.clone()).unwrap_or_default(),
        sign_index: r.sign.as_ref().map(|s| s.0 as u32).unwrap_or(0),
        progress: r.progress,
        tracking_error: r.tracking_error,
        fault: if r.phase == Phase::Fault {
            fault.to_string()
        } else {
            String::new()
        },
    }
}

fn feedback(r: &TickRecord) -> PerformFeedback {
    PerformFeedback {
        current_sign: r.sign.as_ref().map(|s| s.1.clone()).unwrap_or_default(),
        sign_index: r.sign.as_ref().map(|s| s.0 as u32).unwrap_or(0),
        progress: r.progress,
        tracking_error: r.tracking_error,
    }
}

fn transforms(model: &Arc<Model>, r: &TickRecord, stamp_ns: u64) -> TFMessage {
    let poses = model.link_poses(&r.position);
    let transforms = model
        .joints()
        .iter()
        .map(|j| {
            let rel = poses[j.parent].inverse() * poses[j.child];
            let (t, q) = (rel.translation.vector, rel.rotation);
            TransformStamped {
                header: Header {
                    stamp: Time::from_nanos(stamp_ns),
                    frame_id: model.links()[j.parent].name.clone(),
                },
                child_frame_id: model.links()[j.child].name.clone(),
                transform: Transform {
                    translation: Vector3 {
                        x: t.x,
                        y: t.y,
                        z: t.z,
                    },
                    rotation: Quaternion {
                        x: q.i,
                        y: q.j,
                        z: q.k,
                        w: q.w,
                    },
                },
            }
        })
        .collect();
    TFMessage { transforms }
}

/// Cancel requests carry their goal in a field ros2-client keeps private; its serialised form
/// is public, so read it through a mirror struct.
#[derive(Deserialize)]
struct CancelMirror {
    goal_info: GoalInfoMirror,
}

#[derive(Deserialize)]
struct GoalInfoMirror {
    goal_id: GoalId,
    stamp: Time,
}

fn ros_time(ns: u64) -> ros2_client::builtin_interfaces::Time {
    ros2_client::builtin_interfaces::Time::from_nanos(ns.min(i64::MAX as u64) as i64)
}

fn handle_requests(
    s: &Servers,
    performer: &mut Performer,
    waiting: &mut HashMap<u64, Waiter>,
    goals: &mut Vec<GoalRecord>,
    now_ns: u64,
) -> Result<(), RosError> {
    while let Ok(Some((id, req))) = s.perform.receive_request() {
        let request = Request {
            signs: req.signs.clone(),
            speed: req.speed,
        };
        match performer.request(&request) {
            Ok(rid) => {
                tracing::info!(
                    "request {rid}: perform {:?} at speed {}",
                    req.signs,
                    req.speed
                );
                waiting.insert(rid, Waiter::Service(id));
            }
            Err(e) => {
                tracing::warn!("refused {:?}: {e}", req.signs);
                let _ = s
                    .perform
                    .send_response(id, PerformSignResponse::refused(&e.to_string()));
            }
        }
    }
    while let Ok(Some((id, _))) = s.list.receive_request() {
        let (names, sources) = performer.list_signs().into_iter().unzip();
        let _ = s
            .list
            .send_response(id, ListSignsResponse { names, sources });
    }
    while let Ok(Some((id, _))) = s.stop.receive_request() {
        let stopped = performer.stop();
        let message = if stopped {
            "stopping: returning to idle"
        } else {
            "nothing to stop"
        };
        let _ = s.stop.send_response(
            id,
            TriggerResponse {
                success: stopped,
                message: message.into(),
            },
        );
    }
    let now = ros_time(now_ns);
    while let Ok(Some((id, req))) = s.action.receive_goal() {
        let request = Request {
            signs: req.goal.signs.clone(),
            speed: req.goal.speed,
        };
        let accepted = match performer.request(&request) {
            Ok(rid) => {
                waiting.insert(rid, Waiter::Goal(req.goal_id));
                goals.push(GoalRecord {
                    info: GoalInfo {
                        goal_id: req.goal_id,
                        stamp: now,
                    },
                    status: GoalStatusEnum::Executing,
                    result: None,
                    waiting: Vec::new(),
                });
                true
            }
            Err(e) => {
                tracing::warn!("goal refused: {e}");
                false
            }
        };
        let _ = s.action.send_goal_response(
            id,
            ros2_client::action::SendGoalResponse {
                accepted,
                stamp: now,
            },
        );
        publish_statuses(s, goals);
    }
    while let Ok(Some((id, req))) = s.action.receive_cancel_request() {
        let mirror: Option<CancelMirror> =
            cdr_encoding::from_bytes::<CancelMirror, byteorder::LittleEndian>(&cdr_body(&req))
                .ok()
                .map(|(m, _)| m);
        let all = mirror.as_ref().is_none_or(|m| {
            m.goal_info.goal_id.uuid.is_nil() && m.goal_info.stamp == Time::default()
        });
        let mut canceling = Vec::new();
        for g in goals
            .iter_mut()
            .filter(|g| g.status == GoalStatusEnum::Executing)
        {
            if all
                || mirror
                    .as_ref()
                    .is_some_and(|m| m.goal_info.goal_id == g.info.goal_id)
            {
                g.status = GoalStatusEnum::Canceling;
                canceling.push(g.info.clone());
            }
        }
        if !canceling.is_empty() {
            performer.stop();
        }
        let return_code = if canceling.is_empty() {
            CancelGoalResponseEnum::UnknownGoal
        } else {
            CancelGoalResponseEnum::None
        };
        let _ = s.action.send_cancel_response(
            id,
            CancelGoalResponse {
                return_code,
                goals_canceling: canceling,
            },
        );
        publish_statuses(s, goals);
    }
    while let Ok(Some((id, req))) = s.action.receive_result_request() {
        match goals.iter_mut().find(|g| g.info.goal_id == req.goal_id) {
            Some(g) => match &g.result {
                Some(r) => {
                    let _ = s.action.send_result(
                        id,
                        ros2_client::action::GetResultResponse {
                            status: g.status,
                            result: r.clone(),
                        },
                    );
                }
                None => g.waiting.push(id),
            },
            None => {
                let _ = s.action.send_result(
                    id,
                    ros2_client::action::GetResultResponse {
                        status: GoalStatusEnum::Unknown,
                        result: PerformResult {
                            success: false,
                            message: "unknown goal".into(),
                            ..Default::default()
                        },
                    },
                );
            }
        }
    }
    Ok(())
}

fn publish_statuses(s: &Servers, goals: &[GoalRecord]) {
    let status_list = goals
        .iter()
        .rev()
        .take(20)
        .map(|g| GoalStatus {
            goal_info: g.info.clone(),
            status: g.status,
        })
        .collect();
    let _ = s.action.send_goal_statuses(GoalStatusArray { status_list });
}

fn answer(
    s: &Servers,
    waiting: &mut HashMap<u64, Waiter>,
    goals: &mut Vec<GoalRecord>,
    outcome: &Outcome,
) -> Result<(), RosError> {
    tracing::info!(
        "request {}: {} (score {:.1})",
        outcome.id,
        outcome.message,
        outcome.score()
    );
    match waiting.remove(&outcome.id) {
        Some(Waiter::Service(id)) => {
            let _ = s
                .perform
                .send_response(id, PerformSignResponse::from_outcome(outcome));
        }
        Some(Waiter::Goal(goal)) => {
            if let Some(g) = goals.iter_mut().find(|g| g.info.goal_id == goal) {
                g.status = match (outcome.success, g.status) {
                    (true, _) => GoalStatusEnum::Succeeded,
                    (false, GoalStatusEnum::Canceling) => GoalStatusEnum::Canceled,
                    (false, _) => GoalStatusEnum::Aborted,
                };
                let result = PerformResult {
                    success: outcome.success,
                    message: outcome.message.clone(),
                    scores: outcome.signs.iter().map(SignScore::from).collect(),
                    duration: outcome.duration,
                };
                for id in g.waiting.drain(..) {
                    let _ = s.action.send_result(
                        id,
                        ros2_client::action::GetResultResponse {
                            status: g.status,
                            result: result.clone(),
                        },
                    );
                }
                g.result = Some(result);
            }
            publish_statuses(s, goals);
            // Keep the most recent goals' results for late result requests.
            if goals.len() > 100 {
                goals.drain(..goals.len() - 100);
            }
        }
        None => {}
    }
    Ok(())
}
