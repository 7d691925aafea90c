//! A maglev train's stationary ride over random roughness by Floquet-Bloch lines, as the
//! point vehicle's (`regime::spectral`, docs/model.md §8), on the train's unit map (§12).
//!
//! The train over the units is periodic in time with the unit's crossing time T, and linear.
//! A complex line e^{iΩx} of the profile along the line drives a Bloch wave: the entry state
//! (the vehicle and the units still under the train) on unit n is e^{iΩnU} ẑ, so one unit of
//! travel fixes it, ẑ = (e^{iΩU} I − A)⁻¹ b̂, with A the unit map's homogeneous columns and
//! b̂ the exit of the run driven by the line alone (its cosine and sine runs, no weight). Each
//! frame meets the line's mean over its magnet, so a line of wavenumber Ω reaches it as
//! sin(Ωa/2)/(Ωa/2) of itself. Over the unit the response is r(t) = e^{iΩvt} p(t), p periodic,
//! whose Fourier lines P_m at Ωv/2π + m/T carry S(Ω) dΩ |P_m|² each.

use nalgebra::{Complex, DMatrix, DVector};

use super::coupled::Coupled;
use super::layout::{coupled, embed_index, shift};
use super::series::{VehicleSeries, record_run};
use super::shapes::{Slots, Surface};
use super::steady::steady_with_points;
use super::stepper::{Lawson4, time_grid};
use crate::error::{Error, Result, invalid};
use crate::physics::System;
use crate::physics::excitation::Roughness;
use crate::physics::regime::analysis::Analysis;
use crate::physics::regime::bloch::{
    FLOQUET_PANELS, RIGID_PANELS, add_bloch_lines, log_quadrature_nodes,
};
use crate::physics::regime::outcome::{Spectral, SpectralRoute};
use crate::physics::response::{CabinRecord, CabinSpectra};
use crate::physics::vehicle::MaglevTrain;

/// A maglev train's stationary spectra over `roughness` at `speed_m_s`: in closed form on a
/// rigid guideway (`maglev_rigid_spectral`), by Floquet-Bloch lines on a flexible one
/// (`maglev_spectral`).
pub(in crate::physics::regime) fn maglev_spectral_case(
    system: &System,
    train: &MaglevTrain,
    roughness: &Roughness,
    speed_m_s: f64,
    analysis: &Analysis,
) -> Result<Spectral> {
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
            spectra: maglev_rigid_spectral(train, roughness, speed_m_s, &nodes),
            route: SpectralRoute::RigidClosedForm,
            lines: nodes.len(),
            steps_per_unit: 0,
        });
    }
    let nodes = log_quadrature_nodes(roughness, FLOQUET_PANELS);
    let (spectra, steps) = maglev_spectral(system, train, roughness, speed_m_s, analysis, &nodes)?;
    Ok(Spectral {
        spectra,
        route: SpectralRoute::FloquetLines,
        lines: nodes.len(),
        steps_per_unit: steps,
    })
}

