//! Reading a URDF into a kinematic tree: links with their mass properties and drawable
//! shapes, joints ordered parents first, and the revolute joints' limits. Nothing here knows
//! anatomy; the body description ([`super::body`]) says which joint is which.

use super::{Joint, Link, ModelError, Shape, Visual};
use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;

/// A revolute joint as the URDF states it.
#[derive(Clone, Debug)]
pub(super) struct TreeDof {
    pub name: String,
    pub joint: usize,
    pub lower: f64,
    pub upper: f64,
    pub effort: f64,
    pub velocity: f64,
}

/// The kinematic tree of a URDF.
pub(super) struct Tree {
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    /// Revolute joints in file order (the canonical DoF order).
    pub dofs: Vec<TreeDof>,
    pub link_index: HashMap<String, usize>,
    pub dof_index: HashMap<String, usize>,
}

/// Parses URDF text; `origin` names it in errors.
pub(super) fn read_tree(text: &str, origin: &str) -> Result<Tree, ModelError> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| crate::file::FileError::Parse {
        origin: origin.to_owned(),
        message: format!("not a valid URDF: {e}"),
    })?;
    tree(&robot).map_err(|e| ModelError::InUrdf {
        path: origin.to_owned(),
        problem: Box::new(e),
    })
}

/// The kinematic tree of a parsed URDF.
fn tree(robot: &urdf_rs::Robot) -> Result<Tree, ModelError> {
    let (mut links, link_index) = read_links(robot)?;
    let ordered = order_joints(robot, &links, &link_index)?;
    // Revolute joints keep the file order as the canonical DoF order.
    let file_rank: HashMap<&str, usize> = robot
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.as_str(), i))
        .collect();
    let mut revolute_names: Vec<&str> = ordered
        .iter()
        .filter(|j| matches!(j.joint_type, urdf_rs::JointType::Revolute))
        .map(|j| j.name.as_str())
        .collect();
    revolute_names.sort_by_key(|n| file_rank[n]);
    let dof_index: HashMap<String, usize> = revolute_names
        .iter()
        .enumerate()
        .map(|(i, n)| (n.to_string(), i))
        .collect();

    let mut joints = Vec::with_capacity(ordered.len());
    let mut dofs: Vec<Option<TreeDof>> = vec![None; revolute_names.len()];
    for j in ordered {
        let dof = match j.joint_type {
            urdf_rs::JointType::Fixed => None,
            urdf_rs::JointType::Revolute => Some(dof_index[&j.name]),
            urdf_rs::JointType::Floating => {
                return Err(ModelError::BadJoint {
                    joint: j.name.clone(),
                    problem: "is floating: signbot drives a body whose root is fixed (a robot \
                              standing or on a stand); make this joint fixed, or remove it and \
                              its world link"
                        .into(),
                })
            }
            ref other => {
                return Err(ModelError::UnsupportedJoint {
                    joint: j.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                })
            }
        };
        let (joint, tree_dof) = read_joint(j, dof, &link_index, joints.len())?;
        if let (Some(d), Some(t)) = (dof, tree_dof) {
            dofs[d] = Some(t);
        }
        links[joint.child].parent_joint = Some(joints.len());
        joints.push(joint);
    }
    let dofs = dofs
        .into_iter()
        .map(|d| d.expect("every DoF placed"))
        .collect();
    Ok(Tree {
        links,
        joints,
        dofs,
        link_index,
        dof_index,
    })
}

/// The links in file order, and their index by name (a name defined twice is refused).
fn read_links(robot: &urdf_rs::Robot) -> Result<(Vec<Link>, HashMap<String, usize>), ModelError> {
    let mut link_index = HashMap::new();
    let mut links = Vec::with_capacity(robot.links.len());
    for l in &robot.links {
        links.push(read_link(l)?);
        if link_index.insert(l.name.clone(), links.len() - 1).is_some() {
            return Err(ModelError::NotATree(format!(
                "link `{}` is defined twice",
                l.name
            )));
        }
    }
    Ok((links, link_index))
}

/// The joints in file order but with every parent before its children; refuses unknown
/// links, a link with two parents, more or fewer than one root, and joints not connected
/// to the root.
fn order_joints<'r>(
    robot: &'r urdf_rs::Robot,
    links: &[Link],
    link_index: &HashMap<String, usize>,
) -> Result<Vec<&'r urdf_rs::Joint>, ModelError> {
    let find = |joint: &str, link: &str| {
        link_index
            .get(link)
            .copied()
            .ok_or_else(|| ModelError::UnknownLink {
                joint: joint.to_owned(),
                link: link.to_owned(),
            })
    };
    let mut pending: Vec<&urdf_rs::Joint> = robot.joints.iter().collect();
    let mut has_parent = vec![false; links.len()];
    for j in &pending {
        let child = find(&j.name, &j.child.link)?;
        find(&j.name, &j.parent.link)?;
        if std::mem::replace(&mut has_parent[child], true) {
            return Err(ModelError::NotATree(format!(
                "link `{}` has two parent joints",
                j.child.link
            )));
        }
    }
    let roots: Vec<_> = (0..links.len()).filter(|&i| !has_parent[i]).collect();
    if roots.len() != 1 {
        let names: Vec<_> = roots.iter().map(|&i| links[i].name.as_str()).collect();
        return Err(ModelError::NotATree(format!(
            "expected one root link, found {}: {}",
            names.len(),
            names.join(", ")
        )));
    }
    let mut placed = vec![false; links.len()];
    placed[roots[0]] = true;
    let mut ordered = Vec::with_capacity(pending.len());
    while !pending.is_empty() {
        let before = pending.len();
        pending.retain(|j| {
            let parent = link_index[&j.parent.link];
            if placed[parent] {
                placed[link_index[&j.child.link]] = true;
                ordered.push(*j);
                false
            } else {
                true
            }
        });
        if pending.len() == before {
            return Err(ModelError::NotATree(format!(
                "joint `{}` is not connected to the root",
                pending[0].name
            )));
        }
    }
    Ok(ordered)
}

