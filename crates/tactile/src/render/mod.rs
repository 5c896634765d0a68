//! GelSlim-like imprint rendering: gap field → elastic gel → RGB image.
//!
//! The simulator knows, for one pad, where the object is relative to the undeformed gel and how hard
//! the pad pushes on it (the measured normal force). This module turns that into the image the
//! sensor camera would see. It has three stages, each usable on its own:
//!
//! 1. **Gap field** ([`GapField`]): for every pixel `(u, v)` of the pad's grid, the distance in metres
//!    along the pad normal `+z_pad` from the undeformed gel surface to the object surface. Positive =
//!    a gap, `≤ 0` = the object is already inside the undeformed gel, `+∞` = the ray misses the
//!    object. Pixel `(u, v)` has its centre at `((u + 0.5 − W/2)·w_u/W, (v + 0.5 − H/2)·w_v/H, 0)` in
//!    the pad frame ([`SensorGeometry`](crate::SensorGeometry), `ARCHITECTURE.md`).
//!    [`GapField::from_ray_casts`] builds one from a ray-cast closure, so the simulator only has
//!    to supply ray casts.
//! 2. **Elastic layer** ([`GelModel::indentation`] → [`Indentation`]): the object is pressed into the
//!    gel by a rigid offset `δ` along `−z_pad`; the local indentation is
//!    `d(u, v) = min(max(0, δ − gap(u, v)), h)` (`h` the gel thickness) and the pressure a
//!    stiffening Winkler law `p(d) = (E/h)·d·(1 + s·d/h)`. `δ` is found by a safeguarded Newton iteration so that
//!    `Σ p·pixel_area` equals the measured normal force: a heavier squeeze gives a deeper,
//!    larger patch. `δ` is clamped to `h` (reported as [`ContactState::Saturated`]). The
//!    indentation is then smoothed by a Gaussian elastic spreading kernel so that edges are soft, as
//!    on a real gel.
//! 3. **Optics** ([`ImprintRenderer`]): the normals of the deformed gel surface are shaded by three
//!    coloured directional lights at grazing elevation (red, green and blue from azimuths 120°
//!    apart, as in GelSight/GelSlim) and added to the pad's no-contact background image (a smooth
//!    illumination gradient plus a little seeded texture); then seeded sensor noise is added.
//!    Where the gel is pressed, the weave of its fabric skin is printed into the surface first
//!    ([`skin`]), so that a flat face pressed over the whole gel shows too.
//!
//! Everything is deterministic: the same inputs and seeds give the same bytes (ChaCha8 streams).
//!
//! # Seeds
//!
//! A pad has a *pad seed* that fixes its background texture (the no-contact image, constant for the
//! life of the sensor), and every frame has a *frame seed* that fixes its sensor noise. The
//! simulator should build one [`ImprintRenderer`] per pad with that pad's seed (log
//! [`ImprintRenderer::background`] once as the pad's reference image for background subtraction) and
//! pass a frame seed derived from `(seed, object, index)` to each [`ImprintRenderer::render`]. The
//! one-call shortcut [`GelModel::render`] uses one seed for both.
//!
//! # Use from the simulator
//!
//! ```text
//! // once per pad (pad_seed e.g. derived from the run seed and the PadSide):
//! let renderer = ImprintRenderer::new(model.clone(), geometry, pad_seed)?;
//! log(renderer.background());                        // the pad's no-contact reference image
//! // per grasp, after closing:
//! let gap = GapField::from_ray_casts(&geometry, 2, |p_in_pad| {
//!     // start 5 mm behind the gel so that a penetrating object is still hit
//!     let origin_in_world = world_from_pad * (p_in_pad − 0.005·z_pad);
//!     cast(origin_in_world, world_from_pad.rotation · z_pad).map(|t| t − 0.005)
//! })?;
//! let indentation = renderer.indentation(&gap, pad_normal_force_n)?;  // state(), offset_m()
//! let image = renderer.render_indentation(&indentation, frame_seed)?;
//! ```
//!
//! Limits of the model: the whole measured force is attributed to the imaged area (an object
//! pressing partly outside the active area is pressed deeper into the visible part than in
//! reality); the layer is a Winkler foundation (no shear, no lateral coupling other than the
//! spreading kernel); the optics are Lambertian with directional lights (no shadows, no
//! inter-reflection, no perspective).
//!
//! # Example
//!
//! ```
//! use regrasp_tactile::render::{GapField, GelModel, ImprintRenderer};
//! use regrasp_tactile::SensorGeometry;
//!
//! let geometry = SensorGeometry::default();
//! // A sphere of radius 20 mm touching the gel at the pad centre, cast ray by ray.
//! let radius_m = 0.02;
//! let gap = GapField::from_ray_casts(&geometry, 1, |point_in_pad_m| {
//!     let r2 = point_in_pad_m[0].powi(2) + point_in_pad_m[1].powi(2);
//!     (r2 < radius_m * radius_m).then(|| radius_m - (radius_m * radius_m - r2).sqrt())
//! })
//! .unwrap();
//! let renderer = ImprintRenderer::new(GelModel::default(), geometry, 7).unwrap();
//! let indentation = renderer.indentation(&gap, 30.0).unwrap();
//! assert!(indentation.contact_px() > 100);
//! assert!((indentation.force_n() - 30.0).abs() < 0.03);
//! let image = renderer.render_indentation(&indentation, 42).unwrap();
//! assert_eq!(image.shape(), [96, 128, 3]);
//! ```

mod effects;
mod gap;
mod indentation;
mod model;
mod renderer;
pub mod skin;

pub use effects::SensorEffects;
pub use gap::GapField;
pub use indentation::{ContactState, Indentation};
pub use model::{GelLight, GelModel};
pub use renderer::ImprintRenderer;
