//! Demonstrations from CSV (SPEC §1): a header row, an optional `t`/`time` column, `#` comments,
//! `,` `;` or tab as delimiter (detected from the header line). Every malformed file is refused
//! with the file, line and column of the first problem.

use nalgebra::DMatrix;

use super::error::{IoError, Location, Problem, Result};
use crate::math::Demonstration;
use crate::math::data::time::first_not_increasing;

/// One parsed CSV file: its DoF names (file order) and the demonstration.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvDemo {
    pub dofs: Vec<String>,
    pub demo: Demonstration,
}

/// A demonstration as CSV text primos (and any CSV reader) reads back exactly: a header `t`
/// and the DoF names (quoted where they hold a comma, a quote or a line break), then a row per
/// frame, every number in its shortest form that parses back to the same bits.
pub fn demo_to_csv(dofs: &[String], demo: &crate::math::Demonstration) -> String {
    use std::fmt::Write;
    let cell = |name: &str| match name.contains([',', '"', '\n', '\r']) {
        true => format!("\"{}\"", name.replace('"', "\"\"")),
        false => name.to_string(),
    };
    let mut out = String::with_capacity(demo.frames() * (dofs.len() + 1) * 20);
    out.push('t');
    for d in dofs {
        out.push(',');
        out.push_str(&cell(d));
    }
    out.push('\n');
    let q = demo.q();
    for (r, t) in demo.t().iter().enumerate() {
        let _ = write!(out, "{t}");
        for j in 0..q.ncols() {
            let _ = write!(out, ",{}", q[(r, j)]);
        }
        out.push('\n');
    }
    out
}

/// Reads one CSV demonstration; `file` names it in errors, `name` becomes the demonstration name.
pub fn parse_csv(file: &str, name: &str, bytes: &[u8]) -> Result<CsvDemo> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let (mut records, header) = read_header(file, bytes)?;
    let columns = Columns::of(file, header)?;
    let (t, values) = read_rows(file, &mut records, &columns, bytes)?;
    if t.len() < 2 {
        return Err(IoError::content(
            file,
            Location::default(),
            Problem::TooFewRows { rows: t.len() },
        ));
    }
    let q = DMatrix::from_row_slice(t.len(), columns.dofs.len(), &values);
    let demo = Demonstration::new(name, t, q)
        .map_err(|e| IoError::content(file, Location::default(), Problem::Invalid(e)))?;
    Ok(CsvDemo {
        dofs: columns
            .dofs
            .iter()
            .map(|&c| columns.names[c].clone())
            .collect(),
        demo,
    })
}

/// The header: the first line that is neither blank nor a comment, its delimiter detected
/// (SPEC §1); the records that follow it, and the header as read with the line it is on.
fn read_header<'a>(file: &str, bytes: &'a [u8]) -> Result<(Records<'a>, OwnedRecord)> {
    let empty = || IoError::content(file, Location::default(), Problem::Empty);
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(empty());
    }
    let Some((header_no, header_line)) = bytes.split(|&b| b == b'\n').enumerate().find(|(_, l)| {
        let t = l.trim_ascii();
        !t.is_empty() && !t.starts_with(b"#")
    }) else {
        return Err(empty());
    };
    let mut records = Records::new(detect_delimiter(header_line), bytes);
    let mut header = loop {
        match records.next() {
            Some(r) if r.fields().all(|f| f.trim_ascii().is_empty()) && r.len() <= 1 => continue,
            Some(r) => break r.to_owned(),
            None => return Err(empty()),
        }
    };
    header.line = header.line.max(header_no + 1);
    Ok((records, header))
}

/// The header's columns: their names, which is the time (at most one `t`/`time`) and which
/// are DoFs (at least one).
struct Columns {
    names: Vec<String>,
    time: Option<usize>,
    dofs: Vec<usize>,
}

