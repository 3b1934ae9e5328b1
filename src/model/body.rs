//! The body description: the YAML beside a URDF that says which joint is which. A URDF gives
//! links, joints and limits; this file gives the anatomy signbot needs on top of it:
//!
//! - **classes**: each revolute joint's actuator class (chest, neck, shoulder, elbow, forearm,
//!   wrist, finger, finger_abduction, thumb_opposition), by name patterns (`*` matches any run
//!   of characters), with the class's PD gains and torque limit;
//! - **groups**: revolutes that together make one anatomical joint (a shoulder is three), so
//!   the reward compares them as one rotation; every other joint is a group of its own;
//! - **locations**: the body places signs touch or move near (forehead, chin, chest, neutral
//!   space, shoulders), each a link and an offset in that link's frame;
//! - **hands**: per side, the arm's joints from shoulder to wrist (for inverse kinematics),
//!   the hand's points (wrist, palm, fingertips), which way the hand points in its wrist
//!   link's frame, and the hand map: each finger's joints and the joints a linkage couples to
//!   another. A finger the hand lacks is simply not in the map.
//!
//! `{side}` in a name stands for each entry of `sides` in turn, so a two-armed body writes
//! its arms once. Every name is checked against the URDF: a joint or link it lacks, a joint
//! in no class or in two, a pattern that matches nothing, a group whose joints do not form a
//! chain are errors naming the file and the field.

use super::{JointClass, ModelError, Pd};
use serde::Deserialize;
use std::collections::BTreeMap;

/// `format` of every body description.
pub const FORMAT: &str = "signbot-body";
/// The version this build reads.
pub const VERSION: u32 = 1;

/// A body description file, as written.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BodyFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The body's name (`signbot`, a robot's model name).
    pub name: String,
    /// The URDF, relative to this file.
    pub urdf: String,
    /// What `{side}` stands for.
    #[serde(default)]
    pub sides: Vec<String>,
    /// Actuator classes: gains and the joints of each.
    pub classes: BTreeMap<JointClass, ClassSpec>,
    /// Anatomical joints made of several revolutes, by name.
    #[serde(default)]
    pub groups: BTreeMap<String, Vec<String>>,
    /// Places on the body, by name.
    #[serde(default)]
    pub locations: BTreeMap<String, SiteSpec>,
    /// Arms and hands, by side.
    #[serde(default)]
    pub hands: BTreeMap<String, HandSpec>,
    /// Effort and velocity limits for joints whose URDF states none (zero), by joint name
    /// or pattern; a stated limit is never raised.
    #[serde(default)]
    pub limits: BTreeMap<String, LimitSpec>,
    /// The robot's own joint servo, when the body is a robot's: signbot then simulates the
    /// servo as the robot runs it (its PD at its own rate, position commands only, latencies)
    /// instead of its own implicit PD. Absent for signbot's body.
    #[serde(default)]
    pub servo: Option<ServoSpec>,
}

/// How a robot runs its joint servos (see [`BodyFile::servo`]).
#[derive(Clone, Debug, Deserialize, PartialEq, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ServoSpec {
    /// Rate of the robot's PD loop (Hz); signbot runs that many servo updates per second
    /// inside each physics step (rounded to a whole number per step).
    pub rate_hz: f64,
    /// Whether the command carries a velocity the servo tracks; false for ros2_control's
    /// forward position controller, whose servo damps toward zero velocity.
    #[serde(default)]
    pub velocity_feedforward: bool,
    /// From a command's arrival to the servo acting on it (s).
    #[serde(default)]
    pub command_latency_s: f64,
    /// From a measurement to the joint state that reports it (s).
    #[serde(default)]
    pub state_latency_s: f64,
    /// Joint states per second (Hz).
    pub state_rate_hz: f64,
    /// Where the values come from: the vendor's published gains, motor data, public work.
    pub source: String,
}

/// Limits a URDF leaves at zero.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LimitSpec {
    /// Torque limit (N·m).
    pub effort: f64,
    /// Velocity limit (rad/s).
    pub velocity: f64,
}

