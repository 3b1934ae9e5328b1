//! The imitation environment a policy learns in: observe, act, get the paper's reward.
//!
//! **Observation** (`obs_size = 2 + 4·n` for `n` joints, all f32):
//!
//! | slice | content |
//! |---|---|
//! | `0..2` | `sin 2πφ, cos 2πφ`, φ = phase of the clip at the time the action ends (0..1) |
//! | `2..2+n` | joint positions (rad) |
//! | `2+n..2+2n` | joint velocities (rad/s) |
//! | `2+2n..2+3n` | reference pose when the action ends |
//! | `2+3n..2+4n` | reference pose one policy period later (look-ahead) |
//! | `2+4n..2+4n+hn` | history (`h` = `history`, robots' bodies): the tracking error (measured position − the PD target last commanded) at this and the `h − 1` previous policy periods, newest first |
//! | `2+4n+hn..2+4n+2hn` | the `h` previous actions, newest first |
//!
//! Positions and velocities are what the joint states report ([`Sim::measured_positions`]:
//! late and at the state rate on a robot's body), so the node fills the same observation from
//! a robot's joint states. With `randomise` set, each episode draws the robot anew (gains,
//! armature, friction, link masses, latencies, or a kinematic robot; [`draw_variation`]) and
//! noise is added to what it observes.
//!
//! **Action** (`n` values, clipped to ±1): in `residual` mode (the default) the PD targets
//! are the reference pose plus `action_scale` × action, so an all-zero action is ideal
//! retargeting; in `absolute` mode (the paper's) the targets are the joint ranges' middles
//! plus their half-widths × action. The action is held for `physics_hz / policy_hz` physics
//! steps while the reference keeps moving under it; the step's reward is the mean of the
//! per-physics-step rewards.
//!
//! **Episodes** start at a random physics step of the clip in the reference's pose and
//! velocity (reference-state initialisation; on the step grid the reference is read from a
//! table made once instead of recomputed at every step), end early when the per-step reward falls below `termination_reward`
//! (the body has lost the motion), and are cut at `episode_steps` physics steps (2000, as the
//! paper's). A trained policy is scored by [`super::evaluate`] through a [`PolicyController`],
//! exactly like retargeting: 2000 physics steps from phase 0, no early end.

use super::{
    Command, ControlError, Controller, Reference, ReferenceTable, Retarget, Reward, State,
};
use crate::config::{ActionMode, EnvConfig, Invalid, Randomise, RewardTiming};
use crate::model::Model;
use crate::motion::Clip;
use crate::rng::Rng;
use crate::sim::{Sim, SimError, Variation};
use std::collections::VecDeque;
use std::sync::Arc;

/// Size of the observation for `n` joints and `history` past policy periods.
pub fn obs_size(n: usize, history: usize) -> usize {
    2 + 4 * n + 2 * history * n
}

/// The past a policy with history sees: tracking errors and actions, newest first.
#[derive(Clone, Debug)]
pub struct History {
    steps: usize,
    errors: VecDeque<Vec<f32>>,
    actions: VecDeque<Vec<f32>>,
    /// The PD targets last commanded (the error's reference).
    last_target: Vec<f64>,
}

impl History {
    /// An empty history of `steps` periods for `n` joints.
    pub fn new(steps: usize, n: usize) -> Self {
        History {
            steps,
            errors: VecDeque::from(vec![vec![0.0; n]; steps]),
            actions: VecDeque::from(vec![vec![0.0; n]; steps]),
            last_target: Vec::new(),
        }
    }

    /// Forgets the past: zero errors and actions, no target commanded.
    pub fn clear(&mut self) {
        self.errors
            .iter_mut()
            .chain(&mut self.actions)
            .for_each(|v| v.fill(0.0));
        self.last_target.clear();
    }

    /// Notes the PD targets just commanded.
    pub fn commanded(&mut self, targets: &[f64]) {
        if self.steps > 0 {
            self.last_target.clear();
            self.last_target.extend_from_slice(targets);
        }
    }

    /// Takes the tracking error of `measured` positions now (zero before any command).
    pub fn observe(&mut self, measured: &[f64]) {
        if let Some(mut e) = self.errors.pop_back() {
            for (i, v) in e.iter_mut().enumerate() {
                *v = match self.last_target.get(i) {
                    Some(t) => (measured[i] - t) as f32,
                    None => 0.0,
                };
            }
            self.errors.push_front(e);
        }
    }

    /// Notes the action just taken.
    pub fn acted(&mut self, action: &[f32]) {
        if let Some(mut a) = self.actions.pop_back() {
            a.copy_from_slice(action);
            self.actions.push_front(a);
        }
    }

    /// Writes errors then actions, newest first, into `out` (`2 · steps · n` values).
    pub fn write(&self, out: &mut [f32]) {
        for (o, v) in out
            .iter_mut()
            .zip(self.errors.iter().chain(&self.actions).flatten())
        {
            *o = *v;
        }
    }
}

