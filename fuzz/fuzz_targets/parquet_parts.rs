//! A Parquet file's footer (Thrift FileMetaData) and its page headers, each fuzzed on its own
//! around a sound file: the first byte picks which part the rest replaces. Reading every
//! column gives values or an error, never a panic, and memory bounded by the input's size.
#![no_main]

#[path = "bounded.rs"]
mod bounded;

use std::sync::{Arc, OnceLock};

use libfuzzer_sys::fuzz_target;
use parquet::data_type::DoubleType;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;
use primos::io::parquet_table::ParquetFile;

/// A sound file: two row groups of a list column and an int64 column, dictionary pages
/// included. Its data section (pages) and its footer.
fn sound() -> &'static (Vec<u8>, Vec<u8>) {
    static SOUND: OnceLock<(Vec<u8>, Vec<u8>)> = OnceLock::new();
    SOUND.get_or_init(|| {
        let schema = "message s { optional group q (LIST) { repeated group list { optional double \
                      element; } } required int64 episode_index; }";
        let schema = Arc::new(parse_message_type(schema).unwrap());
        let props = Arc::new(WriterProperties::builder().build());
        let mut out = Vec::new();
        let mut w = SerializedFileWriter::new(&mut out, schema, props).unwrap();
        for g in 0..2 {
            let mut rg = w.next_row_group().unwrap();
            let mut c = rg.next_column().unwrap().unwrap();
            let values: Vec<f64> = (0..20).map(|i| f64::from(i % 3 + g)).collect();
            let def = vec![3i16; 20];
            let rep: Vec<i16> = (0..20).map(|i| i16::from(i % 2 == 1)).collect();
            c.typed::<DoubleType>()
                .write_batch(&values, Some(&def), Some(&rep))
                .unwrap();
            c.close().unwrap();
            let mut c = rg.next_column().unwrap().unwrap();
            c.typed::<parquet::data_type::Int64Type>()
                .write_batch(&[i64::from(g); 10], None, None)
                .unwrap();
            c.close().unwrap();
            rg.close().unwrap();
        }
        w.close().unwrap();
        let n = out.len();
        let size = u32::from_le_bytes(out[n - 8..n - 4].try_into().unwrap()) as usize;
        let footer = out[n - 8 - size..n - 8].to_vec();
        out.truncate(n - 8 - size);
        (out, footer)
    })
}

fuzz_target!(|data: &[u8]| {
    let Some((&part, rest)) = data.split_first() else { return };
    let (pages, footer) = sound();
    let mut file = Vec::new();
    if part % 2 == 0 {
        // the footer replaced: the pages as written
        file.extend_from_slice(pages);
        file.extend_from_slice(rest);
        file.extend_from_slice(&(rest.len() as u32).to_le_bytes());
    } else {
        // the pages replaced (as long as they were, cut or padded): the footer as written
        file.extend_from_slice(b"PAR1");
        let mut body = rest.to_vec();
        body.resize(pages.len() - 4, 0);
        file.extend_from_slice(&body);
        file.extend_from_slice(footer);
        file.extend_from_slice(&(footer.len() as u32).to_le_bytes());
    }
    file.extend_from_slice(b"PAR1");
    bounded::bounded(data.len(), || {
        if let Ok(f) = ParquetFile::open("fuzz.parquet", file) {
            for name in f.names() {
                if let Ok(Some(l)) = f.float_lists(&name) {
                    assert_eq!(l.rows(), f.rows());
                }
            }
        }
    });
});
