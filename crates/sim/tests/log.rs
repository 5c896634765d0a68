//! The MCAP grasp log: round trip, determinism, truncated/corrupt tails, bad files.

use std::io::Cursor;

use regrasp_sim::log::{
    read_log, read_raw_log, synthetic_record, GraspLogEvent, GraspLogReader, LogWriter, Topic,
    GRASP_GAP_NS,
};
use regrasp_sim::record::GraspRecord;
use regrasp_sim::SimError;

fn records(n: u32) -> Vec<GraspRecord> {
    (0..n)
        .map(|i| synthetic_record(if i < 2 { "bar" } else { "mug" }, i, 11))
        .collect()
}

/// Writes the records into memory; returns the bytes and the file length after each grasp
/// (what a run killed right after that grasp leaves).
fn write_mem(records: &[GraspRecord]) -> (Vec<u8>, Vec<u64>) {
    let mut w = LogWriter::new(Cursor::new(Vec::new()), "mem.mcap").unwrap();
    for r in records {
        w.write_grasp(r).unwrap();
    }
    let bytes = w.into_inner().unwrap().into_inner();
    let ends = (1..=records.len())
        .map(|k| {
            let mut w = LogWriter::new(Cursor::new(Vec::new()), "mem.mcap").unwrap();
            for r in &records[..k] {
                w.write_grasp(r).unwrap();
            }
            w.abandon().into_inner().len() as u64
        })
        .collect();
    (bytes, ends)
}

