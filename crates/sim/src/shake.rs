//! The shake that tests a grasp after the lift (the paper's T_s = 4 s).

use crate::SimError;

/// The shake used to test a grasp (T_s = 4 s in the paper).
///
/// The authors' robot shook 6 cycles of ±10 mm along the hand's y axis, then 6 along z, at the
/// arm's top speed. Here each axis gets `duration_s / 2`, split into `cycles_per_axis` cycles of a
/// triangle wave (constant top speed between the ±amplitude turning points) whose turning points
/// are rounded over `reversal_s` (constant deceleration and acceleration): peak acceleration is
/// `2·v_top/reversal_s`. Defaults: 6 cycles of ±10 mm per axis in 2 s (top speed 0.12 m/s),
/// 12 ms reversals → 20 m/s² (≈ 2 g) peaks. Short reversals mean violent jerks; with the gel
/// friction this sets how much the outcome depends on the grasp (see BENCHMARKS.md).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShakeProfile {
    /// Total shake time T_s, seconds.
    pub duration_s: f64,
    /// Amplitude of each axis' motion, metres.
    pub amplitude_m: f64,
    /// Cycles per axis (first y_hand, then z_hand).
    pub cycles_per_axis: u32,
    /// Duration of each turn-around, seconds.
    pub reversal_s: f64,
}

impl Default for ShakeProfile {
    fn default() -> Self {
        Self {
            duration_s: 4.0,
            amplitude_m: 0.010,
            cycles_per_axis: 6,
            reversal_s: 0.012,
        }
    }
}

impl ShakeProfile {
    /// Checks the parameters.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for non-finite or non-positive values, or reversals longer
    /// than a quarter cycle.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |name: &str, reason: &str| {
            Err(SimError::InvalidParameter {
                name: format!("shake.{name}"),
                reason: reason.into(),
            })
        };
        if !(self.duration_s.is_finite() && self.duration_s > 0.0) {
            return bad("duration_s", "must be positive");
        }
        if !(self.amplitude_m.is_finite() && self.amplitude_m >= 0.0) {
            return bad("amplitude_m", "must be >= 0");
        }
        if self.cycles_per_axis == 0 {
            return bad("cycles_per_axis", "must be at least 1");
        }
        let cycle = self.duration_s / 2.0 / self.cycles_per_axis as f64;
        if !(self.reversal_s.is_finite() && self.reversal_s > 0.0 && self.reversal_s <= cycle / 4.0)
        {
            return bad("reversal_s", "must be positive and at most a quarter cycle");
        }
        Ok(())
    }

    /// Hand displacement `(dy, dz)` in the hand frame at time `t_s` after the shake started.
    pub fn offset_m(&self, t_s: f64) -> [f64; 2] {
        let half = self.duration_s / 2.0;
        if !(0.0..self.duration_s).contains(&t_s) {
            return [0.0, 0.0];
        }
        let (axis, t) = if t_s < half {
            (0, t_s)
        } else {
            (1, t_s - half)
        };
        let period = half / self.cycles_per_axis as f64;
        let x = self.wave(t % period, period);
        if axis == 0 {
            [x, 0.0]
        } else {
            [0.0, x]
        }
    }

    /// Peak acceleration of the profile, m/s².
    pub fn peak_acceleration_m_s2(&self) -> f64 {
        2.0 * self.top_speed_m_s() / self.reversal_s
    }

    /// Constant speed between turning points, m/s: `4·A / period` (a cycle covers 4A of path
    /// and the rounded turns lose exactly as much time as they save distance).
    pub fn top_speed_m_s(&self) -> f64 {
        let period = self.duration_s / 2.0 / self.cycles_per_axis as f64;
        4.0 * self.amplitude_m / period
    }

    /// One cycle from rest at 0: accelerate, +v, turn at +A, −v, turn at −A, +v, stop at 0.
    /// Every acceleration phase has magnitude `2·v/reversal_s`.
    fn wave(&self, t: f64, period: f64) -> f64 {
        let r = self.reversal_s;
        let v = self.top_speed_m_s();
        let a = 2.0 * v / r;
        let seg = [
            (r / 2.0, a),
            (period / 4.0 - r / 2.0, 0.0),
            (r, -a),
            (period / 2.0 - r, 0.0),
            (r, a),
            (period / 4.0 - r / 2.0, 0.0),
            (r / 2.0, -a),
        ];
        let mut x = 0.0;
        let mut vel = 0.0;
        let mut left = t;
        for (dur, acc) in seg {
            let dt = left.min(dur.max(0.0));
            x += vel * dt + 0.5 * acc * dt * dt;
            vel += acc * dt;
            left -= dt;
            if left <= 0.0 {
                break;
            }
        }
        x
    }
}
