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

use super::analysis::Analysis;
use super::bloch::{FLOQUET_PANELS, RIGID_PANELS, add_bloch_lines, log_quadrature_nodes};
use super::outcome::{Spectral, SpectralRoute};
use super::point::Point;
use super::steady::point_steady;
use crate::error::{Error, Result};
use crate::physics::System;
use crate::physics::crossing::{ColumnRecords, ColumnStart, Crossing, channel, unit_vehicle_state};
use crate::physics::excitation::{Profile, Roughness};
use crate::physics::response::CabinSpectra;
use crate::physics::vehicle::VehicleState;

/// A point vehicle's stationary spectra over `roughness` at `speed_m_s` (the roughness and
/// the system already checked by the hallway, `regime::spectral`).
pub(super) fn point_spectral(
    system: &System,
    roughness: &Roughness,
    speed_m_s: f64,
    analysis: &Analysis,
) -> Result<Spectral> {
    // The periodic part: the weight crossing the spans, and any per-span irregularity.
    let mut periodic = system.clone();
    periodic.roughness = None;
    let steady = point_steady(&periodic, speed_m_s, analysis)?;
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
    let p = Point::prepare(system, speed_m_s, analysis)?;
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
