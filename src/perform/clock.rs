//! Time for the control loop, passed in rather than read inside the logic: the system clock
//! for a node, a mock clock for offline runs and tests (so a run is a pure function of its
//! inputs). Times are integer nanoseconds.

use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// A source of time for pacing the loop and stamping messages.
pub trait Clock: Send {
    /// Monotonic nanoseconds since some fixed point (for pacing and loop statistics).
    fn now_ns(&self) -> u64;
    /// Nanoseconds since the Unix epoch at which tick 0 happens (stamps are this plus the
    /// tick's time).
    fn epoch_ns(&self) -> u64;
    /// Waits until `now_ns()` reaches `deadline_ns` (returns at once if it has).
    fn sleep_until(&mut self, deadline_ns: u64);
}

/// The machine's clocks.
#[derive(Clone, Copy, Debug)]
pub struct SystemClock {
    origin: Instant,
    epoch_ns: u64,
}

impl Default for SystemClock {
    fn default() -> Self {
        SystemClock {
            origin: Instant::now(),
            epoch_ns: SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .map(|d| d.as_nanos() as u64)
                .unwrap_or(0),
        }
    }
}

impl Clock for SystemClock {
    fn now_ns(&self) -> u64 {
        self.origin.elapsed().as_nanos() as u64
    }
    fn epoch_ns(&self) -> u64 {
        self.epoch_ns
    }
    fn sleep_until(&mut self, deadline_ns: u64) {
        let now = self.now_ns();
        if deadline_ns > now {
            std::thread::sleep(Duration::from_nanos(deadline_ns - now));
        }
    }
}

/// A clock that only moves when the loop sleeps: every wait ends at once, exactly at its
/// deadline. Offline performances and tests run on it, as fast as the machine allows.
#[derive(Clone, Copy, Debug)]
pub struct MockClock {
    now_ns: u64,
    epoch_ns: u64,
}

impl MockClock {
    /// A clock at monotonic time 0 whose tick 0 is `epoch_ns` after the Unix epoch.
    pub fn new(epoch_ns: u64) -> Self {
        MockClock {
            now_ns: 0,
            epoch_ns,
        }
    }
}

impl Clock for MockClock {
    fn now_ns(&self) -> u64 {
        self.now_ns
    }
    fn epoch_ns(&self) -> u64 {
        self.epoch_ns
    }
    fn sleep_until(&mut self, deadline_ns: u64) {
        self.now_ns = self.now_ns.max(deadline_ns);
    }
}

/// Nanoseconds from tick 0 to tick `tick` at `rate_hz` ticks per second, rounded to the
/// nearest nanosecond without accumulating error (exact integer arithmetic for whole rates).
pub fn tick_ns(tick: u64, rate_hz: f64) -> u64 {
    if rate_hz.fract() == 0.0 && rate_hz >= 1.0 && rate_hz < u64::MAX as f64 {
        let hz = rate_hz as u128;
        ((tick as u128 * 1_000_000_000 + hz / 2) / hz) as u64
    } else {
        (tick as f64 * 1e9 / rate_hz).round() as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_land_on_whole_nanoseconds_without_drift() {
        assert_eq!(tick_ns(0, 240.0), 0);
        assert_eq!(tick_ns(1, 240.0), 4_166_667);
        assert_eq!(tick_ns(240, 240.0), 1_000_000_000);
        assert_eq!(tick_ns(240 * 3600 * 24, 240.0), 86_400_000_000_000);
        assert_eq!(tick_ns(3, 2.5), 1_200_000_000);
    }

    #[test]
    fn the_mock_clock_moves_only_when_waited_on() {
        let mut c = MockClock::new(7);
        assert_eq!((c.now_ns(), c.epoch_ns()), (0, 7));
        c.sleep_until(500);
        assert_eq!(c.now_ns(), 500);
        c.sleep_until(100);
        assert_eq!(c.now_ns(), 500, "never backwards");
    }
}
