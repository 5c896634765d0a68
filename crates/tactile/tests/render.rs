//! Behaviour of the imprint renderer: force balance, patch size and position, background, seeds,
//! errors, the ray-cast helper.

use std::cell::Cell;

use regrasp_tactile::render::{ContactState, GapField, GelModel, ImprintRenderer, Indentation};
use regrasp_tactile::{Image, SensorGeometry, TactileError};

const PAD_SEED: u64 = 11;
const FRAME_SEED: u64 = 23;

/// A sphere of radius `radius_m` centred over `centre_in_pad_m`, its apex `apex_gap_m` from the gel.
fn sphere(
    geometry: &SensorGeometry,
    centre_in_pad_m: [f64; 2],
    radius_m: f64,
    apex_gap_m: f64,
) -> GapField {
    GapField::from_ray_casts(geometry, 1, |p| {
        let r2 = (p[0] - centre_in_pad_m[0]).powi(2) + (p[1] - centre_in_pad_m[1]).powi(2);
        (r2 < radius_m * radius_m)
            .then(|| apex_gap_m + radius_m - (radius_m * radius_m - r2).sqrt())
    })
    .unwrap()
}

/// A cylinder of radius `radius_m` lying along the columns (axis along `x_pad`), touching at y = 0.
fn cylinder(geometry: &SensorGeometry, radius_m: f64) -> GapField {
    GapField::from_ray_casts(geometry, 1, |p| {
        (p[1].abs() < radius_m).then(|| radius_m - (radius_m * radius_m - p[1] * p[1]).sqrt())
    })
    .unwrap()
}

/// A flat box face touching the gel over the half of the pad at `x_pad > 0`.
fn flat_half(geometry: &SensorGeometry) -> GapField {
    GapField::from_ray_casts(geometry, 1, |p| (p[0] > 0.0).then_some(0.0)).unwrap()
}

fn renderer() -> ImprintRenderer {
    ImprintRenderer::new(GelModel::default(), SensorGeometry::default(), PAD_SEED).unwrap()
}

/// Per-pixel |Δ| summed over channels between two images of the same shape.
fn abs_diff(a: &Image, b: &Image) -> Vec<f64> {
    assert_eq!(a.shape(), b.shape());
    a.as_bytes()
        .chunks(3)
        .zip(b.as_bytes().chunks(3))
        .map(|(p, q)| {
            p.iter()
                .zip(q)
                .map(|(x, y)| (*x as f64 - *y as f64).abs())
                .sum()
        })
        .collect()
}

/// RMS difference over all bytes, in DN.
fn rms_dn(a: &Image, b: &Image) -> f64 {
    assert_eq!(a.shape(), b.shape());
    let sum_sq: f64 = a
        .as_bytes()
        .iter()
        .zip(b.as_bytes())
        .map(|(x, y)| (*x as f64 - *y as f64).powi(2))
        .sum();
    (sum_sq / a.as_bytes().len() as f64).sqrt()
}

/// Weighted centroid `(u, v)` in pixels of per-pixel weights above `threshold` (row-major).
fn centroid_px(weights: &[f64], cols: usize, threshold: f64) -> (f64, f64, usize) {
    let (mut su, mut sv, mut sw, mut n) = (0.0, 0.0, 0.0, 0);
    for (i, w) in weights.iter().enumerate() {
        if *w > threshold {
            su += (i % cols) as f64 * w;
            sv += (i / cols) as f64 * w;
            sw += w;
            n += 1;
        }
    }
    assert!(sw > 0.0, "no pixel above threshold");
    (su / sw, sv / sw, n)
}

fn depth_weights(ind: &Indentation) -> Vec<f64> {
    ind.as_slice().iter().map(|d| *d as f64).collect()
}

