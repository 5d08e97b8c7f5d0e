//! Wire types: serde structs whose field order is the field order of the ROS 2 `.msg` files, so that
//! CDR (de)serialisation by RustDDS matches rclpy byte for byte. Kept apart from the domain types of
//! `reference` and `node`; nothing here knows about the simulation.
//!
//! Each type also carries its ROS 2 type name and its `ros2msg` definition text (with dependencies), used
//! as the MCAP schema by `record` so that Foxglove, `rosbags` and `mcap-ros2-support` decode the bag
//! without a ROS installation. The duet_msgs definitions are the `msg/` files themselves.

use serde::{Deserialize, Serialize};

/// A message type with its ROS 2 name (`pkg/msg/Type`) and full `ros2msg` definition.
pub trait RosType: Serialize {
    /// e.g. `sensor_msgs/msg/JointState`.
    const TYPE_NAME: &'static str;
    /// The `.msg` text followed by every nested type's text, MCAP `ros2msg` style.
    fn definition() -> String;
}

/// Separator between nested definitions in a `ros2msg` schema (the rosbag2 convention).
const SEP: &str =
    "================================================================================\n";

fn join_defs(main: &str, deps: &[(&str, &str)]) -> String {
    let mut s = String::from(main);
    for (name, text) in deps {
        s.push_str(SEP);
        s.push_str("MSG: ");
        s.push_str(name);
        s.push('\n');
        s.push_str(text);
    }
    s
}

// ---- definition texts (interface facts of ROS 2 Jazzy, comments dropped) ----
const TIME_DEF: &str = "int32 sec\nuint32 nanosec\n";
const DURATION_DEF: &str = "int32 sec\nuint32 nanosec\n";
const HEADER_DEF: &str = "builtin_interfaces/Time stamp\nstring frame_id\n";
const VECTOR3_DEF: &str = "float64 x\nfloat64 y\nfloat64 z\n";
const POINT_DEF: &str = "float64 x\nfloat64 y\nfloat64 z\n";
const QUATERNION_DEF: &str = "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";
const POSE_DEF: &str = "Point position\nQuaternion orientation\n";
const TRANSFORM_DEF: &str = "Vector3 translation\nQuaternion rotation\n";
const TWIST_DEF: &str = "Vector3 linear\nVector3 angular\n";
const WRENCH_DEF: &str = "Vector3 force\nVector3 torque\n";
const TRANSFORM_STAMPED_DEF: &str =
    "std_msgs/Header header\nstring child_frame_id\nTransform transform\n";
const COLOR_DEF: &str = "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n";
const COMPRESSED_IMAGE_DEF: &str = "std_msgs/Header header\nstring format\nuint8[] data\n";
const UV_DEF: &str = "float32 u\nfloat32 v\n";
const MESH_FILE_DEF: &str = "string filename\nuint8[] data\n";
const KEY_VALUE_DEF: &str = "string key\nstring value\n";
const DIAG_STATUS_DEF: &str = "byte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\nbyte level\nstring name\nstring message\nstring hardware_id\nKeyValue[] values\n";
const MARKER_DEF: &str = "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\nint32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\nint32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\nint32 ARROW_STRIP=12\nint32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\nstd_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring texture_resource\nsensor_msgs/CompressedImage texture\nUVCoordinate[] uv_coordinates\nstring text\nstring mesh_resource\nMeshFile mesh_file\nbool mesh_use_embedded_materials\n";
const CHARACTER_STATUS_DEF: &str = include_str!("../../msg/msg/CharacterStatus.msg");
const TRACKING_STATUS_DEF: &str = include_str!("../../msg/msg/TrackingStatus.msg");

// ---- builtin_interfaces, std_msgs ----

/// builtin_interfaces/Time.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

impl Time {
    /// From seconds (non-negative, finite); rounds to the nanosecond.
    pub fn from_secs(t: f64) -> Time {
        let total = (t.max(0.0) * 1e9).round() as i64;
        Time {
            sec: (total / 1_000_000_000) as i32,
            nanosec: (total % 1_000_000_000) as u32,
        }
    }
    pub fn as_secs(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
    pub fn is_zero(&self) -> bool {
        self.sec == 0 && self.nanosec == 0
    }
}

/// builtin_interfaces/Duration.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default, PartialEq)]
pub struct Duration {
    pub sec: i32,
    pub nanosec: u32,
}

/// std_msgs/Header.
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct Header {
    pub stamp: Time,
    pub frame_id: String,
}

/// std_msgs/String.
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct StringMsg {
    pub data: String,
}

/// std_msgs/ColorRGBA.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default, PartialEq)]
pub struct ColorRGBA {
    pub r: f32,
    pub g: f32,
    pub b: f32,
    pub a: f32,
}

/// rosgraph_msgs/Clock.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default, PartialEq)]
pub struct Clock {
    pub clock: Time,
}

// ---- geometry_msgs ----

/// geometry_msgs/Vector3.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default, PartialEq)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// geometry_msgs/Point.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default, PartialEq)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// geometry_msgs/Quaternion (x, y, z, w).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

/// geometry_msgs/Pose.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose {
    pub position: Point,
    pub orientation: Quaternion,
}

