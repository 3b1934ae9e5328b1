//! Talking to a running node without ROS installed: `signbot call …` and `signbot echo …`.

use super::{data_qos, env::participant, name, ros, service_qos, DdsEnv, RosError};
use crate::config::NODE_NAME;
use crate::interfaces::signbot::*;
use crate::interfaces::JointState;
use futures::FutureExt;
use ros2_client::dds::{Context, Node, ServiceMapping};
use ros2_client::{MessageTypeName, NodeName, NodeOptions, ServiceTypeName};
use std::future::Future;
use std::pin::Pin;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::task::{Context as TaskContext, Poll};
use std::time::{Duration, Instant};

/// How to reach the node.
#[derive(Clone, Debug)]
pub struct ClientOptions {
    /// Service mapping the node uses.
    pub mapping: ServiceMapping,
    /// How long to wait for the node to appear.
    pub discovery_timeout: Duration,
    /// How long to wait for an answer.
    pub timeout: Duration,
    /// DDS domain, overriding `ROS_DOMAIN_ID`.
    pub domain_id: Option<u16>,
}

impl Default for ClientOptions {
    fn default() -> Self {
        ClientOptions {
            mapping: ServiceMapping::Enhanced,
            discovery_timeout: Duration::from_secs(15),
            timeout: Duration::from_secs(600),
            domain_id: None,
        }
    }
}

/// A future that is ready at a deadline (a helper thread wakes it).
struct Delay {
    deadline: Instant,
    started: Option<Arc<AtomicBool>>,
}

impl Delay {
    fn new(after: Duration) -> Self {
        Delay {
            deadline: Instant::now() + after,
            started: None,
        }
    }
}

impl Future for Delay {
    type Output = ();
    fn poll(mut self: Pin<&mut Self>, cx: &mut TaskContext<'_>) -> Poll<()> {
        if Instant::now() >= self.deadline {
            return Poll::Ready(());
        }
        if self.started.is_none() {
            let flag = Arc::new(AtomicBool::new(false));
            let (deadline, waker, f) = (self.deadline, cx.waker().clone(), flag.clone());
            std::thread::spawn(move || {
                std::thread::sleep(deadline.saturating_duration_since(Instant::now()));
                f.store(true, Ordering::Release);
                waker.wake();
            });
            self.started = Some(flag);
        }
        Poll::Pending
    }
}

/// Runs `fut` on this thread until it finishes or `after` passes (`None`).
pub fn with_timeout<T>(fut: impl Future<Output = T>, after: Duration) -> Option<T> {
    futures::executor::block_on(async {
        futures::select! {
            v = Box::pin(fut).fuse() => Some(v),
            _ = Delay::new(after).fuse() => None,
        }
    })
}

fn client_node(opts: &ClientOptions) -> Result<(Context, Node), RosError> {
    spinning_node(
        opts.domain_id,
        &format!("signbot_cli_{}", std::process::id()),
    )
}

/// A node named `node_name` on the environment's DDS domain (or `domain_id`), its spinner
/// on a thread of its own. The context must outlive the node.
pub(super) fn spinning_node(
    domain_id: Option<u16>,
    node_name: &str,
) -> Result<(Context, Node), RosError> {
    let mut env = DdsEnv::from_env().map_err(RosError::Env)?;
    if let Some(d) = domain_id {
        env.domain_id = d;
    }
    let context = Context::from_domain_participant(participant(&env).map_err(RosError::Env)?)
        .map_err(ros("creating the DDS context"))?;
    let mut node = context
        .new_node(
            NodeName::new("/", node_name).map_err(ros("node name"))?,
            NodeOptions::new(),
        )
        .map_err(ros("creating the node"))?;
    let spinner = node.spinner().map_err(ros("starting the spinner"))?;
    std::thread::spawn(move || futures::executor::block_on(spinner.spin()));
    Ok((context, node))
}

fn call<Req, Resp>(
    opts: &ClientOptions,
    service: &str,
    ty: &str,
    req: Req,
) -> Result<Resp, RosError>
where
    Req: ros2_client::Message + Clone + 'static,
    Resp: ros2_client::Message + 'static,
{
    let (_ctx, mut node) = client_node(opts)?;
    let qos = service_qos();
    let client = node
        .create_client::<Req, Resp>(
            opts.mapping,
            &name(&format!("/{NODE_NAME}"), service)?,
            &ServiceTypeName::new("signbot_msgs", ty),
            qos.clone(),
            qos,
        )
        .map_err(ros("creating the client"))?;
    with_timeout(client.wait_for_service(&node), opts.discovery_timeout).ok_or_else(|| {
        RosError::Ros(format!(
            "no node serves /{NODE_NAME}/{service} (waited {:?}): is `signbot serve` running in this network and ROS_DOMAIN_ID?",
            opts.discovery_timeout
        ))
    })?;
    let id = client
        .send_request(req)
        .map_err(ros("sending the request"))?;
    with_timeout(client.async_receive_response(id), opts.timeout)
        .ok_or_else(|| {
            RosError::Ros(format!(
                "no answer from /{NODE_NAME}/{service} within {:?}",
                opts.timeout
            ))
        })?
        .map_err(ros("receiving the answer"))
}

