//! The identification run (`signbot identify`): the node plays a few signs on the robot by
//! plain retargeting, the commands being the reference itself whatever the servo, and keeps
//! what it sent and what the robot reported, tick by tick, for [`crate::sim::identify`] to
//! fit the robot's servo to.

use super::params::FastSwitch;
use super::{robot_performer, start_node, DdsEnv, RosError};
use crate::config::{Config, RetargetConfig};
use crate::imitation::Retarget;
use crate::model::Model;
use crate::perform::clock::Clock;
use crate::perform::run::{run, LoopOptions, LoopStats, PartError, Script, TickSink};
use crate::perform::{Outcome, Rejection, Request, TickRecord};
use crate::sim::identify::Trace;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// What an identification run recorded.
#[derive(Clone, Debug)]
pub struct Recorded {
    /// Commands and joint states from the request's first tick to `tail_s` after its end.
    pub trace: Trace,
    /// How the request ended (its scores are plain retargeting's on this robot).
    pub outcome: Option<Outcome>,
    /// Why the request was refused (a robot that never reported), if it was.
    pub refused: Option<Rejection>,
}

/// Keeps every tick of the request and those after it.
#[derive(Default)]
struct Capture {
    trace: Trace,
    started: bool,
}

impl TickSink for Capture {
    fn on_tick(&mut self, r: &TickRecord, _: u64, _: &LoopStats) -> Result<(), PartError> {
        self.started |= r.request.is_some();
        if self.started {
            self.trace.commands.push(r.command.clone());
            self.trace.measured.push(r.position.clone());
            self.trace.measured_velocity.push(r.velocity.clone());
        }
        Ok(())
    }
}

/// Plays `request` on the robot of `config.robot` by plain retargeting, in real time, waiting
/// up to `patience_s` for its joint states, and keeps `tail_s` after the request ends (the
/// robot settling). `shutdown` ends the run early.
pub fn identify_run(
    model: &Arc<Model>,
    config: &Config,
    request: &Request,
    (patience_s, tail_s): (f64, f64),
    clock: &mut dyn Clock,
    shutdown: Arc<AtomicBool>,
) -> Result<Recorded, RosError> {
    let env = DdsEnv::from_env().map_err(RosError::Env)?;
    let (mut node, _servers, _parameters) =
        start_node(model, config, &env, &FastSwitch::new(false, true))?;
    let mut performer = robot_performer(model, config, &mut node)?;
    // The reference itself: what the robot does with it is what is measured.
    let plain = RetargetConfig {
        servo_lead: false,
        inverse_dynamics: false,
        servo: None,
        ..config.retarget.clone()
    };
    performer.set_controller(Box::new(Retarget::new(&plain)));
    let ticks = |s: f64| (s / performer.dt()).round() as u64;
    let mut script = Script::when_ready(request.clone(), ticks(patience_s), ticks(tail_s));
    let mut capture = Capture::default();
    let options = LoopOptions {
        paced: true,
        max_ticks: None,
    };
    tracing::info!(
        "identification run: {} by plain retargeting on {}",
        request.signs.join(" "),
        performer.plant().hardware_id()
    );
    run(
        &mut performer,
        &mut script,
        &mut [&mut capture],
        clock,
        options,
        &|| shutdown.load(Ordering::Relaxed),
    )?;
    Ok(Recorded {
        trace: capture.trace,
        outcome: script.outcome().cloned(),
        refused: script.refused().cloned(),
    })
}
