//! The MCAP writer: one grasp at a time, flushed after each.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

use foxglove::messages::{
    CameraCalibration, FrameTransform, FrameTransforms, Quaternion, RawImage, Timestamp, Vector3,
};
use foxglove::Decode;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::scene::{depth_messages, frames_message, object_transform};
use super::schema::{LoadCellMessage, SchemaKind, Topic};
use crate::record::{GraspInfo, GraspRecord, HandPose};
use crate::SimError;

/// The body of a `/grasp` message: the grasp's [`GraspInfo`] plus the log time at which the
/// grasp's sim time 0 lies (so that readers can turn `log_time` back into sim time).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub(crate) struct GraspMessage {
    /// The grasp's scalars.
    #[serde(flatten)]
    pub info: GraspInfo,
    /// `log_time` of the grasp's sim time 0, nanoseconds.
    pub log_start_ns: u64,
}

/// One message of a grasp as stored in the file, undecoded.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RawMessage {
    /// Which of the log's topics it is on.
    pub topic: Topic,
    /// MCAP sequence number.
    pub sequence: u32,
    /// MCAP log time, nanoseconds.
    pub log_time_ns: u64,
    /// MCAP publish time, nanoseconds.
    pub publish_time_ns: u64,
    /// The encoded message (protobuf or JSON, see [`Topic`]).
    pub data: Vec<u8>,
}

/// All messages of one complete grasp, in file order; the last one is its `/grasp` record.
///
/// [`LogWriter::write_raw`] copies it into another file byte for byte (used by `--resume`);
/// [`RawGrasp::decode`] turns it into a [`GraspRecord`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RawGrasp {
    /// The messages, the `/grasp` record last.
    pub messages: Vec<RawMessage>,
}

/// Writes grasps to an MCAP file, one chunk (or more) per grasp, flushed after each grasp.
///
/// The channels are registered (and flushed) at creation in a fixed order, so a file holds a
/// valid header from the start. See the [module docs](super) for topics and time stamps.
pub struct LogWriter<W: Write + Seek = BufWriter<File>> {
    mcap: mcap::Writer<W>,
    name: PathBuf,
    channels: BTreeMap<Topic, u16>,
    next_start_ns: u64,
    next_sequence: u32,
    grasps: usize,
}

/// `log_time` of the first grasp's sim time 0, nanoseconds.
pub const TIME_BASE_NS: u64 = 0;
/// Gap between one grasp's `/grasp` record and the next grasp's sim time 0, nanoseconds.
pub const GRASP_GAP_NS: u64 = 1_000_000_000;

/// Uncompressed chunk size target (fixed, for byte-identical output).
const CHUNK_SIZE_BYTES: u64 = 8 << 20;
/// zstd level (fixed, for byte-identical output).
const ZSTD_LEVEL: u32 = 3;

pub(crate) fn mcap_error(path: &Path, err: mcap::McapError) -> SimError {
    match err {
        mcap::McapError::Io(source) => SimError::Io {
            path: path.to_path_buf(),
            source,
        },
        other => SimError::Format {
            path: path.to_path_buf(),
            reason: format!("MCAP: {other}"),
        },
    }
}

fn secs_to_ns(t_s: f64, what: &str, grasp_id: &str) -> Result<u64, SimError> {
    if !(0.0..=1.0e6).contains(&t_s) {
        return Err(SimError::InvalidParameter {
            name: format!("grasp record {grasp_id}"),
            reason: format!("{what} = {t_s} s is not a valid sim time (finite, 0..1e6 s)"),
        });
    }
    Ok((t_s * 1.0e9).round() as u64)
}

pub(crate) fn timestamp(ns: u64) -> Timestamp {
    let sec = (ns / 1_000_000_000).min(u64::from(u32::MAX)) as u32;
    Timestamp::new(sec, (ns % 1_000_000_000) as u32)
}

/// Quaternion of a rotation by `yaw_rad` about z.
pub(crate) fn yaw_quaternion(yaw_rad: f64) -> Quaternion {
    let half = 0.5 * yaw_rad;
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: half.sin(),
        w: half.cos(),
    }
}

