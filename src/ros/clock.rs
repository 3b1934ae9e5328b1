//! The node's clock, injected so that tests and replays control time.

use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// A source of time for pacing the loop and stamping messages.
pub trait Clock: Send + Sync {
    /// Monotonic time since some fixed point (for pacing).
    fn now(&self) -> Duration;
    /// Nanoseconds since the Unix epoch when the node starts (stamps are this plus tick × dt).
    fn epoch_ns(&self) -> u64;
}

/// The machine's clocks.
#[derive(Clone, Copy, Debug)]
pub struct SystemClock {
    origin: Instant,
}

impl Default for SystemClock {
    fn default() -> Self {
        SystemClock {
            origin: Instant::now(),
        }
    }
}

impl Clock for SystemClock {
    fn now(&self) -> Duration {
        self.origin.elapsed()
    }
    fn epoch_ns(&self) -> u64 {
        SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or(0)
    }
}
