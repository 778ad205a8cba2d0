//! The messages of an MCAP file (SPEC §11): its records framed here and parsed by the `mcap`
//! crate, its chunks (uncompressed, lz4 or zstd) decompressed in pure Rust (`lz4_flex`,
//! `ruzstd`), so the same reader runs natively and in a browser. Only the messages of channels
//! a caller wants are kept.

use std::collections::BTreeMap;
use std::io::Read;

use mcap::records::{Record, op};

/// A channel: its topic, the schema's name (the message type) and the message encoding.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    pub topic: String,
    pub schema: String,
    pub encoding: String,
}

/// What a file holds: every channel, and the messages (log time, bytes) of the wanted ones.
#[derive(Debug, Default)]
pub struct Contents {
    pub channels: BTreeMap<u16, Channel>,
    pub messages: BTreeMap<u16, Vec<(u64, Vec<u8>)>>,
    /// What the file's chunks may still unpack to, all together ([`unpacked_bound`] of the
    /// file's length): many small bombs are one big one.
    budget: u64,
}

/// Reads the channels of `bytes` and the messages of those `wanted` accepts; the error says in
/// words what is wrong (a truncated file, a damaged record, an unknown compression).
pub fn read_mcap(bytes: &[u8], wanted: impl Fn(&Channel) -> bool) -> Result<Contents, String> {
    let body = bytes
        .strip_prefix(mcap::MAGIC)
        .ok_or_else(|| "it does not start with the MCAP magic bytes".to_string())?;
    let mut contents = Contents {
        budget: unpacked_bound(bytes.len()),
        ..Contents::default()
    };
    let mut schemas: BTreeMap<u16, String> = BTreeMap::new();
    let mut footer = false;
    let rest = records(body, &mut |opcode, record| {
        if opcode == op::FOOTER {
            footer = true;
            return Ok(true);
        }
        visit(opcode, record, &mut schemas, &mut contents, &wanted)?;
        Ok(false)
    })?;
    if !footer {
        return Err("the file ends early, before its footer (cut off while copying?)".into());
    }
    if rest != mcap::MAGIC {
        return Err("the file does not end with the MCAP magic bytes (cut off?)".into());
    }
    Ok(contents)
}

/// Calls `each` on every record of `bytes` (opcode, body) until it returns `true`; gives back
/// what follows the last record read.
fn records<'a>(
    mut bytes: &'a [u8],
    each: &mut dyn FnMut(u8, &'a [u8]) -> Result<bool, String>,
) -> Result<&'a [u8], String> {
    while !bytes.is_empty() {
        let Some((head, rest)) = bytes.split_at_checked(9) else {
            return Err("the file ends in the middle of a record (cut off?)".into());
        };
        let len = u64::from_le_bytes(head[1..9].try_into().unwrap_or([0; 8]));
        let Some((record, rest)) = usize::try_from(len)
            .ok()
            .and_then(|len| rest.split_at_checked(len))
        else {
            return Err(format!(
                "a record says it is {len} bytes long, more than the {} left (cut off?)",
                rest.len()
            ));
        };
        bytes = rest;
        if each(head[0], record)? {
            break;
        }
    }
    Ok(bytes)
}