/// One joint (the `index`th in tree order), with its DoF's limits when it is revolute;
/// refuses an axis that is no direction and limits that are no interval.
fn read_joint(
    j: &urdf_rs::Joint,
    dof: Option<usize>,
    link_index: &HashMap<String, usize>,
    index: usize,
) -> Result<(Joint, Option<TreeDof>), ModelError> {
    let bad = |problem: String| ModelError::BadJoint {
        joint: j.name.clone(),
        problem,
    };
    if !finite(&j.origin) {
        return Err(bad(format!(
            "origin xyz {:?} rpy {:?} is not a finite pose",
            j.origin.xyz.0, j.origin.rpy.0
        )));
    }
    let axis = Vector3::from(j.axis.xyz.0);
    let axis = if dof.is_some() {
        if !axis.iter().all(|v| v.is_finite()) || axis.norm() < 1e-9 {
            return Err(bad(format!("axis {axis:?} is not a direction")));
        }
        Unit::new_normalize(axis)
    } else {
        Vector3::x_axis()
    };
    let mut tree_dof = None;
    if dof.is_some() {
        let l = &j.limit;
        if !(l.lower.is_finite() && l.upper.is_finite() && l.lower < l.upper) {
            return Err(bad(format!(
                "limits [{}, {}] are not an interval",
                l.lower, l.upper
            )));
        }
        // Zero means "not stated" (robots' finger joints): the body description gives it.
        if !(l.effort >= 0.0 && l.velocity >= 0.0) {
            return Err(bad(format!(
                "effort {} and velocity {} must be positive",
                l.effort, l.velocity
            )));
        }
        tree_dof = Some(TreeDof {
            name: j.name.clone(),
            joint: index,
            lower: l.lower,
            upper: l.upper,
            effort: l.effort,
            velocity: l.velocity,
        });
    }
    let joint = Joint {
        name: j.name.clone(),
        parent: link_index[&j.parent.link],
        child: link_index[&j.child.link],
        origin: pose(&j.origin),
        axis,
        dof,
    };
    Ok((joint, tree_dof))
}

/// True if every number of the pose is finite.
fn finite(p: &urdf_rs::Pose) -> bool {
    p.xyz.0.iter().chain(&p.rpy.0).all(|v| v.is_finite())
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [r, pi, y] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::from(Vector3::from(p.xyz.0)),
        UnitQuaternion::from_euler_angles(r, pi, y),
    )
}

fn read_link(l: &urdf_rs::Link) -> Result<Link, ModelError> {
    let i = &l.inertial;
    let bad = |problem: String| ModelError::BadLink {
        link: l.name.clone(),
        problem,
    };
    let mass = i.mass.value;
    if !(mass.is_finite() && mass >= 0.0) {
        return Err(bad(format!("mass {mass} is not a mass")));
    }
    let poses = std::iter::once(("inertial", &i.origin))
        .chain(l.visual.iter().map(|v| ("visual", &v.origin)));
    for (what, p) in poses {
        if !finite(p) {
            return Err(bad(format!(
                "{what} origin xyz {:?} rpy {:?} is not a finite pose",
                p.xyz.0, p.rpy.0
            )));
        }
    }
    let t = &i.inertia;
    let local = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    if mass > 0.0 {
        let eig = local.symmetric_eigenvalues();
        let (a, b, c) = (eig[0], eig[1], eig[2]);
        let tol = 1e-12;
        if a < -tol || b < -tol || c < -tol || a + b < c - tol || a + c < b - tol || b + c < a - tol
        {
            return Err(bad(format!(
                "inertia with principal moments ({a:.3e}, {b:.3e}, {c:.3e}) is not physical"
            )));
        }
    }
    let origin = pose(&i.origin);
    let rot = origin.rotation.to_rotation_matrix();
    let visuals = l
        .visual
        .iter()
        .filter_map(|v| {
            let shape = match &v.geometry {
                urdf_rs::Geometry::Box { size } => Shape::Box(size.0),
                urdf_rs::Geometry::Cylinder { radius, length }
                | urdf_rs::Geometry::Capsule { radius, length } => Shape::Cylinder {
                    radius: *radius,
                    length: *length,
                },
                urdf_rs::Geometry::Sphere { radius } => Shape::Sphere(*radius),
                urdf_rs::Geometry::Mesh { .. } => return None,
            };
            Some(Visual {
                origin: pose(&v.origin),
                shape,
            })
        })
        .collect();
    Ok(Link {
        name: l.name.clone(),
        parent_joint: None,
        mass,
        com: origin.translation.vector,
        inertia: rot.matrix() * local * rot.matrix().transpose(),
        visuals,
    })
}
