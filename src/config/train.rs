//! Settings of learning a sign (`signbot train`): PPO, named as in stable-baselines3, and
//! the imitation environment.

use super::{require, Invalid, RetargetConfig};
use serde::{Deserialize, Serialize};

/// Everything a training run is configured with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// PPO.
    pub ppo: PpoConfig,
    /// The environment.
    pub env: EnvConfig,
    /// Environment steps (policy actions, all workers together) to train for, at most: the
    /// warm-up rollout plus as many whole updates as fit (at least one).
    pub total_timesteps: u64,
    /// Worker threads, each with its own environment.
    pub n_envs: usize,
    /// Seed.
    pub seed: u64,
    /// Evaluate (and keep the best agent) every this many updates.
    pub eval_every: usize,
    /// How a robot's body trains (one whose description has a `servo`), on top of `env`:
    /// signbot's own body learns its one plant, as the paper's did.
    pub robots: RobotTraining,
}

/// Training on a robot's body: a history the policy can tell the robot from, and a
/// different robot every episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotTraining {
    /// Past policy periods the observation holds (tracking errors and actions).
    pub history: usize,
    /// Radians per unit of action (residual mode): a robot's servo lags its command further
    /// than signbot's PD, and the policy leads it by more.
    pub action_scale: f64,
    /// Domain randomisation per episode.
    pub randomise: Randomise,
}

impl Default for RobotTraining {
    fn default() -> Self {
        RobotTraining {
            history: 3,
            action_scale: 0.1,
            randomise: Randomise::default(),
        }
    }
}

/// Ranges a robot's dynamics are drawn from at the start of each episode (factors apply to
/// the body description's values; a factor `g` means log-uniform in `[1/g, g]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Randomise {
    /// Factor range of kp and of kd (drawn apart, per actuator class).
    pub gains: f64,
    /// The same for classes whose values nothing published backs (`published: false`).
    pub unpublished_gains: f64,
    /// Factor range of the armature, per class.
    pub armature: f64,
    /// Friction is scaled by a factor uniform in `[0, friction]`, per class.
    pub friction: f64,
    /// Each moving link's mass and inertia scaled by `1 ± mass` (uniform).
    pub mass: f64,
    /// Each moving link's centre of mass shifted by up to this (m) along each axis.
    pub com_m: f64,
    /// Command latency, uniform in this range (s).
    pub command_latency_s: [f64; 2],
    /// Joint-state latency, uniform in this range (s).
    pub state_latency_s: [f64; 2],
    /// Share of episodes (0..1) on a kinematic robot: its joints follow their commands
    /// through a first-order lag, with no dynamics (a stiff position-controlled robot; the
    /// dynamics' draws above do not apply, the latencies do).
    pub kinematic: f64,
    /// That lag's time constant, uniform in this range (s).
    pub kinematic_lag_s: [f64; 2],
    /// Standard deviation of the noise on observed joint positions (rad).
    pub position_noise: f64,
    /// Standard deviation of the noise on observed joint velocities (rad/s).
    pub velocity_noise: f64,
}

impl Default for Randomise {
    fn default() -> Self {
        Randomise {
            gains: 3.0,
            unpublished_gains: 4.0,
            armature: 2.0,
            friction: 2.0,
            mass: 0.15,
            com_m: 0.01,
            command_latency_s: [0.0, 0.03],
            state_latency_s: [0.0, 0.03],
            kinematic: 0.5,
            kinematic_lag_s: [0.0, 0.03],
            position_noise: 0.002,
            velocity_noise: 0.05,
        }
    }
}

