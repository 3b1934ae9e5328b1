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
}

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
        let every = |hz: f64| ((1.0 / (hz * dt)).round() as u64).max(1);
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
        })
    }
}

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
            let _ = self.diagnostics.publish(m.diagnostics.clone());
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
