//! The ride over random roughness: the spectral regime on a rigid guideway (closed form) and
//! on the Emsland concrete girder (Floquet lines), and a 2 km line run at 400 km/h.
//! Run: `cargo bench --bench ride`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use maglev_design::physics::excitation::{GERMAN_LOW_A, Roughness, Spectrum};
use maglev_design::physics::regime::{SpectralRoute, line, spectral};
use maglev_design::physics::tr06::{EmslandBeam, tr06_system};
use maglev_design::signal::series::rms;
use maglev_design::*;

/// The design studies' roughness: German low disturbance over 1-150 m.
fn roughness() -> Roughness {
    Roughness {
        spectrum: Spectrum::German { a: GERMAN_LOW_A },
        wavelength_min_m: 1.0,
        wavelength_max_m: 150.0,
        seed: 0,
        realisations: 1,
    }
}

fn spectral_regime(c: &mut Criterion) {
    let r = roughness();
    let concrete = tr06_system(EmslandBeam::Concrete).unwrap();
    let rigid = System::new(Rigid { span_m: 24.858 }, concrete.vehicle.clone());
    let v = kmh_to_m_s(400.0);
    let a = Analysis::default();
    // Accuracy first: the Floquet route on a girder stiffened 10⁴-fold gives the rigid closed
    // form's cabin r.m.s. within the girder's remaining compliance (tests/spectral.rs holds
    // the same to 0.1 % at 300 km/h).
    let exact = spectral(&rigid, &r, v, &a).unwrap();
    assert_eq!(exact.route, SpectralRoute::RigidClosedForm);
    let Guideway::Beam(mut stiff) = concrete.guideway.clone() else {
        unreachable!("the Emsland concrete guideway is a beam")
    };
    stiff.bending_stiffness_n_m2 *= 1e4;
    stiff.modes = 1;
    let stiff = spectral(&System::new(stiff, concrete.vehicle.clone()), &r, v, &a).unwrap();
    assert_eq!(stiff.route, SpectralRoute::FloquetLines);
    let (e, s) = (
        exact.spectra.secondary_acc.rms(),
        stiff.spectra.secondary_acc.rms(),
    );
    assert!(
        (s / e - 1.0).abs() < 2e-3,
        "Floquet {s} against closed form {e}"
    );

    let mut g = c.benchmark_group("spectral_400_kmh");
    g.bench_function("rigid_closed_form", |b| {
        b.iter(|| spectral(black_box(&rigid), &r, v, &a).unwrap())
    });
    g.sample_size(20);
    g.bench_function("concrete_floquet_lines", |b| {
        b.iter(|| spectral(black_box(&concrete), &r, v, &a).unwrap())
    });
    g.finish();
}

fn line_run(c: &mut Criterion) {
    let r = roughness();
    let system = tr06_system(EmslandBeam::Concrete)
        .unwrap()
        .with_roughness(r);
    let v = kmh_to_m_s(400.0);
    let a = Analysis::default();
    let units = 81; // 2.01 km of 24.858 m spans
    // One realisation of 2 km against the exact stationary value: the run's cabin r.m.s. is a
    // random estimate (about 18 s of a 0.9 Hz mode), so only its order is asserted here;
    // tests/spectral.rs compares the means of many runs within their standard error.
    let run = line(&system, v, units, 0, &a).unwrap();
    let exact = spectral(&system, &r, v, &a).unwrap();
    let ratio = rms(&run.record.secondary_acc_m_s2) / exact.spectra.secondary_acc.rms();
    assert!(
        (0.5..2.0).contains(&ratio),
        "run over exact r.m.s.: {ratio}"
    );

    let mut g = c.benchmark_group("line_run_400_kmh");
    g.sample_size(20);
    g.bench_function("concrete_2_km", |b| {
        b.iter(|| line(black_box(&system), v, units, 0, &a).unwrap())
    });
    g.finish();
}

criterion_group!(benches, spectral_regime, line_run);
criterion_main!(benches);