impl Randomise {
    /// Checks the values; the error names the field.
    pub fn validate(&self) -> Result<(), Invalid> {
        let f = |k: &str| format!("train.robots.randomise.{k}");
        for (k, v) in [
            ("gains", self.gains),
            ("unpublished_gains", self.unpublished_gains),
            ("armature", self.armature),
        ] {
            require(v.is_finite() && v >= 1.0, &f(k), || {
                format!("is a factor range, at least 1, got {v}")
            })?;
        }
        for (k, v, hi) in [
            ("friction", self.friction, 100.0),
            ("mass", self.mass, 0.9),
            ("com_m", self.com_m, 0.5),
            ("kinematic", self.kinematic, 1.0),
            ("position_noise", self.position_noise, 1.0),
            ("velocity_noise", self.velocity_noise, 100.0),
        ] {
            require(v.is_finite() && (0.0..=hi).contains(&v), &f(k), || {
                format!("must be within 0 and {hi}, got {v}")
            })?;
        }
        for (k, [lo, hi]) in [
            ("command_latency_s", self.command_latency_s),
            ("state_latency_s", self.state_latency_s),
            ("kinematic_lag_s", self.kinematic_lag_s),
        ] {
            require(0.0 <= lo && lo <= hi && hi <= 1.0, &f(k), || {
                format!("must be [low, high] within 0 and 1 s, got [{lo}, {hi}]")
            })?;
        }
        Ok(())
    }
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            ppo: PpoConfig::default(),
            env: EnvConfig::default(),
            total_timesteps: 2_000_000,
            n_envs: 2,
            seed: 0,
            eval_every: 5,
            robots: RobotTraining::default(),
        }
    }
}

impl TrainConfig {
    /// Reads a training config (YAML; every field optional).
    pub fn from_yaml(text: &str, origin: &str) -> Result<Self, super::ConfigError> {
        let c: TrainConfig = crate::file::parse_yaml(text, origin)?;
        c.validate()
            .map_err(|e| super::ConfigError::invalid(origin, e))?;
        Ok(c)
    }

    /// Checks the values; the error names the field (`train.…`).
    pub fn validate(&self) -> Result<(), Invalid> {
        self.ppo.validate()?;
        self.env.validate()?;
        self.robots.randomise.validate()?;
        require(
            self.robots.action_scale.is_finite() && self.robots.action_scale > 0.0,
            "train.robots.action_scale",
            || format!("must be positive, got {}", self.robots.action_scale),
        )?;
        require(self.robots.history <= 16, "train.robots.history", || {
            format!(
                "must be at most 16 policy periods, got {}",
                self.robots.history
            )
        })?;
        require((1..=64).contains(&self.n_envs), "train.n_envs", || {
            format!("must be 1..=64, got {}", self.n_envs)
        })?;
        require(self.eval_every >= 1, "train.eval_every", || {
            "must be at least 1".into()
        })?;
        // A run is a warm-up rollout (observation statistics) and at least one update.
        let rollout = self.ppo.n_steps as u64 * self.n_envs as u64;
        require(
            self.total_timesteps >= 2 * rollout,
            "train.total_timesteps",
            || {
                format!(
                    "must be at least {} (a warm-up rollout and one update, each n_steps × \
                     n_envs = {rollout} samples), got {}",
                    2 * rollout,
                    self.total_timesteps
                )
            },
        )
    }
}

/// How actions become PD targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ActionMode {
    /// Target = reference + scale × action.
    Residual,
    /// Target = joint-range middle + half-width × action.
    Absolute,
}

/// Environment settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// Actions per second (the physics rate must be a multiple).
    pub policy_hz: f64,
    /// Residual or absolute actions.
    pub action_mode: ActionMode,
    /// Radians per unit of action in residual mode.
    pub action_scale: f64,
    /// Physics steps per episode.
    pub episode_steps: usize,
    /// A per-step reward below this ends the episode.
    pub termination_reward: f64,
    /// The PD targets a residual action is added to: ideal retargeting's, made as this says
    /// (signbot's by default; `config/paper.yaml`: the authors' harness, like its `retarget`).
    pub base: RetargetConfig,
    /// Past policy periods the observation holds (see [`crate::imitation::env`]); set from
    /// `train.robots` for a robot's body.
    #[serde(skip_serializing_if = "is_zero")]
    pub history: usize,
    /// Domain randomisation per episode; set from `train.robots` for a robot's body.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub randomise: Option<Randomise>,
}

fn is_zero(v: &usize) -> bool {
    *v == 0
}

impl Default for EnvConfig {
    fn default() -> Self {
        EnvConfig {
            policy_hz: 30.0,
            action_mode: ActionMode::Residual,
            action_scale: 0.05,
            episode_steps: 2000,
            termination_reward: 0.3,
            base: RetargetConfig::default(),
            history: 0,
            randomise: None,
        }
    }
}

impl EnvConfig {
    /// Physics steps per action.
    pub fn repeat(&self, physics_hz: f64) -> Result<usize, Invalid> {
        let r = physics_hz / self.policy_hz;
        require(
            self.policy_hz > 0.0 && r >= 1.0 && (r - r.round()).abs() < 1e-9,
            "train.env.policy_hz",
            || {
                format!(
                    "{} must divide the physics rate {physics_hz}",
                    self.policy_hz
                )
            },
        )?;
        Ok(r.round() as usize)
    }

