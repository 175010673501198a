//! A reader of OpenCRG road files (methods.md §10.5): the header's `$ROAD_CRG` grid and
//! `$KD_Definition` channels, and the data in the four formats — text `LRFI` (single
//! precision, ten characters a value, eight to a line) and `LDFI` (double, twenty, four to
//! a line), binary `KRBI` (big-endian float32) and `KDBI` (big-endian float64), each
//! cross section (one `u`) a record of every channel in the order defined.
//!
//! Stricter than the reference loader where it would guess: a section not closed by a `$`
//! line, a cut-short record, a binary payload shorter than `REFERENCE_LINE_END_U` asks
//! for, or a grid above [`MAX_GRID_VALUES`] is refused with its line. A text
//! field holding `*` (or blank) is a missing value, as is a binary NaN; the profile reader
//! fills short runs of them.

/// Most values of an OpenCRG grid (cross sections × long sections).
pub const MAX_GRID_VALUES: usize = 40_000_000;

/// A refusal with the line (or binary record) it is about.
#[derive(Clone, Debug, PartialEq)]
pub struct ReadError {
    /// "line 17", "record 3 (byte 1 024)", or empty for the file as a whole.
    pub at: String,
    pub message: String,
}

impl ReadError {
    pub(crate) fn at_line(line: usize, message: impl Into<String>) -> ReadError {
        ReadError {
            at: format!("line {line}"),
            message: message.into(),
        }
    }

    pub(crate) fn whole(message: impl Into<String>) -> ReadError {
        ReadError {
            at: String::new(),
            message: message.into(),
        }
    }
}

/// An OpenCRG grid: `z[i·nv + j]` at `u = u0 + i·du` along the reference line and
/// `v[j]` across it (ascending), NaN where missing.
#[derive(Debug)]
pub struct Grid {
    pub format: &'static str,
    pub u0: f64,
    pub du: f64,
    pub nu: usize,
    pub v: Vec<f64>,
    pub z: Vec<f64>,
}

