//! A guard on the MCAP record framing: every length is checked before anything trusts it.
//!
//! [`FramingGuard`] walks the top-level records of an MCAP file (magic, then `opcode u8,
//! length u64, body`) as its bytes arrive, ahead of the `mcap` reader. A record whose length
//! runs past the end of the file (or past [`MAX_RECORD_BYTES`] when the file's size is
//! unknown), or a chunk whose header is inconsistent (compressed size larger than the record,
//! a decompressed size out of proportion to its compressed size), is **damage** at that record's
//! byte offset: the reader is fed the bytes before it only, so every complete record before the
//! damage is read as usual and nothing after it is trusted. This is what keeps a log interleaved
//! by two writers, or a bit flip in a length field, from making the reader allocate a garbage
//! length (the mcap crate's own `record_length_limit` is set too, see [`record_length_limit`]).

use std::fmt;

use super::fields::check_record_fields;

/// The largest record or decompressed chunk the reader accepts, bytes (1 GiB).
///
/// The writer closes a chunk after each grasp or at 8 MiB; a grasp's messages are a few MiB.
pub const MAX_RECORD_BYTES: u64 = 1 << 30;

/// A chunk may decompress to at most this many times its compressed size, plus
/// [`CHUNK_SLACK_BYTES`].
pub const MAX_CHUNK_RATIO: u64 = 1024;

/// Decompressed bytes allowed beyond [`MAX_CHUNK_RATIO`] × compressed size (64 MiB), so that
/// small, very compressible chunks are never refused.
pub const CHUNK_SLACK_BYTES: u64 = 64 << 20;

/// Longest compression name accepted in a chunk header (the spec's names are `zstd`, `lz4`).
const MAX_COMPRESSION_NAME: usize = 64;

const MAGIC_LEN: u64 = 8;
const OPCODE_LEN: usize = 9;
const CHUNK: u8 = 0x06;
const DATA_END: u8 = 0x0F;
const FOOTER: u8 = 0x02;
/// Chunk header up to and including the compression name's length.
const CHUNK_FIXED: usize = 8 + 8 + 8 + 4 + 4;

/// The mcap reader's `record_length_limit` for a file of `file_size` bytes (None: unknown):
/// the largest decompressed chunk [`FramingGuard`] lets through.
pub fn record_length_limit(file_size: Option<u64>) -> usize {
    let bound = match file_size {
        Some(size) => chunk_bound(size),
        None => MAX_RECORD_BYTES,
    };
    usize::try_from(bound).unwrap_or(usize::MAX)
}

fn chunk_bound(compressed: u64) -> u64 {
    compressed
        .saturating_mul(MAX_CHUNK_RATIO)
        .saturating_add(CHUNK_SLACK_BYTES)
        .min(MAX_RECORD_BYTES)
}

/// Where the framing went wrong and how.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Damage {
    /// Byte offset of the damaged record's opcode in the file.
    pub offset: u64,
    /// What is wrong with it.
    pub reason: String,
}

impl fmt::Display for Damage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "record at byte {}: {}", self.offset, self.reason)
    }
}

#[derive(Debug)]
enum State {
    Magic,
    Header,
    /// A record's body; `chunk` collects a chunk's header while it is read, `fields` any
    /// other record's body, checked by [`check_record_fields`] once whole.
    Body {
        start: u64,
        opcode: u8,
        len: u64,
        remaining: u64,
        chunk: Option<Vec<u8>>,
        fields: Option<Vec<u8>>,
    },
    /// After the data end record or the footer: the reader stops there, nothing to check.
    Trusted,
    Damaged,
}

/// Checks the top-level framing of an MCAP byte stream fed in order from byte 0.
#[derive(Debug)]
pub struct FramingGuard {
    file_size: Option<u64>,
    offset: u64,
    state: State,
    header: Vec<u8>,
    damage: Option<Damage>,
}