/// Draws a robot for one episode from `ranges` around `model`'s description: kp and kd
/// apart, armature and friction per actuator class (wider where the class is unpublished),
/// each moving link's mass and centre of mass, and both latencies.
pub fn draw_variation(model: &Model, ranges: &Randomise, rng: &mut Rng) -> Variation {
    let n = model.ndofs();
    let mut v = Variation::none(n);
    let log_uniform = |rng: &mut Rng, g: f64| (g.ln() * (2.0 * rng.uniform() - 1.0)).exp();
    for (class, pd) in model.gains() {
        let g = if pd.published {
            ranges.gains
        } else {
            ranges.unpublished_gains
        };
        let (kp, kd) = (log_uniform(rng, g), log_uniform(rng, g));
        let armature = log_uniform(rng, ranges.armature);
        let friction = ranges.friction * rng.uniform();
        for (d, dof) in model.dofs().iter().enumerate() {
            if dof.class == *class {
                (v.kp[d], v.kd[d], v.armature[d], v.friction[d]) = (kp, kd, armature, friction);
            }
        }
    }
    for d in 0..n {
        v.mass[d] = 1.0 + ranges.mass * (2.0 * rng.uniform() - 1.0);
        v.com[d] = std::array::from_fn(|_| ranges.com_m * (2.0 * rng.uniform() - 1.0));
    }
    let within = |rng: &mut Rng, [lo, hi]: [f64; 2]| lo + (hi - lo) * rng.uniform();
    v.command_latency_s = Some(within(rng, ranges.command_latency_s));
    v.state_latency_s = Some(within(rng, ranges.state_latency_s));
    if rng.uniform() < ranges.kinematic {
        v.kinematic_lag_s = Some(within(rng, ranges.kinematic_lag_s));
    }
    v
}

/// Names of the observation's blocks, for the policy sidecar.
pub const OBS_LAYOUT: [&str; 7] = [
    "phase_sin_cos[2]",
    "q[n]",
    "qd[n]",
    "ref_q[n]",
    "ref_q_lookahead[n]",
    "tracking_error_history[h*n]",
    "action_history[h*n]",
];

/// Writes the observation into `out`: the body's state, the phase `phase` (0..1) of the clip
/// when the coming action ends, and the reference at time `t` (that end) and `t + lookahead`.
pub fn observe(
    state: &State,
    reference: &dyn Reference,
    phase: f64,
    t: f64,
    lookahead: f64,
    out: &mut [f32],
) {
    let n = state.positions.len();
    let a = std::f64::consts::TAU * phase;
    out[0] = a.sin() as f32;
    out[1] = a.cos() as f32;
    let mut r = vec![0.0; n];
    for (o, v) in out[2..2 + n].iter_mut().zip(state.positions) {
        *o = *v as f32;
    }
    for (o, v) in out[2 + n..2 + 2 * n].iter_mut().zip(state.velocities) {
        *o = *v as f32;
    }
    reference.pose_into(t, &mut r);
    for (o, v) in out[2 + 2 * n..2 + 3 * n].iter_mut().zip(&r) {
        *o = *v as f32;
    }
    reference.pose_into(t + lookahead, &mut r);
    for (o, v) in out[2 + 3 * n..2 + 4 * n].iter_mut().zip(&r) {
        *o = *v as f32;
    }
}

/// Phase (0..1) of time `t` in a clip of `duration` seconds.
pub fn phase(t: f64, duration: f64) -> f64 {
    if duration > 0.0 {
        (t / duration).rem_euclid(1.0)
    } else {
        0.0
    }
}

/// The part of the PD targets an action fixes for its whole period: the offset added to the
/// reference (residual mode) or the targets themselves (absolute mode).
pub fn held_targets(model: &Model, config: &EnvConfig, action: &[f32], out: &mut [f64]) {
    for (i, d) in model.dofs().iter().enumerate() {
        let a = (action[i] as f64).clamp(-1.0, 1.0);
        out[i] = match config.action_mode {
            ActionMode::Residual => config.action_scale * a,
            ActionMode::Absolute => 0.5 * (d.lower + d.upper) + 0.5 * (d.upper - d.lower) * a,
        };
    }
}

/// The PD command for one physics step under a held action, given the reference pose and
/// velocity at the step's end.
pub fn physics_command(
    mode: ActionMode,
    held: &[f64],
    ref_q: &[f64],
    ref_qd: &[f64],
    cmd: &mut Command,
) {
    match mode {
        ActionMode::Residual => {
            for ((c, r), h) in cmd.positions.iter_mut().zip(ref_q).zip(held) {
                *c = r + h;
            }
            cmd.velocities.copy_from_slice(ref_qd);
        }
        ActionMode::Absolute => {
            cmd.positions.copy_from_slice(held);
            cmd.velocities.iter_mut().for_each(|v| *v = 0.0);
        }
    }
}

