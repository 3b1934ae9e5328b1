//! The robot plant's link over ROS 2: the robot's `sensor_msgs/JointState` in, commands out on
//! ros2_control's standard controller topics (see [`crate::config::RobotConfig`]).

use super::{publisher, subscribe, RosError};
use crate::config::{CommandOutput, RobotConfig};
use crate::interfaces::{
    Float64MultiArray, Header, JointState, JointTrajectory, JointTrajectoryPoint,
    MultiArrayDimension, MultiArrayLayout, Time,
};
use crate::perform::{JointReading, Outputs, RobotLink};
use ros2_client::dds::{Node, Publisher, Subscription};

/// Joint states and commands on the robot's topics.
pub struct DdsRobotLink {
    states: Subscription<JointState>,
    forward: Option<Publisher<Float64MultiArray>>,
    trajectory: Option<Publisher<JointTrajectory>>,
    config: RobotConfig,
}

/// Which outputs a config asks for.
pub fn outputs(config: &RobotConfig) -> Outputs {
    Outputs {
        forward: matches!(config.command, CommandOutput::Forward | CommandOutput::Both),
        trajectory: matches!(
            config.command,
            CommandOutput::Trajectory | CommandOutput::Both
        ),
    }
}

impl DdsRobotLink {
    /// Subscribes to the robot's joint states and creates the command publishers `config`
    /// asks for, on `node`.
    pub fn new(node: &mut Node, config: &RobotConfig) -> Result<Self, RosError> {
        let out = outputs(config);
        Ok(DdsRobotLink {
            states: subscribe(
                node,
                &config.joint_states_topic,
                ("sensor_msgs", "JointState"),
            )?,
            forward: if out.forward {
                Some(publisher(
                    node,
                    &config.forward_topic,
                    ("std_msgs", "Float64MultiArray"),
                )?)
            } else {
                None
            },
            trajectory: if out.trajectory {
                Some(publisher(
                    node,
                    &config.trajectory_topic,
                    ("trajectory_msgs", "JointTrajectory"),
                )?)
            } else {
                None
            },
            config: config.clone(),
        })
    }
}

impl RobotLink for DdsRobotLink {
    fn receive(&mut self) -> Result<Vec<JointReading>, String> {
        let mut out = Vec::new();
        loop {
            match self.states.take() {
                Ok(Some((m, _))) => out.push(JointReading {
                    stamp_ns: m.header.stamp.sec.max(0) as u64 * 1_000_000_000
                        + m.header.stamp.nanosec as u64,
                    name: m.name,
                    position: m.position,
                    velocity: m.velocity,
                    effort: m.effort,
                }),
                Ok(None) => return Ok(out),
                // A sample that does not decode is dropped, as rclcpp would.
                Err(e) => {
                    tracing::warn!("{}: {e:?}", self.config.joint_states_topic);
                    return Ok(out);
                }
            }
        }
    }

    fn send_forward(&mut self, positions: &[f64]) -> Result<(), String> {
        let Some(p) = &self.forward else {
            return Ok(());
        };
        let n = positions.len() as u32;
        let msg = Float64MultiArray {
            layout: MultiArrayLayout {
                dim: vec![MultiArrayDimension {
                    label: "joints".into(),
                    size: n,
                    stride: n,
                }],
                data_offset: 0,
            },
            data: positions.to_vec(),
        };
        // A full queue drops this period's command; the next one follows.
        let _ = p.publish(msg);
        Ok(())
    }

    fn send_trajectory(
        &mut self,
        names: &[String],
        positions: &[f64],
        velocities: &[f64],
        lead_s: f64,
    ) -> Result<(), String> {
        let Some(p) = &self.trajectory else {
            return Ok(());
        };
        let msg = JointTrajectory {
            // Stamp zero: "start now" to a joint_trajectory_controller.
            header: Header {
                stamp: Time::from_nanos(0),
                frame_id: String::new(),
            },
            joint_names: names.to_vec(),
            points: vec![JointTrajectoryPoint {
                positions: positions.to_vec(),
                velocities: velocities.to_vec(),
                accelerations: vec![],
                effort: vec![],
                time_from_start: Time::from_nanos((lead_s * 1e9).round() as u64),
            }],
        };
        let _ = p.publish(msg);
        Ok(())
    }

    fn describe(&self) -> String {
        let mut to = Vec::new();
        if self.forward.is_some() {
            to.push(self.config.forward_topic.as_str());
        }
        if self.trajectory.is_some() {
            to.push(self.config.trajectory_topic.as_str());
        }
        format!(
            "robot: states {}, commands {}",
            self.config.joint_states_topic,
            to.join(" and ")
        )
    }
}
