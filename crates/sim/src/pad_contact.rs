//! Soft-finger pad contact: the friction a gel pad can carry, from the gel's pressure field.
//!
//! rapier's friction puts its (at most four) solver points at the corners of the rigid overlap,
//! so a pad resists about twice the twist a soft pad can (`shared/notes/soft-contact-facts.md`):
//! for uniform pressure over a rectangle the mean lever `|r − c|` is about half the corner
//! lever. This module replaces the pad–object friction by a soft-finger model:
//!
//! 1. **Pressure field** ([`PressurePatch::solve`]): for each pad in contact, the gap from the
//!    undeformed gel face to the object is ray cast on a grid over the *whole* gel face
//!    ([`PadFace`]), and the same elastic-layer solve that renders the imprint
//!    ([`GelModel::indentation`], Winkler layer `p(d) = (E/h)·d·(1 + s·d/h)`, rigid offset found
//!    so that `Σ p·A` equals the pad's normal force) gives the pressure of every cell. The imprint
//!    therefore shows the patch that carries the object.
//! 2. **Limits** from that field: sliding `μ·N` and torsion `μ·Σ pᵢ·Aᵢ·|rᵢ − c|` about the
//!    pressure centroid `c` ([`PressurePatch::torsion_limit_n_m`]), coupled by an ellipsoidal limit
//!    surface `(f/μN)² + (τ/τ_max)² ≤ 1` (Howe & Cutkosky 1996), [`limit_surface_scales`].
//! 3. **Application** (`soft_pads`, the cell's side): rapier's own friction on the pad–object
//!    manifolds is set to zero in the contact-modification hook, and the friction is a joint
//!    between the hand and the object at the pressure centroid (the fingers only slide along the
//!    closing axis, so the hand takes the friction's reaction as their prismatic joints would)
//!    whose three velocity motors (the two in-plane translations and the twist about the pad
//!    normal) hold the relative velocity at zero with their force limited to the soft-finger
//!    limits: Coulomb's stick–slip, solved inside rapier's constraint solver with the contacts.
//!    When both pads touch, one joint at the midpoint of the two centroids carries both pads'
//!    summed limits (two in parallel would share the load in the solver's order, not equally as
//!    two like gels do). The joint's frames are re-anchored every step, so it never pulls back
//!    (no tangential stiffness: the gel's shear compliance is not modelled). Unlike rapier's
//!    twist term this does not depend on how many manifold points the contact has: a sphere's
//!    single point gets its torsional friction too.
//!
//! A pad touching several shapes of a compound object gets one field over its whole face: the
//! torsion limit about the centroid sums every patch's cells, which is the capacity of the rigid
//! object against rotation about that point.
//!
//! # Example: torsion of a uniform patch
//! ```
//! use regrasp_sim::pad_contact::{PadFace, PressurePatch};
//! // A 30 × 36 mm face at 1 mm cells, uniform pressure over all of it.
//! let face = PadFace::centred([0.030, 0.036], 0.001).unwrap();
//! let pressure = vec![1.0; face.cells()];
//! let patch = PressurePatch::from_pressure(&face, &pressure, 30.0).unwrap();
//! // Mean lever of a uniform 30 × 36 mm rectangle about its centre: 12.66 mm.
//! assert!((patch.torsion_lever_m() - 0.01266).abs() < 1e-4);
//! assert!((patch.torsion_limit_n_m(0.7) - 0.7 * 30.0 * patch.torsion_lever_m()).abs() < 1e-12);
//! ```

use regrasp_tactile::render::{ContactState, GapField, GelModel};
use regrasp_tactile::SensorGeometry;

use crate::SimError;

/// Which friction the pads apply to the object.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum PadContactModel {
    /// The soft-finger model of this module (the default cell since 2026-12-18).
    #[default]
    Soft,
    /// rapier's rigid-overlap friction (the cell until 2026-12-18, for comparison).
    Rigid,
}

impl PadContactModel {
    /// The rigid model: what records written before the soft model existed were simulated in.
    pub fn rigid() -> Self {
        Self::Rigid
    }

    /// Whether this is [`PadContactModel::Rigid`].
    pub fn is_rigid(&self) -> bool {
        *self == Self::Rigid
    }

