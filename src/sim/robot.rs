//! A robot's joint servo as the robot runs it: its update rate, the latency of its commands,
//! and the age and rate of the joint states it reports; and the [`Variation`] of a body's
//! dynamics that training draws per episode. The physics stays in the engine: this is the
//! bookkeeping of when a command acts and which past state a joint state shows.

use super::{SimConfig, SimError};
use crate::model::body::ServoSpec;
use std::collections::VecDeque;

/// Changes to a body's dynamics, relative to its description: per joint, factors on the
/// servo's gains, the motor's armature and friction; per moving body (indexed by the DoF that
/// moves it), a factor on its mass and inertia and a shift of its centre of mass; and the
/// servo's latencies, replacing the description's; or a robot with no dynamics at all, whose
/// joints follow their commands through a first-order lag.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Variation {
    /// Factor on each joint's kp.
    pub kp: Vec<f64>,
    /// Factor on each joint's kd.
    pub kd: Vec<f64>,
    /// Factor on each joint's armature.
    pub armature: Vec<f64>,
    /// Factor on each joint's friction (Coulomb and viscous).
    pub friction: Vec<f64>,
    /// Factor on the mass and inertia of the body each joint moves.
    pub mass: Vec<f64>,
    /// Shift of that body's centre of mass (m, in its joint's frame).
    pub com: Vec<[f64; 3]>,
    /// Command latency (s); the description's when `None`.
    pub command_latency_s: Option<f64>,
    /// Joint-state latency (s); the description's when `None`.
    pub state_latency_s: Option<f64>,
    /// Joint states per second (Hz); the description's when `None`.
    pub state_rate_hz: Option<f64>,
    /// A kinematic robot: each joint follows the command its servo acts on through a
    /// first-order lag of this time constant (s; 0 at once), whatever the load, as a stiff
    /// position-controlled robot (and the mock robot) does. `None` simulates the dynamics.
    pub kinematic_lag_s: Option<f64>,
}

impl Variation {
    /// No change, for a body of `n` joints.
    pub fn none(n: usize) -> Self {
        Variation {
            kp: vec![1.0; n],
            kd: vec![1.0; n],
            armature: vec![1.0; n],
            friction: vec![1.0; n],
            mass: vec![1.0; n],
            com: vec![[0.0; 3]; n],
            command_latency_s: None,
            state_latency_s: None,
            state_rate_hz: None,
            kinematic_lag_s: None,
        }
    }

    /// Checks lengths and ranges: factors positive (friction at least zero), latencies and
    /// the kinematic lag in [0, 1] s.
    pub(super) fn check(&self, n: usize) -> Result<(), SimError> {
        let lengths = [
            ("variation.kp", self.kp.len()),
            ("variation.kd", self.kd.len()),
            ("variation.armature", self.armature.len()),
            ("variation.friction", self.friction.len()),
            ("variation.mass", self.mass.len()),
            ("variation.com", self.com.len()),
        ];
        if let Some((what, got)) = lengths.into_iter().find(|(_, l)| *l != n) {
            return Err(SimError::Length {
                what,
                expected: n,
                got,
            });
        }
        let bad = |field: &str, problem: String| {
            SimError::Config(crate::config::Invalid {
                field: field.into(),
                problem,
            })
        };
        for (field, values, least) in [
            ("variation.kp", &self.kp, f64::MIN_POSITIVE),
            ("variation.kd", &self.kd, 0.0),
            ("variation.armature", &self.armature, 0.0),
            ("variation.friction", &self.friction, 0.0),
            ("variation.mass", &self.mass, f64::MIN_POSITIVE),
        ] {
            if let Some(v) = values.iter().find(|v| !(v.is_finite() && **v >= least)) {
                return Err(bad(field, format!("must be a positive factor, got {v}")));
            }
        }
        if let Some(r) = self.state_rate_hz.filter(|r| !(r.is_finite() && *r > 0.0)) {
            return Err(bad(
                "variation.state_rate_hz",
                format!("must be a positive rate, got {r}"),
            ));
        }
        if let Some(c) = self.com.iter().flatten().find(|c| !c.is_finite()) {
            return Err(bad("variation.com", format!("must be finite, got {c}")));
        }
        for (field, latency) in [
            ("variation.command_latency_s", self.command_latency_s),
            ("variation.state_latency_s", self.state_latency_s),
            ("variation.kinematic_lag_s", self.kinematic_lag_s),
        ] {
            if let Some(l) = latency.filter(|l| !(0.0..=1.0).contains(l)) {
                return Err(bad(field, format!("must be within 0 and 1 s, got {l}")));
            }
        }
        Ok(())
    }
}

