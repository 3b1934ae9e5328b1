//! Physics settings.

use super::{require, Invalid};
use serde::{Deserialize, Serialize};

/// Which physics engine runs the body (see [`crate::sim`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Engine {
    /// signbot's own articulated-body solver, O(n) per step.
    Articulated,
    /// A rapier3d multibody.
    Rapier,
}

crate::choice::choice!(Engine, "physics engine", {
    Engine::Articulated => "articulated",
    Engine::Rapier => "rapier",
});

/// How the PD servo is integrated: which of its terms are implicit in the next velocity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PdScheme {
    /// Both terms implicit, `τ = kp(q* − q − dt·q̇⁺) + kd(q̇* − q̇⁺)` (rapier's motor): adds
    /// `kp·dt² + kd·dt` to each joint's inertia.
    Implicit,
    /// Tan, Liu and Turk's stable PD as in DeepMimic and PyBullet's `STABLE_PD_CONTROL`,
    /// `τ = kp(q* − q − dt·q̇) + kd(q̇* − q̇⁺)`: only `kd·dt` joins the inertia, so a light link
    /// answers a target jump with a larger, oscillating velocity.
    StablePd,
}

crate::choice::choice!(PdScheme, "PD scheme", {
    PdScheme::Implicit => "implicit",
    PdScheme::StablePd => "stable_pd",
});

/// Physics settings. The PD gains belong to the body (its description, [`crate::model::body`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Physics engine.
    pub engine: Engine,
    /// Physics steps per second (the paper: 240).
    pub physics_hz: f64,
    /// Substeps per physics step (for rapier: its `num_solver_iterations`).
    pub substeps: usize,
    /// Gravity (m/s², pointing down -Z).
    pub gravity: f64,
    /// Enforce the URDF position limits as hard stops (PD targets are always clamped).
    pub joint_limits: bool,
    /// How the PD servo is integrated (`stable_pd` needs the articulated engine).
    pub pd: PdScheme,
    /// Where the fixed root stands relative to the motion's root (m, world x y z): a body
    /// mounted off its reference (the authors' free root settles about 2 cm away) scores that
    /// offset in every world position the reward reads. Gravity is uniform, so the dynamics
    /// are the same.
    pub root_offset: [f64; 3],
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            engine: Engine::Articulated,
            physics_hz: 240.0,
            substeps: 1,
            gravity: 9.81,
            joint_limits: true,
            pd: PdScheme::Implicit,
            root_offset: [0.0; 3],
        }
    }
}

impl SimConfig {
    /// The physics time step (s).
    pub fn dt(&self) -> f64 {
        1.0 / self.physics_hz
    }

    /// Checks that every value is usable; the error names the field.
    pub fn validate(&self) -> Result<(), Invalid> {
        let hz = self.physics_hz;
        require(
            hz.is_finite() && hz > 0.0 && hz <= 100_000.0,
            "sim.physics_hz",
            || format!("must be a positive number (at most 100000), got {hz}"),
        )?;
        require((1..=64).contains(&self.substeps), "sim.substeps", || {
            format!("must be 1..=64, got {}", self.substeps)
        })?;
        require(
            self.gravity.is_finite() && self.gravity >= 0.0,
            "sim.gravity",
            || format!("must be >= 0, got {}", self.gravity),
        )?;
        let o = self.root_offset;
        require(
            o.iter().all(|x| x.is_finite() && x.abs() <= 10.0),
            "sim.root_offset",
            || format!("must be three numbers within ±10 m, got {o:?}"),
        )?;
        require(
            self.pd == PdScheme::Implicit || self.engine == Engine::Articulated,
            "sim.pd",
            || "stable_pd needs sim.engine articulated (rapier's motor is implicit)".into(),
        )
    }
}
