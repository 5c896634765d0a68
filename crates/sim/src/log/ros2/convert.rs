//! Sans-IO conversion of one native grasp ([`RawGrasp`]) into the bag's ROS 2 messages.

use std::path::Path;

use foxglove::messages::{CameraCalibration, FrameTransform, FrameTransforms, RawImage};
use foxglove::Decode;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

use super::cdr::encode;
use super::msgs::{self, Bytes, Grasp, Header, MsgDef, RegraspOutcome, Time, Vector3};
use crate::log::schema::{LoadCellMessage, SchemaKind, Topic};
use crate::log::writer::RawGrasp;
use crate::record::{GraspInfo, RegraspInfo};
use crate::SimError;

/// A topic of the exported bag: its name and message type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BagTopic {
    /// Topic name.
    pub name: &'static str,
    /// Message type, `pkg/msg/Type`.
    pub type_name: &'static str,
}

impl BagTopic {
    const fn new(name: &'static str, def: &'static MsgDef) -> Self {
        Self {
            name,
            type_name: def.name,
        }
    }

    /// `world` → `hand`, one message per native `/hand` sample.
    pub const TF: BagTopic = BagTopic::new("/tf", &msgs::TF_MESSAGE);
    /// `hand` → `pad_left`, `pad_right`, at the start of every grasp.
    pub const TF_STATIC: BagTopic = BagTopic::new("/tf_static", &msgs::TF_MESSAGE);
    /// The grasp record.
    pub const GRASP: BagTopic = BagTopic::new("/grasp", &msgs::GRASP);

    /// The depth camera's intrinsics (`/camera/calibration` of the native log).
    pub const CAMERA_INFO: BagTopic = BagTopic::new("/camera/camera_info", &msgs::CAMERA_INFO);

    /// The bag topic of a native topic (`/hand` and `/object` become `/tf`, `/frames`
    /// `/tf_static`, `/camera/calibration` `/camera/camera_info`, the others keep their names).
    pub fn of_native(topic: Topic) -> BagTopic {
        match topic.schema_kind() {
            SchemaKind::RawImage => BagTopic::new(topic.name(), &msgs::IMAGE),
            SchemaKind::LoadCell => BagTopic::new(topic.name(), &msgs::WRENCH_STAMPED),
            SchemaKind::FrameTransform => BagTopic::TF,
            SchemaKind::FrameTransforms => BagTopic::TF_STATIC,
            SchemaKind::CameraCalibration => BagTopic::CAMERA_INFO,
            SchemaKind::Grasp => BagTopic::GRASP,
        }
    }

    /// The `.msg` definition of the topic's type.
    pub fn def(self) -> &'static MsgDef {
        [
            &msgs::IMAGE,
            &msgs::WRENCH_STAMPED,
            &msgs::TF_MESSAGE,
            &msgs::CAMERA_INFO,
            &msgs::GRASP,
        ]
        .into_iter()
        .find(|d| d.name == self.type_name)
        .unwrap_or(&msgs::GRASP)
    }
}

/// Frame of the world (parent of `hand` on `/tf`).
pub const WORLD_FRAME: &str = "world";
/// The hand (tool) frame.
pub const HAND_FRAME: &str = "hand";
/// The pads' frames (the images' `frame_id`, children of `hand` on `/tf_static`).
pub const PAD_FRAMES: [&str; 2] = ["pad_left", "pad_right"];
/// The load cells' frames.
pub const LOADCELL_FRAMES: [&str; 2] = ["loadcell_0", "loadcell_1"];

