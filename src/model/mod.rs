//! The signer's body: links, joints and degrees of freedom read from a URDF.
//!
//! Every movable joint is a revolute joint (ROS tools cannot read spherical joints), so a
//! 3-DoF anatomical joint such as the shoulder is three revolutes meeting at one point. The
//! model groups those back together ([`JointGroup`]) because the paper's reward compares a
//! 3-DoF joint by the angle between two orientations, not per axis.
//!
//! The canonical order of degrees of freedom is the order of the revolute joints in the URDF
//! file; clips, PD targets and policy actions all use it.

pub mod ik;
mod kinematics;

pub use kinematics::{geodesic_angle, DecomposeError, GroupKinematics};

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The URDF shipped in `urdf/signbot.urdf`, built into the binary so that it runs from any
/// directory.
pub const SIGNBOT_URDF: &str = include_str!("../../urdf/signbot.urdf");

/// Errors from reading a URDF into a [`Model`].
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("cannot read URDF {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The XML is not a valid URDF.
    #[error("cannot parse URDF {origin}: {message}")]
    Parse {
        /// The file, or `<string>`.
        origin: String,
        /// The parser's message.
        message: String,
    },
    /// A joint names a link that does not exist.
    #[error("joint `{joint}` refers to unknown link `{link}`")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// The links do not form one tree.
    #[error("URDF links do not form a single tree: {0}")]
    NotATree(String),
    /// A joint type the simulator does not support.
    #[error("joint `{joint}` has type {kind}; only revolute and fixed joints are supported")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A revolute joint with bad limits, axis or inertia.
    #[error("joint `{joint}`: {problem}")]
    BadJoint {
        /// The joint.
        joint: String,
        /// What is wrong.
        problem: String,
    },
    /// A link with a non-physical inertia.
    #[error("link `{link}`: {problem}")]
    BadLink {
        /// The link.
        link: String,
        /// What is wrong.
        problem: String,
    },
    /// The joint name does not say which actuator class it belongs to.
    #[error("joint `{0}`: cannot tell its class (chest, neck, shoulder, elbow, forearm, wrist or a finger) from its name")]
    UnknownClass(String),
    /// A name that the caller asked for is not in the model.
    #[error("no {kind} named `{name}` in the model")]
    NotFound {
        /// "link" or "joint".
        kind: &'static str,
        /// The name asked for.
        name: String,
    },
}

/// Which half of the reward a joint belongs to: the paper splits pose and velocity errors
/// into body (torso, neck, arms) and hands (wrists and fingers).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Region {
    /// Chest, neck, shoulders, elbows, forearm rotation.
    Body,
    /// Wrists and fingers.
    Hand,
}

/// Actuator class of a joint; PD gains and torque limits are configured per class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointClass {
    /// Lumbar spine (3 DoF).
    Chest,
    /// Neck (3 DoF).
    Neck,
    /// Shoulder (3 DoF).
    Shoulder,
    /// Elbow flexion.
    Elbow,
    /// Forearm rotation (pronation and supination).
    Forearm,
    /// Wrist flexion and deviation.
    Wrist,
    /// Finger and thumb flexion (the paper's 15 joints per hand).
    Finger,
    /// Spread of index, middle, ring and little fingers at the knuckle.
    FingerAbduction,
    /// Thumb opposition at the base of the thumb.
    ThumbOpposition,
}

impl JointClass {
    /// All classes, in configuration order.
    pub const ALL: [JointClass; 9] = [
        JointClass::Chest,
        JointClass::Neck,
        JointClass::Shoulder,
        JointClass::Elbow,
        JointClass::Forearm,
        JointClass::Wrist,
        JointClass::Finger,
        JointClass::FingerAbduction,
        JointClass::ThumbOpposition,
    ];

    /// Tells the class from a joint name, by the naming convention of `urdf/signbot.urdf`.
    pub fn from_joint_name(name: &str) -> Option<Self> {
        let has = |w: &str| name.split('_').any(|part| part == w);
        let finger = ["thumb", "index", "middle", "ring", "little"]
            .iter()
            .any(|f| has(f));
        Some(if finger && has("opposition") {
            JointClass::ThumbOpposition
        } else if finger && has("abduction") {
            JointClass::FingerAbduction
        } else if finger {
            JointClass::Finger
        } else if has("wrist") {
            JointClass::Wrist
        } else if has("elbow") {
            JointClass::Elbow
        } else if has("forearm") {
            JointClass::Forearm
        } else if has("shoulder") {
            JointClass::Shoulder
        } else if has("neck") {
            JointClass::Neck
        } else if has("chest") {
            JointClass::Chest
        } else {
            return None;
        })
    }

