//! Welch's averaged periodogram (Hann window, 50 % overlap, segment mean removed), used by
//! Algorithm 2. Only ratios of spectra are reported, so the common scale is left out.

use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

/// A Welch estimator for one segment length.
pub struct Welch {
    len: usize,
    window: Vec<f64>,
    buf: Vec<Complex<f64>>,
    low: LowBins,
}

/// The DFT bins `X[k]` and `X[N-k]`, `k < bins`, of a length-`N` buffer. When only a few
/// low bins are wanted (Algorithm 2 reports up to 30 Hz of a 5 kHz band), they come from
/// `D` sub-transforms of length `L = N/D` (decimation in time,
/// `X[k] = Σ_r W_N^{kr}·Y_r[k mod L]`), which costs `N·log L + 2·bins·D` instead of
/// `N·log N`; otherwise from the whole transform.
struct LowBins {
    n: usize,
    bins: usize,
    /// Sub-transform length `L` (`n` for the whole transform).
    l: usize,
    d: usize,
    fft: Arc<dyn Fft<f64>>,
    scratch: Vec<Complex<f64>>,
    /// `W_N^{k·r}` for `k < bins`, `r < d`, by row of `r` (the combine runs along `k`).
    twiddle: Vec<Complex<f64>>,
    /// The `d` decimated sub-sequences, one after the other.
    sub: Vec<Complex<f64>>,
}

impl LowBins {
    fn new(n: usize, bins: usize) -> LowBins {
        let bins = bins.clamp(1, n / 2 + 1);
        // The cheapest sub-transform length dividing `n`, if any is cheaper than `n` itself.
        // Flops: the transforms, then two complex multiply-adds per bin and sub-transform.
        let cost = |l: usize| {
            let d = (n / l) as f64;
            2.5 * n as f64 * (l as f64).log2() + 16.0 * bins as f64 * d
        };
        // `l >= 2·bins` keeps every wanted bin inside one period of the sub-transforms.
        let l = (2 * bins..=n / 2)
            .filter(|l| n.is_multiple_of(*l))
            .min_by(|a, b| cost(*a).total_cmp(&cost(*b)))
            .filter(|&l| cost(l) < 0.8 * cost(n))
            .unwrap_or(n);
        let d = n / l;
        let fft = FftPlanner::new().plan_fft_forward(l);
        let scratch = vec![Complex::new(0.0, 0.0); fft.get_inplace_scratch_len()];
        let twiddle = if d > 1 {
            (0..d)
                .flat_map(|r| {
                    (0..bins).map(move |k| {
                        // The exponent reduced modulo n keeps the angle accurate.
                        let e = (k * r) % n;
                        Complex::from_polar(1.0, -std::f64::consts::TAU * e as f64 / n as f64)
                    })
                })
                .collect()
        } else {
            Vec::new()
        };
        LowBins {
            n,
            bins,
            l,
            d,
            fft,
            scratch,
            twiddle,
            sub: if d > 1 {
                vec![Complex::new(0.0, 0.0); n]
            } else {
                Vec::new()
            },
        }
    }

    /// `pos[k] = X[k]`, `neg[k] = X[(N-k) mod N]` of `x` (which the whole transform
    /// overwrites).
    fn compute(
        &mut self,
        x: &mut [Complex<f64>],
        pos: &mut [Complex<f64>],
        neg: &mut [Complex<f64>],
    ) {
        let (n, l, d) = (self.n, self.l, self.d);
        if d == 1 {
            self.fft.process_with_scratch(x, &mut self.scratch);
            for k in 0..self.bins {
                pos[k] = x[k];
                neg[k] = x[(n - k) % n];
            }
            return;
        }
        for r in 0..d {
            for m in 0..l {
                self.sub[r * l + m] = x[m * d + r];
            }
        }
        self.fft
            .process_with_scratch(&mut self.sub, &mut self.scratch);
        // Sub-transform by sub-transform, every bin: independent accumulators along `k`.
        // `l >= 2·bins`, so `k mod l = k` and `(N - k) mod l = (l - k) mod l`.
        let bins = self.bins;
        pos[..bins].fill(Complex::new(0.0, 0.0));
        neg[..bins].fill(Complex::new(0.0, 0.0));
        for r in 0..d {
            let row = &self.sub[r * l..(r + 1) * l];
            let tw = &self.twiddle[r * bins..(r + 1) * bins];
            pos[0] += tw[0] * row[0];
            neg[0] += tw[0].conj() * row[0];
            for k in 1..bins {
                let t = tw[k];
                pos[k] += t * row[k];
                neg[k] += t.conj() * row[l - k];
            }
        }
    }
}

