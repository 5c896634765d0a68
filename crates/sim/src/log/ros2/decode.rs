//! CDR decoding of the ROS 2 messages the readers take from a bag: the export's own types and
//! the common ones a lab's recording carries (`sensor_msgs/msg/Image`, `std_msgs` scalars for
//! labels).
//!
//! The decoding types own their strings (CDR strings carry a NUL, so the decoder cannot lend
//! them) and borrow image bytes from the message. Numeric parts reuse the export's types in
//! [`super::msgs`], so one definition of each layout serves both directions.

use byteorder::{BigEndian, LittleEndian};
use serde::de::{DeserializeOwned, Visitor};
use serde::{Deserialize, Deserializer};

use super::msgs::{RegraspOutcome, Time, Transform, Wrench};
use regrasp_tactile::Image;

/// Decodes a ROS 2 serialized message (encapsulation header, then plain CDR in the byte order
/// the header names).
///
/// # Errors
/// A one-line description: a header that is not plain CDR (little or big endian), or a body
/// that does not hold a `T`.
///
/// ```
/// use regrasp_sim::log::ros2::cdr::encode;
/// use regrasp_sim::log::ros2::decode::decode;
/// use regrasp_sim::log::ros2::Time;
/// let mut bytes = Vec::new();
/// encode(&Time { sec: 4, nanosec: 5 }, &mut bytes).unwrap();
/// let t: Time = decode(&bytes).unwrap();
/// assert_eq!((t.sec, t.nanosec), (4, 5));
/// ```
pub fn decode<T: DeserializeOwned>(message: &[u8]) -> Result<T, String> {
    decode_borrowed(message)
}

/// [`decode`] for types that borrow from the message (an [`ImageMsg`]'s bytes).
///
/// # Errors
/// As [`decode`].
pub fn decode_borrowed<'de, T: Deserialize<'de>>(message: &'de [u8]) -> Result<T, String> {
    let (header, body) = message
        .split_at_checked(4)
        .ok_or_else(|| format!("{} bytes, shorter than the CDR header", message.len()))?;
    let result = match header[..2] {
        [0x00, 0x01] => cdr_encoding::from_bytes::<T, LittleEndian>(body),
        [0x00, 0x00] => cdr_encoding::from_bytes::<T, BigEndian>(body),
        _ => {
            return Err(format!(
                "encapsulation {:02x}{:02x} is not plain CDR (CDR_LE or CDR_BE)",
                header[0], header[1]
            ))
        }
    };
    result
        .map(|(value, _)| value)
        .map_err(|e| format!("CDR: {e}"))
}

impl Time {
    /// The stamp in nanoseconds; stamps before 1970 clamp to 0.
    ///
    /// ```
    /// use regrasp_sim::log::ros2::Time;
    /// assert_eq!(Time { sec: 3, nanosec: 7 }.to_ns(), 3_000_000_007);
    /// ```
    pub fn to_ns(self) -> u64 {
        (i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)).max(0) as u64
    }
}

/// `std_msgs/msg/Header`, owned.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct HeaderMsg {
    /// Time of the measurement.
    pub stamp: Time,
    /// Frame the data is expressed in.
    pub frame_id: String,
}

/// A CDR `uint8[]` borrowed from the message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ByteSlice<'a>(pub &'a [u8]);

impl<'de: 'a, 'a> Deserialize<'de> for ByteSlice<'a> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Borrowed<'a>(std::marker::PhantomData<&'a ()>);
        impl<'de: 'a, 'a> Visitor<'de> for Borrowed<'a> {
            type Value = ByteSlice<'a>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a uint8[] sequence")
            }
            fn visit_borrowed_bytes<E: serde::de::Error>(
                self,
                v: &'de [u8],
            ) -> Result<Self::Value, E> {
                Ok(ByteSlice(v))
            }
        }
        deserializer.deserialize_bytes(Borrowed(std::marker::PhantomData))
    }
}

/// `sensor_msgs/msg/Image`, its bytes borrowed.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct ImageMsg<'a> {
    /// Stamp and frame.
    pub header: HeaderMsg,
    /// Rows.
    pub height: u32,
    /// Columns.
    pub width: u32,
    /// Pixel encoding.
    pub encoding: String,
    /// Byte order of multi-byte pixels.
    pub is_bigendian: u8,
    /// Bytes per row.
    pub step: u32,
    /// Pixels, row-major.
    #[serde(borrow)]
    pub data: ByteSlice<'a>,
}

/// The image encodings the readers take: `rgb8`, `bgr8` and `mono8` (grey replicated).
pub const IMAGE_ENCODINGS: [&str; 3] = ["rgb8", "bgr8", "mono8"];

