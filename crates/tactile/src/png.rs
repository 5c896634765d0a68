//! Imprint images from PNG files (real sensor images of any resolution, or exported imprints),
//! decoded within bounds.
//!
//! A PNG's header states its size before any pixel is read, so a damaged or hostile file of a
//! few bytes can ask the decoder for gigabytes. [`read_png`] refuses images wider or taller than
//! [`MAX_SIDE_PX`] and decodes with an allocation limit of [`MAX_DECODE_BYTES`] (the `image`
//! crate's [`Limits`](::image::Limits)), so that every file gives an image or one error line
//! naming it, within bounded memory.
//!
//! ```
//! let dir = std::env::temp_dir().join(format!("regrasp_png_doc_{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let path = dir.join("missing.png");
//! let err = regrasp_tactile::png::read_png(&path).unwrap_err().to_string();
//! assert!(err.contains("missing.png") && err.contains("cannot open"));
//! ```

use std::path::Path;

use crate::{Image, TactileError};

/// The largest width or height of an image [`read_png`] decodes, pixels (a 64-megapixel sensor
/// image fits; tactile sensors have a few hundred pixels per side).
pub const MAX_SIDE_PX: u32 = 8192;

/// The most the decoder may allocate for one image, bytes: an 8-bit RGB image of
/// [`MAX_SIDE_PX`]² fits, a 16-bit RGBA one does not.
pub const MAX_DECODE_BYTES: u64 = 256 << 20;

/// The decoding limits of [`read_png`].
pub fn decode_limits() -> ::image::Limits {
    let mut limits = ::image::Limits::default();
    limits.max_image_width = Some(MAX_SIDE_PX);
    limits.max_image_height = Some(MAX_SIDE_PX);
    limits.max_alloc = Some(MAX_DECODE_BYTES);
    limits
}

/// Reads a PNG (any bit depth or colour type the decoder knows) as an 8-bit RGB [`Image`].
///
/// # Errors
/// [`TactileError::ImageFile`] naming the file: it cannot be opened, is not a PNG, is damaged
/// or truncated, or exceeds [`MAX_SIDE_PX`] / [`MAX_DECODE_BYTES`].
pub fn read_png(path: &Path) -> Result<Image, TactileError> {
    let fail = |reason: String| TactileError::ImageFile {
        path: path.to_path_buf(),
        reason: one_line(&reason),
    };
    let mut reader = ::image::ImageReader::open(path)
        .map_err(|e| fail(format!("cannot open: {e}")))?
        .with_guessed_format()
        .map_err(|e| fail(format!("cannot read: {e}")))?;
    reader.limits(decode_limits());
    let decoded = reader
        .decode()
        .map_err(|e| fail(format!("not a readable PNG image: {e}")))?
        .into_rgb8();
    let (w, h) = decoded.dimensions();
    Image::from_vec(h as usize, w as usize, 3, decoded.into_raw())
        .map_err(|e| fail(format!("bad image buffer: {e}")))
}

/// `text` with each run of whitespace (newlines included) made one space.
fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}
