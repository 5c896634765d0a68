//! The parallel-jaw gripper with two GelSlim-like pads, loaded from URDF (urdf-rs) plus a small
//! sensor config beside it.
//!
//! # Conventions a gripper URDF must follow
//!
//! (Also in `assets/gripper/README.md`; frames as in `ARCHITECTURE.md`.)
//!
//! * The **root link** is the hand (tool) frame: origin midway between the two pad surfaces at the
//!   pads' centre height, `x` = closing axis (left finger at −x), `y` = lateral, `z` up towards the
//!   wrist. Its collisions form the palm, moved kinematically as the arm would move it.
//! * Exactly **two prismatic joints** have the root as parent; their children are the fingers. The
//!   joint `axis` is that finger's **closing direction** (`+x` for the left finger, `−x` for the
//!   right one); `lower` = fully open, `upper` = fully closed; `effort` = the motor's force limit.
//!   The finger whose joint origin is at `x < 0` is the left one.
//! * Each finger carries one **pad link** (fixed joint, possibly through more fixed links) named
//!   in the sensor config. The pad link's frame is the pad frame: origin at the centre of the
//!   undeformed gel surface, `z` along the gel's outward normal (towards the other finger), `x`
//!   along the image columns `u` (so `+y_hand` on the left pad, `−y_hand` on the right one); the
//!   image rows `v` run along `−y` of that frame (`−z_hand`). The loader checks these directions.
//!   The pad link's collisions are the gel (a separate collider, whose contact forces are the pad's
//!   measured normal force); the other finger links' collisions form the finger body.
//! * Every finger link needs a positive `<inertial>` mass (the fingers are dynamic bodies).
//!
//! The sensor config (`*.sensor.json`) gives `left_pad_link`, `right_pad_link`, `resolution_px`
//! (`[rows, cols]`), `active_area_m` (`[along v, along u]`) and optionally `gel_friction` (the
//! gel's friction, combined multiplicatively with the object's: 1.0 keeps the object's value).
//!
//! ```
//! let g = regrasp_sim::gripper::GripperSpec::builtin().unwrap();
//! assert!((g.stroke_m() - 0.110).abs() < 1e-6);
//! assert_eq!(g.sensor.geometry.resolution_px, [96, 128]);
//! ```

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use rapier3d::math::{Pose, Vector};
use rapier3d::parry::shape::SharedShape;
use regrasp_tactile::SensorGeometry;
use serde::Deserialize;

use crate::objects::{geometry_shapes, urdf_pose, v3, MAX_FRICTION, MAX_LENGTH_M, MAX_MASS_KG};
use crate::SimError;

/// The largest pad image size (`resolution_px`, per axis): every imprint the cell renders has
/// it, so a larger one (a mistyped `1e9`) would make the first grasp allocate without bound.
pub const MAX_RESOLUTION_PX: usize = 4096;

/// The largest finger motor force (URDF `effort`) a gripper may give, newtons.
pub const MAX_EFFORT_N: f64 = 1e6;

/// Collision parts, each with its pose.
type Parts = Vec<(Pose, SharedShape)>;

/// The built-in WSG-50-like gripper description (embedded copy of `assets/gripper/`).
const BUILTIN_URDF: &str = include_str!("../../../assets/gripper/wsg50_gelslim.urdf");
const BUILTIN_SENSOR: &str = include_str!("../../../assets/gripper/wsg50_gelslim.sensor.json");