/// geometry_msgs/Transform.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default, PartialEq)]
pub struct Transform {
    pub translation: Vector3,
    pub rotation: Quaternion,
}

/// geometry_msgs/Twist.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default, PartialEq)]
pub struct Twist {
    pub linear: Vector3,
    pub angular: Vector3,
}

/// geometry_msgs/Wrench.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    pub force: Vector3,
    pub torque: Vector3,
}

/// geometry_msgs/TransformStamped.
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct TransformStamped {
    pub header: Header,
    pub child_frame_id: String,
    pub transform: Transform,
}

// ---- tf2_msgs, sensor_msgs ----

/// tf2_msgs/TFMessage.
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct TFMessage {
    pub transforms: Vec<TransformStamped>,
}

/// sensor_msgs/JointState.
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct JointState {
    pub header: Header,
    pub name: Vec<String>,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub effort: Vec<f64>,
}

/// sensor_msgs/MultiDOFJointState: the layout of `/duet/reference` and `/duet/state`.
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct MultiDOFJointState {
    pub header: Header,
    pub joint_names: Vec<String>,
    pub transforms: Vec<Transform>,
    pub twist: Vec<Twist>,
    pub wrench: Vec<Wrench>,
}

/// sensor_msgs/CompressedImage (nested in Marker; always empty here).
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct CompressedImage {
    pub header: Header,
    pub format: String,
    pub data: Vec<u8>,
}

// ---- diagnostic_msgs ----

/// diagnostic_msgs/KeyValue.
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct KeyValue {
    pub key: String,
    pub value: String,
}

/// diagnostic_msgs/DiagnosticStatus.
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct DiagnosticStatus {
    /// 0 OK, 1 WARN, 2 ERROR, 3 STALE.
    pub level: u8,
    pub name: String,
    pub message: String,
    pub hardware_id: String,
    pub values: Vec<KeyValue>,
}

pub const DIAG_OK: u8 = 0;
pub const DIAG_WARN: u8 = 1;

/// diagnostic_msgs/DiagnosticArray.
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct DiagnosticArray {
    pub header: Header,
    pub status: Vec<DiagnosticStatus>,
}

// ---- visualization_msgs ----

/// visualization_msgs/UVCoordinate.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default, PartialEq)]
pub struct UVCoordinate {
    pub u: f32,
    pub v: f32,
}

/// visualization_msgs/MeshFile.
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct MeshFile {
    pub filename: String,
    pub data: Vec<u8>,
}

/// visualization_msgs/Marker (Jazzy layout).
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct Marker {
    pub header: Header,
    pub ns: String,
    pub id: i32,
    /// `type` in the .msg file.
    pub kind: i32,
    pub action: i32,
    pub pose: Pose,
    pub scale: Vector3,
    pub color: ColorRGBA,
    pub lifetime: Duration,
    pub frame_locked: bool,
    pub points: Vec<Point>,
    pub colors: Vec<ColorRGBA>,
    pub texture_resource: String,
    pub texture: CompressedImage,
    pub uv_coordinates: Vec<UVCoordinate>,
    pub text: String,
    pub mesh_resource: String,
    pub mesh_file: MeshFile,
    pub mesh_use_embedded_materials: bool,
}

pub const MARKER_ARROW: i32 = 0;
pub const MARKER_SPHERE: i32 = 2;
pub const MARKER_CYLINDER: i32 = 3;
pub const MARKER_SPHERE_LIST: i32 = 7;
pub const MARKER_ADD: i32 = 0;

/// visualization_msgs/MarkerArray.
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct MarkerArray {
    pub markers: Vec<Marker>,
}

// ---- std_srvs, duet_msgs ----

/// std_srvs/Trigger request (an empty request carries one placeholder byte on the wire).
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct TriggerRequest {
    pub structure_needs_at_least_one_member: u8,
}

/// std_srvs/Trigger response.
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct TriggerResponse {
    pub success: bool,
    pub message: String,
}

