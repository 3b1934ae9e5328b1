//! A reduced-coordinate engine for a tree of revolute joints on a fixed root, written for this
//! body: it exploits the tree's sparsity where rapier's multibody works with dense matrices.
//!
//! Per step (all in world coordinates, f64):
//! - forward kinematics of every body;
//! - bias forces `C(q, q̇)` (gravity, Coriolis, centrifugal) by recursive Newton–Euler;
//! - the joint-space inertia `M(q)` by the composite-rigid-body algorithm, touching only
//!   (joint, ancestor) pairs;
//! - the implicit PD of rapier's force-based motor, `τ = kp(q* − q − dt·q̇⁺) + kd(q̇* − q̇⁺)`,
//!   which puts `kp·dt² + kd·dt` on the diagonal: `(M + D) q̈ = τ_ff − C`;
//! - a sparse LᵀL factorisation that follows the tree (no fill-in when parents come first,
//!   Featherstone, *Rigid Body Dynamics Algorithms* §6.5);
//! - torque limits by an active set: a joint whose PD torque would exceed its limit gets the
//!   limit as an explicit torque and the system is solved again;
//! - position limits by a second active set: a joint that would pass its limit is held to
//!   land on it, and released when the stop would have to pull it;
//! - semi-implicit Euler.

// Matrix code indexes several arrays by the same joint index; iterators would hide that.
#![allow(clippy::needless_range_loop)]

use super::Servo;
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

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

/// The engine. Bodies are stored parents first; body 0 is the fixed root.
#[derive(Clone, Debug)]
pub(super) struct Articulated {
    bodies: Vec<Body>,
    gravity: Vector3<f64>,
    poses: Vec<Isometry3<f64>>,
    // Workspace, indexed by body.
    axis_w: Vec<Vector3<f64>>,
    omega: Vec<Vector3<f64>>,
    omega_dot: Vec<Vector3<f64>>,
    acc: Vec<Vector3<f64>>,
    force: Vec<Vector3<f64>>,
    torque: Vec<Vector3<f64>>,
    /// The tree's sparsity: row `k` of every joint-space matrix holds its ancestors'
    /// columns `anc[start[k]..start[k + 1]]`, nearest first.
    start: Vec<usize>,
    anc: Vec<usize>,
    /// For each column `k`: the rows below it (descendants, ascending) and where their entry
    /// for `k` is stored.
    desc: Vec<Vec<(usize, usize)>>,
    /// Positions `q` of the last forward kinematics (a step that starts where the last one
    /// ended skips it).
    fk_q: Vec<f64>,
    // Workspace, indexed by body.
    inertia_w: Vec<Matrix3<f64>>,
    sub_mass: Vec<f64>,
    sub_moment: Vec<Vector3<f64>>,
    sub_inertia: Vec<Matrix3<f64>>,
    // Workspace, indexed by internal DoF.
    mass_matrix: TreeMatrix,
    factor: TreeMatrix,
    system: TreeMatrix,
    bias: Vec<f64>,
    zeros: Vec<f64>,
    rhs: Vec<f64>,
    tau_ff: Vec<f64>,
    stopped: Vec<Option<f64>>,
    qdd: Vec<f64>,
    saturated: Vec<f64>,
}

const NONE: usize = usize::MAX;

/// A symmetric joint-space matrix stored with the tree's sparsity: the diagonal, and each
/// row's entries for its ancestors (the only other non-zeros of `M`, and of its `LᵀL`
/// factor when parents come first).
#[derive(Clone, Debug, Default)]
struct TreeMatrix {
    diag: Vec<f64>,
    off: Vec<f64>,
}

impl TreeMatrix {
    fn copy_from(&mut self, other: &TreeMatrix) {
        self.diag.copy_from_slice(&other.diag);
        self.off.copy_from_slice(&other.off);
    }
}

