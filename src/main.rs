//! The `signbot` command line.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use signbot::config::Config;
use signbot::imitation::{evaluate, Controller, Evaluation, Retarget, Reward};
use signbot::model::Model;
use signbot::motion::{self, deepmimic, Clip};
use signbot::sim::{Engine, Sim};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "signbot",
    version,
    about = "A simulated humanoid that signs ASL by imitation"
)]
struct Cli {
    /// ROS 2 parameters file (defaults: built in, as in config/signbot.yaml).
    #[arg(long, global = true)]
    config: Option<PathBuf>,
    /// URDF of the signer (default: the built-in urdf/signbot.urdf).
    #[arg(long, global = true)]
    urdf: Option<PathBuf>,
    /// Physics engine, overriding the config's `sim.engine`.
    #[arg(long, global = true, value_enum)]
    engine: Option<EngineArg>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the model's joints, classes and anatomical groups.
    Model,
    /// Convert a motion from another format into a signbot clip.
    Import {
        #[command(subcommand)]
        format: ImportFormat,
    },
    /// Drive the simulated signer along a motion and score it with the paper's reward.
    Evaluate {
        /// Motion: a signbot clip or a DeepMimic file (default: the built-in wave).
        #[arg(long)]
        motion: Option<PathBuf>,
        /// Controller that produces the PD targets.
        #[arg(long, value_enum, default_value_t = ControllerKind::Retarget)]
        controller: ControllerKind,
        /// Physics steps to score (the paper: 2000 at 240 Hz).
        #[arg(long, default_value_t = 2000)]
        steps: usize,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Measure physics speed.
    Bench {
        /// Physics steps to time.
        #[arg(long, default_value_t = 5000)]
        steps: usize,
        /// Motion to track (default: the built-in wave).
        #[arg(long)]
        motion: Option<PathBuf>,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum ImportFormat {
    /// A DeepMimic motion file (44-value body or the authors' 76-value whole body).
    Deepmimic {
        /// The DeepMimic JSON file.
        file: PathBuf,
        /// Output clip.
        #[arg(short, long)]
        output: PathBuf,
        /// Clip name (default: the file name).
        #[arg(long)]
        name: Option<String>,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum EngineArg {
    /// signbot's own sparse articulated-body solver (default).
    Articulated,
    /// rapier3d multibody.
    Rapier,
}

#[derive(Clone, Copy, ValueEnum)]
enum ControllerKind {
    /// PD targets are the reference pose: the paper's "ideal retargeting".
    Retarget,
}

fn main() {
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info".into()),
        )
        .init();
    if let Err(e) = run(Cli::parse()) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn run(cli: Cli) -> Result<()> {
    let mut config = match &cli.config {
        Some(p) => Config::load(p)?,
        None => Config::default(),
    };
    if let Some(e) = cli.engine {
        config.sim.engine = match e {
            EngineArg::Articulated => Engine::Articulated,
            EngineArg::Rapier => Engine::Rapier,
        };
    }
    let model = match &cli.urdf {
        Some(p) => Model::from_urdf_file(p)?,
        None => Model::signbot(),
    };
    match cli.command {
        Command::Model => print_model(&model),
        Command::Import { format } => match format {
            ImportFormat::Deepmimic { file, output, name } => {
                let (mut clip, report) = deepmimic::import_file(&model, &file)?;
                if let Some(n) = name {
                    clip.name = n;
                }
                warn_clamped(&report);
                clip.save(&output)?;
                println!(
                    "{}: {} frames at {:.1} fps ({}-value DeepMimic) -> {}",
                    file.display(),
                    report.frames,
                    clip.fps,
                    report.columns,
                    output.display()
                );
            }
        },
        Command::Evaluate {
            motion,
            controller,
            steps,
            json,
        } => {
            let clip = load_motion(&model, motion.as_deref())?;
            let mut ctl: Box<dyn Controller> = match controller {
                ControllerKind::Retarget => Box::new(Retarget),
            };
            let mut sim = Sim::new(&model, &config.sim)?;
            let reward = Reward::new(&model, &config.reward)?;
            let eval = evaluate(&mut sim, &clip, ctl.as_mut(), &reward, steps)
                .with_context(|| format!("evaluating `{}`", clip.name))?;
            if json {
                println!("{}", serde_json::to_string(&eval)?);
            } else {
                print_evaluation(&eval);
            }
        }
        Command::Bench {
            steps,
            motion,
            json,
        } => {
            if steps == 0 {
                bail!("--steps must be at least 1");
            }
            let clip = load_motion(&model, motion.as_deref())?;
            let b = signbot::bench::physics(&model, &config.sim, &clip, steps)?;
            if json {
                println!("{}", serde_json::to_string(&b)?);
            } else {
                println!(
                    "physics ({}): {:.0} steps/s ({:.1} µs/step, {:.1}× real time at {} Hz), {} DoF, {} bodies, {} substep(s), {} steps of `{}`",
                    b.engine, b.physics_steps_per_s, b.step_us, b.real_time_factor, b.physics_hz,
                    b.dofs, b.bodies, b.substeps, b.steps, b.clip
                );
            }
        }
    }
    Ok(())
}

fn load_motion(model: &Model, path: Option<&Path>) -> Result<Clip> {
    match path {
        None => Ok(motion::demo::wave(model)),
        Some(p) => {
            let (clip, report) = motion::load_any(model, p)?;
            if let Some(r) = report {
                warn_clamped(&r);
            }
            Ok(clip)
        }
    }
}

fn warn_clamped(report: &deepmimic::ImportReport) {
    if report.clamped.is_empty() {
        return;
    }
    let list: Vec<String> = report
        .clamped
        .iter()
        .map(|(joint, count, worst)| format!("{joint} ({count} frames, up to {worst:.3} rad)"))
        .collect();
    tracing::warn!(
        "{} joint(s) had values outside their limits and were clamped (frames of {}): {}",
        list.len(),
        report.frames,
        list.join(", ")
    );
}

fn print_model(model: &Model) {
    println!(
        "{}: {} links, {} DoF, {:.2} kg",
        model.name,
        model.links().len(),
        model.ndofs(),
        model.mass()
    );
    println!(
        "{:<34} {:<17} {:<20} {:>7} {:>7} {:>6}",
        "joint", "class", "group", "lower", "upper", "effort"
    );
    for d in model.dofs() {
        println!(
            "{:<34} {:<17} {:<20} {:>7.2} {:>7.2} {:>6.0}",
            d.name,
            d.class.key(),
            model.groups()[d.group].name,
            d.lower,
            d.upper,
            d.effort
        );
    }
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
