//! Profiles along the whole line: a random roughness realisation, a measured profile, a
//! vertical alignment. Unlike an `Irregularity`, which repeats with every span, a profile is a
//! function of the position x along the line (x = 0 where the first unit starts), so the
//! vehicle meets a different surface on every span.

use std::sync::Arc;

use crate::error::{Result, invalid};

/// A running-surface profile along the line, positive downward like the deflection.
pub trait Profile: Send + Sync + std::fmt::Debug {
    /// Elevation y0 (m, downward positive) and slope dy0/dx at `x_m` along the line.
    fn at(&self, x_m: f64) -> (f64, f64);

    /// The fastest spatial wavenumber in the profile, rad/m; sets the time step.
    fn max_wavenumber_rad_per_m(&self) -> f64;
}

/// A profile on a uniform grid, interpolated by cubic Hermite polynomials through the
/// samples and their slopes (so the slope is the interpolant's own derivative). Outside the
/// grid it continues level at its end values.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledProfile {
    /// x of the first sample, m.
    pub x0_m: f64,
    /// Grid spacing, m.
    pub dx_m: f64,
    /// Elevations, m.
    pub y_m: Vec<f64>,
    /// Slopes dy/dx.
    pub slope: Vec<f64>,
    /// The band's largest wavenumber, rad/m.
    pub max_wavenumber_rad_per_m: f64,
}

impl Profile for SampledProfile {
    fn at(&self, x_m: f64) -> (f64, f64) {
        let n = self.y_m.len();
        let s = (x_m - self.x0_m) / self.dx_m;
        if n == 0 {
            return (0.0, 0.0);
        }
        if s.is_nan() || s <= 0.0 {
            return (self.y_m[0], 0.0);
        }
        let i = s.floor() as usize;
        if i + 1 >= n {
            return (self.y_m[n - 1], 0.0);
        }
        let t = s - i as f64;
        let h = self.dx_m;
        let (y0, y1) = (self.y_m[i], self.y_m[i + 1]);
        let (m0, m1) = (self.slope[i] * h, self.slope[i + 1] * h);
        // Cubic Hermite basis on [0, 1] and its derivative.
        let (t2, t3) = (t * t, t * t * t);
        let y = (2.0 * t3 - 3.0 * t2 + 1.0) * y0
            + (t3 - 2.0 * t2 + t) * m0
            + (-2.0 * t3 + 3.0 * t2) * y1
            + (t3 - t2) * m1;
        let dy = (6.0 * t2 - 6.0 * t) * y0
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (-6.0 * t2 + 6.0 * t) * y1
            + (3.0 * t2 - 2.0 * t) * m1;
        (y, dy / h)
    }

    fn max_wavenumber_rad_per_m(&self) -> f64 {
        self.max_wavenumber_rad_per_m
    }
}

/// A measured (or externally generated) profile: points (x, y), interpolated linearly, taken
/// relative to its first point so the vehicle meets no step where the line starts. Before
/// the first point and after the last it continues level.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredProfile {
    /// Positions, m (strictly increasing).
    pub x_m: Vec<f64>,
    /// Elevations relative to the first point, m (downward positive).
    pub y_m: Vec<f64>,
}

impl MeasuredProfile {
    /// From points; refuses fewer than two, unordered or non-finite ones.
    pub fn new(points: &[(f64, f64)]) -> Result<Self> {
        if points.len() < 2 {
            return Err(invalid(
                "profile",
                points.len(),
                "at least two points (x_m, y_m)",
            ));
        }
        for (i, w) in points.windows(2).enumerate() {
            if w[1].0.partial_cmp(&w[0].0) != Some(std::cmp::Ordering::Greater) {
                return Err(invalid(
                    "profile.x_m",
                    w[1].0,
                    &format!(
                        "strictly increasing positions (row {} after {})",
                        i + 2,
                        w[0].0
                    ),
                ));
            }
        }
        if let Some((x, y)) = points
            .iter()
            .find(|(x, y)| !(x.is_finite() && y.is_finite()))
        {
            return Err(invalid("profile", format!("({x}, {y})"), "finite numbers"));
        }
        let y_first = points[0].1;
        Ok(MeasuredProfile {
            x_m: points.iter().map(|p| p.0).collect(),
            y_m: points.iter().map(|p| p.1 - y_first).collect(),
        })
    }

