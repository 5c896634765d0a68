//! The planner's input: the two imprints of one grasp, with their optional backgrounds.

use regrasp_tactile::{Image, PadSide};

use crate::PlannerError;

/// The two imprints of a grasp (sensor resolution, HWC `u8`), with optional no-contact
/// background references for background subtraction.
#[derive(Clone, Copy, Debug)]
pub struct GraspImprints<'a> {
    /// Left pad imprint.
    pub left: &'a Image,
    /// Right pad imprint.
    pub right: &'a Image,
    /// Left pad background (no contact), if known.
    pub background_left: Option<&'a Image>,
    /// Right pad background (no contact), if known.
    pub background_right: Option<&'a Image>,
}

impl<'a> GraspImprints<'a> {
    /// Imprints without backgrounds.
    pub fn new(left: &'a Image, right: &'a Image) -> Self {
        Self {
            left,
            right,
            background_left: None,
            background_right: None,
        }
    }

    /// Adds the two background references.
    pub fn with_backgrounds(mut self, left: &'a Image, right: &'a Image) -> Self {
        self.background_left = Some(left);
        self.background_right = Some(right);
        self
    }

    /// Checks that all images share one shape and that backgrounds come in pairs.
    pub fn validate(&self) -> Result<(), PlannerError> {
        let shape = self.left.shape();
        for other in [
            Some(self.right),
            self.background_left,
            self.background_right,
        ]
        .into_iter()
        .flatten()
        {
            if other.shape() != shape {
                return Err(
                    regrasp_tactile::TactileError::ShapeMismatch(shape, other.shape()).into(),
                );
            }
        }
        if self.background_left.is_some() != self.background_right.is_some() {
            return Err(PlannerError::InvalidParameter {
                name: "background",
                reason: "give both backgrounds or neither".into(),
            });
        }
        Ok(())
    }

    /// Pad `pad`'s imprint.
    pub fn image(&self, pad: PadSide) -> &'a Image {
        match pad {
            PadSide::Left => self.left,
            PadSide::Right => self.right,
        }
    }

    /// Pad `pad`'s no-contact background, if given.
    pub fn background(&self, pad: PadSide) -> Option<&'a Image> {
        match pad {
            PadSide::Left => self.background_left,
            PadSide::Right => self.background_right,
        }
    }
}