impl Welch {
    /// Segment length `len` samples (the resolution is `1/(len·dt)`); only bins
    /// `0..bins` are ever computed.
    pub fn new(len: usize) -> Welch {
        Welch::with_bins(len, len / 2 + 1)
    }

    /// [`Welch::new`] computing only bins `0..bins`.
    pub(crate) fn with_bins(len: usize, bins: usize) -> Welch {
        let len = len.max(2);
        let window = (0..len)
            .map(|i| 0.5 * (1.0 - (std::f64::consts::TAU * i as f64 / len as f64).cos()))
            .collect();
        Welch {
            len,
            window,
            buf: vec![Complex::new(0.0, 0.0); len],
            low: LowBins::new(len, bins),
        }
    }

    pub(crate) fn segment_len(&self) -> usize {
        self.len
    }

    /// Bins computed per segment.
    pub fn bins(&self) -> usize {
        self.low.bins
    }

    /// Samples between the starts of two segments (50 % overlap).
    pub fn hop(&self) -> usize {
        (self.len / 2).max(1)
    }

    /// The windowed, mean-removed spectra of one segment of two real signals (`a`, `b`,
    /// each `len` long) at bins `0..bins()`, from one complex transform of `a + i·b`.
    pub(crate) fn spectra_pair(
        &mut self,
        a: &[f64],
        b: &[f64],
        sa: &mut [Complex<f64>],
        sb: &mut [Complex<f64>],
    ) {
        let n = self.len;
        let ma = a.iter().sum::<f64>() / n as f64;
        let mb = b.iter().sum::<f64>() / n as f64;
        for i in 0..n {
            let w = self.window[i];
            self.buf[i] = Complex::new((a[i] - ma) * w, (b[i] - mb) * w);
        }
        let bins = self.low.bins.min(sa.len()).min(sb.len());
        let mut pos = vec![Complex::new(0.0, 0.0); self.low.bins];
        let mut neg = pos.clone();
        self.low.compute(&mut self.buf, &mut pos, &mut neg);
        for k in 0..bins {
            let (zk, zn) = (pos[k], neg[k].conj());
            sa[k] = (zk + zn) * 0.5;
            sb[k] = (zk - zn) * Complex::new(0.0, -0.5);
        }
    }

    /// Add the power of one segment of two real signals to `pa`, `pb`.
    pub(crate) fn accumulate_segment(
        &mut self,
        a: &[f64],
        b: &[f64],
        pa: &mut [f64],
        pb: &mut [f64],
    ) {
        let bins = pa.len().min(pb.len()).min(self.low.bins);
        let mut sa = vec![Complex::new(0.0, 0.0); bins];
        let mut sb = sa.clone();
        self.spectra_pair(a, b, &mut sa, &mut sb);
        for k in 0..bins {
            pa[k] += sa[k].norm_sqr();
            pb[k] += sb[k].norm_sqr();
        }
    }