/// What one environment step returned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepResult {
    /// Mean per-physics-step reward over the action.
    pub reward: f64,
    /// The body lost the motion (no bootstrapping).
    pub terminated: bool,
    /// The episode reached its length (bootstrap from the next state).
    pub truncated: bool,
}

/// Why an environment cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    /// A setting is out of range.
    #[error("invalid environment config: {0}")]
    Config(#[from] Invalid),
    /// The clip's columns are not the model's DoFs in order.
    #[error("clip `{clip}` does not have the model's joints in order")]
    ClipMismatch {
        /// The clip.
        clip: String,
    },
}

/// One learning environment: a simulator, a reference clip and the reward.
pub struct Env {
    sim: Sim,
    model: Arc<Model>,
    clip: Clip,
    reward: Reward,
    config: EnvConfig,
    repeat: usize,
    /// Clip time where the episode started.
    t0: f64,
    /// Physics steps into the episode.
    steps: usize,
    held: Vec<f64>,
    cmd: Command,
    ref_q: Vec<f64>,
    ref_qd: Vec<f64>,
    /// The simulated links the reward reads (see [`Reward::links_read`]), and the
    /// reference's.
    links: Vec<nalgebra::Isometry3<f64>>,
    ref_links: Vec<nalgebra::Isometry3<f64>>,
    /// The reference on the physics-step grid, made at the first [`Env::reset_to_step`]:
    /// episodes that start on the grid read it instead of recomputing the reference.
    table: Option<ReferenceTable>,
    /// Grid step where the episode started, when it did start on the grid.
    start_step: Option<usize>,
    /// Ideal retargeting's targets under `config.base` (when not signbot's).
    retarget: Retarget,
    base: Command,
    /// The policy's past, when it has one.
    history: History,
    /// Draws the robot of each episode and the noise on what is observed.
    rng: Rng,
    /// What the policy observes: the joint states, with noise when randomised.
    seen_q: Vec<f64>,
    seen_qd: Vec<f64>,
}

impl Env {
    /// A new environment; `clip` must be in the model's joint order.
    pub fn new(
        sim: Sim,
        mut clip: Clip,
        reward: Reward,
        config: EnvConfig,
    ) -> Result<Self, EnvError> {
        config.validate()?;
        if !clip.matches(sim.model()) {
            return Err(EnvError::ClipMismatch { clip: clip.name });
        }
        let repeat = config.repeat(sim.config().physics_hz)?;
        clip.loop_mode = reward.loop_mode(clip.loop_mode);
        let model = sim.model().clone();
        let retarget = Retarget::for_body(&config.base, &model);
        let n = model.ndofs();
        Ok(Env {
            sim,
            model,
            clip,
            reward,
            repeat,
            t0: 0.0,
            steps: 0,
            held: vec![0.0; n],
            cmd: Command::zeros(n),
            ref_q: vec![0.0; n],
            ref_qd: vec![0.0; n],
            links: Vec::new(),
            ref_links: Vec::new(),
            table: None,
            start_step: None,
            retarget,
            base: Command::zeros(n),
            history: History::new(config.history, n),
            rng: Rng::new(0),
            seen_q: vec![0.0; n],
            seen_qd: vec![0.0; n],
            config,
        })
    }

    /// Seeds the draws of randomised episodes and observation noise.
    pub fn seed(&mut self, seed: u64) {
        self.rng = Rng::new(seed);
    }

    /// Observation size.
    pub fn obs_size(&self) -> usize {
        obs_size(self.model.ndofs(), self.config.history)
    }

    /// Action size.
    pub fn action_size(&self) -> usize {
        self.model.ndofs()
    }

    /// Seconds one action lasts.
    pub fn action_dt(&self) -> f64 {
        self.repeat as f64 * self.sim.dt()
    }

    /// Physics steps per action.
    pub fn repeat(&self) -> usize {
        self.repeat
    }

    /// The simulator.
    pub fn sim(&self) -> &Sim {
        &self.sim
    }

    fn time(&self) -> f64 {
        // Counted in steps, not summed, so the times are exactly the evaluator's.
        match self.start_step {
            Some(k) => (k + self.steps) as f64 * self.sim.dt(),
            None => self.t0 + self.steps as f64 * self.sim.dt(),
        }
    }

    /// Physics steps in one pass of the clip: the episode starts [`Env::reset_to_step`] takes.
    pub fn clip_steps(&self) -> usize {
        ((self.clip.duration() / self.sim.dt()).floor() as usize).max(1)
    }

    /// Starts an episode at clip time `t0` in the reference's state.
    pub fn reset(&mut self, t0: f64) -> Result<(), SimError> {
        self.start_step = None;
        self.start(t0)
    }

