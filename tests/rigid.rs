//! The rigid guideway: the vehicle rides a profile alone. Checked against the closed-form
//! frequency response of the two-stage vehicle on a moving base, and as the limit of a beam
//! whose bending stiffness grows without bound.

use std::sync::Arc;

use maglev_design::physics::tr06::{EmslandBeam, tr06_system};
use maglev_design::*;
use nalgebra::{Complex, Matrix2, Vector2};

/// The TR06 car (Tables 2-3) on a rigid guideway with joint pitch `pitch_m`.
fn tr06_on_rigid(pitch_m: f64) -> (System, TwoStage) {
    let beam_system = tr06_system(EmslandBeam::Concrete).unwrap();
    let Vehicle::TwoStage(t) = beam_system.vehicle.clone() else {
        panic!("the TR06 car is a two-stage vehicle")
    };
    (
        System::new(Rigid { span_m: pitch_m }, Vehicle::TwoStage(t.clone())),
        t,
    )
}

/// |Ÿ_s| and |Ÿ_p| per metre of base displacement at ω, from the complex equations of the
/// two masses on a base y_0 e^{iωt}:
///   m_p ÿ_p + c_p(ẏ_p − ẏ_0) + k_p(y_p − y_0) − c_s(ẏ_s − ẏ_p) − k_s(y_s − y_p) = 0,
///   m_s ÿ_s + c_s(ẏ_s − ẏ_p) + k_s(y_s − y_p) = 0.
fn base_transmissibility(t: &TwoStage, omega: f64) -> (f64, f64) {
    let i = Complex::new(0.0, 1.0);
    let p = t.primary.passive().expect("a passive primary");
    let (kp, cp) = (p.stiffness_n_per_m, p.damping_ns_per_m);
    let (ks, cs) = (t.secondary_stiffness_n_per_m, t.secondary_damping_ns_per_m);
    let zp = Complex::from(kp) + i * omega * cp;
    let zs = Complex::from(ks) + i * omega * cs;
    let w2 = Complex::from(omega * omega);
    let a = Matrix2::new(
        zp + zs - w2 * t.primary_mass_kg,
        -zs,
        -zs,
        zs - w2 * t.secondary_mass_kg,
    );
    let y = a.lu().solve(&Vector2::new(zp, Complex::from(0.0))).unwrap();
    ((w2 * y[1]).norm(), (w2 * y[0]).norm())
}

#[test]
fn steady_ride_over_a_rigid_sine_matches_the_closed_form_response() {
    // One full wave per pitch (r_l = 2) makes the profile a pure sine of wavelength L, so the
    // steady state is the harmonic response at ω = 2π v/L. The exponential integrator is exact
    // for the linear vehicle between samples; what is left is the input's interpolation
    // between samples and the parabola-refined peak of a sampled sine, both O((ωΔt)²).
    let d = 0.002;
    let pitch = 24.858;
    let (system, t) = tr06_on_rigid(pitch);
    let system = system.with_irregularity(Arc::new(SineIrregularity {
        depth_m: d,
        length_ratio: 2.0,
    }));
    let fine = Resolution {
        max_omega_dt: 0.05,
        min_steps_per_span: 400,
        ..Resolution::default()
    };
    // Fine grid: 1e-6 (measured 4e-9); the default grid: 1e-3 (measured 5e-4 at 100 km/h,
    // where the fewest samples fall on a period).
    for (resolution, tolerance) in [(fine, 1e-6), (Resolution::default(), 1e-3)] {
        for kmh in [100.0, 250.0, 400.0] {
            let v = kmh_to_m_s(kmh);
            let analysis = Analysis {
                resolution,
                ..Analysis::default()
            };
            let s = steady_state(&system, v, &analysis).unwrap();
            let omega = 2.0 * std::f64::consts::PI * v / pitch;
            let (hs, hp) = base_transmissibility(&t, omega);
            let acc_s = s.peaks.secondary_acc_max_m_s2.unwrap();
            let acc_p = s.peaks.primary_acc_max_m_s2.unwrap();
            assert!(
                (acc_s / (hs * d) - 1.0).abs() < tolerance,
                "{kmh} km/h: secondary {acc_s} m/s² against {}",
                hs * d
            );
            assert!(
                (acc_p / (hp * d) - 1.0).abs() < tolerance,
                "{kmh} km/h: primary {acc_p} m/s² against {}",
                hp * d
            );
            // No guideway deflects, so the force on it is the primary suspension's alone,
            // about the weight.
            assert!(s.peaks.deflection_max_m.abs() < 1e-15);
            let weight = system.vehicle.weight_n();
            assert!(s.peaks.contact_force_min_n < weight && weight < s.peaks.contact_force_max_n);
        }
    }
}

