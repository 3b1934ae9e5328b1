//! Simulation settings: physics rate and the PD gains of every actuator class.

use crate::model::JointClass;
use serde::{Deserialize, Serialize};

/// PD gains and torque limit of one actuator class.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pd {
    /// Position gain (N·m/rad).
    pub kp: f64,
    /// Velocity gain (N·m·s/rad).
    pub kd: f64,
    /// Largest torque the PD may apply (N·m).
    pub max_torque: f64,
}

impl Pd {
    const fn new(kp: f64, kd: f64, max_torque: f64) -> Self {
        Pd { kp, kd, max_torque }
    }
}

/// PD gains per actuator class.
///
/// The paper's gains (chest 1000/100, neck 100/10, shoulder 400/8, elbow 300/6, wrist and
/// fingers 50/0.5) with DeepMimic's body torque limits and the authors' hand limit of 50 N·m.
/// The joints the paper's model lacks (wrist deviation, finger abduction, thumb opposition)
/// move the same light hand segments as the wrist and finger flexions next to them, so they
/// get the same actuator: 50/0.5, 50 N·m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PdGains {
    /// Lumbar spine.
    pub chest: Pd,
    /// Neck.
    pub neck: Pd,
    /// Shoulders.
    pub shoulder: Pd,
    /// Elbows.
    pub elbow: Pd,
    /// Forearm rotation.
    pub forearm: Pd,
    /// Wrist flexion and deviation.
    pub wrist: Pd,
    /// Finger and thumb flexion.
    pub finger: Pd,
    /// Finger spread.
    pub finger_abduction: Pd,
    /// Thumb opposition.
    pub thumb_opposition: Pd,
}

impl Default for PdGains {
    fn default() -> Self {
        PdGains {
            chest: Pd::new(1000.0, 100.0, 200.0),
            neck: Pd::new(100.0, 10.0, 50.0),
            shoulder: Pd::new(400.0, 8.0, 100.0),
            elbow: Pd::new(300.0, 6.0, 60.0),
            forearm: Pd::new(50.0, 0.5, 50.0),
            wrist: Pd::new(50.0, 0.5, 50.0),
            finger: Pd::new(50.0, 0.5, 50.0),
            finger_abduction: Pd::new(50.0, 0.5, 50.0),
            thumb_opposition: Pd::new(50.0, 0.5, 50.0),
        }
    }
}

impl PdGains {
    /// The gains of one class.
    pub fn get(&self, class: JointClass) -> Pd {
        match class {
            JointClass::Chest => self.chest,
            JointClass::Neck => self.neck,
            JointClass::Shoulder => self.shoulder,
            JointClass::Elbow => self.elbow,
            JointClass::Forearm => self.forearm,
            JointClass::Wrist => self.wrist,
            JointClass::Finger => self.finger,
            JointClass::FingerAbduction => self.finger_abduction,
            JointClass::ThumbOpposition => self.thumb_opposition,
        }
    }
}

/// Which physics engine runs the body (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Engine {
    /// signbot's own sparse reduced-coordinate solver.
    Articulated,
    /// A rapier3d multibody.
    Rapier,
}

crate::choice::choice!(Engine, "physics engine", {
    Engine::Articulated => "articulated",
    Engine::Rapier => "rapier",
});

/// Physics settings.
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
    /// PD gains per actuator class.
    pub pd: PdGains,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            engine: Engine::Articulated,
            physics_hz: 240.0,
            substeps: 1,
            gravity: 9.81,
            joint_limits: true,
            pd: PdGains::default(),
        }
    }
}

impl SimConfig {
    /// The physics time step (s).
    pub fn dt(&self) -> f64 {
        1.0 / self.physics_hz
    }

    /// Checks that every value is usable; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("sim.{name} must be a positive number, got {v}"))
            }
        };
        positive("physics_hz", self.physics_hz)?;
        if self.substeps == 0 || self.substeps > 64 {
            return Err(format!(
                "sim.substeps must be 1..=64, got {}",
                self.substeps
            ));
        }
        if !(self.gravity.is_finite() && self.gravity >= 0.0) {
            return Err(format!("sim.gravity must be >= 0, got {}", self.gravity));
        }
        for class in JointClass::ALL {
            let pd = self.pd.get(class);
            let key = class.key();
            positive(&format!("pd.{key}.kp"), pd.kp)?;
            positive(&format!("pd.{key}.max_torque"), pd.max_torque)?;
            if !(pd.kd.is_finite() && pd.kd >= 0.0) {
                return Err(format!("sim.pd.{key}.kd must be >= 0, got {}", pd.kd));
            }
        }
        Ok(())
    }
}
