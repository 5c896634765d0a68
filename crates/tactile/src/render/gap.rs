//! The gap field: per-pixel distance from the undeformed gel surface to the object.

use crate::{SensorGeometry, TactileError};

/// Per-pixel distance (metres, `f32`) along the pad normal `+z_pad` from the undeformed gel surface
/// to the object surface, on the pad's `rows × cols` pixel grid, row-major (`v` then `u`).
///
/// * `> 0`: a gap, the object is that far in front of the gel;
/// * `≤ 0`: the object is already inside the undeformed gel by that much (rigid-contact
///   penetration);
/// * `+∞`: the ray through that pixel misses the object.
///
/// NaN and `−∞` are rejected.
#[derive(Clone, Debug, PartialEq)]
pub struct GapField {
    rows: usize,
    cols: usize,
    gap_m: Vec<f32>,
}

impl GapField {
    /// Wraps a row-major `rows × cols` buffer of gaps in metres.
    ///
    /// # Errors
    /// [`TactileError::BufferSize`] when the length is not `rows·cols`,
    /// [`TactileError::InvalidParameter`] for a NaN or `−∞` entry.
    pub fn new(rows: usize, cols: usize, gap_m: Vec<f32>) -> Result<Self, TactileError> {
        if gap_m.len() != rows * cols {
            return Err(TactileError::BufferSize {
                height_px: rows,
                width_px: cols,
                channels: 1,
                expected: rows * cols,
                actual: gap_m.len(),
            });
        }
        if let Some(i) = gap_m
            .iter()
            .position(|g| g.is_nan() || *g == f32::NEG_INFINITY)
        {
            return Err(TactileError::InvalidParameter {
                name: "gap_m",
                reason: format!(
                    "entry at row {}, column {} is {} (must be finite or +inf)",
                    i / cols.max(1),
                    i % cols.max(1),
                    gap_m[i]
                ),
            });
        }
        Ok(Self { rows, cols, gap_m })
    }

    /// A field where every ray misses: no object in view.
    pub fn no_contact(geometry: &SensorGeometry) -> Self {
        let [rows, cols] = geometry.resolution_px;
        Self {
            rows,
            cols,
            gap_m: vec![f32::INFINITY; rows * cols],
        }
    }