    /// `"soft"` or `"rigid"`, as in the records and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Soft => "soft",
            Self::Rigid => "rigid",
        }
    }
}

/// Parameters of the soft-finger model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoftPadConfig {
    /// Side of the pressure grid's cells over the gel face, metres (default 1 mm).
    pub grid_pitch_m: f64,
    /// Rays are cast every this many cells and bilinearly upsampled in between
    /// (`GapField::from_ray_casts`' stride; default 2: a ray every 2 mm, a quarter of the casts).
    pub cast_stride_cells: usize,
    /// The gap field is ray cast again when the object has moved across the gel face relative
    /// to the pad by more than this, metres (default 0.1 mm; a move along the normal only
    /// shifts every gap alike, which the layer's offset absorbs).
    pub recast_translation_m: f64,
    /// ... or along the gel normal by more than this, metres (default 0.25 mm: the cast reaches
    /// only as far as the gel is thick, so an approaching object must be cast again).
    pub recast_normal_m: f64,
    /// ... or turned relative to the pad by more than this, radians (default 2 mrad: 36 µm of
    /// gap at the face's edge).
    pub recast_rotation_rad: f64,
    /// Steps at least between two casts of a pad's gap field (default 5: 10 ms at the cell's
    /// 2 ms; a sliding or rolling object's patch lags that much).
    pub min_steps_between_casts: usize,
    /// The pressure field is solved again when the pad's normal force changed by more than this
    /// fraction since the last solve (default 2 %); in between, the limits scale with the force.
    pub resolve_force_fraction: f64,
    /// Damping of the friction motors, N·s/m and N·m·s/rad (large: a velocity constraint).
    pub motor_damping: f64,
}

impl Default for SoftPadConfig {
    fn default() -> Self {
        Self {
            grid_pitch_m: 0.001,
            cast_stride_cells: 2,
            recast_translation_m: 1e-4,
            recast_normal_m: 2.5e-4,
            recast_rotation_rad: 2e-3,
            min_steps_between_casts: 5,
            resolve_force_fraction: 0.02,
            motor_damping: 1e9,
        }
    }
}

impl SoftPadConfig {
    /// Checks the parameters.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a non-finite or non-positive value.
    pub fn validate(&self) -> Result<(), SimError> {
        let fields = [
            ("soft_pad.grid_pitch_m", self.grid_pitch_m),
            ("soft_pad.recast_translation_m", self.recast_translation_m),
            ("soft_pad.recast_normal_m", self.recast_normal_m),
            ("soft_pad.recast_rotation_rad", self.recast_rotation_rad),
            (
                "soft_pad.resolve_force_fraction",
                self.resolve_force_fraction,
            ),
            ("soft_pad.motor_damping", self.motor_damping),
        ];
        for (name, v) in fields {
            if !(v.is_finite() && v > 0.0) {
                return Err(SimError::InvalidParameter {
                    name: name.into(),
                    reason: format!("must be positive and finite, got {v}"),
                });
            }
        }
        if self.cast_stride_cells == 0 || self.min_steps_between_casts == 0 {
            return Err(SimError::InvalidParameter {
                name: "soft_pad.cast_stride_cells / min_steps_between_casts".into(),
                reason: "must be at least 1".into(),
            });
        }
        Ok(())
    }
}

/// The grid over one pad's gel face on which the pressure field is solved.
///
/// Cells follow the tactile image's conventions (rows along `v`, columns along `u`;
/// `ARCHITECTURE.md`): a cell centre `(x, y)` of the grid is the point
/// `(centre_in_pad_m[0] + x, centre_in_pad_m[1] − y, 0)` of the pad link frame, as for the
/// imprint's gap field (`episode::gap_field_for`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PadFace {
    geometry: SensorGeometry,
    centre_in_pad_m: [f64; 2],
}

impl PadFace {
    /// A face of `size_m = [rows extent (pad −y), columns extent (pad x)]` centred on the pad
    /// origin, cut into cells of about `pitch_m`.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a non-positive size or pitch.
    pub fn centred(size_m: [f64; 2], pitch_m: f64) -> Result<Self, SimError> {
        Self::new(size_m, [0.0, 0.0], pitch_m)
    }

