//! Which service mapping the node and its clients speak: how ROS 2 requests and replies are
//! laid out on DDS, which differs between RMW implementations.

use ros2_client::dds::ServiceMapping;
use serde::{Deserialize, Serialize};

/// The service mapping, by the RMW implementation that uses it (a library-side name for
/// ros2-client's [`ServiceMapping`], with the names of `node.service_mapping`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mapping {
    /// rmw_fastrtps (the ROS 2 default).
    #[default]
    Enhanced,
    /// rmw_cyclonedds_cpp.
    Cyclone,
}

crate::choice::choice!(Mapping, "service mapping", {
    Mapping::Enhanced => "enhanced",
    Mapping::Cyclone => "cyclone",
});

impl From<Mapping> for ServiceMapping {
    fn from(m: Mapping) -> Self {
        match m {
            Mapping::Enhanced => ServiceMapping::Enhanced,
            Mapping::Cyclone => ServiceMapping::Cyclone,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_as_the_config_names_do() {
        assert_eq!(Mapping::default(), Mapping::Enhanced);
        for &m in <Mapping as crate::choice::Choice>::ALL {
            let by_name = crate::ros::service_mapping(&m.to_string()).unwrap();
            assert_eq!(ServiceMapping::from(m), by_name);
        }
        assert_ne!(
            ServiceMapping::from(Mapping::Enhanced),
            ServiceMapping::from(Mapping::Cyclone)
        );
    }
}
