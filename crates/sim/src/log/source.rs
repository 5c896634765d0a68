//! [`GraspSource`]: the grasps of any file the readers take (a native log, a ROS 2 bag written
//! by `regrasp export ros2`, or a lab's ROS 2 recording through a [`TopicMap`]).

use std::path::Path;

use super::reader::GraspFile;
use super::ros2::{is_ros2_bag, BagGrasps, TopicMap};
use crate::record::GraspRecord;
use crate::SimError;

/// An iterator over the complete grasps of a native log or a ROS 2 bag, chosen by the file:
/// a directory or an MCAP file of profile `ros2` is a bag, any other file a native log.
///
/// A bag written by `regrasp export ros2` reads back as the log it came from, except that the
/// load-cell times are rounded to the bag's nanosecond stamps.
///
/// Like [`GraspFile`], it ends after the first error; [`GraspSource::error_is_fatal`] tells a
/// damaged tail (the grasps before it are good) from a file with no usable grasp.
///
/// ```
/// use regrasp_sim::log::{GraspSource, LogWriter, synthetic_record};
/// use regrasp_sim::log::ros2::export_ros2;
/// # fn main() -> Result<(), regrasp_sim::SimError> {
/// let dir = tempfile::tempdir().unwrap();
/// let native = dir.path().join("run.mcap");
/// let mut writer = LogWriter::create(&native)?;
/// writer.write_grasp(&synthetic_record("box", 0, 1))?;
/// writer.finish()?;
/// export_ros2(&native, &dir.path().join("bag"), |_| {})?;
///
/// let from_log: Vec<_> = GraspSource::open(&native, None)?.collect::<Result<_, _>>()?;
/// let from_bag: Vec<_> = GraspSource::open(dir.path().join("bag"), None)?.collect::<Result<_, _>>()?;
/// assert_eq!(from_log[0].info, from_bag[0].info);
/// assert_eq!(from_log[0].imprints, from_bag[0].imprints);
/// # Ok(())
/// # }
/// ```
pub enum GraspSource {
    /// A native grasp log.
    Native(Box<GraspFile>),
    /// A ROS 2 bag.
    Bag(Box<BagGrasps>),
}

impl GraspSource {
    /// Opens `path`: a ROS 2 bag read through `map` if given (as an export if not), or a
    /// native log.
    ///
    /// # Errors
    /// [`SimError::Io`] / [`SimError::Format`] naming the file if it cannot be opened, or if
    /// a topic map is given for a native log.
    pub fn open(path: impl AsRef<Path>, map: Option<&TopicMap>) -> Result<Self, SimError> {
        Self::open_with(path.as_ref(), map, true)
    }

    /// As [`GraspSource::open`], but `map` applies to a bag only: a native log opens without
    /// it (a reader of several files, some of them bags, one map for the bags).
    ///
    /// # Errors
    /// As [`GraspSource::open`], except for a native log given a map.
    pub fn open_for_bags(path: impl AsRef<Path>, map: Option<&TopicMap>) -> Result<Self, SimError> {
        Self::open_with(path.as_ref(), map, false)
    }

    fn open_with(path: &Path, map: Option<&TopicMap>, strict: bool) -> Result<Self, SimError> {
        if is_ros2_bag(path)? {
            return Ok(Self::Bag(Box::new(BagGrasps::open(path, map)?)));
        }
        if let Some(map) = map.filter(|_| strict) {
            return Err(SimError::Format {
                path: path.to_path_buf(),
                reason: format!(
                    "is a native grasp log, not a ROS 2 bag: the topic map ({map}) applies to bags only"
                ),
            });
        }
        Ok(Self::Native(Box::new(GraspFile::open(path)?)))
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        match self {
            Self::Native(f) => f.path(),
            Self::Bag(b) => b.path(),
        }
    }

    /// Whether the last error leaves no grasp of the file usable.
    pub fn error_is_fatal(&self) -> bool {
        match self {
            Self::Native(f) => f.error_is_fatal(),
            Self::Bag(b) => b.error_is_fatal(),
        }
    }
}

impl Iterator for GraspSource {
    type Item = Result<GraspRecord, SimError>;

    fn next(&mut self) -> Option<Self::Item> {
        match self {
            Self::Native(f) => f.next(),
            Self::Bag(b) => b.next(),
        }
    }
}