    /// Builds a gap field from ray casts, so that the simulator only supplies the ray cast.
    ///
    /// `cast(point_in_pad_m)` (called in row-major order of the evaluated pixels) receives a point on the **undeformed gel surface** (`z = 0` in the pad
    /// frame, at a pixel centre) and must return the signed distance `t` (metres) along `+z_pad` from
    /// that point to the first object surface, or `None` when the ray misses. `t` may be negative when
    /// the object already penetrates the gel: cast the ray from a start point behind the surface
    /// (e.g. `point − 5 mm · z_pad`) and subtract the back-off from the hit distance.
    ///
    /// With `stride_px = 1` the closure is evaluated at every pixel centre. With `stride_px = s > 1`
    /// it is evaluated only on a coarse grid of pixel centres (every `s`-th row and column, plus the
    /// last row and column) and bilinearly upsampled: about `(H/s + 1)·(W/s + 1)` casts instead of
    /// `H·W`. Inside a coarse cell whose four corners all hit, the gap is the bilinear interpolation
    /// of the corners; when any corner misses, the pixel takes the value of the nearest corner (so
    /// silhouettes are blocky at the coarse resolution, and no gap is invented across a miss).
    /// Strides of 2–4 px suit smooth objects: the error of the bilinear fit is at most about
    /// `(s·pitch)²·(κ_u + κ_v)/8` for surface curvatures `κ` (a sphere of radius 20 mm near its
    /// apex: 12 µm at `s = 4` and 0.25 mm/px, 3 µm at `s = 2`; small next to indentations of a
    /// millimetre or so, but visible in the shading of very curved objects: use `s = 1` there).
    ///
    /// # Errors
    /// [`TactileError::InvalidParameter`] when `stride_px` is 0, the geometry is degenerate, or the
    /// closure returns NaN or `−∞`.
    ///
    /// ```
    /// use regrasp_tactile::{render::GapField, SensorGeometry};
    /// // A flat face 1 mm in front of the gel, covering the half of the pad at x_pad > 0.
    /// let g = SensorGeometry::default();
    /// let gap = GapField::from_ray_casts(&g, 1, |p| (p[0] > 0.0).then_some(0.001)).unwrap();
    /// assert_eq!(gap.get(0, 127), 0.001);
    /// assert_eq!(gap.get(0, 0), f32::INFINITY);
    /// ```
    pub fn from_ray_casts<F>(
        geometry: &SensorGeometry,
        stride_px: usize,
        mut cast: F,
    ) -> Result<Self, TactileError>
    where
        F: FnMut([f64; 3]) -> Option<f64>,
    {
        check_geometry(geometry)?;
        if stride_px == 0 {
            return Err(TactileError::InvalidParameter {
                name: "stride_px",
                reason: "must be at least 1".into(),
            });
        }
        let [rows, cols] = geometry.resolution_px;
        let pitch_v_m = geometry.active_area_m[0] / rows as f64;
        let pitch_u_m = geometry.active_area_m[1] / cols as f64;
        let centre = |u: usize, v: usize| {
            [
                (u as f64 + 0.5 - cols as f64 / 2.0) * pitch_u_m,
                (v as f64 + 0.5 - rows as f64 / 2.0) * pitch_v_m,
                0.0,
            ]
        };
        let mut eval = |u: usize, v: usize| -> Result<f32, TactileError> {
            match cast(centre(u, v)) {
                None => Ok(f32::INFINITY),
                Some(t) if t.is_nan() || t == f64::NEG_INFINITY => {
                    Err(TactileError::InvalidParameter {
                        name: "ray cast distance",
                        reason: format!("the cast at pixel (u={u}, v={v}) returned {t}"),
                    })
                }
                Some(t) => Ok(t as f32),
            }
        };
        if stride_px == 1 {
            let mut gap_m = Vec::with_capacity(rows * cols);
            for v in 0..rows {
                for u in 0..cols {
                    gap_m.push(eval(u, v)?);
                }
            }
            return Ok(Self { rows, cols, gap_m });
        }
        let knots = |n: usize| -> Vec<usize> {
            let mut k: Vec<usize> = (0..n).step_by(stride_px).collect();
            if k.last() != Some(&(n - 1)) {
                k.push(n - 1);
            }
            k
        };
        let knots_v = knots(rows);
        let knots_u = knots(cols);
        let mut coarse = Vec::with_capacity(knots_v.len() * knots_u.len());
        for &v in &knots_v {
            for &u in &knots_u {
                coarse.push(eval(u, v)?);
            }
        }
        let at = |i: usize, j: usize| coarse[i * knots_u.len() + j];
        let mut gap_m = vec![0.0f32; rows * cols];
        let mut i = 0;
        for v in 0..rows {
            while i + 2 < knots_v.len() && knots_v[i + 1] <= v {
                i += 1;
            }
            let (v0, v1) = (knots_v[i], knots_v[(i + 1).min(knots_v.len() - 1)]);
            let tv = if v1 > v0 {
                (v - v0) as f32 / (v1 - v0) as f32
            } else {
                0.0
            };
            let i1 = (i + 1).min(knots_v.len() - 1);
            let mut j = 0;
            for u in 0..cols {
                while j + 2 < knots_u.len() && knots_u[j + 1] <= u {
                    j += 1;
                }
                let (u0, u1) = (knots_u[j], knots_u[(j + 1).min(knots_u.len() - 1)]);
                let tu = if u1 > u0 {
                    (u - u0) as f32 / (u1 - u0) as f32
                } else {
                    0.0
                };
                let j1 = (j + 1).min(knots_u.len() - 1);
                let c = [at(i, j), at(i, j1), at(i1, j), at(i1, j1)];
                gap_m[v * cols + u] = if c.iter().all(|g| g.is_finite()) {
                    (c[0] * (1.0 - tu) + c[1] * tu) * (1.0 - tv)
                        + (c[2] * (1.0 - tu) + c[3] * tu) * tv
                } else {
                    match (tu > 0.5, tv > 0.5) {
                        (false, false) => c[0],
                        (true, false) => c[1],
                        (false, true) => c[2],
                        (true, true) => c[3],
                    }
                };
            }
        }
        Ok(Self { rows, cols, gap_m })
    }

    /// Rows (`H`).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Columns (`W`).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// The gap at row `v`, column `u`, in metres.
    ///
    /// # Panics
    /// If the index is out of bounds.
    pub fn get(&self, v: usize, u: usize) -> f32 {
        assert!(u < self.cols, "column {u} out of bounds ({})", self.cols);
        self.gap_m[v * self.cols + u]
    }

    /// The row-major gaps in metres.
    pub fn as_slice(&self) -> &[f32] {
        &self.gap_m
    }

    /// The smallest gap (`+∞` when every ray misses).
    pub fn min_gap_m(&self) -> f32 {
        self.gap_m.iter().copied().fold(f32::INFINITY, f32::min)
    }
}

/// Checks that a geometry has a non-empty grid and a positive, finite active area.
pub(crate) fn check_geometry(geometry: &SensorGeometry) -> Result<(), TactileError> {
    let [rows, cols] = geometry.resolution_px;
    if rows == 0 || cols == 0 {
        return Err(TactileError::InvalidParameter {
            name: "resolution_px",
            reason: format!("{rows}x{cols} has no pixels"),
        });
    }
    if !geometry
        .active_area_m
        .iter()
        .all(|w| w.is_finite() && *w > 0.0)
    {
        return Err(TactileError::InvalidParameter {
            name: "active_area_m",
            reason: format!("{:?} must be positive and finite", geometry.active_area_m),
        });
    }
    Ok(())
}
