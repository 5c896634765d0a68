//! Topics, schemas and message encodings of the grasp log.

use std::borrow::Cow;

use foxglove::Encode;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::writer::GraspMessage;

/// One load-cell sample as logged on `/loadcell/0` and `/loadcell/1` (JSON).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LoadCellMessage {
    /// Episode sim time, seconds (the message's `log_time` minus the grasp's start).
    pub t_s: f64,
    /// Vertical force on the cell, newtons.
    pub force_n: f64,
}

/// A topic of the grasp log, in the order the channels are registered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Topic {
    /// `/tactile/left/background`.
    BackgroundLeft,
    /// `/tactile/right/background`.
    BackgroundRight,
    /// `/tactile/left`.
    TactileLeft,
    /// `/tactile/right`.
    TactileRight,
    /// `/tactile/left/regrasp`.
    RegraspLeft,
    /// `/tactile/right/regrasp`.
    RegraspRight,
    /// `/loadcell/0`.
    LoadCell0,
    /// `/loadcell/1`.
    LoadCell1,
    /// `/hand`.
    Hand,
    /// `/grasp`.
    Grasp,
    /// `/object`: `world` → `object`, at the hand poses' times.
    Object,
    /// `/frames`: the grasp's fixed frames (`hand` → the pads, `world` → `camera`).
    Frames,
    /// `/camera/depth`: the depth image the grasp was proposed from (`32FC1`, metres).
    Depth,
    /// `/camera/calibration`: the depth camera's intrinsics.
    CameraCalibration,
}

/// The kinds of schema used in the log.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum SchemaKind {
    RawImage,
    FrameTransform,
    LoadCell,
    Grasp,
    FrameTransforms,
    CameraCalibration,
}

impl Topic {
    /// All topics, in registration order.
    ///
    /// The topics added after the first logs come last, so the older channels keep their ids.
    pub const ALL: [Topic; 14] = [
        Topic::BackgroundLeft,
        Topic::BackgroundRight,
        Topic::TactileLeft,
        Topic::TactileRight,
        Topic::RegraspLeft,
        Topic::RegraspRight,
        Topic::LoadCell0,
        Topic::LoadCell1,
        Topic::Hand,
        Topic::Grasp,
        Topic::Object,
        Topic::Frames,
        Topic::Depth,
        Topic::CameraCalibration,
    ];

    /// The MCAP topic name.
    pub fn name(self) -> &'static str {
        match self {
            Topic::BackgroundLeft => "/tactile/left/background",
            Topic::BackgroundRight => "/tactile/right/background",
            Topic::TactileLeft => "/tactile/left",
            Topic::TactileRight => "/tactile/right",
            Topic::RegraspLeft => "/tactile/left/regrasp",
            Topic::RegraspRight => "/tactile/right/regrasp",
            Topic::LoadCell0 => "/loadcell/0",
            Topic::LoadCell1 => "/loadcell/1",
            Topic::Hand => "/hand",
            Topic::Grasp => "/grasp",
            Topic::Object => "/object",
            Topic::Frames => "/frames",
            Topic::Depth => "/camera/depth",
            Topic::CameraCalibration => "/camera/calibration",
        }
    }

    /// The topic with this MCAP name, if it is one of ours.
    pub fn from_name(name: &str) -> Option<Topic> {
        Topic::ALL.into_iter().find(|t| t.name() == name)
    }

    pub(crate) fn schema_kind(self) -> SchemaKind {
        match self {
            Topic::BackgroundLeft
            | Topic::BackgroundRight
            | Topic::TactileLeft
            | Topic::TactileRight
            | Topic::RegraspLeft
            | Topic::RegraspRight
            | Topic::Depth => SchemaKind::RawImage,
            Topic::LoadCell0 | Topic::LoadCell1 => SchemaKind::LoadCell,
            Topic::Hand | Topic::Object => SchemaKind::FrameTransform,
            Topic::Grasp => SchemaKind::Grasp,
            Topic::Frames => SchemaKind::FrameTransforms,
            Topic::CameraCalibration => SchemaKind::CameraCalibration,
        }
    }
}

/// A schema as written to the file.
pub(crate) struct SchemaDef {
    pub name: String,
    pub encoding: String,
    pub data: Cow<'static, [u8]>,
    pub message_encoding: String,
}

fn from_foxglove<T: Encode>() -> SchemaDef {
    let message_encoding = T::get_message_encoding();
    match T::get_schema() {
        Some(s) => SchemaDef {
            name: s.name,
            encoding: s.encoding,
            data: s.data,
            message_encoding,
        },
        // The foxglove message types always carry their descriptor.
        None => SchemaDef {
            name: String::new(),
            encoding: String::new(),
            data: Cow::Borrowed(&[]),
            message_encoding,
        },
    }
}

fn json_schema<T: JsonSchema>(name: &str) -> SchemaDef {
    let schema = schemars::schema_for!(T);
    // Serialising a `serde_json::Value`-backed schema cannot fail.
    let data = serde_json::to_vec(&schema).unwrap_or_default();
    SchemaDef {
        name: name.to_string(),
        encoding: "jsonschema".to_string(),
        data: Cow::Owned(data),
        message_encoding: "json".to_string(),
    }
}

impl SchemaKind {
    /// Registration order of the schemas.
    pub(crate) const ALL: [SchemaKind; 6] = [
        SchemaKind::RawImage,
        SchemaKind::LoadCell,
        SchemaKind::FrameTransform,
        SchemaKind::Grasp,
        SchemaKind::FrameTransforms,
        SchemaKind::CameraCalibration,
    ];

    pub(crate) fn def(self) -> SchemaDef {
        match self {
            SchemaKind::RawImage => from_foxglove::<foxglove::messages::RawImage>(),
            SchemaKind::FrameTransform => from_foxglove::<foxglove::messages::FrameTransform>(),
            SchemaKind::LoadCell => json_schema::<LoadCellMessage>("regrasp.LoadCell"),
            SchemaKind::Grasp => json_schema::<GraspMessage>("regrasp.Grasp"),
            SchemaKind::FrameTransforms => from_foxglove::<foxglove::messages::FrameTransforms>(),
            SchemaKind::CameraCalibration => {
                from_foxglove::<foxglove::messages::CameraCalibration>()
            }
        }
    }

    /// The schema name a reader expects on a channel of this kind.
    pub(crate) fn name(self) -> &'static str {
        match self {
            SchemaKind::RawImage => "foxglove.RawImage",
            SchemaKind::FrameTransform => "foxglove.FrameTransform",
            SchemaKind::LoadCell => "regrasp.LoadCell",
            SchemaKind::Grasp => "regrasp.Grasp",
            SchemaKind::FrameTransforms => "foxglove.FrameTransforms",
            SchemaKind::CameraCalibration => "foxglove.CameraCalibration",
        }
    }

    /// The schema encoding a reader expects.
    pub(crate) fn encoding(self) -> &'static str {
        match self {
            SchemaKind::LoadCell | SchemaKind::Grasp => "jsonschema",
            _ => "protobuf",
        }
    }

    /// The message encoding a reader expects.
    pub(crate) fn message_encoding(self) -> &'static str {
        match self {
            SchemaKind::LoadCell | SchemaKind::Grasp => "json",
            _ => "protobuf",
        }
    }
}
