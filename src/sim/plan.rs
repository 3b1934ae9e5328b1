//! From model links to physics bodies: links joined by fixed joints are merged into one body,
//! so there is one body per revolute joint plus the fixed root. Both engines build from this.

use crate::model::Model;
use nalgebra::{Isometry3, Matrix3, Point3, Vector3};

/// Where a model link lives in the physics: its body and its pose within it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Placement {
    pub body: usize,
    pub offset: Isometry3<f64>,
}

/// One physics body.
#[derive(Clone, Debug)]
pub(super) struct BodyPlan {
    /// Parent body (the root is its own parent).
    pub parent: usize,
    /// The revolute DoF that moves this body; `None` for the fixed root.
    pub dof: Option<usize>,
    /// Parent body frame to this body's frame at zero angle.
    pub origin: Isometry3<f64>,
    /// Joint axis in this body's frame.
    pub axis: Vector3<f64>,
    /// Merged mass properties, about the body origin.
    pub mass: MassSum,
    /// World pose in the zero configuration.
    pub zero_pose: Isometry3<f64>,
}

/// Bodies (root first, parents before children) and the placement of every model link.
pub(super) fn plan(model: &Model) -> (Vec<BodyPlan>, Vec<Placement>) {
    let root = model.root();
    let mut placements = vec![
        Placement {
            body: usize::MAX,
            offset: Isometry3::identity(),
        };
        model.links().len()
    ];
    placements[root] = Placement {
        body: 0,
        offset: Isometry3::identity(),
    };
    let zero = model.link_poses(&model.zero_pose());
    let mut bodies = vec![BodyPlan {
        parent: 0,
        dof: None,
        origin: Isometry3::identity(),
        axis: Vector3::x(),
        mass: MassSum::default(),
        zero_pose: Isometry3::identity(),
    }];
    for j in model.joints() {
        let parent = placements[j.parent];
        placements[j.child] = match j.dof {
            Some(d) => {
                bodies.push(BodyPlan {
                    parent: parent.body,
                    dof: Some(d),
                    origin: parent.offset * j.origin,
                    axis: j.axis.into_inner(),
                    mass: MassSum::default(),
                    zero_pose: zero[j.child],
                });
                Placement {
                    body: bodies.len() - 1,
                    offset: Isometry3::identity(),
                }
            }
            None => Placement {
                body: parent.body,
                offset: parent.offset * j.origin,
            },
        };
    }
    for (link, p) in model.links().iter().zip(&placements) {
        bodies[p.body]
            .mass
            .add(link.mass, &p.offset, &link.com, &link.inertia);
    }
    (bodies, placements)
}

/// Mass properties of merged links, accumulated about the body origin.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct MassSum {
    mass: f64,
    first_moment: Vector3<f64>,
    /// Inertia about the body origin.
    inertia_origin: Matrix3<f64>,
}

impl MassSum {
    /// Adds a link of `mass` with centre of mass `com` and inertia `inertia` (about the
    /// centre of mass, link axes), the link sitting at `pose` in the body.
    pub fn add(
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
        let c = (pose * Point3::from(*com)).coords;
        let rotated = r.matrix() * inertia * r.matrix().transpose();
        // Parallel axis: I_o = I_c + m (|c|² I − c cᵀ).
        let shift = (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * mass;
        self.mass += mass;
        self.first_moment += c * mass;
        self.inertia_origin += rotated + shift;
    }

    /// Mass, centre of mass and inertia about it; `None` for a massless body.
    pub fn about_com(&self) -> Option<(f64, Vector3<f64>, Matrix3<f64>)> {
        if self.mass <= 0.0 {
            return None;
        }
        let c = self.first_moment / self.mass;
        let shift = (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * self.mass;
        Some((self.mass, c, self.inertia_origin - shift))
    }
}
