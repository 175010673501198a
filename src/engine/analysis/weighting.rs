//! ISO 2631-1 frequency weightings and comfort figures (methods.md §11): the analog weighting as
//! the product of the standard's filter sections, a streaming digital filter made of one
//! bilinear biquad per section, the running-RMS / VDV meter, and the annex C comfort
//! reactions.
//!
//! In the quarter car the chassis acceleration stands in for the seat acceleration.

use std::f64::consts::{PI, SQRT_2, TAU};

use rustfft::num_complex::Complex;

/// An ISO 2631-1 frequency weighting.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Weighting {
    /// Vertical acceleration, seated (z axis).
    Wk,
    /// Horizontal acceleration, seated (x and y axes).
    Wd,
    /// Rotational acceleration, seated (roll, pitch, yaw).
    We,
}

impl Weighting {
    /// The name shown to the user.
    pub fn label(self) -> &'static str {
        match self {
            Weighting::Wk => "Wk (vertical)",
            Weighting::Wd => "Wd (horizontal)",
            Weighting::We => "We (rotational)",
        }
    }

    /// The section frequencies (Hz) and quality factors of ISO 2631-1 annex A.
    fn params(self) -> Params {
        match self {
            Weighting::Wk => Params {
                f1: 0.4,
                f2: 100.0,
                f3: 12.5,
                f4: 12.5,
                q4: 0.63,
                step: Some(Step {
                    f5: 2.37,
                    q5: 0.91,
                    f6: 3.35,
                    q6: 0.91,
                }),
            },
            Weighting::Wd => Params {
                f1: 0.4,
                f2: 100.0,
                f3: 2.0,
                f4: 2.0,
                q4: 0.63,
                step: None,
            },
            Weighting::We => Params {
                f1: 0.4,
                f2: 100.0,
                f3: 1.0,
                f4: 1.0,
                q4: 0.63,
                step: None,
            },
        }
    }
}

/// Section frequencies (Hz) and quality factors of one weighting.
struct Params {
    f1: f64,
    f2: f64,
    f3: f64,
    f4: f64,
    q4: f64,
    step: Option<Step>,
}

/// The upward-step section `H_s` (Wk only).
struct Step {
    f5: f64,
    q5: f64,
    f6: f64,
    q6: f64,
}

/// A second-order analog section in the normalised variable `σ = s/ω_c`:
/// `(n0 + n1·σ + n2·σ²)/(d0 + d1·σ + d2·σ²)`.
struct Analog {
    name: &'static str,
    /// The frequency the bilinear transform is prewarped at, Hz.
    f_c: f64,
    /// The highest frequency of the section, Hz: the section is kept only below Nyquist.
    f_max: f64,
    num: [f64; 3],
    den: [f64; 3],
}

impl Analog {
    fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        let x = s / (TAU * self.f_c);
        let poly = |c: &[f64; 3]| c[0] + x * (c[1] + x * c[2]);
        poly(&self.num) / poly(&self.den)
    }
}

/// The four sections of ISO 2631-1 annex A, each normalised to its own characteristic
/// frequency: high-pass at `f1`, low-pass at `f2`, acceleration–velocity transition at `f4`,
/// upward step at `√(f5·f6)`.
fn analog_sections(w: Weighting) -> Vec<Analog> {
    let p = w.params();
    let mut out = vec![
        // H_h = p²/(p² + √2·ω1·p + ω1²)
        Analog {
            name: "high-pass",
            f_c: p.f1,
            f_max: p.f1,
            num: [0.0, 0.0, 1.0],
            den: [1.0, SQRT_2, 1.0],
        },
        // H_l = ω2²/(p² + √2·ω2·p + ω2²)
        Analog {
            name: "low-pass",
            f_c: p.f2,
            f_max: p.f2,
            num: [1.0, 0.0, 0.0],
            den: [1.0, SQRT_2, 1.0],
        },
        // H_t = (1 + p/ω3)/(1 + p/(Q4·ω4) + p²/ω4²)
        Analog {
            name: "acceleration-velocity transition",
            f_c: p.f4,
            f_max: p.f3.max(p.f4),
            num: [1.0, p.f4 / p.f3, 0.0],
            den: [1.0, 1.0 / p.q4, 1.0],
        },
    ];
    if let Some(s) = p.step {
        // H_s = (ω5/ω6)²·(1 + p/(Q5·ω5) + p²/ω5²)/(1 + p/(Q6·ω6) + p²/ω6²)
        let f_c = (s.f5 * s.f6).sqrt();
        let (r5, r6) = (f_c / s.f5, f_c / s.f6);
        let g = (s.f5 / s.f6).powi(2);
        out.push(Analog {
            name: "upward step",
            f_c,
            f_max: s.f5.max(s.f6),
            num: [g, g * r5 / s.q5, g * r5 * r5],
            den: [1.0, r6 / s.q6, r6 * r6],
        });
    }
    out
}

