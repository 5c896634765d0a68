//! Sensor geometry: image resolution, active area, and the paper's linear hand ↔ pixel map per pad.
//!
//! See `ARCHITECTURE.md` ("Frames and naming") for the pad orientation convention.

/// Which finger a pad sits on. The left finger is at −x of the hand frame, the right at +x.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PadSide {
    /// The pad on the finger at −x_hand (gel facing +x_hand).
    Left,
    /// The pad on the finger at +x_hand (gel facing −x_hand).
    Right,
}

/// Resolution and active-area size of one GelSlim-like sensor (both pads share it).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SensorGeometry {
    /// Image rows (v, along −z_hand) and columns (u, along ±y_hand), in pixels.
    pub resolution_px: [usize; 2],
    /// Physical extent of the imaged gel along rows and columns, in metres.
    pub active_area_m: [f64; 2],
}

impl Default for SensorGeometry {
    /// 96 × 128 px over 24 × 32 mm: 0.25 mm per pixel.
    fn default() -> Self {
        Self {
            resolution_px: [96, 128],
            active_area_m: [0.024, 0.032],
        }
    }
}
