//! A minimal reader for the numeric CSV files of this project (one header line, then rows
//! of numbers), with errors that name the file, line and column.

use std::path::Path;

#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    pub fn parse(text: &str, name: &str) -> Result<Table, String> {
        let mut lines = text.lines().enumerate();
        let (_, head) = lines
            .next()
            .ok_or_else(|| format!("{name}: empty file, expected a header line"))?;
        let header: Vec<String> = head.split(',').map(str::to_string).collect();
        let mut rows = Vec::new();
        for (i, line) in lines {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != header.len() {
                return Err(format!(
                    "{name}:{}: {} cells, expected {} (the header's columns)",
                    i + 1,
                    cells.len(),
                    header.len()
                ));
            }
            let row = cells
                .iter()
                .enumerate()
                .map(|(c, s)| {
                    s.parse::<f64>().map_err(|_| {
                        format!(
                            "{name}:{}:{}: {s:?} in column {}: expected a number",
                            i + 1,
                            c + 1,
                            header[c]
                        )
                    })
                })
                .collect::<Result<Vec<f64>, String>>()?;
            rows.push(row);
        }
        Ok(Table { header, rows })
    }

    pub fn read(path: &Path) -> Result<Table, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        Table::parse(&text, &path.display().to_string())
    }

    /// The largest magnitude in column `c` (the scale used by [`close`]).
    pub fn column_scale(&self, c: usize) -> f64 {
        self.rows.iter().fold(0.0f64, |m, r| m.max(r[c].abs()))
    }
}

/// The comparison used for golden values, here and in the C harness (tests/c/harness.c):
/// relative `rtol` to the expected value, but never tighter than `rtol` times a thousandth of
/// the column's largest magnitude, so that values that are zero or cross zero are compared
/// at the precision their column is computed with rather than demanding exact zeros.
pub fn close(got: f64, want: f64, rtol: f64, column_scale: f64) -> bool {
    (got - want).abs() <= rtol * want.abs().max(1e-3 * column_scale)
}
