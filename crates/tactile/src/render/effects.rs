//! What a real sensor's frames do that the simulator's do not: the press frame differs from its
//! background by more than the press.
//!
//! [`SensorEffects::apply`] turns a rendered press frame into what a real GelSight-family sensor
//! would record some time after its background frame: the whole frame multiplied by a smooth
//! per-channel gain field `G_c(p) = exposure · white_balance_c · drift(p) · vignetting(p)`, then
//! Gaussian noise, rounded and clamped to 8 bits. The background stays as recorded.
//!
//! * **exposure**: one gain for all channels (auto-exposure, LED brightness);
//! * **white balance**: one gain per channel;
//! * **drift**: `1 + a·f(x, y)`, `f` a sum of three plane waves of 0.25–0.75 cycles across the pad
//!   with seeded directions and phases, scaled so that `|f| ≤ 1` (LED warm-up, ambient light);
//! * **vignetting change**: `1 − c·(x̂² + ŷ²)/2`, `x̂, ŷ ∈ [−1, 1]` across the pad (the corners
//!   darken by `c` relative to the background's own vignetting);
//! * **noise**: Gaussian, `noise_std_dn` DN, Box–Muller on a ChaCha8 stream of `seed`.
//!
//! ```
//! use regrasp_tactile::render::SensorEffects;
//! use regrasp_tactile::Image;
//! let frame = Image::from_vec(2, 2, 3, vec![100; 12]).unwrap();
//! let brighter = SensorEffects { exposure_gain: 1.2, ..SensorEffects::none() };
//! assert!(brighter.apply(frame.view()).unwrap().as_bytes().iter().all(|&b| b == 120));
//! ```

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::{Image, ImageView, TactileError};

/// A real sensor's frame-to-background differences.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SensorEffects {
    /// Gain of every channel.
    pub exposure_gain: f64,
    /// Per-channel gains (the first three channels; others get 1).
    pub white_balance_gains: [f64; 3],
    /// Amplitude `a` of the smooth drift field `1 + a·f`, `|f| ≤ 1`.
    pub drift_amplitude: f64,
    /// Extra darkening of the corners relative to the centre, as a fraction.
    pub vignetting_change: f64,
    /// Standard deviation of the added Gaussian noise, DN.
    pub noise_std_dn: f64,
    /// Seed of the drift field's waves and of the noise.
    pub seed: u64,
}

impl SensorEffects {
    /// No effect: `apply` returns the frame.
    pub fn none() -> Self {
        Self {
            exposure_gain: 1.0,
            white_balance_gains: [1.0; 3],
            drift_amplitude: 0.0,
            vignetting_change: 0.0,
            noise_std_dn: 0.0,
            seed: 0,
        }
    }

    /// The catalogue the contact tests and `examples/contact_effects.rs` use, one effect at a
    /// time and all together: exposure ×1.25, white balance (0.88, 1.0, 1.14), drift ±12 %,
    /// vignetting change 25 %, noise 3 DN, and all of them at once (exposure ×0.85 there).
    pub fn catalogue(seed: u64) -> Vec<(&'static str, Self)> {
        let none = Self {
            seed,
            ..Self::none()
        };
        vec![
            ("none", none),
            (
                "exposure",
                Self {
                    exposure_gain: 1.25,
                    ..none
                },
            ),
            (
                "white balance",
                Self {
                    white_balance_gains: [0.88, 1.0, 1.14],
                    ..none
                },
            ),
            (
                "drift",
                Self {
                    drift_amplitude: 0.12,
                    ..none
                },
            ),
            (
                "vignetting",
                Self {
                    vignetting_change: 0.25,
                    ..none
                },
            ),
            (
                "noise",
                Self {
                    noise_std_dn: 3.0,
                    ..none
                },
            ),
            (
                "all",
                Self {
                    exposure_gain: 0.85,
                    white_balance_gains: [1.1, 0.95, 0.9],
                    drift_amplitude: 0.12,
                    vignetting_change: 0.25,
                    noise_std_dn: 3.0,
                    seed,
                },
            ),
        ]
    }

    /// The frame as the real sensor would record it.
    ///
    /// # Errors
    /// [`TactileError::InvalidParameter`] for a non-finite or negative gain, amplitude or noise.
    pub fn apply(&self, frame: ImageView<'_>) -> Result<Image, TactileError> {
        let gains = [
            self.exposure_gain,
            self.drift_amplitude,
            self.vignetting_change,
        ]
        .into_iter()
        .chain(self.white_balance_gains)
        .chain([self.noise_std_dn]);
        if gains.into_iter().any(|g| !(g.is_finite() && g >= 0.0)) {
            return Err(TactileError::InvalidParameter {
                name: "sensor effects",
                reason: format!("gains, amplitudes and noise must be finite and ≥ 0: {self:?}"),
            });
        }
        let [height, width, channels] = frame.shape();
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        // Three plane waves: (cycles along u, cycles along v, phase).
        let waves: Vec<[f64; 3]> = (0..3)
            .map(|_| {
                let cycles = 0.25 + 0.5 * unit(&mut rng);
                let direction = std::f64::consts::TAU * unit(&mut rng);
                let phase = std::f64::consts::TAU * unit(&mut rng);
                [cycles * direction.cos(), cycles * direction.sin(), phase]
            })
            .collect();
        let mut out = Vec::with_capacity(frame.as_bytes().len());
        for v in 0..height {
            let y = (v as f64 + 0.5) / height.max(1) as f64;
            for u in 0..width {
                let x = (u as f64 + 0.5) / width.max(1) as f64;
                let f = waves
                    .iter()
                    .map(|[cu, cv, phase]| {
                        (std::f64::consts::TAU * (cu * x + cv * y) + phase).cos() / 3.0
                    })
                    .sum::<f64>();
                let (xn, yn) = (2.0 * x - 1.0, 2.0 * y - 1.0);
                let spatial = (1.0 + self.drift_amplitude * f)
                    * (1.0 - self.vignetting_change * (xn * xn + yn * yn) / 2.0);
                for c in 0..channels {
                    let wb = self.white_balance_gains.get(c).copied().unwrap_or(1.0);
                    let value = f64::from(frame.get(v, u, c)) * self.exposure_gain * wb * spatial;
                    let noise = if self.noise_std_dn > 0.0 {
                        self.noise_std_dn * gaussian(&mut rng)
                    } else {
                        0.0
                    };
                    out.push((value + noise).round().clamp(0.0, 255.0) as u8);
                }
            }
        }
        Image::from_vec(height, width, channels, out)
    }
}

/// Uniform on `[0, 1)` from 53 bits.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// A standard normal draw (Box–Muller).
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1 = 1.0 - unit(rng); // (0, 1]
    let u2 = unit(rng);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