/// The train's stationary spectra over `roughness` at `speed_m_s` on rigid ground, in closed
/// form at the Ω quadrature `nodes`: the cars ride apart (nothing couples them there), each
/// frame f meets the line's mean over its magnet, r_f = e^{−iΩ(o_f + a/2)} sin(Ωa/2)/(Ωa/2) for
/// e^{iΩvt} (o_f its front's offset), and one car's (K − ω²M + iωC) Y = −K_u(iω) r on the
/// frames' rows (the stage's dynamic stiffness, k_p + iωc_p for the report's spring) is
/// solved at ω = Ωv (the car of `MaglevTrain::car_dynamics`). The spectra are
/// those of the cabin point (nose, centre or tail) of the largest r.m.s. acceleration, with
/// the frame nearest it; the weight is static there, so there is no periodic part.
fn maglev_rigid_spectral(
    train: &MaglevTrain,
    roughness: &Roughness,
    speed_m_s: f64,
    nodes: &[(f64, f64)],
) -> CabinSpectra {
    let d = train.car_dynamics();
    let (nf, dofs) = (train.frames_per_car(), d.dofs);
    let offsets = train.magnet_offsets_m();
    let a = train.magnet_length_m;
    let half = 0.5 * train.car_length_m;
    let nearest = |e: f64| {
        (0..nf)
            .min_by(|&i, &j| {
                (d.lever_m[i] - e)
                    .abs()
                    .total_cmp(&(d.lever_m[j] - e).abs())
            })
            .unwrap_or(0)
    };
    let points: Vec<(f64, usize)> = [half, 0.0, -half].map(|e| (e, nearest(e))).into();
    let mut out = vec![CabinSpectra::default(); points.len()];
    for &(omega, weight) in nodes {
        let w = omega * speed_m_s;
        // The stage's dynamic stiffnesses at iω: its own k_y + iω c_y are in the car's K and
        // C, and what its internal states add goes on the frames' diagonal.
        let [ky, ku] = d.stage.dynamic_stiffness(Complex::new(0.0, w));
        let states = d.stage.states > 0;
        let own = ky
            - Complex::new(
                d.stage.frame_stiffness_n_per_m,
                w * d.stage.frame_damping_ns_per_m,
            );
        let mut m = DMatrix::from_fn(dofs, dofs, |i, j| {
            let diag = if i == j { -w * w } else { 0.0 };
            Complex::new(diag + d.minv_k[i * dofs + j], w * d.minv_c[i * dofs + j])
        });
        if states {
            for i in 0..nf {
                m[(i, i)] += own / train.frame_mass_kg;
            }
        }
        let x = 0.5 * omega * a;
        let sinc = if x == 0.0 { 1.0 } else { x.sin() / x };
        let r = |f: usize| Complex::from_polar(sinc, -omega * (offsets[f] + 0.5 * a));
        let rhs = DVector::from_fn(dofs, |i, _| {
            if i < nf {
                -ku * r(i) / train.frame_mass_kg
            } else {
                Complex::new(0.0, 0.0)
            }
        });
        let Some(y) = m.lu().solve(&rhs) else {
            continue;
        };
        // The cabin floor at lever arm e (bounce plus pitch).
        let floor = |e: f64| {
            y[nf]
                + if d.pitch {
                    y[nf + 1] * e
                } else {
                    Complex::from(0.0)
                }
        };
        let density = roughness.spectrum.density(omega) * weight;
        let f_hz = w / (2.0 * std::f64::consts::PI);
        for (target, &(e, f)) in out.iter_mut().zip(&points) {
            let h = [
                floor(e) * (-w * w),
                y[f] * (-w * w),
                floor(d.lever_m[f]) - y[f],
                y[f] + r(f),
            ];
            for (line, hk) in target.channels_mut().into_iter().zip(h) {
                line.f_hz.push(f_hz);
                line.mean_square.push(density * hk.norm_sqr());
            }
        }
    }
    let mean_square = |s: &CabinSpectra| s.secondary_acc.mean_square.iter().sum::<f64>();
    out.into_iter()
        .max_by(|a, b| mean_square(a).total_cmp(&mean_square(b)))
        .unwrap_or_default()
}

/// One unit's run of the random part: its exit as the next entry, and each cabin point's
/// four comfort channels over the unit's samples, [point][channel][k].
struct UnitRun {
    exit: Vec<f64>,
    points: Vec<[Vec<f64>; 4]>,
}

/// The four channels of a record, in `CabinRecord`'s order.
fn channels(r: CabinRecord) -> [Vec<f64>; 4] {
    [
        r.secondary_acc_m_s2,
        r.primary_acc_m_s2,
        r.secondary_stroke_m,
        r.primary_stroke_m,
    ]
}

