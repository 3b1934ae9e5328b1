//! `signbot train`: learn a sign's policy with PPO (with a progress bar) and write it beside
//! the sign, or redraw a finished run's training curve.

use super::args::SignsArgs;
use super::{sign_clip, Ctx};
use anyhow::{Context, Result};
use clap::Args;
use signbot::config::Config;
use signbot::config::TrainConfig;
use signbot::model::Model;
use signbot::motion::library::SignSource;
use signbot::motion::Clip;
use signbot::policy;
use signbot::train::sign::{learn_sign, SignPolicy};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct TrainArgs {
    /// The sign, from --signs or the built-in set.
    #[arg(long)]
    sign: String,
    #[command(flatten)]
    signs: SignsArgs,
    /// Seed (overrides `train.seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Environment samples (overrides `train.total_timesteps`).
    #[arg(long)]
    timesteps: Option<u64>,
    /// Folder to write into (default: <signs>/<sign>, or <signs>/<sign>/<body> for a body
    /// other than signbot).
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Only redraw training.png from the folder's training.csv and policy.yaml.
    #[arg(long)]
    replot: bool,
}

impl TrainArgs {
    pub fn run(self, ctx: &Ctx) -> Result<()> {
        let signs = &self.signs.signs;
        let sign = &self.sign;
        let out = self
            .out
            .clone()
            .unwrap_or_else(|| policy::folder(&signs.join(sign), &ctx.model));
        if self.replot {
            return replot(&out);
        }
        let mut cfg = ctx.config.train.clone();
        if let Some(s) = self.seed {
            cfg.seed = s;
        }
        if let Some(t) = self.timesteps {
            cfg.total_timesteps = t;
        }
        let source = signbot::motion::library::source(signs, sign)?;
        let origin = source.origin.clone();
        let clip = sign_clip(&ctx.model, signs, sign)?;
        eprintln!(
            "training `{sign}` ({origin}) for {} samples on {} worker(s), seed {}",
            cfg.total_timesteps, cfg.n_envs, cfg.seed
        );
        let learned = learn_with_progress(
            &ctx.model,
            &ctx.config,
            &cfg,
            sign,
            &source,
            &clip,
            self.quiet,
        )?;
        let files = learned
            .save(&out, &source)
            .map_err(anyhow::Error::msg)
            .context("saving the policy")?;
        let r = &learned.contract.results;
        println!(
            "{sign}: policy {:.1}, retargeting {:.1} ({:+.1}); untrained {:.1}; {} samples in {:.0} s",
            r.score,
            r.retarget_score,
            r.score - r.retarget_score,
            r.initial_score,
            r.samples,
            r.wall_s
        );
        for f in files {
            println!("  wrote {}", f.display());
        }
        Ok(())
    }
}

/// Redraws `out`/training.png from the folder's training.csv and policy.yaml.
fn replot(out: &Path) -> Result<()> {
    let csv = out.join("training.csv");
    let text =
        std::fs::read_to_string(&csv).with_context(|| format!("reading {}", csv.display()))?;
    let curve = signbot::train::plot::read_csv(&text)
        .map_err(|e| anyhow::anyhow!("{}: {e}", csv.display()))?;
    let card = out.join(policy::CONTRACT_FILE);
    let contract = policy::Contract::from_yaml(
        &std::fs::read_to_string(&card).with_context(|| format!("reading {}", card.display()))?,
    )
    .map_err(|e| anyhow::anyhow!("{}: {e}", card.display()))?;
    let png = out.join("training.png");
    std::fs::write(
        &png,
        signbot::train::plot::png(
            &curve,
            &signbot::train::plot::Reference::of(&contract.results),
        ),
    )?;
    println!("wrote {}", png.display());
    Ok(())
}

/// Trains with a progress bar (updates, samples, last evaluation).
pub(super) fn learn_with_progress(
    model: &std::sync::Arc<Model>,
    config: &Config,
    cfg: &TrainConfig,
    name: &str,
    source: &SignSource,
    clip: &Clip,
    quiet: bool,
) -> Result<SignPolicy> {
    let per_update = (cfg.ppo.n_steps * cfg.n_envs) as u64;
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(cfg.total_timesteps)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{elapsed_precise}] {bar:30} {pos}/{len} samples, eta {eta} {msg}",
        )
        .expect("valid template"),
    );
    bar.set_prefix(name.to_string());
    let mut last_eval = String::new();
    let learned = learn_sign(model, &config.sim, &config.reward, cfg, source, clip, |p| {
        if let Some(s) = p.eval_score {
            last_eval = format!(" eval {s:.1}");
        }
        bar.set_position(p.timesteps.min(cfg.total_timesteps.max(per_update)));
        bar.set_message(format!(
            "reward {:.4} std {:.3}{last_eval}",
            p.mean_reward, p.std
        ));
    })
    .map_err(anyhow::Error::msg)
    .with_context(|| format!("training `{name}`"))?;
    bar.finish_and_clear();
    Ok(learned)
}
