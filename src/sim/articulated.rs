//! A reduced-coordinate engine for a tree of revolute joints on a fixed root, written for this
//! body: O(n) per step where rapier's multibody works with dense matrices.
//!
//! Per step (all in world coordinates, f64; Featherstone, *Rigid Body Dynamics Algorithms*,
//! ch. 7 and 9):
//! - forward kinematics of every body, its joint's spatial axis and its spatial inertia, all
//!   about the world origin, so no frame changes are needed between bodies;
//! - velocities and the velocity-product terms, once;
//! - the implicit PD of rapier's force-based motor, `τ = kp(q* − q − dt·q̇⁺) + kd(q̇* − q̇⁺)`,
//!   which adds `kp·dt² + kd·dt` to each joint's own inertia: `(M + D) q̈ = τ_ff − C`, solved
//!   by the articulated-body algorithm (D enters where a joint's armature would);
//!   (or, as [`PdScheme::StablePd`], the stable PD `τ = kp(q* − q − dt·q̇) + kd(q̇* − q̇⁺)`,
//!   which adds only `kd·dt`; or, as [`Law::Robot`], a robot's digital servo
//!   `τ = kp(q* − q) + kd(q̇* − q̇⁺)`, its damping implicit as MuJoCo's `implicitfast` takes
//!   a position actuator's);
//! - a motor's armature (reflected rotor inertia) on its joint's diagonal, and friction:
//!   viscous `−b q̇⁺` (implicit) and Coulomb `−f tanh(q̇/ε)` (linearised about `q̇`), neither
//!   limited by the motor's torque;
//! - torque limits by an active set: a joint whose PD torque would exceed its limit gets the
//!   limit as an explicit torque and the accelerations are solved again;
//! - position limits by a second active set: a joint that would pass its limit gets the
//!   acceleration that lands it there (hybrid dynamics: its subtree's inertia passes to the
//!   parent whole), and is released when the stop would have to pull it;
//! - semi-implicit Euler.

use super::Servo;
use crate::config::PdScheme;

/// How the servo's torque is integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Law {
    /// `kp dt² + kd dt` join the inertia (rapier's motor).
    Implicit,
    /// `kd dt` joins the inertia, the stiffness sees `q + dt q̇` (Tan, Liu and Turk).
    StablePd,
    /// A robot's servo: stiffness explicit on `q`, damping implicit.
    Robot,
}

/// Velocity scale (rad/s) of the smoothed Coulomb friction.
const COULOMB_EPS: f64 = 0.02;
use crate::model::trig::sin_cos;
use nalgebra::{Isometry3, Matrix3, Quaternion, UnitQuaternion, Vector3};
use std::ops::{Add, AddAssign, Sub};

/// One body of the tree, in the frame of its joint.
#[derive(Clone, Debug)]
pub(super) struct Body {
    /// Parent body (0 is the fixed root).
    pub parent: usize,
    /// Canonical DoF index of this body's joint.
    pub dof: usize,
    /// Parent frame to this body's frame at zero angle.
    pub origin: Isometry3<f64>,
    /// Joint axis in this body's frame (unit).
    pub axis: Vector3<f64>,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in this body's frame.
    pub com: Vector3<f64>,
    /// Inertia about the centre of mass, in this body's frame.
    pub inertia: Matrix3<f64>,
}

/// A spatial vector about the world origin: a motion (angular velocity, velocity of the
/// body point at the origin) or a force (moment about the origin, force).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Spatial {
    ang: Vector3<f64>,
    lin: Vector3<f64>,
}

impl Spatial {
    const ZERO: Spatial = Spatial {
        ang: Vector3::new(0.0, 0.0, 0.0),
        lin: Vector3::new(0.0, 0.0, 0.0),
    };

    /// The pairing of a motion with a force (power), or of a force with a motion.
    #[inline]
    fn dot(&self, other: &Spatial) -> f64 {
        self.ang.dot(&other.ang) + self.lin.dot(&other.lin)
    }

    #[inline]
    fn scale(&self, s: f64) -> Spatial {
        Spatial {
            ang: self.ang * s,
            lin: self.lin * s,
        }
    }

    /// `self ×ₘ m`: the rate of change of motion `m` carried by a body moving with `self`.
    #[inline]
    fn cross_motion(&self, m: &Spatial) -> Spatial {
        Spatial {
            ang: self.ang.cross(&m.ang),
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
        }
    }

    /// `self ×f f`: the same for a force (momentum).
    #[inline]
    fn cross_force(&self, f: &Spatial) -> Spatial {
        Spatial {
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
            lin: self.ang.cross(&f.lin),
        }
    }
}

impl Add for Spatial {
    type Output = Spatial;
    #[inline]
    fn add(self, o: Spatial) -> Spatial {
        Spatial {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }
}

impl Sub for Spatial {
    type Output = Spatial;
    #[inline]
    fn sub(self, o: Spatial) -> Spatial {
        Spatial {
            ang: self.ang - o.ang,
            lin: self.lin - o.lin,
        }
    }
}

impl AddAssign for Spatial {
    #[inline]
    fn add_assign(&mut self, o: Spatial) {
        self.ang += o.ang;
        self.lin += o.lin;
    }
}

/// A symmetric 3×3 matrix, its upper triangle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Sym3 {
    xx: f64,
    yy: f64,
    zz: f64,
    xy: f64,
    xz: f64,
    yz: f64,
}

