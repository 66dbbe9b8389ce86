//! The one formatting of every table the tool writes: the key figures on the
//! terminal and in report.md, the comparison with the paper, the sweep's and
//! the study's report.md, bench.md, jitter.md and fault.md.
//!
//! - A number has three significant figures, and whole numbers from 1000 up
//!   (`0.960`, `1.10`, `76.9`, `1746`); below 0.001 it is written with an
//!   exponent (`3.10e-7`), and below 1e-9 as `0` (the rounding noise of a
//!   zero, such as the holding power of a link at rotation 0).
//! - `-` stands for a figure that does not apply (the passive car has no
//!   drive, so no electric power) or that the run did not reach.
//! - A `|` inside a cell is escaped (`max \|E_err\| (J)`), so every row
//!   keeps the header's columns.

use std::fmt::Write;

/// The cell of a figure that does not apply or was not reached.
pub const NONE: &str = "-";

/// `v` to three significant figures (whole numbers from 1000 up, `0` below
/// 1e-9); `-` for a figure that is not finite (NaN: a phase the run did not
/// reach).
pub fn num(v: f64) -> String {
    if !v.is_finite() {
        return NONE.into();
    }
    let a = v.abs();
    if a < 1e-9 {
        return "0".into();
    }
    if a >= 1000.0 {
        return format!("{v:.0}");
    }
    if a < 1e-3 {
        return format!("{v:.2e}");
    }
    let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

/// `num(v)`, or `-` where the figure does not apply.
pub fn num_if(applies: bool, v: f64) -> String {
    if applies {
        num(v)
    } else {
        NONE.into()
    }
}

/// A cell's text with every `|` escaped (an already escaped one is kept).
pub fn escape(cell: &str) -> String {
    let mut s = String::with_capacity(cell.len());
    let mut prev = '\0';
    for ch in cell.chars() {
        if ch == '|' && prev != '\\' {
            s.push('\\');
        }
        s.push(ch);
        prev = ch;
    }
    s
}

/// A Markdown table: a header and rows of the header's width.
#[derive(Debug, Clone)]
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    pub fn new<S: AsRef<str>>(header: &[S]) -> Table {
        Table { header: header.iter().map(|h| h.as_ref().to_string()).collect(), rows: Vec::new() }
    }

    /// Appends a row. A row shorter than the header is completed with `-`
    /// (a run that did not run has no figures); a longer one is a bug.
    pub fn row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) -> &mut Table {
        let mut cells: Vec<String> = cells.into_iter().map(Into::into).collect();
        assert!(cells.len() <= self.header.len(), "a table row of {} cells under a header of {}: {cells:?}", cells.len(), self.header.len());
        cells.resize(self.header.len(), NONE.into());
        self.rows.push(cells);
        self
    }

    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let line = |s: &mut String, cells: &[String]| {
            s.push('|');
            for c in cells {
                let c = escape(c);
                if c.is_empty() {
                    s.push_str(" |");
                } else {
                    let _ = write!(s, " {c} |");
                }
            }
            s.push('\n');
        };
        line(&mut s, &self.header);
        s.push('|');
        for _ in &self.header {
            s.push_str("---|");
        }
        s.push('\n');
        for r in &self.rows {
            line(&mut s, r);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_three_significant_figures() {
        let cases = [
            (0.96, "0.960"),
            (1.1, "1.10"),
            (-0.637, "-0.637"),
            (76.89, "76.9"),
            (709.8, "710"),
            (1746.4, "1746"),
            (709_812.0, "709812"),
            (0.0133, "0.0133"),
            (3.1e-7, "3.10e-7"),
            (1.37e-15, "0"),
            (-5.0e-23, "0"),
            (0.0, "0"),
            (f64::NAN, "-"),
        ];
        for (v, s) in cases {
            assert_eq!(num(v), s, "{v}");
        }
        assert_eq!(num_if(false, 12.0), "-");
    }

    #[test]
    fn pipes_are_escaped_and_short_rows_completed() {
        let mut t = Table::new(&["", "passive", "savgs"]);
        t.row(["max |E_err| (J)", "0.000", "0.500"]).row(["not run"]);
        let md = t.markdown();
        assert_eq!(md, "| | passive | savgs |\n|---|---|---|\n| max \\|E_err\\| (J) | 0.000 | 0.500 |\n| not run | - | - |\n");
        assert_eq!(escape("a \\| b | c"), "a \\| b \\| c");
    }
}
