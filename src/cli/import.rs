//! `signbot import`: motions from FrankMocap, MediaPipe Holistic (`.pose`) and DeepMimic
//! files converted into signbot clips.

use super::args::choice;
use super::{log_deepmimic, warn_clamped, Ctx, LOG};
use anyhow::{bail, Result};
use clap::{Args, Subcommand};
use signbot::model::Model;
use signbot::motion::holistic::{Hands, Placement};
use signbot::motion::{asllex, deepmimic, frankmocap, holistic, LoopMode};
use std::path::PathBuf;

#[derive(Args)]
pub struct ImportArgs {
    #[command(subcommand)]
    format: ImportFormat,
}

#[derive(Subcommand)]
enum ImportFormat {
    /// FrankMocap `--save_pred_pkl` output (a folder of NNNNN_prediction_result.pkl, or its parent).
    Frankmocap(Frankmocap),
    /// MediaPipe Holistic keypoints in a `.pose` file (pose-format v0.0-0.2): real signers'
    /// hands and arms retargeted onto the body.
    Pose(Pose),
    /// A DeepMimic motion file (44-value body or the authors' 76-value whole body).
    Deepmimic(Deepmimic),
    /// ASL-LEX 2.0's signs.csv: one sign file per entry, compiled from its phonology
    /// (`DIR/<name>/sign.toml`, with the licence notice), each checked on the body.
    AslLex(AslLex),
}

#[derive(Args)]
struct AslLex {
    /// ASL-LEX 2.0's signs.csv.
    file: PathBuf,
    /// Output folder (a lexicon: one folder per sign).
    #[arg(short, long)]
    output: PathBuf,
    /// Only the N most frequent entries.
    #[arg(long)]
    top: Option<usize>,
    /// Only entries whose frequency rating (1–7) is at least this.
    #[arg(long)]
    min_frequency: Option<f64>,
}

#[derive(Args)]
struct Frankmocap {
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
    #[arg(long = "loop", value_parser = choice::<LoopMode>(), default_value_t = LoopMode::None)]
    loop_mode: LoopMode,
}

#[derive(Args)]
struct Pose {
    /// The .pose file.
    file: PathBuf,
    /// Output clip.
    #[arg(short, long)]
    output: PathBuf,
    /// Which hands to import (auto: every hand the file has data for).
    #[arg(long, value_parser = choice::<Hands>(), default_value_t = Hands::Auto)]
    hand: Hands,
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
    #[arg(long, value_parser = choice::<Placement>(), default_value_t = Placement::Recorded)]
    place: Placement,
    /// Clip name (default: the file name).
    #[arg(long)]
    name: Option<String>,
    /// Loop mode of the clip.
    #[arg(long = "loop", value_parser = choice::<LoopMode>(), default_value_t = LoopMode::None)]
    loop_mode: LoopMode,
    /// Cut the hand's approach and departure: keep the frames from when the wrist
    /// first slows down to when it last moves slowly (for recordings of one sign).
    #[arg(long)]
    trim: bool,
}

#[derive(Args)]
struct Deepmimic {
    /// The DeepMimic JSON file.
    file: PathBuf,
    /// Output clip.
    #[arg(short, long)]
    output: PathBuf,
    /// Clip name (default: the file name).
    #[arg(long)]
    name: Option<String>,
}

impl ImportArgs {
    pub fn run(self, ctx: &Ctx) -> Result<()> {
        match self.format {
            ImportFormat::Frankmocap(a) => a.run(&ctx.model),
            ImportFormat::Pose(a) => a.run(&ctx.model),
            ImportFormat::Deepmimic(a) => a.run(&ctx.model),
            ImportFormat::AslLex(a) => a.run(&ctx.model),
        }
    }
}

fn check_smooth(smooth: f64) -> Result<()> {
    if !(smooth.is_finite() && (0.0..=20.0).contains(&smooth)) {
        bail!("--smooth must be between 0 and 20 frames");
    }
    Ok(())
}

impl Frankmocap {
    fn run(self, model: &Model) -> Result<()> {
        check_smooth(self.smooth)?;
        let opts = frankmocap::Options {
            fps: self.fps,
            smooth: self.smooth,
            person: self.person,
            loop_mode: self.loop_mode,
        };
        let (clip, report) = frankmocap::import_dir(model, &self.dir, &opts)?;
        if !report.missing_frames.is_empty() {
            tracing::warn!(
                target: LOG,
                "{} frame(s) without a person, interpolated: {:?}",
                report.missing_frames.len(),
                report.missing_frames
            );
        }
        for (frame, side) in &report.missing_hands {
            tracing::info!(target: LOG, "frame {frame}: {side} hand not detected, interpolated");
        }
        warn_clamped(report.frames, &report.clamped);
        clip.save(&self.output)?;
        println!(
            "{}: {} frames at {} fps -> {}",
            self.dir.display(),
            report.frames,
            self.fps,
            self.output.display()
        );
        Ok(())
    }
}

