//! Mutations of valid object and gripper descriptions (URDF, OBJ and STL meshes, the sensor
//! config): every loader returns a value or one clean error naming the file, never panics, stays
//! within a memory bound and returns within a time bound.
//!
//! (Over 700 lines on purpose: one mutation family per format, sharing the case stream and the
//! bounds; the families are independent sections.)
//!
//! Every case is a pure function of its number (a splitmix64 stream), so a failure names a case
//! that reproduces. `cargo test -p regrasp-sim --release --test urdf_mutations` runs
//! [`DEFAULT_CASES`] cases per target; `REGRASP_MUTATIONS=10000` (or the ignored test
//! `ten_thousand_mutations_per_target`) runs more, with a summary line per target on stderr;
//! `REGRASP_MUTATION_CASE=k` runs case `k` alone and prints what it was.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use regrasp_testkit::{
    case_stream, cases_from_env, panic_text, peak_growth, reset_peak, serial, CountingAllocator,
    SplitMix,
};

use regrasp_sim::gripper::GripperSpec;
use regrasp_sim::objects::ObjectSpec;

/// Cases per target in a plain `cargo test`.
const DEFAULT_CASES: usize = 60;
/// What one case may allocate beyond what was live before it, bytes.
const MEMORY_BOUND: usize = 1 << 30;
/// How long one case may take.
const TIME_BOUND: Duration = Duration::from_secs(10);

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// Numbers written over a number of the file.
const NUMBERS: [&str; 18] = [
    "1e308",
    "-1e308",
    "1e39",
    "-1e39",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "-0",
    "1e-45",
    "1e-320",
    "18446744073709551616",
    "4294967296",
    "-9223372036854775809",
    "1e3",
    "",
];

