//! CDR, the ROS 2 wire format: the 4-byte encapsulation header, then the message in plain
//! little-endian CDR (serde, by the `cdr-encoding` crate of the RustDDS project).
//!
//! Plain CDR aligns every primitive to its own size, counted from the end of the encapsulation
//! header; strings are a `u32` length including the terminating NUL, the bytes and the NUL;
//! sequences a `u32` count and the elements; fixed arrays (`float64[3]`) the elements only.

use byteorder::LittleEndian;
use serde::Serialize;

/// The encapsulation header of little-endian plain CDR (`CDR_LE`), as ROS 2 writes it.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Encodes `message` as a ROS 2 serialized message into `out` (cleared first; reuse it across
/// messages to keep one allocation).
///
/// # Errors
/// The encoder's, which a message of this module's types never produces (it only fails on a
/// sequence of unknown length or a failing writer; a `Vec` does not fail).
///
/// ```
/// use regrasp_sim::log::ros2::cdr::encode;
/// use regrasp_sim::log::ros2::Time;
/// let mut out = Vec::new();
/// encode(&Time { sec: 1, nanosec: 2 }, &mut out).unwrap();
/// assert_eq!(out, [0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0]);
/// ```
pub fn encode<T: Serialize>(message: &T, out: &mut Vec<u8>) -> Result<(), cdr_encoding::Error> {
    out.clear();
    out.extend_from_slice(&CDR_LE_HEADER);
    cdr_encoding::to_writer::<T, LittleEndian, &mut Vec<u8>>(out, message)
}

#[cfg(test)]
mod tests {
    use super::super::msgs::*;
    use super::*;

    fn bytes<T: Serialize>(m: &T) -> Vec<u8> {
        let mut out = Vec::new();
        encode(m, &mut out).expect("encodes");
        out
    }

    fn stamp() -> Time {
        Time {
            sec: 0x0102_0304,
            nanosec: 5,
        }
    }

    #[test]
    fn header_is_time_then_nul_terminated_string() {
        let h = Header {
            stamp: stamp(),
            frame_id: "ab",
        };
        let expected: Vec<u8> = [
            &CDR_LE_HEADER[..],
            &[4, 3, 2, 1, 5, 0, 0, 0],    // sec (i32 LE), nanosec
            &[3, 0, 0, 0, b'a', b'b', 0], // length incl. NUL, bytes, NUL
        ]
        .concat();
        assert_eq!(bytes(&h), expected);
    }

    #[test]
    fn image_aligns_u32_after_u8_and_writes_data_as_one_sequence() {
        let data = [9u8, 8, 7, 6, 5, 4];
        let img = Image {
            header: Header {
                stamp: stamp(),
                frame_id: "p",
            },
            height: 1,
            width: 2,
            encoding: "rgb8",
            is_bigendian: 0,
            step: 6,
            data: Bytes(&data),
        };
        let expected: Vec<u8> = [
            &CDR_LE_HEADER[..],
            &[4, 3, 2, 1, 5, 0, 0, 0],
            &[2, 0, 0, 0, b'p', 0], // frame_id ends at offset 14
            &[0, 0],                // pad to 16 for the u32
            &[1, 0, 0, 0],          // height
            &[2, 0, 0, 0],          // width
            &[5, 0, 0, 0, b'r', b'g', b'b', b'8', 0], // encoding ends at 33
            &[0],                   // is_bigendian at 33
            &[0, 0],                // pad 34 -> 36
            &[6, 0, 0, 0],          // step
            &[6, 0, 0, 0],          // data length
            &data,
        ]
        .concat();
        assert_eq!(bytes(&img), expected);
    }