/// `hand_from_pad` of the left and right pad for a pad-to-pad opening of `opening_m`: the pad
/// frames of `ARCHITECTURE.md` made right-handed the camera way (`x` along the image columns,
/// `y` along the rows, `z` the viewing direction, into the finger), at `x_hand = ∓opening/2`.
pub fn hand_from_pads(opening_m: f64) -> [msgs::Transform; 2] {
    // Columns: the pad axes in the hand frame.
    let left = Matrix3::new(0.0, 0.0, -1.0, 1.0, 0.0, 0.0, 0.0, -1.0, 0.0);
    let right = Matrix3::new(0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0);
    let half = 0.5 * opening_m;
    [(left, -half), (right, half)].map(|(m, x)| {
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m));
        msgs::Transform {
            translation: Vector3 { x, y: 0.0, z: 0.0 },
            rotation: msgs::Quaternion {
                x: q.i,
                y: q.j,
                z: q.k,
                w: q.w,
            },
        }
    })
}

fn outcome(r: Option<&RegraspInfo>) -> RegraspOutcome {
    let nan = f64::NAN;
    match r {
        Some(r) => RegraspOutcome {
            motion_in_hand_m: r.motion_in_hand_m,
            t0_s: r.t0_s,
            ti_s: r.ti_s.unwrap_or(nan),
            label: r.label,
            drop_time_s: r.drop_time_s.unwrap_or(nan),
        },
        None => RegraspOutcome {
            motion_in_hand_m: [nan, nan],
            t0_s: nan,
            ti_s: nan,
            label: nan,
            drop_time_s: nan,
        },
    }
}

/// The `regrasp_msgs/msg/Grasp` of a native record; `info_json` is the native JSON.
pub fn grasp_message<'a>(info: &'a GraspInfo, info_json: &'a str, stamp: Time) -> Grasp<'a> {
    let p = &info.proposal;
    Grasp {
        header: Header {
            stamp,
            frame_id: WORLD_FRAME,
        },
        grasp_id: &info.grasp_id,
        index: info.index,
        seed: info.seed,
        object: &info.object,
        object_mass_kg: info.object_mass_kg,
        set: info.set.as_str(),
        proposal_position_m: p.world_from_hand.position_m,
        proposal_yaw_rad: p.world_from_hand.yaw_rad,
        proposal_width_m: p.width_m,
        noise_offset_m: info.noise_offset_m,
        grip_force_n: info.grip_force_n,
        t0_s: info.t0_s,
        ti_s: info.ti_s.unwrap_or(f64::NAN),
        label: info.label,
        drop_time_s: info.drop_time_s.unwrap_or(f64::NAN),
        has_regrasp: info.regrasp.is_some(),
        regrasp: outcome(info.regrasp.as_ref()),
        explored: info.explored.iter().map(|r| outcome(Some(r))).collect(),
        info_json,
    }
}

/// A foxglove transform as a ROS one, stamped `stamp`.
fn transform_stamped<'a>(stamp: Time, tf: &'a FrameTransform) -> msgs::TransformStamped<'a> {
    let p = tf.translation.unwrap_or_default();
    let q = tf.rotation.unwrap_or_default();
    msgs::TransformStamped {
        header: Header {
            stamp,
            frame_id: &tf.parent_frame_id,
        },
        child_frame_id: &tf.child_frame_id,
        transform: msgs::Transform {
            translation: Vector3 {
                x: p.x,
                y: p.y,
                z: p.z,
            },
            rotation: msgs::Quaternion {
                x: q.x,
                y: q.y,
                z: q.z,
                w: q.w,
            },
        },
    }
}

/// Converts native grasps into ROS 2 messages, one grasp at a time, reusing one buffer.
///
/// ```
/// use regrasp_sim::log::ros2::{BagTopic, GraspConverter};
/// use regrasp_sim::log::{LogWriter, read_raw_log, synthetic_record};
/// # fn main() -> Result<(), regrasp_sim::SimError> {
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("run.mcap");
/// let mut writer = LogWriter::create(&path)?;
/// writer.write_grasp(&synthetic_record("box", 0, 1))?;
/// writer.finish()?;
/// let raw = read_raw_log(&path)?.grasps.remove(0);
///
/// let mut topics = Vec::new();
/// GraspConverter::default().convert(&raw, &path, |topic, _t_ns, cdr| {
///     assert_eq!(&cdr[..4], &[0, 1, 0, 0]);
///     topics.push(topic.name);
///     Ok(())
/// })?;
/// assert!(topics.contains(&"/tf_static"));
/// assert!(topics.contains(&"/camera/camera_info"));
/// assert_eq!(topics.last(), Some(&"/grasp"));
/// assert!(topics.contains(&"/tactile/left"));
/// # Ok(())
/// # }
/// ```
#[derive(Default)]
pub struct GraspConverter {
    buf: Vec<u8>,
}

