//! Any bytes given to the Parquet column reader give columns or errors, never a panic; every
//! list read has one entry per row.
#![no_main]

#[path = "bounded.rs"]
mod bounded;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    bounded::bounded(data.len(), || {
        if let Ok(f) = primos::io::parquet_table::ParquetFile::open("fuzz.parquet", data.to_vec())
        {
            for name in f.names() {
                if let Ok(Some(l)) = f.float_lists(&name) {
                    assert_eq!(l.rows(), f.rows());
                }
                let _ = f.ints(&name);
                let _ = f.string_lists(&name);
            }
        }
    });
});