impl Sym3 {
    /// `r m rᵀ` for a symmetric `m`.
    #[inline]
    fn rotated(r: &Matrix3<f64>, m: &Matrix3<f64>) -> Sym3 {
        let rm = r * m;
        let e = |i: usize, j: usize| rm.row(i).dot(&r.row(j));
        Sym3 {
            xx: e(0, 0),
            yy: e(1, 1),
            zz: e(2, 2),
            xy: e(0, 1),
            xz: e(0, 2),
            yz: e(1, 2),
        }
    }

    #[inline]
    fn mul(&self, v: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            self.xx * v.x + self.xy * v.y + self.xz * v.z,
            self.xy * v.x + self.yy * v.y + self.yz * v.z,
            self.xz * v.x + self.yz * v.y + self.zz * v.z,
        )
    }

    /// `self − s · u uᵀ`.
    #[inline]
    fn sub_outer(&mut self, u: &Vector3<f64>, s: f64) {
        let us = u * s;
        self.xx -= us.x * u.x;
        self.yy -= us.y * u.y;
        self.zz -= us.z * u.z;
        self.xy -= us.x * u.y;
        self.xz -= us.x * u.z;
        self.yz -= us.y * u.z;
    }
}

impl AddAssign for Sym3 {
    #[inline]
    fn add_assign(&mut self, o: Sym3) {
        self.xx += o.xx;
        self.yy += o.yy;
        self.zz += o.zz;
        self.xy += o.xy;
        self.xz += o.xz;
        self.yz += o.yz;
    }
}

/// A symmetric spatial inertia about the world origin, `[[a, b], [bᵀ, c]]`: motion to force.
#[derive(Clone, Copy, Debug, Default)]
struct Inertia {
    a: Sym3,
    b: Matrix3<f64>,
    c: Sym3,
}

impl Inertia {
    /// A rigid body of `mass` with its centre at `com` and rotational inertia `about_com`
    /// about it, all in world coordinates (parallel axes: `a = I_c + m (|c|² − c cᵀ)`).
    #[inline]
    fn rigid(mass: f64, com: &Vector3<f64>, about_com: &Sym3) -> Inertia {
        let mc = com * mass;
        Inertia {
            a: Sym3 {
                xx: about_com.xx + mc.y * com.y + mc.z * com.z,
                yy: about_com.yy + mc.x * com.x + mc.z * com.z,
                zz: about_com.zz + mc.x * com.x + mc.y * com.y,
                xy: about_com.xy - mc.x * com.y,
                xz: about_com.xz - mc.x * com.z,
                yz: about_com.yz - mc.y * com.z,
            },
            b: mc.cross_matrix(),
            c: Sym3 {
                xx: mass,
                yy: mass,
                zz: mass,
                ..Sym3::default()
            },
        }
    }

    #[inline]
    fn apply(&self, m: &Spatial) -> Spatial {
        Spatial {
            ang: self.a.mul(&m.ang) + self.b * m.lin,
            lin: self.b.tr_mul(&m.ang) + self.c.mul(&m.lin),
        }
    }

    /// `self − s · u uᵀ`.
    #[inline]
    fn sub_outer(&mut self, u: &Spatial, s: f64) {
        self.a.sub_outer(&u.ang, s);
        self.b -= (u.ang * s) * u.lin.transpose();
        self.c.sub_outer(&u.lin, s);
    }
}

impl AddAssign for Inertia {
    #[inline]
    fn add_assign(&mut self, o: Inertia) {
        self.a += o.a;
        self.b += o.b;
        self.c += o.c;
    }
}

/// The engine. Bodies are stored parents first; body 0 is the fixed root.
#[derive(Clone, Debug)]
pub(super) struct Articulated {
    bodies: Vec<Body>,
    /// The bodies' masses, centres of mass and inertias as built (a variation scales these).
    nominal: Vec<(f64, Vector3<f64>, Matrix3<f64>)>,
    /// How the servo torque is integrated.
    law: Law,
    /// Spatial acceleration of the root: gravity as an upward acceleration of the world.
    root_acc: Spatial,
    /// Positions `q` of the last forward kinematics (a step that starts where the last one
    /// ended skips it).
    fk_q: Vec<f64>,
    // Indexed by body, from the kinematics.
    poses: Vec<Isometry3<f64>>,
    /// Each joint's spatial axis: the motion of its body per unit joint rate.
    axis: Vec<Spatial>,
    rigid: Vec<Inertia>,
    // Indexed by body, from the velocities.
    vel: Vec<Spatial>,
    /// Acceleration terms of the joint's velocity: `v ×ₘ S q̇`.
    vel_acc: Vec<Spatial>,
    /// Velocity-product forces: `v ×f I v`.
    vel_force: Vec<Spatial>,
    // Indexed by body, from the articulated-body passes.
    art: Vec<Inertia>,
    art_force: Vec<Spatial>,
    /// `Iᴬ S`, `1 / (Sᵀ Iᴬ S + D)`, `τ − Sᵀ pᴬ` of each free joint.
    u: Vec<Spatial>,
    inv_d: Vec<f64>,
    e: Vec<f64>,
    acc: Vec<Spatial>,
    // Indexed by internal DoF (body − 1).
    tau_ff: Vec<f64>,
    /// `kp dt² + kd dt` (stable PD: `kd dt`): the implicit PD's addition to each joint's inertia this step.
    damping: Vec<f64>,
    /// Friction's explicit torque and its implicit addition to the inertia, and the armature:
    /// all outside the motor's torque limit.
    passive: Vec<f64>,
    passive_damping: Vec<f64>,
    /// The limit a stopped joint is held on (meaningful where `stopped` is set).
    stop_limit: Vec<f64>,
    /// The limit each joint ended the last step stopped on: the next step starts with those
    /// stops, as a joint pressed on its limit usually stays there.
    held: Vec<Option<f64>>,
    stopped: Vec<Option<f64>>,
    qdd: Vec<f64>,
    saturated: Vec<f64>,
}

