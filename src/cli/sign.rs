//! `signbot sign`: compile a sign file into a clip, or list the signs on hand.

use super::args::SignsArgs;
use super::{report_residuals, Ctx};
use anyhow::Result;
use clap::{Args, Subcommand};
use signbot::motion::sign::Sign;
use std::path::PathBuf;

#[derive(Args)]
pub struct SignArgs {
    #[command(subcommand)]
    action: SignAction,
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
        #[command(flatten)]
        signs: SignsArgs,
    },
}

impl SignArgs {
    pub fn run(self, ctx: &Ctx) -> Result<()> {
        match self.action {
            SignAction::Compile { file, output } => {
                let sign = Sign::load(&file)?;
                let origin = file.display().to_string();
                let (clip, report) = sign.compile(&ctx.model, &origin)?;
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
                for (name, source) in signbot::motion::library::list(&signs.signs) {
                    println!("{name:<12} {source}");
                }
            }
        }
        Ok(())
    }
}