    /// Starts an episode at clip time `k · dt` (k below [`Env::clip_steps`]), in the
    /// reference's state. Such episodes score every step from a table of the reference on the
    /// physics-step grid, made at the first call: the same rewards, without recomputing the
    /// reference's kinematics at every step.
    pub fn reset_to_step(&mut self, k: usize) -> Result<(), SimError> {
        if self.table.is_none() {
            let rows = self.clip_steps() + self.config.episode_steps;
            self.table = Some(self.reward.reference_table(&self.clip, self.sim.dt(), rows));
        }
        self.start_step = Some(k);
        self.start(k as f64 * self.sim.dt())
    }

    fn start(&mut self, t0: f64) -> Result<(), SimError> {
        self.t0 = t0;
        self.steps = 0;
        if let Some(ranges) = &self.config.randomise {
            let v = draw_variation(&self.model, ranges, &mut self.rng);
            self.sim.vary(&v)?;
        }
        self.sim
            .set_state(&self.clip.pose(t0), &self.clip.velocity(t0))?;
        self.sim.reset_clock();
        self.history.clear();
        self.see();
        Ok(())
    }

    /// Takes what the policy observes from the joint states, with noise when randomised, and
    /// its tracking error.
    fn see(&mut self) {
        self.seen_q.copy_from_slice(self.sim.measured_positions());
        self.seen_qd.copy_from_slice(self.sim.measured_velocities());
        if let Some(r) = &self.config.randomise {
            for (q, qd) in self.seen_q.iter_mut().zip(&mut self.seen_qd) {
                *q += r.position_noise * self.rng.normal();
                *qd += r.velocity_noise * self.rng.normal();
            }
        }
        self.history.observe(&self.seen_q);
    }

    /// The observation of the current state.
    pub fn observe(&self, out: &mut [f32]) {
        let (t, h) = (self.time() + self.action_dt(), self.action_dt());
        let state = State {
            time: self.time(),
            dt: self.sim.dt(),
            positions: &self.seen_q,
            velocities: &self.seen_qd,
        };
        observe(
            &state,
            &self.clip,
            phase(t, self.clip.duration()),
            t,
            h,
            out,
        );
        self.history
            .write(&mut out[obs_size(self.model.ndofs(), 0)..]);
    }

    /// Applies `action` for one policy period.
    pub fn step(&mut self, action: &[f32]) -> Result<StepResult, SimError> {
        held_targets(&self.model, &self.config, action, &mut self.held);
        let before = self.reward.config().timing == RewardTiming::BeforeStep;
        let (mut total, mut lowest) = (0.0, f64::INFINITY);
        for _ in 0..self.repeat {
            // Scored before the action (the authors' environment): the state now against the
            // reference now.
            let scored_before = if before { Some(self.score_now()) } else { None };
            let t_start = self.time();
            self.steps += 1;
            self.targets(t_start);
            self.sim.set_targets(&self.cmd.positions)?;
            self.sim.set_target_velocities(&self.cmd.velocities)?;
            self.history.commanded(&self.cmd.positions);
            self.sim.step()?;
            let r = match scored_before {
                Some(r) => r,
                None => self.score_now(),
            };
            total += r;
            lowest = lowest.min(r);
        }
        self.history.acted(action);
        self.see();
        Ok(StepResult {
            reward: total / self.repeat as f64,
            terminated: lowest < self.config.termination_reward,
            truncated: self.steps >= self.config.episode_steps,
        })
    }

    /// The row of the reference table for the current time, if the episode started on the
    /// grid and the table reaches that far.
    fn row(&self) -> Option<usize> {
        match (&self.table, self.start_step) {
            (Some(table), Some(k)) if k + self.steps < table.len() => Some(k + self.steps),
            _ => None,
        }
    }

    /// The reward of the current state against the reference at the current time.
    fn score_now(&mut self) -> f64 {
        self.sim
            .link_poses_of(self.reward.links_read(), &mut self.links);
        let body = self.sim.body_state(&self.links);
        match (self.row(), &self.table) {
            (Some(i), Some(table)) => self.reward.step_from_table(&body, table, i).total,
            _ => {
                let t = self.time();
                self.clip.pose_into(t, &mut self.ref_q);
                self.clip.velocity_into(t, &mut self.ref_qd);
                self.reward
                    .score_with(&body, &self.ref_q, &self.ref_qd, &mut self.ref_links)
                    .total
            }
        }
    }