impl Articulated {
    /// `bodies[0]` is the root (its fields other than mass are ignored); the rest must come
    /// parents first. Gravity in m/s² along −Z.
    pub fn new(bodies: Vec<Body>, gravity: f64) -> Self {
        let n = bodies.len() - 1;
        // Internal index (body − 1) of the parent joint of each internal index, or `NONE`.
        let lambda: Vec<usize> = (1..=n)
            .map(|b| {
                let p = bodies[b].parent;
                assert!(p < b, "bodies must be ordered parents first");
                if p == 0 {
                    NONE
                } else {
                    p - 1
                }
            })
            .collect();
        let nb = bodies.len();
        let (mut start, mut anc) = (vec![0], Vec::new());
        for k in 0..n {
            let mut i = lambda[k];
            while i != NONE {
                anc.push(i);
                i = lambda[i];
            }
            start.push(anc.len());
        }
        let mut desc = vec![Vec::new(); n];
        for i in 0..n {
            for at in start[i]..start[i + 1] {
                desc[anc[at]].push((i, at));
            }
        }
        let tree = || TreeMatrix {
            diag: vec![0.0; n],
            off: vec![0.0; anc.len()],
        };
        Articulated {
            mass_matrix: tree(),
            factor: tree(),
            system: tree(),
            bodies,
            gravity: Vector3::new(0.0, 0.0, -gravity),
            poses: vec![Isometry3::identity(); nb],
            axis_w: vec![Vector3::zeros(); nb],
            omega: vec![Vector3::zeros(); nb],
            omega_dot: vec![Vector3::zeros(); nb],
            acc: vec![Vector3::zeros(); nb],
            force: vec![Vector3::zeros(); nb],
            torque: vec![Vector3::zeros(); nb],
            start,
            anc,
            desc,
            fk_q: Vec::new(),
            inertia_w: vec![Matrix3::zeros(); nb],
            sub_mass: vec![0.0; nb],
            sub_moment: vec![Vector3::zeros(); nb],
            sub_inertia: vec![Matrix3::zeros(); nb],
            bias: vec![0.0; n],
            zeros: vec![0.0; n],
            rhs: vec![0.0; n],
            tau_ff: vec![0.0; n],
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

    /// Body poses and world joint axes for positions `q` (canonical order).
    pub fn forward_kinematics(&mut self, q: &[f64]) {
        if self.fk_q == q {
            return;
        }
        for b in 1..self.bodies.len() {
            let body = &self.bodies[b];
            let rot = UnitQuaternion::from_scaled_axis(body.axis * q[body.dof]);
            let pose = self.poses[body.parent]
                * body.origin
                * Isometry3::from_parts(Translation3::identity(), rot);
            self.axis_w[b] = pose.rotation * body.axis;
            self.poses[b] = pose;
            // World inertia, used by both dynamics passes.
            let r = pose.rotation.to_rotation_matrix().into_inner();
            self.inertia_w[b] = r * body.inertia * r.transpose();
        }
        self.fk_q.clear();
        self.fk_q.extend_from_slice(q);
    }

    /// Joint torques `M(q) q̈ + C(q, q̇)` (recursive Newton–Euler) for the current poses;
    /// `qdd` in internal order, result into `out` (internal order).
    fn inverse_dynamics(&mut self, qd: &[f64], qdd: &[f64], gravity: bool, out: &mut [f64]) {
        let nb = self.bodies.len();
        self.omega[0] = Vector3::zeros();
        self.omega_dot[0] = Vector3::zeros();
        // Gravity as an upward acceleration of the root.
        self.acc[0] = if gravity {
            -self.gravity
        } else {
            Vector3::zeros()
        };
        for b in 1..nb {
            let body = &self.bodies[b];
            let p = body.parent;
            let s = self.axis_w[b];
            let rate = qd[body.dof];
            let (wp, wdp) = (self.omega[p], self.omega_dot[p]);
            let r = self.poses[b].translation.vector - self.poses[p].translation.vector;
            self.omega[b] = wp + s * rate;
            self.omega_dot[b] = wdp + wp.cross(&(s * rate)) + s * qdd[b - 1];
            // Acceleration of this body's frame origin, a point fixed in the parent.
            self.acc[b] = self.acc[p] + wdp.cross(&r) + wp.cross(&wp.cross(&r));
        }
        for b in 1..nb {
            let body = &self.bodies[b];
            let (w, wd) = (self.omega[b], self.omega_dot[b]);
            let rot = self.poses[b].rotation;
            let c = rot * body.com;
            let a_com = self.acc[b] + wd.cross(&c) + w.cross(&w.cross(&c));
            let inertia = self.inertia_w[b];
            let f = a_com * body.mass;
            // Torque about this body's origin.
            self.force[b] = f;
            self.torque[b] = inertia * wd + w.cross(&(inertia * w)) + c.cross(&f);
        }
        for b in (1..nb).rev() {
            out[b - 1] = self.axis_w[b].dot(&self.torque[b]);
            let p = self.bodies[b].parent;
            if p != 0 {
                let r = self.poses[b].translation.vector - self.poses[p].translation.vector;
                let (f, t) = (self.force[b], self.torque[b]);
                self.force[p] += f;
                self.torque[p] += t + r.cross(&f);
            }
        }
    }

    /// Joint-space inertia for the current poses (composite rigid bodies), internal order,
    /// into `self.mass_matrix` (its joint/ancestor pairs).
    fn mass_matrix(&mut self) {
        let nb = self.bodies.len();
        // Composite mass, first moment and inertia about the world origin of each subtree.
        let (mass, moment, inertia_o) = (
            &mut self.sub_mass,
            &mut self.sub_moment,
            &mut self.sub_inertia,
        );
        mass.iter_mut().for_each(|m| *m = 0.0);
        moment.iter_mut().for_each(|m| *m = Vector3::zeros());
        inertia_o.iter_mut().for_each(|m| *m = Matrix3::zeros());
        for b in (1..nb).rev() {
            let body = &self.bodies[b];
            let c = self.poses[b] * nalgebra::Point3::from(body.com);
            let c = c.coords;
            mass[b] += body.mass;
            moment[b] += c * body.mass;
            inertia_o[b] += self.inertia_w[b]
                + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * body.mass;
            let p = body.parent;
            if p != 0 {
                mass[p] += mass[b];
                let (mb, ib) = (moment[b], inertia_o[b]);
                moment[p] += mb;
                inertia_o[p] += ib;
            }
        }
        for b in 1..nb {
            let k = b - 1;
            let m = mass[b];
            let com = moment[b] / m;
            let inertia_c = inertia_o[b]
                - (Matrix3::identity() * com.norm_squared() - com * com.transpose()) * m;
            let s = self.axis_w[b];
            let o = self.poses[b].translation.vector;
            // Wrench on the subtree from a unit acceleration of this joint, at rest.
            let f = s.cross(&(com - o)) * m;
            let t_com = inertia_c * s;
            let entry = |j: usize| {
                let oj = self.poses[j].translation.vector;
                self.axis_w[j].dot(&(t_com + (com - oj).cross(&f)))
            };
            self.mass_matrix.diag[k] = entry(b);
            for at in self.start[k]..self.start[k + 1] {
                self.mass_matrix.off[at] = entry(self.anc[at] + 1);
            }
        }
    }

    /// In-place LᵀL factorisation of `self.factor` following the tree; false if not
    /// positive definite. Row `k`'s ancestors are, after the first, its parent's ancestors,
    /// so every update reads and writes contiguous runs.
    fn factorise(&mut self) -> bool {
        let n = self.n();
        let TreeMatrix { diag, off } = &mut self.factor;
        for k in (0..n).rev() {
            let d = diag[k];
            if d.is_nan() || d <= 0.0 {
                return false;
            }
            let d = d.sqrt();
            diag[k] = d;
            let (lo, hi) = (self.start[k], self.start[k + 1]);
            // Ancestors have smaller indices, so their rows lie before row k.
            let (before, rest) = off.split_at_mut(lo);
            let row_k = &mut rest[..hi - lo];
            row_k.iter_mut().for_each(|v| *v /= d);
            for (p, &i) in self.anc[lo..hi].iter().enumerate() {
                let hki = row_k[p];
                diag[i] -= hki * hki;
                // Row i's ancestors are row k's after position p.
                let tail = &row_k[p + 1..];
                let row_i = &mut before[self.start[i]..self.start[i] + tail.len()];
                for (h, &hkj) in row_i.iter_mut().zip(tail) {
                    *h -= hki * hkj;
                }
            }
        }
        true
    }

    /// Solves LᵀL x = b in place.
    fn solve(&self, x: &mut [f64]) {
        let n = self.n();
        let TreeMatrix { diag, off } = &self.factor;
        for i in (0..n).rev() {
            x[i] /= diag[i];
            let xi = x[i];
            let (lo, hi) = (self.start[i], self.start[i + 1]);
            for (&j, &l) in self.anc[lo..hi].iter().zip(&off[lo..hi]) {
                x[j] -= l * xi;
            }
        }
        for i in 0..n {
            let mut xi = x[i];
            let (lo, hi) = (self.start[i], self.start[i + 1]);
            for (&j, &l) in self.anc[lo..hi].iter().zip(&off[lo..hi]) {
                xi -= l * x[j];
            }
            x[i] = xi / diag[i];
        }
    }

    /// Advances `q`, `qd` (canonical order) by `dt` under the PD servos; false if the
    /// system could not be solved (the state is then left as it was).
    pub fn step(&mut self, q: &mut [f64], qd: &mut [f64], servo: &Servo, dt: f64) -> bool {
        self.forward_kinematics(q);
        let (mut bias, zeros) = (
            std::mem::take(&mut self.bias),
            std::mem::take(&mut self.zeros),
        );
        self.inverse_dynamics(qd, &zeros, true, &mut bias);
        (self.bias, self.zeros) = (bias, zeros);
        self.mass_matrix();
        self.saturated.iter_mut().for_each(|s| *s = 0.0);
        // Feed-forward PD torque with the implicit damping left out.
        let mut tau_ff = std::mem::take(&mut self.tau_ff);
        for (k, t) in tau_ff.iter_mut().enumerate() {
            let d = self.bodies[k + 1].dof;
            *t = servo.kp[d] * (servo.target[d] - q[d] - dt * qd[d])
                + servo.kd[d] * (servo.target_velocity[d] - qd[d]);
        }
        // Active sets: joints whose PD torque would exceed its limit get the limit as an
        // explicit torque; joints that would pass a position limit are held to land on it,
        // and released when the stop would have to pull. A few passes settle both.
        self.stopped.iter_mut().for_each(|s| *s = None);
        for _ in 0..8 {
            self.assemble(servo, dt, &tau_ff);
            if !self.factorise() {
                self.tau_ff = tau_ff;
                return false;
            }
            let mut x = std::mem::take(&mut self.qdd);
            self.solve(&mut x);
            self.qdd = x;
            if !self.update_active_sets(q, qd, servo, dt, &tau_ff) {
                break;
            }
        }
        self.tau_ff = tau_ff;
        self.integrate(q, qd, servo, dt);
        self.forward_kinematics(q);
        true
    }

    /// The implicit-PD system for the current active sets, in `factor` and `qdd` (the
    /// right-hand side), with stopped joints' accelerations fixed; `system` keeps it before
    /// the stops are imposed, to read their forces afterwards.
    fn assemble(&mut self, servo: &Servo, dt: f64, tau_ff: &[f64]) {
        let n = self.n();
        self.factor.copy_from(&self.mass_matrix);
        for k in 0..n {
            let d = self.bodies[k + 1].dof;
            if self.saturated[k] == 0.0 {
                self.factor.diag[k] += servo.kp[d] * dt * dt + servo.kd[d] * dt;
                self.rhs[k] = tau_ff[k] - self.bias[k];
            } else {
                self.rhs[k] = self.saturated[k] * servo.max_torque[d] - self.bias[k];
            }
        }
        if self.stopped.iter().any(Option::is_some) {
            self.system.copy_from(&self.factor);
        }
        self.qdd.copy_from_slice(&self.rhs);
        for k in 0..n {
            if let Some(a) = self.stopped[k] {
                // Fix q̈_k = a: move its column to the right-hand side, make its row trivial.
                // (Rows of other stopped joints are overwritten below.)
                for at in self.start[k]..self.start[k + 1] {
                    let i = self.anc[at];
                    if self.stopped[i].is_none() {
                        self.qdd[i] -= self.factor.off[at] * a;
                    }
                    self.factor.off[at] = 0.0;
                }
                for &(i, at) in &self.desc[k] {
                    if self.stopped[i].is_none() {
                        self.qdd[i] -= self.factor.off[at] * a;
                    }
                    self.factor.off[at] = 0.0;
                }
                self.factor.diag[k] = 1.0;
            }
        }
        for k in 0..n {
            if let Some(a) = self.stopped[k] {
                self.qdd[k] = a;
            }
        }
    }

    /// Updates the active sets from the solved accelerations: a joint whose PD torque passes
    /// its limit saturates, one that would pass a position limit stops on it, a stop that
    /// would have to pull is released. Returns whether anything changed.
    fn update_active_sets(
        &mut self,
        q: &[f64],
        qd: &[f64],
        servo: &Servo,
        dt: f64,
        tau_ff: &[f64],
    ) -> bool {
        let n = self.n();
        let mut changed = false;
        for k in 0..n {
            let d = self.bodies[k + 1].dof;
            match self.stopped[k] {
                None => {
                    let tau = tau_ff[k] - (servo.kp[d] * dt * dt + servo.kd[d] * dt) * self.qdd[k];
                    if self.saturated[k] == 0.0 && tau.abs() > servo.max_torque[d] {
                        self.saturated[k] = tau.signum();
                        changed = true;
                    }
                    let next = q[d] + dt * (qd[d] + dt * self.qdd[k]);
                    let limit = if next > servo.upper[d] {
                        Some(servo.upper[d])
                    } else if next < servo.lower[d] {
                        Some(servo.lower[d])
                    } else {
                        None
                    };
                    if let Some(l) = limit {
                        self.stopped[k] = Some(((l - q[d]) / dt - qd[d]) / dt);
                        changed = true;
                    }
                }
                Some(_) => {
                    // The stop's force: what the joint's own equation lacks. An upper stop
                    // may only push down, a lower one only up.
                    let row = self.system_row_times_qdd(k);
                    let force = row - self.rhs[k];
                    let at_upper = q[d] + dt * (qd[d] + dt * self.qdd[k]) >= servo.upper[d] - 1e-12;
                    if (at_upper && force > 0.0) || (!at_upper && force < 0.0) {
                        self.stopped[k] = None;
                        changed = true;
                    }
                }
            }
        }
        changed
    }

    /// Row `k` of the system before its stops were imposed, times the solved accelerations
    /// (columns in ascending order).
    fn system_row_times_qdd(&self, k: usize) -> f64 {
        let (lo, hi) = (self.start[k], self.start[k + 1]);
        let mut sum = 0.0;
        for at in (lo..hi).rev() {
            sum += self.system.off[at] * self.qdd[self.anc[at]];
        }
        sum += self.system.diag[k] * self.qdd[k];
        for &(i, at) in &self.desc[k] {
            sum += self.system.off[at] * self.qdd[i];
        }
        sum
    }

    /// The joint-space inertia's entry (i, j), internal order (zero unless one is the
    /// other's ancestor).
    #[cfg(test)]
    fn mass_entry(&self, i: usize, j: usize) -> f64 {
        if i == j {
            return self.mass_matrix.diag[i];
        }
        let (row, col) = if i > j { (i, j) } else { (j, i) };
        (self.start[row]..self.start[row + 1])
            .find(|&at| self.anc[at] == col)
            .map_or(0.0, |at| self.mass_matrix.off[at])
    }

    /// Semi-implicit Euler with the solved accelerations, clamped at the position limits.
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
        (0..substeps).all(|_| Articulated::step(self, q, qd, servo, h))
    }

    fn set_state(&mut self, q: &[f64], qd: &[f64], q_out: &mut [f64], qd_out: &mut [f64]) {
        q_out.copy_from_slice(q);
        qd_out.copy_from_slice(qd);
        self.forward_kinematics(q);
    }

    fn body_pose(&self, body: usize) -> Isometry3<f64> {
        self.poses()[body]
    }

    #[cfg(test)]
    fn corrupt(&mut self, qd: &mut [f64]) {
        qd[5] = f64::INFINITY;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain(n: usize) -> Vec<Body> {
        // A zig-zag chain with off-axis masses, to exercise every term.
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

    #[test]
    fn mass_matrix_matches_inverse_dynamics_columns() {
        let n = 6;
        let mut a = Articulated::new(chain(n), 9.81);
        let q: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 0.7).collect();
        a.forward_kinematics(&q);
        a.mass_matrix();
        let zero = vec![0.0; n];
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            let mut col = vec![0.0; n];
            a.inverse_dynamics(&zero, &e, false, &mut col);
            for i in 0..n {
                let m = a.mass_entry(i, j);
                assert!(
                    (col[i] - m).abs() < 1e-12,
                    "M[{i}][{j}] {m} vs RNEA {}",
                    col[i]
                );
            }
        }
    }

    #[test]
    fn gravity_torques_match_statics() {
        let n = 6;
        let bodies = chain(n);
        let mut a = Articulated::new(bodies.clone(), 9.81);
        let q: Vec<f64> = (0..n).map(|i| 0.4 * i as f64 - 0.9).collect();
        a.forward_kinematics(&q);
        let mut tau = vec![0.0; n];
        a.inverse_dynamics(&vec![0.0; n], &vec![0.0; n], true, &mut tau);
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
            let expected = a.axis_w[j].dot(&t);
            assert!(
                (tau[j - 1] - expected).abs() < 1e-9,
                "joint {j}: {} vs {expected}",
                tau[j - 1]
            );
        }
    }

