//! Sans-IO grouping of a bag's messages into grasp records: the export's own topics
//! ([`ExportGrouper`]) or a lab's recording through a [`TopicMap`] ([`MappedGrouper`]).
//!
//! Both take messages in file order (`push`) and give a [`GraspRecord`] whenever one is
//! complete; `finish` gives the last one. Errors are one line, without the file name (the IO
//! adapter adds it).

use std::collections::HashMap;

use super::convert::HAND_FRAME;
use super::decode::{decode, decode_borrowed, decode_label, GraspMsg, ImageMsg, TfMessageMsg};
use super::decode::{CameraInfoMsg, WrenchStampedMsg};
use super::topic_map::TopicMap;
use crate::depth_image::DepthImage;
use crate::log::reader::imprint_pairs;
use crate::log::scene::{depth_capture, DepthTopics, CAMERA_FRAME, OBJECT_FRAME};
use crate::log::schema::{SchemaKind, Topic};
use crate::log::writer::GraspMessage;
use crate::record::{
    ForceSample, GraspInfo, GraspProposal, GraspRecord, HandPose, HandPoseSample, ImprintPair,
    ObjectPoseSample, ObjectSet, Pose3,
};
use regrasp_tactile::Image;

/// The bag's depth topics, as the errors name them.
const BAG_DEPTH_TOPICS: DepthTopics = DepthTopics {
    image: "/camera/depth",
    calibration: "/camera/camera_info",
    frames: "/tf_static",
};

/// One message as the groupers see it.
#[derive(Clone, Copy, Debug)]
pub struct BagMessage<'a> {
    /// Topic name.
    pub topic: &'a str,
    /// Message type (`pkg/msg/Type`), from the channel's schema.
    pub type_name: &'a str,
    /// The channel's message encoding (`cdr` in a ROS 2 bag).
    pub encoding: &'a str,
    /// Receive time, nanoseconds.
    pub log_time_ns: u64,
    /// The serialized message.
    pub data: &'a [u8],
}

impl BagMessage<'_> {
    fn expect_type(&self, wanted: &str) -> Result<(), String> {
        if self.encoding != "cdr" {
            return Err(format!(
                "{}: message encoding {:?}, expected cdr",
                self.topic, self.encoding
            ));
        }
        let same = self.type_name == wanted
            || self.type_name.replacen("/msg/", "/", 1) == wanted.replacen("/msg/", "/", 1);
        if !same {
            return Err(format!(
                "{} is {}, expected {wanted}",
                self.topic,
                if self.type_name.is_empty() {
                    "<no schema>"
                } else {
                    self.type_name
                }
            ));
        }
        Ok(())
    }

    fn image(&self) -> Result<Image, String> {
        self.expect_type("sensor_msgs/msg/Image")?;
        decode_borrowed::<ImageMsg>(self.data)
            .and_then(|m| m.to_rgb())
            .map_err(|e| format!("{}: {e}", self.topic))
    }
}

/// `t_ns - start_ns` in seconds, as the native reader computes it (the integer difference
/// first, so that both readers give the same bits).
fn seconds(t_ns: u64, start_ns: u64) -> f64 {
    if t_ns >= start_ns {
        (t_ns - start_ns) as f64 * 1.0e-9
    } else {
        -((start_ns - t_ns) as f64 * 1.0e-9)
    }
}

/// Groups the topics `regrasp export ros2` writes back into the records they came from: a
/// grasp's messages end with its `/grasp` (`regrasp_msgs/msg/Grasp`), whose `info_json` is the
/// native record; other topics are ignored.
#[derive(Default)]
pub struct ExportGrouper {
    images: HashMap<Topic, (Image, u64)>,
    loadcells: [Vec<(u64, f64)>; 2],
    hand: Vec<(u64, HandPose)>,
    object: Vec<(u64, Pose3)>,
    depth: Option<(DepthImage, u64)>,
    /// `[width, height]` and focal length of the last CameraInfo.
    camera_info: Option<([u32; 2], f64)>,
    camera_position_m: Option<[f64; 3]>,
    /// Messages of the grasp under way.
    pending: usize,
    /// Messages on `/grasp` seen (complete grasps).
    pub grasps: usize,
}

