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
