//! Reading grasp logs: a sans-IO core ([`GraspLogReader`]) and a file adapter ([`GraspFile`]).

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

use foxglove::messages::{CameraCalibration, FrameTransform, FrameTransforms, RawImage};
use foxglove::Decode;
use mcap::sans_io::{LinearReaderOptions, MessageReadEvent, MessageReader};
use regrasp_tactile::Image;

use super::framing::{record_length_limit, FramingGuard};
use super::scene::{
    camera_position, decode_depth, depth_capture, focal_of, pose_of, NATIVE_DEPTH_TOPICS,
};
use super::schema::{LoadCellMessage, SchemaKind, Topic};
use super::writer::{GraspMessage, RawGrasp, RawMessage};
use crate::record::{
    ForceSample, GraspInfo, GraspRecord, HandPose, HandPoseSample, ImprintPair, ObjectPoseSample,
};
use crate::SimError;

/// The most bytes a [`GraspLogEvent::ReadRequest`] asks for at once (1 MiB).
pub const MAX_READ_BYTES: usize = 1 << 20;

/// What [`GraspLogReader::next_event`] asks for or gives.
#[derive(Debug)]
pub enum GraspLogEvent {
    /// More bytes are needed: fill [`GraspLogReader::insert`]`(n)` and call
    /// [`GraspLogReader::notify_read`] (0 at end of file). The value is a size hint.
    ReadRequest(usize),
    /// The next complete grasp, in file order.
    Grasp(RawGrasp),
}

/// Sans-IO reader of a grasp log: feed it the file's bytes, get its complete grasps.
///
/// Errors name `source` (the file, for messages). After the first error it yields nothing more.
/// A file that ends cleanly after its last complete grasp (a finished log, or one killed right
/// after a flush) ends without error; messages of an unfinished grasp at the end are reported
/// as an error after the last complete grasp.
///
/// No length in the file is trusted before it is checked: a [`FramingGuard`] walks the records
/// ahead of the MCAP parser and cuts the input at the first record whose length is impossible
/// (past the end of the file, a chunk decompressing out of proportion), so that a corrupt file
/// (two writers interleaved, a flipped bit) ends in one error naming the byte offset and the
/// last complete grasp, and every grasp before it is yielded as usual. Memory stays bounded
/// by the largest sound record (at most [`MAX_RECORD_BYTES`](super::MAX_RECORD_BYTES)).
///
/// ```
/// use regrasp_sim::log::{GraspLogEvent, GraspLogReader, LogWriter, synthetic_record};
/// # fn main() -> Result<(), regrasp_sim::SimError> {
/// let mut writer = LogWriter::new(std::io::Cursor::new(Vec::new()), "mem.mcap")?;
/// writer.write_grasp(&synthetic_record("box", 0, 1))?;
/// let bytes = writer.into_inner()?.into_inner();
///
/// let mut reader = GraspLogReader::new("mem.mcap");
/// let mut rest: &[u8] = &bytes;
/// let mut grasps = Vec::new();
/// while let Some(event) = reader.next_event() {
///     match event? {
///         GraspLogEvent::ReadRequest(n) => {
///             let n = n.min(rest.len());
///             reader.insert(n).copy_from_slice(&rest[..n]);
///             reader.notify_read(n);
///             rest = &rest[n..];
///         }
///         GraspLogEvent::Grasp(raw) => grasps.push(raw.decode("mem.mcap")?),
///     }
/// }
/// assert_eq!(grasps[0].info.grasp_id, "box/0");
/// # Ok(())
/// # }
/// ```
pub struct GraspLogReader {
    inner: MessageReader,
    guard: FramingGuard,
    /// The caller's bytes, checked by `guard` before the parser sees them.
    staging: Vec<u8>,
    /// The parser was told the file ends (at its real end or before damage).
    cut: bool,
    /// The last complete grasp's `/grasp` message, to name it in errors.
    last_grasp: Option<Vec<u8>>,
    source: PathBuf,
    pending: Vec<RawMessage>,
    bytes_read: u64,
    grasps: usize,
    foreign_messages: usize,
    checked_channels: HashMap<u16, Option<Topic>>,
    done: bool,
    fatal: bool,
}

