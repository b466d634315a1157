//! Reading motion: the trajectory CSV (streamed row by row) or the paper's trajectory.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

use rps3_model::{PaperTrajectory, State, STATE_NAMES};

use crate::spline::{self, Derive};

/// The columns a trajectory file must have, in any order.
pub const COLUMNS: [&str; 10] =
    ["t", "z", "beta", "gamma", "zd", "betad", "gammad", "zdd", "betadd", "gammadd"];

/// How the cells of a CSV file are written: the delimiter and the decimal mark. A UTF-8
/// byte-order mark and CRLF line ends are accepted with any format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CsvFormat {
    pub delimiter: char,
    /// Numbers use a decimal comma (`0,516`), as spreadsheets in many locales write them.
    pub decimal_comma: bool,
}

impl Default for CsvFormat {
    fn default() -> Self {
        CsvFormat { delimiter: ',', decimal_comma: false }
    }
}

impl CsvFormat {
    /// Checks the combination given on the command line.
    pub fn new(delimiter: char, decimal_comma: bool) -> Result<CsvFormat, String> {
        if decimal_comma && delimiter == ',' {
            return Err("--decimal-comma needs a --delimiter other than ',' (spreadsheets that write                         decimal commas separate cells with ';')"
                .into());
        }
        if matches!(delimiter, '.' | '-' | '+' | 'e' | 'E' | 'i' | 'n' | 'f' | ' ' | '\n' | '\r' | '"') || delimiter.is_ascii_digit() {
            return Err(format!("--delimiter {delimiter:?}: a character that cannot appear in a number or end a line"));
        }
        Ok(CsvFormat { delimiter, decimal_comma })
    }
}

/// Which columns a reader needs: the full state, or the positions only (for `--derive`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Columns {
    Full,
    Positions,
}

impl Columns {
    fn names(self) -> &'static [&'static str] {
        match self {
            Columns::Full => &COLUMNS,
            Columns::Positions => &COLUMNS[..4],
        }
    }
}

/// One row of motion and where it came from (for messages).
pub struct Row {
    pub t: f64,
    pub state: State,
    /// `file:line` or `paper trajectory, t = ... s`.
    pub origin: Origin,
}

#[derive(Clone, Copy)]
pub enum Origin {
    Line(usize),
    PaperTime(f64),
    /// A sample of a motion file's moves at this time.
    MotionTime(f64),
}

impl Origin {
    /// The message of an engine's refusal of the row at time `t` from source `name`.
    pub fn message(&self, name: &str, t: f64, e: &dyn std::fmt::Display) -> String {
        match self {
            Origin::Line(n) => format!("{name}:{n}: t = {t} s: {e}"),
            Origin::PaperTime(t) => format!("paper trajectory at t = {t} s: {e}"),
            Origin::MotionTime(t) => format!("{name}: the move at t = {t} s: {e}"),
        }
    }
}

/// A source of rows.
pub enum Source {
    Csv(CsvReader<BufReader<File>>),
    Paper { traj: PaperTrajectory, dt: f64, n: usize, k: usize },
    /// Rows computed up front (positions with derived rates, sampled moves).
    Rows(std::vec::IntoIter<Row>),
}

