//! `signbot render`: a motion drawn from the front and the side (an animated GIF and/or a
//! PNG contact sheet), or hand close-ups of several signs on one sheet.

use super::args::SignsArgs;
use super::{load_motion, sign_clip, Ctx};
use anyhow::{bail, Result};
use clap::{Args, ValueEnum};
use signbot::render::Renderer;
use std::path::PathBuf;

#[derive(Args)]
pub struct RenderArgs {
    /// Motion: a signbot clip or DeepMimic file (or use --sign).
    clip: Option<PathBuf>,
    /// A sign by name, from --signs (default: policies/) or the built-in set; several
    /// (comma-separated) only with --close-up.
    #[arg(long, conflicts_with = "clip", value_delimiter = ',')]
    sign: Vec<String>,
    #[command(flatten)]
    signs: SignsArgs,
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
    /// Instead of one motion: every sign of the ASL-LEX lexicon on one labelled --sheet,
    /// each at its first hold (where its first key is reached), from the front.
    #[arg(long, conflicts_with_all = ["clip", "sign", "close_up"])]
    lexicon: bool,
}

/// The hand of a close-up (the renderer takes the side's link-name prefix).
#[derive(Clone, Copy, ValueEnum)]
enum SideArg {
    /// The right hand.
    Right,
    /// The left hand.
    Left,
}

impl RenderArgs {
    pub fn run(self, ctx: &Ctx) -> Result<()> {
        if self.out.is_none() && self.sheet.is_none() {
            bail!("give --out FILE.gif and/or --sheet FILE.png");
        }
        if !(self.fps.is_finite() && self.fps > 0.0 && self.fps <= 100.0) {
            bail!("--fps must be in (0, 100]");
        }
        let r = Renderer::new(&ctx.model);
        if self.lexicon {
            return self.lexicon_sheet(ctx, &r);
        }
        if let Some(side) = self.close_up {
            return self.close_ups(ctx, &r, side);
        }
        if self.sign.len() > 1 {
            bail!("several signs only with --close-up");
        }
        let clip = match (self.sign.first(), &self.clip) {
            (Some(name), _) => sign_clip(&ctx.model, &self.signs.signs, name)?,
            (None, Some(path)) => load_motion(&ctx.model, Some(path))?,
            (None, None) => bail!("give a clip file or --sign NAME"),
        };
        if let Some(path) = &self.out {
            let n = r.write_gif(&clip, path, self.fps)?;
            println!("{}: {n} frames -> {}", clip.name, path.display());
        }
        if let Some(path) = &self.sheet {
            r.write_sheet(&clip, path, self.frames, self.columns)?;
            println!(
                "{}: contact sheet of {} -> {}",
                clip.name,
                self.frames,
                path.display()
            );
        }
        Ok(())
    }

    /// Every lexicon sign at its first hold, labelled with its gloss, on the sheet.
    fn lexicon_sheet(&self, ctx: &Ctx, r: &Renderer) -> Result<()> {
        use signbot::motion::library;
        let Some(path) = &self.sheet else {
            bail!("--lexicon draws a --sheet FILE.png");
        };
        let progress = indicatif::ProgressBar::new(library::LEXICON.len() as u64);
        let mut items = Vec::new();
        let mut skipped = Vec::new();
        for (name, _) in library::LEXICON {
            progress.inc(1);
            // The folder's or the hand-written sign of that name first, as the node plays it.
            let source = library::source(&self.signs.signs, name)?;
            match source.clip(&ctx.model) {
                Ok((clip, report)) => {
                    let t = report
                        .as_ref()
                        .and_then(|r| r.keys.first())
                        .map_or(clip.duration() / 2.0, |k| (k.1 + k.2) / 2.0);
                    let gloss =
                        signbot::motion::sign::Sign::from_toml(&source.text, &source.origin)
                            .map(|s| s.gloss)
                            .unwrap_or_else(|_| name.to_uppercase());
                    items.push((gloss, clip.pose(t)));
                }
                Err(e) => skipped.push(format!("{name}: {e}")),
            }
        }
        progress.finish_and_clear();
        r.write_labelled_sheet(&items, path, self.columns)?;
        println!(
            "{} lexicon signs on {} -> {}",
            items.len(),
            ctx.model.name,
            path.display()
        );
        for s in &skipped {
            println!("  not drawn: {s}");
        }
        Ok(())
    }

    /// One close-up of `side`'s hand per sign (or of the clip) on the sheet.
    fn close_ups(&self, ctx: &Ctx, r: &Renderer, side: SideArg) -> Result<()> {
        let Some(path) = &self.sheet else {
            bail!("--close-up draws a --sheet FILE.png");
        };
        let clips = if self.sign.is_empty() {
            match &self.clip {
                Some(p) => vec![load_motion(&ctx.model, Some(p))?],
                None => bail!("give a clip file or --sign NAME[,NAME...]"),
            }
        } else {
            self.sign
                .iter()
                .map(|n| sign_clip(&ctx.model, &self.signs.signs, n))
                .collect::<Result<Vec<_>>>()?
        };
        let side = match side {
            SideArg::Right => "right",
            SideArg::Left => "left",
        };
        r.write_hand_sheet(&clips, side, path, self.columns)?;
        println!(
            "{} close-up(s) of the {side} hand -> {}",
            clips.len(),
            path.display()
        );
        Ok(())
    }
}