/// Pixels whose image differs visibly (> 6 DN over the channels) from the no-contact frame.
fn patch_px(r: &ImprintRenderer, gap: &GapField, force_n: f64) -> usize {
    let img = r.render(gap, force_n, FRAME_SEED).unwrap();
    abs_diff(&img, &r.no_contact(FRAME_SEED))
        .iter()
        .filter(|d| **d > 6.0)
        .count()
}

#[test]
fn integrated_pressure_matches_the_measured_force() {
    let r = renderer();
    let g = SensorGeometry::default();
    for (gap, force_n) in [
        (sphere(&g, [0.0, 0.0], 0.02, 0.0), 30.0),
        (sphere(&g, [0.003, -0.002], 0.01, 0.0005), 5.0),
        (cylinder(&g, 0.02), 30.0),
        (flat_half(&g), 12.5),
    ] {
        let ind = r.indentation(&gap, force_n).unwrap();
        assert_eq!(ind.state(), ContactState::Solved);
        assert!(
            (ind.force_n() - force_n).abs() < 1e-6 * force_n,
            "force {} vs {force_n}",
            ind.force_n()
        );
        // Recompute Σ p·A from the model's pressure law and the offset.
        let model = GelModel::default();
        let pixel_area_m2 = 0.024 / 96.0 * 0.032 / 128.0;
        let total: f64 = gap
            .as_slice()
            .iter()
            .map(|gap_m| model.pressure_pa(ind.offset_m() - *gap_m as f64) * pixel_area_m2)
            .sum();
        assert!(
            (total - force_n).abs() < 1e-3 * force_n,
            "Σ p·A = {total} vs {force_n}"
        );
    }
}

#[test]
fn flat_face_sinks_uniformly_to_the_analytic_depth() {
    let r = renderer();
    let g = SensorGeometry::default();
    let ind = r.indentation(&flat_half(&g), 30.0).unwrap();
    assert_eq!(
        ind.contact_px(),
        96 * 64,
        "the face covers exactly the right half"
    );
    assert!((ind.contact_area_m2() - 0.024 * 0.016).abs() < 1e-9);
    // p(d)·A_half = F with p = (E/h)·d·(1 + s·d/h): solve the quadratic.
    let m = GelModel::default();
    let (k, s_over_h) = (
        m.effective_modulus_pa / m.thickness_m,
        m.stiffening / m.thickness_m,
    );
    let p = 30.0 / (0.024 * 0.016);
    let d = (-1.0 + (1.0 + 4.0 * s_over_h * p / k).sqrt()) / (2.0 * s_over_h);
    assert!(
        (ind.offset_m() - d).abs() < 1e-7,
        "{} vs {d}",
        ind.offset_m()
    );
    // Far from the edge the smoothed depth is the rigid offset; at the edge it is softened.
    assert!((ind.depth_m(48, 110) as f64 - d).abs() < 1e-7);
    assert_eq!(ind.depth_m(48, 20), 0.0);
    let edge = ind.depth_m(48, 64) as f64;
    assert!(edge > 0.2 * d && edge < 0.8 * d, "edge depth {edge} of {d}");
}

#[test]
fn heavier_squeeze_gives_a_deeper_larger_patch() {
    let r = renderer();
    let g = SensorGeometry::default();
    for gap in [sphere(&g, [0.0, 0.0], 0.02, 0.0), cylinder(&g, 0.02)] {
        let light = r.indentation(&gap, 10.0).unwrap();
        let heavy = r.indentation(&gap, 30.0).unwrap();
        assert!(heavy.offset_m() > light.offset_m());
        assert!(heavy.contact_px() as f64 > 1.3 * light.contact_px() as f64);
        let (p_light, p_heavy) = (patch_px(&r, &gap, 10.0), patch_px(&r, &gap, 30.0));
        assert!(p_light > 50, "{p_light}");
        assert!(p_heavy > p_light, "{p_heavy} vs {p_light}");
    }
}

