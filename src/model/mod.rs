//! The signer's body: links, joints and degrees of freedom read from a URDF, and the anatomy
//! its body description adds (which joint is which, actuator gains, places signs use).
//!
//! Every movable joint is a revolute joint (ROS tools cannot read spherical joints), so a
//! 3-DoF anatomical joint such as the shoulder is three revolutes meeting at one point. The
//! body description groups those back together ([`JointGroup`]) because the paper's reward
//! compares a 3-DoF joint by the angle between two orientations, not per axis. URDF reading
//! ([`urdf`]) knows nothing of anatomy; the description ([`body`]) knows nothing of XML.
//!
//! The canonical order of degrees of freedom is the order of the revolute joints in the URDF
//! file; clips, PD targets and policy actions all use it.

pub mod body;
pub mod ik;
mod kinematics;
pub mod places;
pub mod trig;
mod urdf;

pub use body::{BodyFile, Hand, Site, FINGERS};
pub use kinematics::{geodesic_angle, DecomposeError, GroupKinematics};

use nalgebra::{Isometry3, Matrix3, Unit, UnitQuaternion, Vector3};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// The URDF shipped in `urdf/signbot.urdf`, built into the binary so that it runs from any
/// directory.
pub const SIGNBOT_URDF: &str = include_str!("../../urdf/signbot.urdf");
/// signbot's body description, `urdf/signbot.body.yaml`, built in likewise.
pub const SIGNBOT_BODY: &str = include_str!("../../urdf/signbot.body.yaml");

/// A body built into the binary.
pub struct BuiltinBody {
    /// Its name for `--body`.
    pub name: &'static str,
    /// What it is.
    pub about: &'static str,
    /// The body description's path in the repository, and its text.
    pub description: (&'static str, &'static str),
    /// The URDF's path in the repository, and its text.
    pub urdf: (&'static str, &'static str),
}

/// The bodies `--body NAME` knows: signbot's own and the real robots of `urdf/robots`.
pub const BODIES: [BuiltinBody; 3] = [
    BuiltinBody {
        name: "signbot",
        about: "signbot's own upper body with two 27-DoF hands",
        description: ("urdf/signbot.body.yaml", SIGNBOT_BODY),
        urdf: ("urdf/signbot.urdf", SIGNBOT_URDF),
    },
    BuiltinBody {
        name: "gr1t2",
        about: "Fourier GR1T2 with Fourier 12-DoF hands",
        description: (
            "urdf/robots/gr1t2.body.yaml",
            include_str!("../../urdf/robots/gr1t2.body.yaml"),
        ),
        urdf: (
            "urdf/robots/gr1t2.urdf",
            include_str!("../../urdf/robots/gr1t2.urdf"),
        ),
    },
    BuiltinBody {
        name: "g1",
        about: "Unitree G1 (29 DoF) with Dex3-1 hands",
        description: (
            "urdf/robots/g1.body.yaml",
            include_str!("../../urdf/robots/g1.body.yaml"),
        ),
        urdf: (
            "urdf/robots/g1.urdf",
            include_str!("../../urdf/robots/g1.urdf"),
        ),
    },
];