    /// The reward region of this class.
    pub fn region(self) -> Region {
        match self {
            JointClass::Chest
            | JointClass::Neck
            | JointClass::Shoulder
            | JointClass::Elbow
            | JointClass::Forearm => Region::Body,
            _ => Region::Hand,
        }
    }

    /// The class's name as written in configuration files.
    pub fn key(self) -> &'static str {
        match self {
            JointClass::Chest => "chest",
            JointClass::Neck => "neck",
            JointClass::Shoulder => "shoulder",
            JointClass::Elbow => "elbow",
            JointClass::Forearm => "forearm",
            JointClass::Wrist => "wrist",
            JointClass::Finger => "finger",
            JointClass::FingerAbduction => "finger_abduction",
            JointClass::ThumbOpposition => "thumb_opposition",
        }
    }
}

/// A shape drawn for a link (meshes are not read).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// Box with full side lengths.
    Box([f64; 3]),
    /// Cylinder along its local Z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length (m).
        length: f64,
    },
    /// Sphere.
    Sphere(f64),
}

/// A visual shape placed in its link's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Visual {
    /// Pose of the shape in the link frame.
    pub origin: Isometry3<f64>,
    /// The shape.
    pub shape: Shape,
}

/// A rigid link with its mass properties in the link frame.
#[derive(Clone, Debug)]
pub struct Link {
    /// URDF name.
    pub name: String,
    /// Index of the joint whose child this link is; `None` for the root.
    pub parent_joint: Option<usize>,
    /// Mass in kg (0 for pure frames).
    pub mass: f64,
    /// Centre of mass in the link frame.
    pub com: Vector3<f64>,
    /// Inertia about the centre of mass, in link-frame axes (kg·m²).
    pub inertia: Matrix3<f64>,
    /// Shapes to draw (box, cylinder, sphere; capsules as cylinders).
    pub visuals: Vec<Visual>,
}

/// A URDF joint: fixed, or revolute with one degree of freedom.
#[derive(Clone, Debug)]
pub struct Joint {
    /// URDF name.
    pub name: String,
    /// Parent link index.
    pub parent: usize,
    /// Child link index.
    pub child: usize,
    /// Child frame relative to the parent frame at zero angle.
    pub origin: Isometry3<f64>,
    /// Rotation axis in the child (joint) frame; unused for fixed joints.
    pub axis: Unit<Vector3<f64>>,
    /// Degree-of-freedom index for a revolute joint, `None` for a fixed one.
    pub dof: Option<usize>,
}

/// One degree of freedom: a revolute joint with its limits.
#[derive(Clone, Debug)]
pub struct Dof {
    /// Joint name.
    pub name: String,
    /// Index into [`Model::joints`].
    pub joint: usize,
    /// Lower position limit (rad).
    pub lower: f64,
    /// Upper position limit (rad).
    pub upper: f64,
    /// Torque limit from the URDF (N·m).
    pub effort: f64,
    /// Velocity limit from the URDF (rad/s).
    pub velocity: f64,
    /// Actuator class.
    pub class: JointClass,
    /// Index into [`Model::groups`].
    pub group: usize,
}

impl Dof {
    /// Clamps a position into the joint limits.
    pub fn clamp(&self, q: f64) -> f64 {
        q.clamp(self.lower, self.upper)
    }
}

/// An anatomical joint: revolutes that meet at one point (1 to 3 DoF).
#[derive(Clone, Debug)]
pub struct JointGroup {
    /// Name, e.g. `right_shoulder`, `chest`, `right_index` (knuckle), `right_index_inter`.
    pub name: String,
    /// Degrees of freedom, parent first.
    pub dofs: Vec<usize>,
    /// Body or hand.
    pub region: Region,
}

/// The articulated body read from a URDF.
#[derive(Clone, Debug)]
pub struct Model {
    /// Robot name from the URDF.
    pub name: String,
    links: Vec<Link>,
    joints: Vec<Joint>,
    dofs: Vec<Dof>,
    groups: Vec<JointGroup>,
    link_index: HashMap<String, usize>,
    dof_index: HashMap<String, usize>,
    kinematics: Vec<GroupKinematics>,
    urdf: String,
}