/// Byte spans `[start, end)` of the numbers in a text (a digit, or a sign or dot before one,
/// and what follows of digits, dots, signs and exponents).
fn number_spans(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut i = 0;
    let numeric = |b: u8| b.is_ascii_digit() || matches!(b, b'.' | b'-' | b'+' | b'e' | b'E');
    while i < text.len() {
        let starts = text[i].is_ascii_digit()
            || (matches!(text[i], b'-' | b'.')
                && text.get(i + 1).is_some_and(|b| b.is_ascii_digit()));
        let after_word = i > 0 && (text[i - 1].is_ascii_alphanumeric() || text[i - 1] == b'_');
        if starts && !after_word {
            let mut j = i + 1;
            while j < text.len() && numeric(text[j]) {
                j += 1;
            }
            spans.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    spans
}

/// Byte spans of the attributes (` name="value"`, with the space before it).
fn attribute_spans(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    for eq in 0..text.len().saturating_sub(1) {
        if text[eq] != b'=' || !matches!(text[eq + 1], b'"' | b'\'') {
            continue;
        }
        let quote = text[eq + 1];
        let mut start = eq;
        while start > 0 && (text[start - 1].is_ascii_alphanumeric() || text[start - 1] == b'_') {
            start -= 1;
        }
        if start == 0 || text[start - 1] != b' ' {
            continue;
        }
        if let Some(close) = text[eq + 2..].iter().position(|&b| b == quote) {
            spans.push((start - 1, eq + 2 + close + 1));
        }
    }
    spans
}

/// Byte spans of the tags (`<...>`).
fn tag_spans(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    for (i, &b) in text.iter().enumerate() {
        if b == b'<' {
            if let Some(close) = text[i..].iter().position(|&c| c == b'>') {
                spans.push((i, i + close + 1));
            }
        }
    }
    spans
}

/// Starts of the lines.
fn line_starts(text: &[u8]) -> Vec<usize> {
    std::iter::once(0)
        .chain(
            text.iter()
                .enumerate()
                .filter(|(_, &b)| b == b'\n')
                .map(|(i, _)| i + 1),
        )
        .filter(|&i| i < text.len())
        .collect()
}

/// One mutation of a text file (`a`), `b` a second valid file of the same kind.
fn mutate_text(a: &[u8], b: &[u8], rng: &mut SplitMix) -> (String, Vec<u8>) {
    let n = a.len();
    let mut bytes = a.to_vec();
    // A file without spans of the kind (a binary STL has no tags) is left as it is.
    let pick = |spans: &[(usize, usize)], rng: &mut SplitMix| {
        spans.get(rng.below(spans.len())).copied().unwrap_or((0, 0))
    };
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
        3..=5 => {
            // One to three numbers replaced by huge, negative, NaN, infinite or empty values.
            let spans = number_spans(a);
            let mut chosen: Vec<_> = (0..1 + rng.below(3)).map(|_| pick(&spans, rng)).collect();
            chosen.sort_unstable();
            chosen.dedup();
            let mut out = Vec::new();
            let mut from = 0;
            let mut said = Vec::new();
            for (s, e) in chosen {
                if s < from {
                    continue;
                }
                let value = NUMBERS[rng.below(NUMBERS.len())];
                out.extend_from_slice(&a[from..s]);
                out.extend_from_slice(value.as_bytes());
                said.push(format!(
                    "{:?} at {s} -> {value:?}",
                    String::from_utf8_lossy(&a[s..e])
                ));
                from = e;
            }
            out.extend_from_slice(&a[from..]);
            bytes = out;
            format!("numbers replaced: {}", said.join(", "))
        }
        6 => {
            let spans = attribute_spans(a);
            let (s, e) = pick(&spans, rng);
            bytes = [&a[..s], &a[e..]].concat();
            format!("attribute {:?} deleted", String::from_utf8_lossy(&a[s..e]))
        }
        7 => {
            let spans = tag_spans(a);
            let (s, e) = pick(&spans, rng);
            bytes = [&a[..s], &a[e..]].concat();
            format!("tag {:?} deleted", String::from_utf8_lossy(&a[s..e]))
        }
        8 => {
            // A run of lines copied to another place (duplicate links, joints, cycles).
            let lines = line_starts(a);
            let from = lines[rng.below(lines.len())];
            let to = lines
                .iter()
                .copied()
                .find(|&l| l > from + rng.below(400))
                .unwrap_or(n);
            let at = lines[rng.below(lines.len())];
            bytes = [&a[..at], &a[from..to], &a[at..]].concat();
            format!("bytes {from}..{to} copied to {at}")
        }
        _ => {
            let at = rng.below(n);
            let k = (1 + rng.below(16)).min(n - at);
            for byte in &mut bytes[at..at + k] {
                *byte = rng.next_u64() as u8;
            }
            format!("{k} random bytes at {at}")
        }
    };
    (what, bytes)
}

/// One mutation of a binary STL: its triangle count or a float overwritten, or a text mutation
/// of its bytes.
fn mutate_stl(a: &[u8], b: &[u8], rng: &mut SplitMix) -> (String, Vec<u8>) {
    let mut bytes = a.to_vec();
    match rng.below(3) {
        0 => {
            let count = [u32::MAX, 1 << 31, 1 << 24, 0, 13, 11, 1][rng.below(7)];
            bytes[80..84].copy_from_slice(&count.to_le_bytes());
            (format!("triangle count set to {count}"), bytes)
        }
        1 => {
            let at = 84 + 4 * rng.below((a.len() - 84) / 4);
            let value = [
                f32::NAN,
                f32::INFINITY,
                -f32::INFINITY,
                f32::MAX,
                1e30,
                -1e30,
                0.0,
            ][rng.below(7)];
            bytes[at..at + 4].copy_from_slice(&value.to_le_bytes());
            (format!("float at {at} set to {value}"), bytes)
        }
        _ => mutate_text(a, b, rng),
    }
}

/// A 40 × 20 × 10 mm box as OBJ text.
fn box_obj() -> String {
    let mut obj = String::from("# a 40 x 20 x 10 mm box\no block\n");
    for v in box_vertices() {
        obj += &format!("v {} {} {}\n", v[0], v[1], v[2]);
    }
    obj += "vn 0 0 1\nvt 0 0\n";
    for f in BOX_FACES {
        obj += &format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    obj
}

/// The same box as binary STL.
fn box_stl() -> Vec<u8> {
    let v = box_vertices();
    let mut out = vec![0u8; 80];
    out[..12].copy_from_slice(b"binary block");
    out.extend_from_slice(&(BOX_FACES.len() as u32).to_le_bytes());
    for f in BOX_FACES {
        out.extend_from_slice(&[0u8; 12]); // normal
        for &k in &f {
            for c in v[k] {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    }
    out
}

fn box_vertices() -> [[f32; 3]; 8] {
    let mut v = [[0.0; 3]; 8];
    for (k, p) in v.iter_mut().enumerate() {
        let s = |bit: usize| if k >> bit & 1 == 1 { 1.0 } else { -1.0 };
        *p = [0.02 * s(0), 0.01 * s(1), 0.005 * s(2)];
    }
    v
}

const BOX_FACES: [[usize; 3]; 12] = [
    [0, 2, 1],
    [1, 2, 3],
    [4, 5, 6],
    [5, 7, 6],
    [0, 1, 4],
    [1, 5, 4],
    [2, 6, 3],
    [3, 6, 7],
    [0, 4, 2],
    [2, 4, 6],
    [1, 3, 5],
    [3, 7, 5],
];

/// An object of two links joined by a fixed joint, one with a mesh collision.
fn two_link_urdf(mesh: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="two_part">
  <link name="base">
    <contact><lateral_friction value="0.7"/></contact>
    <inertial><origin xyz="0.01 0 0" rpy="0 0 0.3"/><mass value="0.2"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="2e-4" iyz="0" izz="2e-4"/></inertial>
    <collision><origin xyz="0 0 0"/><geometry><mesh filename="package://pkg/{mesh}" scale="1 1 2"/></geometry></collision>
  </link>
  <link name="cap">
    <inertial><mass value="0.05"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.01" length="0.02"/></geometry></collision>
    <collision><geometry><capsule radius="0.005" length="0.01"/></geometry></collision>
  </link>
  <joint name="cap_joint" type="fixed"><origin xyz="0.03 0 0" rpy="0 0 0"/>
    <parent link="base"/><child link="cap"/></joint>
</robot>
"#
    )
}

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")
}

/// Which loader a target exercises, and which of its files the cases mutate.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Target {
    /// `ObjectSpec::from_urdf_file` on a mutated object URDF.
    ObjectUrdf,
    /// A valid URDF whose OBJ or STL mesh is mutated.
    Mesh,
    /// `GripperSpec::from_files` with a mutated gripper URDF or sensor config.
    Gripper,
}

/// The valid files of a target: (file name, bytes) groups; a case mutates one file of a group
/// (the first unless the group says otherwise) and keeps the others.
struct Bases {
    /// Object URDFs (the shipped ones and the two-link mesh object).
    objects: Vec<(String, Vec<u8>)>,
    obj: Vec<u8>,
    stl: Vec<u8>,
    gripper_urdf: Vec<u8>,
    sensor: Vec<u8>,
}

fn bases() -> Bases {
    let mut objects = Vec::new();
    for name in [
        "dog_bone",
        "blue_tube",
        "tomato_can",
        "logitech_mouse",
        "staples_box",
        "metal_bar",
    ] {
        let path = assets().join("objects").join(format!("{name}.urdf"));
        objects.push((format!("{name}.urdf"), std::fs::read(&path).unwrap()));
    }
    let procedural = regrasp_sim::procedural::procedural_urdf(3, 1);
    objects.push(("procedural.urdf".into(), procedural.urdf.into_bytes()));
    objects.push((
        "two_part.urdf".into(),
        two_link_urdf("block.obj").into_bytes(),
    ));
    let gripper = assets().join("gripper");
    Bases {
        objects,
        obj: box_obj().into_bytes(),
        stl: box_stl(),
        gripper_urdf: std::fs::read(gripper.join("wsg50_gelslim.urdf")).unwrap(),
        sensor: std::fs::read(gripper.join("wsg50_gelslim.sensor.json")).unwrap(),
    }
}

/// A case: files to write (name, bytes), the file the loader opens, the mutated file, and what
/// was done.
struct Case {
    what: String,
    files: Vec<(String, Vec<u8>)>,
    mutated: String,
}

fn make_case(target: Target, bases: &Bases, rng: &mut SplitMix) -> Case {
    match target {
        Target::ObjectUrdf => {
            let (name, a) = &bases.objects[rng.below(bases.objects.len())];
            let (_, b) = &bases.objects[rng.below(bases.objects.len())];
            let (what, bytes) = mutate_text(a, b, rng);
            Case {
                what: format!("{name}: {what}"),
                files: vec![
                    (name.clone(), bytes),
                    ("block.obj".into(), bases.obj.clone()),
                ],
                mutated: name.clone(),
            }
        }
        Target::Mesh => {
            let stl = rng.below(2) == 1;
            let (mesh, what, bytes) = if stl {
                let (what, bytes) = mutate_stl(&bases.stl, bases.obj.as_slice(), rng);
                ("block.stl", what, bytes)
            } else {
                let (what, bytes) = mutate_text(&bases.obj, &bases.stl, rng);
                ("block.obj", what, bytes)
            };
            Case {
                what: format!("{mesh}: {what}"),
                files: vec![
                    ("two_part.urdf".into(), two_link_urdf(mesh).into_bytes()),
                    (mesh.into(), bytes),
                ],
                mutated: mesh.into(),
            }
        }
        Target::Gripper => {
            let (urdf, sensor, what, mutated) = if rng.below(4) == 0 {
                let (what, bytes) = mutate_text(&bases.sensor, &bases.gripper_urdf, rng);
                (bases.gripper_urdf.clone(), bytes, what, "g.sensor.json")
            } else {
                let other = &bases.objects[rng.below(bases.objects.len())].1;
                let b = if rng.below(2) == 0 {
                    other
                } else {
                    &bases.gripper_urdf
                };
                let (what, bytes) = mutate_text(&bases.gripper_urdf, b, rng);
                (bytes, bases.sensor.clone(), what, "g.urdf")
            };
            Case {
                what: format!("{mutated}: {what}"),
                files: vec![("g.urdf".into(), urdf), ("g.sensor.json".into(), sensor)],
                mutated: mutated.into(),
            }
        }
    }
}

/// Loads a case's files with the target's loader; on success, checks the result and exercises
/// what the cell asks of it. The error line, if any.
fn load(target: Target, dir: &Path) -> Option<String> {
    match target {
        Target::ObjectUrdf | Target::Mesh => {
            let name = if target == Target::Mesh {
                "two_part.urdf".to_string()
            } else {
                std::fs::read_dir(dir)
                    .unwrap()
                    .filter_map(|e| e.ok())
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .find(|n| n.ends_with(".urdf"))
                    .unwrap()
            };
            match ObjectSpec::from_urdf_file(&dir.join(&name)) {
                Ok(spec) => {
                    assert!(spec.mass_kg.is_finite() && spec.mass_kg > 0.0, "{spec:?}");
                    assert!(spec.inertia_kg_m2.iter().flatten().all(|x| x.is_finite()));
                    assert!(spec.friction.is_finite() && spec.friction >= 0.0);
                    assert!(!spec.parts.is_empty());
                    let size = spec.size_m();
                    assert!(size.iter().all(|s| s.is_finite() && *s > 0.0), "{size:?}");
                    let _ = spec.mass_properties();
                    None
                }
                Err(e) => Some(e.to_string()),
            }
        }
        Target::Gripper => {
            match GripperSpec::from_files(&dir.join("g.urdf"), &dir.join("g.sensor.json")) {
                Ok(g) => {
                    assert!(g.stroke_m().is_finite() && g.stroke_m() > 0.0);
                    let footprint = g.finger_footprint_m();
                    assert!(
                        g.max_opening_m().is_finite()
                            && g.fingertip_z_m().is_finite()
                            && footprint.iter().all(|x| x.is_finite()),
                        "{g:?}"
                    );
                    let _ = g.palm_bottom_z_m();
                    None
                }
                Err(e) => Some(e.to_string()),
            }
        }
    }
}

/// What a run did.
#[derive(Debug, Default)]
struct Outcome {
    panics: Vec<String>,
    loaded: usize,
    refused: usize,
    peak_bytes: usize,
    slowest: Duration,
}

fn check_case(k: usize, target: Target, case: &Case, dir: &Path, outcome: &mut Outcome) {
    let case_dir = dir.join(format!("case{k}"));
    std::fs::create_dir_all(&case_dir).unwrap();
    for (name, bytes) in &case.files {
        std::fs::write(case_dir.join(name), bytes).unwrap();
    }
    let verbose = std::env::var_os("REGRASP_MUTATION_CASE").is_some();
    if verbose {
        eprintln!("case {k} ({target:?}): {}", case.what);
    }
    let before = reset_peak();
    let start = Instant::now();
    let result = catch_unwind(AssertUnwindSafe(|| load(target, &case_dir)));
    let elapsed = start.elapsed();
    let peak = peak_growth(before);
    outcome.peak_bytes = outcome.peak_bytes.max(peak);
    outcome.slowest = outcome.slowest.max(elapsed);
    if verbose {
        eprintln!("case {k}: {result:?}, peak {peak} bytes, {elapsed:?}");
    } else {
        std::fs::remove_dir_all(&case_dir).unwrap();
    }
    let ctx = format!("case {k} ({target:?}, {})", case.what);
    assert!(peak < MEMORY_BOUND, "{ctx}: {peak} bytes allocated");
    assert!(elapsed < TIME_BOUND, "{ctx}: took {elapsed:?}");
    match result {
        Err(p) => outcome
            .panics
            .push(format!("{ctx}: {}", panic_text(p.as_ref()))),
        Ok(None) => outcome.loaded += 1,
        Ok(Some(line)) => {
            assert!(!line.contains('\n'), "{ctx}: not one line: {line}");
            // The error names the file at fault: the mutated one, or the URDF that uses it.
            let names_a_file = line.contains(&case.mutated)
                || case
                    .files
                    .iter()
                    .any(|(n, _)| n.ends_with(".urdf") && line.contains(&format!("case{k}/{n}")));
            assert!(names_a_file, "{ctx}: the error names no file: {line}");
            outcome.refused += 1;
        }
    }
}

fn run(target: Target, cases: usize) -> Outcome {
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
    let salt = target as u64 + 1;
    for k in (0..cases).filter(|k| only.is_none_or(|o| o == *k)) {
        let mut rng = case_stream(0x0DF5 * salt, k);
        let checked = catch_unwind(AssertUnwindSafe(|| {
            let case = make_case(target, &bases, &mut rng);
            check_case(k, target, &case, dir.path(), &mut outcome)
        }));
        if let Err(p) = checked {
            // A failed assertion of the check itself, or a bad mutation (not a loader panic).
            std::panic::set_hook(hook);
            panic!("{}", panic_text(p.as_ref()));
        }
    }
    std::panic::set_hook(hook);
    eprintln!(
        "{target:?} mutations: {cases} cases ({} loaded, {} refused), {} panics, {:.1} s, \
         slowest case {:.0} ms, peak {:.1} MiB allocated per case",
        outcome.loaded,
        outcome.refused,
        outcome.panics.len(),
        start.elapsed().as_secs_f64(),
        outcome.slowest.as_secs_f64() * 1e3,
        outcome.peak_bytes as f64 / (1u64 << 20) as f64
    );
    outcome
}

#[test]
fn mutated_object_urdfs_load_or_fail_cleanly() {
    let outcome = run(Target::ObjectUrdf, cases_from_env(DEFAULT_CASES));
    assert!(outcome.panics.is_empty(), "{:#?}", outcome.panics);
}

#[test]
fn mutated_meshes_load_or_fail_cleanly() {
    let outcome = run(Target::Mesh, cases_from_env(DEFAULT_CASES));
    assert!(outcome.panics.is_empty(), "{:#?}", outcome.panics);
}

#[test]
fn mutated_gripper_descriptions_load_or_fail_cleanly() {
    let outcome = run(Target::Gripper, cases_from_env(DEFAULT_CASES));
    assert!(outcome.panics.is_empty(), "{:#?}", outcome.panics);
}

#[test]
#[ignore = "long: 10,000 cases per target (BENCHMARKS.md)"]
fn ten_thousand_mutations_per_target() {
    let mut panics = Vec::new();
    for target in [Target::ObjectUrdf, Target::Mesh, Target::Gripper] {
        panics.extend(run(target, 10_000).panics);
    }
    assert!(panics.is_empty(), "{panics:#?}");
}

/// The valid bases load: the mutations start from files the loaders accept.
#[test]
fn the_unmutated_files_load() {
    let _serial = serial();
    let bases = bases();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("block.obj"), &bases.obj).unwrap();
    std::fs::write(dir.path().join("block.stl"), &bases.stl).unwrap();
    for (name, bytes) in &bases.objects {
        std::fs::write(dir.path().join(name), bytes).unwrap();
        ObjectSpec::from_urdf_file(&dir.path().join(name)).unwrap();
    }
    let stl = dir.path().join("stl.urdf");
    std::fs::write(&stl, two_link_urdf("block.stl")).unwrap();
    let o = ObjectSpec::from_urdf_file(&stl).unwrap();
    assert!((o.mass_kg - 0.25).abs() < 1e-9);
    std::fs::write(dir.path().join("g.urdf"), &bases.gripper_urdf).unwrap();
    std::fs::write(dir.path().join("g.sensor.json"), &bases.sensor).unwrap();
    GripperSpec::from_files(
        &dir.path().join("g.urdf"),
        &dir.path().join("g.sensor.json"),
    )
    .unwrap();
}

