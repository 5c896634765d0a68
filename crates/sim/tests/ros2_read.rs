//! The readers on ROS 2 bags: an exported bag reads back as the native log it came from, and a
//! lab's recording (written here with the `mcap` crate's writer, `ros2` profile, CDR) reads
//! through a topic map. Python's `tests/python/test_ros2_read.py` does the same with a bag
//! written by `rosbags`, a writer nobody here wrote.

use std::collections::BTreeMap;
use std::path::Path;

use regrasp_sim::log::ros2::cdr::encode;
use regrasp_sim::log::ros2::msgs::{Bytes, Header, Image};
use regrasp_sim::log::ros2::{export_ros2, is_ros2_bag, Time, TopicMap};
use regrasp_sim::log::{read_log, synthetic_record, GraspSource, LogWriter};
use regrasp_sim::record::GraspRecord;

fn native_log(dir: &Path, n: u32) -> std::path::PathBuf {
    let path = dir.join("run.mcap");
    let mut writer = LogWriter::create(&path).unwrap();
    for i in 0..n {
        let mut record = synthetic_record(if i % 2 == 0 { "box" } else { "mug" }, i, 5);
        if i == 1 {
            record.regrasp_imprints = Some(record.imprints.clone());
            record.info.regrasp = Some(regrasp_sim::record::RegraspInfo {
                motion_in_hand_m: [0.012, 0.0],
                t0_s: record.info.t0_s + 1.0,
                ti_s: None,
                label: 1.0,
                drop_time_s: None,
            });
        }
        writer.write_grasp(&record).unwrap();
    }
    writer.finish().unwrap();
    path
}

fn read(path: &Path, map: Option<&TopicMap>) -> Vec<GraspRecord> {
    GraspSource::open(path, map)
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap()
}

/// Everything equal; load-cell times to the nanosecond the bag's stamps keep.
fn assert_same(bag: &GraspRecord, native: &GraspRecord) {
    assert_eq!(bag.info, native.info);
    assert_eq!(bag.imprints, native.imprints);
    assert_eq!(bag.background, native.background);
    assert_eq!(bag.regrasp_imprints, native.regrasp_imprints);
    assert_eq!(bag.hand_poses, native.hand_poses);
    assert_eq!(bag.object_poses, native.object_poses);
    assert_eq!(bag.depth, native.depth);
    for (b, n) in bag.loadcells.iter().zip(&native.loadcells) {
        assert_eq!(b.len(), n.len());
        for (b, n) in b.iter().zip(n) {
            assert_eq!(b.force_n, n.force_n);
            assert!((b.t_s - n.t_s).abs() <= 1e-9, "{} vs {}", b.t_s, n.t_s);
        }
    }
}

#[test]
fn an_exported_bag_reads_back_as_its_native_log() {
    let dir = tempfile::tempdir().unwrap();
    let native = native_log(dir.path(), 4);
    let bag = dir.path().join("bag");
    export_ros2(&native, &bag, |_| {}).unwrap();
    let expected = read_log(&native).unwrap().grasps;
    assert!(expected[1].regrasp_imprints.is_some());
    assert!(expected[0].depth.is_some() && !expected[0].object_poses.is_empty());

    assert!(is_ros2_bag(&bag).unwrap());
    assert!(!is_ros2_bag(&native).unwrap());
    // The directory, and its MCAP file on its own.
    let file = std::fs::read_dir(&bag)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "mcap"))
        .unwrap();
    assert!(is_ros2_bag(&file).unwrap());
    for path in [&bag, &file] {
        let got = read(path, None);
        assert_eq!(got.len(), expected.len());
        for (g, e) in got.iter().zip(&expected) {
            assert_same(g, e);
        }
    }
}

#[test]
fn a_truncated_bag_keeps_its_complete_grasps() {
    let dir = tempfile::tempdir().unwrap();
    // More grasps than one 8 MiB chunk holds, so that the cut leaves whole chunks before it.
    let native = native_log(dir.path(), 40);
    let bag = dir.path().join("bag");
    export_ros2(&native, &bag, |_| {}).unwrap();
    let file = std::fs::read_dir(&bag)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "mcap"))
        .unwrap();
    let bytes = std::fs::read(&file).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 3 / 4]).unwrap();
    let mut source = GraspSource::open(&cut, None).unwrap();
    let mut good = 0;
    let err = loop {
        match source.next() {
            Some(Ok(_)) => good += 1,
            Some(Err(e)) => break e.to_string(),
            None => panic!("a truncated bag must end in an error"),
        }
    };
    assert!((1..40).contains(&good), "{good} grasps before the cut");
    assert!(!source.error_is_fatal());
    assert!(err.contains("cut.mcap"), "{err}");
}

