//! Imitation: the paper's reward, the controllers that drive the simulator along a reference
//! clip, and the evaluation that scores them.
//!
//! An evaluation starts the body in the clip's first pose and velocity (reference-state
//! initialisation), then for each physics step asks the controller for PD targets, steps the
//! physics and scores the new state against the reference at the new time. The score is the
//! sum of per-step rewards; with the paper's 2000 steps the best possible score is 2000.

pub mod env;
pub mod phonology;
pub mod reward;

pub use crate::config::RewardConfig;
use crate::config::{IdentifiedServo, RetargetConfig, RewardTiming, TargetVelocity, Targets};
pub use reward::{BodyState, ReferenceTable, Reward, StepReward, Terms};

use crate::model::body::ServoSpec;
use crate::model::Model;
use crate::motion::Clip;
use crate::sim::{Dynamics, Sim, SimError};
use serde::Serialize;

/// Errors during an evaluation.
#[derive(Debug, thiserror::Error)]
pub enum ImitationError {
    /// The clip's joints are not the model's.
    #[error("clip `{clip}` does not have the model's joints in canonical order; conform it first")]
    ClipMismatch {
        /// Clip name.
        clip: String,
    },
    /// An evaluation needs at least one step.
    #[error("an evaluation needs at least one physics step")]
    NoSteps,
    /// The physics failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The reward does not fit the body.
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// The controller failed.
    #[error("controller `{controller}`: {source}")]
    Controller {
        /// Controller name.
        controller: String,
        /// What went wrong.
        source: ControlError,
    },
}

/// The measured state of a body, as a controller sees it: a simulator's, or a robot's.
#[derive(Clone, Copy, Debug)]
pub struct State<'a> {
    /// Time of the measurement (s).
    pub time: f64,
    /// Control period (s).
    pub dt: f64,
    /// Joint positions (rad), in the model's DoF order.
    pub positions: &'a [f64],
    /// Joint velocities (rad/s).
    pub velocities: &'a [f64],
}

impl Sim {
    /// The simulated body as the reward sees it, with its link poses `links`.
    pub fn body_state<'a>(&'a self, links: &'a [nalgebra::Isometry3<f64>]) -> BodyState<'a> {
        BodyState {
            q: self.positions(),
            qd: self.velocities(),
            links,
        }
    }

    /// The simulated body's state.
    pub fn state(&self) -> State<'_> {
        State {
            time: self.time(),
            dt: self.dt(),
            positions: self.positions(),
            velocities: self.velocities(),
        }
    }

    /// The state its joint states report (late, at their rate, on a robot's body): what a
    /// controller sees.
    pub fn measured_state(&self) -> State<'_> {
        State {
            positions: self.measured_positions(),
            velocities: self.measured_velocities(),
            ..self.state()
        }
    }
}

/// Why a controller could not produce a command.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// The policy network failed to run.
    #[error("inference failed: {0}")]
    Inference(String),
    /// The policy produced an unusable action.
    #[error("action {index} is not a number ({value})")]
    NotANumber {
        /// Index into the action.
        index: usize,
        /// The value.
        value: f32,
    },
}

/// What a controller asks of the PD servos for the next physics step.
#[derive(Clone, Debug)]
pub struct Command {
    /// Target joint positions (rad).
    pub positions: Vec<f64>,
    /// Target joint velocities (rad/s).
    pub velocities: Vec<f64>,
}

impl Command {
    /// A command for `n` joints, all zero.
    pub fn zeros(n: usize) -> Self {
        Command {
            positions: vec![0.0; n],
            velocities: vec![0.0; n],
        }
    }
}

/// A reference motion the controller follows: a clip, or a performance's program of blends
/// and signs.
pub trait Reference {
    /// Reference pose at time `t` into `out`.
    fn pose_into(&self, t: f64, out: &mut [f64]);
    /// Reference velocity at time `t` into `out`.
    fn velocity_into(&self, t: f64, out: &mut [f64]);
    /// The pose of the first keyframe after time `t` into `out`; a reference without
    /// keyframes gives its pose at `t`.
    fn next_keyframe_into(&self, t: f64, out: &mut [f64]) {
        self.pose_into(t, out)
    }
}

