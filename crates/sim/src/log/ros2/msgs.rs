//! The ROS 2 message types of the export, as serde structs in `.msg` field order, and their
//! `.msg` definitions (the `ros2msg` schemas of the bag).
//!
//! Every struct serialises with [`super::cdr::encode`] to the bytes a ROS 2 node would
//! publish; field order, types and nesting follow the `.msg` files exactly (CDR has no field
//! names: the order *is* the format). The structs borrow strings and image bytes from the
//! native messages, so an export copies each image once, into the output.

use serde::ser::{Serialize, Serializer};
use serde::{Deserialize, Serialize as DeriveSerialize};

/// `builtin_interfaces/msg/Time`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, DeriveSerialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds within the second (`< 1e9`).
    pub nanosec: u32,
}

impl Time {
    /// The stamp of `t_ns` nanoseconds (the native logs' `log_time`); seconds saturate at
    /// `i32::MAX` (year 2038), far beyond any sim time.
    ///
    /// ```
    /// use regrasp_sim::log::ros2::Time;
    /// assert_eq!(Time::from_ns(3_000_000_007), Time { sec: 3, nanosec: 7 });
    /// ```
    pub fn from_ns(t_ns: u64) -> Self {
        let sec = (t_ns / 1_000_000_000).min(i32::MAX as u64) as i32;
        Time {
            sec,
            nanosec: (t_ns % 1_000_000_000) as u32,
        }
    }
}

/// `std_msgs/msg/Header`.
#[derive(Clone, Copy, Debug, PartialEq, DeriveSerialize)]
pub struct Header<'a> {
    /// Time of the measurement.
    pub stamp: Time,
    /// Frame the data is expressed in.
    pub frame_id: &'a str,
}

/// A CDR `uint8[]`: a length and the bytes, written in one copy (serde's default for a slice
/// would write them one by one).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bytes<'a>(pub &'a [u8]);

impl Serialize for Bytes<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_bytes(self.0)
    }
}

/// `sensor_msgs/msg/Image`.
#[derive(Clone, Copy, Debug, PartialEq, DeriveSerialize)]
pub struct Image<'a> {
    /// Capture time and the pad frame.
    pub header: Header<'a>,
    /// Rows.
    pub height: u32,
    /// Columns.
    pub width: u32,
    /// Pixel encoding (`rgb8` for the imprints).
    pub encoding: &'a str,
    /// 0: little endian.
    pub is_bigendian: u8,
    /// Bytes per row.
    pub step: u32,
    /// `step · height` bytes.
    pub data: Bytes<'a>,
}

/// `geometry_msgs/msg/Vector3`.
#[derive(Clone, Copy, Debug, PartialEq, Default, DeriveSerialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/msg/Quaternion`.
#[derive(Clone, Copy, Debug, PartialEq, DeriveSerialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w (the scalar part).
    pub w: f64,
}

/// `geometry_msgs/msg/Wrench`.
#[derive(Clone, Copy, Debug, PartialEq, DeriveSerialize, Deserialize)]
pub struct Wrench {
    /// Force, newtons.
    pub force: Vector3,
    /// Torque, newton metres.
    pub torque: Vector3,
}

/// `geometry_msgs/msg/WrenchStamped`.
#[derive(Clone, Copy, Debug, PartialEq, DeriveSerialize)]
pub struct WrenchStamped<'a> {
    /// Sample time and the cell's frame.
    pub header: Header<'a>,
    /// The reading (the cells measure the vertical force only: `force.z`).
    pub wrench: Wrench,
}

/// `geometry_msgs/msg/Transform`.
#[derive(Clone, Copy, Debug, PartialEq, DeriveSerialize, Deserialize)]
pub struct Transform {
    /// Translation, metres.
    pub translation: Vector3,
    /// Rotation.
    pub rotation: Quaternion,
}