impl LogWriter<BufWriter<File>> {
    /// Creates (or truncates) the file at `path` and registers the log's channels.
    ///
    /// # Errors
    /// [`SimError::Io`] naming the file if it cannot be created.
    pub fn create(path: impl AsRef<Path>) -> Result<Self, SimError> {
        let path = path.as_ref();
        let file = File::create(path).map_err(|source| SimError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::new(BufWriter::new(file), path)
    }

    /// Writes the summary and closes the file.
    pub fn finish(self) -> Result<(), SimError> {
        let name = self.name.clone();
        let mut buf = self.finish_inner()?;
        buf.flush().map_err(|source| SimError::Io {
            path: name.clone(),
            source,
        })?;
        let file = buf.into_inner().map_err(|e| SimError::Io {
            path: name.clone(),
            source: e.into_error(),
        })?;
        file.sync_all()
            .map_err(|source| SimError::Io { path: name, source })
    }
}

impl<W: Write + Seek> LogWriter<W> {
    /// `log_time` of the first grasp's sim time 0, nanoseconds ([`TIME_BASE_NS`]).
    pub const TIME_BASE_NS: u64 = TIME_BASE_NS;
    /// Gap between one grasp's `/grasp` record and the next grasp's sim time 0, nanoseconds
    /// ([`GRASP_GAP_NS`]).
    pub const GRASP_GAP_NS: u64 = GRASP_GAP_NS;

    /// Starts a log on any seekable writer; `name` is used in error messages.
    pub fn new(writer: W, name: impl Into<PathBuf>) -> Result<Self, SimError> {
        let name = name.into();
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(ZSTD_LEVEL)
            .compression_threads(0)
            .chunk_size(Some(CHUNK_SIZE_BYTES))
            .profile("");
        let mut mcap = options.create(writer).map_err(|e| mcap_error(&name, e))?;
        let mut schema_ids = BTreeMap::new();
        for kind in SchemaKind::ALL {
            let def = kind.def();
            let id = mcap
                .add_schema(&def.name, &def.encoding, &def.data)
                .map_err(|e| mcap_error(&name, e))?;
            schema_ids.insert(kind.name(), (id, def.message_encoding));
        }
        let mut channels = BTreeMap::new();
        for topic in Topic::ALL {
            let kind = topic.schema_kind();
            let (schema_id, encoding) = &schema_ids[kind.name()];
            let id = mcap
                .add_channel(*schema_id, topic.name(), encoding, &BTreeMap::new())
                .map_err(|e| mcap_error(&name, e))?;
            channels.insert(topic, id);
        }
        mcap.flush().map_err(|e| mcap_error(&name, e))?;
        Ok(Self {
            mcap,
            name,
            channels,
            next_start_ns: Self::TIME_BASE_NS,
            next_sequence: 0,
            grasps: 0,
        })
    }

    /// Grasps written so far (including copied ones).
    pub fn grasps_written(&self) -> usize {
        self.grasps
    }

