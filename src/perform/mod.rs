//! Performing signs: one closed control loop around the simulated body.
//!
//! The [`Performer`] owns the simulator and, every physics step ([`Performer::tick`]), works out
//! the reference pose for that instant, asks the controller for PD targets, limits them and steps
//! the physics. Between requests it holds the idle pose. A request (one sign or a sentence of
//! signs, at a speed) becomes a program of segments: a minimum-jerk blend from wherever the body
//! is into the first sign, each sign played once, blends between signs, and a blend back to
//! idle. Blends are long enough that no joint exceeds half its velocity limit.
//!
//! Every command goes through the same limits: position limits, a velocity limit on how far a
//! target may move in one step, and the simulator's torque limits. A controller that produces
//! NaN or a target far outside the limits faults: the body holds its current pose, the request
//! ends with an error, and the fault is reported in the tick records.
//!
//! A sign with a trained policy (`<signs_dir>/<sign>/policy.yaml`, see [`crate::policy`]) is
//! played by that policy, run at its own rate with its actions held in between, as in
//! training; signs without one, and signs played at a speed other than 1 (a policy knows only
//! the timing it was trained on), play through ideal retargeting. A policy that fails its
//! contract check makes the request be refused, naming the file and field.
//!
//! Nothing here reads a clock for its logic: time is the tick count times the physics step, so
//! a performance is a pure function of its requests and the tick at which each arrived. The
//! only wall-clock reading is the optional measurement of policy inference latency.

pub mod clock;
pub mod lexicon;
pub mod plant;
pub mod robot;
pub mod run;

pub use clock::{Clock, MockClock, SystemClock};
pub use lexicon::Lexicon;
pub use plant::{Plant, PlantError, SimPlant};
pub use robot::{JointReading, Outputs, RobotLink, RobotOptions, RobotPlant};

use crate::config::{PerformConfig, RetargetConfig};
use crate::imitation::env::PolicyController;
use crate::imitation::{BodyState, Command, Controller, Reference, Retarget, Reward, RewardConfig};
use crate::model::Model;
use crate::motion::fingerspelling::{self, Token};
use crate::motion::sign::{minimum_jerk, rest_pose};
use crate::motion::{Clip, LoopMode};
use crate::policy::Policy;
use crate::sim::{SimConfig, SimError};
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

/// The longest token a request may hold (bytes): a spelled word of many letters with their
/// hyphens fits; anything longer is refused before it is parsed.
pub const MAX_TOKEN: usize = 256;

/// Why a request was refused. The performer carries on as before.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum Rejection {
    /// No signs asked for.
    #[error("the request names no signs")]
    Empty,
    /// Too many signs.
    #[error("{count} signs requested; at most {max} per request")]
    TooMany {
        /// Signs asked for.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// Speed out of range.
    #[error("speed {speed} is not in (0, {max}]")]
    Speed {
        /// Speed asked for.
        speed: f64,
        /// Largest speed.
        max: f64,
    },
    /// A sign name is not valid or not known, or its file is broken.
    #[error("sign {index} (`{name}`): {reason}")]
    Sign {
        /// Position in the request (from 1).
        index: usize,
        /// The name given.
        name: String,
        /// Why.
        reason: String,
    },
    /// The plant cannot take a request now (a robot without fresh joint states).
    #[error("not ready: {reason}")]
    NotReady {
        /// Why, as the plant says.
        reason: String,
    },
    /// Already performing (requests are not queued).
    #[error("busy performing request {id} (`{sign}`); wait for it to finish or stop it")]
    Busy {
        /// The request in progress.
        id: u64,
        /// Its current sign.
        sign: String,
    },
}

/// A request to perform signs.
#[derive(Clone, Debug, PartialEq)]
pub struct Request {
    /// Sign names, performed in order.
    pub signs: Vec<String>,
    /// Playback speed (1 = as authored).
    pub speed: f64,
}

/// How one sign of a request went.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SignScore {
    /// Sign name.
    pub sign: String,
    /// What played it: `policy` or `retarget`.
    pub controller: String,
    /// Sum of the per-step imitation rewards while the sign played (the paper's score).
    pub score: f64,
    /// Physics steps the sign took.
    pub steps: u64,
    /// Mean per-step reward (0..1).
    pub mean_reward: f64,
}

