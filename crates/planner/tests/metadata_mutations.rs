//! Mutations of a model's `metadata.json` (the TorchScript metadata the planner trusts for the
//! input size, the preprocessing, the sensor and the choice rule): [`ModelSpec::from_metadata`]
//! returns a spec or a one-line reason, never panics, never allocates without bound, whatever
//! the text claims. No torch needed: the archive and the model's output shape are mutated in
//! `tests/bridge.rs` (`damaged_models_are_clean_errors`, through torch, a few dozen cases).
//!
//! `cargo test -p regrasp-planner --release --test metadata_mutations` runs [`DEFAULT_CASES`];
//! `REGRASP_MUTATIONS=N` or the ignored `ten_thousand_mutations` more.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

use regrasp_planner::{ModelSpec, MAX_INPUT_SIDE_PX};
use regrasp_testkit::{
    case_stream, cases_from_env, panic_text, peak_growth, reset_peak, serial, CountingAllocator,
    SplitMix,
};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// Cases in a plain `cargo test`.
const DEFAULT_CASES: usize = 300;
/// What one case may allocate beyond what was live before it, bytes.
const MEMORY_BOUND: usize = 1 << 30;
/// How long one case may take.
const TIME_BOUND: Duration = Duration::from_secs(10);

/// The shipped model's metadata, training record left out.
const SHIPPED: &str = r#"{"backbone": "small", "choice_rule": {"chosen_on": "dense_train_s6.mcap", "min_gain": 0.05, "smooth_mm": 10.0}, "feature_channels": 64, "format": "regrasp-grasp-quality/1", "input_shape": [3, 96, 128], "output": "sigmoid quality in [0, 1], one per grasp", "preprocess": {"background": "subtract", "input_hw": [96, 128], "mean": [-0.00144411726043218, -0.004398050613769744, 0.0024509315360959163], "mirror_width_px": 15, "std": [0.03896507578600845, 0.0470073607567153, 0.04441029736226854]}, "sensor": {"active_area_m": [0.024, 0.032], "resolution_px": [96, 128]}}"#;
/// A second valid one (other sizes, no background, no rule) to splice with.
const OTHER: &str = r#"{"format": "regrasp-grasp-quality/1", "input_shape": [3, 48, 64], "preprocess": {"background": "none", "input_hw": [48, 64], "mean": [0.5, 0.5, 0.5], "mirror_width_px": 7, "std": [0.25, 0.25, 0.25]}, "sensor": {"active_area_m": [0.02, 0.03], "resolution_px": [48, 64]}}"#;

/// Numbers a mutation puts in place of one in the text.
const NUMBERS: &[&str] = &[
    "1e308",
    "-1e308",
    "1e39",
    "NaN",
    "Infinity",
    "-1",
    "0",
    "-0.0",
    "1e-45",
    "18446744073709551616",
    "4294967296",
    "2048",
    "2049",
    "40000",
    "3.5",
    "\"7\"",
    "null",
    "[]",
    "{}",
    "true",
];

