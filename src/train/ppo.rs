//! Proximal Policy Optimization with stable-baselines3's semantics.
//!
//! - Gaussian policy: an MLP gives the mean, a learned state-independent `log_std` the spread.
//! - Separate value MLP. Orthogonal init (gain √2 hidden, 0.01 action head, 1 value head).
//! - Rollouts of `n_steps` per environment, one environment per worker thread, GAE(λ).
//! - `n_epochs` passes of shuffled minibatches of `batch_size`; advantages normalised per
//!   minibatch; clipped surrogate, value loss `vf_coef·MSE`, entropy bonus `ent_coef`;
//!   global gradient clipping at `max_grad_norm`; Adam (ε 1e-5); optional `target_kl` stop.
//! - Observations normalised by running mean and variance (clipped to ±10), updated from the
//!   rollouts; the network sees normalised observations.
//! - Gradients of each minibatch are computed by the workers in parallel on halves of it and
//!   summed in a fixed order, so a run is reproducible for a seed.

use super::mlp::{Cache, Grads, Mlp};
use super::rng::Rng;
use crate::config::PpoConfig;
use serde::{Deserialize, Serialize};

/// Running mean and variance of observations (stable-baselines' VecNormalize, obs only).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Normalizer {
    /// Mean.
    pub mean: Vec<f64>,
    /// Variance.
    pub var: Vec<f64>,
    /// Samples seen (starts at a tiny value, as stable-baselines does).
    pub count: f64,
    /// Clip of the normalised values.
    pub clip: f64,
}

impl Normalizer {
    /// ε added to the variance.
    pub const EPS: f64 = 1e-8;

    /// For observations of `n` values.
    pub fn new(n: usize) -> Self {
        Normalizer {
            mean: vec![0.0; n],
            var: vec![1.0; n],
            count: 1e-4,
            clip: 10.0,
        }
    }

    /// Folds a batch (`rows × n`) into the statistics (parallel-variance formula).
    pub fn update(&mut self, batch: &[f32], rows: usize) {
        let n = self.mean.len();
        if rows == 0 {
            return;
        }
        let mut m = vec![0.0; n];
        for r in batch.chunks_exact(n).take(rows) {
            for (a, x) in m.iter_mut().zip(r) {
                *a += *x as f64;
            }
        }
        m.iter_mut().for_each(|a| *a /= rows as f64);
        let mut v = vec![0.0; n];
        for r in batch.chunks_exact(n).take(rows) {
            for ((a, x), mu) in v.iter_mut().zip(r).zip(&m) {
                *a += (*x as f64 - mu).powi(2);
            }
        }
        v.iter_mut().for_each(|a| *a /= rows as f64);
        let (c, b) = (self.count, rows as f64);
        let total = c + b;
        for i in 0..n {
            let delta = m[i] - self.mean[i];
            let m2 = self.var[i] * c + v[i] * b + delta * delta * c * b / total;
            self.mean[i] += delta * b / total;
            self.var[i] = m2 / total;
        }
        self.count = total;
    }

    /// The normalisation as `(x - mean) * inv_std` in f32, the form the ONNX graph computes.
    pub fn affine(&self) -> (Vec<f32>, Vec<f32>) {
        let mean = self.mean.iter().map(|m| *m as f32).collect();
        let inv = self
            .var
            .iter()
            .map(|v| (1.0 / (v + Self::EPS).sqrt()) as f32)
            .collect();
        (mean, inv)
    }

    /// Normalises `x` into `out`, in f32 exactly as the exported graph does.
    pub fn apply(&self, x: &[f32], out: &mut [f32]) {
        let clip = self.clip as f32;
        for i in 0..x.len() {
            let mean = self.mean[i] as f32;
            let inv = (1.0 / (self.var[i] + Self::EPS).sqrt()) as f32;
            out[i] = ((x[i] - mean) * inv).clamp(-clip, clip);
        }
    }
}

