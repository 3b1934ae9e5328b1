//! `signbot evaluate`: the simulated signer driven along a motion and scored with the
//! paper's reward, or (with `--seeds`) the paper's table of policies trained over seeds.

use super::args::SignsArgs;
use super::train::learn_with_progress;
use super::{load_motion, sign_clip, Ctx};
use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use signbot::config::Config;
use signbot::config::RewardTiming;
use signbot::imitation::{
    evaluate, evaluate_traced, Controller, Evaluation, Retarget, Reward, StepReward, Terms,
};
use signbot::model::Model;
use signbot::motion::library::SignSource;
use signbot::motion::Clip;
use signbot::policy::{self, Policy};
use signbot::sim::Sim;
use signbot::train::seeds::SeedTable;
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(Args)]
pub struct EvaluateArgs {
    /// Motion: a signbot clip or a DeepMimic file (default: the built-in wave).
    #[arg(long, conflicts_with = "sign")]
    motion: Option<PathBuf>,
    /// Sign(s) by name, from --signs (default: policies/) or the built-in set; several
    /// (comma-separated) only with --seeds.
    #[arg(long, value_delimiter = ',')]
    sign: Vec<String>,
    #[command(flatten)]
    signs: SignsArgs,
    /// Controller that produces the PD targets.
    #[arg(long, value_enum, default_value_t = ControllerKind::Retarget)]
    controller: ControllerKind,
    /// Physics steps to score (the paper: 2000 at 240 Hz).
    #[arg(long, default_value_t = 2000)]
    steps: usize,
    /// With `--controller policy`: train a fresh policy for each of seeds 0..N (config
    /// `train`) and print the paper's table, mean ± std beside retargeting.
    #[arg(long)]
    seeds: Option<u64>,
    /// With --seeds: environment samples per run (overrides `train.total_timesteps`).
    #[arg(long)]
    timesteps: Option<u64>,
    /// With --seeds: also write table.md and table.json into this folder.
    #[arg(long)]
    out_dir: Option<PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Also write every step's reward factors and errors to this CSV file (one row per
    /// physics step), to compare with another simulator step by step.
    #[arg(long, conflicts_with = "seeds")]
    trace: Option<PathBuf>,
}

#[derive(Clone, Copy, ValueEnum)]
enum ControllerKind {
    /// PD targets are the reference pose: the paper's "ideal retargeting".
    Retarget,
    /// The sign's trained policy (`<signs>/<sign>/policy.yaml` and `policy.onnx`).
    Policy,
}

impl EvaluateArgs {
    pub fn run(self, ctx: &Ctx) -> Result<()> {
        if let Some(n) = self.seeds {
            return self.seeds_table(ctx, n);
        }
        if self.sign.len() > 1 {
            bail!("evaluate one sign at a time (several only with --seeds)");
        }
        if self.steps == 0 {
            bail!("--steps: an evaluation needs at least one physics step, got 0");
        }
        let (model, config, signs) = (&ctx.model, &ctx.config, &self.signs.signs);
        let sign = self.sign.first();
        let clip = match sign {
            Some(name) => sign_clip(model, signs, name)?,
            None => load_motion(model, self.motion.as_deref())?,
        };
        let mut ctl: Box<dyn Controller> = match self.controller {
            ControllerKind::Retarget => Box::new(Retarget::for_body(&config.retarget, model)),
            ControllerKind::Policy => {
                let Some(name) = sign else {
                    bail!("--controller policy needs --sign NAME (policies belong to signs)");
                };
                let policy = load_policy(model, config, signs, name)?;
                Box::new(
                    policy
                        .controller(model, config.sim.physics_hz, 0.0)
                        .map_err(anyhow::Error::msg)?,
                )
            }
        };
        let mut sim = Sim::new(model, &config.sim)?;
        let reward = Reward::new(model, &config.reward)?;
        let mut rows = String::new();
        let eval = match &self.trace {
            None => evaluate(&mut sim, &clip, ctl.as_mut(), &reward, self.steps),
            Some(_) => {
                let names = Terms::default().named().map(|(n, _)| n);
                rows = format!(
                    "step,time_scored,total,{},{}\n",
                    names.map(|n| format!("r_{n}")).join(","),
                    names.map(|n| format!("e_{n}")).join(",")
                );
                let dt = sim.dt();
                // The time whose state and reference the row compares.
                let lag = match reward.config().timing {
                    RewardTiming::BeforeStep => 0.0,
                    RewardTiming::AfterStep => 1.0,
                };
                let mut write_row = |k: usize, r: &StepReward, _: &Sim| {
                    let values = |t: &Terms| t.named().map(|(_, v)| v.to_string()).join(",");
                    let (f, e) = (values(&r.rewards), values(&r.errors));
                    rows += &format!("{k},{},{},{f},{e}\n", (k as f64 + lag) * dt, r.total);
                };
                evaluate_traced(
                    &mut sim,
                    &clip,
                    ctl.as_mut(),
                    &reward,
                    self.steps,
                    &mut write_row,
                )
            }
        }
        .with_context(|| format!("evaluating `{}`", clip.name))?;
        if let Some(path) = &self.trace {
            std::fs::write(path, rows).with_context(|| format!("writing {}", path.display()))?;
        }
        if self.json {
            println!("{}", serde_json::to_string(&eval)?);
        } else {
            print_evaluation(&eval);
        }
        Ok(())
    }