impl ExportGrouper {
    /// Takes the next message; gives a record when it is a `/grasp`.
    ///
    /// # Errors
    /// A message of a wrong type or that does not decode, or a grasp missing its imprints.
    pub fn push(&mut self, m: &BagMessage<'_>) -> Result<Option<GraspRecord>, String> {
        if m.topic == "/grasp" {
            m.expect_type("regrasp_msgs/msg/Grasp")?;
            let grasp: GraspMsg = decode(m.data).map_err(|e| format!("/grasp: {e}"))?;
            self.grasps += 1;
            self.pending = 0;
            return self.record(&grasp).map(Some);
        }
        match m.topic {
            "/tf" | "/tf_static" => {
                m.expect_type("tf2_msgs/msg/TFMessage")?;
                let tf: TfMessageMsg = decode(m.data).map_err(|e| format!("{}: {e}", m.topic))?;
                for t in &tf.transforms {
                    let (p, q) = (t.transform.translation, t.transform.rotation);
                    let pose = Pose3 {
                        position_m: [p.x, p.y, p.z],
                        rotation_xyzw: [q.x, q.y, q.z, q.w],
                    };
                    let t_ns = t.header.stamp.to_ns();
                    match t.child_frame_id.as_str() {
                        HAND_FRAME => self.hand.push((
                            t_ns,
                            HandPose {
                                position_m: pose.position_m,
                                yaw_rad: 2.0 * q.z.atan2(q.w),
                            },
                        )),
                        OBJECT_FRAME => self.object.push((t_ns, pose)),
                        CAMERA_FRAME => self.camera_position_m = Some(pose.position_m),
                        _ => {}
                    }
                }
                self.pending += 1;
                return Ok(None);
            }
            "/camera/depth" => {
                m.expect_type("sensor_msgs/msg/Image")?;
                let depth = decode_borrowed::<ImageMsg>(m.data)
                    .and_then(|img| img.to_depth())
                    .map_err(|e| format!("{}: {e}", m.topic))?;
                self.depth = Some((depth, m.log_time_ns));
                self.pending += 1;
                return Ok(None);
            }
            "/camera/camera_info" => {
                m.expect_type("sensor_msgs/msg/CameraInfo")?;
                let info: CameraInfoMsg =
                    decode(m.data).map_err(|e| format!("{}: {e}", m.topic))?;
                if !(info.k[0].is_finite() && info.k[0] > 0.0) {
                    return Err(format!("{}: fx = {} is not positive", m.topic, info.k[0]));
                }
                self.camera_info = Some(([info.width, info.height], info.k[0]));
                self.pending += 1;
                return Ok(None);
            }
            _ => {}
        }
        let Some(topic) = Topic::from_name(m.topic) else {
            return Ok(None);
        };
        match topic.schema_kind() {
            SchemaKind::RawImage => {
                let img = m.image()?;
                self.images.insert(topic, (img, m.log_time_ns));
            }
            SchemaKind::LoadCell => {
                m.expect_type("geometry_msgs/msg/WrenchStamped")?;
                let w: WrenchStampedMsg =
                    decode(m.data).map_err(|e| format!("{}: {e}", m.topic))?;
                let cell = usize::from(topic == Topic::LoadCell1);
                self.loadcells[cell].push((w.header.stamp.to_ns(), w.wrench.force.z));
            }
            _ => return Ok(None),
        }
        self.pending += 1;
        Ok(None)
    }

    /// Messages after the last `/grasp` (an unfinished grasp), if any.
    pub fn unfinished(&self) -> usize {
        self.pending
    }

