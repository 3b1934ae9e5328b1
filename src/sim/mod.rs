//! Physics of the signer: the [`Model`]'s tree of revolute joints under per-joint PD position
//! control, at a fixed step, with its own clock.
//!
//! Two engines run the same body with the same servo law and are selected in the config:
//!
//! - `articulated` (default): signbot's own reduced-coordinate solver, which follows the
//!   tree's sparsity. It is the fast one: about 50× rapier on this 58-DoF body (README,
//!   "Measurements").
//! - `rapier`: a rapier3d multibody (reduced coordinates too), with force-based motors. Its
//!   dense joint-space matrices make it slow for a body this size, but it is an independent
//!   implementation: tests check the two engines agree.
//!
//! Links joined by fixed joints are merged into one body and no colliders are created:
//! signing needs no contacts, and PyBullet also ignores self-collision by default. The servo is
//! the implicit PD of rapier's force-based motor, `τ = kp·(q* − q − dt·q̇⁺) + kd·(q̇* − q̇⁺)`,
//! so the paper's gains carry over; torques are clamped to each class's limit. The simulator
//! never sleeps and never reads the wall clock, so a run is a pure function of its inputs.
//!
//! A robot's body (its description has a `servo`) is simulated as the robot runs its joints
//! instead, on the articulated engine: the servo's own PD `τ = kp(q* − q) − kd·q̇` at its own
//! rate inside each physics step (position commands only, as ros2_control's forward
//! controller sends them, unless the servo takes a velocity), each motor's armature and
//! friction, commands acted on `command_latency_s` after they are given, and joint states
//! reported at `state_rate_hz`, `state_latency_s` old ([`Sim::measured_positions`]).
//! [`Variation`] changes all of these, and the link masses, between episodes.

mod articulated;
pub mod identify;
mod plan;
mod rapier;
mod robot;

pub use crate::config::{Engine, SimConfig};
pub use crate::model::Pd;

use crate::model::Model;
use articulated::{Articulated, Body};
use nalgebra::{Isometry3, Matrix3, Vector3};
use plan::Placement;
use rapier::RapierWorld;
use robot::RobotServo;
pub use robot::{lag_share, Variation};
use std::sync::Arc;

/// Errors from the simulator.
#[derive(Clone, Debug, thiserror::Error)]
pub enum SimError {
    /// A configuration value is unusable.
    #[error("invalid simulation config: {0}")]
    Config(#[from] crate::config::Invalid),
    /// A vector has the wrong length.
    #[error("{what}: expected {expected} values (one per joint), got {got}")]
    Length {
        /// Which input.
        what: &'static str,
        /// Number of DoFs.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// An input value is NaN or infinite.
    #[error("{what} for joint `{joint}` is {value}, not a finite number")]
    NonFiniteInput {
        /// Which input.
        what: &'static str,
        /// The joint.
        joint: String,
        /// The value.
        value: f64,
    },
    /// The physics produced NaN or infinity, or could not be solved; the state is lost until
    /// [`Sim::set_state`].
    #[error("physics diverged at step {step}: joint `{joint}` {quantity} is {value}")]
    Diverged {
        /// Step count when detected.
        step: u64,
        /// First joint found bad.
        joint: String,
        /// "position", "velocity" or "dynamics".
        quantity: &'static str,
        /// The value.
        value: f64,
    },
}

/// PD servo inputs, per canonical DoF.
struct Servo<'a> {
    target: &'a [f64],
    target_velocity: &'a [f64],
    kp: &'a [f64],
    kd: &'a [f64],
    max_torque: &'a [f64],
    lower: &'a [f64],
    upper: &'a [f64],
    /// Reflected rotor inertia, viscous and Coulomb friction (zero on signbot's body).
    armature: &'a [f64],
    viscous: &'a [f64],
    coulomb: &'a [f64],
}

/// What [`Sim`] asks of a physics engine (a solver). Every engine integrates the same body under the
/// same implicit PD servo; limits, clamping, state checks and divergence stay in `Sim`, so
/// an engine is only this.
trait Solver: Send {
    /// Advances `q`, `qd` by one control step of `dt` (split into `substeps` where the engine
    /// substeps itself); false when the solver failed.
    fn step(
        &mut self,
        servo: &Servo,
        dt: f64,
        substeps: usize,
        q: &mut [f64],
        qd: &mut [f64],
    ) -> bool;
    /// Puts the body into the state `q`, `qd` (within limits) and returns in `q_out`, `qd_out`
    /// the state the engine holds (rapier stores it in f32).
    fn set_state(&mut self, q: &[f64], qd: &[f64], q_out: &mut [f64], qd_out: &mut [f64]);
    /// World pose of physics body `body` after the last step or set state.
    fn body_pose(&self, body: usize) -> Isometry3<f64>;
    /// Scales the mass (and inertia) of the body each DoF moves by `scale` and shifts its
    /// centre of mass by `com` (m, its joint's frame), from the nominal body; false where the
    /// engine cannot.
    fn vary_mass(&mut self, scale: &[f64], com: &[[f64; 3]]) -> bool;
    /// Corrupts the solver state as a blow-up would (tests only).
    #[cfg(test)]
    fn corrupt(&mut self, qd: &mut [f64]);
}

/// The articulated engine's bodies for a plan.
fn engine_bodies(bodies: &[plan::BodyPlan]) -> Vec<Body> {
    bodies
        .iter()
        .map(|b| {
            let (mass, com, inertia) =
                b.mass
                    .about_com()
                    .unwrap_or((0.0, Vector3::zeros(), Matrix3::zeros()));
            Body {
                parent: b.parent,
                dof: b.dof.unwrap_or(usize::MAX),
                origin: b.origin,
                axis: b.axis,
                mass,
                com,
                inertia,
            }
        })
        .collect()
}

/// A body's rigid dynamics, for feed-forward: the torques each joint needs to move the
/// body along a given trajectory (its links as the simulator builds them, the root fixed).
#[derive(Clone, Debug)]
pub struct Dynamics {
    engine: Articulated,
    armature: Vec<f64>,
}

impl Dynamics {
    /// `model`'s dynamics under gravity `gravity` (m/s², along −Z).
    pub fn new(model: &Model, gravity: f64) -> Self {
        let (bodies, _) = plan::plan(model);
        Dynamics {
            engine: Articulated::new(engine_bodies(&bodies), gravity),
            armature: (0..model.ndofs()).map(|d| model.pd(d).armature).collect(),
        }
    }