/// duet_msgs/CharacterStatus (msg/msg/CharacterStatus.msg).
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct CharacterStatus {
    pub name: String,
    pub mpjpe_mm: f64,
    pub tracking_reward: f64,
    pub expert_predicted_reward: Vec<f64>,
    pub routed_expert: i32,
    pub partner_contact_impulse: f64,
    pub object_contact_impulse: f64,
    pub fallen: bool,
}

/// duet_msgs/TrackingStatus (msg/msg/TrackingStatus.msg).
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct TrackingStatus {
    pub header: Header,
    pub reference_source: String,
    pub reference_stamp: Time,
    pub reference_age_s: f64,
    pub controller: String,
    pub realtime_factor: f64,
    pub characters: Vec<CharacterStatus>,
}

/// duet_msgs/Throw request (msg/srv/Throw.srv).
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct ThrowRequest {
    pub mass: f64,
    pub speed: f64,
    pub character: String,
    pub body: String,
}

/// duet_msgs/Throw response.
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
pub struct ThrowResponse {
    pub success: bool,
    pub message: String,
    pub object_id: i32,
}

impl ros2_client::Message for TriggerRequest {}
impl ros2_client::Message for TriggerResponse {}
impl ros2_client::Message for ThrowRequest {}
impl ros2_client::Message for ThrowResponse {}

// ---- type names and definitions of the published types ----

macro_rules! ros_type {
    ($t:ty, $name:expr, $main:expr, [$(($dn:expr, $dd:expr)),* $(,)?]) => {
        impl RosType for $t {
            const TYPE_NAME: &'static str = $name;
            fn definition() -> String {
                join_defs($main, &[$(($dn, $dd)),*])
            }
        }
    };
}

ros_type!(
    Clock,
    "rosgraph_msgs/msg/Clock",
    "builtin_interfaces/Time clock\n",
    [("builtin_interfaces/Time", TIME_DEF)]
);
ros_type!(StringMsg, "std_msgs/msg/String", "string data\n", []);
ros_type!(JointState, "sensor_msgs/msg/JointState",
    "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
    [("std_msgs/Header", HEADER_DEF), ("builtin_interfaces/Time", TIME_DEF)]);
ros_type!(MultiDOFJointState, "sensor_msgs/msg/MultiDOFJointState",
    "std_msgs/Header header\nstring[] joint_names\ngeometry_msgs/Transform[] transforms\ngeometry_msgs/Twist[] twist\ngeometry_msgs/Wrench[] wrench\n",
    [("std_msgs/Header", HEADER_DEF), ("builtin_interfaces/Time", TIME_DEF),
     ("geometry_msgs/Transform", TRANSFORM_DEF), ("geometry_msgs/Vector3", VECTOR3_DEF),
     ("geometry_msgs/Quaternion", QUATERNION_DEF), ("geometry_msgs/Twist", TWIST_DEF),
     ("geometry_msgs/Wrench", WRENCH_DEF)]);
ros_type!(
    TFMessage,
    "tf2_msgs/msg/TFMessage",
    "geometry_msgs/TransformStamped[] transforms\n",
    [
        ("geometry_msgs/TransformStamped", TRANSFORM_STAMPED_DEF),
        ("std_msgs/Header", HEADER_DEF),
        ("builtin_interfaces/Time", TIME_DEF),
        ("geometry_msgs/Transform", TRANSFORM_DEF),
        ("geometry_msgs/Vector3", VECTOR3_DEF),
        ("geometry_msgs/Quaternion", QUATERNION_DEF)
    ]
);
ros_type!(
    DiagnosticArray,
    "diagnostic_msgs/msg/DiagnosticArray",
    "std_msgs/Header header\nDiagnosticStatus[] status\n",
    [
        ("std_msgs/Header", HEADER_DEF),
        ("builtin_interfaces/Time", TIME_DEF),
        ("diagnostic_msgs/DiagnosticStatus", DIAG_STATUS_DEF),
        ("diagnostic_msgs/KeyValue", KEY_VALUE_DEF)
    ]
);
ros_type!(
    MarkerArray,
    "visualization_msgs/msg/MarkerArray",
    "Marker[] markers\n",
    [
        ("visualization_msgs/Marker", MARKER_DEF),
        ("std_msgs/Header", HEADER_DEF),
        ("builtin_interfaces/Time", TIME_DEF),
        ("geometry_msgs/Pose", POSE_DEF),
        ("geometry_msgs/Point", POINT_DEF),
        ("geometry_msgs/Quaternion", QUATERNION_DEF),
        ("geometry_msgs/Vector3", VECTOR3_DEF),
        ("std_msgs/ColorRGBA", COLOR_DEF),
        ("builtin_interfaces/Duration", DURATION_DEF),
        ("sensor_msgs/CompressedImage", COMPRESSED_IMAGE_DEF),
        ("visualization_msgs/UVCoordinate", UV_DEF),
        ("visualization_msgs/MeshFile", MESH_FILE_DEF)
    ]
);
ros_type!(
    TrackingStatus,
    "duet_msgs/msg/TrackingStatus",
    TRACKING_STATUS_DEF,
    [
        ("std_msgs/Header", HEADER_DEF),
        ("builtin_interfaces/Time", TIME_DEF),
        ("duet_msgs/CharacterStatus", CHARACTER_STATUS_DEF)
    ]
);

