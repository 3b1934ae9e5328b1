//! ROS 2 message types signbot sends and records, serialised exactly as ROS does (CDR, the
//! fields in definition order), with their `.msg` definitions for bag schemas.
//!
//! ros2-client ships `builtin_interfaces` and the action types but not the common message
//! packages, so the ones signbot uses are defined here: `std_msgs` (Header, String,
//! Float64MultiArray), `sensor_msgs/JointState`, `trajectory_msgs/JointTrajectory`,
//! `diagnostic_msgs/DiagnosticArray` and `geometry_msgs`/`tf2_msgs` for `/tf`.

pub mod convert;
pub mod signbot;
pub mod std_msgs;
pub mod topics;

pub use std_msgs::*;

use serde::Serialize;

/// A ROS message type.
pub trait Message: Serialize {
    /// Full type name, e.g. `sensor_msgs/msg/JointState`.
    const TYPE: &'static str;
}

/// The DDS type name ROS uses on the wire: `pkg/msg/Type` → `pkg::msg::dds_::Type_`.
pub fn dds_type_name(ros_type: &str) -> String {
    let parts: Vec<&str> = ros_type.split('/').collect();
    match parts.as_slice() {
        [pkg, kind, name] => format!("{pkg}::{kind}::dds_::{name}_"),
        _ => ros_type.to_string(),
    }
}

/// The message as CDR (little endian), without the 4-byte encapsulation header.
pub fn cdr_body<M: Serialize>(msg: &M) -> Vec<u8> {
    cdr_encoding::to_vec::<M, byteorder::LittleEndian>(msg).expect("messages always serialise")
}

/// The message as a serialised ROS message: encapsulation header (CDR_LE) then the CDR body,
/// the payload of a rosbag2 MCAP message.
pub fn to_cdr<M: Serialize>(msg: &M) -> Vec<u8> {
    let mut out = vec![0x00, 0x01, 0x00, 0x00];
    out.extend(cdr_body(msg));
    out
}

/// `.msg` text of the types signbot uses, by full name; field types are written as
/// `pkg/Type`, as in ROS 2 `.msg` files.
const DEFINITIONS: &[(&str, &str)] = &[
    ("builtin_interfaces/msg/Time", "int32 sec\nuint32 nanosec\n"),
    ("builtin_interfaces/msg/Duration", "int32 sec\nuint32 nanosec\n"),
    ("std_msgs/msg/Header", "builtin_interfaces/Time stamp\nstring frame_id\n"),
    ("std_msgs/msg/String", "string data\n"),
    ("std_msgs/msg/MultiArrayDimension", "string label\nuint32 size\nuint32 stride\n"),
    ("std_msgs/msg/MultiArrayLayout", "std_msgs/MultiArrayDimension[] dim\nuint32 data_offset\n"),
    ("std_msgs/msg/Float64MultiArray", "std_msgs/MultiArrayLayout layout\nfloat64[] data\n"),
    (
        "sensor_msgs/msg/JointState",
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
    ),
    (
        "trajectory_msgs/msg/JointTrajectoryPoint",
        "float64[] positions\nfloat64[] velocities\nfloat64[] accelerations\nfloat64[] effort\nbuiltin_interfaces/Duration time_from_start\n",
    ),
    (
        "trajectory_msgs/msg/JointTrajectory",
        "std_msgs/Header header\nstring[] joint_names\ntrajectory_msgs/JointTrajectoryPoint[] points\n",
    ),
    ("diagnostic_msgs/msg/KeyValue", "string key\nstring value\n"),
    (
        "diagnostic_msgs/msg/DiagnosticStatus",
        "byte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\nbyte level\nstring name\nstring message\nstring hardware_id\ndiagnostic_msgs/KeyValue[] values\n",
    ),
    (
        "diagnostic_msgs/msg/DiagnosticArray",
        "std_msgs/Header header\ndiagnostic_msgs/DiagnosticStatus[] status\n",
    ),
    ("geometry_msgs/msg/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"),
    ("geometry_msgs/msg/Quaternion", "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"),
    (
        "geometry_msgs/msg/Transform",
        "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
    ),
    (
        "geometry_msgs/msg/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
    ),
    ("tf2_msgs/msg/TFMessage", "geometry_msgs/TransformStamped[] transforms\n"),
];

/// The `.msg` text of `ros_type`.
pub fn definition(ros_type: &str) -> Option<&'static str> {
    DEFINITIONS
        .iter()
        .find(|(t, _)| *t == ros_type)
        .map(|(_, d)| *d)
}

/// The rosbag2 (`ros2msg`) schema of a type: its definition, then every type it uses, each
/// after a line of 80 `=` and `MSG: pkg/Type`.
pub fn schema(ros_type: &str) -> Option<String> {
    let main = definition(ros_type)?;
    let mut out = main.to_string();
    let mut seen: Vec<String> = vec![short(ros_type)];
    let mut queue: Vec<String> = dependencies(main);
    while let Some(dep) = queue.first().cloned() {
        queue.remove(0);
        if seen.contains(&dep) {
            continue;
        }
        let full = long(&dep);
        let text = definition(&full)?;
        out.push_str(&"=".repeat(80));
        out.push_str(&format!("\nMSG: {dep}\n{text}"));
        queue.extend(dependencies(text));
        seen.push(dep);
    }
    Some(out)
}

fn short(full: &str) -> String {
    full.replace("/msg/", "/")
}

fn long(short: &str) -> String {
    match short.split_once('/') {
        Some((pkg, name)) => format!("{pkg}/msg/{name}"),
        None => short.to_string(),
    }
}

fn dependencies(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|t| t.contains('/'))
        .map(|t| t.trim_end_matches("[]").to_string())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_state_serialises_as_ros_does() {
        let msg = JointState {
            header: Header {
                stamp: Time { sec: 1, nanosec: 2 },
                frame_id: "a".into(),
            },
            name: vec!["j".into()],
            position: vec![1.5],
            velocity: vec![],
            effort: vec![],
        };
        let b = to_cdr(&msg);
        let mut want = vec![0, 1, 0, 0];
        want.extend(1i32.to_le_bytes());
        want.extend(2u32.to_le_bytes());
        want.extend(2u32.to_le_bytes()); // "a\0"
        want.extend([b'a', 0, 0, 0]); // padded to 4
        want.extend(1u32.to_le_bytes()); // one name
        want.extend(2u32.to_le_bytes());
        want.extend([b'j', 0, 0, 0]);
        want.extend(1u32.to_le_bytes()); // one position; the f64 lands 8-aligned
        want.extend(1.5f64.to_le_bytes());
        want.extend(0u32.to_le_bytes());
        want.extend(0u32.to_le_bytes());
        assert_eq!(b, want);
        assert_eq!(
            dds_type_name(JointState::TYPE),
            "sensor_msgs::msg::dds_::JointState_"
        );
    }

    #[test]
    fn schemas_carry_their_dependencies() {
        let s = schema("sensor_msgs/msg/JointState").unwrap();
        assert!(s.starts_with("std_msgs/Header header\n"));
        assert!(s.contains(&format!("{}\nMSG: std_msgs/Header\n", "=".repeat(80))));
        assert!(s.contains("MSG: builtin_interfaces/Time\nint32 sec"));
        let d = schema("diagnostic_msgs/msg/DiagnosticArray").unwrap();
        assert_eq!(d.matches("MSG: ").count(), 4, "{d}");
        for (t, _) in DEFINITIONS {
            assert!(schema(t).is_some(), "{t}");
        }
    }
}