impl Articulated {
    /// The same engine integrating the PD servo as `scheme` says (the default is
    /// [`PdScheme::Implicit`]).
    pub fn with_pd(mut self, scheme: PdScheme) -> Self {
        self.law = match scheme {
            PdScheme::Implicit => Law::Implicit,
            PdScheme::StablePd => Law::StablePd,
        };
        self
    }

    /// The same engine under `law`.
    pub fn with_law(mut self, law: Law) -> Self {
        self.law = law;
        self
    }

    /// `bodies[0]` is the root (its fields other than mass are ignored); the rest must come
    /// parents first. Gravity in m/s² along −Z.
    pub fn new(bodies: Vec<Body>, gravity: f64) -> Self {
        for (b, body) in bodies.iter().enumerate().skip(1) {
            assert!(body.parent < b, "bodies must be ordered parents first");
        }
        let (nb, n) = (bodies.len(), bodies.len() - 1);
        Articulated {
            nominal: bodies.iter().map(|b| (b.mass, b.com, b.inertia)).collect(),
            bodies,
            law: Law::Implicit,
            root_acc: Spatial {
                ang: Vector3::zeros(),
                lin: Vector3::new(0.0, 0.0, gravity),
            },
            fk_q: Vec::new(),
            poses: vec![Isometry3::identity(); nb],
            axis: vec![Spatial::ZERO; nb],
            rigid: vec![Inertia::default(); nb],
            vel: vec![Spatial::ZERO; nb],
            vel_acc: vec![Spatial::ZERO; nb],
            vel_force: vec![Spatial::ZERO; nb],
            art: vec![Inertia::default(); nb],
            art_force: vec![Spatial::ZERO; nb],
            u: vec![Spatial::ZERO; nb],
            inv_d: vec![0.0; nb],
            e: vec![0.0; nb],
            acc: vec![Spatial::ZERO; nb],
            tau_ff: vec![0.0; n],
            damping: vec![0.0; n],
            passive: vec![0.0; n],
            passive_damping: vec![0.0; n],
            stop_limit: vec![0.0; n],
            held: vec![None; n],
            stopped: vec![None; n],
            qdd: vec![0.0; n],
            saturated: vec![0.0; n],
        }
    }

    fn n(&self) -> usize {
        self.bodies.len() - 1
    }

    /// World pose of each body after the last [`Self::forward_kinematics`] or step.
    pub fn poses(&self) -> &[Isometry3<f64>] {
        &self.poses
    }

    /// Body poses, spatial joint axes and spatial inertias for positions `q` (canonical
    /// order).
    #[inline(always)]
    pub fn forward_kinematics(&mut self, q: &[f64]) {
        if self.fk_q == q {
            return;
        }
        for b in 1..self.bodies.len() {
            let body = &self.bodies[b];
            let frame = self.poses[body.parent] * body.origin;
            let (sin, cos) = sin_cos(0.5 * q[body.dof]);
            let turn = UnitQuaternion::new_unchecked(Quaternion::from_parts(cos, body.axis * sin));
            let pose = Isometry3::from_parts(frame.translation, frame.rotation * turn);
            let r = pose.rotation.to_rotation_matrix().into_inner();
            let (o, s) = (pose.translation.vector, r * body.axis);
            self.axis[b] = Spatial {
                ang: s,
                lin: o.cross(&s),
            };
            let com = o + r * body.com;
            self.rigid[b] = Inertia::rigid(body.mass, &com, &Sym3::rotated(&r, &body.inertia));
            self.poses[b] = pose;
        }
        self.fk_q.clear();
        self.fk_q.extend_from_slice(q);
    }

    /// Body velocities and their velocity-product terms for rates `qd` (canonical order).
    #[inline(always)]
    fn velocities(&mut self, qd: &[f64]) {
        for b in 1..self.bodies.len() {
            let body = &self.bodies[b];
            let joint = self.axis[b].scale(qd[body.dof]);
            let v = self.vel[body.parent] + joint;
            self.vel_acc[b] = v.cross_motion(&joint);
            // The rigid inertia times v, its blocks spelled out: (I_O ω + mc × v, m v − mc × ω).
            // Mass times the centre of mass, read back from the b block `[mc]×`.
            let rb = &self.rigid[b].b;
            let (mass, mc) = (body.mass, Vector3::new(rb.m32, rb.m13, rb.m21));
            let momentum = Spatial {
                ang: self.rigid[b].a.mul(&v.ang) + mc.cross(&v.lin),
                lin: v.lin * mass - mc.cross(&v.ang),
            };
            self.vel_force[b] = v.cross_force(&momentum);
            self.vel[b] = v;
        }
    }