#[test]
fn plausible_patches_at_30_newtons() {
    let r = renderer();
    let g = SensorGeometry::default();
    // Sphere R = 20 mm: a patch some 10–20 mm across.
    let ind = r
        .indentation(&sphere(&g, [0.0, 0.0], 0.02, 0.0), 30.0)
        .unwrap();
    let diameter_mm = 2.0 * (ind.contact_area_m2() / std::f64::consts::PI).sqrt() * 1e3;
    assert!(
        (10.0..20.0).contains(&diameter_mm),
        "sphere patch {diameter_mm} mm"
    );
    // A flat-ish object (a 100 mm-radius dome): the patch covers a good part of the pad.
    let ind = r
        .indentation(&sphere(&g, [0.0, 0.0], 0.1, 0.0), 30.0)
        .unwrap();
    let fraction = ind.contact_px() as f64 / (96.0 * 128.0);
    assert!(
        (0.3..0.8).contains(&fraction),
        "dome covers {fraction} of the pad"
    );
    // Cylinder along the columns: a band across every column, 6–16 mm wide.
    let ind = r.indentation(&cylinder(&g, 0.02), 30.0).unwrap();
    for u in 0..128 {
        assert!(ind.depth_m(48, u) > 0.0, "column {u} not in the band");
    }
    let band_rows = (0..96).filter(|v| ind.depth_m(*v, 64) > 1e-6).count();
    let width_mm = ind.contact_px() as f64 / 128.0 * 0.25;
    assert!((6.0..16.0).contains(&width_mm), "band {width_mm} mm");
    assert!(band_rows < 96, "the band must not fill the pad");
}

#[test]
fn shifting_the_object_moves_the_patch_as_the_geometry_says() {
    let r = renderer();
    let g = SensorGeometry::default();
    let base = sphere(&g, [0.0, 0.0], 0.015, 0.0);
    let shifted_u = sphere(&g, [0.002, 0.0], 0.015, 0.0);
    let shifted_v = sphere(&g, [0.0, 0.001], 0.015, 0.0);
    // Absolute position: the pad origin is between pixels 63 and 64, 47 and 48.
    let (u0, v0, _) = centroid_px(
        &depth_weights(&r.indentation(&base, 30.0).unwrap()),
        128,
        0.0,
    );
    assert!(
        (u0 - 63.5).abs() < 0.05 && (v0 - 47.5).abs() < 0.05,
        "({u0}, {v0})"
    );
    let (u1, v1, _) = centroid_px(
        &depth_weights(&r.indentation(&shifted_u, 30.0).unwrap()),
        128,
        0.0,
    );
    assert!(
        (u1 - 71.5).abs() < 0.05 && (v1 - 47.5).abs() < 0.05,
        "({u1}, {v1})"
    );
    // In the image: +2 mm along u is +8 px at 0.25 mm/px, +1 mm along v is +4 px.
    let noise_free = r.no_contact(FRAME_SEED);
    let image_centroid = |gap: &GapField| {
        let img = r.render(gap, 30.0, FRAME_SEED).unwrap();
        centroid_px(&abs_diff(&img, &noise_free), 128, 3.0)
    };
    let (iu0, iv0, n0) = image_centroid(&base);
    let (iu1, iv1, n1) = image_centroid(&shifted_u);
    let (iu2, iv2, _) = image_centroid(&shifted_v);
    assert!(
        n0 > 100 && n1.abs_diff(n0) < n0 / 20,
        "patch sizes {n0}, {n1}"
    );
    assert!((iu1 - iu0 - 8.0).abs() < 0.25, "Δu = {}", iu1 - iu0);
    assert!((iv1 - iv0).abs() < 0.25, "Δv = {}", iv1 - iv0);
    assert!((iv2 - iv0 - 4.0).abs() < 0.25, "Δv = {}", iv2 - iv0);
    assert!((iu2 - iu0).abs() < 0.25, "Δu = {}", iu2 - iu0);
}

