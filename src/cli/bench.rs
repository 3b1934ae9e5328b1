//! `signbot bench`: speed of the physics, PPO training, policy inference (tract) and the
//! closed loop, printed as it goes or as one JSON object at the end.

use super::args::SignsArgs;
use super::{load_motion, sign_clip, Ctx};
use anyhow::{bail, Result};
use clap::Args;
use signbot::bench::{self, Report};
use std::path::PathBuf;

#[derive(Args)]
pub struct BenchArgs {
    /// Physics steps to time.
    #[arg(long, default_value_t = 5000)]
    steps: usize,
    /// Motion to track (default: the built-in wave).
    #[arg(long)]
    motion: Option<PathBuf>,
    /// ONNX policy whose inference to time (default: <signs>/yes/policy.onnx, else a
    /// fresh untrained export of the configured network).
    #[arg(long)]
    policy: Option<PathBuf>,
    /// PPO updates to time (0: skip the training benchmark).
    #[arg(long, default_value_t = 3)]
    updates: usize,
    #[command(flatten)]
    signs: SignsArgs,
    /// Only the physics rate.
    #[arg(long)]
    physics_only: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

impl BenchArgs {
    pub fn run(self, ctx: &Ctx) -> Result<()> {
        if self.steps == 0 {
            bail!("--steps must be at least 1");
        }
        let clip = load_motion(&ctx.model, self.motion.as_deref())?;
        let b = bench::physics(&ctx.model, &ctx.config.sim, &clip, self.steps)?;
        self.say(|| {
            format!(
                "physics ({}): {:.0} steps/s ({:.1} µs/step, {:.1}× real time at {} Hz), {} DoF, {} bodies, {} substep(s), {} steps of `{}`",
                b.engine, b.physics_steps_per_s, b.step_us, b.real_time_factor, b.physics_hz,
                b.dofs, b.bodies, b.substeps, b.steps, b.clip
            )
        });
        let mut report = Report {
            physics: b,
            training: None,
            inference: None,
            closed_loop: None,
        };
        if !self.physics_only {
            self.rest(ctx, &mut report)?;
        }
        if self.json {
            // Through a JSON value, whose keys are sorted.
            println!("{}", serde_json::to_value(&report)?);
        }
        Ok(())
    }

    /// Prints a line of the text report (none with --json).
    fn say(&self, line: impl FnOnce() -> String) {
        if !self.json {
            println!("{}", line());
        }
    }

    /// Training (unless --updates 0), inference and the closed loop.
    fn rest(&self, ctx: &Ctx, report: &mut Report) -> Result<()> {
        let (model, config, signs) = (&ctx.model, &ctx.config, &self.signs.signs);
        if self.updates > 0 {
            let yes = sign_clip(model, signs, "yes")?;
            let t = bench::training(
                model,
                &config.sim,
                &config.reward,
                &yes,
                &config.train,
                self.updates,
            )
            .map_err(anyhow::Error::msg)?;
            self.say(|| {
                format!(
                    "training: {:.0} samples/s ({} samples, {} worker(s), {})",
                    t.samples_per_s, t.samples, t.n_envs, t.net_arch
                )
            });
            report.training = Some(t);
        }
        let (bytes, name) =
            bench::inference_model(self.policy.as_deref(), signs, model, &config.train.ppo)?;
        let obs = signbot::imitation::env::obs_size(model.ndofs());
        let i = bench::inference(&bytes, obs, 2000, &name).map_err(anyhow::Error::msg)?;
        self.say(|| {
            format!(
                "inference (tract, batch 1): median {:.1} µs, p99 {:.1} µs over {} runs of {}",
                i.tract_median_us, i.tract_p99_us, i.runs, i.model
            )
        });
        report.inference = Some(i);
        let five: Vec<String> = signbot::motion::library::PAPER_SIGNS
            .iter()
            .map(|n| n.to_string())
            .collect();
        let mut perform = config.perform.clone();
        perform.signs_dir = signs.clone();
        let l = bench::closed_loop(model, &config.sim, &config.reward, &perform, &five)
            .map_err(anyhow::Error::msg)?;
        self.say(|| {
            format!(
                "closed loop (fast mode): {:.1}× real time ({:.1} µs/tick, {} ticks, {} of {} signs by policy)",
                l.real_time_factor, l.tick_us, l.ticks, l.by_policy, l.signs.len()
            )
        });
        report.closed_loop = Some(l);
        Ok(())
    }
}