impl GraspLogReader {
    /// A reader for the log named `source` (used in error messages only), of unknown size:
    /// record lengths are bounded by [`MAX_RECORD_BYTES`](super::MAX_RECORD_BYTES).
    pub fn new(source: impl Into<PathBuf>) -> Self {
        Self::with_file_size(source, None)
    }

    /// A reader for the log named `source` whose size is `file_size` bytes (if known): no
    /// record may then claim more bytes than the file has after it.
    pub fn with_file_size(source: impl Into<PathBuf>, file_size: Option<u64>) -> Self {
        // The summary repeats what the data section holds: stop at the data end record.
        // Chunk CRCs are checked before a chunk's messages are yielded, so a damaged chunk never
        // yields a half-trustworthy grasp.
        let options = LinearReaderOptions::default()
            .with_skip_end_magic(true)
            .with_prevalidate_chunk_crcs(true)
            .with_record_length_limit(record_length_limit(file_size));
        Self {
            inner: MessageReader::new_with_options(options),
            guard: FramingGuard::new(file_size),
            staging: Vec::new(),
            cut: false,
            last_grasp: None,
            source: source.into(),
            pending: Vec::new(),
            bytes_read: 0,
            grasps: 0,
            foreign_messages: 0,
            checked_channels: HashMap::new(),
            done: false,
            fatal: false,
        }
    }

    /// A buffer of `n` bytes to fill with the file's next bytes (the read requests ask for at
    /// most [`MAX_READ_BYTES`]).
    pub fn insert(&mut self, n: usize) -> &mut [u8] {
        self.staging.resize(n, 0);
        &mut self.staging
    }

    /// Reports how many bytes were written into the [`insert`](Self::insert) buffer; 0 means
    /// end of file.
    ///
    /// # Panics
    /// If `n` is larger than the last [`insert`](Self::insert) buffer.
    pub fn notify_read(&mut self, n: usize) {
        assert!(
            n <= self.staging.len(),
            "notify_read({n}) after insert of {}",
            self.staging.len()
        );
        self.bytes_read += n as u64;
        if self.cut {
            return;
        }
        let sound = if n == 0 {
            0
        } else {
            self.guard.feed(&self.staging[..n])
        };
        if sound > 0 {
            self.inner
                .insert(sound)
                .copy_from_slice(&self.staging[..sound]);
            self.inner.notify_read(sound);
        }
        if sound < n || n == 0 {
            // End of file, or damage: the parser sees the file end before the damaged record.
            self.cut = true;
            let _ = self.inner.insert(0);
            self.inner.notify_read(0);
        }
    }

    /// Complete grasps yielded so far.
    pub fn grasps_read(&self) -> usize {
        self.grasps
    }

    /// Whether the last error makes the whole file unusable (not an MCAP, empty, wrong schema,
    /// not a grasp log) rather than a damaged tail after complete grasps.
    pub fn error_is_fatal(&self) -> bool {
        self.fatal
    }

    fn fail(&mut self, fatal: bool, reason: String) -> Option<Result<GraspLogEvent, SimError>> {
        self.done = true;
        self.fatal = fatal;
        Some(Err(SimError::Format {
            path: self.source.clone(),
            reason: one_line(&reason),
        }))
    }

    /// The next event; `None` at the end (or after an error).
    pub fn next_event(&mut self) -> Option<Result<GraspLogEvent, SimError>> {
        loop {
            if self.done {
                return None;
            }
            let event = match self.inner.next_event() {
                None => return self.at_end(),
                Some(Ok(event)) => event,
                Some(Err(err)) => return self.mcap_failure(err),
            };
            let message = match event {
                MessageReadEvent::ReadRequest(_) if self.cut => {
                    // Defensive: the parser was told the input ends; tell it again.
                    let _ = self.inner.insert(0);
                    self.inner.notify_read(0);
                    continue;
                }
                MessageReadEvent::ReadRequest(n) => {
                    return Some(Ok(GraspLogEvent::ReadRequest(n.min(MAX_READ_BYTES))))
                }
                MessageReadEvent::Message(m) => m,
            };
            let topic = match self.check_channel(&message.channel) {
                Ok(topic) => topic,
                Err(reason) => return self.fail(true, reason),
            };
            let Some(topic) = topic else {
                self.foreign_messages += 1;
                continue;
            };
            self.pending.push(RawMessage {
                topic,
                sequence: message.sequence,
                log_time_ns: message.log_time,
                publish_time_ns: message.publish_time,
                data: message.data.into_owned(),
            });
            if topic == Topic::Grasp {
                self.grasps += 1;
                let messages = std::mem::take(&mut self.pending);
                self.last_grasp = messages.last().map(|m| m.data.clone());
                return Some(Ok(GraspLogEvent::Grasp(RawGrasp { messages })));
            }
        }
    }

