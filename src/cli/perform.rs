//! `signbot perform`: signs played offline (no ROS) as fast as the machine allows,
//! optionally recorded into a bag.

use super::args::RecordArgs;
use super::{print_sign_scores, Ctx};
use anyhow::Result;
use clap::Args;
use signbot::config::Config;
use signbot::imitation::Retarget;
use signbot::interfaces::convert::{Fanout, MessageSink, TickMessages};
use signbot::model::Model;
use signbot::perform::run::{run, LoopOptions, Script};
use signbot::perform::{Clock, MockClock, Outcome, Performer, Request, SystemClock};
use signbot::record::{Distro, RecorderThread};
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

/// Performs `signs` with no ROS, on the node's loop with a mock clock (as fast as the
/// machine allows): a quarter second of idle, the request, back to idle and a quarter second
/// more, recording every tick if asked.
fn perform_offline(
    model: &std::sync::Arc<Model>,
    config: &Config,
    signs: &[String],
    speed: f64,
    record: Option<(&Path, Distro, f64)>,
    epoch_ns: Option<u64>,
) -> Result<Outcome> {
    let mut p = Performer::new(model, &config.sim, &config.reward, &config.perform)?;
    p.set_controller(Box::new(Retarget::for_body(&config.retarget, model)));
    p.set_measure_latency(record.is_some());
    let dt = p.dt();
    // The one reading of the wall clock: when the run is said to happen.
    let epoch = epoch_ns.unwrap_or_else(|| SystemClock::default().epoch_ns());
    let mut clock = MockClock::new(epoch);
    let mut recorder = match record {
        Some((dir, distro, split)) => Some(RecorderThread::start(
            dir,
            distro,
            split,
            model.urdf(),
            epoch,
            dt,
            config.node.diagnostics_rate,
        )?),
        None => None,
    };
    let lead = (0.25 / dt).round() as u64;
    let request = Request {
        signs: signs.to_vec(),
        speed,
    };
    let mut script = Script::new(lead, request, lead);
    let sinks: Vec<&mut dyn MessageSink> = recorder
        .iter_mut()
        .map(|r| r as &mut dyn MessageSink)
        .collect();
    let hardware = p.plant().hardware_id();
    let mut fanout = Fanout::new(TickMessages::new(model, &hardware, dt), sinks);
    let options = LoopOptions {
        paced: false,
        max_ticks: Some(2 * lead + (600.0 / dt) as u64),
    };
    run(
        &mut p,
        &mut script,
        &mut [&mut fanout],
        &mut clock,
        options,
        &|| false,
    )?;
    drop(fanout);
    if let Some(rec) = &recorder {
        eprintln!(
            "recorded {} ticks into {}",
            rec.ticks(),
            rec.dir().display()
        );
    }
    if let Some(refused) = script.refused() {
        anyhow::bail!("{refused}");
    }
    script
        .outcome()
        .cloned()
        .ok_or_else(|| anyhow::anyhow!("the performance did not finish within 600 s"))
}