fn visit(
    opcode: u8,
    record: &[u8],
    schemas: &mut BTreeMap<u16, String>,
    contents: &mut Contents,
    wanted: &dyn Fn(&Channel) -> bool,
) -> Result<(), String> {
    if !matches!(opcode, op::SCHEMA | op::CHANNEL | op::MESSAGE | op::CHUNK) {
        return Ok(()); // indexes, statistics, attachments: not needed
    }
    lengths_fit(opcode, record)?;
    let parsed =
        mcap::parse_record(opcode, record).map_err(|e| format!("a damaged record: {e}"))?;
    match parsed {
        Record::Schema { header, .. } => {
            schemas.insert(header.id, header.name);
        }
        Record::Channel(c) => {
            let channel = Channel {
                topic: c.topic,
                schema: schemas.get(&c.schema_id).cloned().unwrap_or_default(),
                encoding: c.message_encoding,
            };
            if wanted(&channel) {
                contents.messages.entry(c.id).or_default();
            }
            contents.channels.insert(c.id, channel);
        }
        Record::Message { header, data } => {
            if let Some(list) = contents.messages.get_mut(&header.channel_id) {
                list.push((header.log_time, data.into_owned()));
            }
        }
        Record::Chunk { header, data } => {
            if header.uncompressed_size > contents.budget {
                return Err(format!(
                    "its chunks say they unpack to more than {MAX_RATIO} times the file's size \
                     and 1 MiB: more than primos unpacks (a damaged file, or a decompression bomb?)"
                ));
            }
            contents.budget -= header.uncompressed_size;
            let inner = decompress(&header.compression, &data, header.uncompressed_size)?;
            // 0 means none was written (the MCAP spec); another must be the records' own
            if header.uncompressed_crc != 0 && crc32fast::hash(&inner) != header.uncompressed_crc {
                return Err(
                    "a chunk's records do not match its checksum (uncompressed_crc): the file is damaged"
                        .into(),
                );
            }
            records(&inner, &mut |opcode, record| {
                // a chunk holds schemas, channels and messages (the MCAP layout): a chunk in a
                // chunk, nested 20 000 deep, would take memory and stack at every level
                if opcode == op::CHUNK {
                    return Err(
                        "a chunk inside a chunk, which MCAP does not allow (a damaged file?)"
                            .into(),
                    );
                }
                visit(opcode, record, schemas, contents, wanted).map(|()| false)
            })?;
        }
        _ => {}
    }
    Ok(())
}

/// Holds every length inside a record primos parses to the record's own bytes. MCAP's strings,
/// a schema's data and a channel's metadata are a length and then the bytes; the mcap crate
/// sets memory aside for a length before it reads the bytes, so a 2 KB record that says 4 GiB
/// would take 4 GiB (found by the fuzz target `mcap`).
fn lengths_fit(opcode: u8, record: &[u8]) -> Result<(), String> {
    // (bytes before the first length, the lengths: 4 or 8 bytes each, a map's last)
    let (fixed, lengths): (usize, &[usize]) = match opcode {
        op::SCHEMA => (2, &[4, 4, 4]),
        op::CHANNEL => (4, &[4, 4, 4]),
        op::CHUNK => (28, &[4, 8]),
        _ => return Ok(()),
    };
    let mut at = fixed;
    for (i, &width) in lengths.iter().enumerate() {
        let len = field_length(record, at, width, record.len())?;
        // a channel's metadata: pairs of strings, read (as the crate does) while a pair starts
        // inside the map's bytes; each string must fit in the record
        if opcode == op::CHANNEL && i == 2 {
            let end = at + width + len;
            let mut inner = at + width;
            while inner < end {
                for _ in 0..2 {
                    inner += 4 + field_length(record, inner, 4, record.len())?;
                }
            }
        }
        at += width + len;
    }
    Ok(())
}

/// The length of `width` bytes at `at`, checked to fit before `end`.
fn field_length(record: &[u8], at: usize, width: usize, end: usize) -> Result<usize, String> {
    let cut = || "a record ends inside itself (a damaged file?)".to_string();
    let bytes = record.get(at..at + width).ok_or_else(cut)?;
    let len = bytes
        .iter()
        .rev()
        .fold(0u64, |v, &b| (v << 8) | u64::from(b));
    let left = end.saturating_sub(at + width);
    match usize::try_from(len) {
        Ok(len) if len <= left => Ok(len),
        _ => Err(format!(
            "a record holds a field of {len} bytes, more than the {left} left of it (a damaged \
             file?)"
        )),
    }
}