    fn record(&mut self, grasp: &GraspMsg) -> Result<GraspRecord, String> {
        let GraspMessage { info, log_start_ns } = serde_json::from_str(&grasp.info_json)
            .map_err(|e| format!("/grasp {}: info_json: {e}", grasp.grasp_id))?;
        let id = info.grasp_id.clone();
        let mut images: HashMap<Topic, (Image, f64)> = std::mem::take(&mut self.images)
            .into_iter()
            .map(|(topic, (image, t))| (topic, (image, seconds(t, log_start_ns))))
            .collect();
        let (imprints, background, regrasp_imprints) =
            imprint_pairs(&mut images).map_err(|e| format!("grasp {id}: {e}"))?;
        let loadcells = std::mem::take(&mut self.loadcells).map(|cell| {
            cell.into_iter()
                .map(|(t, f)| ForceSample {
                    t_s: seconds(t, log_start_ns),
                    force_n: f,
                })
                .collect()
        });
        let hand_poses = std::mem::take(&mut self.hand)
            .into_iter()
            .map(|(t, pose)| HandPoseSample {
                t_s: seconds(t, log_start_ns),
                world_from_hand: pose,
            })
            .collect();
        let object_poses = std::mem::take(&mut self.object)
            .into_iter()
            .map(|(t, pose)| ObjectPoseSample {
                t_s: seconds(t, log_start_ns),
                world_from_object: pose,
            })
            .collect();
        let depth = depth_capture(
            self.depth
                .take()
                .map(|(image, t)| (image, seconds(t, log_start_ns))),
            self.camera_info.take(),
            self.camera_position_m.take(),
            &BAG_DEPTH_TOPICS,
        )
        .map_err(|e| format!("grasp {id}: {e}"))?;
        Ok(GraspRecord {
            info,
            imprints,
            background,
            regrasp_imprints,
            loadcells,
            hand_poses,
            object_poses,
            depth,
        })
    }
}

/// A grasp under way in a mapped recording.
struct Open {
    imprints: [(Image, u64); 2],
    background: [(Image, u64); 2],
    label: Option<f64>,
}

/// Groups a lab's recording into grasps through a [`TopicMap`]: see its table for the roles.
///
/// Records get `grasp_id` `"<object>/<k>"` (`object` the bag's name), set `user`, and NaN for
/// what a recording does not say (mass, proposal, force, times other than the imprints');
/// the label is NaN when no label topic is mapped or none came for the grasp.
pub struct MappedGrouper {
    map: TopicMap,
    object: String,
    background: [Option<(Image, u64)>; 2],
    latest: [Option<(Image, u64)>; 2],
    fresh: [bool; 2],
    open: Option<Open>,
    /// Grasps given so far.
    pub grasps: u32,
}

impl MappedGrouper {
    /// A grouper for `map`, naming the grasps' object `object`.
    pub fn new(map: TopicMap, object: impl Into<String>) -> Self {
        Self {
            map,
            object: object.into(),
            background: [None, None],
            latest: [None, None],
            fresh: [false; 2],
            open: None,
            grasps: 0,
        }
    }

    /// The map.
    pub fn map(&self) -> &TopicMap {
        &self.map
    }

