//! Columns of a Parquet file by name, read with the `parquet` crate's column readers (no arrow):
//! flat numbers and strings, and lists of numbers or strings (a LeRobot feature
//! `observation.state` is a list of float32 per row). float32 is widened exactly.

use bytes::Bytes;
use parquet::basic::{Repetition, Type as Physical};
use parquet::column::reader::{ColumnReader, ColumnReaderImpl};
use parquet::data_type::{ByteArray, DataType};
use parquet::errors::ParquetError;
use parquet::file::reader::{ChunkReader, FileReader, Length, SerializedFileReader};
use parquet::schema::types::ColumnDescPtr;

use super::error::{IoError, Location, Problem, Result};
use super::mcap_file::{MAX_RATIO, unpacked_bound};
use super::thrift::{self, Value};

/// An open Parquet file: its bytes in memory, or a file on disk read a column chunk at a time
/// (only the columns asked for are ever read).
pub struct ParquetFile {
    file: String,
    reader: Box<dyn FileReader>,
    /// The same bytes, for what primos reads itself (the footer, page headers).
    source: Source,
}

/// Where a file's bytes are.
enum Source {
    Bytes(Bytes),
    File(std::fs::File),
}

impl Source {
    fn len(&self) -> u64 {
        match self {
            Source::Bytes(b) => b.len() as u64,
            Source::File(f) => f.len(),
        }
    }

    fn get(&self, start: u64, len: usize) -> parquet::errors::Result<Bytes> {
        match self {
            Source::Bytes(b) => b.get_bytes(start, len),
            Source::File(f) => f.get_bytes(start, len),
        }
    }
}

/// Lists of values, one per row: row `r` is `values[offsets[r]..offsets[r + 1]]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Lists<T> {
    pub offsets: Vec<usize>,
    pub values: Vec<T>,
}

impl<T> Lists<T> {
    /// The number of rows.
    pub fn rows(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }
    /// Row `r`'s values.
    pub fn row(&self, r: usize) -> &[T] {
        &self.values[self.offsets[r]..self.offsets[r + 1]]
    }
}

/// The typed reader of a column, from the untyped one (`None`: another type).
type Typed<T> = fn(ColumnReader) -> Option<ColumnReaderImpl<T>>;

/// The most rows asked of a column reader at once: it sets memory aside for as many as asked.
const BATCH_ROWS: usize = 1 << 16;

impl ParquetFile {
    /// Opens `bytes` as Parquet; an error names `file`.
    pub fn open(file: &str, bytes: Vec<u8>) -> Result<Self> {
        let bytes = Bytes::from(bytes);
        let reader = SerializedFileReader::new(bytes.clone())
            .map_err(|e| problem(file, Problem::Parquet(words(&e))))?;
        Self::checked(file, Box::new(reader), Source::Bytes(bytes))
    }

    /// Opens a Parquet file on disk (already opened for reading), named `file` in errors: its
    /// footer now, each column chunk when it is read.
    pub fn open_file(file: &str, f: std::fs::File) -> Result<Self> {
        let again = f
            .try_clone()
            .map_err(|e| problem(file, Problem::Parquet(e.to_string())))?;
        let reader =
            SerializedFileReader::new(f).map_err(|e| problem(file, Problem::Parquet(words(&e))))?;
        Self::checked(file, Box::new(reader), Source::File(again))
    }

    /// The file once its footer is held to what the file can be: every column chunk inside the
    /// file's data, of the type its schema says (the `parquet` crate takes the schema's word,
    /// and a chunk of floats would be read as integers).
    fn checked(file: &str, reader: Box<dyn FileReader>, source: Source) -> Result<Self> {
        let f = Self {
            file: file.to_string(),
            reader,
            source,
        };
        let (footer, data_end) = f.footer()?;
        let data_end = i64::try_from(data_end).unwrap_or(i64::MAX);
        let groups = footer.field(4).and_then(Value::list).unwrap_or_default();
        for (g, group) in f.reader.metadata().row_groups().iter().enumerate() {
            let chunks = groups
                .get(g)
                .and_then(|v| v.field(1))
                .and_then(Value::list)
                .unwrap_or_default();
            for (c, chunk) in group.columns().iter().enumerate() {
                let at = format!("row group {g}, column '{}'", top_name(chunk));
                let (start, len) = (
                    chunk
                        .dictionary_page_offset()
                        .unwrap_or(chunk.data_page_offset()),
                    chunk.compressed_size(),
                );
                let inside = start >= 4
                    && len >= 0
                    && start.checked_add(len).is_some_and(|end| end <= data_end);
                if !inside || chunk.num_values() < 0 || chunk.uncompressed_size() < 0 {
                    return Err(f.bad(format!(
                        "{at}: its data are said to lie at bytes {} of a file whose data end \
                         at {data_end} (a damaged file?)",
                        shown_range(start, len)
                    )));
                }
                let written = chunks
                    .get(c)
                    .and_then(|v| v.field(3))
                    .and_then(|m| m.field(1))
                    .and_then(Value::int);
                if written != Some(chunk.column_type() as i64) {
                    return Err(f.bad(format!(
                        "{at}: the schema says its values are {}, its column chunk says {} \
                         (a damaged file?)",
                        chunk.column_type(),
                        written.map_or("nothing".into(), type_name)
                    )));
                }
            }
        }
        Ok(f)
    }

