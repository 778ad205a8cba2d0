//! Demonstrations from CSV (SPEC §1): a header row, an optional `t`/`time` column, `#` comments,
//! `,` `;` or tab as delimiter (detected from the header line). Every malformed file is refused
//! with the file, line and column of the first problem.

use nalgebra::DMatrix;

use super::error::{IoError, Location, Problem, Result};
use primos_math::Demonstration;
use primos_math::data::time::first_not_increasing;

/// One parsed CSV file: its DoF names (file order) and the demonstration.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvDemo {
    pub dofs: Vec<String>,
    pub demo: Demonstration,
}

/// A demonstration as CSV text primos (and any CSV reader) reads back exactly: a header `t`
/// and the DoF names (quoted where they hold a comma, a quote or a line break), then a row per
/// frame, every number in its shortest form that parses back to the same bits.
pub fn demo_to_csv(dofs: &[String], demo: &primos_math::Demonstration) -> String {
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
    let (t, q) = read_rows(file, &mut records, &columns, bytes)?;
    if t.len() < 2 {
        return Err(IoError::content(
            file,
            Location::default(),
            Problem::TooFewRows { rows: t.len() },
        ));
    }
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

/// Every row after the header: its time (or k, SPEC §1) and its DoF values; a ragged row, a
/// cell that is not a finite number or a time not after the one before is an error at its line
/// and column. A quote-free line of plain numbers is parsed straight from its bytes
/// ([`Rows::fast_row`]); any other line goes cell by cell ([`Rows::take`]), which also names
/// the problem.
fn read_rows(
    file: &str,
    records: &mut Records<'_>,
    columns: &Columns,
    bytes: &[u8],
) -> Result<(Vec<f64>, DMatrix<f64>)> {
    if records.simple
        && let Some(rows) =
            rows_in_pieces(columns, records.core.delimiter, &bytes[records.at..], PIECE)
    {
        return Ok(rows);
    }
    let mut rows = Rows::new(columns, bytes);
    if records.simple {
        let delimiter = records.core.delimiter;
        while let Some((line, fields)) = records.next_line() {
            if !rows.fast_row(fields, delimiter, columns) {
                let record = records.line_record(line, fields);
                rows.take(file, &record, columns)?;
            }
        }
    } else {
        while let Some(record) = records.next() {
            rows.take(file, &record, columns)?;
        }
    }
    Ok(rows.finish())
}

/// The fewest bytes of rows a piece read on its own thread holds ([`rows_in_pieces`]): a few
/// thousand numbers, against the few microseconds of handing a piece to another thread. The
/// browser has one thread, so there a file is one piece.
const PIECE: usize = if cfg!(target_arch = "wasm32") {
    usize::MAX
} else {
    64 * 1024
};

/// The rows of a quote-free file's `body` (everything after its header) read in pieces of at
/// least `piece` bytes, cut at line ends, on as many threads as there are: the times and values
/// [`read_rows`] gives, bit for bit. `None` (and nothing kept) where the body is one piece, or
/// where any line is not a plain row of [`Rows::fast_row`] or the times do not increase across a
/// cut: the file is then read line by line, which also names a problem at its line.
fn rows_in_pieces(
    columns: &Columns,
    delimiter: u8,
    body: &[u8],
    piece: usize,
) -> Option<(Vec<f64>, DMatrix<f64>)> {
    if body.len() < piece.saturating_mul(2) {
        return None;
    }
    let pieces = read_pieces(columns, delimiter, body, piece)?;
    let rows: usize = pieces.iter().map(|p| p.t.len()).sum();
    let mut t = Vec::with_capacity(rows);
    for p in &pieces {
        if let (Some(&previous), Some(&next)) = (t.last(), p.t.first())
            && columns.time.is_some()
            && first_not_increasing(&[previous, next]).is_some()
        {
            return None;
        }
        t.extend_from_slice(&p.t);
    }
    if columns.time.is_none() {
        // SPEC §1: t_k = k over the whole file (each piece counted from its own first row)
        for (k, tk) in t.iter_mut().enumerate() {
            *tk = (k + 1) as f64;
        }
    }
    let dofs = columns.dofs.len();
    let mut q = vec![0.0; rows * dofs];
    let mut first = 0;
    for p in &pieces {
        let n = p.t.len();
        for c in 0..dofs {
            q[c * rows + first..][..n].copy_from_slice(&p.q[c * p.stride..][..n]);
        }
        first += n;
    }
    Some((t, DMatrix::from_vec(rows, dofs, q)))
}

/// The pieces of `body`, in order: halved at the line end after its middle while both halves
/// keep at least `piece` bytes, the halves read side by side.
fn read_pieces(columns: &Columns, delimiter: u8, body: &[u8], piece: usize) -> Option<Vec<Rows>> {
    let middle = body.len() / 2;
    let cut = memchr::memchr(b'\n', &body[middle..])
        .map(|p| middle + p + 1)
        .filter(|&cut| cut.saturating_add(piece.max(1)) <= body.len());
    let Some(cut) = cut else {
        let mut records = Records::new(delimiter, body);
        let mut rows = Rows::new(columns, body);
        while let Some((_, fields)) = records.next_line() {
            if !rows.fast_row(fields, delimiter, columns) {
                return None;
            }
        }
        return Some(vec![rows]);
    };
    let (head, tail) = body.split_at(cut);
    let (a, b) = primos_math::parallel::join(
        || read_pieces(columns, delimiter, head, piece),
        || read_pieces(columns, delimiter, tail, piece),
    );
    let mut a = a?;
    a.extend(b?);
    Some(a)
}

/// The rows read so far: the times, and the DoF values column-major with `stride` rows a
/// column (the matrix's own layout, so no transposed copy), grown if a file has more rows.
struct Rows {
    t: Vec<f64>,
    q: Vec<f64>,
    stride: usize,
    dofs: usize,
}

impl Rows {
    /// Room for as many rows as the input can hold: one per line end, and none shorter than a
    /// digit per column and the delimiters between them.
    fn new(columns: &Columns, bytes: &[u8]) -> Self {
        let lines = memchr::memchr_iter(b'\n', bytes).count() + 1;
        let shortest = 2 * columns.names.len() - 1;
        let stride = lines.min(bytes.len() / shortest + 1);
        Self {
            t: Vec::with_capacity(stride),
            q: vec![0.0; stride * columns.dofs.len()],
            stride,
            dofs: columns.dofs.len(),
        }
    }

    /// Makes room for row `self.t.len()`.
    fn reserve_row(&mut self) {
        let r = self.t.len();
        if r < self.stride {
            return;
        }
        let stride = (2 * self.stride).max(2);
        let mut q = vec![0.0; stride * self.dofs];
        for c in 0..self.dofs {
            q[c * stride..c * stride + r].copy_from_slice(&self.q[c * self.stride..][..r]);
        }
        (self.q, self.stride) = (q, stride);
    }

    /// Parses a line whose cells are all finite numbers as written (no spaces around them),
    /// exactly as many as the header's, with a time after the last: `false` for any other line
    /// (nothing is then kept of it). The cells are those `take` reads, the values the same bits.
    fn fast_row(&mut self, fields: &[u8], delimiter: u8, columns: &Columns) -> bool {
        self.reserve_row();
        let r = self.t.len();
        let mut tk = (r + 1) as f64; // SPEC §1: t_k = k where there is no time column
        let (mut at, last) = (0, columns.names.len() - 1);
        let mut dof = 0;
        for c in 0..=last {
            let Some((v, used)) = super::decimal::parse_f64_prefix(&fields[at..]) else {
                return false;
            };
            if !v.is_finite() {
                return false;
            }
            at += used;
            if Some(c) == columns.time {
                tk = v;
            } else {
                self.q[dof * self.stride + r] = v;
                dof += 1;
            }
            // the cell ends at the delimiter, the last one at the line's end
            match fields.get(at) {
                Some(&b) if b == delimiter && c < last => at += 1,
                None if c == last => {}
                _ => return false,
            }
        }
        if let Some(&previous) = self.t.last()
            && first_not_increasing(&[previous, tk]).is_some()
        {
            return false;
        }
        self.t.push(tk);
        true
    }

    /// Reads one record cell by cell; a blank one is skipped, any problem is an error at its
    /// line and column.
    fn take(&mut self, file: &str, rec: &Record<'_>, columns: &Columns) -> Result<()> {
        let err = |loc: Location, p: Problem| IoError::content(file, loc, p);
        let names = &columns.names;
        let line = rec.line;
        if rec.len() == 1 && rec.get(0).is_some_and(|f| f.trim_ascii().is_empty()) {
            return Ok(()); // a blank line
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
            let raw = rec.get(i).unwrap_or_default().trim_ascii();
            let problem_cell = || {
                (
                    shown_cell(&String::from_utf8_lossy(raw)),
                    shown_cell(&names[i]),
                )
            };
            let v = parse_number(raw).ok_or_else(|| {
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
            None => (self.t.len() + 1) as f64,
        };
        // the one definition of an increasing time axis, applied to the last two
        if let Some(&previous) = self.t.last()
            && first_not_increasing(&[previous, tk]).is_some()
        {
            return Err(err(
                Location::at(line, columns.time.map_or(1, |c| c + 1)),
                Problem::TimeNotIncreasing {
                    previous,
                    value: tk,
                },
            ));
        }
        self.reserve_row();
        let r = self.t.len();
        for (dof, &c) in columns.dofs.iter().enumerate() {
            self.q[dof * self.stride + r] = cell(c)?;
        }
        self.t.push(tk);
        Ok(())
    }

    /// The times and the T × d matrix of the values.
    fn finish(self) -> (Vec<f64>, DMatrix<f64>) {
        let Self {
            t,
            mut q,
            stride,
            dofs,
        } = self;
        let rows = t.len();
        for c in 1..dofs {
            q.copy_within(c * stride..c * stride + rows, c * rows);
        }
        q.truncate(rows * dofs);
        (t, DMatrix::from_vec(rows, dofs, q))
    }
}

/// A cell as people write numbers in CSV (trimmed): what Rust's f64 parser accepts, bit for bit
/// ([`super::decimal`]); the words it also takes (`inf`, `NaN`) are then reported as not finite.
fn parse_number(cell: &[u8]) -> Option<f64> {
    if cell.is_empty() {
        return None;
    }
    super::decimal::parse_f64(cell)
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
}

/// A record of [`Records`]: borrowed until the next one is read. Field `i` is
/// `fields[ends[i - 1] + gap .. ends[i]]` (from 0 for the first): `gap` is 0 where the fields
/// were unquoted into a buffer, 1 where they are the line itself, delimiters included.
struct Record<'r> {
    line: usize,
    fields: &'r [u8],
    ends: &'r [usize],
    gap: usize,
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

/// A `csv_core` reader taken from the thread's cache (or built) when first needed — a
/// quote-free input never needs one — and given back on drop.
struct CoreReader {
    delimiter: u8,
    reader: Option<csv_core::Reader>,
}

impl CoreReader {
    fn take(delimiter: u8) -> Self {
        Self {
            delimiter,
            reader: None,
        }
    }

    /// The reader, reset for a new input the first time.
    fn reader(&mut self) -> &mut csv_core::Reader {
        let delimiter = self.delimiter;
        self.reader.get_or_insert_with(|| {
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
            reader
        })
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
            simple: memchr::memchr(b'"', input).is_none(),
        }
    }

    /// Skips line ends and comment lines (`csv_core` skips them itself): the first byte of
    /// the next record, and its line counted.
    fn skip_to_record(&mut self) -> usize {
        let mut start = self.at;
        loop {
            match self.input.get(start) {
                Some(b'\r' | b'\n') => start += 1,
                Some(b'#') => {
                    start += memchr::memchr(b'\n', &self.input[start..])
                        .map_or(self.input.len() - start, |p| p + 1);
                }
                _ => break,
            }
        }
        self.line += memchr::memchr_iter(b'\n', &self.input[self.counted..start]).count();
        self.counted = start;
        start
    }

    /// The next record of a quote-free input (`simple`) as its line: the line's number and its
    /// bytes up to the line end, `None` at the end.
    fn next_line(&mut self) -> Option<(usize, &'a [u8])> {
        if self.done {
            return None;
        }
        let start = self.skip_to_record();
        if start >= self.input.len() {
            self.done = true;
            return None;
        }
        // a record ends at `\n`, `\r` or `\r\n`, as `csv_core` ends them
        let stop = memchr::memchr2(b'\n', b'\r', &self.input[start..])
            .map_or(self.input.len(), |p| start + p);
        self.at = stop;
        Some((self.line, &self.input[start..stop]))
    }

    /// The record of a line [`Records::next_line`] gave: its fields split at the delimiter.
    fn line_record(&mut self, line: usize, fields: &'a [u8]) -> Record<'_> {
        self.ends.clear();
        self.ends
            .extend(memchr::memchr_iter(self.core.delimiter, fields));
        self.ends.push(fields.len());
        Record {
            line,
            fields,
            ends: &self.ends,
            gap: 1,
        }
    }

    /// The next record, `None` at the end.
    fn next(&mut self) -> Option<Record<'_>> {
        use csv_core::ReadRecordResult as R;
        if self.simple {
            let (line, fields) = self.next_line()?;
            return Some(self.line_record(line, fields));
        }
        if self.done {
            return None;
        }
        // csv_core reads from `at` and skips line ends and comments itself: this counts them
        self.skip_to_record();
        let line = self.line;
        let core = self.core.reader();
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
        let mut rng = primos_math::rng::Rng::new(7);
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

    /// A random cell: mostly a number in one of the ways programs write them, sometimes one
    /// with a byte changed or a space around it, sometimes a word or nothing.
    fn random_cell(rng: &mut primos_math::rng::Rng) -> String {
        let v = rng.normal() * 10f64.powi((rng.next_u64() % 24) as i32 - 12);
        let mut cell = match rng.next_u64() % 8 {
            0 => format!("{v:e}"),
            1 => format!("{v:.9}"),
            2 => format!("{:.4E}", v),
            3 => format!("{}", (rng.next_u64() % 2000) as i64 - 1000),
            4 => ["inf", "NaN", "", "-", ".", "1e", "+.5", "1.", "0x1"]
                [(rng.next_u64() % 9) as usize]
                .to_string(),
            _ => format!("{v}"),
        };
        match rng.next_u64() % 12 {
            0 if !cell.is_empty() => {
                let at = (rng.next_u64() % cell.len() as u64) as usize;
                let junk = ['e', '.', '-', 'x', '1', '"'][(rng.next_u64() % 6) as usize];
                if cell.is_char_boundary(at) {
                    cell.insert(at, junk);
                }
            }
            1 => cell.insert(0, ' '),
            2 => cell.push(' '),
            _ => {}
        }
        cell
    }

    #[test]
    fn the_fast_path_reads_every_line_it_takes_as_the_cell_by_cell_path_does() {
        let mut rng = primos_math::rng::Rng::new(21);
        for (header, delimiter) in [
            ("t,a,b", b','),
            ("a;b;time;c", b';'),
            ("x\ty", b'\t'),
            ("q", b','),
        ] {
            let fields: Vec<Vec<u8>> = header
                .split(delimiter as char)
                .map(|f| f.as_bytes().to_vec())
                .collect();
            let n = fields.len();
            let columns = Columns::of("x.csv", OwnedRecord { line: 1, fields }).unwrap();
            let mut taken = 0;
            for case in 0..30_000 {
                // a row of the right width mostly, one cell more or less sometimes
                let width = match case % 10 {
                    0 => n + 1,
                    1 => n.saturating_sub(1).max(1),
                    _ => n,
                };
                let line: Vec<String> = (0..width).map(|_| random_cell(&mut rng)).collect();
                let line = line.join(&(delimiter as char).to_string());
                let bytes = line.as_bytes();
                let previous = match case % 3 {
                    0 => None,
                    _ => Some(rng.normal()),
                };
                let start = |rows: &mut Rows| {
                    if let Some(p) = previous {
                        rows.t.push(p);
                    }
                };
                let mut fast = Rows::new(&columns, &[0; 64]);
                start(&mut fast);
                let took = fast.fast_row(bytes, delimiter, &columns);
                let mut slow = Rows::new(&columns, &[0; 64]);
                start(&mut slow);
                let mut records = Records::new(delimiter, bytes);
                let record = records.line_record(2, bytes);
                let read = slow.take("x.csv", &record, &columns);
                if took {
                    taken += 1;
                    assert!(read.is_ok(), "{line:?}: {read:?}");
                    assert_eq!(fast.t.len(), slow.t.len());
                    let bits = |rows: &Rows| -> Vec<u64> {
                        let r = rows.t.len() - 1;
                        let mut b = vec![rows.t[r].to_bits()];
                        b.extend((0..rows.dofs).map(|c| rows.q[c * rows.stride + r].to_bits()));
                        b
                    };
                    assert_eq!(bits(&fast), bits(&slow), "{line:?}");
                } else {
                    assert_eq!(fast.t.len(), previous.iter().count(), "{line:?}");
                    // a line the fast path leaves is read (or refused) cell by cell; a line of
                    // plain finite numbers it always takes
                    if read.is_ok() && slow.t.len() > fast.t.len() {
                        assert!(line.contains(' '), "{line:?}");
                    }
                }
            }
            assert!(taken > 3_000, "{header}: {taken}");
        }
    }

    /// The rows of `text` read in pieces of at least `piece` bytes, as [`read_rows`] would.
    fn in_pieces(text: &str, piece: usize) -> Option<(Vec<f64>, DMatrix<f64>)> {
        let bytes = text.as_bytes();
        let (records, header) = read_header("x.csv", bytes).unwrap();
        let columns = Columns::of("x.csv", header).unwrap();
        assert!(records.simple);
        rows_in_pieces(
            &columns,
            records.core.delimiter,
            &bytes[records.at..],
            piece,
        )
    }

    fn bits(t: &[f64], q: &DMatrix<f64>) -> (Vec<u64>, Vec<u64>) {
        (
            t.iter().map(|x| x.to_bits()).collect(),
            q.iter().map(|x| x.to_bits()).collect(),
        )
    }

    /// A quote-free file of `rows` rows with comments, blank lines and `\r\n` ends between them.
    fn recording(header: &str, delimiter: char, rows: usize, time: Option<usize>) -> String {
        let mut rng = primos_math::rng::Rng::new(rows as u64);
        let width = header.split(delimiter).count();
        let mut text = format!("# made by a test\n{header}\n");
        for k in 0..rows {
            let cells: Vec<String> = (0..width)
                .map(|j| match Some(j) == time {
                    true => format!("{}", k as f64 * 0.01),
                    false => format!("{}", rng.normal() * 10f64.powi((k % 9) as i32 - 4)),
                })
                .collect();
            text.push_str(&cells.join(&delimiter.to_string()));
            text.push_str(match k % 7 {
                0 => "\r\n",
                3 => "\n\n",
                5 => "\n# between rows\n",
                _ => "\n",
            });
        }
        text
    }

    #[test]
    fn pieces_of_any_size_read_the_rows_of_one_piece() {
        for (header, delimiter, time) in [
            ("t,a,b", ',', Some(0)),
            ("a;b;time;c", ';', Some(2)),
            ("x\ty", '\t', None),
            ("q", ',', None),
        ] {
            for rows in [2, 3, 40, 300] {
                let text = recording(header, delimiter, rows, time);
                let whole = ok(&text).demo;
                let expected = bits(whole.t(), whole.q());
                let body = text.len() - text.find(header).unwrap() - header.len();
                for piece in [1, 2, 5, 16, 100, 1000, 1 << 20] {
                    match in_pieces(&text, piece) {
                        Some((t, q)) => {
                            assert!(body >= 2 * piece, "{header} {rows} {piece}");
                            assert_eq!(bits(&t, &q), expected, "{header} {rows} {piece}");
                        }
                        None => assert!(body < 2 * piece, "{header} {rows} {piece}"),
                    }
                }
            }
        }
    }

    #[test]
    fn a_line_the_pieces_cannot_take_leaves_the_file_to_the_line_by_line_reader() {
        let text = recording("t,a,b", ',', 200, Some(0));
        let lines: Vec<&str> = text.split_inclusive('\n').collect();
        let rows: Vec<usize> = (0..lines.len())
            .filter(|&i| lines[i].starts_with(|c: char| c.is_ascii_digit()))
            .collect();
        for &at in [rows[1], rows[2], rows[rows.len() / 2], rows[rows.len() - 1]].iter() {
            // a time not after the one before, a cell that is not a number, a row with spaces
            for broken in ["0,1,2\n", "5,x,2\n", " 9 , 1 , 2 \n"] {
                let mut bad: Vec<&str> = lines.clone();
                let later = format!("{}{}", lines[at], broken);
                bad[at] = &later;
                let bad = bad.concat();
                for piece in [1, 3, 50, 400] {
                    assert!(in_pieces(&bad, piece).is_none(), "{at} {broken:?} {piece}");
                }
            }
        }
        // end to end: a file large enough for pieces names the line of a time going back at a cut
        let mut big = String::from("t,a\n");
        for k in 0..40_000 {
            big.push_str(&format!("{},{}\n", k, k as f64 * 0.5));
        }
        let middle = big.len() / 2;
        let cut = middle + big[middle..].find('\n').unwrap() + 1;
        let line = big[..cut].matches('\n').count() + 1;
        big.insert_str(cut, "0,1\n");
        let e = fail(&big);
        assert!(
            e.starts_with(&format!("x.csv: line {line}, column 1")),
            "{e}"
        );
        assert!(ok(&big.replacen("0,1\n", "", 1)).demo.frames() == 40_000);
    }

    #[test]
    fn a_file_of_many_rows_has_every_number_bit_for_bit() {
        let mut rng = primos_math::rng::Rng::new(4);
        let mut text = String::from("# a recording\nt,a,b,c\n");
        let mut expected = Vec::new();
        for k in 0..5000 {
            let row: Vec<f64> = (0..3)
                .map(|_| rng.normal() * 10f64.powi((rng.next_u64() % 20) as i32 - 10))
                .collect();
            let cells: Vec<String> = row
                .iter()
                .enumerate()
                .map(|(j, v)| match (k + j) % 3 {
                    0 => format!("{v}"),
                    1 => format!("{v:e}"),
                    _ => format!("{v:.7}"),
                })
                .collect();
            text.push_str(&format!("{},{}\n", k as f64 * 0.01, cells.join(",")));
            if k % 997 == 0 {
                text.push_str("\n# a comment\r\n");
            }
            expected.push(cells);
        }
        let d = ok(&text);
        assert_eq!(d.demo.frames(), 5000);
        for (k, cells) in expected.iter().enumerate() {
            assert_eq!(d.demo.t()[k].to_bits(), (k as f64 * 0.01).to_bits());
            for (j, c) in cells.iter().enumerate() {
                assert_eq!(
                    d.demo.q()[(k, j)].to_bits(),
                    c.parse::<f64>().unwrap().to_bits(),
                    "row {k} column {j}: {c}"
                );
            }
        }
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