impl Reference for Clip {
    fn pose_into(&self, t: f64, out: &mut [f64]) {
        Clip::pose_into(self, t, out)
    }
    fn next_keyframe_into(&self, t: f64, out: &mut [f64]) {
        Clip::next_keyframe_into(self, t, out)
    }
    fn velocity_into(&self, t: f64, out: &mut [f64]) {
        Clip::velocity_into(self, t, out)
    }
}

/// Something that drives the body along a reference.
pub trait Controller {
    /// Short name for reports.
    fn name(&self) -> &str;

    /// Called at the start of an episode.
    fn reset(&mut self) {}

    /// Writes the PD targets for the step that ends at time `t_next` into `out`, given the
    /// body's state now.
    fn command(
        &mut self,
        state: &State,
        reference: &dyn Reference,
        t_next: f64,
        out: &mut Command,
    ) -> Result<(), ControlError>;
}

/// The paper's "ideal retargeting": the PD targets are the reference pose and velocity at the
/// time the step ends (by default; [`RetargetConfig`] also gives the authors' harness: the next
/// keyframe's pose with zero velocity). On a robot's body, with `servo_lead`, each joint's
/// position target is taken that joint's [`servo_leads`] ahead; with `inverse_dynamics` as
/// well, it is the target that makes the robot's servo exert the torque the reference needs.
#[derive(Clone, Debug, Default)]
pub struct Retarget {
    /// Where the targets come from.
    pub config: RetargetConfig,
    /// The distinct leads (s), and the reference pose that far ahead.
    ahead: Vec<(f64, Vec<f64>)>,
    /// Per joint, which of `ahead` its target is taken from (empty: none is).
    from: Vec<Option<usize>>,
    /// The servo's inverse, on a robot's body with `inverse_dynamics` (it replaces the leads).
    inverse: Option<ServoInverse>,
}

/// Half the window (s) over which the reference's acceleration is taken, as the difference
/// of its velocity: one frame of a 60 fps clip, whose velocity is constant within a frame.
const ACCELERATION_HALF_WINDOW_S: f64 = 1.0 / 60.0;

/// The position target at which a robot's PD servo exerts the torque that keeps its joint
/// on the reference. The motor's torque is `kp (u − q) − kd q̇`; the joint needs `τ`, the
/// links' inertia, velocity products and gravity and its rotor's armature along the
/// reference, and `b q̇` more against viscous friction. So `u = q + (kd q̇ + τ + b q̇) / kp`,
/// all at the time the command acts (its latency after it is sent). Without `τ` the servo
/// sags under gravity and overshoots each stop by the torque it lacked; the damping terms
/// are [`servo_leads`]' lag. The motor is asked for no more than its torque limit (a
/// reference faster than the joint can follow would otherwise have it brake, where the
/// reference does, while it is still behind), and the target stays within the joint's
/// limits: past them a robot's controller may refuse it, and the joint would only press on
/// its stop.
///
/// An identified servo ([`IdentifiedServo`]) replaces the description's: its gains scale kp
/// and kd (overall and per class), its round trip is the command's latency; and a robot measured to follow its commands through
/// a first-order lag `T` whatever the load gets `u = q + T q̇`, which that lag turns back
/// into `q`.
#[derive(Clone, Debug)]
struct ServoInverse {
    dynamics: Dynamics,
    /// The kinematic lag (s) of a robot identified as one; `None`: the servo's dynamics.
    kinematic_lag: Option<f64>,
    /// Each joint's stiffness (N·m/rad).
    kp: Vec<f64>,
    /// Each servo's damping toward zero velocity (N·m·s/rad; none if it is fed the target
    /// velocity).
    damping: Vec<f64>,
    /// Each joint's viscous friction (N·m·s/rad).
    viscous: Vec<f64>,
    /// Each motor's torque limit (N·m).
    max_torque: Vec<f64>,
    /// When the command acts, after it is sent (s).
    latency: f64,
    /// Each joint's limits (rad).
    limits: Vec<(f64, f64)>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    before: Vec<f64>,
    tau: Vec<f64>,
}