    /// The file's footer (FileMetaData), read again as a tree (the crate drops what primos
    /// checks), and where it starts: where the data end.
    fn footer(&self) -> Result<(Value, u64)> {
        let len = self.source.len();
        let tail = self.bytes(len.saturating_sub(8), 8)?;
        let size = u64::from(u32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]));
        // the crate has read this footer: it fits in the file
        let start = len.saturating_sub(8).saturating_sub(size);
        let bytes = self.bytes(start, size as usize)?;
        thrift::read_struct(&bytes)
            .map(|(v, _)| (v, start))
            .map_err(|e| self.bad(format!("its footer cannot be read: {e}")))
    }

    /// `len` bytes of the file from `start`.
    fn bytes(&self, start: u64, len: usize) -> Result<Bytes> {
        self.source
            .get(start, len)
            .map_err(|e| problem(&self.file, Problem::Parquet(words(&e))))
    }

    /// Holds the pages of column chunk `index` of row group `g` to what they claim, before the
    /// crate reads them: a dictionary page's count of values against its own size (the crate
    /// sets memory aside for the count), and each page's unpacked size against its packed one.
    fn check_pages(&self, g: usize, index: usize) -> Result<()> {
        let chunk = self.reader.metadata().row_group(g).column(index);
        let at = format!("row group {g}, column '{}'", top_name(chunk));
        let start = chunk
            .dictionary_page_offset()
            .unwrap_or(chunk.data_page_offset());
        let (start, len) = (start as u64, chunk.compressed_size() as u64);
        let bits = value_bits(chunk.column_type(), chunk.column_descr().type_length());
        let mut pos = 0u64;
        while pos < len {
            let (header, used) = self.page_header(start + pos, len - pos).map_err(|e| {
                self.bad(format!(
                    "{at}: the page header at byte {} cannot be read: {e}",
                    start + pos
                ))
            })?;
            let size = |id| header.field(id).and_then(Value::int).unwrap_or(-1);
            let (unpacked, packed) = (size(2), size(3));
            if packed < 0 || unpacked < 0 {
                return Err(self.bad(format!("{at}: a page has no size (a damaged file?)")));
            }
            let most = unpacked_bound(packed as usize);
            if unpacked as u64 > most {
                return Err(self.bad(format!(
                    "{at}: a page of {packed} bytes says it unpacks to {unpacked}, more than \
                     {MAX_RATIO} times its size (a damaged file, or a bomb)"
                )));
            }
            if let Some(count) = header
                .field(7)
                .and_then(|d| d.field(1))
                .and_then(Value::int)
                && (count < 0 || count as u128 * bits > unpacked as u128 * 8)
            {
                return Err(self.bad(format!(
                    "{at}: its dictionary page says it holds {count} values, more than its \
                     {unpacked} bytes can (a damaged file?)"
                )));
            }
            pos = pos
                .saturating_add(used as u64)
                .saturating_add(packed as u64);
        }
        Ok(())
    }

    /// The page header at byte `at`, of the `left` bytes of its column chunk: read in a window
    /// that grows until the header fits (a header is small; the page after it is not read).
    fn page_header(&self, at: u64, left: u64) -> std::result::Result<(Value, usize), String> {
        let mut window = 4096u64;
        loop {
            let n = window.min(left);
            let bytes = self.source.get(at, n as usize).map_err(|e| words(&e))?;
            match thrift::read_struct(&bytes) {
                Ok(header) => return Ok(header),
                Err(_) if n < left => window *= 8,
                Err(e) => return Err(e.to_string()),
            }
        }
    }

    /// The file as shown in messages.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The number of rows.
    pub fn rows(&self) -> usize {
        let rows = self
            .reader
            .metadata()
            .row_groups()
            .iter()
            .fold(0i64, |sum, g| sum.saturating_add(g.num_rows().max(0)));
        usize::try_from(rows).unwrap_or(usize::MAX)
    }

    /// The top-level column names, in the file's order.
    pub fn names(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        for c in self.columns() {
            if let Some(first) = c.path().parts().first()
                && names.last() != Some(first)
            {
                names.push(first.clone());
            }
        }
        names
    }

    fn columns(&self) -> &[ColumnDescPtr] {
        self.reader
            .metadata()
            .file_metadata()
            .schema_descr()
            .columns()
    }

    /// The leaf of the top-level column `name`: (index, descriptor), `None` when there is none;
    /// an error when `name` is a group of several leaves (a struct).
    fn leaf(&self, name: &str) -> Result<Option<(usize, ColumnDescPtr)>> {
        let mut found = self
            .columns()
            .iter()
            .enumerate()
            .filter(|(_, c)| c.path().parts().first().map(String::as_str) == Some(name));
        let first = found.next().map(|(i, c)| (i, c.clone()));
        if found.next().is_some() {
            return Err(self.bad(format!(
                "the column '{name}' is a group of several columns, not numbers"
            )));
        }
        if let Some((_, desc)) = &first
            && desc.max_rep_level() > 1
        {
            return Err(self.bad(format!(
                "the column '{name}' is a list of lists; primos reads values or lists of values"
            )));
        }
        Ok(first)
    }

    fn bad(&self, why: String) -> IoError {
        problem(&self.file, Problem::Table(why))
    }

    /// Calls `each(row, values)` for every row of leaf `index` (a flat column: one value per
    /// row; a list column: the row's list), row group after row group: no more than one row
    /// group's values are held. A null value is an error naming its row.
    fn visit<T: DataType, U>(
        &self,
        name: &str,
        (index, desc): &(usize, ColumnDescPtr),
        typed: Typed<T>,
        convert: impl Fn(&T::T) -> Result<U>,
        mut each: impl FnMut(usize, &[U]) -> Result<()>,
    ) -> Result<()> {
        let (max_def, max_rep) = (desc.max_def_level(), desc.max_rep_level());
        let info = desc.self_type().get_basic_info();
        let optional_element = info.has_repetition() && info.repetition() == Repetition::OPTIONAL;
        let parquet = |e: ParquetError| problem(&self.file, Problem::Parquet(words(&e)));
        let (mut raw, mut def, mut rep) = (Vec::new(), Vec::new(), Vec::new());
        let mut values: Vec<U> = Vec::new();
        let mut row = 0usize;
        for g in 0..self.reader.metadata().num_row_groups() {
            let group = self.reader.get_row_group(g).map_err(parquet)?;
            let rows = usize::try_from(group.metadata().num_rows()).unwrap_or(0);
            self.check_pages(g, *index)?;
            let mut column = typed(group.get_column_reader(*index).map_err(parquet)?)
                .ok_or_else(|| self.bad("a column's type differs from its schema".into()))?;
            raw.clear();
            def.clear();
            rep.clear();
            let mut read = 0;
            while read < rows {
                // in batches: a group that claims 10¹² rows is read until it runs out, its
                // claim never allocated for
                let batch = (rows - read).min(BATCH_ROWS);
                let (records, _, _) = column
                    .read_records(batch, Some(&mut def), Some(&mut rep), &mut raw)
                    .map_err(parquet)?;
                if records == 0 {
                    return Err(self.bad(format!(
                        "row group {g} says it has {rows} rows but holds {read}"
                    )));
                }
                read += records;
            }
            // and no more than it says: the rest would be cut off without a word
            let (mut extra_def, mut extra_rep, mut extra) = (Vec::new(), Vec::new(), Vec::new());
            let (more, _, _) = column
                .read_records(1, Some(&mut extra_def), Some(&mut extra_rep), &mut extra)
                .map_err(parquet)?;
            if more > 0 {
                return Err(self.bad(format!(
                    "row group {g} holds more rows than the {rows} it says (a damaged file?)"
                )));
            }
            values.clear();
            values.reserve(raw.len());
            for v in &raw {
                values.push(convert(v)?);
            }
            // the group's rows from its levels: a row starts at repetition level 0, a value is
            // there at the full definition level
            let levels = if max_def == 0 && max_rep == 0 {
                raw.len()
            } else {
                def.len().max(rep.len())
            };
            let (mut start, mut next) = (0usize, 0usize);
            for i in 0..levels {
                let d = if max_def == 0 { 0 } else { def[i] };
                let r = if max_rep == 0 { 0 } else { rep[i] };
                if r == 0 && i > 0 {
                    each(row, &values[start..next])?;
                    (row, start) = (row + 1, next);
                }
                if d < max_def && (max_rep == 0 || (optional_element && d == max_def - 1)) {
                    return Err(self.bad(format!(
                        "the column '{name}' has a null (missing) value in row {row}"
                    )));
                }
                if d == max_def {
                    next += 1;
                }
            }
            if levels > 0 {
                each(row, &values[start..next])?;
                row += 1;
            }
            if next != values.len() {
                return Err(self.bad(format!("the column '{name}' has inconsistent levels")));
            }
        }
        if row != self.rows() {
            return Err(self.bad(format!(
                "the column '{name}' has {row} rows, the file {}",
                self.rows()
            )));
        }
        Ok(())
    }

    /// [`Self::visit`] for numbers of any type (int32, int64, float, double), as f64.
    fn visit_numbers(
        &self,
        name: &str,
        leaf: &(usize, ColumnDescPtr),
        each: impl FnMut(usize, &[f64]) -> Result<()>,
    ) -> Result<()> {
        match leaf.1.physical_type() {
            Physical::FLOAT => self.visit::<parquet::data_type::FloatType, f64>(
                name,
                leaf,
                |c| match c {
                    ColumnReader::FloatColumnReader(r) => Some(r),
                    _ => None,
                },
                |v| Ok(f64::from(*v)),
                each,
            ),
            Physical::DOUBLE => self.visit::<parquet::data_type::DoubleType, f64>(
                name,
                leaf,
                |c| match c {
                    ColumnReader::DoubleColumnReader(r) => Some(r),
                    _ => None,
                },
                |v| Ok(*v),
                each,
            ),
            Physical::INT32 => self.visit::<parquet::data_type::Int32Type, f64>(
                name,
                leaf,
                |c| match c {
                    ColumnReader::Int32ColumnReader(r) => Some(r),
                    _ => None,
                },
                |v| Ok(f64::from(*v)),
                each,
            ),
            Physical::INT64 => self.visit::<parquet::data_type::Int64Type, f64>(
                name,
                leaf,
                |c| match c {
                    ColumnReader::Int64ColumnReader(r) => Some(r),
                    _ => None,
                },
                |v| Ok(*v as f64),
                each,
            ),
            other => Err(self.bad(format!(
                "the column '{name}' holds {other} values, not numbers"
            ))),
        }
    }

    /// Calls `each(row, values)` for every row of the numeric column `name` (flat or lists),
    /// its values as f64, a row group at a time; `false` when there is no such column.
    pub fn for_each_row(
        &self,
        name: &str,
        each: impl FnMut(usize, &[f64]) -> Result<()>,
    ) -> Result<bool> {
        let Some(leaf) = self.leaf(name)? else {
            return Ok(false);
        };
        self.visit_numbers(name, &leaf, each).map(|()| true)
    }

    /// The numbers of column `name` (int32, int64, float, double; flat or lists) as f64 lists,
    /// `None` when there is no such column.
    pub fn float_lists(&self, name: &str) -> Result<Option<Lists<f64>>> {
        let mut lists = Lists {
            offsets: vec![0],
            values: Vec::new(),
        };
        let found = self.for_each_row(name, |_, row| {
            lists.values.extend_from_slice(row);
            lists.offsets.push(lists.values.len());
            Ok(())
        })?;
        Ok(found.then_some(lists))
    }

    /// The whole numbers of the flat column `name`, one per row; `None` when there is none.
    pub fn ints(&self, name: &str) -> Result<Option<Vec<i64>>> {
        let Some(leaf) = self.leaf(name)? else {
            return Ok(None);
        };
        // room for the rows the footer claims, as far as a batch: a claim is not a fact
        let mut out = Vec::with_capacity(self.rows().min(BATCH_ROWS));
        let mut one = |row: usize, v: &[i64]| match v {
            [v] => {
                out.push(*v);
                Ok(())
            }
            _ => Err(self.bad(format!(
                "the column '{name}' holds {} values in row {row} where one is expected",
                v.len()
            ))),
        };
        match leaf.1.physical_type() {
            Physical::INT32 => self.visit::<parquet::data_type::Int32Type, i64>(
                name,
                &leaf,
                |c| match c {
                    ColumnReader::Int32ColumnReader(r) => Some(r),
                    _ => None,
                },
                |v| Ok(i64::from(*v)),
                &mut one,
            )?,
            Physical::INT64 => self.visit::<parquet::data_type::Int64Type, i64>(
                name,
                &leaf,
                |c| match c {
                    ColumnReader::Int64ColumnReader(r) => Some(r),
                    _ => None,
                },
                |v| Ok(*v),
                &mut one,
            )?,
            other => {
                return Err(self.bad(format!(
                    "the column '{name}' holds {other} values, not whole numbers"
                )));
            }
        }
        Ok(Some(out))
    }

    /// The strings of column `name` (flat: one list of one per row; a list column: a list per
    /// row); `None` when there is none.
    pub fn string_lists(&self, name: &str) -> Result<Option<Lists<String>>> {
        let Some(leaf) = self.leaf(name)? else {
            return Ok(None);
        };
        if leaf.1.physical_type() != Physical::BYTE_ARRAY {
            return Err(self.bad(format!("the column '{name}' does not hold text")));
        }
        let mut lists = Lists {
            offsets: vec![0],
            values: Vec::new(),
        };
        self.visit::<parquet::data_type::ByteArrayType, String>(
            name,
            &leaf,
            |c| match c {
                ColumnReader::ByteArrayColumnReader(r) => Some(r),
                _ => None,
            },
            |b: &ByteArray| {
                std::str::from_utf8(b.data())
                    .map(str::to_string)
                    .map_err(|_| {
                        self.bad(format!("the column '{name}' holds text that is not UTF-8"))
                    })
            },
            |_, row| {
                lists.values.extend_from_slice(row);
                lists.offsets.push(lists.values.len());
                Ok(())
            },
        )?;
        Ok(Some(lists))
    }
}