/// The result of a request.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Outcome {
    /// Request id.
    pub id: u64,
    /// True if every sign was performed to the end.
    pub success: bool,
    /// What happened, in words.
    pub message: String,
    /// Per sign, for the signs performed (fully or until stopped).
    pub signs: Vec<SignScore>,
    /// Seconds from the request to the return to idle.
    pub duration: f64,
}

impl Outcome {
    /// Sum of the signs' scores.
    pub fn score(&self) -> f64 {
        self.signs.iter().map(|s| s.score).sum()
    }
}

/// What the performer is doing.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Phase {
    /// Holding the idle pose.
    Idle,
    /// Blending toward the next sign.
    Blending,
    /// Playing a sign.
    Signing,
    /// Blending back to idle at the end of a request or after a stop.
    Returning,
    /// Holding the pose after a fault; cleared by the next request or stop.
    Fault,
}

/// Everything about one control tick, for topics, bags and tests.
#[derive(Clone, Debug)]
pub struct TickRecord {
    /// Tick number since the performer started (ticks at the physics rate).
    pub tick: u64,
    /// Simulated time (s) = tick × dt.
    pub time: f64,
    /// Joint positions after the step.
    pub position: Vec<f64>,
    /// Joint velocities after the step.
    pub velocity: Vec<f64>,
    /// Joint torques over the step.
    pub effort: Vec<f64>,
    /// PD position targets commanded for the step (after limits).
    pub command: Vec<f64>,
    /// PD velocity targets commanded for the step.
    pub command_velocity: Vec<f64>,
    /// Reference pose at the end of the step.
    pub reference: Vec<f64>,
    /// Largest |position − reference| (rad).
    pub tracking_error: f64,
    /// Joints whose command was limited this tick (position, velocity or torque).
    pub saturated: usize,
    /// Wall time of the latest policy inference (s), when measured (else 0).
    pub inference_latency: f64,
    /// The sign's learned policy produced this tick's command.
    pub policy: bool,
    /// Phase.
    pub phase: Phase,
    /// Request in progress.
    pub request: Option<u64>,
    /// Current sign (name) and its index in the request.
    pub sign: Option<(usize, String)>,
    /// Progress through the request (0..1).
    pub progress: f64,
    /// Imitation reward of this step (while a sign plays).
    pub reward: Option<f64>,
    /// A fault raised this tick.
    pub fault: Option<String>,
}

/// The reference of a performance: the program's blends and signs, or the pose held.
struct ProgramRef<'a> {
    program: Option<&'a Program>,
    held: &'a [f64],
}

impl ProgramRef<'_> {
    /// Pose and velocity at time `t`, and the sign playing then (index, name).
    fn sample(&self, t: f64, q: &mut [f64], qd: &mut [f64]) -> Option<(usize, String)> {
        let Some(p) = self.program else {
            q.copy_from_slice(self.held);
            qd.iter_mut().for_each(|v| *v = 0.0);
            return None;
        };
        let seg = Performer::segment_at(p, t)
            .or(p.segments.last())
            .expect("programs have segments");
        let u = ((t - seg.start) / seg.duration).clamp(0.0, 1.0);
        match &seg.segment {
            Segment::Blend { from, to } => {
                let s = minimum_jerk(u);
                let ds = if (0.0..1.0).contains(&u) {
                    30.0 * u * u * (1.0 - u) * (1.0 - u) / seg.duration
                } else {
                    0.0
                };
                for i in 0..q.len() {
                    q[i] = from[i] + (to[i] - from[i]) * s;
                    qd[i] = (to[i] - from[i]) * ds;
                }
                None
            }
            Segment::Sign {
                index, name, clip, ..
            } => {
                let local = u * clip.duration();
                clip.pose_into(local, q);
                // One pass of the sign: past its last frame it holds, it does not loop.
                if clip.loop_mode == LoopMode::Wrap && local >= clip.duration() - 1.0 / clip.fps {
                    qd.iter_mut().for_each(|v| *v = 0.0);
                } else {
                    clip.velocity_into(local, qd);
                    let rate = clip.duration() / seg.duration;
                    qd.iter_mut().for_each(|v| *v *= rate);
                }
                Some((*index, name.clone()))
            }
        }
    }
}