/// One past state of the body, for joint states that report it later.
struct Past {
    time: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
}

/// The robot's servo loop around the engine.
pub(super) struct RobotServo {
    /// Servo updates per physics step.
    pub substeps: usize,
    /// Whether the servo tracks the commanded velocity.
    pub feedforward: bool,
    nominal_latency: (f64, f64),
    nominal_state_period: f64,
    command_latency: f64,
    state_latency: f64,
    state_period: f64,
    /// Commands not yet acted on, by the time they come due.
    pending: VecDeque<(f64, Vec<f64>)>,
    /// States of the last servo updates, oldest first.
    past: VecDeque<Past>,
    /// Which of `past` the joint states report now.
    measured: usize,
}

impl RobotServo {
    /// The servo `spec` under physics `config`.
    pub fn new(spec: &ServoSpec, config: &SimConfig) -> Self {
        let substeps = (spec.rate_hz / config.physics_hz).round().max(1.0) as usize;
        RobotServo {
            substeps,
            feedforward: spec.velocity_feedforward,
            nominal_latency: (spec.command_latency_s, spec.state_latency_s),
            command_latency: spec.command_latency_s,
            state_latency: spec.state_latency_s,
            state_period: 1.0 / spec.state_rate_hz,
            nominal_state_period: 1.0 / spec.state_rate_hz,
            pending: VecDeque::new(),
            past: VecDeque::new(),
            measured: 0,
        }
    }

    /// Takes the latencies and state rate of `v`, or the description's where it has none.
    pub fn set_latencies(&mut self, v: &Variation) {
        self.command_latency = v.command_latency_s.unwrap_or(self.nominal_latency.0);
        self.state_latency = v.state_latency_s.unwrap_or(self.nominal_latency.1);
        self.state_period = v
            .state_rate_hz
            .map_or(self.nominal_state_period, |r| 1.0 / r);
    }

    /// A command given at time `now`: acted on once its latency has passed.
    pub fn command(&mut self, now: f64, targets: &[f64]) {
        self.pending
            .push_back((now + self.command_latency, targets.to_vec()));
    }

    /// Acts on every command due by `t`: the newest of them becomes `applied`.
    pub fn act_on_due(&mut self, t: f64, applied: &mut Vec<f64>) {
        while let Some((due, _)) = self.pending.front() {
            if *due > t + 1e-9 {
                break;
            }
            let (_, targets) = self.pending.pop_front().expect("front exists");
            *applied = targets;
        }
    }

    /// The state after a servo update ending at `t`.
    pub fn record(&mut self, t: f64, q: &[f64], qd: &[f64]) {
        // States older than the oldest a joint state can still report are dropped; their
        // buffers hold the new one.
        let horizon = t - self.state_latency - 2.0 * self.state_period - 1e-9;
        let mut entry = if self.past.len() > 1 && self.past[1].time <= horizon {
            let mut e = self.past.pop_front().expect("two entries");
            self.measured = self.measured.saturating_sub(1);
            e.q.copy_from_slice(q);
            e.qd.copy_from_slice(qd);
            e
        } else {
            Past {
                time: t,
                q: q.to_vec(),
                qd: qd.to_vec(),
            }
        };
        entry.time = t;
        self.past.push_back(entry);
    }

    /// Picks what the joint states report at `now`: the last state measured at a multiple of
    /// the state period that is at least the state latency old.
    pub fn measure(&mut self, now: f64) {
        let sampled =
            ((now - self.state_latency) / self.state_period + 1e-9).floor() * self.state_period;
        self.measured = self
            .past
            .iter()
            .rposition(|p| p.time <= sampled + 1e-9)
            .unwrap_or(0);
    }

    /// A new state at `now` (the body was put there): no command pending, the joint states
    /// reporting this state.
    pub fn restart(&mut self, now: f64, q: &[f64], qd: &[f64]) {
        self.pending.clear();
        self.past.clear();
        self.past.push_back(Past {
            time: now,
            q: q.to_vec(),
            qd: qd.to_vec(),
        });
        self.measured = 0;
    }

    /// Moves every stored time by `dt` (the simulator's clock was reset).
    pub fn shift_time(&mut self, dt: f64) {
        self.pending.iter_mut().for_each(|(due, _)| *due += dt);
        self.past.iter_mut().for_each(|p| p.time += dt);
    }