/// A chunk's records: `data` decompressed by `compression` ("" for none, "lz4", "zstd"), which
/// must give `size` bytes.
fn decompress(compression: &str, data: &[u8], size: u64) -> Result<Vec<u8>, String> {
    let most = unpacked_bound(data.len());
    if !compression.is_empty() && size > most {
        return Err(format!(
            "a chunk says it unpacks to {size} bytes from {}: more than the {most} primos unpacks \
             from so little (a damaged file, or a decompression bomb?)",
            data.len()
        ));
    }
    let out = match compression {
        "" => data.to_vec(),
        "lz4" => read_all(lz4_flex::frame::FrameDecoder::new(data), size, "lz4")?,
        "zstd" => zstd(data, size)?,
        other => {
            return Err(format!(
                "a chunk is compressed with '{other}'; primos reads lz4, zstd or none"
            ));
        }
    };
    if out.len() as u64 != size {
        return Err(format!(
            "a chunk decompresses to {} bytes but says {size}",
            out.len()
        ));
    }
    Ok(out)
}

/// The most one file's compressed data unpack to: 2 GiB, as much as the largest input file
/// (`files::MAX_FILE_BYTES`).
pub const MAX_UNPACKED: u64 = 2 << 30;

/// How many times its size compressed data may unpack to: far past what joint states compress
/// by, short of a bomb's (a 193 KB chunk holding 7 GiB).
pub(crate) const MAX_RATIO: u64 = 1024;

/// The most bytes `compressed` bytes unpack to here: [`MAX_RATIO`] times as many and 1 MiB, at
/// most the largest file primos reads.
pub(crate) fn unpacked_bound(compressed: usize) -> u64 {
    (compressed as u64)
        .saturating_mul(MAX_RATIO)
        .saturating_add(1 << 20)
        .min(MAX_UNPACKED)
}

/// Every byte `reader` gives, at most `size` + 1 (a chunk that says less than it holds is
/// caught by the caller, and memory grows only with what really decompresses).
fn read_all(reader: impl Read, size: u64, what: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    reader
        .take(size.saturating_add(1))
        .read_to_end(&mut out)
        .map_err(|e| format!("a {what} chunk does not decompress: {e}"))?;
    Ok(out)
}

/// zstd frames one after another (a chunk may hold several), at most `size` + 1 bytes of them.
/// Natively the C library does it (the `zstd` crate, which the Parquet reader links already),
/// about three times as fast; in a browser `ruzstd`. The bytes are the same.
///
/// Each thread keeps one decompression context for every chunk it reads ([`ZSTD_CONTEXT`]).
#[cfg(not(target_arch = "wasm32"))]
pub(crate) fn zstd(data: &[u8], size: u64) -> Result<Vec<u8>, String> {
    if data.is_empty() {
        return Ok(Vec::new());
    }
    ZSTD_CONTEXT.with_borrow_mut(|slot| {
        let context = match slot {
            Some(context) => context,
            None => slot.insert(::zstd::zstd_safe::DCtx::try_create().ok_or_else(|| {
                "a zstd chunk does not decompress: no memory for its decoder".to_string()
            })?),
        };
        // a context's session is reset first: nothing of a chunk before that failed midway
        let decoder = ::zstd::stream::read::Decoder::with_context(data, context);
        read_all(decoder, size, "zstd")
    })
}

#[cfg(not(target_arch = "wasm32"))]
thread_local! {
    /// The calling thread's zstd decompression context, made at its first chunk. A new one for
    /// every chunk cost a third of reading 200 bags: the C library's `ZSTD_createDCtx` asks the
    /// CPU for its features (`cpuid`, which a virtual machine traps) every time.
    static ZSTD_CONTEXT: std::cell::RefCell<Option<::zstd::zstd_safe::DCtx<'static>>> =
        const { std::cell::RefCell::new(None) };
}

#[cfg(target_arch = "wasm32")]
pub(crate) use zstd_in_rust as zstd;