    /// Into `tau`, each joint's torque (N·m) for accelerations `qdd` at `q`, `qd` (the
    /// model's DoF order): the links' inertia, velocity products and gravity, and each
    /// rotor's armature. Friction is left out.
    pub fn torques(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
        self.engine.inverse_dynamics(q, qd, qdd, tau);
        for ((t, a), x) in tau.iter_mut().zip(&self.armature).zip(qdd) {
            *t += a * x;
        }
    }
}

/// The simulated signer.
pub struct Sim {
    model: Arc<Model>,
    config: SimConfig,
    gains: Vec<Pd>,
    physics: Box<dyn Solver>,
    placements: Vec<Placement>,
    kp: Vec<f64>,
    kd: Vec<f64>,
    max_torque: Vec<f64>,
    armature: Vec<f64>,
    viscous: Vec<f64>,
    coulomb: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// The robot's servo, for a robot's body.
    robot: Option<RobotServo>,
    /// The variation in force ([`Sim::vary`]), kept across a rebuild after divergence.
    variation: Option<Variation>,
    /// The target a robot's servo acts on now (its commands arrive late), and the velocity
    /// it tracks when its commands carry none.
    applied: Vec<f64>,
    no_velocity: Vec<f64>,
    targets: Vec<f64>,
    target_velocities: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    steps: u64,
    diverged: Option<SimError>,
}

impl Sim {
    /// Builds the simulator for `model`; the body starts at rest in the zero pose, PD targets
    /// at the zero pose.
    pub fn new(model: &Arc<Model>, config: &SimConfig) -> Result<Self, SimError> {
        config.validate()?;
        let robot = match model.servo() {
            Some(_) if config.engine != Engine::Articulated => {
                return Err(SimError::Config(crate::config::Invalid {
                    field: "sim.engine".into(),
                    problem: format!(
                        "must be articulated for body `{}`: only that engine runs a robot's \
                         own servo (its description's `servo`)",
                        model.name
                    ),
                }))
            }
            Some(servo) => Some(RobotServo::new(servo, config)),
            None => None,
        };
        // The body description checked every class's torque against the URDF's efforts.
        let gains: Vec<Pd> = (0..model.ndofs()).map(|d| model.pd(d)).collect();
        let (bodies, placements) = plan::plan(model);
        let (lower, upper): (Vec<f64>, Vec<f64>) = if config.joint_limits {
            model.dofs().iter().map(|d| (d.lower, d.upper)).unzip()
        } else {
            model
                .dofs()
                .iter()
                .map(|_| (f64::NEG_INFINITY, f64::INFINITY))
                .unzip()
        };
        let physics: Box<dyn Solver> = match config.engine {
            Engine::Articulated => {
                let engine =
                    Articulated::new(engine_bodies(&bodies), config.gravity).with_pd(config.pd);
                match robot {
                    Some(_) => Box::new(engine.with_law(articulated::Law::Robot)),
                    None => Box::new(engine),
                }
            }
            Engine::Rapier => {
                let limits: Vec<(f64, f64)> =
                    lower.iter().copied().zip(upper.iter().copied()).collect();
                let mut world = RapierWorld::new(
                    &bodies,
                    &gains,
                    config.joint_limits.then_some(limits.as_slice()),
                    config.dt(),
                    config.substeps,
                    config.gravity,
                );
                // A fixed-root multibody must be stepped once before its state can be set.
                let n = model.ndofs();
                let zero = model.zero_pose();
                let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
                let kp: Vec<f64> = gains.iter().map(|g| g.kp).collect();
                let kd: Vec<f64> = gains.iter().map(|g| g.kd).collect();
                let max_torque: Vec<f64> = gains.iter().map(|g| g.max_torque).collect();
                let none = vec![0.0; n];
                let servo = Servo {
                    target: &zero,
                    target_velocity: &none,
                    kp: &kp,
                    kd: &kd,
                    max_torque: &max_torque,
                    lower: &lower,
                    upper: &upper,
                    armature: &none,
                    viscous: &none,
                    coulomb: &none,
                };
                world.step(&servo, config.dt(), config.substeps, &mut q, &mut qd);
                Box::new(world)
            }
        };
        let n = model.ndofs();
        let mut sim = Sim {
            model: Arc::clone(model),
            config: config.clone(),
            kp: gains.iter().map(|g| g.kp).collect(),
            kd: gains.iter().map(|g| g.kd).collect(),
            max_torque: gains.iter().map(|g| g.max_torque).collect(),
            armature: gains.iter().map(|g| g.armature).collect(),
            viscous: gains.iter().map(|g| g.viscous_friction).collect(),
            coulomb: gains.iter().map(|g| g.coulomb_friction).collect(),
            robot,
            variation: None,
            applied: model.zero_pose(),
            no_velocity: vec![0.0; n],
            gains,
            physics,
            placements,
            lower,
            upper,
            targets: model.zero_pose(),
            target_velocities: vec![0.0; n],
            q: vec![0.0; n],
            qd: vec![0.0; n],
            steps: 0,
            diverged: None,
        };
        sim.set_state(&model.zero_pose(), &vec![0.0; n])?;
        Ok(sim)
    }

