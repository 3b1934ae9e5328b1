//! The control loop, one for every way signbot runs: `signbot perform` (a mock clock, a
//! scripted request, a recorder), `signbot serve` (the system clock, requests from ROS 2,
//! publishers and a recorder), and tests (a mock clock and a sink that captures).
//!
//! Each tick: the [`Inbox`] hands the performer what arrived (requests, stops), the performer
//! ticks, every [`TickSink`] gets the tick's record, the inbox learns which requests ended,
//! and the loop waits on its [`Clock`] until the next tick is due (or not at all, unpaced).
//! Stamps are integer nanoseconds: the clock's epoch plus the tick's time.

use super::clock::{tick_ns, Clock};
use super::{Outcome, PerformError, Performer, Request, TickRecord};

/// Loop statistics, as the node reports them in `/diagnostics`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoopStats {
    /// Measured control rate over the last second (Hz); the nominal rate before a second
    /// has passed, and in unpaced runs.
    pub rate_hz: f64,
    /// Ticks that finished more than a period late, so far.
    pub overruns: u64,
}

/// A failure of a sink or an inbox: which one, and its own error.
#[derive(Debug, thiserror::Error)]
#[error("{part}: {source}")]
pub struct PartError {
    /// The sink or inbox, e.g. `recorder`.
    pub part: &'static str,
    /// What went wrong.
    pub source: Box<dyn std::error::Error + Send + Sync>,
}

impl PartError {
    /// `source`, from the part named `part`.
    pub fn new(part: &'static str, source: impl std::error::Error + Send + Sync + 'static) -> Self {
        PartError {
            part,
            source: Box::new(source),
        }
    }
}

/// Why the loop stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum LoopError {
    /// The performer (its plant) failed.
    #[error(transparent)]
    Perform(#[from] PerformError),
    /// A sink or the inbox failed.
    #[error(transparent)]
    Part(#[from] PartError),
}

/// Where the loop's output goes: publishers, a bag, a test's capture.
pub trait TickSink {
    /// One tick, stamped `stamp_ns` (nanoseconds since the Unix epoch).
    fn on_tick(
        &mut self,
        record: &TickRecord,
        stamp_ns: u64,
        stats: &LoopStats,
    ) -> Result<(), PartError>;
    /// The loop has ended.
    fn finish(&mut self) -> Result<(), PartError> {
        Ok(())
    }
}

/// Where requests come from: a script, ROS 2 services and actions.
pub trait Inbox {
    /// Before a tick: hand the performer what arrived (requests, stops).
    fn before_tick(&mut self, performer: &mut Performer, stamp_ns: u64) -> Result<(), PartError>;
    /// After a tick: its record, and the requests that ended in it.
    fn after_tick(&mut self, record: &TickRecord, finished: &[Outcome]) -> Result<(), PartError>;
    /// True when there is nothing more to do (the loop then stops).
    fn done(&self) -> bool {
        false
    }
    /// Whether the loop should now wait for each tick's time (`None`: as [`LoopOptions`]
    /// says). The node's `fast` parameter switches it while it runs.
    fn paced(&self) -> Option<bool> {
        None
    }
    /// The loop has ended: answer whoever still waits.
    fn finish(&mut self) {}
}

/// How the loop runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopOptions {
    /// Wait for each tick's time on the clock (else as fast as possible).
    pub paced: bool,
    /// Stop after this many ticks.
    pub max_ticks: Option<u64>,
}