impl ServoInverse {
    fn new(model: &Model, servo: &ServoSpec, identified: Option<&IdentifiedServo>) -> Self {
        let n = model.ndofs();
        let gain = |d: usize| identified.map_or(1.0, |i| i.factor(model.dofs()[d].class.key()));
        ServoInverse {
            dynamics: Dynamics::new(model, crate::config::SimConfig::default().gravity),
            kinematic_lag: identified.and_then(|i| i.kinematic_lag_s),
            kp: (0..n).map(|d| gain(d) * model.pd(d).kp).collect(),
            damping: (0..n)
                .map(|d| gain(d) * servo_damping(model, servo, d))
                .collect(),
            viscous: (0..n).map(|d| model.pd(d).viscous_friction).collect(),
            max_torque: (0..n).map(|d| model.pd(d).max_torque).collect(),
            latency: identified.map_or(servo.command_latency_s, |i| i.latency_s),
            limits: model.dofs().iter().map(|d| (d.lower, d.upper)).collect(),
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            before: vec![0.0; n],
            tau: vec![0.0; n],
        }
    }

    /// The targets of a command sent at `t` into `positions`.
    fn targets(&mut self, reference: &dyn Reference, t: f64, positions: &mut [f64]) {
        let (t, h) = (t + self.latency, ACCELERATION_HALF_WINDOW_S);
        reference.pose_into(t, positions);
        reference.velocity_into(t, &mut self.qd);
        if let Some(lag) = self.kinematic_lag {
            for (d, p) in positions.iter_mut().enumerate() {
                let (lower, upper) = self.limits[d];
                *p = (*p + lag * self.qd[d]).clamp(lower, upper);
            }
            return;
        }
        reference.velocity_into(t + h, &mut self.qdd);
        reference.velocity_into(t - h, &mut self.before);
        for (a, b) in self.qdd.iter_mut().zip(&self.before) {
            *a = (*a - b) / (2.0 * h);
        }
        self.dynamics
            .torques(positions, &self.qd, &self.qdd, &mut self.tau);
        for (d, p) in positions.iter_mut().enumerate() {
            let (lower, upper) = self.limits[d];
            let max = self.max_torque[d];
            let motor = (self.tau[d] + self.viscous[d] * self.qd[d]).clamp(-max, max);
            *p = (*p + (self.damping[d] * self.qd[d] + motor) / self.kp[d]).clamp(lower, upper);
        }
    }
}

impl Retarget {
    /// Retargeting as `config` says, with no servo lead (a body without a servo).
    pub fn new(config: &RetargetConfig) -> Self {
        Retarget {
            config: config.clone(),
            ahead: Vec::new(),
            from: Vec::new(),
            inverse: None,
        }
    }

    /// Retargeting as `config` says on `model`: on a robot's body, with `config.servo_lead`,
    /// each joint commanded ahead by its servo's lag, and with `config.inverse_dynamics`
    /// through the servo's inverse.
    pub fn for_body(config: &RetargetConfig, model: &Model) -> Self {
        let mut r = Retarget::new(config);
        if !(config.servo_lead && config.targets == Targets::Interpolated) {
            return r;
        }
        if let (true, Some(servo)) = (config.inverse_dynamics, model.servo()) {
            r.inverse = Some(ServoInverse::new(model, servo, config.servo.as_ref()));
            return r;
        }
        let leads = servo_leads(model);
        let mut distinct: Vec<f64> = leads.iter().copied().filter(|&l| l > 0.0).collect();
        distinct.sort_by(f64::total_cmp);
        distinct.dedup();
        r.from = leads
            .iter()
            .map(|l| distinct.iter().position(|d| d == l))
            .collect();
        let n = model.ndofs();
        r.ahead = distinct.into_iter().map(|l| (l, vec![0.0; n])).collect();
        r
    }

