//! The report's sinusoidal irregularity (§3.4, Eqs. 41-46).

use serde::{Deserialize, Serialize};

use super::Irregularity;
use crate::error::{Result, invalid, require_positive};

/// y0(x) = d sin(π r_l x / L), x from each span's start (Eq. 41-42).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SineIrregularity {
    /// d, m.
    pub depth_m: f64,
    /// r_l (Eq. 44): the profile has r_l half-waves per span.
    pub length_ratio: f64,
}

impl SineIrregularity {
    /// Checks the depth and the length ratio.
    pub fn validate(&self) -> Result<()> {
        if !self.depth_m.is_finite() {
            return Err(invalid("depth_m", self.depth_m, "a finite number"));
        }
        require_positive("length_ratio", self.length_ratio)
    }

    /// From the depth ratio r_d = d / y_m (Eq. 43).
    pub fn from_depth_ratio(
        depth_ratio: f64,
        reference_deflection_m: f64,
        length_ratio: f64,
    ) -> Self {
        SineIrregularity {
            depth_m: depth_ratio * reference_deflection_m,
            length_ratio,
        }
    }

    /// r_l from the report's coefficient k, k Ω = π r_l (Eq. 45), with Ω = ω_1/ω_p.
    pub fn length_ratio_from_k(k: f64, frequency_ratio: f64) -> f64 {
        k * frequency_ratio / std::f64::consts::PI
    }
}

impl Irregularity for SineIrregularity {
    fn at(&self, x_m: f64, span_m: f64) -> (f64, f64) {
        let kx = std::f64::consts::PI * self.length_ratio / span_m;
        let (s, c) = (kx * x_m).sin_cos();
        (self.depth_m * s, self.depth_m * kx * c)
    }

    fn integral(&self, x0_m: f64, x1_m: f64, span_m: f64) -> f64 {
        // ∫ d sin(kx) dx = d (cos kx0 − cos kx1)/k = 2d sin(k(x0 + x1)/2) sin(k(x1 − x0)/2)/k,
        // the product form keeping its digits over a short interval.
        let kx = std::f64::consts::PI * self.length_ratio / span_m;
        2.0 * self.depth_m * (0.5 * kx * (x0_m + x1_m)).sin() * (0.5 * kx * (x1_m - x0_m)).sin()
            / kx
    }

    fn steps_at_joints(&self, _span_m: f64) -> bool {
        // sin(π r_l) is zero for a whole r_l, to rounding that `at` would show.
        self.depth_m != 0.0 && self.length_ratio.fract() != 0.0
    }

    fn max_wavenumber_rad_per_m(&self, span_m: f64) -> f64 {
        std::f64::consts::PI * self.length_ratio / span_m
    }

    fn as_sine(&self) -> Option<&SineIrregularity> {
        Some(self)
    }

    fn describe(&self, span_m: f64) -> String {
        format!(
            "sine y0 = d sin(π r_l x/L) from each span's start: d = {:.4} mm, r_l = {:.4} half-waves a span (wavelength {:.3} m)",
            self.depth_m * 1e3,
            self.length_ratio,
            2.0 * span_m / self.length_ratio
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sine without its closed-form integral: the trait's default quadrature.
    #[derive(Debug)]
    struct Quadrature(SineIrregularity);

    impl Irregularity for Quadrature {
        fn at(&self, x_m: f64, span_m: f64) -> (f64, f64) {
            self.0.at(x_m, span_m)
        }
        fn max_wavenumber_rad_per_m(&self, span_m: f64) -> f64 {
            self.0.max_wavenumber_rad_per_m(span_m)
        }
    }

    #[test]
    fn the_integral_is_the_profiles_over_the_interval() {
        // Against composite Simpson on 20 000 panels (its error, L h⁴ k⁴ d/180, is at most 2e-10 d
        // here, at r_l = 40 over a whole span; the tolerance is 1e-9 d a metre of interval),
        // over intervals long and short, for whole and fractional half-waves a span.
        for (rl, span) in [(2.0, 24.858), (3.7, 31.0), (40.0, 24.858)] {
            let s = SineIrregularity {
                depth_m: 0.004,
                length_ratio: rl,
            };
            for (x0, x1) in [(0.0, span), (1.3, 7.492), (10.0, 10.001), (5.0, 5.0)] {
                let n = 20_000;
                let h = (x1 - x0) / n as f64;
                let simpson = (0..=n)
                    .map(|i| {
                        let w = if i == 0 || i == n {
                            1.0
                        } else if i % 2 == 1 {
                            4.0
                        } else {
                            2.0
                        };
                        w * s.at(x0 + i as f64 * h, span).0
                    })
                    .sum::<f64>()
                    * h
                    / 3.0;
                let exact = s.integral(x0, x1, span);
                // The trait's own quadrature, which a profile without a closed form takes:
                // 64 panels of three-point Gauss–Legendre, whose error is about
                // 5e-7 h (kh)⁶ d a panel, 5e-10 d over the span at r_l = 3.7 (kh = 0.19), but
                // 7e-4 d at r_l = 40 (kh = 2, a wave in three panels), so only where the
                // panels resolve the waves.
                let gauss = Quadrature(s).integral(x0, x1, span);
                assert!(
                    rl > 4.0 || (gauss - exact).abs() <= 1e-9 * s.depth_m * (x1 - x0).max(1e-3),
                    "r_l {rl}, [{x0}, {x1}]: Gauss {gauss} against {exact}"
                );
                assert!(
                    (exact - simpson).abs() <= 1e-9 * s.depth_m * (x1 - x0).max(1e-3),
                    "r_l {rl}, [{x0}, {x1}]: {exact} against {simpson}"
                );
            }
        }
    }
}