    /// Checks the values; the error names the field.
    pub fn validate(&self) -> Result<(), Invalid> {
        require(
            self.action_scale.is_finite() && self.action_scale > 0.0,
            "train.env.action_scale",
            || format!("must be positive, got {}", self.action_scale),
        )?;
        self.base.validate("train.env.base")?;
        require(self.episode_steps >= 1, "train.env.episode_steps", || {
            "must be at least 1".into()
        })?;
        require(
            (0.0..1.0).contains(&self.termination_reward),
            "train.env.termination_reward",
            || format!("must be in [0, 1), got {}", self.termination_reward),
        )
    }
}

/// Network widths (stable-baselines' `net_arch=dict(pi=[…], vf=[…])`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetArch {
    /// Policy hidden layers.
    pub pi: Vec<usize>,
    /// Value hidden layers.
    pub vf: Vec<usize>,
}

/// PPO settings, named as in stable-baselines3.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Adam step size.
    pub learning_rate: f64,
    /// Steps per environment per rollout.
    pub n_steps: usize,
    /// Minibatch size.
    pub batch_size: usize,
    /// Passes over each rollout.
    pub n_epochs: usize,
    /// Discount.
    pub gamma: f64,
    /// GAE λ.
    pub gae_lambda: f64,
    /// Surrogate clip ε.
    pub clip_range: f64,
    /// Entropy coefficient.
    pub ent_coef: f64,
    /// Value loss coefficient.
    pub vf_coef: f64,
    /// Global gradient norm limit.
    pub max_grad_norm: f64,
    /// Stop an update's epochs when the approximate KL exceeds 1.5 × this (none if absent).
    pub target_kl: Option<f64>,
    /// Hidden layers.
    pub net_arch: NetArch,
    /// Initial log standard deviation of the actions.
    pub log_std_init: f64,
    /// Orthogonal initialisation.
    pub ortho_init: bool,
    /// Gain of the action head's initial weights (stable-baselines: 0.01). 0 starts the
    /// policy at exactly zero action, which in residual mode is ideal retargeting.
    pub action_head_gain: f64,
}

impl Default for PpoConfig {
    fn default() -> Self {
        PpoConfig {
            learning_rate: 1e-4,
            n_steps: 2048,
            batch_size: 512,
            n_epochs: 5,
            gamma: 0.95,
            gae_lambda: 0.95,
            clip_range: 0.2,
            ent_coef: 0.0,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            target_kl: Some(0.02),
            net_arch: NetArch {
                pi: vec![128, 128],
                vf: vec![128, 128],
            },
            log_std_init: -1.0,
            ortho_init: true,
            action_head_gain: 0.0,
        }
    }
}

impl PpoConfig {
    /// Checks the values; the error names the field.
    pub fn validate(&self) -> Result<(), Invalid> {
        for (name, v) in [
            ("learning_rate", self.learning_rate),
            ("clip_range", self.clip_range),
            ("max_grad_norm", self.max_grad_norm),
        ] {
            require(
                v.is_finite() && v > 0.0,
                &format!("train.ppo.{name}"),
                || format!("must be positive, got {v}"),
            )?;
        }
        for (name, v) in [("gamma", self.gamma), ("gae_lambda", self.gae_lambda)] {
            require(
                (0.0..=1.0).contains(&v),
                &format!("train.ppo.{name}"),
                || format!("must be in [0, 1], got {v}"),
            )?;
        }
        for (name, v) in [
            ("n_steps", self.n_steps),
            ("batch_size", self.batch_size),
            ("n_epochs", self.n_epochs),
        ] {
            require(v >= 1, &format!("train.ppo.{name}"), || {
                "must be at least 1".into()
            })?;
        }
        require(
            self.action_head_gain.is_finite() && self.action_head_gain >= 0.0,
            "train.ppo.action_head_gain",
            || format!("must be 0 or more, got {}", self.action_head_gain),
        )?;
        let widths = self.net_arch.pi.iter().chain(&self.net_arch.vf);
        require(
            widths.into_iter().all(|&w| w > 0),
            "train.ppo.net_arch",
            || "widths must be positive".into(),
        )
    }
}