/// The exact analog weighting `W(j2πf) = H_h·H_l·H_t·H_s` (K = 1; `H_s = 1` for Wd) at
/// `f_hz`, dimensionless.
pub fn response(w: Weighting, f_hz: f64) -> Complex<f64> {
    let s = Complex::new(0.0, TAU * f_hz);
    analog_sections(w)
        .iter()
        .fold(Complex::new(1.0, 0.0), |acc, sec| acc * sec.eval(s))
}

/// One digital biquad, transposed direct form II.
#[derive(Clone, Debug)]
struct Biquad {
    b: [f64; 3],
    /// `a1`, `a2` (`a0 = 1`).
    a: [f64; 2],
    s1: f64,
    s2: f64,
}

impl Biquad {
    /// The bilinear transform `σ = c·(1 − z⁻¹)/(1 + z⁻¹)`, `c = 1/tan(π·f_c·dt)`, of `sec`:
    /// exact at `f_c`. Needs `f_c` below the Nyquist frequency.
    fn bilinear(sec: &Analog, dt: f64) -> Biquad {
        let c = 1.0 / (PI * sec.f_c * dt).tan();
        let map = |p: &[f64; 3]| {
            let c2 = c * c;
            [
                p[0] + p[1] * c + p[2] * c2,
                2.0 * (p[0] - p[2] * c2),
                p[0] - p[1] * c + p[2] * c2,
            ]
        };
        let (n, d) = (map(&sec.num), map(&sec.den));
        Biquad {
            b: [n[0] / d[0], n[1] / d[0], n[2] / d[0]],
            a: [d[1] / d[0], d[2] / d[0]],
            s1: 0.0,
            s2: 0.0,
        }
    }

    #[inline]
    fn process(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.s1;
        self.s1 = self.b[1] * x - self.a[0] * y + self.s2;
        self.s2 = self.b[2] * x - self.a[1] * y;
        y
    }

    fn response(&self, zinv: Complex<f64>) -> Complex<f64> {
        let num = self.b[0] + zinv * (self.b[1] + zinv * self.b[2]);
        let den = 1.0 + zinv * (self.a[0] + zinv * self.a[1]);
        num / den
    }
}

/// A streaming ISO 2631-1 weighting filter for a signal sampled every `dt` seconds.
///
/// Each section of the standard is one biquad from the bilinear transform prewarped at the
/// section's own characteristic frequency (high-pass at `f1`, low-pass at `f2`, transition at
/// `f4`, step at `√(f5·f6)`), so each corner is placed exactly and the error stays small at
/// coarse steps (at `dt = 1e-4 s` the response is within 0.1 % of the analog one up to
/// 80 Hz; at `dt = 1e-3 s` its magnitude is within 1 % up to 31.5 Hz).
///
/// A section whose highest frequency is at or above the Nyquist frequency `1/(2·dt)` cannot be
/// represented and is left out (unity gain): the 100 Hz low-pass for `dt ≥ 5 ms`, the
/// transition of Wk for `dt ≥ 40 ms`, and so on; [`omitted_sections`](Self::omitted_sections)
/// names them. A `dt` that is not finite and positive leaves every section out. The caller
/// checks `dt`.
#[derive(Clone, Debug)]
pub struct WeightingFilter {
    weighting: Weighting,
    dt: f64,
    sections: Vec<Biquad>,
    omitted: Vec<&'static str>,
}