impl Source {
    pub fn paper(t_end: f64, dt: f64) -> Result<Source, String> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(format!("--dt {dt}: expected a positive number of seconds"));
        }
        if !(t_end.is_finite() && t_end >= 0.0) {
            return Err(format!("--t-end {t_end}: expected a non-negative number of seconds"));
        }
        let steps = (t_end / dt).round();
        if steps > 1e9 {
            return Err(format!("--t-end {t_end} with --dt {dt} makes {steps} rows: at most 1e9"));
        }
        Ok(Source::Paper { traj: PaperTrajectory::default(), dt, n: steps as usize + 1, k: 0 })
    }

    pub fn csv(path: &Path, format: CsvFormat) -> Result<Source, String> {
        let name = path.display().to_string();
        let file = File::open(path).map_err(|e| format!("{name}: cannot read the trajectory: {e}"))?;
        CsvReader::with_format(name, BufReader::with_capacity(1 << 16, file), format, Columns::Full).map(Source::Csv)
    }

    /// A positions-only CSV (`t,z,beta,gamma`; other columns ignored): the whole file is read,
    /// a spline of `kind` is fitted through each coordinate against t, and the velocities and
    /// accelerations are its exact derivatives at the rows. Rows must be strictly increasing
    /// in t.
    // NaN must fail the ordering test: written as a negation on purpose.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn csv_derived(path: &Path, format: CsvFormat, kind: Derive) -> Result<Source, String> {
        let name = path.display().to_string();
        let file = File::open(path).map_err(|e| format!("{name}: cannot read the trajectory: {e}"))?;
        let mut reader =
            CsvReader::with_format(name.clone(), BufReader::with_capacity(1 << 16, file), format, Columns::Positions)?;
        let mut rows: Vec<Row> = Vec::new();
        while let Some(row) = reader.next_row() {
            let row = row?;
            if let Some(prev) = rows.last() {
                if !(row.t > prev.t) {
                    let (Origin::Line(n), Origin::Line(m)) = (row.origin, prev.origin) else { unreachable!() };
                    return Err(format!(
                        "{name}:{n}: t = {} is not after t = {} of line {m}: --derive needs rows strictly increasing in t",
                        row.t, prev.t
                    ));
                }
            }
            rows.push(row);
        }
        if rows.len() < kind.min_knots() {
            return Err(format!(
                "{name}: {} row(s): --derive {} needs at least {} rows",
                rows.len(),
                match kind {
                    Derive::Cubic => "cubic",
                    Derive::Quintic => "quintic",
                },
                kind.min_knots()
            ));
        }
        let t: Vec<f64> = rows.iter().map(|r| r.t).collect();
        for k in 0..3 {
            let y: Vec<f64> = rows.iter().map(|r| r.state.q[k]).collect();
            let (d, s) = spline::derivatives(kind, &t, &y);
            for (i, row) in rows.iter_mut().enumerate() {
                row.state.qd[k] = d[i];
                row.state.qdd[k] = s[i];
            }
        }
        Ok(Source::Rows(rows.into_iter()))
    }

    /// The next row, `None` at the end; errors name the file, line and column.
    pub fn next_row(&mut self) -> Option<Result<Row, String>> {
        match self {
            Source::Csv(r) => r.next_row(),
            Source::Rows(rows) => rows.next().map(Ok),
            Source::Paper { traj, dt, n, k } => {
                if *k == *n {
                    return None;
                }
                let t = *k as f64 * *dt;
                *k += 1;
                Some(Ok(Row { t, state: traj.state(t), origin: Origin::PaperTime(t) }))
            }
        }
    }
}

/// A streaming reader of trajectory rows; `name` labels messages.
pub struct CsvReader<R> {
    name: String,
    reader: R,
    line: String,
    line_no: usize,
    /// For each column of the file, its index in COLUMNS (other columns are ignored).
    slot: Vec<Option<usize>>,
    format: CsvFormat,
    /// The decimal-comma cell, rewritten with a point.
    cell: String,
}

impl<R: BufRead> CsvReader<R> {
    /// Reads and checks the header of a comma-separated file with every state column.
    pub fn new(name: String, reader: R) -> Result<CsvReader<R>, String> {
        CsvReader::with_format(name, reader, CsvFormat::default(), Columns::Full)
    }

