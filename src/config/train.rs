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