/// Found by reading the loader beside the suite: fixed joints that lead from a pad back to its
/// finger made the finger walk loop for ever. Now an error naming the file and the cycle.
#[test]
fn a_cycle_of_fixed_joints_below_a_finger_is_an_error_not_a_hang() {
    let bases = bases();
    let urdf = String::from_utf8(bases.gripper_urdf).unwrap().replace(
        "</robot>",
        r#"  <joint name="back_to_the_finger" type="fixed">
    <parent link="left_pad"/>
    <child link="left_finger"/>
  </joint>
</robot>"#,
    );
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("loop.urdf"), urdf).unwrap();
    std::fs::write(dir.path().join("g.sensor.json"), &bases.sensor).unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let d = dir.path().to_path_buf();
    std::thread::spawn(move || {
        let r = GripperSpec::from_files(&d.join("loop.urdf"), &d.join("g.sensor.json"));
        let _ = tx.send(r.map(|_| ()).map_err(|e| e.to_string()));
    });
    let msg = rx
        .recv_timeout(Duration::from_secs(20))
        .expect("the gripper loader hangs on a joint cycle")
        .unwrap_err();
    assert!(
        msg.contains("loop.urdf") && msg.contains("cycle") && !msg.contains('\n'),
        "{msg}"
    );
}

