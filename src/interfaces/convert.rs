//! A control tick as the messages signbot publishes and records.

use super::*;
use crate::model::Model;
use crate::perform::{Phase, TickRecord};

/// Loop statistics measured by whoever runs the loop (the node's pacing, or nothing offline).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoopStats {
    /// Measured control rate (Hz); the nominal rate offline.
    pub rate_hz: f64,
    /// Ticks that finished later than their deadline, so far.
    pub overruns: u64,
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
    /// For `model`, ticking every `dt` seconds.
    pub fn new(model: &Model, dt: f64) -> Self {
        TickMessages {
            names: model.dof_names(),
            frame_id: String::new(),
            hardware_id: format!("{} (simulated)", model.name),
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
