//! Parameters of the elastic layer and the optics, with documented physical defaults.

use crate::TactileError;

/// One directional light of the sensor (inside the finger, shining on the gel at a grazing angle).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GelLight {
    /// Direction the light comes from, in the pad's `x`–`y` plane, measured from `+x_pad` (image
    /// `+u`) towards `+y_pad` (image `+v`), in radians.
    pub azimuth_rad: f64,
    /// Elevation of the light above the gel plane, in radians (GelSlim: grazing, 10°–30°).
    pub elevation_rad: f64,
    /// Change of each RGB channel, in 8-bit digital numbers (DN), per unit change of the Lambertian
    /// term `n·l` relative to the flat gel. Also the light's colour in the background gradient.
    pub colour_dn: [f64; 3],
}

/// Elastic layer and optics of a GelSlim-like sensor. Deserialises from JSON with every field
/// optional (missing fields take the defaults below); unknown fields are rejected.
///
/// Defaults (GelSlim, Donlon et al. 2018, order of magnitude): a 3 mm silicone layer with an
/// effective (Winkler) modulus of 0.5 MPa, i.e. a foundation stiffness `E/h` ≈ 1.7·10⁸ Pa/m. With
/// these, at 30 N a 20 mm-radius sphere leaves a patch about 15 mm across (≈ 1.3 mm deep), a
/// 20 mm-radius cylinder lying along the columns a band about 10 mm wide across the whole pad, and a
/// flat face covering half the pad sinks ≈ 0.4 mm in.
///
/// ```
/// use regrasp_tactile::render::GelModel;
/// let m: GelModel = serde_json::from_str(r#"{ "thickness_m": 0.002 }"#).unwrap();
/// assert_eq!(m.thickness_m, 0.002);
/// assert_eq!(m.effective_modulus_pa, GelModel::default().effective_modulus_pa);
/// m.validate().unwrap();
/// ```
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GelModel {
    /// Thickness `h` of the elastic layer, metres. The rigid offset `δ` and every local indentation
    /// are clamped to it. Default 3 mm (GelSlim gels are 2–4 mm).
    pub thickness_m: f64,
    /// Effective Young's modulus `E` of the layer seen as a Winkler foundation, pascals: the
    /// pressure at small indentation `d` is `E·d/h`. Default 0.5 MPa.
    pub effective_modulus_pa: f64,
    /// Dimensionless stiffening `s` of the law `p(d) = (E/h)·d·(1 + s·d/h)`: the gel gets stiffer as
    /// it is squeezed thin. 0 is linear. Default 1.
    pub stiffening: f64,
    /// Standard deviation of the Gaussian elastic spreading kernel applied to the indentation,
    /// metres: soft edges as on a real gel (a membrane bends over about its thickness). 0 turns it
    /// off. Default 0.6 mm.
    pub spread_sigma_m: f64,
    /// The three lights. Default: red from 0°, green from 120°, blue from 240°, all at 20° elevation.
    pub lights: [GelLight; 3],
    /// Mean RGB of the no-contact image, DN. Default `[110, 120, 130]`.
    pub base_rgb_dn: [f64; 3],
    /// Illumination gradient: each light brightens the background on its side of the pad by
    /// `illumination_gradient · colour_dn` at the edge (and darkens the opposite edge by as much).
    /// Default 0.12.
    pub illumination_gradient: f64,
    /// Darkening of the pad corners relative to the centre (vignetting), DN. Default 12.
    pub vignetting_dn: f64,
    /// Amplitude of the smooth seeded background texture (uneven coating), DN. Default 3.
    pub texture_dn: f64,
    /// Size of the cells of the smooth texture, metres; at least the pixel pitch. Default 1.5 mm.
    pub texture_cell_m: f64,
    /// Amplitude of the fixed per-pixel grain of the background (pigment), DN. Default 1.
    pub grain_dn: f64,
    /// Standard deviation of the per-frame sensor noise, DN (approximately Gaussian: a sum of four
    /// uniform bytes). 0 turns it off. Default 1.
    pub noise_std_dn: f64,
    /// Amplitude `a` of the fabric weave printed into the coating where the gel is pressed
    /// (`render::skin`), metres: what makes a flat face pressed over the whole gel visible.
    /// 0 turns the skin off (a bare gel: such a contact images as the background). Default
    /// 40 µm (a woven fabric of threads about 0.1–0.2 mm thick).
    pub skin_relief_m: f64,
    /// Pitch `P` of the weave, metres; at least two pixel pitches when the relief is on.
    /// Default 1 mm.
    pub skin_pitch_m: f64,
    /// Pressure at which the weave is 63 % printed (`m(p) = 1 − exp(−p/p_s)`), pascals.
    /// Default 20 kPa (about half the mean pressure of 30 N spread over the whole pad).
    pub skin_saturation_pa: f64,
}