    /// Unscaled averaged power at bins `0..bins` of two whole recorded signals.
    pub fn power_pair(&mut self, a: &[f64], b: &[f64], bins: usize) -> (Vec<f64>, Vec<f64>) {
        let bins = bins.min(self.low.bins);
        let mut pa = vec![0.0; bins];
        let mut pb = vec![0.0; bins];
        let (n, hop) = (self.len, self.hop());
        let samples = a.len().min(b.len());
        let mut start = 0;
        while start + n <= samples {
            self.accumulate_segment(&a[start..start + n], &b[start..start + n], &mut pa, &mut pb);
            start += hop;
        }
        (pa, pb)
    }
}

/// Welch spectra of `N` signals computed while they are produced: only the last segment is
/// kept (a ring buffer), so memory does not grow with the record length. The segments are
/// the same as `Welch::power_pair` would cut from the whole record. Spectra of differences
/// of two signals (`with_differences`) come from the differences of their transforms (the
/// transform, the window and the mean are linear), at no extra transform.
pub struct StreamingWelch<const N: usize> {
    welch: Welch,
    ring: Vec<[f64; N]>,
    count: usize,
    power: [Vec<f64>; N],
    differences: Vec<(usize, usize)>,
    difference_power: Vec<Vec<f64>>,
    seg: [Vec<f64>; 2],
    spectra: [Vec<Complex<f64>>; N],
    /// Receives the unused half of the last pair when `N` is odd.
    spare: Vec<Complex<f64>>,
}

impl<const N: usize> StreamingWelch<N> {
    pub fn new(len: usize, bins: usize) -> Self {
        Self::with_differences(len, bins, &[])
    }

    /// Also the spectra of `signal[i] - signal[j]` for each `(i, j)`.
    pub(crate) fn with_differences(
        len: usize,
        bins: usize,
        differences: &[(usize, usize)],
    ) -> Self {
        let welch = Welch::with_bins(len, bins);
        let len = welch.segment_len();
        let bins = welch.bins();
        let zero = Complex::new(0.0, 0.0);
        StreamingWelch {
            welch,
            ring: vec![[0.0; N]; len],
            count: 0,
            power: std::array::from_fn(|_| vec![0.0; bins]),
            differences: differences.to_vec(),
            difference_power: vec![vec![0.0; bins]; differences.len()],
            seg: [vec![0.0; len], vec![0.0; len]],
            spectra: std::array::from_fn(|_| vec![zero; bins]),
            spare: vec![zero; bins],
        }
    }

    #[inline]
    pub fn push(&mut self, y: [f64; N]) {
        let len = self.ring.len();
        self.ring[self.count % len] = y;
        self.count += 1;
        if self.count >= len && (self.count - len).is_multiple_of(self.welch.hop()) {
            self.segment();
        }
    }

    fn segment(&mut self) {
        let len = self.ring.len();
        let oldest = self.count % len;
        for i in (0..N).step_by(2) {
            let j = (i + 1).min(N - 1);
            // The segment is the ring from its oldest sample on, then from its start.
            let (newer, older) = self.ring.split_at(oldest);
            for (k, y) in older.iter().chain(newer).enumerate() {
                self.seg[0][k] = y[i];
                self.seg[1][k] = y[j];
            }
            if j > i {
                let (left, right) = self.spectra.split_at_mut(j);
                self.welch
                    .spectra_pair(&self.seg[0], &self.seg[1], &mut left[i], &mut right[0]);
            } else {
                self.welch.spectra_pair(
                    &self.seg[0],
                    &self.seg[1],
                    &mut self.spectra[i],
                    &mut self.spare,
                );
            }
        }
        for (p, s) in self.power.iter_mut().zip(&self.spectra) {
            for (pk, sk) in p.iter_mut().zip(s) {
                *pk += sk.norm_sqr();
            }
        }
        for (p, &(i, j)) in self.difference_power.iter_mut().zip(&self.differences) {
            for (k, pk) in p.iter_mut().enumerate() {
                *pk += (self.spectra[i][k] - self.spectra[j][k]).norm_sqr();
            }
        }
    }

    /// Averaged (unscaled) power of each signal at bins `0..bins`.
    pub fn finish(self) -> [Vec<f64>; N] {
        self.power
    }

