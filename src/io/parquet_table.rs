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

/// An open Parquet file (its bytes held until it is dropped).
pub struct ParquetFile {
    file: String,
    reader: SerializedFileReader<Bytes>,
}

/// Lists of numbers, one per row: row `r` is `values[offsets[r]..offsets[r + 1]]`.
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

/// A leaf column's values with its levels, row group after row group.
struct Leaf<T> {
    values: Vec<T>,
    def: Vec<i16>,
    rep: Vec<i16>,
}

impl ParquetFile {
    /// Opens `bytes` as Parquet; an error names `file`.
    pub fn open(file: &str, bytes: Vec<u8>) -> Result<Self> {
        let reader = SerializedFileReader::new(Bytes::from(bytes))
            .map_err(|e| problem(file, Problem::Parquet(e.to_string())))?;
        Ok(Self {
            file: file.to_string(),
            reader,
        })
    }

    /// The file as shown in messages.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The number of rows.
    pub fn rows(&self) -> usize {
        let rows: i64 = self
            .reader
            .metadata()
            .row_groups()
            .iter()
            .map(|g| g.num_rows())
            .sum();
        usize::try_from(rows).unwrap_or(0)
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
        Ok(first)
    }

    fn bad(&self, why: String) -> IoError {
        problem(&self.file, Problem::Table(why))
    }

    /// Every level and value of leaf `index`, over every row group.
    fn read_leaf<T: DataType>(
        &self,
        index: usize,
        typed: impl Fn(ColumnReader) -> Option<ColumnReaderImpl<T>>,
    ) -> Result<Leaf<T::T>> {
        let mut leaf = Leaf {
            values: Vec::new(),
            def: Vec::new(),
            rep: Vec::new(),
        };
        let parquet =
            |e: parquet::errors::ParquetError| problem(&self.file, Problem::Parquet(e.to_string()));
        for g in 0..self.reader.metadata().num_row_groups() {
            let group = self.reader.get_row_group(g).map_err(parquet)?;
            let rows = usize::try_from(group.metadata().num_rows()).unwrap_or(0);
            let column = group.get_column_reader(index).map_err(parquet)?;
            let mut column = typed(column)
                .ok_or_else(|| self.bad("a column's type differs from its schema".into()))?;
            let mut read = 0;
            while read < rows {
                let (records, _, _) = column
                    .read_records(
                        rows - read,
                        Some(&mut leaf.def),
                        Some(&mut leaf.rep),
                        &mut leaf.values,
                    )
                    .map_err(parquet)?;
                if records == 0 {
                    return Err(self.bad(format!(
                        "row group {g} says it has {rows} rows but holds {read}"
                    )));
                }
                read += records;
            }
        }
        Ok(leaf)
    }

    /// The rows of a leaf as lists: a flat column is lists of one value; a list column (repetition
    /// level 1) one list per row. A null value is an error naming the row.
    fn lists<T: Clone>(&self, name: &str, desc: &ColumnDescPtr, leaf: Leaf<T>) -> Result<Lists<T>> {
        let (max_def, max_rep) = (desc.max_def_level(), desc.max_rep_level());
        if max_rep > 1 {
            return Err(self.bad(format!(
                "the column '{name}' is a list of lists; primos reads numbers or lists of numbers"
            )));
        }
        let optional_element = desc.self_type().get_basic_info().has_repetition()
            && desc.self_type().get_basic_info().repetition() == Repetition::OPTIONAL;
        let levels = leaf.def.len().max(leaf.values.len());
        let mut offsets = Vec::with_capacity(if max_rep == 0 { levels + 1 } else { 64 });
        let mut next = 0usize;
        offsets.push(0);
        for i in 0..levels {
            let def = if max_def == 0 { 0 } else { leaf.def[i] };
            let rep = if max_rep == 0 { 0 } else { leaf.rep[i] };
            if rep == 0 && i > 0 {
                offsets.push(next);
            }
            let null_value =
                def < max_def && (max_rep == 0 || (optional_element && def == max_def - 1));
            if null_value {
                return Err(self.bad(format!(
                    "the column '{name}' has a null (missing) value in row {}",
                    offsets.len()
                )));
            }
            if def == max_def {
                next += 1;
            }
        }
        if levels > 0 {
            offsets.push(next);
        }
        if next != leaf.values.len() {
            return Err(self.bad(format!("the column '{name}' has inconsistent levels")));
        }
        Ok(Lists {
            offsets,
            values: leaf.values,
        })
    }