    #[test]
    fn wrench_stamped_aligns_f64_to_8_from_after_the_encapsulation() {
        let w = WrenchStamped {
            header: Header {
                stamp: stamp(),
                frame_id: "c",
            },
            wrench: Wrench {
                force: Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: 1.0,
                },
                torque: Vector3::default(),
            },
        };
        let mut expected: Vec<u8> = [
            &CDR_LE_HEADER[..],
            &[4, 3, 2, 1, 5, 0, 0, 0],
            &[2, 0, 0, 0, b'c', 0], // ends at body offset 14
            &[0, 0],                // pad to 16
        ]
        .concat();
        for v in [0.0f64, 0.0, 1.0, 0.0, 0.0, 0.0] {
            expected.extend_from_slice(&v.to_le_bytes());
        }
        assert_eq!(bytes(&w), expected);
        // 1.0 as f64 LE: 00 00 00 00 00 00 f0 3f
        assert_eq!(
            &bytes(&w)[4 + 16 + 16..4 + 16 + 24],
            &[0, 0, 0, 0, 0, 0, 0xf0, 0x3f]
        );
    }

    #[test]
    fn tf_message_is_a_counted_sequence_of_transforms() {
        let t = TransformStamped {
            header: Header {
                stamp: Time { sec: 0, nanosec: 0 },
                frame_id: "w",
            },
            child_frame_id: "h",
            transform: Transform {
                translation: Vector3::default(),
                rotation: Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                },
            },
        };
        let msg = TfMessage {
            transforms: vec![t, t],
        };
        let out = bytes(&msg);
        let body = &out[4..];
        // Two transforms.
        assert_eq!(&body[0..4], &[2, 0, 0, 0]);
        // First: time 4..12, "w" 12..18, pad to 20, "h" 20..26, pad to 32, 7 f64 32..88.
        assert_eq!(&body[12..18], &[2, 0, 0, 0, b'w', 0]);
        assert_eq!(&body[18..20], &[0, 0]);
        assert_eq!(&body[20..26], &[2, 0, 0, 0, b'h', 0]);
        assert_eq!(&body[26..32], &[0; 6]);
        assert_eq!(&body[80..88], &1.0f64.to_le_bytes()); // w
                                                          // Second: time 88..96, "w" 96..102, pad to 104, "h" 104..110, pad to 112, 112..168.
        assert_eq!(&body[104..110], &[2, 0, 0, 0, b'h', 0]);
        assert_eq!(&body[160..168], &1.0f64.to_le_bytes());
        assert_eq!(body.len(), 168);
    }

    #[test]
    fn grasp_fixed_arrays_have_no_length_and_bool_is_one_byte() {
        let nan = f64::NAN;
        let outcome = RegraspOutcome {
            motion_in_hand_m: [0.01, 0.0],
            t0_s: 1.0,
            ti_s: nan,
            label: 1.0,
            drop_time_s: nan,
        };
        let g = Grasp {
            header: Header {
                stamp: Time { sec: 0, nanosec: 0 },
                frame_id: "",
            },
            grasp_id: "",
            index: 7,
            seed: 3,
            object: "",
            object_mass_kg: 0.5,
            set: "",
            proposal_position_m: [1.0, 2.0, 3.0],
            proposal_yaw_rad: 0.0,
            proposal_width_m: 0.0,
            noise_offset_m: 0.0,
            grip_force_n: 30.0,
            t0_s: 0.0,
            ti_s: nan,
            label: 1.0,
            drop_time_s: nan,
            has_regrasp: true,
            regrasp: outcome,
            explored: vec![],
            info_json: "{}",
        };
        let out = bytes(&g);
        let body = &out[4..];
        // time 0..8, "" 8..13, pad 16, "" 16..21, pad 24, index 24..28, pad 32, seed 32..40,
        // "" 40..45, pad 48, mass 48..56, "" 56..61, pad 64, position 64..88 (no length).
        assert_eq!(&body[8..13], &[1, 0, 0, 0, 0]);
        assert_eq!(&body[24..28], &7u32.to_le_bytes());
        assert_eq!(&body[32..40], &3u64.to_le_bytes());
        assert_eq!(&body[48..56], &0.5f64.to_le_bytes());
        assert_eq!(&body[64..72], &1.0f64.to_le_bytes());
        assert_eq!(&body[80..88], &3.0f64.to_le_bytes());
        // yaw, width, noise, grip, t0, ti, label, drop: 88..152; has_regrasp at 152.
        assert_eq!(&body[112..120], &30.0f64.to_le_bytes());
        assert_eq!(body[152], 1);
        // regrasp at 160 (aligned): motion (2 f64, no length).
        assert_eq!(&body[153..160], &[0; 7]);
        assert_eq!(&body[160..168], &0.01f64.to_le_bytes());
        // explored: count 0 at 208, then info_json "{}".
        assert_eq!(&body[208..212], &[0, 0, 0, 0]);
        assert_eq!(&body[212..], &[3, 0, 0, 0, b'{', b'}', 0]);
    }
}