    /// The powers of the signals and then of the differences.
    pub(crate) fn finish_with_differences(self) -> ([Vec<f64>; N], Vec<Vec<f64>>) {
        (self.power, self.difference_power)
    }

    /// Segment length, samples.
    pub(crate) fn segment_len(&self) -> usize {
        self.ring.len()
    }

    /// Segments averaged so far.
    pub fn segments(&self) -> usize {
        if self.count < self.ring.len() {
            0
        } else {
            (self.count - self.ring.len()) / self.welch.hop() + 1
        }
    }

    /// Factor that turns the summed powers into a one-sided power spectral density for
    /// samples `dt` apart: `2·dt / (segments·Σw²)` (units² per Hz; the DC bin counts once,
    /// which the callers leave out).
    pub(crate) fn density_scale(&self, dt: f64) -> f64 {
        let w2: f64 = self.welch.window.iter().map(|w| w * w).sum();
        let n = self.segments();
        if n == 0 || w2 <= 0.0 {
            0.0
        } else {
            2.0 * dt / (n as f64 * w2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signal(n: usize, seed: u64) -> Vec<f64> {
        // A cheap deterministic pseudo-random sequence (an LCG) with a slow trend.
        let mut x = seed;
        (0..n)
            .map(|i| {
                x = x
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5 + 1e-5 * i as f64
            })
            .collect()
    }

    /// The low bins from sub-transforms equal the whole transform's (rustfft on the full
    /// length), for lengths with and without a useful divisor.
    #[test]
    fn low_bins_equal_the_whole_transform() {
        for (n, bins) in [(100_000, 301), (20_000, 61), (10_007, 40), (4096, 2049)] {
            let a = signal(n, 1);
            let b = signal(n, 2);
            let x: Vec<Complex<f64>> = a
                .iter()
                .zip(&b)
                .map(|(p, q)| Complex::new(*p, *q))
                .collect();
            let mut whole = x.clone();
            FftPlanner::new().plan_fft_forward(n).process(&mut whole);
            let mut low = LowBins::new(n, bins);
            if n == 100_000 {
                assert!(low.d > 1, "the sub-transform path is taken");
            }
            if n == 10_007 {
                assert_eq!(low.d, 1, "a prime length uses the whole transform");
            }
            let mut buf = x.clone();
            let zero = Complex::new(0.0, 0.0);
            let (mut pos, mut neg) = (vec![zero; low.bins], vec![zero; low.bins]);
            low.compute(&mut buf, &mut pos, &mut neg);
            let scale = whole.iter().map(|z| z.norm()).fold(0.0, f64::max);
            for k in 0..low.bins {
                let (e1, e2) = (
                    (pos[k] - whole[k]).norm(),
                    (neg[k] - whole[(n - k) % n]).norm(),
                );
                assert!(
                    e1 <= 1e-11 * scale && e2 <= 1e-11 * scale,
                    "n {n} bin {k}: {e1} {e2}"
                );
            }
        }
    }

    /// The spectrum of a difference from the difference of the transforms equals the
    /// spectrum of the difference signal itself.
    #[test]
    fn difference_spectra_equal_the_spectrum_of_the_difference() {
        let (n, len, bins) = (60_000, 10_000, 200);
        let a = signal(n, 3);
        let b = signal(n, 4);
        let d: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
        let mut s = StreamingWelch::<2>::with_differences(len, bins, &[(0, 1)]);
        for i in 0..n {
            s.push([a[i], b[i]]);
        }
        let (_, diffs) = s.finish_with_differences();
        let (pd, _) = Welch::with_bins(len, bins).power_pair(&d, &d, bins);
        for k in 0..bins {
            let rel = (diffs[0][k] - pd[k]).abs() / pd[k];
            assert!(rel < 1e-9, "bin {k}: {} vs {}", diffs[0][k], pd[k]);
        }
    }
}
