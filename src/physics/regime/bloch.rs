//! What both spectral routes share (docs/model.md §8, §12): the Ω quadrature over a
//! roughness band, and the Fourier lines of one period of a Bloch wave.

use crate::physics::excitation::{Roughness, log_quadrature};
use crate::signal::LineSpectrum;
use crate::signal::spectrum::fft_in_place;

/// Ω panels (4 Gauss-Legendre nodes each, log-spaced) over the band on a rigid guideway: the
/// closed form is cheap, so enough for the sharpest suspension resonance a design may reach
/// (ζ = 0.05, a relative width of 10 %, against panels of ln(80)/96 = 4.6 %).
pub const RIGID_PANELS: usize = 96;
/// Ω panels on a flexible guideway: each node costs two crossings. 12 panels (48 lines) give a_w
/// within 2e-5 and the r.m.s. strokes within 1e-3 of 48 panels for TR06 at 200 and 400 km/h,
/// baseline and softest suspension (measured; docs/performance.md).
pub const FLOQUET_PANELS: usize = 12;

/// The roughness band's Ω quadrature: `panels` log-spaced panels of 4 Gauss-Legendre nodes.
pub(super) fn log_quadrature_nodes(roughness: &Roughness, panels: usize) -> Vec<(f64, f64)> {
    let (lo, hi) = roughness.band_rad_m();
    log_quadrature(lo, hi, panels)
}

/// The Fourier lines P_m of one period of p(t) (N samples, transformed in place), each at
/// |Ωv/2π + m'/T| with mean square S dΩ |P_m|²; lines below 1e-12 of the largest are dropped
/// (they change no r.m.s. value in its twelfth digit and would only slow the weighting).
pub(super) fn add_bloch_lines(
    target: &mut LineSpectrum,
    p_t: &mut [rustfft::num_complex::Complex<f64>],
    w: f64,
    t_unit: f64,
    density: f64,
) {
    let n = p_t.len();
    fft_in_place(p_t);
    let scale = 1.0 / (n as f64 * n as f64);
    let largest = p_t.iter().map(|x| x.norm_sqr()).fold(0.0, f64::max) * scale;
    for (m, x) in p_t.iter().enumerate() {
        let pw = x.norm_sqr() * scale;
        if pw <= 1e-12 * largest {
            continue;
        }
        let harmonic = if m <= n / 2 {
            m as f64
        } else {
            m as f64 - n as f64
        };
        let f = (w + 2.0 * std::f64::consts::PI * harmonic / t_unit) / (2.0 * std::f64::consts::PI);
        target.f_hz.push(f.abs());
        target.mean_square.push(density * pw);
    }
}
