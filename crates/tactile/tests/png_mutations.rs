//! Mutations of valid PNG imprints: [`read_png`] returns an image or one clean error naming the
//! file, never panics, and never allocates more than a bound, whatever the header claims.
//!
//! Every case is a pure function of its number (a splitmix64 stream), so a failure names a case
//! that reproduces. `cargo test -p regrasp-tactile --release --test png_mutations` runs
//! [`DEFAULT_CASES`] cases; `REGRASP_MUTATIONS=10000` (or the ignored test
//! `ten_thousand_mutations`) runs more, with a summary line on stderr;
//! `REGRASP_MUTATION_CASE=k` runs case `k` alone and keeps its file.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::time::{Duration, Instant};

use regrasp_testkit::{
    case_stream, cases_from_env, panic_text, peak_growth, reset_peak, serial, CountingAllocator,
    SplitMix,
};

use regrasp_tactile::png::{read_png, MAX_DECODE_BYTES, MAX_SIDE_PX};

/// Cases in a plain `cargo test`.
const DEFAULT_CASES: usize = 300;
/// What one case may allocate beyond what was live before it, bytes.
const MEMORY_BOUND: usize = 1 << 30;
/// How long one case may take.
const TIME_BOUND: Duration = Duration::from_secs(10);

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// One chunk: where it starts (its length field) and its data length.
#[derive(Clone, Copy, Debug)]
struct Chunk {
    at: usize,
    len: usize,
}

fn chunks(png: &[u8]) -> Vec<Chunk> {
    let mut out = Vec::new();
    let mut at = 8;
    while at + 12 <= png.len() {
        let len = u32::from_be_bytes(png[at..at + 4].try_into().unwrap()) as usize;
        out.push(Chunk { at, len });
        at += 12 + len;
    }
    out
}

/// Rewrites the CRC of the chunk at `c` so that the decoder trusts its (mutated) content.
fn fix_crc(png: &mut [u8], c: Chunk) {
    let end = c.at + 8 + c.len;
    if end + 4 <= png.len() {
        let crc = crc32fast::hash(&png[c.at + 4..end]);
        png[end..end + 4].copy_from_slice(&crc.to_be_bytes());
    }
}

/// A valid PNG of `h × w` pixels of the given colour type, a smooth imprint-like pattern.
fn encode(h: u32, w: u32, color: image::ExtendedColorType) -> Vec<u8> {
    use image::ImageEncoder;
    let channels = match color {
        image::ExtendedColorType::L8 => 1,
        image::ExtendedColorType::La8 => 2,
        image::ExtendedColorType::Rgb8 => 3,
        image::ExtendedColorType::Rgba8 => 4,
        image::ExtendedColorType::L16 => 2,
        image::ExtendedColorType::Rgb16 => 6,
        other => panic!("{other:?}"),
    };
    let mut pixels = Vec::new();
    for v in 0..h {
        for u in 0..w {
            for c in 0..channels {
                pixels.push(((u * 7 + v * 3 + c * 40) % 256) as u8);
            }
        }
    }
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(&pixels, w, h, color)
        .unwrap();
    out
}

fn bases() -> Vec<Vec<u8>> {
    use image::ExtendedColorType as C;
    vec![
        encode(96, 128, C::Rgb8),
        encode(48, 64, C::L16),
        encode(30, 40, C::Rgba8),
        encode(17, 23, C::L8),
        encode(24, 32, C::Rgb16),
        encode(8, 8, C::La8),
    ]
}

/// Sizes written into a header (IHDR).
const SIDES: [u32; 10] = [
    u32::MAX,
    0x8000_0000,
    0x7FFF_FFFF,
    1 << 20,
    65_535,
    MAX_SIDE_PX + 1,
    MAX_SIDE_PX,
    12_000,
    0,
    1,
];

/// Values written into a chunk length.
fn length_value(rng: &mut SplitMix, len: usize, file_len: usize) -> u32 {
    match rng.below(6) {
        0 => [u32::MAX, 0x8000_0000, 0x7FFF_FFFF, 1 << 30][rng.below(4)],
        1 => rng.next_u64() as u32,
        2 => (len as u32).wrapping_add(1),
        3 => (len as u32).wrapping_sub(1),
        4 => 0,
        _ => (file_len as u32).wrapping_add(rng.below(64) as u32),
    }
}