    fn at_end(&mut self) -> Option<Result<GraspLogEvent, SimError>> {
        if self.bytes_read == 0 {
            return self.fail(true, "empty file (0 bytes), not an MCAP grasp log".into());
        }
        if self.grasps == 0 && self.foreign_messages > 0 {
            return self.fail(
                true,
                format!(
                    "not a grasp log: {} messages but no /grasp record",
                    self.foreign_messages
                ),
            );
        }
        if let Some(reason) = self.damage_reason() {
            return self.fail(false, reason);
        }
        if !self.pending.is_empty() {
            let n = self.pending.len();
            return self.fail(
                false,
                format!("unfinished grasp at the end ({n} messages after the last complete grasp)"),
            );
        }
        self.done = true;
        None
    }

    fn mcap_failure(&mut self, err: mcap::McapError) -> Option<Result<GraspLogEvent, SimError>> {
        let at_start = self.grasps == 0 && self.pending.is_empty();
        match err {
            mcap::McapError::BadMagic if at_start => {
                self.fail(true, "not an MCAP file (bad magic bytes)".into())
            }
            mcap::McapError::UnexpectedEof if self.bytes_read < 8 => self.fail(
                true,
                format!("not an MCAP file ({} bytes)", self.bytes_read),
            ),
            mcap::McapError::UnexpectedEof if self.guard.damage().is_some() => {
                let reason = self.damage_reason().unwrap_or_default();
                self.fail(false, reason)
            }
            other => {
                let after = self.after_grasps();
                self.fail(
                    false,
                    format!("damaged or truncated {after}: MCAP: {other}"),
                )
            }
        }
    }

    /// "after N complete grasps (the last: id)".
    fn after_grasps(&self) -> String {
        let done = self.grasps;
        let last = self
            .last_grasp
            .as_deref()
            .and_then(|data| serde_json::from_slice::<GraspMessage>(data).ok())
            .map(|m| format!(" (the last: {})", m.info.grasp_id))
            .unwrap_or_default();
        format!("after {done} complete grasps{last}")
    }

    /// The error line for damage found by the guard, if any.
    fn damage_reason(&self) -> Option<String> {
        let damage = self.guard.damage()?;
        let after = self.after_grasps();
        let dropped = match self.pending.len() {
            0 => String::new(),
            n => format!("; {n} messages of an unfinished grasp before it dropped"),
        };
        Some(format!("damaged or truncated {after}: {damage}{dropped}"))
    }

    /// Checks a channel the first time it is seen: one of ours with the right schema, or a
    /// foreign topic (ignored).
    fn check_channel(&mut self, channel: &mcap::Channel<'_>) -> Result<Option<Topic>, String> {
        if let Some(t) = self.checked_channels.get(&channel.id) {
            return Ok(*t);
        }
        let topic = Topic::from_name(&channel.topic);
        if let Some(topic) = topic {
            let kind = topic.schema_kind();
            let (name, encoding) = channel
                .schema
                .as_ref()
                .map(|s| (s.name.as_str(), s.encoding.as_str()))
                .unwrap_or(("<none>", ""));
            if name != kind.name()
                || encoding != kind.encoding()
                || channel.message_encoding != kind.message_encoding()
            {
                return Err(format!(
                    "wrong schema on {}: expected {} ({}, messages {}), found {} ({}, messages {})",
                    channel.topic,
                    kind.name(),
                    kind.encoding(),
                    kind.message_encoding(),
                    name,
                    encoding,
                    channel.message_encoding
                ));
            }
        }
        self.checked_channels.insert(channel.id, topic);
        Ok(topic)
    }
}