impl ImageMsg<'_> {
    /// The image as 8-bit RGB, rows unpadded.
    ///
    /// # Errors
    /// An encoding other than [`IMAGE_ENCODINGS`], or fewer bytes than `step × height` with
    /// `step` at least a row.
    pub fn to_rgb(&self) -> Result<Image, String> {
        let channels = match self.encoding.as_str() {
            "rgb8" | "bgr8" => 3,
            "mono8" | "8UC1" => 1,
            other => {
                return Err(format!(
                    "image encoding {other:?} is not one of {}",
                    IMAGE_ENCODINGS.join(", ")
                ))
            }
        };
        let (w, h, step) = (
            self.width as usize,
            self.height as usize,
            self.step as usize,
        );
        if w == 0 || h == 0 || step < channels * w || self.data.0.len() < step * h {
            return Err(format!(
                "{w}x{h} {} image with step {step} needs {} bytes, has {}",
                self.encoding,
                step * h,
                self.data.0.len()
            ));
        }
        let mut rgb = Vec::with_capacity(3 * w * h);
        for row in self.data.0.chunks(step).take(h) {
            let row = &row[..channels * w];
            match self.encoding.as_str() {
                "rgb8" => rgb.extend_from_slice(row),
                "bgr8" => rgb.extend(row.chunks_exact(3).flat_map(|p| [p[2], p[1], p[0]])),
                _ => rgb.extend(row.iter().flat_map(|&g| [g, g, g])),
            }
        }
        Image::from_vec(h, w, 3, rgb).map_err(|e| e.to_string())
    }
}

/// `geometry_msgs/msg/WrenchStamped`, owned.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct WrenchStampedMsg {
    /// Stamp and frame.
    pub header: HeaderMsg,
    /// Force and torque.
    pub wrench: Wrench,
}

/// `geometry_msgs/msg/TransformStamped`, owned.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct TransformStampedMsg {
    /// Stamp and parent frame.
    pub header: HeaderMsg,
    /// Child frame.
    pub child_frame_id: String,
    /// `parent_from_child`.
    pub transform: Transform,
}

/// `tf2_msgs/msg/TFMessage`, owned.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct TfMessageMsg {
    /// The transforms.
    pub transforms: Vec<TransformStampedMsg>,
}

/// `sensor_msgs/msg/CameraInfo`, owned.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[allow(missing_docs)] // the fields are those of `msgs::CameraInfo`
pub struct CameraInfoMsg {
    pub header: HeaderMsg,
    pub height: u32,
    pub width: u32,
    pub distortion_model: String,
    pub d: Vec<f64>,
    pub k: [f64; 9],
    pub r: [f64; 9],
    pub p: [f64; 12],
    pub binning_x: u32,
    pub binning_y: u32,
    pub roi: super::msgs::RegionOfInterest,
}

impl ImageMsg<'_> {
    /// The image as depths in metres (`32FC1`, in the message's byte order).
    ///
    /// # Errors
    /// Another encoding, or fewer bytes than `step × height`.
    pub fn to_depth(&self) -> Result<crate::depth_image::DepthImage, String> {
        if self.encoding != "32FC1" {
            return Err(format!(
                "depth encoding {:?}, expected 32FC1",
                self.encoding
            ));
        }
        crate::depth_image::DepthImage::from_32fc1_rows(
            self.width as usize,
            self.height as usize,
            self.step as usize,
            self.data.0,
            self.is_bigendian != 0,
        )
    }
}

/// `regrasp_msgs/msg/Grasp`, owned; the readers take the record from `info_json`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[allow(missing_docs)] // the fields are those of `msgs::Grasp`
pub struct GraspMsg {
    pub header: HeaderMsg,
    pub grasp_id: String,
    pub index: u32,
    pub seed: u64,
    pub object: String,
    pub object_mass_kg: f64,
    pub set: String,
    pub proposal_position_m: [f64; 3],
    pub proposal_yaw_rad: f64,
    pub proposal_width_m: f64,
    pub noise_offset_m: f64,
    pub grip_force_n: f64,
    pub t0_s: f64,
    pub ti_s: f64,
    pub label: f64,
    pub drop_time_s: f64,
    pub has_regrasp: bool,
    pub regrasp: RegraspOutcome,
    pub explored: Vec<RegraspOutcome>,
    pub info_json: String,
}

/// The `std_msgs` scalar types a label topic may carry.
pub const LABEL_TYPES: [&str; 8] = [
    "std_msgs/msg/Bool",
    "std_msgs/msg/Float32",
    "std_msgs/msg/Float64",
    "std_msgs/msg/Int8",
    "std_msgs/msg/UInt8",
    "std_msgs/msg/Int16",
    "std_msgs/msg/Int32",
    "std_msgs/msg/Int64",
];

