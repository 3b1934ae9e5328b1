//! Inverse kinematics: place a frame of the hand at a target position, optionally with a
//! target orientation, by moving a chain of joints (the arm) within their limits.
//!
//! Damped least squares on the analytic Jacobian (a revolute joint with world axis `s` at
//! `o` moves a point `p` at `s × (p − o)` and turns everything below it at `s`). The arm has
//! seven DoF (shoulder 3, elbow, forearm roll, wrist 2), one more than a pose needs, but joint
//! limits still make some palm orientations reachable only approximately. Position therefore
//! weighs more than orientation, and limits are enforced by clamping each iterate, so the
//! result is the nearest reachable pose in the weighted sense. Chosen over the `k` crate to
//! work directly on [`Model`] (same joint order, same frames) without a second model to keep
//! in sync.

use super::Model;
use nalgebra::{DMatrix, DVector, UnitQuaternion, Vector3};

/// What to reach.
#[derive(Clone, Debug)]
pub struct IkGoal {
    /// Link whose point `offset` must reach `position`.
    pub site: usize,
    /// The point, in the site link's frame.
    pub offset: Vector3<f64>,
    /// Target world position of the site.
    pub position: Vector3<f64>,
    /// Optional: a link and the world orientation it should take.
    pub orientation: Option<(usize, UnitQuaternion<f64>)>,
}

/// Solver settings.
#[derive(Clone, Debug)]
pub struct IkOptions {
    /// Most iterations.
    pub iterations: usize,
    /// Damping λ (metres).
    pub damping: f64,
    /// Metres of position error that weigh as much as one radian of orientation error.
    pub orientation_weight: f64,
    /// Largest joint change per iteration (rad).
    pub max_step: f64,
    /// Stop when position error is below this (m) and orientation error below 10× this (rad).
    pub tolerance: f64,
    /// Radians the chain's joints keep inside their limits ([`super::Dof::clamp_inside`]).
    pub limit_margin: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            iterations: 400,
            damping: 0.01,
            orientation_weight: 0.1,
            max_step: 0.2,
            tolerance: 1e-4,
            limit_margin: 0.0,
        }
    }
}

/// How close the solution came.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkResult {
    /// Remaining distance of the site from its target (m).
    pub position_error: f64,
    /// Remaining orientation error (rad), 0 without an orientation goal.
    pub orientation_error: f64,
    /// Iterations used.
    pub iterations: usize,
}

