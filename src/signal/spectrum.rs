//! Line spectra of mean square: how a signal's mean square is shared among frequencies. Every
//! regime reduces its cabin signals to one: the periodic steady state exactly (the Fourier
//! lines of one period), the spectral regime exactly (the band's quadrature lines), a line run
//! by the periodogram of its record. Weighted r.m.s. values follow from any of them alike.

use std::collections::HashMap;
use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

/// Mean-square lines: `mean_square[i]` of the signal's mean square sits at `f_hz[i]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LineSpectrum {
    /// Line frequencies, Hz (not necessarily ordered: spectra of uncorrelated parts add by
    /// concatenation).
    pub f_hz: Vec<f64>,
    /// Each line's share of the mean square, (unit)².
    pub mean_square: Vec<f64>,
}

impl LineSpectrum {
    /// The signal's r.m.s. value: √Σ mean squares.
    pub fn rms(&self) -> f64 {
        self.mean_square.iter().sum::<f64>().max(0.0).sqrt()
    }

    /// The r.m.s. after a weighting of magnitude `gain(f)`: √Σ gain² × mean square.
    pub fn weighted_rms(&self, gain: impl Fn(f64) -> f64) -> f64 {
        self.f_hz
            .iter()
            .zip(&self.mean_square)
            .map(|(&f, &ms)| gain(f).powi(2) * ms)
            .sum::<f64>()
            .max(0.0)
            .sqrt()
    }

    /// The mean-square share between two frequencies (inclusive), of the total.
    pub fn fraction_between(&self, from_hz: f64, to_hz: f64) -> f64 {
        let total: f64 = self.mean_square.iter().sum();
        if total <= 0.0 {
            return 0.0;
        }
        let part: f64 = self
            .f_hz
            .iter()
            .zip(&self.mean_square)
            .filter(|(f, _)| (from_hz..=to_hz).contains(*f))
            .map(|(_, ms)| ms)
            .sum();
        part / total
    }

    /// The lines of one period of a periodic signal sampled uniformly: `samples` holds N
    /// values at t = k T/N, k = 0..N (the period's end, which repeats its start, left out).
    /// Line m sits at m/T with mean square |X_m|²/N² (twice that for 0 < m < N/2, which folds
    /// the negative frequencies in). Exact for a signal band-limited below N/(2T).
    pub fn of_period(samples: &[f64], period_s: f64) -> Self {
        let n = samples.len();
        if n == 0 || period_s.is_nan() || period_s <= 0.0 {
            return LineSpectrum::default();
        }
        let x = fft(samples);
        let scale = 1.0 / (n as f64 * n as f64);
        let half = n / 2;
        let mut f_hz = Vec::with_capacity(half + 1);
        let mut mean_square = Vec::with_capacity(half + 1);
        for (m, xm) in x.iter().enumerate().take(half + 1) {
            let fold = if m == 0 || (n.is_multiple_of(2) && m == half) {
                1.0
            } else {
                2.0
            };
            f_hz.push(m as f64 / period_s);
            mean_square.push(fold * xm.norm_sqr() * scale);
        }
        LineSpectrum { f_hz, mean_square }
    }

    /// The lines of a record sampled every `dt_s`, as if it repeated (its periodogram); the
    /// mean square of the lines equals the record's mean square exactly (Parseval).
    pub fn of_record(samples: &[f64], dt_s: f64) -> Self {
        Self::of_period(samples, dt_s * samples.len() as f64)
    }
}

/// Plans by (length, forward).
type Plans = HashMap<(usize, bool), Arc<dyn Fft<f64>>>;

thread_local! {
    /// Each thread's plans, by (length, direction). Every plan is made by a fresh planner: a
    /// planner that has made other plans reuses them as parts, so the same length could get
    /// another algorithm (and results differing in the last bit) depending on what the thread
    /// transformed before. Made fresh, a length always gets the same plan, in any process.
    static PLANS: std::cell::RefCell<Plans> =
        std::cell::RefCell::new(HashMap::new());
}

/// The most plans a thread keeps: a sweep whose records all differ in length would otherwise
/// keep every plan (and its twiddle factors) for the life of the thread.
const MAX_PLANS: usize = 64;

/// The plan for `len` points, forward or inverse.
fn plan(len: usize, forward: bool) -> Arc<dyn Fft<f64>> {
    PLANS.with(|plans| {
        let mut plans = plans.borrow_mut();
        if plans.len() >= MAX_PLANS && !plans.contains_key(&(len, forward)) {
            plans.clear();
        }
        plans
            .entry((len, forward))
            .or_insert_with(|| {
                let mut planner = FftPlanner::new();
                if forward {
                    planner.plan_fft_forward(len)
                } else {
                    planner.plan_fft_inverse(len)
                }
            })
            .clone()
    })
}

/// The discrete Fourier transform X_m = Σ x_k e^{−2πi mk/N}.
pub fn fft(samples: &[f64]) -> Vec<Complex<f64>> {
    let mut buf: Vec<Complex<f64>> = samples.iter().map(|&x| Complex::new(x, 0.0)).collect();
    fft_in_place(&mut buf);
    buf
}

/// The forward transform of a complex sequence, in place.
pub fn fft_in_place(buf: &mut [Complex<f64>]) {
    plan(buf.len(), true).process(buf);
}

/// The inverse transform without the 1/N factor: x_k = Σ X_m e^{+2πi mk/N}.
pub fn ifft_unscaled(spectrum: &mut [Complex<f64>]) {
    plan(spectrum.len(), false).process(spectrum);
}