/// `geometry_msgs/msg/TransformStamped`: `header.frame_id` is the parent frame.
#[derive(Clone, Copy, Debug, PartialEq, DeriveSerialize)]
pub struct TransformStamped<'a> {
    /// Time and the parent frame.
    pub header: Header<'a>,
    /// The child frame.
    pub child_frame_id: &'a str,
    /// `parent_from_child`.
    pub transform: Transform,
}

/// `tf2_msgs/msg/TFMessage`.
#[derive(Clone, Debug, PartialEq, DeriveSerialize)]
pub struct TfMessage<'a> {
    /// The transforms.
    pub transforms: Vec<TransformStamped<'a>>,
}

/// `regrasp_msgs/msg/RegraspOutcome`: one executed regrasp motion and its label. Absent times
/// are NaN.
#[derive(Clone, Copy, Debug, PartialEq, DeriveSerialize, Deserialize)]
pub struct RegraspOutcome {
    /// `(dy, dz)` in the hand frame, metres.
    pub motion_in_hand_m: [f64; 2],
    /// Start of the shake, episode sim time, seconds.
    pub t0_s: f64,
    /// Impact time detected by the load cells, or NaN.
    pub ti_s: f64,
    /// Eq. 1 label in `[0, 1]`.
    pub label: f64,
    /// Ground-truth drop time, or NaN.
    pub drop_time_s: f64,
}

/// `regrasp_msgs/msg/Grasp`: the native `/grasp` record. Absent times are NaN; `info_json` is
/// the native record verbatim (the cell calibration and anything added later).
#[derive(Clone, Debug, PartialEq, DeriveSerialize)]
pub struct Grasp<'a> {
    /// Time of the record (the grasp's last sim time), frame `world`.
    pub header: Header<'a>,
    /// `"<object>/<index>"`.
    pub grasp_id: &'a str,
    /// Index within the object.
    pub index: u32,
    /// Run seed.
    pub seed: u64,
    /// Object name.
    pub object: &'a str,
    /// Object mass, kilograms.
    pub object_mass_kg: f64,
    /// `train`, `test`, `user` or `procedural`.
    pub set: &'a str,
    /// Proposal's hand position in the world, metres.
    pub proposal_position_m: [f64; 3],
    /// Proposal's yaw about world z, radians.
    pub proposal_yaw_rad: f64,
    /// Finger opening before closing, metres.
    pub proposal_width_m: f64,
    /// Lateral noise added to the proposal, metres.
    pub noise_offset_m: f64,
    /// Commanded grip force, newtons.
    pub grip_force_n: f64,
    /// Shake start, episode sim time, seconds.
    pub t0_s: f64,
    /// Detected impact time, or NaN.
    pub ti_s: f64,
    /// Eq. 1 label in `[0, 1]`.
    pub label: f64,
    /// Ground-truth drop time, or NaN.
    pub drop_time_s: f64,
    /// Whether `regrasp` holds a performed regrasp.
    pub has_regrasp: bool,
    /// The regrasp (all NaN without one).
    pub regrasp: RegraspOutcome,
    /// Dense exploration outcomes (empty unless collected with `--explore-every-motion`).
    pub explored: Vec<RegraspOutcome>,
    /// The native `/grasp` JSON.
    pub info_json: &'a str,
}

/// `sensor_msgs/msg/RegionOfInterest`.
#[derive(Clone, Copy, Debug, PartialEq, Default, DeriveSerialize, Deserialize)]
pub struct RegionOfInterest {
    /// Leftmost pixel.
    pub x_offset: u32,
    /// Topmost pixel.
    pub y_offset: u32,
    /// Rows (0: the full image).
    pub height: u32,
    /// Columns (0: the full image).
    pub width: u32,
    /// Whether to rectify the region.
    pub do_rectify: bool,
}

