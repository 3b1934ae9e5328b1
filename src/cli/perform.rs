//! `signbot perform`: signs played offline (no ROS) as fast as the machine allows,
//! optionally recorded into a bag.

use super::args::RecordArgs;
use super::{print_sign_scores, Ctx};
use anyhow::Result;
use clap::Args;
use signbot::config::{Config, NODE_NAME};
use signbot::interfaces::convert::{LoopStats, TickMessages};
use signbot::model::Model;
use signbot::perform::{Outcome, Performer, Request};
use signbot::record::{Distro, Recorder, TopicNames};
use std::path::Path;

#[derive(Args)]
pub struct PerformArgs {
    /// Signs to perform, in order (default: the paper's five).
    signs: Vec<String>,
    /// Playback speed.
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    #[command(flatten)]
    record: RecordArgs,
    /// Time stamp of the first tick, nanoseconds since the epoch (default: now).
    #[arg(long)]
    epoch_ns: Option<u64>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

impl PerformArgs {
    pub fn run(self, ctx: &Ctx) -> Result<()> {
        let bag = self.record.bag()?;
        let signs = if self.signs.is_empty() {
            signbot::motion::library::PAPER_SIGNS
                .map(String::from)
                .to_vec()
        } else {
            self.signs
        };
        let outcome = perform_offline(
            &ctx.model,
            &ctx.config,
            &signs,
            self.speed,
            bag.as_ref()
                .map(|(d, distro, split)| (d.as_path(), *distro, *split)),
            self.epoch_ns,
        )?;
        if self.json {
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
        Ok(())
    }
}

/// Performs `signs` with no ROS: a quarter second of idle, the request, back to idle and a
/// quarter second more, recording every tick if asked.
fn perform_offline(
    model: &std::sync::Arc<Model>,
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