#[test]
fn a_beam_stiffened_without_bound_rides_like_the_rigid_guideway() {
    // EI × 10⁴ lifts f_1 from 6.5 Hz to 650 Hz and cuts the static deflection to 0.8 µm: the
    // vehicle's response must approach the rigid guideway's to about the ratio of the
    // deflection to the profile depth (4e-4; measured 1.1e-4, against 1.5e-2 at EI × 10²).
    let d = 0.002;
    let profile = Arc::new(SineIrregularity {
        depth_m: d,
        length_ratio: 2.0,
    });
    let base = tr06_system(EmslandBeam::Concrete).unwrap();
    let Guideway::Beam(beam) = base.guideway.clone() else {
        panic!("the Emsland guideway is a beam")
    };
    let v = kmh_to_m_s(300.0);
    let analysis = Analysis::default();
    let (rigid, _) = tr06_on_rigid(beam.span_m);
    let rigid = steady_state(&rigid.with_irregularity(profile.clone()), v, &analysis)
        .unwrap()
        .peaks;
    let mut gaps = Vec::new();
    for factor in [1e2, 1e4] {
        let mut stiff = beam.clone();
        stiff.bending_stiffness_n_m2 *= factor;
        stiff.modes = 1;
        let sys = System::new(stiff, base.vehicle.clone()).with_irregularity(profile.clone());
        let p = steady_state(&sys, v, &analysis).unwrap().peaks;
        let gap = (p.secondary_acc_max_m_s2.unwrap() / rigid.secondary_acc_max_m_s2.unwrap() - 1.0)
            .abs()
            .max(
                (p.primary_acc_max_m_s2.unwrap() / rigid.primary_acc_max_m_s2.unwrap() - 1.0).abs(),
            );
        gaps.push(gap);
    }
    assert!(
        gaps[1] < 2e-3,
        "EI × 1e4: accelerations differ by {}",
        gaps[1]
    );
    assert!(
        gaps[1] < gaps[0],
        "the gap must close as EI grows: {gaps:?}"
    );
}

#[test]
fn a_rigid_guideway_offers_no_beam_quantities() {
    let (system, _) = tr06_on_rigid(24.858);
    assert_eq!(system.guideway.modes(), 0);
    assert!(system.guideway.critical_speed_m_s().is_none());
    assert!(system.reference_deflection_m().is_none());
    assert!(system.dimensionless().is_none());
    use maglev_design::study::Quantity;
    let available = Quantity::available_for(&system);
    for q in [
        Quantity::MidspanDeflectionMax,
        Quantity::DeflectionMax,
        Quantity::MidspanDeflectionRatioMax,
        Quantity::SecondaryAccRatioMax,
        Quantity::DeflectionOverSpan,
    ] {
        assert!(!available.contains(&q), "{q} on a rigid guideway");
    }
    for q in [
        Quantity::SecondaryAccMax,
        Quantity::PrimaryAccMax,
        Quantity::PrimaryStrokeMax,
        Quantity::ContactForceMax,
    ] {
        assert!(available.contains(&q), "{q} must exist on a rigid guideway");
    }
}
