//! Talking to a running node without ROS installed: `signbot call …` and `signbot echo …`.

use super::{data_qos, env::participant, name, ros, service_qos, subscribe, DdsEnv, RosError};
use crate::config::NODE_NAME;
use crate::interfaces::signbot::*;
use crate::interfaces::{DiagnosticArray, JointState};
use futures::FutureExt;
use ros2_client::dds::{Context, Node, ServiceMapping};
use ros2_client::rcl_interfaces::{SetParametersRequest, SetParametersResponse};
use ros2_client::{
    MessageTypeName, NodeName, NodeOptions, Parameter, ParameterValue, ServiceTypeName,
};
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

/// Waits up to `timeout` for `client`'s service to match (`None` if it never does).
/// ros2-client's wait re-checks the match only when a remote endpoint is first declared, so
/// a client created after the server was discovered can wait forever: it is asked again in
/// short slices.
fn wait_for_service<Q, A>(
    client: &ros2_client::Client<Q, A>,
    node: &Node,
    timeout: Duration,
) -> Option<()>
where
    Q: ros2_client::Message + 'static,
    A: ros2_client::Message + 'static,
{
    let end = Instant::now() + timeout;
    loop {
        let slice = end
            .saturating_duration_since(Instant::now())
            .min(Duration::from_millis(250));
        if slice.is_zero() {
            return None;
        }
        if with_timeout(client.wait_for_service(node), slice).is_some() {
            return Some(());
        }
    }
}

fn client_node(opts: &ClientOptions) -> Result<SpunNode, RosError> {
    spinning_node(
        opts.domain_id,
        &format!("signbot_cli_{}", std::process::id()),
    )
}

/// Joins a thread when dropped.
struct Joiner(Option<std::thread::JoinHandle<()>>);

impl Drop for Joiner {
    fn drop(&mut self) {
        if let Some(h) = self.0.take() {
            let _ = h.join();
        }
    }
}

/// A node whose spinner runs on a thread of its own. Dropped in this order: the node (which
/// tells the spinner to stop), the spinner's thread (joined, so the entities it holds go
/// while the participant is still there; else RustDDS logs an error for each), the context.
pub(super) struct SpunNode {
    node: Node,
    _spinner: Joiner,
    _context: Context,
}

impl std::ops::Deref for SpunNode {
    type Target = Node;
    fn deref(&self) -> &Node {
        &self.node
    }
}

impl std::ops::DerefMut for SpunNode {
    fn deref_mut(&mut self) -> &mut Node {
        &mut self.node
    }
}

