//! Labels by the paper's Eq. 1, from the load-cell impact detector alone.
//!
//! ```text
//! label = 0                      if the object falls before the shake starts (t0),
//!         0.5 · (ti − t0) / T_s  if the impact is detected at ti,
//!         1                      if no failure is detected.
//! ```
//!
//! The detector sees only the recorded load-cell streams (the sum of the two cells):
//!
//! 1. `W_pre`: mean load over [`DetectorConfig::window_s`] before the hand approached (bin +
//!    object); `W_0`: mean load over the same window just before `t0` (after the lift).
//! 2. If `W_pre − W_0 < threshold_n`, the object's weight never left the bin (empty grasp, or it
//!    fell during the lift): label 0.
//! 3. Otherwise the first sample in `(t0, end]` with `load − W_0 > threshold_n` is the impact. The
//!    object then left the fingers about one free-fall time earlier; with the lift height `h`
//!    (known to the robot) and [`DetectorConfig::back_date_fall`] the detector reports
//!    `ti = t_impact − sqrt(2·h/g)`, clamped to `≥ t0`.

pub use crate::config::DetectorConfig;
use crate::config::GRAVITY_M_S2;
use crate::record::ForceSample;

/// What the detector concluded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detection {
    /// Whether the object's weight left the bin by `t0`.
    pub lifted: bool,
    /// Time of the detected impact (first sample over threshold), seconds.
    pub impact_s: Option<f64>,
    /// Estimated release time `ti` (impact back-dated by the free-fall time), seconds.
    pub ti_s: Option<f64>,
}

/// The paper's Eq. 1.
///
/// `ti_s = None` with `fell_before_t0 = false` means no failure was detected.
///
/// ```
/// use regrasp_sim::label::eq1_label;
/// assert_eq!(eq1_label(3.0, None, 4.0, false), 1.0);
/// assert_eq!(eq1_label(3.0, None, 4.0, true), 0.0);
/// assert_eq!(eq1_label(3.0, Some(5.0), 4.0, false), 0.25);
/// ```
pub fn eq1_label(t0_s: f64, ti_s: Option<f64>, ts_s: f64, fell_before_t0: bool) -> f64 {
    if fell_before_t0 {
        return 0.0;
    }
    match ti_s {
        None => 1.0,
        Some(ti) if ti < t0_s => 0.0,
        Some(ti) => 0.5 * ((ti - t0_s) / ts_s).min(1.0),
    }
}

/// Mean of the summed load over `[t_end − window, t_end]`.
fn mean_load(streams: &[Vec<ForceSample>; 2], t_end_s: f64, window_s: f64) -> Option<f64> {
    let mut sum = 0.0;
    let mut n = 0usize;
    for (a, b) in streams[0].iter().zip(&streams[1]) {
        if a.t_s <= t_end_s + 1e-9 && a.t_s >= t_end_s - window_s - 1e-9 {
            sum += a.force_n + b.force_n;
            n += 1;
        }
    }
    (n > 0).then(|| sum / n as f64)
}

/// Runs the detector on recorded streams.
///
/// `t_pre_s`: end of the rest window before the approach; `t0_s`: shake start; `t_end_s`: end of
/// the shake (or of the recording); `fall_height_m`: the lift height (for the back-dating).
pub fn detect(
    streams: &[Vec<ForceSample>; 2],
    t_pre_s: f64,
    t0_s: f64,
    t_end_s: f64,
    fall_height_m: f64,
    cfg: &DetectorConfig,
) -> Detection {
    let (Some(w_pre), Some(w_0)) = (
        mean_load(streams, t_pre_s, cfg.window_s),
        mean_load(streams, t0_s, cfg.window_s),
    ) else {
        return Detection {
            lifted: false,
            impact_s: None,
            ti_s: None,
        };
    };
    if w_pre - w_0 < cfg.threshold_n {
        return Detection {
            lifted: false,
            impact_s: None,
            ti_s: None,
        };
    }
    let impact_s = streams[0]
        .iter()
        .zip(&streams[1])
        .find(|(a, b)| {
            a.t_s > t0_s && a.t_s <= t_end_s + 1e-9 && a.force_n + b.force_n - w_0 > cfg.threshold_n
        })
        .map(|(a, _)| a.t_s);
    let fall_s = if cfg.back_date_fall && fall_height_m > 0.0 {
        (2.0 * fall_height_m / GRAVITY_M_S2).sqrt()
    } else {
        0.0
    };
    Detection {
        lifted: true,
        impact_s,
        ti_s: impact_s.map(|t| (t - fall_s).max(t0_s)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stream(f: impl Fn(f64) -> f64) -> [Vec<ForceSample>; 2] {
        let s: Vec<ForceSample> = (0..2000)
            .map(|i| {
                let t = i as f64 * 0.004;
                ForceSample {
                    t_s: t,
                    force_n: f(t) / 2.0,
                }
            })
            .collect();
        [s.clone(), s]
    }

    #[test]
    fn detects_release_impact_and_empty_grasp() {
        let cfg = DetectorConfig::default();
        // Bin 10 N, object 2 N lifted at t = 1 s, falls back at t = 5 s.
        let s = stream(|t| if (1.0..5.0).contains(&t) { 10.0 } else { 12.0 });
        let d = detect(&s, 0.5, 3.0, 7.0, 0.0, &cfg);
        assert!(d.lifted);
        assert!((d.impact_s.unwrap() - 5.0).abs() < 0.005);
        // Never lifted.
        let s = stream(|_| 12.0);
        let d = detect(&s, 0.5, 3.0, 7.0, 0.0, &cfg);
        assert!(!d.lifted);
        assert_eq!(eq1_label(3.0, d.ti_s, 4.0, !d.lifted), 0.0);
    }
}
