//! Axis marks shared by the window's plots and the print figures, so both show the same
//! ticks: decades (with 2 and 5 when zoomed in to about two decades) on a log-frequency
//! axis, a 1-2-5 sequence of about six steps on a linear one.

/// The 1-2-5 step giving about six steps across `span`.
pub fn nice_step(span: f64) -> f64 {
    let raw = span / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag)
}

/// Decimals a label of a `step`-spaced linear axis needs.
pub fn decimals_of(step: f64) -> usize {
    (-(step.log10().floor())).clamp(0.0, 9.0) as usize
}

/// A linear axis value as labelled on a `step`-spaced axis (no `-0`).
pub fn linear_label(v: f64, step: f64) -> String {
    let decimals = decimals_of(step);
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    format!("{v:.decimals$}")
}

/// Major and minor marks of a linear axis over `[lo, hi]`.
pub fn linear_marks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>, f64) {
    let span = hi - lo;
    if !(lo.is_finite() && hi.is_finite()) || span <= 0.0 {
        return (Vec::new(), Vec::new(), 1.0);
    }
    let step = nice_step(span);
    let minor = step / 5.0;
    let (first, last) = ((lo / minor).ceil() as i64, (hi / minor).floor() as i64);
    let (mut major, mut light) = (Vec::new(), Vec::new());
    if last - first <= 400 {
        for k in first..=last {
            let v = k as f64 * minor;
            if k % 5 == 0 {
                major.push(v);
            } else {
                light.push(v);
            }
        }
    }
    (major, light, step)
}

/// A frequency as a tick label: `0.1`, `2.5`, `10`, `150`.
pub fn format_hz(f: f64) -> String {
    let trim = |s: String| s.trim_end_matches('0').trim_end_matches('.').to_string();
    if f >= 100.0 {
        format!("{f:.0}")
    } else if f >= 1.0 {
        trim(format!("{f:.2}"))
    } else {
        trim(format!("{f:.3}"))
    }
}

/// The log-axis span (decades) under which 2 and 5 of each decade are labelled too.
pub const NARROW_DECADES: f64 = 2.2;

/// Labelled and unlabelled marks of a log axis over `[lo, hi]` in `log10` units: every
/// decade labelled (with 2 and 5 when the span is under [`NARROW_DECADES`]), 2..9 of each
/// decade as minor marks.
pub fn log_marks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut major, mut light) = (Vec::new(), Vec::new());
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || hi - lo > 30.0 {
        return (major, light);
    }
    let narrow = hi - lo < NARROW_DECADES;
    for d in (lo.floor() as i64)..=(hi.ceil() as i64) {
        let d = d as f64;
        if (lo..=hi).contains(&d) {
            major.push(d);
        }
        for k in 2..=9 {
            let v = d + (k as f64).log10();
            if (lo..=hi).contains(&v) {
                if narrow && (k == 2 || k == 5) {
                    major.push(v);
                } else {
                    light.push(v);
                }
            }
        }
    }
    (major, light)
}

/// A value as a reader wants it in a read-out or a results table: four significant digits
/// (an exponent below 1e-4 and from 1e6 on).
pub fn four_digits(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor();
    if !(-4.0..6.0).contains(&mag) {
        return format!("{x:.3e}");
    }
    let decimals = (3.0 - mag).max(0.0) as usize;
    format!("{x:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_1_2_5() {
        assert_eq!(nice_step(6.0), 1.0);
        assert_eq!(nice_step(10.0), 2.0);
        assert_eq!(nice_step(25.0), 5.0);
        assert_eq!(nice_step(0.06), 0.01);
        assert_eq!(linear_label(-1e-18, 0.1), "0.0");
    }

    #[test]
    fn log_marks_label_decades_and_2_5_when_narrow() {
        // Two decades: 1, 2 and 5 of each labelled.
        let (major, light) = log_marks(-1.0, 1.0);
        assert_eq!(major.len(), 7, "{major:?}");
        assert!(light.iter().all(|v| !major.contains(v)));
        assert_eq!(light.len(), 2 * 6);
        let (major, _) = log_marks(-1.0, 2.0);
        assert_eq!(major, vec![-1.0, 0.0, 1.0, 2.0]);
        assert_eq!(format_hz(10f64.powf(0.0)), "1");
        assert_eq!(format_hz(0.25), "0.25");
    }
}