/// One actuator class.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ClassSpec {
    /// Position gain (N·m/rad).
    pub kp: f64,
    /// Velocity gain (N·m·s/rad).
    pub kd: f64,
    /// Largest torque the PD may apply (N·m); at most the URDF's effort limit.
    pub max_torque: f64,
    /// Rotor inertia reflected through the gearbox (kg·m²), added to the joint's own.
    #[serde(default)]
    pub armature: f64,
    /// Coulomb friction (N·m), against the direction of motion.
    #[serde(default)]
    pub coulomb_friction: f64,
    /// Viscous friction (N·m·s/rad).
    #[serde(default)]
    pub viscous_friction: f64,
    /// False when no published value backs this class's gains or motor data: domain
    /// randomisation then varies them over a wider range (`train.env.randomise`).
    #[serde(default = "yes")]
    pub published: bool,
    /// Joint names or patterns (`*` matches any run of characters).
    pub joints: Vec<String>,
}

fn yes() -> bool {
    true
}

/// A point fixed to a link.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SiteSpec {
    /// The link.
    pub link: String,
    /// Offset in the link's frame (m).
    #[serde(default)]
    pub offset: [f64; 3],
}

/// One arm and hand.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HandSpec {
    /// The arm's joints, shoulder first, wrist last.
    pub arm: Vec<String>,
    /// The hand's points: `wrist`, `palm`, `thumb_tip`, `index_tip`, ...
    pub sites: BTreeMap<String, SiteSpec>,
    /// Which way the hand points in the wrist site's link frame; signbot's hand (fingers
    /// along −z, thumb toward +x) when left out.
    #[serde(default)]
    pub axes: Option<AxesSpec>,
    /// The hand map: each finger's joints, base first, by finger (`thumb`, `index`,
    /// `middle`, `ring`, `little`). Every finger named needs its `FINGER_tip` site.
    #[serde(default)]
    pub fingers: BTreeMap<String, Vec<String>>,
    /// Joints that a linkage drives from another joint of the hand: follower → leader.
    #[serde(default)]
    pub couplings: BTreeMap<String, CouplingSpec>,
}

/// The hand's direction in its wrist link's frame (unit vectors, at right angles).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AxesSpec {
    /// The way the straight fingers point.
    pub fingers: [f64; 3],
    /// The way from the little finger's side of the hand to the thumb's.
    pub thumb: [f64; 3],
}

/// A joint driven by another: `follower = ratio × leader`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CouplingSpec {
    /// The driving joint.
    pub joint: String,
    /// Follower angle per leader angle.
    pub ratio: f64,
}

/// A point fixed to a link of the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Site {
    /// Link index.
    pub link: usize,
    /// Offset in the link's frame (m).
    pub offset: nalgebra::Vector3<f64>,
}

/// The fingers of a hand, in the order handshapes give them.
pub const FINGERS: [&str; 5] = ["thumb", "index", "middle", "ring", "little"];