    /// Positions the joint states report.
    pub fn measured_positions(&self) -> &[f64] {
        &self.past[self.measured].q
    }

    /// Velocities the joint states report.
    pub fn measured_velocities(&self) -> &[f64] {
        &self.past[self.measured].qd
    }
}

/// The share of the way to its target that a first-order lag of time constant `lag` (s; 0
/// follows at once) covers in `h` seconds: one discretisation for the kinematic robot here and
/// the mock robot (`ros::mock_robot`), so that training's lag robot is the mock's plant.
pub fn lag_share(h: f64, lag: f64) -> f64 {
    if lag > 0.0 {
        1.0 - (-h / lag).exp()
    } else {
        1.0
    }
}

/// One servo update of `h` seconds on a kinematic robot: each joint moves toward its
/// `target` by [`lag_share`], within its limits; its velocity is the move over `h`.
pub(super) fn follow(
    q: &mut [f64],
    qd: &mut [f64],
    target: &[f64],
    (lower, upper): (&[f64], &[f64]),
    h: f64,
    lag: f64,
) {
    let share = lag_share(h, lag);
    for i in 0..q.len() {
        let next = (q[i] + share * (target[i] - q[i])).clamp(lower[i], upper[i]);
        qd[i] = (next - q[i]) / h;
        q[i] = next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn servo(command_latency_s: f64, state_latency_s: f64, state_rate_hz: f64) -> RobotServo {
        let spec = ServoSpec {
            rate_hz: 480.0,
            velocity_feedforward: false,
            command_latency_s,
            state_latency_s,
            state_rate_hz,
            source: "test".into(),
        };
        RobotServo::new(&spec, &SimConfig::default())
    }

    #[test]
    fn joint_states_report_the_last_sample_at_their_rate_that_is_old_enough() {
        // Servo updates at 480 Hz; joint states sampled at 100 Hz, 12 ms late.
        let mut s = servo(0.0, 0.012, 100.0);
        assert_eq!(s.substeps, 2);
        s.restart(0.0, &[0.0], &[0.0]);
        let h = 1.0 / 480.0;
        for k in 1..=48 {
            let t = k as f64 * h;
            // The state's position is its own time, so what is reported says when it was.
            s.record(t, &[t], &[1.0]);
            s.measure(t);
            let sampled = ((t - 0.012) / 0.01 + 1e-9).floor() * 0.01;
            let expected = (1..=k)
                .rev()
                .map(|j| j as f64 * h)
                .find(|tj| *tj <= sampled + 1e-9)
                .unwrap_or(0.0);
            assert_eq!(s.measured_positions(), &[expected], "at {t}");
        }
    }

    #[test]
    fn a_command_acts_once_its_latency_has_passed_and_the_newest_due_wins() {
        let mut s = servo(0.02, 0.0, 500.0);
        let mut applied = vec![0.0];
        s.command(0.0, &[1.0]);
        s.command(0.005, &[2.0]);
        s.act_on_due(0.019, &mut applied);
        assert_eq!(applied, [0.0]);
        s.act_on_due(0.02, &mut applied);
        assert_eq!(applied, [1.0]);
        s.act_on_due(0.1, &mut applied);
        assert_eq!(applied, [2.0]);
        // A variation's latency replaces the description's; none restores it.
        let mut v = Variation::none(1);
        v.command_latency_s = Some(0.0);
        s.set_latencies(&v);
        s.command(0.2, &[3.0]);
        s.act_on_due(0.2, &mut applied);
        assert_eq!(applied, [3.0]);
        s.set_latencies(&Variation::none(1));
        s.command(0.3, &[4.0]);
        s.act_on_due(0.31, &mut applied);
        assert_eq!(applied, [3.0]);
    }

    #[test]
    fn a_bad_variation_is_refused_naming_its_field() {
        let mut v = Variation::none(2);
        v.kp[1] = 0.0;
        let e = v.check(2).unwrap_err().to_string();
        assert!(e.contains("variation.kp"), "{e}");
        let mut v = Variation::none(2);
        v.state_latency_s = Some(2.0);
        let e = v.check(2).unwrap_err().to_string();
        assert!(e.contains("variation.state_latency_s"), "{e}");
        assert!(matches!(
            Variation::none(2).check(3),
            Err(SimError::Length { got: 2, .. })
        ));
    }
}
