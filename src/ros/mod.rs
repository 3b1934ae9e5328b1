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
//! real time by an injected [`Clock`] unless the parameter `fast` is true (`serve --fast`, or
//! `ros2 param set /signbot fast true` while it runs; stamps then run ahead of the wall clock).
//! Every other parameter is read at start-up only; the parameter services (`params`) describe
//! them so.

mod client;
mod env;
mod identify;
mod inbox;
mod mock_robot;
mod params;
mod publish;
mod robot_link;

pub use crate::config::{Mapping, NodeConfig};
pub use crate::perform::clock::{Clock, SystemClock};
pub use client::{
    call_list, call_perform, echo_joint_states, watch_loop, with_timeout, ClientOptions, Flood,
    LoopSample, NodeClient,
};
pub use env::{participant, DdsEnv};
pub use identify::{identify_run, Recorded};
pub use mock_robot::{run_mock_robot, MockJoints, MockOptions, MockStats};
pub use params::FastSwitch;
pub use robot_link::DdsRobotLink;

impl From<Mapping> for ServiceMapping {
    fn from(m: Mapping) -> Self {
        match m {
            Mapping::Enhanced => ServiceMapping::Enhanced,
            Mapping::Cyclone => ServiceMapping::Cyclone,
        }
    }
}

use crate::config::{Config, NODE_NAME};
use crate::imitation::Retarget;
use crate::interfaces::convert::{Fanout, MessageSink, TickMessages};
use crate::interfaces::signbot::*;
use crate::interfaces::*;
use crate::model::Model;
use crate::perform::run::{run, LoopOptions};
use crate::perform::{Lexicon, Performer, RobotOptions, RobotPlant};
use crate::record::{Distro, RecorderThread};
use inbox::{RosInbox, Servers};
use publish::Publishers;
use ros2_client::action::ActionServerQosPolicies;
use ros2_client::dds::{Context, Node, Publisher, ServiceMapping, Subscription};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{
    ActionTypeName, MessageTypeName, Name, NodeName, NodeOptions, QosProfile, ServiceTypeName,
};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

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
    /// Drive a real robot over its ros2_control topics (`config.robot`) instead of the
    /// simulated body; the node then leaves `/joint_states` to the robot.
    pub robot: bool,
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
    /// The control loop stopped with an error.
    #[error(transparent)]
    Loop(#[from] crate::perform::run::LoopError),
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

/// Service QoS: ROS 2's default for services (reliable, volatile), with a deeper history
/// than its 10. A reliable keep-last writer may replace samples not yet acknowledged, so a
/// burst of more than 10 requests or replies during a stall of a few milliseconds lost some
/// (a 1 kHz flood in CI lost 6 of 2,000). History depth is each endpoint's own, so ROS 2
/// peers still match.
pub fn service_qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 1000 })
}

/// A subscription to `full` (a full topic name) of type `pkg/ty`.
pub(super) fn subscribe<M: 'static + serde::de::DeserializeOwned>(
    node: &mut Node,
    full: &str,
    (pkg, ty): (&str, &str),
) -> Result<Subscription<M>, RosError> {
    let topic = node
        .create_topic(
            &topic_name(full)?,
            MessageTypeName::new(pkg, ty),
            &data_qos(10),
        )
        .map_err(ros("creating a topic"))?;
    node.create_subscription::<M>(&topic, None)
        .map_err(ros("subscribing"))
}

/// A publisher on `full` (a full topic name) of type `pkg/ty`.
pub(super) fn publisher<M: serde::Serialize>(
    node: &mut Node,
    full: &str,
    (pkg, ty): (&str, &str),
) -> Result<Publisher<M>, RosError> {
    let topic = node
        .create_topic(
            &topic_name(full)?,
            MessageTypeName::new(pkg, ty),
            &data_qos(10),
        )
        .map_err(ros("creating a topic"))?;
    node.create_publisher(&topic, None)
        .map_err(ros("creating a publisher"))
}

fn name(ns: &str, base: &str) -> Result<Name, RosError> {
    Name::new(ns, base).map_err(ros("a name"))
}

/// A full topic name (`/ns/base` or `/base`) as ros2-client's namespace and base name.
fn topic_name(full: &str) -> Result<Name, RosError> {
    match full.rsplit_once('/') {
        Some(("", base)) => name("/", base),
        Some((ns, base)) => name(ns, base),
        None => name("/", full),
    }
}

