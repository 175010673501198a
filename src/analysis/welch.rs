//! Welch's averaged periodogram (Hann window, 50 % overlap, segment mean removed), used by
//! Algorithm 2. Only ratios of spectra are reported, so the common scale is left out.

use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

/// A Welch estimator for one segment length.
pub struct Welch {
    len: usize,
    window: Vec<f64>,
    fft: Arc<dyn Fft<f64>>,
    buf: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

impl Welch {
    /// Segment length `len` samples (the resolution is `1/(len·dt)`).
    pub fn new(len: usize) -> Welch {
        let len = len.max(2);
        let window = (0..len)
            .map(|i| 0.5 * (1.0 - (std::f64::consts::TAU * i as f64 / len as f64).cos()))
            .collect();
        let fft = FftPlanner::new().plan_fft_forward(len);
        let scratch = vec![Complex::new(0.0, 0.0); fft.get_inplace_scratch_len()];
        Welch {
            len,
            window,
            fft,
            buf: vec![Complex::new(0.0, 0.0); len],
            scratch,
        }
    }

    pub fn segment_len(&self) -> usize {
        self.len
    }

    /// Samples between the starts of two segments (50 % overlap).
    pub fn hop(&self) -> usize {
        (self.len / 2).max(1)
    }

    /// Add the power of one segment of two real signals (`a`, `b`, each `len` long) to
    /// `pa`, `pb`, packing them as the real and imaginary parts of one complex FFT.
    pub fn accumulate_segment(&mut self, a: &[f64], b: &[f64], pa: &mut [f64], pb: &mut [f64]) {
        let n = self.len;
        let ma = a.iter().sum::<f64>() / n as f64;
        let mb = b.iter().sum::<f64>() / n as f64;
        for i in 0..n {
            let w = self.window[i];
            self.buf[i] = Complex::new((a[i] - ma) * w, (b[i] - mb) * w);
        }
        self.fft
            .process_with_scratch(&mut self.buf, &mut self.scratch);
        let bins = pa.len().min(pb.len()).min(n / 2 + 1);
        for k in 0..bins {
            let zk = self.buf[k];
            let zn = self.buf[(n - k) % n].conj();
            pa[k] += ((zk + zn) * 0.5).norm_sqr();
            pb[k] += ((zk - zn) * Complex::new(0.0, -0.5)).norm_sqr();
        }
    }

    /// Unscaled averaged power at bins `0..bins` of two whole recorded signals.
    pub fn power_pair(&mut self, a: &[f64], b: &[f64], bins: usize) -> (Vec<f64>, Vec<f64>) {
        let bins = bins.min(self.len / 2 + 1);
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
/// the same as `Welch::power_pair` would cut from the whole record.
pub struct StreamingWelch<const N: usize> {
    welch: Welch,
    ring: Vec<[f64; N]>,
    count: usize,
    power: [Vec<f64>; N],
    seg: [Vec<f64>; 2],
    /// Receives the unused half of the last pair when `N` is odd.
    spare: Vec<f64>,
}

impl<const N: usize> StreamingWelch<N> {
    pub fn new(len: usize, bins: usize) -> Self {
        let welch = Welch::new(len);
        let len = welch.segment_len();
        let bins = bins.min(len / 2 + 1);
        StreamingWelch {
            welch,
            ring: vec![[0.0; N]; len],
            count: 0,
            power: std::array::from_fn(|_| vec![0.0; bins]),
            seg: [vec![0.0; len], vec![0.0; len]],
            spare: vec![0.0; bins],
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
            for k in 0..len {
                let y = &self.ring[(oldest + k) % len];
                self.seg[0][k] = y[i];
                self.seg[1][k] = y[j];
            }
            if j > i {
                let (left, right) = self.power.split_at_mut(j);
                self.welch.accumulate_segment(
                    &self.seg[0],
                    &self.seg[1],
                    &mut left[i],
                    &mut right[0],
                );
            } else {
                self.welch.accumulate_segment(
                    &self.seg[0],
                    &self.seg[1],
                    &mut self.power[i],
                    &mut self.spare,
                );
            }
        }
    }

    /// Averaged (unscaled) power of each signal at bins `0..bins`.
    pub fn finish(self) -> [Vec<f64>; N] {
        self.power
    }

    /// Segment length, samples.
    pub fn segment_len(&self) -> usize {
        self.ring.len()
    }
}
