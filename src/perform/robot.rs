//! A real robot as the plant: no local physics. Each period the plant takes the joint states
//! that arrived (a ros2_control joint_state_broadcaster's), and sends the period's command to
//! the robot's position controllers. The transport is a [`RobotLink`] (ROS 2 topics in
//! [`crate::ros`], an in-memory robot in tests), so everything here is plain logic on the
//! loop's ticks, with no clock of its own:
//!
//! - the plant is ready for a request only while joint states are fresh (the last one at most
//!   `state_timeout` old) and have reported every joint signbot drives;
//! - a watchdog: states older than `state_timeout` are a fault, so the performer ends the
//!   request with an error and holds the last command;
//! - nothing is sent before the first joint state, and the performer holds the measured pose
//!   until asked to sign ([`Plant::holds_until_asked`]), so the robot never jumps at start-up;
//! - commands are limited in acceleration here, on top of the performer's position and
//!   velocity limits;
//! - joints the robot reports that the body does not have are never commanded (a forward
//!   controller that lists them gets their measured position back).

use super::plant::{Plant, PlantError};
use crate::imitation::{Command, State};
use crate::model::Model;
use std::collections::HashMap;
use std::sync::Arc;

/// One joint state message, as the robot sent it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointReading {
    /// Joint names.
    pub name: Vec<String>,
    /// Positions (rad), one per name.
    pub position: Vec<f64>,
    /// Velocities (rad/s): one per name, or none.
    pub velocity: Vec<f64>,
    /// Efforts (N·m): one per name, or none.
    pub effort: Vec<f64>,
    /// The message's stamp (ns).
    pub stamp_ns: u64,
}

/// How the plant reaches the robot.
pub trait RobotLink: Send {
    /// Every joint state that arrived since the last call, oldest first.
    fn receive(&mut self) -> Result<Vec<JointReading>, String>;
    /// Positions for a forward position controller, in its joint order.
    fn send_forward(&mut self, positions: &[f64]) -> Result<(), String>;
    /// A one-point trajectory for the named joints, due `lead_s` from now.
    fn send_trajectory(
        &mut self,
        names: &[String],
        positions: &[f64],
        velocities: &[f64],
        lead_s: f64,
    ) -> Result<(), String>;
    /// What the link talks to, for diagnostics.
    fn describe(&self) -> String;
}

/// Which command topics the plant feeds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outputs {
    /// `std_msgs/Float64MultiArray` to a forward position controller.
    pub forward: bool,
    /// `trajectory_msgs/JointTrajectory` to a joint trajectory controller.
    pub trajectory: bool,
}

/// The plant's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotOptions {
    /// Control period (s).
    pub dt: f64,
    /// Joint states older than this (s) stop the robot (the watchdog).
    pub state_timeout: f64,
    /// Largest change of commanded velocity (rad/s²) on every joint.
    pub max_acceleration: f64,
    /// The forward controller's joint order; empty: the body's joints in URDF order.
    pub forward_joints: Vec<String>,
    /// Which topics get commands.
    pub outputs: Outputs,
    /// `time_from_start` of the trajectory point (s).
    pub trajectory_lead: f64,
}

/// A robot behind a [`RobotLink`].
pub struct RobotPlant {
    model: Arc<Model>,
    link: Box<dyn RobotLink>,
    opts: RobotOptions,
    index: HashMap<String, usize>,
    forward: Vec<String>,
    q: Vec<f64>,
    qd: Vec<f64>,
    effort: Vec<f64>,
    seen: Vec<bool>,
    /// Reported joints the body does not have: their last position.
    others: HashMap<String, f64>,
    ticks: u64,
    last_state: Option<(u64, u64)>,
    /// The last two commands sent (for the acceleration limit).
    sent: Option<(Vec<f64>, Vec<f64>)>,
    link_error: Option<String>,
    refused: u64,
}

