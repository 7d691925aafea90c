//! Two-stage and sprung-mass vehicles on the flexible guideway (§3, §4): limiting cases,
//! convergence, the steady state, published benchmarks and the TR06 parameters.

use std::sync::Arc;

use maglev_design::kmh_to_m_s;
use maglev_design::physics::tr06::{EmslandBeam, tr06_system};
use maglev_design::physics::vehicle::{Levitation, Passive};
use maglev_design::*;

fn reference_beam(layout: Layout) -> Beam {
    Beam::dimensionless_reference(layout, 5).unwrap()
}

fn baseline(layout: Layout) -> System {
    let (g, v) = Dimensionless::report_baseline()
        .realise(&reference_beam(layout))
        .unwrap();
    System::new(g, Vehicle::TwoStage(v))
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

fn peaks_of(sys: &System, vr: f64, analysis: &Analysis) -> Peaks {
    steady_state(sys, sys.guideway.speed_from_ratio(vr), analysis)
        .unwrap()
        .peaks
}

/// The peaks compared by the convergence tests.
fn key_peaks(p: &Peaks) -> [f64; 4] {
    [
        p.midspan_deflection_max_m,
        p.primary_acc_max_m_s2.unwrap(),
        p.secondary_acc_max_m_s2.unwrap(),
        p.contact_force_max_n,
    ]
}

#[test]
fn tr06_derived_parameters_match_section_4_1() {
    // §4.1's values. Tolerances are half a unit in the last printed digit, except: EI, where
    // the report's unstated g and rounding give 0.2 % (g = 9.8 gives 24.55e6); and v_r,
    // which the report truncates (111.1/328.07 = 0.33868 is printed 0.3386).
    let cases = [
        (
            EmslandBeam::Concrete,
            0.656,
            0.0005,
            0.93,
            7.7,
            24.56e9,
            0.3438,
        ),
        (EmslandBeam::Steel, 1.56, 0.005, 0.94, 17.8, 10.66e9, 0.3386),
    ];
    for (beam, eps, eps_tol, omega, ym_mm, ei, vr) in cases {
        let sys = tr06_system(beam).unwrap();
        let d = sys.dimensionless().unwrap();
        assert!(
            (d.mass_ratio - eps).abs() < eps_tol,
            "{beam:?} ε {}",
            d.mass_ratio
        );
        assert!(
            (d.frequency_ratio - omega).abs() < 0.005,
            "{beam:?} Ω {}",
            d.frequency_ratio
        );
        assert!((d.primary_secondary_mass_ratio - 1.1).abs() < 0.05);
        assert!((d.suspension_frequency_ratio - 0.11).abs() < 0.005);
        assert!((d.primary_damping_ratio - 0.4).abs() < 1e-12);
        assert!((d.secondary_damping_ratio - 0.3).abs() < 1e-12);
        let ym = sys.reference_deflection_m().unwrap() * 1e3;
        assert!((ym - ym_mm).abs() < 0.05, "{beam:?} y_m {ym} mm");
        assert!(
            rel(sys.guideway.beam().unwrap().bending_stiffness_n_m2, ei) < 2e-3,
            "{beam:?} EI"
        );
        assert!(
            (sys.guideway.speed_ratio(kmh_to_m_s(400.0)).unwrap() - vr).abs() < 1e-4,
            "{beam:?} v_r"
        );
    }
}

#[test]
fn dimensionless_groups_round_trip() {
    let d = Dimensionless::report_baseline();
    let (g, v) = d.realise(&reference_beam(Layout::SingleSpan)).unwrap();
    let back = Dimensionless::of(&g, &v);
    for (a, b) in [
        (back.mass_ratio, d.mass_ratio),
        (
            back.primary_secondary_mass_ratio,
            d.primary_secondary_mass_ratio,
        ),
        (back.frequency_ratio, d.frequency_ratio),
        (
            back.suspension_frequency_ratio,
            d.suspension_frequency_ratio,
        ),
        (back.primary_damping_ratio, d.primary_damping_ratio),
        (back.secondary_damping_ratio, d.secondary_damping_ratio),
    ] {
        assert!(rel(a, b) < 1e-12);
    }
    assert!(
        rel(
            d.primary_mass_ratio() + d.secondary_mass_ratio(),
            d.mass_ratio
        ) < 1e-12
    );
}

#[test]
fn dimensionless_results_do_not_depend_on_the_reference_beam() {
    // The equations in ratio form (Eqs. 33-35) contain only the groups and v_r.
    let other = Beam::from_first_frequency(Layout::SingleSpan, 40.0, 9000.0, 2.5, 0.02, 5).unwrap();
    let (g2, v2) = Dimensionless::report_baseline().realise(&other).unwrap();
    let a = baseline(Layout::SingleSpan);
    let b = System::new(g2, Vehicle::TwoStage(v2));
    for vr in [0.25, 0.5] {
        let (pa, pb) = (
            peaks_of(&a, vr, &Analysis::default()),
            peaks_of(&b, vr, &Analysis::default()),
        );
        assert!(
            rel(
                pa.midspan_deflection_max_m / a.reference_deflection_m().unwrap(),
                pb.midspan_deflection_max_m / b.reference_deflection_m().unwrap()
            ) < 1e-9
        );
        let (ra, rb) = (
            a.reference_acceleration_m_s2().unwrap(),
            b.reference_acceleration_m_s2().unwrap(),
        );
        assert!(
            rel(
                pa.secondary_acc_max_m_s2.unwrap() / ra,
                pb.secondary_acc_max_m_s2.unwrap() / rb
            ) < 1e-9
        );
        assert!(
            rel(
                pa.primary_acc_max_m_s2.unwrap() / ra,
                pb.primary_acc_max_m_s2.unwrap() / rb
            ) < 1e-9
        );
    }
}

#[test]
fn epsilon_to_zero_makes_coupled_equal_uncoupled() {
    // The coupling force is the vehicle's inertia force, O(ε) relative to the weight: the
    // coupled/uncoupled difference must vanish linearly with ε.
    let diff = |eps: f64| -> f64 {
        let d = Dimensionless {
            mass_ratio: eps,
            ..Dimensionless::report_baseline()
        };
        let (g, v) = d.realise(&reference_beam(Layout::SingleSpan)).unwrap();
        let sys = System::new(g, Vehicle::TwoStage(v));
        let c = peaks_of(&sys, 0.5, &Analysis::default());
        let u = peaks_of(
            &sys,
            0.5,
            &Analysis::default().with_coupling(Coupling::Uncoupled),
        );
        key_peaks(&c)
            .iter()
            .zip(key_peaks(&u))
            .map(|(a, b)| rel(*a, b))
            .fold(0.0, f64::max)
    };
    let (d3, d4) = (diff(1e-3), diff(1e-4));
    assert!(d4 < 1e-3, "ε = 1e-4: relative difference {d4}");
    let order = d3 / d4;
    assert!(
        (5.0..20.0).contains(&order),
        "difference not O(ε): ratio {order}"
    );
}

#[test]
fn converges_in_time_step() {
    // The default step (exponential scheme: ω Δt ≤ 0.45 for the coupling and forcing rates,
    // ω_N Δt ≤ 0.8 for the highest mode) keeps the peaks within 1e-4 of a grid four times finer.
    let cases = [
        (baseline(Layout::SingleSpan), 0.25),
        (baseline(Layout::SingleSpan), 0.5),
        (baseline(Layout::TwoSpan), 0.5),
        (tr06_system(EmslandBeam::Concrete).unwrap(), 0.3438),
        (tr06_system(EmslandBeam::Steel).unwrap(), 0.3386),
    ];
    for (sys, vr) in cases {
        for coupling in [Coupling::Coupled, Coupling::Uncoupled] {
            let a = Analysis::default().with_coupling(coupling);
            let fine = a
                .clone()
                .with_resolution(Resolution::default().refined(4.0));
            let (p, q) = (
                key_peaks(&peaks_of(&sys, vr, &a)),
                key_peaks(&peaks_of(&sys, vr, &fine)),
            );
            for (x, y) in p.iter().zip(q) {
                assert!(
                    rel(*x, y) < 1e-4,
                    "{:?} v_r {vr} {coupling:?}: {x} vs {y}",
                    sys.guideway.beam().unwrap().layout
                );
            }
        }
    }
}

#[test]
fn converges_in_modes() {
    // Modal contributions fall like λ_n^-4 (deflection) and λ_n^-2 (through the contact
    // to the vehicle): 20 modes agree with 40 to 1e-3, and 10 modes to 5e-3.
    for beam in [EmslandBeam::Concrete, EmslandBeam::Steel] {
        let run = |modes: usize| {
            let mut sys = tr06_system(beam).unwrap();
            sys.guideway.beam_mut().unwrap().modes = modes;
            key_peaks(&peaks_of(
                &sys,
                sys.guideway.speed_ratio(kmh_to_m_s(400.0)).unwrap(),
                &Analysis::default(),
            ))
        };
        let (p10, p20, p40) = (run(10), run(20), run(40));
        for k in 0..4 {
            assert!(
                rel(p20[k], p40[k]) < 1e-3,
                "{beam:?} peak {k}: 20 modes {} vs 40 {}",
                p20[k],
                p40[k]
            );
            assert!(rel(p10[k], p40[k]) < 5e-3, "{beam:?} peak {k}: 10 modes");
        }
    }
}

/// Scaled distance between two entry states (displacements in y_m, velocities in y_m ω_1).
fn state_distance(sys: &System, a: &[f64], b: &[f64]) -> f64 {
    let ym = sys.reference_deflection_m().unwrap();
    let w1 = sys.guideway.first_omega_rad_s().unwrap();
    a.iter()
        .zip(b)
        .enumerate()
        .map(|(i, (x, y))| (x - y).abs() / if i.is_multiple_of(2) { ym } else { ym * w1 })
        .fold(0.0, f64::max)
}

#[test]
fn direct_fixed_point_equals_crossing_many_units_from_rest() {
    for layout in [Layout::SingleSpan, Layout::TwoSpan] {
        let sys = baseline(layout);
        for vr in [0.25, 0.5] {
            let v = sys.guideway.speed_from_ratio(vr);
            let steady = steady_state(&sys, v, &Analysis::default()).unwrap();
            let march = from_rest(&sys, v, 200, &Analysis::default()).unwrap();
            let last = march.entry_states.last().unwrap();
            let d = state_distance(&sys, last, &steady.entry_state);
            assert!(
                d < 1e-6,
                "{layout:?} v_r {vr}: entry states differ by {d:e} of y_m"
            );
            let (p, q) = (
                key_peaks(march.per_unit.last().unwrap()),
                key_peaks(&steady.peaks),
            );
            for (x, y) in p.iter().zip(q) {
                assert!(rel(*x, y) < 1e-6);
            }
        }
    }
}

#[test]
fn fixed_point_handles_profile_steps_at_span_joints() {
    // With r_l = 3.18 (Fig. 19's k = 10, Ω = 1) the profile steps at every joint; the direct
    // fixed point must still be the limit of the march, in both contact-velocity forms.
    let d = Dimensionless {
        frequency_ratio: 1.0,
        ..Dimensionless::report_baseline()
    };
    for layout in [Layout::SingleSpan, Layout::TwoSpan] {
        let (g, veh) = d.realise(&reference_beam(layout)).unwrap();
        let ym = g.report_reference_deflection_m(Vehicle::TwoStage(veh.clone()).weight_n());
        let irr = SineIrregularity::from_depth_ratio(
            0.05,
            ym,
            SineIrregularity::length_ratio_from_k(10.0, 1.0),
        );
        let sys = System::new(g, Vehicle::TwoStage(veh)).with_irregularity(Arc::new(irr));
        for cv in [ContactVelocity::Total, ContactVelocity::Report] {
            let a = Analysis::default().with_contact_velocity(cv);
            let v = sys.guideway.speed_from_ratio(0.4);
            let steady = steady_state(&sys, v, &a).unwrap();
            let march = from_rest(&sys, v, 200, &a).unwrap();
            let dist = state_distance(
                &sys,
                march.entry_states.last().unwrap(),
                &steady.entry_state,
            );
            assert!(dist < 1e-6, "{layout:?} {cv:?}: {dist:e}");
            let (p, q) = (
                key_peaks(march.per_unit.last().unwrap()),
                key_peaks(&steady.peaks),
            );
            for (x, y) in p.iter().zip(q) {
                assert!(rel(*x, y) < 1e-6, "{layout:?} {cv:?}: {x} vs {y}");
            }
        }
    }
}

#[test]
fn baseline_reaches_steady_state_in_fewer_than_100_units() {
    // §3.1: "The maximum number of spans a vehicle must cross to reach a steady state is
    // less than 100". The contraction factor ρ predicts the count: the error shrinks by ρ
    // per unit.
    let sys = baseline(Layout::SingleSpan);
    for vr in [0.25, 0.5] {
        let v = sys.guideway.speed_from_ratio(vr);
        let steady = steady_state(&sys, v, &Analysis::default()).unwrap();
        assert!(steady.contraction_factor > 0.0 && steady.contraction_factor < 1.0);
        let march = from_rest(&sys, v, 120, &Analysis::default()).unwrap();
        let reached = march
            .entry_states
            .iter()
            .position(|z| state_distance(&sys, z, &steady.entry_state) < 1e-4)
            .expect("never reached");
        assert!(reached < 100, "v_r {vr}: {reached} units");
        assert!(
            reached.abs_diff(steady.units_to_settle) <= 1,
            "predicted {} vs {reached}",
            steady.units_to_settle
        );
        // ρ is the asymptotic per-unit shrinkage of the error; with complex eigenvalues the
        // error oscillates, so compare the geometric mean over 80 units (within 3 %).
        let e = |k: usize| state_distance(&sys, &march.entry_states[k], &steady.entry_state);
        let observed = (e(90) / e(10)).powf(1.0 / 80.0);
        assert!(
            rel(observed, steady.contraction_factor) < 0.03,
            "observed {observed} vs ρ {}",
            steady.contraction_factor
        );
    }
}

#[test]
fn undamped_uncoupled_vehicle_has_no_steady_state() {
    // Without damping, the uncoupled vehicle's map is a rotation (|eigenvalues| = 1).
    let d = Dimensionless {
        primary_damping_ratio: 0.0,
        secondary_damping_ratio: 0.0,
        ..Dimensionless::report_baseline()
    };
    let (g, v) = d.realise(&reference_beam(Layout::SingleSpan)).unwrap();
    let sys = System::new(g, Vehicle::TwoStage(v));
    let a = Analysis::default().with_coupling(Coupling::Uncoupled);
    match steady_state(&sys, sys.guideway.speed_from_ratio(0.3), &a) {
        Err(Error::NoSteadyState { spectral_radius }) => {
            assert!((spectral_radius - 1.0).abs() < 1e-6)
        }
        other => panic!("expected NoSteadyState, got {other:?}"),
    }
}

#[test]
fn slow_vehicle_gives_the_static_deflection() {
    // v → 0: the vehicle sits in equilibrium and the beam carries its weight statically;
    // the peak midspan deflection is the modal static one, Σ ψ_n(L/2)² W/ω_n². The dynamic
    // part is O(v_r): below 3e-3 at v_r = 0.003.
    for coupling in [Coupling::Coupled, Coupling::Uncoupled] {
        let sys = baseline(Layout::SingleSpan);
        let basis = sys.guideway.modal_basis().unwrap();
        let l = sys.guideway.span_m();
        let w = sys.vehicle.weight_n();
        let p = peaks_of(&sys, 0.003, &Analysis::default().with_coupling(coupling));
        let stat = basis.static_influence(0.5 * l, 0.5 * l) * w;
        assert!(
            rel(p.midspan_deflection_max_m, stat) < 3e-3,
            "{coupling:?}: {} vs {stat}",
            p.midspan_deflection_max_m
        );
        // and the 5-mode static value is within 1e-3 of beam theory W L³/48EI
        assert!(rel(stat, sys.guideway.static_midspan_deflection_m(w).unwrap()) < 1e-3);
    }
}

#[test]
fn yang_wu_sprung_mass_benchmark() {
    // Yang & Wu (2001, Int. J. Struct. Stab. Dyn. 1(1)), the usual VBI benchmark: L = 25 m,
    // E = 2.87e9 N/m², I = 2.9 m⁴, m = 2303 kg/m, undamped; a 5750 kg mass on 1595 kN/m at
    // 100 km/h, once across from rest. Published midspan peak ≈ 2.41 mm (read from their
    // figure: ±1 %), static W L³/48EI = 2.206 mm (g = 9.81; 2.205 with 9.80665).
    let g = Beam {
        layout: Layout::SingleSpan,
        span_m: 25.0,
        mass_kg_per_m: 2303.0,
        bending_stiffness_n_m2: 2.87e9 * 2.9,
        damping_ratio: 0.0,
        modes: 10,
    };
    let v = SprungMass {
        mass_kg: 5750.0,
        stiffness_n_per_m: 1595e3,
        damping_ns_per_m: 0.0,
    };
    let sys = System::new(g.clone(), Vehicle::SprungMass(v));
    let stat = g.static_midspan_deflection_m(5750.0 * 9.81);
    assert!((stat * 1e3 - 2.206).abs() < 5e-4);
    let r = from_rest(&sys, kmh_to_m_s(100.0), 1, &Analysis::default()).unwrap();
    let peak = r.per_unit[0].midspan_deflection_max_m * 1e3;
    assert!((peak - 2.41).abs() < 0.024, "midspan peak {peak} mm");
}

#[test]
fn contact_velocity_is_the_total_derivative_of_the_contact_deflection() {
    // With ContactVelocity::Total the suspension sees d/dt u(t); a central difference of
    // the recorded u must match it to O(Δt²). The report's form misses v ∂y/∂x, which is
    // of the order of the beam's slope times the speed: far larger than that error.
    let sys = tr06_system(EmslandBeam::Concrete).unwrap();
    let v = kmh_to_m_s(400.0);
    let a = Analysis::default()
        .with_history()
        .with_resolution(Resolution::default().refined(4.0));
    let scale = v * sys.reference_deflection_m().unwrap() / sys.guideway.span_m();
    for (cv, should_match) in [
        (ContactVelocity::Total, true),
        (ContactVelocity::Report, false),
    ] {
        let h = steady_state(&sys, v, &a.clone().with_contact_velocity(cv))
            .unwrap()
            .history
            .unwrap();
        let mut worst: f64 = 0.0;
        for i in 1..h.crossing_samples - 1 {
            let dt = h.t_s[i + 1] - h.t_s[i - 1];
            let fd = (h.contact_deflection_m[i + 1] - h.contact_deflection_m[i - 1]) / dt;
            worst = worst.max((fd - h.contact_velocity_m_s[i]).abs());
        }
        if should_match {
            assert!(
                worst < 1e-3 * scale,
                "total: worst {worst} vs scale {scale}"
            );
        } else {
            assert!(
                worst > 0.1 * scale,
                "report form should miss v dy/dx: worst {worst}"
            );
        }
    }
}

/// Steady harmonic response of the two-stage vehicle's secondary acceleration to a base
/// displacement u = d sin(ω t), from the frequency response of Eqs. 18-19.
fn secondary_acc_amplitude(v: &TwoStage, omega: f64, d: f64) -> f64 {
    let p = v.primary.passive().expect("a passive primary");
    let (kp, cp) = (p.stiffness_n_per_m, p.damping_ns_per_m);
    secondary_acc_amplitude_on(v, nalgebra::Complex::new(kp, omega * cp), omega, d)
}

/// As `secondary_acc_amplitude`, the primary stage given by its complex stiffness K(iω) at ω
/// (its force on m_p −K(iω)(y_p + u)).
fn secondary_acc_amplitude_on(
    v: &TwoStage,
    k_primary: nalgebra::Complex<f64>,
    omega: f64,
    d: f64,
) -> f64 {
    use nalgebra::{Complex, Matrix2, Vector2};
    let i = Complex::new(0.0, 1.0);
    let (mp, ms) = (v.primary_mass_kg, v.secondary_mass_kg);
    let (ks, cs) = (v.secondary_stiffness_n_per_m, v.secondary_damping_ns_per_m);
    let w = Complex::new(omega, 0.0);
    let m = Matrix2::new(
        -w * w * mp + i * w * cs + k_primary + ks,
        -(i * w * cs + ks),
        -(i * w * cs + ks),
        -w * w * ms + i * w * cs + ks,
    );
    // Base input enters as −K(iω) u on the primary mass.
    let rhs = Vector2::new(-k_primary * d, Complex::new(0.0, 0.0));
    let y = m.lu().solve(&rhs).unwrap();
    (w * w * y[1]).norm()
}

/// The TR06 vehicle with its primary a spring k_∞ in parallel with a Maxwell arm (k_m in series
/// with c_m) from a problem file, on a rigid guideway of Emsland's span over a sine of
/// `length_ratio` half-waves a span.
fn maxwell_two_stage(kinf: f64, km: f64, cm: f64, length_ratio: f64) -> System {
    let text = format!(
        r#"
[guideway]
layout = "rigid"
span_m = 24.768
[vehicle]
model = "two-stage"
primary_mass_kg = 32000.0
secondary_mass_kg = 48000.0
secondary_frequency_hz = 0.8
secondary_damping_ratio = 0.3
[vehicle.levitation]
model = "maxwell"
parallel_stiffness_N_per_m = {kinf:e}
series_stiffness_N_per_m = {km:e}
series_damping_Ns_per_m = {cm:e}
[irregularity]
kind = "sine"
depth_m = 0.001
length_ratio = {length_ratio}
[analysis]
regime = "steady"
speeds_kmh = [300.0]
"#
    );
    maglev_design::io::problem::parse(&text, "maxwell.toml", "maxwell")
        .unwrap()
        .system
}

#[test]
fn a_maxwell_primary_rides_a_sine_as_its_closed_form_complex_stiffness_says() {
    // The standard linear solid: F = −k_∞ x − k_m (x − z), c_m ż = k_m (x − z), so
    // K(iω) = k_∞ + k_m c_m iω/(k_m + c_m iω), written here from the element itself, not from
    // the stage's own `dynamic_stiffness`. Its one internal state z runs in the train's
    // stepping (a two-stage vehicle on such a stage runs as one central frame); the steady
    // ride over a sine of four half-waves a span (no step at the joints; at 300 km/h it meets
    // the frame at 6.7 Hz, by its 7 Hz) on a rigid guideway is the harmonic response at
    // ω = π r_l v/L. Its peak is read off the samples with their
    // refinement: Lawson RK4's error at its default step and the peak's interpolation keep
    // well inside 1e-4 for this smooth response (measured: below 1e-6).
    let (m, wp) = (80_000.0, 2.0 * std::f64::consts::PI * 7.0);
    let kp = m * wp * wp;
    for (kinf, km, cm) in [
        (0.6 * kp, 0.6 * kp, 0.6 * kp / wp),
        (0.9 * kp, 0.3 * kp, 0.3 * kp / (3.0 * wp)),
    ] {
        let sys = maxwell_two_stage(kinf, km, cm, 4.0);
        let Vehicle::TwoStage(t) = &sys.vehicle else {
            panic!("a two-stage vehicle")
        };
        assert!(matches!(t.primary, Levitation::Maxwell(_)));
        let v = kmh_to_m_s(300.0);
        let omega = std::f64::consts::PI * 4.0 * v / 24.768;
        let s = nalgebra::Complex::new(0.0, omega);
        let k = kinf + km * cm * s / (km + cm * s);
        let want = secondary_acc_amplitude_on(t, k, omega, 1e-3);
        let got = steady_state(&sys, v, &Analysis::default())
            .unwrap()
            .peaks
            .secondary_acc_max_m_s2
            .unwrap();
        assert!(rel(got, want) < 1e-4, "k_m {km:e}: {got} against {want}");
        // And the element is not a spring: its loss moves the answer from k_∞'s and from
        // k_∞ + k_m's by far more than the tolerance.
        for k_spring in [kinf, kinf + km] {
            let spring = secondary_acc_amplitude_on(t, k_spring.into(), omega, 1e-3);
            assert!(rel(got, spring) > 1e-2, "{got} against a spring's {spring}");
        }
    }
}

#[test]
fn a_maxwell_arm_that_cannot_move_is_a_spring_and_one_that_cannot_resist_is_none() {
    // The limits of the arm: c_m → ∞ makes it a spring k_m in parallel with k_∞; for
    // c_m ≪ k_m/ω the arm's spring hardly stretches and the arm is the damper c_m beside k_∞.
    // The stage's train path against the point vehicle's crossing with that passive spring and
    // damper, an independent integrator: the arm departs from its limit by c_m ω/k_m (1e-7)
    // or k_m/(c_m ω) (1e-2 of the damper's own small effect), and the two integrators agree
    // to 2e-4 at their default steps (the one-frame car against the two-stage vehicle,
    // tests/maglev_train.rs), so 1e-3.
    let (m, wp) = (80_000.0, 2.0 * std::f64::consts::PI * 7.0);
    let kp = m * wp * wp;
    let v = kmh_to_m_s(300.0);
    for (cm, [spring, damper]) in [
        (kp / wp * 1e7, [1.2 * kp, 0.0]),
        (kp / wp * 1e-2, [0.6 * kp, kp / wp * 1e-2]),
    ] {
        // The file's range keeps c_m real; the limits are set on the stage itself.
        let mut sys = maxwell_two_stage(0.6 * kp, 0.6 * kp, 0.6 * kp / wp, 2.0);
        if let Vehicle::TwoStage(t) = &mut sys.vehicle
            && let Levitation::Maxwell(m) = &mut t.primary
        {
            m.series_damping_ns_per_m = cm;
        }
        let mut passive = sys.clone();
        let Vehicle::TwoStage(t) = &mut passive.vehicle else {
            panic!("a two-stage vehicle")
        };
        t.primary = Levitation::Passive(Passive {
            stiffness_n_per_m: spring,
            damping_ns_per_m: damper,
        });
        let a = Analysis::default();
        let got = steady_state(&sys, v, &a).unwrap().peaks;
        let want = steady_state(&passive, v, &a).unwrap().peaks;
        for (name, g, w) in [
            (
                "cabin",
                got.secondary_acc_max_m_s2,
                want.secondary_acc_max_m_s2,
            ),
            ("frame", got.primary_acc_max_m_s2, want.primary_acc_max_m_s2),
            ("gap", got.primary_stroke_max_m, want.primary_stroke_max_m),
        ] {
            let (g, w) = (g.unwrap(), w.unwrap());
            assert!(rel(g, w) < 1e-3, "c_m {cm:e}, {name}: {g} against {w}");
        }
    }
}

#[test]
fn sine_irregularity_response_matches_harmonic_analysis() {
    // Uncoupled, the irregularity's effect on the vehicle adds linearly to the beam's. With
    // r_l = 4 the profile repeats with the span without a step, so the steady response to it
    // alone is the harmonic one of a base excitation at ω = π r_l v / L.
    let sys = tr06_system(EmslandBeam::Concrete).unwrap();
    let vehicle = match &sys.vehicle {
        Vehicle::TwoStage(t) => t.clone(),
        _ => unreachable!(),
    };
    let irr = SineIrregularity {
        depth_m: 1e-3,
        length_ratio: 4.0,
    };
    let with = sys.clone().with_irregularity(Arc::new(irr));
    let v = kmh_to_m_s(300.0);
    // The same grid for both runs, so that the histories subtract sample by sample.
    let grid = Resolution {
        steps_per_unit: Some(2000),
        ..Resolution::default()
    };
    let a = Analysis::default()
        .with_coupling(Coupling::Uncoupled)
        .with_history()
        .with_resolution(grid);
    let h1 = steady_state(&with, v, &a).unwrap().history.unwrap();
    let h0 = steady_state(&sys, v, &a).unwrap().history.unwrap();
    let amp = (0..h1.crossing_samples)
        .map(|i| (h1.secondary_acc_m_s2[i] - h0.secondary_acc_m_s2[i]).abs())
        .fold(0.0, f64::max);
    let omega = std::f64::consts::PI * 4.0 * v / sys.guideway.span_m();
    let expected = secondary_acc_amplitude(&vehicle, omega, 1e-3);
    // Sampling a sinusoid of ~4 periods per crossing at hundreds of points loses < 1e-4.
    assert!(rel(amp, expected) < 1e-3, "{amp} vs harmonic {expected}");
}

#[test]
fn irregularity_inputs_convert_as_the_report_defines() {
    // Eq. 43: r_d = d / y_m; Eq. 45: k Ω = π r_l.
    let s = SineIrregularity::from_depth_ratio(0.05, 0.0077, 3.0);
    assert!((s.depth_m - 0.05 * 0.0077).abs() < 1e-15);
    let rl = SineIrregularity::length_ratio_from_k(10.0, 1.0);
    assert!((rl - 10.0 / std::f64::consts::PI).abs() < 1e-12);
}

#[test]
fn from_rest_reports_every_unit() {
    let sys = baseline(Layout::TwoSpan);
    let r = from_rest(
        &sys,
        sys.guideway.speed_from_ratio(0.4),
        5,
        &Analysis::default(),
    )
    .unwrap();
    assert_eq!(r.per_unit.len(), 5);
    assert_eq!(r.entry_states.len(), 6);
    assert!(r.entry_states[0].iter().all(|x| *x == 0.0));
    assert!(
        r.per_unit
            .iter()
            .all(|p| p.second_midspan_deflection_max_m.is_some())
    );
    assert!(from_rest(&sys, 10.0, 0, &Analysis::default()).is_err());
}

/// The sine profile with its step at the joint replaced by a linear ramp over the last
/// `ramp` fraction of the span, so that the profile is continuous.
#[derive(Debug)]
struct RampedSine {
    depth_m: f64,
    length_ratio: f64,
    ramp: f64,
}

impl Irregularity for RampedSine {
    fn at(&self, x: f64, span: f64) -> (f64, f64) {
        let k = std::f64::consts::PI * self.length_ratio / span;
        let x0 = span * (1.0 - self.ramp);
        if x < x0 {
            (
                self.depth_m * (k * x).sin(),
                self.depth_m * k * (k * x).cos(),
            )
        } else {
            let y0 = self.depth_m * (k * x0).sin();
            let slope = -y0 / (span - x0);
            (y0 + slope * (x - x0), slope)
        }
    }
    fn max_wavenumber_rad_per_m(&self, span: f64) -> f64 {
        // resolve the ramp with about ten steps
        10.0 / (self.ramp * span)
    }
}

#[test]
fn profile_step_is_the_limit_of_a_steep_ramp() {
    // A step Δu in the profile gives the damper an impulse c_p Δu: the primary velocity jumps
    // by −(c_p/m_p) Δu. A ramp of vanishing length has the same limit. Compare the secondary
    // acceleration and the midspan deflection (both finite through the ramp).
    let d = Dimensionless {
        frequency_ratio: 1.0,
        ..Dimensionless::report_baseline()
    };
    let (g, veh) = d.realise(&reference_beam(Layout::SingleSpan)).unwrap();
    let ym = g.report_reference_deflection_m(Vehicle::TwoStage(veh.clone()).weight_n());
    let (depth, rl) = (0.2 * ym, 3.5);
    let sys = System::new(g, Vehicle::TwoStage(veh));
    let v = sys.guideway.speed_from_ratio(0.4);
    let run = |irr: Arc<dyn Irregularity>, cv: ContactVelocity| {
        let s = sys.clone().with_irregularity(irr);
        steady_state(&s, v, &Analysis::default().with_contact_velocity(cv))
            .unwrap()
            .peaks
    };
    let step = run(
        Arc::new(SineIrregularity {
            depth_m: depth,
            length_ratio: rl,
        }),
        ContactVelocity::Total,
    );
    let report = run(
        Arc::new(SineIrregularity {
            depth_m: depth,
            length_ratio: rl,
        }),
        ContactVelocity::Report,
    );
    let err = |ramp: f64| {
        let p = run(
            Arc::new(RampedSine {
                depth_m: depth,
                length_ratio: rl,
                ramp,
            }),
            ContactVelocity::Total,
        );
        rel(
            p.secondary_acc_max_m_s2.unwrap(),
            step.secondary_acc_max_m_s2.unwrap(),
        )
    };
    let (e1, e2) = (err(1e-2), err(1e-3));
    assert!(e2 < e1 && e2 < 2e-3, "ramp 1e-2: {e1}, 1e-3: {e2}");
    // The report's form (no impulse, no v ∂y/∂x) misses the limit by far more.
    let miss = rel(
        report.secondary_acc_max_m_s2.unwrap(),
        step.secondary_acc_max_m_s2.unwrap(),
    );
    assert!(miss > 10.0 * e2, "report form differs by {miss} only");
}

#[test]
fn the_reports_march_reaches_the_direct_fixed_point() {
    // §3.1's method (cross units until the entry state repeats to 1e-10) and the direct fixed
    // point are independent routes to the same steady state.
    for (sys, vr) in [
        (baseline(Layout::SingleSpan), 0.25),
        (tr06_system(EmslandBeam::Steel).unwrap(), 0.3386),
    ] {
        let v = sys.guideway.speed_from_ratio(vr);
        let (march, units) = march_to_steady(&sys, v, 1e-10, 1000, &Analysis::default()).unwrap();
        let direct = steady_state(&sys, v, &Analysis::default()).unwrap();
        assert!(units > 10 && units < 1000);
        for (x, y) in key_peaks(&march).iter().zip(key_peaks(&direct.peaks)) {
            assert!(rel(*x, y) < 1e-6, "march {x} vs direct {y}");
        }
    }
}

/// Cases for the integrator checks: the TR06 two-stage vehicle on both guideways, the report's
/// baseline on two spans with a profile that steps at the joints, the sprung mass of Yang and
/// Wu, and a pulsating moving force.
fn integrator_cases() -> Vec<(&'static str, System, f64)> {
    let d = Dimensionless {
        frequency_ratio: 1.0,
        ..Dimensionless::report_baseline()
    };
    let (g, veh) = d.realise(&reference_beam(Layout::TwoSpan)).unwrap();
    let ym = g.report_reference_deflection_m(Vehicle::TwoStage(veh.clone()).weight_n());
    let irr = SineIrregularity::from_depth_ratio(
        0.05,
        ym,
        SineIrregularity::length_ratio_from_k(10.0, 1.0),
    );
    let stepped = System::new(g, Vehicle::TwoStage(veh)).with_irregularity(Arc::new(irr));
    let stepped_v = stepped.guideway.speed_from_ratio(0.4);
    let yang_wu = System::new(
        Beam::from_first_frequency(Layout::SingleSpan, 25.0, 2303.0, 4.6, 0.02, 5).unwrap(),
        // Damped (ζ ≈ 0.05) so that the uncoupled crossing has a steady state too.
        Vehicle::SprungMass(SprungMass {
            mass_kg: 5750.0,
            stiffness_n_per_m: 1595e3,
            damping_ns_per_m: 9.6e3,
        }),
    );
    let pulsating = System::new(
        reference_beam(Layout::SingleSpan),
        Vehicle::MovingForce(MovingForce {
            force_n: 1e5,
            pulsating_ratio: 0.2,
            pulsating_frequency_rad_s: 40.0,
        }),
    );
    let pulsating_v = pulsating.guideway.speed_from_ratio(0.5);
    vec![
        (
            "TR06 concrete",
            tr06_system(EmslandBeam::Concrete).unwrap(),
            kmh_to_m_s(400.0),
        ),
        (
            "TR06 steel",
            tr06_system(EmslandBeam::Steel).unwrap(),
            kmh_to_m_s(300.0),
        ),
        ("baseline, stepped profile", stepped, stepped_v),
        ("sprung mass", yang_wu, 27.78),
        ("pulsating force", pulsating, pulsating_v),
    ]
}

#[test]
fn exponential_and_runge_kutta_integrators_agree() {
    // Two independent integrators on grids 8 times finer than the default. Both are of order
    // 4 and within about 1e-4 at the default step, so each should be within about
    // 1e-4 / 8^4 ≈ 2.4e-8 here; 5e-7 leaves a margin of 20 and still fails a scheme whose
    // weights are wrong (order 2 or less: 1e-4 / 8^2 ≈ 1.6e-6).
    for (name, sys, v) in integrator_cases() {
        for coupling in [Coupling::Coupled, Coupling::Uncoupled] {
            let run = |integrator: Integrator| {
                let res = Resolution::default()
                    .with_integrator(integrator)
                    .refined(8.0);
                steady_state(
                    &sys,
                    v,
                    &Analysis::default()
                        .with_coupling(coupling)
                        .with_resolution(res),
                )
                .unwrap()
            };
            let (e, r) = (run(Integrator::Exponential), run(Integrator::RungeKutta4));
            let d = state_distance(&sys, &e.entry_state, &r.entry_state);
            assert!(
                d < 5e-7,
                "{name} {coupling:?}: entry states differ by {d:e}"
            );
            let (p, q) = (&e.peaks, &r.peaks);
            let mut pairs = vec![
                (p.midspan_deflection_max_m, q.midspan_deflection_max_m),
                (p.deflection_max_m, q.deflection_max_m),
                (p.contact_force_max_n, q.contact_force_max_n),
                (p.contact_force_min_n, q.contact_force_min_n),
            ];
            if let (Some(a), Some(b)) = (p.secondary_acc_max_m_s2, q.secondary_acc_max_m_s2) {
                pairs.push((a, b));
            }
            if let (Some(a), Some(b)) = (p.primary_acc_max_m_s2, q.primary_acc_max_m_s2) {
                pairs.push((a, b));
            }
            for (a, b) in pairs {
                assert!(rel(a, b) < 5e-7, "{name} {coupling:?}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn exponential_integrator_is_fourth_order() {
    // The steady entry state on grids of N, 2N and 4N steps against 32N: halving the step
    // must divide the error by about 2^4 = 16. The lower bound 9 (order 3.2) fails a scheme of
    // order 2 or 3 (ratios 4, 8); the upper bound 64 (order 6) catches a reference that is no
    // better than the grids it judges. Errors of different sign can cancel before the
    // asymptotic regime, which puts single ratios above 16 (30 has been seen).
    // The moving force has no vehicle state; tests/moving_force.rs holds it to the closed form.
    let cases = integrator_cases();
    for (name, sys, v) in cases.into_iter().filter(|c| c.0 != "pulsating force") {
        let a = Analysis::default();
        let base = time_steps(&sys, v, &a).unwrap();
        let at = |steps: usize| {
            let res = Resolution {
                steps_per_unit: Some(steps),
                ..Resolution::default()
            };
            steady_state(&sys, v, &a.clone().with_resolution(res))
                .unwrap()
                .entry_state
        };
        // Half the default step count: the errors are well above rounding there.
        let n = (base / 4) * 2;
        let reference = at(32 * n);
        let errors: Vec<f64> = [n, 2 * n, 4 * n]
            .iter()
            .map(|&s| state_distance(&sys, &at(s), &reference))
            .collect();
        for w in errors.windows(2) {
            let ratio = w[0] / w[1];
            assert!(
                (9.0..64.0).contains(&ratio),
                "{name}: error ratio {ratio} ({errors:?})"
            );
        }
    }
}

#[test]
fn runge_kutta_error_at_the_stiff_damped_corner_is_fourth_order_truncation() {
    // The steel girder with the design studies' stiffest, most damped primary (f_p 12 Hz,
    // ζ_p 0.8), uncoupled, is where RK4 at its own default is furthest off in the scan (4.1e-4
    // in the primary acceleration at 150 km/h; 1.6e-4 at the 400 km/h used here, which is
    // cheaper). The error grows with ζ_p at a fixed grid (docs/model.md §4): the damper passes
    // the contact velocity, which carries RK4's truncation error in the beam's fast modes,
    // straight into the primary acceleration. That is an accuracy limit of the reference scheme, not a defect, if the error falls as
    // Δt⁴: ratios between 9 and 64 per halving (as in exponential_integrator_is_fourth_order),
    // against RK4 16× finer. The exponential scheme propagates the modes exactly and must be
    // within the project's 1e-4 at its default there.
    let mut sys = tr06_system(EmslandBeam::Steel).unwrap();
    let Vehicle::TwoStage(t) = &mut sys.vehicle else {
        panic!("TR06 is a two-stage vehicle")
    };
    let (m, w) = (t.total_mass_kg(), 2.0 * std::f64::consts::PI * 12.0);
    t.primary = Levitation::Passive(Passive {
        stiffness_n_per_m: m * w * w,
        damping_ns_per_m: 2.0 * 0.8 * m * w,
    });
    let v = kmh_to_m_s(400.0);
    let rk4 = Resolution::default().with_integrator(Integrator::RungeKutta4);
    let acc_p = |res: Resolution| {
        let a = Analysis::default()
            .with_coupling(Coupling::Uncoupled)
            .with_resolution(res);
        steady_state(&sys, v, &a)
            .unwrap()
            .peaks
            .primary_acc_max_m_s2
            .unwrap()
    };
    let reference = acc_p(rk4.refined(16.0));
    let errors: Vec<f64> = [1.0, 2.0, 4.0]
        .iter()
        .map(|&f| rel(acc_p(rk4.refined(f)), reference))
        .collect();
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((9.0..64.0).contains(&ratio), "ratio {ratio} ({errors:?})");
    }
    let exponential = rel(acc_p(Resolution::default()), reference);
    assert!(exponential < 1e-4, "exponential scheme {exponential:e}");
}

#[test]
fn beam_wide_maximum_converges_with_the_grid() {
    // The largest deflection anywhere on the unit is a maximum over x and t of a smooth field;
    // like every peak it must settle as the grid is refined. The default is held to the
    // project's 1e-4; grids 4× and 16× finer differ in the integration by about
    // 1e-4/4^4 ≈ 4e-7, so 1e-5 between them leaves a margin of 25. (A search window fixed
    // in samples around the best station, used before, cut the peak off on fine grids: 2.5e-4
    // low at 10× on TR06 concrete, 200 km/h.)
    let cases = [
        (
            tr06_system(EmslandBeam::Concrete).unwrap(),
            kmh_to_m_s(200.0),
        ),
        (
            tr06_system(EmslandBeam::Concrete).unwrap(),
            kmh_to_m_s(400.0),
        ),
        (tr06_system(EmslandBeam::Steel).unwrap(), kmh_to_m_s(200.0)),
        (
            baseline(Layout::TwoSpan),
            baseline(Layout::TwoSpan).guideway.speed_from_ratio(0.5),
        ),
    ];
    for (sys, v) in cases {
        let at = |factor: f64| {
            let a = Analysis::default().with_resolution(Resolution::default().refined(factor));
            steady_state(&sys, v, &a).unwrap().peaks
        };
        let (p1, p4, p16) = (at(1.0), at(4.0), at(16.0));
        let layout = sys.guideway.beam().unwrap().layout;
        assert!(
            rel(p1.deflection_max_m, p16.deflection_max_m) < 1e-4,
            "{layout:?} {v}: {} vs {}",
            p1.deflection_max_m,
            p16.deflection_max_m
        );
        assert!(
            rel(p4.deflection_max_m, p16.deflection_max_m) < 1e-5,
            "{layout:?} {v}: {} vs {}",
            p4.deflection_max_m,
            p16.deflection_max_m
        );
        assert!(p16.deflection_max_m >= p16.midspan_deflection_max_m);
    }
}