impl Columns {
    /// Checks the header's names: text, not all numbers (a missing header), none empty, none
    /// twice (a hash map from names: wide files stay linear).
    fn of(file: &str, header: OwnedRecord) -> Result<Self> {
        let line = header.line;
        let err = |loc: Location, p: Problem| IoError::content(file, loc, p);
        let names: Vec<String> = header
            .fields
            .iter()
            .map(|f| {
                String::from_utf8(f.trim_ascii().to_vec())
                    .map_err(|_| err(Location::line(line), Problem::NotUtf8))
            })
            .collect::<Result<_>>()?;
        if names.iter().all(|n| n.parse::<f64>().is_ok()) {
            return Err(err(
                Location::line(line),
                Problem::MissingHeader {
                    first: shown_cell(&names.join(",")),
                },
            ));
        }
        let mut seen = std::collections::HashMap::with_capacity(names.len());
        for (i, n) in names.iter().enumerate() {
            if n.is_empty() {
                return Err(err(
                    Location::at(line, i + 1),
                    Problem::EmptyColumnName { column: i + 1 },
                ));
            }
            if n.contains(['\n', '\r']) {
                return Err(err(
                    Location::at(line, i + 1),
                    Problem::LineBreakInName { column: i + 1 },
                ));
            }
            if let Some(&j) = seen.get(n.as_str()) {
                return Err(err(
                    Location::at(line, i + 1),
                    Problem::DuplicateColumn {
                        name: shown_cell(n),
                        first: j + 1,
                        second: i + 1,
                    },
                ));
            }
            seen.insert(n.as_str(), i);
        }
        let is_time = |n: &str| n.eq_ignore_ascii_case("t") || n.eq_ignore_ascii_case("time");
        let time_cols: Vec<usize> = (0..names.len()).filter(|&i| is_time(&names[i])).collect();
        if time_cols.len() > 1 {
            return Err(err(
                Location::at(line, time_cols[1] + 1),
                Problem::TwoTimeColumns {
                    first: names[time_cols[0]].clone(),
                    second: names[time_cols[1]].clone(),
                },
            ));
        }
        let time = time_cols.first().copied();
        let dofs: Vec<usize> = (0..names.len()).filter(|&i| Some(i) != time).collect();
        if dofs.is_empty() {
            return Err(err(Location::line(line), Problem::NoDofColumn));
        }
        Ok(Self { names, time, dofs })
    }
}

/// Every row after the header: its time (or k, SPEC §1) and its DoF values, row-major; a ragged
/// row, a cell that is not a finite number or a time not after the one before is an error at
/// its line and column.
fn read_rows(
    file: &str,
    records: &mut Records<'_>,
    columns: &Columns,
    bytes: &[u8],
) -> Result<(Vec<f64>, Vec<f64>)> {
    let err = |loc: Location, p: Problem| IoError::content(file, loc, p);
    let names = &columns.names;
    // at most one row per line end after the header
    let rows = memchr::memchr_iter(b'\n', bytes).count() + 1;
    let mut t: Vec<f64> = Vec::with_capacity(rows);
    let mut values: Vec<f64> = Vec::with_capacity(rows * columns.dofs.len());
    // one record buffer for every row: no allocation per line
    while let Some(rec) = records.next() {
        let line = rec.line;
        if rec.len() == 1 && rec.get(0).is_some_and(|f| f.trim_ascii().is_empty()) {
            continue; // a blank line
        }
        if rec.len() != names.len() {
            return Err(err(
                Location::at(line, rec.len().min(names.len()) + 1),
                Problem::Ragged {
                    expected: names.len(),
                    got: rec.len(),
                },
            ));
        }
        let cell = |i: usize| -> Result<f64> {
            let problem_cell = || {
                let raw = rec.get(i).unwrap_or_default().trim_ascii();
                (
                    shown_cell(&String::from_utf8_lossy(raw)),
                    shown_cell(&names[i]),
                )
            };
            let v: f64 = rec
                .text(i)
                .map(str::trim_ascii)
                .and_then(parse_number)
                .ok_or_else(|| {
                    let (cell, column_name) = problem_cell();
                    err(
                        Location::at(line, i + 1),
                        Problem::NotANumber { cell, column_name },
                    )
                })?;
            if !v.is_finite() {
                let (cell, column_name) = problem_cell();
                return Err(err(
                    Location::at(line, i + 1),
                    Problem::NotFinite { cell, column_name },
                ));
            }
            Ok(v)
        };
        let tk = match columns.time {
            Some(c) => cell(c)?,
            // SPEC §1: t_k = k, k = 1…T
            None => (t.len() + 1) as f64,
        };
        t.push(tk);
        // the one definition of an increasing time axis, applied to the last two
        if first_not_increasing(&t[t.len().saturating_sub(2)..]).is_some() {
            return Err(err(
                Location::at(line, columns.time.map_or(1, |c| c + 1)),
                Problem::TimeNotIncreasing {
                    previous: t[t.len() - 2],
                    value: tk,
                },
            ));
        }
        for &c in &columns.dofs {
            values.push(cell(c)?);
        }
    }
    Ok((t, values))
}

/// A decimal number as people write them in CSV: what Rust's f64 parser accepts, except the
/// words it also takes (`inf`, `NaN`, `infinity`), which are reported as non-finite instead.
fn parse_number(s: &str) -> Option<f64> {
    if s.is_empty() {
        return None;
    }
    s.parse::<f64>().ok()
}

