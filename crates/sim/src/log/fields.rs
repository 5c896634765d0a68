//! Checks that the length-prefixed fields of one MCAP record fit inside it.
//!
//! The `mcap` crate parses strings and byte arrays with `binrw`, which reserves a field's
//! claimed length (up to 4 GiB for a `u32` prefix) before reading it: a record whose string
//! length is garbage would make the parser allocate gigabytes, or abort. [`check_record_fields`]
//! walks the record's layout (the MCAP specification's) and refuses any length that runs past
//! the record's end, before the record reaches the parser.

/// Reads a record body field by field, refusing lengths past its end.
struct Fields<'a> {
    body: &'a [u8],
    pos: usize,
}

impl<'a> Fields<'a> {
    fn take(&mut self, n: u64, what: &str) -> Result<&'a [u8], String> {
        let left = self.body.len() - self.pos;
        if n > left as u64 {
            return Err(format!(
                "{what} of {n} bytes at {} runs past the record's {} bytes",
                self.pos,
                self.body.len()
            ));
        }
        let n = n as usize;
        let out = &self.body[self.pos..self.pos + n];
        self.pos += n;
        Ok(out)
    }

    fn fixed(&mut self, n: u64) -> Result<(), String> {
        self.take(n, "a fixed field").map(|_| ())
    }

    fn u32_len(&mut self) -> Result<u64, String> {
        let b = self.take(4, "a length")?;
        Ok(u64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])))
    }

    fn u64_len(&mut self) -> Result<u64, String> {
        let b = self.take(8, "a length")?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }

    /// A string or byte array with a `u32` length prefix.
    fn str(&mut self, what: &str) -> Result<(), String> {
        let n = self.u32_len()?;
        self.take(n, what).map(|_| ())
    }

    /// A byte array with a `u64` length prefix.
    fn bytes64(&mut self, what: &str) -> Result<(), String> {
        let n = self.u64_len()?;
        self.take(n, what).map(|_| ())
    }

    /// A map or array given by its byte length (`u32`); a string map's strings are checked too.
    fn map(&mut self, strings: bool, what: &str) -> Result<(), String> {
        let n = self.u32_len()?;
        let region = self.take(n, what)?;
        if strings {
            let mut inner = Fields {
                body: region,
                pos: 0,
            };
            while inner.pos < region.len() {
                inner.str("a map key")?;
                inner.str("a map value")?;
            }
        }
        Ok(())
    }
}

/// Checks the length fields of a record with `opcode` and `body` (not a chunk: a chunk's
/// header is checked by the framing guard and its records by its CRC).
///
/// # Errors
/// What runs past the record's end, naming the field.
pub fn check_record_fields(opcode: u8, body: &[u8]) -> Result<(), String> {
    let mut f = Fields { body, pos: 0 };
    match opcode {
        // Header: profile, library.
        0x01 => {
            f.str("the profile")?;
            f.str("the library name")?;
        }
        // Footer: summary start, summary offset start, crc.
        0x02 => f.fixed(20)?,
        // Schema: id, name, encoding, data.
        0x03 => {
            f.fixed(2)?;
            f.str("a schema name")?;
            f.str("a schema encoding")?;
            f.str("schema data")?;
        }
        // Channel: id, schema id, topic, message encoding, metadata.
        0x04 => {
            f.fixed(4)?;
            f.str("a topic")?;
            f.str("a message encoding")?;
            f.map(true, "channel metadata")?;
        }
        // Message: channel id, sequence, log time, publish time, then the data.
        0x05 => f.fixed(22)?,
        // Message index: channel id, (time, offset) array.
        0x07 => {
            f.fixed(2)?;
            f.map(false, "a message index")?;
        }
        // Chunk index: times, chunk offset and length, message index offsets, message index
        // length, compression, compressed and uncompressed sizes.
        0x08 => {
            f.fixed(32)?;
            f.map(false, "message index offsets")?;
            f.fixed(8)?;
            f.str("a compression name")?;
            f.fixed(16)?;
        }
        // Attachment: times, name, media type, data, crc.
        0x09 => {
            f.fixed(16)?;
            f.str("an attachment name")?;
            f.str("a media type")?;
            f.bytes64("attachment data")?;
            f.fixed(4)?;
        }
        // Attachment index: offset, length, times, data size, name, media type.
        0x0A => {
            f.fixed(40)?;
            f.str("an attachment name")?;
            f.str("a media type")?;
        }
        // Statistics: counts, times, per-channel message counts.
        0x0B => {
            f.fixed(8 + 2 + 4 * 4 + 16)?;
            f.map(false, "channel message counts")?;
        }
        // Metadata: name, map.
        0x0C => {
            f.str("a metadata name")?;
            f.map(true, "metadata")?;
        }
        // Metadata index: offset, length, name.
        0x0D => {
            f.fixed(16)?;
            f.str("a metadata name")?;
        }
        // Summary offset: group opcode, start, length.
        0x0E => f.fixed(17)?,
        // Data end: crc.
        0x0F => f.fixed(4)?,
        // Unknown opcodes are skipped by the parser.
        _ => {}
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(v: &mut Vec<u8>, text: &str) {
        v.extend_from_slice(&(text.len() as u32).to_le_bytes());
        v.extend_from_slice(text.as_bytes());
    }

    #[test]
    fn sound_records_pass_and_long_fields_are_refused() {
        let mut header = Vec::new();
        s(&mut header, "");
        s(&mut header, "mcap-rust");
        assert_eq!(check_record_fields(0x01, &header), Ok(()));
        let mut bad = header.clone();
        bad[4..8].copy_from_slice(&0xFD2F_B528u32.to_le_bytes());
        let e = check_record_fields(0x01, &bad).unwrap_err();
        assert!(
            e.contains("library name") && e.contains("4247762216"),
            "{e}"
        );

        let mut channel = vec![1, 0, 1, 0];
        s(&mut channel, "/grasp");
        s(&mut channel, "json");
        let mut map = Vec::new();
        s(&mut map, "k");
        s(&mut map, "v");
        channel.extend_from_slice(&(map.len() as u32).to_le_bytes());
        channel.extend_from_slice(&map);
        assert_eq!(check_record_fields(0x04, &channel), Ok(()));
        // A key length inside the map that runs past the map.
        let at = channel.len() - map.len();
        channel[at..at + 4].copy_from_slice(&1000u32.to_le_bytes());
        assert!(check_record_fields(0x04, &channel).is_err());

        assert!(check_record_fields(0x05, &[0; 21]).is_err());
        assert_eq!(check_record_fields(0x05, &[0; 22]), Ok(()));
        assert_eq!(check_record_fields(0x7f, &[]), Ok(()));
    }
}