fn read_bytes(bytes: &[u8]) -> (Vec<GraspRecord>, Option<SimError>, bool) {
    let mut reader = GraspLogReader::new("mem.mcap");
    let mut rest = bytes;
    let mut grasps = Vec::new();
    while let Some(event) = reader.next_event() {
        match event {
            Ok(GraspLogEvent::ReadRequest(n)) => {
                let n = n.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            Ok(GraspLogEvent::Grasp(raw)) => grasps.push(raw.decode("mem.mcap").unwrap()),
            Err(e) => return (grasps, Some(e), reader.error_is_fatal()),
        }
    }
    (grasps, None, false)
}

fn assert_same(a: &GraspRecord, b: &GraspRecord) {
    assert_eq!(a.info, b.info);
    assert_eq!(a.imprints.left, b.imprints.left);
    assert_eq!(a.imprints.right, b.imprints.right);
    assert_eq!(a.background.left, b.background.left);
    assert_eq!(a.background.right, b.background.right);
    assert!((a.imprints.captured_t_s - b.imprints.captured_t_s).abs() < 1e-9);
    assert_eq!(
        a.regrasp_imprints.as_ref().map(|p| (&p.left, &p.right)),
        b.regrasp_imprints.as_ref().map(|p| (&p.left, &p.right))
    );
    assert_eq!(a.loadcells, b.loadcells);
    assert_eq!(a.hand_poses.len(), b.hand_poses.len());
    for (p, q) in a.hand_poses.iter().zip(&b.hand_poses) {
        assert!((p.t_s - q.t_s).abs() < 1e-9);
        assert_eq!(p.world_from_hand.position_m, q.world_from_hand.position_m);
        assert!((p.world_from_hand.yaw_rad - q.world_from_hand.yaw_rad).abs() < 1e-12);
    }
}

#[test]
fn round_trip_through_a_file() {
    let recs = records(3);
    assert!(recs[1].regrasp_imprints.is_some() && recs[0].regrasp_imprints.is_none());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut w = LogWriter::create(&path).unwrap();
    for r in &recs {
        w.write_grasp(r).unwrap();
    }
    assert_eq!(w.grasps_written(), 3);
    w.finish().unwrap();
    let log = read_log(&path).unwrap();
    assert!(log.tail.is_none(), "{:?}", log.tail);
    assert_eq!(log.grasps.len(), 3);
    for (a, b) in recs.iter().zip(&log.grasps) {
        assert_same(a, b);
    }
}

#[test]
fn same_records_give_the_same_bytes_and_raw_copies_are_exact() {
    let recs = records(3);
    let (a, _) = write_mem(&recs);
    let (b, _) = write_mem(&recs);
    assert_eq!(a, b);

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.mcap");
    std::fs::write(&path, &a).unwrap();
    let raw = read_raw_log(&path).unwrap();
    assert_eq!(raw.grasps.len(), 3);
    assert_eq!(raw.grasps[2].messages.last().unwrap().topic, Topic::Grasp);
    let mut w = LogWriter::new(Cursor::new(Vec::new()), "copy.mcap").unwrap();
    for g in &raw.grasps {
        w.write_raw(g).unwrap();
    }
    assert_eq!(w.into_inner().unwrap().into_inner(), a);
}

#[test]
fn grasps_follow_each_other_in_time() {
    let recs = records(3);
    let (bytes, _) = write_mem(&recs);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.mcap");
    std::fs::write(&path, &bytes).unwrap();
    let raw = read_raw_log(&path).unwrap();
    let mut last_end = 0;
    for (k, g) in raw.grasps.iter().enumerate() {
        let first = g.messages.iter().map(|m| m.log_time_ns).min().unwrap();
        let end = g.end_time_ns();
        assert!(g.messages.iter().all(|m| m.log_time_ns <= end));
        if k > 0 {
            assert_eq!(first, last_end + GRASP_GAP_NS);
        }
        last_end = end;
    }
}

#[test]
fn a_cut_file_yields_exactly_the_complete_grasps_before_the_cut() {
    let recs = records(4);
    let (bytes, ends) = write_mem(&recs);
    // Deterministic "random" cut points, plus the exact grasp boundaries.
    let mut cuts: Vec<usize> = (1..40u64)
        .map(|k| ((k * 2_654_435_761) % bytes.len() as u64) as usize)
        .collect();
    cuts.extend(ends.iter().map(|&e| e as usize));
    cuts.extend([0, 3, 8, 9, bytes.len() - 1]);
    for cut in cuts {
        let (grasps, err, fatal) = read_bytes(&bytes[..cut]);
        let complete = ends.iter().filter(|&&e| e as usize <= cut).count();
        assert!(
            grasps.len() == complete || grasps.len() == complete + 1,
            "cut {cut}: {} grasps, {complete} complete",
            grasps.len()
        );
        for (a, b) in recs.iter().zip(&grasps) {
            assert_same(a, b);
        }
        if cut < 8 {
            assert!(fatal, "cut {cut}: {err:?}");
        } else {
            assert!(!fatal, "cut {cut}: {err:?}");
        }
    }
}

#[test]
fn a_damaged_last_chunk_keeps_the_grasps_before_it() {
    let recs = records(3);
    let (mut bytes, ends) = write_mem(&recs);
    let mid = (ends[1] + (ends[2] - ends[1]) / 2) as usize;
    for b in &mut bytes[mid..mid + 16] {
        *b ^= 0x5a;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("damaged.mcap");
    std::fs::write(&path, &bytes).unwrap();
    let log = read_log(&path).unwrap();
    assert_eq!(log.grasps.len(), 2);
    let tail = log.tail.expect("the damage is reported").to_string();
    assert!(
        tail.contains("damaged.mcap") && tail.contains("after 2 complete grasps"),
        "{tail}"
    );
}

fn err_of(path: &std::path::Path) -> String {
    read_log(path).expect_err("must fail").to_string()
}

#[test]
fn bad_files_give_clear_errors_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.mcap");
    assert!(err_of(&missing).contains("missing.mcap"));

    let empty = dir.path().join("empty.mcap");
    std::fs::write(&empty, b"").unwrap();
    let e = err_of(&empty);
    assert!(e.contains("empty.mcap") && e.contains("empty"), "{e}");

    let text = dir.path().join("notes.mcap");
    std::fs::write(&text, b"this is a text file, not an MCAP recording\n").unwrap();
    let e = err_of(&text);
    assert!(e.contains("notes.mcap") && e.contains("not an MCAP"), "{e}");

    // A valid MCAP whose /grasp channel has another schema.
    let wrong = dir.path().join("wrong.mcap");
    {
        let mut w = mcap::Writer::new(std::fs::File::create(&wrong).unwrap()).unwrap();
        let schema = w.add_schema("other.Thing", "jsonschema", b"{}").unwrap();
        let ch = w
            .add_channel(schema, "/grasp", "json", &Default::default())
            .unwrap();
        let header = mcap::records::MessageHeader {
            channel_id: ch,
            sequence: 0,
            log_time: 0,
            publish_time: 0,
        };
        w.write_to_known_channel(&header, b"{}").unwrap();
        w.finish().unwrap();
    }
    let e = err_of(&wrong);
    assert!(
        e.contains("wrong.mcap") && e.contains("wrong schema on /grasp"),
        "{e}"
    );

    // A valid MCAP of something else entirely.
    let foreign = dir.path().join("foreign.mcap");
    {
        let mut w = mcap::Writer::new(std::fs::File::create(&foreign).unwrap()).unwrap();
        let ch = w
            .add_channel(0, "/chatter", "json", &Default::default())
            .unwrap();
        let header = mcap::records::MessageHeader {
            channel_id: ch,
            sequence: 0,
            log_time: 0,
            publish_time: 0,
        };
        w.write_to_known_channel(&header, b"{}").unwrap();
        w.finish().unwrap();
    }
    let e = err_of(&foreign);
    assert!(
        e.contains("foreign.mcap") && e.contains("not a grasp log"),
        "{e}"
    );
    assert!(read_raw_log(&foreign).is_err());

    // A log with no complete grasp: fine for resume, an error for a dataset.
    let headers_only = dir.path().join("headers.mcap");
    LogWriter::create(&headers_only).unwrap().finish().unwrap();
    let e = err_of(&headers_only);
    assert!(
        e.contains("headers.mcap") && e.contains("no complete grasp"),
        "{e}"
    );
    assert_eq!(read_raw_log(&headers_only).unwrap().grasps.len(), 0);
}

#[test]
fn inconsistent_records_are_refused() {
    let mut r = synthetic_record("bar", 0, 1);
    r.info.label = 1.5;
    let mut w = LogWriter::new(Cursor::new(Vec::new()), "mem.mcap").unwrap();
    let e = w.write_grasp(&r).unwrap_err().to_string();
    assert!(e.contains("bar/0") && e.contains("label"), "{e}");
    let mut r = synthetic_record("bar", 0, 1);
    r.loadcells[0][3].t_s = -1.0;
    r.loadcells[0].sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    assert!(w.write_grasp(&r).is_err());
}
