//! Reading grasps from a ROS 2 bag (rosbag2 directory or one MCAP file of profile `ros2`):
//! the IO adapter over the sans-IO [`super::grouping`].

use std::collections::BTreeSet;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use crate::log::framing::record_length_limit;

use super::grouping::{BagMessage, ExportGrouper, MappedGrouper};
use super::topic_map::TopicMap;
use crate::record::GraspRecord;
use crate::SimError;

/// Whether `path` is a ROS 2 bag: a directory (rosbag2), or an MCAP file whose header names
/// the `ros2` profile. Other files (the native logs among them) are not.
///
/// # Errors
/// [`SimError::Io`] naming the path if it cannot be read.
pub fn is_ros2_bag(path: &Path) -> Result<bool, SimError> {
    let io = |source| SimError::Io {
        path: path.to_path_buf(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.is_dir() {
        return Ok(true);
    }
    let mut file = File::open(path).map_err(io)?;
    Ok(mcap_profile(&mut file).map_err(io)?.as_deref() == Some("ros2"))
}

/// The profile in an MCAP file's header record, or `None` if the file does not start like an
/// MCAP file. Reads at most 64 KiB.
fn mcap_profile(file: &mut impl Read) -> std::io::Result<Option<String>> {
    let mut reader =
        LinearReader::new_with_options(LinearReaderOptions::default().with_skip_end_magic(true));
    let mut budget = 64 * 1024usize;
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(n)) => {
                let n = n.min(budget);
                if n == 0 {
                    return Ok(None);
                }
                let buf = reader.insert(n);
                let read = file.read(buf)?;
                reader.notify_read(read);
                budget -= n;
                if read == 0 {
                    return Ok(None);
                }
            }
            Ok(LinearReadEvent::Record { data, opcode }) => {
                return Ok(match mcap::parse_record(opcode, data) {
                    Ok(mcap::records::Record::Header(h)) => Some(h.profile),
                    _ => None,
                })
            }
            Err(_) => return Ok(None),
        }
    }
    Ok(None)
}

/// The MCAP files of a bag in playback order: the file itself, or a rosbag2 directory's
/// `*.mcap` files ordered by their split index (`name_0.mcap`, `name_1.mcap`, …, `name_10.mcap`).
fn bag_files(path: &Path) -> Result<Vec<PathBuf>, SimError> {
    if !path.is_dir() {
        return Ok(vec![path.to_path_buf()]);
    }
    let io = |source| SimError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut files = Vec::new();
    let mut other_storage = false;
    for entry in std::fs::read_dir(path).map_err(io)? {
        let p = entry.map_err(io)?.path();
        match p.extension().and_then(|e| e.to_str()) {
            Some("mcap") => files.push(p),
            Some("db3") => other_storage = true,
            _ => {}
        }
    }
    if files.is_empty() {
        let reason = if other_storage {
            "a rosbag2 directory of sqlite3 storage (.db3); only MCAP storage is read: \
             convert it with `ros2 bag convert` to storage mcap"
        } else {
            "a directory without .mcap files, not a rosbag2 bag"
        };
        return Err(SimError::Format {
            path: path.to_path_buf(),
            reason: reason.into(),
        });
    }
    let split = |p: &PathBuf| -> (String, u64) {
        let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
        match stem.rsplit_once('_').map(|(a, b)| (a, b.parse::<u64>())) {
            Some((base, Ok(k))) => (base.to_string(), k),
            _ => (stem.to_string(), 0),
        }
    };
    files.sort_by_key(split);
    Ok(files)
}

/// The name a bag gives its grasps' object: the directory's or file's stem.
fn bag_name(path: &Path) -> String {
    path.file_stem()
        .and_then(|s| s.to_str())
        .filter(|s| !s.is_empty())
        .unwrap_or("bag")
        .to_string()
}

enum Grouper {
    Export(Box<ExportGrouper>),
    Mapped(Box<MappedGrouper>),
}

/// The grasps of a ROS 2 bag, in order: a bag written by `regrasp export ros2` (no map), or a
/// lab's recording read through a [`TopicMap`].
///
/// Iterating yields [`GraspRecord`]s and ends after the first error; as for the native
/// [`GraspFile`](crate::log::GraspFile), [`BagGrasps::error_is_fatal`] tells a damaged tail
/// (the grasps before it are good) from a bag that holds no usable grasp.
pub struct BagGrasps {
    path: PathBuf,
    files: Vec<PathBuf>,
    next_file: usize,
    reader: Option<mcap::io::MessageReader<BufReader<File>>>,
    current: PathBuf,
    grouper: Grouper,
    topics: BTreeSet<String>,
    yielded: usize,
    done: bool,
    fatal: bool,
}

impl BagGrasps {
    /// Opens the bag at `path` (a rosbag2 directory or an MCAP file), read as an export
    /// without `map`, through `map` with one.
    ///
    /// # Errors
    /// [`SimError::Io`] / [`SimError::Format`] naming the path if it cannot be read or is a
    /// directory without MCAP files.
    pub fn open(path: impl AsRef<Path>, map: Option<&TopicMap>) -> Result<Self, SimError> {
        let path = path.as_ref().to_path_buf();
        let files = bag_files(&path)?;
        let grouper = match map {
            Some(map) => {
                Grouper::Mapped(Box::new(MappedGrouper::new(map.clone(), bag_name(&path))))
            }
            None => Grouper::Export(Box::default()),
        };
        Ok(Self {
            current: files[0].clone(),
            path,
            files,
            next_file: 0,
            reader: None,
            grouper,
            topics: BTreeSet::new(),
            yielded: 0,
            done: false,
            fatal: false,
        })
    }