    /// PD targets for the step from `t_start` to the current time: the held action on
    /// ideal retargeting's targets (`config.base`).
    fn targets(&mut self, t_start: f64) {
        let t = self.time();
        if !self.retarget.is_plain() {
            let state = State {
                time: t_start,
                dt: self.sim.dt(),
                positions: self.sim.positions(),
                velocities: self.sim.velocities(),
            };
            // Retarget never fails.
            let _ = self.retarget.command(&state, &self.clip, t, &mut self.base);
            let (q, qd) = (&self.base.positions, &self.base.velocities);
            physics_command(self.config.action_mode, &self.held, q, qd, &mut self.cmd);
            return;
        }
        let (ref_q, ref_qd) = match (self.row(), &self.table) {
            (Some(i), Some(table)) => (table.pose(i), table.velocity(i)),
            _ => {
                self.clip.pose_into(t, &mut self.ref_q);
                self.clip.velocity_into(t, &mut self.ref_qd);
                (&self.ref_q[..], &self.ref_qd[..])
            }
        };
        physics_command(
            self.config.action_mode,
            &self.held,
            ref_q,
            ref_qd,
            &mut self.cmd,
        );
    }
}

/// Something that maps an observation to an action: the training network or an ONNX file.
pub trait Actor {
    /// Writes the deterministic action for `obs` into `action`.
    fn act(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), ControlError>;
}

impl<F: FnMut(&[f32], &mut [f32])> Actor for F {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), ControlError> {
        self(obs, action);
        Ok(())
    }
}

/// Runs a policy as a [`Controller`] with the environment's conventions: a new action every
/// `repeat` physics steps, held while the reference moves under it. `start` is the time at
/// which the clip's time is zero, so a performer can play a policy inside a longer program.
pub struct PolicyController<A> {
    actor: A,
    config: EnvConfig,
    model: Arc<Model>,
    duration: f64,
    start: f64,
    repeat: usize,
    steps: usize,
    obs: Vec<f32>,
    action: Vec<f32>,
    held: Vec<f64>,
    /// Ideal retargeting's targets, which a residual action is added to.
    retarget: Retarget,
    base: Command,
    history: History,
}

impl<A: Actor> PolicyController<A> {
    /// A controller for a clip of `duration` seconds whose time zero is at `start`.
    pub fn new(
        actor: A,
        config: &EnvConfig,
        model: &Arc<Model>,
        physics_hz: f64,
        duration: f64,
        start: f64,
    ) -> Result<Self, Invalid> {
        config.validate()?;
        let n = model.ndofs();
        Ok(PolicyController {
            actor,
            config: config.clone(),
            model: Arc::clone(model),
            duration,
            start,
            repeat: config.repeat(physics_hz)?,
            steps: 0,
            obs: vec![0.0; obs_size(n, config.history)],
            action: vec![0.0; n],
            held: vec![0.0; n],
            retarget: Retarget::for_body(&config.base, model),
            base: Command::zeros(n),
            history: History::new(config.history, n),
        })
    }

    /// The actor.
    pub fn actor(&self) -> &A {
        &self.actor
    }

    /// True if the next [`Controller::command`] call runs the actor (a new action).
    pub fn acts_next(&self) -> bool {
        self.steps.is_multiple_of(self.repeat)
    }
}

impl<A: Actor> Controller for PolicyController<A> {
    fn name(&self) -> &str {
        "policy"
    }

    fn reset(&mut self) {
        self.steps = 0;
        self.history.clear();
    }

