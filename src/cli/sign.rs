//! `signbot sign`: compile a sign file into a clip, or list the signs on hand.

use super::args::SignsArgs;
use super::{report_residuals, Ctx};
use anyhow::Result;
use clap::{Args, Subcommand};
use signbot::motion::library;
use signbot::motion::sign::{CompileReport, Sign};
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
    /// How well the body makes a sign: per key and hand, the placed point's distance from
    /// its location, palm and finger direction errors, the handshape's fingertip error,
    /// fingers the body lacks for it and arm joints at a limit.
    Check {
        /// A sign's name (in --signs or built in) or a sign file (TOML).
        sign: String,
        #[command(flatten)]
        signs: SignsArgs,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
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
            SignAction::Check { sign, signs, json } => check(ctx, &sign, &signs, json)?,
            SignAction::List { signs } => {
                for (name, source) in signbot::motion::library::list(&signs.signs) {
                    println!("{name:<12} {source}");
                }
            }
        }
        Ok(())
    }
}

/// `sign check`: the compile (or transfer) report of one sign on the body.
fn check(ctx: &Ctx, name: &str, signs: &SignsArgs, json: bool) -> Result<()> {
    let (origin, report) = if name.ends_with(".toml") {
        let sign = Sign::load(std::path::Path::new(name))?;
        (name.to_owned(), sign.compile(&ctx.model, name)?.1)
    } else {
        let source = library::source(&signs.signs, name)?;
        let (_, report) = source.clip(&ctx.model)?;
        let report = report.ok_or_else(|| {
            anyhow::anyhow!(
                "{}: a clip on this body's own joints has nothing to check",
                source.origin
            )
        })?;
        (source.origin, report)
    };
    if json {
        let out = serde_json::json!({
            "sign": name,
            "source": origin,
            "body": ctx.model.name,
            "duration": report.duration,
            "hands": report.hands,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        print_check(&ctx.model.name, name, &report);
    }
    Ok(())
}

fn print_check(body: &str, name: &str, report: &CompileReport) {
    println!("{name} on {body}:");
    let w = report
        .hands
        .iter()
        .map(|h| h.key.len())
        .max()
        .unwrap_or(3)
        .max(3);
    println!(
        "  {:<w$} {:<5} {:<22} {:>8} {:>6} {:>8} {:>9} {:>9}  notes",
        "key", "hand", "point -> location", "dist mm", "palm°", "fingers°", "shape", "tips mm"
    );
    let deg = |v: Option<f64>| v.map_or("-".to_owned(), |v| format!("{v:.0}"));
    for h in &report.hands {
        let mut notes = Vec::new();
        if !h.cannot_form.is_empty() {
            notes.push(format!(
                "cannot form: no {} finger",
                h.cannot_form.join(", ")
            ));
        }
        if !h.at_limit.is_empty() {
            notes.push(format!("at limit: {}", h.at_limit.join(", ")));
        }
        println!(
            "  {:<w$} {:<5} {:<22} {:>8.1} {:>6} {:>8} {:>9} {:>9.1}  {}",
            h.key,
            h.side,
            format!("{} -> {}", h.site, h.location),
            h.location_error * 1000.0,
            deg(h.palm_error_deg),
            deg(h.fingers_error_deg),
            h.handshape.as_deref().unwrap_or("-"),
            h.fingertip_error * 1000.0,
            notes.join("; ")
        );
    }
}
