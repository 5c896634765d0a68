//! Tactile images for regrasp planning: sensor geometry, the paper's shift + mirror
//! transformation, the batched candidate kernel, preprocessing, contact centroids and the
//! GelSlim-like imprint renderer, and bounded PNG reading. No physics lives here.

pub mod batch;
pub mod contact;
mod error;
mod gather;
pub mod geometry;
mod image;
pub mod png;
pub mod preprocess;
pub mod render;
pub mod shift;

pub use batch::{candidate_batch, candidate_batch_into, CandidateBatch, PadImages};
pub use contact::{
    centering_motion, contact_centroid, contact_column_span, contact_magnitude, contact_map,
    ContactCentroid, ContactMap, ContactMask,
};
pub use error::TactileError;
pub use geometry::{PadSide, SensorGeometry};
pub use image::{Image, ImageView};
pub use preprocess::{preprocess, BackgroundMode, Preprocess};
pub use shift::{shift_mirror, DEFAULT_MIRROR_WIDTH_PX};
