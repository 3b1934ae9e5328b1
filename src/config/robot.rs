//! Settings of a real robot under the loop (`signbot serve --plant ros`): ros2_control's
//! standard topics and the safety limits the node adds.

use super::{require, Invalid};
use serde::{Deserialize, Serialize};

/// Which controller topics get commands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CommandOutput {
    /// `std_msgs/Float64MultiArray` to a forward position controller.
    Forward,
    /// `trajectory_msgs/JointTrajectory` to a joint trajectory controller.
    Trajectory,
    /// Both.
    Both,
}

crate::choice::choice!(CommandOutput, "command output", {
    CommandOutput::Forward => "forward",
    CommandOutput::Trajectory => "trajectory",
    CommandOutput::Both => "both",
});

/// Robot settings (section `robot` of the parameters file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    /// The robot's `sensor_msgs/JointState` (its joint_state_broadcaster).
    pub joint_states_topic: String,
    /// Which controller topics get commands.
    pub command: CommandOutput,
    /// The forward position controller's commands topic.
    pub forward_topic: String,
    /// The joint trajectory controller's trajectory topic.
    pub trajectory_topic: String,
    /// The forward controller's joint order; empty: the body's joints in URDF order.
    pub forward_joints: Vec<String>,
    /// Joint states older than this (s) stop a request and hold the last command.
    pub state_timeout: f64,
    /// Largest change of commanded joint velocity (rad/s²).
    pub max_acceleration: f64,
    /// `time_from_start` of each trajectory's one point (s).
    pub trajectory_lead: f64,
    /// Play signs that have a policy through it on the robot too. Off by default: a policy
    /// learns corrections for the simulated body's dynamics, which a robot's own position
    /// controllers do not share (see README, "A robot under the loop").
    pub use_policies: bool,
}

impl Default for RobotConfig {
    fn default() -> Self {
        RobotConfig {
            joint_states_topic: "/joint_states".into(),
            command: CommandOutput::Forward,
            forward_topic: "/forward_position_controller/commands".into(),
            trajectory_topic: "/joint_trajectory_controller/joint_trajectory".into(),
            forward_joints: Vec::new(),
            state_timeout: 0.1,
            max_acceleration: 500.0,
            trajectory_lead: 0.05,
            use_policies: false,
        }
    }
}

impl RobotConfig {
    /// Checks the values; the error names the field.
    pub fn validate(&self) -> Result<(), Invalid> {
        for (name, topic) in [
            ("joint_states_topic", &self.joint_states_topic),
            ("forward_topic", &self.forward_topic),
            ("trajectory_topic", &self.trajectory_topic),
        ] {
            require(
                topic.starts_with('/') && topic.len() > 1 && !topic.ends_with('/'),
                &format!("robot.{name}"),
                || format!("must be a full topic name such as /joint_states, got `{topic}`"),
            )?;
        }
        for (name, v, max) in [
            ("state_timeout", self.state_timeout, 10.0),
            ("max_acceleration", self.max_acceleration, 1e5),
            ("trajectory_lead", self.trajectory_lead, 10.0),
        ] {
            require(
                v.is_finite() && v > 0.0 && v <= max,
                &format!("robot.{name}"),
                || format!("must be in (0, {max}], got {v}"),
            )?;
        }
        Ok(())
    }
}