    /// What the profile is, in words with its numbers, for `check`.
    pub fn describe(&self) -> String {
        let (lo, hi) = self
            .y_m
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
                (a.min(*y), b.max(*y))
            });
        format!(
            "measured profile, {} points from {} to {} m (spacing down to {:.4} m), elevations \
             {:.3} to {:.3} mm relative to the first point, linear between points",
            self.x_m.len(),
            self.x_m[0],
            self.x_m[self.x_m.len() - 1],
            self.min_spacing_m(),
            lo * 1e3,
            hi * 1e3
        )
    }

    /// The shortest spacing between points, m.
    pub fn min_spacing_m(&self) -> f64 {
        self.x_m
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min)
    }
}

impl Profile for MeasuredProfile {
    fn at(&self, x_m: f64) -> (f64, f64) {
        let n = self.x_m.len();
        if x_m <= self.x_m[0] {
            return (self.y_m[0], 0.0);
        }
        if x_m >= self.x_m[n - 1] {
            return (self.y_m[n - 1], 0.0);
        }
        // The segment [x_i, x_{i+1}) holding x.
        let i = self.x_m.partition_point(|&p| p <= x_m) - 1;
        let slope = (self.y_m[i + 1] - self.y_m[i]) / (self.x_m[i + 1] - self.x_m[i]);
        (self.y_m[i] + slope * (x_m - self.x_m[i]), slope)
    }

    fn max_wavenumber_rad_per_m(&self) -> f64 {
        // A kink at every point: resolve the shortest segment as half a wave.
        std::f64::consts::PI / self.min_spacing_m()
    }
}

/// The sum of several profiles (roughness on an alignment, say).
#[derive(Clone, Debug, Default)]
pub struct SumProfile {
    /// The parts.
    pub parts: Vec<Arc<dyn Profile>>,
}

impl Profile for SumProfile {
    fn at(&self, x_m: f64) -> (f64, f64) {
        self.parts.iter().fold((0.0, 0.0), |(y, s), p| {
            let (py, ps) = p.at(x_m);
            (y + py, s + ps)
        })
    }

    fn max_wavenumber_rad_per_m(&self) -> f64 {
        self.parts
            .iter()
            .map(|p| p.max_wavenumber_rad_per_m())
            .fold(0.0, f64::max)
    }
}

/// A line profile with its running integral, for loads spread over a length (a maglev
/// train's magnets: `regime::maglev`): the profile is resampled on a uniform grid from x = 0,
/// λ/16 of its shortest wave λ = 2π/Ω_max (a roughness realisation's own grid, so that the two
/// interpolants are the same), at most 0.5 m, and read between samples by the cubic Hermite
/// through the samples' values and slopes; its integral is that interpolant's, in closed form.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileIntegral {
    grid: SampledProfile,
    /// ∫ y dx from 0 to each sample, m².
    running: Vec<f64>,
}

impl ProfileIntegral {
    /// `profile` over [0, `length_m`].
    pub fn new(profile: &dyn Profile, length_m: f64) -> Self {
        let omega = profile.max_wavenumber_rad_per_m();
        let dx = if omega > 0.0 {
            (2.0 * std::f64::consts::PI / (16.0 * omega)).min(0.5)
        } else {
            0.5
        };
        let n = (length_m.max(0.0) / dx).ceil() as usize + 2;
        let (y_m, slope): (Vec<f64>, Vec<f64>) = (0..n).map(|i| profile.at(i as f64 * dx)).unzip();
        let mut running = Vec::with_capacity(n);
        running.push(0.0);
        for i in 1..n {
            // A cubic Hermite's integral over its cell: h (y0 + y1)/2 + h² (s0 − s1)/12.
            let cell =
                0.5 * dx * (y_m[i - 1] + y_m[i]) + dx * dx * (slope[i - 1] - slope[i]) / 12.0;
            running.push(running[i - 1] + cell);
        }
        ProfileIntegral {
            grid: SampledProfile {
                x0_m: 0.0,
                dx_m: dx,
                y_m,
                slope,
                max_wavenumber_rad_per_m: omega,
            },
            running,
        }
    }