impl RobotPlant {
    /// The robot of `model` reached through `link`.
    pub fn new(model: &Arc<Model>, link: Box<dyn RobotLink>, opts: RobotOptions) -> Self {
        let n = model.ndofs();
        let forward = if opts.forward_joints.is_empty() {
            model.dof_names()
        } else {
            opts.forward_joints.clone()
        };
        RobotPlant {
            index: model
                .dof_names()
                .into_iter()
                .enumerate()
                .map(|(i, name)| (name, i))
                .collect(),
            model: Arc::clone(model),
            link,
            opts,
            forward,
            q: model.zero_pose(),
            qd: vec![0.0; n],
            effort: vec![0.0; n],
            seen: vec![false; n],
            others: HashMap::new(),
            ticks: 0,
            last_state: None,
            sent: None,
            link_error: None,
            refused: 0,
        }
    }

    /// Joint state messages refused so far (mismatched lengths, non-finite values).
    pub fn refused(&self) -> u64 {
        self.refused
    }

    /// Seconds since the last joint state, if any came.
    pub fn state_age(&self) -> Option<f64> {
        self.last_state
            .map(|(tick, _)| (self.ticks - tick) as f64 * self.opts.dt)
    }

    /// Takes in one reading, or says why it is refused.
    fn take(&mut self, r: &JointReading) -> Result<(), String> {
        let n = r.name.len();
        if r.position.len() != n {
            return Err(format!("{} positions for {n} names", r.position.len()));
        }
        for (what, v) in [("velocities", &r.velocity), ("efforts", &r.effort)] {
            if !v.is_empty() && v.len() != n {
                return Err(format!("{} {what} for {n} names", v.len()));
            }
        }
        let all = r.position.iter().chain(&r.velocity).chain(&r.effort);
        if let Some(v) = all.copied().find(|v| !v.is_finite()) {
            return Err(format!("a value is {v}"));
        }
        let since = self
            .last_state
            .map(|(_, stamp)| r.stamp_ns.saturating_sub(stamp));
        let dt = match since {
            Some(ns) if ns > 0 => ns as f64 * 1e-9,
            _ => self.opts.dt,
        };
        for (i, name) in r.name.iter().enumerate() {
            let Some(&d) = self.index.get(name) else {
                self.others.insert(name.clone(), r.position[i]);
                continue;
            };
            let p = r.position[i];
            self.qd[d] = match r.velocity.get(i) {
                Some(v) => *v,
                None if self.seen[d] => (p - self.q[d]) / dt,
                None => 0.0,
            };
            self.q[d] = p;
            self.effort[d] = r.effort.get(i).copied().unwrap_or(0.0);
            self.seen[d] = true;
        }
        self.last_state = Some((self.ticks, r.stamp_ns));
        Ok(())
    }

    fn receive(&mut self) {
        match self.link.receive() {
            Ok(readings) => {
                for r in &readings {
                    if let Err(e) = self.take(r) {
                        self.refused += 1;
                        tracing::warn!("joint state refused: {e}");
                    }
                }
            }
            Err(e) => self.link_error = Some(e),
        }
    }

    /// `cmd` limited so its velocity changes by at most `max_acceleration · dt` a period, and
    /// is never faster than lets the joint stop at that deceleration before its limit.
    fn limit_acceleration(&self, cmd: &mut [f64]) {
        let Some((last, before)) = &self.sent else {
            return;
        };
        let (a, dt) = (self.opts.max_acceleration, self.opts.dt);
        let stoppable = |d: f64| stoppable(d, a * dt, dt);
        for (i, c) in cmd.iter_mut().enumerate() {
            let dof = &self.model.dofs()[i];
            let v_prev = (last[i] - before[i]) / dt;
            let v = ((*c - last[i]) / dt)
                .clamp(v_prev - a * dt, v_prev + a * dt)
                .clamp(
                    -stoppable(last[i] - dof.lower),
                    stoppable(dof.upper - last[i]),
                );
            *c = dof.clamp(last[i] + v * dt);
        }
    }

