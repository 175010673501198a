//! The CSV machinery: a writer with the shortest round-trip numbers, column descriptions.

use std::io::Write;

/// A CSV writer with number formatting: cells are added one by one, `end` closes a row.
pub struct Csv<W: Write> {
    w: csv::Writer<W>,
    num: NumBuf,
}

impl<W: Write> Csv<W> {
    pub fn new(w: W) -> Csv<W> {
        Csv {
            w: csv::WriterBuilder::new()
                .flexible(true)
                .has_headers(false)
                .quote_style(csv::QuoteStyle::Necessary)
                .from_writer(w),
            num: NumBuf::new(),
        }
    }

    pub fn text(&mut self, s: &str) -> csv::Result<()> {
        self.w.write_field(s)
    }

    /// A number ([`format_num`]); empty for `None` (not computed). A non-finite value is an
    /// error: every number written is a number.
    pub fn num(&mut self, v: Option<f64>) -> csv::Result<()> {
        match v {
            Some(x) if x.is_finite() => {
                let text = self.num.text(x);
                self.w.write_field(text)
            }
            Some(x) => Err(csv::Error::from(std::io::Error::other(format!(
                "a non-finite value ({x}) cannot be written"
            )))),
            None => self.w.write_field(""),
        }
    }

    /// A count or an index, as an integer.
    pub(crate) fn int(&mut self, n: u64) -> csv::Result<()> {
        self.w.write_field(n.to_string())
    }

    pub(crate) fn row_end(&mut self) -> csv::Result<()> {
        self.w.write_record(None::<&[u8]>)
    }

    /// The header row of a table: the names of its columns.
    pub fn columns(&mut self, columns: &[Column]) -> csv::Result<()> {
        self.w.write_record(columns.iter().map(|c| c.name.as_str()))
    }

    /// Flush and give the underlying writer back.
    pub fn into_inner(self) -> std::io::Result<W> {
        self.w.into_inner().map_err(|e| e.into_error())
    }
}

/// The text of a number as every CSV file writes it: the shortest decimal that reads back
/// to the same `f64` (at most 17 significant digits, an exponent below 1e-5 and from 1e16
/// on, e.g. `1.5e-8` and `1e16`), without the `.0` of a whole number (`3`), and `0` for `-0`
/// (the one value whose bits do not come back: `-0` reads as `0`). The digits are `zmij`'s
/// (the shortest round trip, the closest to the value among the shortest).
pub(crate) struct NumBuf {
    digits: zmij::Buffer,
    /// A text with a positive exponent, its `+` dropped.
    plain: [u8; 32],
}

impl NumBuf {
    pub(crate) fn new() -> NumBuf {
        NumBuf {
            digits: zmij::Buffer::new(),
            plain: [0; 32],
        }
    }

    /// The text of `x`, which must be finite.
    pub(crate) fn text(&mut self, x: f64) -> &str {
        if x == 0.0 {
            return "0";
        }
        let NumBuf { digits, plain } = self;
        let text = digits.format_finite(x);
        let text = text.strip_suffix(".0").unwrap_or(text);
        // Only a magnitude from 1e16 on has a positive exponent.
        if x.abs() < 1e16 {
            return text;
        }
        let Some(at) = text.find("e+") else {
            return text;
        };
        let (mantissa, exponent) = (&text.as_bytes()[..=at], &text.as_bytes()[at + 2..]);
        let n = mantissa.len() + exponent.len();
        plain[..mantissa.len()].copy_from_slice(mantissa);
        plain[mantissa.len()..n].copy_from_slice(exponent);
        std::str::from_utf8(&plain[..n]).unwrap_or(text)
    }
}

/// `NumBuf::text` into a new string (`None` for a non-finite value).
pub fn format_num(x: f64) -> Option<String> {
    x.is_finite().then(|| NumBuf::new().text(x).to_string())
}

/// Rows of numbers only, written straight to `w`: the cells joined by commas, each row
/// ended by a line feed, exactly as [`Csv`] writes them (no number needs quotes).
pub struct NumberRows<W: Write> {
    w: W,
    num: NumBuf,
    prefix: Vec<u8>,
    line: Vec<u8>,
}

impl<W: Write> NumberRows<W> {
    /// Every row starts with `prefix` (cells of text, written as the CSV writer writes
    /// them, with their commas).
    pub fn with_prefix(w: W, prefix: Vec<u8>) -> NumberRows<W> {
        NumberRows {
            w,
            num: NumBuf::new(),
            prefix,
            line: Vec::with_capacity(256),
        }
    }

    /// One row of finite numbers (a non-finite one is an error, nothing of the row
    /// written).
    pub fn row(&mut self, values: impl Iterator<Item = f64>) -> std::io::Result<()> {
        self.line.clear();
        self.line.extend_from_slice(&self.prefix);
        for (i, x) in values.enumerate() {
            if !x.is_finite() {
                return Err(std::io::Error::other(format!(
                    "a non-finite value ({x}) cannot be written"
                )));
            }
            if i > 0 {
                self.line.push(b',');
            }
            self.line.extend_from_slice(self.num.text(x).as_bytes());
        }
        self.line.push(b'\n');
        self.w.write_all(&self.line)
    }

    pub fn into_inner(self) -> W {
        self.w
    }
}

/// One column of a CSV table: its header name, its unit and a one-line description.
///
/// `unit` is an SI unit (`m`, `m/s²`, `N·s/m`, …), `1` for a dimensionless number, `count`
/// for an integer count or index, `bool` for `true`/`false` and `text` for a name or a
/// label; a column whose unit changes from row to row says where its unit is (`unit_1`).
/// The names of columns with a unit end in it (`t_s`, `zdd_m_per_s2`, `c_passive_ns_per_m`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Column {
    pub name: String,
    pub unit: &'static str,
    pub description: String,
}

pub(crate) fn col(name: &str, unit: &'static str, description: &str) -> Column {
    Column {
        name: name.to_string(),
        unit,
        description: description.to_string(),
    }
}

/// Render a table into a string; an error (a non-finite number) is the message.
pub(crate) fn render(
    f: impl FnOnce(&mut Csv<&mut Vec<u8>>) -> csv::Result<()>,
) -> Result<String, String> {
    let mut bytes = Vec::new();
    {
        let mut c = Csv::new(&mut bytes);
        f(&mut c).map_err(|e| e.to_string())?;
        c.into_inner().map_err(|e| e.to_string())?;
    }
    String::from_utf8(bytes).map_err(|e| e.to_string())
}

/// A text cell as the CSV files write it (quoted when it holds a separator, a quote or a
/// line break).
pub fn text(s: &str) -> String {
    let mut r = render(|c| {
        c.text(s)?;
        c.row_end()
    })
    .unwrap_or_default();
    r.pop();
    r
}