/// The pad sensor description (`*.sensor.json`).
#[derive(Clone, Debug, PartialEq)]
pub struct SensorConfig {
    /// Name of the left pad's link in the URDF.
    pub left_pad_link: String,
    /// Name of the right pad's link in the URDF.
    pub right_pad_link: String,
    /// Resolution and active area, shared by both pads.
    pub geometry: SensorGeometry,
    /// Friction coefficient of the gel, combined multiplicatively with the object's.
    pub gel_friction: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorFile {
    left_pad_link: String,
    right_pad_link: String,
    resolution_px: [usize; 2],
    active_area_m: [f64; 2],
    #[serde(default = "one")]
    gel_friction: f64,
}

fn one() -> f64 {
    1.0
}

/// One finger: its body, pad, joint and motor limit.
#[derive(Clone)]
pub struct FingerSpec {
    /// Pose of the finger link in the hand frame with the joint at its lower (open) limit.
    pub hand_from_finger_open: Pose,
    /// Closing direction in the hand frame (unit, `±x_hand`).
    pub closing_axis_in_hand: Vector,
    /// Joint travel from open to closed, metres.
    pub travel_m: f64,
    /// Motor force limit (URDF `effort`), newtons.
    pub max_force_n: f64,
    /// Finger body collision parts, in the finger link frame.
    pub body_parts: Vec<(Pose, SharedShape)>,
    /// Gel collision parts, in the finger link frame.
    pub pad_parts: Vec<(Pose, SharedShape)>,
    /// The pad frame in the finger link frame.
    pub finger_from_pad: Pose,
    /// Total mass of the finger links, kilograms.
    pub mass_kg: f64,
}

/// A gripper description: palm, two fingers, sensor.
#[derive(Clone)]
pub struct GripperSpec {
    /// Palm collision parts, in the hand frame.
    pub palm_parts: Vec<(Pose, SharedShape)>,
    /// Left (−x) and right (+x) fingers.
    pub fingers: [FingerSpec; 2],
    /// The pads' sensor.
    pub sensor: SensorConfig,
    /// Where it came from.
    pub source: String,
}

impl std::fmt::Debug for GripperSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GripperSpec")
            .field("source", &self.source)
            .field("stroke_m", &self.stroke_m())
            .field("sensor", &self.sensor)
            .finish()
    }
}

impl GripperSpec {
    /// The built-in WSG-50-like gripper with GelSlim-like pads.
    ///
    /// # Errors
    /// Only if the embedded files are broken.
    pub fn builtin() -> Result<Self, SimError> {
        let dir = Path::new("assets/gripper");
        Self::from_strs(
            BUILTIN_URDF,
            &dir.join("wsg50_gelslim.urdf"),
            BUILTIN_SENSOR,
            &dir.join("wsg50_gelslim.sensor.json"),
        )
    }

    /// Loads a gripper from a URDF file and its sensor config.
    ///
    /// # Errors
    /// [`SimError::Io`] for unreadable files; [`SimError::Urdf`]/[`SimError::Format`] naming the
    /// file and the broken convention.
    pub fn from_files(urdf: &Path, sensor: &Path) -> Result<Self, SimError> {
        let read = |p: &Path| {
            std::fs::read_to_string(p).map_err(|source| SimError::Io {
                path: p.to_path_buf(),
                source,
            })
        };
        Self::from_strs(&read(urdf)?, urdf, &read(sensor)?, sensor)
    }

