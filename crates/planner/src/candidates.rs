//! Candidate hand motions: the paper's 11 lateral motions and 2-D grids in the gripper's plane.

use crate::PlannerError;

/// A regrasp motion of the hand in its own frame (see `ARCHITECTURE.md`): `dy_m` along the lateral
/// axis `y_hand`, `dz_m` along `z_hand` (up, towards the wrist). The closing axis is never moved.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HandMotion {
    /// Lateral component (along `y_hand`), metres.
    pub dy_m: f64,
    /// Vertical component (along `z_hand`, up), metres.
    pub dz_m: f64,
}

impl HandMotion {
    /// Keep the grasp.
    pub const ZERO: Self = Self {
        dy_m: 0.0,
        dz_m: 0.0,
    };

    /// A motion from its two components.
    pub fn new(dy_m: f64, dz_m: f64) -> Self {
        Self { dy_m, dz_m }
    }

    /// Length of the motion, metres.
    ///
    /// ```
    /// let m = regrasp_planner::HandMotion::new(0.003, 0.004);
    /// assert!((m.norm_m() - 0.005).abs() < 1e-12);
    /// ```
    pub fn norm_m(&self) -> f64 {
        self.dy_m.hypot(self.dz_m)
    }

    /// Whether this is the zero motion (to within a nanometre).
    pub fn is_zero(&self) -> bool {
        self.norm_m() < 1e-9
    }
}

/// Which candidate set to explore.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CandidateLayout {
    /// The paper's default: 11 lateral motions in ±3 cm, 6 mm steps (zero included).
    Lateral11,
    /// The authors' 5 × 5 variant: lateral ±3 cm (15 mm steps) × vertical ±1.8 cm (9 mm steps).
    Grid5x5,
    /// An 11 × 11 grid (121 candidates): lateral ±3 cm (6 mm steps) × vertical ±1.8 cm (3.6 mm
    /// steps).
    Grid11x11,
}

impl CandidateLayout {
    /// Every layout, for help texts.
    pub const ALL: [Self; 3] = [Self::Lateral11, Self::Grid5x5, Self::Grid11x11];

    /// The name used on the command line (`lateral`, `grid5`, `grid11`).
    pub fn name(&self) -> &'static str {
        match self {
            Self::Lateral11 => "lateral",
            Self::Grid5x5 => "grid5",
            Self::Grid11x11 => "grid11",
        }
    }

    /// The motions of this layout (before any collision check).
    ///
    /// ```
    /// use regrasp_planner::CandidateLayout;
    /// assert_eq!(CandidateLayout::Lateral11.motions().len(), 11);
    /// assert_eq!(CandidateLayout::Grid11x11.motions().len(), 121);
    /// ```
    pub fn motions(&self) -> Vec<HandMotion> {
        // Fixed, valid parameters: these calls cannot fail.
        match self {
            Self::Lateral11 => axis_values(PAPER_HALF_RANGE_M, 11)
                .into_iter()
                .map(|dy_m| HandMotion::new(dy_m, 0.0))
                .collect(),
            Self::Grid5x5 => grid(PAPER_HALF_RANGE_M, 5, VERTICAL_HALF_RANGE_M, 5),
            Self::Grid11x11 => grid(PAPER_HALF_RANGE_M, 11, VERTICAL_HALF_RANGE_M, 11),
        }
    }
}

impl std::str::FromStr for CandidateLayout {
    type Err = PlannerError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|layout| layout.name() == s)
            .ok_or_else(|| PlannerError::InvalidParameter {
                name: "candidates",
                reason: format!("unknown layout {s:?} (expected lateral, grid5 or grid11)"),
            })
    }
}

impl std::fmt::Display for CandidateLayout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The paper's exploration range: ±3 cm (lateral).
pub const PAPER_HALF_RANGE_M: f64 = 0.03;