    /// The joint torques (canonical order, into `tau`) that give the free body, under
    /// gravity and with no servo, accelerations `qdd` at positions `q` and rates `qd`:
    /// `M(q) q̈ + C(q, q̇) q̇ + g(q)` by recursive Newton–Euler on the engine's spatial
    /// quantities. Rotor armature and friction are not in it (they are the servo's).
    pub fn inverse_dynamics(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
        self.forward_kinematics(q);
        self.velocities(qd);
        let nb = self.bodies.len();
        // Outward: each body's acceleration; its force is what moves it so.
        self.acc[0] = self.root_acc;
        for b in 1..nb {
            let body = &self.bodies[b];
            let a = self.acc[body.parent] + self.vel_acc[b] + self.axis[b].scale(qdd[body.dof]);
            self.acc[b] = a;
            self.art_force[b] = self.rigid[b].apply(&a) + self.vel_force[b];
        }
        // Inward: a joint carries the forces of its whole subtree.
        for b in (1..nb).rev() {
            let f = self.art_force[b];
            tau[self.bodies[b].dof] = self.axis[b].dot(&f);
            let p = self.bodies[b].parent;
            if p != 0 {
                self.art_force[p] += f;
            }
        }
    }

    /// Joint `k`'s drive in the current active set: the explicit torque and the implicit
    /// damping added to its inertia.
    #[inline]
    fn drive(&self, k: usize, servo: &Servo) -> (f64, f64) {
        let (tau, damping) = if self.saturated[k] == 0.0 {
            (self.tau_ff[k], self.damping[k])
        } else {
            (
                self.saturated[k] * servo.max_torque[self.bodies[k + 1].dof],
                0.0,
            )
        };
        (tau + self.passive[k], damping + self.passive_damping[k])
    }

    /// Accelerations `qdd` (internal order) for the current active sets, by the
    /// articulated-body algorithm; false if a joint's inertia is not positive.
    #[inline(always)]
    fn accelerations(&mut self, servo: &Servo) -> bool {
        let nb = self.bodies.len();
        self.art.copy_from_slice(&self.rigid);
        self.art_force.copy_from_slice(&self.vel_force);
        // Children come after their parents, so each body is complete when reached.
        for b in (1..nb).rev() {
            let k = b - 1;
            let (s, ia, pa) = (self.axis[b], self.art[b], self.art_force[b]);
            let (to_parent, force_to_parent) = match self.stopped[k] {
                // A prescribed acceleration: the whole subtree inertia reaches the parent.
                Some(a) => (ia, pa + ia.apply(&(self.vel_acc[b] + s.scale(a)))),
                None => {
                    let (tau, damping) = self.drive(k, servo);
                    let u = ia.apply(&s);
                    let d = s.dot(&u) + damping;
                    if d.is_nan() || d <= 0.0 {
                        return false;
                    }
                    let inv_d = 1.0 / d;
                    let e = tau - s.dot(&pa);
                    let mut projected = ia;
                    projected.sub_outer(&u, inv_d);
                    let force = pa + projected.apply(&self.vel_acc[b]) + u.scale(e * inv_d);
                    (self.u[b], self.inv_d[b], self.e[b]) = (u, inv_d, e);
                    (projected, force)
                }
            };
            let p = self.bodies[b].parent;
            if p != 0 {
                self.art[p] += to_parent;
                self.art_force[p] += force_to_parent;
            }
        }
        self.acc[0] = self.root_acc;
        for b in 1..nb {
            let k = b - 1;
            let a = self.acc[self.bodies[b].parent] + self.vel_acc[b];
            let qdd = match self.stopped[k] {
                Some(x) => x,
                None => (self.e[b] - self.u[b].dot(&a)) * self.inv_d[b],
            };
            self.qdd[k] = qdd;
            self.acc[b] = a + self.axis[b].scale(qdd);
        }
        true
    }

    /// Advances `q`, `qd` (canonical order) by `dt` under the PD servos; false if the
    /// system could not be solved (the state is then left as it was).
    #[inline(always)]
    pub fn step(&mut self, q: &mut [f64], qd: &mut [f64], servo: &Servo, dt: f64) -> bool {
        self.forward_kinematics(q);
        self.velocities(qd);
        self.saturated.iter_mut().for_each(|s| *s = 0.0);
        // Feed-forward PD torque with the implicit damping left out.
        for k in 0..self.n() {
            let d = self.bodies[k + 1].dof;
            let lead = if self.law == Law::Robot { 0.0 } else { dt };
            self.tau_ff[k] = servo.kp[d] * (servo.target[d] - q[d] - lead * qd[d])
                + servo.kd[d] * (servo.target_velocity[d] - qd[d]);
            self.damping[k] = if self.law == Law::Implicit {
                servo.kp[d] * dt * dt + servo.kd[d] * dt
            } else {
                servo.kd[d] * dt
            };
            (self.passive[k], self.passive_damping[k]) = passive(servo, d, qd[d], dt);
            // A joint that ended the last step on a limit, and is still exactly there, starts
            // stopped on it.
            self.stopped[k] = match self.held[k] {
                Some(l) if q[d] == l => {
                    self.stop_limit[k] = l;
                    Some(((l - q[d]) / dt - qd[d]) / dt)
                }
                _ => None,
            };
        }
        // Active sets: joints whose PD torque would exceed its limit get the limit as an
        // explicit torque; joints that would pass a position limit are held to land on it,
        // and released when the stop would have to pull. A few passes settle both.
        for _ in 0..8 {
            if !self.accelerations(servo) {
                return false;
            }
            if !self.update_active_sets(q, qd, servo, dt) {
                break;
            }
        }
        for k in 0..self.n() {
            self.held[k] = self.stopped[k].map(|_| self.stop_limit[k]);
        }
        self.integrate(q, qd, servo, dt);
        self.forward_kinematics(q);
        true
    }

