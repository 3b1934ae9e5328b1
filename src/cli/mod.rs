//! The `signbot` command line: one module per subcommand, each a clap `Args` struct whose
//! `run` does the work with the loaded config and model ([`Ctx`]); shared argument groups in
//! [`args`]; reporting helpers used by several subcommands below.

mod args;
mod bench;
mod call;
mod echo;
mod evaluate;
mod identify;
mod import;
mod mock_robot;
mod model;
mod perform;
mod render;
mod serve;
mod sign;
mod soak;
mod sweep;
mod train;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use signbot::config::Config;
use signbot::model::Model;
use signbot::motion::{self, deepmimic, Clip};
use std::path::Path;

/// The target of the command line's log lines: `signbot`, as when they were logged from
/// main.rs (the module path would make it `signbot::cli`).
const LOG: &str = "signbot";

#[derive(Parser)]
#[command(
    name = "signbot",
    version,
    about = "A simulated humanoid that signs ASL by imitation"
)]
pub struct Cli {
    #[command(flatten)]
    global: args::GlobalArgs,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the model's joints, classes and anatomical groups.
    Model(model::ModelArgs),
    /// Convert a motion from another format into a signbot clip.
    Import(import::ImportArgs),
    /// Drive the simulated signer along a motion and score it with the paper's reward.
    Evaluate(evaluate::EvaluateArgs),
    /// Learn a sign with PPO and write its policy (policy.onnx + policy.yaml) beside it.
    Train(train::TrainArgs),
    /// Work with sign files.
    Sign(sign::SignArgs),
    /// Draw a motion from the front and the side: an animated GIF and/or a PNG contact sheet.
    Render(render::RenderArgs),
    /// Perform signs offline (no ROS), as fast as the machine allows, optionally recording a bag.
    Perform(perform::PerformArgs),
    /// Run the ROS 2 node: topics, services, action, parameters (see README).
    Serve(serve::ServeArgs),
    /// Call the node's services over DDS (no ROS installation needed).
    Call(call::CallArgs),
    /// Print messages of a topic of the node as JSON lines.
    Echo(echo::EchoArgs),
    /// Identify a robot's servo: play signs on it over ROS 2 by plain retargeting, fit the
    /// simulation to what it did, and write the config that retargets through the fit.
    Identify(identify::IdentifyArgs),
    /// A stand-in robot under ros2_control: takes commands, publishes /joint_states.
    MockRobot(mock_robot::MockRobotArgs),
    /// Measure speed: physics, PPO training, policy inference (tract) and the closed loop.
    Bench(bench::BenchArgs),
    /// Many performances back to back through a node's service while it records: answers,
    /// memory, and ticks in the bag (run in a private network namespace).
    Soak(soak::SoakArgs),
    /// Many trainings (signs × bodies × seeds × settings) as one Slurm job array: plan,
    /// submit, status, collect (or --local: one after another here).
    Sweep(sweep::SweepArgs),
}

/// What every subcommand runs with: the config (after `--config` and `--engine`) and the
/// body (after `--urdf`).
pub struct Ctx {
    /// The settings.
    pub config: Config,
    /// The signer's body, shared by every part that needs it.
    pub model: std::sync::Arc<Model>,
}

impl Cli {
    /// Loads the config and model, then runs the subcommand.
    pub fn run(self) -> Result<()> {
        let ctx = self.global.load()?;
        match self.command {
            Command::Model(c) => c.run(&ctx),
            Command::Import(c) => c.run(&ctx),
            Command::Evaluate(c) => c.run(&ctx),
            Command::Train(c) => c.run(&ctx),
            Command::Sign(c) => c.run(&ctx),
            Command::Render(c) => c.run(&ctx),
            Command::Perform(c) => c.run(&ctx),
            Command::Serve(c) => c.run(&ctx),
            Command::Call(c) => c.run(&ctx),
            Command::Echo(c) => c.run(&ctx),
            Command::Identify(c) => c.run(&ctx),
            Command::MockRobot(c) => c.run(&ctx),
            Command::Bench(c) => c.run(&ctx),
            Command::Soak(c) => c.run(&ctx),
            Command::Sweep(c) => c.run(&ctx),
        }
    }
}