    /// Parses a gripper from text (labels name the files in errors).
    ///
    /// # Errors
    /// As [`GripperSpec::from_files`].
    pub fn from_strs(
        urdf_text: &str,
        urdf_label: &Path,
        sensor_text: &str,
        sensor_label: &Path,
    ) -> Result<Self, SimError> {
        let ferr = |reason: String| SimError::Format {
            path: sensor_label.to_path_buf(),
            reason,
        };
        let s: SensorFile = serde_json::from_str(sensor_text).map_err(|e| ferr(e.to_string()))?;
        if s.resolution_px
            .iter()
            .any(|&r| r == 0 || r > MAX_RESOLUTION_PX)
        {
            return Err(ferr(format!(
                "resolution_px {:?} must be positive and at most {MAX_RESOLUTION_PX} per axis",
                s.resolution_px
            )));
        }
        if s.active_area_m
            .iter()
            .any(|a| !(*a > 0.0 && *a <= MAX_LENGTH_M))
        {
            return Err(ferr(format!(
                "active_area_m {:?} must be positive and at most {MAX_LENGTH_M} m",
                s.active_area_m
            )));
        }
        if !(0.0..=MAX_FRICTION).contains(&s.gel_friction) {
            return Err(ferr(format!(
                "gel_friction {} must be finite, >= 0 and at most {MAX_FRICTION}",
                s.gel_friction
            )));
        }
        let sensor = SensorConfig {
            left_pad_link: s.left_pad_link,
            right_pad_link: s.right_pad_link,
            geometry: SensorGeometry {
                resolution_px: s.resolution_px,
                active_area_m: s.active_area_m,
            },
            gel_friction: s.gel_friction,
        };

        let err = |reason: String| SimError::Urdf {
            path: urdf_label.to_path_buf(),
            reason,
        };
        let robot = urdf_rs::read_from_string(urdf_text).map_err(|e| {
            err(format!(
                "malformed URDF: {}",
                crate::error::one_line(&e.to_string())
            ))
        })?;
        let base = urdf_label.parent().unwrap_or(Path::new(".")).to_path_buf();
        let links: HashMap<&str, &urdf_rs::Link> =
            robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
        let children: Vec<&str> = robot.joints.iter().map(|j| j.child.link.as_str()).collect();
        let roots: Vec<&urdf_rs::Link> = robot
            .links
            .iter()
            .filter(|l| !children.contains(&l.name.as_str()))
            .collect();
        let [root] = roots.as_slice() else {
            return Err(err(format!(
                "{} root links; a gripper needs exactly one (the hand)",
                roots.len()
            )));
        };
        let collisions = |link: &urdf_rs::Link, frame: Pose| -> Result<Vec<_>, SimError> {
            let mut out = Vec::new();
            for c in &link.collision {
                let origin =
                    urdf_pose(&c.origin).map_err(|e| err(format!("link '{}': {e}", link.name)))?;
                let f = frame * origin;
                for (p, s) in geometry_shapes(&c.geometry, &base, urdf_label)? {
                    out.push((f * p, s));
                }
            }
            Ok(out)
        };
        let palm_parts = collisions(root, Pose::IDENTITY)?;
        let prismatic: Vec<&urdf_rs::Joint> = robot
            .joints
            .iter()
            .filter(|j| j.parent.link == root.name && j.joint_type == urdf_rs::JointType::Prismatic)
            .collect();
        if prismatic.len() != 2 {
            return Err(err(format!(
                "the hand link '{}' must have exactly two prismatic finger joints, found {}",
                root.name,
                prismatic.len()
            )));
        }
        let mut fingers = Vec::new();
        for joint in &prismatic {
            let origin = urdf_pose(&joint.origin)
                .map_err(|e| err(format!("joint '{}': {e}", joint.name)))?;
            let axis_j = v3(joint.axis.xyz.0);
            if axis_j.length() <= 0.0 || !axis_j.is_finite() {
                return Err(err(format!("joint '{}': zero axis", joint.name)));
            }
            let axis = origin.rotation * axis_j.normalize();
            let lo = joint.limit.lower;
            let hi = joint.limit.upper;
            if !(lo.abs() <= MAX_LENGTH_M && hi.abs() <= MAX_LENGTH_M && hi > lo) {
                return Err(err(format!(
                    "joint '{}': limits [{lo}, {hi}] must be finite, within {MAX_LENGTH_M} m, with \
                     upper > lower (lower = open)",
                    joint.name
                )));
            }
            let effort = joint.limit.effort;
            if !(effort > 0.0 && effort <= MAX_EFFORT_N) {
                return Err(err(format!(
                    "joint '{}': effort {effort} must be positive and at most {MAX_EFFORT_N} N (the \
                     motor's force limit)",
                    joint.name
                )));
            }
            let hand_from_finger_open = Pose::from_translation(axis * lo as f32) * origin;
            // Collect the finger's subtree through fixed joints.
            let mut stack = vec![(joint.child.link.as_str(), Pose::IDENTITY)];
            let mut body_parts = Vec::new();
            let mut pad: Option<(String, Pose, Parts)> = None;
            let mut mass_kg = 0.0;
            let mut visited: Vec<&str> = Vec::new();
            while let Some((name, frame)) = stack.pop() {
                if visited.contains(&name) {
                    return Err(err(format!(
                        "link '{name}' is reached twice below finger joint '{}': the joints form \
                         a cycle (or the link has two parents)",
                        joint.name
                    )));
                }
                visited.push(name);
                let link = links
                    .get(name)
                    .ok_or_else(|| err(format!("unknown link '{name}'")))?;
                let m = link.inertial.mass.value;
                if !m.is_finite() || m < 0.0 {
                    return Err(err(format!("link '{name}': non-positive mass {m} kg")));
                }
                if m > MAX_MASS_KG {
                    return Err(err(format!(
                        "link '{name}': mass {m} kg above the limit of {MAX_MASS_KG} kg"
                    )));
                }
                mass_kg += m;
                let parts = collisions(link, frame)?;
                if name == sensor.left_pad_link || name == sensor.right_pad_link {
                    pad = Some((name.to_string(), frame, parts));
                } else {
                    body_parts.extend(parts);
                }
                for j in robot.joints.iter().filter(|j| j.parent.link == name) {
                    if j.joint_type != urdf_rs::JointType::Fixed {
                        return Err(err(format!(
                            "joint '{}' below a finger must be fixed",
                            j.name
                        )));
                    }
                    let origin = urdf_pose(&j.origin)
                        .map_err(|e| err(format!("joint '{}': {e}", j.name)))?;
                    stack.push((j.child.link.as_str(), frame * origin));
                }
            }
            let Some((pad_name, finger_from_pad, pad_parts)) = pad else {
                return Err(err(format!(
                    "finger joint '{}': no pad link ('{}' or '{}' of {}) below it",
                    joint.name,
                    sensor.left_pad_link,
                    sensor.right_pad_link,
                    sensor_label.display()
                )));
            };
            if pad_parts.is_empty() {
                return Err(err(format!(
                    "pad link '{pad_name}' has no collision (the gel)"
                )));
            }
            if mass_kg <= 0.0 || !mass_kg.is_finite() {
                return Err(err(format!(
                    "finger '{}': non-positive mass (fingers are dynamic bodies)",
                    joint.child.link
                )));
            }
            fingers.push((
                pad_name,
                FingerSpec {
                    hand_from_finger_open,
                    closing_axis_in_hand: axis,
                    travel_m: hi - lo,
                    max_force_n: effort,
                    body_parts,
                    pad_parts,
                    finger_from_pad,
                    mass_kg,
                },
            ));
        }
        fingers.sort_by(|a, b| {
            a.1.hand_from_finger_open
                .translation
                .x
                .total_cmp(&b.1.hand_from_finger_open.translation.x)
        });
        let (right_name, right) = fingers.pop().expect("two fingers");
        let (left_name, left) = fingers.pop().expect("two fingers");
        if left_name != sensor.left_pad_link || right_name != sensor.right_pad_link {
            return Err(err(format!(
                "the finger at -x carries '{left_name}' and the one at +x '{right_name}', but {} names \
                 '{}' as left and '{}' as right",
                sensor_label.display(),
                sensor.left_pad_link,
                sensor.right_pad_link
            )));
        }
        // Check the frame conventions.
        let check = |f: &FingerSpec, side: &str, sign: f32| -> Result<(), SimError> {
            let hand_from_pad = f.hand_from_finger_open * f.finger_from_pad;
            let z = hand_from_pad.rotation * Vector::Z;
            let x = hand_from_pad.rotation * Vector::X;
            let ok = |v: Vector, w: Vector| v.dot(w) > 0.99;
            if !ok(f.closing_axis_in_hand, Vector::X * sign) {
                return Err(err(format!(
                    "{side} finger: the joint axis must be its closing direction ({}x_hand)",
                    if sign > 0.0 { "+" } else { "-" }
                )));
            }
            if !ok(z, Vector::X * sign) || !ok(x, Vector::Y * sign) {
                return Err(err(format!(
                    "{side} pad frame: z must be the gel normal towards the other finger and x the \
                     image columns ({}y_hand); got z = {z:?}, x = {x:?} in the hand frame",
                    if sign > 0.0 { "+" } else { "-" }
                )));
            }
            Ok(())
        };
        check(&left, "left", 1.0)?;
        check(&right, "right", -1.0)?;
        let spec = Self {
            palm_parts,
            fingers: [left, right],
            sensor,
            source: urdf_label.display().to_string(),
        };
        let mid = spec.pad_surface_x_m(spec.fingers[0].travel_m * 0.0, 0.0);
        if (mid[0] + mid[1]).abs() > 1e-3 {
            return Err(err(format!(
                "the hand frame must be midway between the pads: open pads at x = {:.4} and {:.4} m",
                mid[0], mid[1]
            )));
        }
        Ok(spec)
    }

