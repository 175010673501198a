//! ISO 8608 road profiles (methods.md §10): the class table, the power-law displacement PSD in
//! space and in time, band variances, and a seeded sum-of-cosines road record evaluated with
//! one inverse FFT.
//!
//! Convention: the displacement PSD is one-sided, in m³ (m² per cycle/m), over the spatial
//! frequency `n` in cycles/m, `Gd(n) = Gd(n0)·(n/n0)^(−w)` with `n0 = 0.1 cycles/m`. The angular
//! convention (`Ω0 = 1 rad/m`, values 1, 4, 16, … for the same classes) is not used here.

use std::f64::consts::TAU;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// Reference spatial frequency `n0` of ISO 8608, cycles/m.
pub const N0: f64 = 0.1;

#[cfg(test)]
/// ISO 8608 road classes with the geometric-mean `Gd(n0)` of each class, m³ (one-sided, over
/// cycles/m, `n0 = 0.1 cycles/m`). Each class is 4× the previous one.
pub const CLASSES: [(char, f64); 8] = [
    ('A', 16e-6),
    ('B', 64e-6),
    ('C', 256e-6),
    ('D', 1024e-6),
    ('E', 4096e-6),
    ('F', 16384e-6),
    ('G', 65536e-6),
    ('H', 262144e-6),
];

/// Largest record the generator accepts, samples (`2^23`; the transform buffer alone is then
/// 128 MiB): the project's limit.
pub(crate) const MAX_SAMPLES: usize = crate::project::limits::MAX_ISO_RECORD_SAMPLES as usize;

/// Smallest record the generator accepts, samples: the project's limit.
pub(crate) const MIN_SAMPLES: usize = crate::project::limits::MIN_ISO_RECORD_SAMPLES as usize;

#[cfg(test)]
/// Geometric-mean `Gd(n0)` of an ISO 8608 class (`'A'` … `'H'`, either case), m³; `None` for
/// any other letter.
pub fn class_gd_n0(class: char) -> Option<f64> {
    let class = class.to_ascii_uppercase();
    CLASSES.iter().find(|(c, _)| *c == class).map(|(_, g)| *g)
}

#[cfg(test)]
/// Upper bound of an ISO 8608 class, `2·Gd(n0)` of its geometric mean, m³; `None` for class H
/// (open-ended) and for any letter outside `'A'` … `'H'`.
pub fn class_upper_bound(class: char) -> Option<f64> {
    match class.to_ascii_uppercase() {
        'H' => None,
        c => class_gd_n0(c).map(|g| 2.0 * g),
    }
}

#[cfg(test)]
/// Spatial displacement PSD `Gd(n) = gd_n0·(n/n0)^(−w)`, m³, at `n` cycles/m; `gd_n0` in m³,
/// `w` the waviness (2 for the ISO classes).
pub fn spatial_psd(gd_n0: f64, w: f64, n: f64) -> f64 {
    gd_n0 * (n / N0).powf(-w)
}

#[cfg(test)]
/// Temporal displacement PSD of the road seen at `speed_m_s`, m²/Hz, at `f_hz`:
/// `G_zr(f) = Gd(f/v)/v`.
pub fn temporal_psd(gd_n0: f64, w: f64, speed_m_s: f64, f_hz: f64) -> f64 {
    spatial_psd(gd_n0, w, f_hz / speed_m_s) / speed_m_s
}

/// Variance of the profile over the spatial band `[n1, n2]` cycles/m, m²:
/// `∫_{n1}^{n2} Gd(n) dn`, in closed form for any waviness `w`
/// (`gd_n0·n0^w·(n2^(1−w) − n1^(1−w))/(1−w)`, and `gd_n0·n0·ln(n2/n1)` for `w = 1`).
///
/// The power is written as `n1^(1−w)·expm1((1−w)·ln(n2/n1))/(1−w)`, which stays accurate when
/// `w` is close to 1 and when the band is narrow (one cell of a record).
pub fn band_variance(gd_n0: f64, w: f64, n1: f64, n2: f64) -> f64 {
    let a = 1.0 - w;
    let l = (n2 / n1).ln();
    let shape = if a == 0.0 {
        l
    } else {
        n1.powf(a) * (a * l).exp_m1() / a
    };
    gd_n0 * N0.powf(w) * shape
}