impl Pose {
    fn run(self, model: &Model) -> Result<()> {
        check_smooth(self.smooth)?;
        let opts = holistic::Options {
            trim: self.trim,
            hands: self.hand,
            fps: self.fps,
            smooth: self.smooth,
            person: self.person,
            depth: self.depth,
            placement: self.place,
            loop_mode: self.loop_mode,
        };
        let (mut clip, report) = holistic::import_file(model, &self.file, &opts)?;
        if let Some(n) = self.name {
            clip.name = n;
        }
        warn_clamped(report.frames, &report.clamped);
        clip.save(&self.output)?;
        println!(
            "{}: {} frames at {} fps -> {}",
            self.file.display(),
            report.frames,
            report.fps,
            self.output.display()
        );
        if self.trim {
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
        Ok(())
    }
}

impl Deepmimic {
    fn run(self, model: &Model) -> Result<()> {
        let (mut clip, report) = deepmimic::import_file(model, &self.file)?;
        if let Some(n) = self.name {
            clip.name = n;
        }
        log_deepmimic(&report);
        clip.save(&self.output)?;
        println!(
            "{}: {} frames at {:.1} fps ({}-value DeepMimic) -> {}",
            self.file.display(),
            report.frames,
            clip.fps,
            report.columns,
            self.output.display()
        );
        Ok(())
    }
}

impl AslLex {
    fn run(self, model: &Model) -> Result<()> {
        if let Some(f) = self.min_frequency {
            if !(1.0..=7.0).contains(&f) {
                bail!("--min-frequency must be between 1 and 7 (ASL-LEX's rating scale)");
            }
        }
        let entries = asllex::read(&self.file)?;
        let chosen = asllex::select(&entries, self.top, self.min_frequency);
        let progress = indicatif::ProgressBar::new(chosen.len() as u64);
        let mut failed = Vec::new();
        let mut names = std::collections::BTreeMap::new();
        for entry in &chosen {
            progress.inc(1);
            let compiled = asllex::compile(entry)?;
            if let Some(other) = names.insert(compiled.name.clone(), entry.id().to_owned()) {
                bail!(
                    "entries `{other}` and `{}` both make the sign name `{}`",
                    entry.id(),
                    compiled.name
                );
            }
            let dir = self.output.join(&compiled.name);
            signbot::file::create_dir(&dir)?;
            let path = dir.join("sign.toml");
            signbot::file::write(&path, &compiled.toml)?;
            // Checked as the node will load it: compiled on this body.
            let origin = path.display().to_string();
            let sign = signbot::motion::sign::Sign::from_toml(&compiled.toml, &origin)?;
            if let Err(e) = sign.compile(model, &origin) {
                failed.push(e.to_string());
            }
        }
        progress.finish_and_clear();
        signbot::file::write(
            &self.output.join("NOTICE.md"),
            notice(&self.file, chosen.len()),
        )?;
        println!(
            "{}: {} of {} entries -> {} ({} compile on {})",
            self.file.display(),
            chosen.len(),
            entries.len(),
            self.output.display(),
            chosen.len() - failed.len(),
            model.name
        );
        for f in &failed {
            println!("  does not compile: {f}");
        }
        if !failed.is_empty() {
            bail!("{} sign(s) do not compile on {}", failed.len(), model.name);
        }
        Ok(())
    }
}

/// The licence notice a folder of signs derived from ASL-LEX carries.
fn notice(source: &std::path::Path, n: usize) -> String {
    format!(
        "# Signs compiled from ASL-LEX 2.0\n\n\
         Each `*/sign.toml` here ({n} signs) was compiled by `signbot import asl-lex` from the\n\
         phonological coding of one ASL-LEX 2.0 entry (`{}`); the file's `[asl_lex]` table\n\
         holds the entry's codes and lists what the compiler chose where ASL-LEX codes nothing.\n\n\
         Licence: Creative Commons Attribution-NonCommercial 4.0 International (CC BY-NC 4.0),\n\
         <https://creativecommons.org/licenses/by-nc/4.0/>: these files may be shared and adapted\n\
         with attribution, for non-commercial purposes; what is made from them keeps this notice\n\
         and licence, apart from signbot's Apache-2.0 code.\n\n\
         Attribution: Caselli, N., Sevcikova, Z., Cohen-Goldberg, A., Emmorey, K. (2017), ASL-LEX:\n\
         A lexical database of American Sign Language, Behavior Research Methods 49(2). ASL-LEX\n\
         2.0: Sehyr, Z. S., Caselli, N., Cohen-Goldberg, A. M., Emmorey, K. (2021), The ASL-LEX\n\
         2.0 Project: A database of lexical and phonological properties for 2,723 signs in\n\
         American Sign Language, Journal of Deaf Studies and Deaf Education 26(2).\n",
        source.display()
    )
}
