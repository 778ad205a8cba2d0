//! Columns of a Parquet file by name, read with the `parquet` crate's column readers (no arrow):
//! flat numbers and strings, and lists of numbers or strings (a LeRobot feature
//! `observation.state` is a list of float32 per row). float32 is widened exactly.

use bytes::Bytes;
use parquet::basic::{Repetition, Type as Physical};
use parquet::column::reader::{ColumnReader, ColumnReaderImpl};
use parquet::data_type::{ByteArray, DataType};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::schema::types::ColumnDescPtr;

use super::error::{IoError, Location, Problem, Result};

/// An open Parquet file: its bytes in memory, or a file on disk read a column chunk at a time
/// (only the columns asked for are ever read).
pub struct ParquetFile {
    file: String,
    reader: Box<dyn FileReader>,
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
        let reader = SerializedFileReader::new(Bytes::from(bytes))
            .map_err(|e| problem(file, Problem::Parquet(e.to_string())))?;
        Ok(Self {
            file: file.to_string(),
            reader: Box::new(reader),
        })
    }

    /// Opens a Parquet file on disk (already opened for reading), named `file` in errors: its
    /// footer now, each column chunk when it is read.
    pub fn open_file(file: &str, f: std::fs::File) -> Result<Self> {
        let reader = SerializedFileReader::new(f)
            .map_err(|e| problem(file, Problem::Parquet(e.to_string())))?;
        Ok(Self {
            file: file.to_string(),
            reader: Box::new(reader),
        })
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
        let parquet =
            |e: parquet::errors::ParquetError| problem(&self.file, Problem::Parquet(e.to_string()));
        let (mut raw, mut def, mut rep) = (Vec::new(), Vec::new(), Vec::new());
        let mut values: Vec<U> = Vec::new();
        let mut row = 0usize;
        for g in 0..self.reader.metadata().num_row_groups() {
            let group = self.reader.get_row_group(g).map_err(parquet)?;
            let rows = usize::try_from(group.metadata().num_rows()).unwrap_or(0);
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

fn problem(file: &str, problem: Problem) -> IoError {
    IoError::content(file, Location::default(), problem)
}
