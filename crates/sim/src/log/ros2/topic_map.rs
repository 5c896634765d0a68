//! The topic map: which topics of a lab's own ROS 2 recording feed a grasp record
//! (`--topic left=/gelslim_left/image_raw ...`).

use std::fmt;

/// The topics of a recording that the readers take, by role.
///
/// Roles (`KEY=TOPIC`):
///
/// | key | message | role |
/// |---|---|---|
/// | `left`, `right` (required) | `sensor_msgs/msg/Image` (`rgb8`, `bgr8`, `mono8`) | the two sensors' frames |
/// | `left_background`, `right_background` | `sensor_msgs/msg/Image` | the no-contact frames; without them the first frame of each sensor topic is its background |
/// | `event` | any | one message per grasp, at the moment the imprints are taken (the latest frame of each sensor at or before it); without it every new pair of frames is a grasp |
/// | `label` | `std_msgs/msg/Bool`, `Float32`/`Float64` in `[0, 1]`, or an integer 0/1 | the outcome of the grasp before it (the first label after a grasp's imprints and before the next grasp's) |
///
/// ```
/// use regrasp_sim::log::ros2::TopicMap;
/// let map = TopicMap::parse(&["left=/gs_l/image".into(), "right=/gs_r/image".into(),
///                             "label=/grasp/success".into()]).unwrap().unwrap();
/// assert_eq!(map.left, "/gs_l/image");
/// assert_eq!(map.label.as_deref(), Some("/grasp/success"));
/// assert!(TopicMap::parse(&[]).unwrap().is_none());
/// assert!(TopicMap::parse(&["left=/a".into()]).unwrap_err().contains("right"));
/// ```
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct TopicMap {
    /// The left sensor's frames.
    pub left: String,
    /// The right sensor's frames.
    pub right: String,
    /// The left sensor's no-contact frames, if recorded on their own topic.
    pub left_background: Option<String>,
    /// The right sensor's no-contact frames, if recorded on their own topic.
    pub right_background: Option<String>,
    /// One message per grasp, marking when the imprints are taken.
    pub event: Option<String>,
    /// The grasps' outcomes.
    pub label: Option<String>,
}

/// The keys [`TopicMap::parse`] knows.
pub const TOPIC_KEYS: [&str; 6] = [
    "left",
    "right",
    "left_background",
    "right_background",
    "event",
    "label",
];

impl TopicMap {
    /// Parses `KEY=TOPIC` entries; no entries give `None` (read the bag as an export).
    ///
    /// # Errors
    /// One line: an entry without `=`, an unknown or repeated key, an empty topic, or a map
    /// without both `left` and `right`.
    pub fn parse(entries: &[String]) -> Result<Option<TopicMap>, String> {
        if entries.is_empty() {
            return Ok(None);
        }
        let mut left = None;
        let mut right = None;
        let mut map = TopicMap::default();
        for entry in entries {
            let (key, topic) = entry
                .split_once('=')
                .ok_or_else(|| format!("topic map entry {entry:?} is not KEY=TOPIC"))?;
            let topic = topic.trim();
            if topic.is_empty() {
                return Err(format!("topic map entry {entry:?} has no topic"));
            }
            let slot = match key.trim() {
                "left" => &mut left,
                "right" => &mut right,
                "left_background" => &mut map.left_background,
                "right_background" => &mut map.right_background,
                "event" => &mut map.event,
                "label" => &mut map.label,
                other => {
                    return Err(format!(
                        "unknown topic map key {other:?} (keys: {})",
                        TOPIC_KEYS.join(", ")
                    ))
                }
            };
            if slot.replace(topic.to_string()).is_some() {
                return Err(format!("topic map key {:?} given twice", key.trim()));
            }
        }
        match (left, right) {
            (Some(l), Some(r)) => {
                map.left = l;
                map.right = r;
                Ok(Some(map))
            }
            _ => Err("a topic map needs both left=TOPIC and right=TOPIC".into()),
        }
    }

    /// The mapped topics, with their keys.
    pub fn entries(&self) -> Vec<(&'static str, &str)> {
        let mut out = vec![("left", self.left.as_str()), ("right", self.right.as_str())];
        let optional = [
            ("left_background", &self.left_background),
            ("right_background", &self.right_background),
            ("event", &self.event),
            ("label", &self.label),
        ];
        out.extend(
            optional
                .into_iter()
                .filter_map(|(k, t)| t.as_deref().map(|t| (k, t))),
        );
        out
    }
}

impl fmt::Display for TopicMap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = self
            .entries()
            .into_iter()
            .map(|(k, t)| format!("{k}={t}"))
            .collect();
        f.write_str(&parts.join(" "))
    }
}