    fn send(&mut self, cmd: &Command) -> Result<(), String> {
        let mut positions = cmd.positions.clone();
        self.limit_acceleration(&mut positions);
        if self.opts.outputs.forward {
            let mut out = Vec::with_capacity(self.forward.len());
            for name in &self.forward {
                match (self.index.get(name), self.others.get(name)) {
                    (Some(&d), _) => out.push(positions[d]),
                    (None, Some(&held)) => out.push(held),
                    (None, None) => {
                        return Err(format!(
                            "forward controller joint `{name}` is neither the body's nor reported by the robot"
                        ))
                    }
                }
            }
            self.link.send_forward(&out)?;
        }
        if self.opts.outputs.trajectory {
            let names = self.model.dof_names();
            self.link.send_trajectory(
                &names,
                &positions,
                &cmd.velocities,
                self.opts.trajectory_lead,
            )?;
        }
        let before = match self.sent.take() {
            Some((last, _)) => last,
            None => positions.clone(),
        };
        self.sent = Some((positions, before));
        Ok(())
    }
}

/// The fastest speed that can still stop within `d` (m or rad) when speed may drop by `dv`
/// each period of `dt`: from `v` in (k·dv, (k+1)·dv] the periods cover
/// `dt·((k+1)·v − dv·k(k+1)/2)` before standing, so `v = d/(dt·(k+1)) + dv·k/2`. Moving at it
/// leaves exactly the distance whose stoppable speed is `v − dv`.
fn stoppable(d: f64, dv: f64, dt: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let guess = ((8.0 * d / (dv * dt) + 1.0).sqrt() - 1.0) / 2.0;
    let base = guess.floor().max(1.0) as u64 - 1;
    for k in base..base + 3 {
        let k = k as f64;
        let v = d / (dt * (k + 1.0)) + dv * k / 2.0;
        if v > k * dv - 1e-12 && v <= (k + 1.0) * dv + 1e-12 {
            return v;
        }
    }
    dv * guess
}

impl Plant for RobotPlant {
    fn dt(&self) -> f64 {
        self.opts.dt
    }