fn mutate(bases: &[Vec<u8>], rng: &mut SplitMix) -> (String, Vec<u8>) {
    let a = &bases[rng.below(bases.len())];
    let b = &bases[rng.below(bases.len())];
    let n = a.len();
    let cs = chunks(a);
    let mut bytes = a.clone();
    let what = match rng.below(10) {
        0 => {
            let at = rng.below(n);
            let bit = rng.below(8);
            bytes[at] ^= 1 << bit;
            format!("bit {bit} of byte {at} flipped")
        }
        1 => {
            let at = rng.below(n);
            bytes.truncate(at);
            format!("truncated at {at}")
        }
        2 => {
            let (x, y) = (rng.below(n), rng.below(b.len()));
            bytes = [&a[..x], &b[y..]].concat();
            format!("second file from {y} spliced in at {x}")
        }
        3 => {
            let c = cs[rng.below(cs.len())];
            let value = length_value(rng, c.len, n);
            bytes[c.at..c.at + 4].copy_from_slice(&value.to_be_bytes());
            format!("length of the chunk at {} set to {value}", c.at)
        }
        4 | 5 => {
            // Header sizes, CRC fixed: the decoder believes them.
            let ihdr = cs[0];
            let (w, h) = (SIDES[rng.below(SIDES.len())], SIDES[rng.below(SIDES.len())]);
            let (w, h) = if rng.below(3) == 0 {
                (w, u32::from_be_bytes(a[20..24].try_into().unwrap()))
            } else {
                (w, h)
            };
            bytes[16..20].copy_from_slice(&w.to_be_bytes());
            bytes[20..24].copy_from_slice(&h.to_be_bytes());
            fix_crc(&mut bytes, ihdr);
            format!("header says {w} x {h} px")
        }
        6 => {
            // Bit depth, colour type, compression, filter or interlace method, CRC fixed.
            let field = 24 + rng.below(5);
            let value = [0u8, 1, 2, 3, 4, 6, 8, 16, 255][rng.below(9)];
            bytes[field] = value;
            fix_crc(&mut bytes, cs[0]);
            format!("header byte {field} set to {value}")
        }
        7 => {
            // Random bytes inside a chunk's data, CRC fixed (the zlib stream, mostly).
            let c = cs[rng.below(cs.len())];
            if c.len > 0 {
                let at = c.at + 8 + rng.below(c.len);
                let k = (1 + rng.below(8)).min(c.at + 8 + c.len - at);
                for byte in &mut bytes[at..at + k] {
                    *byte = rng.next_u64() as u8;
                }
                fix_crc(&mut bytes, c);
                format!("{k} random bytes at {at}, CRC fixed")
            } else {
                "nothing".into()
            }
        }
        8 => {
            // A chunk dropped or repeated.
            let c = cs[rng.below(cs.len())];
            let end = c.at + 12 + c.len;
            if rng.below(2) == 0 {
                bytes = [&a[..c.at], &a[end..]].concat();
                format!("chunk at {} dropped", c.at)
            } else {
                bytes = [&a[..end], &a[c.at..]].concat();
                format!("chunk at {} repeated", c.at)
            }
        }
        _ => {
            let at = rng.below(n);
            let k = (1 + rng.below(32)).min(n - at);
            for byte in &mut bytes[at..at + k] {
                *byte = rng.next_u64() as u8;
            }
            format!("{k} random bytes at {at}")
        }
    };
    (what, bytes)
}

/// What a run did.
#[derive(Debug, Default)]
struct Outcome {
    panics: Vec<String>,
    read: usize,
    refused: usize,
    peak_bytes: usize,
    slowest: Duration,
}

fn check_case(k: usize, what: &str, bytes: &[u8], dir: &Path, outcome: &mut Outcome) {
    let name = format!("case{k}.png");
    let path = dir.join(&name);
    std::fs::write(&path, bytes).unwrap();
    let before = reset_peak();
    let start = Instant::now();
    let result = catch_unwind(AssertUnwindSafe(|| read_png(&path)));
    let elapsed = start.elapsed();
    let peak = peak_growth(before);
    outcome.peak_bytes = outcome.peak_bytes.max(peak);
    outcome.slowest = outcome.slowest.max(elapsed);
    let ctx = format!("case {k} ({what})");
    if std::env::var_os("REGRASP_MUTATION_CASE").is_some() {
        let kept = std::env::temp_dir().join(format!("regrasp_mutation_{name}"));
        std::fs::copy(&path, &kept).unwrap();
        eprintln!(
            "{ctx}: {:?}, peak {peak} bytes, {elapsed:?}; kept as {}",
            result.as_ref().map(|r| r.as_ref().map(|i| i.shape())),
            kept.display()
        );
    }
    std::fs::remove_file(&path).unwrap();
    assert!(peak < MEMORY_BOUND, "{ctx}: {peak} bytes allocated");
    assert!(elapsed < TIME_BOUND, "{ctx}: took {elapsed:?}");
    match result {
        Err(p) => outcome
            .panics
            .push(format!("{ctx}: {}", panic_text(p.as_ref()))),
        Ok(Ok(image)) => {
            let [h, w, c] = image.shape();
            assert!(
                c == 3 && h as u32 <= MAX_SIDE_PX && w as u32 <= MAX_SIDE_PX,
                "{ctx}"
            );
            assert_eq!(image.as_bytes().len(), h * w * 3, "{ctx}");
            outcome.read += 1;
        }
        Ok(Err(e)) => {
            let line = e.to_string();
            assert!(
                line.contains(&name) && !line.contains('\n'),
                "{ctx}: {line}"
            );
            outcome.refused += 1;
        }
    }
}