    fn command(
        &mut self,
        state: &State,
        reference: &dyn Reference,
        t_next: f64,
        out: &mut Command,
    ) -> Result<(), ControlError> {
        if self.steps.is_multiple_of(self.repeat) {
            let h = self.repeat as f64 * state.dt;
            let t = t_next - state.dt + h;
            observe(
                state,
                reference,
                phase(t - self.start, self.duration),
                t,
                h,
                &mut self.obs,
            );
            self.history.observe(state.positions);
            let n = self.model.ndofs();
            self.history.write(&mut self.obs[obs_size(n, 0)..]);
            self.actor.act(&self.obs, &mut self.action)?;
            if let Some(index) = self.action.iter().position(|a| !a.is_finite()) {
                return Err(ControlError::NotANumber {
                    index,
                    value: self.action[index],
                });
            }
            held_targets(&self.model, &self.config, &self.action, &mut self.held);
            self.history.acted(&self.action);
        }
        self.steps += 1;
        self.retarget
            .command(state, reference, t_next, &mut self.base)?;
        physics_command(
            self.config.action_mode,
            &self.held,
            &self.base.positions,
            &self.base.velocities,
            out,
        );
        self.history.commanded(&out.positions);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::imitation::{evaluate, Retarget, RewardConfig, State};
    use crate::motion::demo;
    use crate::sim::SimConfig;

    fn parts() -> (Arc<Model>, Sim, Clip, Reward) {
        let model = std::sync::Arc::new(Model::signbot());
        let sim = Sim::new(&model, &SimConfig::default()).unwrap();
        let clip = demo::wave(&model);
        let reward = Reward::new(&model, &RewardConfig::default()).unwrap();
        (model, sim, clip, reward)
    }

    /// The G1 swinging its arms: a robot's body (its description has a servo).
    fn g1_swing() -> (Arc<Model>, Clip) {
        let model = Arc::new(Model::body("g1").unwrap());
        let frames = (0..60)
            .map(|i| {
                let p = std::f64::consts::TAU * i as f64 / 60.0;
                let mut q = model.zero_pose();
                for (name, a) in [
                    ("right_elbow_joint", 0.6),
                    ("right_shoulder_pitch_joint", -0.4),
                    ("left_elbow_joint", 0.3),
                ] {
                    let d = model.dof(name).unwrap();
                    q[d] = model.dofs()[d].clamp(0.5 + a * p.sin());
                }
                q
            })
            .collect();
        let clip = Clip::new(
            "swing",
            30.0,
            crate::motion::LoopMode::Wrap,
            model.dof_names(),
            frames,
            "test",
        )
        .unwrap();
        (model, clip)
    }

    /// A deterministic actor whose actions depend on what it observes.
    fn actor(obs: &[f32], action: &mut [f32]) {
        let sum: f32 = obs.iter().sum();
        for (i, a) in action.iter_mut().enumerate() {
            *a = (0.01 * sum + i as f32).sin();
        }
    }

    #[test]
    fn the_node_observes_a_robot_as_training_did_history_included() {
        let (model, clip) = g1_swing();
        let n = model.ndofs();
        let config = EnvConfig {
            history: 3,
            ..EnvConfig::default()
        };
        let reward = || Reward::new(&model, &RewardConfig::default()).unwrap();
        let sim = || Sim::new(&model, &SimConfig::default()).unwrap();
        let mut env = Env::new(sim(), clip.clone(), reward(), config.clone()).unwrap();
        assert_eq!(env.obs_size(), 2 + 4 * n + 2 * 3 * n);
        env.reset(0.0).unwrap();
        let (mut trained, mut obs, mut action) =
            (Vec::new(), vec![0.0; env.obs_size()], vec![0.0; n]);
        for _ in 0..6 {
            env.observe(&mut obs);
            trained.push(obs.clone());
            actor(&obs, &mut action);
            env.step(&action).unwrap();
        }
        // The same actor as the node runs it: a controller fed the simulator's joint states.
        let seen = std::cell::RefCell::new(Vec::new());
        let recording = |o: &[f32], a: &mut [f32]| {
            seen.borrow_mut().push(o.to_vec());
            actor(o, a)
        };
        let mut c =
            PolicyController::new(recording, &config, &model, 240.0, clip.duration(), 0.0).unwrap();
        evaluate(&mut sim(), &clip, &mut c, &reward(), 6 * env.repeat()).unwrap();
        let seen = seen.into_inner();
        assert_eq!(seen.len(), 6);
        let past = obs_size(n, 0);
        for (k, (a, b)) in trained.iter().zip(&seen).enumerate() {
            let worst = a
                .iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f32::max);
            assert!(worst < 1e-6, "observation {k} differs by {worst}");
        }
        // By the third action the history holds the errors and both earlier actions.
        let h = &seen[2][past..];
        assert!(h[..n].iter().any(|e| e.abs() > 1e-4), "no tracking error");
        let mut first = vec![0.0; n];
        actor(&seen[0], &mut first);
        assert_eq!(
            &h[3 * n + n..3 * n + 2 * n],
            &first[..],
            "the action two periods back"
        );
        assert!(
            h[3 * n + 2 * n..].iter().all(|a| *a == 0.0),
            "no third action yet"
        );
    }

    #[test]
    fn randomised_episodes_draw_robots_within_their_ranges() {
        let (model, _) = g1_swing();
        let ranges = Randomise::default();
        let mut rng = Rng::new(3);
        let draws: Vec<Variation> = (0..200)
            .map(|_| draw_variation(&model, &ranges, &mut rng))
            .collect();
        let finger = model.dof("right_hand_index_0_joint").unwrap();
        let elbow = model.dof("right_elbow_joint").unwrap();
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for v in &draws {
            for d in 0..model.ndofs() {
                let g = if model.pd(d).published {
                    ranges.gains
                } else {
                    ranges.unpublished_gains
                };
                assert!(v.kp[d] >= 1.0 / g - 1e-12 && v.kp[d] <= g + 1e-12);
                assert!((v.mass[d] - 1.0).abs() <= ranges.mass + 1e-12);
                assert!(v.com[d].iter().all(|c| c.abs() <= ranges.com_m));
            }
            let l = v.command_latency_s.unwrap();
            assert!((0.0..=0.03).contains(&l));
            (lo, hi) = (lo.min(v.kp[elbow]), hi.max(v.kp[elbow]));
        }
        // The draws span the range: a stiff and a soft robot both occur.
        assert!(lo < 0.5 && hi > 2.0, "elbow kp factors {lo}..{hi}");
        // About half of the robots are kinematic, each with a lag in its range.
        let kinematic: Vec<f64> = draws.iter().filter_map(|v| v.kinematic_lag_s).collect();
        assert!(
            (70..=130).contains(&kinematic.len()),
            "{} kinematic robots in 200",
            kinematic.len()
        );
        assert!(kinematic.iter().all(|l| (0.0..=0.03).contains(l)));
        // Hands are unpublished: their gains go wider than the arm's ever can.
        assert!(draws.iter().any(|v| v.kp[finger] > ranges.gains));
        // One class, one draw: both elbows vary together.
        let left = model.dof("left_elbow_joint").unwrap();
        assert!(draws.iter().all(|v| v.kp[left] == v.kp[elbow]));
    }

