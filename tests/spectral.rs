//! The stationary ride over random roughness: the spectral route against closed forms, against
//! its own limit, and against Monte Carlo line runs.

use maglev_design::physics::excitation::{GERMAN_HIGH_A, GERMAN_LOW_A, Roughness, Spectrum};
use maglev_design::physics::regime::{SpectralRoute, line, spectral};
use maglev_design::physics::tr06::{EmslandBeam, tr06_system};
use maglev_design::physics::vehicle::{Levitation, Passive};
use maglev_design::signal::series::rms;
use maglev_design::*;

fn german(a: f64, seed: u64) -> Roughness {
    Roughness {
        spectrum: Spectrum::German { a },
        wavelength_min_m: 1.0,
        wavelength_max_m: 80.0,
        seed,
        realisations: 8,
    }
}

fn tr06_rigid() -> System {
    let s = tr06_system(EmslandBeam::Concrete).unwrap();
    System::new(Rigid { span_m: 24.858 }, s.vehicle)
}

#[test]
fn white_slope_roughness_on_a_rigid_guideway_meets_the_two_mass_closed_form() {
    // The notes' regression (comfort-and-guideway-criteria.md §5.5, derived in closed form
    // and checked against quadrature to 1e-11): two masses m1 = 32 t, m2 = 39.2 t with
    // √(k1/m1) = 2π·7 rad/s, c1/(2√(k1 m1)) = 0.4, √(k2/m2) = 2π·0.8 rad/s,
    // c2/(2√(k2 m2)) = 0.3 (the notes print these rounded, k1 = 6.19e7 etc., which moves the
    // result by 0.3 %), under white input velocity of two-sided density S
    // (E[w(t)w(t+τ)] = 2πS δ(τ)): E[ÿ_2²] = 1022.42 πS s⁻² and E[(y_2 − y_1)²] = 0.359217 πS s².
    // A profile S(Ω) = c Ω⁻² (one-sided, white slope) met at v gives input velocity of
    // one-sided density c v in ω, two-sided S = c v/2. The band, 2 cm to 200 km, holds the
    // whole response (the tails beyond it carry 2e-4 of the acceleration's mean square).
    let (m1, m2) = (32_000.0, 39_200.0);
    let k1 = m1 * (2.0 * std::f64::consts::PI * 7.0f64).powi(2);
    let k2 = m2 * (2.0 * std::f64::consts::PI * 0.8f64).powi(2);
    let t = TwoStage {
        primary_mass_kg: m1,
        secondary_mass_kg: m2,
        primary: Levitation::Passive(Passive {
            stiffness_n_per_m: k1,
            damping_ns_per_m: 2.0 * 0.4 * (k1 * m1).sqrt(),
        }),
        secondary_stiffness_n_per_m: k2,
        secondary_damping_ns_per_m: 2.0 * 0.3 * (k2 * m2).sqrt(),
    };
    let system = System::new(Rigid { span_m: 25.0 }, Vehicle::TwoStage(t));
    let c = 1e-7;
    let v = 100.0;
    let r = Roughness {
        spectrum: Spectrum::PowerLaw {
            coefficient: c,
            exponent: 2.0,
        },
        wavelength_min_m: 0.02,
        wavelength_max_m: 2e5,
        seed: 0,
        realisations: 1,
    };
    let s = spectral(&system, &r, v, &Analysis::default()).unwrap();
    assert_eq!(s.route, SpectralRoute::RigidClosedForm);
    let pi_s = std::f64::consts::PI * c * v / 2.0;
    let acc = s.spectra.secondary_acc.rms().powi(2) / pi_s;
    let stroke = s.spectra.secondary_stroke.rms().powi(2) / pi_s;
    assert!((acc / 1022.42 - 1.0).abs() < 1e-3, "E[ÿ_2²]/(πS) = {acc}");
    assert!(
        (stroke / 0.359217 - 1.0).abs() < 1e-3,
        "E[stroke²]/(πS) = {stroke}"
    );
}

#[test]
fn response_rms_scales_as_the_root_of_the_spectrum_level() {
    // On a rigid guideway nothing but the roughness drives the vehicle: r.m.s. ∝ √A exactly,
    // by the spectral route and, for one seed, by the line run (the same phases, amplitudes
    // scaled by √A).
    let sys = tr06_rigid();
    let v = kmh_to_m_s(300.0);
    let a = Analysis::default();
    let ratio = (GERMAN_HIGH_A / GERMAN_LOW_A).sqrt();
    let lo = spectral(&sys, &german(GERMAN_LOW_A, 1), v, &a).unwrap();
    let hi = spectral(&sys, &german(GERMAN_HIGH_A, 1), v, &a).unwrap();
    let got = hi.spectra.secondary_acc.rms() / lo.spectra.secondary_acc.rms();
    assert!((got / ratio - 1.0).abs() < 1e-12, "{got} against {ratio}");
    let run = |amp: f64| {
        let s = sys.clone().with_roughness(german(amp, 1));
        rms(&line(&s, v, 40, 0, &a).unwrap().record.secondary_acc_m_s2)
    };
    let got = run(GERMAN_HIGH_A) / run(GERMAN_LOW_A);
    assert!(
        (got / ratio - 1.0).abs() < 1e-9,
        "line run: {got} against {ratio}"
    );
}