/// The grids' vertical range: ±1.8 cm. The pad is 24 mm tall (32 mm wide): ±3 cm vertically would
/// shift the imprint out of the image with nothing left to mirror, while ±1.8 cm (72 of 96 rows)
/// always leaves a quarter of the image as content.
pub const VERTICAL_HALF_RANGE_M: f64 = 0.018;

/// `count` evenly spaced values in `[-half_range_m, half_range_m]`; an odd count includes 0
/// exactly. Computed as integer multiples of the step, so no rounding drift accumulates.
fn axis_values(half_range_m: f64, count: usize) -> Vec<f64> {
    if count == 1 {
        return vec![0.0];
    }
    let half = (count - 1) as f64 / 2.0;
    let step_m = half_range_m / half;
    (0..count).map(|i| (i as f64 - half) * step_m).collect()
}

fn grid(half_y_m: f64, n_y: usize, half_z_m: f64, n_z: usize) -> Vec<HandMotion> {
    let ys = axis_values(half_y_m, n_y);
    let zs = axis_values(half_z_m, n_z);
    zs.iter()
        .flat_map(|&dz_m| ys.iter().map(move |&dy_m| HandMotion::new(dy_m, dz_m)))
        .collect()
}

/// Lateral motions from `-half_range_m` to `+half_range_m` in steps of `step_m` (the paper:
/// 0.03 m, 0.006 m → 11 motions). The range must be a whole number of steps, so that the zero
/// motion ("keep the grasp") is always a candidate.
///
/// ```
/// let m = regrasp_planner::lateral_candidates(0.03, 0.006).unwrap();
/// assert_eq!(m.len(), 11);
/// assert!(m.iter().any(|m| m.is_zero()));
/// ```
pub fn lateral_candidates(half_range_m: f64, step_m: f64) -> Result<Vec<HandMotion>, PlannerError> {
    let steps = whole_steps("half_range_m", half_range_m, step_m)?;
    Ok(axis_values(half_range_m, 2 * steps + 1)
        .into_iter()
        .map(|dy_m| HandMotion::new(dy_m, 0.0))
        .collect())
}

/// A lateral × vertical grid with `n_y × n_z` motions in `±half_y_m × ±half_z_m`, row-major with
/// `dz` outer. Counts must be odd (the zero motion is then on the grid).
///
/// ```
/// let g = regrasp_planner::grid_candidates(0.03, 5, 0.03, 5).unwrap();
/// assert_eq!(g.len(), 25);
/// assert!(g.iter().any(|m| m.is_zero()));
/// ```
pub fn grid_candidates(
    half_y_m: f64,
    n_y: usize,
    half_z_m: f64,
    n_z: usize,
) -> Result<Vec<HandMotion>, PlannerError> {
    for (name, half, n) in [("half_y_m", half_y_m, n_y), ("half_z_m", half_z_m, n_z)] {
        if !(half.is_finite() && half >= 0.0) {
            return Err(PlannerError::InvalidParameter {
                name,
                reason: format!("{half} is not a finite non-negative range"),
            });
        }
        if n % 2 == 0 {
            return Err(PlannerError::InvalidParameter {
                name: "grid count",
                reason: format!("{n} is not odd, so the zero motion would not be on the grid"),
            });
        }
    }
    Ok(grid(half_y_m, n_y, half_z_m, n_z))
}

fn whole_steps(name: &'static str, half_range_m: f64, step_m: f64) -> Result<usize, PlannerError> {
    if !(step_m.is_finite() && step_m > 0.0) {
        return Err(PlannerError::InvalidParameter {
            name: "step_m",
            reason: format!("{step_m} is not a positive step"),
        });
    }
    if !(half_range_m.is_finite() && half_range_m >= 0.0) {
        return Err(PlannerError::InvalidParameter {
            name,
            reason: format!("{half_range_m} is not a finite non-negative range"),
        });
    }
    let steps = half_range_m / step_m;
    let rounded = steps.round();
    if (steps - rounded).abs() > 1e-6 || rounded > 10_000.0 {
        return Err(PlannerError::InvalidParameter {
            name,
            reason: format!("{half_range_m} m is not a whole number of {step_m} m steps"),
        });
    }
    Ok(rounded as usize)
}