    /// The bag's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the last error leaves no grasp of the bag usable (nothing was read before it).
    pub fn error_is_fatal(&self) -> bool {
        self.fatal
    }

    /// Ends the iteration with `reason`, naming the bag (and the MCAP file within a bag
    /// directory, when `path` is one).
    fn fail(&mut self, path: PathBuf, reason: String) -> Option<Result<GraspRecord, SimError>> {
        let reason = match path.strip_prefix(&self.path) {
            Ok(inner) if !inner.as_os_str().is_empty() => {
                format!("{}: {reason}", inner.display())
            }
            _ => reason,
        };
        let path = self.path.clone();
        self.done = true;
        self.fatal = self.yielded == 0;
        let after = match self.yielded {
            0 => String::new(),
            n => format!(" (after {n} complete grasps)"),
        };
        Some(Err(SimError::Format {
            path,
            reason: format!("{reason}{after}"),
        }))
    }

    fn open_next_file(&mut self) -> Result<bool, SimError> {
        let Some(file) = self.files.get(self.next_file).cloned() else {
            return Ok(false);
        };
        self.next_file += 1;
        let io = |source| SimError::Io {
            path: file.clone(),
            source,
        };
        let handle = File::open(&file).map_err(io)?;
        // Bags from other writers chunk and compress as they like: bound records by the
        // reader's absolute limit, not by this file's size.
        let options = LinearReaderOptions::default()
            .with_skip_end_magic(true)
            .with_prevalidate_chunk_crcs(true)
            .with_record_length_limit(record_length_limit(None));
        self.reader = Some(mcap::io::MessageReader::new_with_options(
            BufReader::with_capacity(1 << 20, handle),
            options,
        ));
        self.current = file;
        Ok(true)
    }

    /// At the end of the last file: the mapped grouper's last grasp, or why nothing came.
    fn at_end(&mut self) -> Option<Result<GraspRecord, SimError>> {
        let topics = if self.topics.is_empty() {
            "none".to_string()
        } else {
            self.topics.iter().cloned().collect::<Vec<_>>().join(", ")
        };
        let path = self.path.clone();
        match &mut self.grouper {
            Grouper::Mapped(g) => {
                if let Some(record) = g.finish() {
                    self.yielded += 1;
                    return Some(Ok(record));
                }
                if self.yielded > 0 {
                    self.done = true;
                    return None;
                }
                let missing: Vec<String> = g
                    .map()
                    .entries()
                    .into_iter()
                    .filter(|(_, t)| !self.topics.contains(*t))
                    .map(|(k, t)| format!("{k}={t}"))
                    .collect();
                let reason = if missing.is_empty() {
                    "no grasp: the mapped topics hold no complete pair of frames".to_string()
                } else {
                    format!(
                        "no grasp: the bag has no messages on the mapped topic(s) {} (its topics: {topics})",
                        missing.join(", ")
                    )
                };
                self.fail(path, reason)
            }
            Grouper::Export(g) => {
                if g.grasps == 0 {
                    return self.fail(
                        path,
                        format!(
                            "not a `regrasp export ros2` bag: no /grasp messages (its topics: \
                             {topics}); read a recording with --topic left=TOPIC --topic right=TOPIC"
                        ),
                    );
                }
                let unfinished = g.unfinished();
                if unfinished > 0 {
                    return self.fail(
                        path,
                        format!(
                            "unfinished grasp at the end ({unfinished} messages after the last /grasp)"
                        ),
                    );
                }
                self.done = true;
                None
            }
        }
    }
}

impl Iterator for BagGrasps {
    type Item = Result<GraspRecord, SimError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if self.done {
                return None;
            }
            if self.reader.is_none() {
                match self.open_next_file() {
                    Ok(true) => {}
                    Ok(false) => return self.at_end(),
                    Err(e) => {
                        self.done = true;
                        self.fatal = self.yielded == 0;
                        return Some(Err(e));
                    }
                }
            }
            let Some(reader) = self.reader.as_mut() else {
                continue;
            };
            let message = match reader.next() {
                None => {
                    self.reader = None;
                    continue;
                }
                Some(Ok(m)) => m,
                Some(Err(e)) => {
                    let reason = if self.yielded == 0 && self.topics.is_empty() {
                        format!("not a readable MCAP bag: {e}")
                    } else {
                        format!("damaged or truncated: {e}")
                    };
                    return self.fail(self.current.clone(), reason);
                }
            };
            let channel = &message.channel;
            if !self.topics.contains(&channel.topic) {
                self.topics.insert(channel.topic.clone());
            }
            let m = BagMessage {
                topic: &channel.topic,
                type_name: channel.schema.as_ref().map_or("", |s| s.name.as_str()),
                encoding: &channel.message_encoding,
                log_time_ns: message.log_time,
                data: &message.data,
            };
            let pushed = match &mut self.grouper {
                Grouper::Export(g) => g.push(&m),
                Grouper::Mapped(g) => g.push(&m),
            };
            match pushed {
                Ok(Some(record)) => {
                    self.yielded += 1;
                    return Some(Ok(record));
                }
                Ok(None) => {}
                Err(reason) => return self.fail(self.current.clone(), reason),
            }
        }
    }
}
