//! Speed measurements behind `signbot bench`.
//!
//! Physics rate: the whole body tracking a clip under PD (targets set every step, as the
//! retargeting controller does), single-threaded, timed with the wall clock over many steps
//! after a warm-up. Reward and bookkeeping are not included.

use crate::imitation::{Command, Controller, Retarget};
use crate::model::Model;
use crate::motion::Clip;
use crate::sim::{Sim, SimConfig, SimError};
use serde::Serialize;
use std::time::Instant;

/// Result of the physics benchmark.
#[derive(Clone, Debug, Serialize)]
pub struct PhysicsBench {
    /// The engine measured.
    pub engine: String,
    /// Physics steps per second of wall time.
    pub physics_steps_per_s: f64,
    /// Mean wall time of one step (µs).
    pub step_us: f64,
    /// Steps timed.
    pub steps: usize,
    /// Degrees of freedom simulated.
    pub dofs: usize,
    /// Rigid bodies in the multibody (fixed links merged).
    pub bodies: usize,
    /// Solver substeps per physics step.
    pub substeps: usize,
    /// Physics rate of the simulation (Hz).
    pub physics_hz: f64,
    /// Real-time factor: simulated seconds per wall second.
    pub real_time_factor: f64,
    /// The clip tracked.
    pub clip: String,
}

/// Times `steps` physics steps of `model` tracking `clip`.
pub fn physics(
    model: &Model,
    config: &SimConfig,
    clip: &Clip,
    steps: usize,
) -> Result<PhysicsBench, SimError> {
    let mut sim = Sim::new(model, config)?;
    sim.set_state(&clip.pose(0.0), &clip.velocity(0.0))?;
    let mut ctl = Retarget;
    let mut cmd = Command::zeros(model.ndofs());
    let mut run = |sim: &mut Sim, n: usize| -> Result<(), SimError> {
        for _ in 0..n {
            let t = sim.time() + sim.dt();
            ctl.command(sim, clip, t, &mut cmd)
                .expect("retargeting cannot fail");
            sim.set_targets(&cmd.positions)?;
            sim.set_target_velocities(&cmd.velocities)?;
            sim.step()?;
        }
        Ok(())
    };
    run(&mut sim, steps / 10 + 1)?;
    let start = Instant::now();
    run(&mut sim, steps)?;
    let wall = start.elapsed().as_secs_f64();
    let rate = steps as f64 / wall;
    Ok(PhysicsBench {
        engine: format!("{:?}", config.engine).to_lowercase(),
        physics_steps_per_s: rate,
        step_us: wall * 1e6 / steps as f64,
        steps,
        dofs: model.ndofs(),
        bodies: sim.body_count(),
        substeps: config.substeps,
        physics_hz: config.physics_hz,
        real_time_factor: rate / config.physics_hz,
        clip: clip.name.clone(),
    })
}
