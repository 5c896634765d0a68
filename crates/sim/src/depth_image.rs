//! [`DepthImage`]: the depth camera's picture, as the camera renders it and the log stores it
//! (a module of its own so that the record types need not import the camera and its cell).

/// A depth image: distance along the optical axis per pixel (metres), `NaN` where nothing was hit.
///
/// Two images are equal when their sizes and every depth's bits are (so `NaN` pixels compare
/// equal: an image read back from a log equals the one written).
#[derive(Clone, Debug)]
pub struct DepthImage {
    /// Width and height, pixels.
    pub size_px: [usize; 2],
    /// Row-major depths, metres.
    pub depth_m: Vec<f32>,
}

impl PartialEq for DepthImage {
    fn eq(&self, other: &Self) -> bool {
        self.size_px == other.size_px
            && self.depth_m.len() == other.depth_m.len()
            && self
                .depth_m
                .iter()
                .zip(&other.depth_m)
                .all(|(a, b)| a.to_bits() == b.to_bits())
    }
}

impl DepthImage {
    /// The depth image of `32FC1` rows: `height` rows of `step` bytes, each starting with
    /// `width` 4-byte floats (metres) in the given byte order, as `foxglove.RawImage` and
    /// `sensor_msgs/Image` carry them.
    ///
    /// # Errors
    /// A one-line description: a zero size, a step shorter than a row, or fewer than
    /// `step × height` bytes.
    ///
    /// ```
    /// use regrasp_sim::depth_image::DepthImage;
    /// let data: Vec<u8> = [0.5f32, 0.7].iter().flat_map(|v| v.to_le_bytes()).collect();
    /// let d = DepthImage::from_32fc1_rows(2, 1, 8, &data, false).unwrap();
    /// assert_eq!((d.size_px, d.depth_m), ([2, 1], vec![0.5, 0.7]));
    /// assert!(DepthImage::from_32fc1_rows(3, 1, 8, &data, false).is_err());
    /// ```
    pub fn from_32fc1_rows(
        width: usize,
        height: usize,
        step: usize,
        data: &[u8],
        big_endian: bool,
    ) -> Result<Self, String> {
        let (w, h) = (width, height);
        if w == 0 || h == 0 || step < 4 * w || data.len() < step * h {
            return Err(format!(
                "{w}x{h} 32FC1 image with step {step} needs {} bytes, has {}",
                step * h,
                data.len()
            ));
        }
        let mut depth_m = Vec::with_capacity(w * h);
        for row in data.chunks(step).take(h) {
            depth_m.extend(row[..4 * w].chunks_exact(4).map(|b| {
                let b = [b[0], b[1], b[2], b[3]];
                if big_endian {
                    f32::from_be_bytes(b)
                } else {
                    f32::from_le_bytes(b)
                }
            }));
        }
        Ok(Self {
            size_px: [w, h],
            depth_m,
        })
    }
}