    /// Appends one grasp (all its topics, `/grasp` last), then closes the chunk and flushes.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] if the record is inconsistent (see
    /// [`GraspRecord::validate`]) or has negative/non-finite times; I/O errors naming the file.
    pub fn write_grasp(&mut self, record: &GraspRecord) -> Result<(), SimError> {
        let id = &record.info.grasp_id;
        record
            .validate()
            .map_err(|reason| SimError::InvalidParameter {
                name: format!("grasp record {id}"),
                reason,
            })?;
        let start = self.next_start_ns;
        let at = |t_s: f64, what: &str| -> Result<u64, SimError> {
            Ok(start + secs_to_ns(t_s, what, id)?)
        };
        // (log_time, topic, data); sorted by (time, topic) below, `/grasp` appended last.
        let mut out: Vec<(u64, Topic, Vec<u8>)> = Vec::new();
        let mut image = |topic: Topic, img: &regrasp_tactile::Image, t: u64, frame: &str| {
            let msg = RawImage {
                timestamp: Some(timestamp(t)),
                frame_id: frame.to_string(),
                width: img.width_px() as u32,
                height: img.height_px() as u32,
                encoding: "rgb8".to_string(),
                step: (img.width_px() * 3) as u32,
                data: foxglove::bytes::Bytes::copy_from_slice(img.as_bytes()),
            };
            out.push((t, topic, prost_encode(&msg)));
        };
        let t_bg = at(record.background.captured_t_s, "background.captured_t_s")?;
        image(
            Topic::BackgroundLeft,
            &record.background.left,
            t_bg,
            "pad_left",
        );
        image(
            Topic::BackgroundRight,
            &record.background.right,
            t_bg,
            "pad_right",
        );
        let t_im = at(record.imprints.captured_t_s, "imprints.captured_t_s")?;
        image(Topic::TactileLeft, &record.imprints.left, t_im, "pad_left");
        image(
            Topic::TactileRight,
            &record.imprints.right,
            t_im,
            "pad_right",
        );
        if let Some(re) = &record.regrasp_imprints {
            let t_re = at(re.captured_t_s, "regrasp_imprints.captured_t_s")?;
            image(Topic::RegraspLeft, &re.left, t_re, "pad_left");
            image(Topic::RegraspRight, &re.right, t_re, "pad_right");
        }
        for (topic, stream) in [Topic::LoadCell0, Topic::LoadCell1]
            .into_iter()
            .zip(&record.loadcells)
        {
            for s in stream {
                let t = at(s.t_s, "load-cell sample time")?;
                let msg = LoadCellMessage {
                    t_s: s.t_s,
                    force_n: s.force_n,
                };
                out.push((t, topic, json_encode(&self.name, &msg)?));
            }
        }
        for p in &record.hand_poses {
            let t = at(p.t_s, "hand pose time")?;
            out.push((
                t,
                Topic::Hand,
                prost_encode(&frame_transform(t, &p.world_from_hand)),
            ));
        }
        for p in &record.object_poses {
            let t = at(p.t_s, "object pose time")?;
            out.push((
                t,
                Topic::Object,
                prost_encode(&object_transform(t, p.world_from_object)),
            ));
        }
        let t_frames = at(0.0, "grasp start")?;
        let frames = frames_message(t_frames, record.info.pad_opening(), record.depth.as_ref());
        out.push((t_frames, Topic::Frames, prost_encode(&frames)));
        if let Some(d) = &record.depth {
            let t = at(d.captured_t_s, "depth.captured_t_s")?;
            let (image, calibration) = depth_messages(t, d);
            out.push((t, Topic::Depth, prost_encode(&image)));
            out.push((t, Topic::CameraCalibration, prost_encode(&calibration)));
        }
        out.sort_by_key(|(t, topic, _)| (*t, *topic));
        let end = out
            .iter()
            .map(|(t, _, _)| *t)
            .max()
            .unwrap_or(start)
            .max(at(record.end_time_s(), "end time")?);
        let grasp = GraspMessage {
            info: record.info.clone(),
            log_start_ns: start,
        };
        out.push((end, Topic::Grasp, json_encode(&self.name, &grasp)?));

        for (t, topic, data) in &out {
            self.put(*topic, self.next_sequence, *t, *t, data)?;
            self.next_sequence = self.next_sequence.wrapping_add(1);
        }
        self.end_grasp(end)
    }

    /// Appends a grasp read from another log, byte for byte (same times, sequence numbers and
    /// payloads), then flushes. Copying the complete grasps of a log into a fresh writer gives
    /// exactly the bytes the original run wrote for them.
    pub fn write_raw(&mut self, raw: &RawGrasp) -> Result<(), SimError> {
        let Some(last) = raw.messages.last().filter(|m| m.topic == Topic::Grasp) else {
            return Err(SimError::InvalidParameter {
                name: "raw grasp".into(),
                reason: "does not end with its /grasp record".into(),
            });
        };
        for m in &raw.messages {
            self.put(
                m.topic,
                m.sequence,
                m.log_time_ns,
                m.publish_time_ns,
                &m.data,
            )?;
            self.next_sequence = m.sequence.wrapping_add(1);
        }
        self.end_grasp(last.log_time_ns)
    }