/// What an ISO 8608 road record is generated from.
#[derive(Clone, Debug, PartialEq)]
pub struct IsoSpec {
    /// `Gd(n0)`, m³ (one-sided, over cycles/m; see [`CLASSES`]).
    pub gd_n0: f64,
    /// Waviness `w` (2 for the ISO classes).
    pub waviness: f64,
    /// Vehicle speed, m/s.
    pub speed_m_s: f64,
    /// Lower edge of the spatial band, cycles/m.
    pub n1: f64,
    /// Upper edge of the spatial band, cycles/m.
    pub n2: f64,
    /// Seed of the phases (ChaCha8).
    pub seed: u64,
}

/// A periodic road record `zr(k·dt)`, m, made of cosines on the record's frequency grid
/// (see [`generate`]).
#[derive(Clone, Debug)]
pub struct IsoRoadRecord {
    /// Sample step, s.
    pub dt: f64,
    /// `zr(k·dt)` for `k = 0 … N−1`, m.
    samples: Vec<f64>,
    /// Index `i` of the first component, at `i·Δf`.
    first: usize,
    /// `A_i·e^{jφ_i}` of each component, from `first` on, m.
    coefs: Vec<Complex<f64>>,
    /// Grid spacing `Δf = 1/(N·dt)`, Hz.
    df: f64,
    /// The band the components cover, Hz.
    band: (f64, f64),
    /// `Σ A_i²/2`, m².
    variance: f64,
}