impl WeightingFilter {
    /// The filter of weighting `w` for the step `dt`, s, at rest.
    pub fn new(w: Weighting, dt: f64) -> WeightingFilter {
        let nyquist = 0.5 / dt;
        let mut sections = Vec::new();
        let mut omitted = Vec::new();
        for sec in analog_sections(w) {
            if dt.is_finite() && dt > 0.0 && sec.f_max < nyquist {
                sections.push(Biquad::bilinear(&sec, dt));
            } else {
                omitted.push(sec.name);
            }
        }
        WeightingFilter {
            weighting: w,
            dt,
            sections,
            omitted,
        }
    }

    /// The weighting this filter applies.
    pub fn weighting(&self) -> Weighting {
        self.weighting
    }

    /// Names of the sections left out because they reach the Nyquist frequency (empty at
    /// the usual steps).
    pub fn omitted_sections(&self) -> &[&'static str] {
        &self.omitted
    }

    /// Filters one sample `x` (an acceleration, m/s²) and returns the weighted sample, m/s².
    #[inline]
    pub fn process(&mut self, x: f64) -> f64 {
        self.sections.iter_mut().fold(x, |y, s| s.process(y))
    }

    /// The digital filter's own frequency response at `f_hz`, `H(e^{j2πf·dt})`.
    pub fn response(&self, f_hz: f64) -> Complex<f64> {
        let zinv = Complex::from_polar(1.0, -TAU * f_hz * self.dt);
        self.sections
            .iter()
            .fold(Complex::new(1.0, 0.0), |acc, s| acc * s.response(zinv))
    }
}

/// Comfort figures of a weighted acceleration record (ISO 2631-1 section 6).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ComfortFigures {
    /// RMS of the weighted acceleration, m/s².
    pub a_w: f64,
    /// Crest factor `max|a_w(t)|/a_w` (0 when `a_w = 0`); the basic method holds for ≤ 9.
    pub crest: f64,
    /// Maximum transient vibration value: the largest running RMS (τ = 1 s), m/s².
    pub mtvv: f64,
    /// Vibration dose value `(∫a_w⁴ dt)^¼`, m/s^1.75.
    pub vdv: f64,
    /// Length of the record, s.
    pub duration_s: f64,
}

/// Integration time of the running RMS, s (ISO 2631-1 eq. (2)).
pub(crate) const RUNNING_RMS_TAU_S: f64 = 1.0;

/// Accumulates the comfort figures of a weighted acceleration sampled every `dt` seconds.
///
/// The running RMS of ISO 2631-1 eq. (2), `√((1/τ)·∫_{t0−τ}^{t0} a_w² dt)` with τ = 1 s, is kept
/// over a ring buffer of the last `round(τ/dt)` squared samples (its sum is updated by adding
/// the new and removing the oldest square, and recomputed from the buffer each time the
/// ring wraps, so rounding does not drift). MTVV is its maximum over the times
/// `t0 ≥ τ` from the start; for a record shorter than τ, MTVV is the RMS of the whole record.
///
/// Memory: the ring holds at most `round(τ/dt)` values (80 kB at `dt = 1e-4 s`) and never
/// more than the samples pushed; nothing is refused.
#[derive(Clone, Debug)]
pub struct ComfortMeter {
    dt: f64,
    /// Samples in the running-RMS window.
    window: usize,
    ring: Vec<f64>,
    pos: usize,
    window_sum: f64,
    count: u64,
    sum2: f64,
    sum4: f64,
    max_abs: f64,
    /// Largest running mean square seen once the window is full, (m/s²)².
    max_window_ms: f64,
}