/// Spans of the numbers in a JSON text.
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'-' || b[i].is_ascii_digit() {
            let start = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || b".eE+-".contains(&b[i])) {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

/// One mutated metadata text: a name for the failure message and the bytes.
fn mutate(rng: &mut SplitMix) -> (String, Vec<u8>) {
    let base = if rng.below(4) == 0 { OTHER } else { SHIPPED };
    let bytes = base.as_bytes();
    match rng.below(7) {
        0 => {
            let mut b = bytes.to_vec();
            for _ in 0..=rng.below(3) {
                let i = rng.below(b.len());
                b[i] ^= 1 << rng.below(8);
            }
            ("bit flips".into(), b)
        }
        1 => {
            let cut = rng.below(bytes.len());
            (format!("truncated at {cut}"), bytes[..cut].to_vec())
        }
        2 => {
            let other = if base == SHIPPED { OTHER } else { SHIPPED };
            let cut = rng.below(bytes.len());
            let tail = rng.below(other.len());
            let mut b = bytes[..cut].to_vec();
            b.extend_from_slice(&other.as_bytes()[tail..]);
            (format!("splice {cut}/{tail}"), b)
        }
        3 | 4 => {
            let spans = number_spans(base);
            let mut text = base.to_string();
            let mut names = Vec::new();
            // From the end, so earlier spans stay valid.
            let mut picked: Vec<usize> =
                (0..=rng.below(3)).map(|_| rng.below(spans.len())).collect();
            picked.sort_unstable();
            picked.dedup();
            for &k in picked.iter().rev() {
                let (a, b) = spans[k];
                let n = NUMBERS[rng.below(NUMBERS.len())];
                names.push(format!("{}→{n}", &base[a..b]));
                text.replace_range(a..b, n);
            }
            (format!("numbers {}", names.join(", ")), text.into_bytes())
        }
        5 => {
            // A key's value deleted or replaced by another type.
            let keys = [
                "preprocess",
                "input_hw",
                "mean",
                "std",
                "background",
                "mirror_width_px",
                "sensor",
                "active_area_m",
                "resolution_px",
                "input_shape",
                "choice_rule",
                "min_gain",
                "smooth_mm",
            ];
            let key = keys[rng.below(keys.len())];
            let mut v: serde_json::Value = serde_json::from_str(base).unwrap();
            let replacement = [
                serde_json::Value::Null,
                serde_json::json!("x"),
                serde_json::json!([1, 2, 3, 4, 5]),
                serde_json::json!({}),
                serde_json::json!(1e300),
            ][rng.below(5)]
            .clone();
            fn walk(v: &mut serde_json::Value, key: &str, r: &serde_json::Value, delete: bool) {
                if let Some(o) = v.as_object_mut() {
                    if delete {
                        o.remove(key);
                    } else if let Some(slot) = o.get_mut(key) {
                        *slot = r.clone();
                    }
                    for (_, child) in o.iter_mut() {
                        walk(child, key, r, delete);
                    }
                }
            }
            let delete = rng.below(2) == 0;
            walk(&mut v, key, &replacement, delete);
            let what = if delete {
                "deleted".to_string()
            } else {
                format!("= {replacement}")
            };
            (format!("{key} {what}"), v.to_string().into_bytes())
        }
        _ => {
            let mut b = bytes.to_vec();
            let at = rng.below(b.len());
            for byte in b.iter_mut().skip(at).take(1 + rng.below(16)) {
                *byte = rng.next_u64() as u8;
            }
            (format!("random bytes at {at}"), b)
        }
    }
}

/// Runs `cases` mutations; returns the failures (panics, bounds, multi-line errors).
fn run(cases: usize) -> Vec<String> {
    let _serial = serial();
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let (mut failures, mut accepted, mut refused, mut peak_max) = (Vec::new(), 0, 0, 0);
    let start = Instant::now();
    for k in 0..cases {
        let mut rng = case_stream(0x3E7A, k);
        let (what, bytes) = mutate(&mut rng);
        let before = reset_peak();
        let t0 = Instant::now();
        let result = catch_unwind(AssertUnwindSafe(|| {
            let value: serde_json::Value =
                serde_json::from_slice(&bytes).map_err(|e| e.to_string())?;
            ModelSpec::from_metadata(&value)
        }));
        let (elapsed, peak) = (t0.elapsed(), peak_growth(before));
        peak_max = peak_max.max(peak);
        match result {
            Err(p) => failures.push(format!(
                "case {k} ({what}): panic {}",
                panic_text(p.as_ref())
            )),
            Ok(Ok(spec)) => {
                accepted += 1;
                let [c, h, w] = spec.input_chw;
                if c == 0 || h == 0 || w == 0 || h > MAX_INPUT_SIDE_PX || w > MAX_INPUT_SIDE_PX {
                    failures.push(format!(
                        "case {k} ({what}): accepted input {:?}",
                        spec.input_chw
                    ));
                }
            }
            Ok(Err(reason)) => {
                refused += 1;
                if reason.contains('\n') || reason.is_empty() {
                    failures.push(format!("case {k} ({what}): reason {reason:?}"));
                }
            }
        }
        if peak > MEMORY_BOUND || elapsed > TIME_BOUND {
            failures.push(format!("case {k} ({what}): {peak} B, {elapsed:?}"));
        }
    }
    std::panic::set_hook(hook);
    eprintln!(
        "metadata mutations: {cases} cases ({accepted} accepted, {refused} refused), {} failures, \
         {:.1} s, peak {:.2} MiB allocated per case",
        failures.len(),
        start.elapsed().as_secs_f64(),
        peak_max as f64 / (1u64 << 20) as f64
    );
    failures
}

#[test]
fn mutated_metadata_is_a_spec_or_one_reason_within_bounds() {
    let failures = run(cases_from_env(DEFAULT_CASES));
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
#[ignore = "long: 10,000 cases (BENCHMARKS.md)"]
fn ten_thousand_mutations() {
    let failures = run(10_000);
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The unmutated texts are specs (the shipped one with its choice rule).
#[test]
fn the_bases_are_specs() {
    let shipped = ModelSpec::from_metadata(&serde_json::from_str(SHIPPED).unwrap()).unwrap();
    assert_eq!(shipped.input_chw, [3, 96, 128]);
    assert!(shipped.choice_rule.is_some());
    let other = ModelSpec::from_metadata(&serde_json::from_str(OTHER).unwrap()).unwrap();
    assert_eq!(other.input_chw, [3, 48, 64]);
}
