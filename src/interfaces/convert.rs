//! A control tick as the messages signbot publishes and records, built once per tick and
//! handed to every message sink (the node's publishers, the bag recorder).

use super::*;
use crate::model::Model;
pub use crate::perform::run::LoopStats;
use crate::perform::run::{PartError, TickSink};
use crate::perform::{Phase, TickRecord};

/// Something that takes a tick's messages: publishers, a recorder.
pub trait MessageSink {
    /// The messages of `record`, stamped `stamp_ns`.
    fn on_messages(
        &mut self,
        record: &TickRecord,
        messages: &Messages,
        stamp_ns: u64,
    ) -> Result<(), PartError>;
    /// The loop has ended.
    fn finish(&mut self) -> Result<(), PartError> {
        Ok(())
    }
}

/// A tick sink that builds each tick's messages once and hands them to every message sink.
pub struct Fanout<'a> {
    messages: TickMessages,
    sinks: Vec<&'a mut dyn MessageSink>,
}

impl<'a> Fanout<'a> {
    /// Messages built by `messages`, for `sinks`.
    pub fn new(messages: TickMessages, sinks: Vec<&'a mut dyn MessageSink>) -> Self {
        Fanout { messages, sinks }
    }
}

impl TickSink for Fanout<'_> {
    fn on_tick(
        &mut self,
        record: &TickRecord,
        stamp_ns: u64,
        stats: &LoopStats,
    ) -> Result<(), PartError> {
        if self.sinks.is_empty() {
            return Ok(());
        }
        let m = self.messages.build(record, stamp_ns, stats);
        for s in self.sinks.iter_mut() {
            s.on_messages(record, &m, stamp_ns)?;
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), PartError> {
        let mut result = Ok(());
        for s in self.sinks.iter_mut() {
            if let Err(e) = s.finish() {
                result = result.and(Err(e));
            }
        }
        result
    }
}

/// Builds the messages of each tick for one model.
#[derive(Clone, Debug)]
pub struct TickMessages {
    names: Vec<String>,
    /// Frame of the joint states (empty: none, as robot_state_publisher expects).
    pub frame_id: String,
    hardware_id: String,
    dt: f64,
}

/// The messages of one tick.
#[derive(Clone, Debug)]
pub struct Messages {
    /// `/joint_states`.
    pub joint_state: JointState,
    /// `~/commands`: PD position targets in the declared joint order.
    pub commands: Float64MultiArray,
    /// `~/joint_trajectory`: the same targets as a one-point trajectory due one tick ahead.
    pub trajectory: JointTrajectory,
    /// `/diagnostics`.
    pub diagnostics: DiagnosticArray,
}

impl TickMessages {
    /// For `model` driven as `hardware_id` (see [`crate::perform::Plant::hardware_id`]),
    /// ticking every `dt` seconds.
    pub fn new(model: &Model, hardware_id: &str, dt: f64) -> Self {
        TickMessages {
            names: model.dof_names(),
            frame_id: String::new(),
            hardware_id: hardware_id.to_owned(),
            dt,
        }
    }

    /// Joint names in the order of every array published.
    pub fn joint_names(&self) -> &[String] {
        &self.names
    }

    /// The messages of `record`, stamped `stamp_ns` (nanoseconds since the epoch).
    pub fn build(&self, record: &TickRecord, stamp_ns: u64, stats: &LoopStats) -> Messages {
        let header = Header {
            stamp: Time::from_nanos(stamp_ns),
            frame_id: self.frame_id.clone(),
        };
        let n = self.names.len() as u32;
        let kv = |k: &str, v: String| KeyValue {
            key: k.into(),
            value: v,
        };
        let (level, message) = match (&record.fault, &record.phase) {
            (Some(f), _) => (DiagnosticStatus::ERROR, f.clone()),
            (None, Phase::Fault) => (DiagnosticStatus::ERROR, "holding after a fault".into()),
            _ if record.saturated > 0 => (
                DiagnosticStatus::WARN,
                format!("{} joint command(s) limited", record.saturated),
            ),
            _ => (DiagnosticStatus::OK, "ok".into()),
        };
        let phase = format!("{:?}", record.phase).to_lowercase();
        let sign = record
            .sign
            .as_ref()
            .map(|s| s.1.clone())
            .unwrap_or_default();
        Messages {
            joint_state: JointState {
                header: header.clone(),
                name: self.names.clone(),
                position: record.position.clone(),
                velocity: record.velocity.clone(),
                effort: record.effort.clone(),
            },
            commands: Float64MultiArray {
                layout: MultiArrayLayout {
                    dim: vec![MultiArrayDimension {
                        label: "joints".into(),
                        size: n,
                        stride: n,
                    }],
                    data_offset: 0,
                },
                data: record.command.clone(),
            },
            trajectory: JointTrajectory {
                header: header.clone(),
                joint_names: self.names.clone(),
                points: vec![JointTrajectoryPoint {
                    positions: record.command.clone(),
                    velocities: record.command_velocity.clone(),
                    accelerations: vec![],
                    effort: vec![],
                    time_from_start: Time::from_nanos((self.dt * 1e9).round() as u64),
                }],
            },
            diagnostics: DiagnosticArray {
                header,
                status: vec![DiagnosticStatus {
                    level,
                    name: "signbot: control loop".into(),
                    message,
                    hardware_id: self.hardware_id.clone(),
                    values: vec![
                        kv("tick", record.tick.to_string()),
                        kv("loop_rate_hz", format!("{:.2}", stats.rate_hz)),
                        kv("tick_overruns", stats.overruns.to_string()),
                        kv("dropped_requests", stats.dropped_requests.to_string()),
                        kv(
                            "inference_latency_ms",
                            format!("{:.3}", record.inference_latency * 1e3),
                        ),
                        kv("saturated_joints", record.saturated.to_string()),
                        kv(
                            "tracking_error_rad",
                            format!("{:.5}", record.tracking_error),
                        ),
                        kv("phase", phase),
                        kv("sign", sign),
                        kv("progress", format!("{:.3}", record.progress)),
                    ],
                }],
            },
        }
    }
}