#[cfg(test)]
mod tests {
    use super::*;

    /// CDR little-endian bytes as RustDDS puts them on the wire (without the 4-byte encapsulation header).
    fn cdr<T: Serialize>(v: &T) -> Vec<u8> {
        cdr_encoding::to_vec::<T, byteorder::LittleEndian>(v).unwrap()
    }

    #[test]
    fn time_round_trips_seconds() {
        let t = Time::from_secs(12.345_678_9);
        assert_eq!(
            t,
            Time {
                sec: 12,
                nanosec: 345_678_900
            }
        );
        assert!((t.as_secs() - 12.345_678_9).abs() < 1e-9);
    }

    #[test]
    fn joint_state_cdr_layout_matches_the_msg_field_order() {
        // Hand-computed CDR for JointState{stamp 1.2s, frame "w", name ["j"], position [0.5]}:
        // sec i32, nanosec u32, string len+bytes+NUL padded to 4, then sequences (len u32, 8-aligned f64s).
        let m = JointState {
            header: Header {
                stamp: Time { sec: 1, nanosec: 2 },
                frame_id: "w".into(),
            },
            name: vec!["j".into()],
            position: vec![0.5],
            velocity: vec![],
            effort: vec![],
        };
        let b = cdr(&m);
        let mut want = vec![1, 0, 0, 0, 2, 0, 0, 0, 2, 0, 0, 0, b'w', 0, 0, 0];
        want.extend_from_slice(&[1, 0, 0, 0, 2, 0, 0, 0, b'j', 0, 0, 0]); // name seq, string "j"
        want.extend_from_slice(&[1, 0, 0, 0]); // position len at 28; the f64 at 32 is 8-aligned already
        want.extend_from_slice(&0.5f64.to_le_bytes());
        want.extend_from_slice(&[0, 0, 0, 0, 0, 0, 0, 0]); // velocity, effort: empty sequences
        assert_eq!(b, want);
    }

    #[test]
    fn tracking_status_round_trips_through_cdr() {
        let m = TrackingStatus {
            header: Header {
                stamp: Time::from_secs(3.5),
                frame_id: "world".into(),
            },
            reference_source: "stream".into(),
            reference_stamp: Time { sec: 7, nanosec: 9 },
            reference_age_s: 0.01,
            controller: "reference-pose".into(),
            realtime_factor: 1.0,
            characters: vec![CharacterStatus {
                name: "a".into(),
                mpjpe_mm: 12.5,
                tracking_reward: f64::NAN,
                expert_predicted_reward: vec![0.5, 0.25],
                routed_expert: -1,
                partner_contact_impulse: 3.0,
                object_contact_impulse: 0.0,
                fallen: false,
            }],
        };
        let b = cdr(&m);
        let (back, used): (TrackingStatus, usize) =
            cdr_encoding::from_bytes::<TrackingStatus, byteorder::LittleEndian>(&b).unwrap();
        assert_eq!(used, b.len());
        assert_eq!(back.characters[0].expert_predicted_reward, vec![0.5, 0.25]);
        assert!(back.characters[0].tracking_reward.is_nan());
        assert_eq!(back.reference_stamp, m.reference_stamp);
    }

    #[test]
    fn duet_definitions_are_the_msg_files_and_list_their_dependencies() {
        let d = TrackingStatus::definition();
        assert!(d.starts_with("# What duet-node did"));
        assert!(d.contains("MSG: duet_msgs/CharacterStatus\n"));
        assert!(d.contains("MSG: builtin_interfaces/Time\n"));
        // Every field of the Rust struct appears in the .msg text, in order.
        let fields = [
            "header",
            "reference_source",
            "reference_stamp",
            "reference_age_s",
            "controller",
            "realtime_factor",
            "characters",
        ];
        let mut at = 0;
        for f in fields {
            let pos = TRACKING_STATUS_DEF[at..]
                .find(&format!(" {f}\n"))
                .unwrap_or_else(|| panic!("{f}"));
            at += pos + 1;
        }
    }
}