/// The delimiter of SPEC §1: the most frequent of `,` `;` and tab on the header line (`,` if none).
fn detect_delimiter(header: &[u8]) -> u8 {
    let count = |d: u8| header.iter().filter(|&&b| b == d).count();
    let mut best = (b',', count(b','));
    for d in [b';', b'\t'] {
        let c = count(d);
        if c > best.1 {
            best = (d, c);
        }
    }
    best.0
}

// Reading goes through `csv_core` (the csv crate's own parser) so that one reader per
// delimiter and thread is built once — building one makes its DFA, which costs more than
// parsing a small file — and reset for every file.

/// The records of one file: fields as byte slices, each with the line it starts on (1-based;
/// counted from the record's first byte, past blank lines, `\r\n` ends and comment lines).
struct Records<'a> {
    core: CoreReader,
    input: &'a [u8],
    at: usize,
    /// The line of byte `counted` of the input.
    line: usize,
    counted: usize,
    fields: Vec<u8>,
    ends: Vec<usize>,
    done: bool,
    /// No `"` anywhere in the input: records are its lines split at the delimiter, read without
    /// `csv_core` (the same records, tested against it; quoting is all it would add).
    simple: bool,
    /// The whole input as text where it is UTF-8 (checked once; simple records slice it).
    text: Option<&'a str>,
}

/// A record of [`Records`]: borrowed until the next one is read. Field `i` is
/// `fields[ends[i - 1] + gap .. ends[i]]` (from 0 for the first): `gap` is 0 where the fields
/// were unquoted into a buffer, 1 where they are the line itself, delimiters included.
struct Record<'r> {
    line: usize,
    fields: &'r [u8],
    ends: &'r [usize],
    gap: usize,
    /// `fields` as text, checked once per record (`None` if it is not UTF-8).
    text: Option<&'r str>,
}

/// A header kept after the next record is read.
struct OwnedRecord {
    line: usize,
    fields: Vec<Vec<u8>>,
}

impl Record<'_> {
    fn len(&self) -> usize {
        self.ends.len()
    }

    fn range(&self, i: usize) -> Option<std::ops::Range<usize>> {
        let end = *self.ends.get(i)?;
        let start = if i == 0 {
            0
        } else {
            self.ends[i - 1] + self.gap
        };
        Some(start..end)
    }

    fn get(&self, i: usize) -> Option<&[u8]> {
        self.fields.get(self.range(i)?)
    }

    /// Field `i` as text; `None` if it is missing or not UTF-8.
    fn text(&self, i: usize) -> Option<&str> {
        match self.text {
            Some(text) => text.get(self.range(i)?),
            None => std::str::from_utf8(self.get(i)?).ok(),
        }
    }

    fn fields(&self) -> impl Iterator<Item = &[u8]> {
        (0..self.len()).filter_map(|i| self.get(i))
    }

    fn to_owned(&self) -> OwnedRecord {
        OwnedRecord {
            line: self.line,
            fields: self.fields().map(<[u8]>::to_vec).collect(),
        }
    }
}