/// Generates a road record of `duration_s` seconds sampled at `dt` seconds (methods.md §10,
/// "Generator").
///
/// `N = round(duration_s/dt)` samples, grid `Δf = 1/(N·dt)`, temporal band `f1 = n1·v`,
/// `f2 = n2·v`. One cosine per grid frequency `f_i = i·Δf` (`1 ≤ i`, `2i < N`) whose cell
/// `[f_i − Δf/2, f_i + Δf/2]` overlaps `[f1, f2]`; its amplitude carries the exact PSD
/// integral over the cell clipped to the band, `A_i² = 2·∫ G_zr(f) df` over
/// `[max(f_i − Δf/2, f1), min(f_i + Δf/2, f2)]`. The cells tile the band, so over the `N`
/// samples the record's variance `Σ A_i²/2` is the band variance
/// `∫_{n1}^{n2} Gd(n) dn` to rounding, wherever the band edges fall on the grid. (Taking
/// only the components with `f1 ≤ f_i ≤ f2` loses the part of the band inside the cell of a
/// neighbour whose centre lies just outside the band: up to half a cell at each edge.)
/// The only band parts left out are below `Δf/2` (the mean) and above the last grid cell
/// `(⌊(N−1)/2⌋ + 1/2)·Δf` (about the Nyquist frequency); [`IsoRoadRecord::band_hz`] reports
/// the band actually covered.
///
/// The phases `φ_i` are uniform in `[0, 2π)`, one ChaCha8 draw per component in increasing
/// `i` from `seed`, so two records that differ only in `gd_n0` are exact multiples of each
/// other. The sum `zr(k·dt) = Σ A_i·cos(2π f_i k·dt + φ_i)` is evaluated with one inverse
/// complex FFT of length `N`: bin `i` holds `A_i·e^{jφ_i}`, the other bins zero, and the real
/// part of the unnormalised inverse transform is the sum of cosines.
///
/// Errors: any input not finite and positive (the seed excepted), `n1 ≥ n2`, a record of
/// fewer than [`MIN_SAMPLES`] or more than [`MAX_SAMPLES`] samples, or a band holding no
/// component of the grid.
pub fn generate(spec: &IsoSpec, duration_s: f64, dt: f64) -> Result<IsoRoadRecord, String> {
    let positive = [
        ("Gd(n0)", spec.gd_n0, "m³"),
        ("waviness", spec.waviness, ""),
        ("speed", spec.speed_m_s, "m/s"),
        ("lower spatial frequency n1", spec.n1, "cycles/m"),
        ("upper spatial frequency n2", spec.n2, "cycles/m"),
        ("record length", duration_s, "s"),
        ("time step", dt, "s"),
    ];
    for (name, value, unit) in positive {
        if !(value.is_finite() && value > 0.0) {
            return Err(format!(
                "ISO 8608 road: the {name} must be finite and positive (got {value} {unit})"
            ));
        }
    }
    if spec.n1 >= spec.n2 {
        return Err(format!(
            "ISO 8608 road: the band needs n1 < n2 (got n1 = {} and n2 = {} cycles/m)",
            spec.n1, spec.n2
        ));
    }
    let n_f = (duration_s / dt).round();
    if n_f > MAX_SAMPLES as f64 {
        return Err(format!(
            "ISO 8608 road: {duration_s} s at a step of {dt} s is {n_f} samples, more than the \
             limit of {MAX_SAMPLES} (2^23); shorten the record or lengthen the step"
        ));
    }
    if n_f < MIN_SAMPLES as f64 {
        return Err(format!(
            "ISO 8608 road: {duration_s} s at a step of {dt} s is {n_f} samples, fewer than the \
             minimum of {MIN_SAMPLES}"
        ));
    }
    let n = n_f as usize;
    let df = 1.0 / (n as f64 * dt);
    let v = spec.speed_m_s;
    let (f1, f2) = (spec.n1 * v, spec.n2 * v);
    let cell_lo = |i: usize| (i as f64 - 0.5) * df;
    let cell_hi = |i: usize| (i as f64 + 0.5) * df;

    // The components whose cell overlaps [f1, f2]: 1 ≤ i ≤ (N−1)/2 (below Nyquist).
    let i_max = (n - 1) / 2;
    let mut first = ((f1 / df - 0.5).floor().max(0.0) as usize).max(1);
    while first > 1 && cell_hi(first - 1) > f1 {
        first -= 1;
    }
    while first <= i_max && cell_hi(first) <= f1 {
        first += 1;
    }
    let mut last = ((f2 / df + 0.5).ceil().min(i_max as f64 + 1.0) as usize).min(i_max);
    while last < i_max && cell_lo(last + 1) < f2 {
        last += 1;
    }
    while last >= first && cell_lo(last) >= f2 {
        last -= 1;
    }
    if first > last || first > i_max {
        return Err(format!(
            "ISO 8608 road: the band [f1, f2] = [{f1}, {f2}] Hz holds no frequency of the record \
             grid Δf = {df} Hz (up to {} Hz); lengthen the record or widen the band",
            i_max as f64 * df
        ));
    }

    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let mut coefs = Vec::with_capacity(last - first + 1);
    let mut variance = 0.0;
    for i in first..=last {
        let lo = cell_lo(i).max(f1);
        let hi = cell_hi(i).min(f2);
        // ∫ G_zr(f) df over [lo, hi] = ∫ Gd(n) dn over [lo/v, hi/v].
        let a2 = 2.0 * band_variance(spec.gd_n0, spec.waviness, lo / v, hi / v);
        let phase = TAU * rng.random::<f64>();
        coefs.push(Complex::from_polar(a2.sqrt(), phase));
        variance += 0.5 * a2;
    }
    let band = (cell_lo(first).max(f1), cell_hi(last).min(f2));
    let mut record = IsoRoadRecord {
        dt,
        samples: Vec::new(),
        first,
        coefs,
        df,
        band,
        variance,
    };
    record.samples = record.synthesise(n, |_| Complex::new(1.0, 0.0));
    Ok(record)
}