    /// ∫ y dx from 0 to `x_m`, m² (the profile continues level beyond its grid).
    pub fn integral_to(&self, x_m: f64) -> f64 {
        let g = &self.grid;
        let n = g.y_m.len();
        if n == 0 || x_m <= 0.0 {
            return x_m.min(0.0) * g.y_m.first().copied().unwrap_or(0.0);
        }
        let s = x_m / g.dx_m;
        let i = s.floor() as usize;
        if i + 1 >= n {
            return self.running[n - 1] + (x_m - (n - 1) as f64 * g.dx_m) * g.y_m[n - 1];
        }
        let (t, h) = (s - i as f64, g.dx_m);
        let (t2, t3, t4) = (t * t, t * t * t, t * t * t * t);
        // The Hermite basis functions' integrals from 0 to t.
        let (y0, y1) = (g.y_m[i], g.y_m[i + 1]);
        let (m0, m1) = (g.slope[i] * h, g.slope[i + 1] * h);
        let part = (0.5 * t4 - t3 + t) * y0
            + (0.25 * t4 - 2.0 * t3 / 3.0 + 0.5 * t2) * m0
            + (-0.5 * t4 + t3) * y1
            + (0.25 * t4 - t3 / 3.0) * m1;
        self.running[i] + h * part
    }
}

impl Profile for ProfileIntegral {
    fn at(&self, x_m: f64) -> (f64, f64) {
        self.grid.at(x_m)
    }
    fn max_wavenumber_rad_per_m(&self) -> f64 {
        self.grid.max_wavenumber_rad_per_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::excitation::{Alignment, CurveKind, VerticalCurve};

    /// A cosine of wavenumber k, a profile's shortest wave.
    #[derive(Debug)]
    struct Cosine(f64);

    impl Profile for Cosine {
        fn at(&self, x_m: f64) -> (f64, f64) {
            (
                1e-3 * (self.0 * x_m).cos(),
                -1e-3 * self.0 * (self.0 * x_m).sin(),
            )
        }
        fn max_wavenumber_rad_per_m(&self) -> f64 {
            self.0
        }
    }

    #[test]
    fn the_running_integral_is_the_profiles_own_in_closed_form() {
        // A cosine A cos kx at its own shortest wave (16 samples a wave, h = λ/16): ∫ from 0
        // to x is A sin(kx)/k, within x h⁴ A k⁴/720, the cubic Hermite's integration error
        // (h⁵ f⁗/720 a cell, as the corrected trapezoid's); a vertical curve, a quadratic and
        // then a line, which the Hermite carries exactly: to rounding.
        let (amplitude, k) = (1e-3, 2.0 * std::f64::consts::PI);
        let p = ProfileIntegral::new(&Cosine(k), 30.0);
        let h = 1.0 / 16.0;
        for x in [0.0, 0.3, 1.0, 7.77, 29.5] {
            let exact = amplitude * (k * x).sin() / k;
            let bound = x.max(h) * h.powi(4) * amplitude * k.powi(4) / 720.0;
            assert!(
                (p.integral_to(x) - exact).abs() <= bound,
                "{x}: {}",
                p.integral_to(x)
            );
        }
        let sag = Alignment {
            curves: vec![VerticalCurve {
                start_m: 2.0,
                length_m: 10.0,
                radius_m: 500.0,
                kind: CurveKind::Sag,
            }],
        };
        let q = ProfileIntegral::new(&sag, 20.0);
        // −∫ (x − 2)²/1000 from 2 to 12, then the grade's −(0.1 + (x − 12)/50).
        let exact = |x: f64| {
            let s = (x.min(12.0) - 2.0).max(0.0);
            let after = (x - 12.0).max(0.0);
            -(s * s * s / 3000.0) - (0.1 * after + after * after / 100.0)
        };
        for x in [1.0, 2.0, 5.5, 12.0, 17.3] {
            assert!(
                (q.integral_to(x) - exact(x)).abs() < 1e-12,
                "{x}: {}",
                q.integral_to(x)
            );
        }
    }
}