    /// The numbers of column `name` (int32, int64, float, double; flat or lists) as f64 lists,
    /// `None` when there is no such column.
    pub fn float_lists(&self, name: &str) -> Result<Option<Lists<f64>>> {
        let Some((index, desc)) = self.leaf(name)? else {
            return Ok(None);
        };
        let lists = match desc.physical_type() {
            Physical::FLOAT => {
                let leaf = self.read_leaf::<parquet::data_type::FloatType>(index, |c| match c {
                    ColumnReader::FloatColumnReader(r) => Some(r),
                    _ => None,
                })?;
                let l = self.lists(name, &desc, leaf)?;
                Lists {
                    offsets: l.offsets,
                    values: l.values.into_iter().map(f64::from).collect(),
                }
            }
            Physical::DOUBLE => {
                let leaf =
                    self.read_leaf::<parquet::data_type::DoubleType>(index, |c| match c {
                        ColumnReader::DoubleColumnReader(r) => Some(r),
                        _ => None,
                    })?;
                self.lists(name, &desc, leaf)?
            }
            Physical::INT32 | Physical::INT64 => {
                let l = self.int_lists(name, index, &desc)?;
                Lists {
                    offsets: l.offsets,
                    values: l.values.into_iter().map(|v| v as f64).collect(),
                }
            }
            other => {
                return Err(self.bad(format!(
                    "the column '{name}' holds {other} values, not numbers"
                )));
            }
        };
        self.check_rows(name, &lists)?;
        Ok(Some(lists))
    }

    fn int_lists(&self, name: &str, index: usize, desc: &ColumnDescPtr) -> Result<Lists<i64>> {
        Ok(match desc.physical_type() {
            Physical::INT32 => {
                let leaf = self.read_leaf::<parquet::data_type::Int32Type>(index, |c| match c {
                    ColumnReader::Int32ColumnReader(r) => Some(r),
                    _ => None,
                })?;
                let l = self.lists(name, desc, leaf)?;
                Lists {
                    offsets: l.offsets,
                    values: l.values.into_iter().map(i64::from).collect(),
                }
            }
            Physical::INT64 => {
                let leaf = self.read_leaf::<parquet::data_type::Int64Type>(index, |c| match c {
                    ColumnReader::Int64ColumnReader(r) => Some(r),
                    _ => None,
                })?;
                self.lists(name, desc, leaf)?
            }
            other => {
                return Err(self.bad(format!(
                    "the column '{name}' holds {other} values, not whole numbers"
                )));
            }
        })
    }

    /// The whole numbers of the flat column `name`, one per row; `None` when there is none.
    pub fn ints(&self, name: &str) -> Result<Option<Vec<i64>>> {
        let Some((index, desc)) = self.leaf(name)? else {
            return Ok(None);
        };
        let lists = self.int_lists(name, index, &desc)?;
        self.check_rows(name, &lists)?;
        self.flat(name, lists).map(Some)
    }

    /// The strings of column `name` (flat: one list of one per row; a list column: a list per
    /// row); `None` when there is none.
    pub fn string_lists(&self, name: &str) -> Result<Option<Lists<String>>> {
        let Some((index, desc)) = self.leaf(name)? else {
            return Ok(None);
        };
        if desc.physical_type() != Physical::BYTE_ARRAY {
            return Err(self.bad(format!("the column '{name}' does not hold text")));
        }
        let leaf = self.read_leaf::<parquet::data_type::ByteArrayType>(index, |c| match c {
            ColumnReader::ByteArrayColumnReader(r) => Some(r),
            _ => None,
        })?;
        let values = leaf
            .values
            .iter()
            .map(|b: &ByteArray| {
                std::str::from_utf8(b.data())
                    .map(str::to_string)
                    .map_err(|_| {
                        self.bad(format!("the column '{name}' holds text that is not UTF-8"))
                    })
            })
            .collect::<Result<Vec<_>>>()?;
        let lists = self.lists(
            name,
            &desc,
            Leaf {
                values,
                def: leaf.def,
                rep: leaf.rep,
            },
        )?;
        self.check_rows(name, &lists)?;
        Ok(Some(lists))
    }

    fn check_rows<T>(&self, name: &str, lists: &Lists<T>) -> Result<()> {
        match lists.rows() == self.rows() {
            true => Ok(()),
            false => Err(self.bad(format!(
                "the column '{name}' has {} rows, the file {}",
                lists.rows(),
                self.rows()
            ))),
        }
    }

    fn flat<T: Clone>(&self, name: &str, lists: Lists<T>) -> Result<Vec<T>> {
        if lists.values.len() != lists.rows() {
            return Err(self.bad(format!(
                "the column '{name}' holds lists where one value per row is expected"
            )));
        }
        Ok(lists.values)
    }
}

fn problem(file: &str, problem: Problem) -> IoError {
    IoError::content(file, Location::default(), problem)
}
