//! Mutations of valid grasp logs: the reader returns the grasps before the damage and one clean
//! error, never panics, never aborts, and never allocates more than a bound.
//!
//! Every case is a pure function of its number (a splitmix64 stream), so a failure names a case
//! that reproduces. `cargo test -p regrasp-sim --release --test log_mutations` runs
//! [`DEFAULT_CASES`] cases; `REGRASP_MUTATIONS=10000` (or the ignored test
//! `ten_thousand_mutations`) runs more, with a summary line on stderr;
//! `REGRASP_MUTATION_CASE=k` runs case `k` alone, printing what each reader allocated.

use std::io::Cursor;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::time::Instant;

use regrasp_testkit::{
    case_stream, cases_from_env, panic_text, peak_growth, reset_peak, serial, CountingAllocator,
    SplitMix,
};

use regrasp_sim::log::{
    read_log, read_raw_log, synthetic_record, GraspLogEvent, GraspLogReader, LogWriter,
};
use regrasp_sim::record::GraspInfo;

/// Cases in a plain `cargo test`.
const DEFAULT_CASES: usize = 300;
/// What one case may allocate beyond what was live before it, bytes.
const MEMORY_BOUND: usize = 1 << 30;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// A valid log: its bytes, the file length after each grasp's flush, the top-level record
/// starts (opcode offsets) and the grasps' infos.
struct Base {
    bytes: Vec<u8>,
    ends: Vec<usize>,
    records: Vec<usize>,
    infos: Vec<GraspInfo>,
}

fn base(seed: u64, objects: &[&str]) -> Base {
    let recs: Vec<_> = objects
        .iter()
        .enumerate()
        .map(|(i, o)| synthetic_record(o, i as u32, seed))
        .collect();
    let mut w = LogWriter::new(Cursor::new(Vec::new()), "mem.mcap").unwrap();
    let mut ends = Vec::new();
    for r in &recs {
        w.write_grasp(r).unwrap();
        ends.push(w_len(&recs[..=ends.len()]));
    }
    let bytes = w.into_inner().unwrap().into_inner();
    let mut records = Vec::new();
    let mut pos = 8;
    while pos + 9 <= bytes.len() {
        records.push(pos);
        let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap()) as usize;
        pos += 9 + len;
    }
    Base {
        bytes,
        ends,
        records,
        infos: recs.into_iter().map(|r| r.info).collect(),
    }
}

/// Length of a log of `recs` abandoned right after its last flush.
fn w_len(recs: &[regrasp_sim::record::GraspRecord]) -> usize {
    let mut w = LogWriter::new(Cursor::new(Vec::new()), "mem.mcap").unwrap();
    for r in recs {
        w.write_grasp(r).unwrap();
    }
    w.abandon().into_inner().len()
}

/// One mutated file and the number of grasps that must survive it (those whose bytes lie
/// wholly before the first changed byte).
struct Case {
    what: String,
    bytes: Vec<u8>,
    intact_before: usize,
}

const HUGE: [u64; 7] = [
    u64::MAX,
    1 << 63,
    (-1i64 - 0x1000) as u64,
    251_752_978_388_615_249,
    0x7FFF_FFFF_FFFF_FFFF,
    1 << 40,
    u32::MAX as u64 + 1,
];

fn mutate(a: &Base, b: &Base, rng: &mut SplitMix) -> Case {
    let n = a.bytes.len();
    let mut bytes = a.bytes.clone();
    let what = match rng.below(8) {
        0 => {
            let at = rng.below(n);
            let bit = rng.below(8);
            bytes[at] ^= 1 << bit;
            format!("bit {bit} of byte {at} flipped")
        }
        1 | 2 => {
            // An 8-byte field: a record's length, a chunk header field, or anywhere.
            let at = match rng.below(3) {
                0 => a.records[rng.below(a.records.len())] + 1,
                1 => a.records[rng.below(a.records.len())] + 9 + 8 * rng.below(5),
                _ => rng.below(n - 8),
            }
            .min(n - 8);
            let value = match rng.below(3) {
                0 => HUGE[rng.below(HUGE.len())],
                1 => rng.next_u64(),
                _ => (n as u64)
                    .wrapping_add(rng.below(64) as u64)
                    .wrapping_sub(32),
            };
            bytes[at..at + 8].copy_from_slice(&value.to_le_bytes());
            format!("8 bytes at {at} set to {value}")
        }
        3 => {
            let at = rng.below(n);
            bytes.truncate(at);
            format!("truncated at {at}")
        }
        4 => {
            // The tail of the file spliced in at another offset.
            let (x, y) = (rng.below(n), rng.below(n));
            let mut v = a.bytes[..x].to_vec();
            v.extend_from_slice(&a.bytes[y..]);
            bytes = v;
            format!("bytes {y}.. spliced in at {x}")
        }
        5 => {
            // Two valid files spliced.
            let (x, y) = (rng.below(n), rng.below(b.bytes.len()));
            let mut v = a.bytes[..x].to_vec();
            v.extend_from_slice(&b.bytes[y..]);
            bytes = v;
            format!("second file from {y} spliced in at {x}")
        }
        6 => {
            // Two concurrent writers: each wrote its own file at the same offsets; the file
            // holds, piece by piece, whichever wrote last, and zeros where the later truncation
            // left a hole.
            let len = n.max(b.bytes.len());
            let mut v = vec![0u8; len];
            let mut cuts: Vec<usize> = (0..1 + rng.below(6)).map(|_| rng.below(len)).collect();
            cuts.push(len);
            cuts.sort_unstable();
            let mut from = 0;
            for (k, &to) in cuts.iter().enumerate() {
                let src = match (k + rng.below(2)) % 3 {
                    0 => Some(&a.bytes),
                    1 => Some(&b.bytes),
                    _ => None,
                };
                if let Some(src) = src {
                    let end = to.min(src.len());
                    if from < end {
                        v[from..end].copy_from_slice(&src[from..end]);
                    }
                }
                from = to;
            }
            bytes = v;
            format!("two writers interleaved at {cuts:?}")
        }
        _ => {
            // A run of random bytes.
            let at = rng.below(n);
            let k = (1 + rng.below(64)).min(n - at);
            for byte in &mut bytes[at..at + k] {
                *byte = rng.next_u64() as u8;
            }
            format!("{k} random bytes at {at}")
        }
    };
    let first_change = bytes
        .iter()
        .zip(&a.bytes)
        .position(|(x, y)| x != y)
        .unwrap_or(bytes.len().min(n));
    // Grasps wholly before the first changed byte must survive the change.
    let intact_before = a.ends.iter().filter(|&&e| e <= first_change).count();
    Case {
        what,
        bytes,
        intact_before,
    }
}