/// Errors from reading a URDF and its body description into a [`Model`].
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// A file could not be read, the XML is not a valid URDF, or the description's YAML
    /// does not parse.
    #[error(transparent)]
    File(#[from] crate::file::FileError),
    /// `--body` names no built-in body and no description file.
    #[error("no body `{name}`: the built-in bodies are {known}, or give a body description file (NAME.body.yaml)")]
    UnknownBody {
        /// What was asked for.
        name: String,
        /// The built-in names.
        known: String,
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
    /// A structural problem of a URDF (one of the errors above), and the file it is in.
    #[error("{path}: {problem}")]
    InUrdf {
        /// The URDF.
        path: String,
        /// What is wrong.
        problem: Box<ModelError>,
    },
    /// The body description is wrong or does not fit the URDF.
    #[error("{origin}: {field}: {problem}")]
    Body {
        /// The description file.
        origin: String,
        /// The field, e.g. `classes.finger.joints[2]`.
        field: String,
        /// What is wrong.
        problem: String,
    },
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
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum JointClass {
    /// Hips, knees and ankles of a robot that stands while it signs (held, body region).
    Leg,
    /// Lumbar spine or waist.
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
    pub const ALL: [JointClass; 10] = [
        JointClass::Leg,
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

    /// The reward region of this class.
    pub fn region(self) -> Region {
        match self {
            JointClass::Leg
            | JointClass::Chest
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
            JointClass::Leg => "leg",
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

    /// Clamps a position into the joint limits narrowed by `margin` (rad) at each end (by a
    /// quarter of the range at most, so a narrow joint keeps half of it).
    pub fn clamp_inside(&self, q: f64, margin: f64) -> f64 {
        let m = margin.clamp(0.0, (self.upper - self.lower).max(0.0) / 4.0);
        q.clamp(self.lower + m, self.upper - m)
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

/// PD gains, torque limit and motor data of one actuator class.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pd {
    /// Position gain (N·m/rad).
    pub kp: f64,
    /// Velocity gain (N·m·s/rad).
    pub kd: f64,
    /// Largest torque the PD may apply (N·m).
    pub max_torque: f64,
    /// Reflected rotor inertia (kg·m²); 0 on signbot's body.
    pub armature: f64,
    /// Coulomb friction (N·m).
    pub coulomb_friction: f64,
    /// Viscous friction (N·m·s/rad).
    pub viscous_friction: f64,
    /// Whether published values back these numbers (else randomised wider in training).
    pub published: bool,
}

/// The articulated body: a URDF's kinematic tree and its body description's anatomy.
#[derive(Clone, Debug)]
pub struct Model {
    /// Body name (from the description).
    pub name: String,
    links: Vec<Link>,
    joints: Vec<Joint>,
    dofs: Vec<Dof>,
    groups: Vec<JointGroup>,
    link_index: HashMap<String, usize>,
    dof_index: HashMap<String, usize>,
    kinematics: Vec<GroupKinematics>,
    gains: BTreeMap<JointClass, Pd>,
    locations: BTreeMap<String, Site>,
    hands: BTreeMap<String, Hand>,
    servo: Option<body::ServoSpec>,
    urdf: String,
    digest: String,
}

/// The hash of a body: SHA-256 of the two files' own hashes, one per line.
fn body_digest(urdf: &str, description: &str) -> String {
    let both = format!(
        "{}\n{}\n",
        crate::file::sha256_hex(urdf.as_bytes()),
        crate::file::sha256_hex(description.as_bytes())
    );
    crate::file::sha256_hex(both.as_bytes())
}

impl Model {
    /// The built-in whole-body signer (`urdf/signbot.urdf` and `urdf/signbot.body.yaml`).
    pub fn signbot() -> Self {
        Self::from_parts(
            SIGNBOT_BODY,
            "urdf/signbot.body.yaml",
            SIGNBOT_URDF,
            "urdf/signbot.urdf",
        )
        .expect("the built-in body is checked by the tests")
    }

    /// The built-in signer, built once and shared (handshapes are written on its hand, and
    /// recorded clips on its body, so other bodies keep consulting it).
    pub fn signbot_shared() -> &'static Model {
        static SIGNBOT: std::sync::OnceLock<Model> = std::sync::OnceLock::new();
        SIGNBOT.get_or_init(Model::signbot)
    }

    /// A body by `--body`'s argument: the name of a built-in body ([`BODIES`]) or the path of
    /// a body description file.
    pub fn body(spec: &str) -> Result<Self, ModelError> {
        match BODIES.iter().find(|b| b.name == spec) {
            Some(b) => Self::from_parts(b.description.1, b.description.0, b.urdf.1, b.urdf.0),
            None if spec.ends_with(".yaml") || spec.contains('/') => Self::load(Path::new(spec)),
            None => Err(ModelError::UnknownBody {
                name: spec.to_owned(),
                known: BODIES.iter().map(|b| b.name).collect::<Vec<_>>().join(", "),
            }),
        }
    }

    /// Reads a body description and the URDF it names (relative to the description).
    pub fn load(body: &Path) -> Result<Self, ModelError> {
        let text = read(body)?;
        let origin = body.display().to_string();
        let file = BodyFile::from_yaml(&text, &origin)?;
        let urdf = body.parent().unwrap_or(Path::new(".")).join(&file.urdf);
        Self::from_body(
            &file,
            &text,
            &origin,
            &read(&urdf)?,
            &urdf.display().to_string(),
        )
    }

    /// Reads a URDF file and its body description beside it (`NAME.body.yaml` for
    /// `NAME.urdf`), which must name that URDF.
    pub fn from_urdf_file(path: &Path) -> Result<Self, ModelError> {
        let body = path.with_extension("body.yaml");
        if !body.is_file() {
            return Err(crate::file::FileError::io(
                &body,
                "read",
                std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "the URDF's body description (which joint is which) must sit beside it",
                ),
            )
            .into());
        }
        let origin = body.display().to_string();
        let text = read(&body)?;
        let file = BodyFile::from_yaml(&text, &origin)?;
        let named = body.parent().unwrap_or(Path::new(".")).join(&file.urdf);
        if named.file_name() != path.file_name() {
            return Err(ModelError::Body {
                origin,
                field: "urdf".into(),
                problem: format!(
                    "names `{}`, not the URDF given, {}",
                    file.urdf,
                    path.display()
                ),
            });
        }
        Self::from_body(
            &file,
            &text,
            &origin,
            &read(path)?,
            &path.display().to_string(),
        )
    }

    /// A model from description and URDF texts; the origins name them in errors.
    pub fn from_parts(
        body: &str,
        body_origin: &str,
        urdf: &str,
        urdf_origin: &str,
    ) -> Result<Self, ModelError> {
        let file = BodyFile::from_yaml(body, body_origin)?;
        Self::from_body(&file, body, body_origin, urdf, urdf_origin)
    }

    fn from_body(
        file: &BodyFile,
        body_text: &str,
        body_origin: &str,
        urdf: &str,
        urdf_origin: &str,
    ) -> Result<Self, ModelError> {
        let mut tree = urdf::read_tree(urdf, urdf_origin)?;
        body::apply_limits(file, &mut tree.dofs, body_origin)?;
        // The revolute above each revolute, through fixed joints (for group chains).
        let parent_dof: Vec<Option<usize>> = tree
            .dofs
            .iter()
            .map(|d| {
                let mut link = tree.joints[d.joint].parent;
                loop {
                    let j = tree.links[link].parent_joint?;
                    if let Some(p) = tree.joints[j].dof {
                        return Some(p);
                    }
                    link = tree.joints[j].parent;
                }
            })
            .collect();
        let view = body::TreeView {
            dof_names: tree.dofs.iter().map(|d| d.name.as_str()).collect(),
            dof_index: &tree.dof_index,
            link_index: &tree.link_index,
            efforts: tree.dofs.iter().map(|d| d.effort).collect(),
            parent_dof,
        };
        let anatomy = body::resolve(file, &view, body_origin)?;
        let mut dofs: Vec<Dof> = tree
            .dofs
            .iter()
            .zip(&anatomy.classes)
            .map(|(d, &class)| Dof {
                name: d.name.clone(),
                joint: d.joint,
                lower: d.lower,
                upper: d.upper,
                effort: d.effort,
                velocity: d.velocity,
                class,
                group: usize::MAX,
            })
            .collect();
        let mut groups = Vec::with_capacity(anatomy.groups.len());
        // Groups in the order of their first DoF, as the URDF lists joints.
        let mut order: Vec<&(String, Vec<usize>)> = anatomy.groups.iter().collect();
        order.sort_by_key(|(_, d)| d[0]);
        for (name, members) in order {
            for &d in members {
                dofs[d].group = groups.len();
            }
            // Any hand DoF puts the group in the hand region (the wrist joints are hand).
            let region = if members
                .iter()
                .any(|&d| dofs[d].class.region() == Region::Hand)
            {
                Region::Hand
            } else {
                Region::Body
            };
            groups.push(JointGroup {
                name: name.clone(),
                dofs: members.clone(),
                region,
            });
        }
        let kinematics = groups
            .iter()
            .map(|g| GroupKinematics::new(g, &dofs, &tree.joints))
            .collect();
        Ok(Model {
            name: file.name.clone(),
            links: tree.links,
            joints: tree.joints,
            dofs,
            groups,
            link_index: tree.link_index,
            dof_index: tree.dof_index,
            kinematics,
            gains: anatomy.gains,
            locations: anatomy.locations,
            hands: anatomy.hands,
            servo: anatomy.servo,
            urdf: urdf.to_owned(),
            digest: body_digest(urdf, body_text),
        })
    }

    /// SHA-256 (hex) over the URDF's and the body description's texts: what a policy
    /// trained on this body records, so that it is refused on any other.
    pub fn digest(&self) -> &str {
        &self.digest
    }

    /// The PD gains of a DoF's class.
    pub fn pd(&self, dof: usize) -> Pd {
        self.gains[&self.dofs[dof].class]
    }

    /// The robot's own joint servo, for a robot's body: signbot's engine then runs it as
    /// the robot does. `None` for signbot's body (its implicit PD).
    pub fn servo(&self) -> Option<&body::ServoSpec> {
        self.servo.as_ref()
    }

    /// The PD gains of every class the body has.
    pub fn gains(&self) -> &BTreeMap<JointClass, Pd> {
        &self.gains
    }

    /// A named place on the body (`forehead`, `chest`, `neutral`, `right_shoulder`, ...).
    pub fn location(&self, name: &str) -> Option<&Site> {
        self.locations.get(name)
    }

    /// The names of the body's places.
    pub fn location_names(&self) -> Vec<&str> {
        self.locations.keys().map(String::as_str).collect()
    }

    /// The arm and hand of a side (`right`, `left`).
    pub fn hand(&self, side: &str) -> Option<&Hand> {
        self.hands.get(side)
    }

    /// World position of a site for the link poses `poses`.
    pub fn site_position(&self, site: &Site, poses: &[Isometry3<f64>]) -> Vector3<f64> {
        (poses[site.link] * nalgebra::Point3::from(site.offset)).coords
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
        self.poses_through(q, self.joints.iter())
    }

    /// The joints (indices into [`Self::joints`], in that order) that place `links`: each
    /// link's chain up to the root. [`Self::link_poses_along`] then poses just those links.
    pub fn chains_to(&self, links: &[usize]) -> Vec<usize> {
        let mut needed = vec![false; self.joints.len()];
        for &l in links {
            let mut link = l;
            while let Some(j) = self.links[link].parent_joint {
                if needed[j] {
                    break;
                }
                needed[j] = true;
                link = self.joints[j].parent;
            }
        }
        (0..self.joints.len()).filter(|&j| needed[j]).collect()
    }

    /// Like [`Self::link_poses`], computing only the links that `joints` (from
    /// [`Self::chains_to`]) place; every other pose is left at identity.
    pub fn link_poses_along(&self, q: &[f64], joints: &[usize]) -> Vec<Isometry3<f64>> {
        let mut poses = Vec::new();
        self.link_poses_along_into(q, joints, &mut poses);
        poses
    }

    /// [`Self::link_poses_along`] into `out`, reused across calls: only the links `joints`
    /// place are written (and the root, at identity); the others keep whatever they held.
    pub fn link_poses_along_into(
        &self,
        q: &[f64],
        joints: &[usize],
        out: &mut Vec<Isometry3<f64>>,
    ) {
        assert_eq!(q.len(), self.dofs.len(), "one position per DoF");
        out.resize(self.links.len(), Isometry3::identity());
        out[self.root()] = Isometry3::identity();
        for j in joints.iter().map(|&j| &self.joints[j]) {
            out[j.child] = out[j.parent] * self.joint_transform(j, q);
        }
    }

    /// A joint's parent-to-child transform at positions `q`.
    fn joint_transform(&self, j: &Joint, q: &[f64]) -> Isometry3<f64> {
        let mut local = j.origin;
        if let Some(d) = j.dof {
            local *= trig::turn(&j.axis, q[d]);
        }
        local
    }

    /// Link poses placed by `joints` (parents first), the rest at identity.
    fn poses_through<'a>(
        &self,
        q: &[f64],
        joints: impl Iterator<Item = &'a Joint>,
    ) -> Vec<Isometry3<f64>> {
        assert_eq!(q.len(), self.dofs.len(), "one position per DoF");
        let mut poses = vec![Isometry3::identity(); self.links.len()];
        for j in joints {
            poses[j.child] = poses[j.parent] * self.joint_transform(j, q);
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

fn read(path: &Path) -> Result<String, ModelError> {
    Ok(crate::file::read_text(path)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_model_has_the_expected_structure() {
        let m = std::sync::Arc::new(Model::signbot());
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
        let m = std::sync::Arc::new(Model::signbot());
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
        let m = std::sync::Arc::new(Model::signbot());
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
        let m = std::sync::Arc::new(Model::signbot());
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
    fn classes_groups_and_places_come_from_the_body_description() {
        use JointClass::*;
        let m = std::sync::Arc::new(Model::signbot());
        for (name, class) in [
            ("chest_yaw_joint", Chest),
            ("left_shoulder_abduction_joint", Shoulder),
            ("right_index_abduction_joint", FingerAbduction),
            ("right_thumb_opposition_joint", ThumbOpposition),
            ("left_little_dist_joint", Finger),
            ("right_wrist_deviation_joint", Wrist),
            ("left_forearm_roll_joint", Forearm),
        ] {
            assert_eq!(m.dofs()[m.dof(name).unwrap()].class, class, "{name}");
        }
        assert_eq!(m.pd(m.dof("right_elbow_joint").unwrap()).kp, 300.0);
        let neutral = m.location("neutral").unwrap();
        assert_eq!(m.links()[neutral.link].name, "neutral_space");
        assert!(m.location("left_shoulder").is_some());
        let right = m.hand("right").unwrap();
        assert_eq!(right.arm.len(), 7);
        assert_eq!(
            m.links()[right.sites["thumb_tip"].link].name,
            "right_thumb_tip"
        );
    }

    /// A two-link URDF with the joint `JOINT`, and a description classing `CLASSED`.
    fn tiny(joint: &str, classed: &str) -> Result<Model, ModelError> {
        let urdf = r#"<robot name="r"><link name="a"/><link name="b">
            <inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
            JOINT</robot>"#
            .replace("JOINT", joint);
        let body = format!(
            "format: signbot-body\nversion: 1\nname: r\nurdf: r.urdf\nclasses:\n  elbow: {{kp: 1, kd: 0.1, max_torque: 1, joints: [{classed}]}}\n"
        );
        Model::from_parts(&body, "r.body.yaml", &urdf, "r.urdf")
    }

    #[test]
    fn bad_urdfs_and_descriptions_are_refused_with_the_offending_name() {
        let joint = |name: &str, kind: &str, child: &str, limits: &str| {
            format!(
                r#"<joint name="{name}" type="{kind}"><parent link="a"/><child link="{child}"/>
                <limit {limits} effort="1" velocity="1"/></joint>"#
            )
        };
        let ok = r#"lower="0" upper="1""#;
        let e = tiny(&joint("j", "revolute", "c", ok), "j").unwrap_err();
        let inner = |e: ModelError| match e {
            ModelError::InUrdf { path, problem } => {
                assert_eq!(path, "r.urdf");
                *problem
            }
            other => other,
        };
        assert!(
            matches!(inner(e), ModelError::UnknownLink { ref link, .. } if link == "c"),
            "the URDF is named"
        );
        let e = tiny(&joint("j", "revolute", "b", r#"lower="1" upper="0""#), "j").unwrap_err();
        assert!(e.to_string().contains("`j`"), "{e}");
        let e = tiny(&joint("j", "prismatic", "b", ok), "j").unwrap_err();
        assert!(
            matches!(inner(e), ModelError::UnsupportedJoint { .. }),
            "a prismatic joint"
        );
        assert!(tiny(&joint("j", "revolute", "b", ok), "j").is_ok());
        // A joint in no class, a pattern for a joint the URDF lacks, torque above the effort.
        let e = tiny(&joint("knee_joint", "revolute", "b", ok), "elbow_joint").unwrap_err();
        assert!(
            e.to_string()
                .contains("r.body.yaml: classes.elbow.joints[0]")
                && e.to_string()
                    .contains("`elbow_joint` matches no revolute joint"),
            "{e}"
        );
        let e = tiny(&joint("knee_joint", "revolute", "b", ok), "\"*_joint\", x").unwrap_err();
        assert!(e.to_string().contains("classes.elbow.joints[1]"), "{e}");
        let e = Model::from_parts(
            &SIGNBOT_BODY.replace("max_torque: 60.0", "max_torque: 600.0"),
            "b.yaml",
            SIGNBOT_URDF,
            "u",
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("classes.elbow.max_torque") && e.to_string().contains("effort"),
            "{e}"
        );
        let e = Model::from_parts(
            &SIGNBOT_BODY.replace("chin: {link: chin}", "chin: {link: jaw}"),
            "b.yaml",
            SIGNBOT_URDF,
            "u",
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("b.yaml: locations.chin.link: `jaw`"),
            "{e}"
        );
        let e = Model::from_parts(
            &SIGNBOT_BODY.replace(
                "chest: [chest_yaw_joint, chest_pitch_joint, chest_roll_joint]",
                "chest: [chest_yaw_joint, chest_roll_joint]",
            ),
            "b.yaml",
            SIGNBOT_URDF,
            "u",
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("groups.chest[1]") && e.to_string().contains("chain"),
            "{e}"
        );
        let e = Model::from_parts(
            &SIGNBOT_BODY.replace("version: 1", "version: 9"),
            "b.yaml",
            SIGNBOT_URDF,
            "u",
        )
        .unwrap_err();
        assert!(e.to_string().contains("b.yaml: version"), "{e}");
        let e = Model::from_parts(SIGNBOT_BODY, "b.yaml", "<robot", "broken.urdf").unwrap_err();
        assert!(e.to_string().contains("broken.urdf"), "{e}");
    }
}