    /// The model simulated.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The configuration in use.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The physics time step (s).
    pub fn dt(&self) -> f64 {
        self.config.dt()
    }

    /// Physics steps taken since construction or the last [`Sim::reset_clock`].
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated time (s): steps × dt. The simulator has no other clock.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt()
    }

    /// Sets the step counter back to zero (the state is kept).
    pub fn reset_clock(&mut self) {
        let now = self.time();
        if let Some(r) = &mut self.robot {
            r.shift_time(-now);
        }
        self.steps = 0;
    }

    /// Joint positions (rad) as the body's joint states report them now: for a robot's body
    /// `state_latency_s` old, at its state rate; otherwise [`Sim::positions`].
    pub fn measured_positions(&self) -> &[f64] {
        match &self.robot {
            Some(r) => r.measured_positions(),
            None => &self.q,
        }
    }

    /// Joint velocities (rad/s) as the joint states report them (see
    /// [`Sim::measured_positions`]).
    pub fn measured_velocities(&self) -> &[f64] {
        match &self.robot {
            Some(r) => r.measured_velocities(),
            None => &self.qd,
        }
    }

    /// Varies the body's dynamics from its description's (domain randomisation), until the
    /// next call; [`Variation::none`] restores it. Only the articulated engine varies masses.
    pub fn vary(&mut self, variation: &Variation) -> Result<(), SimError> {
        let n = self.model.ndofs();
        variation.check(n)?;
        for (i, g) in self.gains.iter().enumerate() {
            self.kp[i] = g.kp * variation.kp[i];
            self.kd[i] = g.kd * variation.kd[i];
            self.armature[i] = g.armature * variation.armature[i];
            self.viscous[i] = g.viscous_friction * variation.friction[i];
            self.coulomb[i] = g.coulomb_friction * variation.friction[i];
        }
        if !self.physics.vary_mass(&variation.mass, &variation.com) {
            return Err(SimError::Config(crate::config::Invalid {
                field: "sim.engine".into(),
                problem: "must be articulated to vary link masses".into(),
            }));
        }
        if let Some(r) = &mut self.robot {
            r.set_latencies(variation);
        }
        self.variation = Some(variation.clone());
        Ok(())
    }

    /// The gains in force: the description's, unless [`Sim::vary`] changed them.
    pub fn servo_gains(&self) -> (&[f64], &[f64]) {
        (&self.kp, &self.kd)
    }

    /// PD gains of each DoF.
    pub fn gains(&self) -> &[Pd] {
        &self.gains
    }

    /// Joint positions (rad) in canonical order.
    pub fn positions(&self) -> &[f64] {
        &self.q
    }

    /// Joint velocities (rad/s) in canonical order.
    pub fn velocities(&self) -> &[f64] {
        &self.qd
    }

    /// Current PD targets, after clamping into the joint limits.
    pub fn targets(&self) -> &[f64] {
        &self.targets
    }

    /// Current PD target velocities.
    pub fn target_velocities(&self) -> &[f64] {
        &self.target_velocities
    }

    /// The PD torque of each joint over the last step, `kp·(q* − q) + kd·(q̇* − q̇)` at the end
    /// of the step, clamped to the torque limit: with the implicit servo this is the torque
    /// that was applied.
    pub fn torques(&self) -> Vec<f64> {
        let (target, velocity) = match &self.robot {
            Some(r) if r.feedforward => (&self.applied, &self.target_velocities),
            Some(_) => (&self.applied, &self.no_velocity),
            None => (&self.targets, &self.target_velocities),
        };
        (0..self.q.len())
            .map(|i| {
                (self.kp[i] * (target[i] - self.q[i]) + self.kd[i] * (velocity[i] - self.qd[i]))
                    .clamp(-self.max_torque[i], self.max_torque[i])
            })
            .collect()
    }

