//! The ROS environment variables every node honours.

use ros2_client::dds::rustdds::{DomainParticipant, DomainParticipantBuilder};
use std::net::{IpAddr, Ipv4Addr};

/// What the environment asks of DDS.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DdsEnv {
    /// `ROS_DOMAIN_ID` (default 0).
    pub domain_id: u16,
    /// `ROS_LOCALHOST_ONLY=1`, or `ROS_AUTOMATIC_DISCOVERY_RANGE` of `LOCALHOST` or `OFF`.
    pub localhost_only: bool,
}

impl DdsEnv {
    /// Reads the process environment.
    pub fn from_env() -> Result<Self, String> {
        Self::from_vars(|k| std::env::var(k).ok())
    }

    /// Reads variables through `get` (for tests).
    pub fn from_vars(get: impl Fn(&str) -> Option<String>) -> Result<Self, String> {
        let domain_id = match get("ROS_DOMAIN_ID").filter(|v| !v.trim().is_empty()) {
            None => 0,
            Some(v) => match v.trim().parse::<u16>() {
                Ok(d) if d <= 232 => d,
                _ => return Err(format!("ROS_DOMAIN_ID={v:?} is not a domain id (0 to 232)")),
            },
        };
        let localhost_only = get("ROS_LOCALHOST_ONLY").is_some_and(|v| v.trim() == "1")
            || get("ROS_AUTOMATIC_DISCOVERY_RANGE")
                .is_some_and(|v| matches!(v.trim().to_uppercase().as_str(), "LOCALHOST" | "OFF"));
        Ok(DdsEnv {
            domain_id,
            localhost_only,
        })
    }
}

/// A DDS participant for the environment: its domain, and only the loopback interface when
/// asked for localhost.
pub fn participant(env: &DdsEnv) -> Result<DomainParticipant, String> {
    let mut b = DomainParticipantBuilder::new(env.domain_id);
    if env.localhost_only {
        b = b.with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)]);
    }
    b.build()
        .map_err(|e| format!("creating the DDS participant: {e:?}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_ros_variables() {
        let env = |vars: &[(&str, &str)]| {
            let vars: Vec<(String, String)> = vars
                .iter()
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .collect();
            DdsEnv::from_vars(move |k| vars.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone()))
        };
        assert_eq!(
            env(&[]).unwrap(),
            DdsEnv {
                domain_id: 0,
                localhost_only: false
            }
        );
        assert_eq!(env(&[("ROS_DOMAIN_ID", "42")]).unwrap().domain_id, 42);
        assert!(env(&[("ROS_DOMAIN_ID", "300")])
            .unwrap_err()
            .contains("300"));
        assert!(env(&[("ROS_DOMAIN_ID", "x")]).is_err());
        assert!(env(&[("ROS_LOCALHOST_ONLY", "1")]).unwrap().localhost_only);
        assert!(!env(&[("ROS_LOCALHOST_ONLY", "0")]).unwrap().localhost_only);
        assert!(
            env(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")])
                .unwrap()
                .localhost_only
        );
        assert!(
            !env(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")])
                .unwrap()
                .localhost_only
        );
    }
}