impl Reference for ProgramRef<'_> {
    fn pose_into(&self, t: f64, out: &mut [f64]) {
        let mut v = vec![0.0; out.len()];
        self.sample(t, out, &mut v);
    }
    fn velocity_into(&self, t: f64, out: &mut [f64]) {
        let mut q = vec![0.0; out.len()];
        self.sample(t, &mut q, out);
    }
}

#[derive(Clone, Debug)]
enum Segment {
    Blend {
        from: Vec<f64>,
        to: Vec<f64>,
    },
    Sign {
        index: usize,
        name: String,
        clip: Arc<Clip>,
        policy: Option<Arc<Policy>>,
    },
}

#[derive(Clone, Debug)]
struct Timed {
    segment: Segment,
    start: f64,
    duration: f64,
}

struct Program {
    id: u64,
    /// Signs requested.
    total: usize,
    started: f64,
    segments: Vec<Timed>,
    scores: Vec<SignScore>,
    stopping: bool,
}

impl Program {
    fn end(&self) -> f64 {
        self.segments
            .last()
            .map(|s| s.start + s.duration)
            .unwrap_or(self.started)
    }
}

/// A sign of a request: (request id, index in the request).
type SignKey = (u64, usize);

/// A sign to play, or one letter of a fingerspelled word.
struct Item {
    name: String,
    clip: Arc<Clip>,
    policy: Option<Arc<Policy>>,
    /// For a letter: the request token of its word.
    word: Option<usize>,
}

/// The closed loop.
pub struct Performer {
    config: PerformConfig,
    model: Arc<Model>,
    plant: Box<dyn Plant>,
    lexicon: Arc<Lexicon>,
    reward: Reward,
    controller: Box<dyn Controller + Send>,
    idle: Vec<f64>,
    tick: u64,
    program: Option<Program>,
    next_id: u64,
    fault: Option<String>,
    hold: Vec<f64>,
    last_command: Vec<f64>,
    finished: Vec<Outcome>,
    /// The policy playing now: (request id, sign index) and its controller.
    active: Option<(SignKey, PolicyController<Arc<Policy>>)>,
    measure_latency: bool,
    latency: f64,
    cmd: Command,
    /// Between requests, hold `hold` rather than the idle pose (a robot not yet asked).
    holding: bool,
    /// The plant's first measured pose has been taken as the hold (robots only).
    synced: bool,
}

impl Performer {
    /// A performer on the simulated body, holding the idle pose, with the signs of
    /// `config.signs_dir` (and the built-in ones) loaded.
    pub fn new(
        model: &Arc<Model>,
        sim_config: &SimConfig,
        reward_config: &RewardConfig,
        config: &PerformConfig,
    ) -> Result<Self, PerformError> {
        config.validate()?;
        let plant = SimPlant::new(model, sim_config, &rest_pose(model))?;
        let lexicon = Lexicon::load(
            &config.signs_dir,
            model,
            sim_config.physics_hz,
            config.use_policies,
        );
        Self::with_plant(
            model,
            Box::new(plant),
            Arc::new(lexicon),
            reward_config,
            config,
        )
    }

    /// A performer driving `plant` (which should be at rest in the idle pose), playing the
    /// signs of `lexicon`.
    pub fn with_plant(
        model: &Arc<Model>,
        plant: Box<dyn Plant>,
        lexicon: Arc<Lexicon>,
        reward_config: &RewardConfig,
        config: &PerformConfig,
    ) -> Result<Self, PerformError> {
        config.validate()?;
        let idle = rest_pose(model);
        let reward = Reward::new(model, reward_config)?;
        Ok(Performer {
            config: config.clone(),
            model: Arc::clone(model),
            plant,
            lexicon,
            reward,
            controller: Box::new(Retarget::for_body(&RetargetConfig::default(), model)),
            idle: idle.clone(),
            tick: 0,
            program: None,
            next_id: 1,
            fault: None,
            hold: idle.clone(),
            last_command: idle,
            finished: Vec::new(),
            active: None,
            measure_latency: false,
            latency: 0.0,
            cmd: Command::zeros(model.ndofs()),
            holding: false,
            synced: false,
        })
    }

    /// Replaces the controller (for example with a learned policy).
    pub fn set_controller(&mut self, controller: Box<dyn Controller + Send>) {
        self.controller = controller;
    }

