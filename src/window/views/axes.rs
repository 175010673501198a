//! Axis helpers shared by the plots: a log-frequency axis (egui_plot has none: the plots
//! draw `log10(f)` with decade grid lines and frequency labels) and 1-2-5 linear ticks. Long
//! series are thinned by the figure's own `figure::thin`, which both painters use.

use egui_plot::{GridInput, GridMark};

/// Decade lines, plus minor lines at 2..9 of each decade, in `log10(f)` coordinates.
pub fn log_grid(input: GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || hi - lo > 30.0 {
        return Vec::new();
    }
    let mut marks = Vec::new();
    let show_minor = input.base_step_size < 0.2;
    for d in (lo.floor() as i64)..=(hi.ceil() as i64) {
        let d = d as f64;
        if d >= lo && d <= hi {
            marks.push(GridMark {
                value: d,
                step_size: 1.0,
            });
        }
        if show_minor {
            for k in 2..=9 {
                let v = d + (k as f64).log10();
                if v >= lo && v <= hi {
                    marks.push(GridMark {
                        value: v,
                        step_size: 0.1,
                    });
                }
            }
        }
    }
    marks
}

/// Linear axis marks on a 1-2-5 sequence, about six labelled steps across the view
/// (egui_plot's default decade spacer can leave a plot with a single labelled line).
pub fn nice_grid(input: GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    let span = hi - lo;
    if !(lo.is_finite() && hi.is_finite()) || span <= 0.0 {
        return Vec::new();
    }
    let step = nice_step(span);
    let minor = step / 5.0;
    let mut marks = Vec::new();
    let first = (lo / minor).ceil() as i64;
    let last = (hi / minor).floor() as i64;
    if last - first > 400 {
        return marks;
    }
    for k in first..=last {
        let v = k as f64 * minor;
        let major = (k % 5) == 0;
        marks.push(GridMark {
            value: v,
            step_size: if major { step } else { minor },
        });
    }
    marks
}

use suspension_print::figure::ticks::{format_hz, nice_step};

/// Tick label of a `nice_grid` mark: only the major steps get one, with the decimals the
/// step needs.
pub fn nice_tick(mark: GridMark, range: &std::ops::RangeInclusive<f64>) -> String {
    let span = range.end() - range.start();
    if !(span.is_finite() && span > 0.0) {
        return String::new();
    }
    let step = nice_step(span);
    let k = mark.value / step;
    if (k - k.round()).abs() > 1e-6 {
        return String::new();
    }
    suspension_print::figure::ticks::linear_label(mark.value, step)
}

/// Tick labels: every decade; 2 and 5 of each decade when zoomed in to a decade or two.
pub fn log_tick(mark: GridMark, range: &std::ops::RangeInclusive<f64>) -> String {
    let v = mark.value;
    let frac = v - v.floor();
    let narrow = range.end() - range.start() < suspension_print::figure::ticks::NARROW_DECADES;
    let is_decade = frac.abs() < 1e-9 || (1.0 - frac).abs() < 1e-9;
    let is_2_5 = (frac - 2f64.log10()).abs() < 1e-9 || (frac - 5f64.log10()).abs() < 1e-9;
    if is_decade || (narrow && is_2_5) {
        format_hz(10f64.powf(v))
    } else {
        String::new()
    }
}

/// `10` to the power `e` in the superscript form used on log axes ("10⁻³"; 1 and 10 plain).
pub fn pow10_label(e: i64) -> String {
    match e {
        0 => "1".into(),
        1 => "10".into(),
        _ => {
            let digits: String = e
                .abs()
                .to_string()
                .chars()
                .map(|c| match c {
                    '0' => '⁰',
                    '1' => '¹',
                    '2' => '²',
                    '3' => '³',
                    '4' => '⁴',
                    '5' => '⁵',
                    '6' => '⁶',
                    '7' => '⁷',
                    '8' => '⁸',
                    _ => '⁹',
                })
                .collect();
            format!("10{}{digits}", if e < 0 { "⁻" } else { "" })
        }
    }
}

/// Tick labels of a logarithmic value axis (`log10(y)` plotted): the decades, and also 2
/// and 5 of each decade when less than about two decades are in view (a zoom inside one
/// decade keeps labels).
pub fn log_value_tick(mark: GridMark, range: &std::ops::RangeInclusive<f64>) -> String {
    let v = mark.value;
    if (v - v.round()).abs() < 1e-9 {
        return pow10_label(v.round() as i64);
    }
    if range.end() - range.start() > 2.0 {
        return String::new();
    }
    let e = v.floor();
    let m = 10f64.powf(v - e);
    match [2.0, 5.0].into_iter().find(|k| (m - k).abs() < 1e-6 * k) {
        Some(k) => format!("{k}·{}", pow10_label(e as i64)),
        None => String::new(),
    }
}

/// Decade lines of a logarithmic value axis, with 2..9 minor lines when at most a few
/// decades are in view (a PSD spans many; then every decade or every other).
pub fn log_value_grid(input: GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || hi - lo > 60.0 {
        return Vec::new();
    }
    if hi - lo <= 4.0 {
        return log_grid(input);
    }
    let step = if hi - lo > 12.0 { 2 } else { 1 };
    ((lo.ceil() as i64)..=(hi.floor() as i64))
        .filter(|d| d.rem_euclid(step) == 0)
        .map(|d| GridMark {
            value: d as f64,
            step_size: step as f64,
        })
        .collect()
}