    /// Reads and checks the header; `columns` says which columns must be there.
    pub fn with_format(name: String, mut reader: R, format: CsvFormat, columns: Columns) -> Result<CsvReader<R>, String> {
        let wanted = columns.names();
        let mut header = String::new();
        let n = reader.read_line(&mut header).map_err(|e| format!("{name}:1: cannot read: {e}"))?;
        // A spreadsheet's "CSV UTF-8" starts with a byte-order mark.
        let header = header.strip_prefix('\u{feff}').unwrap_or(&header);
        if n == 0 || header.trim().is_empty() {
            return Err(format!(
                "{name}:1: empty file: expected a header line naming the columns {}",
                wanted.join(",")
            ));
        }
        let line = header.trim_end_matches(['\n', '\r']);
        let names: Vec<&str> = line.split(format.delimiter).map(str::trim).collect();
        if names.len() == 1 && format.delimiter != ';' && line.split(';').count() >= wanted.len() {
            return Err(format!(
                "{name}:1: the header has no {:?} but splits on ';': for a file written with ';' \
                 between cells use --delimiter ';' (and --decimal-comma if its numbers look like 0,516)",
                format.delimiter
            ));
        }
        let mut index = [usize::MAX; 10];
        let mut missing = Vec::new();
        for (k, col) in wanted.iter().enumerate() {
            let found: Vec<usize> =
                names.iter().enumerate().filter(|(_, n)| *n == col).map(|(i, _)| i).collect();
            match found.as_slice() {
                [i] => index[k] = *i,
                [] => missing.push(*col),
                [first, second, ..] => {
                    return Err(format!(
                        "{name}:1: column '{col}' appears twice (columns {} and {})",
                        first + 1,
                        second + 1
                    ))
                }
            }
        }
        if !missing.is_empty() {
            let positions_only = missing.iter().all(|m| !COLUMNS[..4].contains(m));
            let hint = if columns == Columns::Full && positions_only {
                "; for a file of positions only, --derive cubic|quintic fits a spline through \
                 t,z,beta,gamma and takes the rates from it"
                    .to_string()
            } else {
                String::new()
            };
            return Err(format!(
                "{name}:1: missing column(s) {} (a trajectory needs {}, in any order{hint})",
                missing.join(", "),
                wanted.join(",")
            ));
        }
        let mut slot = vec![None; names.len()];
        for (k, &i) in index.iter().enumerate().take(wanted.len()) {
            slot[i] = Some(k);
        }
        Ok(CsvReader { name, reader, line: String::new(), line_no: 1, slot, format, cell: String::new() })
    }

    /// The next row, `None` at the end.
    pub fn next_row(&mut self) -> Option<Result<Row, String>> {
        loop {
            self.line.clear();
            self.line_no += 1;
            match self.reader.read_line(&mut self.line) {
                Ok(0) => return None,
                Ok(_) => {}
                Err(e) => return Some(Err(format!("{}:{}: cannot read: {e}", self.name, self.line_no))),
            }
            let line = std::mem::take(&mut self.line);
            let text = line.trim_end_matches(['\n', '\r']);
            if text.trim().is_empty() {
                self.line = line;
                continue; // blank lines (e.g. a trailing one) carry no state
            }
            let row = self.parse(text);
            self.line = line;
            return Some(row);
        }
    }

    fn parse(&mut self, text: &str) -> Result<Row, String> {
        let mut v = [0.0; 10];
        let mut n = 0;
        for (i, cell) in text.split(self.format.delimiter).enumerate() {
            n += 1;
            let Some(&Some(k)) = self.slot.get(i) else { continue };
            let mut cell = cell.trim();
            if self.format.decimal_comma && cell.contains(',') {
                self.cell.clear();
                self.cell.extend(cell.chars().map(|c| if c == ',' { '.' } else { c }));
                cell = &self.cell;
            }
            let x: f64 = cell.parse().map_err(|_| {
                format!("{}:{}: column {} ({}): {cell:?} is not a number", self.name, self.line_no, i + 1, COLUMNS[k])
            })?;
            if !x.is_finite() {
                return Err(format!(
                    "{}:{}: column {} ({}): {cell} is not finite",
                    self.name,
                    self.line_no,
                    i + 1,
                    COLUMNS[k]
                ));
            }
            v[k] = x;
        }
        if n != self.slot.len() {
            return Err(format!(
                "{}:{}: {n} cells, expected {} (as in the header)",
                self.name,
                self.line_no,
                self.slot.len()
            ));
        }
        let state = State::from_array(v[1..].try_into().expect("nine state values"));
        debug_assert_eq!(&COLUMNS[1..], &STATE_NAMES);
        Ok(Row { t: v[0], state, origin: Origin::Line(self.line_no) })
    }
}
