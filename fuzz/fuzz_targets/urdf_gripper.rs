//! The gripper URDF parser on arbitrary text with the shipped sensor config: a gripper or an
//! error, never a panic or a hang.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use regrasp_sim::gripper::GripperSpec;

const SENSOR: &str = include_str!("../../assets/gripper/wsg50_gelslim.sensor.json");

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(g) = GripperSpec::from_strs(
        text,
        Path::new("fuzz.urdf"),
        SENSOR,
        Path::new("fuzz.sensor.json"),
    ) {
        assert!(g.stroke_m().is_finite());
    }
});