    fn state(&self) -> State<'_> {
        State {
            time: self.ticks as f64 * self.opts.dt,
            dt: self.opts.dt,
            positions: &self.q,
            velocities: &self.qd,
        }
    }

    fn efforts(&self) -> Vec<f64> {
        self.effort.clone()
    }

    fn link_poses(&self) -> Vec<nalgebra::Isometry3<f64>> {
        self.model.link_poses(&self.q)
    }

    fn apply(&mut self, command: &Command) -> Result<(), PlantError> {
        self.ticks += 1;
        if self.last_state.is_some() {
            if self.sent.is_none() {
                // The first command continues from where the robot is.
                self.sent = Some((self.q.clone(), self.q.clone()));
            }
            self.send(command).map_err(PlantError::Robot)?;
        }
        self.receive();
        Ok(())
    }

    fn hardware_id(&self) -> String {
        format!("{} ({})", self.model.name, self.link.describe())
    }

    fn not_ready(&self) -> Option<String> {
        if let Some(e) = &self.link_error {
            return Some(e.clone());
        }
        let Some(age) = self.state_age() else {
            return Some(format!(
                "no joint state from the robot yet ({})",
                self.link.describe()
            ));
        };
        let missing: Vec<&str> = self
            .model
            .dofs()
            .iter()
            .zip(&self.seen)
            .filter(|(_, s)| !**s)
            .map(|(d, _)| d.name.as_str())
            .collect();
        if !missing.is_empty() {
            let shown: Vec<&str> = missing.iter().take(5).copied().collect();
            return Some(format!(
                "the robot's joint states lack {} of the body's joints ({}{})",
                missing.len(),
                shown.join(", "),
                if missing.len() > 5 { ", ..." } else { "" }
            ));
        }
        if age > self.opts.state_timeout {
            return Some(format!(
                "the last joint state is {age:.3} s old (timeout {} s)",
                self.opts.state_timeout
            ));
        }
        None
    }

    fn fault(&self) -> Option<String> {
        if let Some(e) = &self.link_error {
            return Some(e.clone());
        }
        let age = self.state_age()?;
        (age > self.opts.state_timeout).then(|| {
            format!(
                "watchdog: no joint state from the robot for {age:.3} s (timeout {} s)",
                self.opts.state_timeout
            )
        })
    }

    fn holds_until_asked(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{PerformConfig, RewardConfig};
    use crate::perform::{Lexicon, Performer, Phase, Request};
    use std::sync::Mutex;

    /// An in-memory robot: follows forward commands at once, reports its joints and one it
    /// has that the body lacks, and can stop reporting.
    #[derive(Default)]
    struct Robot {
        names: Vec<String>,
        position: Vec<f64>,
        reporting: bool,
        stamp: u64,
        forward: Vec<Vec<f64>>,
    }

    struct FakeLink(Arc<Mutex<Robot>>);

    impl RobotLink for FakeLink {
        fn receive(&mut self) -> Result<Vec<JointReading>, String> {
            let mut r = self.0.lock().unwrap();
            if !r.reporting {
                return Ok(Vec::new());
            }
            r.stamp += 4_166_667;
            Ok(vec![JointReading {
                name: r.names.clone(),
                position: r.position.clone(),
                velocity: Vec::new(),
                effort: Vec::new(),
                stamp_ns: r.stamp,
            }])
        }
        fn send_forward(&mut self, positions: &[f64]) -> Result<(), String> {
            let mut r = self.0.lock().unwrap();
            let n = r.position.len();
            r.position[..n - 1].copy_from_slice(&positions[..n - 1]);
            r.forward.push(positions.to_vec());
            Ok(())
        }
        fn send_trajectory(
            &mut self,
            _: &[String],
            _: &[f64],
            _: &[f64],
            _: f64,
        ) -> Result<(), String> {
            Ok(())
        }
        fn describe(&self) -> String {
            "in memory".into()
        }
    }

    /// GR1T2 behind the fake link, starting away from the idle pose.
    fn robot() -> (Performer, Arc<Mutex<Robot>>) {
        let model = Arc::new(Model::body("gr1t2").unwrap());
        let mut names = model.dof_names();
        names.push("tail_joint".into());
        let mut position = model.zero_pose();
        position[model.dof("right_elbow_pitch_joint").unwrap()] = -0.8;
        position.push(0.25);
        let robot = Arc::new(Mutex::new(Robot {
            names: names.clone(),
            position,
            ..Robot::default()
        }));
        let dt = 1.0 / 240.0;
        let plant = RobotPlant::new(
            &model,
            Box::new(FakeLink(robot.clone())),
            RobotOptions {
                dt,
                state_timeout: 0.1,
                max_acceleration: 200.0,
                forward_joints: names,
                outputs: Outputs {
                    forward: true,
                    trajectory: false,
                },
                trajectory_lead: 0.05,
            },
        );
        let lexicon = Lexicon::load(Path::new("policies"), &model, 240.0, true);
        let mut p = Performer::with_plant(
            &model,
            Box::new(plant),
            Arc::new(lexicon),
            &RewardConfig::default(),
            &PerformConfig::default(),
        )
        .unwrap();
        // The fake robot takes each command as its position, so holds are checked on the
        // commands themselves: through the servo's inverse a held pose is commanded its
        // weight over kp above it (tests/bodies.rs), with the lead alone as itself.
        let lead_only = crate::config::RetargetConfig {
            inverse_dynamics: false,
            ..Default::default()
        };
        p.set_controller(Box::new(crate::imitation::Retarget::for_body(
            &lead_only, &model,
        )));
        (p, robot)
    }

    use std::path::Path;

    fn ask(p: &mut Performer, signs: &[&str]) -> Result<u64, crate::perform::Rejection> {
        p.request(&Request {
            signs: signs.iter().map(|s| s.to_string()).collect(),
            speed: 1.0,
        })
    }

    #[test]
    fn waits_for_joint_states_then_holds_the_measured_pose() {
        let (mut p, robot) = robot();
        for _ in 0..5 {
            p.tick().unwrap();
        }
        assert!(
            robot.lock().unwrap().forward.is_empty(),
            "nothing sent before a state"
        );
        let e = ask(&mut p, &["father"]).unwrap_err();
        assert!(e.to_string().contains("no joint state"), "{e}");
        robot.lock().unwrap().reporting = true;
        let start = robot.lock().unwrap().position.clone();
        for _ in 0..50 {
            p.tick().unwrap();
        }
        let r = robot.lock().unwrap();
        let last = r.forward.last().unwrap();
        for (i, (a, b)) in last.iter().zip(&start).enumerate() {
            assert!(
                (a - b).abs() < 1e-12,
                "joint {i} moved from {b} to {a} unasked"
            );
        }
        // The joint the body lacks is sent back as measured.
        assert_eq!(*last.last().unwrap(), 0.25);
    }

    #[test]
    fn a_script_asks_once_the_robot_reports_and_gives_up_after_its_patience() {
        use crate::perform::run::{Inbox, Script};
        let father = Request {
            signs: vec!["father".into()],
            speed: 1.0,
        };
        let (mut p, fake) = robot();
        let mut script = Script::when_ready(father.clone(), 100, 0);
        let step = |p: &mut Performer, script: &mut Script| {
            script.before_tick(p, 0).unwrap();
            let r = p.tick().unwrap();
            script.after_tick(&r, &p.take_finished()).unwrap();
            r
        };
        for _ in 0..20 {
            assert!(step(&mut p, &mut script).request.is_none());
        }
        assert!(script.refused().is_none());
        fake.lock().unwrap().reporting = true;
        let asked = (0..3).find(|_| step(&mut p, &mut script).request.is_some());
        assert!(
            asked.is_some(),
            "the request starts within a tick of the first state"
        );

        let (mut p, _silent) = robot();
        let mut script = Script::when_ready(father, 10, 0);
        for _ in 0..12 {
            step(&mut p, &mut script);
        }
        let e = script.refused().expect("refused after its patience");
        assert!(e.to_string().contains("no joint state"), "{e}");
        assert!(script.done());
    }

    #[test]
    fn performs_from_the_measured_pose_within_the_acceleration_limit() {
        let (mut p, robot) = robot();
        robot.lock().unwrap().reporting = true;
        p.tick().unwrap();
        p.tick().unwrap();
        let id = ask(&mut p, &["yes"]).unwrap();
        p.run_to_idle(20_000).unwrap();
        let done = p.take_finished();
        assert!(done[0].success && done[0].id == id, "{done:?}");
        let r = robot.lock().unwrap();
        let dt = 1.0 / 240.0;
        for w in r.forward.windows(3) {
            for (j, ((a, b), c)) in w[0].iter().zip(&w[1]).zip(&w[2]).enumerate() {
                let acc = (c - 2.0 * b + a) / (dt * dt);
                assert!(acc.abs() <= 200.0 + 1e-6, "joint {j}: {acc} rad/s²");
            }
        }
        // The first command continued from where the robot stood.
        let elbow = p.model().dof("right_elbow_pitch_joint").unwrap();
        assert!(
            (r.forward[0][elbow] + 0.8).abs() < 0.01,
            "{}",
            r.forward[0][elbow]
        );
    }

    #[test]
    fn the_watchdog_ends_the_request_and_holds_the_last_command() {
        let (mut p, robot) = robot();
        robot.lock().unwrap().reporting = true;
        p.tick().unwrap();
        let id = ask(&mut p, &["father"]).unwrap();
        for _ in 0..120 {
            p.tick().unwrap();
        }
        assert!(
            p.busy(),
            "FATHER ended within 0.5 s: nothing left for the watchdog to end"
        );
        robot.lock().unwrap().reporting = false;
        let sent = robot.lock().unwrap().forward.len();
        let (mut ticks, mut phases) = (0, Vec::new());
        let done = loop {
            let done = p.take_finished();
            if !done.is_empty() {
                break done;
            }
            // Only the stale states can end it, and within the timeout (24 ticks) and one.
            assert!(ticks <= 26, "no fault after {ticks} ticks");
            let r = p.tick().unwrap();
            phases.push((r.phase, r.fault));
            ticks += 1;
        };
        assert!(ticks >= 24, "faulted after {ticks} ticks");
        // The request in progress ended, unsuccessfully, and the message names the watchdog.
        assert_eq!(done.len(), 1, "{done:?}");
        let o = &done[0];
        assert!(o.id == id && !o.success, "{o:?}");
        assert!(
            o.message
                .starts_with("fault: watchdog: no joint state from the robot for ")
                && o.message.ends_with(" s (timeout 0.1 s)"),
            "{o:?}"
        );
        // The tick that ended it is the first to report the hold, and its record carries the
        // watchdog's words (for /diagnostics and the status topic; it once carried none).
        let (last, before) = phases.split_last().unwrap();
        assert_eq!(last.0, Phase::Fault, "{phases:?}");
        assert_eq!(
            last.1.as_deref().map(|f| format!("fault: {f}")).as_deref(),
            Some(o.message.as_str()),
            "{phases:?}"
        );
        assert!(
            before
                .iter()
                .all(|(ph, f)| *ph != Phase::Fault && f.is_none()),
            "{phases:?}"
        );
        for _ in 0..60 {
            p.tick().unwrap();
        }
        // Held: the commands come to rest (within the acceleration limit) next to the last
        // one before the fault.
        let r = robot.lock().unwrap();
        let before = &r.forward[sent + ticks - 2];
        let end = &r.forward[r.forward.len() - 10..];
        assert!(end.iter().all(|c| c == &end[0]));
        for (a, b) in end[0].iter().zip(before) {
            assert!((a - b).abs() < 0.05, "{a} vs {b}");
        }
        drop(r);
        let e = ask(&mut p, &["yes"]).unwrap_err();
        assert!(e.to_string().contains("old"), "{e}");
    }

    #[test]
    fn stop_blends_the_robot_to_idle_from_where_it_is() {
        let (mut p, robot) = robot();
        robot.lock().unwrap().reporting = true;
        p.tick().unwrap();
        ask(&mut p, &["father"]).unwrap();
        for _ in 0..200 {
            p.tick().unwrap();
        }
        assert!(p.stop());
        p.run_to_idle(20_000).unwrap();
        let done = p.take_finished();
        assert!(
            !done[0].success && done[0].message.contains("stopped"),
            "{done:?}"
        );
        let idle = crate::motion::sign::rest_pose(p.model());
        let r = robot.lock().unwrap();
        let last = r.forward.last().unwrap();
        for (a, b) in last.iter().zip(&idle) {
            assert!((a - b).abs() < 1e-9, "{a} vs idle {b}");
        }
    }

    #[test]
    fn a_joint_at_the_stoppable_speed_comes_to_rest_exactly_at_its_limit() {
        let (dv, dt) = (200.0 / 240.0, 1.0 / 240.0);
        for d in [1e-5, 0.0024, 0.01, 0.3, 2.0] {
            let (mut left, mut v) = (d, stoppable(d, dv, dt));
            let mut steps = 0;
            while v > 1e-12 {
                left -= v * dt;
                assert!(left >= -1e-12, "passed the limit from {d}");
                let next = stoppable(left, dv, dt);
                assert!(
                    (v - next) <= dv + 1e-9,
                    "decelerated by {} > {dv}",
                    v - next
                );
                v = next;
                steps += 1;
                assert!(steps < 10_000);
            }
            assert!(
                left.abs() < 1e-9,
                "stopped {left} short of the limit from {d}"
            );
        }
    }
}
