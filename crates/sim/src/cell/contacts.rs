//! What touches what in the cell, and the forces between them: the pads' normal forces and
//! soft-contact state, and the contact tests the episode's detectors use (object on a pad, on
//! the gripper, on the bin; the gripper on the bin). All read the last step's contact impulses.

use rapier3d::prelude::*;

use super::Cell;
use crate::pad_contact::PressurePatch;
use crate::soft_pads::SoftPads;

impl Cell {
    /// Normal force on each pad from its contacts with the object (along the pad normal), newtons.
    pub fn pad_normal_forces_n(&self) -> [f64; 2] {
        let Some((_, obj)) = self.object else {
            return [0.0; 2];
        };
        let dt = self.cfg.dt_s;
        let hand_rot = self.world.bodies[self.hand].position().rotation;
        std::array::from_fn(|k| {
            let Some(pair) = self.world.contact_pair(self.pads[k], obj) else {
                return 0.0;
            };
            let normal = hand_rot * self.cfg.gripper.fingers[k].closing_axis_in_hand;
            // Only the points the solver used in the last step: a manifold keeps more points
            // than its (at most 4) solver contacts, and the others hold the impulse of an
            // earlier step (`ContactPair::total_impulse` sums them too: a cylinder's cap read
            // 6.9 N on one pad and 5.0 N on the other under a 5 N squeeze). And the manifolds
            // the solver saw: with several manifolds (a compound object) rapier clusters them
            // and solves the clusters, leaving the plain manifolds without solver contacts
            // (reading those gave 0 N on air_freshener's pads under a 30 N squeeze).
            let mut impulse = 0.0_f64;
            for m in pair.solver_manifolds() {
                let mut seen = [usize::MAX; 8];
                for (i, sc) in m.data.solver_contacts.iter().enumerate() {
                    let id = sc.contact_indices()[0] as usize;
                    if seen.contains(&id) {
                        continue;
                    }
                    if let Some(slot) = seen.get_mut(i) {
                        *slot = id;
                    }
                    if let Some(p) = m.points.get(id) {
                        impulse += p.data.impulse as f64 * m.data.normal.dot(normal) as f64;
                    }
                }
            }
            impulse.abs() / dt
        })
    }

    /// Pad `k`'s pressure patch in the last step (soft pad contact, pad touching the object):
    /// the centroid, torsion lever and limits its friction was computed from.
    pub fn pad_patch(&self, k: usize) -> Option<PressurePatch> {
        self.soft.as_ref().and_then(|s| s.patch(k))
    }

    /// The pads' soft friction in the last step: the load the friction joint carried and its
    /// limits, each `[along x_pad, along y_pad, twist about the gel normal]` (N, N, N·m), summed
    /// over both pads in the left pad's axes when both touch; `None` with the rigid pad contact.
    pub fn pad_friction(&self) -> Option<([f64; 3], [f64; 3])> {
        self.soft.as_ref().map(SoftPads::friction)
    }

    /// The combined gel–object friction coefficient of the soft pad contact (`None` when rigid
    /// or without an object).
    pub fn pad_friction_coefficient(&self) -> Option<f64> {
        self.soft
            .as_ref()
            .filter(|_| self.object.is_some())
            .map(|s| s.mu())
    }

    /// Whether the object touches pad `k` (an active contact).
    pub fn object_touches_pad(&self, k: usize) -> bool {
        let Some((_, obj)) = self.object else {
            return false;
        };
        self.pair_touches(self.pads[k], obj)
    }

    /// Whether the object touches any part of the gripper.
    pub fn object_touches_gripper(&self) -> bool {
        let Some((_, obj)) = self.object else {
            return false;
        };
        self.finger_colliders
            .iter()
            .flatten()
            .chain(&self.palm)
            .any(|&c| self.pair_touches(c, obj))
    }

    /// Whether the object touches the bin.
    pub fn object_touches_bin(&self) -> bool {
        let Some((_, obj)) = self.object else {
            return false;
        };
        self.bin_colliders
            .iter()
            .any(|&c| self.pair_touches(c, obj))
    }

    /// Two colliders touch when their contacts carried an impulse in the last step (speculative
    /// and recycled contacts carry none).
    fn pair_touches(&self, a: ColliderHandle, b: ColliderHandle) -> bool {
        self.world
            .contact_pair(a, b)
            .is_some_and(|p| p.total_impulse_magnitude() > 1e-6)
    }

    /// Magnitude of the contact force between the object and the bin, newtons (from the contact
    /// impulses, not from the load cells).
    pub fn object_bin_force_n(&self) -> f64 {
        let Some((_, obj)) = self.object else {
            return 0.0;
        };
        let dt = self.cfg.dt_s;
        self.bin_colliders
            .iter()
            .filter_map(|&c| self.world.contact_pair(c, obj))
            .map(|p| p.total_impulse_magnitude() as f64 / dt)
            .sum()
    }

    /// Whether the gripper (fingers or palm) touches the bin.
    pub fn gripper_touches_bin(&self) -> bool {
        self.bin_colliders.iter().any(|&b| {
            self.finger_colliders
                .iter()
                .flatten()
                .chain(&self.palm)
                .any(|&c| self.pair_touches(c, b))
        })
    }
}