impl Model {
    /// The built-in whole-body signer (`urdf/signbot.urdf`).
    pub fn signbot() -> Self {
        Self::from_urdf_str(SIGNBOT_URDF, "urdf/signbot.urdf")
            .expect("the built-in URDF is checked by the tests")
    }

    /// Reads a URDF file.
    pub fn from_urdf_file(path: &Path) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_urdf_str(&text, &path.display().to_string())
    }

    /// Reads URDF text; `origin` names it in errors.
    pub fn from_urdf_str(text: &str, origin: &str) -> Result<Self, ModelError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Parse {
            origin: origin.to_owned(),
            message: e.to_string(),
        })?;
        Self::from_robot(&robot, text.to_owned())
    }

    fn from_robot(robot: &urdf_rs::Robot, urdf: String) -> Result<Self, ModelError> {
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
        let find = |joint: &str, link: &str| {
            link_index
                .get(link)
                .copied()
                .ok_or_else(|| ModelError::UnknownLink {
                    joint: joint.to_owned(),
                    link: link.to_owned(),
                })
        };

        // Keep the file order of joints but make sure every parent comes before its children.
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
        let mut dofs: Vec<Option<Dof>> = vec![None; revolute_names.len()];
        for j in ordered {
            let parent = link_index[&j.parent.link];
            let child = link_index[&j.child.link];
            let origin = pose(&j.origin);
            let dof = match j.joint_type {
                urdf_rs::JointType::Fixed => None,
                urdf_rs::JointType::Revolute => Some(dof_index[&j.name]),
                ref other => {
                    return Err(ModelError::UnsupportedJoint {
                        joint: j.name.clone(),
                        kind: format!("{other:?}").to_lowercase(),
                    })
                }
            };
            let axis = Vector3::from(j.axis.xyz.0);
            let bad = |problem: String| ModelError::BadJoint {
                joint: j.name.clone(),
                problem,
            };
            let axis = if dof.is_some() {
                if !axis.iter().all(|v| v.is_finite()) || axis.norm() < 1e-9 {
                    return Err(bad(format!("axis {axis:?} is not a direction")));
                }
                Unit::new_normalize(axis)
            } else {
                Vector3::x_axis()
            };
            if let Some(d) = dof {
                let l = &j.limit;
                if !(l.lower.is_finite() && l.upper.is_finite() && l.lower < l.upper) {
                    return Err(bad(format!(
                        "limits [{}, {}] are not an interval",
                        l.lower, l.upper
                    )));
                }
                if !(l.effort > 0.0 && l.velocity > 0.0) {
                    return Err(bad(format!(
                        "effort {} and velocity {} must be positive",
                        l.effort, l.velocity
                    )));
                }
                let class = JointClass::from_joint_name(&j.name)
                    .ok_or_else(|| ModelError::UnknownClass(j.name.clone()))?;
                dofs[d] = Some(Dof {
                    name: j.name.clone(),
                    joint: joints.len(),
                    lower: l.lower,
                    upper: l.upper,
                    effort: l.effort,
                    velocity: l.velocity,
                    class,
                    group: usize::MAX,
                });
            }
            links[child].parent_joint = Some(joints.len());
            joints.push(Joint {
                name: j.name.clone(),
                parent,
                child,
                origin,
                axis,
                dof,
            });
        }
        let mut dofs: Vec<Dof> = dofs
            .into_iter()
            .map(|d| d.expect("every DoF placed"))
            .collect();
        let groups = find_groups(&joints, &links, &mut dofs);
        let kinematics = groups
            .iter()
            .map(|g| GroupKinematics::new(g, &dofs, &joints))
            .collect();
        Ok(Model {
            name: robot.name.clone(),
            links,
            joints,
            dofs,
            groups,
            link_index,
            dof_index,
            kinematics,
            urdf,
        })
    }

    /// All links, in URDF order.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// All joints, parents before children.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Degrees of freedom in canonical order.
    pub fn dofs(&self) -> &[Dof] {
        &self.dofs
    }

    /// Number of degrees of freedom.
    pub fn ndofs(&self) -> usize {
        self.dofs.len()
    }

    /// Anatomical joints.
    pub fn groups(&self) -> &[JointGroup] {
        &self.groups
    }

    /// Kinematics of each anatomical joint, indexed like [`Model::groups`].
    pub fn group_kinematics(&self) -> &[GroupKinematics] {
        &self.kinematics
    }

    /// The URDF text the model was read from.
    pub fn urdf(&self) -> &str {
        &self.urdf
    }

    /// Index of the link called `name`.
    pub fn link(&self, name: &str) -> Result<usize, ModelError> {
        self.link_index
            .get(name)
            .copied()
            .ok_or_else(|| ModelError::NotFound {
                kind: "link",
                name: name.to_owned(),
            })
    }

    /// Index of the degree of freedom called `name`.
    pub fn dof(&self, name: &str) -> Result<usize, ModelError> {
        self.dof_index
            .get(name)
            .copied()
            .ok_or_else(|| ModelError::NotFound {
                kind: "joint",
                name: name.to_owned(),
            })
    }

    /// DoF names in canonical order.
    pub fn dof_names(&self) -> Vec<String> {
        self.dofs.iter().map(|d| d.name.clone()).collect()
    }

    /// Index of the root link.
    pub fn root(&self) -> usize {
        self.links
            .iter()
            .position(|l| l.parent_joint.is_none())
            .expect("a model has a root")
    }

    /// The rest pose: every joint at zero, clamped into its limits.
    pub fn zero_pose(&self) -> Vec<f64> {
        self.dofs.iter().map(|d| d.clamp(0.0)).collect()
    }

    /// World poses of every link (root at the identity) for joint positions `q`.
    pub fn link_poses(&self, q: &[f64]) -> Vec<Isometry3<f64>> {
        assert_eq!(q.len(), self.dofs.len(), "one position per DoF");
        let mut poses = vec![Isometry3::identity(); self.links.len()];
        for j in &self.joints {
            let mut local = j.origin;
            if let Some(d) = j.dof {
                local *= UnitQuaternion::from_axis_angle(&j.axis, q[d]);
            }
            poses[j.child] = poses[j.parent] * local;
        }
        poses
    }

    /// Orientation kinematics of a chain of DoFs, parent first, each joint below the one
    /// before it (other joints taken at zero): the rotation of the last joint's child link
    /// relative to the first joint's frame. Used to split a wanted orientation over joints of
    /// different groups, such as forearm roll, wrist flexion and deviation.
    pub fn chain_kinematics(&self, name: &str, chain: &[usize]) -> GroupKinematics {
        let zero = self.link_poses(&vec![0.0; self.ndofs()]);
        let mut pre = Vec::with_capacity(chain.len());
        let mut axes = Vec::with_capacity(chain.len());
        let mut above: Option<UnitQuaternion<f64>> = None;
        for &d in chain {
            let j = &self.joints[self.dofs[d].joint];
            // The joint's frame at zero is its child link's frame.
            let frame = zero[j.child].rotation;
            pre.push(match above {
                Some(a) => a.inverse() * frame,
                None => UnitQuaternion::identity(),
            });
            axes.push(j.axis);
            above = Some(frame);
        }
        GroupKinematics::from_parts(name.to_owned(), chain.to_vec(), pre, axes)
    }

    /// Total mass (kg).
    pub fn mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass).sum()
    }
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