    /// Checks `config` against `model`: an identified servo may only name classes the body
    /// has (a misspelt class would otherwise change nothing, silently).
    pub fn check_body(
        config: &RetargetConfig,
        model: &Model,
    ) -> Result<(), crate::config::Invalid> {
        let Some(servo) = &config.servo else {
            return Ok(());
        };
        let known: Vec<&str> = model.gains().keys().map(|c| c.key()).collect();
        match servo.classes.keys().find(|c| !known.contains(&c.as_str())) {
            Some(c) => Err(crate::config::Invalid::new(
                format!("retarget.servo.classes.{c}"),
                format!(
                    "the body `{}` has no class `{c}` (it has {})",
                    model.name,
                    known.join(", ")
                ),
            )),
            None => Ok(()),
        }
    }

    /// Whether the position targets are the reference itself at the step's end (signbot's
    /// ideal retargeting), so that a caller may read them from the reference directly.
    pub fn is_plain(&self) -> bool {
        self.config.targets == Targets::Interpolated
            && self.config.target_velocity == TargetVelocity::Reference
            && self.ahead.is_empty()
            && self.inverse.is_none()
    }
}

/// How far ahead of the reference (s) each joint of a robot's body is commanded so that its
/// servo is on the reference, not behind it: the command's latency, and for a servo that
/// damps toward zero velocity (no velocity feed-forward, as ros2_control's forward position
/// controller drives it) its damping and viscous friction over its stiffness,
/// `(kd + b) / kp`, which is how far a PD servo trails a target moving at constant speed.
/// Empty for a body without a servo (signbot's own). Inertia and gravity are not in it;
/// with `inverse_dynamics` [`Retarget::for_body`] answers all three through the servo's
/// inverse instead.
pub fn servo_leads(model: &Model) -> Vec<f64> {
    let Some(servo) = model.servo() else {
        return Vec::new();
    };
    (0..model.ndofs())
        .map(|d| {
            let pd = model.pd(d);
            servo.command_latency_s + (servo_damping(model, servo, d) + pd.viscous_friction) / pd.kp
        })
        .collect()
}

/// Joint `d`'s servo damping toward zero velocity (N·m·s/rad): its kd, unless the servo is
/// fed the target velocity.
fn servo_damping(model: &Model, servo: &ServoSpec, d: usize) -> f64 {
    if servo.velocity_feedforward {
        0.0
    } else {
        model.pd(d).kd
    }
}

impl Controller for Retarget {
    fn name(&self) -> &str {
        "retarget"
    }

    fn command(
        &mut self,
        state: &State,
        reference: &dyn Reference,
        t_next: f64,
        out: &mut Command,
    ) -> Result<(), ControlError> {
        match (&mut self.inverse, self.config.targets) {
            // The servo's inverse writes every target itself.
            (Some(inverse), _) => inverse.targets(reference, t_next, &mut out.positions),
            (None, Targets::Interpolated) => reference.pose_into(t_next, &mut out.positions),
            // The keyframe after the step's start, as the authors' harness picks it.
            (None, Targets::NextKeyframe) => {
                reference.next_keyframe_into(state.time, &mut out.positions)
            }
        }
        match self.config.target_velocity {
            TargetVelocity::Reference => reference.velocity_into(t_next, &mut out.velocities),
            TargetVelocity::Zero => out.velocities.iter_mut().for_each(|v| *v = 0.0),
        }
        // Each lead's pose once, then each joint from its own.
        for (lead, pose) in &mut self.ahead {
            reference.pose_into(t_next + *lead, pose);
        }
        for (d, from) in self.from.iter().enumerate() {
            if let Some(k) = *from {
                out.positions[d] = self.ahead[k].1[d];
            }
        }
        Ok(())
    }
}

