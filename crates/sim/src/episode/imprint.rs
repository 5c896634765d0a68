//! The imprint side of an episode: closing the fingers with the grip force, the pads' opening,
//! the gap fields and the two rendered imprints.

use rand::RngCore;
use regrasp_tactile::render::GapField;

use super::Episode;
use crate::cell::FingerCommand;
use crate::gap::gap_field_for;
use crate::record::ImprintPair;
use crate::SimError;

impl Episode {
    /// Closes with the grip force, waits for the fingers to come to rest, renders the imprints.
    pub(super) fn close_and_capture(&mut self) -> Result<(), SimError> {
        let cfg = self.cell.config().clone();
        self.cell
            .command_fingers(FingerCommand::Squeeze(cfg.grip_force_n));
        let dt = cfg.dt_s;
        let mut still = 0usize;
        let mut prev = self.cell.finger_positions_m();
        let max_steps = (1.0 / dt) as usize;
        for i in 0..max_steps {
            self.cell.step();
            let q = self.cell.finger_positions_m();
            let moving = (0..2).any(|k| (q[k] - prev[k]).abs() / dt > 0.002);
            prev = q;
            still = if moving { 0 } else { still + 1 };
            if i as f64 * dt > 0.15 && still as f64 * dt >= 0.08 {
                break;
            }
        }
        self.capture()
    }

    /// The pads' opening now: pad frame to pad frame (the gel surfaces) along `x_hand`, metres.
    pub(super) fn pad_opening_m(&self) -> f64 {
        let world_from_hand = crate::cell::hand_pose_to_pose(&self.cell.hand_pose());
        let x_hand = world_from_hand.rotation * rapier3d::math::Vector::X;
        let [left, right] = [0, 1].map(|k| self.cell.world_from_pad(k).translation);
        f64::from((right - left).dot(x_hand))
    }

    /// Renders both imprints from the current physics state.
    fn capture(&mut self) -> Result<(), SimError> {
        let forces = self.cell.pad_normal_forces_n();
        let frame_seeds = [self.rng.next_u64(), self.rng.next_u64()];
        let (left, right) = {
            let g = [self.gap_field(0)?, self.gap_field(1)?];
            (
                self.renderers[0].render(&g[0], forces[0], frame_seeds[0])?,
                self.renderers[1].render(&g[1], forces[1], frame_seeds[1])?,
            )
        };
        self.pad_forces_n = forces;
        self.imprints = Some(ImprintPair {
            left,
            right,
            captured_t_s: self.cell.time_s() - self.t_start_s,
        });
        Ok(())
    }

    /// The gap field of pad `k` against the object's colliders (parry ray casts in the pad frame).
    pub fn gap_field(&self, k: usize) -> Result<GapField, SimError> {
        let cfg = self.cell.config();
        let geometry = cfg.gripper.sensor.geometry;
        let Some((_, collider)) = self.cell.object_handles() else {
            return Ok(GapField::no_contact(&geometry));
        };
        let c = &self.cell.world.colliders[collider];
        let world_from_collider = *c.position();
        let world_from_pad = self.cell.world_from_pad(k);
        let pad_from_collider = world_from_pad.inverse() * world_from_collider;
        // The object's collider is its compound in the object frame; the ray mesh is the same
        // surface, triangulated.
        let shape: &dyn rapier3d::parry::shape::Shape = match &self.object.ray_mesh {
            Some(mesh) => mesh.as_ref(),
            None => c.shape(),
        };
        Ok(gap_field_for(
            shape,
            &pad_from_collider,
            &geometry,
            cfg.gap_stride_px,
        )?)
    }
}