impl RawGrasp {
    /// The grasp's `/grasp` record (ids, labels, times).
    ///
    /// `source` names the file in errors.
    pub fn info(&self, source: impl AsRef<Path>) -> Result<GraspInfo, SimError> {
        Ok(self.grasp_message(source.as_ref())?.info)
    }

    /// `log_time` of the last message (the `/grasp` record), nanoseconds.
    pub fn end_time_ns(&self) -> u64 {
        self.messages.last().map_or(0, |m| m.log_time_ns)
    }

    /// The grasp's closing `/grasp` record, decoded (`source` names the file in errors).
    pub(crate) fn grasp_message(&self, source: &Path) -> Result<GraspMessage, SimError> {
        let fmt = |reason: String| SimError::Format {
            path: source.to_path_buf(),
            reason,
        };
        let last = self
            .messages
            .last()
            .filter(|m| m.topic == Topic::Grasp)
            .ok_or_else(|| fmt("grasp without its /grasp record".into()))?;
        serde_json::from_slice(&last.data)
            .map_err(|e| fmt(one_line(&format!("malformed /grasp record: {e}"))))
    }

    /// Decodes every message into a [`GraspRecord`].
    ///
    /// # Errors
    /// [`SimError::Format`] naming `source` and the grasp if a message is malformed, an image
    /// is not `rgb8` or a required topic is missing.
    pub fn decode(&self, source: impl AsRef<Path>) -> Result<GraspRecord, SimError> {
        let source = source.as_ref();
        let GraspMessage { info, log_start_ns } = self.grasp_message(source)?;
        let grasp_id = info.grasp_id.clone();
        let fmt = |reason: String| SimError::Format {
            path: source.to_path_buf(),
            reason: one_line(&format!("grasp {grasp_id}: {reason}")),
        };
        let sim_time = |t_ns: u64| (t_ns.saturating_sub(log_start_ns)) as f64 * 1.0e-9;
        let mut images: HashMap<Topic, (Image, f64)> = HashMap::new();
        let mut loadcells: [Vec<ForceSample>; 2] = [Vec::new(), Vec::new()];
        let mut hand_poses = Vec::new();
        let mut object_poses = Vec::new();
        let mut depth_image = None;
        let mut calibration = None;
        let mut camera_position_m = None;
        for m in &self.messages {
            let what = |e: String| fmt(format!("{}: {e}", m.topic.name()));
            match m.topic.schema_kind() {
                SchemaKind::RawImage if m.topic == Topic::Depth => {
                    let img =
                        RawImage::decode(m.data.as_slice()).map_err(|e| what(e.to_string()))?;
                    depth_image =
                        Some((decode_depth(&img).map_err(what)?, sim_time(m.log_time_ns)));
                }
                SchemaKind::RawImage => {
                    let img = decode_image(&m.data).map_err(what)?;
                    images.insert(m.topic, (img, sim_time(m.log_time_ns)));
                }
                SchemaKind::LoadCell => {
                    let s: LoadCellMessage =
                        serde_json::from_slice(&m.data).map_err(|e| what(e.to_string()))?;
                    let cell = usize::from(m.topic == Topic::LoadCell1);
                    loadcells[cell].push(ForceSample {
                        t_s: s.t_s,
                        force_n: s.force_n,
                    });
                }
                SchemaKind::FrameTransform => {
                    let tf = FrameTransform::decode(m.data.as_slice())
                        .map_err(|e| what(e.to_string()))?;
                    let t_s = sim_time(m.log_time_ns);
                    if m.topic == Topic::Object {
                        object_poses.push(ObjectPoseSample {
                            t_s,
                            world_from_object: pose_of(&tf),
                        });
                        continue;
                    }
                    let p = tf.translation.unwrap_or_default();
                    let q = tf.rotation.unwrap_or_default();
                    hand_poses.push(HandPoseSample {
                        t_s,
                        world_from_hand: HandPose {
                            position_m: [p.x, p.y, p.z],
                            yaw_rad: 2.0 * q.z.atan2(q.w),
                        },
                    });
                }
                SchemaKind::FrameTransforms => {
                    let frames = FrameTransforms::decode(m.data.as_slice())
                        .map_err(|e| what(e.to_string()))?;
                    camera_position_m = camera_position(&frames);
                }
                SchemaKind::CameraCalibration => {
                    let c = CameraCalibration::decode(m.data.as_slice())
                        .map_err(|e| what(e.to_string()))?;
                    calibration = Some(([c.width, c.height], focal_of(&c).map_err(what)?));
                }
                SchemaKind::Grasp => {}
            }
        }
        let depth = depth_capture(
            depth_image,
            calibration,
            camera_position_m,
            &NATIVE_DEPTH_TOPICS,
        )
        .map_err(fmt)?;
        let (imprints, background, regrasp_imprints) = imprint_pairs(&mut images).map_err(fmt)?;
        let record = GraspRecord {
            info,
            imprints,
            background,
            regrasp_imprints,
            loadcells,
            hand_poses,
            object_poses,
            depth,
        };
        record.validate().map_err(fmt)?;
        Ok(record)
    }
}

