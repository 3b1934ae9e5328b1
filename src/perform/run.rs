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
    /// Requests the inbox could not decode and dropped, so far (see
    /// [`Inbox::dropped_requests`]).
    pub dropped_requests: u64,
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
    /// Requests that arrived but could not be decoded, so far: they carry no id to answer,
    /// so this count (in `/diagnostics`) is how a caller learns they were dropped.
    fn dropped_requests(&self) -> u64 {
        0
    }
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
        ..LoopStats::default()
    };
    // The rate window: (time, tick) at a tick's end. It opens at the first tick's end, not
    // at `start`: the first tick runs at `start`, so counting from there would count one
    // tick more than the intervals that passed (241 Hz for the first second).
    let mut window: Option<(u64, u64)> = None;
    let mut paced = options.paced;
    // Pacing counts from here: (monotonic time, tick) at which real time last (re)started.
    let mut origin = (start, performer.ticks());
    let result: Result<u64, LoopError> = (|| {
        while !stop() && !inbox.done() {
            if options.max_ticks.is_some_and(|m| performer.ticks() >= m) {
                break;
            }
            inbox.before_tick(performer, epoch + tick_ns(performer.ticks(), rate))?;
            stats.dropped_requests = inbox.dropped_requests();
            let record = performer.tick()?;
            let stamp = epoch + tick_ns(record.tick, rate);
            for sink in sinks.iter_mut() {
                sink.on_tick(&record, stamp, &stats)?;
            }
            inbox.after_tick(&record, &performer.take_finished())?;
            // The measured rate, then pacing.
            let now = clock.now_ns();
            match window {
                None => window = Some((now, record.tick)),
                Some((t0, k0)) if now.saturating_sub(t0) >= 1_000_000_000 => {
                    stats.rate_hz = (record.tick - k0) as f64 / ((now - t0) as f64 * 1e-9);
                    window = Some((now, record.tick));
                }
                Some(_) => {}
            }
            let want = inbox.paced().unwrap_or(paced);
            if want != paced {
                paced = want;
                // Real time resumes from this tick; the rate window restarts so that it
                // measures one mode only.
                origin = (now, record.tick);
                window = Some((now, record.tick));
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
    /// Ticks the request may wait for the plant to be ready (`None`: it is asked at once).
    patience: Option<u64>,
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
            patience: None,
            tail,
            ended_at: None,
            ticks: 0,
            outcome: None,
            refused: None,
        }
    }

    /// `request` as soon as the plant is ready (a robot whose joint states have come in),
    /// waiting at most `patience` ticks (then it is refused with the plant's reason), then
    /// `tail` ticks after it ends.
    pub fn when_ready(request: Request, patience: u64, tail: u64) -> Self {
        Script {
            patience: Some(patience),
            ..Script::new(0, request, tail)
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
            let waiting = performer.plant().not_ready().is_some()
                && self.patience.is_some_and(|p| performer.ticks() < at + p);
            if performer.ticks() >= *at && !waiting {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::PerformConfig;
    use crate::imitation::RewardConfig;
    use crate::model::Model;
    use crate::perform::clock::MockClock;
    use crate::sim::SimConfig;

    /// A mock clock whose `stall_at`-th wait wakes `late_ns` after its deadline, as a thread
    /// descheduled for that long would.
    struct StallClock {
        inner: MockClock,
        waits: u64,
        stall_at: u64,
        late_ns: u64,
    }

    impl Clock for StallClock {
        fn now_ns(&self) -> u64 {
            self.inner.now_ns()
        }
        fn epoch_ns(&self) -> u64 {
            self.inner.epoch_ns()
        }
        fn sleep_until(&mut self, deadline_ns: u64) {
            self.waits += 1;
            let late = if self.waits == self.stall_at {
                self.late_ns
            } else {
                0
            };
            self.inner.sleep_until(deadline_ns + late);
        }
    }

    /// The statistics each tick's sinks were handed.
    struct Stats(Vec<LoopStats>);

    impl TickSink for Stats {
        fn on_tick(&mut self, _: &TickRecord, _: u64, stats: &LoopStats) -> Result<(), PartError> {
            self.0.push(*stats);
            Ok(())
        }
    }

    /// No requests; drops one undecodable request every 100 ticks.
    struct Junk(u64);

    impl Inbox for Junk {
        fn before_tick(&mut self, p: &mut Performer, _: u64) -> Result<(), PartError> {
            if p.ticks() % 100 == 99 {
                self.0 += 1;
            }
            Ok(())
        }
        fn after_tick(&mut self, _: &TickRecord, _: &[Outcome]) -> Result<(), PartError> {
            Ok(())
        }
        fn dropped_requests(&self) -> u64 {
            self.0
        }
    }

    /// `ticks` at 240 Hz on a clock whose `stall_at`-th wait (the one after the tick of that
    /// number, due at `stall_at` / 240 s) wakes `late_ms` late.
    fn stalled_run(ticks: u64, stall_at: u64, late_ms: u64) -> Vec<LoopStats> {
        let m = std::sync::Arc::new(Model::signbot());
        let mut p = Performer::new(
            &m,
            &SimConfig::default(),
            &RewardConfig::default(),
            &PerformConfig::default(),
        )
        .unwrap();
        let mut clock = StallClock {
            inner: MockClock::new(0),
            waits: 0,
            stall_at,
            late_ns: late_ms * 1_000_000,
        };
        let mut stats = Stats(Vec::new());
        let options = LoopOptions {
            paced: true,
            max_ticks: Some(ticks),
        };
        let ran = run(
            &mut p,
            &mut Junk(0),
            &mut [&mut stats],
            &mut clock,
            options,
            &|| false,
        )
        .unwrap();
        assert_eq!(ran, ticks);
        stats.0
    }

    #[test]
    fn a_stall_makes_exactly_the_ticks_it_delays_late() {
        let s = stalled_run(720, 360, 30);
        assert_eq!(s.len(), 720);
        // A tick is late when it ends more than one period (4.17 ms) after it was due. The
        // wait after tick 360 ends 30 ms (7.2 periods) late; the loop then runs the ticks
        // due meanwhile back to back, and ticks 361..=366 end over a period late (367 ends
        // 0.8 periods late). Each tick's sinks see the count as of the tick before.
        let late: Vec<usize> = (1..s.len())
            .filter(|&i| s[i].overruns > s[i - 1].overruns)
            .collect();
        assert_eq!(s[719].overruns, 6, "{late:?}");
        assert_eq!(late, (361..=366).collect::<Vec<_>>());
    }

    #[test]
    fn the_rate_is_each_seconds_ticks_over_its_length() {
        // The wait after tick 479 (due 1.9958 s) ends 30 ms late, straddling the second
        // window's end at 2 s.
        let s = stalled_run(960, 479, 30);
        let mut changes: Vec<(usize, f64)> = vec![(0, s[0].rate_hz)];
        for (i, x) in s.iter().enumerate() {
            if x.rate_hz != changes.last().unwrap().1 {
                changes.push((i, x.rate_hz));
            }
        }
        // Stats at index i are those handed to tick i + 1, so a window closed by tick k
        // shows from index k. Window 1: ticks 1..241 end at 0 s .. 1 s, 240 intervals in
        // 1 s: the nominal rate again (it read 241 before the window opened at the first
        // tick's end). Window 2 closes at tick 480, the first to end after the stall, at
        // 479/240 s + 30 ms: 239 ticks in 1.025833 s. Window 3 is the catch-up: ticks 480
        // to 728, which ends at 727/240 s, 248 ticks in 1.003333 s.
        let want = [
            (0, 240.0),
            (480, 239.0 / (479.0 / 240.0 + 0.03 - 1.0)),
            (728, 248.0 / (727.0 / 240.0 - 479.0 / 240.0 - 0.03)),
        ];
        assert_eq!(changes.len(), want.len(), "{changes:?}");
        for ((i, got), (j, want)) in changes.iter().zip(want) {
            // Tick times are whole nanoseconds: within 1e-6 Hz.
            assert!(*i == j && (got - want).abs() < 1e-6, "{changes:?}");
        }
    }

    #[test]
    fn the_inbox_s_dropped_requests_reach_the_sinks() {
        let s = stalled_run(720, 360, 30);
        // One dropped every 100 ticks, counted before the tick that hands it to the sinks.
        for (i, x) in s.iter().enumerate() {
            assert_eq!(x.dropped_requests, (i as u64 + 1) / 100, "tick {i}");
        }
    }
}
