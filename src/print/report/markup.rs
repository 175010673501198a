//! The HTML pieces of the report: escaping, tables, numbers and the UTC date.

use std::fmt::Write as _;
use std::time::{SystemTime, UNIX_EPOCH};

use crate::figure::escape;

/// A number as written in the report's input tables: the shortest text that reads back to
/// the same value, plain between 1e-4 and 1e9, with an exponent outside (`1e-9`).
pub fn number(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if a == 0.0 || (1e-4..1e9).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `number` of an optional value, `none` when absent.
pub fn number_or(x: Option<f64>, none: &str) -> String {
    x.map_or_else(|| none.to_string(), number)
}

/// One cell: its text (escaped when written) and an optional class and tooltip.
#[derive(Clone, Debug, Default)]
pub struct Cell {
    pub text: String,
    pub class: Vec<&'static str>,
    pub title: Option<String>,
}

impl Cell {
    pub fn new(text: impl Into<String>) -> Cell {
        Cell {
            text: text.into(),
            ..Cell::default()
        }
    }

    /// A right-aligned number cell.
    pub fn num(text: impl Into<String>) -> Cell {
        Cell::new(text).class("num")
    }

    pub fn class(mut self, c: &'static str) -> Cell {
        self.class.push(c);
        self
    }

    pub fn title(mut self, t: impl Into<String>) -> Cell {
        self.title = Some(t.into());
        self
    }
}

impl From<&str> for Cell {
    fn from(s: &str) -> Cell {
        Cell::new(s)
    }
}

impl From<String> for Cell {
    fn from(s: String) -> Cell {
        Cell::new(s)
    }
}

/// A row of cells with an optional class.
#[derive(Clone, Debug, Default)]
pub struct Row {
    pub cells: Vec<Cell>,
    pub class: Vec<&'static str>,
}

impl Row {
    pub fn new(cells: Vec<Cell>) -> Row {
        Row {
            cells,
            class: Vec::new(),
        }
    }
}

/// A table: an optional id and caption, a header row and body rows.
#[derive(Clone, Debug, Default)]
pub struct Table {
    pub id: Option<String>,
    pub class: &'static str,
    pub caption: Option<String>,
    pub header: Vec<Cell>,
    pub rows: Vec<Row>,
}

fn attrs(out: &mut String, class: &[&'static str], title: Option<&str>) {
    if !class.is_empty() {
        let _ = write!(out, " class=\"{}\"", class.join(" "));
    }
    if let Some(t) = title {
        let _ = write!(out, " title=\"{}\"", escape(t));
    }
}

impl Table {
    pub fn new(header: Vec<Cell>) -> Table {
        Table {
            header,
            ..Table::default()
        }
    }

    pub fn id(mut self, id: &str) -> Table {
        self.id = Some(id.to_string());
        self
    }

    pub fn push(&mut self, cells: Vec<Cell>) -> &mut Row {
        self.rows.push(Row::new(cells));
        let n = self.rows.len();
        &mut self.rows[n - 1]
    }

    /// The table in a wrapper that scrolls sideways on a narrow screen.
    pub fn write(&self, out: &mut String) {
        out.push_str("<div class=\"table\"><table");
        if let Some(id) = &self.id {
            let _ = write!(out, " id=\"{}\"", escape(id));
        }
        if !self.class.is_empty() {
            let _ = write!(out, " class=\"{}\"", self.class);
        }
        out.push('>');
        if let Some(c) = &self.caption {
            let _ = write!(out, "<caption>{}</caption>", escape(c));
        }
        out.push_str("\n<thead><tr>");
        for h in &self.header {
            out.push_str("<th");
            attrs(out, &h.class, h.title.as_deref());
            let _ = write!(out, ">{}</th>", escape(&h.text));
        }
        out.push_str("</tr></thead>\n<tbody>\n");
        for r in &self.rows {
            out.push_str("<tr");
            attrs(out, &r.class, None);
            out.push('>');
            for c in &r.cells {
                out.push_str("<td");
                attrs(out, &c.class, c.title.as_deref());
                let _ = write!(out, ">{}</td>", escape(&c.text));
            }
            out.push_str("</tr>\n");
        }
        out.push_str("</tbody></table></div>\n");
    }
}

/// `t` in UTC as `2025-05-04 13:07:09 UTC` (the proleptic Gregorian calendar; no leap
/// seconds, as the system clock counts).
pub fn utc(t: SystemTime) -> String {
    let secs = match t.duration_since(UNIX_EPOCH) {
        Ok(d) => d.as_secs() as i64,
        Err(e) => -(e.duration().as_secs() as i64),
    };
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let (y, m, d) = civil_from_days(days);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// Year, month and day of a count of days since 1970-01-01 (H. Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn dates_in_utc() {
        let at = |s: u64| utc(UNIX_EPOCH + Duration::from_secs(s));
        assert_eq!(at(0), "1970-01-01 00:00:00 UTC");
        assert_eq!(at(951_782_400), "2000-02-29 00:00:00 UTC");
        assert_eq!(at(1_709_210_096), "2024-02-29 12:34:56 UTC");
        assert_eq!(at(4_102_444_799), "2099-12-31 23:59:59 UTC");
    }

    #[test]
    fn escaping_and_numbers() {
        assert_eq!(
            escape(r#"<a href="x">Tom & 'Jerry'</a>"#),
            "&lt;a href=&quot;x&quot;&gt;Tom &amp; &#39;Jerry&#39;&lt;/a&gt;"
        );
        assert_eq!(number(150000.0), "150000");
        assert_eq!(number(0.06), "0.06");
        assert_eq!(number(-0.06), "-0.06");
        assert_eq!(number(1e-9), "1e-9");
        assert_eq!(number(0.0), "0");
        assert_eq!(number(1e7), "10000000");
        assert_eq!(number(2.5e10), "2.5e10");
    }
}