    /// A face of `size_m` (rows, columns extents) centred at `centre_in_pad_m` (pad link `x`,
    /// `y`), cells of about `pitch_m`.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a non-positive size or pitch.
    pub fn new(
        size_m: [f64; 2],
        centre_in_pad_m: [f64; 2],
        pitch_m: f64,
    ) -> Result<Self, SimError> {
        let bad = |reason: String| SimError::InvalidParameter {
            name: "pad face".into(),
            reason,
        };
        if !(pitch_m.is_finite() && pitch_m > 0.0) {
            return Err(bad(format!("grid pitch {pitch_m} m must be positive")));
        }
        if !size_m.iter().all(|s| s.is_finite() && *s > 0.0) {
            return Err(bad(format!("size {size_m:?} m must be positive")));
        }
        let resolution_px = size_m.map(|s| ((s / pitch_m).round() as usize).max(1));
        let geometry = SensorGeometry::new(resolution_px, size_m)?;
        Ok(Self {
            geometry,
            centre_in_pad_m,
        })
    }

    /// The face's grid as a sensor geometry (resolution and extent).
    pub fn geometry(&self) -> &SensorGeometry {
        &self.geometry
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.geometry.resolution_px[0] * self.geometry.resolution_px[1]
    }

    /// Area of one cell, square metres.
    pub fn cell_area_m2(&self) -> f64 {
        let [rows, cols] = self.geometry.resolution_px;
        self.geometry.active_area_m[0] / rows as f64 * self.geometry.active_area_m[1] / cols as f64
    }

    /// Where the face's grid centre lies in the pad link frame (`x`, `y`), metres.
    pub fn centre_in_pad_m(&self) -> [f64; 2] {
        self.centre_in_pad_m
    }

    /// The centre of cell `i` (row-major) in the pad link frame (`x`, `y`), metres.
    pub fn cell_in_pad_m(&self, i: usize) -> [f64; 2] {
        let [rows, cols] = self.geometry.resolution_px;
        let [h, w] = self.geometry.active_area_m;
        let (v, u) = (i / cols, i % cols);
        let x = (u as f64 + 0.5 - cols as f64 / 2.0) * w / cols as f64;
        let y = (v as f64 + 0.5 - rows as f64 / 2.0) * h / rows as f64;
        [self.centre_in_pad_m[0] + x, self.centre_in_pad_m[1] - y]
    }
}

/// The pressure patch of one pad: what the soft-finger friction is computed from.
#[derive(Clone, Debug, PartialEq)]
pub struct PressurePatch {
    normal_force_n: f64,
    centroid_in_pad_m: [f64; 2],
    torsion_lever_m: f64,
    area_m2: f64,
    second_moment_m2: f64,
}

impl PressurePatch {
    /// Solves the gel's pressure over `face` for the gap field `gap` (on the face's grid) so that
    /// it carries `normal_force_n`, with `gel`'s layer law (without its optical spreading).
    /// `None` when nothing is in contact (zero force, or no cell within the gel thickness).
    ///
    /// # Errors
    /// [`SimError::Tactile`] for a gap field of another size or a bad force.
    pub fn solve(
        gel: &GelModel,
        face: &PadFace,
        gap: &GapField,
        normal_force_n: f64,
    ) -> Result<Option<Self>, SimError> {
        let layer = GelModel {
            spread_sigma_m: 0.0,
            ..gel.clone()
        };
        let indentation = layer.indentation(gap, face.geometry(), normal_force_n)?;
        if indentation.state() == ContactState::NoContact {
            return Ok(None);
        }
        let pressure: Vec<f64> = indentation
            .as_slice()
            .iter()
            .map(|&d| layer.pressure_pa(d as f64))
            .collect();
        Ok(Self::from_pressure(face, &pressure, normal_force_n))
    }

