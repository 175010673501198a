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
}

impl Welch {
    /// Segment length `len` samples (the resolution is `1/(len·dt)`).
    pub fn new(len: usize) -> Welch {
        let window = (0..len)
            .map(|i| 0.5 * (1.0 - (std::f64::consts::TAU * i as f64 / len as f64).cos()))
            .collect();
        let fft = FftPlanner::new().plan_fft_forward(len);
        Welch { len, window, fft }
    }

    pub fn segment_len(&self) -> usize {
        self.len
    }

    /// Unscaled averaged power at bins `0..bins` of two real signals at once (packed as
    /// the real and imaginary parts of one complex FFT).
    pub fn power_pair(&self, a: &[f64], b: &[f64], bins: usize) -> (Vec<f64>, Vec<f64>) {
        let n = self.len;
        let bins = bins.min(n / 2 + 1);
        let mut pa = vec![0.0; bins];
        let mut pb = vec![0.0; bins];
        let hop = (n / 2).max(1);
        let samples = a.len().min(b.len());
        let mut buf = vec![Complex::new(0.0, 0.0); n];
        let mut scratch = vec![Complex::new(0.0, 0.0); self.fft.get_inplace_scratch_len()];
        let mut start = 0;
        while start + n <= samples {
            let sa = &a[start..start + n];
            let sb = &b[start..start + n];
            let ma = sa.iter().sum::<f64>() / n as f64;
            let mb = sb.iter().sum::<f64>() / n as f64;
            for i in 0..n {
                buf[i] = Complex::new((sa[i] - ma) * self.window[i], (sb[i] - mb) * self.window[i]);
            }
            self.fft.process_with_scratch(&mut buf, &mut scratch);
            for k in 0..bins {
                let zk = buf[k];
                let zn = buf[(n - k) % n].conj();
                let xa = (zk + zn) * 0.5;
                let xb = (zk - zn) * Complex::new(0.0, -0.5);
                pa[k] += xa.norm_sqr();
                pb[k] += xb.norm_sqr();
            }
            start += hop;
        }
        (pa, pb)
    }
}
