//! Exploration regrasps (`collect --random-regrasp-mm`): the motion each grasp is regrasped by, a
//! pure function of (seed, object, index), or the whole candidate line.

use crate::SimError;

/// Random lateral regrasp motions for exploration data: grasp `(seed, object, index)` is moved by
/// `k * step_m` along the hand's lateral axis, `k` drawn uniformly from `-n..=n` with
/// `n = floor(max_m / step_m)` by a generator seeded from the triple alone (so sharded runs draw
/// the same motions). With the defaults this is the planner's 11 lateral candidates (±30 mm in
/// 6 mm steps, zero included).
///
/// ```
/// use regrasp_sim::collect::RandomRegrasp;
/// let explore = RandomRegrasp::default();
/// let dy_m = explore.motion_m(1, "dog_bone", 7);
/// assert_eq!(dy_m, explore.motion_m(1, "dog_bone", 7));
/// assert!(dy_m.abs() <= 0.030 + 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RandomRegrasp {
    /// Largest |motion|, metres (> 0).
    pub max_m: f64,
    /// Motion step, metres (> 0, ≤ `max_m`).
    pub step_m: f64,
    /// Dense exploration: also execute every other non-zero motion of the grid, each in its own
    /// twin episode, and record their outcomes ([`GraspInfo::explored`](crate::record::GraspInfo::explored)); the planner's whole
    /// candidate line is then labelled for every grasp (about `2·max/step + 1` episodes a grasp
    /// instead of 2).
    pub every_motion: bool,
}

impl Default for RandomRegrasp {
    fn default() -> Self {
        Self {
            max_m: 0.030,
            step_m: 0.006,
            every_motion: false,
        }
    }
}

impl RandomRegrasp {
    /// Checks the parameters.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] unless `0 < step_m <= max_m <= 0.1` (finite).
    pub fn validate(&self) -> Result<(), SimError> {
        let ok = self.max_m.is_finite()
            && self.step_m.is_finite()
            && self.step_m > 0.0
            && self.step_m <= self.max_m
            && self.max_m <= 0.1;
        if ok {
            Ok(())
        } else {
            Err(SimError::InvalidParameter {
                name: "random-regrasp".into(),
                reason: format!(
                    "need 0 < step <= max <= 100 mm, got max {} mm, step {} mm",
                    self.max_m * 1e3,
                    self.step_m * 1e3
                ),
            })
        }
    }

    /// Number of motions on each side of zero.
    pub fn steps_per_side(&self) -> i64 {
        (self.max_m / self.step_m + 1e-9).floor() as i64
    }

    /// Every non-zero motion of the grid, metres, ascending (`-max … -step, step … max`).
    ///
    /// ```
    /// use regrasp_sim::collect::RandomRegrasp;
    /// let grid = RandomRegrasp::default().grid_m();
    /// assert_eq!(grid.len(), 10);
    /// assert!((grid[0] + 0.030).abs() < 1e-12 && (grid[9] - 0.030).abs() < 1e-12);
    /// ```
    pub fn grid_m(&self) -> Vec<f64> {
        let n = self.steps_per_side();
        (-n..=n)
            .filter(|&k| k != 0)
            .map(|k| k as f64 * self.step_m)
            .collect()
    }

    /// The lateral motion (`dy` in the hand frame, metres) of grasp `(seed, object, index)`.
    pub fn motion_m(&self, seed: u64, object: &str, index: u32) -> f64 {
        use rand::{Rng, SeedableRng};
        // A stream of its own: the episode's seed mixed with a constant, so the motion draw
        // never correlates with the episode's own noise.
        let stream = crate::episode::episode_seed(seed, object, index) ^ 0x005e_ed0f_7e67_a5b1;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(stream);
        let n = self.steps_per_side();
        rng.random_range(-n..=n) as f64 * self.step_m
    }
}
