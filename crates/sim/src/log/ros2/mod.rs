//! ROS 2 bags both ways: export of a grasp log as a rosbag2 bag (MCAP storage, `regrasp export
//! ros2`), and reading bags back into grasp records ([`BagGrasps`], behind
//! [`GraspSource`](super::GraspSource)): an export as it is, a lab's recording through a
//! [`TopicMap`].
//!
//! The bag is a directory with one MCAP file (profile `ros2`, message encoding `cdr`, schema
//! encoding `ros2msg`: the `.msg` text with its dependencies, as rosbag2's MCAP storage
//! writes it) and `metadata.yaml`, so that `ros2 bag info`/`play`, `rosbags` and
//! `mcap-ros2-support` read it without this project.
//!
//! | topic | type | from the native log |
//! |---|---|---|
//! | `/tactile/{left,right}`, `…/background`, `…/regrasp` | `sensor_msgs/msg/Image` (`rgb8`, frames `pad_left` / `pad_right`) | the same topics' `foxglove.RawImage`, bytes unchanged |
//! | `/loadcell/0`, `/loadcell/1` | `geometry_msgs/msg/WrenchStamped` (`force.z`, newtons; frames `loadcell_0/1`) | `regrasp.LoadCell` |
//! | `/tf` | `tf2_msgs/msg/TFMessage` (`world` → `hand`, `world` → `object`) | `/hand`, `/object` |
//! | `/tf_static` | `tf2_msgs/msg/TFMessage` (`hand` → `pad_left`, `pad_right`; `world` → `camera`) | `/frames`, once per grasp: the pads at `x_hand = ∓ width_m / 2` of the proposal (the closed opening is not in the native file); made here for files written before `/frames` |
//! | `/camera/depth` | `sensor_msgs/msg/Image` (`32FC1`, metres, NaN where nothing was hit; frame `camera`) | `/camera/depth` |
//! | `/camera/camera_info` | `sensor_msgs/msg/CameraInfo` (`plumb_bob`, no distortion) | `/camera/calibration` |
//! | `/grasp` | `regrasp_msgs/msg/Grasp` (its `.msg` ships in the schema) | `/grasp`; the native JSON in `info_json` |
//!
//! Every message keeps its native `log_time` (the header stamp too).
//!
//! The parts: [`msgs`] (the message types and `.msg` definitions), [`cdr`] (the encoder),
//! [`GraspConverter`] (sans-IO: one native grasp → CDR messages), [`BagWriter`] (the
//! directory) and [`export_ros2`] (file to bag); for reading, [`decode`] (CDR to the message
//! types), [`ExportGrouper`] and [`MappedGrouper`] (sans-IO: messages → grasp records),
//! [`TopicMap`] and [`BagGrasps`] (the bag's files to records).

mod bag;
pub mod cdr;
mod convert;
pub mod decode;
mod grouping;
pub mod msgs;
mod read;
mod topic_map;

use std::path::Path;

pub use bag::{metadata_yaml, BagSummary, BagWriter};
pub use convert::{
    grasp_message, hand_from_pads, BagTopic, GraspConverter, HAND_FRAME, LOADCELL_FRAMES,
    PAD_FRAMES, WORLD_FRAME,
};
pub use grouping::{BagMessage, ExportGrouper, MappedGrouper};
pub use msgs::Time;
pub use read::{is_ros2_bag, BagGrasps};
pub use topic_map::{TopicMap, TOPIC_KEYS};

use super::GraspFile;
use crate::SimError;

/// What [`export_ros2`] wrote.
#[derive(Debug)]
pub struct ExportReport {
    /// Grasps exported.
    pub grasps: usize,
    /// The bag's contents.
    pub bag: BagSummary,
    /// Why reading stopped before the end of the input (a truncated or damaged tail), if it
    /// did: the bag holds the complete grasps before it.
    pub tail: Option<SimError>,
}

/// Exports the grasp log `input` as a rosbag2 directory `out_dir` (created; it must not exist
/// or be empty), calling `progress(grasps_done)` after each grasp.
///
/// # Errors
/// [`SimError::Io`] / [`SimError::Format`] naming the file if `input` cannot be read, is not
/// an MCAP grasp log or holds no complete grasp, or if `out_dir` cannot be created (a file of
/// that name exists) or is not empty. A damaged tail after complete grasps is not an error
/// here: it is [`ExportReport::tail`].
///
/// ```
/// use regrasp_sim::log::{LogWriter, synthetic_record};
/// use regrasp_sim::log::ros2::export_ros2;
/// # fn main() -> Result<(), regrasp_sim::SimError> {
/// let dir = tempfile::tempdir().unwrap();
/// let native = dir.path().join("run.mcap");
/// let mut writer = LogWriter::create(&native)?;
/// writer.write_grasp(&synthetic_record("box", 0, 1))?;
/// writer.write_grasp(&synthetic_record("box", 1, 1))?;
/// writer.finish()?;
///
/// let report = export_ros2(&native, &dir.path().join("bag"), |_| {})?;
/// assert_eq!(report.grasps, 2);
/// assert!(report.tail.is_none());
/// assert!(dir.path().join("bag/metadata.yaml").is_file());
/// # Ok(())
/// # }
/// ```
pub fn export_ros2(
    input: &Path,
    out_dir: &Path,
    mut progress: impl FnMut(usize),
) -> Result<ExportReport, SimError> {
    let mut file = GraspFile::open(input)?;
    // Read the first grasp before creating anything: a file that is no grasp log leaves no bag.
    let first = match file.next_raw() {
        Some(Ok(raw)) => raw,
        Some(Err(e)) if file.error_is_fatal() => return Err(e),
        Some(Err(e)) => {
            return Err(SimError::Format {
                path: input.to_path_buf(),
                reason: format!("no complete grasp ({e})"),
            })
        }
        None => {
            return Err(SimError::Format {
                path: input.to_path_buf(),
                reason: "no complete grasp in the file".into(),
            })
        }
    };
    let mut writer = BagWriter::create(out_dir)?;
    let mut converter = GraspConverter::default();
    let mut grasps = 0;
    let mut tail = None;
    let mut next = Some(Ok(first));
    while let Some(item) = next {
        let raw = match item {
            Ok(raw) => raw,
            Err(e) => {
                tail = Some(e);
                break;
            }
        };
        let mut wrote = false;
        let converted = converter.convert(&raw, input, |topic, t_ns, cdr| {
            wrote = true;
            writer.write(topic, t_ns, cdr)
        });
        match converted {
            Ok(()) => {}
            // A malformed message inside a complete grasp (found before anything of it was
            // written): the end of the usable file, as for the native reader.
            Err(e) if !wrote => {
                tail = Some(e);
                break;
            }
            Err(e) => return Err(e),
        }
        grasps += 1;
        progress(grasps);
        next = file.next_raw();
    }
    let bag = writer.finish()?;
    Ok(ExportReport { grasps, bag, tail })
}