/// The stationary spectra of the train's signals over `roughness` at `speed_m_s`, at the
/// cabin point (with the frame nearest it) of the largest r.m.s. acceleration, the periodic
/// part (the weight over the spans and any per-span irregularity) and the random one added:
/// the spectra, and the steps a unit the random part took.
fn maglev_spectral(
    system: &System,
    train: &MaglevTrain,
    roughness: &Roughness,
    speed_m_s: f64,
    analysis: &Analysis,
    nodes: &[(f64, f64)],
) -> Result<(CabinSpectra, usize)> {
    let mut periodic = system.clone();
    periodic.roughness = None;
    let (_, points) = steady_with_points(&periodic, train, speed_m_s, analysis, true)?;
    let basis = system.guideway.modal_basis()?;
    // The random part alone: no weight, and the level surface for the homogeneous columns.
    let random = |surface| {
        coupled(&basis, &periodic, train, speed_m_s, analysis, Slots::Behind)
            .without_weights()
            .on_surface(surface)
    };
    // One grid for every line: the step resolves the band's shortest wave.
    let top = Surface::Line {
        omega_rad_m: roughness.band_rad_m().1,
        sine: false,
    };
    let (dt, steps) = time_grid(&random(top), train, analysis)?;
    let level = random(Surface::Level);
    let ne = level.entry_dim();
    let mut rk = Lawson4::new(&level);
    rk.keep_shapes(steps);
    let homogeneous: Vec<UnitRun> = (0..ne)
        .map(|j| {
            let r = unit_run(&level, train, &mut rk, Some(j), dt, steps);
            rk.replay();
            r
        })
        .collect();
    let a = DMatrix::from_fn(ne, ne, |i, j| Complex::from(homogeneous[j].exit[i]));

    let mut out = vec![CabinSpectra::default(); points.len()];
    let mut p_t = vec![rustfft::num_complex::Complex::new(0.0, 0.0); steps];
    let mut r = vec![Complex::new(0.0, 0.0); steps];
    for &(omega, weight) in nodes {
        let [cos, sin] = [false, true].map(|sine| {
            let cp = random(Surface::Line {
                omega_rad_m: omega,
                sine,
            });
            // The homogeneous runs' shapes, with this line's surface values.
            rk.replay();
            unit_run(&cp, train, &mut rk, None, dt, steps)
        });
        let z = bloch_entry(&a, omega * level.unit_m, &cos.exit, &sin.exit)?;
        let density = roughness.spectrum.density(omega) * weight;
        let w = omega * speed_m_s;
        let demodulate: Vec<Complex<f64>> = (0..steps)
            .map(|k| Complex::from_polar(1.0, -w * k as f64 * dt))
            .collect();
        for (c, target) in out.iter_mut().enumerate() {
            for (ch, line) in target.channels_mut().into_iter().enumerate() {
                // r(t_k): the line's own run and the homogeneous columns it enters with.
                for ((rk, &a), &b) in r.iter_mut().zip(&cos.points[c][ch]).zip(&sin.points[c][ch]) {
                    *rk = Complex::new(a, b);
                }
                for (zj, h) in z.iter().zip(&homogeneous) {
                    for (rk, &hk) in r.iter_mut().zip(&h.points[c][ch]) {
                        *rk += zj * hk;
                    }
                }
                // p(t_k) = e^{−iωt_k} r(t_k).
                for ((slot, rk), d) in p_t.iter_mut().zip(&r).zip(&demodulate) {
                    let p = rk * d;
                    *slot = rustfft::num_complex::Complex::new(p.re, p.im);
                }
                add_bloch_lines(line, &mut p_t, w, steps as f64 * dt, density);
            }
        }
    }
    // Each point's periodic part with its random one; the point of the largest r.m.s.
    // acceleration, as the steady state follows it.
    let mean_square = |s: &CabinSpectra| s.secondary_acc.mean_square.iter().sum::<f64>();
    let best = out
        .into_iter()
        .zip(points)
        .map(|(random, record)| {
            let mut s = CabinSpectra::of_record(&record);
            s.add(&random);
            s
        })
        .max_by(|a, b| mean_square(a).total_cmp(&mean_square(b)))
        .expect("a train has a cabin point");
    Ok((best, steps))
}

/// One unit of travel of the random part's column: from the unit vector of entry component
/// `unit` (none: from rest, driven by the surface alone), recorded.
fn unit_run(
    cp: &Coupled<'_>,
    train: &MaglevTrain,
    rk: &mut Lawson4,
    unit: Option<usize>,
    dt: f64,
    steps: usize,
) -> UnitRun {
    let mut x = vec![0.0; cp.dim()];
    if let Some(j) = unit {
        x[embed_index(cp, j)] = 1.0;
    }
    let run = record_run(cp, rk, &mut x, dt, steps, steps);
    let vs = VehicleSeries::new(cp, train, &run, 0..steps + 1, dt);
    UnitRun {
        exit: shift(cp, &x),
        points: (0..vs.cabin_points())
            .map(|c| channels(vs.record(cp, c, dt, true)))
            .collect(),
    }
}

/// ẑ = (e^{iφ} I − A)⁻¹ (b_cos + i b_sin), φ = ΩU: the Bloch wave's entry state.
fn bloch_entry(
    a: &DMatrix<Complex<f64>>,
    phi: f64,
    b_cos: &[f64],
    b_sin: &[f64],
) -> Result<DVector<Complex<f64>>> {
    let n = b_cos.len();
    if n == 0 {
        return Ok(DVector::zeros(0));
    }
    let phase = Complex::from_polar(1.0, phi);
    let m = DMatrix::from_fn(n, n, |i, j| {
        let d = if i == j { phase } else { Complex::from(0.0) };
        d - a[(i, j)]
    });
    let b = DVector::from_fn(n, |i, _| Complex::new(b_cos[i], b_sin[i]));
    m.lu()
        .solve(&b)
        .ok_or_else(|| Error::Numerical("the train's Bloch system is singular".into()))
}