/// The imprint pairs of a grasp's images (by topic, with their capture times): the imprints
/// and backgrounds (required) and the regrasp's (optional), each pair both or neither.
///
/// # Errors
/// One image of a pair without the other, or a required pair missing.
pub(crate) fn imprint_pairs(
    images: &mut HashMap<Topic, (Image, f64)>,
) -> Result<(ImprintPair, ImprintPair, Option<ImprintPair>), String> {
    let mut pair = |l: Topic, r: Topic| match (images.remove(&l), images.remove(&r)) {
        (Some((left, t)), Some((right, _))) => Ok(Some(ImprintPair {
            left,
            right,
            captured_t_s: t,
        })),
        (None, None) => Ok(None),
        _ => Err(format!(
            "only one of {} and {} is present",
            l.name(),
            r.name()
        )),
    };
    let missing = |what: &str| format!("{what} images missing");
    let imprints = pair(Topic::TactileLeft, Topic::TactileRight)?
        .ok_or_else(|| missing("/tactile/{left,right}"))?;
    let background = pair(Topic::BackgroundLeft, Topic::BackgroundRight)?
        .ok_or_else(|| missing("/tactile/{left,right}/background"))?;
    let regrasp = pair(Topic::RegraspLeft, Topic::RegraspRight)?;
    Ok((imprints, background, regrasp))
}

/// `text` with control characters escaped (a message from a damaged file may quote its bytes).
fn one_line(text: &str) -> String {
    text.chars()
        .flat_map(|c| {
            let escaped: Vec<char> = if c.is_control() {
                c.escape_default().collect()
            } else {
                vec![c]
            };
            escaped
        })
        .collect()
}

fn decode_image(data: &[u8]) -> Result<Image, String> {
    let msg = RawImage::decode(data).map_err(|e| e.to_string())?;
    if msg.encoding != "rgb8" {
        return Err(format!("encoding {:?}, expected rgb8", msg.encoding));
    }
    let (w, h, step) = (msg.width as usize, msg.height as usize, msg.step as usize);
    if step < 3 * w || msg.data.len() < step * h {
        return Err(format!(
            "{w}x{h} rgb8 image with step {step} needs {} bytes, has {}",
            step * h,
            msg.data.len()
        ));
    }
    let mut hwc = Vec::with_capacity(3 * w * h);
    for row in msg.data.chunks(step.max(1)).take(h) {
        hwc.extend_from_slice(&row[..3 * w]);
    }
    Image::from_vec(h, w, 3, hwc).map_err(|e| e.to_string())
}

/// The complete grasps of a log, and what went wrong after them, if anything.
#[derive(Debug)]
pub struct LogContents<T> {
    /// Every complete grasp, in file order.
    pub grasps: Vec<T>,
    /// Why reading stopped early (a truncated or damaged tail), if it did: the grasps above
    /// were recovered before it.
    pub tail: Option<SimError>,
}

