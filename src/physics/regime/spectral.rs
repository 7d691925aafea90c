//! The stationary ride over random roughness, without Monte Carlo: the exact mean squares of
//! the vehicle's signals by the frequency-domain integral over the roughness band
//! (docs/model.md §8).
//!
//! - **Rigid guideway** (`SpectralRoute::RigidClosedForm`): the vehicle is linear and
//!   time-invariant, so a profile line cos(Ωx + φ) met at speed v is a harmonic input at
//!   ω = Ωv, and each channel's mean square is ∫ |H(Ωv)|² S(Ω) dΩ, H the vehicle's closed-form
//!   response (`VehicleStateSpace::cabin_response`).
//! - **Flexible guideway** (`SpectralRoute::FloquetLines`): the system is periodic in time,
//!   with the unit crossing time T. The response to the complex line e^{iΩx} is a Bloch wave:
//!   the vehicle's entry state on unit n is e^{iΩnU} ẑ, so one crossing fixes it,
//!   ẑ = (e^{iΩU} I − M)⁻¹ b̂, with M the unit map of the homogeneous columns and b̂ the exit
//!   state of the crossing driven by the line (its cosine and sine columns). Over the unit the
//!   response is r(t) = e^{iΩvt} p(t) with p periodic: its Fourier lines P_m sit at
//!   Ωv/2π + m/T, and a real line of random phase with a²/2 = S(Ω) dΩ contributes
//!   S(Ω) dΩ |P_m|² at each. Exact but for the time grid and the Ω quadrature.
//!
//! Both add the periodic response to the weight and any per-span irregularity (the steady
//! state's own lines), which is uncorrelated with the random part.

use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::{Analysis, prepare, steady_state};
use crate::error::{Error, Result, invalid};
use crate::physics::System;
use crate::physics::crossing::{ColumnRecords, ColumnStart, Crossing, channel, unit_vehicle_state};
use crate::physics::excitation::{Profile, Roughness, log_quadrature};
use crate::physics::response::CabinSpectra;
use crate::physics::vehicle::VehicleState;
use crate::signal::LineSpectrum;
use crate::signal::spectrum::fft_in_place;

/// How a spectral case was computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpectralRoute {
    /// The closed-form frequency response of the vehicle on a rigid guideway.
    RigidClosedForm,
    /// Floquet-Bloch lines of the periodic vehicle-guideway system, one crossing each.
    FloquetLines,
}

impl SpectralRoute {
    /// Its key in summaries.
    pub fn name(self) -> &'static str {
        match self {
            SpectralRoute::RigidClosedForm => "rigid-closed-form",
            SpectralRoute::FloquetLines => "floquet-lines",
        }
    }
}

/// The spectral solution of one case.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectral {
    /// The vehicle's signals as mean-square lines: the random part plus the periodic one.
    pub spectra: CabinSpectra,
    /// The route taken.
    pub route: SpectralRoute,
    /// Ω quadrature nodes (spectral lines of the roughness) used.
    pub lines: usize,
    /// Time steps per unit crossing (flexible guideway; 0 on a rigid one).
    pub steps_per_unit: usize,
}

/// Ω panels (4 Gauss-Legendre nodes each, log-spaced) over the band on a rigid guideway: the
/// closed form is cheap, so enough for the sharpest suspension resonance a design may reach
/// (ζ = 0.05, a relative width of 10 %, against panels of ln(80)/96 = 4.6 %).
pub const RIGID_PANELS: usize = 96;
/// Ω panels on a flexible guideway: each node costs two crossings. 12 panels (48 lines) give a_w
/// within 2e-5 and the r.m.s. strokes within 1e-3 of 48 panels for TR06 at 200 and 400 km/h,
/// baseline and softest suspension (measured; docs/performance.md).
pub const FLOQUET_PANELS: usize = 12;