impl FramingGuard {
    /// A guard for a file of `file_size` bytes (None if unknown: lengths are then bounded by
    /// [`MAX_RECORD_BYTES`] only).
    pub fn new(file_size: Option<u64>) -> Self {
        Self {
            file_size,
            offset: 0,
            state: State::Magic,
            header: Vec::with_capacity(OPCODE_LEN),
            damage: None,
        }
    }

    /// The damage found so far, if any.
    pub fn damage(&self) -> Option<&Damage> {
        self.damage.as_ref()
    }

    /// Feeds the next bytes; returns how many of them lie before the first damaged record
    /// (all of them while the framing is sound, 0 once damage was found earlier).
    pub fn feed(&mut self, bytes: &[u8]) -> usize {
        let mut pos = 0;
        while pos < bytes.len() {
            let step = match &mut self.state {
                State::Damaged => return 0,
                State::Trusted => bytes.len() - pos,
                State::Magic => (MAGIC_LEN - self.offset).min((bytes.len() - pos) as u64) as usize,
                State::Header => {
                    let need = OPCODE_LEN - self.header.len();
                    let take = need.min(bytes.len() - pos);
                    self.header.extend_from_slice(&bytes[pos..pos + take]);
                    take
                }
                State::Body {
                    remaining,
                    chunk,
                    fields,
                    ..
                } => {
                    let mut take = (*remaining).min((bytes.len() - pos) as u64) as usize;
                    if let Some(head) = chunk {
                        // Only as much of the header as is needed, so it is checked at once.
                        let want = chunk_header_want(head);
                        take = take.min(want - head.len());
                        head.extend_from_slice(&bytes[pos..pos + take]);
                    }
                    if let Some(body) = fields {
                        body.extend_from_slice(&bytes[pos..pos + take]);
                    }
                    *remaining -= take as u64;
                    take
                }
            };
            pos += step;
            self.offset += step as u64;
            self.advance();
            if matches!(self.state, State::Damaged) {
                let start = self.damage.as_ref().map_or(self.offset, |d| d.offset);
                // Bytes of this call before the damaged record's start.
                let consumed_before = self.offset - pos as u64;
                return start.saturating_sub(consumed_before) as usize;
            }
        }
        bytes.len()
    }

    /// Moves to the next state once the current one has all its bytes.
    fn advance(&mut self) {
        match &mut self.state {
            State::Magic if self.offset >= MAGIC_LEN => self.state = State::Header,
            State::Header if self.header.len() == OPCODE_LEN => {
                let opcode = self.header[0];
                let mut len_bytes = [0u8; 8];
                len_bytes.copy_from_slice(&self.header[1..]);
                let len = u64::from_le_bytes(len_bytes);
                let start = self.offset - OPCODE_LEN as u64;
                self.header.clear();
                let available = self.file_size.map(|s| s.saturating_sub(self.offset));
                match available {
                    Some(available) if len > available => {
                        return self.damaged(
                            start,
                            format!(
                                "opcode 0x{opcode:02x} claims {len} bytes, the file has {available} after it"
                            ),
                        )
                    }
                    None if len > MAX_RECORD_BYTES => {
                        return self.damaged(
                            start,
                            format!(
                                "opcode 0x{opcode:02x} claims {len} bytes (more than {MAX_RECORD_BYTES})"
                            ),
                        )
                    }
                    _ => {}
                }
                if opcode == DATA_END || opcode == FOOTER {
                    self.state = State::Trusted;
                    return;
                }
                self.state = State::Body {
                    start,
                    opcode,
                    len,
                    remaining: len,
                    chunk: (opcode == CHUNK).then(|| Vec::with_capacity(CHUNK_FIXED + 16)),
                    // Grows with the bytes that arrive (the length is checked, not trusted).
                    fields: (opcode != CHUNK).then(Vec::new),
                };
                self.check_body();
            }
            State::Body { .. } => self.check_body(),
            _ => {}
        }
    }

