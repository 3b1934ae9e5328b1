//! Settings of the ROS 2 node.

use super::{require, Invalid};
use serde::{Deserialize, Serialize};

/// How service requests are matched to replies on the wire: each ROS 2 middleware does it its
/// own way, so the node must use its callers'.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mapping {
    /// rmw_fastrtps_cpp's (ROS 2's default middleware).
    Enhanced,
    /// rmw_cyclonedds_cpp's.
    Cyclone,
}

crate::choice::choice!(Mapping, "service mapping", {
    Mapping::Enhanced => "enhanced",
    Mapping::Cyclone => "cyclone",
});

/// Node settings (section `node` of the parameters file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NodeConfig {
    /// `/joint_states` rate (Hz), at most the physics rate.
    pub joint_state_rate: f64,
    /// `/diagnostics` rate (Hz).
    pub diagnostics_rate: f64,
    /// `~/status` rate (Hz).
    pub status_rate: f64,
    /// Action feedback rate (Hz).
    pub feedback_rate: f64,
    /// Publish `/tf` for every link (otherwise run robot_state_publisher).
    pub publish_tf: bool,
    /// Service request/reply mapping.
    pub service_mapping: Mapping,
}

impl Default for NodeConfig {
    fn default() -> Self {
        NodeConfig {
            joint_state_rate: 60.0,
            diagnostics_rate: 1.0,
            status_rate: 10.0,
            feedback_rate: 10.0,
            publish_tf: false,
            service_mapping: Mapping::Enhanced,
        }
    }
}

impl NodeConfig {
    /// Every how many ticks of `dt` seconds a topic published at `rate_hz` goes out (at
    /// least every tick): the publishers and the recorder decimate alike.
    pub fn ticks_per_message(rate_hz: f64, dt: f64) -> u64 {
        ((1.0 / (rate_hz * dt)).round() as u64).max(1)
    }

    /// Checks the values; the error names the field.
    pub fn validate(&self) -> Result<(), Invalid> {
        for (name, v) in [
            ("joint_state_rate", self.joint_state_rate),
            ("diagnostics_rate", self.diagnostics_rate),
            ("status_rate", self.status_rate),
            ("feedback_rate", self.feedback_rate),
        ] {
            require(
                v.is_finite() && v > 0.0 && v <= 10_000.0,
                &format!("node.{name}"),
                || format!("must be in (0, 10000] Hz, got {v}"),
            )?;
        }
        Ok(())
    }
}