/// A lab's recording: profile `ros2`, CDR, `ros2msg` schemas, as rosbag2 writes it.
struct Recording {
    writer: mcap::Writer<std::io::BufWriter<std::fs::File>>,
    channels: BTreeMap<String, u16>,
    seq: u32,
}

impl Recording {
    fn create(path: &Path) -> Self {
        let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
        let writer = mcap::WriteOptions::new()
            .profile("ros2")
            .create(file)
            .unwrap();
        Self {
            writer,
            channels: BTreeMap::new(),
            seq: 0,
        }
    }

    fn channel(&mut self, topic: &str, type_name: &str) -> u16 {
        if let Some(&id) = self.channels.get(topic) {
            return id;
        }
        let schema = self
            .writer
            .add_schema(type_name, "ros2msg", b"# not needed by the reader\n")
            .unwrap();
        let id = self
            .writer
            .add_channel(schema, topic, "cdr", &BTreeMap::new())
            .unwrap();
        self.channels.insert(topic.to_string(), id);
        id
    }

    fn write(&mut self, topic: &str, type_name: &str, t_ms: u64, data: &[u8]) {
        let channel_id = self.channel(topic, type_name);
        self.seq += 1;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.seq,
            log_time: t_ms * 1_000_000,
            publish_time: t_ms * 1_000_000,
        };
        self.writer.write_to_known_channel(&header, data).unwrap();
    }

    fn image(&mut self, topic: &str, t_ms: u64, value: u8) {
        // 2 x 3 bgr8 frames; the value marks which frame it is.
        let data = [value; 18];
        let msg = Image {
            header: Header {
                stamp: Time::from_ns(t_ms * 1_000_000),
                frame_id: "gelslim",
            },
            height: 2,
            width: 3,
            encoding: "bgr8",
            is_bigendian: 0,
            step: 9,
            data: Bytes(&data),
        };
        let mut out = Vec::new();
        encode(&msg, &mut out).unwrap();
        self.write(topic, "sensor_msgs/msg/Image", t_ms, &out);
    }

    fn label(&mut self, topic: &str, t_ms: u64, held: bool) {
        let mut out = Vec::new();
        encode(&held, &mut out).unwrap();
        self.write(topic, "std_msgs/msg/Bool", t_ms, &out);
    }

    fn finish(mut self) {
        self.writer.finish().unwrap();
    }
}

fn map(entries: &[&str]) -> TopicMap {
    let owned: Vec<String> = entries.iter().map(|s| s.to_string()).collect();
    TopicMap::parse(&owned).unwrap().unwrap()
}

#[test]
fn a_recording_reads_through_a_topic_map_with_labels_and_first_frame_backgrounds() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lab_run.mcap");
    let mut rec = Recording::create(&path);
    let (l, r, y) = ("/gs_left/image", "/gs_right/image", "/grasp/held");
    rec.image(l, 0, 10); // backgrounds: each sensor's first frame
    rec.image(r, 1, 20);
    rec.label(y, 2, true); // before any grasp: belongs to nothing here
    rec.image(l, 100, 11);
    rec.image(r, 101, 21);
    rec.label(y, 500, true);
    rec.image(r, 1000, 22);
    rec.image(l, 1001, 12);
    rec.label(y, 1500, false);
    rec.image(l, 2000, 13);
    rec.image(r, 2001, 23); // the last grasp: no label
    rec.finish();

    let grasps = read(
        &path,
        Some(&map(&[
            &format!("left={l}"),
            &format!("right={r}"),
            &format!("label={y}"),
        ])),
    );
    assert_eq!(grasps.len(), 3);
    let g = &grasps[0];
    assert_eq!(g.info.grasp_id, "lab_run/0");
    assert_eq!(g.info.object, "lab_run");
    assert_eq!(g.imprints.left.as_bytes()[0], 11);
    assert_eq!(g.imprints.right.as_bytes()[0], 21);
    assert_eq!(g.background.left.as_bytes()[0], 10);
    assert_eq!(g.background.right.as_bytes()[0], 20);
    assert_eq!(
        (g.imprints.left.height_px(), g.imprints.left.width_px()),
        (2, 3)
    );
    assert!((g.background.captured_t_s + 0.1).abs() < 1e-12);
    assert_eq!(g.info.label, 1.0);
    assert_eq!(grasps[1].imprints.left.as_bytes()[0], 12);
    assert_eq!(grasps[1].info.label, 0.0);
    assert!(grasps[2].info.label.is_nan());
}