/// Found by the suite (case 39 of the object URDFs, a deleted `<sphere .../>`): urdf-rs's XML
/// errors span two lines; the loader's error is one.
#[test]
fn a_malformed_urdf_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(assets().join("objects/dog_bone.urdf"))
        .unwrap()
        .replacen(r#"<sphere radius="0.0220"/>"#, "", 1);
    let path = dir.path().join("no_sphere.urdf");
    std::fs::write(&path, text).unwrap();
    let msg = ObjectSpec::from_urdf_file(&path).unwrap_err().to_string();
    assert!(
        msg.contains("no_sphere.urdf") && msg.contains("malformed") && !msg.contains('\n'),
        "{msg}"
    );
}

/// Found by the suite (mesh cases 52 and 70: one STL coordinate set to 1e30 or f32::MAX, and
/// flat meshes): parry's convex decomposition panicked ("A compound shape must contain at least
/// one shape", `MissingSupportPoint`). Now one error naming the mesh.
#[test]
fn meshes_far_from_the_origin_or_flat_are_errors_not_panics() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("two_part.urdf");
    std::fs::write(&urdf, two_link_urdf("block.stl")).unwrap();
    let mut far = box_stl();
    far[84 + 12..84 + 16].copy_from_slice(&1e30f32.to_le_bytes());
    let mut flat = box_stl();
    for t in 0..12 {
        for v in 0..3 {
            let z = 84 + 50 * t + 12 + 12 * v + 8;
            flat[z..z + 4].copy_from_slice(&0f32.to_le_bytes());
        }
    }
    for (bytes, problem) in [(far, "from the origin"), (flat, "flat")] {
        std::fs::write(dir.path().join("block.stl"), bytes).unwrap();
        let msg = ObjectSpec::from_urdf_file(&urdf).unwrap_err().to_string();
        assert!(
            msg.contains("two_part.urdf") && msg.contains("block.stl") && msg.contains(problem),
            "{msg}"
        );
    }
}