    /// Measure the wall time of each policy inference (reported in the tick records). Off by
    /// default so that records are a pure function of the requests.
    pub fn set_measure_latency(&mut self, on: bool) {
        self.measure_latency = on;
    }

    /// The model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The plant driven.
    pub fn plant(&self) -> &dyn Plant {
        self.plant.as_ref()
    }

    /// The signs it plays.
    pub fn lexicon(&self) -> &Arc<Lexicon> {
        &self.lexicon
    }

    /// The control period (s).
    pub fn dt(&self) -> f64 {
        self.plant.dt()
    }

    /// Ticks so far.
    pub fn ticks(&self) -> u64 {
        self.tick
    }

    /// Time (s): ticks × the control period, never a clock's reading.
    pub fn time(&self) -> f64 {
        self.tick as f64 * self.plant.dt()
    }

    /// True while a request is in progress.
    pub fn busy(&self) -> bool {
        self.program.is_some()
    }

    /// The signs available: name and where it comes from.
    pub fn list_signs(&self) -> Vec<(String, String)> {
        self.lexicon.list()
    }

    /// The sign a word names, as an item to play with its clip and (if policies are in
    /// use) policy, or why it cannot be played.
    fn sign(&self, word: &str) -> Result<Item, String> {
        let name = self.lexicon.resolve(word)?;
        let (clip, policy) = self.lexicon.get(&name)?;
        Ok(Item {
            name,
            clip,
            policy: policy.filter(|_| self.config.use_policies),
            word: None,
        })
    }

    /// Starts a request; refused (and nothing changes) if it is malformed or the performer is
    /// busy.
    pub fn request(&mut self, req: &Request) -> Result<u64, Rejection> {
        if let Some(p) = &self.program {
            return Err(Rejection::Busy {
                id: p.id,
                sign: self.activity(p),
            });
        }
        if req.signs.is_empty() {
            return Err(Rejection::Empty);
        }
        if let Some(reason) = self.plant.not_ready() {
            return Err(Rejection::NotReady { reason });
        }
        if req.signs.len() > self.config.max_signs {
            return Err(Rejection::TooMany {
                count: req.signs.len(),
                max: self.config.max_signs,
            });
        }
        if !(req.speed.is_finite() && req.speed > 0.0 && req.speed <= self.config.max_speed) {
            return Err(Rejection::Speed {
                speed: req.speed,
                max: self.config.max_speed,
            });
        }
        let items = self.items(req)?;
        if items.len() > self.config.max_signs {
            return Err(Rejection::TooMany {
                count: items.len(),
                max: self.config.max_signs,
            });
        }
        let now = self.time();
        let id = self.next_id;
        self.next_id += 1;
        let segments = self.schedule(items, req.speed, now);
        self.holding = false;
        let total = segments.len() / 2;
        self.fault = None;
        self.program = Some(Program {
            id,
            total,
            started: now,
            segments,
            scores: Vec::new(),
            stopping: false,
        });
        Ok(id)
    }

    /// The request's tokens as items: signs, and the letters of fingerspelled words.
    fn items(&self, req: &Request) -> Result<Vec<Item>, Rejection> {
        let mut items: Vec<Item> = Vec::with_capacity(req.signs.len());
        for (i, token) in req.signs.iter().enumerate() {
            if token.len() > MAX_TOKEN {
                // Quoted in part: the answer and the log stay small whatever arrived.
                let cut = (0..=32)
                    .rev()
                    .find(|&n| token.is_char_boundary(n))
                    .unwrap_or(0);
                return Err(Rejection::Sign {
                    index: i + 1,
                    name: format!("{}…", &token[..cut]),
                    reason: format!(
                        "{} bytes is too long: a sign name has at most 64 characters, a spelled word at most {MAX_TOKEN}",
                        token.len()
                    ),
                });
            }
            let reject = |reason: String| Rejection::Sign {
                index: i + 1,
                name: token.clone(),
                reason,
            };
            match fingerspelling::parse(token).map_err(reject)? {
                Token::Sign(word) => items.push(self.sign(&word).map_err(reject)?),
                Token::Spell(letters) => {
                    for name in letters {
                        let item = self
                            .sign(&name)
                            .map_err(|e| reject(format!("letter `{name}`: {e}")))?;
                        // A letter in a word plays at the spelling rate, not its own timing,
                        // so no policy plays it.
                        items.push(Item {
                            policy: None,
                            word: Some(i),
                            ..item
                        });
                    }
                }
            }
        }
        Ok(items)
    }

