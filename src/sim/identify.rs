//! Identifying a robot's servo from one recorded run: the commands the node sent and the joint
//! states the robot reported back. Each candidate servo replays the same commands from the
//! same measured start through signbot's simulation of the body, and the candidate whose
//! simulated joint states stay closest to the robot's (root mean square over every joint and
//! tick) is the robot's servo as far as signbot can tell.
//!
//! Two kinds of servo are tried, each with its own round trip (the command's latency and the
//! joint state's, which a recording cannot tell apart): the body description's PD
//! with every gain scaled by one factor (a robot stiffer or softer than described), and a
//! robot whose joints follow their commands through a first-order lag whatever the load (a
//! stiff industrial servo, a mock). A coarse grid over both finds the basin; a pattern search
//! then refines the best of each kind.

use super::{Sim, SimConfig, SimError, Variation};
use crate::config::IdentifiedServo;
use crate::model::Model;
use std::sync::Arc;

/// What a robot did under known commands, one entry per control tick.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// The position targets sent at each tick.
    pub commands: Vec<Vec<f64>>,
    /// The joint positions the robot had reported by the time each tick's command went out:
    /// entry `k + 1` is what the robot did over the period after command `k`.
    pub measured: Vec<Vec<f64>>,
    /// The reported joint velocities, alongside (the replay starts from the first).
    pub measured_velocity: Vec<Vec<f64>>,
}

/// Why a trace cannot be fitted.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IdentifyError {
    /// The body has no servo of its own (signbot's body): nothing to identify.
    #[error("the body `{0}` has no servo of its own to identify (only a robot's body has)")]
    NoServo(String),
    /// Too few ticks to tell servos apart.
    #[error("the trace has {got} ticks; identifying a servo needs at least {need}")]
    TooShort {
        /// Ticks recorded.
        got: usize,
        /// Ticks needed.
        need: usize,
    },
    /// A tick whose vectors do not have one entry per joint.
    #[error("tick {tick}: {what} has {got} values for {joints} joints")]
    Length {
        /// Tick index.
        tick: usize,
        /// `command`, `position` or `velocity`.
        what: &'static str,
        /// Values given.
        got: usize,
        /// The body's joints.
        joints: usize,
    },
    /// The simulation refused the trace (a non-finite value).
    #[error(transparent)]
    Sim(#[from] SimError),
}

/// The fit, and how well the description and the fit predict the robot.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Identified {
    /// The best servo found.
    pub servo: IdentifiedServo,
    /// Its replay's error: root mean square over joints and ticks (rad).
    pub rms_rad: f64,
    /// The same for the body description's servo.
    pub described_rms_rad: f64,
    /// The best servo of the other kind (scaled PD or kinematic lag), and its error: how
    /// clearly the robot is one kind and not the other.
    pub other_kind: (IdentifiedServo, f64),
    /// The joints the fit explains least: name and replay error (rad, root mean square),
    /// worst first (at most five).
    pub worst_joints: Vec<(String, f64)>,
    /// Replays run.
    pub replays: usize,
}

impl Identified {
    /// True when the body description predicts the robot at least as well as the fit (it
    /// models the joint states' latency and rate apart, the fit their round trip only): the
    /// robot is as described. The fit is still what the inverse needs, since the node
    /// scores the reported state and the fit's round trip includes the state's latency.
    pub fn keeps_description(&self) -> bool {
        self.described_rms_rad <= self.rms_rad
    }
}

/// Fewest ticks [`identify`] accepts: one second at 240 Hz.
pub const MIN_TICKS: usize = 240;

/// The replay's error (rad, root mean square over joints and ticks) of `servo` (`None`: the
/// body description's) on `trace`; infinite if the replay diverges.
pub fn replay_rms(
    model: &Arc<Model>,
    config: &SimConfig,
    trace: &Trace,
    servo: Option<&IdentifiedServo>,
) -> Result<f64, IdentifyError> {
    let per_joint = replay_errors(model, config, trace, servo)?;
    Ok((per_joint.iter().sum::<f64>() / per_joint.len() as f64).sqrt())
}