impl Grid {
    /// The long section at lateral position `v` (linear between the two nearest), as
    /// distances from the first cross section and elevations.
    pub fn long_section(&self, v: f64) -> Result<(Vec<f64>, Vec<f64>), String> {
        let nv = self.v.len();
        let (lo, hi) = (self.v[0], self.v[nv - 1]);
        if !(v >= lo - 1e-9 && v <= hi + 1e-9) {
            return Err(format!(
                "v_m = {} is outside the file's long sections, v = {} … {} m",
                crate::project::fields::num(v),
                crate::project::fields::num(lo),
                crate::project::fields::num(hi)
            ));
        }
        let j = self.v.partition_point(|p| *p <= v).clamp(1, nv.max(2) - 1) - 1;
        let (j1, f) = if nv == 1 {
            (0, 0.0)
        } else {
            (
                j + 1,
                ((v - self.v[j]) / (self.v[j + 1] - self.v[j])).clamp(0.0, 1.0),
            )
        };
        let x = (0..self.nu).map(|i| i as f64 * self.du).collect();
        let z = (0..self.nu)
            .map(|i| {
                let a = self.z[i * nv + j];
                let b = self.z[i * nv + j1];
                // On a long section, its value alone.
                if f <= 0.0 {
                    a
                } else if f >= 1.0 {
                    b
                } else {
                    a + f * (b - a)
                }
            })
            .collect();
        Ok((x, z))
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Section {
    None,
    Comment,
    Road,
    Definition,
    Other,
}

enum Column {
    /// A long section: its position (or number) and whether by position.
    Long {
        at: f64,
        by_position: bool,
    },
    Other,
}

/// The next line of `bytes` from `pos` (without its CR/LF) and where the one after starts.
fn next_line(bytes: &[u8], pos: usize) -> (&[u8], usize) {
    let end = bytes[pos..]
        .iter()
        .position(|&b| b == b'\n')
        .map_or(bytes.len(), |i| pos + i);
    let mut line = &bytes[pos..end];
    if let [head @ .., b'\r'] = line {
        line = head;
    }
    (line, (end + 1).min(bytes.len() + 1))
}

/// Parse an OpenCRG file.
pub fn parse(bytes: &[u8]) -> Result<Grid, ReadError> {
    let mut section = Section::None;
    let mut opened = (0usize, String::new());
    let (mut u0, mut end_u, mut du) = (0.0, None, 0.01);
    let (mut v_right, mut v_inc) = (0.0, 0.01);
    let mut format: Option<&'static str> = None;
    let mut columns: Vec<Column> = Vec::new();
    let mut pos = 0;
    let mut line_no = 0;
    loop {
        if pos >= bytes.len() {
            return Err(ReadError::whole(
                "no `$$$$` line ending the header: not an OpenCRG file, or cut short",
            ));
        }
        let (raw, next) = next_line(bytes, pos);
        pos = next;
        line_no += 1;
        if raw.len() > 1024 {
            return Err(ReadError::at_line(
                line_no,
                "a header line longer than 1024 bytes",
            ));
        }
        let text = String::from_utf8_lossy(raw);
        let line = text.trim_start();
        if section == Section::Comment {
            if raw.first() != Some(&b'$') {
                continue;
            }
            section = Section::None;
            // A keyword line ends the comment and opens its own section.
            let upper = line.to_ascii_uppercase();
            if !["$ROAD_CRG", "$CT", "$KD_DEFINITION", "$$$$"]
                .iter()
                .any(|k| upper.starts_with(k))
            {
                continue;
            }
        }
        if line.is_empty() || line.starts_with('*') {
            continue;
        }
        if line.starts_with('$') {
            let tag = line.to_ascii_uppercase();
            let keyword = ["$ROAD_CRG", "$CT", "$KD_DEFINITION"]
                .iter()
                .any(|k| tag.starts_with(k));
            if section != Section::None && keyword {
                return Err(ReadError::at_line(
                    line_no,
                    format!(
                        "{} (line {}) is not closed: a `$` line must end it before {}",
                        opened.1,
                        opened.0,
                        tag.split_whitespace().next().unwrap_or("")
                    ),
                ));
            }
            if section != Section::None {
                if tag.starts_with("$$$$") {
                    return Err(ReadError::at_line(
                        line_no,
                        format!(
                            "the header ends while {} (line {}) is open: close it with a `$` line",
                            opened.1, opened.0
                        ),
                    ));
                }
                section = Section::None;
                continue;
            }
            let name = tag.split_whitespace().next().unwrap_or("").to_string();
            section = if tag.starts_with("$$$$") {
                break;
            } else if tag.starts_with("$ROAD_CRG_FILE") {
                return Err(ReadError::at_line(
                    line_no,
                    "`$ROAD_CRG_FILE` (a file included by reference) is not read: give the \
                     file with its data",
                ));
            } else if tag.starts_with("$ROAD_CRG_") {
                Section::Other
            } else if tag.starts_with("$ROAD_CRG") {
                Section::Road
            } else if tag.starts_with("$CT") {
                Section::Comment
            } else if tag.starts_with("$KD_DEFINITION") {
                Section::Definition
            } else {
                Section::Other
            };
            opened = (line_no, name);
            continue;
        }
        let body = line.split('!').next().unwrap_or("").trim();
        match section {
            Section::Road => {
                let Some((key, value)) = body.split_once('=') else {
                    return Err(ReadError::at_line(
                        line_no,
                        format!("`{body}` is not KEY = value"),
                    ));
                };
                let key = key.trim().to_ascii_uppercase();
                let number = || -> Result<f64, ReadError> {
                    let v = value.trim();
                    v.parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| {
                            ReadError::at_line(line_no, format!("{key} = {v:?} is not a number"))
                        })
                };
                match key.as_str() {
                    "REFERENCE_LINE_START_U" => u0 = number()?,
                    "REFERENCE_LINE_END_U" => end_u = Some(number()?),
                    "REFERENCE_LINE_INCREMENT" => du = number()?,
                    "LONG_SECTION_V_RIGHT" => v_right = number()?,
                    "LONG_SECTION_V_INCREMENT" => v_inc = number()?,
                    _ => {}
                }
            }
            Section::Definition => {
                let upper = body.to_ascii_uppercase();
                if let Some(code) = upper.strip_prefix("#:") {
                    let code = code.trim();
                    format = Some(match code {
                        "LRFI" => "LRFI",
                        "LDFI" => "LDFI",
                        "KRBI" => "KRBI",
                        "KDBI" => "KDBI",
                        _ => {
                            return Err(ReadError::at_line(
                                line_no,
                                format!("data format `{code}`: LRFI, LDFI, KRBI or KDBI are read"),
                            ));
                        }
                    });
                } else if upper.starts_with("D:") {
                    columns.push(define(&body[2..]).map_err(|m| ReadError::at_line(line_no, m))?);
                }
            }
            _ => {}
        }
    }
    let format = format.ok_or_else(|| {
        ReadError::whole("no data format line (`#:KRBI`, `#:LRFI`, …) in `$KD_Definition`")
    })?;
    if du.is_nan()
        || !(crate::project::limits::MIN_PROFILE_SPACING_M
            ..=crate::project::limits::MAX_PROFILE_SPACING_M)
            .contains(&du)
    {
        return Err(ReadError::whole(format!(
            "REFERENCE_LINE_INCREMENT = {du} m: the cross sections must be {} to {} m apart",
            crate::project::limits::MIN_PROFILE_SPACING_M,
            crate::project::limits::MAX_PROFILE_SPACING_M
        )));
    }
    // The long sections, ascending in v, and the column each is read from.
    let mut longs: Vec<(f64, usize)> = Vec::new();
    let mut by_position = None;
    for (c, col) in columns.iter().enumerate() {
        if let Column::Long { at, by_position: p } = col {
            if by_position.is_some_and(|b| b != *p) {
                return Err(ReadError::whole(
                    "the long sections mix `at v = …` positions and numbers",
                ));
            }
            by_position = Some(*p);
            longs.push((*at, c));
        }
    }
    if longs.is_empty() {
        return Err(ReadError::whole(
            "no `D:long section` channel in `$KD_Definition`",
        ));
    }
    if by_position == Some(false) {
        for (i, l) in longs.iter_mut().enumerate() {
            if l.0 != (i + 1) as f64 {
                return Err(ReadError::whole(
                    "numbered long sections must run 1, 2, 3, … in order",
                ));
            }
            l.0 = v_right + i as f64 * v_inc;
        }
    }
    longs.sort_by(|a, b| a.0.total_cmp(&b.0));
    if longs.windows(2).any(|w| w[1].0 - w[0].0 < 1e-6) {
        return Err(ReadError::whole("two long sections less than 1e-6 m apart"));
    }
    let nc = columns.len();
    let text = format.ends_with("FI");
    let wide = format == "LDFI" || format == "KDBI";
    let mut z: Vec<f64> = Vec::new();
    let nu = if text {
        let (width, per_line) = if wide { (20, 4) } else { (10, 8) };
        let lines_per_row = nc.div_ceil(per_line);
        let mut rows = 0;
        let mut row = Vec::with_capacity(nc);
        let mut row_line = 0;
        while pos < bytes.len() {
            let (raw, next) = next_line(bytes, pos);
            pos = next;
            line_no += 1;
            if row.is_empty() {
                row_line = line_no;
                // Blank lines between records (a missing value is written with `*`).
                if raw.iter().all(|b| b.is_ascii_whitespace()) {
                    continue;
                }
            }
            let want = (nc - row.len()).min(per_line);
            if raw.len() > want * width
                && !raw[want * width..].iter().all(|b| b.is_ascii_whitespace())
            {
                return Err(ReadError::at_line(
                    line_no,
                    format!(
                        "more than the {want} value(s) of {width} characters the record has on \
                         this line"
                    ),
                ));
            }
            if raw.len() <= (want - 1) * width {
                return Err(ReadError::at_line(
                    line_no,
                    format!(
                        "{} character(s): the line holds {want} value(s) of {width} characters",
                        raw.len()
                    ),
                ));
            }
            for k in 0..want {
                let field = raw
                    .get(k * width..((k + 1) * width).min(raw.len()))
                    .unwrap_or(&[]);
                row.push(field_value(field).map_err(|m| {
                    ReadError::at_line(line_no, format!("value {} of the record: {m}", k + 1))
                })?);
            }
            if row.len() == nc {
                if (rows + 1) * longs.len() > MAX_GRID_VALUES {
                    return Err(ReadError::at_line(
                        line_no,
                        format!("more than {MAX_GRID_VALUES} grid values, the most read"),
                    ));
                }
                z.extend(longs.iter().map(|&(_, c)| row[c]));
                row.clear();
                rows += 1;
            } else if pos >= bytes.len() {
                return Err(ReadError::at_line(
                    row_line,
                    format!(
                        "the last record is cut short: {} of its {nc} values ({} line(s) of a \
                         record)",
                        row.len(),
                        lines_per_row
                    ),
                ));
            }
        }
        rows
    } else {
        let Some(end_u) = end_u else {
            return Err(ReadError::whole(
                "REFERENCE_LINE_END_U is needed to read binary data (it gives the number of \
                 cross sections)",
            ));
        };
        let steps = (end_u - u0) / du + 0.5;
        if !(steps >= 0.0 && steps.is_finite()) {
            return Err(ReadError::whole(format!(
                "REFERENCE_LINE_END_U = {end_u} is before REFERENCE_LINE_START_U = {u0}"
            )));
        }
        if (steps.floor() + 1.0) * nc as f64 > MAX_GRID_VALUES as f64 {
            return Err(ReadError::whole(format!(
                "the header claims {} cross sections of {nc} channels, more than the \
                 {MAX_GRID_VALUES} grid values read",
                steps.floor() + 1.0
            )));
        }
        let nu = steps as usize + 1;
        let size = if wide { 8 } else { 4 };
        let record = nc * size;
        let payload = &bytes[pos.min(bytes.len())..];
        let have = payload.len() / record;
        if have < nu {
            return Err(ReadError {
                at: format!("record {} (byte {})", have + 1, pos + have * record),
                message: format!(
                    "the data holds {have} complete record(s); REFERENCE_LINE_END_U asks for {nu}"
                ),
            });
        }
        let value = |b: &[u8]| -> f64 {
            if wide {
                f64::from_be_bytes(b.try_into().unwrap_or([0; 8]))
            } else {
                f32::from_be_bytes(b.try_into().unwrap_or([0; 4])) as f64
            }
        };
        // Written little-endian, the values read big-endian are not elevations while read
        // the other way they would be.
        let plausible = |v: f64| v == 0.0 || (v.abs() > 1e-7 && v.abs() < 1e4);
        let swapped = |b: &[u8]| -> f64 {
            let mut r = b.to_vec();
            r.reverse();
            value(&r)
        };
        let sample = &payload[..(nu * record).min(4000 * size)];
        let share = |f: &dyn Fn(&[u8]) -> f64| {
            let values: Vec<f64> = sample
                .chunks_exact(size)
                .map(f)
                .filter(|v| !v.is_nan())
                .collect();
            values.iter().filter(|v| plausible(**v)).count() as f64 / values.len().max(1) as f64
        };
        if share(&value) < 0.5 && share(&swapped) > 0.9 {
            return Err(ReadError::whole(
                "the values are not elevations as big-endian numbers, and would be as                  little-endian ones: OpenCRG binary data is big-endian (the file was written                  the other way round)",
            ));
        }
        for i in 0..nu {
            let r = &payload[i * record..(i + 1) * record];
            z.extend(
                longs
                    .iter()
                    .map(|&(_, c)| value(&r[c * size..(c + 1) * size])),
            );
        }
        // What follows the records can only be NaN padding, whole values of it.
        let rest = &payload[nu * record..];
        if !rest.len().is_multiple_of(size) {
            return Err(ReadError {
                at: format!("byte {}", pos + nu * record + rest.len() / size * size),
                message: format!(
                    "{} stray byte(s) after the records: the data must end in whole values",
                    rest.len() % size
                ),
            });
        }
        if let Some(k) = rest.chunks_exact(size).position(|b| !value(b).is_nan()) {
            return Err(ReadError {
                at: format!("byte {}", pos + nu * record + k * size),
                message: format!(
                    "values after the {nu} records REFERENCE_LINE_END_U gives (only NaN \
                     padding may follow)"
                ),
            });
        }
        nu
    };
    if nu < 2 {
        return Err(ReadError::whole(format!(
            "{nu} cross section(s); a profile needs at least two"
        )));
    }
    if let Some(k) = z.iter().position(|v| v.is_finite() && v.abs() > 1e4) {
        return Err(ReadError::whole(format!(
            "an elevation of {:e} m (cross section {}): not a road{}",
            z[k],
            k / longs.len() + 1,
            if text {
                ""
            } else {
                " (binary OpenCRG data is big-endian; was it written little-endian?)"
            }
        )));
    }
    Ok(Grid {
        format,
        u0,
        du,
        nu,
        v: longs.iter().map(|l| l.0).collect(),
        z,
    })
}

/// One `D:` channel definition: a long section, or another channel (it takes a column).
fn define(body: &str) -> Result<Column, String> {
    let body = body.split('!').next().unwrap_or("");
    let lower = body.to_ascii_lowercase();
    let Some(i) = lower.find("long section") else {
        return Ok(Column::Other);
    };
    let rest = &lower[i + "long section".len()..];
    let (by_position, number) = match rest.find("at v") {
        Some(j) => {
            let eq = rest[j..]
                .find('=')
                .ok_or("a long section `at v` needs `= position`")?;
            (true, &rest[j + eq + 1..])
        }
        None => (false, rest),
    };
    let (value, unit) = number
        .split_once(',')
        .ok_or("a long section needs its unit (`,m`)")?;
    if unit.trim() != "m" {
        return Err(format!("a long section's unit is m, not `{}`", unit.trim()));
    }
    let at: f64 = value.trim().parse().map_err(|_| {
        format!(
            "`{}` is not a long section's number or position",
            value.trim()
        )
    })?;
    Ok(Column::Long { at, by_position })
}

/// A fixed-width text field: a number (a Fortran `D` exponent read as `E`), or missing
/// (NaN) when it holds `*` or nothing.
fn field_value(field: &[u8]) -> Result<f64, String> {
    let text = String::from_utf8_lossy(field);
    let t = text.trim();
    if t.is_empty() || t.contains('*') {
        return Ok(f64::NAN);
    }
    let t = t.replace(['D', 'd'], "E");
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("`{}` is not a number", text.trim())),
    }
}