/// Result of an evaluation.
#[derive(Clone, Debug, Serialize)]
pub struct Evaluation {
    /// Clip name.
    pub clip: String,
    /// Controller name.
    pub controller: String,
    /// Sum of per-step rewards.
    pub score: f64,
    /// Physics steps scored.
    pub steps: usize,
    /// Physics rate (Hz).
    pub physics_hz: f64,
    /// Mean of each factor over the steps.
    pub terms: Terms,
    /// Mean of each error over the steps.
    pub errors: Terms,
    /// Lowest per-step reward.
    pub min_reward: f64,
}

/// Runs `controller` on `sim` along `clip` (looped as the clip says) for `steps` physics
/// steps (at least one) and scores it with `reward`.
pub fn evaluate(
    sim: &mut Sim,
    clip: &Clip,
    controller: &mut dyn Controller,
    reward: &Reward,
    steps: usize,
) -> Result<Evaluation, ImitationError> {
    evaluate_traced(sim, clip, controller, reward, steps, &mut |_, _, _| {})
}

/// [`evaluate`], handing each step's index, reward and the simulator after the step to
/// `on_step` as it is scored.
pub fn evaluate_traced(
    sim: &mut Sim,
    clip: &Clip,
    controller: &mut dyn Controller,
    reward: &Reward,
    steps: usize,
    on_step: &mut dyn FnMut(usize, &StepReward, &Sim),
) -> Result<Evaluation, ImitationError> {
    let model = std::sync::Arc::clone(sim.model());
    if steps == 0 {
        return Err(ImitationError::NoSteps);
    }
    let clip = &*reward.reference_clip(clip);
    if !clip.matches(&model) {
        return Err(ImitationError::ClipMismatch {
            clip: clip.name.clone(),
        });
    }
    sim.set_state(&clip.pose(0.0), &clip.velocity(0.0))?;
    sim.reset_clock();
    controller.reset();
    let n = model.ndofs();
    let dt = sim.dt();
    let mut cmd = Command::zeros(n);
    let mut ref_q = vec![0.0; n];
    let mut ref_qd = vec![0.0; n];
    let (mut links, mut ref_links) = (Vec::new(), Vec::new());
    // The reward of the body's current state against the reference at time `t`.
    let mut score_at = |sim: &Sim, t: f64| {
        clip.pose_into(t, &mut ref_q);
        clip.velocity_into(t, &mut ref_qd);
        sim.link_poses_of(reward.links_read(), &mut links);
        reward.score_with(&sim.body_state(&links), &ref_q, &ref_qd, &mut ref_links)
    };
    // Scored before the action (the authors' environment): the state at the step's start
    // against the reference then; else the state after the step against the reference then.
    let before = reward.config().timing == RewardTiming::BeforeStep;
    let (mut score, mut min_reward) = (0.0, f64::INFINITY);
    let mut terms = Terms::default();
    let mut errors = Terms::default();
    for k in 0..steps {
        let t_next = (k + 1) as f64 * dt;
        controller
            .command(&sim.measured_state(), clip, t_next, &mut cmd)
            .map_err(|source| ImitationError::Controller {
                controller: controller.name().into(),
                source,
            })?;
        let scored_before = before.then(|| score_at(sim, k as f64 * dt));
        sim.set_targets(&cmd.positions)?;
        sim.set_target_velocities(&cmd.velocities)?;
        sim.step()?;
        let r = match scored_before {
            Some(r) => r,
            None => score_at(sim, t_next),
        };
        on_step(k, &r, sim);
        terms = terms.add(&r.rewards);
        errors = errors.add(&r.errors);
        score += r.total;
        min_reward = min_reward.min(r.total);
    }
    let mean = 1.0 / steps as f64;
    Ok(Evaluation {
        clip: clip.name.clone(),
        controller: controller.name().into(),
        score,
        steps,
        physics_hz: sim.config().physics_hz,
        terms: terms.scale(mean),
        errors: errors.scale(mean),
        min_reward,
    })
}