/// Runs `performer` until `inbox` is done, `stop()` says so, or `max_ticks` have run; every
/// tick goes to every sink. Returns the ticks run.
pub fn run(
    performer: &mut Performer,
    inbox: &mut dyn Inbox,
    sinks: &mut [&mut dyn TickSink],
    clock: &mut dyn Clock,
    options: LoopOptions,
    stop: &dyn Fn() -> bool,
) -> Result<u64, LoopError> {
    let rate = 1.0 / performer.dt();
    let epoch = clock.epoch_ns();
    let start = clock.now_ns();
    let mut stats = LoopStats {
        rate_hz: rate,
        overruns: 0,
    };
    let mut window = (start, performer.ticks());
    let mut paced = options.paced;
    // Pacing counts from here: (monotonic time, tick) at which real time last (re)started.
    let mut origin = (start, performer.ticks());
    let result: Result<u64, LoopError> = (|| {
        while !stop() && !inbox.done() {
            if options.max_ticks.is_some_and(|m| performer.ticks() >= m) {
                break;
            }
            inbox.before_tick(performer, epoch + tick_ns(performer.ticks(), rate))?;
            let record = performer.tick()?;
            let stamp = epoch + tick_ns(record.tick, rate);
            for sink in sinks.iter_mut() {
                sink.on_tick(&record, stamp, &stats)?;
            }
            inbox.after_tick(&record, &performer.take_finished())?;
            // The measured rate, then pacing.
            let now = clock.now_ns();
            if now.saturating_sub(window.0) >= 1_000_000_000 {
                stats.rate_hz = (record.tick - window.1) as f64 / ((now - window.0) as f64 * 1e-9);
                window = (now, record.tick);
            }
            let want = inbox.paced().unwrap_or(paced);
            if want != paced {
                paced = want;
                // Real time resumes from this tick; the rate window restarts so that it
                // measures one mode only.
                origin = (now, record.tick);
                window = (now, record.tick);
                stats.rate_hz = rate;
                tracing::info!(
                    "tick {}: {}",
                    record.tick,
                    if paced { "real time" } else { "fast" }
                );
            }
            if paced {
                let due = origin.0 + tick_ns(record.tick.saturating_sub(origin.1), rate);
                if now > due + tick_ns(1, rate) {
                    stats.overruns += 1;
                }
                clock.sleep_until(due);
            }
        }
        Ok(performer.ticks())
    })();
    inbox.finish();
    let mut finished = Ok(());
    for sink in sinks.iter_mut() {
        if let Err(e) = sink.finish() {
            finished = finished.and(Err(e));
        }
    }
    let ticks = result?;
    finished?;
    Ok(ticks)
}

/// An inbox that asks for one request at a given tick, and is done a given number of ticks
/// after it ends: `signbot perform`, tests.
#[derive(Clone, Debug)]
pub struct Script {
    request: Option<(u64, Request)>,
    tail: u64,
    ended_at: Option<u64>,
    ticks: u64,
    outcome: Option<Outcome>,
    refused: Option<super::Rejection>,
}

impl Script {
    /// `request` at tick `at`, then `tail` ticks after it ends.
    pub fn new(at: u64, request: Request, tail: u64) -> Self {
        Script {
            request: Some((at, request)),
            tail,
            ended_at: None,
            ticks: 0,
            outcome: None,
            refused: None,
        }
    }

    /// How the request ended (`None` until it has).
    pub fn outcome(&self) -> Option<&Outcome> {
        self.outcome.as_ref()
    }

    /// Why the request was refused, if it was.
    pub fn refused(&self) -> Option<&super::Rejection> {
        self.refused.as_ref()
    }
}

impl Inbox for Script {
    fn before_tick(&mut self, performer: &mut Performer, _stamp: u64) -> Result<(), PartError> {
        if let Some((at, req)) = &self.request {
            if performer.ticks() >= *at {
                if let Err(e) = performer.request(req) {
                    self.refused = Some(e);
                    self.ended_at = Some(performer.ticks());
                }
                self.request = None;
            }
        }
        Ok(())
    }

    fn after_tick(&mut self, record: &TickRecord, finished: &[Outcome]) -> Result<(), PartError> {
        self.ticks = record.tick;
        if let Some(o) = finished.last() {
            self.outcome = Some(o.clone());
            self.ended_at = Some(record.tick);
        }
        Ok(())
    }

    fn done(&self) -> bool {
        self.ended_at
            .is_some_and(|end| self.ticks >= end + self.tail)
    }
}
