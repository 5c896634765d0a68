//! The candidate batch kernel against single calls: for every candidate and pad,
//! `preprocess(shift_mirror(img), shift_mirror(bg))` with the pad's pixel shift.

use proptest::prelude::*;
use regrasp_tactile::{
    candidate_batch, preprocess, shift_mirror, BackgroundMode, CandidateBatch, Image, PadImages,
    PadSide, Preprocess, SensorGeometry, TactileError,
};

fn image(h: usize, w: usize, c: usize, seed: u32) -> Image {
    // A deterministic, non-separable pattern so that index mistakes show.
    let data = (0..h * w * c)
        .map(|i| {
            let x = (i as u32).wrapping_mul(2_654_435_761).wrapping_add(seed);
            (x >> 24) as u8
        })
        .collect();
    Image::from_vec(h, w, c, data).unwrap()
}

fn single_calls(
    geometry: &SensorGeometry,
    prep: &Preprocess,
    pads: [&Image; 2],
    backgrounds: Option<[&Image; 2]>,
    motion: [f64; 2],
) -> Vec<f32> {
    let mut out = Vec::new();
    for (k, pad) in PadSide::BOTH.into_iter().enumerate() {
        let [dx, dy] = geometry.pixel_shift_for_hand_motion(pad, motion);
        let shifted = shift_mirror(pads[k].view(), dx, dy, prep.mirror_width_px).unwrap();
        let bg =
            backgrounds.map(|b| shift_mirror(b[k].view(), dx, dy, prep.mirror_width_px).unwrap());
        out.extend(preprocess(prep, shifted.view(), bg.as_ref().map(Image::view)).unwrap());
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn batch_equals_single_calls(
        h in 2usize..20,
        w in 2usize..20,
        c in 1usize..4,
        out_h in 1usize..24,
        out_w in 1usize..24,
        width in 1usize..8,
        subtract in any::<bool>(),
        raw_motions in proptest::collection::vec((-0.95f64..0.95, -0.95f64..0.95), 0..6),
        seed in any::<u32>(),
    ) {
        // 1 mm per pixel; motions scaled to stay inside the image.
        let geometry = SensorGeometry::new([h, w], [h as f64 * 1e-3, w as f64 * 1e-3]).unwrap();
        let motions: Vec<[f64; 2]> = raw_motions
            .iter()
            .map(|&(a, b)| [a * (w as f64 - 1.0) * 1e-3, b * (h as f64 - 1.0) * 1e-3])
            .collect();
        let mode = if subtract { BackgroundMode::Subtract } else { BackgroundMode::None };
        let mean: Vec<f32> = (0..c).map(|k| 0.1 * k as f32).collect();
        let std: Vec<f32> = (0..c).map(|k| 0.5 + 0.25 * k as f32).collect();
        let prep = Preprocess::new([out_h, out_w], mean, std, mode, width).unwrap();
        let (left, right) = (image(h, w, c, seed), image(h, w, c, seed ^ 0x5555));
        let (bg_l, bg_r) = (image(h, w, c, seed ^ 0xaaaa), image(h, w, c, seed ^ 0x1234));
        let pads = PadImages { left: left.view(), right: right.view() };
        let bgs = subtract.then(|| PadImages { left: bg_l.view(), right: bg_r.view() });
        let batch = candidate_batch(&geometry, &prep, pads, bgs, &motions).unwrap();
        let per = 2 * c * out_h * out_w;
        prop_assert_eq!(batch.len(), motions.len() * per);
        for (n, &motion) in motions.iter().enumerate() {
            let want = single_calls(&geometry, &prep, [&left, &right], subtract.then_some([&bg_l, &bg_r]), motion);
            // Bitwise: the same arithmetic on the same pixels.
            prop_assert!(batch[n * per..(n + 1) * per] == want[..], "candidate {}", n);
        }
    }
}

#[test]
fn zero_motion_of_each_pad_is_its_preprocessed_image() {
    let geometry = SensorGeometry::default();
    let prep = Preprocess::new(
        [224, 224],
        vec![0.4, 0.5, 0.6],
        vec![0.2, 0.25, 0.3],
        BackgroundMode::None,
        15,
    )
    .unwrap();
    let (left, right) = (image(96, 128, 3, 1), image(96, 128, 3, 2));
    let pads = PadImages {
        left: left.view(),
        right: right.view(),
    };
    let out = candidate_batch(&geometry, &prep, pads, None, &[[0.0, 0.0]]).unwrap();
    let half = out.len() / 2;
    assert_eq!(out[..half], prep.apply(left.view(), None).unwrap()[..]);
    assert_eq!(out[half..], prep.apply(right.view(), None).unwrap()[..]);
}

#[test]
fn a_hand_motion_moves_the_two_imprints_oppositely_along_u() {
    // One bright column on each pad; the hand moves +y by 2 px worth: the left imprint moves
    // left, the right one moves right, and the rows do not change.
    let geometry = SensorGeometry::new([8, 40], [0.008, 0.040]).unwrap(); // 1 px per mm
    let mut img = Image::zeros(8, 40, 1);
    for v in 0..8 {
        img.as_bytes_mut()[v * 40 + 20] = 255;
    }
    let prep = Preprocess::identity([8, 40], 1).unwrap();
    let pads = PadImages {
        left: img.view(),
        right: img.view(),
    };
    let out = candidate_batch(&geometry, &prep, pads, None, &[[0.002, 0.0]]).unwrap();
    let bright = |pad: usize| -> Vec<usize> {
        (0..40)
            .filter(|&u| out[pad * 320 + 3 * 40 + u] > 0.5)
            .collect()
    };
    assert_eq!(bright(0), vec![18]);
    assert_eq!(bright(1), vec![22]);
}

#[test]
fn bad_inputs_are_errors_naming_the_problem() {
    let geometry = SensorGeometry::default();
    let prep = Preprocess::identity([32, 32], 3).unwrap();
    let img = image(96, 128, 3, 7);
    let pads = PadImages {
        left: img.view(),
        right: img.view(),
    };
    // A motion that shifts the imprint off the pad (32 mm along y = 128 px), named by index.
    let err =
        candidate_batch(&geometry, &prep, pads, None, &[[0.0, 0.0], [0.032, 0.0]]).unwrap_err();
    assert!(err.to_string().contains("candidate 1"), "{err}");
    let err = candidate_batch(&geometry, &prep, pads, None, &[[f64::NAN, 0.0]]).unwrap_err();
    assert!(err.to_string().contains("not finite"), "{err}");
    // Wrong resolution, wrong channel count, background mismatch, output size.
    let small = image(10, 10, 3, 1);
    let wrong = PadImages {
        left: small.view(),
        right: img.view(),
    };
    assert!(matches!(
        candidate_batch(&geometry, &prep, wrong, None, &[]),
        Err(TactileError::ShapeMismatch(..))
    ));
    let gray = image(96, 128, 1, 1);
    let wrong = PadImages {
        left: img.view(),
        right: gray.view(),
    };
    assert!(candidate_batch(&geometry, &prep, wrong, None, &[]).is_err());
    assert!(candidate_batch(&geometry, &prep, pads, Some(pads), &[]).is_err());
    let batch = CandidateBatch::new(&geometry, &prep, pads, None).unwrap();
    assert!(matches!(
        batch.write_into(&[[0.0, 0.0]], &mut [0.0; 5]),
        Err(TactileError::OutputSize { .. })
    ));
    assert!(batch.write(&[]).unwrap().is_empty());
}