/// Each joint's mean squared replay error (rad²) of `servo` on `trace` (see [`replay_rms`]);
/// infinite if the replay diverges.
pub fn replay_errors(
    model: &Arc<Model>,
    config: &SimConfig,
    trace: &Trace,
    servo: Option<&IdentifiedServo>,
) -> Result<Vec<f64>, IdentifyError> {
    let n = model.ndofs();
    let mut sim = Sim::new(model, config)?;
    if let Some(s) = servo {
        sim.vary(&variation(model, config.physics_hz, s))?;
    }
    // The servo starts out acting on the first command (a robot holding its pose has been
    // sent that pose), from the measured start.
    sim.set_targets(&trace.commands[0])?;
    sim.set_state(&trace.measured[0], &trace.measured_velocity[0])?;
    let mut sum = vec![0.0; n];
    let ticks = trace.commands.len() - 1;
    for k in 0..ticks {
        sim.set_targets(&trace.commands[k])?;
        if sim.step().is_err() {
            return Ok(vec![f64::INFINITY; n]);
        }
        let seen = sim.measured_positions().iter().zip(&trace.measured[k + 1]);
        for (e, (s, m)) in sum.iter_mut().zip(seen) {
            *e += (s - m) * (s - m);
        }
    }
    Ok(sum.into_iter().map(|e| e / ticks as f64).collect())
}

/// The variation of the description that `servo` is, replayed at `physics_hz`: its gains,
/// its kinematic lag, and its whole round trip as the command's latency, with joint states
/// reported fresh every step (as the node sees them at each tick).
pub fn variation(model: &Model, physics_hz: f64, servo: &IdentifiedServo) -> Variation {
    let mut v = Variation::none(model.ndofs());
    for (d, dof) in model.dofs().iter().enumerate() {
        (v.kp[d], v.kd[d]) = (servo.factor(dof.class.key()), servo.factor(dof.class.key()));
    }
    v.command_latency_s = Some(servo.latency_s);
    v.state_latency_s = Some(0.0);
    v.state_rate_hz = Some(physics_hz);
    v.kinematic_lag_s = servo.kinematic_lag_s;
    v
}

/// One point of the search: the kind, its shape parameter (log2 of the gain, or the lag in
/// seconds) and the latency (s).
#[derive(Clone, Copy, Debug)]
struct Point {
    kinematic: bool,
    shape: f64,
    latency: f64,
}

impl Point {
    fn servo(self) -> IdentifiedServo {
        IdentifiedServo {
            gain: if self.kinematic {
                1.0
            } else {
                self.shape.exp2()
            },
            kinematic_lag_s: self.kinematic.then_some(self.shape),
            latency_s: self.latency,
            ..IdentifiedServo::default()
        }
    }

    /// Within the ranges the search covers (gain ¼–4 ×4 more at the edges, lag and latency
    /// 0–0.2 s).
    fn valid(self) -> bool {
        let shape = if self.kinematic {
            (0.0..=0.2).contains(&self.shape)
        } else {
            (-4.0..=4.0).contains(&self.shape)
        };
        shape && (0.0..=0.2).contains(&self.latency)
    }
}

/// Fits the servo of `model`'s robot to `trace` (see the module's documentation).
pub fn identify(
    model: &Arc<Model>,
    config: &SimConfig,
    trace: &Trace,
) -> Result<Identified, IdentifyError> {
    if model.servo().is_none() {
        return Err(IdentifyError::NoServo(model.name.clone()));
    }
    check(model.ndofs(), trace)?;
    let replays = std::sync::atomic::AtomicUsize::new(0);
    let errors = |points: &[Point]| -> Result<Vec<f64>, IdentifyError> {
        replays.fetch_add(points.len(), std::sync::atomic::Ordering::Relaxed);
        in_parallel(points, |p| {
            replay_rms(model, config, trace, Some(&p.servo()))
        })
    };
    let described_rms_rad = replay_rms(model, config, trace, None)?;
    // The coarse grid: gains ¼ to 4 in half octaves, lags 0 to 80 ms, latencies 0 to 40 ms.
    let latencies = [0.0, 0.01, 0.02, 0.03, 0.04];
    let mut grid = Vec::new();
    for &latency in &latencies {
        for i in -4..=4 {
            grid.push(Point {
                kinematic: false,
                shape: i as f64 * 0.5,
                latency,
            });
        }
        for lag in [0.0, 0.01, 0.02, 0.04, 0.08] {
            grid.push(Point {
                kinematic: true,
                shape: lag,
                latency,
            });
        }
    }
    let scores = errors(&grid)?;
    let mut best = Vec::new();
    for kinematic in [false, true] {
        let (p, e) = grid
            .iter()
            .zip(&scores)
            .filter(|(p, _)| p.kinematic == kinematic)
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map(|(p, e)| (*p, *e))
            .expect("the grid has both kinds");
        best.push(refine(p, e, &errors)?);
    }
    best.sort_by(|a, b| a.1.total_cmp(&b.1));
    let (fit, other) = (best[0], best[1]);
    let (servo, rms_rad) = if fit.0.kinematic {
        (fit.0.servo(), fit.1)
    } else {
        let replay = |s: &[IdentifiedServo]| {
            replays.fetch_add(s.len(), std::sync::atomic::Ordering::Relaxed);
            in_parallel(s, |s| replay_errors(model, config, trace, Some(s)))
        };
        by_class(model, trace, fit.0.servo(), &replay)?
    };
    let mut worst: Vec<(String, f64)> = replay_errors(model, config, trace, Some(&servo))?
        .into_iter()
        .zip(model.dofs())
        .map(|(e, d)| (d.name.clone(), e.sqrt()))
        .collect();
    worst.sort_by(|a, b| b.1.total_cmp(&a.1));
    worst.truncate(5);
    Ok(Identified {
        servo,
        rms_rad,
        described_rms_rad,
        other_kind: (other.0.servo(), other.1),
        worst_joints: worst,
        replays: replays.into_inner(),
    })
}

