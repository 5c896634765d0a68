//! The rosbag2 directory: one MCAP file (`ros2` profile, `cdr` messages, `ros2msg` schemas)
//! and its `metadata.yaml`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::convert::BagTopic;
use crate::log::writer::mcap_error;
use crate::SimError;

/// QoS of `/tf_static` as rosbag2 records it from a tf2 static broadcaster (transient local,
/// reliable, keep last 1), so that `ros2 bag play` latches the pads' frames.
const TF_STATIC_QOS: &str = "- history: 1\n  depth: 1\n  reliability: 1\n  durability: 1\n  \
deadline:\n    sec: 9223372036\n    nsec: 854775807\n  lifespan:\n    sec: 9223372036\n    \
nsec: 854775807\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 9223372036\n    \
nsec: 854775807\n  avoid_ros_namespace_conventions: false";

/// Uncompressed chunk size target.
const CHUNK_SIZE_BYTES: u64 = 8 << 20;

struct TopicState {
    channel: u16,
    count: u64,
}

/// Writes a rosbag2 directory with MCAP storage: `DIR/<DIR name>_0.mcap` and
/// `DIR/metadata.yaml` (rosbag2 metadata version 5, what `ros2 bag info` and `rosbags` read).
///
/// Channels are registered as their topics first appear, each with its type's `ros2msg`
/// schema; messages must come in time order.
///
/// ```
/// use regrasp_sim::log::ros2::{BagTopic, BagWriter};
/// # fn main() -> Result<(), regrasp_sim::SimError> {
/// let dir = tempfile::tempdir().unwrap();
/// let bag = dir.path().join("bag");
/// let mut writer = BagWriter::create(&bag)?;
/// writer.write(BagTopic::GRASP, 5, &[0, 1, 0, 0])?;
/// let summary = writer.finish()?;
/// assert_eq!(summary.message_count, 1);
/// let yaml = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
/// assert!(yaml.contains("storage_identifier: mcap"));
/// # Ok(())
/// # }
/// ```
pub struct BagWriter {
    mcap: mcap::Writer<BufWriter<File>>,
    dir: PathBuf,
    file_name: String,
    topics: BTreeMap<BagTopic, TopicState>,
    order: Vec<BagTopic>,
    schemas: BTreeMap<&'static str, u16>,
    sequence: u32,
    start_ns: Option<u64>,
    end_ns: u64,
    messages: u64,
}

/// What a finished bag holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BagSummary {
    /// The MCAP file.
    pub mcap_path: PathBuf,
    /// Messages written.
    pub message_count: u64,
    /// Messages per topic, in the order the topics appeared.
    pub topics: Vec<(BagTopic, u64)>,
    /// First and last `log_time`, nanoseconds.
    pub time_range_ns: (u64, u64),
}