/// [`zstd`] by `ruzstd`, frame by frame: what a browser runs (natively only its test's).
#[cfg(any(target_arch = "wasm32", test))]
pub(crate) fn zstd_in_rust(mut data: &[u8], size: u64) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    while !data.is_empty() && (out.len() as u64) <= size {
        let decoder = ruzstd::decoding::StreamingDecoder::new(&mut data)
            .map_err(|e| format!("a zstd chunk does not decompress: {e}"))?;
        let left = size.saturating_add(1) - out.len() as u64;
        out.extend(read_all(decoder, left.saturating_sub(1), "zstd")?);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A record: opcode, length, body.
    fn record(opcode: u8, body: &[u8]) -> Vec<u8> {
        let mut out = vec![opcode];
        out.extend((body.len() as u64).to_le_bytes());
        out.extend(body);
        out
    }

    /// A chunk record of `inner` records, claiming `size` bytes unpacked, compressed as named.
    fn chunk(compression: &str, size: u64, inner: &[u8]) -> Vec<u8> {
        let mut body = Vec::new();
        body.extend(0u64.to_le_bytes()); // message start time
        body.extend(0u64.to_le_bytes()); // message end time
        body.extend(size.to_le_bytes());
        body.extend(0u32.to_le_bytes()); // uncompressed crc: none
        body.extend((compression.len() as u32).to_le_bytes());
        body.extend(compression.as_bytes());
        body.extend((inner.len() as u64).to_le_bytes());
        body.extend(inner);
        record(op::CHUNK, &body)
    }

    /// A file: the magic, `records`, a footer, the magic.
    fn file(records: &[u8]) -> Vec<u8> {
        let mut out = mcap::MAGIC.to_vec();
        out.extend(records);
        out.extend(record(op::FOOTER, &[0; 20]));
        out.extend(mcap::MAGIC);
        out
    }

    #[test]
    fn a_chunk_whose_records_do_not_match_its_checksum_is_refused() {
        let records = record(0x20, &[1, 2, 3]);
        let mut good = chunk("", records.len() as u64, &records);
        assert!(
            read_mcap(&file(&good), |_| true).is_ok(),
            "no checksum written: read"
        );
        // the crc field: after the opcode, length and three u64s
        let crc_at = 1 + 8 + 24;
        good[crc_at..crc_at + 4].copy_from_slice(&crc32fast::hash(&records).to_le_bytes());
        assert!(
            read_mcap(&file(&good), |_| true).is_ok(),
            "the right checksum: read"
        );
        let n = good.len();
        good[n - 1] ^= 0xff; // a flipped byte in the records
        let e = read_mcap(&file(&good), |_| true).unwrap_err();
        assert!(e.contains("do not match its checksum"), "{e}");
    }

    #[test]
    fn a_length_past_its_record_is_refused_before_the_crate_sets_memory_aside() {
        // a chunk whose compression name says 4 GiB (the fuzz target's finding: 4 GiB set
        // aside for a 1.8 KB file)
        let mut bad = chunk("", 0, &[]);
        let at = 1 + 8 + 28;
        bad[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = read_mcap(&file(&bad), |_| true).unwrap_err();
        assert_eq!(
            e,
            "a record holds a field of 4294967295 bytes, more than the 8 left of it (a damaged \
             file?)"
        );
        // a channel's metadata whose one string says 1 GiB, inside a map of 8 bytes
        let mut body = vec![1, 0, 0, 0];
        for s in ["/joint_states", "cdr"] {
            body.extend((s.len() as u32).to_le_bytes());
            body.extend(s.as_bytes());
        }
        body.extend(8u32.to_le_bytes());
        body.extend((1u32 << 30).to_le_bytes());
        body.extend(b"abcd");
        let e = read_mcap(&file(&record(op::CHANNEL, &body)), |_| true).unwrap_err();
        assert!(
            e.contains("a field of 1073741824 bytes, more than the 4 left"),
            "{e}"
        );
        // the fuzz target's finding: a map of 3 bytes whose key is empty and whose value (read
        // past the map's end, as the crate does) says 152 MB
        let mut body = vec![0u8; 4];
        body.extend([0u8; 8]); // topic and encoding: empty
        body.extend(3u32.to_le_bytes());
        body.extend(0u32.to_le_bytes());
        body.extend(0x091a_0000u32.to_le_bytes());
        body.extend([0u8; 8]);
        let e = lengths_fit(op::CHANNEL, &body).unwrap_err();
        assert!(
            e.contains("a field of 152698880 bytes, more than the 8 left"),
            "{e}"
        );
        // and sound ones are read
        let mut body = vec![1, 0, 0, 0];
        for s in ["/joint_states", "cdr"] {
            body.extend((s.len() as u32).to_le_bytes());
            body.extend(s.as_bytes());
        }
        body.extend(10u32.to_le_bytes());
        for s in ["k", "v"] {
            body.extend(1u32.to_le_bytes());
            body.extend(s.as_bytes());
        }
        assert!(lengths_fit(op::CHANNEL, &body).is_ok());
        assert!(lengths_fit(op::CHUNK, &chunk("lz4", 0, &[1, 2])[9..]).is_ok());
    }

    #[test]
    fn a_chunk_in_a_chunk_is_refused_at_the_first_level() {
        let mut nested = chunk("", 0, &[]);
        for _ in 0..3 {
            nested = chunk("", nested.len() as u64, &nested);
        }
        let e = read_mcap(&file(&nested), |_| true).unwrap_err();
        assert!(e.contains("a chunk inside a chunk"), "{e}");
        // an empty chunk alone is fine
        assert!(read_mcap(&file(&chunk("", 0, &[])), |_| true).is_ok());
    }

    #[test]
    fn a_chunk_claiming_more_than_its_bytes_unpack_to_is_refused_before_unpacking() {
        let bomb = chunk("zstd", 7 << 30, &[0x28, 0xb5, 0x2f, 0xfd, 0, 0, 0]);
        let e = read_mcap(&file(&bomb), |_| true).unwrap_err();
        assert!(e.contains("more than"), "{e}");
        // many small claims add up: each within its own bound, together past the file's
        // empty records of opcode 0, which a reader skips: 9 bytes each, about 1 MiB
        let zeros = vec![0u8; 9 * 116_508];
        let packed = ::zstd::stream::encode_all(&zeros[..], 19).unwrap();
        assert!(packed.len() < 200, "{}", packed.len());
        let one = chunk("zstd", zeros.len() as u64, &packed);
        assert!(
            read_mcap(&file(&one), |_| true).is_ok(),
            "one such chunk is read"
        );
        let many: Vec<u8> = (0..8).flat_map(|_| one.clone()).collect();
        let e = read_mcap(&file(&many), |_| true).unwrap_err();
        assert!(e.contains("times the file's size"), "{e}");
        assert_eq!(unpacked_bound(0), 1 << 20);
        assert_eq!(unpacked_bound(usize::MAX), MAX_UNPACKED);
    }

    #[test]
    fn the_native_and_the_browser_zstd_give_the_same_bytes() {
        // two frames one after another, as a chunk may hold them
        let first: Vec<u8> = (0..40_000u32)
            .flat_map(|i| (i % 251).to_le_bytes())
            .collect();
        let second = b"a second frame, short".repeat(9);
        let mut data = ::zstd::bulk::compress(&first, 3).unwrap();
        data.extend(::zstd::bulk::compress(&second, 19).unwrap());
        let whole: Vec<u8> = first.iter().chain(&second).copied().collect();
        let n = whole.len() as u64;
        for size in [n, n + 10, n - 1, 100, 0] {
            let native = zstd(&data, size).unwrap();
            let rust = zstd_in_rust(&data, size).unwrap();
            assert_eq!(native, rust, "size {size}");
            // at most size + 1 bytes: a chunk that says less than it holds is seen by its caller
            let kept = whole.len().min(size as usize + 1);
            assert_eq!(native, whole[..kept], "size {size}");
        }
        assert_eq!(zstd(&[], 10).unwrap(), zstd_in_rust(&[], 10).unwrap());
        // not zstd: both refuse it in words
        for bad in [&b"not a zstd frame at all"[..], &data[..data.len() / 2]] {
            let e = zstd(bad, n).unwrap_err();
            assert!(e.starts_with("a zstd chunk does not decompress"), "{e}");
            assert!(zstd_in_rust(bad, n).is_err());
            // the thread's context, left midway by the failure (and by the short reads above),
            // gives the next chunk whole
            assert_eq!(zstd(&data, n).unwrap(), whole);
            assert_eq!(zstd(&data, 100).unwrap(), whole[..101]);
        }
    }
}