    /// The patch of a given pressure distribution (any units: only its shape matters) over
    /// `face`'s cells, carrying `normal_force_n`. `None` when no cell is loaded.
    ///
    /// # Panics
    /// If `pressure` does not have one entry per cell.
    pub fn from_pressure(face: &PadFace, pressure: &[f64], normal_force_n: f64) -> Option<Self> {
        assert_eq!(pressure.len(), face.cells(), "one pressure per cell");
        let (mut total, mut cx, mut cy, mut loaded) = (0.0, 0.0, 0.0, 0usize);
        for (i, &p) in pressure.iter().enumerate() {
            if p > 0.0 {
                let [x, y] = face.cell_in_pad_m(i);
                total += p;
                cx += p * x;
                cy += p * y;
                loaded += 1;
            }
        }
        if loaded == 0 || total <= 0.0 {
            return None;
        }
        let c = [cx / total, cy / total];
        let (mut lever, mut second) = (0.0, 0.0);
        for (i, &p) in pressure.iter().enumerate() {
            if p > 0.0 {
                let [x, y] = face.cell_in_pad_m(i);
                let r2 = (x - c[0]).powi(2) + (y - c[1]).powi(2);
                lever += p * r2.sqrt();
                second += p * r2;
            }
        }
        Some(Self {
            normal_force_n,
            centroid_in_pad_m: c,
            torsion_lever_m: lever / total,
            area_m2: loaded as f64 * face.cell_area_m2(),
            second_moment_m2: second / total,
        })
    }

    /// The normal force the patch carries, newtons.
    pub fn normal_force_n(&self) -> f64 {
        self.normal_force_n
    }

    /// The pressure centroid `c` in the pad link frame (`x`, `y`), metres.
    pub fn centroid_in_pad_m(&self) -> [f64; 2] {
        self.centroid_in_pad_m
    }

    /// The pressure-weighted mean distance from the centroid, `Σ p·A·|r − c| / N`, metres.
    pub fn torsion_lever_m(&self) -> f64 {
        self.torsion_lever_m
    }

    /// The pressure-weighted mean squared distance from the centroid, square metres.
    pub fn second_moment_m2(&self) -> f64 {
        self.second_moment_m2
    }

    /// Area of the loaded cells, square metres.
    pub fn area_m2(&self) -> f64 {
        self.area_m2
    }

    /// Radius of the disc of the same area, metres.
    pub fn equivalent_radius_m(&self) -> f64 {
        (self.area_m2 / std::f64::consts::PI).sqrt()
    }

    /// The sliding limit `μ·N`, newtons.
    pub fn sliding_limit_n(&self, mu: f64) -> f64 {
        mu * self.normal_force_n
    }

    /// The torsional limit about the centroid, `μ·Σ p·A·|r − c|`, newton-metres.
    pub fn torsion_limit_n_m(&self, mu: f64) -> f64 {
        mu * self.normal_force_n * self.torsion_lever_m
    }

    /// The same patch carrying another normal force (the shape kept).
    pub fn with_normal_force(&self, normal_force_n: f64) -> Self {
        Self {
            normal_force_n,
            ..self.clone()
        }
    }
}

/// The ellipsoidal limit surface as per-axis limits: given the friction load of the last step
/// as fractions of the limits, `load = [f_u/μN, f_v/μN, τ/τ_max]`, the fraction of its own limit
/// each component may reach now: `sqrt(1 − Σ_{j≠i} loadⱼ²)`, at least `floor`.
///
/// A load inside the ellipsoid `Σ loadᵢ² ≤ 1` is inside these limits (it sticks); one on the
/// ellipsoid is on them (it slides). Pure sliding keeps the whole torsion limit, pure twist the
/// whole sliding limit.
///
/// ```
/// use regrasp_sim::pad_contact::limit_surface_scales;
/// assert_eq!(limit_surface_scales([0.0, 0.0, 0.0], 0.0), [1.0, 1.0, 1.0]);
/// let s = limit_surface_scales([0.6, 0.0, 0.8], 0.0);
/// assert!((s[0] - 0.6).abs() < 1e-12 && (s[2] - 0.8).abs() < 1e-12);
/// ```
pub fn limit_surface_scales(load: [f64; 3], floor: f64) -> [f64; 3] {
    let sq: [f64; 3] = load.map(|q| if q.is_finite() { q * q } else { 0.0 });
    let total: f64 = sq.iter().sum();
    std::array::from_fn(|i| (1.0 - (total - sq[i])).max(0.0).sqrt().max(floor))
}
