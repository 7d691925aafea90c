//! Vertical curves: the vehicle follows the curve and its suspension settles to the
//! quasi-static strokes m v²/(R k).

use maglev_design::physics::excitation::{Alignment, CurveKind, VerticalCurve};
use maglev_design::physics::regime::line;
use maglev_design::physics::tr06::{EmslandBeam, tr06_system};
use maglev_design::*;

fn curve(kind: CurveKind) -> Alignment {
    Alignment {
        curves: vec![VerticalCurve {
            start_m: 200.0,
            length_m: 3000.0,
            radius_m: 20_600.0,
            kind,
        }],
    }
}

#[test]
fn in_a_long_sag_the_strokes_settle_to_the_quasi_static_values() {
    // 400 km/h in a 20.6 km sag: v²/R = 0.599 m/s² (issue 13's 0.6 m/s²). The curve lasts
    // 27 s, 22 periods of the 0.8 Hz cabin mode at ζ 0.3: by its end the transient of the
    // abrupt entry has decayed to e^(−2π·0.3·0.8·27) ≈ 1e-18, so the strokes must equal
    // m_s v²/(R k_s) and (m_p + m_s) v²/(R k_p), and the cabin's acceleration v²/R, to 0.1 %.
    let base = tr06_system(EmslandBeam::Concrete).unwrap();
    let Vehicle::TwoStage(t) = base.vehicle.clone() else {
        panic!("two-stage")
    };
    let pitch = 24.768;
    let v = kmh_to_m_s(400.0);
    let units = (3400.0 / pitch) as usize;
    for kind in [CurveKind::Sag, CurveKind::Crest] {
        let sys =
            System::new(Rigid { span_m: pitch }, base.vehicle.clone()).with_alignment(curve(kind));
        let r = line(&sys, v, units, 0, &Analysis::default())
            .unwrap()
            .record;
        // The last sample inside the curve.
        let k = ((3200.0 / v) / r.dt_s) as usize - 1;
        let a = v * v / 20_600.0;
        let s_qs = t.secondary_mass_kg * a / t.secondary_stiffness_n_per_m;
        let p_qs = t.total_mass_kg() * a / t.primary.passive().unwrap().stiffness_n_per_m;
        let sign = if kind == CurveKind::Sag { 1.0 } else { -1.0 };
        for (name, got, want) in [
            ("secondary stroke", r.secondary_stroke_m[k].abs(), s_qs),
            ("gap change", r.primary_stroke_m[k].abs(), p_qs),
            ("cabin acceleration", r.secondary_acc_m_s2[k].abs(), a),
        ] {
            assert!(
                (got / want - 1.0).abs() < 1e-3,
                "{kind:?} {name}: {got} against {want}"
            );
        }
        // A sag presses the car down (upward acceleration, y positive up), a crest lifts it.
        assert!(
            sign * r.secondary_acc_m_s2[k] > 0.0,
            "{kind:?}: the cabin's acceleration sense"
        );
        // The abrupt entry overshoots the settled stroke (by the step response of ζ_s = 0.3).
        let peak = r
            .secondary_stroke_m
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(
            peak > 1.2 * s_qs && peak < 1.5 * s_qs,
            "{kind:?}: overshoot {}",
            peak / s_qs
        );
    }
}

#[test]
fn a_flexible_guideway_adds_its_span_passing_to_the_curve() {
    // On the Emsland girders the settled curve response is the same, with the span-passing
    // oscillation about it: the stroke's mean over the last spans of the curve is the
    // quasi-static value once the straight line's own span-passing mean is taken off
    // (the system is linear, so the two superpose: 1e-3).
    let base = tr06_system(EmslandBeam::Concrete).unwrap();
    let Vehicle::TwoStage(t) = base.vehicle.clone() else {
        panic!("two-stage")
    };
    let v = kmh_to_m_s(400.0);
    let span = base.guideway.unit_length_m();
    let units = (3400.0 / span) as usize;
    let sys = base.clone().with_alignment(curve(CurveKind::Sag));
    let r = line(&sys, v, units, 0, &Analysis::default())
        .unwrap()
        .record;
    let end = ((3200.0 / v) / r.dt_s) as usize;
    let window = ((10.0 * span / v) / r.dt_s) as usize;
    let curve_mean = r.secondary_stroke_m[end - window..end].iter().sum::<f64>() / window as f64;
    let straight = line(&base, v, units, 0, &Analysis::default())
        .unwrap()
        .record;
    let straight_mean = straight.secondary_stroke_m[end - window..end]
        .iter()
        .sum::<f64>()
        / window as f64;
    // The settled stroke, signed as the rigid guideway's run has it.
    let rigid = System::new(Rigid { span_m: span }, base.vehicle.clone())
        .with_alignment(curve(CurveKind::Sag));
    let rigid_run = line(&rigid, v, units, 0, &Analysis::default())
        .unwrap()
        .record;
    let rigid_end = ((3200.0 / v) / rigid_run.dt_s) as usize;
    let sign = rigid_run.secondary_stroke_m[rigid_end - 1].signum();
    let s_qs = sign * t.secondary_mass_kg * v * v / 20_600.0 / t.secondary_stiffness_n_per_m;
    let got = curve_mean - straight_mean;
    assert!((got / s_qs - 1.0).abs() < 1e-3, "{got} against {s_qs}");
}