    /// Takes the next message; gives the previous grasp when this one starts a new grasp.
    ///
    /// # Errors
    /// A message of a wrong type or that does not decode, a label outside `[0, 1]` or two
    /// labels for one grasp, an event before both sensors have a frame.
    pub fn push(&mut self, m: &BagMessage<'_>) -> Result<Option<GraspRecord>, String> {
        let side = |t: &Option<String>| t.as_deref() == Some(m.topic);
        for (i, topic) in [&self.map.left_background, &self.map.right_background]
            .into_iter()
            .enumerate()
        {
            if side(topic) {
                self.background[i] = Some((m.image()?, m.log_time_ns));
                return Ok(None);
            }
        }
        for i in 0..2 {
            let (topic, own_background) = if i == 0 {
                (&self.map.left, self.map.left_background.is_some())
            } else {
                (&self.map.right, self.map.right_background.is_some())
            };
            if m.topic == topic {
                let frame = (m.image()?, m.log_time_ns);
                if !own_background && self.background[i].is_none() {
                    self.background[i] = Some(frame);
                    return Ok(None);
                }
                self.latest[i] = Some(frame);
                self.fresh[i] = true;
                if self.map.event.is_none() && self.fresh == [true, true] {
                    return self.start(m.log_time_ns);
                }
                return Ok(None);
            }
        }
        if side(&self.map.event) {
            return self.start(m.log_time_ns);
        }
        if side(&self.map.label) {
            let label =
                decode_label(m.type_name, m.data).map_err(|e| format!("{}: {e}", m.topic))?;
            if !(0.0..=1.0).contains(&label) {
                return Err(format!(
                    "{}: label {label} at t = {:.3} s is outside [0, 1]",
                    m.topic,
                    m.log_time_ns as f64 * 1e-9
                ));
            }
            match &mut self.open {
                Some(open) if open.label.is_none() => open.label = Some(label),
                Some(_) => {
                    return Err(format!(
                        "{}: two labels for grasp {} (the second at t = {:.3} s)",
                        m.topic,
                        self.grasps.saturating_sub(1),
                        m.log_time_ns as f64 * 1e-9
                    ))
                }
                // A label before the first grasp belongs to nothing recorded here.
                None => {}
            }
        }
        Ok(None)
    }

    /// The last grasp, if one is under way.
    pub fn finish(&mut self) -> Option<GraspRecord> {
        self.open.take().map(|open| self.record(open))
    }

    fn start(&mut self, t_ns: u64) -> Result<Option<GraspRecord>, String> {
        let at = format!("at t = {:.3} s", t_ns as f64 * 1e-9);
        let names = [&self.map.left, &self.map.right];
        let frame = |i: usize| {
            self.latest[i]
                .clone()
                .ok_or_else(|| format!("grasp {at}: no frame on {} before it", names[i]))
        };
        let imprints = [frame(0)?, frame(1)?];
        let bg = |i: usize| {
            self.background[i].clone().ok_or_else(|| {
                format!(
                    "grasp {at}: no background frame on {} before it",
                    [&self.map.left_background, &self.map.right_background][i]
                        .as_deref()
                        .unwrap_or(names[i])
                )
            })
        };
        let background = [bg(0)?, bg(1)?];
        self.fresh = [false; 2];
        let done = self.open.replace(Open {
            imprints,
            background,
            label: None,
        });
        Ok(done.map(|open| self.record(open)))
    }

    fn record(&mut self, open: Open) -> GraspRecord {
        let index = self.grasps;
        self.grasps += 1;
        let nan = f64::NAN;
        let [(left, t_ns), (right, _)] = open.imprints;
        let [(bg_left, bg_ns), (bg_right, _)] = open.background;
        GraspRecord {
            info: GraspInfo {
                grasp_id: GraspInfo::make_id(&self.object, index),
                index,
                seed: 0,
                object: self.object.clone(),
                object_mass_kg: nan,
                set: ObjectSet::User,
                proposal: GraspProposal {
                    world_from_hand: HandPose {
                        position_m: [nan; 3],
                        yaw_rad: nan,
                    },
                    width_m: nan,
                },
                noise_offset_m: nan,
                grip_force_n: nan,
                t0_s: nan,
                ti_s: None,
                label: open.label.unwrap_or(nan),
                drop_time_s: None,
                regrasp: None,
                explored: Vec::new(),
                cell: None,
                pad_opening_m: None,
            },
            imprints: ImprintPair {
                left,
                right,
                captured_t_s: 0.0,
            },
            background: ImprintPair {
                left: bg_left,
                right: bg_right,
                captured_t_s: seconds(bg_ns, t_ns),
            },
            regrasp_imprints: None,
            loadcells: [Vec::new(), Vec::new()],
            hand_poses: Vec::new(),
            object_poses: Vec::new(),
            depth: None,
        }
    }
}