/// Adam with stable-baselines' ε.
#[derive(Clone, Debug)]
pub struct Adam {
    m: Vec<f32>,
    v: Vec<f32>,
    t: i32,
}

impl Adam {
    /// For `n` parameters.
    pub fn new(n: usize) -> Self {
        Adam {
            m: vec![0.0; n],
            v: vec![0.0; n],
            t: 0,
        }
    }

    /// One step on the parameter blocks `params`, each with its gradients (same order every
    /// call). Each block runs as one slice loop, which the compiler vectorises; every element
    /// is computed as a scalar loop would.
    pub fn step<'a>(&mut self, lr: f64, params: impl Iterator<Item = (&'a mut [f32], &'a [f32])>) {
        let (b1, b2, eps) = (0.9f32, 0.999f32, 1e-5f32);
        self.t += 1;
        let c1 = 1.0 - b1.powi(self.t);
        let c2 = 1.0 - b2.powi(self.t);
        let lr = lr as f32;
        let mut at = 0;
        for (p, g) in params {
            let n = p.len();
            let (m, v) = (&mut self.m[at..at + n], &mut self.v[at..at + n]);
            for (((p, &g), m), v) in p.iter_mut().zip(&g[..n]).zip(m).zip(v) {
                *m = b1 * *m + (1.0 - b1) * g;
                *v = b2 * *v + (1.0 - b2) * g * g;
                let mh = *m / c1;
                let vh = *v / c2;
                *p -= lr * mh / (vh.sqrt() + eps);
            }
            at += n;
        }
    }
}

/// The learner: policy and value networks, log std, optimisers, normaliser.
#[derive(Clone, Debug)]
pub struct Agent {
    /// Mean of the action.
    pub policy: Mlp,
    /// State value.
    pub value: Mlp,
    /// Log standard deviation per action.
    pub log_std: Vec<f32>,
    /// Observation statistics.
    pub normalizer: Normalizer,
}

impl Agent {
    /// A fresh agent.
    pub fn new(obs: usize, act: usize, cfg: &PpoConfig, rng: &mut Rng) -> Self {
        let sizes = |hidden: &[usize], out: usize| {
            let mut v = vec![obs];
            v.extend(hidden);
            v.push(out);
            v
        };
        Agent {
            policy: Mlp::new(
                &sizes(&cfg.net_arch.pi, act),
                cfg.ortho_init,
                cfg.action_head_gain,
                rng,
            ),
            value: Mlp::new(&sizes(&cfg.net_arch.vf, 1), cfg.ortho_init, 1.0, rng),
            log_std: vec![cfg.log_std_init as f32; act],
            normalizer: Normalizer::new(obs),
        }
    }

    /// The deterministic action (the mean) for a raw observation.
    pub fn act_deterministic(&self, obs: &[f32], out: &mut [f32]) {
        let mut z = vec![0.0; obs.len()];
        self.normalizer.apply(obs, &mut z);
        out.copy_from_slice(&self.policy.run(&z));
    }

    /// Samples an action for a normalised observation; returns (action, log prob).
    pub fn sample(&self, z: &[f32], rng: &mut Rng) -> (Vec<f32>, f32) {
        let mu = self.policy.run(z);
        let mut a = vec![0.0; mu.len()];
        let mut logp = 0.0f64;
        for i in 0..mu.len() {
            let s = self.log_std[i].exp();
            let e = rng.normal();
            a[i] = mu[i] + s * e as f32;
            logp += -0.5 * e * e - self.log_std[i] as f64 - 0.5 * (std::f64::consts::TAU).ln();
        }
        (a, logp as f32)
    }
}

/// One minibatch's data, normalised observations.
pub struct Minibatch<'a> {
    /// Observations (`rows × obs`).
    pub obs: &'a [f32],
    /// Actions taken.
    pub actions: &'a [f32],
    /// Log probabilities at collection.
    pub old_logp: &'a [f32],
    /// Advantages (already normalised).
    pub advantages: &'a [f32],
    /// Value targets.
    pub returns: &'a [f32],
    /// Rows.
    pub rows: usize,
}