thread_local! {
    static CORES: std::cell::RefCell<Vec<(u8, csv_core::Reader)>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// A `csv_core` reader taken from the thread's cache (or built) and given back on drop.
struct CoreReader {
    delimiter: u8,
    reader: Option<csv_core::Reader>,
}

impl CoreReader {
    fn take(delimiter: u8) -> Self {
        let cached = CORES.with(|c| {
            let mut c = c.borrow_mut();
            c.iter()
                .position(|(d, _)| *d == delimiter)
                .map(|i| c.swap_remove(i).1)
        });
        let mut reader = cached.unwrap_or_else(|| {
            csv_core::ReaderBuilder::new()
                .delimiter(delimiter)
                .comment(Some(b'#'))
                .build()
        });
        reader.reset();
        Self {
            delimiter,
            reader: Some(reader),
        }
    }
}

impl Drop for CoreReader {
    fn drop(&mut self) {
        if let Some(r) = self.reader.take() {
            let d = self.delimiter;
            CORES.with(|c| c.borrow_mut().push((d, r)));
        }
    }
}

impl<'a> Records<'a> {
    fn new(delimiter: u8, input: &'a [u8]) -> Self {
        Self {
            core: CoreReader::take(delimiter),
            input,
            at: 0,
            line: 1,
            counted: 0,
            fields: vec![0; 256],
            ends: vec![0; 16],
            done: false,
            simple: !input.contains(&b'"'),
            text: std::str::from_utf8(input).ok(),
        }
    }

    /// The next record, `None` at the end.
    fn next(&mut self) -> Option<Record<'_>> {
        use csv_core::ReadRecordResult as R;
        let core = self.core.reader.as_mut()?;
        if self.done {
            return None;
        }
        // the record starts past line ends and comment lines (csv_core skips them itself)
        let mut start = self.at;
        loop {
            match self.input.get(start) {
                Some(b'\r' | b'\n') => start += 1,
                Some(b'#') => {
                    start += self.input[start..]
                        .iter()
                        .position(|&b| b == b'\n')
                        .map_or(self.input.len() - start, |p| p + 1);
                }
                _ => break,
            }
        }
        self.line += self.input[self.counted..start]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        self.counted = start;
        let line = self.line;
        if self.simple {
            if start >= self.input.len() {
                self.done = true;
                return None;
            }
            // a record ends at `\n`, `\r` or `\r\n`, as `csv_core` ends them
            let stop = memchr::memchr2(b'\n', b'\r', &self.input[start..])
                .map_or(self.input.len(), |p| start + p);
            let fields = &self.input[start..stop];
            self.at = stop;
            self.ends.clear();
            self.ends
                .extend(memchr::memchr_iter(self.core.delimiter, fields));
            self.ends.push(fields.len());
            return Some(Record {
                line,
                fields,
                ends: &self.ends,
                gap: 1,
                text: match self.text {
                    // the record starts and ends at ASCII bytes: character boundaries
                    Some(text) => text.get(start..stop),
                    None => std::str::from_utf8(fields).ok(),
                },
            });
        }
        let (mut out, mut end) = (0, 0);
        loop {
            let (res, nin, nout, nend) = core.read_record(
                &self.input[self.at..],
                &mut self.fields[out..],
                &mut self.ends[end..],
            );
            self.at += nin;
            out += nout;
            end += nend;
            match res {
                // all of the input was given at once: an empty rest tells the end
                R::InputEmpty => {}
                R::OutputFull => self.fields.resize(self.fields.len() * 2, 0),
                R::OutputEndsFull => self.ends.resize(self.ends.len() * 2, 0),
                R::Record => {
                    let fields = &self.fields[..out];
                    return Some(Record {
                        line,
                        fields,
                        ends: &self.ends[..end],
                        gap: 0,
                        text: std::str::from_utf8(fields).ok(),
                    });
                }
                R::End => {
                    self.done = true;
                    return None;
                }
            }
        }
    }
}