/// Moves the DoFs in `chain` of `q` toward `goal`; other joints are left as they are.
pub fn solve(
    model: &Model,
    q: &mut [f64],
    chain: &[usize],
    goal: &IkGoal,
    opts: &IkOptions,
) -> IkResult {
    let rows = if goal.orientation.is_some() { 6 } else { 3 };
    let n = chain.len();
    let mut result = IkResult {
        position_error: f64::INFINITY,
        orientation_error: 0.0,
        iterations: 0,
    };
    let w = opts.orientation_weight;
    // Weighted squared error and its parts for a pose.
    let errors = |q: &[f64]| {
        let poses = model.link_poses(q);
        let p = (poses[goal.site] * nalgebra::Point3::from(goal.offset)).coords;
        let ep = goal.position - p;
        let eo = goal
            .orientation
            .map(|(link, target)| (target * poses[link].rotation.inverse()).scaled_axis())
            .unwrap_or_else(Vector3::zeros);
        (poses, ep, eo, ep.norm_squared() + (w * eo.norm()).powi(2))
    };
    let (mut poses, mut ep, mut eo, mut cost) = errors(q);
    let mut step = opts.max_step;
    for it in 0..=opts.iterations {
        result = IkResult {
            position_error: ep.norm(),
            orientation_error: eo.norm(),
            iterations: it,
        };
        let done = result.position_error < opts.tolerance
            && result.orientation_error < 10.0 * opts.tolerance;
        if done || it == opts.iterations {
            break;
        }
        let p = (poses[goal.site] * nalgebra::Point3::from(goal.offset)).coords;
        let mut jac: DMatrix<f64> = DMatrix::zeros(rows, n);
        for (c, &d) in chain.iter().enumerate() {
            let joint = &model.joints()[model.dofs()[d].joint];
            let frame = poses[joint.child];
            let s = frame.rotation * joint.axis.into_inner();
            let o = frame.translation.vector;
            jac.fixed_view_mut::<3, 1>(0, c)
                .copy_from(&s.cross(&(p - o)));
            if rows == 6 {
                jac.fixed_view_mut::<3, 1>(3, c).copy_from(&(s * w));
            }
        }
        let mut e = DVector::zeros(rows);
        e.fixed_rows_mut::<3>(0).copy_from(&ep);
        if rows == 6 {
            e.fixed_rows_mut::<3>(3).copy_from(&(eo * w));
        }
        // Joints pressed against a limit by the step are held out and the step solved again.
        let mut held = vec![false; n];
        let mut dq = DVector::zeros(n);
        for _ in 0..=n {
            let mut j = jac.clone();
            for (c, &h) in held.iter().enumerate() {
                if h {
                    j.column_mut(c).fill(0.0);
                }
            }
            let a = j.transpose() * &j + DMatrix::identity(n, n) * (opts.damping * opts.damping);
            let Some(chol) = a.cholesky() else {
                return result;
            };
            dq = chol.solve(&(j.transpose() * &e));
            let mut more = false;
            for (c, &d) in chain.iter().enumerate() {
                let dof = &model.dofs()[d];
                let (lo, hi) = (
                    dof.clamp_inside(f64::NEG_INFINITY, opts.limit_margin),
                    dof.clamp_inside(f64::INFINITY, opts.limit_margin),
                );
                let pushes = (q[d] <= lo && dq[c] < 0.0) || (q[d] >= hi && dq[c] > 0.0);
                if !held[c] && pushes {
                    held[c] = true;
                    more = true;
                }
            }
            if !more {
                break;
            }
        }
        // Backtrack: take the step only if it lowers the error, halving it until it does
        // (from the trust-region length, or the full step if that is shorter).
        let mut accepted = false;
        let largest = dq.amax();
        let mut scale = if largest > step { step / largest } else { 1.0 };
        for _ in 0..12 {
            let trial: Vec<f64> = (0..q.len())
                .map(|i| match chain.iter().position(|&d| d == i) {
                    Some(c) => {
                        model.dofs()[i].clamp_inside(q[i] + dq[c] * scale, opts.limit_margin)
                    }
                    None => q[i],
                })
                .collect();
            let (tp, tep, teo, tcost) = errors(&trial);
            if tcost < cost {
                q.copy_from_slice(&trial);
                (poses, ep, eo, cost) = (tp, tep, teo, tcost);
                step = (largest * scale * 1.5).clamp(1e-4, opts.max_step);
                accepted = true;
                break;
            }
            scale *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    result
}

/// The arm chain of one side (`right`, `left`), shoulder first, as the body description
/// lists it; empty if the body has no such arm.
pub fn arm_chain(model: &Model, side: &str) -> Vec<usize> {
    model.hand(side).map(|h| h.arm.clone()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reaches_a_pose_it_was_shown() {
        let m = std::sync::Arc::new(Model::signbot());
        let chain = arm_chain(&m, "right");
        assert_eq!(chain.len(), 7);
        // A pose of the arm, and where it put the palm: the solver must find its way back.
        let mut shown = m.zero_pose();
        for (&d, v) in chain.iter().zip([1.0, 0.3, -0.4, 1.2, 0.6, 0.3, -0.1]) {
            shown[d] = v;
        }
        let poses = m.link_poses(&shown);
        let palm = m.link("right_palm").unwrap();
        let hand = m.link("right_hand_link").unwrap();
        let goal = IkGoal {
            site: palm,
            offset: Vector3::zeros(),
            position: poses[palm].translation.vector,
            orientation: Some((hand, poses[hand].rotation)),
        };
        let mut q = m.zero_pose();
        let r = solve(&m, &mut q, &chain, &goal, &IkOptions::default());
        assert!(
            r.position_error < 1e-3 && r.orientation_error < 1e-2,
            "{r:?}"
        );
        for &d in &chain {
            assert!(q[d] >= m.dofs()[d].lower && q[d] <= m.dofs()[d].upper);
        }
    }

    #[test]
    fn unreachable_targets_end_at_the_nearest_point() {
        let m = std::sync::Arc::new(Model::signbot());
        let chain = arm_chain(&m, "left");
        let tip = m.link("left_index_tip").unwrap();
        let goal = IkGoal {
            site: tip,
            offset: Vector3::zeros(),
            position: Vector3::new(3.0, 0.0, 1.3),
            orientation: None,
        };
        let mut q = m.zero_pose();
        let r = solve(&m, &mut q, &chain, &goal, &IkOptions::default());
        // The arm stretches toward the target: about its length short of 3 m.
        assert!(r.position_error > 2.0 && r.position_error < 2.9, "{r:?}");
        let reach = m.link_poses(&q)[tip].translation.x;
        assert!(reach > 0.5, "arm points forward, tip at x = {reach}");
    }
}