#[test]
fn an_event_topic_takes_the_latest_frames_of_a_stream() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("stream.mcap");
    let mut rec = Recording::create(&path);
    let (l, r, bl, br) = ("/l", "/r", "/l/bg", "/r/bg");
    rec.image(bl, 0, 1);
    rec.image(br, 0, 2);
    // A 30 Hz stream; the event marks the frames to use.
    for k in 0..10u8 {
        rec.image(l, 33 * u64::from(k), 100 + k);
        rec.image(r, 33 * u64::from(k) + 1, 200 + k);
        if k == 4 || k == 8 {
            let mut out = Vec::new();
            encode(&Time::from_ns(0), &mut out).unwrap();
            rec.write(
                "/closed",
                "builtin_interfaces/msg/Time",
                33 * u64::from(k) + 2,
                &out,
            );
        }
    }
    rec.finish();
    let m = map(&[
        "left=/l",
        "right=/r",
        "left_background=/l/bg",
        "right_background=/r/bg",
        "event=/closed",
    ]);
    let grasps = read(&path, Some(&m));
    assert_eq!(grasps.len(), 2);
    assert_eq!(grasps[0].imprints.left.as_bytes()[0], 104);
    assert_eq!(grasps[0].imprints.right.as_bytes()[0], 204);
    assert_eq!(grasps[1].imprints.left.as_bytes()[0], 108);
    assert_eq!(grasps[0].background.left.as_bytes()[0], 1);
    assert_eq!(grasps[0].background.right.as_bytes()[0], 2);
}

fn error(path: &Path, m: Option<&TopicMap>) -> (String, bool) {
    let mut source = match GraspSource::open(path, m) {
        Ok(s) => s,
        Err(e) => return (e.to_string(), true),
    };
    loop {
        match source.next() {
            Some(Ok(_)) => {}
            Some(Err(e)) => return (e.to_string(), source.error_is_fatal()),
            None => panic!("expected an error"),
        }
    }
}

#[test]
fn bad_recordings_give_one_line_naming_the_file_and_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lab.mcap");
    let mut rec = Recording::create(&path);
    rec.image("/cam/a", 0, 1);
    rec.image("/cam/b", 0, 1);
    let deep = Image {
        header: Header {
            stamp: Time::from_ns(0),
            frame_id: "",
        },
        height: 1,
        width: 1,
        encoding: "16UC1",
        is_bigendian: 0,
        step: 2,
        data: Bytes(&[0, 0]),
    };
    let mut out = Vec::new();
    encode(&deep, &mut out).unwrap();
    rec.write("/depth", "sensor_msgs/msg/Image", 5, &out);
    rec.finish();

    // Not an export, no map.
    let (e, fatal) = error(&path, None);
    assert!(fatal);
    assert!(
        e.contains("lab.mcap") && e.contains("not a `regrasp export ros2` bag"),
        "{e}"
    );
    assert!(
        e.contains("/cam/a, /cam/b, /depth") && e.contains("--topic"),
        "{e}"
    );
    // Mapped topics absent.
    let (e, _) = error(&path, Some(&map(&["left=/gs/l", "right=/cam/b"])));
    assert!(
        e.contains("no messages on the mapped topic(s) left=/gs/l"),
        "{e}"
    );
    assert!(!e.contains('\n'));
    // An encoding the readers do not take.
    let (e, _) = error(&path, Some(&map(&["left=/cam/a", "right=/depth"])));
    assert!(
        e.contains("/depth") && e.contains("\"16UC1\" is not one of rgb8, bgr8, mono8"),
        "{e}"
    );
    // A topic of another type.
    let (e, _) = error(
        &path,
        Some(&map(&["left=/cam/a", "right=/cam/b", "label=/depth"])),
    );
    assert!(
        e.contains("/depth: label type sensor_msgs/msg/Image is not one of"),
        "{e}"
    );
    // A map on a native log.
    let native = native_log(dir.path(), 1);
    let (e, _) = error(&native, Some(&map(&["left=/a", "right=/b"])));
    assert!(
        e.contains("native grasp log") && e.contains("left=/a right=/b"),
        "{e}"
    );
    // A directory without MCAP files.
    let empty = dir.path().join("empty_bag");
    std::fs::create_dir(&empty).unwrap();
    std::fs::write(empty.join("x_0.db3"), b"").unwrap();
    let (e, _) = error(&empty, None);
    assert!(
        e.contains("sqlite3") && e.contains("ros2 bag convert"),
        "{e}"
    );
}

