//! The grasp log: one MCAP file per collection run, readable in Foxglove and by the official
//! `mcap` readers.
//!
//! # Layout
//!
//! Every grasp is written as a block of messages, in time order, followed by its `/grasp` record;
//! the writer then closes the chunk and flushes ([`LogWriter::write_grasp`]), so a run killed at
//! any moment keeps every complete grasp. A grasp is **complete** when its `/grasp` record is in
//! the file; messages after the last `/grasp` record belong to an unfinished grasp and are
//! ignored by the reader.
//!
//! | topic | schema (encoding) | content |
//! |---|---|---|
//! | `/tactile/left`, `/tactile/right` | `foxglove.RawImage` (protobuf) | imprints after closing, `rgb8` |
//! | `/tactile/left/background`, `/tactile/right/background` | `foxglove.RawImage` | the pads' no-contact images |
//! | `/tactile/left/regrasp`, `/tactile/right/regrasp` | `foxglove.RawImage` | imprints after the regrasp, if any |
//! | `/loadcell/0`, `/loadcell/1` | `regrasp.LoadCell` (jsonschema, json) | `{"t_s", "force_n"}`, one message per sample |
//! | `/hand` | `foxglove.FrameTransform` (protobuf) | `world` → `hand`, one message per pose sample |
//! | `/object` | `foxglove.FrameTransform` | `world` → `object`, at the hand samples' times (absent before 2026-12-22) |
//! | `/frames` | `foxglove.FrameTransforms` | once per grasp, at its start: `hand` → `pad_left` / `pad_right` (at their opening when the initial imprints were captured, `GraspInfo::pad_opening`), `world` → `camera` |
//! | `/camera/depth` | `foxglove.RawImage` (`32FC1`, metres, NaN: no hit) | the depth image the grasp was proposed from, at its start |
//! | `/camera/calibration` | `foxglove.CameraCalibration` | its intrinsics (`plumb_bob`, no distortion) |
//! | `/grasp` | `regrasp.Grasp` (jsonschema, json) | [`GraspInfo`], written last |
//!
//! Image frames are `pad_left` / `pad_right` (see `ARCHITECTURE.md`: columns `u`, rows `v`).
//!
//! # Time
//!
//! Messages carry sim time: `log_time = publish_time = grasp_start + t_s`, where `t_s` is the
//! episode sim time and `grasp_start` is a per-run monotonic base: the first grasp starts at
//! [`LogWriter::TIME_BASE_NS`], each next grasp [`LogWriter::GRASP_GAP_NS`] after the previous
//! grasp's `/grasp` record (which is stamped at the grasp's last sim time). No wall-clock time
//! enters the file, compression and chunking are fixed, so the same records give the same bytes.
//!
//! # ROS 2
//!
//! [`ros2::export_ros2`] writes a log as a rosbag2 directory (MCAP storage, CDR messages,
//! `ros2msg` schemas): `regrasp export ros2`. [`GraspSource`] reads a native log or a ROS 2 bag
//! (an export, or a lab's recording through a [`ros2::TopicMap`]): every reader opens it.
//!
//! # Reading
//!
//! [`GraspLogReader`] is a sans-IO core (feed it bytes, get complete grasps); [`GraspFile`] is
//! the file adapter, and [`read_log`] reads a whole file into memory, reporting a corrupt or
//! truncated tail separately from the grasps recovered before it.
//!
//! ```
//! # fn main() -> Result<(), regrasp_sim::SimError> {
//! use regrasp_sim::log::{read_log, LogWriter};
//! # let record = regrasp_sim::log::synthetic_record("box", 0, 7);
//! let dir = tempfile::tempdir().unwrap();
//! let path = dir.path().join("run.mcap");
//! let mut writer = LogWriter::create(&path)?;
//! writer.write_grasp(&record)?;
//! writer.finish()?;
//! let log = read_log(&path)?;
//! assert_eq!(log.grasps.len(), 1);
//! assert_eq!(log.grasps[0].info.label, record.info.label);
//! assert!(log.tail.is_none());
//! # Ok(())
//! # }
//! ```

mod fields;
mod framing;
mod reader;
pub mod ros2;
mod scene;
mod schema;
mod source;
mod synthetic;
mod writer;

pub use framing::{Damage, FramingGuard, CHUNK_SLACK_BYTES, MAX_CHUNK_RATIO, MAX_RECORD_BYTES};
pub use reader::{
    read_log, read_raw_log, GraspFile, GraspLogEvent, GraspLogReader, LogContents, MAX_READ_BYTES,
};
pub use schema::{LoadCellMessage, Topic};
pub use source::GraspSource;
pub use synthetic::synthetic_record;
pub use writer::{LogWriter, RawGrasp, RawMessage, GRASP_GAP_NS, TIME_BASE_NS};

#[allow(unused_imports)] // used by the module docs
use crate::record::GraspInfo;