    /// x_hand of the two pad surfaces for joint positions `q` (metres from the open limit).
    pub fn pad_surface_x_m(&self, q_left_m: f64, q_right_m: f64) -> [f64; 2] {
        let x = |f: &FingerSpec, q: f64| {
            let p = Pose::from_translation(f.closing_axis_in_hand * q as f32)
                * f.hand_from_finger_open
                * f.finger_from_pad;
            p.translation.x as f64
        };
        [
            x(&self.fingers[0], q_left_m),
            x(&self.fingers[1], q_right_m),
        ]
    }

    /// Pad-to-pad opening when fully open, metres.
    pub fn max_opening_m(&self) -> f64 {
        let [l, r] = self.pad_surface_x_m(0.0, 0.0);
        r - l
    }

    /// The stroke: opening change from fully open to fully closed, metres.
    pub fn stroke_m(&self) -> f64 {
        self.fingers[0].travel_m + self.fingers[1].travel_m
    }

    /// The lowest point (z_hand) of the fingers, metres (negative: below the pads' centre).
    pub fn fingertip_z_m(&self) -> f64 {
        let mut z = f64::INFINITY;
        for f in &self.fingers {
            for (p, s) in f.body_parts.iter().chain(&f.pad_parts) {
                let a = s.compute_aabb(&(f.hand_from_finger_open * *p));
                z = z.min(a.mins.z as f64);
            }
        }
        z
    }