/// One arm and hand of the model.
#[derive(Clone, Debug, PartialEq)]
pub struct Hand {
    /// DoF indices of the arm, shoulder first.
    pub arm: Vec<usize>,
    /// The hand's points by name.
    pub sites: BTreeMap<String, Site>,
    /// The hand frame (x toward the thumb, y out of the palm of a right hand and into the
    /// palm of a left one, z against the fingers) as a rotation in the wrist link's frame.
    pub frame: nalgebra::UnitQuaternion<f64>,
    /// DoF indices of each finger the hand has, base first, in [`FINGERS`] order.
    pub fingers: Vec<(&'static str, Vec<usize>)>,
    /// Coupled joints: (follower, leader, ratio).
    pub couplings: Vec<(usize, usize, f64)>,
}

impl Hand {
    /// The DoFs of `finger`, if the hand has it.
    pub fn finger(&self, finger: &str) -> Option<&[usize]> {
        self.fingers
            .iter()
            .find(|(f, _)| *f == finger)
            .map(|(_, d)| d.as_slice())
    }
}

/// What the description gives the model, resolved against its URDF.
pub(super) struct Anatomy {
    /// Class of each DoF.
    pub classes: Vec<JointClass>,
    /// Gains per class present.
    pub gains: BTreeMap<JointClass, Pd>,
    /// Groups as DoF lists (named), multi-joint ones first as written.
    pub groups: Vec<(String, Vec<usize>)>,
    pub locations: BTreeMap<String, Site>,
    pub hands: BTreeMap<String, Hand>,
    pub servo: Option<ServoSpec>,
}

impl BodyFile {
    /// Parses description YAML; `origin` names it in errors.
    pub fn from_yaml(text: &str, origin: &str) -> Result<Self, ModelError> {
        let body: BodyFile = crate::file::parse_yaml(text, origin)?;
        let bad = |field: &str, problem: String| ModelError::Body {
            origin: origin.to_owned(),
            field: field.to_owned(),
            problem,
        };
        if body.format != FORMAT {
            return Err(bad(
                "format",
                format!("expected `{FORMAT}`, found `{}`", body.format),
            ));
        }
        if body.version != VERSION {
            return Err(bad(
                "version",
                format!("this build reads version {VERSION}, found {}", body.version),
            ));
        }
        Ok(body)
    }
}

/// Replaces `{side}` by `side` and `{S}` by its capitalised initial (robots that name their
/// hands `R_...` and `L_...`).
fn with_side(s: &str, side: &str) -> String {
    let initial: String = side.chars().take(1).flat_map(char::to_uppercase).collect();
    s.replace("{side}", side).replace("{S}", &initial)
}

/// Expands a name for every side if it holds `{side}`: (expanded, side it was made for).
fn expand<'a>(name: &str, sides: &'a [String]) -> Vec<(String, Option<&'a str>)> {
    if name.contains("{side}") || name.contains("{S}") {
        sides
            .iter()
            .map(|s| (with_side(name, s), Some(s.as_str())))
            .collect()
    } else {
        vec![(name.to_owned(), None)]
    }
}

/// `*`-pattern matching (any run of characters, possibly empty).
pub fn matches(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == name;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if name.len() < first.len() + last.len() || !name.starts_with(first) || !name.ends_with(last) {
        return false;
    }
    let mut rest = &name[first.len()..name.len() - last.len()];
    for part in &parts[1..parts.len() - 1] {
        match rest.find(part) {
            Some(i) => rest = &rest[i + part.len()..],
            None => return false,
        }
    }
    true
}

/// What [`resolve`] needs of the URDF.
pub(super) struct TreeView<'a> {
    pub dof_names: Vec<&'a str>,
    pub dof_index: &'a std::collections::HashMap<String, usize>,
    pub link_index: &'a std::collections::HashMap<String, usize>,
    pub efforts: Vec<f64>,
    /// For each DoF, the DoF of the nearest revolute above it (through fixed joints), if any.
    pub parent_dof: Vec<Option<usize>>,
}

/// Fills the effort and velocity limits the URDF leaves at zero from the description's
/// `limits`, then requires every joint to have both.
pub(super) fn apply_limits(
    body: &BodyFile,
    dofs: &mut [super::urdf::TreeDof],
    origin: &str,
) -> Result<(), ModelError> {
    let bad = |field: String, problem: String| ModelError::Body {
        origin: origin.to_owned(),
        field,
        problem,
    };
    for (pattern, spec) in &body.limits {
        let field = format!("limits.{pattern}");
        for (f, v) in [("effort", spec.effort), ("velocity", spec.velocity)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(
                    format!("{field}.{f}"),
                    format!("must be a positive number, got {v}"),
                ));
            }
        }
        let mut hit = false;
        for (p, _) in expand(pattern, &body.sides) {
            for d in dofs.iter_mut().filter(|d| matches(&p, &d.name)) {
                hit = true;
                if d.effort == 0.0 {
                    d.effort = spec.effort;
                }
                if d.velocity == 0.0 {
                    d.velocity = spec.velocity;
                }
            }
        }
        if !hit {
            return Err(bad(
                field,
                format!("`{pattern}` matches no revolute joint of the URDF"),
            ));
        }
    }
    match dofs.iter().find(|d| d.effort == 0.0 || d.velocity == 0.0) {
        Some(d) => Err(bad(
            "limits".into(),
            format!(
                "the URDF gives joint `{}` effort {} and velocity {}: state its limits here",
                d.name, d.effort, d.velocity
            ),
        )),
        None => Ok(()),
    }
}