/// `sensor_msgs/msg/CameraInfo`.
#[derive(Clone, Debug, PartialEq, DeriveSerialize)]
pub struct CameraInfo<'a> {
    /// Stamp and the camera's optical frame.
    pub header: Header<'a>,
    /// Image rows.
    pub height: u32,
    /// Image columns.
    pub width: u32,
    /// `plumb_bob`.
    pub distortion_model: &'a str,
    /// Distortion coefficients.
    pub d: Vec<f64>,
    /// Intrinsic matrix, row-major.
    pub k: [f64; 9],
    /// Rectification rotation, row-major.
    pub r: [f64; 9],
    /// Projection matrix, row-major.
    pub p: [f64; 12],
    /// Horizontal binning.
    pub binning_x: u32,
    /// Vertical binning.
    pub binning_y: u32,
    /// Region of interest (all zero: the full image).
    pub roi: RegionOfInterest,
}

/// One `.msg` definition: its full name and text, and the definitions it uses directly.
#[derive(Debug)]
pub struct MsgDef {
    /// `pkg/msg/Type`.
    pub name: &'static str,
    /// The `.msg` text.
    pub text: &'static str,
    /// Types used by the fields.
    pub uses: &'static [&'static MsgDef],
}

/// `builtin_interfaces/msg/Time`.
pub static TIME: MsgDef = MsgDef {
    name: "builtin_interfaces/msg/Time",
    text: "int32 sec\nuint32 nanosec\n",
    uses: &[],
};
/// `std_msgs/msg/Header`.
pub static HEADER: MsgDef = MsgDef {
    name: "std_msgs/msg/Header",
    text: "builtin_interfaces/Time stamp\nstring frame_id\n",
    uses: &[&TIME],
};
/// `sensor_msgs/msg/Image`.
pub static IMAGE: MsgDef = MsgDef {
    name: "sensor_msgs/msg/Image",
    text: "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n\
           uint8 is_bigendian\nuint32 step\nuint8[] data\n",
    uses: &[&HEADER],
};
/// `geometry_msgs/msg/Vector3`.
pub static VECTOR3: MsgDef = MsgDef {
    name: "geometry_msgs/msg/Vector3",
    text: "float64 x\nfloat64 y\nfloat64 z\n",
    uses: &[],
};
/// `geometry_msgs/msg/Quaternion`.
pub static QUATERNION: MsgDef = MsgDef {
    name: "geometry_msgs/msg/Quaternion",
    text: "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
    uses: &[],
};
/// `geometry_msgs/msg/Wrench`.
pub static WRENCH: MsgDef = MsgDef {
    name: "geometry_msgs/msg/Wrench",
    text: "geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque\n",
    uses: &[&VECTOR3],
};
/// `geometry_msgs/msg/WrenchStamped`.
pub static WRENCH_STAMPED: MsgDef = MsgDef {
    name: "geometry_msgs/msg/WrenchStamped",
    text: "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n",
    uses: &[&HEADER, &WRENCH],
};
/// `geometry_msgs/msg/Transform`.
pub static TRANSFORM: MsgDef = MsgDef {
    name: "geometry_msgs/msg/Transform",
    text: "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
    uses: &[&VECTOR3, &QUATERNION],
};
/// `geometry_msgs/msg/TransformStamped`.
pub static TRANSFORM_STAMPED: MsgDef = MsgDef {
    name: "geometry_msgs/msg/TransformStamped",
    text: "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
    uses: &[&HEADER, &TRANSFORM],
};
/// `tf2_msgs/msg/TFMessage`.
pub static TF_MESSAGE: MsgDef = MsgDef {
    name: "tf2_msgs/msg/TFMessage",
    text: "geometry_msgs/TransformStamped[] transforms\n",
    uses: &[&TRANSFORM_STAMPED],
};
/// `sensor_msgs/msg/RegionOfInterest`.
pub static REGION_OF_INTEREST: MsgDef = MsgDef {
    name: "sensor_msgs/msg/RegionOfInterest",
    text: "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n",
    uses: &[],
};
/// `sensor_msgs/msg/CameraInfo`.
pub static CAMERA_INFO: MsgDef = MsgDef {
    name: "sensor_msgs/msg/CameraInfo",
    text: "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n\
           float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\n\
           uint32 binning_y\nsensor_msgs/RegionOfInterest roi\n",
    uses: &[&HEADER, &REGION_OF_INTEREST],
};
/// `regrasp_msgs/msg/RegraspOutcome`.
pub static REGRASP_OUTCOME: MsgDef = MsgDef {
    name: "regrasp_msgs/msg/RegraspOutcome",
    text: "# One executed regrasp motion and its outcome; absent times are NaN.\n\
           float64[2] motion_in_hand_m\nfloat64 t0_s\nfloat64 ti_s\nfloat64 label\n\
           float64 drop_time_s\n",
    uses: &[],
};
/// `regrasp_msgs/msg/Grasp`.
pub static GRASP: MsgDef = MsgDef {
    name: "regrasp_msgs/msg/Grasp",
    text:
        "# One grasp of a regrasp collect run (the native /grasp record); absent times are NaN.\n\
           std_msgs/Header header\nstring grasp_id\nuint32 index\nuint64 seed\nstring object\n\
           float64 object_mass_kg\nstring set\nfloat64[3] proposal_position_m\n\
           float64 proposal_yaw_rad\nfloat64 proposal_width_m\nfloat64 noise_offset_m\n\
           float64 grip_force_n\nfloat64 t0_s\nfloat64 ti_s\nfloat64 label\nfloat64 drop_time_s\n\
           bool has_regrasp\nregrasp_msgs/RegraspOutcome regrasp\n\
           regrasp_msgs/RegraspOutcome[] explored\n\
           # The native record as JSON (the cell calibration, fields added later).\n\
           string info_json\n",
    uses: &[&HEADER, &REGRASP_OUTCOME],
};