    /// Appends a grasp read from another log as [`Self::write_grasp`] would have written it
    /// here: its times moved so that its sim time 0 falls where this log's next grasp starts,
    /// its sequence numbers continuing this log's, its payloads otherwise unchanged (the image
    /// and pose time stamps follow their messages, the `/grasp` record its new start). Every
    /// grasp of a run being written at the times its predecessors leave it, joining the files of
    /// a run's parts (`--shard`) this way, in the run's order, gives the whole run's file byte for
    /// byte ([`crate::collect::merge_parts`]). `source` names the grasp's file in errors.
    ///
    /// # Errors
    /// [`SimError::Format`] for a grasp that does not end with its `/grasp` record, a payload
    /// that does not decode or a message before the grasp's start; I/O errors naming this file.
    pub fn write_raw_rebased(&mut self, raw: &RawGrasp, source: &Path) -> Result<(), SimError> {
        let fmt = |reason: String| SimError::Format {
            path: source.to_path_buf(),
            reason,
        };
        let mut grasp = raw.grasp_message(source)?;
        let (old_start, start) = (grasp.log_start_ns, self.next_start_ns);
        let id = grasp.info.grasp_id.clone();
        let moved = |t_ns: u64| {
            t_ns.checked_sub(old_start)
                .and_then(|dt| start.checked_add(dt))
                .ok_or_else(|| {
                    fmt(format!(
                        "grasp {id}: a message at {t_ns} ns is before its start"
                    ))
                })
        };
        grasp.log_start_ns = start;
        let mut end = start;
        for m in &raw.messages {
            let t = moved(m.log_time_ns)?;
            let data = match m.topic.schema_kind() {
                SchemaKind::RawImage => {
                    let mut msg = RawImage::decode(m.data.as_slice())
                        .map_err(|e| fmt(format!("grasp {id}: {}: {e}", m.topic.name())))?;
                    msg.timestamp = Some(timestamp(t));
                    prost_encode(&msg)
                }
                SchemaKind::FrameTransform => {
                    let mut msg = FrameTransform::decode(m.data.as_slice())
                        .map_err(|e| fmt(format!("grasp {id}: {}: {e}", m.topic.name())))?;
                    msg.timestamp = Some(timestamp(t));
                    prost_encode(&msg)
                }
                SchemaKind::FrameTransforms => {
                    let mut msg = FrameTransforms::decode(m.data.as_slice())
                        .map_err(|e| fmt(format!("grasp {id}: {}: {e}", m.topic.name())))?;
                    for tf in &mut msg.transforms {
                        tf.timestamp = Some(timestamp(t));
                    }
                    prost_encode(&msg)
                }
                SchemaKind::CameraCalibration => {
                    let mut msg = CameraCalibration::decode(m.data.as_slice())
                        .map_err(|e| fmt(format!("grasp {id}: {}: {e}", m.topic.name())))?;
                    msg.timestamp = Some(timestamp(t));
                    prost_encode(&msg)
                }
                // Load-cell samples carry sim time only.
                SchemaKind::LoadCell => m.data.clone(),
                SchemaKind::Grasp => json_encode(&self.name, &grasp)?,
            };
            self.put(
                m.topic,
                self.next_sequence,
                t,
                moved(m.publish_time_ns)?,
                &data,
            )?;
            self.next_sequence = self.next_sequence.wrapping_add(1);
            end = t;
        }
        self.end_grasp(end)
    }

    fn put(
        &mut self,
        topic: Topic,
        sequence: u32,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> Result<(), SimError> {
        let header = mcap::records::MessageHeader {
            channel_id: self.channels[&topic],
            sequence,
            log_time,
            publish_time,
        };
        self.mcap
            .write_to_known_channel(&header, data)
            .map_err(|e| mcap_error(&self.name, e))
    }

    fn end_grasp(&mut self, end_ns: u64) -> Result<(), SimError> {
        self.mcap.flush().map_err(|e| mcap_error(&self.name, e))?;
        self.next_start_ns = end_ns + Self::GRASP_GAP_NS;
        self.grasps += 1;
        Ok(())
    }

    fn finish_inner(mut self) -> Result<W, SimError> {
        self.mcap.finish().map_err(|e| mcap_error(&self.name, e))?;
        Ok(self.mcap.into_inner())
    }

    /// Returns the underlying writer as a killed run leaves it: every complete grasp, no summary
    /// (for tests of crash recovery).
    pub fn abandon(self) -> W {
        self.mcap.into_inner()
    }

    /// Writes the summary and returns the underlying writer.
    pub fn into_inner(self) -> Result<W, SimError> {
        self.finish_inner()
    }
}

fn frame_transform(t_ns: u64, pose: &HandPose) -> FrameTransform {
    FrameTransform {
        timestamp: Some(timestamp(t_ns)),
        parent_frame_id: "world".to_string(),
        child_frame_id: "hand".to_string(),
        translation: Some(Vector3 {
            x: pose.position_m[0],
            y: pose.position_m[1],
            z: pose.position_m[2],
        }),
        rotation: Some(yaw_quaternion(pose.yaw_rad)),
    }
}

fn prost_encode<T: foxglove::Encode>(msg: &T) -> Vec<u8> {
    let mut buf = Vec::with_capacity(msg.encoded_len().unwrap_or(64));
    // Encoding into a growable Vec cannot run out of space.
    let _ = msg.encode(&mut buf);
    buf
}

fn json_encode<T: Serialize>(name: &Path, msg: &T) -> Result<Vec<u8>, SimError> {
    serde_json::to_vec(msg).map_err(|e| SimError::Format {
        path: name.to_path_buf(),
        reason: format!("cannot encode JSON message: {e}"),
    })
}