/// Groups revolutes that meet at one point: a revolute whose origin has no translation and
/// whose parent link is the child of the previous revolute (and has no other child) joins that
/// revolute's group.
fn find_groups(joints: &[Joint], links: &[Link], dofs: &mut [Dof]) -> Vec<JointGroup> {
    let mut children = vec![0usize; links.len()];
    for j in joints {
        children[j.parent] += 1;
    }
    let mut groups: Vec<JointGroup> = Vec::new();
    let mut group_of_child_link: HashMap<usize, usize> = HashMap::new();
    // Joints are ordered parents first, so a chain is seen from its first joint.
    for j in joints.iter().filter(|j| j.dof.is_some()) {
        let d = j.dof.expect("revolute");
        let continues = j.origin.translation.vector.norm() < 1e-12
            && children[j.parent] == 1
            && group_of_child_link.contains_key(&j.parent);
        let g = if continues {
            let g = group_of_child_link[&j.parent];
            groups[g].dofs.push(d);
            g
        } else {
            groups.push(JointGroup {
                name: String::new(),
                dofs: vec![d],
                region: dofs[d].class.region(),
            });
            groups.len() - 1
        };
        group_of_child_link.insert(j.child, g);
        dofs[d].group = g;
    }
    for g in &mut groups {
        let names: Vec<&str> = g
            .dofs
            .iter()
            .map(|&d| dofs[d].name.trim_end_matches("_joint"))
            .collect();
        g.name = common_prefix(&names);
        // Any hand DoF in the group puts it in the hand region (the wrist joints are hand).
        if g.dofs
            .iter()
            .any(|&d| dofs[d].class.region() == Region::Hand)
        {
            g.region = Region::Hand;
        }
    }
    groups
}