    /// Sets the PD position targets (clamped into the joint limits).
    pub fn set_targets(&mut self, targets: &[f64]) -> Result<(), SimError> {
        self.check("PD target", targets)?;
        for (t, (v, d)) in self
            .targets
            .iter_mut()
            .zip(targets.iter().zip(self.model.dofs()))
        {
            *t = d.clamp(*v);
        }
        if let Some(r) = &mut self.robot {
            r.command(self.steps as f64 * self.config.dt(), &self.targets);
        }
        Ok(())
    }

    /// Sets the PD target velocities (zero unless set; the paper's PD compares the joint
    /// velocity with a desired one).
    pub fn set_target_velocities(&mut self, velocities: &[f64]) -> Result<(), SimError> {
        self.check("PD target velocity", velocities)?;
        self.target_velocities.copy_from_slice(velocities);
        Ok(())
    }

    /// Advances the physics by one step.
    pub fn step(&mut self) -> Result<(), SimError> {
        if let Some(e) = &self.diverged {
            return Err(e.clone());
        }
        let (dt, substeps) = (self.config.dt(), self.config.substeps);
        let t0 = self.steps as f64 * dt;
        // A macro, not a closure: each servo update borrows its target anew.
        macro_rules! servo {
            ($target:expr, $velocity:expr) => {
                Servo {
                    target: $target,
                    target_velocity: $velocity,
                    kp: &self.kp,
                    kd: &self.kd,
                    max_torque: &self.max_torque,
                    lower: &self.lower,
                    upper: &self.upper,
                    armature: &self.armature,
                    viscous: &self.viscous,
                    coulomb: &self.coulomb,
                }
            };
        }
        let solved = match &mut self.robot {
            None => {
                let servo = servo!(&self.targets, &self.target_velocities);
                self.physics
                    .step(&servo, dt, substeps, &mut self.q, &mut self.qd)
            }
            Some(r) => {
                // The robot's servo at its own rate: each update may act on a command that
                // has just come due, and each leaves a state its joint states may report.
                let n = r.substeps.max(substeps);
                let h = dt / n as f64;
                let mut solved = true;
                let kinematic = self.variation.as_ref().and_then(|v| v.kinematic_lag_s);
                for j in 0..n {
                    let t = t0 + j as f64 * h;
                    r.act_on_due(t, &mut self.applied);
                    if let Some(lag) = kinematic {
                        let limits = (&self.lower[..], &self.upper[..]);
                        robot::follow(&mut self.q, &mut self.qd, &self.applied, limits, h, lag);
                        r.record(t + h, &self.q, &self.qd);
                        continue;
                    }
                    let velocity = if r.feedforward {
                        &self.target_velocities
                    } else {
                        &self.no_velocity
                    };
                    let servo = servo!(&self.applied, velocity);
                    solved = self.physics.step(&servo, h, 1, &mut self.q, &mut self.qd);
                    if !solved {
                        break;
                    }
                    r.record(t + h, &self.q, &self.qd);
                }
                r.measure(t0 + dt);
                if kinematic.is_some() {
                    // The solver only places the links where the joints now are.
                    let (q, qd) = (self.q.clone(), self.qd.clone());
                    self.physics.set_state(&q, &qd, &mut self.q, &mut self.qd);
                }
                solved
            }
        };
        self.steps += 1;
        let bad = |v: &[f64]| v.iter().position(|x| !x.is_finite());
        let found = if solved {
            bad(&self.q)
                .map(|i| (i, "position", self.q[i]))
                .or_else(|| bad(&self.qd).map(|i| (i, "velocity", self.qd[i])))
        } else {
            Some((0, "dynamics", f64::NAN))
        };
        if let Some((i, quantity, value)) = found {
            let e = SimError::Diverged {
                step: self.steps,
                joint: self.model.dofs()[i].name.clone(),
                quantity,
                value,
            };
            self.diverged = Some(e.clone());
            return Err(e);
        }
        Ok(())
    }

    /// Sets joint positions and velocities (reference-state initialisation). Positions are
    /// clamped into the joint limits. Clears a previous divergence.
    pub fn set_state(&mut self, q: &[f64], qd: &[f64]) -> Result<(), SimError> {
        self.check("position", q)?;
        self.check("velocity", qd)?;
        if self.diverged.is_some() {
            // The solver's internal state is lost: rebuild it, keeping the clock and targets.
            let (steps, targets, velocities, variation) = (
                self.steps,
                self.targets.clone(),
                self.target_velocities.clone(),
                self.variation.take(),
            );
            *self = Sim::new(&self.model, &self.config)?;
            self.steps = steps;
            self.targets = targets;
            self.target_velocities = velocities;
            if let Some(v) = variation {
                self.vary(&v)?;
            }
        }
        let q: Vec<f64> = q
            .iter()
            .zip(self.model.dofs())
            .map(|(v, d)| d.clamp(*v))
            .collect();
        self.physics.set_state(&q, qd, &mut self.q, &mut self.qd);
        let now = self.time();
        if let Some(r) = &mut self.robot {
            r.restart(now, &self.q, &self.qd);
            self.applied.clone_from(&self.targets);
        }
        Ok(())
    }