/// The replay error of each of a set of points.
type Replays<'a> = dyn Fn(&[Point]) -> Result<Vec<f64>, IdentifyError> + 'a;

/// A pattern search from `start`: each round tries a step either way in the shape and in the
/// latency, moves to the best that improves, and halves the steps when none does.
fn refine(start: Point, error: f64, errors: &Replays) -> Result<(Point, f64), IdentifyError> {
    let (mut at, mut e) = (start, error);
    // Steps: half the grid's spacing (a quarter octave, 10 ms of lag, 5 ms of latency).
    let (mut shape_step, mut latency_step) = (if at.kinematic { 0.01 } else { 0.25 }, 0.005);
    for _ in 0..12 {
        let around: Vec<Point> = [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)]
            .into_iter()
            .map(|(a, b)| Point {
                shape: at.shape + a * shape_step,
                latency: at.latency + b * latency_step,
                ..at
            })
            .filter(|p| p.valid())
            .collect();
        let scores = errors(&around)?;
        match around.iter().zip(&scores).min_by(|a, b| a.1.total_cmp(b.1)) {
            Some((p, s)) if *s < e => (at, e) = (*p, *s),
            _ if latency_step < 0.001 => break,
            _ => {
                shape_step /= 2.0;
                latency_step /= 2.0;
            }
        }
    }
    Ok((at, e))
}

/// Each joint's replay error for each of a set of servos.
type ClassReplays<'a> = dyn Fn(&[IdentifiedServo]) -> Result<Vec<Vec<f64>>, IdentifyError> + 'a;

/// Refines a scaled PD servo class by class: each round tries every moving class's factor a
/// step up and down at once (the classes barely interact, and each is judged by its own
/// joints' error), keeps each class's better move, and halves the step when no class moved
/// or the moves together made the whole worse. Returns the servo and its error (rad).
fn by_class(
    model: &Model,
    trace: &Trace,
    start: IdentifiedServo,
    replay: &ClassReplays,
) -> Result<(IdentifiedServo, f64), IdentifyError> {
    // The classes whose joints the run moved (commanded over more than a milliradian).
    let moved = |d: usize| {
        let (lo, hi) = trace
            .commands
            .iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), c| {
                (lo.min(c[d]), hi.max(c[d]))
            });
        hi - lo > 1e-3
    };
    let mut classes: Vec<(&'static str, Vec<usize>)> = Vec::new();
    for (d, dof) in model.dofs().iter().enumerate().filter(|(d, _)| moved(*d)) {
        match classes.iter_mut().find(|(k, _)| *k == dof.class.key()) {
            Some((_, joints)) => joints.push(d),
            None => classes.push((dof.class.key(), vec![d])),
        }
    }
    let class_error =
        |errors: &[f64], joints: &[usize]| joints.iter().map(|&d| errors[d]).sum::<f64>();
    let total = |errors: &[f64]| (errors.iter().sum::<f64>() / errors.len() as f64).sqrt();
    let with = |servo: &IdentifiedServo, class: &str, log2: f64| {
        let mut s = servo.clone();
        let f = s.classes.get(class).copied().unwrap_or(1.0) * log2.exp2();
        s.classes.insert(class.to_string(), f);
        s
    };
    let mut servo = start;
    let mut errors = replay(std::slice::from_ref(&servo))?.remove(0);
    let mut step = 0.5;
    while step > 0.05 {
        let candidates: Vec<IdentifiedServo> = classes
            .iter()
            .flat_map(|(class, _)| [with(&servo, class, step), with(&servo, class, -step)])
            .collect();
        let tried = replay(&candidates)?;
        let mut next = servo.clone();
        for (c, (class, joints)) in classes.iter().enumerate() {
            let now = class_error(&errors, joints);
            let (up, down) = (
                class_error(&tried[2 * c], joints),
                class_error(&tried[2 * c + 1], joints),
            );
            if up < now && up <= down {
                next = with(&next, class, step);
            } else if down < now {
                next = with(&next, class, -step);
            }
        }
        let moved_errors = (next != servo).then(|| replay(std::slice::from_ref(&next)));
        match moved_errors.transpose()? {
            Some(mut e) if total(&e[0]) < total(&errors) => (servo, errors) = (next, e.remove(0)),
            _ => step /= 2.0,
        }
    }
    // Factors within a sixteenth of an octave of 1 say nothing.
    servo.classes.retain(|_, f| f.log2().abs() > 1.0 / 16.0);
    Ok((servo, total(&errors)))
}