fn common_prefix(names: &[&str]) -> String {
    if names.len() == 1 {
        return names[0].to_owned();
    }
    let first: Vec<&str> = names[0].split('_').collect();
    let mut n = first.len();
    for other in &names[1..] {
        let parts: Vec<&str> = other.split('_').collect();
        n = n.min(first.iter().zip(&parts).take_while(|(a, b)| a == b).count());
    }
    first[..n.max(1)].join("_")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_model_has_the_expected_structure() {
        let m = Model::signbot();
        // chest 3 + neck 3 + 2 × (shoulder 3 + elbow 1 + forearm roll 1 + wrist 2 + hand 20)
        assert_eq!(m.ndofs(), 60);
        let hand: usize = m
            .dofs()
            .iter()
            .filter(|d| d.name.starts_with("right_") && d.class.region() == Region::Hand)
            .count();
        assert_eq!(
            hand, 22,
            "right wrist 2 + 15 flexion + 4 abduction + opposition"
        );
        let sizes: HashMap<&str, usize> = m
            .groups()
            .iter()
            .map(|g| (g.name.as_str(), g.dofs.len()))
            .collect();
        assert_eq!(sizes["chest"], 3);
        assert_eq!(sizes["neck"], 3);
        assert_eq!(sizes["right_shoulder"], 3);
        assert_eq!(sizes["left_elbow"], 1);
        assert_eq!(sizes["right_forearm_roll"], 1);
        assert_eq!(sizes["left_wrist"], 2);
        assert_eq!(sizes["right_index"], 2, "knuckle: abduction + flexion");
        assert_eq!(
            sizes["right_thumb"], 2,
            "base of the thumb: opposition + flexion"
        );
        assert_eq!(sizes["right_index_inter"], 1);
        let mass = m.mass();
        assert!((mass - 45.0).abs() < 1.0, "mass {mass}");
    }

    #[test]
    fn standing_height_and_frames_are_human() {
        let m = Model::signbot();
        let poses = m.link_poses(&m.zero_pose());
        let z = |name: &str| poses[m.link(name).unwrap()].translation.z;
        let top = z("head_link") + 0.16 + 0.10;
        assert!((top - 1.62).abs() < 0.01, "height {top}");
        assert!(z("chin") < z("mouth") && z("mouth") < z("nose") && z("nose") < z("forehead"));
        // Right side has negative Y, hands hang beside the thighs.
        let rh = poses[m.link("right_hand_link").unwrap()].translation;
        let lh = poses[m.link("left_hand_link").unwrap()].translation;
        assert!(rh.y < -0.1 && lh.y > 0.1);
        assert!((rh.y + lh.y).abs() < 1e-12 && (rh.z - lh.z).abs() < 1e-12);
    }

    #[test]
    fn positive_angles_mean_the_same_motion_on_both_sides() {
        let m = Model::signbot();
        for (joint, link) in [
            ("shoulder_flexion_joint", "hand_link"),
            ("shoulder_abduction_joint", "hand_link"),
            ("elbow_joint", "hand_link"),
            ("forearm_roll_joint", "thumb_tip"),
            ("wrist_flexion_joint", "index_tip"),
            ("index_prox_joint", "index_tip"),
            ("thumb_opposition_joint", "thumb_tip"),
        ] {
            let mut q = m.zero_pose();
            q[m.dof(&format!("right_{joint}")).unwrap()] = 0.7;
            q[m.dof(&format!("left_{joint}")).unwrap()] = 0.7;
            let poses = m.link_poses(&q);
            let r = poses[m.link(&format!("right_{link}")).unwrap()].translation;
            let l = poses[m.link(&format!("left_{link}")).unwrap()].translation;
            assert!(
                (r.x - l.x).abs() < 1e-9 && (r.y + l.y).abs() < 1e-9 && (r.z - l.z).abs() < 1e-9,
                "{joint}: right {r:?} is not the mirror of left {l:?}"
            );
        }
    }

    #[test]
    fn anatomical_directions() {
        let m = Model::signbot();
        let tip_after = |joint: &str, angle: f64, link: &str| {
            let mut q = m.zero_pose();
            q[m.dof(joint).unwrap()] = angle;
            m.link_poses(&q)[m.link(link).unwrap()].translation
        };
        let rest = m.link_poses(&m.zero_pose());
        let at = |link: &str| rest[m.link(link).unwrap()].translation;
        // Shoulder flexion raises the arm forward, abduction raises it sideways (outward).
        assert!(tip_after("right_shoulder_flexion_joint", 1.0, "right_hand_link").x > 0.3);
        assert!(tip_after("right_shoulder_abduction_joint", 1.0, "right_hand_link").y < -0.5);
        // Elbow flexion brings the hand forward; finger flexion curls toward the palm (+Y on
        // the right hand, which faces the thigh).
        assert!(tip_after("right_elbow_joint", 1.5, "right_hand_link").x > 0.2);
        let tip = tip_after("right_index_prox_joint", 1.2, "right_index_tip");
        assert!(tip.y > at("right_index_tip").y + 0.03);
        // Forearm pronation turns the hanging palm backward (REP-103: −X).
        let palm = tip_after("right_forearm_roll_joint", 1.0, "right_palm");
        assert!(palm.x < at("right_palm").x - 0.008, "{palm:?}");
        // Chest pitch bends forward, neck yaw turns the head left (+Y).
        assert!(tip_after("chest_pitch_joint", 0.5, "forehead").x > at("forehead").x + 0.1);
        assert!(tip_after("neck_yaw_joint", 0.8, "nose").y > 0.05);
        // Abduction spreads index and little finger apart.
        let spread = |d: f64| {
            let mut q = m.zero_pose();
            for f in ["index", "middle", "ring", "little"] {
                q[m.dof(&format!("right_{f}_abduction_joint")).unwrap()] = d;
            }
            let p = m.link_poses(&q);
            (p[m.link("right_index_tip").unwrap()].translation.vector
                - p[m.link("right_little_tip").unwrap()].translation.vector)
                .norm()
        };
        assert!(spread(0.3) > spread(0.0) + 0.02);
    }

    #[test]
    fn classes_come_from_names() {
        use JointClass::*;
        for (name, class) in [
            ("chest_yaw_joint", Chest),
            ("left_shoulder_abduction_joint", Shoulder),
            ("right_index_abduction_joint", FingerAbduction),
            ("right_thumb_opposition_joint", ThumbOpposition),
            ("left_little_dist_joint", Finger),
            ("right_wrist_deviation_joint", Wrist),
            ("left_forearm_roll_joint", Forearm),
        ] {
            assert_eq!(JointClass::from_joint_name(name), Some(class), "{name}");
        }
        assert_eq!(JointClass::from_joint_name("left_knee_joint"), None);
    }

    #[test]
    fn bad_urdfs_are_refused_with_the_offending_name() {
        let base = r#"<robot name="r"><link name="a"/><link name="b">
            <inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
            JOINT</robot>"#;
        let with = |joint: &str| Model::from_urdf_str(&base.replace("JOINT", joint), "test");
        let e = with(
            r#"<joint name="chest_yaw_joint" type="revolute"><parent link="a"/><child link="c"/>
            <limit lower="0" upper="1" effort="1" velocity="1"/></joint>"#,
        )
        .unwrap_err();
        assert!(
            matches!(e, ModelError::UnknownLink { ref link, .. } if link == "c"),
            "{e}"
        );
        let e = with(
            r#"<joint name="chest_yaw_joint" type="revolute"><parent link="a"/><child link="b"/>
            <limit lower="1" upper="0" effort="1" velocity="1"/></joint>"#,
        )
        .unwrap_err();
        assert!(e.to_string().contains("chest_yaw_joint"), "{e}");
        let e = with(
            r#"<joint name="j" type="prismatic"><parent link="a"/><child link="b"/>
            <limit lower="0" upper="1" effort="1" velocity="1"/></joint>"#,
        )
        .unwrap_err();
        assert!(matches!(e, ModelError::UnsupportedJoint { .. }), "{e}");
        let e = with(
            r#"<joint name="knee_joint" type="revolute"><parent link="a"/><child link="b"/>
            <limit lower="0" upper="1" effort="1" velocity="1"/></joint>"#,
        )
        .unwrap_err();
        assert!(
            matches!(e, ModelError::UnknownClass(ref j) if j == "knee_joint"),
            "{e}"
        );
        let e = Model::from_urdf_str("<robot", "broken.urdf").unwrap_err();
        assert!(e.to_string().contains("broken.urdf"), "{e}");
    }
}
