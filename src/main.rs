//! The `signbot` command line.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use ros2_client::dds::ServiceMapping;
use signbot::config::TrainConfig;
use signbot::config::{Config, NODE_NAME};
use signbot::imitation::{evaluate, Controller, Evaluation, Retarget, Reward};
use signbot::interfaces::convert::{LoopStats, TickMessages};
use signbot::model::Model;
use signbot::motion::sign::Sign;
use signbot::motion::{self, deepmimic, frankmocap, holistic, Clip};
use signbot::perform::{Outcome, Performer, Request};
use signbot::policy::{self, Policy};
use signbot::record::{Distro, Recorder, TopicNames};
use signbot::render::Renderer;
use signbot::ros::{self, ClientOptions, ServeOptions, SystemClock};
use signbot::sim::{Engine, Sim};
use signbot::train::sign::{learn_sign, SignPolicy};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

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
        #[arg(long, conflicts_with = "sign")]
        motion: Option<PathBuf>,
        /// Sign(s) by name, from --signs (default: policies/) or the built-in set; several
        /// (comma-separated) only with --seeds.
        #[arg(long, value_delimiter = ',')]
        sign: Vec<String>,
        /// Folder of signs, one sub-folder per sign holding sign.toml (and policy.yaml).
        #[arg(long, default_value = "policies")]
        signs: PathBuf,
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
    },
    /// Learn a sign with PPO and write its policy (policy.onnx + policy.yaml) beside it.
    Train {
        /// The sign, from --signs or the built-in set.
        #[arg(long)]
        sign: String,
        /// Folder of signs.
        #[arg(long, default_value = "policies")]
        signs: PathBuf,
        /// Seed (overrides `train.seed`).
        #[arg(long)]
        seed: Option<u64>,
        /// Environment samples (overrides `train.total_timesteps`).
        #[arg(long)]
        timesteps: Option<u64>,
        /// Folder to write into (default: <signs>/<sign>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Only redraw training.png from the folder's training.csv and policy.yaml.
        #[arg(long)]
        replot: bool,
    },
    /// Work with sign files.
    Sign {
        #[command(subcommand)]
        action: SignAction,
    },
    /// Draw a motion from the front and the side: an animated GIF and/or a PNG contact sheet.
    Render {
        /// Motion: a signbot clip or DeepMimic file (or use --sign).
        clip: Option<PathBuf>,
        /// A sign by name, from --signs (default: policies/) or the built-in set; several
        /// (comma-separated) only with --close-up.
        #[arg(long, conflicts_with = "clip", value_delimiter = ',')]
        sign: Vec<String>,
        /// Folder of signs, one sub-folder per sign holding sign.toml or clip.json.
        #[arg(long, default_value = "policies")]
        signs: PathBuf,
        /// Instead of the body: a close-up of this hand at each sign's middle moment, one
        /// picture per sign on the --sheet (with the path of a fingertip that moves).
        #[arg(long, value_enum)]
        close_up: Option<SideArg>,
        /// Pictures per row of the sheet.
        #[arg(long, default_value_t = 4)]
        columns: usize,
        /// Animated GIF to write.
        #[arg(long)]
        out: Option<PathBuf>,
        /// PNG contact sheet to write.
        #[arg(long)]
        sheet: Option<PathBuf>,
        /// GIF frames per second.
        #[arg(long, default_value_t = 15.0)]
        fps: f64,
        /// Pictures on the contact sheet.
        #[arg(long, default_value_t = 8)]
        frames: usize,
    },
    /// Perform signs offline (no ROS), as fast as the machine allows, optionally recording a bag.
    Perform {
        /// Signs to perform, in order (default: the paper's five).
        signs: Vec<String>,
        /// Playback speed.
        #[arg(long, default_value_t = 1.0)]
        speed: f64,
        /// Write a rosbag2 (MCAP) bag into this new folder.
        #[arg(long)]
        record: Option<PathBuf>,
        /// Bag flavour.
        #[arg(long, value_enum, default_value_t = DistroArg::Jazzy)]
        distro: DistroArg,
        /// Start a new bag file this often (s): all but the file being written survive a crash.
        #[arg(long, default_value_t = 10.0)]
        split: f64,
        /// Time stamp of the first tick, nanoseconds since the epoch (default: now).
        #[arg(long)]
        epoch_ns: Option<u64>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Run the ROS 2 node: topics, services, action, parameters (see README).
    Serve {
        /// Run as fast as possible instead of in real time.
        #[arg(long)]
        fast: bool,
        /// Record every tick into a rosbag2 (MCAP) bag in this new folder.
        #[arg(long)]
        record: Option<PathBuf>,
        /// Bag flavour.
        #[arg(long, value_enum, default_value_t = DistroArg::Jazzy)]
        distro: DistroArg,
        /// Start a new bag file this often (s).
        #[arg(long, default_value_t = 10.0)]
        split: f64,
        /// Stop after this many control ticks.
        #[arg(long)]
        ticks: Option<u64>,
    },
    /// Call the node's services over DDS (no ROS installation needed).
    Call {
        #[command(subcommand)]
        what: CallWhat,
        /// Service mapping of the node (`node.service_mapping`).
        #[arg(long, value_enum, default_value_t = MappingArg::Enhanced, global = true)]
        mapping: MappingArg,
    },
    /// Print messages of a topic of the node as JSON lines.
    Echo {
        /// The topic.
        #[arg(value_enum)]
        topic: EchoTopic,
        /// Messages to print.
        #[arg(long, default_value_t = 1)]
        count: usize,
    },
    /// Measure speed: physics, PPO training, policy inference (tract) and the closed loop.
    Bench {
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
        /// Folder of signs (for the closed loop and the default policy).
        #[arg(long, default_value = "policies")]
        signs: PathBuf,
        /// Only the physics rate.
        #[arg(long)]
        physics_only: bool,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum SignAction {
    /// Compile a sign file into a clip.
    Compile {
        /// The sign file (TOML).
        file: PathBuf,
        /// Output clip.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// List the signs found in --signs and the built-in set.
    List {
        /// Folder of signs.
        #[arg(long, default_value = "policies")]
        signs: PathBuf,
    },
}

#[derive(Subcommand)]
enum CallWhat {
    /// Perform signs and wait for the score.
    Perform {
        /// Signs, in order.
        #[arg(required = true)]
        signs: Vec<String>,
        /// Playback speed.
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        speed: f64,
        /// Print the response as JSON.
        #[arg(long)]
        json: bool,
    },
    /// List the signs the node knows.
    List,
}

#[derive(Clone, Copy, ValueEnum)]
enum MappingArg {
    /// rmw_fastrtps (ROS 2 default).
    Enhanced,
    /// rmw_cyclonedds_cpp.
    Cyclone,
}

#[derive(Clone, Copy, ValueEnum)]
enum EchoTopic {
    /// /joint_states.
    #[value(name = "joint_states")]
    JointStates,
}

#[derive(Clone, Copy, ValueEnum)]
enum DistroArg {
    /// ROS 2 Jazzy (rosbag2 metadata version 9).
    Jazzy,
    /// ROS 2 Humble (rosbag2 metadata version 5).
    Humble,
}

#[derive(Clone, Copy, ValueEnum)]
enum LoopArg {
    /// Hold the last frame.
    None,
    /// Play again from the first frame.
    Wrap,
}

#[derive(Subcommand)]
enum ImportFormat {
    /// FrankMocap `--save_pred_pkl` output (a folder of NNNNN_prediction_result.pkl, or its parent).
    Frankmocap {
        /// The folder.
        dir: PathBuf,
        /// Output clip.
        #[arg(short, long)]
        output: PathBuf,
        /// Frame rate of the video.
        #[arg(long, default_value_t = 30.0)]
        fps: f64,
        /// Gaussian smoothing in frames (0: none).
        #[arg(long, default_value_t = 1.0)]
        smooth: f64,
        /// Which detected person to take.
        #[arg(long, default_value_t = 0)]
        person: usize,
        /// Loop mode of the clip.
        #[arg(long = "loop", value_enum, default_value_t = LoopArg::None)]
        loop_mode: LoopArg,
    },
    /// MediaPipe Holistic keypoints in a `.pose` file (pose-format v0.0-0.2): real signers'
    /// hands and arms retargeted onto the body.
    Pose {
        /// The .pose file.
        file: PathBuf,
        /// Output clip.
        #[arg(short, long)]
        output: PathBuf,
        /// Which hands to import (auto: every hand the file has data for).
        #[arg(long, value_enum, default_value_t = HandArg::Auto)]
        hand: HandArg,
        /// Frame rate (default: the file's).
        #[arg(long)]
        fps: Option<f64>,
        /// Gaussian smoothing in frames (0: none).
        #[arg(long, default_value_t = 1.0)]
        smooth: f64,
        /// Which person of the file.
        #[arg(long, default_value_t = 0)]
        person: usize,
        /// How far in front of the shoulders the wrist goes (m); a camera does not tell.
        #[arg(long, default_value_t = 0.30)]
        depth: f64,
        /// Where the wrist goes: the signer's position relative to the shoulders, or the
        /// clip's mean moved in front of the shoulder at shoulder height.
        #[arg(long, value_enum, default_value_t = PlaceArg::Recorded)]
        place: PlaceArg,
        /// Clip name (default: the file name).
        #[arg(long)]
        name: Option<String>,
        /// Loop mode of the clip.
        #[arg(long = "loop", value_enum, default_value_t = LoopArg::None)]
        loop_mode: LoopArg,
        /// Cut the hand's approach and departure: keep the frames from when the wrist
        /// first slows down to when it last moves slowly (for recordings of one sign).
        #[arg(long)]
        trim: bool,
    },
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
enum HandArg {
    /// Every hand the file has data for.
    Auto,
    /// The right hand.
    Right,
    /// The left hand.
    Left,
    /// Both hands.
    Both,
}

#[derive(Clone, Copy, ValueEnum)]
enum SideArg {
    /// The right hand.
    Right,
    /// The left hand.
    Left,
}

#[derive(Clone, Copy, ValueEnum)]
enum PlaceArg {
    /// The signer's wrist position relative to the shoulders.
    Recorded,
    /// The clip's mean wrist position in front of the shoulder at shoulder height.
    Neutral,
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
    /// The sign's trained policy (`<signs>/<sign>/policy.yaml` and `policy.onnx`).
    Policy,
}

fn main() {
    // RUST_LOG overrides; DDS internals are chatty at info, so they default to warnings.
    let filter = std::env::var("RUST_LOG")
        .ok()
        .filter(|v| !v.trim().is_empty())
        .unwrap_or_else(|| {
            "info,rustdds=error,ros2_client=warn,ros2_client::distributions=error".into()
        });
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(tracing_subscriber::EnvFilter::new(filter))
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
            ImportFormat::Frankmocap {
                dir,
                output,
                fps,
                smooth,
                person,
                loop_mode,
            } => {
                if !(smooth.is_finite() && (0.0..=20.0).contains(&smooth)) {
                    bail!("--smooth must be between 0 and 20 frames");
                }
                let opts = frankmocap::Options {
                    fps,
                    smooth,
                    person,
                    loop_mode: match loop_mode {
                        LoopArg::None => motion::LoopMode::None,
                        LoopArg::Wrap => motion::LoopMode::Wrap,
                    },
                };
                let (clip, report) = frankmocap::import_dir(&model, &dir, &opts)?;
                if !report.missing_frames.is_empty() {
                    tracing::warn!(
                        "{} frame(s) without a person, interpolated: {:?}",
                        report.missing_frames.len(),
                        report.missing_frames
                    );
                }
                for (frame, side) in &report.missing_hands {
                    tracing::info!("frame {frame}: {side} hand not detected, interpolated");
                }
                warn_clamped(&deepmimic::ImportReport {
                    frames: report.frames,
                    clamped: report.clamped.clone(),
                    ..Default::default()
                });
                clip.save(&output)?;
                println!(
                    "{}: {} frames at {} fps -> {}",
                    dir.display(),
                    report.frames,
                    fps,
                    output.display()
                );
            }
            ImportFormat::Pose {
                file,
                output,
                hand,
                fps,
                smooth,
                person,
                depth,
                place,
                name,
                loop_mode,
                trim,
            } => {
                if !(smooth.is_finite() && (0.0..=20.0).contains(&smooth)) {
                    bail!("--smooth must be between 0 and 20 frames");
                }
                let opts = holistic::Options {
                    trim,
                    hands: match hand {
                        HandArg::Auto => holistic::Hands::Auto,
                        HandArg::Right => holistic::Hands::Right,
                        HandArg::Left => holistic::Hands::Left,
                        HandArg::Both => holistic::Hands::Both,
                    },
                    fps,
                    smooth,
                    person,
                    depth,
                    placement: match place {
                        PlaceArg::Recorded => holistic::Placement::Recorded,
                        PlaceArg::Neutral => holistic::Placement::Neutral,
                    },
                    loop_mode: match loop_mode {
                        LoopArg::None => motion::LoopMode::None,
                        LoopArg::Wrap => motion::LoopMode::Wrap,
                    },
                };
                let (mut clip, report) = holistic::import_file(&model, &file, &opts)?;
                if let Some(n) = name {
                    clip.name = n;
                }
                warn_clamped(&deepmimic::ImportReport {
                    frames: report.frames,
                    clamped: report.clamped.clone(),
                    ..Default::default()
                });
                clip.save(&output)?;
                println!(
                    "{}: {} frames at {} fps -> {}",
                    file.display(),
                    report.frames,
                    report.fps,
                    output.display()
                );
                if trim {
                    println!(
                        "  trimmed {} frame(s) of approach and {} of departure",
                        report.trimmed.0, report.trimmed.1
                    );
                }
                for h in &report.hands {
                    println!(
                        "  {} hand: detected in {} frames, depth x{:.0}; fingers within {:.1}° per bone (mean), wrist within {:.1} mm, hand orientation within {:.1}°",
                        h.side, h.detected, h.depth_scale, h.bone_error_deg, h.wrist_error_m * 1000.0, h.orientation_error_deg
                    );
                }
            }
            ImportFormat::Deepmimic { file, output, name } => {
                let (mut clip, report) = deepmimic::import_file(&model, &file)?;
                if let Some(n) = name {
                    clip.name = n;
                }
                log_deepmimic(&report);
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
            sign,
            signs,
            controller,
            steps,
            seeds,
            timesteps,
            out_dir,
            json,
        } => {
            if let Some(n) = seeds {
                if !matches!(controller, ControllerKind::Policy) {
                    bail!("--seeds trains policies: use it with --controller policy");
                }
                if sign.is_empty() {
                    bail!("--seeds needs --sign NAME[,NAME...]");
                }
                if n == 0 {
                    bail!("--seeds must be at least 1");
                }
                let mut cfg = config.clone();
                if let Some(t) = timesteps {
                    cfg.train.total_timesteps = t;
                }
                let table = seeds_table(&model, &cfg, &signs, &sign, n)?;
                let markdown = table.markdown();
                if let Some(dir) = out_dir {
                    std::fs::create_dir_all(&dir)
                        .with_context(|| format!("creating {}", dir.display()))?;
                    std::fs::write(dir.join("table.md"), &markdown)?;
                    std::fs::write(
                        dir.join("table.json"),
                        serde_json::to_string_pretty(&table)?,
                    )?;
                }
                if json {
                    println!("{}", serde_json::to_string(&table)?);
                } else {
                    print!("{markdown}");
                }
                return Ok(());
            }
            if sign.len() > 1 {
                bail!("evaluate one sign at a time (several only with --seeds)");
            }
            let sign = sign.into_iter().next();
            let clip = match &sign {
                Some(name) => sign_clip(&model, &signs, name)?,
                None => load_motion(&model, motion.as_deref())?,
            };
            let mut ctl: Box<dyn Controller> = match controller {
                ControllerKind::Retarget => Box::new(Retarget),
                ControllerKind::Policy => {
                    let Some(name) = &sign else {
                        bail!("--controller policy needs --sign NAME (policies belong to signs)");
                    };
                    let policy = load_policy(&model, &config, &signs, name)?;
                    Box::new(
                        policy
                            .controller(&model, config.sim.physics_hz, 0.0)
                            .map_err(anyhow::Error::msg)?,
                    )
                }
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
        Command::Train {
            sign,
            signs,
            seed,
            timesteps,
            out,
            quiet,
            replot,
        } => {
            let out = out.unwrap_or_else(|| signs.join(&sign));
            if replot {
                let csv = out.join("training.csv");
                let text = std::fs::read_to_string(&csv)
                    .with_context(|| format!("reading {}", csv.display()))?;
                let curve = signbot::train::plot::read_csv(&text)
                    .map_err(|e| anyhow::anyhow!("{}: {e}", csv.display()))?;
                let card = out.join(policy::CONTRACT_FILE);
                let contract = policy::Contract::from_yaml(
                    &std::fs::read_to_string(&card)
                        .with_context(|| format!("reading {}", card.display()))?,
                )
                .map_err(|e| anyhow::anyhow!("{}: {e}", card.display()))?;
                let png = out.join("training.png");
                std::fs::write(
                    &png,
                    signbot::train::plot::png(&curve, contract.results.retarget_score),
                )?;
                println!("wrote {}", png.display());
                return Ok(());
            }
            let mut cfg = config.train.clone();
            if let Some(s) = seed {
                cfg.seed = s;
            }
            if let Some(t) = timesteps {
                cfg.total_timesteps = t;
            }
            let source = signbot::motion::library::source(&signs, &sign)?;
            let origin = source.origin.clone();
            let clip = sign_clip(&model, &signs, &sign)?;
            eprintln!(
                "training `{sign}` ({origin}) for {} samples on {} worker(s), seed {}",
                cfg.total_timesteps, cfg.n_envs, cfg.seed
            );
            let learned = learn_with_progress(&model, &config, &cfg, &sign, &source, &clip, quiet)?;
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
        }
        Command::Sign { action } => match action {
            SignAction::Compile { file, output } => {
                let sign = Sign::load(&file)?;
                let origin = file.display().to_string();
                let (clip, report) = sign.compile(&model, &origin)?;
                report_residuals(&report);
                clip.save(&output)?;
                println!(
                    "{}: {} ({:.2} s, {} frames at {} fps) -> {}",
                    origin,
                    sign.gloss,
                    report.duration,
                    clip.len(),
                    clip.fps,
                    output.display()
                );
            }
            SignAction::List { signs } => {
                for (name, source) in signbot::motion::library::list(&signs) {
                    println!("{name:<12} {source}");
                }
            }
        },
        Command::Render {
            clip,
            sign,
            signs,
            close_up,
            columns,
            out,
            sheet,
            fps,
            frames,
        } => {
            if out.is_none() && sheet.is_none() {
                bail!("give --out FILE.gif and/or --sheet FILE.png");
            }
            if !(fps.is_finite() && fps > 0.0 && fps <= 100.0) {
                bail!("--fps must be in (0, 100]");
            }
            let r = Renderer::new(&model);
            if let Some(side) = close_up {
                let Some(path) = sheet else {
                    bail!("--close-up draws a --sheet FILE.png");
                };
                let clips = if sign.is_empty() {
                    match clip {
                        Some(p) => vec![load_motion(&model, Some(&p))?],
                        None => bail!("give a clip file or --sign NAME[,NAME...]"),
                    }
                } else {
                    sign.iter()
                        .map(|n| sign_clip(&model, &signs, n))
                        .collect::<Result<Vec<_>>>()?
                };
                let side = match side {
                    SideArg::Right => "right",
                    SideArg::Left => "left",
                };
                r.write_hand_sheet(&clips, side, &path, columns)?;
                println!(
                    "{} close-up(s) of the {side} hand -> {}",
                    clips.len(),
                    path.display()
                );
                return Ok(());
            }
            if sign.len() > 1 {
                bail!("several signs only with --close-up");
            }
            let clip = match (sign.first(), clip) {
                (Some(name), _) => sign_clip(&model, &signs, name)?,
                (None, Some(path)) => load_motion(&model, Some(&path))?,
                (None, None) => bail!("give a clip file or --sign NAME"),
            };
            if let Some(path) = out {
                let n = r.write_gif(&clip, &path, fps)?;
                println!("{}: {n} frames -> {}", clip.name, path.display());
            }
            if let Some(path) = sheet {
                r.write_sheet(&clip, &path, frames, columns)?;
                println!(
                    "{}: contact sheet of {frames} -> {}",
                    clip.name,
                    path.display()
                );
            }
        }
        Command::Perform {
            signs,
            speed,
            record,
            distro,
            split,
            epoch_ns,
            json,
        } => {
            if !(split.is_finite() && split > 0.0) {
                bail!("--split must be a positive number of seconds");
            }
            let distro = distro_of(distro);
            let signs = if signs.is_empty() {
                signbot::motion::library::PAPER_SIGNS
                    .map(String::from)
                    .to_vec()
            } else {
                signs
            };
            let outcome = perform_offline(
                &model,
                &config,
                &signs,
                speed,
                record.as_deref().map(|d| (d, distro, split)),
                epoch_ns,
            )?;
            if json {
                println!("{}", serde_json::to_string(&outcome)?);
            } else {
                println!(
                    "{} ({:.2} s): {}",
                    if outcome.success { "ok" } else { "failed" },
                    outcome.duration,
                    outcome.message
                );
                print_sign_scores(
                    outcome
                        .signs
                        .iter()
                        .map(|s| (s.sign.as_str(), s.score, s.steps, s.mean_reward)),
                );
            }
            if !outcome.success {
                std::process::exit(1);
            }
        }
        Command::Serve {
            fast,
            record,
            distro,
            split,
            ticks,
        } => {
            if !(split.is_finite() && split > 0.0) {
                bail!("--split must be a positive number of seconds");
            }
            let shutdown = Arc::new(AtomicBool::new(false));
            let flag = shutdown.clone();
            ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
                .context("installing the Ctrl-C handler")?;
            let opts = ServeOptions {
                fast,
                record: record.map(|d| (d, distro_of(distro), split)),
                max_ticks: ticks,
                domain_id: None,
            };
            ros::serve(&model, &config, &opts, &SystemClock::default(), shutdown)?;
        }
        Command::Call { what, mapping } => {
            let opts = ClientOptions {
                mapping: match mapping {
                    MappingArg::Enhanced => ServiceMapping::Enhanced,
                    MappingArg::Cyclone => ServiceMapping::Cyclone,
                },
                ..ClientOptions::default()
            };
            match what {
                CallWhat::Perform { signs, speed, json } => {
                    let r = ros::call_perform(&opts, &signs, speed)?;
                    if json {
                        println!("{}", serde_json::to_string(&r)?);
                    } else {
                        println!(
                            "{}: {} (score {:.1}, {:.2} s)",
                            if r.success { "ok" } else { "failed" },
                            r.message,
                            r.score,
                            r.duration
                        );
                        print_sign_scores(r.scores.iter().map(|s| {
                            (s.sign.as_str(), s.score, u64::from(s.steps), s.mean_reward)
                        }));
                    }
                    if !r.success {
                        std::process::exit(1);
                    }
                }
                CallWhat::List => {
                    let r = ros::call_list(&opts)?;
                    for (n, src) in r.names.iter().zip(&r.sources) {
                        println!("{n:<12} {src}");
                    }
                }
            }
        }
        Command::Echo { topic, count } => match topic {
            EchoTopic::JointStates => {
                ros::echo_joint_states(&ClientOptions::default(), count, |m| {
                    println!("{}", serde_json::to_string(m).expect("messages serialise"));
                })?;
            }
        },
        Command::Bench {
            steps,
            motion,
            policy,
            updates,
            signs,
            physics_only,
            json,
        } => {
            if steps == 0 {
                bail!("--steps must be at least 1");
            }
            let clip = load_motion(&model, motion.as_deref())?;
            let b = signbot::bench::physics(&model, &config.sim, &clip, steps)?;
            let mut out = serde_json::to_value(&b)?;
            if !json {
                println!(
                    "physics ({}): {:.0} steps/s ({:.1} µs/step, {:.1}× real time at {} Hz), {} DoF, {} bodies, {} substep(s), {} steps of `{}`",
                    b.engine, b.physics_steps_per_s, b.step_us, b.real_time_factor, b.physics_hz,
                    b.dofs, b.bodies, b.substeps, b.steps, b.clip
                );
            }
            if !physics_only {
                if updates > 0 {
                    let yes = sign_clip(&model, &signs, "yes")?;
                    let t = signbot::bench::training(
                        &model,
                        &config.sim,
                        &config.reward,
                        &yes,
                        &config.train,
                        updates,
                    )
                    .map_err(anyhow::Error::msg)?;
                    if !json {
                        println!(
                            "training: {:.0} samples/s ({} samples, {} worker(s), {})",
                            t.samples_per_s, t.samples, t.n_envs, t.net_arch
                        );
                    }
                    out["training"] = serde_json::to_value(&t)?;
                }
                let file = policy.unwrap_or_else(|| signs.join("yes").join(policy::ONNX_FILE));
                let (bytes, name) = if file.is_file() {
                    (
                        std::fs::read(&file)
                            .with_context(|| format!("reading {}", file.display()))?,
                        file.display().to_string(),
                    )
                } else {
                    let n = model.ndofs();
                    let mut rng = signbot::train::rng::Rng::new(0);
                    let agent = signbot::train::ppo::Agent::new(
                        signbot::imitation::env::obs_size(n),
                        n,
                        &config.train.ppo,
                        &mut rng,
                    );
                    (
                        signbot::train::export::onnx_bytes(&agent, "bench"),
                        "untrained export of the configured network".to_string(),
                    )
                };
                let i = signbot::bench::inference(
                    &bytes,
                    signbot::imitation::env::obs_size(model.ndofs()),
                    2000,
                    &name,
                )
                .map_err(anyhow::Error::msg)?;
                if !json {
                    println!(
                        "inference (tract, batch 1): median {:.1} µs, p99 {:.1} µs over {} runs of {}",
                        i.tract_median_us, i.tract_p99_us, i.runs, i.model
                    );
                }
                out["inference"] = serde_json::to_value(&i)?;
                let five: Vec<String> = signbot::motion::library::PAPER_SIGNS
                    .iter()
                    .map(|n| n.to_string())
                    .collect();
                let mut perform = config.perform.clone();
                perform.signs_dir = signs.clone();
                let l = signbot::bench::closed_loop(
                    &model,
                    &config.sim,
                    &config.reward,
                    &perform,
                    &five,
                )
                .map_err(anyhow::Error::msg)?;
                if !json {
                    println!(
                        "closed loop (fast mode): {:.1}× real time ({:.1} µs/tick, {} ticks, {} of {} signs by policy)",
                        l.real_time_factor, l.tick_us, l.ticks, l.by_policy, l.signs.len()
                    );
                }
                out["closed_loop"] = serde_json::to_value(&l)?;
            }
            if json {
                println!("{out}");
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
                log_deepmimic(&r);
            }
            Ok(clip)
        }
    }
}

/// Performs `signs` with no ROS: a quarter second of idle, the request, back to idle and a
/// quarter second more, recording every tick if asked.
fn perform_offline(
    model: &Model,
    config: &Config,
    signs: &[String],
    speed: f64,
    record: Option<(&Path, Distro, f64)>,
    epoch_ns: Option<u64>,
) -> Result<Outcome> {
    let mut p = Performer::new(model, &config.sim, &config.reward, &config.perform)?;
    p.set_measure_latency(record.is_some());
    let dt = p.dt();
    let epoch = epoch_ns.unwrap_or_else(|| {
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or(0)
    });
    let stamp = |tick: u64| epoch + (tick as f64 * dt * 1e9).round() as u64;
    let stats = LoopStats {
        rate_hz: 1.0 / dt,
        overruns: 0,
    };
    let mut recorder = match record {
        Some((dir, distro, split)) => Some(Recorder::create(
            dir,
            distro,
            &TopicNames::for_node(NODE_NAME),
            TickMessages::new(model, dt),
            model.urdf(),
            stamp(0),
            (split / dt).round().max(1.0) as u64,
        )?),
        None => None,
    };
    let lead = (0.25 / dt).round() as u64;
    let tick_once = |p: &mut Performer, rec: &mut Option<Recorder>| -> Result<()> {
        let r = p.tick()?;
        if let Some(rec) = rec {
            rec.record(&r, stamp(r.tick), &stats)?;
        }
        Ok(())
    };
    for _ in 0..lead {
        tick_once(&mut p, &mut recorder)?;
    }
    let request = Request {
        signs: signs.to_vec(),
        speed,
    };
    p.request(&request)?;
    let limit = (600.0 / dt) as u64;
    let mut n = 0;
    while p.busy() && n < limit {
        tick_once(&mut p, &mut recorder)?;
        n += 1;
    }
    for _ in 0..lead {
        tick_once(&mut p, &mut recorder)?;
    }
    if let Some(rec) = recorder {
        let ticks = rec.ticks();
        let dir = rec.finish()?;
        eprintln!("recorded {ticks} ticks into {}", dir.display());
    }
    p.take_finished()
        .pop()
        .ok_or_else(|| anyhow::anyhow!("the performance did not finish within 600 s"))
}

fn load_policy(model: &Model, config: &Config, signs: &Path, name: &str) -> Result<Arc<Policy>> {
    let source = signbot::motion::library::source(signs, name)?;
    let dir = signs.join(name);
    if !policy::exists(&dir) {
        bail!(
            "sign `{name}` has no policy: {} does not exist (train one with `signbot train --sign {name}`)",
            dir.join(policy::CONTRACT_FILE).display()
        );
    }
    Ok(Arc::new(Policy::load(
        &dir,
        model,
        config.sim.physics_hz,
        &source.text,
    )?))
}

/// Trains with a progress bar (updates, samples, last evaluation).
fn learn_with_progress(
    model: &Model,
    config: &Config,
    cfg: &TrainConfig,
    name: &str,
    source: &signbot::motion::library::SignSource,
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

/// The paper's final table (Table 3): ideal retargeting and learned policies, out of 2000.
const PAPER: [(&str, f64, f64, f64); 5] = [
    ("above", 1976.0, 1838.0, 13.0),
    ("snow", 1961.0, 1840.0, 9.0),
    ("father", 1954.0, 1568.0, 41.0),
    ("mother", 1961.0, 1685.0, 16.0),
    ("yes", 1967.0, 1780.0, 16.0),
];

#[derive(serde::Serialize)]
struct SeedRow {
    sign: String,
    retarget: f64,
    scores: Vec<f64>,
    mean: f64,
    std: f64,
    samples: u64,
    wall_s: Vec<f64>,
    paper_retarget: Option<f64>,
    paper_policy_mean: Option<f64>,
    paper_policy_std: Option<f64>,
}

#[derive(serde::Serialize)]
struct SeedTable {
    steps: usize,
    seeds: u64,
    rows: Vec<SeedRow>,
}

impl SeedTable {
    fn markdown(&self) -> String {
        let mut s = format!(
            "| sign | retargeting | policy (mean ± std, {} seed(s)) | policy / retargeting | samples per run | paper: retargeting | paper: policy | paper: ratio |\n|---|---:|---:|---:|---:|---:|---:|---:|\n",
            self.seeds
        );
        for r in &self.rows {
            let paper = match (r.paper_retarget, r.paper_policy_mean, r.paper_policy_std) {
                (Some(a), Some(m), Some(d)) => {
                    format!("{a:.0} | {m:.0} ± {d:.0} | {:.3}", m / a)
                }
                _ => "– | – | –".into(),
            };
            s.push_str(&format!(
                "| {} | {:.1} | {:.1} ± {:.1} | {:.4} | {} | {paper} |\n",
                r.sign,
                r.retarget,
                r.mean,
                r.std,
                r.mean / r.retarget,
                r.samples
            ));
        }
        s
    }
}

fn seeds_table(
    model: &Model,
    config: &Config,
    signs: &Path,
    names: &[String],
    seeds: u64,
) -> Result<SeedTable> {
    let mut rows = Vec::new();
    for name in names {
        let source = signbot::motion::library::source(signs, name)?;
        let clip = sign_clip(model, signs, name)?;
        let (mut scores, mut walls, mut retarget, mut samples) = (Vec::new(), Vec::new(), 0.0, 0);
        for seed in 0..seeds {
            let mut cfg = config.train.clone();
            cfg.seed = seed;
            let learned = learn_with_progress(
                model,
                config,
                &cfg,
                &format!("{name} seed {seed}"),
                &source,
                &clip,
                false,
            )?;
            let r = &learned.contract.results;
            eprintln!(
                "{name} seed {seed}: policy {:.1}, retargeting {:.1}",
                r.score, r.retarget_score
            );
            scores.push(r.score);
            walls.push(r.wall_s);
            retarget = r.retarget_score;
            samples = r.samples;
        }
        let mean = scores.iter().sum::<f64>() / scores.len() as f64;
        // Sample standard deviation over seeds (0 for one seed).
        let std = if scores.len() > 1 {
            (scores.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / (scores.len() - 1) as f64)
                .sqrt()
        } else {
            0.0
        };
        let paper = PAPER.iter().find(|p| p.0 == name);
        rows.push(SeedRow {
            sign: name.clone(),
            retarget,
            scores,
            mean,
            std,
            samples,
            wall_s: walls,
            paper_retarget: paper.map(|p| p.1),
            paper_policy_mean: paper.map(|p| p.2),
            paper_policy_std: paper.map(|p| p.3),
        });
    }
    Ok(SeedTable {
        steps: signbot::train::EVAL_STEPS,
        seeds,
        rows,
    })
}

/// One line per sign of a performance: name, score, steps, mean reward.
fn print_sign_scores<'a>(rows: impl Iterator<Item = (&'a str, f64, u64, f64)>) {
    for (sign, score, steps, mean_reward) in rows {
        println!(
            "  {sign:<10} score {score:>8.1} over {steps} steps (mean reward {mean_reward:.4})"
        );
    }
}

fn distro_of(d: DistroArg) -> Distro {
    match d {
        DistroArg::Jazzy => Distro::Jazzy,
        DistroArg::Humble => Distro::Humble,
    }
}

fn sign_clip(model: &Model, dir: &Path, name: &str) -> Result<Clip> {
    let (clip, report) = signbot::motion::library::clip(dir, name, model)
        .with_context(|| format!("loading sign `{name}`"))?;
    if let Some(report) = report {
        report_residuals(&report);
    }
    Ok(clip)
}

fn report_residuals(report: &signbot::motion::sign::CompileReport) {
    for (key, side, pos, rot) in &report.residuals {
        if *rot > 0.35 {
            tracing::info!(
                "{key}, {side} hand: palm orientation reached within {:.0}° (position within {:.1} mm)",
                rot.to_degrees(),
                pos * 1000.0
            );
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

/// What a DeepMimic import repaired or had to compromise on, then the clamped joints.
fn log_deepmimic(report: &deepmimic::ImportReport) {
    if report.normalised > 0 {
        tracing::info!(
            "normalised {} quaternion(s) whose norm was off by up to {:.4}",
            report.normalised,
            report.max_norm_error
        );
    }
    if let Some((shortest, longest)) = report.resampled {
        tracing::info!(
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
            "joint limits force jumps between equivalent angles: {}",
            list.join(", ")
        );
    }
    warn_clamped(report);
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