    /// Updates the active sets from the solved accelerations: a joint whose PD torque passes
    /// its limit saturates, one that would pass a position limit stops on it, a stop that
    /// would have to pull is released. Returns whether anything changed.
    #[inline(always)]
    fn update_active_sets(&mut self, q: &[f64], qd: &[f64], servo: &Servo, dt: f64) -> bool {
        let mut changed = false;
        for k in 0..self.n() {
            let d = self.bodies[k + 1].dof;
            let qdd = self.qdd[k];
            match self.stopped[k] {
                None => {
                    let tau = self.tau_ff[k] - self.damping[k] * qdd;
                    if self.saturated[k] == 0.0 && tau.abs() > servo.max_torque[d] {
                        self.saturated[k] = tau.signum();
                        changed = true;
                    }
                    let next = q[d] + dt * (qd[d] + dt * qdd);
                    let limit = if next > servo.upper[d] {
                        Some(servo.upper[d])
                    } else if next < servo.lower[d] {
                        Some(servo.lower[d])
                    } else {
                        None
                    };
                    if let Some(l) = limit {
                        self.stopped[k] = Some(((l - q[d]) / dt - qd[d]) / dt);
                        self.stop_limit[k] = l;
                        changed = true;
                    }
                }
                Some(_) => {
                    // The stop's force: what the joint's own equation lacks. An upper stop
                    // may only push down, a lower one only up.
                    let force = self.stop_force(k, servo);
                    let at_upper = self.stop_limit[k] == servo.upper[d];
                    if (at_upper && force > 0.0) || (!at_upper && force < 0.0) {
                        self.stopped[k] = None;
                        changed = true;
                    }
                }
            }
        }
        changed
    }

    /// The generalised force a stop applies to joint `k` to hold its prescribed
    /// acceleration: `(M q̈ + C)ₖ + Dₖ q̈ₖ − τₖ`, from the force its subtree takes across the
    /// joint, `Iᴬ a + pᴬ`.
    #[inline(always)]
    fn stop_force(&self, k: usize, servo: &Servo) -> f64 {
        let b = k + 1;
        let (tau, damping) = self.drive(k, servo);
        let across = self.art[b].apply(&self.acc[b]) + self.art_force[b];
        self.axis[b].dot(&across) + damping * self.qdd[k] - tau
    }

    /// Semi-implicit Euler with the solved accelerations, clamped at the position limits.
    #[inline(always)]
    fn integrate(&self, q: &mut [f64], qd: &mut [f64], servo: &Servo, dt: f64) {
        for k in 0..self.n() {
            let d = self.bodies[k + 1].dof;
            let v = qd[d] + dt * self.qdd[k];
            let mut p = q[d] + dt * v;
            let mut v = v;
            if p > servo.upper[d] {
                p = servo.upper[d];
                v = v.min(0.0);
            } else if p < servo.lower[d] {
                p = servo.lower[d];
                v = v.max(0.0);
            }
            q[d] = p;
            qd[d] = v;
        }
    }

    /// The PD torques of the last step's active set: +1/−1 where a joint hit its limit.
    #[cfg(test)]
    fn saturation(&self) -> &[f64] {
        &self.saturated
    }
}

/// Friction's explicit torque on joint `d` moving at `qd`, and what the armature and the
/// implicit part of friction add to its inertia over a step of `dt`. Zero for a joint with
/// neither (signbot's body): then nothing changes in its equations.
#[inline(always)]
fn passive(servo: &Servo, d: usize, qd: f64, dt: f64) -> (f64, f64) {
    let (b, f, j) = (servo.viscous[d], servo.coulomb[d], servo.armature[d]);
    if b == 0.0 && f == 0.0 && j == 0.0 {
        return (0.0, 0.0);
    }
    let mut tau = -b * qd;
    let mut damping = j + b * dt;
    if f > 0.0 {
        let th = (qd / COULOMB_EPS).tanh();
        tau -= f * th;
        damping += f / COULOMB_EPS * (1.0 - th * th) * dt;
    }
    (tau, damping)
}

/// The steps compiled for AVX2 (the step's functions are inlined into it): 1.05–1.1× here.
/// No FMA, so every operation rounds as in the portable build and results are the same.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn steps_avx2(
    a: &mut Articulated,
    q: &mut [f64],
    qd: &mut [f64],
    servo: &Servo,
    h: f64,
    substeps: usize,
) -> bool {
    (0..substeps).all(|_| a.step(q, qd, servo, h))
}