    /// The segments of a performance starting at `now` from the measured pose: a blend into
    /// each item, the item, and a blend back to idle.
    fn schedule(&self, items: Vec<Item>, speed: f64, now: f64) -> Vec<Timed> {
        let mut segments = Vec::new();
        let mut t = now;
        let mut pose = self.plant.state().positions.to_vec();
        // One letter's time in a word, and the part of it spent moving into the letter.
        let period = 1.0 / (self.config.fingerspelling_rate * speed);
        let transition = self.config.fingerspelling_transition * period;
        let mut previous_word = None;
        for (i, item) in items.into_iter().enumerate() {
            let start_pose = item.clip.pose(0.0);
            let within_word = item.word.is_some() && item.word == previous_word;
            previous_word = item.word;
            let d = if within_word {
                self.move_duration(&pose, &start_pose, transition)
            } else {
                self.blend_duration(&pose, &start_pose)
            };
            segments.push(Timed {
                segment: Segment::Blend {
                    from: pose.clone(),
                    to: start_pose,
                },
                start: t,
                duration: d,
            });
            t += d;
            let length = match item.word {
                Some(_) => (period - transition).max(self.fastest_playback(&item.clip)),
                None => item.clip.duration() / speed,
            };
            let end_pose = item.clip.pose(item.clip.duration());
            segments.push(Timed {
                segment: Segment::Sign {
                    index: i,
                    name: item.name,
                    clip: item.clip,
                    // A policy knows only the timing it was trained on.
                    policy: item.policy.filter(|_| speed == 1.0),
                },
                start: t,
                duration: length,
            });
            t += length;
            pose = end_pose;
        }
        let d = self.blend_duration(&pose, &self.idle);
        segments.push(Timed {
            segment: Segment::Blend {
                from: pose,
                to: self.idle.clone(),
            },
            start: t,
            duration: d,
        });
        segments
    }

    /// Stops the request in progress: the body blends from where it is back to idle and the
    /// request ends unsuccessfully. Also clears a fault. Returns whether anything was stopped.
    pub fn stop(&mut self) -> bool {
        let now = self.time();
        let pose = self.plant.state().positions.to_vec();
        let d = self.blend_duration(&pose, &self.idle);
        let cleared = self.fault.take().is_some();
        match &mut self.program {
            Some(p) if !p.stopping => {
                p.stopping = true;
                p.segments.retain(|s| s.start + s.duration <= now);
                p.segments.push(Timed {
                    segment: Segment::Blend {
                        from: pose,
                        to: self.idle.clone(),
                    },
                    start: now,
                    duration: d,
                });
                true
            }
            Some(_) => true,
            None => {
                if cleared {
                    // After a fault the body holds where it stopped: bring it home.
                    self.program = Some(Program {
                        id: 0,
                        total: 0,
                        started: now,
                        segments: vec![Timed {
                            segment: Segment::Blend {
                                from: pose,
                                to: self.idle.clone(),
                            },
                            start: now,
                            duration: d,
                        }],
                        scores: Vec::new(),
                        stopping: true,
                    });
                }
                cleared
            }
        }
    }

    /// Outcomes of requests that ended since the last call.
    pub fn take_finished(&mut self) -> Vec<Outcome> {
        std::mem::take(&mut self.finished)
    }

    fn blend_duration(&self, from: &[f64], to: &[f64]) -> f64 {
        self.move_duration(from, to, self.config.blend_time)
    }

    /// The time of a minimum-jerk move from `from` to `to`: at least `shortest`, and long
    /// enough that no joint exceeds its share of its velocity limit.
    fn move_duration(&self, from: &[f64], to: &[f64], shortest: f64) -> f64 {
        // A minimum-jerk move of Δ in T peaks at 1.875·Δ/T.
        let mut t = shortest;
        for ((a, b), d) in from.iter().zip(to).zip(self.model.dofs()) {
            t = t.max(1.875 * (b - a).abs() / (self.config.blend_speed_fraction * d.velocity));
        }
        t
    }