    fn check_body(&mut self) {
        let State::Body {
            start,
            opcode,
            len,
            remaining,
            chunk,
            fields,
        } = &mut self.state
        else {
            return;
        };
        let (start, opcode, len) = (*start, *opcode, *len);
        if *remaining == 0 {
            if let Some(body) = fields.take() {
                if let Err(reason) = check_record_fields(opcode, &body) {
                    return self.damaged(start, format!("opcode 0x{opcode:02x}: {reason}"));
                }
            }
        }
        if let Some(head) = chunk {
            if head.len() == chunk_header_want(head) {
                let verdict = check_chunk_header(head, len);
                *chunk = None;
                if let Err(reason) = verdict {
                    return self.damaged(start, reason);
                }
            } else if *remaining == 0 {
                let reason = format!("chunk of {len} bytes is shorter than its header");
                return self.damaged(start, reason);
            }
        }
        if let State::Body { remaining: 0, .. } = self.state {
            self.state = State::Header;
        }
    }

    fn damaged(&mut self, offset: u64, reason: String) {
        self.state = State::Damaged;
        self.damage = Some(Damage { offset, reason });
    }
}

/// Bytes of a chunk's header needed to check it, given what has arrived.
fn chunk_header_want(head: &[u8]) -> usize {
    if head.len() < CHUNK_FIXED {
        return CHUNK_FIXED;
    }
    let name_len = u32::from_le_bytes([head[28], head[29], head[30], head[31]]) as usize;
    CHUNK_FIXED + name_len.min(MAX_COMPRESSION_NAME + 1) + 8
}