impl Default for GelModel {
    fn default() -> Self {
        let elevation_rad = 20f64.to_radians();
        let gain = 170.0;
        Self {
            thickness_m: 0.003,
            effective_modulus_pa: 0.5e6,
            stiffening: 1.0,
            spread_sigma_m: 0.0006,
            lights: [
                GelLight {
                    azimuth_rad: 0.0,
                    elevation_rad,
                    colour_dn: [gain, 0.0, 0.0],
                },
                GelLight {
                    azimuth_rad: 120f64.to_radians(),
                    elevation_rad,
                    colour_dn: [0.0, gain, 0.0],
                },
                GelLight {
                    azimuth_rad: 240f64.to_radians(),
                    elevation_rad,
                    colour_dn: [0.0, 0.0, gain],
                },
            ],
            base_rgb_dn: [110.0, 120.0, 130.0],
            illumination_gradient: 0.12,
            vignetting_dn: 12.0,
            texture_dn: 3.0,
            texture_cell_m: 0.0015,
            grain_dn: 1.0,
            noise_std_dn: 1.0,
            skin_relief_m: 40e-6,
            skin_pitch_m: 1e-3,
            skin_saturation_pa: 20e3,
        }
    }
}

impl GelModel {
    /// The pressure (Pa) of the layer at local indentation `d_m` (metres, clamped to `[0, h]`).
    ///
    /// ```
    /// use regrasp_tactile::render::GelModel;
    /// let m = GelModel::default();
    /// assert_eq!(m.pressure_pa(0.0), 0.0);
    /// assert!(m.pressure_pa(0.002) > 2.0 * m.pressure_pa(0.001));
    /// ```
    pub fn pressure_pa(&self, d_m: f64) -> f64 {
        let d = d_m.clamp(0.0, self.thickness_m);
        self.effective_modulus_pa / self.thickness_m
            * d
            * (1.0 + self.stiffening * d / self.thickness_m)
    }

    /// Puts the fabric skin on (the default relief, [`GelModel::default`]'s) or takes it off (a
    /// bare gel, relief 0): `--gel-skin fabric|none`.
    ///
    /// ```
    /// use regrasp_tactile::render::GelModel;
    /// let mut m = GelModel::default();
    /// m.set_skin(false);
    /// assert_eq!(m.skin_relief_m, 0.0);
    /// m.set_skin(true);
    /// assert_eq!(m, GelModel::default());
    /// ```
    pub fn set_skin(&mut self, on: bool) {
        self.skin_relief_m = if on {
            Self::default().skin_relief_m
        } else {
            0.0
        };
    }

    /// Checks every parameter (finite, positive where it must be).
    ///
    /// # Errors
    /// [`TactileError::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<(), TactileError> {
        let bad = |name: &'static str, reason: String| {
            Err(TactileError::InvalidParameter { name, reason })
        };
        let positive = [
            ("thickness_m", self.thickness_m),
            ("effective_modulus_pa", self.effective_modulus_pa),
            ("texture_cell_m", self.texture_cell_m),
            ("skin_pitch_m", self.skin_pitch_m),
            ("skin_saturation_pa", self.skin_saturation_pa),
        ];
        for (name, x) in positive {
            if !(x.is_finite() && x > 0.0) {
                return bad(name, format!("{x} must be positive and finite"));
            }
        }
        let non_negative = [
            ("stiffening", self.stiffening),
            ("spread_sigma_m", self.spread_sigma_m),
            ("illumination_gradient", self.illumination_gradient),
            ("vignetting_dn", self.vignetting_dn),
            ("texture_dn", self.texture_dn),
            ("grain_dn", self.grain_dn),
            ("noise_std_dn", self.noise_std_dn),
            ("skin_relief_m", self.skin_relief_m),
        ];
        for (name, x) in non_negative {
            if !(x.is_finite() && x >= 0.0) {
                return bad(name, format!("{x} must be non-negative and finite"));
            }
        }
        if !self.base_rgb_dn.iter().all(|x| x.is_finite()) {
            return bad(
                "base_rgb_dn",
                format!("{:?} must be finite", self.base_rgb_dn),
            );
        }
        for light in &self.lights {
            let finite =
                light.azimuth_rad.is_finite() && light.colour_dn.iter().all(|c| c.is_finite());
            if !finite {
                return bad("lights", format!("{light:?} has a non-finite value"));
            }
            if !(light.elevation_rad > 0.0 && light.elevation_rad < std::f64::consts::FRAC_PI_2) {
                return bad(
                    "lights.elevation_rad",
                    format!("{} must be in (0, π/2)", light.elevation_rad),
                );
            }
        }
        Ok(())
    }
}
