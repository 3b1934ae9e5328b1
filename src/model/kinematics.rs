//! Orientation and angular velocity of an anatomical joint made of revolutes, and the
//! inverse: which revolute angles give a wanted orientation.

use super::trig::turn;
use super::{Dof, Joint, JointGroup};
use nalgebra::{Matrix3, Unit, UnitQuaternion, Vector3};

/// Why a rotation cannot be split into a group's revolute angles.
#[derive(Debug, thiserror::Error)]
pub enum DecomposeError {
    /// Only chains of mutually perpendicular axes have a closed-form split.
    #[error("joint group `{0}` does not have mutually perpendicular axes")]
    NotOrthogonal(String),
}

/// Kinematics of one [`JointGroup`]: `R(q) = Π_k P_k · Rot(a_k, q_k)`, expressed in the frame
/// of the group's first joint, where `P_k` is the fixed rotation of joint k's origin (identity
/// for the first joint) and `a_k` its axis.
#[derive(Clone, Debug)]
pub struct GroupKinematics {
    name: String,
    dofs: Vec<usize>,
    pre: Vec<UnitQuaternion<f64>>,
    /// Whether each `pre` rotation is other than the identity.
    pre_turns: Vec<bool>,
    axes: Vec<Unit<Vector3<f64>>>,
    split: Option<Split>,
}

/// Closed-form split of a rotation into angles about perpendicular axes.
#[derive(Clone, Debug)]
struct Split {
    /// Columns: the effective axes (all fixed rotations moved to the right), completed to a
    /// right-handed basis.
    basis: Matrix3<f64>,
    /// Sign of the third axis relative to the right-handed completion.
    third_sign: f64,
    /// Product of the fixed rotations, which ends up on the right.
    tail: UnitQuaternion<f64>,
}

impl GroupKinematics {
    pub(super) fn new(group: &JointGroup, dofs: &[Dof], joints: &[Joint]) -> Self {
        let mut pre = Vec::new();
        let mut axes = Vec::new();
        for (k, &d) in group.dofs.iter().enumerate() {
            let j = &joints[dofs[d].joint];
            pre.push(if k == 0 {
                UnitQuaternion::identity()
            } else {
                j.origin.rotation
            });
            axes.push(j.axis);
        }
        Self::from_parts(group.name.clone(), group.dofs.clone(), pre, axes)
    }

    /// Orientation kinematics of a chain of revolutes that need not meet at one point (for
    /// example forearm roll and the two wrist joints): `pre` holds the fixed rotation from each
    /// joint's predecessor to it, with every joint outside the chain at zero.
    pub(super) fn from_parts(
        name: String,
        dofs: Vec<usize>,
        pre: Vec<UnitQuaternion<f64>>,
        axes: Vec<Unit<Vector3<f64>>>,
    ) -> Self {
        let mut g = GroupKinematics {
            name,
            dofs,
            pre_turns: pre
                .iter()
                .map(|p| *p.quaternion() != nalgebra::Quaternion::identity())
                .collect(),
            pre,
            axes,
            split: None,
        };
        g.split = g.make_split();
        g
    }

    fn make_split(&self) -> Option<Split> {
        // R = R1(q1) P2 R2(q2) P3 R3(q3) = R_{a1}(q1) R_{C2 a2}(q2) R_{C3 a3}(q3) · C3 with
        // C_k = P2 ... Pk: every fixed rotation can be moved to the right.
        let mut cum = UnitQuaternion::identity();
        let mut eff = Vec::new();
        for (p, a) in self.pre.iter().zip(&self.axes) {
            cum *= p;
            eff.push(cum * a.into_inner());
        }
        for i in 0..eff.len() {
            for j in i + 1..eff.len() {
                if eff[i].dot(&eff[j]).abs() > 1e-9 {
                    return None;
                }
            }
        }
        let a1 = eff[0];
        let a2 = eff
            .get(1)
            .copied()
            .unwrap_or_else(|| any_perpendicular(&a1));
        let right_handed = a1.cross(&a2);
        let (a3, third_sign) = match eff.get(2) {
            Some(a3) => (right_handed, a3.dot(&right_handed).signum()),
            None => (right_handed, 1.0),
        };
        Some(Split {
            basis: Matrix3::from_columns(&[a1, a2, a3]),
            third_sign,
            tail: cum,
        })
    }

    /// Group name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The DoF indices of the group, parent first.
    pub fn dofs(&self) -> &[usize] {
        &self.dofs
    }