/// Checks a chunk header (start, end, uncompressed size, crc, name, compressed size) against
/// the chunk record's length `len`.
fn check_chunk_header(head: &[u8], len: u64) -> Result<(), String> {
    let u64_at = |i: usize| {
        let mut b = [0u8; 8];
        b.copy_from_slice(&head[i..i + 8]);
        u64::from_le_bytes(b)
    };
    let uncompressed = u64_at(16);
    let name_len = u32::from_le_bytes([head[28], head[29], head[30], head[31]]) as usize;
    if name_len > MAX_COMPRESSION_NAME {
        return Err(format!("chunk compression name of {name_len} bytes"));
    }
    let name = &head[CHUNK_FIXED..CHUNK_FIXED + name_len];
    if !name.iter().all(|c| c.is_ascii_graphic()) {
        let name = String::from_utf8_lossy(name);
        return Err(format!("chunk compression name {name:?}"));
    }
    let crc = u32::from_le_bytes([head[24], head[25], head[26], head[27]]);
    if crc == 0 {
        // Without a CRC nothing vouches for the records inside (the writer always sets it).
        return Err("chunk without a CRC of its records".into());
    }
    let compressed = u64_at(CHUNK_FIXED + name_len);
    let header_len = (CHUNK_FIXED + name_len + 8) as u64;
    if compressed > len - header_len.min(len) {
        return Err(format!(
            "chunk claims {compressed} compressed bytes in a record of {len}"
        ));
    }
    let bound = if name.is_empty() {
        compressed
    } else {
        chunk_bound(compressed)
    };
    if uncompressed > bound {
        return Err(format!(
            "chunk claims {uncompressed} decompressed bytes from {compressed} (at most {bound} accepted)"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(opcode: u8, body: &[u8]) -> Vec<u8> {
        let mut v = vec![opcode];
        v.extend_from_slice(&(body.len() as u64).to_le_bytes());
        v.extend_from_slice(body);
        v
    }

    fn header() -> Vec<u8> {
        record(1, &[0, 0, 0, 0, 3, 0, 0, 0, b'a', b'b', b'c'])
    }

    fn chunk(uncompressed: u64, name: &[u8], data: &[u8]) -> Vec<u8> {
        let mut body = Vec::new();
        body.extend_from_slice(&[0u8; 16]);
        body.extend_from_slice(&uncompressed.to_le_bytes());
        body.extend_from_slice(&1u32.to_le_bytes());
        body.extend_from_slice(&(name.len() as u32).to_le_bytes());
        body.extend_from_slice(name);
        body.extend_from_slice(&(data.len() as u64).to_le_bytes());
        body.extend_from_slice(data);
        record(CHUNK, &body)
    }

    fn file(records: &[Vec<u8>]) -> Vec<u8> {
        let mut v = b"\x89MCAP0\r\n".to_vec();
        for r in records {
            v.extend_from_slice(r);
        }
        v
    }

    fn feed_all(bytes: &[u8], size: Option<u64>, step: usize) -> (usize, Option<Damage>) {
        let mut g = FramingGuard::new(size);
        let mut ok = 0;
        for part in bytes.chunks(step) {
            let n = g.feed(part);
            ok += n;
            if n < part.len() {
                break;
            }
        }
        (ok, g.damage().cloned())
    }

    #[test]
    fn sound_framing_passes_whole_in_any_pieces() {
        let f = file(&[header(), chunk(5, b"zstd", b"abc"), chunk(3, b"", b"xyz")]);
        for step in [1, 2, 7, 1000] {
            assert_eq!(feed_all(&f, Some(f.len() as u64), step), (f.len(), None));
            assert_eq!(feed_all(&f, None, step), (f.len(), None));
        }
    }

    #[test]
    fn a_length_past_the_end_cuts_at_its_record() {
        let good = file(&[header()]);
        let mut f = good.clone();
        f.extend_from_slice(&record(5, b"message"));
        let at = good.len();
        f[at + 1..at + 9].copy_from_slice(&u64::MAX.to_le_bytes());
        for step in [1, 3, 1000] {
            let (ok, damage) = feed_all(&f, Some(f.len() as u64), step);
            // Fed piece by piece, the record's first bytes went through before its length.
            assert!(
                ok >= at && ok < at + 9 && (ok == at) == (step == 1000),
                "step {step}: {ok}"
            );
            let d = damage.expect("damage");
            assert_eq!(d.offset, at as u64);
            assert!(d.reason.contains("claims"), "{d}");
            let (ok, damage) = feed_all(&f, None, step);
            assert!(ok == at || step != 1000, "step {step}: {ok}");
            assert_eq!(damage.map(|d| d.offset), Some(at as u64));
        }
    }

    #[test]
    fn inconsistent_chunk_headers_are_damage() {
        let head = file(&[header()]);
        let at = head.len() as u64;
        let cases = [
            chunk(u64::MAX / 3, b"zstd", b"abc"),
            chunk(4, b"", b"abc"),
            {
                let mut c = chunk(3, b"zstd", b"abc");
                let n = c.len();
                c[n - 11..n - 3].copy_from_slice(&1000u64.to_le_bytes());
                c
            },
            {
                let mut c = chunk(3, b"zstd", b"abc");
                c[9 + 28..9 + 32].copy_from_slice(&1000u32.to_le_bytes());
                c
            },
            {
                let mut c = chunk(3, b"zstd", b"abc");
                c[9 + 24..9 + 28].copy_from_slice(&0u32.to_le_bytes());
                c
            },
            // A record whose string length runs past its end.
            record(1, &[0, 0, 0, 0, 0x28, 0xb5, 0x2f, 0xfd, b'a']),
        ];
        for (i, c) in cases.iter().enumerate() {
            let f = file(&[header(), c.clone()]);
            for step in [1, 1000] {
                let (ok, damage) = feed_all(&f, Some(f.len() as u64), step);
                // Fed byte by byte, all but the header's last byte went through.
                let whole = ok as u64 == at;
                assert!(whole == (step == 1000), "case {i} step {step}: {ok}");
                assert_eq!(damage.map(|d| d.offset), Some(at), "case {i}");
            }
        }
    }

    #[test]
    fn limits_scale_with_the_file() {
        assert_eq!(record_length_limit(None), MAX_RECORD_BYTES as usize);
        assert_eq!(
            record_length_limit(Some(1000)),
            (1000 * MAX_CHUNK_RATIO + CHUNK_SLACK_BYTES) as usize
        );
        assert_eq!(
            record_length_limit(Some(u64::MAX)),
            MAX_RECORD_BYTES as usize
        );
    }
}