    /// World pose of every model link (indexed like [`Model::links`]).
    pub fn link_poses(&self) -> Vec<Isometry3<f64>> {
        (0..self.placements.len())
            .map(|l| self.link_pose(l))
            .collect()
    }

    /// World poses of the model links `links` into `out` (one entry per model link; the
    /// others are left as they were): what a caller needs every step when it reads only a few
    /// links, such as the reward.
    pub fn link_poses_of(&self, links: &[usize], out: &mut Vec<Isometry3<f64>>) {
        out.resize(self.placements.len(), Isometry3::identity());
        for &l in links {
            out[l] = self.link_pose(l);
        }
    }

    /// World pose of one model link (the fixed root mounted at `sim.root_offset`).
    pub fn link_pose(&self, link: usize) -> Isometry3<f64> {
        let p = self.placements[link];
        let mut pose = self.physics.body_pose(p.body) * p.offset;
        pose.translation.vector += Vector3::from(self.config.root_offset);
        pose
    }

    /// Number of physics bodies (fixed links merged).
    pub fn body_count(&self) -> usize {
        // Fixed links are merged into their parents: the root and one body per DoF.
        1 + self.model.ndofs()
    }

    fn check(&self, what: &'static str, v: &[f64]) -> Result<(), SimError> {
        if v.len() != self.model.ndofs() {
            return Err(SimError::Length {
                what,
                expected: self.model.ndofs(),
                got: v.len(),
            });
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(SimError::NonFiniteInput {
                what,
                joint: self.model.dofs()[i].name.clone(),
                value: v[i],
            });
        }
        Ok(())
    }
}

