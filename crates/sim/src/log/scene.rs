//! The scene topics of the log, for Foxglove's 3-D panel: the object's pose (`/object`), the
//! grasp's fixed frames (`/frames`: `hand` → `pad_left` / `pad_right`, `world` → `camera`) and
//! the depth camera (`/camera/depth`, `/camera/calibration`). Encoding and decoding of their
//! foxglove messages, shared by the writer, the reader and the ROS 2 export.

use foxglove::messages::{
    CameraCalibration, FrameTransform, FrameTransforms, Quaternion, RawImage, Vector3,
};

use super::ros2::hand_from_pads;
use super::writer::timestamp;
use crate::depth_image::DepthImage;
use crate::record::{DepthCapture, Pose3};

/// The depth camera's frame name.
pub const CAMERA_FRAME: &str = "camera";
/// The object body's frame name.
pub const OBJECT_FRAME: &str = "object";

/// The depth image's encoding: 32-bit float metres, little endian, NaN where nothing was hit.
pub const DEPTH_ENCODING: &str = "32FC1";

fn vector(v: [f64; 3]) -> Vector3 {
    Vector3 {
        x: v[0],
        y: v[1],
        z: v[2],
    }
}

fn quaternion(q: [f64; 4]) -> Quaternion {
    Quaternion {
        x: q[0],
        y: q[1],
        z: q[2],
        w: q[3],
    }
}

fn transform(t_ns: u64, parent: &str, child: &str, pose: Pose3) -> FrameTransform {
    FrameTransform {
        timestamp: Some(timestamp(t_ns)),
        parent_frame_id: parent.to_string(),
        child_frame_id: child.to_string(),
        translation: Some(vector(pose.position_m)),
        rotation: Some(quaternion(pose.rotation_xyzw)),
    }
}

/// `world` → `object` at `t_ns`.
pub(crate) fn object_transform(t_ns: u64, world_from_object: Pose3) -> FrameTransform {
    transform(t_ns, "world", OBJECT_FRAME, world_from_object)
}

/// The pose a foxglove transform carries.
pub(crate) fn pose_of(tf: &FrameTransform) -> Pose3 {
    let p = tf.translation.unwrap_or_default();
    let q = tf.rotation.unwrap_or_default();
    Pose3 {
        position_m: [p.x, p.y, p.z],
        rotation_xyzw: [q.x, q.y, q.z, q.w],
    }
}

/// The grasp's fixed frames at `t_ns`: the pads at the opening `opening_m`
/// ([`GraspInfo::pad_opening`](crate::record::GraspInfo::pad_opening): where they held the
/// object; the ROS 2 export's `/tf_static`), and the camera if the grasp has a depth capture.
pub(crate) fn frames_message(
    t_ns: u64,
    opening_m: f64,
    depth: Option<&DepthCapture>,
) -> FrameTransforms {
    let pads = hand_from_pads(opening_m);
    let mut transforms: Vec<FrameTransform> = ["pad_left", "pad_right"]
        .into_iter()
        .zip(pads)
        .map(|(child, t)| {
            let (p, q) = (t.translation, t.rotation);
            let pose = Pose3 {
                position_m: [p.x, p.y, p.z],
                rotation_xyzw: [q.x, q.y, q.z, q.w],
            };
            transform(t_ns, "hand", child, pose)
        })
        .collect();
    if let Some(d) = depth {
        let pose = Pose3 {
            position_m: d.position_m,
            rotation_xyzw: DepthCapture::ROTATION_XYZW,
        };
        transforms.push(transform(t_ns, "world", CAMERA_FRAME, pose));
    }
    FrameTransforms { transforms }
}

/// The principal point in the ROS / Foxglove convention (pixel centres at integer
/// coordinates) of the cell's camera, whose pixel `(u, v)` looks through `(u + ½, v + ½)` with
/// the principal point at the image centre.
fn principal_point(size_px: [usize; 2]) -> [f64; 2] {
    [size_px[0] as f64 / 2.0 - 0.5, size_px[1] as f64 / 2.0 - 0.5]
}