#[test]
fn red_light_from_plus_u_lights_the_plus_u_flank() {
    // The red light comes from azimuth 0 (+u): the flank of a dimple facing it is brighter in red,
    // the far flank darker; green and blue lights come from the −u half-plane.
    let r = renderer();
    let g = SensorGeometry::default();
    let img = r
        .render(&sphere(&g, [0.0, 0.0], 0.02, 0.0), 30.0, FRAME_SEED)
        .unwrap();
    let bg = r.no_contact(FRAME_SEED);
    let delta = |v: usize, u: usize, c: usize| img.get(v, u, c) as f64 - bg.get(v, u, c) as f64;
    let (plus_u, minus_u) = (
        (40..56).map(|v| delta(v, 88, 0)).sum::<f64>(),
        (40..56).map(|v| delta(v, 39, 0)).sum::<f64>(),
    );
    assert!(
        plus_u > 100.0 && minus_u < -100.0,
        "red +u {plus_u}, −u {minus_u}"
    );
    let green_minus_u: f64 = (40..56).map(|v| delta(v, 39, 1)).sum();
    assert!(
        green_minus_u > 20.0,
        "green on the −u flank {green_minus_u}"
    );
}

#[test]
fn zero_force_or_nothing_in_view_gives_the_background() {
    let g = SensorGeometry::default();
    let gap = sphere(&g, [0.0, 0.0], 0.02, -0.0005);
    let quiet = GelModel {
        noise_std_dn: 0.0,
        ..GelModel::default()
    };
    let r = ImprintRenderer::new(quiet.clone(), g, PAD_SEED).unwrap();
    assert_eq!(&r.render(&gap, 0.0, FRAME_SEED).unwrap(), r.background());
    assert_eq!(
        &quiet.render(&gap, &g, 0.0, PAD_SEED).unwrap(),
        &quiet.background(&g, PAD_SEED).unwrap()
    );
    assert_eq!(
        r.indentation(&gap, 0.0).unwrap().state(),
        ContactState::NoContact
    );
    // With noise: the no-contact frame of that seed, close to the background.
    let r = renderer();
    let zero = r.render(&gap, 0.0, FRAME_SEED).unwrap();
    assert_eq!(zero, r.no_contact(FRAME_SEED));
    let out_of_view = r
        .render(&GapField::no_contact(&g), 30.0, FRAME_SEED)
        .unwrap();
    assert_eq!(out_of_view, zero);
    let far = r
        .indentation(&sphere(&g, [0.0, 0.0], 0.02, 0.004), 30.0)
        .unwrap();
    assert_eq!(
        far.state(),
        ContactState::NoContact,
        "4 mm away, beyond the 3 mm gel"
    );
    let rms = rms_dn(&zero, r.background());
    assert!((0.6..1.4).contains(&rms), "noise RMS {rms} DN for std 1");
}

#[test]
fn background_is_a_smooth_gradient_with_a_little_texture() {
    let r = renderer();
    let bg = r.background();
    assert_eq!(bg.shape(), [96, 128, 3]);
    let mean = |c: usize, us: std::ops::Range<usize>| {
        let mut s = 0.0;
        let mut n = 0.0;
        for v in 0..96 {
            for u in us.clone() {
                s += bg.get(v, u, c) as f64;
                n += 1.0;
            }
        }
        s / n
    };
    // Red light from +u: the right side is redder, by about 2·0.12·170·(3/4) ≈ 30 DN.
    let red_gradient = mean(0, 96..128) - mean(0, 0..32);
    assert!((20.0..40.0).contains(&red_gradient), "{red_gradient}");
    // Neighbouring pixels differ only a little (texture, no noise).
    let max_step = (0..96)
        .flat_map(|v| (1..128).map(move |u| (v, u)))
        .map(|(v, u)| (bg.get(v, u, 1) as i32 - bg.get(v, u - 1, 1) as i32).abs())
        .max()
        .unwrap();
    assert!((1..=6).contains(&max_step), "max neighbour step {max_step}");
    // Another pad seed: another texture, same gradient.
    let other =
        ImprintRenderer::new(GelModel::default(), SensorGeometry::default(), PAD_SEED + 1).unwrap();
    assert_ne!(other.background(), bg);
    let rms = rms_dn(other.background(), bg);
    assert!(rms > 0.5 && rms < 6.0, "texture-only difference {rms} DN");
}