/// A node named `node_name` on the environment's DDS domain (or `domain_id`), spinning.
pub(super) fn spinning_node(domain_id: Option<u16>, node_name: &str) -> Result<SpunNode, RosError> {
    let node_name = node_name.to_string();
    let mut env = DdsEnv::from_env().map_err(RosError::Env)?;
    if let Some(d) = domain_id {
        env.domain_id = d;
    }
    let context = Context::from_domain_participant(participant(&env).map_err(RosError::Env)?)
        .map_err(ros("creating the DDS context"))?;
    let mut node = context
        .new_node(
            NodeName::new("/", &node_name).map_err(ros("node name"))?,
            NodeOptions::new(),
        )
        .map_err(ros("creating the node"))?;
    let spinner = node.spinner().map_err(ros("starting the spinner"))?;
    let thread = std::thread::spawn(move || {
        if let Err(e) = futures::executor::block_on(spinner.spin()) {
            tracing::error!("ROS 2 spinner of {node_name}: {e:?}");
        }
    });
    Ok(SpunNode {
        node,
        _spinner: Joiner(Some(thread)),
        _context: context,
    })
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
    let mut node = client_node(opts)?;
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
    wait_for_service(&client, &node, opts.discovery_timeout).ok_or_else(|| {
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
    // Dropped after the clients: they leave the participant before it closes.
    node: SpunNode,
    opts: ClientOptions,
}

impl NodeClient {
    /// Connects to the node's `perform_sign` and `stop` services, waiting for both.
    pub fn connect(opts: &ClientOptions, node_name: &str) -> Result<Self, RosError> {
        let mut node = spinning_node(opts.domain_id, node_name)?;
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
                wait_for_service(&perform, &node, opts.discovery_timeout),
            ),
            (
                "stop",
                wait_for_service(&stop, &node, opts.discovery_timeout),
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

    /// Sends `count` requests to perform `signs` at `rate_hz`, without waiting between them,
    /// and collects every answer (waiting up to the client's timeout after the last send).
    pub fn flood(&self, signs: &[String], rate_hz: f64, count: usize) -> Result<Flood, RosError> {
        let period = Duration::from_secs_f64(1.0 / rate_hz);
        let start = Instant::now();
        let mut flood = Flood::default();
        let mut pending = std::collections::BTreeSet::new();
        let take = |flood: &mut Flood, pending: &mut std::collections::BTreeSet<_>| {
            while let Ok(Some((id, r))) = self.perform.receive_response() {
                if !pending.remove(&id) {
                    continue; // not one of ours, or answered twice
                }
                flood.answered += 1;
                if r.success {
                    flood.performed += 1;
                } else if r.message.starts_with("busy") {
                    flood.busy += 1;
                } else {
                    flood.other.push(r.message);
                }
            }
        };
        while flood.sent < count {
            let due = start + period.mul_f64(flood.sent as f64);
            if Instant::now() >= due {
                let id = self
                    .perform
                    .send_request(PerformSignRequest {
                        signs: signs.to_vec(),
                        speed: 1.0,
                    })
                    .map_err(ros("sending the request"))?;
                pending.insert(id);
                flood.sent += 1;
            } else {
                take(&mut flood, &mut pending);
                std::thread::sleep(due.saturating_duration_since(Instant::now()));
            }
        }
        flood.send_s = start.elapsed().as_secs_f64();
        let deadline = Instant::now() + self.opts.timeout;
        while !pending.is_empty() && Instant::now() < deadline {
            take(&mut flood, &mut pending);
            std::thread::sleep(Duration::from_millis(1));
        }
        flood.unanswered = pending.len();
        Ok(flood)
    }

    /// Sets one of the node's parameters (`ros2 param set`), failing with the node's reason
    /// if it refuses.
    pub fn set_parameter(&mut self, name_: &str, value: ParameterValue) -> Result<(), RosError> {
        let qos = service_qos();
        // ros2-client serves parameters with the rmw_fastrtps mapping whatever the node's own.
        let client = self
            .node
            .create_client::<SetParametersRequest, SetParametersResponse>(
                ServiceMapping::Enhanced,
                &name(&format!("/{NODE_NAME}"), "set_parameters")?,
                &ServiceTypeName::new("rcl_interfaces", "SetParameters"),
                qos.clone(),
                qos,
            )
            .map_err(ros("creating the client"))?;
        wait_for_service(&client, &self.node, self.opts.discovery_timeout)
            .ok_or_else(|| RosError::Ros(format!("no /{NODE_NAME}/set_parameters service")))?;
        // The request path can match before the reply path does, and a reply sent to a
        // reader the server has not yet discovered is lost: ask again every 2 s until the
        // timeout (setting a parameter twice to one value is setting it once).
        let deadline = Instant::now() + self.opts.timeout;
        let r = loop {
            let id = client
                .send_request(SetParametersRequest {
                    parameter: vec![Parameter {
                        name: name_.into(),
                        value: value.clone(),
                    }
                    .into()],
                })
                .map_err(ros("sending the request"))?;
            let left = deadline.saturating_duration_since(Instant::now());
            match with_timeout(
                client.async_receive_response(id),
                left.min(Duration::from_secs(2)),
            ) {
                Some(r) => break r.map_err(ros("receiving the answer"))?,
                None if Instant::now() < deadline => continue,
                None => {
                    return Err(RosError::Ros(format!(
                        "no answer within {:?}",
                        self.opts.timeout
                    )))
                }
            }
        };
        match r.results.first() {
            Some(r) if r.successful => Ok(()),
            Some(r) => Err(RosError::Ros(format!("{name_}: {}", r.reason))),
            None => Err(RosError::Ros(format!("{name_}: no result"))),
        }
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

/// What came back from [`NodeClient::flood`].
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Flood {
    /// Requests sent.
    pub sent: usize,
    /// Seconds the sending took.
    pub send_s: f64,
    /// Requests answered.
    pub answered: usize,
    /// Answered with a performance.
    pub performed: usize,
    /// Refused as busy.
    pub busy: usize,
    /// Any other answer (their messages).
    pub other: Vec<String>,
    /// Requests with no answer within the timeout.
    pub unanswered: usize,
}

/// One `/diagnostics` report of the control loop.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct LoopSample {
    /// The tick it reports.
    pub tick: u64,
    /// Measured loop rate over the last second (Hz).
    pub rate_hz: f64,
    /// Late ticks since the node started.
    pub overruns: u64,
    /// Undecodable requests the node has dropped since it started.
    pub dropped_requests: u64,
}

/// Collects the control loop's `/diagnostics` reports for `duration`, and past it (for at
/// most the discovery timeout) until at least two have come, so a short window still spans
/// an interval.
pub fn watch_loop(opts: &ClientOptions, duration: Duration) -> Result<Vec<LoopSample>, RosError> {
    let mut node = spinning_node(opts.domain_id, "signbot_loop_watch")?;
    let sub = subscribe::<DiagnosticArray>(
        &mut node,
        "/diagnostics",
        ("diagnostic_msgs", "DiagnosticArray"),
    )?;
    let start = Instant::now();
    let (end, cap) = (start + duration, start + duration + opts.discovery_timeout);
    let mut out = Vec::new();
    loop {
        let until = if out.len() >= 2 { end } else { cap };
        let left = until.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Ok(out);
        }
        let msg = match with_timeout(sub.async_take(), left) {
            Some(Ok((msg, _))) => msg,
            Some(Err(e)) => return Err(RosError::Ros(format!("reading /diagnostics: {e:?}"))),
            None => continue,
        };
        for s in msg
            .status
            .iter()
            .filter(|s| s.name == "signbot: control loop")
        {
            let value = |k: &str| {
                s.values
                    .iter()
                    .find(|v| v.key == k)
                    .map(|v| v.value.as_str())
            };
            let parsed = (|| {
                Some(LoopSample {
                    tick: value("tick")?.parse().ok()?,
                    rate_hz: value("loop_rate_hz")?.parse().ok()?,
                    overruns: value("tick_overruns")?.parse().ok()?,
                    dropped_requests: value("dropped_requests")?.parse().ok()?,
                })
            })();
            out.push(parsed.ok_or_else(|| {
                RosError::Ros(format!(
                    "a control-loop status without tick, loop_rate_hz, tick_overruns or dropped_requests: {s:?}"
                ))
            })?);
        }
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
    let mut node = client_node(opts)?;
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
