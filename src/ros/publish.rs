//! The node's publishers: the topics of [`crate::interfaces::topics`], each at its rate, fed
//! the tick's messages like any other message sink.

use super::{ros, topic_name, RosError};
use crate::config::NodeConfig;
use crate::interfaces::convert::{MessageSink, Messages};
use crate::interfaces::signbot::Status;
use crate::interfaces::topics::{topic, Qos, Role};
use crate::interfaces::*;
use crate::model::Model;
use crate::perform::run::PartError;
use crate::perform::{Phase, TickRecord};
use ros2_client::dds::{Node, Publisher};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{MessageTypeName, QosProfile};
use std::sync::Arc;

/// The ros2-client QoS for a topic's: never blocking the control loop on a full queue.
pub(super) fn profile(q: Qos) -> QosProfile {
    let when_full = if q.transient_local {
        WhenFull::DEFAULT
    } else {
        WhenFull::Fail
    };
    let base = QosProfile::publisher_default();
    let base = if q.reliable {
        base.reliability_reliable(when_full)
    } else {
        base.reliability_best_effort()
    };
    base.durability(if q.transient_local {
        Durability::TransientLocal
    } else {
        Durability::Volatile
    })
    .history(History::KeepLast {
        depth: q.depth as usize,
    })
}

fn publisher<M: serde::Serialize>(
    node: &mut Node,
    node_name: &str,
    role: Role,
) -> Result<Publisher<M>, RosError> {
    let t = topic(node_name, role);
    let (pkg, ty) = t.package_and_name();
    let dds_topic = node
        .create_topic(
            &topic_name(&t.name)?,
            MessageTypeName::new(pkg, ty),
            &profile(t.qos),
        )
        .map_err(ros("creating a topic"))?;
    node.create_publisher(&dds_topic, None)
        .map_err(ros("creating a publisher"))
}

/// Every topic the node publishes, and how often.
pub struct Publishers {
    joint_states: Option<Publisher<JointState>>,
    commands: Publisher<Float64MultiArray>,
    trajectory: Publisher<JointTrajectory>,
    diagnostics: Publisher<DiagnosticArray>,
    status: Publisher<Status>,
    tf: Option<Publisher<TFMessage>>,
    /// Kept alive so late joiners get the latched description.
    _description: Publisher<StringMsg>,
    model: Arc<Model>,
    every: [u64; 3],
    last_fault: String,
    /// Set when the recorder has failed: reported as an error status in `/diagnostics`.
    recorder_fault: Option<RecorderFault>,
}

/// Why the recorder stopped, shared between the recorder's guard and the publishers.
pub type RecorderFault = Arc<std::sync::Mutex<Option<String>>>;

impl Publishers {
    /// Creates the publishers of `node_name` on `node` and publishes the latched robot
    /// description; the rates are `config`'s, at `dt` seconds per tick. `/joint_states` only
    /// with `joint_states` (a real robot publishes its own).
    pub fn create(
        node: &mut Node,
        node_name: &str,
        model: &Arc<Model>,
        config: &NodeConfig,
        dt: f64,
        joint_states: bool,
    ) -> Result<Self, RosError> {
        let every = |hz: f64| NodeConfig::ticks_per_message(hz, dt);
        let description: Publisher<StringMsg> = publisher(node, node_name, Role::RobotDescription)?;
        description
            .publish(StringMsg {
                data: model.urdf().to_string(),
            })
            .map_err(ros("publishing /robot_description"))?;
        Ok(Publishers {
            joint_states: if joint_states {
                Some(publisher(node, node_name, Role::JointStates)?)
            } else {
                None
            },
            commands: publisher(node, node_name, Role::Commands)?,
            trajectory: publisher(node, node_name, Role::JointTrajectory)?,
            diagnostics: publisher(node, node_name, Role::Diagnostics)?,
            status: publisher(node, node_name, Role::Status)?,
            tf: if config.publish_tf {
                Some(publisher(node, node_name, Role::Tf)?)
            } else {
                None
            },
            _description: description,
            model: Arc::clone(model),
            every: [
                every(config.joint_state_rate),
                every(config.diagnostics_rate),
                every(config.status_rate),
            ],
            last_fault: String::new(),
            recorder_fault: None,
        })
    }
}

impl Publishers {
    /// Reports `fault` (once set) in `/diagnostics` as the recorder's error status.
    pub fn report_recorder(&mut self, fault: RecorderFault) {
        self.recorder_fault = Some(fault);
    }
}

/// The recorder in a node: a failure (a full disk) stops the recording, not the node. It is
/// logged and reported in `/diagnostics`; the files finished before it stay listed in the
/// bag's metadata.
pub struct GuardedRecorder<'a> {
    /// The recorder, on its own thread.
    pub inner: &'a mut crate::record::RecorderThread,
    /// Set on the first failure.
    pub fault: RecorderFault,
}

impl MessageSink for GuardedRecorder<'_> {
    fn on_messages(
        &mut self,
        record: &TickRecord,
        m: &Messages,
        stamp_ns: u64,
    ) -> Result<(), PartError> {
        let mut fault = self
            .fault
            .lock()
            .map_err(|_| PartError::new("recorder", Poisoned))?;
        if fault.is_some() {
            return Ok(());
        }
        if let Err(e) = self.inner.on_messages(record, m, stamp_ns) {
            tracing::error!("{e}; recording stopped, the node goes on");
            *fault = Some(e.to_string());
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), PartError> {
        let failed = self.fault.lock().map(|f| f.is_some()).unwrap_or(true);
        match self.inner.finish() {
            Err(e) if failed => {
                tracing::warn!("closing the failed recording: {e}");
                Ok(())
            }
            other => other,
        }
    }
}

/// A lock held by a thread that panicked.
#[derive(Debug, thiserror::Error)]
#[error("the recorder's state lock was poisoned")]
struct Poisoned;

impl MessageSink for Publishers {
    fn on_messages(
        &mut self,
        record: &TickRecord,
        m: &Messages,
        stamp_ns: u64,
    ) -> Result<(), PartError> {
        // A subscriber that falls behind loses messages; the control loop never waits.
        let tick = record.tick;
        if let Some(f) = &record.fault {
            self.last_fault = f.clone();
        }
        if tick.is_multiple_of(self.every[0]) {
            if let Some(p) = &self.joint_states {
                let _ = p.publish(m.joint_state.clone());
            }
            if let Some(tf) = &self.tf {
                let _ = tf.publish(transforms(&self.model, record, stamp_ns));
            }
        }
        let _ = self.commands.publish(m.commands.clone());
        let _ = self.trajectory.publish(m.trajectory.clone());
        if tick.is_multiple_of(self.every[1]) {
            let mut d = m.diagnostics.clone();
            let fault = self
                .recorder_fault
                .as_ref()
                .and_then(|f| f.lock().ok()?.clone());
            if let Some(why) = fault {
                d.status.push(DiagnosticStatus {
                    level: 2,
                    name: "signbot: recorder".into(),
                    message: format!("recording stopped: {why}"),
                    hardware_id: d
                        .status
                        .first()
                        .map(|s| s.hardware_id.clone())
                        .unwrap_or_default(),
                    values: Vec::new(),
                });
            }
            let _ = self.diagnostics.publish(d);
        }
        if tick.is_multiple_of(self.every[2]) {
            let _ = self.status.publish(status(record, &self.last_fault));
        }
        Ok(())
    }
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

fn transforms(model: &Model, r: &TickRecord, stamp_ns: u64) -> TFMessage {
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
