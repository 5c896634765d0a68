//! `regrasp collect --merge`: the parts of a run (`--shard K/N`) joined into the file the whole
//! run writes, byte for byte (the path of `collect --ray`); parts that do not make one run are
//! one-line errors with exit code 2.

use std::path::Path;
use std::process::Output;

mod common;
use common::regrasp;

/// Two objects (whose cell calibrations differ: each records its own noise tailoring), five
/// grasps each, every grasp regrasped by its exploration motion.
const RUN: [&str; 9] = [
    "collect",
    "--objects",
    "air_freshener,conair_brush",
    "--grasps-per-object",
    "5",
    "--seed",
    "3",
    "--random-regrasp-mm",
    "30",
];

fn collect(cwd: &Path, extra: &[&str], out: &str) {
    let done = regrasp(&[&RUN[..], extra, &["--out", out][..]].concat(), cwd);
    assert!(done.status.success(), "{done:?}");
}

fn assert_one_line_error(out: &Output, needle: &str) {
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains(needle), "{stderr}");
}

#[test]
fn merged_parts_equal_the_whole_run_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let cwd = dir.path();
    collect(cwd, &[], "whole.mcap");
    for k in 0..3 {
        collect(cwd, &["--shard", &format!("{k}/3")], &format!("p{k}.mcap"));
    }
    // The parts in any order.
    let merged = regrasp(
        &[
            "collect",
            "--merge",
            "p2.mcap",
            "p0.mcap",
            "p1.mcap",
            "--out",
            "merged.mcap",
        ],
        cwd,
    );
    assert!(merged.status.success(), "{merged:?}");
    let stdout = String::from_utf8_lossy(&merged.stdout);
    assert!(
        stdout.contains("merged.mcap: 10 grasps (merged from 3 parts"),
        "{stdout}"
    );
    let whole = std::fs::read(cwd.join("whole.mcap")).unwrap();
    assert!(whole == std::fs::read(cwd.join("merged.mcap")).unwrap());
    // A run in one part merges into itself.
    let single = regrasp(
        &["collect", "--merge", "whole.mcap", "--out", "again.mcap"],
        cwd,
    );
    assert!(single.status.success(), "{single:?}");
    assert!(whole == std::fs::read(cwd.join("again.mcap")).unwrap());
}

#[test]
fn parts_that_are_not_one_run_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let cwd = dir.path();
    for k in 0..3 {
        collect(cwd, &["--shard", &format!("{k}/3")], &format!("p{k}.mcap"));
    }
    let mut other_seed = RUN.to_vec();
    other_seed[6] = "4";
    let done = regrasp(
        &[
            &other_seed[..],
            &["--shard", "1/3", "--out", "other_seed.mcap"][..],
        ]
        .concat(),
        cwd,
    );
    assert!(done.status.success(), "{done:?}");
    let missing = regrasp(
        &[
            "collect", "--merge", "p0.mcap", "p2.mcap", "--out", "m.mcap",
        ],
        cwd,
    );
    assert_one_line_error(&missing, "a part missing, repeated or of another split?");
    let repeated = regrasp(
        &[
            "collect", "--merge", "p0.mcap", "p1.mcap", "p1.mcap", "p2.mcap", "--out", "m.mcap",
        ],
        cwd,
    );
    assert_one_line_error(&repeated, "a part missing, repeated or of another split?");
    let other = regrasp(
        &[
            "collect",
            "--merge",
            "p0.mcap",
            "other_seed.mcap",
            "p2.mcap",
            "--out",
            "m.mcap",
        ],
        cwd,
    );
    assert_one_line_error(&other, "not of the same run");
    let into_a_part = regrasp(&["collect", "--merge", "p0.mcap", "--out", "p0.mcap"], cwd);
    assert_one_line_error(&into_a_part, "is one of the parts");
    let absent = regrasp(&["collect", "--merge", "nope.mcap", "--out", "m.mcap"], cwd);
    assert_one_line_error(&absent, "nope.mcap");
    assert!(
        !cwd.join("m.mcap").exists(),
        "a failed merge leaves no file"
    );
    let with_shard = regrasp(
        &[
            "collect", "--merge", "p0.mcap", "--shard", "0/2", "--out", "m.mcap",
        ],
        cwd,
    );
    assert_one_line_error(&with_shard, "--shard");
}
