//! Physics of the signer: a rapier3d multibody built from the [`Model`], with per-joint PD
//! position control.
//!
//! Reduced coordinates (a multibody) keep the joints exact: no drift between links, and joint
//! angles read straight from the solver. Links joined by fixed joints are merged into one rigid
//! body, and no colliders are created: signing needs no contacts, and PyBullet also ignores
//! self-collision by default.
//!
//! PD control uses rapier's force-based motor, an implicit PD
//! `τ = kp·(q* − q − dt·q̇) − kd·q̇`, so the paper's gains carry over unchanged; torques are
//! clamped to each class's limit. The simulator keeps its own clock (step count × dt) and
//! never sleeps, so a run is a pure function of its inputs.

mod config;

pub use config::{Pd, PdGains, SimConfig};

use crate::model::Model;
use nalgebra::{Isometry3, Matrix3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d::glamx::{Mat3, Quat, Vec3};
use rapier3d::math::Pose;
use rapier3d::prelude::*;

/// Errors from the simulator.
#[derive(Clone, Debug, thiserror::Error)]
pub enum SimError {
    /// A configuration value is unusable.
    #[error("invalid simulation config: {0}")]
    Config(String),
    /// A torque limit in the config exceeds what the URDF says the joint can take.
    #[error("joint `{joint}`: configured max_torque {configured} N·m exceeds the URDF effort limit {urdf} N·m")]
    TorqueAboveUrdf {
        /// The joint.
        joint: String,
        /// Configured limit.
        configured: f64,
        /// URDF effort.
        urdf: f64,
    },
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
    /// The physics produced NaN or infinity; the state is lost until [`Sim::set_state`].
    #[error("physics diverged at step {step}: joint `{joint}` {quantity} is {value}")]
    Diverged {
        /// Step count when detected.
        step: u64,
        /// First joint found bad.
        joint: String,
        /// "position" or "velocity".
        quantity: &'static str,
        /// The value.
        value: f64,
    },
}

/// Where a model link lives in the physics: its rigid body and its pose within it.
#[derive(Clone, Copy, Debug)]
struct Placement {
    body: usize,
    offset: Isometry3<f64>,
}

/// The simulated signer.
pub struct Sim {
    model: Model,
    config: SimConfig,
    gains: Vec<Pd>,
    params: IntegrationParameters,
    gravity: Vec3,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    /// Rapier body of each physics body (index 0 is the fixed root).
    handles: Vec<RigidBodyHandle>,
    /// Placement of each model link.
    placements: Vec<Placement>,
    /// Multibody link id of each DoF.
    dof_links: Vec<usize>,
    multibody: MultibodyIndex,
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
    pub fn new(model: &Model, config: &SimConfig) -> Result<Self, SimError> {
        config.validate().map_err(SimError::Config)?;
        let gains: Vec<Pd> = model
            .dofs()
            .iter()
            .map(|d| config.pd.get(d.class))
            .collect();
        for (d, pd) in model.dofs().iter().zip(&gains) {
            if pd.max_torque > d.effort + 1e-9 {
                return Err(SimError::TorqueAboveUrdf {
                    joint: d.name.clone(),
                    configured: pd.max_torque,
                    urdf: d.effort,
                });
            }
        }

        // Merge fixed children into their parent's body.
        let root = model.root();
        let mut placements = vec![
            Placement {
                body: usize::MAX,
                offset: Isometry3::identity()
            };
            model.links().len()
        ];
        placements[root] = Placement {
            body: 0,
            offset: Isometry3::identity(),
        };
        let mut body_joint: Vec<Option<usize>> = vec![None];
        for (ji, j) in model.joints().iter().enumerate() {
            let parent = placements[j.parent];
            placements[j.child] = if j.dof.is_some() {
                body_joint.push(Some(ji));
                Placement {
                    body: body_joint.len() - 1,
                    offset: Isometry3::identity(),
                }
            } else {
                Placement {
                    body: parent.body,
                    offset: parent.offset * j.origin,
                }
            };
        }
        let mut mass = vec![MassSum::default(); body_joint.len()];
        for (link, p) in model.links().iter().zip(&placements) {
            mass[p.body].add(link.mass, &p.offset, &link.com, &link.inertia);
        }

        let mut bodies = RigidBodySet::new();
        let mut handles = Vec::with_capacity(body_joint.len());
        let zero_poses = model.link_poses(&model.zero_pose());
        for (b, joint) in body_joint.iter().enumerate() {
            let builder = match joint {
                None => RigidBodyBuilder::fixed(),
                Some(_) => RigidBodyBuilder::dynamic()
                    .can_sleep(false)
                    .additional_mass_properties(mass[b].to_rapier()),
            };
            let pose = match joint {
                None => Isometry3::identity(),
                Some(ji) => zero_poses[model.joints()[*ji].child],
            };
            handles.push(bodies.insert(builder.pose(to_pose(&pose)).build()));
        }

        let mut multibody_joints = MultibodyJointSet::new();
        for (b, joint) in body_joint.iter().enumerate().skip(1) {
            let ji = joint.expect("non-root bodies have a joint");
            let j = &model.joints()[ji];
            let d = j.dof.expect("bodies start at revolute joints");
            let dof = &model.dofs()[d];
            let parent = placements[j.parent];
            // The free axis of a rapier revolute joint is the joint frame's X.
            let x_to_axis = UnitQuaternion::rotation_between(&Vector3::x(), &j.axis)
                .unwrap_or_else(|| {
                    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
                });
            let frame1 = parent.offset * j.origin * x_to_axis;
            let frame2 = Isometry3::from_parts(Translation3::identity(), x_to_axis);
            let pd = gains[d];
            let mut builder = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(to_pose(&frame1))
                .local_frame2(to_pose(&frame2))
                .motor_model(JointAxis::AngX, MotorModel::ForceBased)
                .motor_position(JointAxis::AngX, 0.0, pd.kp as f32, pd.kd as f32)
                .motor_max_force(JointAxis::AngX, pd.max_torque as f32)
                .contacts_enabled(false);
            if config.joint_limits {
                builder = builder.limits(JointAxis::AngX, [dof.lower as f32, dof.upper as f32]);
            }
            multibody_joints.insert(handles[parent.body], handles[b], builder.build(), true);
        }
        let link_of = |b: usize| {
            multibody_joints
                .rigid_body_link(handles[b])
                .copied()
                .expect("every body is in the multibody")
        };
        let multibody = link_of(1).multibody;
        let mut dof_links = vec![0; model.ndofs()];
        for (b, joint) in body_joint.iter().enumerate().skip(1) {
            let d = model.joints()[joint.expect("joint")].dof.expect("revolute");
            let link = link_of(b);
            debug_assert_eq!(
                link.multibody, multibody,
                "one multibody for the whole body"
            );
            dof_links[d] = link.id;
        }

        let params = IntegrationParameters {
            dt: (1.0 / config.physics_hz) as f32,
            num_solver_iterations: config.substeps,
            ..Default::default()
        };
        let n = model.ndofs();
        let mut sim = Sim {
            model: model.clone(),
            config: config.clone(),
            gains,
            params,
            gravity: Vec3::new(0.0, 0.0, -config.gravity as f32),
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: DefaultBroadPhase::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints,
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            handles,
            placements,
            dof_links,
            multibody,
            targets: vec![0.0; n],
            target_velocities: vec![0.0; n],
            q: vec![0.0; n],
            qd: vec![0.0; n],
            steps: 0,
            diverged: None,
        };
        // A fixed-root multibody must be stepped once before its state can be set.
        sim.targets = model.zero_pose();
        sim.raw_step();
        sim.set_state(&model.zero_pose(), &vec![0.0; n])?;
        sim.steps = 0;
        Ok(sim)
    }

    /// The model simulated.
    pub fn model(&self) -> &Model {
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
        self.steps = 0;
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
    /// of the step, clamped to the torque limit: with the implicit motor this is the torque
    /// that was applied.
    pub fn torques(&self) -> Vec<f64> {
        (0..self.q.len())
            .map(|i| {
                let pd = self.gains[i];
                (pd.kp * (self.targets[i] - self.q[i])
                    + pd.kd * (self.target_velocities[i] - self.qd[i]))
                    .clamp(-pd.max_torque, pd.max_torque)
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
        self.raw_step();
        self.steps += 1;
        let bad = |v: &[f64]| v.iter().position(|x| !x.is_finite());
        let found = bad(&self.q)
            .map(|i| (i, "position", self.q[i]))
            .or_else(|| bad(&self.qd).map(|i| (i, "velocity", self.qd[i])));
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

    fn raw_step(&mut self) {
        {
            let mb = self
                .multibody_joints
                .get_multibody_mut(self.multibody)
                .expect("multibody exists");
            let dt = self.config.dt();
            for (d, &link) in self.dof_links.iter().enumerate() {
                let pd = self.gains[d];
                // Rapier drives the velocity toward v* − kp/(dt·kp + kd)·(q − q*); scaling v* by
                // kd/(dt·kp + kd) makes that exactly τ = kp(q* − q − dt·q̇) + kd(q̇* − q̇).
                let v = self.target_velocities[d] * pd.kd / (dt * pd.kp + pd.kd);
                mb.link_mut(link)
                    .expect("link exists")
                    .joint
                    .data
                    .set_motor(
                        JointAxis::AngX,
                        self.targets[d] as f32,
                        v as f32,
                        pd.kp as f32,
                        pd.kd as f32,
                    );
            }
        }
        self.pipeline.step(
            self.gravity,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
        self.read_state();
    }

    fn read_state(&mut self) {
        let mb = self
            .multibody_joints
            .get_multibody(self.multibody)
            .expect("multibody exists");
        let vel = mb.generalized_velocity();
        for (d, &link) in self.dof_links.iter().enumerate() {
            let l = mb.link(link).expect("link exists");
            self.q[d] = l.joint().coords()[3] as f64;
            self.qd[d] = vel[l.assembly_id()] as f64;
        }
    }

    /// Sets joint positions and velocities (reference-state initialisation). Positions are
    /// clamped into the joint limits. Clears a previous divergence.
    pub fn set_state(&mut self, q: &[f64], qd: &[f64]) -> Result<(), SimError> {
        self.check("position", q)?;
        self.check("velocity", qd)?;
        if self.diverged.is_some() {
            // The solver's internal state is lost: rebuild it, keeping the clock and targets.
            let (steps, targets, velocities) = (
                self.steps,
                self.targets.clone(),
                self.target_velocities.clone(),
            );
            *self = Sim::new(&self.model, &self.config)?;
            self.steps = steps;
            self.targets = targets;
            self.target_velocities = velocities;
        }
        let mb = self
            .multibody_joints
            .get_multibody_mut(self.multibody)
            .expect("multibody exists");
        let mut disp = vec![0.0f32; mb.ndofs()];
        let mut vel = vec![0.0f32; mb.ndofs()];
        for (d, &link) in self.dof_links.iter().enumerate() {
            let l = mb.link(link).expect("link exists");
            let want = self.model.dofs()[d].clamp(q[d]);
            disp[l.assembly_id()] = want as f32 - l.joint().coords()[3];
            vel[l.assembly_id()] = qd[d] as f32;
        }
        mb.apply_displacements(&disp);
        mb.generalized_velocity_mut().copy_from_slice(&vel);
        mb.forward_kinematics(&self.bodies, false);
        mb.update_rigid_bodies(&mut self.bodies, true);
        // Rigid-body velocities follow from the joint velocities through each link's Jacobian
        // (linear velocity of the centre of mass, then angular velocity).
        let v = nalgebra::DVector::from_vec(vel);
        for link in mb.links() {
            let bv = mb.body_jacobian(link.link_id()) * &v;
            let rb = &mut self.bodies[link.rigid_body_handle()];
            rb.set_linvel(Vec3::new(bv[0], bv[1], bv[2]), false);
            rb.set_angvel(Vec3::new(bv[3], bv[4], bv[5]), false);
        }
        self.read_state();
        Ok(())
    }

    /// World pose of every model link (indexed like [`Model::links`]).
    pub fn link_poses(&self) -> Vec<Isometry3<f64>> {
        self.placements
            .iter()
            .map(|p| self.body_pose(p.body) * p.offset)
            .collect()
    }

    /// World pose of one model link.
    pub fn link_pose(&self, link: usize) -> Isometry3<f64> {
        let p = self.placements[link];
        self.body_pose(p.body) * p.offset
    }

    fn body_pose(&self, body: usize) -> Isometry3<f64> {
        from_pose(self.bodies[self.handles[body]].position())
    }

    /// Number of rigid bodies in the physics (fixed links merged).
    pub fn body_count(&self) -> usize {
        self.handles.len()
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

/// Mass properties of merged links, accumulated in f64 about the body origin.
#[derive(Clone, Copy, Debug, Default)]
struct MassSum {
    mass: f64,
    first_moment: Vector3<f64>,
    /// Inertia about the body origin.
    inertia_origin: Matrix3<f64>,
}

impl MassSum {
    fn add(
        &mut self,
        mass: f64,
        pose: &Isometry3<f64>,
        com: &Vector3<f64>,
        inertia: &Matrix3<f64>,
    ) {
        if mass <= 0.0 {
            return;
        }
        let r = pose.rotation.to_rotation_matrix();
        let c = pose * nalgebra::Point3::from(*com);
        let c = c.coords;
        let rotated = r.matrix() * inertia * r.matrix().transpose();
        // Parallel axis: I_o = I_c + m (|c|² I − c cᵀ).
        let shift = mass * (Matrix3::identity() * c.norm_squared() - c * c.transpose());
        self.mass += mass;
        self.first_moment += mass * c;
        self.inertia_origin += rotated + shift;
    }

    fn to_rapier(self) -> MassProperties {
        if self.mass <= 0.0 {
            return MassProperties::default();
        }
        let c = self.first_moment / self.mass;
        let about_com = self.inertia_origin
            - self.mass * (Matrix3::identity() * c.norm_squared() - c * c.transpose());
        let m = about_com.cast::<f32>();
        MassProperties::with_inertia_matrix(
            Vec3::new(c.x as f32, c.y as f32, c.z as f32),
            self.mass as f32,
            Mat3::from_cols_array(&[
                m[(0, 0)],
                m[(1, 0)],
                m[(2, 0)],
                m[(0, 1)],
                m[(1, 1)],
                m[(2, 1)],
                m[(0, 2)],
                m[(1, 2)],
                m[(2, 2)],
            ]),
        )
    }
}

fn to_pose(p: &Isometry3<f64>) -> Pose {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    Pose::from_parts(
        Vec3::new(t.x as f32, t.y as f32, t.z as f32),
        Quat::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize(),
    )
}

fn from_pose(p: &Pose) -> Isometry3<f64> {
    let t = p.translation;
    let r = p.rotation;
    Isometry3::from_parts(
        Translation3::new(t.x as f64, t.y as f64, t.z as f64),
        UnitQuaternion::new_normalize(Quaternion::new(
            r.w as f64, r.x as f64, r.y as f64, r.z as f64,
        )),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::demo;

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
    fn link_poses_agree_with_forward_kinematics() {
        let m = Model::signbot();
        let mut sim = Sim::new(&m, &SimConfig::default()).unwrap();
        run(&mut sim, 120);
        let fk = m.link_poses(sim.positions());
        for (l, (a, b)) in fk.iter().zip(sim.link_poses()).enumerate() {
            let dp = (a.translation.vector - b.translation.vector).norm();
            let da = a.rotation.angle_to(&b.rotation);
            assert!(
                dp < 1e-5 && da < 1e-4,
                "{}: {dp} m, {da} rad",
                m.links()[l].name
            );
        }
    }

    #[test]
    fn pd_holds_a_pose_against_gravity() {
        let m = Model::signbot();
        let mut sim = Sim::new(&m, &SimConfig::default()).unwrap();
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
            assert!(err < 0.03, "{}: {err}", d.name);
            assert!(sim.velocities()[i].abs() < 0.05, "{} still moving", d.name);
        }
        let tau = sim.torques();
        let s = m.dof("right_shoulder_flexion_joint").unwrap();
        // Holding a 2.2 kg arm out: a few N·m of gravity torque, under the 100 N·m limit.
        assert!(tau[s].abs() > 1.0 && tau[s].abs() < 100.0, "{}", tau[s]);
    }

    #[test]
    fn same_inputs_give_bitwise_identical_runs() {
        let m = Model::signbot();
        let mut a = Sim::new(&m, &SimConfig::default()).unwrap();
        let mut b = Sim::new(&m, &SimConfig::default()).unwrap();
        run(&mut a, 200);
        run(&mut b, 200);
        assert_eq!(a.positions(), b.positions());
        assert_eq!(a.velocities(), b.velocities());
        assert!(a.positions().iter().any(|&q| q != 0.0));
    }

    #[test]
    fn set_state_is_exact_and_replays() {
        let m = Model::signbot();
        let mut sim = Sim::new(&m, &SimConfig::default()).unwrap();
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
        sim.set_state(&q, &qd).unwrap();
        sim.reset_clock();
        let mut again = Sim::new(&m, &SimConfig::default()).unwrap();
        again.set_state(&q, &qd).unwrap();
        run(&mut again, 50);
        assert_eq!(
            after,
            again.positions(),
            "state is a pure function of the inputs"
        );
    }

    #[test]
    fn targets_outside_limits_are_clamped_and_bad_input_refused() {
        let m = Model::signbot();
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
    fn divergence_is_detected_and_reported() {
        let m = Model::signbot();
        let mut sim = Sim::new(&m, &SimConfig::default()).unwrap();
        // Corrupt the solver's state directly, as a numerical blow-up would.
        let mb = sim
            .multibody_joints
            .get_multibody_mut(sim.multibody)
            .unwrap();
        mb.generalized_velocity_mut()[5] = f32::INFINITY;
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

    #[test]
    fn config_torque_above_urdf_effort_is_refused() {
        let m = Model::signbot();
        let mut cfg = SimConfig::default();
        cfg.pd.elbow.max_torque = 1000.0;
        let e = Sim::new(&m, &cfg).err().unwrap();
        assert!(e.to_string().contains("elbow"), "{e}");
        cfg.pd.elbow.max_torque = 60.0;
        cfg.physics_hz = 0.0;
        assert!(matches!(Sim::new(&m, &cfg), Err(SimError::Config(_))));
    }
}