    /// The lowest point (z_hand) of the palm, metres.
    pub fn palm_bottom_z_m(&self) -> f64 {
        self.palm_parts
            .iter()
            .map(|(p, s)| s.compute_aabb(p).mins.z as f64)
            .fold(f64::INFINITY, f64::min)
    }

    /// Half the finger width along y_hand and the finger thickness behind the pad along x, metres
    /// (from the fingers' bounding boxes at the open position): `[half_width_y, depth_x]`.
    pub fn finger_footprint_m(&self) -> [f64; 2] {
        let mut half_y: f64 = 0.0;
        let mut depth: f64 = 0.0;
        for f in &self.fingers {
            let pad_x = (f.hand_from_finger_open * f.finger_from_pad).translation.x as f64;
            for (p, s) in f.body_parts.iter().chain(&f.pad_parts) {
                let a = s.compute_aabb(&(f.hand_from_finger_open * *p));
                half_y = half_y.max(a.mins.y.abs() as f64).max(a.maxs.y.abs() as f64);
                depth = depth
                    .max((a.mins.x as f64 - pad_x).abs())
                    .max((a.maxs.x as f64 - pad_x).abs());
            }
        }
        [half_y, depth]
    }
}

/// Path of the built-in gripper URDF in the source tree (for documentation and tools).
pub fn builtin_urdf_path() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/gripper/wsg50_gelslim.urdf"
    ))
}

/// The sensor config of a gripper URDF by the project's convention: `<dir>/<stem>.sensor.json`
/// beside it (the CLI's `--gripper-urdf` and the Python `Cell(gripper_urdf=...)`).
///
/// ```
/// use std::path::Path;
/// let p = regrasp_sim::gripper::sensor_config_for(Path::new("/g/wsg50.urdf"));
/// assert_eq!(p, Path::new("/g/wsg50.sensor.json"));
/// ```
pub fn sensor_config_for(urdf: &std::path::Path) -> std::path::PathBuf {
    let stem = urdf
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    urdf.with_file_name(format!("{stem}.sensor.json"))
}