/// The depth image and its calibration at `t_ns`.
pub(crate) fn depth_messages(t_ns: u64, d: &DepthCapture) -> (RawImage, CameraCalibration) {
    let [w, h] = d.image.size_px;
    let data: Vec<u8> = d
        .image
        .depth_m
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let image = RawImage {
        timestamp: Some(timestamp(t_ns)),
        frame_id: CAMERA_FRAME.to_string(),
        width: w as u32,
        height: h as u32,
        encoding: DEPTH_ENCODING.to_string(),
        step: (4 * w) as u32,
        data: foxglove::bytes::Bytes::from(data),
    };
    let f = d.focal_px;
    let [cx, cy] = principal_point(d.image.size_px);
    let calibration = CameraCalibration {
        timestamp: Some(timestamp(t_ns)),
        frame_id: CAMERA_FRAME.to_string(),
        width: w as u32,
        height: h as u32,
        distortion_model: "plumb_bob".to_string(),
        d: vec![0.0; 5],
        k: vec![f, 0.0, cx, 0.0, f, cy, 0.0, 0.0, 1.0],
        r: vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        p: vec![f, 0.0, cx, 0.0, 0.0, f, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
    };
    (image, calibration)
}

/// The depth image of a `/camera/depth` message.
///
/// # Errors
/// A one-line description: another encoding or too few bytes.
pub(crate) fn decode_depth(msg: &RawImage) -> Result<DepthImage, String> {
    if msg.encoding != DEPTH_ENCODING {
        return Err(format!(
            "encoding {:?}, expected {DEPTH_ENCODING}",
            msg.encoding
        ));
    }
    DepthImage::from_32fc1_rows(
        msg.width as usize,
        msg.height as usize,
        msg.step as usize,
        &msg.data,
        false,
    )
}

/// The focal length of a calibration written by [`depth_messages`].
///
/// # Errors
/// A `k` that is not 9 values with a finite positive `fx`.
pub(crate) fn focal_of(c: &CameraCalibration) -> Result<f64, String> {
    match c.k.first() {
        Some(&f) if c.k.len() == 9 && f.is_finite() && f > 0.0 => Ok(f),
        _ => Err(format!(
            "calibration k = {:?} is not a 3x3 matrix with fx > 0",
            c.k
        )),
    }
}

/// The topic names a reader's depth-capture errors use: the native log's or a bag's.
pub(crate) struct DepthTopics {
    /// The depth image.
    pub image: &'static str,
    /// Its calibration.
    pub calibration: &'static str,
    /// The fixed frames that hold the camera's.
    pub frames: &'static str,
}

/// The native log's depth topics.
pub(crate) const NATIVE_DEPTH_TOPICS: DepthTopics = DepthTopics {
    image: "/camera/depth",
    calibration: "/camera/calibration",
    frames: "/frames",
};

/// A grasp's depth capture from what its messages held: the image and its time (s), the
/// calibration's `[width, height]` and focal length, the camera's position; `None` without an
/// image or calibration.
///
/// # Errors
/// One of them without the other, an image without the camera's frame, or a calibration of
/// another size than the image.
pub(crate) fn depth_capture(
    image: Option<(DepthImage, f64)>,
    calibration: Option<([u32; 2], f64)>,
    position_m: Option<[f64; 3]>,
    topics: &DepthTopics,
) -> Result<Option<DepthCapture>, String> {
    let DepthTopics {
        image: img,
        calibration: cal,
        frames,
    } = topics;
    match (image, calibration, position_m) {
        (None, None, _) => Ok(None),
        (Some((image, captured_t_s)), Some(([w, h], focal_px)), Some(position_m)) => {
            if [w as usize, h as usize] != image.size_px {
                let [iw, ih] = image.size_px;
                return Err(format!("{cal} is {w}x{h}, its {img} image {iw}x{ih}"));
            }
            Ok(Some(DepthCapture {
                image,
                focal_px,
                position_m,
                captured_t_s,
            }))
        }
        (Some(_), None, _) => Err(format!("{img} without its {cal}")),
        (None, Some(_), _) => Err(format!("{cal} without a matching {img} image")),
        (Some(_), Some(_), None) => Err(format!("{img} without the camera's frame in {frames}")),
    }
}

/// The camera position in a `/frames` message, if it has the camera.
pub(crate) fn camera_position(frames: &FrameTransforms) -> Option<[f64; 3]> {
    frames
        .transforms
        .iter()
        .find(|t| t.child_frame_id == CAMERA_FRAME)
        .map(|t| pose_of(t).position_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_round_trips_with_nan_and_the_principal_point_follows_ros() {
        let d = DepthCapture {
            image: DepthImage {
                size_px: [3, 2],
                depth_m: vec![0.5, f32::NAN, 0.7, 0.1, 0.2, 0.3],
            },
            focal_px: 320.0,
            position_m: [0.0, 0.0, 0.7],
            captured_t_s: 0.0,
        };
        let (img, cal) = depth_messages(5, &d);
        let back = decode_depth(&img).unwrap();
        assert_eq!(back.size_px, [3, 2]);
        assert!(back.depth_m[1].is_nan());
        assert_eq!(back.depth_m[5], 0.3);
        assert_eq!(focal_of(&cal).unwrap(), 320.0);
        assert_eq!((cal.k[2], cal.k[5]), (1.0, 0.5));
        let frames = frames_message(5, 0.06, Some(&d));
        assert_eq!(camera_position(&frames), Some([0.0, 0.0, 0.7]));
        assert_eq!(frames.transforms.len(), 3);
    }
}