/// File adapter over [`GraspLogReader`]: iterates the complete grasps of an MCAP file.
///
/// Iterating yields decoded [`GraspRecord`]s; [`GraspFile::next_raw`] yields the raw messages.
/// After the first error the iteration ends; check [`GraspFile::error_is_fatal`] to tell a
/// damaged tail (the grasps before it are good) from a file that is not a grasp log at all.
pub struct GraspFile {
    file: BufReader<File>,
    path: PathBuf,
    core: GraspLogReader,
}

impl GraspFile {
    /// Opens `path`.
    ///
    /// # Errors
    /// [`SimError::Io`] naming the file if it cannot be opened.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, SimError> {
        let path = path.as_ref().to_path_buf();
        let io = |source| SimError::Io {
            path: path.clone(),
            source,
        };
        let file = File::open(&path).map_err(io)?;
        let size = file.metadata().map_err(io)?.len();
        Ok(Self {
            file: BufReader::with_capacity(1 << 20, file),
            core: GraspLogReader::with_file_size(&path, Some(size)),
            path,
        })
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// See [`GraspLogReader::error_is_fatal`].
    pub fn error_is_fatal(&self) -> bool {
        self.core.error_is_fatal()
    }

    /// The next complete grasp, undecoded.
    pub fn next_raw(&mut self) -> Option<Result<RawGrasp, SimError>> {
        loop {
            match self.core.next_event()? {
                Ok(GraspLogEvent::ReadRequest(n)) => {
                    let buf = self.core.insert(n);
                    match self.file.read(buf) {
                        Ok(read) => self.core.notify_read(read),
                        Err(source) => {
                            self.core.done = true;
                            self.core.fatal = true;
                            return Some(Err(SimError::Io {
                                path: self.path.clone(),
                                source,
                            }));
                        }
                    }
                }
                Ok(GraspLogEvent::Grasp(raw)) => return Some(Ok(raw)),
                Err(e) => return Some(Err(e)),
            }
        }
    }
}

impl Iterator for GraspFile {
    type Item = Result<GraspRecord, SimError>;

    fn next(&mut self) -> Option<Self::Item> {
        let raw = match self.next_raw()? {
            Ok(raw) => raw,
            Err(e) => return Some(Err(e)),
        };
        let decoded = raw.decode(&self.path);
        if decoded.is_err() {
            // A malformed message inside a complete grasp: treat like a damaged tail.
            self.core.done = true;
            self.core.fatal = false;
        }
        Some(decoded)
    }
}

fn collect_all<T>(
    mut file: GraspFile,
    mut next: impl FnMut(&mut GraspFile) -> Option<Result<T, SimError>>,
) -> Result<LogContents<T>, SimError> {
    let mut grasps = Vec::new();
    let mut tail = None;
    while let Some(item) = next(&mut file) {
        match item {
            Ok(g) => grasps.push(g),
            Err(e) if file.error_is_fatal() => return Err(e),
            Err(e) => {
                tail = Some(e);
                break;
            }
        }
    }
    Ok(LogContents { grasps, tail })
}

/// Reads every complete grasp of the log at `path`.
///
/// # Errors
/// [`SimError::Io`] / [`SimError::Format`] naming the file if it cannot be read, is empty, is
/// not an MCAP file, has a wrong schema on one of the log's topics, or holds no complete grasp.
/// A truncated or damaged tail after at least one complete grasp is not an error: it is
/// returned in [`LogContents::tail`].
pub fn read_log(path: impl AsRef<Path>) -> Result<LogContents<GraspRecord>, SimError> {
    let path = path.as_ref();
    let contents = collect_all(GraspFile::open(path)?, |f| f.next())?;
    if contents.grasps.is_empty() {
        let reason = match &contents.tail {
            Some(e) => format!("no complete grasp ({e})"),
            None => "no complete grasp in the file".to_string(),
        };
        return Err(SimError::Format {
            path: path.to_path_buf(),
            reason,
        });
    }
    Ok(contents)
}

/// Reads the complete grasps of the log at `path` without decoding them (for `--resume`).
///
/// Unlike [`read_log`], a log with no complete grasp (a run killed during its first grasp) is
/// not an error.
pub fn read_raw_log(path: impl AsRef<Path>) -> Result<LogContents<RawGrasp>, SimError> {
    collect_all(GraspFile::open(path)?, |f| f.next_raw())
}