    #[test]
    fn sparse_factorisation_solves_the_system() {
        let n = 6;
        let mut a = Articulated::new(chain(n), 9.81);
        a.forward_kinematics(&[0.2, -0.4, 0.9, 0.1, 0.5, -1.0]);
        a.mass_matrix();
        a.factor.copy_from(&a.mass_matrix.clone());
        assert!(a.factorise());
        let b: Vec<f64> = (0..n).map(|i| (i as f64).sin() + 0.5).collect();
        let mut x = b.clone();
        a.solve(&mut x);
        for i in 0..n {
            let row: f64 = (0..n).map(|j| a.mass_entry(i, j) * x[j]).sum();
            assert!((row - b[i]).abs() < 1e-10, "row {i}: {row} vs {}", b[i]);
        }
    }

    #[test]
    fn pendulum_swings_with_the_textbook_period() {
        // A point-like bob 0.5 m below a horizontal axis; tiny PD gain so it swings freely.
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
        let mut a = Articulated::new(bodies, 9.81);
        let (mut q, mut qd) = (vec![0.05], vec![0.0]);
        let servo = Servo {
            target: &[0.0],
            target_velocity: &[0.0],
            kp: &[1e-9],
            kd: &[0.0],
            max_torque: &[100.0],
            lower: &[-3.0],
            upper: &[3.0],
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
        let expected = 2.0 * std::f64::consts::PI * (l / 9.81f64).sqrt();
        assert!(
            (period - expected).abs() < 2e-3 * expected,
            "{period} vs {expected}"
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
        };
        let dt = 1.0 / 240.0;
        a.step(&mut q, &mut qd, &servo, dt);
        assert_eq!(a.saturation()[0], 1.0);
        // With 1 N·m on the link's inertia about the axis, the speed after one step is bounded.
        a.forward_kinematics(&[0.0]);
        a.mass_matrix();
        let expected = dt * 1.0 / a.mass_entry(0, 0);
        assert!((qd[0] - expected).abs() < 1e-9, "{} vs {expected}", qd[0]);
    }
}