/// Resolves the description against the URDF's names; errors name `origin` and the field.
pub(super) fn resolve(
    body: &BodyFile,
    tree: &TreeView,
    origin: &str,
) -> Result<Anatomy, ModelError> {
    let r = Resolver { body, tree, origin };
    let (classes, gains) = r.classes()?;
    Ok(Anatomy {
        classes,
        gains,
        groups: r.groups()?,
        locations: r.locations()?,
        hands: r.hands()?,
        servo: r.servo()?,
    })
}

/// The description being resolved against one URDF.
struct Resolver<'a> {
    body: &'a BodyFile,
    tree: &'a TreeView<'a>,
    origin: &'a str,
}

impl Resolver<'_> {
    fn bad(&self, field: String, problem: String) -> ModelError {
        ModelError::Body {
            origin: self.origin.to_owned(),
            field,
            problem,
        }
    }

    /// The robot's servo, checked: positive rates, latencies of at least zero, a source.
    fn servo(&self) -> Result<Option<ServoSpec>, ModelError> {
        let Some(s) = &self.body.servo else {
            return Ok(None);
        };
        for (f, v) in [("rate_hz", s.rate_hz), ("state_rate_hz", s.state_rate_hz)] {
            if !(v.is_finite() && v > 0.0) {
                let problem = format!("must be a positive number, got {v}");
                return Err(self.bad(format!("servo.{f}"), problem));
            }
        }
        for (f, v) in [
            ("command_latency_s", s.command_latency_s),
            ("state_latency_s", s.state_latency_s),
        ] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                let problem = format!("must be between 0 and 1 s, got {v}");
                return Err(self.bad(format!("servo.{f}"), problem));
            }
        }
        if s.source.trim().is_empty() {
            let problem = "must say where the values come from".to_owned();
            return Err(self.bad("servo.source".into(), problem));
        }
        Ok(Some(s.clone()))
    }

    /// Every joint's class (each in exactly one) and each class's gains.
    fn classes(&self) -> Result<(Vec<JointClass>, BTreeMap<JointClass, Pd>), ModelError> {
        let tree = self.tree;
        let mut classes: Vec<Option<JointClass>> = vec![None; tree.dof_names.len()];
        let mut gains = BTreeMap::new();
        for (class, spec) in &self.body.classes {
            let pd = self.gains(*class, spec)?;
            gains.insert(*class, pd);
            for (i, pattern) in spec.joints.iter().enumerate() {
                let field = format!("classes.{}.joints[{i}]", class.key());
                let mut hit = false;
                for (p, _) in expand(pattern, &self.body.sides) {
                    for (d, name) in tree.dof_names.iter().enumerate() {
                        if matches(&p, name) {
                            hit = true;
                            self.assign(&mut classes[d], *class, pd, d, &field, pattern)?;
                        }
                    }
                }
                if !hit {
                    let problem = format!("`{pattern}` matches no revolute joint of the URDF");
                    return Err(self.bad(field, problem));
                }
            }
        }
        let classes = classes
            .into_iter()
            .enumerate()
            .map(|(d, c)| {
                c.ok_or_else(|| {
                    let problem = format!("joint `{}` is in no class", tree.dof_names[d]);
                    self.bad("classes".into(), problem)
                })
            })
            .collect::<Result<_, _>>()?;
        Ok((classes, gains))
    }

    /// A class's gains, checked.
    fn gains(&self, class: JointClass, spec: &ClassSpec) -> Result<Pd, ModelError> {
        let field = |f: &str| format!("classes.{}.{f}", class.key());
        let pd = Pd {
            kp: spec.kp,
            kd: spec.kd,
            max_torque: spec.max_torque,
            armature: spec.armature,
            coulomb_friction: spec.coulomb_friction,
            viscous_friction: spec.viscous_friction,
            published: spec.published,
        };
        for (f, v) in [("kp", pd.kp), ("max_torque", pd.max_torque)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(self.bad(field(f), format!("must be a positive number, got {v}")));
            }
        }
        for (f, v) in [
            ("kd", pd.kd),
            ("armature", pd.armature),
            ("coulomb_friction", pd.coulomb_friction),
            ("viscous_friction", pd.viscous_friction),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(self.bad(field(f), format!("must be >= 0, got {v}")));
            }
        }
        Ok(pd)
    }

    /// Puts joint `d` in `class`, refusing a second class or a torque above the URDF's.
    fn assign(
        &self,
        slot: &mut Option<JointClass>,
        class: JointClass,
        pd: Pd,
        d: usize,
        field: &str,
        pattern: &str,
    ) -> Result<(), ModelError> {
        let name = self.tree.dof_names[d];
        match *slot {
            Some(other) if other != class => {
                return Err(self.bad(
                    field.to_owned(),
                    format!(
                        "`{pattern}` puts `{name}` in class {}, but it is in class {} already",
                        class.key(),
                        other.key()
                    ),
                ))
            }
            _ => *slot = Some(class),
        }
        let effort = self.tree.efforts[d];
        if pd.max_torque > effort + 1e-9 {
            return Err(self.bad(
                format!("classes.{}.max_torque", class.key()),
                format!(
                    "{} N·m exceeds the URDF effort limit of `{name}` ({effort} N·m)",
                    pd.max_torque
                ),
            ));
        }
        Ok(())
    }

    fn dof(&self, field: String, name: &str) -> Result<usize, ModelError> {
        self.tree.dof_index.get(name).copied().ok_or_else(|| {
            self.bad(
                field,
                format!("`{name}` is not a revolute joint of the URDF"),
            )
        })
    }

    /// Groups: existing joints, each in one group, forming a chain; a joint in no group is
    /// a group of its own.
    fn groups(&self) -> Result<Vec<(String, Vec<usize>)>, ModelError> {
        let tree = self.tree;
        let mut grouped = vec![false; tree.dof_names.len()];
        let mut groups = Vec::new();
        for (name, joints) in &self.body.groups {
            for (gname, side) in expand(name, &self.body.sides) {
                let field = format!("groups.{name}");
                let mut dofs = Vec::with_capacity(joints.len());
                for (i, j) in joints.iter().enumerate() {
                    let j = side.map(|s| with_side(j, s)).unwrap_or_else(|| j.clone());
                    let d = self.dof(format!("{field}[{i}]"), &j)?;
                    if std::mem::replace(&mut grouped[d], true) {
                        return Err(
                            self.bad(format!("{field}[{i}]"), format!("`{j}` is in two groups"))
                        );
                    }
                    if let Some(&prev) = dofs.last() {
                        if tree.parent_dof[d] != Some(prev) {
                            return Err(self.bad(
                                format!("{field}[{i}]"),
                                format!(
                                    "`{j}` does not come right after `{}` in the URDF: a group is a chain of joints",
                                    tree.dof_names[prev]
                                ),
                            ));
                        }
                    }
                    dofs.push(d);
                }
                if dofs.is_empty() {
                    return Err(self.bad(field, "a group needs at least one joint".into()));
                }
                groups.push((gname, dofs));
            }
        }
        for (d, &in_group) in grouped.iter().enumerate() {
            if !in_group {
                let name = tree.dof_names[d];
                groups.push((
                    name.strip_suffix("_joint").unwrap_or(name).to_owned(),
                    vec![d],
                ));
            }
        }
        Ok(groups)
    }

    fn site(&self, field: String, spec: &SiteSpec, side: Option<&str>) -> Result<Site, ModelError> {
        let link = side
            .map(|s| with_side(&spec.link, s))
            .unwrap_or_else(|| spec.link.clone());
        let l = self.tree.link_index.get(&link).copied().ok_or_else(|| {
            self.bad(
                format!("{field}.link"),
                format!("`{link}` is not a link of the URDF"),
            )
        })?;
        if !spec.offset.iter().all(|v| v.is_finite()) {
            return Err(self.bad(format!("{field}.offset"), "must be finite".into()));
        }
        Ok(Site {
            link: l,
            offset: nalgebra::Vector3::from(spec.offset),
        })
    }

    fn locations(&self) -> Result<BTreeMap<String, Site>, ModelError> {
        let mut locations = BTreeMap::new();
        for (name, spec) in &self.body.locations {
            for (lname, side) in expand(name, &self.body.sides) {
                locations.insert(lname, self.site(format!("locations.{name}"), spec, side)?);
            }
        }
        Ok(locations)
    }

    /// The hand frame in the wrist link's frame, from the stated axes.
    fn frame(
        &self,
        field: &str,
        axes: Option<&AxesSpec>,
    ) -> Result<nalgebra::UnitQuaternion<f64>, ModelError> {
        use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
        let Some(axes) = axes else {
            return Ok(UnitQuaternion::identity());
        };
        let unit = |name: &str, v: [f64; 3]| {
            let v = Vector3::from(v);
            if v.iter().all(|x| x.is_finite()) && (v.norm() - 1.0).abs() < 1e-6 {
                Ok(v)
            } else {
                Err(self.bad(
                    format!("{field}.axes.{name}"),
                    format!("must be a unit vector, got {v:?} (length {:.4})", v.norm()),
                ))
            }
        };
        let fingers = unit("fingers", axes.fingers)?;
        let thumb = unit("thumb", axes.thumb)?;
        if fingers.dot(&thumb).abs() > 1e-6 {
            return Err(self.bad(
                format!("{field}.axes.thumb"),
                "must be at right angles to `fingers`".into(),
            ));
        }
        let z = -fingers;
        let x = thumb;
        let y = z.cross(&x);
        let m = Matrix3::from_columns(&[x, y, z]);
        Ok(UnitQuaternion::from_rotation_matrix(
            &Rotation3::from_matrix_unchecked(m),
        ))
    }

    /// The hand map: known fingers, existing joints in no other finger nor the arm, and a
    /// tip site for each.
    fn fingers(
        &self,
        field: &str,
        spec: &HandSpec,
        side: Option<&str>,
        arm: &[usize],
        sites: &BTreeMap<String, Site>,
    ) -> Result<Vec<(&'static str, Vec<usize>)>, ModelError> {
        let mut used: Vec<usize> = arm.to_vec();
        let mut out = Vec::new();
        for (finger, joints) in &spec.fingers {
            let f = format!("{field}.fingers.{finger}");
            let Some(name) = FINGERS.iter().find(|n| *n == finger) else {
                return Err(self.bad(
                    f,
                    format!("unknown finger `{finger}`; use {}", FINGERS.join(", ")),
                ));
            };
            if !sites.contains_key(&format!("{finger}_tip")) {
                return Err(self.bad(
                    f,
                    format!("the hand has no `{finger}_tip` site for this finger"),
                ));
            }
            let mut dofs = Vec::with_capacity(joints.len());
            for (i, j) in joints.iter().enumerate() {
                let j = side.map(|s| with_side(j, s)).unwrap_or_else(|| j.clone());
                let d = self.dof(format!("{f}[{i}]"), &j)?;
                if used.contains(&d) {
                    return Err(self.bad(
                        format!("{f}[{i}]"),
                        format!("`{j}` is in the arm or another finger already"),
                    ));
                }
                used.push(d);
                dofs.push(d);
            }
            if dofs.is_empty() {
                return Err(self.bad(f, "a finger needs at least one joint".into()));
            }
            out.push((*name, dofs));
        }
        out.sort_by_key(|(n, _)| FINGERS.iter().position(|f| f == n));
        Ok(out)
    }

    /// Couplings between joints of the hand map.
    fn couplings(
        &self,
        field: &str,
        spec: &HandSpec,
        side: Option<&str>,
        fingers: &[(&'static str, Vec<usize>)],
    ) -> Result<Vec<(usize, usize, f64)>, ModelError> {
        let in_hand = |d: usize| fingers.iter().any(|(_, ds)| ds.contains(&d));
        let mut out: Vec<(usize, usize, f64)> = Vec::new();
        for (follower, c) in &spec.couplings {
            let f = format!("{field}.couplings.{follower}");
            let name = |j: &str| {
                side.map(|s| with_side(j, s))
                    .unwrap_or_else(|| j.to_owned())
            };
            let fd = self.dof(f.clone(), &name(follower))?;
            let ld = self.dof(format!("{f}.joint"), &name(&c.joint))?;
            for (d, what) in [(fd, f.clone()), (ld, format!("{f}.joint"))] {
                if !in_hand(d) {
                    return Err(self.bad(
                        what,
                        format!(
                            "`{}` is in no finger of the hand map",
                            self.tree.dof_names[d]
                        ),
                    ));
                }
            }
            if fd == ld || out.iter().any(|&(other, _, _)| other == ld) {
                return Err(self.bad(
                    format!("{f}.joint"),
                    "a joint may follow only a joint that follows none".into(),
                ));
            }
            if !(c.ratio.is_finite() && c.ratio != 0.0) {
                return Err(self.bad(
                    format!("{f}.ratio"),
                    format!("must be a non-zero number, got {}", c.ratio),
                ));
            }
            out.push((fd, ld, c.ratio));
        }
        if let Some(&(_, l, _)) = out.iter().find(|&&(_, l, _)| out.iter().any(|o| o.0 == l)) {
            return Err(self.bad(
                format!("{field}.couplings"),
                format!("`{}` both follows and leads", self.tree.dof_names[l]),
            ));
        }
        Ok(out)
    }

    fn hands(&self) -> Result<BTreeMap<String, Hand>, ModelError> {
        let mut hands = BTreeMap::new();
        for (name, spec) in &self.body.hands {
            for (hname, side) in expand(name, &self.body.sides) {
                let field = format!("hands.{name}");
                let mut arm = Vec::with_capacity(spec.arm.len());
                for (i, j) in spec.arm.iter().enumerate() {
                    let j = side.map(|s| with_side(j, s)).unwrap_or_else(|| j.clone());
                    arm.push(self.dof(format!("{field}.arm[{i}]"), &j)?);
                }
                let mut sites = BTreeMap::new();
                for (sname, s) in &spec.sites {
                    let site = self.site(format!("{field}.sites.{sname}"), s, side)?;
                    sites.insert(sname.clone(), site);
                }
                let frame = self.frame(&field, spec.axes.as_ref())?;
                let fingers = self.fingers(&field, spec, side, &arm, &sites)?;
                let couplings = self.couplings(&field, spec, side, &fingers)?;
                hands.insert(
                    hname,
                    Hand {
                        arm,
                        sites,
                        frame,
                        fingers,
                        couplings,
                    },
                );
            }
        }
        Ok(hands)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_match_runs_of_characters() {
        assert!(matches("*_prox_joint", "right_index_prox_joint"));
        assert!(matches("right_*_tip", "right_index_tip"));
        assert!(matches("chest_yaw_joint", "chest_yaw_joint"));
        assert!(matches("*", "x"));
        assert!(matches("a*b*c", "abc") && matches("a*b*c", "a12b34c"));
        assert!(!matches("a*b*c", "acb"));
        assert!(!matches("*_prox_joint", "right_prox"));
        assert!(!matches("ab*ba", "aba"), "the ends may not overlap");
    }
}