/// The clip at `path` (a signbot clip or a DeepMimic file, whose import is logged), or the
/// built-in wave.
fn load_motion(model: &std::sync::Arc<Model>, path: Option<&Path>) -> Result<Clip> {
    match path {
        None => Ok(motion::demo::wave(model)),
        Some(p) => {
            let (clip, report) = motion::load_any(model, p)?;
            if let Some(r) = report {
                log_deepmimic(&r);
            }
            Ok(clip)
        }
    }
}

/// The clip of sign `name` from `dir` or the built-in set, logging poorly reached palms.
fn sign_clip(model: &std::sync::Arc<Model>, dir: &Path, name: &str) -> Result<Clip> {
    let (clip, report) = signbot::motion::library::clip(dir, name, model)
        .with_context(|| format!("loading sign `{name}`"))?;
    if let Some(report) = report {
        report_residuals(&report);
    }
    Ok(clip)
}

/// One line per sign of a performance: name, score, steps, mean reward.
fn print_sign_scores<'a>(rows: impl Iterator<Item = (&'a str, f64, u64, f64)>) {
    for (sign, score, steps, mean_reward) in rows {
        println!(
            "  {sign:<10} score {score:>8.1} over {steps} steps (mean reward {mean_reward:.4})"
        );
    }
}

/// Logs keys whose palm or fingers point well away from what was asked, and handshapes the
/// body cannot form.
fn report_residuals(report: &signbot::motion::sign::CompileReport) {
    for h in &report.hands {
        let worst = h
            .palm_error_deg
            .unwrap_or(0.0)
            .max(h.fingers_error_deg.unwrap_or(0.0));
        if worst > 20.0 {
            tracing::info!(
                target: LOG,
                "{}, {} hand: palm and fingers reached within {worst:.0}° (position within {:.1} mm)",
                h.key,
                h.side,
                h.location_error * 1000.0
            );
        }
        if !h.cannot_form.is_empty() {
            tracing::warn!(
                target: LOG,
                "{}, {} hand: this body cannot form handshape {}: it has no {} finger",
                h.key,
                h.side,
                h.handshape.as_deref().unwrap_or("?"),
                h.cannot_form.join(" or ")
            );
        }
    }
}

/// The joints an import clamped to their limits (name, frames, worst excess), of `frames`.
fn warn_clamped(frames: usize, clamped: &[(String, usize, f64)]) {
    if clamped.is_empty() {
        return;
    }
    let list: Vec<String> = clamped
        .iter()
        .map(|(joint, count, worst)| format!("{joint} ({count} frames, up to {worst:.3} rad)"))
        .collect();
    tracing::warn!(
        target: LOG,
        "{} joint(s) had values outside their limits and were clamped (frames of {}): {}",
        list.len(),
        frames,
        list.join(", ")
    );
}

/// What a DeepMimic import repaired or had to compromise on, then the clamped joints.
fn log_deepmimic(report: &deepmimic::ImportReport) {
    if report.normalised > 0 {
        tracing::info!(
            target: LOG,
            "normalised {} quaternion(s) whose norm was off by up to {:.4}",
            report.normalised,
            report.max_norm_error
        );
    }
    if let Some((shortest, longest)) = report.resampled {
        tracing::info!(
            target: LOG,
            "frame durations vary from {shortest:.4} to {longest:.4} s: resampled at the median, {} frames -> {}",
            report.source_frames,
            report.frames
        );
    }
    if !report.jumps.is_empty() {
        let list: Vec<String> = report
            .jumps
            .iter()
            .map(|(joint, n)| format!("{joint} ({n})"))
            .collect();
        tracing::warn!(
            target: LOG,
            "joint limits force jumps between equivalent angles: {}",
            list.join(", ")
        );
    }
    warn_clamped(report.frames, &report.clamped);
}
