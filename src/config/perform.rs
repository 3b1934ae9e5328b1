//! Settings of the performer (the closed loop that plays signs).

use super::{require, Invalid};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Settings of the performer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PerformConfig {
    /// Folder of signs, one sub-folder per sign (falls back to the built-in signs).
    pub signs_dir: PathBuf,
    /// Shortest blend into, between and out of signs (s).
    pub blend_time: f64,
    /// Fraction of each joint's velocity limit a blend may use at its fastest.
    pub blend_speed_fraction: f64,
    /// Most signs in one request.
    pub max_signs: usize,
    /// Largest playback speed.
    pub max_speed: f64,
    /// A controller target this far (rad) outside a joint's limits is a fault, not a clamp.
    pub fault_margin: f64,
    /// Play signs through their trained policies where they have one (else retargeting).
    pub use_policies: bool,
    /// Letters per second when a word is fingerspelled (at speed 1).
    pub fingerspelling_rate: f64,
    /// Share of each letter's time spent moving into it from the letter before.
    pub fingerspelling_transition: f64,
}

impl Default for PerformConfig {
    fn default() -> Self {
        PerformConfig {
            signs_dir: PathBuf::from("policies"),
            blend_time: 0.4,
            blend_speed_fraction: 0.5,
            max_signs: 64,
            max_speed: 3.0,
            fault_margin: 0.5,
            use_policies: true,
            fingerspelling_rate: 2.5,
            fingerspelling_transition: 0.35,
        }
    }
}

impl PerformConfig {
    /// Checks the values; the error names the field.
    pub fn validate(&self) -> Result<(), Invalid> {
        let t = self.blend_time;
        require(
            t.is_finite() && t > 0.0 && t <= 10.0,
            "perform.blend_time",
            || format!("must be in (0, 10] s, got {t}"),
        )?;
        let f = self.blend_speed_fraction;
        require(f > 0.0 && f <= 1.0, "perform.blend_speed_fraction", || {
            format!("must be in (0, 1], got {f}")
        })?;
        require(
            (1..=10_000).contains(&self.max_signs),
            "perform.max_signs",
            || format!("must be 1..=10000, got {}", self.max_signs),
        )?;
        let s = self.max_speed;
        require(
            s.is_finite() && (1.0..=10.0).contains(&s),
            "perform.max_speed",
            || format!("must be in [1, 10], got {s}"),
        )?;
        let r = self.fingerspelling_rate;
        require(
            r.is_finite() && r > 0.0 && r <= 10.0,
            "perform.fingerspelling_rate",
            || format!("must be in (0, 10] letters/s, got {r}"),
        )?;
        let x = self.fingerspelling_transition;
        require(
            x > 0.0 && x < 0.9,
            "perform.fingerspelling_transition",
            || format!("must be in (0, 0.9), got {x}"),
        )?;
        let m = self.fault_margin;
        require(m.is_finite() && m > 0.0, "perform.fault_margin", || {
            format!("must be positive, got {m}")
        })
    }
}