/// The stationary spectra of the vehicle's signals over `roughness` at `speed_m_s`.
pub fn spectral(
    system: &System,
    roughness: &Roughness,
    speed_m_s: f64,
    analysis: &Analysis,
) -> Result<Spectral> {
    roughness.validate()?;
    if system.measured.is_some() || system.alignment.is_some() {
        return Err(invalid(
            "regime",
            "spectral",
            "a random profile alone: a measured profile or a vertical curve needs the line regime",
        ));
    }
    // A maglev train's map carries the units under it (`maglev::spectral`).
    if let crate::physics::vehicle::Vehicle::MaglevTrain(t) = &system.vehicle {
        if !system.guideway.is_flexible() {
            if system.irregularity.is_some() {
                return Err(invalid(
                    "irregularity",
                    "a per-span profile",
                    "random roughness alone under a maglev train on a rigid guideway (its steady \
                     ride over a per-span profile there is not built)",
                ));
            }
            let nodes = log_quadrature_nodes(roughness, RIGID_PANELS);
            return Ok(Spectral {
                spectra: super::maglev::maglev_rigid_spectral(t, roughness, speed_m_s, &nodes),
                route: SpectralRoute::RigidClosedForm,
                lines: nodes.len(),
                steps_per_unit: 0,
            });
        }
        let nodes = log_quadrature_nodes(roughness, FLOQUET_PANELS);
        let (spectra, steps) =
            super::maglev::maglev_spectral(system, t, roughness, speed_m_s, analysis, &nodes)?;
        return Ok(Spectral {
            spectra,
            route: SpectralRoute::FloquetLines,
            lines: nodes.len(),
            steps_per_unit: steps,
        });
    }
    // The periodic part: the weight crossing the spans, and any per-span irregularity.
    let mut periodic = system.clone();
    periodic.roughness = None;
    let steady = steady_state(&periodic, speed_m_s, analysis)?;
    let mut spectra = CabinSpectra::of_record(&steady.record);
    let (random, route, lines, steps) = if !system.guideway.is_flexible() {
        let nodes = log_quadrature_nodes(roughness, RIGID_PANELS);
        (
            rigid_lines(system, roughness, speed_m_s, &nodes),
            SpectralRoute::RigidClosedForm,
            nodes.len(),
            0,
        )
    } else {
        let nodes = log_quadrature_nodes(roughness, FLOQUET_PANELS);
        let (s, steps) = floquet_lines(system, roughness, speed_m_s, analysis, &nodes)?;
        (s, SpectralRoute::FloquetLines, nodes.len(), steps)
    };
    spectra.add(&random);
    Ok(Spectral {
        spectra,
        route,
        lines,
        steps_per_unit: steps,
    })
}

fn log_quadrature_nodes(roughness: &Roughness, panels: usize) -> Vec<(f64, f64)> {
    let (lo, hi) = roughness.band_rad_m();
    log_quadrature(lo, hi, panels)
}

/// The rigid guideway: S(Ω) dΩ |H(Ωv)|² at Ωv/2π for every node.
fn rigid_lines(
    system: &System,
    roughness: &Roughness,
    speed_m_s: f64,
    nodes: &[(f64, f64)],
) -> CabinSpectra {
    let ss = system.vehicle.state_space();
    let mut out = CabinSpectra::default();
    for &(omega, weight) in nodes {
        let w = omega * speed_m_s;
        let h = ss.cabin_response(w);
        let ms = roughness.spectrum.density(omega) * weight;
        for (ch, hk) in out.channels_mut().into_iter().zip(h) {
            ch.f_hz.push(w / (2.0 * std::f64::consts::PI));
            ch.mean_square.push(ms * hk.norm_sqr());
        }
    }
    out
}

/// A profile line cos(Ωx) or sin(Ωx) along the line.
#[derive(Debug)]
struct Harmonic {
    omega: f64,
    sine: bool,
}

impl Profile for Harmonic {
    fn at(&self, x_m: f64) -> (f64, f64) {
        let (s, c) = (self.omega * x_m).sin_cos();
        if self.sine {
            (s, self.omega * c)
        } else {
            (c, -self.omega * s)
        }
    }
    fn max_wavenumber_rad_per_m(&self) -> f64 {
        self.omega
    }
}

/// The four channels of every column on the crossing's uniform grid: [column][channel][k].
fn channel_series(rec: &ColumnRecords, samples: usize) -> Vec<[Vec<f64>; 4]> {
    let order = [
        channel::ACC_S,
        channel::ACC_P,
        channel::STROKE_S,
        channel::STROKE_P,
    ];
    (0..rec.columns)
        .map(|c| {
            order.map(|k| {
                (0..samples)
                    .map(|s| rec.outputs[(s * rec.columns + c) * channel::COUNT + k])
                    .collect()
            })
        })
        .collect()
}

