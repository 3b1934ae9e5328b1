//! The topics signbot publishes and records, in one table: name, type and QoS. The node's
//! publishers and the bag recorder both take their topics from here, so a bag replays onto
//! the node's graph exactly.

/// The QoS a topic is offered with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Qos {
    /// Reliable (else best effort).
    pub reliable: bool,
    /// Transient local (latched), else volatile.
    pub transient_local: bool,
    /// History depth (keep last).
    pub depth: u32,
}

impl Qos {
    /// Reliable, volatile, keep last 10: the ROS default for data topics.
    pub const DEFAULT: Qos = Qos {
        reliable: true,
        transient_local: false,
        depth: 10,
    };
    /// Reliable, transient local, keep last 1: latched topics such as `/robot_description`.
    pub const LATCHED: Qos = Qos {
        reliable: true,
        transient_local: true,
        depth: 1,
    };
}

/// What a topic carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Role {
    /// `/joint_states`: the body's joints.
    JointStates,
    /// `~/commands`: PD targets as `Float64MultiArray`.
    Commands,
    /// `~/joint_trajectory`: the same targets as a one-point trajectory.
    JointTrajectory,
    /// `/diagnostics`.
    Diagnostics,
    /// `~/status`.
    Status,
    /// `/robot_description` (latched).
    RobotDescription,
    /// `/tf` (only when asked for).
    Tf,
}

/// One topic of the table.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Topic {
    /// What it carries.
    pub role: Role,
    /// Full name, e.g. `/signbot/commands`.
    pub name: String,
    /// ROS type, e.g. `std_msgs/msg/Float64MultiArray`.
    pub ros_type: &'static str,
    /// QoS offered.
    pub qos: Qos,
    /// Recorded into bags (every tick).
    pub recorded: bool,
}

impl Topic {
    /// The package and the type's name, as ROS 2 DDS names take them.
    pub fn package_and_name(&self) -> (&'static str, &'static str) {
        let mut parts = self.ros_type.split('/');
        let pkg = parts.next().unwrap_or_default();
        let name = parts.next_back().unwrap_or_default();
        (pkg, name)
    }
}

/// The topics of the node `node` (private topics under `/<node>/`).
pub fn topics(node: &str) -> Vec<Topic> {
    let t = |role, name: String, ros_type, qos, recorded| Topic {
        role,
        name,
        ros_type,
        qos,
        recorded,
    };
    vec![
        t(
            Role::JointStates,
            "/joint_states".into(),
            "sensor_msgs/msg/JointState",
            Qos::DEFAULT,
            true,
        ),
        t(
            Role::Commands,
            format!("/{node}/commands"),
            "std_msgs/msg/Float64MultiArray",
            Qos::DEFAULT,
            true,
        ),
        t(
            Role::JointTrajectory,
            format!("/{node}/joint_trajectory"),
            "trajectory_msgs/msg/JointTrajectory",
            Qos::DEFAULT,
            true,
        ),
        t(
            Role::Diagnostics,
            "/diagnostics".into(),
            "diagnostic_msgs/msg/DiagnosticArray",
            Qos::DEFAULT,
            true,
        ),
        t(
            Role::Status,
            format!("/{node}/status"),
            "signbot_msgs/msg/Status",
            Qos::DEFAULT,
            false,
        ),
        t(
            Role::RobotDescription,
            "/robot_description".into(),
            "std_msgs/msg/String",
            Qos::LATCHED,
            true,
        ),
        t(
            Role::Tf,
            "/tf".into(),
            "tf2_msgs/msg/TFMessage",
            Qos {
                depth: 100,
                ..Qos::DEFAULT
            },
            false,
        ),
    ]
}

/// The topic of `role` for the node `node`.
pub fn topic(node: &str, role: Role) -> Topic {
    topics(node)
        .into_iter()
        .find(|t| t.role == role)
        .expect("every role has a topic")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_role_once_and_every_recorded_type_has_a_definition() {
        let all = topics("signbot");
        for role in [
            Role::JointStates,
            Role::Commands,
            Role::JointTrajectory,
            Role::Diagnostics,
            Role::Status,
            Role::RobotDescription,
            Role::Tf,
        ] {
            assert_eq!(all.iter().filter(|t| t.role == role).count(), 1, "{role:?}");
        }
        for t in all.iter().filter(|t| t.recorded) {
            assert!(super::super::schema(t.ros_type).is_some(), "{}", t.ros_type);
        }
        assert_eq!(topic("n", Role::Commands).name, "/n/commands");
        assert_eq!(
            topic("n", Role::JointStates).package_and_name(),
            ("sensor_msgs", "JointState")
        );
    }
}