/// Drops the motions that `is_feasible` rejects (e.g. ones that would drive the fingers into the
/// bin: the caller knows the hand's height above the bin floor). The zero motion is the current
/// grasp and is always kept, so the result is never empty if the input held it.
///
/// ```
/// use regrasp_planner::{retain_feasible, CandidateLayout};
/// let mut m = CandidateLayout::Grid5x5.motions();
/// let hand_height_m = 0.02;
/// retain_feasible(&mut m, |m| hand_height_m + m.dz_m >= 0.01);
/// assert!(m.iter().all(|m| m.dz_m >= -0.01 - 1e-12));
/// assert!(m.iter().any(|m| m.is_zero()));
/// ```
pub fn retain_feasible(
    motions: &mut Vec<HandMotion>,
    mut is_feasible: impl FnMut(&HandMotion) -> bool,
) {
    motions.retain(|m| m.is_zero() || is_feasible(m));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lateral11_is_the_papers_set() {
        let m = CandidateLayout::Lateral11.motions();
        assert_eq!(m.len(), 11);
        for (i, motion) in m.iter().enumerate() {
            let expected_m = -0.03 + 0.006 * i as f64;
            assert!((motion.dy_m - expected_m).abs() < 1e-12, "{motion:?}");
            assert_eq!(motion.dz_m, 0.0);
        }
        assert_eq!(m.iter().filter(|m| m.is_zero()).count(), 1);
        assert_eq!(m[5], HandMotion::ZERO);
        assert_eq!(lateral_candidates(0.03, 0.006).unwrap(), m);
    }

    #[test]
    fn grids_cover_the_plane_with_zero() {
        let g5 = CandidateLayout::Grid5x5.motions();
        assert_eq!(g5.len(), 25);
        assert!(g5.iter().any(|m| m.is_zero()));
        assert!(g5
            .iter()
            .any(|m| (m.dy_m - 0.015).abs() < 1e-12 && (m.dz_m + 0.018).abs() < 1e-12));
        let g11 = CandidateLayout::Grid11x11.motions();
        assert_eq!(g11.len(), 121);
        let max_y = g11.iter().map(|m| m.dy_m.abs()).fold(0.0, f64::max);
        let max_z = g11.iter().map(|m| m.dz_m.abs()).fold(0.0, f64::max);
        assert!((max_y - 0.03).abs() < 1e-12 && (max_z - 0.018).abs() < 1e-12);
        assert!(g11
            .iter()
            .any(|m| m.dy_m == 0.0 && (m.dz_m - 0.0036).abs() < 1e-12));
        // All distinct.
        for (i, a) in g11.iter().enumerate() {
            for b in &g11[i + 1..] {
                assert!((a.dy_m - b.dy_m).abs() + (a.dz_m - b.dz_m).abs() > 1e-6);
            }
        }
    }

    #[test]
    fn bad_parameters_are_rejected() {
        assert!(lateral_candidates(0.03, 0.0).is_err());
        assert!(lateral_candidates(0.03, f64::NAN).is_err());
        assert!(lateral_candidates(0.03, 0.007).is_err());
        assert!(grid_candidates(0.03, 4, 0.03, 5).is_err());
        assert!(grid_candidates(-0.03, 5, 0.03, 5).is_err());
        assert!("grid7".parse::<CandidateLayout>().is_err());
        assert_eq!(
            "grid11".parse::<CandidateLayout>().unwrap(),
            CandidateLayout::Grid11x11
        );
    }

    #[test]
    fn collision_check_drops_motions_but_keeps_zero() {
        let mut m = CandidateLayout::Grid11x11.motions();
        retain_feasible(&mut m, |m| m.dz_m > 0.0);
        assert_eq!(m.len(), 5 * 11 + 1);
        let mut all = CandidateLayout::Lateral11.motions();
        retain_feasible(&mut all, |_| false);
        assert_eq!(all, vec![HandMotion::ZERO]);
    }
}