impl BagWriter {
    /// Creates the directory `dir` (it may exist if empty) and the MCAP file in it.
    ///
    /// # Errors
    /// [`SimError::Io`] naming `dir` if it cannot be created (a file of that name exists, no
    /// permission) or exists and is not empty (a bag is not written over).
    pub fn create(dir: impl AsRef<Path>) -> Result<Self, SimError> {
        let dir = dir.as_ref().to_path_buf();
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| SimError::Io { path, source }
        };
        if dir.is_file() {
            return Err(SimError::Io {
                path: dir.clone(),
                source: std::io::Error::new(
                    std::io::ErrorKind::AlreadyExists,
                    "exists as a file; a bag is a directory",
                ),
            });
        }
        if dir.is_dir() {
            let mut entries = std::fs::read_dir(&dir).map_err(io(&dir))?;
            if entries.next().is_some() {
                return Err(SimError::Io {
                    path: dir.clone(),
                    source: std::io::Error::new(
                        std::io::ErrorKind::AlreadyExists,
                        "exists and is not empty; a bag is not written over",
                    ),
                });
            }
        }
        std::fs::create_dir_all(&dir).map_err(io(&dir))?;
        let stem = dir
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| !s.is_empty() && s != "." && s != "..")
            .unwrap_or_else(|| "bag".to_string());
        let file_name = format!("{stem}_0.mcap");
        let path = dir.join(&file_name);
        let file = File::create(&path).map_err(io(&path))?;
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(1)
            .compression_threads(0)
            .chunk_size(Some(CHUNK_SIZE_BYTES))
            .profile("ros2")
            .library(concat!("regrasp-sim ", env!("CARGO_PKG_VERSION")));
        let mcap = options
            .create(BufWriter::with_capacity(1 << 20, file))
            .map_err(|e| mcap_error(&path, e))?;
        Ok(Self {
            mcap,
            dir,
            file_name,
            topics: BTreeMap::new(),
            order: Vec::new(),
            schemas: BTreeMap::new(),
            sequence: 0,
            start_ns: None,
            end_ns: 0,
            messages: 0,
        })
    }

    fn mcap_path(&self) -> PathBuf {
        self.dir.join(&self.file_name)
    }

    fn channel(&mut self, topic: BagTopic) -> Result<u16, SimError> {
        if let Some(t) = self.topics.get(&topic) {
            return Ok(t.channel);
        }
        let path = self.mcap_path();
        let schema = match self.schemas.get(topic.type_name) {
            Some(id) => *id,
            None => {
                let text = topic.def().schema_text();
                let id = self
                    .mcap
                    .add_schema(topic.type_name, "ros2msg", text.as_bytes())
                    .map_err(|e| mcap_error(&path, e))?;
                self.schemas.insert(topic.type_name, id);
                id
            }
        };
        let metadata =
            BTreeMap::from([("offered_qos_profiles".to_string(), qos(topic).to_string())]);
        let channel = self
            .mcap
            .add_channel(schema, topic.name, "cdr", &metadata)
            .map_err(|e| mcap_error(&path, e))?;
        self.topics.insert(topic, TopicState { channel, count: 0 });
        self.order.push(topic);
        Ok(channel)
    }

    /// Writes one CDR message (with its encapsulation header) on `topic` at `log_time_ns`
    /// (also its `publish_time`).
    ///
    /// # Errors
    /// I/O and MCAP errors naming the file.
    pub fn write(&mut self, topic: BagTopic, log_time_ns: u64, cdr: &[u8]) -> Result<(), SimError> {
        let channel_id = self.channel(topic)?;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.mcap
            .write_to_known_channel(&header, cdr)
            .map_err(|e| mcap_error(&self.dir.join(&self.file_name), e))?;
        self.sequence = self.sequence.wrapping_add(1);
        if let Some(t) = self.topics.get_mut(&topic) {
            t.count += 1;
        }
        self.start_ns = Some(self.start_ns.map_or(log_time_ns, |s| s.min(log_time_ns)));
        self.end_ns = self.end_ns.max(log_time_ns);
        self.messages += 1;
        Ok(())
    }

    /// Writes the MCAP summary and `metadata.yaml`.
    ///
    /// # Errors
    /// I/O and MCAP errors naming the file.
    pub fn finish(mut self) -> Result<BagSummary, SimError> {
        let path = self.mcap_path();
        self.mcap.finish().map_err(|e| mcap_error(&path, e))?;
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| SimError::Io { path, source }
        };
        let start = self.start_ns.unwrap_or(0);
        let summary = BagSummary {
            mcap_path: path.clone(),
            message_count: self.messages,
            topics: self
                .order
                .iter()
                .map(|t| (*t, self.topics.get(t).map_or(0, |s| s.count)))
                .collect(),
            time_range_ns: (start, self.end_ns.max(start)),
        };
        let yaml = metadata_yaml(&summary, &self.file_name);
        let meta = self.dir.join("metadata.yaml");
        let mut file = File::create(&meta).map_err(io(&meta))?;
        file.write_all(yaml.as_bytes()).map_err(io(&meta))?;
        file.sync_all().map_err(io(&meta))?;
        Ok(summary)
    }
}

fn qos(topic: BagTopic) -> &'static str {
    if topic == BagTopic::TF_STATIC {
        TF_STATIC_QOS
    } else {
        ""
    }
}

/// A YAML double-quoted string.
fn quoted(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// `metadata.yaml` of a bag with one MCAP file (rosbag2 format version 5).
pub fn metadata_yaml(summary: &BagSummary, file_name: &str) -> String {
    let (start, end) = summary.time_range_ns;
    let duration = end - start;
    let mut y = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(y, "rosbag2_bagfile_information:");
    let _ = writeln!(y, "  version: 5");
    let _ = writeln!(y, "  storage_identifier: mcap");
    let _ = writeln!(y, "  duration:\n    nanoseconds: {duration}");
    let _ = writeln!(y, "  starting_time:\n    nanoseconds_since_epoch: {start}");
    let _ = writeln!(y, "  message_count: {}", summary.message_count);
    let _ = writeln!(y, "  topics_with_message_count:");
    for (topic, count) in &summary.topics {
        let _ = writeln!(y, "    - topic_metadata:");
        let _ = writeln!(y, "        name: {}", topic.name);
        let _ = writeln!(y, "        type: {}", topic.type_name);
        let _ = writeln!(y, "        serialization_format: cdr");
        let _ = writeln!(y, "        offered_qos_profiles: {}", quoted(qos(*topic)));
        let _ = writeln!(y, "      message_count: {count}");
    }
    let _ = writeln!(y, "  compression_format: \"\"");
    let _ = writeln!(y, "  compression_mode: \"\"");
    let _ = writeln!(y, "  relative_file_paths:\n    - {file_name}");
    let _ = writeln!(y, "  files:\n    - path: {file_name}");
    let _ = writeln!(
        y,
        "      starting_time:\n        nanoseconds_since_epoch: {start}"
    );
    let _ = writeln!(y, "      duration:\n        nanoseconds: {duration}");
    let _ = writeln!(y, "      message_count: {}", summary.message_count);
    y
}