#[test]
fn same_inputs_and_seeds_give_the_same_bytes() {
    let g = SensorGeometry::default();
    let gap = sphere(&g, [0.001, 0.002], 0.02, 0.0);
    let a = renderer().render(&gap, 30.0, FRAME_SEED).unwrap();
    let b = renderer().render(&gap, 30.0, FRAME_SEED).unwrap();
    assert_eq!(a, b);
    let c = renderer().render(&gap, 30.0, FRAME_SEED + 1).unwrap();
    assert_ne!(a, c, "another frame seed, other noise");
    let m = GelModel::default();
    assert_eq!(
        m.render(&gap, &g, 30.0, 5).unwrap(),
        m.render(&gap, &g, 30.0, 5).unwrap()
    );
}

#[test]
fn over_squeeze_saturates_at_the_gel_thickness() {
    let r = renderer();
    let g = SensorGeometry::default();
    let ind = r
        .indentation(&sphere(&g, [0.0, 0.0], 0.003, 0.0), 200.0)
        .unwrap();
    assert!(ind.is_saturated());
    assert_eq!(ind.offset_m(), GelModel::default().thickness_m);
    assert!(ind.force_n() < 200.0 && ind.force_n() > 0.0);
    assert!(ind.as_slice().iter().all(|d| *d as f64 <= 0.003 + 1e-9));
    // The image still renders.
    r.render_indentation(&ind, 1).unwrap();
}

#[test]
fn penetrating_gap_fields_are_pulled_back() {
    // The sim's rigid pose already 2 mm inside: the solved offset is negative for a light touch.
    let r = renderer();
    let g = SensorGeometry::default();
    let ind = r
        .indentation(&sphere(&g, [0.0, 0.0], 0.02, -0.002), 2.0)
        .unwrap();
    assert_eq!(ind.state(), ContactState::Solved);
    assert!(ind.offset_m() < 0.0, "{}", ind.offset_m());
}

