//! What a step-by-step caller (the Python API `regrasp.sim`, the Gymnasium environment) needs
//! beyond the collector's one-regrasp episode: further regrasps before the shake, and the
//! load-cell traces of the episode so far.
//!
//! ```no_run
//! use regrasp_sim::cell::CellConfig;
//! use regrasp_sim::episode::Episode;
//! use regrasp_sim::objects::ObjectLibrary;
//!
//! let cfg = CellConfig::builtin().unwrap();
//! let lib = ObjectLibrary::builtin().unwrap();
//! let mut ep = Episode::new(&cfg, lib.get("dog_bone").unwrap(), 7, 0).unwrap();
//! ep.grasp_initial().unwrap();
//! ep.regrasp(0.012, 0.0).unwrap();
//! ep.regrasp_again(0.006, 0.0).unwrap(); // 18 mm from the first grasp in all
//! assert_eq!(ep.regrasp_motion_m(), Some([0.018, 0.0]));
//! let outcome = ep.lift_and_shake().unwrap();
//! let traces = ep.loadcell_traces();
//! assert!(traces[0].iter().all(|s| s.t_s >= 0.0));
//! # let _ = outcome;
//! ```

use super::{Episode, Phase};
use crate::record::ForceSample;
use crate::SimError;

impl Episode {
    /// One more regrasp after [`Episode::regrasp`], before the shake (sequential regrasps):
    /// opens, moves the hand by `(dy, dz)` in the current hand frame, closes again and captures
    /// new imprints. The episode's recorded motion ([`Episode::regrasp_motion_m`], and the
    /// record of [`Episode::into_record_paired`]) becomes the sum of the motions.
    ///
    /// # Errors
    /// [`SimError::EpisodeState`] unless the episode was regrasped and not shaken yet;
    /// [`SimError::InvalidParameter`] for a non-finite motion; [`SimError::Tactile`] from the
    /// renderer.
    pub fn regrasp_again(&mut self, dy_m: f64, dz_m: f64) -> Result<(), SimError> {
        let Some(total) = self.regrasp.filter(|_| self.phase == Phase::Grasped) else {
            return Err(SimError::EpisodeState(
                "regrasp_again() needs a regrasped grasp that was not shaken yet".into(),
            ));
        };
        self.move_and_close(dy_m, dz_m)?;
        self.regrasp = Some([total[0] + dy_m, total[1] + dz_m]);
        Ok(())
    }

    /// The regrasp motion executed so far (the sum over [`Episode::regrasp`] and
    /// [`Episode::regrasp_again`]), hand frame, metres; `None` before any regrasp.
    pub fn regrasp_motion_m(&self) -> Option<[f64; 2]> {
        self.regrasp
    }

    /// Whether [`Episode::lift_and_shake`] has run.
    pub fn is_shaken(&self) -> bool {
        self.phase == Phase::Shaken
    }

    /// The two load cells' readings since the episode's reset (the streams of
    /// [`GraspRecord::loadcells`](crate::record::GraspRecord::loadcells)), times in episode
    /// seconds.
    pub fn loadcell_traces(&self) -> [Vec<ForceSample>; 2] {
        let t_start = self.t_start_s;
        self.cell.loadcell_streams().clone().map(|stream| {
            stream
                .into_iter()
                .filter(|s| s.t_s >= t_start)
                .map(|s| ForceSample {
                    t_s: s.t_s - t_start,
                    force_n: s.force_n,
                })
                .collect()
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::cell::CellConfig;
    use crate::episode::Episode;
    use crate::objects::ObjectLibrary;

    #[test]
    fn sequential_regrasps_add_up_and_need_a_first_regrasp() {
        let mut cfg = CellConfig::builtin().unwrap();
        cfg.noise.fixed_offset_m = Some(0.0);
        let lib = ObjectLibrary::builtin().unwrap();
        let mut ep = Episode::new(&cfg, lib.get("speed_stick").unwrap(), 9, 0).unwrap();
        assert!(
            ep.regrasp_again(0.006, 0.0).is_err(),
            "before grasp_initial"
        );
        ep.grasp_initial().unwrap();
        assert!(
            ep.regrasp_again(0.006, 0.0).is_err(),
            "before the first regrasp"
        );
        assert_eq!(ep.regrasp_motion_m(), None);
        ep.regrasp(0.006, 0.0).unwrap();
        let before = ep.grasp_pose();
        assert!(ep.regrasp_again(f64::NAN, 0.0).is_err());
        ep.regrasp_again(0.006, 0.0).unwrap();
        let after = ep.grasp_pose();
        let moved = (after.position_m[0] - before.position_m[0])
            .hypot(after.position_m[1] - before.position_m[1]);
        assert!((moved - 0.006).abs() < 1e-6, "moved {moved}");
        let total = ep.regrasp_motion_m().unwrap();
        assert!((total[0] - 0.012).abs() < 1e-12 && total[1] == 0.0);
        assert!(!ep.is_shaken());
        let outcome = ep.lift_and_shake().unwrap();
        assert!(ep.is_shaken());
        assert!(ep.regrasp_again(0.006, 0.0).is_err(), "after the shake");
        let traces = ep.loadcell_traces();
        let last = traces[0].last().unwrap().t_s;
        assert!(traces[0].iter().all(|s| s.t_s >= 0.0));
        assert!(last >= outcome.t0_s, "{last} < t0 {}", outcome.t0_s);
    }
}