#[test]
fn labels_outside_the_unit_interval_and_double_labels_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lab.mcap");
    let mut rec = Recording::create(&path);
    rec.image("/l", 0, 1);
    rec.image("/r", 0, 1);
    rec.image("/l", 10, 2);
    rec.image("/r", 10, 2);
    let mut out = Vec::new();
    encode(&2.0f64, &mut out).unwrap();
    rec.write("/y", "std_msgs/msg/Float64", 20, &out);
    rec.finish();
    let (e, _) = error(&path, Some(&map(&["left=/l", "right=/r", "label=/y"])));
    assert!(
        e.contains("label 2 at t = 0.020 s is outside [0, 1]"),
        "{e}"
    );

    let path = dir.path().join("twice.mcap");
    let mut rec = Recording::create(&path);
    rec.image("/l", 0, 1);
    rec.image("/r", 0, 1);
    rec.image("/l", 10, 2);
    rec.image("/r", 10, 2);
    rec.label("/y", 20, true);
    rec.label("/y", 30, false);
    rec.finish();
    let (e, _) = error(&path, Some(&map(&["left=/l", "right=/r", "label=/y"])));
    assert!(e.contains("two labels for grasp 0"), "{e}");
}

/// `src` (one MCAP file) copied to `dst` without the messages on `drop`.
fn copy_without(src: &Path, dst: &Path, drop: &str) {
    let bytes = std::fs::read(src).unwrap();
    let file = std::io::BufWriter::new(std::fs::File::create(dst).unwrap());
    let mut out = mcap::WriteOptions::new()
        .profile("ros2")
        .create(file)
        .unwrap();
    let mut channels = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == drop {
            continue;
        }
        let id = *channels.entry(m.channel.id).or_insert_with(|| {
            let s = m.channel.schema.as_ref().unwrap();
            let schema = out.add_schema(&s.name, &s.encoding, &s.data).unwrap();
            out.add_channel(schema, &m.channel.topic, "cdr", &BTreeMap::new())
                .unwrap()
        });
        let header = mcap::records::MessageHeader {
            channel_id: id,
            sequence: m.sequence,
            log_time: m.log_time,
            publish_time: m.publish_time,
        };
        out.write_to_known_channel(&header, &m.data).unwrap();
    }
    out.finish().unwrap();
}

#[test]
fn a_camera_info_without_its_depth_image_and_the_reverse_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let native = native_log(dir.path(), 2);
    let bag = dir.path().join("bag");
    export_ros2(&native, &bag, |_| {}).unwrap();
    let file = bag.join("bag_0.mcap");
    assert!(file.is_file());
    for (drop, expected) in [
        (
            "/camera/depth",
            "/camera/camera_info without a matching /camera/depth image",
        ),
        (
            "/camera/camera_info",
            "/camera/depth without its /camera/camera_info",
        ),
        (
            "/tf_static",
            "/camera/depth without the camera's frame in /tf_static",
        ),
    ] {
        let cut = dir
            .path()
            .join(format!("cut{}.mcap", drop.replace('/', "_")));
        copy_without(&file, &cut, drop);
        let (e, fatal) = error(&cut, None);
        assert!(fatal, "{e}");
        assert!(e.contains(expected) && e.contains("grasp box/0"), "{e}");
        assert!(!e.contains('\n'));
    }
}