fn run(cases: usize) -> Outcome {
    let _serial = serial();
    let bases = bases();
    let dir = tempfile::tempdir().unwrap();
    let mut outcome = Outcome::default();
    // Panics are counted, not printed one by one.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let start = Instant::now();
    let only: Option<usize> = std::env::var("REGRASP_MUTATION_CASE")
        .ok()
        .and_then(|v| v.parse().ok());
    for k in (0..cases).filter(|k| only.is_none_or(|o| o == *k)) {
        let mut rng = case_stream(0x0916, k);
        let checked = catch_unwind(AssertUnwindSafe(|| {
            let (what, bytes) = mutate(&bases, &mut rng);
            check_case(k, &what, &bytes, dir.path(), &mut outcome)
        }));
        if let Err(p) = checked {
            // A failed assertion of the check itself, or a bad mutation (not a reader panic).
            std::panic::set_hook(hook);
            panic!("{}", panic_text(p.as_ref()));
        }
    }
    std::panic::set_hook(hook);
    eprintln!(
        "PNG mutations: {cases} cases ({} read, {} refused), {} panics, {:.1} s, slowest case \
         {:.0} ms, peak {:.1} MiB allocated per case",
        outcome.read,
        outcome.refused,
        outcome.panics.len(),
        start.elapsed().as_secs_f64(),
        outcome.slowest.as_secs_f64() * 1e3,
        outcome.peak_bytes as f64 / (1u64 << 20) as f64
    );
    outcome
}

#[test]
fn mutated_pngs_read_or_fail_cleanly_within_bounds() {
    let outcome = run(cases_from_env(DEFAULT_CASES));
    assert!(outcome.panics.is_empty(), "{:#?}", outcome.panics);
}

#[test]
#[ignore = "long: 10,000 cases (BENCHMARKS.md)"]
fn ten_thousand_mutations() {
    let outcome = run(10_000);
    assert!(outcome.panics.is_empty(), "{:#?}", outcome.panics);
}

/// The valid bases decode to what was encoded (the RGB one pixel for pixel).
#[test]
fn the_unmutated_pngs_read() {
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    for (k, png) in bases().iter().enumerate() {
        let path = dir.path().join(format!("base{k}.png"));
        std::fs::write(&path, png).unwrap();
        let image = read_png(&path).unwrap();
        if k == 0 {
            assert_eq!(image.shape(), [96, 128, 3]);
            assert_eq!(
                image.as_bytes()[(5 * 128 + 9) * 3 + 1],
                (9 * 7 + 5 * 3 + 40) as u8
            );
        }
    }
}

/// The regression test of the decoding limits: a 100-byte file whose header claims a
/// 12,000 × 12,000 RGB image (432 MB, under the `image` crate's default 512 MiB limit, so the
/// decoder allocated it all before finding the data missing; `to_rgb8` then copied it) is refused
/// before the decoder allocates the image.
#[test]
fn a_small_file_claiming_a_huge_image_is_refused_before_allocating() {
    let _serial = serial();
    let mut png = encode(4, 4, image::ExtendedColorType::Rgb8);
    png[16..20].copy_from_slice(&12_000u32.to_be_bytes());
    png[20..24].copy_from_slice(&12_000u32.to_be_bytes());
    let ihdr = chunks(&png)[0];
    fix_crc(&mut png, ihdr);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("huge.png");
    std::fs::write(&path, &png).unwrap();
    let before = reset_peak();
    let msg = read_png(&path).unwrap_err().to_string();
    let peak = peak_growth(before);
    assert!(peak < 16 << 20, "{peak} bytes allocated");
    assert!(
        msg.contains("huge.png") && msg.contains("limit") && !msg.contains('\n'),
        "{msg}"
    );
    // Within the side limit but over the allocation limit (16-bit RGBA, 8192²: 512 MiB).
    let mut png = encode(4, 4, image::ExtendedColorType::Rgb8);
    png[16..20].copy_from_slice(&MAX_SIDE_PX.to_be_bytes());
    png[20..24].copy_from_slice(&MAX_SIDE_PX.to_be_bytes());
    png[24] = 16;
    png[25] = 6;
    let ihdr = chunks(&png)[0];
    fix_crc(&mut png, ihdr);
    std::fs::write(&path, &png).unwrap();
    reset_peak();
    let msg = read_png(&path).unwrap_err().to_string();
    assert!((peak_growth(before)) < MAX_DECODE_BYTES as usize, "{msg}");
    assert!(msg.contains("huge.png") && msg.contains("limit"), "{msg}");
}
