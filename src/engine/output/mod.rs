//! CSV and JSON renderings of results (SI units, a header row, one row per sample).
//!
//! CSV is written by the `csv` crate (fields quoted when they hold a separator, a quote or
//! a line break); numbers by `NumBuf`: the shortest decimal that reads back to the same
//! value (`zmij`), `3` rather than `3.0`, `0` for both zeros, with an exponent for very
//! small or large magnitudes (`1e-300`, not 300 digits). The same results always give the
//! same bytes.
//!
//! Every table's columns are described once, beside its writer ([`Column`]): the header is
//! written from the description, and the description goes into `run.json` (the command
//! line) or the export's sidecar `<file>.csv.json` (the window), see [`columns_of`].

pub mod csv;
pub mod files;
pub mod tables;

pub use csv::*;
pub use files::*;
pub use tables::*;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_shortest_round_trip_without_negative_zero() {
        for (x, want) in [
            (0.0, "0"),
            (-0.0, "0"),
            (3.0, "3"),
            (-12.0, "-12"),
            (0.1, "0.1"),
            (1.836e-8, "1.836e-8"),
            (1e16, "1e16"),
            (1e300, "1e300"),
            (123456.5, "123456.5"),
            (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
        ] {
            assert_eq!(format_num(x).as_deref(), Some(want), "{x:e}");
        }
        assert_eq!(format_num(f64::NAN), None);
        let mut buf = NumBuf::new();
        let mut x = 1.2345e-12_f64;
        for _ in 0..4000 {
            let t = buf.text(x).to_string();
            assert_eq!(t.parse::<f64>().map(f64::to_bits), Ok(x.to_bits()), "{t}");
            assert_eq!(buf.text(-x), format!("-{t}"));
            x *= 1.0173;
        }
    }

    /// The texts are `ryu`'s (an independent shortest round-trip formatter, `3.0` and
    /// `1e16` in its own layout) on a million values spread over every magnitude, the
    /// whole numbers and the exponent thresholds.
    #[test]
    fn numbers_are_the_texts_of_an_independent_formatter() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut ryu = ryu::Buffer::new();
        let mut ours = NumBuf::new();
        let mut check = |x: f64| {
            if !x.is_finite() || x == 0.0 {
                return;
            }
            let want = ryu.format_finite(x);
            let want = want.strip_suffix(".0").unwrap_or(want);
            assert_eq!(ours.text(x), want, "{x:e}");
        };
        for _ in 0..1_000_000 {
            check(f64::from_bits(rng.random::<u64>()));
            check(rng.random_range(-1e4..1e4));
        }
        for e in -324..=308 {
            for m in [1.0, 1.5, 9.999999999999999, 5.0, 2.2250738585072014] {
                let x = m * 10f64.powi(e);
                check(x);
                check(x.next_up());
                check(x.next_down());
            }
        }
        for k in 0..100_000 {
            check(k as f64);
            check(k as f64 * 1e-4);
            check(k as f64 * 0.001);
        }
    }

    #[test]
    fn every_table_has_unique_described_columns_with_units_in_their_names() {
        for (file, columns) in FILES.iter().filter_map(|f| Some((f.name, f.columns?))) {
            let columns = columns();
            let mut names: Vec<&str> = columns.iter().map(|c| c.name.as_str()).collect();
            names.sort_unstable();
            names.dedup();
            assert_eq!(names.len(), columns.len(), "{file}: a column twice");
            for c in &columns {
                assert!(
                    !c.description.trim().is_empty(),
                    "{file}: {} undescribed",
                    c.name
                );
                assert!(!c.unit.is_empty(), "{file}: {} has no unit", c.name);
                let suffix = match c.unit {
                    "s" => Some("_s"),
                    "Hz" => Some("_hz"),
                    "m" => Some("_m"),
                    "kg" => Some("_kg"),
                    "N" => Some("_n"),
                    "V" => Some("_v"),
                    "J" => Some("_j"),
                    "deg" => Some("_deg"),
                    "N/m" => Some("_n_per_m"),
                    "N·s/m" => Some("_ns_per_m"),
                    "m/s" => Some("_m_per_s"),
                    "m/s²" => Some("_m_per_s2"),
                    _ => None,
                };
                if let Some(suffix) = suffix {
                    assert!(c.name.ends_with(suffix), "{file}: {} in {}", c.name, c.unit);
                }
            }
        }
        assert!(columns_of("iso_12.csv").is_some() && columns_of("iso_.csv").is_none());
        assert!(columns_of("run.json").is_none());
    }
}