    /// Orientation of the group's last link relative to its first joint frame, for the full
    /// joint-position vector `q`.
    pub fn rotation(&self, q: &[f64]) -> UnitQuaternion<f64> {
        let mut r = UnitQuaternion::identity();
        for ((p, a), &d) in self.pre.iter().zip(&self.axes).zip(&self.dofs) {
            r = r * p * turn(a, q[d]);
        }
        r
    }

    /// Angular velocity of the group's last link relative to its parent, in the first joint
    /// frame, for positions `q` and velocities `qd` (full vectors).
    pub fn angular_velocity(&self, q: &[f64], qd: &[f64]) -> Vector3<f64> {
        self.motion(q, qd).1
    }

    /// [`rotation`](Self::rotation) and [`angular_velocity`](Self::angular_velocity) in one
    /// pass (the reward needs both every physics step; each joint's turn is computed once).
    pub fn motion(&self, q: &[f64], qd: &[f64]) -> (UnitQuaternion<f64>, Vector3<f64>) {
        // `None` is the identity: products with it are skipped, as they change nothing.
        let mut r: Option<UnitQuaternion<f64>> = None;
        let mut w = Vector3::zeros();
        for (((p, a), &d), &fixed) in self
            .pre
            .iter()
            .zip(&self.axes)
            .zip(&self.dofs)
            .zip(&self.pre_turns)
        {
            if fixed {
                r = Some(r.map_or(*p, |r| r * p));
            }
            let axis = r.map_or(a.into_inner(), |r| r * a.into_inner());
            w += axis * qd[d];
            let t = turn(a, q[d]);
            r = Some(r.map_or(t, |r| r * t));
        }
        (r.unwrap_or_else(UnitQuaternion::identity), w)
    }

    /// Angles (one per DoF of the group) whose [`rotation`](Self::rotation) is `target`; for
    /// groups of fewer than three DoF, the closest rotation the group can make in the sense of
    /// an XYZ split (the remaining rotation about the missing axes is dropped).
    ///
    /// The middle angle lies in [-π/2, π/2]; the others in (-π, π]. Callers that need
    /// continuity across frames unwrap the result. At the singularity (middle angle ±π/2) only
    /// the sum or difference of the outer angles is defined: the first is then 0.
    pub fn decompose(&self, target: &UnitQuaternion<f64>) -> Result<Vec<f64>, DecomposeError> {
        let s = self
            .split
            .as_ref()
            .ok_or_else(|| DecomposeError::NotOrthogonal(self.name.clone()))?;
        let r = (target * s.tail.inverse()).to_rotation_matrix();
        // In the basis of the axes, R is Rx(a) Ry(b) Rz(c).
        let m = s.basis.transpose() * r.matrix() * s.basis;
        // cos b from the whole column: asin loses precision near ±π/2. Below 1e-8 the outer
        // angles' atan2 of tiny entries is less accurate (1e-16 / cos b) than dropping the
        // first angle (an error of cos b).
        let cos_b = m[(1, 2)].hypot(m[(2, 2)]);
        let b = m[(0, 2)].atan2(cos_b);
        let (a, c) = if cos_b > 1e-8 {
            ((-m[(1, 2)]).atan2(m[(2, 2)]), (-m[(0, 1)]).atan2(m[(0, 0)]))
        } else {
            // Rx(0) Ry(±π/2) Rz(c) has sin c, cos c in its second row.
            (0.0, m[(1, 0)].atan2(m[(1, 1)]))
        };
        let angles = [a, b, c * s.third_sign];
        Ok(angles[..self.dofs.len()].to_vec())
    }
}

fn any_perpendicular(v: &Vector3<f64>) -> Vector3<f64> {
    let other = if v.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    v.cross(&other).normalize()
}

/// The angle (rad) of the rotation that takes `a` to `b`: the geodesic distance the paper's
/// reward uses for 3-DoF joints.
pub fn geodesic_angle(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    a.angle_to(b)
}

#[cfg(test)]
mod tests {
    use crate::model::Model;
    use nalgebra::UnitQuaternion;
    use proptest::prelude::*;

    fn groups_of(m: &Model, n: usize) -> Vec<usize> {
        (0..m.groups().len())
            .filter(|&g| m.groups()[g].dofs.len() == n)
            .collect()
    }

