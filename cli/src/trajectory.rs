//! Reading motion: the trajectory CSV (streamed row by row) or the paper's trajectory.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

use rps3_model::{PaperTrajectory, State, STATE_NAMES};

/// The columns a trajectory file must have, in any order.
pub const COLUMNS: [&str; 10] =
    ["t", "z", "beta", "gamma", "zd", "betad", "gammad", "zdd", "betadd", "gammadd"];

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
}

/// A source of rows.
pub enum Source {
    Csv(CsvReader<BufReader<File>>),
    Paper { traj: PaperTrajectory, dt: f64, n: usize, k: usize },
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

    pub fn csv(path: &Path) -> Result<Source, String> {
        let name = path.display().to_string();
        let file = File::open(path).map_err(|e| format!("{name}: cannot read the trajectory: {e}"))?;
        CsvReader::new(name, BufReader::with_capacity(1 << 16, file)).map(Source::Csv)
    }

    /// The next row, `None` at the end; errors name the file, line and column.
    pub fn next_row(&mut self) -> Option<Result<Row, String>> {
        match self {
            Source::Csv(r) => r.next_row(),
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
}

impl<R: BufRead> CsvReader<R> {
    /// Reads and checks the header.
    pub fn new(name: String, mut reader: R) -> Result<CsvReader<R>, String> {
        let mut header = String::new();
        let n = reader.read_line(&mut header).map_err(|e| format!("{name}:1: cannot read: {e}"))?;
        if n == 0 || header.trim().is_empty() {
            return Err(format!(
                "{name}:1: empty file: expected a header line naming the columns {}",
                COLUMNS.join(",")
            ));
        }
        let names: Vec<&str> = header.trim_end_matches(['\n', '\r']).split(',').map(str::trim).collect();
        let mut index = [usize::MAX; 10];
        let mut missing = Vec::new();
        for (k, col) in COLUMNS.iter().enumerate() {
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
            return Err(format!(
                "{name}:1: missing column(s) {} (a trajectory needs {}, in any order)",
                missing.join(", "),
                COLUMNS.join(",")
            ));
        }
        let mut slot = vec![None; names.len()];
        for (k, &i) in index.iter().enumerate() {
            slot[i] = Some(k);
        }
        Ok(CsvReader { name, reader, line: String::new(), line_no: 1, slot })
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
            let text = self.line.trim_end_matches(['\n', '\r']);
            if text.trim().is_empty() {
                continue; // blank lines (e.g. a trailing one) carry no state
            }
            return Some(self.parse(text));
        }
    }

    fn parse(&self, text: &str) -> Result<Row, String> {
        let mut v = [0.0; 10];
        let mut n = 0;
        for (i, cell) in text.split(',').enumerate() {
            n += 1;
            let Some(&Some(k)) = self.slot.get(i) else { continue };
            let cell = cell.trim();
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