    /// The shortest time a clip may be played in so that no joint exceeds its velocity
    /// limit: a fingerspelled letter is sped up to the spelling rate, but J and Z, whose
    /// recorded movement is fast already, take longer.
    fn fastest_playback(&self, clip: &Clip) -> f64 {
        let mut ratio: f64 = 0.0;
        for w in clip.frames.windows(2) {
            for ((a, b), d) in w[0].iter().zip(&w[1]).zip(self.model.dofs()) {
                ratio = ratio.max((b - a).abs() * clip.fps / d.velocity);
            }
        }
        clip.duration() * ratio
    }

    /// Index of the segment of `p` running at time `t`.
    fn segment_index_at(p: &Program, t: f64) -> Option<usize> {
        p.segments.iter().position(|s| t < s.start + s.duration)
    }

    fn segment_at(p: &Program, t: f64) -> Option<&Timed> {
        Self::segment_index_at(p, t).map(|i| &p.segments[i])
    }

    /// What `p` is doing now, in words: its sign, the sign it is blending into, or
    /// "returning to idle" (a blend with no sign after it).
    fn activity(&self, p: &Program) -> String {
        let now = Self::segment_index_at(p, self.time());
        let next_sign = now.and_then(|i| {
            p.segments[i..].iter().find_map(|s| match &s.segment {
                Segment::Sign { name, .. } => Some(name),
                Segment::Blend { .. } => None,
            })
        });
        match (now.map(|i| &p.segments[i].segment), next_sign) {
            (Some(Segment::Sign { name, .. }), _) => name.clone(),
            (Some(Segment::Blend { .. }), Some(name)) => format!("blending into {name}"),
            _ => "returning to idle".into(),
        }
    }

    /// One control tick: reference, controller, limits, physics, scoring.
    pub fn tick(&mut self) -> Result<TickRecord, PerformError> {
        let n = self.model.ndofs();
        let dt = self.plant.dt();
        let t_next = self.time() + dt;
        let (mut ref_q, mut ref_qd) = (vec![0.0; n], vec![0.0; n]);
        let plant_fault = self.watch_plant();
        let mut cmd = std::mem::replace(&mut self.cmd, Command::zeros(0));
        let (playing, by_policy, fault) = self.control(t_next, &mut ref_q, &mut ref_qd, &mut cmd);
        if let Some(f) = &fault {
            let measured = self.plant.state().positions.to_vec();
            self.enter_fault(f, measured, "the current pose");
        }
        if self.fault.is_some() {
            cmd.positions.copy_from_slice(&self.hold);
            cmd.velocities.iter_mut().for_each(|v| *v = 0.0);
        }
        let mut saturated = self.limit(&mut cmd, dt);
        self.plant.apply(&cmd)?;
        self.tick += 1;
        let effort = self.plant.efforts();
        saturated += effort
            .iter()
            .enumerate()
            .filter(|(d, t)| t.abs() >= self.model.pd(*d).max_torque - 1e-9)
            .count();
        self.last_command.copy_from_slice(&cmd.positions);
        let position = self.plant.state().positions.to_vec();
        let tracking_error = position
            .iter()
            .zip(&ref_q)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let reward = self.score_step(playing.as_ref(), &position, &ref_q, &ref_qd, by_policy);
        self.end_program_if_done();
        let (phase, request, sign, progress) = self.phase(playing);
        let record = TickRecord {
            tick: self.tick,
            time: self.time(),
            position,
            velocity: self.plant.state().velocities.to_vec(),
            effort,
            command: cmd.positions.clone(),
            command_velocity: cmd.velocities.clone(),
            reference: ref_q,
            tracking_error,
            saturated,
            inference_latency: self.latency,
            policy: by_policy,
            phase,
            request,
            sign,
            progress,
            reward,
            fault: plant_fault.or(fault),
        };
        self.cmd = cmd;
        Ok(record)
    }

