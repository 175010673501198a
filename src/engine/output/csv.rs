//! The CSV machinery: a writer with the shortest round-trip numbers, column descriptions.

use std::io::Write;

/// A CSV writer with number formatting: cells are added one by one, `end` closes a row.
pub struct Csv<W: Write> {
    w: csv::Writer<W>,
    num: ryu::Buffer,
}

impl<W: Write> Csv<W> {
    pub fn new(w: W) -> Csv<W> {
        Csv::with_quoting(w, csv::QuoteStyle::Necessary)
    }

    /// Rows of numbers only: no field can need quotes, so none is looked for.
    pub(crate) fn numbers_only(w: W) -> Csv<W> {
        Csv::with_quoting(w, csv::QuoteStyle::Never)
    }

    fn with_quoting(w: W, quote: csv::QuoteStyle) -> Csv<W> {
        Csv {
            w: csv::WriterBuilder::new()
                .flexible(true)
                .has_headers(false)
                .quote_style(quote)
                .from_writer(w),
            num: ryu::Buffer::new(),
        }
    }

    pub fn text(&mut self, s: &str) -> csv::Result<()> {
        self.w.write_field(s)
    }

    /// A number ([`num_text`]); empty for `None` (not computed). A non-finite value is an
    /// error: every number written is a number.
    pub fn num(&mut self, v: Option<f64>) -> csv::Result<()> {
        match v {
            Some(x) if x.is_finite() => {
                let text = num_text(&mut self.num, x);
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
/// to the same `f64` (`ryu`: at most 17 significant digits, an exponent below 1e-5 and from
/// 1e16 on, e.g. `1.5e-8`), without the `.0` of a whole number (`3`), and `0` for `-0`
/// (the one value whose bits do not come back: `-0` reads as `0`). `x` must be finite.
pub(crate) fn num_text(buf: &mut ryu::Buffer, x: f64) -> &str {
    if x == 0.0 {
        return "0";
    }
    let text = buf.format_finite(x);
    text.strip_suffix(".0").unwrap_or(text)
}

/// [`num_text`] into a new string (`None` for a non-finite value).
pub fn format_num(x: f64) -> Option<String> {
    x.is_finite()
        .then(|| num_text(&mut ryu::Buffer::new(), x).to_string())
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