/// Found by the suite (70 of 3,000 object cases): an origin or a primitive size of `NaN`,
/// `1e39` or `-inf` loaded, as an object of NaN or infinite size. Now refused, naming the link.
#[test]
fn non_finite_or_huge_origins_and_sizes_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(assets().join("objects/dog_bone.urdf")).unwrap();
    let origin = r#"<origin xyz="0.0700 0.0160 0.0000" rpy="0.000000 0.000000 0.000000"/>"#;
    for (old, new, problem) in [
        (origin, origin.replacen("0.0700", "NaN", 1), "origin"),
        (origin, origin.replacen("0.000000", "-1e39", 1), "origin"),
        (origin, origin.replacen("0.0160", "4294967296", 1), "origin"),
        (
            r#"radius="0.0220""#,
            r#"radius="1e39""#.to_string(),
            "sphere radius",
        ),
        (
            r#"radius="0.0220""#,
            r#"radius="1e-45""#.to_string(),
            "sphere radius",
        ),
        (
            r#"<mass value="0.172"/>"#,
            r#"<mass value="1e308"/>"#.to_string(),
            "mass",
        ),
    ] {
        assert!(base.contains(old), "{old}");
        let path = dir.path().join("bad.urdf");
        // Every occurrence: the visuals' copies are not read.
        std::fs::write(&path, base.replace(old, &new)).unwrap();
        let msg = ObjectSpec::from_urdf_file(&path).unwrap_err().to_string();
        assert!(
            msg.contains("bad.urdf") && msg.contains(problem),
            "{new}: {msg}"
        );
    }
}

/// A sensor config of `1e9` px per axis (every imprint the cell renders has that size) is
/// refused when the gripper loads, not when the first grasp allocates it.
#[test]
fn a_huge_sensor_resolution_is_refused() {
    let bases = bases();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("g.urdf"), &bases.gripper_urdf).unwrap();
    let sensor = String::from_utf8(bases.sensor)
        .unwrap()
        .replacen("96", "1000000000", 1);
    std::fs::write(dir.path().join("g.sensor.json"), sensor).unwrap();
    let msg = GripperSpec::from_files(
        &dir.path().join("g.urdf"),
        &dir.path().join("g.sensor.json"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        msg.contains("g.sensor.json") && msg.contains("resolution_px"),
        "{msg}"
    );
}