/// Decodes a label message of type `type_name` (one of [`LABEL_TYPES`]) as a number:
/// `Bool` gives 0 or 1.
///
/// # Errors
/// Another type, or bytes that do not hold one.
pub fn decode_label(type_name: &str, message: &[u8]) -> Result<f64, String> {
    let t = type_name.replace("/msg/", "/");
    Ok(match t.as_str() {
        "std_msgs/Bool" => f64::from(u8::from(decode::<bool>(message)?)),
        "std_msgs/Float32" => f64::from(decode::<f32>(message)?),
        "std_msgs/Float64" => decode::<f64>(message)?,
        "std_msgs/Int8" => f64::from(decode::<i8>(message)?),
        "std_msgs/UInt8" => f64::from(decode::<u8>(message)?),
        "std_msgs/Int16" => f64::from(decode::<i16>(message)?),
        "std_msgs/Int32" => f64::from(decode::<i32>(message)?),
        "std_msgs/Int64" => decode::<i64>(message)? as f64,
        _ => {
            return Err(format!(
                "label type {type_name} is not one of {}",
                LABEL_TYPES.join(", ")
            ))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::super::cdr::encode;
    use super::super::msgs::{Bytes, Header, Image as ImageOut};
    use super::*;

    fn image(encoding: &str, w: u32, step: u32, data: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        let msg = ImageOut {
            header: Header {
                stamp: Time { sec: 1, nanosec: 2 },
                frame_id: "pad_left",
            },
            height: (data.len() as u32) / step,
            width: w,
            encoding,
            is_bigendian: 0,
            step,
            data: Bytes(data),
        };
        encode(&msg, &mut out).unwrap();
        out
    }

    #[test]
    fn images_round_trip_and_convert_to_rgb() {
        let bytes = image("bgr8", 1, 4, &[1, 2, 3, 0, 4, 5, 6, 0]);
        let msg: ImageMsg = decode_borrowed(&bytes).unwrap();
        assert_eq!(msg.header.frame_id, "pad_left");
        assert_eq!(msg.header.stamp.to_ns(), 1_000_000_002);
        let rgb = msg.to_rgb().unwrap();
        assert_eq!((rgb.height_px(), rgb.width_px()), (2, 1));
        assert_eq!(rgb.as_bytes(), &[3, 2, 1, 6, 5, 4]);

        let mono = image("mono8", 2, 2, &[7, 9]);
        let rgb = decode_borrowed::<ImageMsg>(&mono)
            .unwrap()
            .to_rgb()
            .unwrap();
        assert_eq!(rgb.as_bytes(), &[7, 7, 7, 9, 9, 9]);
    }

    #[test]
    fn bad_images_name_the_problem() {
        let deep = image("16UC1", 1, 2, &[0, 0]);
        let err = decode_borrowed::<ImageMsg>(&deep)
            .unwrap()
            .to_rgb()
            .unwrap_err();
        assert!(
            err.contains("\"16UC1\" is not one of rgb8, bgr8, mono8"),
            "{err}"
        );
        let short = image("rgb8", 2, 3, &[0, 0, 0]);
        let err = decode_borrowed::<ImageMsg>(&short)
            .unwrap()
            .to_rgb()
            .unwrap_err();
        assert!(err.contains("step 3"), "{err}");
        assert!(decode::<Time>(&[0, 1]).unwrap_err().contains("shorter"));
        assert!(decode::<Time>(&[0x00, 0x07, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8])
            .unwrap_err()
            .contains("not plain CDR"));
    }

    #[test]
    fn labels_of_every_scalar_type() {
        let mut out = Vec::new();
        encode(&true, &mut out).unwrap();
        assert_eq!(decode_label("std_msgs/msg/Bool", &out), Ok(1.0));
        encode(&0.25f32, &mut out).unwrap();
        assert_eq!(decode_label("std_msgs/msg/Float32", &out), Ok(0.25));
        encode(&0.5f64, &mut out).unwrap();
        assert_eq!(decode_label("std_msgs/Float64", &out), Ok(0.5));
        encode(&1i32, &mut out).unwrap();
        assert_eq!(decode_label("std_msgs/msg/Int32", &out), Ok(1.0));
        assert!(decode_label("std_msgs/msg/String", &out)
            .unwrap_err()
            .contains("not one of"));
    }

    #[test]
    fn big_endian_messages_decode() {
        // CDR_BE header, then Time { sec: 1, nanosec: 2 } big endian.
        let be = [0x00, 0x00, 0, 0, 0, 0, 0, 1, 0, 0, 0, 2];
        let t: Time = decode(&be).unwrap();
        assert_eq!((t.sec, t.nanosec), (1, 2));
    }
}