impl super::Solver for Articulated {
    fn step(
        &mut self,
        servo: &Servo,
        dt: f64,
        substeps: usize,
        q: &mut [f64],
        qd: &mut [f64],
    ) -> bool {
        let h = dt / substeps as f64;
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { steps_avx2(self, q, qd, servo, h, substeps) };
        }
        (0..substeps).all(|_| Articulated::step(self, q, qd, servo, h))
    }

    fn set_state(&mut self, q: &[f64], qd: &[f64], q_out: &mut [f64], qd_out: &mut [f64]) {
        q_out.copy_from_slice(q);
        qd_out.copy_from_slice(qd);
        // A new state: no joint is known to rest on a limit.
        self.held.iter_mut().for_each(|h| *h = None);
        self.forward_kinematics(q);
    }

    fn body_pose(&self, body: usize) -> Isometry3<f64> {
        self.poses()[body]
    }

    fn vary_mass(&mut self, scale: &[f64], com: &[[f64; 3]]) -> bool {
        for (body, &(mass, c, inertia)) in self.bodies.iter_mut().zip(&self.nominal).skip(1) {
            let s = scale[body.dof];
            (body.mass, body.com, body.inertia) =
                (mass * s, c + Vector3::from(com[body.dof]), inertia * s);
        }
        // The spatial inertias come from the kinematics: make the next step redo them.
        self.fk_q.clear();
        true
    }

    #[cfg(test)]
    fn corrupt(&mut self, qd: &mut [f64]) {
        qd[5] = f64::INFINITY;
    }
}

