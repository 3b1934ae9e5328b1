//! A stand-in for a robot under ros2_control, as `mock_components/GenericSystem` is: it takes
//! commands on ros2_controllers' standard topics and publishes the robot's `/joint_states`,
//! each joint following its command (at once, or with a first-order lag). A fault mode stops
//! the joint states, as a dead hardware interface would, for testing the node's watchdog.

use super::client::spinning_node;
use super::{publisher, subscribe, RosError};
use crate::interfaces::{Float64MultiArray, Header, JointState, JointTrajectory, Time};
use crate::model::Model;
use crate::perform::clock::{tick_ns, Clock};
use ros2_client::dds::{Publisher, Subscription};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};

/// How the mock robot behaves.
#[derive(Clone, Debug)]
pub struct MockOptions {
    /// State publishing and integration rate (Hz).
    pub rate_hz: f64,
    /// Time constant of each joint's first-order lag toward its command (s); 0 follows at once.
    pub lag_s: f64,
    /// Stop publishing joint states after this long (s): the fault mode.
    pub fault_after_s: Option<f64>,
    /// Stop after this many ticks (tests and demos); runs until shut down otherwise.
    pub ticks: Option<u64>,
    /// `std_msgs/Float64MultiArray` positions in the robot's joint order.
    pub commands_topic: String,
    /// `trajectory_msgs/JointTrajectory` with named joints.
    pub trajectory_topic: String,
    /// Where the joint states go.
    pub states_topic: String,
    /// DDS domain, overriding `ROS_DOMAIN_ID`.
    pub domain_id: Option<u16>,
}

impl Default for MockOptions {
    fn default() -> Self {
        MockOptions {
            rate_hz: 240.0,
            lag_s: 0.0,
            fault_after_s: None,
            ticks: None,
            commands_topic: "/forward_position_controller/commands".into(),
            trajectory_topic: "/joint_trajectory_controller/joint_trajectory".into(),
            states_topic: "/joint_states".into(),
            domain_id: None,
        }
    }
}

/// The simulated joints: what the robot reports and what it was told.
#[derive(Clone, Debug)]
pub struct MockJoints {
    names: Vec<String>,
    index: HashMap<String, usize>,
    limits: Vec<(f64, f64)>,
    position: Vec<f64>,
    velocity: Vec<f64>,
    target: Vec<f64>,
}

impl MockJoints {
    /// The body's revolute joints at the zero pose (within limits), commanded to stay.
    pub fn new(model: &Model) -> Self {
        let names = model.dof_names();
        let index = names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), i))
            .collect();
        let position = model.zero_pose();
        MockJoints {
            index,
            limits: model.dofs().iter().map(|d| (d.lower, d.upper)).collect(),
            velocity: vec![0.0; names.len()],
            target: position.clone(),
            position,
            names,
        }
    }

    /// A forward command: one position per joint in the robot's order.
    pub fn command_positions(&mut self, positions: &[f64]) -> Result<(), String> {
        if positions.len() != self.names.len() {
            return Err(format!(
                "{} positions for {} joints",
                positions.len(),
                self.names.len()
            ));
        }
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            return Err(format!(
                "position of `{}` is {}",
                self.names[i], positions[i]
            ));
        }
        for (i, p) in positions.iter().enumerate() {
            self.target[i] = p.clamp(self.limits[i].0, self.limits[i].1);
        }
        Ok(())
    }

    /// A trajectory: its last point's positions for the joints it names (a mock robot has no
    /// interpolator; the lag smooths the jump). Unknown joints refuse the whole message.
    pub fn command_trajectory(&mut self, t: &JointTrajectory) -> Result<(), String> {
        let Some(point) = t.points.last() else {
            return Err("a trajectory without points".into());
        };
        if point.positions.len() != t.joint_names.len() {
            return Err(format!(
                "{} positions for {} joint names",
                point.positions.len(),
                t.joint_names.len()
            ));
        }
        let mut set = Vec::with_capacity(t.joint_names.len());
        for (n, p) in t.joint_names.iter().zip(&point.positions) {
            let i = *self.index.get(n).ok_or_else(|| format!("no joint `{n}`"))?;
            if !p.is_finite() {
                return Err(format!("position of `{n}` is {p}"));
            }
            set.push((i, *p));
        }
        for (i, p) in set {
            self.target[i] = p.clamp(self.limits[i].0, self.limits[i].1);
        }
        Ok(())
    }

    /// Advances `dt` seconds: each joint moves toward its command with time constant `lag`.
    pub fn step(&mut self, dt: f64, lag: f64) {
        let alpha = crate::sim::lag_share(dt, lag);
        for i in 0..self.names.len() {
            let next = self.position[i] + alpha * (self.target[i] - self.position[i]);
            self.velocity[i] = (next - self.position[i]) / dt;
            self.position[i] = next;
        }
    }

    /// The joint state stamped `stamp_ns` (Unix nanoseconds).
    pub fn joint_state(&self, stamp_ns: u64) -> JointState {
        JointState {
            header: Header {
                stamp: Time::from_nanos(stamp_ns),
                frame_id: String::new(),
            },
            name: self.names.clone(),
            position: self.position.clone(),
            velocity: self.velocity.clone(),
            effort: Vec::new(),
        }
    }

    /// Current positions (rad).
    pub fn positions(&self) -> &[f64] {
        &self.position
    }
}