/// A cell as an error message quotes it: control characters made visible (a NUL reads `\0`),
/// and cut after 40 characters (a 5 MB cell is not echoed whole).
fn shown_cell(cell: &str) -> String {
    const MOST: usize = 40;
    let mut out: String = cell
        .chars()
        .take(MOST)
        .flat_map(char::escape_debug)
        .collect();
    if cell.chars().nth(MOST).is_some() {
        out.push('…');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(text: &str) -> CsvDemo {
        parse_csv("x.csv", "x", text.as_bytes()).unwrap()
    }
    fn fail(text: &str) -> String {
        parse_csv("x.csv", "x", text.as_bytes())
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn errors_name_the_line_of_the_record_with_crlf_and_comments() {
        assert!(
            fail("t,a\r\n0,1\r\n1,x\r\n").starts_with("x.csv: line 3, column 2: 'x'"),
            "{}",
            fail("t,a\r\n0,1\r\n1,x\r\n")
        );
        let commented = "t,a\n0,1\n# a note\n\n1,x\n";
        assert!(
            fail(commented).starts_with("x.csv: line 5, column 2"),
            "{}",
            fail(commented)
        );
        let quoted = "t,a\n0,\"1\"\n\"0.5\",\"2\"\n1,y\n";
        assert!(
            fail(quoted).starts_with("x.csv: line 4, column 2"),
            "{}",
            fail(quoted)
        );
        assert_eq!(ok("t,a\r\n0,1\r\n1,2\r\n").demo.q().len(), 2);
    }

    #[test]
    fn reads_time_and_dofs() {
        let d = ok("# recorded today\nt,a,b\n0,1,2\n0.5,3,4\n\n1.0,5,6\n");
        assert_eq!(d.dofs, vec!["a", "b"]);
        assert_eq!(d.demo.t(), &[0.0, 0.5, 1.0]);
        assert_eq!(d.demo.q()[(2, 1)], 6.0);
    }

    #[test]
    fn a_bad_cell_is_quoted_short_and_visible() {
        let long = "9".repeat(100) + "x";
        let e = fail(&format!("t,a\n0,1\n1,{long}\n"));
        assert!(
            e.contains(&format!(
                "'{}…' in column 'a' is not a number",
                "9".repeat(40)
            )),
            "{e}"
        );
        assert!(fail("t,a\n0,1\n1,5\0\n").contains("'5\\0' in column 'a'"));
    }

    #[test]
    fn detects_delimiters_and_missing_time() {
        let d = ok("a;Time;b\n1;0;2\n3;1;4\n");
        assert_eq!(d.dofs, vec!["a", "b"]);
        assert_eq!(d.demo.q()[(1, 0)], 3.0);
        // no time column: t_k = k, k = 1…T (SPEC §1)
        let d = ok("x\ty\n1\t2\n3\t4\n5\t6\n");
        assert_eq!(d.demo.t(), &[1.0, 2.0, 3.0]);
    }

    #[test]
    fn every_malformed_case_names_line_and_column() {
        assert_eq!(fail(""), "x.csv: the file is empty");
        assert!(fail("1,2\n3,4\n").contains("no header row"));
        assert_eq!(
            fail("t,a\n0,1\n"),
            "x.csv: 1 data row(s); a demonstration needs at least 2"
        );
        assert_eq!(
            fail("t,a\n0,1\n1,2,3\n"),
            "x.csv: line 3, column 3: this row has 3 value(s) but the header has 2 columns"
        );
        assert_eq!(
            fail("t,a\n0,1\n1,abc\n"),
            "x.csv: line 3, column 2: 'abc' in column 'a' is not a number"
        );
        assert!(
            fail("t,a\n0,1\n1,NaN\n")
                .starts_with("x.csv: line 3, column 2: 'NaN' in column 'a' is not a finite number")
        );
        assert!(fail("t,a\n0,1\n1,inf\n").contains("line 3, column 2"));
        assert_eq!(
            fail("t,a\n0,1\n0,2\n"),
            "x.csv: line 3, column 1: time is not strictly increasing: 0 comes after 0"
        );
        assert!(
            fail("t,a,a\n0,1,1\n1,2,2\n")
                .contains("line 1, column 3: the column name 'a' appears twice")
        );
        assert!(fail("t,time\n0,1\n1,2\n").contains("two time columns"));
        assert!(fail("t\n0\n1\n").contains("no DoF column"));
        assert!(
            fail("t,a\n0,\n1,2\n").contains("line 2, column 2: '' in column 'a' is not a number")
        );
        assert!(fail("t,a\n0,1\n1,\u{00ff}\n").contains("line 3"));
        assert!(fail("# only a comment\n").contains("empty"));
    }

    fn all_records(input: &[u8], delimiter: u8, simple: bool) -> Vec<(usize, Vec<Vec<u8>>)> {
        let mut records = Records::new(delimiter, input);
        records.simple = simple;
        let mut out = Vec::new();
        while let Some(r) = records.next() {
            // parse_csv skips blank records (csv_core also makes one of a last comment line
            // without a line end)
            if r.len() == 1 && r.get(0).is_some_and(|f| f.trim_ascii().is_empty()) {
                continue;
            }
            let o = r.to_owned();
            out.push((o.line, o.fields));
        }
        out
    }

    #[test]
    fn lines_split_at_the_delimiter_are_the_records_of_csv_core() {
        // every quote-free text over an alphabet of the characters that matter: the records
        // parse_csv reads (blank ones it skips left out)
        let alphabet: &[u8] = b"1,;\t\r\n# a\xc3\xa9";
        let mut rng = crate::math::rng::Rng::new(7);
        for case in 0..4000 {
            let len = case % 40;
            let input: Vec<u8> = (0..len)
                .map(|_| alphabet[(rng.next_u64() % alphabet.len() as u64) as usize])
                .collect();
            for delimiter in [b',', b';', b'\t'] {
                assert_eq!(
                    all_records(&input, delimiter, true),
                    all_records(&input, delimiter, false),
                    "{:?}",
                    String::from_utf8_lossy(&input)
                );
            }
        }
        assert!(Records::new(b',', b"t,a\n0,1\n").simple);
        assert!(!Records::new(b',', b"t,a\n0,\"1\"\n").simple);
    }

    #[test]
    fn a_bad_byte_in_one_cell_is_reported_in_that_cell() {
        let e = parse_csv("x.csv", "x", b"t,a,b\n0,1,2\n1,\xff,3\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("x.csv: line 3, column 2:"), "{e}");
        let e = parse_csv("x.csv", "x", b"t,a,b\n0,1,2\n1,2,\xff\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("x.csv: line 3, column 3:"), "{e}");
    }

    #[test]
    fn invalid_utf8_is_reported() {
        let e = parse_csv("x.csv", "x", b"t,a\n0,1\n1,\xff\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 3"), "{e}");
    }
}