/// `f` of every item, on every core.
fn in_parallel<P: Sync, T: Send>(
    points: &[P],
    f: impl Fn(&P) -> Result<T, IdentifyError> + Sync,
) -> Result<Vec<T>, IdentifyError> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let chunk = points.len().div_ceil(cores).max(1);
    std::thread::scope(|s| {
        let handles: Vec<_> = points
            .chunks(chunk)
            .map(|part| s.spawn(|| part.iter().map(&f).collect::<Result<Vec<_>, _>>()))
            .collect();
        let mut out = Vec::with_capacity(points.len());
        for h in handles {
            out.extend(h.join().expect("replays do not panic")?);
        }
        Ok(out)
    })
}

/// Every tick has one value per joint, and there are enough ticks.
fn check(n: usize, trace: &Trace) -> Result<(), IdentifyError> {
    let ticks = trace.commands.len();
    if ticks < MIN_TICKS || trace.measured.len() < ticks || trace.measured_velocity.len() < ticks {
        return Err(IdentifyError::TooShort {
            got: ticks
                .min(trace.measured.len())
                .min(trace.measured_velocity.len()),
            need: MIN_TICKS,
        });
    }
    for (tick, ((c, p), v)) in trace
        .commands
        .iter()
        .zip(&trace.measured)
        .zip(&trace.measured_velocity)
        .enumerate()
    {
        for (what, got) in [
            ("command", c.len()),
            ("position", p.len()),
            ("velocity", v.len()),
        ] {
            if got != n {
                return Err(IdentifyError::Length {
                    tick,
                    what,
                    got,
                    joints: n,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;

    /// A trace of the GR1T2 under `truth` (`None`: as described), driven along a smooth
    /// excitation of every arm joint.
    fn trace_of(model: &Arc<Model>, truth: Option<&IdentifiedServo>, ticks: usize) -> Trace {
        let config = SimConfig::default();
        let n = model.ndofs();
        let mut sim = Sim::new(model, &config).unwrap();
        if let Some(s) = truth {
            // The round trip split between the command (2 ms) and the joint state.
            let mut v = variation(model, config.physics_hz, s);
            let command = s.latency_s.min(0.002);
            v.command_latency_s = Some(command);
            v.state_latency_s = Some(s.latency_s - command);
            sim.vary(&v).unwrap();
        }
        let home: Vec<f64> = model.dofs().iter().map(|d| d.clamp(0.0)).collect();
        sim.set_state(&home, &vec![0.0; n]).unwrap();
        sim.set_targets(&home).unwrap();
        let mut trace = Trace::default();
        let mut command = home.clone();
        for k in 0..ticks {
            let t = k as f64 * sim.dt();
            trace.measured.push(sim.measured_positions().to_vec());
            trace
                .measured_velocity
                .push(sim.measured_velocities().to_vec());
            for (d, c) in command.iter_mut().enumerate() {
                let f = 0.3 + 0.05 * (d % 7) as f64;
                *c = model.dofs()[d].clamp(home[d] + 0.3 * (std::f64::consts::TAU * f * t).sin());
            }
            trace.commands.push(command.clone());
            sim.set_targets(&command).unwrap();
            sim.step().unwrap();
        }
        trace
    }

    fn gr1t2() -> Arc<Model> {
        Arc::new(Model::body("gr1t2").unwrap())
    }

    #[test]
    fn a_stiffer_robot_is_found_stiffer_and_a_lagging_one_kinematic() {
        let model = gr1t2();
        let config = SimConfig::default();
        let stiff = IdentifiedServo {
            gain: 3.0,
            latency_s: 0.007,
            ..IdentifiedServo::default()
        };
        let fit = identify(&model, &config, &trace_of(&model, Some(&stiff), 480)).unwrap();
        assert!(fit.servo.kinematic_lag_s.is_none(), "{fit:?}");
        for class in ["shoulder", "elbow", "wrist", "finger"] {
            let found = fit.servo.factor(class);
            assert!((found / 3.0).log2().abs() < 0.15, "{class}: {fit:?}");
        }
        // 2 ms to the servo, 5 ms back, and a state sampled at the last step before that:
        // up to one step (4.2 ms) older.
        assert!((0.006..0.0125).contains(&fit.servo.latency_s), "{fit:?}");
        assert!(fit.rms_rad < fit.described_rms_rad / 3.0, "{fit:?}");
        assert!(!fit.keeps_description());

        let lag = IdentifiedServo {
            kinematic_lag_s: Some(0.02),
            ..IdentifiedServo::default()
        };
        let fit = identify(&model, &config, &trace_of(&model, Some(&lag), 480)).unwrap();
        let found = fit.servo.kinematic_lag_s.expect("a kinematic robot");
        assert!((found - 0.02).abs() < 0.004, "{fit:?}");
        assert!(fit.rms_rad < fit.other_kind.1 / 3.0, "{fit:?}");
    }

    #[test]
    fn motors_that_differ_from_the_description_by_class_are_found_by_class() {
        let model = gr1t2();
        let truth = IdentifiedServo {
            classes: [("wrist", 0.5), ("shoulder", 2.0)]
                .map(|(c, f)| (c.to_string(), f))
                .into(),
            latency_s: 0.007,
            ..IdentifiedServo::default()
        };
        let fit = identify(
            &model,
            &SimConfig::default(),
            &trace_of(&model, Some(&truth), 480),
        )
        .unwrap();
        for class in ["wrist", "shoulder", "elbow", "forearm", "finger"] {
            let (found, wanted) = (fit.servo.factor(class), truth.factor(class));
            assert!((found / wanted).log2().abs() < 0.2, "{class}: {fit:?}");
        }
    }

    #[test]
    fn the_described_robot_is_found_as_described() {
        let model = gr1t2();
        let fit = identify(&model, &SimConfig::default(), &trace_of(&model, None, 480)).unwrap();
        assert!(fit.servo.kinematic_lag_s.is_none(), "{fit:?}");
        for class in ["shoulder", "elbow", "wrist", "finger"] {
            assert!(
                fit.servo.factor(class).log2().abs() < 0.15,
                "{class}: {fit:?}"
            );
        }
        // 10 ms each way, and joint states at 100 Hz: half a period older on average.
        assert!((0.018..0.03).contains(&fit.servo.latency_s), "{fit:?}");
        // The description is this robot exactly; the fit, without its 100 Hz states, not.
        assert!(fit.keeps_description(), "{fit:?}");
    }

    #[test]
    fn short_or_misshapen_traces_and_bodies_without_a_servo_are_refused() {
        let model = gr1t2();
        let config = SimConfig::default();
        let mut trace = trace_of(&model, None, MIN_TICKS);
        trace.commands.pop();
        let e = identify(&model, &config, &trace).unwrap_err().to_string();
        assert!(e.contains(&format!("{}", MIN_TICKS - 1)), "{e}");
        let mut trace = trace_of(&model, None, MIN_TICKS);
        trace.measured[7].pop();
        let e = identify(&model, &config, &trace).unwrap_err().to_string();
        assert!(e.starts_with("tick 7: position has"), "{e}");
        let signbot = Arc::new(Model::signbot());
        let e = identify(&signbot, &config, &trace).unwrap_err().to_string();
        assert!(e.contains("no servo"), "{e}");
    }
}