#[cfg(test)]
// Checks index several arrays by the same body index.
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;

    fn chain(n: usize) -> Vec<Body> {
        // A zig-zag chain with a branch and off-axis masses, to exercise every term.
        let mut v = vec![Body {
            parent: 0,
            dof: 0,
            origin: Isometry3::identity(),
            axis: Vector3::x(),
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }];
        for i in 0..n {
            let axis = [Vector3::x(), Vector3::y(), Vector3::z()][i % 3];
            v.push(Body {
                parent: if i == 3 { 1 } else { i },
                dof: i,
                origin: Isometry3::new(
                    Vector3::new(0.05, 0.02 * i as f64, -0.3),
                    Vector3::new(0.1, 0.0, 0.2 * i as f64),
                ),
                axis,
                mass: 1.0 + i as f64 * 0.3,
                com: Vector3::new(0.01, -0.02, -0.15),
                inertia: Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.01 + 0.005 * i as f64)),
            });
        }
        v
    }

    /// Joint torques `M(q) q̈ + C(q, q̇)` by recursive Newton–Euler on the poses of the last
    /// kinematics, with 3-vectors about each body's origin: an oracle independent of the
    /// spatial algebra the engine uses. Internal order.
    fn inverse_dynamics(a: &Articulated, qd: &[f64], qdd: &[f64], gravity: f64) -> Vec<f64> {
        let nb = a.bodies.len();
        let origin = |b: usize| a.poses[b].translation.vector;
        let axis = |b: usize| a.poses[b].rotation * a.bodies[b].axis;
        let (mut w, mut wd, mut acc) = (
            vec![Vector3::zeros(); nb],
            vec![Vector3::zeros(); nb],
            vec![Vector3::zeros(); nb],
        );
        acc[0] = Vector3::new(0.0, 0.0, gravity);
        for b in 1..nb {
            let (p, rate) = (a.bodies[b].parent, qd[a.bodies[b].dof]);
            let r = origin(b) - origin(p);
            let s = axis(b);
            w[b] = w[p] + s * rate;
            wd[b] = wd[p] + w[p].cross(&(s * rate)) + s * qdd[b - 1];
            acc[b] = acc[p] + wd[p].cross(&r) + w[p].cross(&w[p].cross(&r));
        }
        let (mut force, mut torque) = (vec![Vector3::zeros(); nb], vec![Vector3::zeros(); nb]);
        for b in 1..nb {
            let body = &a.bodies[b];
            let rot = a.poses[b].rotation.to_rotation_matrix().into_inner();
            let c = rot * body.com;
            let inertia = rot * body.inertia * rot.transpose();
            let a_com = acc[b] + wd[b].cross(&c) + w[b].cross(&w[b].cross(&c));
            force[b] = a_com * body.mass;
            torque[b] = inertia * wd[b] + w[b].cross(&(inertia * w[b])) + c.cross(&force[b]);
        }
        let mut out = vec![0.0; nb - 1];
        for b in (1..nb).rev() {
            out[b - 1] = axis(b).dot(&torque[b]);
            let p = a.bodies[b].parent;
            if p != 0 {
                let r = origin(b) - origin(p);
                let (f, t) = (force[b], torque[b]);
                force[p] += f;
                torque[p] += t + r.cross(&f);
            }
        }
        out
    }

    fn servo_for<'a>(
        n: usize,
        store: &'a mut [Vec<f64>; 8],
        max_torque: f64,
        upper: &[f64],
    ) -> Servo<'a> {
        store[0] = (0..n).map(|i| 0.5 - 0.2 * i as f64).collect();
        store[1] = (0..n).map(|i| 0.3 * (i as f64).cos()).collect();
        store[2] = (0..n).map(|i| 40.0 + 10.0 * i as f64).collect();
        store[3] = (0..n).map(|i| 2.0 + 0.5 * i as f64).collect();
        store[4] = vec![max_torque; n];
        store[5] = vec![-3.0; n];
        store[6] = upper.to_vec();
        store[7] = vec![0.0; n];
        let [target, target_velocity, kp, kd, max_torque, lower, upper, zero] = store;
        Servo {
            target,
            target_velocity,
            kp,
            kd,
            max_torque,
            lower,
            upper,
            armature: zero,
            coulomb: zero,
            viscous: zero,
        }
    }

    /// The residual of each joint's equation after a step from (q, qd) under the implicit
    /// PD: `(M q̈ + C)ₖ + Dₖ q̈ₖ − τ_ffₖ`.
    fn residuals(bodies: Vec<Body>, q: &[f64], qd: &[f64], servo: &Servo, dt: f64) -> Vec<f64> {
        residuals_under(PdScheme::Implicit, bodies, q, qd, servo, dt)
    }

    /// The same under `scheme`, whose `Dₖ` is `kp dt² + kd dt` or (stable PD) `kd dt`.
    fn residuals_under(
        scheme: PdScheme,
        bodies: Vec<Body>,
        q: &[f64],
        qd: &[f64],
        servo: &Servo,
        dt: f64,
    ) -> Vec<f64> {
        let mut a = Articulated::new(bodies, 9.81).with_pd(scheme);
        let (mut q1, mut qd1) = (q.to_vec(), qd.to_vec());
        assert!(a.step(&mut q1, &mut qd1, servo, dt));
        let qdd = a.qdd.clone();
        a.forward_kinematics(q);
        let id = inverse_dynamics(&a, qd, &qdd, 9.81);
        (0..q.len())
            .map(|k| {
                let d = match scheme {
                    PdScheme::Implicit => servo.kp[k] * dt * dt + servo.kd[k] * dt,
                    PdScheme::StablePd => servo.kd[k] * dt,
                };
                let tau_ff = servo.kp[k] * (servo.target[k] - q[k] - dt * qd[k])
                    + servo.kd[k] * (servo.target_velocity[k] - qd[k]);
                id[k] + d * qdd[k] - tau_ff
            })
            .collect()
    }

    #[test]
    fn accelerations_solve_the_implicit_pd_system() {
        let n = 6;
        let q: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 0.7).collect();
        let qd: Vec<f64> = (0..n).map(|i| 1.5 - 0.6 * i as f64).collect();
        let mut store = Default::default();
        let servo = servo_for(n, &mut store, 1e6, &[3.0; 6]);
        for (k, r) in residuals(chain(n), &q, &qd, &servo, 1.0 / 240.0)
            .iter()
            .enumerate()
        {
            assert!(r.abs() < 1e-10, "joint {k}: residual {r}");
        }
    }

    #[test]
    fn stable_pd_solves_its_own_system_and_differs_from_the_implicit_one() {
        let n = 6;
        let q: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 0.7).collect();
        let qd: Vec<f64> = (0..n).map(|i| 1.5 - 0.6 * i as f64).collect();
        let mut store = Default::default();
        let servo = servo_for(n, &mut store, 1e6, &[3.0; 6]);
        let dt = 1.0 / 240.0;
        let stable = residuals_under(PdScheme::StablePd, chain(n), &q, &qd, &servo, dt);
        for (k, r) in stable.iter().enumerate() {
            assert!(r.abs() < 1e-10, "joint {k}: residual {r}");
        }
        // The same step under the implicit scheme ends at other velocities.
        let mut a = Articulated::new(chain(n), 9.81).with_pd(PdScheme::StablePd);
        let (mut q1, mut qd1) = (q.clone(), qd.clone());
        assert!(a.step(&mut q1, &mut qd1, &servo, dt));
        let mut b = Articulated::new(chain(n), 9.81);
        let (mut q2, mut qd2) = (q.clone(), qd.clone());
        assert!(b.step(&mut q2, &mut qd2, &servo, dt));
        let gap = qd1
            .iter()
            .zip(&qd2)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(
            gap > 1e-3,
            "the schemes gave the same velocities (gap {gap})"
        );
    }

    #[test]
    fn a_stop_lands_its_joint_on_the_limit_and_the_others_obey_their_equations() {
        let n = 6;
        let dt = 1.0 / 240.0;
        let q: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 0.7).collect();
        let mut qd: Vec<f64> = vec![0.2; n];
        // Joint 3 (a branch from body 1) runs at its 0.8 rad upper limit.
        qd[3] = 200.0;
        let mut upper = [3.0; 6];
        upper[3] = 0.8;
        let mut store = Default::default();
        let servo = servo_for(n, &mut store, 1e6, &upper);
        let mut a = Articulated::new(chain(n), 9.81);
        let (mut q1, mut qd1) = (q.clone(), qd.clone());
        assert!(a.step(&mut q1, &mut qd1, &servo, dt));
        assert_eq!(a.stopped.iter().filter(|s| s.is_some()).count(), 1);
        let a_stop = a.stopped[3].expect("joint 3 stopped");
        assert!((q1[3] - 0.8).abs() < 1e-12 && (a.qdd[3] - a_stop).abs() < 1e-12);
        let res = residuals(chain(n), &q, &qd, &servo, dt);
        for (k, r) in res.iter().enumerate() {
            if k == 3 {
                // The stop's force, by the oracle and by the engine, pushes down.
                // (The engine's axes back at the step's start.)
                a.forward_kinematics(&q);
                let engine = a.stop_force(3, &servo);
                assert!(*r < 0.0 && (r - engine).abs() < 1e-9, "{r} vs {engine}");
            } else {
                assert!(r.abs() < 1e-10, "joint {k}: residual {r}");
            }
        }
    }

    #[test]
    fn the_engines_inverse_dynamics_is_the_oracles() {
        let n = 6;
        let mut a = Articulated::new(chain(n), 9.81).with_law(Law::Robot);
        let q: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 0.7).collect();
        let qd: Vec<f64> = (0..n).map(|i| 1.1 - 0.35 * i as f64).collect();
        let qdd: Vec<f64> = (0..n).map(|i| 0.8 * (i as f64).sin() + 0.2).collect();
        let mut tau = vec![0.0; n];
        a.inverse_dynamics(&q, &qd, &qdd, &mut tau);
        let oracle = inverse_dynamics(&a, &qd, &qdd, 9.81);
        for k in 0..n {
            assert!(
                (tau[k] - oracle[k]).abs() < 1e-9,
                "joint {k}: {} vs {}",
                tau[k],
                oracle[k]
            );
        }
    }

    #[test]
    fn gravity_torques_match_statics() {
        let n = 6;
        let bodies = chain(n);
        let mut a = Articulated::new(bodies.clone(), 9.81);
        let q: Vec<f64> = (0..n).map(|i| 0.4 * i as f64 - 0.9).collect();
        a.forward_kinematics(&q);
        let tau = inverse_dynamics(&a, &vec![0.0; n], &vec![0.0; n], 9.81);
        // Subtree of each body: itself and every body whose parent chain reaches it.
        let in_subtree = |b: usize, j: usize| {
            let mut x = b;
            while x != 0 {
                if x == j {
                    return true;
                }
                x = bodies[x].parent;
            }
            false
        };
        for j in 1..=n {
            let oj = a.poses[j].translation.vector;
            let mut t = Vector3::zeros();
            for b in 1..=n {
                if in_subtree(b, j) {
                    let c = (a.poses[b] * nalgebra::Point3::from(bodies[b].com)).coords;
                    t += (c - oj).cross(&Vector3::new(0.0, 0.0, bodies[b].mass * 9.81));
                }
            }
            let expected = a.axis[j].ang.dot(&t);
            assert!(
                (tau[j - 1] - expected).abs() < 1e-9,
                "joint {j}: {} vs {expected}",
                tau[j - 1]
            );
        }
    }

    #[test]
    fn pendulum_swings_with_the_textbook_period_and_a_rotor_slows_it() {
        // A point-like bob 0.5 m below a horizontal axis; tiny PD gain so it swings freely.
        // A motor's armature J adds to the bob's m l²: the period becomes 2π √((m l² + J) / (m g l)).
        for (law, armature) in [(Law::Implicit, 0.0), (Law::Robot, 0.0), (Law::Robot, 0.25)] {
            swing(law, armature);
        }
    }

    fn swing(law: Law, armature: f64) {
        let l = 0.5;
        let bodies = vec![
            chain(0)[0].clone(),
            Body {
                parent: 0,
                dof: 0,
                origin: Isometry3::identity(),
                axis: Vector3::x(),
                mass: 2.0,
                com: Vector3::new(0.0, 0.0, -l),
                inertia: Matrix3::from_diagonal_element(1e-6),
            },
        ];
        let mut a = Articulated::new(bodies, 9.81).with_law(law);
        let (mut q, mut qd) = (vec![0.05], vec![0.0]);
        let servo = Servo {
            target: &[0.0],
            target_velocity: &[0.0],
            kp: &[1e-9],
            kd: &[0.0],
            max_torque: &[100.0],
            lower: &[-3.0],
            upper: &[3.0],
            armature: &[armature],
            viscous: &[0.0],
            coulomb: &[0.0],
        };
        let dt = 1.0 / 2400.0;
        let mut crossings = vec![];
        let mut prev = q[0];
        for i in 0..24_000 {
            assert!(a.step(&mut q, &mut qd, &servo, dt));
            if prev > 0.0 && q[0] <= 0.0 {
                crossings.push(i as f64 * dt);
            }
            prev = q[0];
        }
        let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        let m = 2.0;
        let expected =
            2.0 * std::f64::consts::PI * ((m * l * l + armature) / (m * 9.81 * l)).sqrt();
        assert!(
            (period - expected).abs() < 2e-3 * expected,
            "{law:?}, armature {armature}: {period} vs {expected}"
        );
    }

    #[test]
    fn torque_limit_caps_the_servo() {
        let bodies = chain(1);
        let mut a = Articulated::new(bodies, 0.0);
        let (mut q, mut qd) = (vec![0.0], vec![0.0]);
        let servo = Servo {
            target: &[2.0],
            target_velocity: &[0.0],
            kp: &[1000.0],
            kd: &[10.0],
            max_torque: &[1.0],
            lower: &[-3.0],
            upper: &[3.0],
            armature: &[0.0],
            viscous: &[0.0],
            coulomb: &[0.0],
        };
        let dt = 1.0 / 240.0;
        a.step(&mut q, &mut qd, &servo, dt);
        assert_eq!(a.saturation()[0], 1.0);
        // With 1 N·m on the link's inertia about the axis, the speed after one step is bounded.
        a.forward_kinematics(&[0.0]);
        let inertia = inverse_dynamics(&a, &[0.0], &[1.0], 0.0)[0];
        let expected = dt * 1.0 / inertia;
        assert!((qd[0] - expected).abs() < 1e-9, "{} vs {expected}", qd[0]);
    }
}
