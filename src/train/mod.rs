//! Learning a sign: PPO on the imitation environment, one environment per core.
//!
//! [`train`] runs rollouts on worker threads (each its own simulator and seeded generator),
//! updates the agent (gradients of each minibatch split over the workers and summed in a
//! fixed order), and every `eval_every` updates scores the deterministic policy the way
//! retargeting is scored (2000 physics steps from phase 0), on each robot of [`eval_robots`].
//! The agent kept (the one exported) is the best on their mean among those that score at
//! least what retargeting does on every one of them ([`keeps`]); the untrained agent plays
//! retargeting exactly, so it is the fallback. Everything is seeded, so a run repeats exactly.

pub mod export;
pub mod mlp;
pub mod plot;
pub mod ppo;
pub use crate::rng;
pub mod seeds;
pub mod sign;
pub mod sweep;

use crate::config::TrainConfig;
use crate::imitation::env::{Env, PolicyController};
use crate::imitation::{evaluate, Retarget, Reward, RewardConfig};
use crate::model::Model;
use crate::motion::Clip;
use crate::sim::{Sim, SimConfig, SimError, Variation};
use ppo::{gae, loss_and_grads, Adam, Agent, AgentGrads, LossStats, Minibatch};
use rng::Rng;
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

/// Why training failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrainError {
    /// A setting is out of range.
    #[error("invalid training config: {0}")]
    Config(#[from] crate::config::Invalid),
    /// The environment could not be made.
    #[error(transparent)]
    Env(#[from] crate::imitation::env::EnvError),
    /// The physics failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The reward's links are not the body's.
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// An evaluation failed.
    #[error(transparent)]
    Evaluate(#[from] crate::imitation::ImitationError),
    /// The exported policy does not load back.
    #[error("the exported policy does not load back: {0}")]
    Export(#[from] crate::policy::PolicyError),
    /// A file could not be written.
    #[error(transparent)]
    File(#[from] crate::file::FileError),
}

/// Physics steps of every evaluation (the paper's 2000 at 240 Hz).
pub const EVAL_STEPS: usize = 2000;

/// One row of the learning curve.
#[derive(Clone, Debug, Serialize)]
pub struct CurvePoint {
    /// Update number.
    pub update: usize,
    /// Environment steps so far.
    pub timesteps: u64,
    /// Wall seconds so far.
    pub seconds: f64,
    /// Mean per-step reward over the rollout.
    pub mean_reward: f64,
    /// Deterministic score (2000 physics steps), when evaluated at this update.
    pub eval_score: Option<f64>,
    /// Losses of the last minibatch.
    pub policy_loss: f64,
    /// Value loss.
    pub value_loss: f64,
    /// Approximate KL.
    pub approx_kl: f64,
    /// Clip fraction.
    pub clip_fraction: f64,
    /// Mean action standard deviation.
    pub std: f64,
}

/// The result of a run.
pub struct Trained {
    /// The best agent found.
    pub agent: Agent,
    /// Its score.
    pub best_score: f64,
    /// Score of the untrained (initial) agent.
    pub initial_score: f64,
    /// Ideal retargeting's score on each robot of [`eval_robots`], what the agent kept was
    /// held to ([`keeps`]).
    pub retarget_scores: Vec<f64>,
    /// Update where the best was found (0: the initial agent).
    pub best_update: usize,
    /// Score of the agent after the last update.
    pub final_score: f64,
    /// Learning curve.
    pub curve: Vec<CurvePoint>,
    /// Environment steps taken.
    pub timesteps: u64,
    /// Wall seconds.
    pub seconds: f64,
    /// Of those, the seconds spent scoring the policy (the initial score and every
    /// evaluation).
    pub eval_seconds: f64,
}

struct Worker {
    env: Env,
    rng: Rng,
    obs: Vec<f32>,
}

struct Rollout {
    obs_raw: Vec<f32>,
    obs: Vec<f32>,
    actions: Vec<f32>,
    logp: Vec<f32>,
    values: Vec<f32>,
    rewards: Vec<f32>,
    ends: Vec<bool>,
    bootstrap: Vec<f32>,
}

/// Starts a new episode at a random physics step of the clip (reference-state
/// initialisation on the physics-step grid, where the environment reads the reference from its
/// table).
fn random_reset(w: &mut Worker) -> Result<(), SimError> {
    let k = w.rng.below(w.env.clip_steps());
    w.env.reset_to_step(k)?;
    w.env.observe(&mut w.obs);
    Ok(())
}

fn rollout(w: &mut Worker, agent: &Agent, n_steps: usize) -> Result<Rollout, SimError> {
    let (o, a) = (w.env.obs_size(), w.env.action_size());
    let mut r = Rollout {
        obs_raw: Vec::with_capacity(n_steps * o),
        obs: Vec::with_capacity(n_steps * o),
        actions: Vec::with_capacity(n_steps * a),
        logp: Vec::with_capacity(n_steps),
        values: Vec::with_capacity(n_steps + 1),
        rewards: Vec::with_capacity(n_steps),
        ends: Vec::with_capacity(n_steps),
        bootstrap: Vec::with_capacity(n_steps),
    };
    let mut z = vec![0.0f32; o];
    // Observations whose values are needed besides the steps' own: after each truncation
    // (to bootstrap from) and after the last step. All values are computed in one batch at
    // the end, where the weights are read once, not once per step.
    let (mut extra, mut extra_at) = (Vec::new(), Vec::new());
    for t in 0..n_steps {
        agent.normalizer.apply(&w.obs, &mut z);
        let (action, logp) = agent.sample(&z, &mut w.rng);
        let step = w.env.step(&action)?;
        r.obs_raw.extend_from_slice(&w.obs);
        r.obs.extend_from_slice(&z);
        r.actions.extend_from_slice(&action);
        r.logp.push(logp);
        r.rewards.push(step.reward as f32);
        w.env.observe(&mut w.obs);
        let end = step.terminated || step.truncated;
        r.ends.push(end);
        r.bootstrap.push(0.0);
        if step.truncated && !step.terminated {
            agent.normalizer.apply(&w.obs, &mut z);
            extra.extend_from_slice(&z);
            extra_at.push(t);
        }
        if end {
            random_reset(w)?;
        }
    }
    agent.normalizer.apply(&w.obs, &mut z);
    extra.extend_from_slice(&z);
    let mut batch = r.obs.clone();
    batch.extend_from_slice(&extra);
    let rows = n_steps + extra_at.len() + 1;
    let values = agent
        .value
        .forward(&batch, rows, &mut crate::train::mlp::Cache::default())
        .to_vec();
    r.values.extend_from_slice(&values[..n_steps]);
    for (i, &t) in extra_at.iter().enumerate() {
        r.bootstrap[t] = values[n_steps + i];
    }
    r.values.push(values[rows - 1]);
    Ok(r)
}

/// The training settings for `model`: `cfg`, and on a robot's body (one with a `servo`) its
/// history and domain randomisation from `cfg.robots`.
pub fn for_body(cfg: &TrainConfig, model: &Model) -> TrainConfig {
    let mut cfg = cfg.clone();
    if model.servo().is_some() {
        cfg.env.history = cfg.robots.history;
        cfg.env.action_scale = cfg.robots.action_scale;
        cfg.env.randomise = Some(cfg.robots.randomise.clone());
    }
    cfg
}

/// The robots a policy is scored on: the body as described, and for a robot's body also a
/// stiff one (3× the gains, commands 2 ms late) and a soft one (0.6×, 20 ms late), as
/// `benches/mujoco_robot.py`'s profiles, and a kinematic one (a 20 ms lag, as the mock
/// robot's in `benches/robot_matrix.py`), so that the policy kept is the one best across them.
pub fn eval_robots(model: &Model) -> Vec<(&'static str, Variation)> {
    let n = model.ndofs();
    let mut robots = vec![("described", Variation::none(n))];
    if model.servo().is_some() {
        for (name, gain, latency) in [("stiff", 3.0, 0.002), ("soft", 0.6, 0.02)] {
            let mut v = Variation::none(n);
            v.kp.fill(gain);
            v.kd.fill(gain);
            v.command_latency_s = Some(latency);
            robots.push((name, v));
        }
        let mut lag = Variation::none(n);
        lag.kinematic_lag_s = Some(0.02);
        robots.push(("lag", lag));
    }
    robots
}

/// The score of `controller` on each of `robots` (see [`eval_robots`]), in their order.
pub fn scores_on(
    sim: &mut Sim,
    robots: &[(&str, Variation)],
    clip: &Clip,
    controller: &mut dyn crate::imitation::Controller,
    reward: &Reward,
) -> Result<Vec<f64>, TrainError> {
    let each = |(_, v): &(&str, Variation)| -> Result<f64, TrainError> {
        sim.vary(v)?;
        Ok(evaluate(sim, clip, controller, reward, EVAL_STEPS)?.score)
    };
    robots.iter().map(each).collect()
}

fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// Whether an agent scoring `scores` on the evaluation robots replaces the best so far (of
/// mean `best`): it must beat that mean and lose to retargeting (`retarget`) on none of
/// them, so that what is kept is never worse than playing the reference on any robot
/// training knows of (a policy that helps a soft robot by hurting a stiff one is not kept).
pub fn keeps(scores: &[f64], retarget: &[f64], best: f64) -> bool {
    mean(scores) > best && scores.iter().zip(retarget).all(|(s, r)| s >= r)
}

/// Trains a policy to imitate `clip`; `progress` is called after every update.
pub fn train(
    model: &Arc<Model>,
    sim_config: &SimConfig,
    reward_config: &RewardConfig,
    clip: &Clip,
    cfg: &TrainConfig,
    mut progress: impl FnMut(&CurvePoint),
) -> Result<Trained, TrainError> {
    cfg.validate()?;
    let cfg = &for_body(cfg, model);
    let started = Instant::now();
    let mut rng = Rng::new(cfg.seed);
    let make_env = || -> Result<Env, TrainError> {
        let sim = Sim::new(model, sim_config)?;
        let reward = Reward::new(model, reward_config)?;
        Ok(Env::new(sim, clip.clone(), reward, cfg.env.clone())?)
    };
    let probe = make_env()?;
    let (obs_n, act_n) = (probe.obs_size(), probe.action_size());
    drop(probe);
    let mut agent = Agent::new(obs_n, act_n, &cfg.ppo, &mut rng);
    let duration = clip.duration();
    let mut workers = (0..cfg.n_envs)
        .map(|i| {
            let mut w = Worker {
                env: make_env()?,
                rng: Rng::new(cfg.seed.wrapping_mul(1_000_003).wrapping_add(1 + i as u64)),
                obs: vec![0.0; obs_n],
            };
            w.env
                .seed(cfg.seed.wrapping_mul(7_000_003).wrapping_add(1 + i as u64));
            random_reset(&mut w)?;
            Ok(w)
        })
        .collect::<Result<Vec<_>, TrainError>>()?;
    let mut eval_sim = Sim::new(model, sim_config)?;
    let eval_reward = Reward::new(model, reward_config)?;
    let robots = eval_robots(model);
    let mut eval_seconds = 0.0;
    let mut retarget_controller = Retarget::for_body(&cfg.env.base, model);
    let retarget = scores_on(
        &mut eval_sim,
        &robots,
        clip,
        &mut retarget_controller,
        &eval_reward,
    )?;
    let mut score = |agent: &Agent| -> Result<Vec<f64>, TrainError> {
        let t = Instant::now();
        let actor = |o: &[f32], a: &mut [f32]| agent.act_deterministic(o, a);
        let mut c =
            PolicyController::new(actor, &cfg.env, model, sim_config.physics_hz, duration, 0.0)?;
        let s = scores_on(&mut eval_sim, &robots, clip, &mut c, &eval_reward)?;
        eval_seconds += t.elapsed().as_secs_f64();
        Ok(s)
    };
    let collect = |workers: &mut Vec<Worker>, agent: &Agent| -> Result<Vec<Rollout>, TrainError> {
        let results: Vec<Result<Rollout, SimError>> = std::thread::scope(|s| {
            let handles: Vec<_> = workers
                .iter_mut()
                .map(|w| s.spawn(move || rollout(w, agent, cfg.ppo.n_steps)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("worker thread"))
                .collect()
        });
        Ok(results.into_iter().collect::<Result<_, _>>()?)
    };
    let per_update = (cfg.ppo.n_steps * cfg.n_envs) as u64;
    // One rollout of the initial policy only to start the observation statistics, so the
    // first gradients see normalised inputs; its samples count.
    let warm = collect(&mut workers, &agent)?;
    warm_start(&mut agent, &warm, cfg.ppo.gamma);
    let mut timesteps = per_update;
    let initial_score = mean(&score(&agent)?);
    let mut best = (initial_score, agent.clone(), 0usize);
    let mut adam = Adam::new(agent.policy.len() + agent.value.len() + act_n);
    let mut curve = Vec::new();
    // Never more samples than asked for: the warm-up rollout and whole updates that fit.
    let updates = (cfg.total_timesteps / per_update).saturating_sub(1).max(1) as usize;
    for update in 1..=updates {
        let snapshot = agent.clone();
        let rollouts = collect(&mut workers, &snapshot)?;
        timesteps += per_update;
        let (data, advantages, returns) = flatten(&rollouts, &cfg.ppo);
        let rows = data.logp.len();
        let mean_reward = data.rewards.iter().map(|x| *x as f64).sum::<f64>() / rows as f64;
        let last = optimise(
            &mut agent,
            &mut adam,
            &mut rng,
            (&data, &advantages, &returns),
            cfg,
            (obs_n, act_n),
        );
        // Statistics of this rollout's raw observations, for the next one.
        agent.normalizer.update(&data.obs_raw, rows);
        let eval_score = if update % cfg.eval_every == 0 || update == updates {
            let s = score(&agent)?;
            if keeps(&s, &retarget, best.0) {
                best = (mean(&s), agent.clone(), update);
            }
            Some(mean(&s))
        } else {
            None
        };
        let point = CurvePoint {
            update,
            timesteps,
            seconds: started.elapsed().as_secs_f64(),
            mean_reward,
            eval_score,
            policy_loss: last.policy,
            value_loss: last.value,
            approx_kl: last.approx_kl,
            clip_fraction: last.clip_fraction,
            std: agent.log_std.iter().map(|l| (*l as f64).exp()).sum::<f64>() / act_n as f64,
        };
        progress(&point);
        curve.push(point);
    }
    Ok(Trained {
        agent: best.1,
        best_score: best.0,
        initial_score,
        retarget_scores: retarget,
        best_update: best.2,
        final_score: curve
            .last()
            .and_then(|p: &CurvePoint| p.eval_score)
            .unwrap_or(initial_score),
        curve,
        timesteps,
        seconds: started.elapsed().as_secs_f64(),
        eval_seconds,
    })
}

/// Starts the observation statistics from the initial policy's rollout, so the first
/// gradients see normalised inputs, and the value head at the return of always earning the
/// mean reward: the value loss then starts near the small variations that carry the
/// advantages, not at ~(1/(1-γ))².
fn warm_start(agent: &mut Agent, warm: &[Rollout], gamma: f64) {
    let (mut sum, mut rows) = (0.0, 0usize);
    for r in warm {
        agent.normalizer.update(&r.obs_raw, r.logp.len());
        sum += r.rewards.iter().map(|x| *x as f64).sum::<f64>();
        rows += r.rewards.len();
    }
    let mean_reward = sum / rows.max(1) as f64;
    agent.value.layers.last_mut().expect("layers").b[0] = (mean_reward / (1.0 - gamma)) as f32;
}

/// The workers' rollouts as one batch, with advantages and returns computed per worker.
fn flatten(rollouts: &[Rollout], ppo: &crate::config::PpoConfig) -> (Rollout, Vec<f32>, Vec<f32>) {
    let mut data = Rollout {
        obs_raw: Vec::new(),
        obs: Vec::new(),
        actions: Vec::new(),
        logp: Vec::new(),
        values: Vec::new(),
        rewards: Vec::new(),
        ends: Vec::new(),
        bootstrap: Vec::new(),
    };
    let mut advantages = Vec::new();
    let mut returns = Vec::new();
    for r in rollouts {
        let (adv, ret) = gae(
            &r.rewards,
            &r.values,
            &r.ends,
            &r.bootstrap,
            ppo.gamma,
            ppo.gae_lambda,
        );
        advantages.extend(adv);
        returns.extend(ret);
        data.obs_raw.extend_from_slice(&r.obs_raw);
        data.obs.extend_from_slice(&r.obs);
        data.actions.extend_from_slice(&r.actions);
        data.logp.extend_from_slice(&r.logp);
        data.rewards.extend_from_slice(&r.rewards);
    }
    (data, advantages, returns)
}

/// PPO's epochs over one batch: shuffled minibatches, each one Adam step, stopping early
/// when the mean KL passes 1.5 × `target_kl`. Returns the last minibatch's statistics.
fn optimise(
    agent: &mut Agent,
    adam: &mut Adam,
    rng: &mut Rng,
    (data, advantages, returns): (&Rollout, &[f32], &[f32]),
    cfg: &TrainConfig,
    (obs_n, act_n): (usize, usize),
) -> LossStats {
    let rows = data.logp.len();
    let mut last = LossStats::default();
    let mut order: Vec<usize> = (0..rows).collect();
    for _ in 0..cfg.ppo.n_epochs {
        rng.shuffle(&mut order);
        let mut kl_sum = 0.0;
        let mut batches = 0;
        for chunk in order.chunks(cfg.ppo.batch_size) {
            let mb = gather(data, advantages, returns, chunk, obs_n, act_n);
            let (stats, mut grads) = minibatch_grads(agent, &mb, chunk.len(), cfg, (obs_n, act_n));
            ppo::apply(agent, &mut grads, adam, &cfg.ppo);
            kl_sum += stats.approx_kl;
            batches += 1;
            last = stats;
        }
        if let Some(target) = cfg.ppo.target_kl {
            if kl_sum / batches.max(1) as f64 > 1.5 * target {
                break;
            }
        }
    }
    last
}

/// The loss and gradients of one minibatch, computed in `n_envs` parts on as many threads
/// and summed in a fixed order, so a run repeats exactly.
fn minibatch_grads(
    agent: &Agent,
    mb: &Gathered,
    rows: usize,
    cfg: &TrainConfig,
    (obs_n, act_n): (usize, usize),
) -> (LossStats, AgentGrads) {
    let parts = cfg.n_envs.min(rows).max(1);
    let per = rows.div_ceil(parts);
    let results: Vec<(LossStats, AgentGrads)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..parts)
            .map(|p| {
                let (lo, hi) = (p * per, ((p + 1) * per).min(rows));
                let ppo = &cfg.ppo;
                s.spawn(move || {
                    let part = Minibatch {
                        obs: &mb.0[lo * obs_n..hi * obs_n],
                        actions: &mb.1[lo * act_n..hi * act_n],
                        old_logp: &mb.2[lo..hi],
                        advantages: &mb.3[lo..hi],
                        returns: &mb.4[lo..hi],
                        rows: hi - lo,
                    };
                    loss_and_grads(agent, ppo, &part, rows)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("gradient thread"))
            .collect()
    });
    let mut grads = AgentGrads::zeros(agent);
    let mut stats = LossStats::default();
    for (st, g) in &results {
        grads.add(g);
        stats.policy += st.policy;
        stats.value += st.value;
        stats.approx_kl += st.approx_kl;
        stats.clip_fraction += st.clip_fraction;
        stats.entropy = st.entropy;
    }
    (stats, grads)
}

type Gathered = (Vec<f32>, Vec<f32>, Vec<f32>, Vec<f32>, Vec<f32>);

/// The rows `idx` of the rollout, advantages normalised over them.
fn gather(
    d: &Rollout,
    adv: &[f32],
    ret: &[f32],
    idx: &[usize],
    obs_n: usize,
    act_n: usize,
) -> Gathered {
    let mut o = Vec::with_capacity(idx.len() * obs_n);
    let mut a = Vec::with_capacity(idx.len() * act_n);
    let (mut lp, mut ad, mut rt) = (Vec::new(), Vec::new(), Vec::new());
    for &i in idx {
        o.extend_from_slice(&d.obs[i * obs_n..(i + 1) * obs_n]);
        a.extend_from_slice(&d.actions[i * act_n..(i + 1) * act_n]);
        lp.push(d.logp[i]);
        ad.push(adv[i]);
        rt.push(ret[i]);
    }
    let mean = ad.iter().map(|x| *x as f64).sum::<f64>() / ad.len() as f64;
    let var = ad.iter().map(|x| (*x as f64 - mean).powi(2)).sum::<f64>() / ad.len() as f64;
    let sd = var.sqrt() + 1e-8;
    ad.iter_mut()
        .for_each(|x| *x = ((*x as f64 - mean) / sd) as f32);
    (o, a, lp, ad, rt)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{NetArch, PpoConfig};
    use crate::motion::demo;

    #[test]
    fn an_agent_is_kept_only_if_it_loses_to_retargeting_on_no_robot() {
        let retarget = [1800.0, 1940.0, 1550.0, 1985.0];
        // Better on the mean and on every robot.
        assert!(keeps(&[1810.0, 1941.0, 1600.0, 1985.0], &retarget, 1818.0));
        // Better on the mean by far, but behind on the stiffest robot.
        assert!(!keeps(&[1900.0, 1930.0, 1750.0, 1985.0], &retarget, 1818.0));
        // On every robot at least retargeting, but not better than the best so far.
        assert!(!keeps(&[1800.0, 1940.0, 1560.0, 1985.0], &retarget, 1825.0));
    }

    fn tiny(seed: u64) -> TrainConfig {
        TrainConfig {
            total_timesteps: 4 * 128 * 2,
            seed,
            eval_every: 1,
            ppo: PpoConfig {
                n_steps: 128,
                batch_size: 64,
                n_epochs: 2,
                net_arch: NetArch {
                    pi: vec![16],
                    vf: vec![16],
                },
                action_head_gain: 0.01,
                ..PpoConfig::default()
            },
            ..TrainConfig::default()
        }
    }

    #[test]
    fn a_seed_repeats_a_run_exactly_and_another_seed_does_not() {
        let model = std::sync::Arc::new(Model::signbot());
        let clip = demo::wave(&model);
        let run = |seed| {
            train(
                &model,
                &SimConfig::default(),
                &RewardConfig::default(),
                &clip,
                &tiny(seed),
                |_| {},
            )
            .unwrap()
        };
        let (a, b, c) = (run(3), run(3), run(4));
        assert_eq!(a.agent.policy, b.agent.policy);
        assert_eq!(a.agent.log_std, b.agent.log_std);
        let scores = |t: &Trained| {
            t.curve
                .iter()
                .map(|p| (p.mean_reward, p.eval_score))
                .collect::<Vec<_>>()
        };
        assert_eq!(scores(&a), scores(&b));
        assert_ne!(scores(&a), scores(&c));
        // Never more samples than asked for; the curve has one row per update.
        assert_eq!(a.timesteps, 4 * 128 * 2);
        assert_eq!(a.curve.len(), 3);
    }

    #[test]
    fn bad_settings_are_refused_by_name() {
        let mut c = TrainConfig::default();
        c.ppo.learning_rate = -1.0;
        assert_eq!(c.validate().unwrap_err().field, "train.ppo.learning_rate");
        let c = TrainConfig {
            n_envs: 0,
            ..TrainConfig::default()
        };
        assert_eq!(c.validate().unwrap_err().field, "train.n_envs");
        let mut c = TrainConfig::default();
        c.env.policy_hz = -30.0;
        let model = std::sync::Arc::new(Model::signbot());
        let clip = demo::wave(&model);
        let e = train(
            &model,
            &SimConfig::default(),
            &RewardConfig::default(),
            &clip,
            &c,
            |_| {},
        );
        assert!(e.err().unwrap().to_string().contains("policy_hz"));
    }
}