/// Loss statistics of one minibatch.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LossStats {
    /// Clipped surrogate loss.
    pub policy: f64,
    /// Value MSE.
    pub value: f64,
    /// Mean entropy.
    pub entropy: f64,
    /// Approximate KL (stable-baselines' estimator).
    pub approx_kl: f64,
    /// Fraction of rows where the ratio was clipped.
    pub clip_fraction: f64,
}

/// Gradients of the PPO loss for one (part of a) minibatch, scaled by `1/total_rows` so
/// parts can be summed.
pub struct AgentGrads {
    /// Policy network.
    pub policy: Grads,
    /// Value network.
    pub value: Grads,
    /// Log std.
    pub log_std: Vec<f32>,
}

impl AgentGrads {
    /// Zero gradients for `agent`.
    pub fn zeros(agent: &Agent) -> Self {
        AgentGrads {
            policy: Grads::zeros(&agent.policy),
            value: Grads::zeros(&agent.value),
            log_std: vec![0.0; agent.log_std.len()],
        }
    }

    /// Adds `o`.
    pub fn add(&mut self, o: &AgentGrads) {
        self.policy.add(&o.policy);
        self.value.add(&o.value);
        self.log_std
            .iter_mut()
            .zip(&o.log_std)
            .for_each(|(a, b)| *a += b);
    }
}

/// The PPO loss and its gradients on `mb`, each row weighted `1/total_rows`.
pub fn loss_and_grads(
    agent: &Agent,
    cfg: &PpoConfig,
    mb: &Minibatch,
    total_rows: usize,
) -> (LossStats, AgentGrads) {
    let act = agent.log_std.len();
    let w = 1.0 / total_rows as f64;
    let mut pc = Cache::default();
    let mu = agent.policy.forward(mb.obs, mb.rows, &mut pc).to_vec();
    let mut vc = Cache::default();
    let v = agent.value.forward(mb.obs, mb.rows, &mut vc).to_vec();
    let mut dmu = vec![0.0f32; mb.rows * act];
    let mut dv = vec![0.0f32; mb.rows];
    let mut dlog_std = vec![0.0f64; act];
    let mut st = LossStats::default();
    let eps = cfg.clip_range;
    let half_log_2pi = 0.5 * std::f64::consts::TAU.ln();
    let sigma: Vec<f64> = agent.log_std.iter().map(|l| (*l as f64).exp()).collect();
    for r in 0..mb.rows {
        let mut logp = 0.0f64;
        for i in 0..act {
            let s = sigma[i];
            let z = (mb.actions[r * act + i] as f64 - mu[r * act + i] as f64) / s;
            logp += -0.5 * z * z - agent.log_std[i] as f64 - half_log_2pi;
        }
        let log_ratio = logp - mb.old_logp[r] as f64;
        let ratio = log_ratio.exp();
        let adv = mb.advantages[r] as f64;
        let unclipped = ratio * adv;
        let clipped = ratio.clamp(1.0 - eps, 1.0 + eps) * adv;
        st.policy += -unclipped.min(clipped) * w;
        st.approx_kl += ((ratio - 1.0) - log_ratio) * w;
        if (ratio - 1.0).abs() > eps {
            st.clip_fraction += w;
        }
        // The gradient flows only where the unclipped term is the minimum.
        if unclipped <= clipped {
            let g = -adv * ratio * w; // d(loss)/d(logp)
            for i in 0..act {
                let s = sigma[i];
                let diff = mb.actions[r * act + i] as f64 - mu[r * act + i] as f64;
                dmu[r * act + i] += (g * diff / (s * s)) as f32;
                dlog_std[i] += g * (diff * diff / (s * s) - 1.0);
            }
        }
        let err = v[r] as f64 - mb.returns[r] as f64;
        st.value += err * err * w;
        dv[r] = (cfg.vf_coef * 2.0 * err * w) as f32;
    }
    // Entropy of a diagonal Gaussian: Σ log σ + const; the loss is −ent_coef·H.
    let entropy: f64 = agent
        .log_std
        .iter()
        .map(|l| *l as f64 + 0.5 + half_log_2pi)
        .sum();
    st.entropy = entropy;
    let part = mb.rows as f64 * w;
    for d in dlog_std.iter_mut() {
        *d -= cfg.ent_coef * part;
    }
    let mut grads = AgentGrads::zeros(agent);
    agent.policy.backward(&pc, &dmu, &mut grads.policy);
    agent.value.backward(&vc, &dv, &mut grads.value);
    grads.log_std = dlog_std.iter().map(|d| *d as f32).collect();
    (st, grads)
}