    #[test]
    fn the_authors_harness_holds_keyframe_targets_and_scores_before_the_action() {
        use crate::config::{RetargetConfig, RewardTiming, TargetVelocity, Targets};
        let (model, mut sim, clip, _) = parts();
        let harness = RetargetConfig {
            targets: Targets::NextKeyframe,
            target_velocity: TargetVelocity::Zero,
            servo_lead: false,
            inverse_dynamics: false,
            servo: None,
        };
        // At 240 Hz and the wave's frame rate, one keyframe target per 240/fps steps.
        let per_frame = (240.0 / clip.fps).round() as usize;
        let mut ctl = Retarget::new(&harness);
        let mut cmd = Command::zeros(model.ndofs());
        let mut targets = Vec::new();
        for k in 0..3 * per_frame {
            let (t, dt) = (k as f64 / 240.0, 1.0 / 240.0);
            let q = clip.pose(t);
            let state = State {
                time: t,
                dt,
                positions: &q,
                velocities: &q,
            };
            ctl.command(&state, &clip, t + dt, &mut cmd).unwrap();
            assert!(cmd.velocities.iter().all(|v| *v == 0.0));
            targets.push(cmd.positions.clone());
        }
        for (k, target) in targets.iter().enumerate() {
            let frame = &clip.frames[k / per_frame + 1];
            assert_eq!(target, frame, "step {k} aims at the next keyframe");
        }
        // Scored before the action, the first step is the reference itself: exactly 1.
        let reward_at = |timing| {
            let cfg = RewardConfig {
                timing,
                ..RewardConfig::default()
            };
            let r = Reward::new(&model, &cfg).unwrap();
            let mut sim = Sim::new(&model, &SimConfig::default()).unwrap();
            evaluate(&mut sim, &clip, &mut Retarget::new(&harness), &r, 1)
                .unwrap()
                .score
        };
        assert_eq!(reward_at(RewardTiming::BeforeStep), 1.0);
        assert!(reward_at(RewardTiming::AfterStep) < 1.0);
        // A residual policy on the harness's targets, untrained, is exactly its retargeting.
        let cfg = EnvConfig {
            base: harness.clone(),
            ..EnvConfig::default()
        };
        let zero = |_: &[f32], a: &mut [f32]| a.iter_mut().for_each(|x| *x = 0.0);
        let mut c = PolicyController::new(zero, &cfg, &model, 240.0, clip.duration(), 0.0).unwrap();
        let r = Reward::new(&model, &RewardConfig::default()).unwrap();
        let by_policy = evaluate(&mut sim, &clip, &mut c, &r, 480).unwrap();
        let by_retarget = evaluate(&mut sim, &clip, &mut Retarget::new(&harness), &r, 480).unwrap();
        assert_eq!(by_policy.score, by_retarget.score);
        // Over a whole evaluation the harness tracks worse than signbot's targets.
        let r = Reward::new(&model, &RewardConfig::default()).unwrap();
        let ours = evaluate(&mut sim, &clip, &mut Retarget::default(), &r, 480).unwrap();
        let theirs = evaluate(&mut sim, &clip, &mut Retarget::new(&harness), &r, 480).unwrap();
        assert!(
            theirs.score < ours.score - 1.0,
            "{} vs {}",
            theirs.score,
            ours.score
        );
    }

    #[test]
    fn a_zero_residual_policy_is_exactly_ideal_retargeting() {
        let (model, mut sim, clip, reward) = parts();
        let retarget = evaluate(&mut sim, &clip, &mut Retarget::default(), &reward, 480).unwrap();
        let zero = |_: &[f32], a: &mut [f32]| a.iter_mut().for_each(|x| *x = 0.0);
        let cfg = EnvConfig::default();
        let mut c = PolicyController::new(zero, &cfg, &model, 240.0, clip.duration(), 0.0).unwrap();
        let policy = evaluate(&mut sim, &clip, &mut c, &reward, 480).unwrap();
        assert_eq!(policy.score, retarget.score);
        // A non-zero residual changes the motion.
        let push = |_: &[f32], a: &mut [f32]| a.iter_mut().for_each(|x| *x = 0.5);
        let mut c = PolicyController::new(push, &cfg, &model, 240.0, clip.duration(), 0.0).unwrap();
        let pushed = evaluate(&mut sim, &clip, &mut c, &reward, 480).unwrap();
        assert!(
            pushed.score < retarget.score - 1.0,
            "{} vs {}",
            pushed.score,
            retarget.score
        );
    }