/// The flexible guideway: one Bloch wave per node, from a cosine and a sine crossing and the
/// homogeneous columns they share.
fn floquet_lines(
    system: &System,
    roughness: &Roughness,
    speed_m_s: f64,
    analysis: &Analysis,
    nodes: &[(f64, f64)],
) -> Result<(CabinSpectra, usize)> {
    let p = prepare(system, speed_m_s, analysis)?;
    // The random part alone: no weight, no pulsation, no per-span irregularity.
    let mut ss = p.ss.clone();
    ss.weight_n = 0.0;
    ss.pulsating_n = 0.0;
    let (_, hi) = roughness.band_rad_m();
    let mut cr = Crossing::new(
        &p.basis,
        &ss,
        None,
        analysis.coupling,
        analysis.contact_velocity,
        speed_m_s,
        &analysis.resolution,
        hi,
    )?;
    let nz = ss.states;
    let n = cr.steps; // the uniform grid t = k dt, k < steps (no joint steps here)
    let t_unit = n as f64 * cr.dt_s;
    let unit = p.basis.unit_length_m();
    let mut rec = ColumnRecords::default();
    let homogeneous: Vec<ColumnStart> = (0..nz)
        .map(|j| ColumnStart {
            vehicle: unit_vehicle_state(j),
            forcing: 0.0,
        })
        .collect();
    cr.run(&homogeneous, 0.0, &mut rec);
    let m = DMatrix::from_fn(nz, nz, |i, j| Complex::from(rec.exit_vehicle[j][i]));
    let hom = channel_series(&rec, n);

    let mut out = CabinSpectra::default();
    let particular = [ColumnStart {
        vehicle: VehicleState::zeros(),
        forcing: 1.0,
    }];
    let mut parts = Vec::with_capacity(2);
    let mut demodulate = vec![Complex::new(0.0, 0.0); n];
    let mut p_t = vec![rustfft::num_complex::Complex::new(0.0, 0.0); n];
    for &(omega, weight) in nodes {
        parts.clear();
        for sine in [false, true] {
            cr.set_profile(None, Some((&Harmonic { omega, sine }, 0.0)));
            cr.run(&particular, 0.0, &mut rec);
            let exit: Vec<f64> = (0..nz).map(|i| rec.exit_vehicle[0][i]).collect();
            parts.push((exit, channel_series(&rec, n).remove(0)));
        }
        // ẑ = (e^{iΩU} I − M)⁻¹ b̂, b̂ = b_cos + i b_sin.
        let phase = Complex::from_polar(1.0, omega * unit);
        let a = DMatrix::from_fn(nz, nz, |i, j| {
            let d = if i == j { phase } else { Complex::from(0.0) };
            d - m[(i, j)]
        });
        let b = DVector::from_fn(nz, |i, _| Complex::new(parts[0].0[i], parts[1].0[i]));
        let z = if nz == 0 {
            DVector::zeros(0)
        } else {
            a.lu()
                .solve(&b)
                .ok_or_else(|| Error::Numerical("the Bloch system is singular".into()))?
        };
        let density = roughness.spectrum.density(omega) * weight;
        let w = omega * speed_m_s;
        // e^{−iωt_k}, once for the four channels (by rotation, renormalised every 64 steps).
        let step = Complex::from_polar(1.0, -w * cr.dt_s);
        let mut turn = Complex::new(1.0, 0.0);
        for (k, slot) in demodulate.iter_mut().enumerate() {
            if k % 64 == 0 {
                turn = Complex::from_polar(1.0, -w * k as f64 * cr.dt_s);
            }
            *slot = turn;
            turn *= step;
        }
        for (ch, target) in out.channels_mut().into_iter().enumerate() {
            for k in 0..n {
                let mut r = Complex::new(parts[0].1[ch][k], parts[1].1[ch][k]);
                for j in 0..nz {
                    r += z[j] * hom[j][ch][k];
                }
                p_t[k] = rustfft::num_complex::Complex::new(0.0, 0.0) + to_fft(r * demodulate[k]);
            }
            add_bloch_lines(target, &mut p_t, w, t_unit, density);
        }
    }
    Ok((out, n))
}

/// nalgebra's complex number as rustfft's (the same num-complex type under two paths).
fn to_fft(c: Complex<f64>) -> rustfft::num_complex::Complex<f64> {
    rustfft::num_complex::Complex::new(c.re, c.im)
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
