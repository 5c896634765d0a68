//! The crate's one error type.

/// Everything that can go wrong in the tactile kernels.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TactileError {
    /// An image buffer does not match its declared shape.
    #[error(
        "image buffer has {actual} bytes, but {height_px}x{width_px}x{channels} needs {expected}"
    )]
    BufferSize {
        /// Declared rows.
        height_px: usize,
        /// Declared columns.
        width_px: usize,
        /// Declared channels.
        channels: usize,
        /// Bytes the shape needs.
        expected: usize,
        /// Bytes given.
        actual: usize,
    },
    /// An image file cannot be opened or decoded (see [`crate::png`]).
    #[error("{}: {reason}", path.display())]
    ImageFile {
        /// The file.
        path: std::path::PathBuf,
        /// What went wrong, one line.
        reason: String,
    },
    /// Two images that must share a shape do not.
    #[error("image shapes differ: {0:?} vs {1:?}")]
    ShapeMismatch([usize; 3], [usize; 3]),
    /// A parameter is outside its valid range (NaN, non-positive size, ...).
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A shift moves the whole image out of view, so nothing is left to mirror from.
    #[error(
        "a shift of {shift_px} px along the {axis} axis leaves no content in an image {len_px} px \
         wide along that axis"
    )]
    NoContentLeft {
        /// `"column"` (u, dx) or `"row"` (v, dy).
        axis: &'static str,
        /// The requested shift, in pixels.
        shift_px: i64,
        /// The image's extent along that axis, in pixels.
        len_px: usize,
    },
    /// An output buffer handed to a kernel has the wrong length.
    #[error("output buffer has {actual} floats, but the result needs {expected}")]
    OutputSize {
        /// Floats the result needs.
        expected: usize,
        /// Floats given.
        actual: usize,
    },
}