impl ComfortMeter {
    /// An empty meter for samples `dt` seconds apart.
    pub fn new(dt: f64) -> ComfortMeter {
        let window = (RUNNING_RMS_TAU_S / dt).round();
        let window = if window.is_finite() && window >= 1.0 {
            window as usize
        } else {
            1
        };
        ComfortMeter {
            dt,
            window,
            ring: Vec::new(),
            pos: 0,
            window_sum: 0.0,
            count: 0,
            sum2: 0.0,
            sum4: 0.0,
            max_abs: 0.0,
            max_window_ms: 0.0,
        }
    }

    /// Adds one weighted acceleration sample `a_w`, m/s².
    pub fn push(&mut self, a_w: f64) {
        let a2 = a_w * a_w;
        self.count += 1;
        self.sum2 += a2;
        self.sum4 += a2 * a2;
        self.max_abs = self.max_abs.max(a_w.abs());
        if self.ring.len() < self.window {
            self.ring.push(a2);
            self.window_sum += a2;
        } else {
            self.window_sum += a2 - self.ring[self.pos];
            self.ring[self.pos] = a2;
            self.pos += 1;
            if self.pos == self.window {
                self.pos = 0;
                self.window_sum = self.ring.iter().sum();
            }
        }
        if self.ring.len() == self.window {
            let ms = self.window_sum.max(0.0) / self.window as f64;
            self.max_window_ms = self.max_window_ms.max(ms);
        }
    }

    /// The figures of the samples pushed so far (all zero for an empty record).
    pub fn finish(&self) -> ComfortFigures {
        if self.count == 0 {
            return ComfortFigures {
                a_w: 0.0,
                crest: 0.0,
                mtvv: 0.0,
                vdv: 0.0,
                duration_s: 0.0,
            };
        }
        let a_w = (self.sum2 / self.count as f64).sqrt();
        let mtvv = if self.ring.len() == self.window {
            self.max_window_ms.sqrt()
        } else {
            a_w
        };
        ComfortFigures {
            a_w,
            crest: if a_w > 0.0 { self.max_abs / a_w } else { 0.0 },
            mtvv,
            vdv: (self.sum4 * self.dt).powf(0.25),
            duration_s: self.count as f64 * self.dt,
        }
    }
}