    #[test]
    fn the_environment_and_the_controller_agree_step_for_step() {
        let (model, sim, clip, reward) = parts();
        let cfg = EnvConfig {
            termination_reward: 0.0,
            ..EnvConfig::default()
        };
        // An action that depends on the observation, so both paths must observe the same.
        let actor = |o: &[f32], a: &mut [f32]| {
            for (i, x) in a.iter_mut().enumerate() {
                *x = (o[2 + i] * 3.0 + o[0]).sin() * 0.3;
            }
        };
        let mut env = Env::new(sim, clip.clone(), reward.clone(), cfg.clone()).unwrap();
        env.reset(0.0).unwrap();
        let (mut obs, mut act) = (vec![0.0; env.obs_size()], vec![0.0; env.action_size()]);
        let mut by_env = 0.0;
        let a = actor;
        for _ in 0..60 {
            env.observe(&mut obs);
            a(&obs, &mut act);
            by_env += env.step(&act).unwrap().reward * env.repeat() as f64;
        }
        let mut sim = Sim::new(&model, &SimConfig::default()).unwrap();
        let mut c =
            PolicyController::new(actor, &cfg, &model, 240.0, clip.duration(), 0.0).unwrap();
        let by_controller = evaluate(&mut sim, &clip, &mut c, &reward, 60 * 8)
            .unwrap()
            .score;
        assert!(
            (by_env - by_controller).abs() < 1e-9,
            "{by_env} vs {by_controller}"
        );
    }

    #[test]
    fn observations_follow_the_documented_layout() {
        let (model, sim, clip, reward) = parts();
        let n = model.ndofs();
        let mut env = Env::new(sim, clip.clone(), reward, EnvConfig::default()).unwrap();
        env.reset(0.3).unwrap();
        let mut obs = vec![0.0; obs_size(n, 0)];
        env.observe(&mut obs);
        let h = env.action_dt();
        let ph = std::f64::consts::TAU * phase(0.3 + h, clip.duration());
        assert!((obs[0] as f64 - ph.sin()).abs() < 1e-6 && (obs[1] as f64 - ph.cos()).abs() < 1e-6);
        let (q, qd) = (clip.pose(0.3), clip.velocity(0.3));
        let (r1, r2) = (clip.pose(0.3 + h), clip.pose(0.3 + 2.0 * h));
        for i in 0..n {
            assert!((obs[2 + i] as f64 - q[i]).abs() < 1e-6);
            assert!((obs[2 + n + i] as f64 - qd[i]).abs() < 1e-4);
            assert!((obs[2 + 2 * n + i] as f64 - r1[i]).abs() < 1e-6);
            assert!((obs[2 + 3 * n + i] as f64 - r2[i]).abs() < 1e-6);
        }
    }

    #[test]
    fn absolute_actions_span_the_joint_ranges_and_residuals_are_scaled() {
        let model = std::sync::Arc::new(Model::signbot());
        let n = model.ndofs();
        let mut out = vec![0.0; n];
        let abs = EnvConfig {
            action_mode: ActionMode::Absolute,
            ..EnvConfig::default()
        };
        held_targets(&model, &abs, &vec![1.0; n], &mut out);
        assert!(model
            .dofs()
            .iter()
            .zip(&out)
            .all(|(d, v)| (v - d.upper).abs() < 1e-12));
        held_targets(&model, &abs, &vec![-7.0; n], &mut out);
        assert!(model
            .dofs()
            .iter()
            .zip(&out)
            .all(|(d, v)| (v - d.lower).abs() < 1e-12));
        let res = EnvConfig::default();
        held_targets(&model, &res, &vec![0.5; n], &mut out);
        assert!(out
            .iter()
            .all(|v| (v - 0.5 * res.action_scale).abs() < 1e-12));
    }

    #[test]
    fn episodes_end_early_when_the_body_loses_the_motion() {
        let (_, sim, clip, reward) = parts();
        let cfg = EnvConfig {
            action_scale: 0.5,
            ..EnvConfig::default()
        };
        let mut env = Env::new(sim, clip, reward, cfg).unwrap();
        env.reset(0.0).unwrap();
        let act = vec![1.0; env.action_size()];
        let mut ended = false;
        for _ in 0..30 {
            let r = env.step(&act).unwrap();
            if r.terminated {
                ended = true;
                break;
            }
        }
        assert!(
            ended,
            "a full-scale residual on every joint loses the motion"
        );
        assert!(EnvConfig {
            policy_hz: 70.0,
            ..EnvConfig::default()
        }
        .repeat(240.0)
        .unwrap_err()
        .field
        .contains("policy_hz"));
        assert!(EnvConfig {
            action_scale: 0.0,
            ..EnvConfig::default()
        }
        .validate()
        .unwrap_err()
        .field
        .contains("action_scale"));
    }
}