impl GraspConverter {
    /// Converts `raw` (a grasp of the file `source`, named in errors) and hands every message,
    /// in time order, to `sink(topic, log_time_ns, cdr_bytes)`: first `/tf_static` (the pads,
    /// at the grasp's first message time), then every native message (`/hand` as `/tf`), the
    /// `/grasp` record last.
    ///
    /// # Errors
    /// [`SimError::Format`] naming `source` and the grasp if the grasp does not decode (the
    /// checks of [`RawGrasp::decode`]); whatever `sink` returns.
    pub fn convert(
        &mut self,
        raw: &RawGrasp,
        source: &Path,
        mut sink: impl FnMut(BagTopic, u64, &[u8]) -> Result<(), SimError>,
    ) -> Result<(), SimError> {
        // Every check of the native reader: images rgb8 and complete, required topics present.
        let record = raw.decode(source)?;
        let info = &record.info;
        let fmt = |reason: String| SimError::Format {
            path: source.to_path_buf(),
            reason: format!("grasp {}: {reason}", info.grasp_id),
        };
        let cdr = |e: cdr_encoding::Error| fmt(format!("CDR: {e}"));
        let start_ns = raw
            .messages
            .iter()
            .map(|m| m.log_time_ns)
            .min()
            .unwrap_or(0);
        let pads = hand_from_pads(info.pad_opening());
        // Logs written before `/frames` get the pads' frames made here.
        let has_frames = raw.messages.iter().any(|m| m.topic == Topic::Frames);
        let tf_static = msgs::TfMessage {
            transforms: (0..2)
                .map(|i| msgs::TransformStamped {
                    header: Header {
                        stamp: Time::from_ns(start_ns),
                        frame_id: HAND_FRAME,
                    },
                    child_frame_id: PAD_FRAMES[i],
                    transform: pads[i],
                })
                .collect(),
        };
        if !has_frames {
            encode(&tf_static, &mut self.buf).map_err(cdr)?;
            sink(BagTopic::TF_STATIC, start_ns, &self.buf)?;
        }
        for m in &raw.messages {
            let stamp = Time::from_ns(m.log_time_ns);
            let topic = BagTopic::of_native(m.topic);
            let what = |e: String| fmt(format!("{}: {e}", m.topic.name()));
            match m.topic.schema_kind() {
                SchemaKind::RawImage => {
                    let img =
                        RawImage::decode(m.data.as_slice()).map_err(|e| what(e.to_string()))?;
                    let rows = img.step as usize * img.height as usize;
                    let data = img.data.get(..rows).unwrap_or(&img.data);
                    let msg = msgs::Image {
                        header: Header {
                            stamp,
                            frame_id: &img.frame_id,
                        },
                        height: img.height,
                        width: img.width,
                        encoding: &img.encoding,
                        is_bigendian: 0,
                        step: img.step,
                        data: Bytes(data),
                    };
                    encode(&msg, &mut self.buf).map_err(cdr)?;
                }
                SchemaKind::LoadCell => {
                    let s: LoadCellMessage =
                        serde_json::from_slice(&m.data).map_err(|e| what(e.to_string()))?;
                    let cell = usize::from(m.topic == Topic::LoadCell1);
                    let msg = msgs::WrenchStamped {
                        header: Header {
                            stamp,
                            frame_id: LOADCELL_FRAMES[cell],
                        },
                        wrench: msgs::Wrench {
                            force: Vector3 {
                                x: 0.0,
                                y: 0.0,
                                z: s.force_n,
                            },
                            torque: Vector3::default(),
                        },
                    };
                    encode(&msg, &mut self.buf).map_err(cdr)?;
                }
                SchemaKind::FrameTransform => {
                    let tf = FrameTransform::decode(m.data.as_slice())
                        .map_err(|e| what(e.to_string()))?;
                    let msg = msgs::TfMessage {
                        transforms: vec![transform_stamped(stamp, &tf)],
                    };
                    encode(&msg, &mut self.buf).map_err(cdr)?;
                }
                SchemaKind::FrameTransforms => {
                    let frames = FrameTransforms::decode(m.data.as_slice())
                        .map_err(|e| what(e.to_string()))?;
                    let msg = msgs::TfMessage {
                        transforms: frames
                            .transforms
                            .iter()
                            .map(|tf| transform_stamped(stamp, tf))
                            .collect(),
                    };
                    encode(&msg, &mut self.buf).map_err(cdr)?;
                }
                SchemaKind::CameraCalibration => {
                    let c = CameraCalibration::decode(m.data.as_slice())
                        .map_err(|e| what(e.to_string()))?;
                    let fixed = |v: &[f64], n: usize| {
                        (v.len() == n).then_some(()).ok_or_else(|| {
                            what(format!("calibration has {} values, not {n}", v.len()))
                        })
                    };
                    fixed(&c.k, 9)?;
                    fixed(&c.r, 9)?;
                    fixed(&c.p, 12)?;
                    let msg = msgs::CameraInfo {
                        header: Header {
                            stamp,
                            frame_id: &c.frame_id,
                        },
                        height: c.height,
                        width: c.width,
                        distortion_model: &c.distortion_model,
                        d: c.d.clone(),
                        k: std::array::from_fn(|i| c.k[i]),
                        r: std::array::from_fn(|i| c.r[i]),
                        p: std::array::from_fn(|i| c.p[i]),
                        binning_x: 0,
                        binning_y: 0,
                        roi: msgs::RegionOfInterest::default(),
                    };
                    encode(&msg, &mut self.buf).map_err(cdr)?;
                }
                SchemaKind::Grasp => {
                    let json = std::str::from_utf8(&m.data).map_err(|e| what(e.to_string()))?;
                    encode(&grasp_message(info, json, stamp), &mut self.buf).map_err(cdr)?;
                }
            }
            sink(topic, m.log_time_ns, &self.buf)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3 as V;

    fn rotate(t: &msgs::Transform, v: V<f64>) -> V<f64> {
        let q = nalgebra::Quaternion::new(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
        UnitQuaternion::from_quaternion(q) * v
    }

    #[test]
    fn pad_frames_follow_the_architecture_table() {
        let [left, right] = hand_from_pads(0.06);
        assert_eq!(left.translation.x, -0.03);
        assert_eq!(right.translation.x, 0.03);
        let close = |a: V<f64>, b: V<f64>| assert!((a - b).norm() < 1e-12, "{a} vs {b}");
        // Left pad: u along +y_hand, v along -z_hand, viewing into the finger (-x_hand).
        close(rotate(&left, V::x()), V::y());
        close(rotate(&left, V::y()), -V::z());
        close(rotate(&left, V::z()), -V::x());
        // Right pad: u along -y_hand, v along -z_hand, viewing into the finger (+x_hand).
        close(rotate(&right, V::x()), -V::y());
        close(rotate(&right, V::y()), -V::z());
        close(rotate(&right, V::z()), V::x());
    }

    #[test]
    fn every_topic_has_its_definition() {
        for topic in Topic::ALL {
            let b = BagTopic::of_native(topic);
            assert_eq!(b.def().name, b.type_name);
        }
        assert_eq!(BagTopic::TF_STATIC.def().name, "tf2_msgs/msg/TFMessage");
    }
}
