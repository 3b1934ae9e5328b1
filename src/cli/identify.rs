//! `signbot identify`: the short identification run a robot owner makes before trusting
//! retargeting's servo inverse (or a policy) on their robot: play a few signs on it over
//! ROS 2 by plain retargeting, fit signbot's simulation of the body to what the robot did
//! ([`signbot::sim::identify`]), and write the parameters that make the node invert the
//! fitted servo instead of the description's.

use super::Ctx;
use anyhow::{bail, Context, Result};
use clap::Args;
use signbot::perform::Request;
use signbot::ros::{self, SystemClock};
use signbot::sim::identify::{identify, Identified};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(Args)]
pub struct IdentifyArgs {
    /// What the robot plays (signs, or words to fingerspell, by plain retargeting): the
    /// motion the fit learns the servo from. The robot moves: clear its workspace first.
    #[arg(long, default_value = "above father yes")]
    signs: String,
    /// Write the config with the fitted servo (`retarget.servo`, and `train.env.base.servo`
    /// for policies trained on it) to this parameters file, for
    /// `signbot serve --plant ros --config FILE`.
    #[arg(long, short)]
    out: Option<PathBuf>,
    /// Seconds to wait for the robot's joint states.
    #[arg(long, default_value_t = 10.0)]
    wait: f64,
    /// Print one JSON object instead of a summary.
    #[arg(long)]
    json: bool,
}

/// Seconds kept after the request ends: the robot settling at idle.
const TAIL_S: f64 = 0.5;

impl IdentifyArgs {
    pub fn run(self, ctx: &Ctx) -> Result<()> {
        if ctx.model.servo().is_none() {
            bail!(
                "the body `{}` has no servo of its own to identify: run with --body gr1t2, g1 or your robot's description",
                ctx.model.name
            );
        }
        if !(self.wait.is_finite() && self.wait > 0.0) {
            bail!(
                "--wait must be a positive number of seconds, got {}",
                self.wait
            );
        }
        let shutdown = Arc::new(AtomicBool::new(false));
        let flag = shutdown.clone();
        ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
            .context("installing the Ctrl-C handler")?;
        let request = Request {
            signs: self.signs.split_whitespace().map(String::from).collect(),
            speed: 1.0,
        };
        let recorded = ros::identify_run(
            &ctx.model,
            &ctx.config,
            &request,
            (self.wait, TAIL_S),
            &mut SystemClock::default(),
            shutdown,
        )?;
        if let Some(why) = recorded.refused {
            bail!("the robot did not take the identification run: {why}");
        }
        let Some(outcome) = recorded.outcome else {
            bail!("the identification run was interrupted before its signs ended");
        };
        if !outcome.success {
            bail!("the identification run failed: {}", outcome.message);
        }
        let trace = &recorded.trace;
        tracing::info!(
            "fitting the servo to {} ticks of commands and joint states",
            trace.commands.len()
        );
        let fit = identify(&ctx.model, &ctx.config.sim, trace)
            .context("fitting the robot's servo to the identification run")?;
        let steps: u64 = outcome.signs.iter().map(|s| s.steps).sum();
        let plain = outcome.score() / steps.max(1) as f64;
        if let Some(path) = &self.out {
            let mut config = ctx.config.clone();
            // Playback through the fit, and a policy trained with this config on top of it.
            config.retarget.servo = Some(fit.servo.clone());
            config.train.env.base.servo = Some(fit.servo.clone());
            let text = format!(
                "# `signbot --body {} identify`: the robot's servo fitted to {} ticks of {} \
                 (replay error {:.4} rad, the description's {:.4} rad).\n{}",
                ctx.model.name,
                trace.commands.len(),
                self.signs,
                fit.rms_rad,
                fit.described_rms_rad,
                config.to_yaml()
            );
            signbot::file::write(path, text)?;
        }
        if self.json {
            let out = serde_json::json!({
                "body": ctx.model.name,
                // What the written config's `retarget.servo` is.
                "servo": &fit.servo,
                "ticks": trace.commands.len(),
                "plain_mean_reward": plain,
                "fit": fit,
            });
            println!("{out}");
            return Ok(());
        }
        print_summary(&ctx.model.name, trace.commands.len(), plain, &fit);
        if fit.keeps_description() {
            // Its gains agree with the fit's; the fit's round trip is still the lead to use.
            println!(
                "  the body description predicts this robot as well (it models the joint states' rate); the fit's round trip is the lead"
            );
        }
        if let Some(path) = &self.out {
            println!(
                "wrote {}: run `signbot --body {} --config {} serve --plant ros`",
                path.display(),
                ctx.model.name,
                path.display()
            );
        }
        Ok(())
    }
}

/// A servo in words.
fn describe(s: &signbot::config::IdentifiedServo) -> String {
    let latency = 1e3 * s.latency_s;
    match s.kinematic_lag_s {
        Some(lag) => format!(
            "kinematic, lag {:.1} ms, round trip {latency:.1} ms",
            1e3 * lag
        ),
        None => {
            let classes: Vec<String> = s
                .classes
                .iter()
                .map(|(class, f)| format!("{class} × {f:.2}"))
                .collect();
            let classes = if classes.is_empty() {
                String::new()
            } else {
                format!(" ({})", classes.join(", "))
            };
            format!(
                "the described PD × {:.2} gain{classes}, round trip {latency:.1} ms",
                s.gain
            )
        }
    }
}

fn print_summary(body: &str, ticks: usize, plain: f64, fit: &Identified) {
    println!("{body}: {ticks} ticks, plain retargeting's mean reward {plain:.3}");
    println!(
        "  fitted servo:   {} (replay error {:.4} rad)",
        describe(&fit.servo),
        fit.rms_rad
    );
    println!(
        "  other kind:     {} (replay error {:.4} rad)",
        describe(&fit.other_kind.0),
        fit.other_kind.1
    );
    println!(
        "  as described:   replay error {:.4} rad ({} replays)",
        fit.described_rms_rad, fit.replays
    );
    let worst: Vec<String> = fit
        .worst_joints
        .iter()
        .map(|(name, e)| format!("{name} {e:.4}"))
        .collect();
    println!("  least explained joints (rad): {}", worst.join(", "));
}