/// Runs the node until `shutdown` is set (or `max_ticks`): the performer's loop with ROS 2
/// as its inbox, and the publishers (and a recorder, if asked) as its sinks.
pub fn serve(
    model: &Arc<Model>,
    config: &Config,
    opts: &ServeOptions,
    clock: &mut dyn Clock,
    shutdown: Arc<AtomicBool>,
) -> Result<(), RosError> {
    config.node.validate()?;
    Retarget::check_body(&config.retarget, model)?;
    let mut env = DdsEnv::from_env().map_err(RosError::Env)?;
    if let Some(d) = opts.domain_id {
        env.domain_id = d;
    }
    // A robot lives in real time: its watchdog counts ticks as time.
    let fast = FastSwitch::new(opts.fast && !opts.robot, opts.robot);
    let (mut node, servers, parameters) = start_node(model, config, &env, &fast)?;
    let mut performer = if opts.robot {
        robot_performer(model, config, &mut node)?
    } else {
        Performer::new(model, &config.sim, &config.reward, &config.perform)?
    };
    performer.set_measure_latency(true);
    // Retargeting as the parameters say (`retarget.servo_lead` and `inverse_dynamics` on a
    // robot's body).
    performer.set_controller(Box::new(Retarget::for_body(&config.retarget, model)));
    report_lexicon(&performer);
    let dt = performer.dt();
    let mut publishers =
        Publishers::create(&mut node, NODE_NAME, model, &config.node, dt, !opts.robot)?;
    let mut recorder = match &opts.record {
        Some((dir, distro, split)) => Some(RecorderThread::start(
            dir,
            *distro,
            *split,
            model.urdf(),
            clock.epoch_ns(),
            dt,
            config.node.diagnostics_rate,
        )?),
        None => None,
    };
    let feedback_every = ((1.0 / (config.node.feedback_rate * dt)).round() as u64).max(1);
    let mut inbox = RosInbox::new(servers, feedback_every, fast.clone());
    tracing::info!(
        "node /{NODE_NAME} ready: {} joints, {} Hz physics, {} mode, domain {}{}",
        model.ndofs(),
        1.0 / dt,
        if fast.fast() { "fast" } else { "real-time" },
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
    let fault: publish::RecorderFault = Arc::default();
    publishers.report_recorder(fault.clone());
    let mut guarded = recorder.as_mut().map(|inner| publish::GuardedRecorder {
        inner,
        fault: fault.clone(),
    });
    let mut sinks: Vec<&mut dyn MessageSink> = vec![&mut publishers];
    if let Some(r) = guarded.as_mut() {
        sinks.push(r);
    }
    let hardware = performer.plant().hardware_id();
    let mut fanout = Fanout::new(TickMessages::new(model, &hardware, dt), sinks);
    let options = LoopOptions {
        paced: !fast.fast(),
        max_ticks: opts.max_ticks,
    };
    let stop = || shutdown.load(Ordering::Relaxed);
    // The parameter services answer on their own thread for as long as the loop runs.
    let (quit, quit_rx) = futures::channel::oneshot::channel();
    let node = &node;
    let looped = std::thread::scope(|s| {
        std::thread::Builder::new()
            .name("ros-parameters".into())
            .spawn_scoped(s, move || {
                futures::executor::block_on(parameters.serve(node, quit_rx))
            })
            .map_err(|e| RosError::Ros(format!("spawning the parameter services: {e}")))?;
        let looped = run(
            &mut performer,
            &mut inbox,
            &mut [&mut fanout],
            clock,
            options,
            &stop,
        );
        let _ = quit.send(());
        looped.map_err(RosError::from)
    });
    looped?;
    drop(fanout);
    drop(guarded);
    if let Some(r) = recorder {
        match fault.lock().ok().and_then(|f| f.clone()) {
            Some(why) => tracing::error!(
                "recording stopped after {} ticks ({why}); {} lists the files finished before it",
                r.ticks(),
                r.dir().join("metadata.yaml").display()
            ),
            None => tracing::info!(
                "bag of {} ticks written to {}",
                r.ticks(),
                r.dir().display()
            ),
        }
    }
    Ok(())
}

/// The performer driving the robot of `config.robot` through `node`, at the physics rate.
fn robot_performer(
    model: &Arc<Model>,
    config: &Config,
    node: &mut Node,
) -> Result<Performer, RosError> {
    config.robot.validate()?;
    let link = DdsRobotLink::new(node, &config.robot)?;
    let plant = RobotPlant::new(
        model,
        Box::new(link),
        RobotOptions {
            dt: 1.0 / config.sim.physics_hz,
            state_timeout: config.robot.state_timeout,
            max_acceleration: config.robot.max_acceleration,
            forward_joints: config.robot.forward_joints.clone(),
            outputs: robot_link::outputs(&config.robot),
            trajectory_lead: config.robot.trajectory_lead,
        },
    );
    // Policies learned the simulated body's dynamics; on a robot only when asked for.
    let mut perform = config.perform.clone();
    perform.use_policies &= config.robot.use_policies;
    let lexicon = Lexicon::load(
        &perform.signs_dir,
        model,
        config.sim.physics_hz,
        perform.use_policies,
    );
    Ok(Performer::with_plant(
        model,
        Box::new(plant),
        Arc::new(lexicon),
        &config.reward,
        &perform,
    )?)
}

/// Logs which signs play through a policy and which cannot be played (and why).
fn report_lexicon(performer: &Performer) {
    for (sign, entry) in performer.lexicon().entries() {
        match (&entry.clip, &entry.policy) {
            (Err(e), _) | (_, Err(e)) => {
                tracing::error!("sign `{sign}`: requests will be refused: {e}")
            }
            (Ok(_), Ok(Some(_))) => tracing::info!("sign `{sign}`: learned policy"),
            (Ok(_), Ok(None)) => tracing::debug!("sign `{sign}`: retargeting (no policy)"),
        }
    }
}

/// The service `base` under `ns`, of type `pkg/Type`.
fn server<Q, A>(
    node: &mut Node,
    mapping: ServiceMapping,
    ns: &str,
    base: &str,
    ty: &str,
) -> Result<ros2_client::dds::Server<Q, A>, RosError>
where
    Q: ros2_client::Message + Clone + 'static,
    A: ros2_client::Message + Clone + 'static,
{
    let (pkg, name_) = ty.split_once('/').unwrap_or(("", ty));
    let sq = service_qos();
    node.create_server(
        mapping,
        &name(ns, base)?,
        &ServiceTypeName::new(pkg, name_),
        sq.clone(),
        sq,
    )
    .map_err(ros("creating a service"))
}

/// The DDS participant, the node with its parameters, and its services and action.
fn start_node(
    model: &Arc<Model>,
    config: &Config,
    env: &DdsEnv,
    fast: &FastSwitch,
) -> Result<(Node, Servers, params::Parameters), RosError> {
    let mapping = config.node.service_mapping.into();
    let context = Context::from_domain_participant(participant(env).map_err(RosError::Env)?)
        .map_err(ros("creating the DDS context"))?;
    // signbot serves the parameter services itself (see `params`).
    let (options, rules) = params::declare(
        NodeOptions::new()
            .enable_rosout(true)
            .start_parameter_services(false),
        config,
        model,
        fast,
    );
    let mut node = context
        .new_node(
            NodeName::new("/", NODE_NAME).map_err(ros("node name"))?,
            options,
        )
        .map_err(ros("creating the node"))?;
    let parameters = params::Parameters {
        servers: params::ParamServers::create(&mut node, NODE_NAME)?,
        rules,
    };
    let spinner = node.spinner().map_err(ros("starting the spinner"))?;
    std::thread::Builder::new()
        .name("ros-spinner".into())
        .spawn(move || futures::executor::block_on(spinner.spin()))
        .map_err(|e| RosError::Ros(format!("spawning the spinner: {e}")))?;
    let private = format!("/{NODE_NAME}");
    let sq = service_qos();
    let action_qos = ActionServerQosPolicies {
        goal_service: sq.clone(),
        result_service: sq.clone(),
        cancel_service: sq.clone(),
        feedback_publisher: data_qos(1),
        status_publisher: latched_qos(),
    };
    let perform = server(
        &mut node,
        mapping,
        &private,
        "perform_sign",
        "signbot_msgs/PerformSign",
    )?;
    let list = server(
        &mut node,
        mapping,
        &private,
        "list_signs",
        "signbot_msgs/ListSigns",
    )?;
    let stop = server(&mut node, mapping, &private, "stop", "std_srvs/Trigger")?;
    let action = node
        .create_action_server(
            mapping,
            &name(&private, "perform")?,
            &ActionTypeName::new("signbot_msgs", "Perform"),
            action_qos,
        )
        .map_err(ros("creating ~/perform"))?;
    Ok((
        node,
        Servers {
            perform,
            list,
            stop,
            action,
        },
        parameters,
    ))
}
