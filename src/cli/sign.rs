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
    ///
    /// With `--against asl-lex`: the sign played once in simulation by retargeting, and
    /// what its simulated joints show (hands, handshape, location, contact, movement,
    /// repetition) against what ASL-LEX codes; without a sign, every sign that has codes,
    /// with the agreement per parameter.
    Check {
        /// A sign's name or word (in --signs or built in) or a sign file (TOML); with
        /// --against, none checks every sign ASL-LEX codes.
        sign: Option<String>,
        #[command(flatten)]
        signs: SignsArgs,
        /// Compare the performed motion with a phonological database.
        #[arg(long, value_enum)]
        against: Option<Against>,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// List the signs found in --signs and the built-in set (the paper's five, the
    /// alphabet, ASL-LEX's 300 most frequent signs), with where each comes from.
    List {
        #[command(flatten)]
        signs: SignsArgs,
        /// Also compile each on the body and say which it cannot make (exit status 1 if any).
        #[arg(long)]
        check: bool,
    },
}

/// What a sign is checked against.
#[derive(Clone, Copy, clap::ValueEnum)]
enum Against {
    /// ASL-LEX 2.0's codes of the sign (from its `[asl_lex]` table, or the lexicon's sign of
    /// the same name for a hand-written one).
    AslLex,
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
            SignAction::Check {
                sign,
                signs,
                against: Some(Against::AslLex),
                json,
            } => check_against_asl_lex(ctx, sign.as_deref(), &signs, json)?,
            SignAction::Check {
                sign: Some(sign),
                signs,
                against: None,
                json,
            } => check(ctx, &sign, &signs, json)?,
            SignAction::Check { sign: None, .. } => {
                anyhow::bail!("name a sign to check (or give --against asl-lex to check them all)")
            }
            SignAction::List { signs, check } => list(ctx, &signs, check)?,
        }
        Ok(())
    }
}

/// `sign list`: every sign and where it comes from; with `check`, whether the body makes it.
fn list(ctx: &Ctx, signs: &SignsArgs, check: bool) -> Result<()> {
    let all = library::list(&signs.signs);
    let w = all.iter().map(|(n, _)| n.len()).max().unwrap_or(4);
    let mut failed = 0;
    for (name, source) in &all {
        let status = if check {
            match library::clip(&signs.signs, name, &ctx.model) {
                Ok(_) => "  ok".to_owned(),
                Err(e) => {
                    failed += 1;
                    format!("  does not compile: {e}")
                }
            }
        } else {
            String::new()
        };
        println!("{name:<w$} {source}{status}");
    }
    if failed > 0 {
        anyhow::bail!(
            "{failed} of {} signs do not compile on {}",
            all.len(),
            ctx.model.name
        );
    }
    Ok(())
}

/// `sign check --against asl-lex`: one sign, or every sign ASL-LEX codes.
fn check_against_asl_lex(
    ctx: &Ctx,
    word: Option<&str>,
    signs: &SignsArgs,
    json: bool,
) -> Result<()> {
    use signbot::imitation::phonology;
    let names: Vec<String> = match word {
        Some(w) => vec![library::Index::of(&signs.signs).resolve(w)?],
        None => library::list(&signs.signs)
            .into_iter()
            .map(|(n, _)| n)
            .collect(),
    };
    let progress = indicatif::ProgressBar::new(names.len() as u64);
    let mut rows = Vec::new();
    let mut failed = Vec::new();
    for name in &names {
        progress.inc(1);
        let source = library::source(&signs.signs, name)?;
        let Some(codes) = source.asl_lex() else {
            if word.is_some() {
                anyhow::bail!("{}: ASL-LEX codes no sign `{name}`", source.origin);
            }
            continue;
        };
        let clip = match source.clip(&ctx.model) {
            Ok((clip, _)) => clip,
            Err(e) => {
                failed.push(format!("{name}: {e}"));
                continue;
            }
        };
        let checked = phonology::check(&ctx.model, &ctx.config, &clip, &codes)?;
        rows.push((name.clone(), checked));
    }
    progress.finish_and_clear();
    if json {
        let out: Vec<_> = rows
            .iter()
            .map(|(n, c)| serde_json::json!({"sign": n, "body": ctx.model.name, "check": c}))
            .collect();
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let params = [
        "hands",
        "handshape",
        "location",
        "contact",
        "movement",
        "repetition",
    ];
    if let [(name, c)] = rows.as_slice() {
        println!(
            "{name} on {}: retargeting scores {:.1} per 2000 steps",
            ctx.model.name, c.score
        );
        println!(
            "  {:<11} {:<28} {:<28} agrees",
            "parameter", "ASL-LEX", "motion"
        );
        for a in &c.agreements {
            let agrees = match a.agrees {
                Some(true) => "yes",
                Some(false) => "NO",
                None => "-",
            };
            println!(
                "  {:<11} {:<28} {:<28} {agrees}  {}",
                a.parameter, a.coded, a.observed, a.note
            );
        }
        return Ok(());
    }
    // The lexicon-wide table: agreement per parameter, then each disagreement.
    println!(
        "{} signs with ASL-LEX codes on {}; retargeting scores {:.1} to {:.1} per 2000 steps",
        rows.len(),
        ctx.model.name,
        rows.iter().map(|r| r.1.score).fold(f64::INFINITY, f64::min),
        rows.iter().map(|r| r.1.score).fold(0.0, f64::max)
    );
    println!(
        "  {:<11} {:>7} {:>8} {:>9}",
        "parameter", "agree", "checked", "agreement"
    );
    for p in params {
        let checked: Vec<bool> = rows
            .iter()
            .flat_map(|(_, c)| c.agreements.iter())
            .filter(|a| a.parameter == p)
            .filter_map(|a| a.agrees)
            .collect();
        let agree = checked.iter().filter(|&&a| a).count();
        println!(
            "  {p:<11} {agree:>7} {:>8} {:>8.1}%",
            checked.len(),
            100.0 * agree as f64 / checked.len().max(1) as f64
        );
    }
    for (name, c) in &rows {
        for a in c.agreements.iter().filter(|a| a.agrees == Some(false)) {
            println!(
                "  {name}: {}: ASL-LEX {}, motion {}{}",
                a.parameter,
                a.coded,
                a.observed,
                if a.note.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", a.note)
                }
            );
        }
    }
    for f in &failed {
        println!("  does not compile: {f}");
    }
    Ok(())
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
