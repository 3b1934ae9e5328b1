//! The paper's multiplicative imitation reward, computed as the authors' code does.
//!
//! `r = exp(−k_pb·e_pb) · exp(−k_ph·e_ph) · exp(−k_vb·e_vb) · exp(−k_vh·e_vh) · exp(−k_ee·e_ee)
//! · exp(−k_root·e_root)`, each factor ≤ 1, so a step earns at most 1:
//!
//! - `e_pb`, `e_ph`: sum over the anatomical joints of the body (chest, neck, shoulders,
//!   elbows) or of the hands (wrists, fingers) of the squared joint error. For a multi-DoF
//!   joint the error is the angle of the rotation between simulated and reference
//!   orientation (the geodesic distance); for a 1-DoF joint the angle difference. `e_pb` also
//!   holds the root's rotation error.
//! - `e_vb`, `e_vh`: the same sums over squared angular-velocity errors (a 3-vector for
//!   multi-DoF joints).
//! - `e_ee`: mean squared world-position error (m²) of the end effectors, the wrists.
//! - `e_root = |Δp|² + 0.1·Δθ² + 0.01·|Δv|² + 0.001·|Δω|²`; the root is fixed in signbot,
//!   so its velocities are zero and only pose differences can count.

use crate::config::{EndEffectorPoint, ReferenceVelocity, RewardConfig, Seam};
use crate::model::{geodesic_angle, Model, ModelError, Region};
use crate::motion::{Clip, LoopMode};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// One value per factor of the reward.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Terms {
    /// Body pose.
    pub pose_body: f64,
    /// Hand pose.
    pub pose_hand: f64,
    /// Body velocity.
    pub vel_body: f64,
    /// Hand velocity.
    pub vel_hand: f64,
    /// End effectors.
    pub end_effector: f64,
    /// Root.
    pub root: f64,
}

impl Terms {
    /// The six values with their names, in the paper's order.
    pub fn named(&self) -> [(&'static str, f64); 6] {
        [
            ("pose_body", self.pose_body),
            ("pose_hand", self.pose_hand),
            ("vel_body", self.vel_body),
            ("vel_hand", self.vel_hand),
            ("end_effector", self.end_effector),
            ("root", self.root),
        ]
    }

    fn zip(&self, o: &Terms, f: impl Fn(f64, f64) -> f64) -> Terms {
        Terms {
            pose_body: f(self.pose_body, o.pose_body),
            pose_hand: f(self.pose_hand, o.pose_hand),
            vel_body: f(self.vel_body, o.vel_body),
            vel_hand: f(self.vel_hand, o.vel_hand),
            end_effector: f(self.end_effector, o.end_effector),
            root: f(self.root, o.root),
        }
    }

    /// Element-wise sum.
    pub fn add(&self, o: &Terms) -> Terms {
        self.zip(o, |a, b| a + b)
    }

    /// Every value multiplied by `s`.
    pub fn scale(&self, s: f64) -> Terms {
        self.zip(self, |a, _| a * s)
    }
}

/// The reward of one step, with every error and factor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StepReward {
    /// The errors `e_x`.
    pub errors: Terms,
    /// The factors `exp(−k_x·e_x)`.
    pub rewards: Terms,
    /// Their product.
    pub total: f64,
}

/// A body state as the reward sees it.
#[derive(Clone, Copy, Debug)]
pub struct BodyState<'a> {
    /// Joint positions.
    pub q: &'a [f64],
    /// Joint velocities.
    pub qd: &'a [f64],
    /// World poses indexed by link; only those of [`Reward::links_read`] are read.
    pub links: &'a [Isometry3<f64>],
}

/// The reference as the reward reads it, on a grid of times (see
/// [`Reward::reference_table`]): pose and velocity, the root and end-effector poses, each joint
/// group's rotation and angular velocity.
#[derive(Clone, Debug)]
pub struct ReferenceTable {
    ndofs: usize,
    nlinks: usize,
    ngroups: usize,
    q: Vec<f64>,
    qd: Vec<f64>,
    links: Vec<Isometry3<f64>>,
    motions: Vec<(UnitQuaternion<f64>, Vector3<f64>)>,
}