impl IsoRoadRecord {
    /// The real part of the inverse FFT of length `n` with bin `i` holding
    /// `gain(f_i)·A_i·e^{jφ_i}`: `Re Σ gain(f_i)·A_i·e^{j(2π f_i k·dt + φ_i)}` for each `k`.
    fn synthesise(&self, n: usize, gain: impl Fn(f64) -> Complex<f64>) -> Vec<f64> {
        let mut buf = vec![Complex::new(0.0, 0.0); n];
        for (j, c) in self.coefs.iter().enumerate() {
            let i = self.first + j;
            buf[i] = c * gain(i as f64 * self.df);
        }
        FftPlanner::new().plan_fft_inverse(n).process(&mut buf);
        buf.into_iter().map(|z| z.re).collect()
    }

    /// The road height `zr(k·dt)`, m, for `k = 0 … N`: `N + 1` samples covering the whole
    /// record. The record is periodic, so the last sample equals the first.
    pub fn samples(&self) -> impl Iterator<Item = f64> + '_ {
        self.samples
            .iter()
            .copied()
            .chain(self.samples.first().copied())
    }

    /// Number of steps `N` the record covers (`samples()` yields `N + 1` values).
    pub fn steps(&self) -> usize {
        self.samples.len()
    }

    /// The record's variance `Σ A_i²/2`, m²: the mean of `zr²` over the `N` samples (to
    /// rounding), and the PSD integral over [`band_hz`](Self::band_hz).
    pub fn variance_target(&self) -> f64 {
        self.variance
    }

    /// The temporal band the components cover, Hz: `[f1, f2] = [n1·v, n2·v]`, narrowed only
    /// where it extends below `Δf/2` or beyond the last grid cell (about the Nyquist
    /// frequency).
    pub fn band_hz(&self) -> (f64, f64) {
        self.band
    }

    /// Number of cosine components.
    pub fn components(&self) -> usize {
        self.coefs.len()
    }

    /// The road's vertical velocity `żr(k·dt)`, m/s, for `k = 0 … N` (`N + 1` samples, the
    /// last equal to the first): the derivative of the sum of cosines, exact, by the same
    /// inverse FFT with each component multiplied by `j·2πf_i`.
    pub fn velocity_samples(&self) -> Vec<f64> {
        let mut v = self.synthesise(self.samples.len(), |f| Complex::new(0.0, TAU * f));
        v.push(v[0]);
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rustfft::FftPlanner;

    // methods.md §10 test band and record.
    const N1: f64 = 0.011;
    const N2: f64 = 2.83;

    fn class_c_spec(seed: u64) -> IsoSpec {
        IsoSpec {
            gd_n0: 256e-6,
            waviness: 2.0,
            speed_m_s: 20.0,
            n1: N1,
            n2: N2,
            seed,
        }
    }

    /// One-sided Welch PSD (Hann, 50 % overlap, density scaling `2·dt/Σw²·|X|²`), bins
    /// `k/(L·dt)` for `k ≤ L/2`.
    fn welch(x: &[f64], dt: f64, seg_s: f64) -> (Vec<f64>, Vec<f64>) {
        let l = (seg_s / dt).round() as usize;
        let hop = l / 2;
        let w: Vec<f64> = (0..l)
            .map(|k| 0.5 - 0.5 * (TAU * k as f64 / l as f64).cos())
            .collect();
        let sw2: f64 = w.iter().map(|v| v * v).sum();
        let fft = FftPlanner::new().plan_fft_forward(l);
        let mut psd = vec![0.0; l / 2 + 1];
        let mut segments = 0;
        let mut start = 0;
        while start + l <= x.len() {
            let mut buf: Vec<Complex<f64>> = (0..l)
                .map(|k| Complex::new(x[start + k] * w[k], 0.0))
                .collect();
            fft.process(&mut buf);
            for (p, b) in psd.iter_mut().zip(&buf) {
                *p += 2.0 * dt / sw2 * b.norm_sqr();
            }
            segments += 1;
            start += hop;
        }
        psd.iter_mut().for_each(|p| *p /= segments as f64);
        let f = (0..psd.len()).map(|k| k as f64 / (l as f64 * dt)).collect();
        (f, psd)
    }

    fn record_vec(r: &IsoRoadRecord) -> Vec<f64> {
        r.samples().take(r.steps()).collect()
    }

    #[test]
    fn class_table_and_band_sigma() {
        // methods.md §10 class table, 1e-6 m³.
        let mean = [
            16.0, 64.0, 256.0, 1024.0, 4096.0, 16384.0, 65536.0, 262144.0,
        ];
        let upper = [32.0, 128.0, 512.0, 2048.0, 8192.0, 32768.0, 131072.0];
        for (j, c) in "ABCDEFGH".chars().enumerate() {
            let g = class_gd_n0(c).expect("class in the table");
            assert!((g / 1e-6 - mean[j]).abs() < 1e-9 * mean[j], "{c}");
            assert_eq!(class_gd_n0(c.to_ascii_lowercase()), Some(g));
            if j > 0 {
                let prev = class_gd_n0(CLASSES[j - 1].0).expect("class");
                assert!((g / prev - 4.0).abs() < 1e-12);
            }
            match upper.get(j) {
                Some(u) => {
                    let b = class_upper_bound(c).expect("bounded class");
                    assert!((b / 1e-6 - u).abs() < 1e-9 * u, "{c}");
                }
                None => assert_eq!(class_upper_bound(c), None),
            }
        }
        assert_eq!(class_gd_n0('I'), None);
        assert_eq!(class_upper_bound('Z'), None);

        // methods.md §10: class C over 0.011–2.83 cycles/m σ = 15.23 mm, class A 3.81 mm.
        let sigma_mm = |c| 1e3 * band_variance(class_gd_n0(c).expect("class"), 2.0, N1, N2).sqrt();
        assert!((sigma_mm('C') - 15.23).abs() <= 0.005, "{}", sigma_mm('C'));
        assert!((sigma_mm('A') - 3.81).abs() <= 0.005, "{}", sigma_mm('A'));
    }

    #[test]
    fn band_variance_closed_forms() {
        let g = 256e-6;
        // w = 2: Gd·n0²·(1/n1 − 1/n2) (methods.md §10).
        let w2 = g * N0 * N0 * (1.0 / N1 - 1.0 / N2);
        assert!((band_variance(g, 2.0, N1, N2) / w2 - 1.0).abs() < 1e-13);
        // w = 1: Gd·n0·ln(n2/n1), and the general form tends to it.
        let w1 = g * N0 * (N2 / N1).ln();
        assert!((band_variance(g, 1.0, N1, N2) / w1 - 1.0).abs() < 1e-13);
        assert!((band_variance(g, 1.0 + 1e-9, N1, N2) / w1 - 1.0).abs() < 1e-8);
        // General w against a fine midpoint quadrature in log n.
        for w in [0.5, 1.5, 2.5, 3.0] {
            let m = 200_000;
            let (a, b) = (N1.ln(), N2.ln());
            let h = (b - a) / m as f64;
            let q: f64 = (0..m)
                .map(|k| {
                    let n = (a + (k as f64 + 0.5) * h).exp();
                    spatial_psd(g, w, n) * n * h
                })
                .sum();
            assert!(
                (band_variance(g, w, N1, N2) / q - 1.0).abs() < 1e-8,
                "w = {w}"
            );
        }
        // Temporal PSD: Gd·n0²·v/f² for w = 2.
        let (v, f) = (20.0, 3.0);
        assert!((temporal_psd(g, 2.0, v, f) / (g * N0 * N0 * v / (f * f)) - 1.0).abs() < 1e-13);
    }

    #[test]
    fn fft_equals_direct_cosine_sum() {
        // f1 = 1 Hz, f2 = 20 Hz on a 0.5 Hz grid (edges on the grid), N = 256 and an odd N.
        for (dt, t) in [(1.0 / 128.0, 2.0), (0.01, 0.75)] {
            let spec = IsoSpec {
                gd_n0: 256e-6,
                waviness: 2.0,
                speed_m_s: 10.0,
                n1: 0.1,
                n2: 2.0,
                seed: 7,
            };
            let r = generate(&spec, t, dt).expect("valid record");
            let n = (t / dt).round() as usize;
            assert_eq!(r.steps(), n);
            let df = 1.0 / (n as f64 * dt);
            let (f1, f2) = (1.0, 20.0);
            // methods.md §10 amplitudes, A² = 2·Gd·n0²·v·(1/f_lo − 1/f_hi), phases in increasing i.
            let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
            let mut comps = Vec::new();
            for i in 1..n.div_ceil(2) {
                let fi = i as f64 * df;
                let (lo, hi) = (((fi - df / 2.0).max(f1)), (fi + df / 2.0).min(f2));
                if hi <= lo {
                    continue;
                }
                let a2 = 2.0 * spec.gd_n0 * N0 * N0 * spec.speed_m_s * (1.0 / lo - 1.0 / hi);
                comps.push((fi, a2.sqrt(), TAU * rng.random::<f64>()));
            }
            assert_eq!(r.components(), comps.len());
            let direct: Vec<f64> = (0..=n)
                .map(|k| {
                    comps
                        .iter()
                        .map(|(f, a, p)| a * (TAU * f * k as f64 * dt + p).cos())
                        .sum()
                })
                .collect();
            let ddirect: Vec<f64> = (0..=n)
                .map(|k| {
                    comps
                        .iter()
                        .map(|(f, a, p)| -a * TAU * f * (TAU * f * k as f64 * dt + p).sin())
                        .sum()
                })
                .collect();
            let got: Vec<f64> = r.samples().collect();
            assert_eq!(got.len(), n + 1);
            let scale = direct.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (g, d) in got.iter().zip(&direct) {
                assert!((g - d).abs() <= 1e-12 * scale, "{g} vs {d}");
            }
            let vel = r.velocity_samples();
            assert_eq!(vel.len(), n + 1);
            let vscale = ddirect.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (g, d) in vel.iter().zip(&ddirect) {
                assert!((g - d).abs() <= 1e-12 * vscale, "{g} vs {d}");
            }
            let var: f64 = comps.iter().map(|(_, a, _)| a * a / 2.0).sum();
            assert!((r.variance_target() / var - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn realised_variance_is_the_band_variance() {
        // methods.md §10: class C, v = 20 m/s, T = 600 s, 1 kHz.
        let r = generate(&class_c_spec(1), 600.0, 1e-3).expect("valid record");
        assert_eq!(r.steps(), 600_000);
        let x = record_vec(&r);
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / x.len() as f64;
        let g = 256e-6;
        let theory = g * N0 * N0 * (1.0 / N1 - 1.0 / N2);
        assert!((var / theory - 1.0).abs() < 1e-9, "{var} vs {theory}");
        assert!((r.variance_target() / theory - 1.0).abs() < 1e-12);
        let (lo, hi) = r.band_hz();
        assert!((lo - 0.22).abs() < 1e-12 && (hi - 56.6).abs() < 1e-12);
    }

    #[test]
    fn off_grid_band_edges_keep_the_band_variance() {
        // Edges inside cells whose centre lies outside the band: at v = 20.3 m/s and
        // T = 601 s, f1 = 0.2233 Hz is 134.20·Δf and f2 = 57.449 Hz is 34526.85·Δf.
        let (v, t) = (20.3, 601.0);
        let spec = IsoSpec {
            speed_m_s: v,
            ..class_c_spec(3)
        };
        let r = generate(&spec, t, 1e-3).expect("valid record");
        let x = record_vec(&r);
        let var = x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
        let theory = 256e-6 * N0 * N0 * (1.0 / N1 - 1.0 / N2);
        assert!((var / theory - 1.0).abs() < 1e-9, "{var} vs {theory}");
        // Keeping only the components with f1 ≤ f_i ≤ f2 would lose the slivers
        // [f1, 134.5·Δf] and [34526.5·Δf, f2]: about 0.3/134.5 = 0.22 % of the variance.
        let df = 1.0 / t;
        let (f1, f2) = (N1 * v, N2 * v);
        let inner: f64 = (135..=34526)
            .map(|i| {
                let lo = ((i as f64 - 0.5) * df).max(f1);
                let hi = ((i as f64 + 0.5) * df).min(f2);
                256e-6 * N0 * N0 * v * (1.0 / lo - 1.0 / hi)
            })
            .sum();
        assert!(134.0 * df < f1 && 34527.0 * df > f2);
        let deficit = 1.0 - inner / theory;
        assert!((deficit - 0.3 / 134.5).abs() < 1e-4, "{deficit}");
        // Below Δf/2 and beyond the last cell nothing can be represented: a 2 s record of the
        // band 0.2–60 Hz at 100 Hz sampling covers [0.25, 49.75] Hz.
        let spec = IsoSpec {
            speed_m_s: 20.0,
            n1: 0.01,
            n2: 3.0,
            ..class_c_spec(3)
        };
        let r = generate(&spec, 2.0, 0.01).expect("valid record");
        let (lo, hi) = r.band_hz();
        assert!(
            (lo - 0.25).abs() < 1e-12 && (hi - 49.75).abs() < 1e-12,
            "{lo} {hi}"
        );
        let theory = band_variance(256e-6, 2.0, lo / 20.0, hi / 20.0);
        let x = record_vec(&r);
        let var = x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
        assert!((var / theory - 1.0).abs() < 1e-9);
    }

    #[test]
    fn welch_psd_slope_and_velocity_spectrum() {
        let (g, v, dt) = (256e-6, 20.0, 1e-3);
        let r = generate(&class_c_spec(1), 600.0, dt).expect("valid record");
        let x = record_vec(&r);
        let (f, psd) = welch(&x, dt, 10.0);
        let theory = |f: f64| g * N0 * N0 * v / (f * f);
        // With fixed amplitudes and random phases the bins scatter by about 3 % RMS around the
        // theory, so the ±10 % bound over the ~400 bins of 0.5–40 Hz is about 3σ: it holds
        // for this seed (and most others), not for every seed.
        let mut mean_ratio = (0.0, 0);
        for (fk, p) in f.iter().zip(&psd) {
            if (0.5..=40.0).contains(fk) {
                let ratio = p / theory(*fk);
                assert!((ratio - 1.0).abs() <= 0.10, "{fk} Hz: {ratio}");
            }
            if (1.0..=20.0).contains(fk) {
                mean_ratio.0 += p / theory(*fk);
                mean_ratio.1 += 1;
            }
        }
        let mean_ratio = mean_ratio.0 / mean_ratio.1 as f64;
        assert!((mean_ratio - 1.0).abs() <= 0.02, "{mean_ratio}");

        // Log-log least squares of the spatial PSD Gd(n) = v·G_zr(f) over 0.05–2 cycles/m.
        let pts: Vec<(f64, f64)> = f
            .iter()
            .zip(&psd)
            .filter(|(fk, _)| (0.05..=2.0).contains(&(**fk / v)))
            .map(|(fk, p)| ((fk / v).ln(), (p * v).ln()))
            .collect();
        let m = pts.len() as f64;
        let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
        let (mx, my) = (sx / m, sy / m);
        let sxy: f64 = pts.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
        let sxx: f64 = pts.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
        let w = -sxy / sxx;
        assert!((w - 2.0).abs() <= 0.02, "w = {w}");

        // The velocity PSD is flat, 4π²·Gd·n0²·v.
        let vel = r.velocity_samples();
        let (f, vpsd) = welch(&vel[..r.steps()], dt, 10.0);
        let flat = 4.0 * std::f64::consts::PI.powi(2) * g * N0 * N0 * v;
        let sel: Vec<f64> = f
            .iter()
            .zip(&vpsd)
            .filter(|(fk, _)| (1.0..=20.0).contains(*fk))
            .map(|(_, p)| p / flat)
            .collect();
        let mean = sel.iter().sum::<f64>() / sel.len() as f64;
        assert!((mean - 1.0).abs() <= 0.02, "{mean}");
    }

    #[test]
    fn velocity_matches_central_difference() {
        let dt = 1e-4;
        let r = generate(&class_c_spec(5), 2.0, dt).expect("valid record");
        let x = record_vec(&r);
        let vel = r.velocity_samples();
        let n = x.len();
        let (mut e2, mut v2) = (0.0, 0.0);
        for k in 0..n {
            let cd = (x[(k + 1) % n] - x[(k + n - 1) % n]) / (2.0 * dt);
            e2 += (cd - vel[k]).powi(2);
            v2 += vel[k].powi(2);
        }
        let rel = (e2 / v2).sqrt();
        assert!(rel < 1e-3, "{rel}");
    }

    #[test]
    fn class_b_is_twice_class_a() {
        let a = generate(
            &IsoSpec {
                gd_n0: class_gd_n0('A').expect("class"),
                ..class_c_spec(11)
            },
            60.0,
            1e-3,
        )
        .expect("valid record");
        let b = generate(
            &IsoSpec {
                gd_n0: class_gd_n0('B').expect("class"),
                ..class_c_spec(11)
            },
            60.0,
            1e-3,
        )
        .expect("valid record");
        let scale = a.samples().fold(0.0f64, |m, v| m.max(v.abs()));
        for (xa, xb) in a.samples().zip(b.samples()) {
            assert!((xb - 2.0 * xa).abs() <= 1e-12 * scale);
        }
    }

    #[test]
    fn bad_input_is_refused() {
        let ok = class_c_spec(1);
        let err = |spec: &IsoSpec, t: f64, dt: f64| generate(spec, t, dt).err().unwrap_or_default();
        assert!(
            err(
                &IsoSpec {
                    speed_m_s: 0.0,
                    ..ok.clone()
                },
                10.0,
                1e-3
            )
            .contains("speed")
        );
        assert!(
            err(
                &IsoSpec {
                    speed_m_s: f64::NAN,
                    ..ok.clone()
                },
                10.0,
                1e-3
            )
            .contains("speed")
        );
        assert!(
            err(
                &IsoSpec {
                    n1: 3.0,
                    ..ok.clone()
                },
                10.0,
                1e-3
            )
            .contains("n1 < n2")
        );
        assert!(
            err(
                &IsoSpec {
                    n2: N1,
                    ..ok.clone()
                },
                10.0,
                1e-3
            )
            .contains("n1 < n2")
        );
        assert!(
            err(
                &IsoSpec {
                    gd_n0: -1.0,
                    ..ok.clone()
                },
                10.0,
                1e-3
            )
            .contains("Gd(n0)")
        );
        assert!(err(&ok, 1e4, 1e-3).contains("2^23"));
        assert!(err(&ok, f64::INFINITY, 1e-3).contains("record length"));
        assert!(err(&ok, 1e-2, 1e-3).contains("minimum"));
        assert!(err(&ok, 10.0, 0.0).contains("time step"));
        // A 0.2 s record has Δf = 5 Hz; the band 0.22–0.5 Hz holds none of its cells.
        let narrow = IsoSpec {
            n2: 0.025,
            ..ok.clone()
        };
        assert!(err(&narrow, 0.2, 1e-3).contains("holds no frequency"));
        assert!(generate(&ok, 10.0, 1e-3).is_ok());
    }
}