    /// Samples the reference at `t_next` and asks the controller that plays it (the sign's
    /// policy, else retargeting) for a command. Returns the sign playing, whether a policy
    /// plays it, and a fault if the controller failed or its command is unusable.
    fn control(
        &mut self,
        t_next: f64,
        ref_q: &mut [f64],
        ref_qd: &mut [f64],
        cmd: &mut Command,
    ) -> (Option<(usize, String)>, bool, Option<String>) {
        let held = if self.fault.is_some() || self.holding {
            &self.hold
        } else {
            &self.idle
        };
        let reference = ProgramRef {
            program: self.program.as_ref(),
            held,
        };
        let playing = reference.sample(t_next, ref_q, ref_qd);
        // The sign's policy, if one plays the segment at t_next.
        let policy_here = self
            .program
            .as_ref()
            .and_then(|p| match Self::segment_at(p, t_next) {
                Some(Timed {
                    segment:
                        Segment::Sign {
                            index,
                            policy: Some(pol),
                            ..
                        },
                    start,
                    ..
                }) => Some(((p.id, *index), *start, Arc::clone(pol))),
                _ => None,
            });
        let by_policy = policy_here.is_some();
        if !by_policy {
            self.active = None;
        }
        if self.fault.is_some() {
            return (playing, by_policy, None);
        }
        let result = match policy_here {
            Some((key, start, pol)) => {
                let failed =
                    |e: &dyn std::fmt::Display| format!("policy of `{}`: {e}", pol.contract().sign);
                if self.active.as_ref().map(|a| a.0) != Some(key) {
                    let physics_hz = 1.0 / self.plant.dt();
                    match pol.controller(&self.model, physics_hz, start) {
                        Ok(c) => self.active = Some((key, c)),
                        Err(e) => return (playing, by_policy, Some(failed(&e))),
                    }
                }
                let (_, c) = self.active.as_mut().expect("set above");
                let timer = (self.measure_latency && c.acts_next()).then(Instant::now);
                let r = c.command(&self.plant.state(), &reference, t_next, cmd);
                if let Some(t0) = timer {
                    self.latency = t0.elapsed().as_secs_f64();
                }
                r.map_err(|e| failed(&e))
            }
            None => self
                .controller
                .command(&self.plant.state(), &reference, t_next, cmd)
                .map_err(|e| format!("controller `{}`: {e}", self.controller.name())),
        };
        let fault = result.err().or_else(|| self.check_command(cmd));
        (playing, by_policy, fault)
    }

    /// A robot plant: takes its first measured pose as the hold, and turns the plant's own
    /// faults (its watchdog) into the performer's, holding the last command. Returns such a
    /// fault, which the tick's record then carries as it does a controller's.
    fn watch_plant(&mut self) -> Option<String> {
        if self.plant.holds_until_asked() && !self.synced && self.plant.not_ready().is_none() {
            let measured = self.plant.state().positions.to_vec();
            self.last_command.copy_from_slice(&measured);
            self.hold = measured;
            self.holding = true;
            self.synced = true;
        }
        if self.fault.is_none() {
            if let Some(f) = self.plant.fault() {
                let last = self.last_command.clone();
                self.enter_fault(&f, last, "the last command");
                return Some(f);
            }
        }
        None
    }

    /// Holds `hold` and ends the request in progress with `fault` (`what` the hold is, for
    /// the log).
    fn enter_fault(&mut self, fault: &str, hold: Vec<f64>, what: &str) {
        tracing::error!("{fault}; holding {what}");
        self.hold = hold;
        self.fault = Some(fault.to_owned());
        if let Some(p) = self.program.take() {
            self.finished.push(Outcome {
                id: p.id,
                success: false,
                message: format!("fault: {fault}"),
                signs: p.scores,
                duration: self.time() - p.started,
            });
        }
    }

    /// Limits a command in position, then in how far a target may move in one step; returns
    /// how many joints were limited.
    fn limit(&self, cmd: &mut Command, dt: f64) -> usize {
        let mut saturated = 0;
        for (i, d) in self.model.dofs().iter().enumerate() {
            let mut c = d.clamp(cmd.positions[i]);
            let step = d.velocity * dt;
            c = c.clamp(self.last_command[i] - step, self.last_command[i] + step);
            if (c - cmd.positions[i]).abs() > 1e-12 {
                saturated += 1;
            }
            cmd.positions[i] = c;
            cmd.velocities[i] = cmd.velocities[i].clamp(-d.velocity, d.velocity);
        }
        saturated
    }