    proptest! {
        /// Away from the middle-axis singularity, angles → rotation → angles is the identity.
        #[test]
        fn three_revolute_round_trip(g_pick in 0usize..6, a in -2.5f64..2.5, b in -1.3f64..1.3, c in -2.5f64..2.5) {
            let m = std::sync::Arc::new(Model::signbot());
            let gs = groups_of(&m, 3);
            let g = &m.group_kinematics()[gs[g_pick % gs.len()]];
            let mut q = vec![0.0; m.ndofs()];
            for (&d, v) in g.dofs().iter().zip([a, b, c]) { q[d] = v; }
            let back = g.decompose(&g.rotation(&q)).unwrap();
            for (x, y) in back.iter().zip([a, b, c]) {
                prop_assert!((x - y).abs() < 1e-9, "{:?} vs {:?}", back, (a, b, c));
            }
        }

        /// Any orientation splits into a 3-DoF group's angles exactly (the importer's direction:
        /// quaternion → revolutes → quaternion).
        #[test]
        fn quaternion_round_trip(g_pick in 0usize..6, w in -1.0f64..1.0, x in -1.0f64..1.0, y in -1.0f64..1.0, z in -1.0f64..1.0) {
            let norm = (w * w + x * x + y * y + z * z).sqrt();
            prop_assume!(norm > 0.1);
            let target = UnitQuaternion::new_normalize(nalgebra::Quaternion::new(w, x, y, z));
            let m = std::sync::Arc::new(Model::signbot());
            let gs = groups_of(&m, 3);
            let g = &m.group_kinematics()[gs[g_pick % gs.len()]];
            let angles = g.decompose(&target).unwrap();
            // Away from the middle-axis singularity only.
            prop_assume!(angles[1].abs() < 1.5);
            let mut q = vec![0.0; m.ndofs()];
            for (&d, v) in g.dofs().iter().zip(&angles) { q[d] = *v; }
            prop_assert!(g.rotation(&q).angle_to(&target) < 1e-9);
        }

        /// At the middle-axis singularity the split still reproduces the rotation.
        #[test]
        fn singular_rotation_round_trip(g_pick in 0usize..6, a in -3.0f64..3.0, c in -3.0f64..3.0, up in proptest::bool::ANY) {
            let m = std::sync::Arc::new(Model::signbot());
            let gs = groups_of(&m, 3);
            let g = &m.group_kinematics()[gs[g_pick % gs.len()]];
            let b = if up { std::f64::consts::FRAC_PI_2 } else { -std::f64::consts::FRAC_PI_2 };
            let mut q = vec![0.0; m.ndofs()];
            for (&d, v) in g.dofs().iter().zip([a, b, c]) { q[d] = v; }
            let target = g.rotation(&q);
            let angles = g.decompose(&target).unwrap();
            for (&d, v) in g.dofs().iter().zip(&angles) { q[d] = *v; }
            prop_assert!(g.rotation(&q).angle_to(&target) < 1e-7, "{:?}", angles);
        }

        /// Two-DoF groups (wrists, knuckles, thumb base) also round-trip.
        #[test]
        fn two_revolute_round_trip(g_pick in 0usize..20, a in -1.4f64..1.4, b in -1.4f64..1.4) {
            let m = std::sync::Arc::new(Model::signbot());
            let gs = groups_of(&m, 2);
            let g = &m.group_kinematics()[gs[g_pick % gs.len()]];
            let mut q = vec![0.0; m.ndofs()];
            for (&d, v) in g.dofs().iter().zip([a, b]) { q[d] = v; }
            let back = g.decompose(&g.rotation(&q)).unwrap();
            prop_assert!((back[0] - a).abs() < 1e-9 && (back[1] - b).abs() < 1e-9, "{:?}", back);
        }

        /// The angular velocity matches the finite difference of the orientation.
        #[test]
        fn angular_velocity_matches_finite_difference(a in -1.0f64..1.0, b in -1.0f64..1.0, c in -1.0f64..1.0,
                                                       va in -3.0f64..3.0, vb in -3.0f64..3.0, vc in -3.0f64..3.0) {
            let m = std::sync::Arc::new(Model::signbot());
            let g = &m.group_kinematics()[groups_of(&m, 3)[2]];
            let mut q = vec![0.0; m.ndofs()];
            let mut qd = vec![0.0; m.ndofs()];
            for (&d, (p, v)) in g.dofs().iter().zip([(a, va), (b, vb), (c, vc)]) { q[d] = p; qd[d] = v; }
            let h = 1e-6;
            let q2: Vec<f64> = q.iter().zip(&qd).map(|(p, v)| p + v * h).collect();
            let dr = g.rotation(&q2) * g.rotation(&q).inverse();
            let fd = dr.scaled_axis() / h;
            let w = g.angular_velocity(&q, &qd);
            prop_assert!((fd - w).norm() < 1e-4 * (1.0 + w.norm()), "{fd:?} vs {w:?}");
        }
    }
}
