//! A minimal owned 8-bit image, rows × columns × channels, row-major (HWC).

use crate::TactileError;

/// An owned 8-bit image in HWC layout (rows, columns, channels), the layout of `foxglove.RawImage`
/// `rgb8` and of numpy arrays `[H, W, C]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    height_px: usize,
    width_px: usize,
    channels: usize,
    data: Vec<u8>,
}

impl Image {
    /// A black image of the given shape.
    pub fn zeros(height_px: usize, width_px: usize, channels: usize) -> Self {
        Self {
            height_px,
            width_px,
            channels,
            data: vec![0; height_px * width_px * channels],
        }
    }

    /// Wraps an HWC buffer, checking its length.
    ///
    /// ```
    /// let img = regrasp_tactile::Image::from_vec(2, 3, 1, vec![0; 6]).unwrap();
    /// assert_eq!(img.shape(), [2, 3, 1]);
    /// ```
    pub fn from_vec(
        height_px: usize,
        width_px: usize,
        channels: usize,
        data: Vec<u8>,
    ) -> Result<Self, TactileError> {
        // One shape check for owned and borrowed images.
        ImageView::new(height_px, width_px, channels, &data)?;
        Ok(Self {
            height_px,
            width_px,
            channels,
            data,
        })
    }

    /// Rows.
    pub fn height_px(&self) -> usize {
        self.height_px
    }

    /// Columns.
    pub fn width_px(&self) -> usize {
        self.width_px
    }

    /// Channels (3 for RGB).
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// `[height, width, channels]`.
    pub fn shape(&self) -> [usize; 3] {
        [self.height_px, self.width_px, self.channels]
    }

    /// The HWC bytes.
    pub fn as_bytes(&self) -> &[u8] {
        &self.data
    }

    /// The HWC bytes, mutable.
    pub fn as_bytes_mut(&mut self) -> &mut [u8] {
        &mut self.data
    }

    /// Consumes the image, returning its HWC bytes.
    pub fn into_vec(self) -> Vec<u8> {
        self.data
    }

    /// The value at row `v`, column `u`, channel `c`.
    ///
    /// # Panics
    /// If the index is out of bounds.
    pub fn get(&self, v: usize, u: usize, c: usize) -> u8 {
        self.data[(v * self.width_px + u) * self.channels + c]
    }

    /// A borrowed view of this image, the input type of the kernels.
    pub fn view(&self) -> ImageView<'_> {
        ImageView {
            height_px: self.height_px,
            width_px: self.width_px,
            channels: self.channels,
            data: &self.data,
        }
    }
}

/// A borrowed 8-bit HWC image: the kernels' input, so that callers holding a buffer they do not
/// own (a numpy array, an MCAP message) need not copy it.
///
/// ```
/// let bytes = [0u8, 10, 20, 30, 40, 50];
/// let view = regrasp_tactile::ImageView::new(2, 3, 1, &bytes).unwrap();
/// assert_eq!(view.get(1, 2, 0), 50);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageView<'a> {
    height_px: usize,
    width_px: usize,
    channels: usize,
    data: &'a [u8],
}

impl<'a> ImageView<'a> {
    /// Wraps an HWC buffer, checking its length.
    pub fn new(
        height_px: usize,
        width_px: usize,
        channels: usize,
        data: &'a [u8],
    ) -> Result<Self, TactileError> {
        let expected = height_px * width_px * channels;
        if data.len() != expected {
            return Err(TactileError::BufferSize {
                height_px,
                width_px,
                channels,
                expected,
                actual: data.len(),
            });
        }
        Ok(Self {
            height_px,
            width_px,
            channels,
            data,
        })
    }

    /// Rows.
    pub fn height_px(&self) -> usize {
        self.height_px
    }

    /// Columns.
    pub fn width_px(&self) -> usize {
        self.width_px
    }

    /// Channels (3 for RGB).
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// `[height, width, channels]`.
    pub fn shape(&self) -> [usize; 3] {
        [self.height_px, self.width_px, self.channels]
    }

    /// The HWC bytes.
    pub fn as_bytes(&self) -> &'a [u8] {
        self.data
    }

    /// The value at row `v`, column `u`, channel `c`.
    ///
    /// # Panics
    /// If the index is out of bounds.
    pub fn get(&self, v: usize, u: usize, c: usize) -> u8 {
        self.data[(v * self.width_px + u) * self.channels + c]
    }

    /// Copies the view into an owned [`Image`].
    pub fn to_image(&self) -> Image {
        Image {
            height_px: self.height_px,
            width_px: self.width_px,
            channels: self.channels,
            data: self.data.to_vec(),
        }
    }
}

impl<'a> From<&'a Image> for ImageView<'a> {
    fn from(image: &'a Image) -> Self {
        image.view()
    }
}