/// Reads through the sans-IO core (size unknown) in pieces of `piece` bytes; returns the
/// complete grasps' infos and the error, if any.
fn read_sans_io(bytes: &[u8], piece: usize) -> (Vec<GraspInfo>, Option<String>) {
    let mut reader = GraspLogReader::new("mem.mcap");
    let mut rest = bytes;
    let mut infos = Vec::new();
    while let Some(event) = reader.next_event() {
        match event {
            Ok(GraspLogEvent::ReadRequest(n)) => {
                let buf = reader.insert(n.min(piece));
                let k = buf.len().min(rest.len());
                buf[..k].copy_from_slice(&rest[..k]);
                reader.notify_read(k);
                rest = &rest[k..];
            }
            Ok(GraspLogEvent::Grasp(raw)) => match raw.decode("mem.mcap") {
                Ok(r) => infos.push(r.info),
                Err(e) => return (infos, Some(e.to_string())),
            },
            Err(e) => return (infos, Some(e.to_string())),
        }
    }
    (infos, None)
}

/// What one case did.
#[derive(Debug, Default)]
struct Outcome {
    panics: Vec<String>,
    peak_bytes: usize,
}

fn check_case(k: usize, case: &Case, a: &Base, dir: &Path, outcome: &mut Outcome) {
    let path = dir.join(format!("case{k}.mcap"));
    std::fs::write(&path, &case.bytes).unwrap();
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    let before = reset_peak();
    let result = catch_unwind(AssertUnwindSafe(|| {
        let mark = |what: &str| {
            if std::env::var_os("REGRASP_MUTATION_CASE").is_some() {
                let peak = peak_growth(before);
                eprintln!("case {k}: {what}: peak {peak} bytes");
            }
        };
        let decoded = read_log(&path);
        mark("read_log");
        let raw = read_raw_log(&path);
        mark("read_raw_log");
        let piece = [61, 4096, 1 << 20][k % 3];
        let sans_io = read_sans_io(&case.bytes, piece);
        mark("sans-IO");
        (decoded, raw, sans_io)
    }));
    let peak = peak_growth(before);
    outcome.peak_bytes = outcome.peak_bytes.max(peak);
    if std::env::var_os("REGRASP_MUTATION_CASE").is_some() {
        let kept = std::env::temp_dir().join(format!("regrasp_mutation_case{k}.mcap"));
        eprintln!("case {k}: kept as {}", kept.display());
        std::fs::copy(&path, kept).unwrap();
    }
    std::fs::remove_file(&path).unwrap();
    let (decoded, raw, (infos, sans_io_err)) = match result {
        Ok(r) => r,
        Err(p) => {
            let msg = panic_text(p.as_ref());
            outcome
                .panics
                .push(format!("case {k} ({}): {msg}", case.what));
            return;
        }
    };
    let ctx = format!("case {k} ({})", case.what);
    assert!(peak < MEMORY_BOUND, "{ctx}: {peak} bytes allocated");
    match &decoded {
        Ok(log) => {
            assert!(log.grasps.len() >= case.intact_before.min(1), "{ctx}");
            for (g, info) in log.grasps.iter().zip(&a.infos).take(case.intact_before) {
                assert_eq!(&g.info, info, "{ctx}: a grasp before the damage changed");
            }
            assert!(
                log.grasps.len() >= case.intact_before,
                "{ctx}: {} grasps read, {} lie before the damage; tail {:?}",
                log.grasps.len(),
                case.intact_before,
                log.tail.as_ref().map(ToString::to_string)
            );
            if let Some(tail) = &log.tail {
                let line = tail.to_string();
                assert!(
                    line.contains(&name) && !line.contains('\n'),
                    "{ctx}: {line}"
                );
            }
        }
        Err(e) => {
            let line = e.to_string();
            assert!(
                line.contains(&name) && !line.contains('\n'),
                "{ctx}: {line}"
            );
            assert_eq!(case.intact_before, 0, "{ctx}: lost grasps: {line}");
        }
    }
    if let Ok(raw) = &raw {
        assert!(raw.grasps.len() >= case.intact_before, "{ctx}: raw");
    }
    assert!(
        infos.len() >= case.intact_before,
        "{ctx}: sans-IO {sans_io_err:?}"
    );
    for (g, info) in infos.iter().zip(&a.infos).take(case.intact_before) {
        assert_eq!(g, info, "{ctx}: sans-IO");
    }
}