/// Mean and standard error of the mean square of a channel over line runs of `units` units.
fn line_mean_square(
    system: &System,
    speed: f64,
    units: usize,
    realisations: usize,
    get: impl Fn(&maglev_design::physics::response::CabinRecord) -> &Vec<f64>,
) -> (f64, f64) {
    let a = Analysis::default();
    let ms: Vec<f64> = (0..realisations)
        .map(|k| {
            let r = line(system, speed, units, k, &a).unwrap().record;
            rms(get(&r)).powi(2)
        })
        .collect();
    let n = ms.len() as f64;
    let mean = ms.iter().sum::<f64>() / n;
    let var = ms.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

#[test]
fn spectral_and_line_routes_agree_on_the_rigid_guideway() {
    // 16 lines of 200 pitches (5 km) at 300 km/h against the closed form: the mean square of
    // the cabin acceleration and of the secondary stroke within three standard errors of the
    // runs' mean, plus 2 % for the ramp-in at each line's start (the first 80 m of 5 km).
    let roughness = german(GERMAN_LOW_A, 11);
    let sys = tr06_rigid().with_roughness(roughness);
    let v = kmh_to_m_s(300.0);
    let exact = spectral(&sys, &roughness, v, &Analysis::default())
        .unwrap()
        .spectra;
    for (name, exact_ms, (mean, se)) in [
        (
            "cabin acceleration",
            exact.secondary_acc.rms().powi(2),
            line_mean_square(&sys, v, 200, 16, |r| &r.secondary_acc_m_s2),
        ),
        (
            "secondary stroke",
            exact.secondary_stroke.rms().powi(2),
            line_mean_square(&sys, v, 200, 16, |r| &r.secondary_stroke_m),
        ),
    ] {
        assert!(
            (mean - exact_ms).abs() < 3.0 * se + 0.02 * exact_ms,
            "{name}: runs {mean:.4e} ± {se:.1e}, spectral {exact_ms:.4e}"
        );
    }
}

#[test]
fn spectral_and_line_routes_agree_on_the_flexible_guideway() {
    // TR06 on the Emsland concrete guideway at 300 km/h over low-disturbance roughness: the
    // Floquet lines plus the periodic part against 12 line runs of 150 spans (3.7 km), within
    // three standard errors plus 3 % (the ramp-in, and the time grid at the band's top, where
    // the crossing resolves the shortest wave with 14 steps).
    let roughness = german(GERMAN_LOW_A, 5);
    let sys = tr06_system(EmslandBeam::Concrete)
        .unwrap()
        .with_roughness(roughness);
    let v = kmh_to_m_s(300.0);
    let s = spectral(&sys, &roughness, v, &Analysis::default()).unwrap();
    assert_eq!(s.route, SpectralRoute::FloquetLines);
    for (name, exact_ms, (mean, se)) in [
        (
            "cabin acceleration",
            s.spectra.secondary_acc.rms().powi(2),
            line_mean_square(&sys, v, 150, 12, |r| &r.secondary_acc_m_s2),
        ),
        (
            "primary acceleration",
            s.spectra.primary_acc.rms().powi(2),
            line_mean_square(&sys, v, 150, 12, |r| &r.primary_acc_m_s2),
        ),
    ] {
        assert!(
            (mean - exact_ms).abs() < 3.0 * se + 0.03 * exact_ms,
            "{name}: runs {mean:.4e} ± {se:.1e}, spectral {exact_ms:.4e}"
        );
    }
}

#[test]
fn the_flexible_spectral_route_tends_to_the_rigid_one_as_ei_grows() {
    // EI × 10⁴ (f_1 650 Hz, one mode): the Floquet lines must give the rigid closed form's
    // cabin and primary r.m.s. to within the beam's remaining compliance (0.1 %).
    let roughness = german(GERMAN_LOW_A, 0);
    let base = tr06_system(EmslandBeam::Concrete).unwrap();
    let Guideway::Beam(mut beam) = base.guideway.clone() else {
        panic!("a beam")
    };
    beam.bending_stiffness_n_m2 *= 1e4;
    beam.modes = 1;
    let v = kmh_to_m_s(300.0);
    let a = Analysis::default();
    let stiff = spectral(&System::new(beam, base.vehicle.clone()), &roughness, v, &a).unwrap();
    let rigid = spectral(
        &System::new(Rigid { span_m: 24.858 }, base.vehicle.clone()),
        &roughness,
        v,
        &a,
    )
    .unwrap();
    for (name, f, r) in [
        (
            "cabin",
            &stiff.spectra.secondary_acc,
            &rigid.spectra.secondary_acc,
        ),
        (
            "primary",
            &stiff.spectra.primary_acc,
            &rigid.spectra.primary_acc,
        ),
    ] {
        assert!(
            (f.rms() / r.rms() - 1.0).abs() < 1e-3,
            "{name}: {} against {}",
            f.rms(),
            r.rms()
        );
    }
}