    /// Scores the step against the sign's reference while a sign plays, adding it to that
    /// sign's score.
    fn score_step(
        &mut self,
        playing: Option<&(usize, String)>,
        position: &[f64],
        ref_q: &[f64],
        ref_qd: &[f64],
        by_policy: bool,
    ) -> Option<f64> {
        let ((index, name), p) = (playing?, self.program.as_mut()?);
        let links = self.plant.link_poses();
        let state = BodyState {
            q: position,
            qd: self.plant.state().velocities,
            links: &links,
        };
        let r = self.reward.score(&state, ref_q, ref_qd).total;
        if p.scores.len() <= *index {
            p.scores.push(SignScore {
                sign: name.clone(),
                controller: if by_policy { "policy" } else { "retarget" }.into(),
                score: 0.0,
                steps: 0,
                mean_reward: 0.0,
            });
        }
        let s = &mut p.scores[*index];
        s.score += r;
        s.steps += 1;
        s.mean_reward = s.score / s.steps as f64;
        Some(r)
    }

    /// Ends the program when its last blend is done, with its outcome.
    fn end_program_if_done(&mut self) {
        match &self.program {
            Some(p) if self.time() >= p.end() - 1e-9 => {}
            _ => return,
        }
        let p = self.program.take().expect("checked");
        if p.id == 0 {
            // The return to idle after a fault answers no request.
            return;
        }
        let success = !p.stopping && p.scores.len() == p.total;
        let message = if success {
            let names: Vec<&str> = p.scores.iter().map(|s| s.sign.as_str()).collect();
            format!("performed {}", names.join(" "))
        } else {
            format!("stopped after {} of {} sign(s)", p.scores.len(), p.total)
        };
        self.finished.push(Outcome {
            id: p.id,
            success,
            message,
            signs: p.scores,
            duration: self.time() - p.started,
        });
    }

    /// The phase, request, sign and progress that the tick reports.
    #[allow(clippy::type_complexity)]
    fn phase(
        &self,
        playing: Option<(usize, String)>,
    ) -> (Phase, Option<u64>, Option<(usize, String)>, f64) {
        let Some(p) = &self.program else {
            let phase = if self.fault.is_some() {
                Phase::Fault
            } else {
                Phase::Idle
            };
            return (phase, None, None, 0.0);
        };
        let now = self.time();
        let span = (p.end() - p.started).max(1e-9);
        let progress = ((now - p.started) / span).clamp(0.0, 1.0);
        let phase = match Self::segment_at(p, now) {
            Some(Timed {
                segment: Segment::Sign { .. },
                ..
            }) => Phase::Signing,
            _ if p.stopping || now >= p.segments.last().map(|s| s.start).unwrap_or(now) => {
                Phase::Returning
            }
            _ => Phase::Blending,
        };
        (phase, Some(p.id), playing, progress)
    }

    fn check_command(&self, cmd: &Command) -> Option<String> {
        for (i, d) in self.model.dofs().iter().enumerate() {
            let (p, v) = (cmd.positions[i], cmd.velocities[i]);
            if !p.is_finite() || !v.is_finite() {
                return Some(format!(
                    "target for `{}` is not a number ({p}, {v})",
                    d.name
                ));
            }
            if p < d.lower - self.config.fault_margin || p > d.upper + self.config.fault_margin {
                return Some(format!(
                    "target {p:.3} for `{}` is far outside its limits [{}, {}]",
                    d.name, d.lower, d.upper
                ));
            }
        }
        None
    }

    /// Runs ticks until the current request ends (or `max_ticks` pass); returns the records.
    pub fn run_to_idle(&mut self, max_ticks: u64) -> Result<Vec<TickRecord>, PerformError> {
        let mut out = Vec::new();
        for _ in 0..max_ticks {
            out.push(self.tick()?);
            if self.program.is_none() {
                break;
            }
        }
        Ok(out)
    }
}

/// Errors of the performer itself (requests are refused with a [`Rejection`] instead).
#[derive(Debug, thiserror::Error)]
pub enum PerformError {
    /// Bad configuration.
    #[error("invalid perform config: {0}")]
    Config(#[from] crate::config::Invalid),
    /// The reward names links the body lacks.
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// The physics failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The plant refused a command.
    #[error(transparent)]
    Plant(#[from] PlantError),
}

#[cfg(test)]
mod tests;