impl ReferenceTable {
    /// Rows (grid times) held.
    pub fn len(&self) -> usize {
        self.q.len() / self.ndofs.max(1)
    }

    /// True when it holds no row.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The reference pose at row `i`.
    pub fn pose(&self, i: usize) -> &[f64] {
        &self.q[i * self.ndofs..(i + 1) * self.ndofs]
    }

    /// The reference velocity at row `i`.
    pub fn velocity(&self, i: usize) -> &[f64] {
        &self.qd[i * self.ndofs..(i + 1) * self.ndofs]
    }
}

/// The reward function for one model.
#[derive(Clone, Debug)]
pub struct Reward {
    config: RewardConfig,
    model: Arc<Model>,
    /// The joints that place the root and the end effectors (the only reference links the
    /// reward reads).
    chains: Vec<usize>,
    /// The root, then the end effectors (at least one).
    links_read: Vec<usize>,
    /// The tracked point of each end effector in its link's frame (`None`: the origin).
    ee_points: Option<Vec<Vector3<f64>>>,
}

impl Reward {
    /// Prepares the reward for `model`; end-effector links must exist (by default the hands'
    /// wrists, right then left).
    pub fn new(model: &Arc<Model>, config: &RewardConfig) -> Result<Self, ModelError> {
        let end_effectors: Vec<usize> = if config.end_effectors.is_empty() {
            ["right", "left"]
                .iter()
                .filter_map(|side| Some(model.hand(side)?.sites.get("wrist")?.link))
                .collect()
        } else {
            config
                .end_effectors
                .iter()
                .map(|n| model.link(n))
                .collect::<Result<_, _>>()?
        };
        if end_effectors.is_empty() {
            return Err(ModelError::Body {
                origin: format!("body `{}`", model.name),
                field: "hands".into(),
                problem: "no hand has a `wrist` site, and reward.end_effectors names no link"
                    .into(),
            });
        }
        // The root of the body is the first link moved by the world joint, or the root link.
        let root = model
            .joints()
            .iter()
            .find(|j| j.parent == model.root())
            .map(|j| j.child)
            .unwrap_or(model.root());
        let ee_points = match config.end_effector_point {
            EndEffectorPoint::Origin => None,
            EndEffectorPoint::CenterOfMass => Some(
                end_effectors
                    .iter()
                    .map(|&l| model.links()[l].com)
                    .collect(),
            ),
        };
        let links_read: Vec<usize> = std::iter::once(root).chain(end_effectors).collect();
        Ok(Reward {
            config: config.clone(),
            model: Arc::clone(model),
            chains: model.chains_to(&links_read),
            links_read,
            ee_points,
        })
    }

    /// The links whose poses the reward reads: the root, then the end effectors.
    pub fn links_read(&self) -> &[usize] {
        &self.links_read
    }

    /// The scales in use.
    pub fn config(&self) -> &RewardConfig {
        &self.config
    }

    /// How this reward reads a clip that loops as `mode`: under `seam: restart` a wrapping
    /// clip restarts.
    pub fn loop_mode(&self, mode: LoopMode) -> LoopMode {
        match (self.config.seam, mode) {
            (Seam::Restart, LoopMode::Wrap) => LoopMode::Restart,
            (_, mode) => mode,
        }
    }

