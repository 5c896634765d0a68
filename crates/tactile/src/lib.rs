//! Tactile images for regrasp planning: sensor geometry, the paper's shift + mirror
//! transformation, the batched candidate kernel, preprocessing, contact centroids and the
//! GelSlim-like imprint renderer. No physics lives here.

mod error;
pub mod geometry;
mod image;

pub use error::TactileError;
pub use geometry::{PadSide, SensorGeometry};
pub use image::Image;