/// One connection to the node's services, kept for many calls (a soak, a load test): one
/// participant and one discovery instead of one per call.
pub struct NodeClient {
    perform: ros2_client::Client<PerformSignRequest, PerformSignResponse>,
    stop: ros2_client::Client<TriggerRequest, TriggerResponse>,
    node: Node,
    opts: ClientOptions,
    // Dropped last: the clients and the node leave the participant before it closes.
    _context: Context,
}

impl NodeClient {
    /// Connects to the node's `perform_sign` and `stop` services, waiting for both.
    pub fn connect(opts: &ClientOptions, node_name: &str) -> Result<Self, RosError> {
        let (context, mut node) = spinning_node(opts.domain_id, node_name)?;
        let qos = service_qos();
        let private = format!("/{NODE_NAME}");
        let perform = node
            .create_client::<PerformSignRequest, PerformSignResponse>(
                opts.mapping,
                &name(&private, "perform_sign")?,
                &ServiceTypeName::new("signbot_msgs", "PerformSign"),
                qos.clone(),
                qos.clone(),
            )
            .map_err(ros("creating the client"))?;
        let stop = node
            .create_client::<TriggerRequest, TriggerResponse>(
                opts.mapping,
                &name(&private, "stop")?,
                &ServiceTypeName::new("std_srvs", "Trigger"),
                qos.clone(),
                qos,
            )
            .map_err(ros("creating the client"))?;
        for (what, ready) in [
            (
                "perform_sign",
                with_timeout(perform.wait_for_service(&node), opts.discovery_timeout),
            ),
            (
                "stop",
                with_timeout(stop.wait_for_service(&node), opts.discovery_timeout),
            ),
        ] {
            ready.ok_or_else(|| {
                RosError::Ros(format!(
                    "no node serves /{NODE_NAME}/{what} (waited {:?})",
                    opts.discovery_timeout
                ))
            })?;
        }
        Ok(NodeClient {
            _context: context,
            node,
            perform,
            stop,
            opts: opts.clone(),
        })
    }

    /// Performs `signs` at `speed` and waits for the answer.
    pub fn perform(&self, signs: &[String], speed: f64) -> Result<PerformSignResponse, RosError> {
        let id = self
            .perform
            .send_request(PerformSignRequest {
                signs: signs.to_vec(),
                speed,
            })
            .map_err(ros("sending the request"))?;
        self.answer(self.perform.async_receive_response(id))
    }

    /// Calls `~/stop`.
    pub fn stop(&self) -> Result<TriggerResponse, RosError> {
        let id = self
            .stop
            .send_request(TriggerRequest::default())
            .map_err(ros("sending the request"))?;
        self.answer(self.stop.async_receive_response(id))
    }

    fn answer<T, E: std::fmt::Debug>(
        &self,
        fut: impl Future<Output = Result<T, E>>,
    ) -> Result<T, RosError> {
        let _ = &self.node;
        with_timeout(fut, self.opts.timeout)
            .ok_or_else(|| RosError::Ros(format!("no answer within {:?}", self.opts.timeout)))?
            .map_err(ros("receiving the answer"))
    }
}

/// Asks the node to perform `signs` and waits for the answer.
pub fn call_perform(
    opts: &ClientOptions,
    signs: &[String],
    speed: f64,
) -> Result<PerformSignResponse, RosError> {
    call(
        opts,
        "perform_sign",
        "PerformSign",
        PerformSignRequest {
            signs: signs.to_vec(),
            speed,
        },
    )
}

/// Asks the node which signs it knows.
pub fn call_list(opts: &ClientOptions) -> Result<ListSignsResponse, RosError> {
    call(opts, "list_signs", "ListSigns", ListSignsRequest::default())
}

/// Prints `/joint_states` messages as they arrive: calls `each` for up to `count` of them.
pub fn echo_joint_states(
    opts: &ClientOptions,
    count: usize,
    mut each: impl FnMut(&JointState),
) -> Result<(), RosError> {
    let (_ctx, mut node) = client_node(opts)?;
    let topic = node
        .create_topic(
            &name("/", "joint_states")?,
            MessageTypeName::new("sensor_msgs", "JointState"),
            &data_qos(10),
        )
        .map_err(ros("creating the topic"))?;
    let sub = node
        .create_subscription::<JointState>(&topic, None)
        .map_err(ros("subscribing"))?;
    let mut deadline = Instant::now() + opts.discovery_timeout;
    let mut seen = 0;
    while seen < count {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(RosError::Ros(format!(
                "received {seen} of {count} /joint_states messages before the timeout"
            )));
        }
        match with_timeout(sub.async_take(), left) {
            Some(Ok((msg, _))) => {
                each(&msg);
                seen += 1;
                deadline = Instant::now() + opts.discovery_timeout;
            }
            Some(Err(e)) => return Err(RosError::Ros(format!("reading /joint_states: {e:?}"))),
            None => {}
        }
    }
    Ok(())
}