    /// `clip` as this reward reads it (see [`loop_mode`](Self::loop_mode)); copied only when
    /// that differs.
    pub fn reference_clip<'c>(&self, clip: &'c Clip) -> std::borrow::Cow<'c, Clip> {
        let mode = self.loop_mode(clip.loop_mode);
        if mode == clip.loop_mode {
            std::borrow::Cow::Borrowed(clip)
        } else {
            let mut c = clip.clone();
            c.loop_mode = mode;
            std::borrow::Cow::Owned(c)
        }
    }

    /// Errors of `sim` against `reference`.
    pub fn errors(&self, sim: &BodyState, reference: &BodyState) -> Terms {
        let kins = self.model.group_kinematics();
        self.errors_against(
            sim,
            reference.q,
            reference.qd,
            |g| kins[g].motion(reference.q, reference.qd),
            |k| reference.links[self.links_read[k]],
        )
    }

    /// Errors of `sim` against a reference given by its pose `q`, velocity `qd`, the rotation
    /// and angular velocity of each joint group (`motion(group)`, only asked for groups of
    /// more than one DoF) and the poses of [`Self::links_read`] (`link(k)` is the k-th).
    fn errors_against(
        &self,
        sim: &BodyState,
        q: &[f64],
        qd: &[f64],
        motion: impl Fn(usize) -> (UnitQuaternion<f64>, Vector3<f64>),
        link: impl Fn(usize) -> Isometry3<f64>,
    ) -> Terms {
        let mut e = Terms::default();
        // Against a sleeping reference (`zero`) the velocities compare with 0.
        let ref_vel = match self.config.reference_velocity {
            ReferenceVelocity::Motion => 1.0,
            ReferenceVelocity::Zero => 0.0,
        };
        for (i, (g, kin)) in self
            .model
            .groups()
            .iter()
            .zip(self.model.group_kinematics())
            .enumerate()
        {
            let (pose, vel) = if g.dofs.len() == 1 {
                let d = g.dofs[0];
                (
                    (sim.q[d] - q[d]).powi(2),
                    (sim.qd[d] - ref_vel * qd[d]).powi(2),
                )
            } else {
                let (rs, ws) = kin.motion(sim.q, sim.qd);
                let (rr, wr) = motion(i);
                let angle = geodesic_angle(&rs, &rr);
                (angle * angle, (ws - wr * ref_vel).norm_squared())
            };
            match g.region {
                Region::Body => {
                    e.pose_body += pose;
                    e.vel_body += vel;
                }
                Region::Hand => {
                    e.pose_hand += pose;
                    e.vel_hand += vel;
                }
            }
        }
        let (root, end_effectors) = (self.links_read[0], &self.links_read[1..]);
        let (rs, rr) = (sim.links[root], link(0));
        let root_angle = rs.rotation.angle_to(&rr.rotation);
        e.pose_body += root_angle * root_angle;
        let dp: Vector3<f64> = rs.translation.vector - rr.translation.vector;
        e.root = dp.norm_squared() + 0.1 * root_angle * root_angle;
        e.end_effector = end_effectors
            .iter()
            .enumerate()
            .map(|(k, &l)| {
                let (s, r) = (sim.links[l], link(k + 1));
                match &self.ee_points {
                    None => (s.translation.vector - r.translation.vector).norm_squared(),
                    Some(p) => (s * nalgebra::Point3::from(p[k])
                        - r * nalgebra::Point3::from(p[k]))
                    .norm_squared(),
                }
            })
            .sum::<f64>()
            / end_effectors.len() as f64;
        e
    }

    /// Everything the reward reads of `reference` at the times `0, dt, 2 dt, …` up to
    /// `steps · dt`, computed once: an environment whose episodes start on that grid scores
    /// each step from the table instead of recomputing the reference.
    pub fn reference_table(
        &self,
        reference: &dyn super::Reference,
        dt: f64,
        steps: usize,
    ) -> ReferenceTable {
        let n = self.model.ndofs();
        let kins = self.model.group_kinematics();
        let len = steps + 1;
        let mut t = ReferenceTable {
            ndofs: n,
            nlinks: self.links_read.len(),
            ngroups: kins.len(),
            q: vec![0.0; len * n],
            qd: vec![0.0; len * n],
            links: Vec::with_capacity(len * self.links_read.len()),
            motions: Vec::with_capacity(len * kins.len()),
        };
        let mut poses = Vec::new();
        for i in 0..len {
            let time = i as f64 * dt;
            let (q, qd) = (&mut t.q[i * n..(i + 1) * n], &mut t.qd[i * n..(i + 1) * n]);
            reference.pose_into(time, q);
            reference.velocity_into(time, qd);
            self.model
                .link_poses_along_into(q, &self.chains, &mut poses);
            t.links.extend(self.links_read.iter().map(|&l| poses[l]));
            t.motions.extend(kins.iter().map(|k| k.motion(q, qd)));
        }
        t
    }

    /// [`Self::step`] against row `i` of `table` (the reference at `i · dt`).
    pub fn step_from_table(&self, sim: &BodyState, table: &ReferenceTable, i: usize) -> StepReward {
        let (nl, ng) = (table.nlinks, table.ngroups);
        let errors = self.errors_against(
            sim,
            table.pose(i),
            table.velocity(i),
            |g| table.motions[i * ng + g],
            |k| table.links[i * nl + k],
        );
        self.rewards_of(errors)
    }

    /// The one scoring step of evaluation, training and performance: the reward of `body`
    /// against the reference pose `ref_q` and velocity `ref_qd`, whose link poses come from
    /// the model's forward kinematics.
    pub fn score(&self, body: &BodyState, ref_q: &[f64], ref_qd: &[f64]) -> StepReward {
        self.score_with(body, ref_q, ref_qd, &mut Vec::new())
    }

    /// [`Self::score`] with the reference link poses computed into `ref_links`, a buffer the
    /// caller keeps across steps.
    pub fn score_with(
        &self,
        body: &BodyState,
        ref_q: &[f64],
        ref_qd: &[f64],
        ref_links: &mut Vec<Isometry3<f64>>,
    ) -> StepReward {
        self.model
            .link_poses_along_into(ref_q, &self.chains, ref_links);
        self.step(
            body,
            &BodyState {
                q: ref_q,
                qd: ref_qd,
                links: ref_links,
            },
        )
    }

    /// The reward of `sim` against `reference`.
    pub fn step(&self, sim: &BodyState, reference: &BodyState) -> StepReward {
        self.rewards_of(self.errors(sim, reference))
    }

    fn rewards_of(&self, errors: Terms) -> StepReward {
        let c = &self.config;
        let rewards = Terms {
            pose_body: (-c.k_pb * errors.pose_body).exp(),
            pose_hand: (-c.k_ph * errors.pose_hand).exp(),
            vel_body: (-c.k_vb * errors.vel_body).exp(),
            vel_hand: (-c.k_vh * errors.vel_hand).exp(),
            end_effector: (-c.k_ee * errors.end_effector).exp(),
            root: (-c.k_root * errors.root).exp(),
        };
        let total = rewards.pose_body
            * rewards.pose_hand
            * rewards.vel_body
            * rewards.vel_hand
            * rewards.end_effector
            * rewards.root;
        StepReward {
            errors,
            rewards,
            total,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn state(m: &Model, q: Vec<f64>, qd: Vec<f64>) -> (Vec<f64>, Vec<f64>, Vec<Isometry3<f64>>) {
        let links = m.link_poses(&q);
        (q, qd, links)
    }

    #[test]
    fn perfect_match_earns_one() {
        let m = std::sync::Arc::new(Model::signbot());
        let r = Reward::new(&m, &RewardConfig::default()).unwrap();
        let q: Vec<f64> = m
            .dofs()
            .iter()
            .map(|d| 0.3 * d.lower + 0.2 * d.upper)
            .collect();
        let (q, qd, l) = state(&m, q, vec![0.7; m.ndofs()]);
        let s = BodyState {
            q: &q,
            qd: &qd,
            links: &l,
        };
        let out = r.step(&s, &s);
        assert_eq!(out.total, 1.0);
        for (name, e) in out.errors.named() {
            assert!(e < 1e-20, "{name} error {e}");
        }
    }

    #[test]
    fn against_a_sleeping_reference_the_velocity_terms_are_the_bodys_own_speed() {
        let m = std::sync::Arc::new(Model::signbot());
        let q = vec![0.1; m.ndofs()];
        let (q, qd, l) = state(&m, q, vec![0.7; m.ndofs()]);
        let s = BodyState {
            q: &q,
            qd: &qd,
            links: &l,
        };
        let zero = RewardConfig {
            reference_velocity: ReferenceVelocity::Zero,
            ..RewardConfig::default()
        };
        // The body matches the reference exactly, velocity included.
        let moving = Reward::new(&m, &RewardConfig::default())
            .unwrap()
            .errors(&s, &s);
        assert!(moving.vel_body < 1e-20 && moving.vel_hand < 1e-20);
        let asleep = Reward::new(&m, &zero).unwrap();
        let e = asleep.errors(&s, &s);
        // Against zero: the same as a reference standing still in the same pose.
        let still = vec![0.0; m.ndofs()];
        let r = BodyState {
            q: &q,
            qd: &still,
            links: &l,
        };
        let want = Reward::new(&m, &RewardConfig::default())
            .unwrap()
            .errors(&s, &r);
        assert!(e.vel_body > 0.1 && e.vel_hand > 0.1, "{e:?}");
        assert!((e.vel_body - want.vel_body).abs() < 1e-12);
        assert!((e.vel_hand - want.vel_hand).abs() < 1e-12);
        assert_eq!(e.pose_body, moving.pose_body);
    }

    #[test]
    fn under_a_restarting_seam_a_wrapping_clip_restarts_and_others_stay() {
        let m = std::sync::Arc::new(Model::signbot());
        let restart = RewardConfig {
            seam: Seam::Restart,
            ..RewardConfig::default()
        };
        let r = Reward::new(&m, &restart).unwrap();
        let wave = crate::motion::demo::wave(&m);
        assert_eq!(wave.loop_mode, LoopMode::Wrap);
        assert_eq!(r.reference_clip(&wave).loop_mode, LoopMode::Restart);
        let mut once = wave.clone();
        once.loop_mode = LoopMode::None;
        assert_eq!(r.reference_clip(&once).loop_mode, LoopMode::None);
        let default = Reward::new(&m, &RewardConfig::default()).unwrap();
        assert_eq!(default.reference_clip(&wave).loop_mode, LoopMode::Wrap);
    }

    #[test]
    fn an_end_effector_tracked_at_its_centre_of_mass_sees_its_own_joint_turn() {
        let m = std::sync::Arc::new(Model::signbot());
        let zero = vec![0.0; m.ndofs()];
        let mut turned = zero.clone();
        // The thumb's metacarpal link turns about its own origin: the origin stays put, the
        // centre of mass (2.25 cm out) moves.
        turned[m.dof("left_thumb_prox_joint").unwrap()] = 0.5;
        let error = |point| {
            let cfg = RewardConfig {
                end_effectors: vec!["left_thumb_metacarpal_link".into()],
                end_effector_point: point,
                ..RewardConfig::default()
            };
            let r = Reward::new(&m, &cfg).unwrap();
            let (a, b) = (m.link_poses(&zero), m.link_poses(&turned));
            let sim = BodyState {
                q: &turned,
                qd: &zero,
                links: &b,
            };
            let reference = BodyState {
                q: &zero,
                qd: &zero,
                links: &a,
            };
            r.errors(&sim, &reference).end_effector
        };
        assert!(error(EndEffectorPoint::Origin) < 1e-20);
        // Chord of 0.5 rad on a 2.25 cm radius, squared.
        let chord = 2.0 * 0.0225 * (0.25f64).sin();
        assert!((error(EndEffectorPoint::CenterOfMass) - chord * chord).abs() < 1e-12);
    }

    #[test]
    fn a_table_row_scores_exactly_as_the_reference_computed_on_the_spot() {
        let m = std::sync::Arc::new(Model::signbot());
        let r = Reward::new(&m, &RewardConfig::default()).unwrap();
        let clip = crate::motion::demo::wave(&m);
        let dt = 1.0 / 240.0;
        let table = r.reference_table(&clip, dt, 900);
        assert_eq!(table.len(), 901);
        let mut ref_links = Vec::new();
        for i in [0, 1, 17, 480, 899, 900] {
            // A body off the reference: the reference a little later, moving the other way.
            let q = clip.pose(i as f64 * dt + 0.05);
            let qd: Vec<f64> = clip.velocity(i as f64 * dt).iter().map(|v| -v).collect();
            let links = m.link_poses(&q);
            let body = BodyState {
                q: &q,
                qd: &qd,
                links: &links,
            };
            assert_eq!(table.pose(i), &clip.pose(i as f64 * dt)[..]);
            assert_eq!(table.velocity(i), &clip.velocity(i as f64 * dt)[..]);
            let on_the_spot = r.score_with(&body, table.pose(i), table.velocity(i), &mut ref_links);
            let from_table = r.step_from_table(&body, &table, i);
            assert_eq!(from_table, on_the_spot, "row {i}");
            assert!(
                from_table.total < 1.0,
                "row {i}: the body is off the reference"
            );
        }
    }

    #[test]
    fn each_error_lands_in_its_term() {
        let m = std::sync::Arc::new(Model::signbot());
        let r = Reward::new(&m, &RewardConfig::default()).unwrap();
        let zero = vec![0.0; m.ndofs()];
        let (q0, qd0, l0) = state(&m, zero.clone(), zero.clone());
        let reference = BodyState {
            q: &q0,
            qd: &qd0,
            links: &l0,
        };
        // Elbow off by 0.1 rad: body pose error 0.01 and the wrist moves.
        let mut q = zero.clone();
        q[m.dof("right_elbow_joint").unwrap()] = 0.1;
        let (q1, qd1, l1) = state(&m, q, zero.clone());
        let e = r.errors(
            &BodyState {
                q: &q1,
                qd: &qd1,
                links: &l1,
            },
            &reference,
        );
        assert!((e.pose_body - 0.01).abs() < 1e-12, "{e:?}");
        assert_eq!(e.pose_hand, 0.0);
        // The wrist sits 0.24 m down the forearm: chord 2·0.24·sin(0.05), halved by the mean.
        let chord = 2.0 * 0.24 * (0.05f64).sin();
        assert!(
            (e.end_effector - chord * chord / 2.0).abs() < 1e-12,
            "{e:?}"
        );
        // A 3-DoF joint counts the geodesic angle: shoulder about two axes.
        let mut q = zero.clone();
        q[m.dof("left_shoulder_flexion_joint").unwrap()] = 0.3;
        q[m.dof("left_shoulder_abduction_joint").unwrap()] = 0.4;
        let (q2, qd2, l2) = state(&m, q, zero.clone());
        let e = r.errors(
            &BodyState {
                q: &q2,
                qd: &qd2,
                links: &l2,
            },
            &reference,
        );
        let expected = m.group_kinematics()[m
            .groups()
            .iter()
            .position(|g| g.name == "left_shoulder")
            .unwrap()]
        .rotation(&q2)
        .angle();
        assert!((e.pose_body - expected * expected).abs() < 1e-12);
        assert!(
            expected < 0.3 + 0.4 && expected > 0.4,
            "geodesic, not the sum of angles"
        );
        // A finger velocity error is a hand velocity error.
        let mut qd = zero.clone();
        qd[m.dof("right_ring_dist_joint").unwrap()] = 2.0;
        let e = r.errors(
            &BodyState {
                q: &q0,
                qd: &qd,
                links: &l0,
            },
            &reference,
        );
        assert_eq!((e.vel_hand, e.vel_body), (4.0, 0.0));
    }

    proptest! {
        /// The reward never exceeds 1 and never goes negative.
        #[test]
        fn reward_is_within_zero_and_one(seed in prop::collection::vec(-2.0f64..2.0, 120)) {
            let m = std::sync::Arc::new(Model::signbot());
            let r = Reward::new(&m, &RewardConfig::default()).unwrap();
            let n = m.ndofs();
            let (qa, qda, la) = state(&m, seed[..n].iter().map(|v| v * 0.5).collect(), seed[..n].to_vec());
            let (qb, qdb, lb) = state(&m, seed[n..2 * n].to_vec(), seed[n..2 * n].iter().map(|v| v * 3.0).collect());
            let out = r.step(&BodyState { q: &qa, qd: &qda, links: &la }, &BodyState { q: &qb, qd: &qdb, links: &lb });
            prop_assert!(out.total <= 1.0 && out.total >= 0.0);
            for (_, v) in out.rewards.named() { prop_assert!((0.0..=1.0).contains(&v)); }
        }
    }
}
