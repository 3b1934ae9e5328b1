//! `signbot mock-robot`: a stand-in for a robot under ros2_control (see
//! [`signbot::ros::run_mock_robot`]).

use super::Ctx;
use anyhow::{bail, Context, Result};
use clap::Args;
use signbot::ros::{self, MockOptions, SystemClock};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(Args)]
pub struct MockRobotArgs {
    /// State rate (Hz).
    #[arg(long, default_value_t = 240.0)]
    rate: f64,
    /// First-order lag of every joint toward its command (s); 0 follows at once.
    #[arg(long, default_value_t = 0.0)]
    lag: f64,
    /// Fault mode: stop publishing joint states after this many seconds.
    #[arg(long)]
    fault_after: Option<f64>,
    /// Stop after this many ticks.
    #[arg(long)]
    ticks: Option<u64>,
    /// Forward position commands (std_msgs/Float64MultiArray, the robot's joint order).
    #[arg(long, default_value = "/forward_position_controller/commands")]
    commands_topic: String,
    /// Trajectories (trajectory_msgs/JointTrajectory, named joints).
    #[arg(long, default_value = "/joint_trajectory_controller/joint_trajectory")]
    trajectory_topic: String,
    /// Joint states (sensor_msgs/JointState).
    #[arg(long, default_value = "/joint_states")]
    states_topic: String,
}

impl MockRobotArgs {
    pub fn run(self, ctx: &Ctx) -> Result<()> {
        if !(self.rate.is_finite() && self.rate > 0.0 && self.rate <= 10_000.0) {
            bail!("--rate must be in (0, 10000] Hz, got {}", self.rate);
        }
        if !(self.lag.is_finite() && self.lag >= 0.0) {
            bail!("--lag must be >= 0 s, got {}", self.lag);
        }
        if let Some(f) = self.fault_after.filter(|f| !(f.is_finite() && *f >= 0.0)) {
            bail!("--fault-after must be >= 0 s, got {f}");
        }
        let opts = MockOptions {
            rate_hz: self.rate,
            lag_s: self.lag,
            fault_after_s: self.fault_after,
            ticks: self.ticks,
            commands_topic: self.commands_topic,
            trajectory_topic: self.trajectory_topic,
            states_topic: self.states_topic,
            domain_id: None,
        };
        let shutdown = Arc::new(AtomicBool::new(false));
        let flag = shutdown.clone();
        ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
            .context("installing the Ctrl-C handler")?;
        tracing::info!(
            "mock robot `{}`: {} joints, states on {} at {} Hz",
            ctx.model.name,
            ctx.model.ndofs(),
            opts.states_topic,
            opts.rate_hz
        );
        let stats = ros::run_mock_robot(&ctx.model, &opts, &mut SystemClock::default(), &shutdown)?;
        tracing::info!(
            "mock robot done: {} ticks, {} joint states ({} not published), {} commands, {} refused",
            stats.ticks,
            stats.published,
            stats.dropped,
            stats.commands,
            stats.refused
        );
        Ok(())
    }
}
