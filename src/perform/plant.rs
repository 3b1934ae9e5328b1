//! The plant: what the control loop drives. Every tick the loop reads the plant's measured
//! state, commands PD targets and lets the plant advance by one control period. The
//! simulated body is one plant; a robot behind ROS 2 topics is another.

use crate::config::SimConfig;
use crate::imitation::{Command, State};
use crate::model::Model;
use crate::sim::{Sim, SimError};
use std::sync::Arc;

/// Why a plant could not take a command.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlantError {
    /// The simulated body failed (a wrong-length or non-finite command, or divergence).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A robot's link failed (a command could not be sent).
    #[error("robot: {0}")]
    Robot(String),
}

/// What the control loop drives.
pub trait Plant: Send {
    /// The control period (s).
    fn dt(&self) -> f64;
    /// The measured state now.
    fn state(&self) -> State<'_>;
    /// Joint torques over the last period (N·m), measured or applied.
    fn efforts(&self) -> Vec<f64>;
    /// World poses of the model's links now (a robot's by forward kinematics of its
    /// measured joints).
    fn link_poses(&self) -> Vec<nalgebra::Isometry3<f64>>;
    /// Commands PD targets for the coming period and advances by one period.
    fn apply(&mut self, command: &Command) -> Result<(), PlantError>;
    /// What the plant is, for diagnostics (e.g. `signbot (simulated)`).
    fn hardware_id(&self) -> String;
    /// Why a request cannot start now (a robot without fresh joint states); `None` if it can.
    fn not_ready(&self) -> Option<String> {
        None
    }
    /// A fault the plant detected (a watchdog): the performer ends the request and holds its
    /// last command.
    fn fault(&self) -> Option<String> {
        None
    }
    /// True for a plant that is not at the idle pose when the loop starts (a robot): the
    /// performer then holds the pose it first measures until a request comes.
    fn holds_until_asked(&self) -> bool {
        false
    }
}

/// The simulated body as a plant.
pub struct SimPlant {
    sim: Sim,
    name: String,
}

impl SimPlant {
    /// The body of `model` simulated with `config`, at rest in `pose` and holding it.
    pub fn new(model: &Arc<Model>, config: &SimConfig, pose: &[f64]) -> Result<Self, SimError> {
        let mut sim = Sim::new(model, config)?;
        sim.set_state(pose, &vec![0.0; model.ndofs()])?;
        sim.set_targets(pose)?;
        Ok(SimPlant {
            sim,
            name: model.name.clone(),
        })
    }

    /// The simulator.
    pub fn sim(&self) -> &Sim {
        &self.sim
    }
}

impl Plant for SimPlant {
    fn dt(&self) -> f64 {
        self.sim.dt()
    }

    fn state(&self) -> State<'_> {
        // What the body's joint states report: on a robot's body, late and at its rate.
        self.sim.measured_state()
    }

    fn efforts(&self) -> Vec<f64> {
        self.sim.torques()
    }

    fn link_poses(&self) -> Vec<nalgebra::Isometry3<f64>> {
        self.sim.link_poses()
    }

    fn apply(&mut self, command: &Command) -> Result<(), PlantError> {
        self.sim.set_targets(&command.positions)?;
        self.sim.set_target_velocities(&command.velocities)?;
        self.sim.step()?;
        Ok(())
    }

    fn hardware_id(&self) -> String {
        format!("{} (simulated)", self.name)
    }
}