/// A `parquet` crate error in a user's words.
fn words(e: &ParquetError) -> String {
    let text = e.to_string();
    if text.contains("file too small") || text.contains("Corrupt footer") {
        "it is cut short, or not Parquet: its last bytes are not a Parquet footer that fits in the \
         file"
            .into()
    } else if let Some(codec) = text.split("Disabled feature at compile time: ").nth(1) {
        let codec = if codec == "flate2" { "gzip" } else { codec };
        let why = if cfg!(target_arch = "wasm32") {
            " in a browser (the command line reads it)"
        } else {
            ""
        };
        format!("its data are compressed with {codec}, which primos does not read{why}")
    } else if text.contains("CRC checksum mismatch") {
        "a page's checksum (CRC) does not match its bytes: the file is damaged".into()
    } else if let ParquetError::EOF(why) = e {
        format!("it ends inside its data ({why}): a cut or damaged file")
    } else if let ParquetError::General(why) = e {
        why.clone()
    } else {
        text
    }
}

/// The top-level column a chunk belongs to (a list's leaf is `name.list.element`).
fn top_name(chunk: &parquet::file::metadata::ColumnChunkMetaData) -> &str {
    chunk
        .column_path()
        .parts()
        .first()
        .map_or("", String::as_str)
}

/// The name of a physical type's number, or the number where none has it.
fn type_name(code: i64) -> String {
    const NAMES: [&str; 8] = [
        "BOOLEAN",
        "INT32",
        "INT64",
        "INT96",
        "FLOAT",
        "DOUBLE",
        "BYTE_ARRAY",
        "FIXED_LEN_BYTE_ARRAY",
    ];
    usize::try_from(code)
        .ok()
        .and_then(|i| NAMES.get(i))
        .map_or_else(|| format!("of type {code}"), |n| n.to_string())
}

/// The fewest bits a value of the type takes in a plain dictionary page (a byte array at least
/// its 4-byte length).
fn value_bits(t: Physical, type_length: i32) -> u128 {
    match t {
        Physical::BOOLEAN => 1,
        Physical::INT32 | Physical::FLOAT | Physical::BYTE_ARRAY => 32,
        Physical::INT64 | Physical::DOUBLE => 64,
        Physical::INT96 => 96,
        Physical::FIXED_LEN_BYTE_ARRAY => 8 * u128::try_from(type_length.max(1)).unwrap_or(1),
    }
}

/// `start..start + len` as shown in a message.
fn shown_range(start: i64, len: i64) -> String {
    format!("{start}..{}", i128::from(start) + i128::from(len))
}

fn problem(file: &str, problem: Problem) -> IoError {
    IoError::content(file, Location::default(), problem)
}
