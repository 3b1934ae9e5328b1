//! `signbot serve`: the ROS 2 node, until Ctrl-C or `--ticks`.

use super::args::RecordArgs;
use super::Ctx;
use anyhow::{Context, Result};
use clap::Args;
use signbot::ros::{self, ServeOptions, SystemClock};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(Args)]
pub struct ServeArgs {
    /// Run as fast as possible instead of in real time.
    #[arg(long)]
    fast: bool,
    #[command(flatten)]
    record: RecordArgs,
    /// Stop after this many control ticks.
    #[arg(long)]
    ticks: Option<u64>,
}

impl ServeArgs {
    pub fn run(self, ctx: &Ctx) -> Result<()> {
        let record = self.record.bag()?;
        let shutdown = Arc::new(AtomicBool::new(false));
        let flag = shutdown.clone();
        ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
            .context("installing the Ctrl-C handler")?;
        let opts = ServeOptions {
            fast: self.fast,
            record,
            max_ticks: self.ticks,
            domain_id: None,
        };
        ros::serve(
            &ctx.model,
            &ctx.config,
            &opts,
            &mut SystemClock::default(),
            shutdown,
        )?;
        Ok(())
    }
}