#[test]
fn bad_inputs_are_clear_errors() {
    let r = renderer();
    let g = SensorGeometry::default();
    let gap = sphere(&g, [0.0, 0.0], 0.02, 0.0);
    for force_n in [f64::NAN, -1.0, f64::INFINITY] {
        let e = r.render(&gap, force_n, 0).unwrap_err();
        assert!(
            matches!(
                e,
                TactileError::InvalidParameter {
                    name: "normal_force_n",
                    ..
                }
            ),
            "{e}"
        );
    }
    let small = GapField::new(2, 3, vec![0.0; 6]).unwrap();
    assert!(matches!(
        r.render(&small, 1.0, 0),
        Err(TactileError::ShapeMismatch(..))
    ));
    assert!(matches!(
        GapField::new(2, 3, vec![0.0; 5]),
        Err(TactileError::BufferSize { .. })
    ));
    let e = GapField::new(1, 2, vec![0.0, f32::NAN]).unwrap_err();
    assert!(e.to_string().contains("column 1"), "{e}");
    let bad = GelModel {
        thickness_m: -0.001,
        ..GelModel::default()
    };
    let e = ImprintRenderer::new(bad.clone(), g, 0).unwrap_err();
    assert!(e.to_string().contains("thickness_m"), "{e}");
    assert!(bad.indentation(&gap, &g, 1.0).is_err());
    let e = ImprintRenderer::new(
        GelModel {
            texture_cell_m: 1e-9,
            ..GelModel::default()
        },
        g,
        0,
    )
    .unwrap_err();
    assert!(e.to_string().contains("texture_cell_m"), "{e}");
    assert!(GapField::from_ray_casts(&g, 0, |_| None).is_err());
    assert!(GapField::from_ray_casts(&g, 1, |_| Some(f64::NAN)).is_err());
    let degenerate = SensorGeometry {
        resolution_px: [0, 128],
        ..g
    };
    assert!(ImprintRenderer::new(GelModel::default(), degenerate, 0).is_err());
    let e = serde_json::from_str::<GelModel>(r#"{"thicknes_m": 0.003}"#).unwrap_err();
    assert!(e.to_string().contains("thicknes_m"), "{e}");
}

#[test]
fn gel_model_round_trips_through_json() {
    let m = GelModel {
        thickness_m: 0.0025,
        ..GelModel::default()
    };
    let back: GelModel = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
    assert_eq!(back, m);
}

#[test]
fn ray_casts_hit_pixel_centres_and_coarse_grids_interpolate() {
    let g = SensorGeometry::default();
    let first = Cell::new(None);
    let calls = Cell::new(0usize);
    let radius_m = 0.02f64;
    let ball = |p: [f64; 3]| {
        if first.get().is_none() {
            first.set(Some(p));
        }
        calls.set(calls.get() + 1);
        let r2 = p[0] * p[0] + p[1] * p[1];
        (r2 < 0.012f64.powi(2)).then(|| radius_m - (radius_m * radius_m - r2).sqrt())
    };
    let fine = GapField::from_ray_casts(&g, 1, ball).unwrap();
    let p = first.get().unwrap();
    assert_eq!(calls.get(), 96 * 128);
    assert!(
        (p[0] + 0.016 - 0.000125).abs() < 1e-12
            && (p[1] + 0.012 - 0.000125).abs() < 1e-12
            && p[2] == 0.0
    );
    calls.set(0);
    let coarse = GapField::from_ray_casts(&g, 4, ball).unwrap();
    assert_eq!(calls.get(), 25 * 33, "every 4th row/column plus the last");
    let mut compared = 0;
    for v in 0..96 {
        for u in 0..128 {
            let (a, b) = (fine.get(v, u), coarse.get(v, u));
            let inside = ((u as f64 - 63.5).powi(2) + (v as f64 - 47.5).powi(2)).sqrt() < 40.0;
            if inside {
                // Bilinear error ≤ (4 px · 0.25 mm)²·(κ_radial + κ_tangential)/8, within 10 mm of
                // the apex of a 20 mm sphere κ ≤ 0.077 + 0.058 per mm: ≤ 17 µm.
                assert!((a - b).abs() < 1.8e-5, "({u}, {v}): {a} vs {b}");
                compared += 1;
            }
            if !a.is_finite() && !b.is_finite() {
                compared += 1;
            }
        }
    }
    assert!(compared > 5000);
    // Rendered, a stride of 2 px is visually the same imprint as casting every pixel.
    let r = renderer();
    let fine_sphere = sphere(&g, [0.0, 0.0], 0.02, 0.0);
    let coarse_sphere = GapField::from_ray_casts(&g, 2, |p| {
        let r2 = p[0] * p[0] + p[1] * p[1];
        (r2 < radius_m * radius_m).then(|| radius_m - (radius_m * radius_m - r2).sqrt())
    })
    .unwrap();
    let rms = rms_dn(
        &r.render(&fine_sphere, 30.0, FRAME_SEED).unwrap(),
        &r.render(&coarse_sphere, 30.0, FRAME_SEED).unwrap(),
    );
    assert!(rms < 1.0, "stride 2 vs 1: RMS {rms} DN");
    // Far outside the silhouette the coarse field misses too; the coarse knots are exact.
    assert_eq!(coarse.get(0, 0), f32::INFINITY);
    assert_eq!(coarse.get(48, 64), fine.get(48, 64));
    assert_eq!(coarse.get(95, 127), fine.get(95, 127));
}