/// Total loss (for gradient checks): policy + vf_coef·value − ent_coef·entropy.
pub fn total_loss(agent: &Agent, cfg: &PpoConfig, mb: &Minibatch) -> f64 {
    let (st, _) = loss_and_grads(agent, cfg, mb, mb.rows);
    st.policy + cfg.vf_coef * st.value - cfg.ent_coef * st.entropy
}

/// Clips the global norm of `g` to `max` and applies one Adam step to `agent`.
pub fn apply(agent: &mut Agent, g: &mut AgentGrads, adam: &mut Adam, cfg: &PpoConfig) -> f64 {
    let norm = (g.policy.norm_squared()
        + g.value.norm_squared()
        + g.log_std.iter().map(|x| (*x as f64).powi(2)).sum::<f64>())
    .sqrt();
    if norm > cfg.max_grad_norm {
        let s = (cfg.max_grad_norm / (norm + 1e-6)) as f32;
        g.policy.scale(s);
        g.value.scale(s);
        g.log_std.iter_mut().for_each(|x| *x *= s);
    }
    let Agent {
        policy,
        value,
        log_std,
        ..
    } = agent;
    let params = policy
        .params_mut(&g.policy)
        .chain(value.params_mut(&g.value))
        .chain(std::iter::once((&mut log_std[..], &g.log_std[..])));
    adam.step(cfg.learning_rate, params);
    norm
}