    /// Trains each sign once per seed and prints (and writes) the table.
    fn seeds_table(&self, ctx: &Ctx, n: u64) -> Result<()> {
        if !matches!(self.controller, ControllerKind::Policy) {
            bail!("--seeds trains policies: use it with --controller policy");
        }
        if self.sign.is_empty() {
            bail!("--seeds needs --sign NAME[,NAME...]");
        }
        if n == 0 {
            bail!("--seeds must be at least 1");
        }
        let mut cfg = ctx.config.clone();
        if let Some(t) = self.timesteps {
            cfg.train.total_timesteps = t;
        }
        let table = train_seeds(&ctx.model, &cfg, &self.signs.signs, &self.sign, n)?;
        let markdown = table.markdown();
        if let Some(dir) = &self.out_dir {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
            std::fs::write(dir.join("table.md"), &markdown)?;
            std::fs::write(
                dir.join("table.json"),
                serde_json::to_string_pretty(&table)?,
            )?;
        }
        if self.json {
            println!("{}", serde_json::to_string(&table)?);
        } else {
            print!("{markdown}");
        }
        Ok(())
    }
}

/// The seeds table, training each (sign, seed) with a progress bar; each sign is loaded once.
fn train_seeds(
    model: &std::sync::Arc<Model>,
    config: &Config,
    signs: &Path,
    names: &[String],
    seeds: u64,
) -> Result<SeedTable> {
    let mut loaded: Option<(String, SignSource, Clip)> = None;
    SeedTable::build(names, seeds, |name, seed| {
        if loaded.as_ref().is_none_or(|(n, ..)| n != name) {
            let source = signbot::motion::library::source(signs, name)?;
            let clip = sign_clip(model, signs, name)?;
            loaded = Some((name.to_string(), source, clip));
        }
        let (_, source, clip) = loaded.as_ref().expect("loaded above");
        let mut cfg = config.train.clone();
        cfg.seed = seed;
        let label = format!("{name} seed {seed}");
        let learned = learn_with_progress(model, config, &cfg, &label, source, clip, false)?;
        let r = learned.contract.results;
        eprintln!(
            "{name} seed {seed}: policy {:.1}, retargeting {:.1}",
            r.score, r.retarget_score
        );
        Ok(r)
    })
}

fn load_policy(
    model: &std::sync::Arc<Model>,
    config: &Config,
    signs: &Path,
    name: &str,
) -> Result<Arc<Policy>> {
    let source = signbot::motion::library::source(signs, name)?;
    let dir = policy::folder(&signs.join(name), model);
    if !policy::exists(&dir) {
        bail!(
            "sign `{name}` has no policy for body `{}`: {} does not exist (train one with `signbot train --sign {name} --body {}`)",
            model.name,
            dir.join(policy::CONTRACT_FILE).display(),
            model.name
        );
    }
    Ok(Arc::new(Policy::load(
        &dir,
        model,
        config.sim.physics_hz,
        &source.text,
    )?))
}

fn print_evaluation(e: &Evaluation) {
    println!(
        "{} with {}: score {:.1} over {} steps at {} Hz (best possible {}), lowest step reward {:.3}",
        e.clip, e.controller, e.score, e.steps, e.physics_hz, e.steps, e.min_reward
    );
    println!("{:<14} {:>12} {:>14}", "term", "mean reward", "mean error");
    for ((name, r), (_, err)) in e.terms.named().iter().zip(e.errors.named()) {
        println!("{name:<14} {r:>12.4} {err:>14.6}");
    }
}