impl MsgDef {
    /// The `ros2msg` schema as rosbag2's MCAP storage writes it: this definition, then every
    /// definition it depends on (depth first, each once), each after a line of 80 `=` and a
    /// `MSG: pkg/Type` line.
    ///
    /// ```
    /// use regrasp_sim::log::ros2::msgs::HEADER;
    /// let schema = HEADER.schema_text();
    /// assert!(schema.starts_with("builtin_interfaces/Time stamp\nstring frame_id\n"));
    /// assert!(schema.ends_with("MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"));
    /// ```
    pub fn schema_text(&self) -> String {
        let mut out = self.text.to_string();
        let mut seen = vec![self.name];
        let mut stack: Vec<&MsgDef> = self.uses.iter().rev().copied().collect();
        while let Some(def) = stack.pop() {
            if seen.contains(&def.name) {
                continue;
            }
            seen.push(def.name);
            if !out.ends_with('\n') {
                out.push('\n');
            }
            out.push_str("================================================================================\nMSG: ");
            out.push_str(&def.name.replacen("/msg/", "/", 1));
            out.push('\n');
            out.push_str(def.text);
            stack.extend(def.uses.iter().rev().copied());
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SEP: &str =
        "================================================================================\n";

    #[test]
    fn schema_lists_each_dependency_once_depth_first() {
        let expected = [
            "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n",
            SEP,
            "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n",
            SEP,
            "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n",
            SEP,
            "MSG: geometry_msgs/Wrench\ngeometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque\n",
            SEP,
            "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n",
        ]
        .concat();
        assert_eq!(WRENCH_STAMPED.schema_text(), expected);
        // Vector3 is used twice by Transform (via TransformStamped) but listed once.
        assert_eq!(
            TF_MESSAGE
                .schema_text()
                .matches("MSG: geometry_msgs/Vector3")
                .count(),
            1
        );
        assert_eq!(GRASP.schema_text().matches(SEP).count(), 3);
    }
}