impl Sim {
    /// Corrupts the state as a numerical blow-up would (tests only).
    #[cfg(test)]
    fn corrupt_for_test(&mut self) {
        self.physics.corrupt(&mut self.qd);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::demo;

    const ENGINES: [Engine; 2] = [Engine::Articulated, Engine::Rapier];

    fn config(engine: Engine) -> SimConfig {
        SimConfig {
            engine,
            ..SimConfig::default()
        }
    }

    fn run(sim: &mut Sim, steps: usize) {
        let clip = demo::wave(sim.model());
        for _ in 0..steps {
            let t = sim.time() + sim.dt();
            sim.set_targets(&clip.pose(t)).unwrap();
            sim.set_target_velocities(&clip.velocity(t)).unwrap();
            sim.step().unwrap();
        }
    }

    #[test]
    fn a_root_offset_moves_every_link_and_changes_no_joint() {
        let m = std::sync::Arc::new(Model::signbot());
        let mut plain = Sim::new(&m, &SimConfig::default()).unwrap();
        let offset = [0.01, -0.02, -0.0185];
        let shifted_config = SimConfig {
            root_offset: offset,
            ..SimConfig::default()
        };
        let mut shifted = Sim::new(&m, &shifted_config).unwrap();
        run(&mut plain, 60);
        run(&mut shifted, 60);
        assert_eq!(plain.positions(), shifted.positions());
        assert_eq!(plain.velocities(), shifted.velocities());
        for (a, b) in plain.link_poses().iter().zip(shifted.link_poses()) {
            let d = b.translation.vector - a.translation.vector - Vector3::from(offset);
            assert!(d.norm() < 1e-12 && a.rotation.angle_to(&b.rotation) < 1e-12);
        }
    }

    #[test]
    fn stable_pd_needs_the_articulated_engine() {
        let m = std::sync::Arc::new(Model::signbot());
        let c = SimConfig {
            engine: Engine::Rapier,
            pd: crate::config::PdScheme::StablePd,
            ..SimConfig::default()
        };
        let err = Sim::new(&m, &c).err().expect("refused").to_string();
        assert!(err.contains("sim.pd"), "{err}");
        // On the articulated engine it runs, and moves the body differently.
        let stable = SimConfig {
            pd: crate::config::PdScheme::StablePd,
            ..SimConfig::default()
        };
        let (mut a, mut b) = (
            Sim::new(&m, &stable).unwrap(),
            Sim::new(&m, &SimConfig::default()).unwrap(),
        );
        run(&mut a, 60);
        run(&mut b, 60);
        assert_ne!(a.positions(), b.positions());
    }

    #[test]
    fn link_poses_agree_with_forward_kinematics() {
        let m = std::sync::Arc::new(Model::signbot());
        for engine in ENGINES {
            let mut sim = Sim::new(&m, &config(engine)).unwrap();
            run(&mut sim, 120);
            let fk = m.link_poses(sim.positions());
            for (l, (a, b)) in fk.iter().zip(sim.link_poses()).enumerate() {
                let dp = (a.translation.vector - b.translation.vector).norm();
                let da = a.rotation.angle_to(&b.rotation);
                assert!(
                    dp < 1e-5 && da < 1e-4,
                    "{engine:?} {}: {dp} m, {da} rad",
                    m.links()[l].name
                );
            }
        }
    }

    #[test]
    fn the_two_engines_agree() {
        let m = std::sync::Arc::new(Model::signbot());
        let mut a = Sim::new(&m, &config(Engine::Articulated)).unwrap();
        let mut r = Sim::new(&m, &config(Engine::Rapier)).unwrap();
        let clip = demo::wave(&m);
        for sim in [&mut a, &mut r] {
            sim.set_state(&clip.pose(0.0), &clip.velocity(0.0)).unwrap();
        }
        let (mut worst, mut travel): (f64, f64) = (0.0, 0.0);
        let start = clip.pose(0.0);
        for _ in 0..240 {
            run(&mut a, 1);
            run(&mut r, 1);
            for ((x, y), s) in a.positions().iter().zip(r.positions()).zip(&start) {
                worst = worst.max((x - y).abs());
                travel = travel.max((x - s).abs());
            }
        }
        // Same law, same body; f32 in rapier and a different integrator of the Coriolis terms.
        assert!(travel > 0.3, "the wave moves the body ({travel} rad)");
        assert!(worst < 0.01, "engines differ by {worst} rad");
    }

    #[test]
    fn pd_holds_a_pose_against_gravity() {
        let m = std::sync::Arc::new(Model::signbot());
        for engine in ENGINES {
            let mut sim = Sim::new(&m, &config(engine)).unwrap();
            let mut target = m.zero_pose();
            target[m.dof("right_shoulder_flexion_joint").unwrap()] = 1.2;
            target[m.dof("right_elbow_joint").unwrap()] = 1.0;
            target[m.dof("left_index_prox_joint").unwrap()] = 1.0;
            sim.set_targets(&target).unwrap();
            for _ in 0..480 {
                sim.step().unwrap();
            }
            for (i, d) in m.dofs().iter().enumerate() {
                // Static error: gravity torque / kp, below 0.03 rad even for the raised arm.
                let err = (sim.positions()[i] - target[i]).abs();
                assert!(err < 0.03, "{engine:?} {}: {err}", d.name);
                assert!(
                    sim.velocities()[i].abs() < 0.05,
                    "{engine:?} {} still moving",
                    d.name
                );
            }
            let tau = sim.torques();
            let s = m.dof("right_shoulder_flexion_joint").unwrap();
            // Holding a 2.2 kg arm out: a few N·m of gravity torque, under the 100 N·m limit.
            assert!(
                tau[s].abs() > 1.0 && tau[s].abs() < 100.0,
                "{engine:?} {}",
                tau[s]
            );
        }
    }

    #[test]
    fn static_error_is_gravity_torque_over_kp() {
        // Arm straight out in front: gravity torque about the shoulder is m·g·r of the arm.
        let m = std::sync::Arc::new(Model::signbot());
        let mut sim = Sim::new(&m, &config(Engine::Articulated)).unwrap();
        let mut target = m.zero_pose();
        let s = m.dof("right_shoulder_flexion_joint").unwrap();
        target[s] = std::f64::consts::FRAC_PI_2;
        sim.set_targets(&target).unwrap();
        for _ in 0..960 {
            sim.step().unwrap();
        }
        let poses = m.link_poses(sim.positions());
        let shoulder = poses[m.link("right_shoulder_flexion_link").unwrap()]
            .translation
            .vector;
        let (mut mass, mut moment) = (0.0, 0.0);
        for (l, link) in m.links().iter().enumerate() {
            if link.name.starts_with("right_")
                && !link.name.contains("thigh")
                && !link.name.contains("shank")
                && !link.name.contains("foot")
            {
                let c = poses[l] * nalgebra::Point3::from(link.com);
                mass += link.mass;
                moment += link.mass * (c.x - shoulder.x);
            }
        }
        let expected = 9.81 * moment / sim.gains()[s].kp;
        let err = target[s] - sim.positions()[s];
        assert!(
            mass > 2.0 && (err - expected).abs() < 0.1 * expected,
            "sag {err} vs {expected}"
        );
    }

    #[test]
    fn same_inputs_give_bitwise_identical_runs() {
        let m = std::sync::Arc::new(Model::signbot());
        for engine in ENGINES {
            let mut a = Sim::new(&m, &config(engine)).unwrap();
            let mut b = Sim::new(&m, &config(engine)).unwrap();
            run(&mut a, 200);
            run(&mut b, 200);
            assert_eq!(a.positions(), b.positions());
            assert_eq!(a.velocities(), b.velocities());
            assert!(a.positions().iter().any(|&q| q != 0.0));
        }
    }

    #[test]
    fn set_state_is_exact_and_replays() {
        let m = std::sync::Arc::new(Model::signbot());
        for engine in ENGINES {
            let mut sim = Sim::new(&m, &config(engine)).unwrap();
            let clip = demo::wave(&m);
            let (q, qd) = (clip.pose(0.3), clip.velocity(0.3));
            sim.set_state(&q, &qd).unwrap();
            for (i, d) in m.dofs().iter().enumerate() {
                assert!(
                    (sim.positions()[i] - d.clamp(q[i])).abs() < 1e-6,
                    "{}",
                    d.name
                );
                assert!((sim.velocities()[i] - qd[i]).abs() < 1e-6, "{}", d.name);
            }
            run(&mut sim, 50);
            let after = sim.positions().to_vec();
            let mut again = Sim::new(&m, &config(engine)).unwrap();
            again.set_state(&q, &qd).unwrap();
            run(&mut again, 50);
            assert_eq!(
                after,
                again.positions(),
                "{engine:?}: state is a pure function of the inputs"
            );
        }
    }

    #[test]
    fn targets_outside_limits_are_clamped_and_bad_input_refused() {
        let m = std::sync::Arc::new(Model::signbot());
        let mut sim = Sim::new(&m, &SimConfig::default()).unwrap();
        let e = m.dof("right_elbow_joint").unwrap();
        let mut t = m.zero_pose();
        t[e] = 9.0;
        sim.set_targets(&t).unwrap();
        assert_eq!(sim.targets()[e], m.dofs()[e].upper);
        t[e] = f64::NAN;
        let err = sim.set_targets(&t).unwrap_err();
        assert!(err.to_string().contains("right_elbow_joint"), "{err}");
        let err = sim.set_targets(&[0.0; 3]).unwrap_err();
        assert!(matches!(err, SimError::Length { got: 3, .. }), "{err}");
        assert_eq!(
            sim.targets()[e],
            m.dofs()[e].upper,
            "a refused input changes nothing"
        );
    }

    #[test]
    fn joint_limits_stop_the_joint() {
        let m = std::sync::Arc::new(Model::signbot());
        for engine in ENGINES {
            let mut sim = Sim::new(&m, &config(engine)).unwrap();
            let e = m.dof("left_elbow_joint").unwrap();
            let mut qd = vec![0.0; m.ndofs()];
            qd[e] = 30.0;
            let mut q = m.zero_pose();
            q[e] = 2.5;
            sim.set_state(&q, &qd).unwrap();
            sim.set_targets(&q).unwrap();
            for _ in 0..10 {
                sim.step().unwrap();
                assert!(
                    sim.positions()[e] <= m.dofs()[e].upper + 0.02,
                    "{engine:?} {}",
                    sim.positions()[e]
                );
            }
        }
    }

    #[test]
    fn divergence_is_detected_and_reported() {
        let m = std::sync::Arc::new(Model::signbot());
        for engine in ENGINES {
            let mut sim = Sim::new(&m, &config(engine)).unwrap();
            sim.corrupt_for_test();
            let err = sim.step().unwrap_err();
            assert!(matches!(err, SimError::Diverged { .. }), "{err}");
            assert!(
                matches!(sim.step(), Err(SimError::Diverged { .. })),
                "stays failed until reset"
            );
            sim.set_state(&m.zero_pose(), &vec![0.0; m.ndofs()])
                .unwrap();
            sim.step().unwrap();
        }
    }

    /// The G1's right elbow bent to a right angle, held there by its servo under
    /// `variation`: its sag below the target, and how far it moved in the first 5 ms.
    fn g1_elbow(variation: &Variation) -> (f64, f64) {
        let m = std::sync::Arc::new(Model::body("g1").unwrap());
        let mut sim = Sim::new(&m, &SimConfig::default()).unwrap();
        sim.vary(variation).unwrap();
        let e = m.dof("right_elbow_joint").unwrap();
        let mut target = m.zero_pose();
        target[e] = std::f64::consts::FRAC_PI_2;
        sim.set_targets(&target).unwrap();
        sim.step().unwrap();
        let early = sim.positions()[e];
        for _ in 0..480 {
            sim.step().unwrap();
        }
        (target[e] - sim.positions()[e], early)
    }

    #[test]
    fn a_robots_servo_sags_by_its_load_over_its_gain_and_its_armature_slows_it() {
        let n = Model::body("g1").unwrap().ndofs();
        // Without friction, whose dead band would hide part of the sag, and damped well (the
        // waist's published 300/3 leaves the torso rocking for seconds).
        let mut plain = Variation::none(n);
        plain.friction.fill(0.0);
        plain.kd.fill(4.0);
        plain.command_latency_s = Some(0.0);
        let (sag, early) = g1_elbow(&plain);
        assert!(sag > 0.002, "the forearm hangs below its target: {sag}");
        // Only the elbow stiffer, so the shoulder above it sags as before.
        let mut stiff = plain.clone();
        stiff.kp[Model::body("g1").unwrap().dof("right_elbow_joint").unwrap()] = 3.0;
        let (stiff_sag, _) = g1_elbow(&stiff);
        assert!(
            (stiff_sag * 3.0 - sag).abs() < 0.05 * sag,
            "3x kp, a third of the sag: {stiff_sag} vs {sag}"
        );
        let heavy = Variation {
            mass: vec![1.15; n],
            ..plain.clone()
        };
        let (heavy_sag, _) = g1_elbow(&heavy);
        assert!(
            heavy_sag > 1.1 * sag && heavy_sag < 1.2 * sag,
            "15% more mass below the elbow: {heavy_sag} vs {sag}"
        );
        let inert = Variation {
            armature: vec![4.0; n],
            ..plain.clone()
        };
        let (_, inert_early) = g1_elbow(&inert);
        assert!(
            inert_early < 0.7 * early,
            "4x the rotor inertia starts slower: {inert_early} vs {early}"
        );
        // A command acts only once its latency has passed: 20 ms is four whole steps.
        let late = Variation {
            command_latency_s: Some(0.02),
            ..plain
        };
        // Against a twin that is never commanded: the two agree exactly until it acts.
        let m = std::sync::Arc::new(Model::body("g1").unwrap());
        let (mut sim, mut twin) = (
            Sim::new(&m, &SimConfig::default()).unwrap(),
            Sim::new(&m, &SimConfig::default()).unwrap(),
        );
        sim.vary(&late).unwrap();
        twin.vary(&late).unwrap();
        let e = m.dof("right_elbow_joint").unwrap();
        let mut target = m.zero_pose();
        target[e] = 1.0;
        sim.set_targets(&target).unwrap();
        let mut apart = Vec::new();
        for _ in 0..6 {
            sim.step().unwrap();
            twin.step().unwrap();
            apart.push(sim.positions()[e] - twin.positions()[e]);
        }
        assert!(
            apart[..4].iter().all(|d| *d == 0.0),
            "moved before its command came: {apart:?}"
        );
        assert!(apart[5] > 0.005, "did not follow its command: {apart:?}");
    }

    #[test]
    fn a_kinematic_robot_follows_its_commands_through_its_lag_whatever_the_load() {
        let m = std::sync::Arc::new(Model::body("g1").unwrap());
        let mut sim = Sim::new(&m, &SimConfig::default()).unwrap();
        let mut v = Variation::none(m.ndofs());
        (v.kinematic_lag_s, v.command_latency_s) = (Some(0.02), Some(0.0));
        sim.vary(&v).unwrap();
        let (e, s) = (
            m.dof("right_elbow_joint").unwrap(),
            m.dof("right_shoulder_pitch_joint").unwrap(),
        );
        let mut target = m.zero_pose();
        target[e] = 1.0;
        sim.set_targets(&target).unwrap();
        let dt = SimConfig::default().dt();
        for k in 1..=24 {
            sim.step().unwrap();
            // The servo's updates compose to the lag's exponential at every step's end.
            let expected = 1.0 - (-(k as f64) * dt / 0.02).exp();
            let q = sim.positions()[e];
            assert!((q - expected).abs() < 1e-9, "step {k}: {q} vs {expected}");
            // No dynamics: gravity does not pull the shoulder off its zero target.
            assert_eq!(sim.positions()[s], 0.0);
        }
        // The links are where the joints are: the hand moved as the elbow did.
        let hand = m.link("right_wrist_yaw_link").unwrap();
        let moved = sim.link_pose(hand).translation.vector;
        sim.set_state(&target, &vec![0.0; m.ndofs()]).unwrap();
        let there = sim.link_pose(hand).translation.vector;
        sim.set_state(&m.zero_pose(), &vec![0.0; m.ndofs()])
            .unwrap();
        let home = sim.link_pose(hand).translation.vector;
        let (gone, left) = ((moved - home).norm(), (there - moved).norm());
        assert!(gone > 0.05 && left < 0.05 * gone, "{gone} {left}");
    }

    #[test]
    fn a_robots_body_needs_the_articulated_engine_and_keeps_its_variation() {
        let m = std::sync::Arc::new(Model::body("gr1t2").unwrap());
        let e = Sim::new(&m, &config(Engine::Rapier))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("sim.engine") && e.contains("gr1t2"), "{e}");
        // Signbot's body has no servo: its joint states are its state.
        let s = std::sync::Arc::new(Model::signbot());
        let mut sim = Sim::new(&s, &SimConfig::default()).unwrap();
        run(&mut sim, 10);
        assert_eq!(sim.measured_positions(), sim.positions());
        let mut v = Variation::none(s.ndofs());
        v.mass[3] = 1.1;
        let e = Sim::new(&s, &config(Engine::Rapier))
            .unwrap()
            .vary(&v)
            .unwrap_err()
            .to_string();
        assert!(e.contains("sim.engine"), "{e}");
        // A variation outlives a divergence's rebuild.
        let mut sim = Sim::new(&m, &SimConfig::default()).unwrap();
        let mut stiff = Variation::none(m.ndofs());
        stiff.kp.fill(2.0);
        sim.vary(&stiff).unwrap();
        sim.corrupt_for_test();
        assert!(sim.step().is_err());
        sim.set_state(&m.zero_pose(), &vec![0.0; m.ndofs()])
            .unwrap();
        assert_eq!(sim.servo_gains().0[0], 2.0 * m.pd(0).kp);
    }

    #[test]
    fn a_bad_config_is_refused_naming_the_field() {
        let m = std::sync::Arc::new(Model::signbot());
        let cfg = SimConfig {
            physics_hz: 0.0,
            ..SimConfig::default()
        };
        let e = Sim::new(&m, &cfg).err().unwrap();
        assert!(
            matches!(e, SimError::Config(ref i) if i.field == "sim.physics_hz"),
            "{e}"
        );
    }
}