/// The ISO 2631-1 annex C comfort reactions (public transport) for a weighted RMS `a_w`,
/// m/s², every label that applies, mildest first. The ranges overlap on purpose:
/// `< 0.315` "not uncomfortable"; `0.315–0.63` "a little uncomfortable"; `0.5–1` "fairly
/// uncomfortable"; `0.8–1.6` "uncomfortable"; `1.25–2.5` "very uncomfortable"; `> 2`
/// "extremely uncomfortable". The closed ranges include both bounds; the two open ends are
/// strict as the standard writes them (0.315 is "a little uncomfortable" only, 2.0 is "very
/// uncomfortable" only). A NaN gives no label.
pub fn reactions(a_w: f64) -> Vec<&'static str> {
    let mut out = Vec::new();
    if a_w < 0.315 {
        out.push("not uncomfortable");
    }
    let ranges = [
        (0.315, 0.63, "a little uncomfortable"),
        (0.5, 1.0, "fairly uncomfortable"),
        (0.8, 1.6, "uncomfortable"),
        (1.25, 2.5, "very uncomfortable"),
    ];
    for (lo, hi, label) in ranges {
        if (lo..=hi).contains(&a_w) {
            out.push(label);
        }
    }
    if a_w > 2.0 {
        out.push("extremely uncomfortable");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    // methods.md §11 third-octave table.
    const F: [f64; 12] = [
        0.5, 1.0, 2.0, 4.0, 5.0, 6.3, 8.0, 10.0, 16.0, 20.0, 31.5, 80.0,
    ];
    const WK: [f64; 12] = [
        0.418, 0.482, 0.531, 0.967, 1.039, 1.054, 1.036, 0.988, 0.768, 0.636, 0.405, 0.132,
    ];
    const WD: [f64; 12] = [
        0.853, 1.011, 0.890, 0.512, 0.409, 0.323, 0.253, 0.202, 0.125, 0.100, 0.0632, 0.0211,
    ];

    #[test]
    fn labels() {
        assert_eq!(Weighting::Wk.label(), "Wk (vertical)");
        assert_eq!(Weighting::Wd.label(), "Wd (horizontal)");
    }

    #[test]
    fn analog_matches_the_table() {
        for (w, table, tol) in [(Weighting::Wk, WK, 0.005), (Weighting::Wd, WD, 0.007)] {
            for (f, t) in F.iter().zip(table) {
                let m = response(w, *f).norm();
                assert!((m / t - 1.0).abs() <= tol, "{w:?} {f} Hz: {m} vs {t}");
            }
        }
    }

    #[test]
    fn we_is_the_rotational_weighting_of_its_definition() {
        // We written out here from ISO 2631-1's parameters (f1 = 0.4 Hz, f2 = 100 Hz,
        // f3 = f4 = 1 Hz, Q4 = 0.63, no upward step): the band limits times
        // (1 + s/ω3)/(1 + s/(Q4·ω4) + s²/ω4²).
        for f in [0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 40.0] {
            let s = Complex::new(0.0, TAU * f);
            let w = |hz: f64| TAU * hz;
            let high = s * s / (s * s + s * (SQRT_2 * w(0.4)) + w(0.4) * w(0.4));
            let low = 1.0 / (1.0 + s * (SQRT_2 / w(100.0)) + s * s / (w(100.0) * w(100.0)));
            let t = (1.0 + s / w(1.0)) / (1.0 + s / (0.63 * w(1.0)) + s * s / (w(1.0) * w(1.0)));
            let want = high * low * t;
            let got = response(Weighting::We, f);
            assert!(
                (got - want).norm() < 1e-12 * want.norm(),
                "{f} Hz: {got} vs {want}"
            );
        }
        // Above its 1 Hz corner it falls as 1/f (within 5 % between 10 and 50 Hz, where
        // the 100 Hz band limit starts to bend it).
        let r = response(Weighting::We, 10.0).norm() / response(Weighting::We, 50.0).norm();
        assert!((r / 5.0 - 1.0).abs() < 0.05, "{r}");
    }

    #[test]
    fn digital_matches_analog() {
        for w in [Weighting::Wk, Weighting::Wd, Weighting::We] {
            let fine = WeightingFilter::new(w, 1e-4);
            let coarse = WeightingFilter::new(w, 1e-3);
            assert!(fine.omitted_sections().is_empty() && coarse.omitted_sections().is_empty());
            for f in F {
                let a = response(w, f);
                let e = (fine.response(f) - a).norm() / a.norm();
                assert!(e <= 1e-3, "{w:?} {f} Hz at 0.1 ms: {e}");
                if f <= 31.5 {
                    let e = (coarse.response(f).norm() / a.norm() - 1.0).abs();
                    assert!(e <= 0.01, "{w:?} {f} Hz at 1 ms: {e}");
                }
            }
        }
    }

    #[test]
    fn coarse_steps_drop_sections_without_nan() {
        for (dt, wk_omitted, wd_omitted) in [
            (5e-3, 1, 1),
            (0.04, 2, 1),
            (0.2, 3, 1),
            (f64::NAN, 4, 3),
            (0.0, 4, 3),
        ] {
            for (w, n) in [(Weighting::Wk, wk_omitted), (Weighting::Wd, wd_omitted)] {
                let mut filt = WeightingFilter::new(w, dt);
                assert_eq!(filt.omitted_sections().len(), n, "{w:?} dt = {dt}");
                for k in 0..10_000 {
                    let y = filt.process((0.37 * k as f64).sin());
                    assert!(y.is_finite(), "{w:?} dt = {dt}");
                }
                if dt > 0.0 {
                    assert!(filt.response(0.25 / dt).norm().is_finite());
                }
            }
        }
    }

    /// A sine of amplitude 1 m/s² at `f_hz` through the Wk filter at `dt`: settles `settle_s`,
    /// then the figures of the next `measure_s`.
    fn sine_figures(f_hz: f64, dt: f64, settle_s: f64, measure_s: f64) -> ComfortFigures {
        let mut filt = WeightingFilter::new(Weighting::Wk, dt);
        let mut meter = ComfortMeter::new(dt);
        let settle = (settle_s / dt).round() as usize;
        let total = settle + (measure_s / dt).round() as usize;
        for k in 0..total {
            let y = filt.process((TAU * f_hz * k as f64 * dt).sin());
            if k >= settle {
                meter.push(y);
            }
        }
        meter.finish()
    }

    #[test]
    fn sine_comfort_figures() {
        // methods.md §11: 4 Hz, 8 s after settling: a_w = 0.6839, VDV = 1.273, CF = √2.
        let r = sine_figures(4.0, 1e-4, 10.0, 8.0);
        assert!((r.a_w / 0.6839 - 1.0).abs() <= 1e-3, "{r:?}");
        assert!((r.vdv / 1.273 - 1.0).abs() <= 1e-3, "{r:?}");
        assert!((r.crest / SQRT_2 - 1.0).abs() <= 1e-3, "{r:?}");
        assert!((r.mtvv / r.a_w - 1.0).abs() <= 1e-3, "{r:?}");
        assert!((r.duration_s - 8.0).abs() < 1e-9);
        // 1 Hz: a_w = 0.3412.
        let r = sine_figures(1.0, 1e-4, 10.0, 8.0);
        assert!((r.a_w / 0.3412 - 1.0).abs() <= 1e-3, "{r:?}");
        assert!((r.mtvv / r.a_w - 1.0).abs() <= 1e-3, "{r:?}");
    }

    #[test]
    fn meter_running_rms_and_short_records() {
        let dt = 1e-3;
        // 3 s at 0.1 m/s², then 1 s at 1 m/s², then 2 s at 0.1: MTVV = 1, a_w² = (5·0.01 + 1)/6.
        let mut m = ComfortMeter::new(dt);
        for k in 0..6000 {
            m.push(if (3000..4000).contains(&k) { 1.0 } else { 0.1 });
        }
        let r = m.finish();
        assert!((r.mtvv - 1.0).abs() < 1e-12, "{r:?}");
        assert!((r.a_w - ((5.0 * 0.01 + 1.0) / 6.0f64).sqrt()).abs() < 1e-12);
        assert!((r.vdv - ((5.0 * 1e-4 + 1.0) * 1.0f64).powf(0.25)).abs() < 1e-9);
        // Shorter than τ: MTVV is the RMS of the record.
        let mut m = ComfortMeter::new(dt);
        for k in 0..500 {
            m.push(if k % 2 == 0 { 0.5 } else { -1.0 });
        }
        let r = m.finish();
        assert!((r.mtvv - r.a_w).abs() < 1e-15 && (r.a_w - 0.625f64.sqrt()).abs() < 1e-12);
        // Empty and silent records.
        assert_eq!(ComfortMeter::new(dt).finish().crest, 0.0);
        let mut m = ComfortMeter::new(dt);
        m.push(0.0);
        assert_eq!(m.finish().crest, 0.0);
    }

    #[test]
    fn annex_c_reactions() {
        let cases: [(f64, &[&str]); 6] = [
            (0.2, &["not uncomfortable"]),
            (0.55, &["a little uncomfortable", "fairly uncomfortable"]),
            (0.9, &["fairly uncomfortable", "uncomfortable"]),
            (1.3, &["uncomfortable", "very uncomfortable"]),
            (2.2, &["very uncomfortable", "extremely uncomfortable"]),
            (3.0, &["extremely uncomfortable"]),
        ];
        for (a, want) in cases {
            assert_eq!(reactions(a), want, "{a} m/s²");
        }
        assert_eq!(reactions(0.315), ["a little uncomfortable"]);
        assert_eq!(reactions(2.0), ["very uncomfortable"]);
        assert!(reactions(f64::NAN).is_empty());
    }
}