/// What a mock robot run did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MockStats {
    /// Ticks run.
    pub ticks: u64,
    /// Joint states published.
    pub published: u64,
    /// Commands taken (both topics).
    pub commands: u64,
    /// Commands refused (wrong length, unknown joint, not a number).
    pub refused: u64,
    /// Joint states that could not go out (a reliable reader that stopped acknowledging,
    /// such as a node killed mid-run, until its participant's lease ends).
    pub dropped: u64,
}

/// Applies every message waiting on `sub`, counting those taken and refused.
fn drain<M: 'static + serde::de::DeserializeOwned>(
    sub: &Subscription<M>,
    topic: &str,
    stats: &mut MockStats,
    mut apply: impl FnMut(M) -> Result<(), String>,
) {
    while let Ok(Some((m, _))) = sub.take() {
        match apply(m) {
            Ok(()) => stats.commands += 1,
            Err(e) => {
                stats.refused += 1;
                tracing::warn!("{topic}: refused: {e}");
            }
        }
    }
}

/// Runs the mock robot of `model` until `shutdown` is set or `opts.ticks` have run, paced by
/// `clock` at `opts.rate_hz`.
pub fn run_mock_robot(
    model: &Model,
    opts: &MockOptions,
    clock: &mut dyn Clock,
    shutdown: &AtomicBool,
) -> Result<MockStats, RosError> {
    let mut node = spinning_node(opts.domain_id, "mock_robot")?;
    let commands: Subscription<Float64MultiArray> = subscribe(
        &mut node,
        &opts.commands_topic,
        ("std_msgs", "Float64MultiArray"),
    )?;
    let trajectories: Subscription<JointTrajectory> = subscribe(
        &mut node,
        &opts.trajectory_topic,
        ("trajectory_msgs", "JointTrajectory"),
    )?;
    let states: Publisher<JointState> =
        publisher(&mut node, &opts.states_topic, ("sensor_msgs", "JointState"))?;

    // As `serve` does: tests and launch scripts wait for this line.
    println!("ready");
    use std::io::Write;
    let _ = std::io::stdout().flush();
    let mut joints = MockJoints::new(model);
    let mut stats = MockStats::default();
    let dt = 1.0 / opts.rate_hz;
    let start = clock.now_ns();
    let fault_tick = opts
        .fault_after_s
        .map(|s| (s * opts.rate_hz).round() as u64);
    while !shutdown.load(Ordering::Relaxed) && opts.ticks.is_none_or(|n| stats.ticks < n) {
        drain(&commands, &opts.commands_topic, &mut stats, |m| {
            joints.command_positions(&m.data)
        });
        drain(&trajectories, &opts.trajectory_topic, &mut stats, |t| {
            joints.command_trajectory(&t)
        });
        joints.step(dt, opts.lag_s);
        stats.ticks += 1;
        if fault_tick.is_some_and(|f| stats.ticks > f) {
            if fault_tick == Some(stats.ticks - 1) {
                tracing::warn!("fault mode: joint states stop");
            }
        } else {
            let stamp = clock.epoch_ns() + tick_ns(stats.ticks, opts.rate_hz);
            // A robot keeps reporting to the readers that listen: one stalled reader costs
            // its states, not the robot.
            match states.publish(joints.joint_state(stamp)) {
                Ok(()) => stats.published += 1,
                Err(e) => {
                    if stats.dropped == 0 {
                        tracing::warn!("a joint state could not be published: {e:?}");
                    }
                    stats.dropped += 1;
                }
            }
        }
        clock.sleep_until(start + tick_ns(stats.ticks, opts.rate_hz));
    }
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interfaces::JointTrajectoryPoint;

    #[test]
    fn joints_follow_commands_with_the_lag_and_refuse_bad_ones() {
        let model = Model::body("gr1t2").unwrap();
        let mut j = MockJoints::new(&model);
        let n = model.ndofs();
        let elbow = model.dof("right_elbow_pitch_joint").unwrap();
        let mut cmd = j.positions().to_vec();
        cmd[elbow] = -1.0;
        j.command_positions(&cmd).unwrap();
        // τ = 0.05 s: after one time constant 63% of the way, after five 99%.
        for _ in 0..12 {
            j.step(1.0 / 240.0, 0.05);
        }
        assert!((j.positions()[elbow] + 1.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-9);
        for _ in 0..48 {
            j.step(1.0 / 240.0, 0.05);
        }
        assert!((j.positions()[elbow] + 1.0).abs() < 0.01);
        // Clamped into the limits, and named trajectories move only their joints.
        let t = JointTrajectory {
            joint_names: vec!["head_yaw_joint".into()],
            points: vec![JointTrajectoryPoint {
                positions: vec![9.0],
                ..Default::default()
            }],
            ..Default::default()
        };
        j.command_trajectory(&t).unwrap();
        j.step(1.0 / 240.0, 0.0);
        let head = model.dof("head_yaw_joint").unwrap();
        assert_eq!(j.positions()[head], model.dofs()[head].upper);
        assert_eq!(j.joint_state(5).name.len(), n);
        // Refused: wrong length, unknown joint, NaN; nothing moves.
        let before = j.positions().to_vec();
        assert!(j
            .command_positions(&[0.0; 3])
            .unwrap_err()
            .contains("3 positions"));
        let mut bad = t.clone();
        bad.joint_names[0] = "tail_joint".into();
        assert!(j
            .command_trajectory(&bad)
            .unwrap_err()
            .contains("tail_joint"));
        let mut nan = before.clone();
        nan[0] = f64::NAN;
        assert!(j.command_positions(&nan).is_err());
        j.step(1.0 / 240.0, 0.0);
        assert_eq!(j.positions(), &before[..]);
    }
}
