//! The rapier3d engine: one reduced-coordinate multibody, one rigid body per physics body,
//! revolute multibody joints with force-based motors as the PD servos.

use super::plan::{BodyPlan, MassSum};
use super::{Pd, Servo};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d::glamx::{Mat3, Quat, Vec3};
use rapier3d::math::Pose;
use rapier3d::prelude::*;

/// The rapier world holding the body.
pub(super) struct RapierWorld {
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
    /// Multibody link id of each DoF.
    dof_links: Vec<usize>,
    multibody: MultibodyIndex,
}

impl RapierWorld {
    /// Builds the multibody; `gains` per DoF, `limits` per DoF when hard stops are wanted.
    pub fn new(
        plan: &[BodyPlan],
        gains: &[Pd],
        limits: Option<&[(f64, f64)]>,
        dt: f64,
        substeps: usize,
        gravity: f64,
    ) -> Self {
        let mut bodies = RigidBodySet::new();
        let mut handles = Vec::with_capacity(plan.len());
        for b in plan {
            let builder = match b.dof {
                None => RigidBodyBuilder::fixed(),
                Some(_) => RigidBodyBuilder::dynamic()
                    .can_sleep(false)
                    .additional_mass_properties(to_rapier(&b.mass)),
            };
            handles.push(bodies.insert(builder.pose(to_pose(&b.zero_pose)).build()));
        }
        let mut multibody_joints = MultibodyJointSet::new();
        for (b, body) in plan.iter().enumerate().skip(1) {
            let d = body.dof.expect("non-root bodies have a DoF");
            // The free axis of a rapier revolute joint is the joint frame's X.
            let x_to_axis = UnitQuaternion::rotation_between(&Vector3::x(), &body.axis)
                .unwrap_or_else(|| {
                    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
                });
            let frame1 = body.origin * x_to_axis;
            let frame2 = Isometry3::from_parts(Translation3::identity(), x_to_axis);
            let pd = gains[d];
            let mut builder = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(to_pose(&frame1))
                .local_frame2(to_pose(&frame2))
                .motor_model(JointAxis::AngX, MotorModel::ForceBased)
                .motor_position(JointAxis::AngX, 0.0, pd.kp as f32, pd.kd as f32)
                .motor_max_force(JointAxis::AngX, pd.max_torque as f32)
                .contacts_enabled(false);
            if let Some(l) = limits {
                builder = builder.limits(JointAxis::AngX, [l[d].0 as f32, l[d].1 as f32]);
            }
            multibody_joints.insert(handles[body.parent], handles[b], builder.build(), true);
        }
        let link_of = |b: usize| {
            multibody_joints
                .rigid_body_link(handles[b])
                .copied()
                .expect("every body is in the multibody")
        };
        let multibody = link_of(1).multibody;
        let mut dof_links = vec![0; plan.len() - 1];
        for (b, body) in plan.iter().enumerate().skip(1) {
            dof_links[body.dof.expect("DoF")] = link_of(b).id;
        }
        let params = IntegrationParameters {
            dt: dt as f32,
            num_solver_iterations: substeps,
            ..Default::default()
        };
        RapierWorld {
            params,
            gravity: Vec3::new(0.0, 0.0, -gravity as f32),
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
            dof_links,
            multibody,
        }
    }

    fn multibody_mut(&mut self) -> &mut Multibody {
        self.multibody_joints
            .get_multibody_mut(self.multibody)
            .expect("multibody exists")
    }

    /// One physics step toward the PD targets; then reads the state into `q`, `qd`. The
    /// step length and solver iterations were fixed at construction.
    fn advance(&mut self, servo: &Servo, q: &mut [f64], qd: &mut [f64]) {
        let dt = self.params.dt as f64;
        let links = self.dof_links.clone();
        let mb = self.multibody_mut();
        for (d, &link) in links.iter().enumerate() {
            let (kp, kd) = (servo.kp[d], servo.kd[d]);
            // Rapier drives the velocity toward v* − kp/(dt·kp + kd)·(q − q*); scaling v* by
            // kd/(dt·kp + kd) makes that exactly τ = kp(q* − q − dt·q̇) + kd(q̇* − q̇).
            let v = servo.target_velocity[d] * kd / (dt * kp + kd);
            mb.link_mut(link)
                .expect("link exists")
                .joint
                .data
                .set_motor(
                    JointAxis::AngX,
                    servo.target[d] as f32,
                    v as f32,
                    kp as f32,
                    kd as f32,
                );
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
        self.read_state(q, qd);
    }

    /// Joint positions and velocities of the multibody.
    fn read_state(&self, q: &mut [f64], qd: &mut [f64]) {
        let mb = self
            .multibody_joints
            .get_multibody(self.multibody)
            .expect("multibody exists");
        let vel = mb.generalized_velocity();
        for (d, &link) in self.dof_links.iter().enumerate() {
            let l = mb.link(link).expect("link exists");
            q[d] = l.joint().coords()[3] as f64;
            qd[d] = vel[l.assembly_id()] as f64;
        }
    }

    /// Sets joint positions and velocities, and the rigid bodies to match.
    fn write_state(&mut self, q: &[f64], qd: &[f64]) {
        let links = self.dof_links.clone();
        let mb = self
            .multibody_joints
            .get_multibody_mut(self.multibody)
            .expect("multibody exists");
        let mut disp = vec![0.0f32; mb.ndofs()];
        let mut vel = vec![0.0f32; mb.ndofs()];
        for (d, &link) in links.iter().enumerate() {
            let l = mb.link(link).expect("link exists");
            disp[l.assembly_id()] = q[d] as f32 - l.joint().coords()[3];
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
    }
}

impl super::Solver for RapierWorld {
    fn step(
        &mut self,
        servo: &Servo,
        _dt: f64,
        _substeps: usize,
        q: &mut [f64],
        qd: &mut [f64],
    ) -> bool {
        self.advance(servo, q, qd);
        true
    }

    fn set_state(&mut self, q: &[f64], qd: &[f64], q_out: &mut [f64], qd_out: &mut [f64]) {
        self.write_state(q, qd);
        self.read_state(q_out, qd_out);
    }

    fn body_pose(&self, body: usize) -> Isometry3<f64> {
        from_pose(self.bodies[self.handles[body]].position())
    }

    fn vary_mass(&mut self, scale: &[f64], com: &[[f64; 3]]) -> bool {
        // Only the nominal body: rapier's multibody keeps its mass properties.
        scale.iter().all(|s| *s == 1.0) && com.iter().flatten().all(|c| *c == 0.0)
    }

    #[cfg(test)]
    fn corrupt(&mut self, _qd: &mut [f64]) {
        self.multibody_mut().generalized_velocity_mut()[5] = f32::INFINITY;
    }
}

fn to_rapier(m: &MassSum) -> MassProperties {
    let Some((mass, com, inertia)) = m.about_com() else {
        return MassProperties::default();
    };
    let i = inertia.cast::<f32>();
    MassProperties::with_inertia_matrix(
        Vec3::new(com.x as f32, com.y as f32, com.z as f32),
        mass as f32,
        Mat3::from_cols_array(&[
            i[(0, 0)],
            i[(1, 0)],
            i[(2, 0)],
            i[(0, 1)],
            i[(1, 1)],
            i[(2, 1)],
            i[(0, 2)],
            i[(1, 2)],
            i[(2, 2)],
        ]),
    )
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
