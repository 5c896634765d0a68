//! The grasp-log reader's sans-IO core on arbitrary bytes, fed in pieces whose size the first
//! byte picks: it must return grasps or an error, never panic or allocate without bound
//! (libFuzzer's `-rss_limit_mb`, 2 GB by default, catches the latter).
#![no_main]

use libfuzzer_sys::fuzz_target;
use regrasp_sim::log::{GraspLogEvent, GraspLogReader};

fuzz_target!(|data: &[u8]| {
    let Some((&first, mut rest)) = data.split_first() else {
        return;
    };
    let piece = [61, 4096, 1 << 20][usize::from(first) % 3];
    let mut reader = GraspLogReader::new("fuzz.mcap");
    while let Some(event) = reader.next_event() {
        match event {
            Ok(GraspLogEvent::ReadRequest(n)) => {
                let buf = reader.insert(n.min(piece));
                let k = buf.len().min(rest.len());
                buf[..k].copy_from_slice(&rest[..k]);
                reader.notify_read(k);
                rest = &rest[k..];
            }
            Ok(GraspLogEvent::Grasp(raw)) => {
                if raw.decode("fuzz.mcap").is_err() {
                    return;
                }
            }
            Err(_) => return,
        }
    }
});