fn run(cases: usize) -> Outcome {
    let _serial = serial();
    let a = base(11, &["bar", "mug", "bar", "mug"]);
    let b = base(12, &["mug", "bar", "mug"]);
    assert!(a.records.len() > 8, "{:?}", a.records);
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
        let mut rng = case_stream(0x5EED, k);
        let case = mutate(&a, &b, &mut rng);
        let checked = catch_unwind(AssertUnwindSafe(|| {
            check_case(k, &case, &a, dir.path(), &mut outcome)
        }));
        if let Err(p) = checked {
            // A failed assertion of the check itself (not a reader panic): report it.
            std::panic::set_hook(hook);
            panic!("{}", panic_text(p.as_ref()));
        }
    }
    std::panic::set_hook(hook);
    eprintln!(
        "log mutations: {cases} cases, {} panics, {:.1} s, peak {:.1} MiB allocated per case",
        outcome.panics.len(),
        start.elapsed().as_secs_f64(),
        outcome.peak_bytes as f64 / (1u64 << 20) as f64
    );
    outcome
}

#[test]
fn mutated_logs_never_panic_and_keep_the_grasps_before_the_damage() {
    let outcome = run(cases_from_env(DEFAULT_CASES));
    assert!(outcome.panics.is_empty(), "{:#?}", outcome.panics);
}

#[test]
#[ignore = "long: 10,000 cases (BENCHMARKS.md)"]
fn ten_thousand_mutations() {
    let outcome = run(10_000);
    assert!(outcome.panics.is_empty(), "{:#?}", outcome.panics);
}

/// The case: a chunk length from another writer (a garbage u64) in the middle of a log.
#[test]
fn a_garbage_chunk_length_is_one_error_after_the_grasps_before_it() {
    let _serial = serial();
    let a = base(11, &["bar", "mug", "bar"]);
    // The first record at or after the second grasp's end: the third grasp's first chunk.
    let at = *a.records.iter().find(|&&r| r >= a.ends[1]).unwrap();
    let mut bytes = a.bytes.clone();
    bytes[at + 1..at + 9].copy_from_slice(&251_752_978_388_615_249u64.to_le_bytes());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("garbage.mcap");
    std::fs::write(&path, &bytes).unwrap();
    let before = reset_peak();
    let log = read_log(&path).unwrap();
    assert!(peak_growth(before) < 64 << 20);
    assert_eq!(log.grasps.len(), 2);
    let tail = log.tail.expect("the damage is reported").to_string();
    assert!(
        tail.contains("garbage.mcap")
            && tail.contains("after 2 complete grasps (the last: mug/1)")
            && tail.contains(&format!("record at byte {at}"))
            && tail.contains("251752978388615249"),
        "{tail}"
    );
}

/// Two writers that truncated and wrote one file: the second run's bytes, then the first run's
/// from where it was when the second started.
#[test]
fn a_log_interleaved_by_two_writers_reads_up_to_the_interleaving() {
    let _serial = serial();
    let a = base(11, &["bar", "mug", "bar"]);
    let b = base(12, &["mug", "bar", "mug", "bar"]);
    // Writer a is mid-way through its third grasp when b's file overtakes it.
    let cut = a.ends[1] + (a.ends[2] - a.ends[1]) / 2;
    let mut bytes = b.bytes.clone();
    bytes[..cut].copy_from_slice(&a.bytes[..cut]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("two.mcap");
    std::fs::write(&path, &bytes).unwrap();
    let log = read_log(&path).unwrap();
    assert_eq!(
        log.grasps.iter().map(|g| &g.info).collect::<Vec<_>>(),
        a.infos[..2].iter().collect::<Vec<_>>()
    );
    let tail = log.tail.expect("the interleaving is reported").to_string();
    assert!(
        tail.contains("two.mcap") && tail.contains("after 2 complete grasps"),
        "{tail}"
    );
}