/// Generalised advantage estimates and returns for one environment's rollout.
/// `values` has one extra entry: the value after the last step (bootstrap). `ends[t]` is
/// true where step t ended its episode; `bootstrap[t]` holds the value to bootstrap from
/// when it ended by truncation (0 when it terminated).
pub fn gae(
    rewards: &[f32],
    values: &[f32],
    ends: &[bool],
    bootstrap: &[f32],
    gamma: f64,
    lambda: f64,
) -> (Vec<f32>, Vec<f32>) {
    let n = rewards.len();
    let mut adv = vec![0.0f32; n];
    let mut last = 0.0f64;
    for t in (0..n).rev() {
        let next_value = if ends[t] {
            bootstrap[t] as f64
        } else {
            values[t + 1] as f64
        };
        let delta = rewards[t] as f64 + gamma * next_value - values[t] as f64;
        let carry = if ends[t] { 0.0 } else { last };
        last = delta + gamma * lambda * carry;
        adv[t] = last as f32;
    }
    let returns = adv.iter().zip(values).map(|(a, v)| a + v).collect();
    (adv, returns)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loss_gradients_match_finite_differences() {
        use crate::config::NetArch;
        let mut rng = Rng::new(11);
        let cfg = PpoConfig {
            net_arch: NetArch {
                pi: vec![6],
                vf: vec![5],
            },
            ent_coef: 0.01,
            ortho_init: false,
            log_std_init: -0.5,
            ..PpoConfig::default()
        };
        let (obs, act, rows) = (4, 3, 6);
        let mut agent = Agent::new(obs, act, &cfg, &mut rng);
        let o: Vec<f32> = (0..rows * obs).map(|_| rng.normal() as f32).collect();
        let a: Vec<f32> = (0..rows * act).map(|_| rng.normal() as f32 * 0.5).collect();
        // Old log probs close to the current ones, so most rows are inside the clip range.
        let old: Vec<f32> = (0..rows)
            .map(|r| {
                let mu = agent.policy.run(&o[r * obs..(r + 1) * obs]);
                let mut lp = 0.0;
                for i in 0..act {
                    let s = agent.log_std[i].exp();
                    let z = (a[r * act + i] - mu[i]) / s;
                    lp += -0.5 * z * z - agent.log_std[i] - 0.5 * std::f32::consts::TAU.ln();
                }
                lp + 0.05 * rng.normal() as f32
            })
            .collect();
        let adv: Vec<f32> = (0..rows).map(|_| rng.normal() as f32).collect();
        let ret: Vec<f32> = (0..rows).map(|_| rng.normal() as f32).collect();
        let mb = Minibatch {
            obs: &o,
            actions: &a,
            old_logp: &old,
            advantages: &adv,
            returns: &ret,
            rows,
        };
        let (_, g) = loss_and_grads(&agent, &cfg, &mb, rows);
        let h = 1e-2f32;
        let mut worst: f64 = 0.0;
        // Check every log std and a sample of the network weights.
        let mut check = |agent: &mut Agent, get: &dyn Fn(&mut Agent) -> &mut f32, analytic: f32| {
            *get(agent) += h;
            let up = total_loss(agent, &cfg, &mb);
            *get(agent) -= 2.0 * h;
            let down = total_loss(agent, &cfg, &mb);
            *get(agent) += h;
            let numeric = (up - down) / (2.0 * h as f64);
            let err = (numeric - analytic as f64).abs()
                / (1e-3 + numeric.abs().max(analytic.abs() as f64));
            worst = worst.max(err);
        };
        for i in 0..act {
            check(&mut agent, &move |ag| &mut ag.log_std[i], g.log_std[i]);
        }
        for k in [0, 3, 7, 11] {
            check(
                &mut agent,
                &move |ag| &mut ag.policy.layers[0].w[k],
                g.policy.layers[0].0[k],
            );
            check(
                &mut agent,
                &move |ag| &mut ag.value.layers[0].w[k],
                g.value.layers[0].0[k],
            );
        }
        for k in 0..act {
            check(
                &mut agent,
                &move |ag| &mut ag.policy.layers[1].b[k],
                g.policy.layers[1].1[k],
            );
        }
        check(
            &mut agent,
            &|ag| &mut ag.value.layers[1].b[0],
            g.value.layers[1].1[0],
        );
        assert!(worst < 3e-2, "worst relative error {worst}");
    }

    #[test]
    fn gae_matches_a_hand_computation() {
        // Two steps, the second ends by truncation with bootstrap value 2.
        let (adv, ret) = gae(
            &[1.0, 1.0],
            &[0.5, 0.5, 9.0],
            &[false, true],
            &[0.0, 2.0],
            0.9,
            0.8,
        );
        let d1 = 1.0 + 0.9 * 2.0 - 0.5;
        let d0 = 1.0 + 0.9 * 0.5 - 0.5;
        assert!((adv[1] as f64 - d1).abs() < 1e-6);
        assert!((adv[0] as f64 - (d0 + 0.9 * 0.8 * d1)).abs() < 1e-6);
        assert!((ret[0] - (adv[0] + 0.5)).abs() < 1e-6);
    }

    #[test]
    fn normalizer_tracks_mean_and_variance() {
        let mut n = Normalizer::new(1);
        let mut rng = Rng::new(5);
        for _ in 0..50 {
            let b: Vec<f32> = (0..100)
                .map(|_| (3.0 + 2.0 * rng.normal()) as f32)
                .collect();
            n.update(&b, 100);
        }
        assert!(
            (n.mean[0] - 3.0).abs() < 0.1 && (n.var[0] - 4.0).abs() < 0.3,
            "{n:?}"
        );
        let mut out = [0.0f32];
        n.apply(&[1000.0], &mut out);
        assert_eq!(out[0], 10.0, "clipped");
    }
}
