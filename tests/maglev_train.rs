//! The distributed-magnet maglev train (`model = "maglev-train"`) against its limits: one
//! central frame is the two-stage vehicle, the uncoupled and the softly suspended trains are
//! the train of moving forces, a spread magnet scales each mode by sin(nπa/2L)/(nπa/2L), and a
//! long uniform train leaves the closed-form residual vibration.

use maglev_design::io::problem::parse;
use maglev_design::io::writer::to_toml;
use maglev_design::physics::excitation::{
    Alignment, CurveKind, GERMAN_LOW_A, Roughness, SineIrregularity, Spectrum, VerticalCurve,
    log_quadrature,
};
use maglev_design::physics::guideway::SpanChain;
use maglev_design::physics::regime::{FLOQUET_PANELS, RIGID_PANELS, SpectralRoute, line, spectral};
use maglev_design::physics::vehicle::{Levitation, MaglevTrain, Passive};
use maglev_design::{
    Analysis, Beam, Coupling, Guideway, Layout, Peaks, Resolution, Rigid, System, TwoStage,
    Vehicle, from_rest, kmh_to_m_s, steady_state,
};

use std::f64::consts::PI;
use std::sync::Arc;

/// The Emsland concrete beam (ANL-92/19 Table 1).
fn concrete(modes: usize, zeta: f64) -> Beam {
    Beam::from_first_frequency(
        Layout::SingleSpan,
        24.858,
        36.8e3 / 9.80665,
        6.5,
        zeta,
        modes,
    )
    .unwrap()
}

/// The TR06 train: `cars` cars of 25.5 m on 4 frames of 8 t, magnets of 6.192 m, the
/// report's suspension frame by frame (Eq. 31 against each frame's share of the car).
fn tr06_train(cars: usize, fp_hz: f64) -> MaglevTrain {
    let (mf, mc, frames) = (8000.0, 29200.0, 4usize);
    let share = mf + mc / frames as f64;
    let (wp, ws) = (2.0 * PI * fp_hz, 2.0 * PI * 0.8);
    let positions = MaglevTrain::evenly_spaced(25.5, frames);
    MaglevTrain {
        cars,
        car_length_m: 25.5,
        secondary_positions_m: positions.clone(),
        frame_positions_m: positions,
        magnet_length_m: 6.192,
        frame_mass_kg: mf,
        cabin_mass_kg: mc,
        cabin_pitch_inertia_kg_m2: 1.6e6,
        levitation: Levitation::Passive(Passive {
            stiffness_n_per_m: share * wp * wp,
            damping_ns_per_m: 2.0 * 0.4 * share * wp,
        }),
        secondary_stiffness_n_per_m: mc / frames as f64 * ws * ws,
        secondary_damping_ns_per_m: 2.0 * 0.3 * mc / frames as f64 * ws,
    }
}

/// A finer RK4 than the default (ρΔt 0.1 against 0.45), for comparisons at 1e-3.
fn fine() -> Analysis {
    Analysis::default()
        .with_history()
        .with_resolution(Resolution {
            max_omega_dt: 0.1,
            ..Resolution::default()
        })
}

fn steady(
    g: impl Into<Guideway>,
    v: Vehicle,
    kmh: f64,
    a: &Analysis,
) -> maglev_design::SteadyState {
    steady_state(&System::new(g.into(), v), kmh_to_m_s(kmh), a).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// One car on one central frame with a point magnet, carrying the two-stage vehicle `t`: its
/// primary mass on the frame, its secondary mass in the cabin.
fn central_point_frame(t: &TwoStage) -> MaglevTrain {
    t.one_frame_car()
}

/// The peaks two runs are compared on: midspan, forces, cabin and frame accelerations, gap.
fn vehicle_pairs(a: &Peaks, b: &Peaks) -> [(&'static str, f64, f64); 6] {
    let opt = |x: Option<f64>| x.unwrap();
    [
        (
            "midspan",
            a.midspan_deflection_max_m,
            b.midspan_deflection_max_m,
        ),
        ("force max", a.contact_force_max_n, b.contact_force_max_n),
        ("force min", a.contact_force_min_n, b.contact_force_min_n),
        (
            "cabin",
            opt(a.secondary_acc_max_m_s2),
            opt(b.secondary_acc_max_m_s2),
        ),
        (
            "frame",
            opt(a.primary_acc_max_m_s2),
            opt(b.primary_acc_max_m_s2),
        ),
        (
            "gap",
            opt(a.primary_stroke_max_m),
            opt(b.primary_stroke_max_m),
        ),
    ]
}

/// The train's passive stage (every train here has one).
fn passive(t: &MaglevTrain) -> &Passive {
    t.levitation.passive().expect("a passive stage")
}

#[test]
fn one_car_on_one_central_frame_with_a_point_magnet_is_the_two_stage_vehicle() {
    // Nothing excites the pitch, and the frame is the primary mass: the report's TR06 car
    // (m_p 32 t, m_s 29.2 t, 7 Hz/0.4, 0.8 Hz/0.3). The two-stage vehicle is stepped by the
    // exponential integrator, the train by RK4: peaks agree within 1e-3.
    let t = TwoStage::from_frequencies(32000.0, 29200.0, 7.0, 0.4, 0.8, 0.3).unwrap();
    let train = central_point_frame(&t);
    assert!(!train.has_pitch());
    for kmh in [200.0, 400.0] {
        let two = steady(
            concrete(5, 0.02),
            Vehicle::TwoStage(t.clone()),
            kmh,
            &fine(),
        )
        .peaks;
        let mt = steady(
            concrete(5, 0.02),
            Vehicle::MaglevTrain(train.clone()),
            kmh,
            &fine(),
        )
        .peaks;
        for (what, a, b) in vehicle_pairs(&mt, &two) {
            assert!(rel(a, b) < 1e-3, "{kmh} km/h, {what}: {a} against {b}");
        }
    }
}

/// The deflection peaks of the train against those of its static loads as a force train.
fn against_force_train(
    g: impl Into<Guideway> + Clone,
    train: &MaglevTrain,
    coupling: Coupling,
    kmh: f64,
) -> f64 {
    let a = fine().with_coupling(coupling);
    let mt = steady(g.clone(), Vehicle::MaglevTrain(train.clone()), kmh, &a).peaks;
    let ft = steady(g, Vehicle::ForceTrain(train.static_force_train()), kmh, &a).peaks;
    let scale = ft.deflection_max_m;
    assert_eq!(
        mt.span_midspan_deflection_max_m.len(),
        ft.span_midspan_deflection_max_m.len()
    );
    mt.span_midspan_deflection_max_m
        .iter()
        .zip(&ft.span_midspan_deflection_max_m)
        .map(|(a, b)| (a - b).abs() / scale)
        .fold(
            (mt.deflection_max_m - ft.deflection_max_m).abs() / scale,
            f64::max,
        )
}

/// problems/tr06_train_continuous.toml's guideway, read from the file: three continuous spans
/// of 24.858 m of the concrete girder (36.8 kN/m, EI 2.4535e10 N·m²), six modes.
fn shipped_chain() -> Guideway {
    let text = std::fs::read_to_string("problems/tr06_train_continuous.toml").unwrap();
    let problem = parse(&text, "tr06_train_continuous.toml", "x").unwrap();
    assert!(matches!(problem.system.guideway, Guideway::Chain(_)));
    problem.system.guideway
}

fn three_spans() -> SpanChain {
    SpanChain::uniform(&[24.768, 24.768, 31.0], true, 2.45e10, 3750.0, 0.02, 6)
}

#[test]
fn uncoupled_the_train_loads_the_guideway_as_its_static_force_train() {
    // Uncoupled, the guideway feels the frames' static loads alone: exactly the force train
    // (integrated exactly per step), here the two-car train over single spans (four units
    // under it at once) and over an unequal continuous 3-span chain. Within 1e-3 of the peak.
    for kmh in [150.0, 400.0] {
        let e = against_force_train(
            concrete(4, 0.02),
            &tr06_train(2, 7.0),
            Coupling::Uncoupled,
            kmh,
        );
        assert!(e < 1e-3, "beam, {kmh} km/h: {e}");
        let e = against_force_train(three_spans(), &tr06_train(2, 7.0), Coupling::Uncoupled, kmh);
        assert!(e < 1e-3, "chain, {kmh} km/h: {e}");
    }
}

#[test]
fn a_train_on_soft_primary_suspensions_is_the_train_of_moving_forces() {
    // With a 0.1 Hz primary the frames barely push back on the guideway: coupled, the train's
    // deflections come within 1e-3 of the force train's; with the real 7 Hz they do not
    // (the suspension's dynamic force is several per cent at 400 km/h).
    let soft = against_force_train(
        concrete(4, 0.02),
        &tr06_train(2, 0.1),
        Coupling::Coupled,
        400.0,
    );
    assert!(soft < 1e-3, "soft: {soft}");
    let real = against_force_train(
        concrete(4, 0.02),
        &tr06_train(2, 7.0),
        Coupling::Coupled,
        400.0,
    );
    assert!(real > 1e-2, "the real suspension should matter: {real}");
}

#[test]
fn a_magnets_mean_mode_is_the_point_value_times_the_sinc_factor() {
    // ψ̄_n over [c − a/2, c + a/2] of sin(nπx/L) is sin(nπc/L) · sin(nπa/2L)/(nπa/2L); and
    // its rate d/dc matches a central difference, on and partly off the unit.
    let b = concrete(5, 0.02).modal_basis().unwrap();
    let l = 24.858;
    let n = b.len();
    let (mut mean, mut rate, mut lo, mut hi) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut point = vec![0.0; n];
    for a in [1.0, 6.192, 12.0] {
        for c in [7.0, 12.429, 17.5] {
            b.spread_shapes(c + 0.5 * a, a, &mut mean, None, &mut lo, &mut hi);
            b.shapes_at(c, &mut point);
            for k in 0..n {
                let x = (k + 1) as f64 * PI * a / (2.0 * l);
                let expect = point[k] * x.sin() / x;
                assert!(
                    (mean[k] - expect).abs() < 1e-12 * point[k].abs().max(1.0),
                    "a {a} c {c} n {}",
                    k + 1
                );
            }
        }
    }
    let chain = three_spans();
    let cb = Guideway::Chain(chain).modal_basis().unwrap();
    let n = cb.len();
    let (mut mean, mut rate2, mut lo, mut hi) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut m1, mut m2) = (vec![0.0; n], vec![0.0; n]);
    rate.resize(n, 0.0);
    let h = 1e-5;
    for front in [3.0, 20.0, 40.0, 77.0, 82.0] {
        cb.spread_shapes(front, 6.192, &mut mean, Some(&mut rate2), &mut lo, &mut hi);
        cb.spread_shapes(front + h, 6.192, &mut m1, None, &mut lo, &mut hi);
        cb.spread_shapes(front - h, 6.192, &mut m2, None, &mut lo, &mut hi);
        for k in 0..n {
            let fd = (m1[k] - m2[k]) / (2.0 * h);
            let scale = rate2.iter().fold(0.0f64, |s, r| s.max(r.abs()));
            assert!(
                (fd - rate2[k]).abs() < 1e-5 * scale,
                "front {front} mode {k}: {fd} against {}",
                rate2[k]
            );
        }
    }
}

/// Ten cars of 25 m whose five 5 m magnets abut (a uniform load 250 m long) and the undamped
/// one-mode 25 m span under them: the span length, the span and the train.
fn long_uniform_train() -> (f64, Beam, MaglevTrain) {
    let l = 25.0;
    let g = Beam::from_first_frequency(Layout::SingleSpan, l, 4000.0, 5.0, 0.0, 1).unwrap();
    let mut train = tr06_train(10, 7.0);
    train.car_length_m = l;
    train.frame_positions_m = MaglevTrain::evenly_spaced(l, 5);
    train.secondary_positions_m = train.frame_positions_m.clone();
    train.magnet_length_m = 5.0;
    (l, g, train)
}

#[test]
fn a_long_uniform_train_leaves_the_residual_of_the_closed_form() {
    // Ten cars of 25 m whose five 5 m magnets abut: a uniform load 250 m long, uncoupled, on
    // an undamped one-mode span. Once its front has crossed the span, mode 1 oscillates about
    // its static value with amplitude |cos πr|/|4r² − 1| of it, r = f1 L/V (docs/model.md
    // §11), read off the midspan history while the whole span is loaded: within 2e-3.
    let (l, g, train) = long_uniform_train();
    for r in [0.7, 1.2] {
        let v = 5.0 * l / r;
        let a = Analysis::default()
            .with_history()
            .with_coupling(Coupling::Uncoupled);
        let h = steady_state(
            &System::new(
                Guideway::Beam(g.clone()),
                Vehicle::MaglevTrain(train.clone()),
            ),
            v,
            &a,
        )
        .unwrap()
        .history
        .unwrap();
        let window: Vec<f64> = h
            .t_s
            .iter()
            .zip(&h.midspan_deflection_m)
            .filter(|(t, _)| **t > 1.05 * l / v && **t < 9.5 * l / v)
            .map(|(_, w)| *w)
            .collect();
        let (lo, hi) = window
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), w| {
                (a.min(*w), b.max(*w))
            });
        let ratio = (hi - lo) / (hi + lo);
        let expect = (PI * r).cos().abs() / (4.0 * r * r - 1.0).abs();
        assert!(
            (ratio - expect).abs() < 2e-3,
            "r {r}: {ratio} against {expect}"
        );
    }
}

#[test]
fn the_shipped_train_reads_writes_and_reads_back_alike() {
    let text = std::fs::read_to_string("problems/tr06_train_emsland_concrete.toml").unwrap();
    let s = parse(&text, "tr06_train_emsland_concrete.toml", "x").unwrap();
    let Vehicle::MaglevTrain(t) = &s.system.vehicle else {
        panic!("not a maglev train");
    };
    // Eq. 31 frame by frame: k_p = (m_f + m_c/F)(2π·7)², k_s = (m_c/F)(2π·0.8)².
    assert!(
        rel(
            t.levitation.passive().unwrap().stiffness_n_per_m,
            15300.0 * (2.0 * PI * 7.0).powi(2)
        ) < 1e-12
    );
    assert!(
        rel(
            t.secondary_stiffness_n_per_m,
            7300.0 * (2.0 * PI * 0.8).powi(2)
        ) < 1e-12
    );
    assert_eq!(t.frame_positions_m, vec![3.1875, 9.5625, 15.9375, 22.3125]);
    let back = parse(&to_toml(&s).unwrap(), "back.toml", "x").unwrap();
    assert_eq!(back.system.vehicle, s.system.vehicle);
}

#[test]
fn four_modes_carry_the_shipped_trains_peaks_as_eight_do() {
    // The shipped single-span problem keeps 4 modes: its magnets, a quarter span long, filter
    // the higher ones (mode 5's static share at midspan is 1/625 of mode 1's, before the
    // filter), and the suspension filters them from the cabin. At 400 km/h, coupled, 4 modes
    // and 8 agree within 1 % on the deflection, the frame force and the cabin's acceleration.
    let a = Analysis::default();
    let run = |modes| {
        steady(
            concrete(modes, 0.02),
            Vehicle::MaglevTrain(tr06_train(2, 7.0)),
            400.0,
            &a,
        )
        .peaks
    };
    let (p4, p8) = (run(4), run(8));
    for (what, x, y) in [
        ("deflection", p4.deflection_max_m, p8.deflection_max_m),
        ("force", p4.contact_force_max_n, p8.contact_force_max_n),
        (
            "cabin",
            p4.secondary_acc_max_m_s2.unwrap(),
            p8.secondary_acc_max_m_s2.unwrap(),
        ),
    ] {
        assert!(rel(x, y) < 1e-2, "{what}: {x} with 4 modes, {y} with 8");
    }
}

fn from_rest_peaks(
    g: impl Into<Guideway>,
    v: Vehicle,
    kmh: f64,
    units: usize,
    a: &Analysis,
) -> Vec<Peaks> {
    let s = System::new(g.into(), v);
    from_rest(&s, kmh_to_m_s(kmh), units, a).unwrap().per_unit
}

#[test]
fn from_rest_uncoupled_every_unit_deflects_as_the_force_train_passes_one() {
    // Uncoupled, every unit is at rest when the front reaches it and feels the static loads
    // alone, so each unit of the line deflects exactly as the force train's passage over one
    // (integrated exactly): every midspan and the largest deflection within 1e-3 of the peak,
    // on single spans (four units under the train at once) and on the 3-span chain.
    let train = tr06_train(2, 7.0);
    let a = fine().with_coupling(Coupling::Uncoupled);
    let ft = |g: Guideway| {
        steady(
            g,
            Vehicle::ForceTrain(train.static_force_train()),
            400.0,
            &a,
        )
    };
    for (g, units) in [
        (Guideway::from(concrete(4, 0.02)), 6),
        (Guideway::from(three_spans()), 2),
    ] {
        let want = ft(g.clone()).peaks;
        let got = from_rest_peaks(g, Vehicle::MaglevTrain(train.clone()), 400.0, units, &a);
        assert_eq!(got.len(), units);
        for (j, p) in got.iter().enumerate() {
            let scale = want.deflection_max_m;
            let mut e = (p.deflection_max_m - want.deflection_max_m).abs() / scale;
            for (x, y) in p
                .span_midspan_deflection_max_m
                .iter()
                .zip(&want.span_midspan_deflection_max_m)
            {
                e = e.max((x - y).abs() / scale);
            }
            assert!(e < 1e-3, "unit {j} of {units}: {e}");
        }
    }
}

#[test]
fn from_rest_one_central_frame_is_the_two_stage_vehicle_from_rest() {
    // The limit of the first test, now from rest over four units: unit by unit, the train's
    // peaks match the two-stage vehicle's run from rest (its own exponential crossing) within
    // 1e-3, coupled at 400 km/h.
    let t = TwoStage::from_frequencies(32000.0, 29200.0, 7.0, 0.4, 0.8, 0.3).unwrap();
    let train = central_point_frame(&t);
    let two = from_rest_peaks(concrete(5, 0.02), Vehicle::TwoStage(t), 400.0, 4, &fine());
    let mt = from_rest_peaks(
        concrete(5, 0.02),
        Vehicle::MaglevTrain(train),
        400.0,
        4,
        &fine(),
    );
    for (j, (m, w)) in mt.iter().zip(&two).enumerate() {
        for (what, a, b) in vehicle_pairs(m, w) {
            assert!(rel(a, b) < 1e-3, "unit {j}, {what}: {a} against {b}");
        }
    }
}

#[test]
fn from_rest_the_shipped_train_settles_to_its_steady_state() {
    // The report's own route to the steady state (§3.1), independent of the fixed point: the
    // run from rest, unit after unit, approaches what the unit map's fixed point gives. The
    // entry state contracts by about ρ = 0.73 a unit (the cabin's 0.8 Hz bounce at ζ 0.3), so
    // 30 units leave 0.73^30 ≈ 8e-5 of the start's disturbance: the last unit's peaks within
    // 1e-3 of the steady ones, the first unit's not (the approach is felt).
    let train = Vehicle::MaglevTrain(tr06_train(2, 7.0));
    let a = Analysis::default();
    let st = steady(concrete(4, 0.02), train.clone(), 400.0, &a).peaks;
    let fr = from_rest_peaks(concrete(4, 0.02), train, 400.0, 30, &a);
    let pick = |p: &Peaks| {
        [
            p.midspan_deflection_max_m,
            p.contact_force_max_n,
            p.contact_force_min_n,
            p.secondary_acc_max_m_s2.unwrap(),
            p.primary_acc_max_m_s2.unwrap(),
            p.primary_stroke_max_m.unwrap(),
            p.secondary_stroke_max_m.unwrap(),
        ]
    };
    let worst = |p: &Peaks| {
        pick(p)
            .iter()
            .zip(pick(&st))
            .map(|(a, b)| rel(*a, b))
            .fold(0.0, f64::max)
    };
    let (first, last) = (worst(&fr[0]), worst(&fr[29]));
    assert!(last < 1e-3, "last unit: {last}");
    assert!(first > 1e-2, "first unit: {first}");
}

/// The default step's peaks `a` against a four times finer step's `b`: every peak within
/// 1e-4, the gap (the difference of the frame's motion and the guideway's, ten times smaller
/// than either) on the deflection's scale.
fn within_1e4_of_the_finer_step(a: &Peaks, b: &Peaks, case: &str) {
    for (what, x, y) in [
        ("deflection", a.deflection_max_m, b.deflection_max_m),
        ("force max", a.contact_force_max_n, b.contact_force_max_n),
        ("force min", a.contact_force_min_n, b.contact_force_min_n),
        (
            "cabin",
            a.secondary_acc_max_m_s2.unwrap(),
            b.secondary_acc_max_m_s2.unwrap(),
        ),
        (
            "frame",
            a.primary_acc_max_m_s2.unwrap(),
            b.primary_acc_max_m_s2.unwrap(),
        ),
    ] {
        assert!(rel(x, y) < 1e-4, "{what}, {case}: {x} against {y}");
    }
    let gap = (a.primary_stroke_max_m.unwrap() - b.primary_stroke_max_m.unwrap()).abs();
    assert!(gap < 1e-4 * b.deflection_max_m, "gap, {case}: {gap} m");
}

#[test]
fn the_default_time_step_carries_the_peaks_of_one_four_times_finer() {
    // Convergence in the time step: Lawson's RK4 at the default ρΔt = 0.45 (and the highest
    // mode sampled at ω_NΔt = 0.8) against a step four times finer, for the shipped train on
    // the concrete span and on the 3-span chain, coupled at 400 and 475 km/h. RK4's error
    // falls as Δt⁴, so the finer run is 256 times closer to the limit: every peak within 1e-4.
    // The gap y_f + ū_f is the difference of the frame's motion and the guideway's, ten times
    // smaller than either, so its error is measured on the deflection's scale. At 475 km/h on
    // the chain the frames' largest acceleration and smallest force fall where a magnet's
    // tail crosses a joint, a corner of both signals: read from the samples alone they were
    // 2.5e-3 apart (docs/performance.md §10).
    // (That chain is problems/tr06_train_continuous.toml's.)
    let train = Vehicle::MaglevTrain(tr06_train(2, 7.0));
    let coarse = Analysis::default();
    // Four times the default's steps, whether its rates or the floor of 200 set them.
    let fine = |steps: usize| {
        Analysis::default().with_resolution(Resolution {
            steps_per_unit: Some(4 * steps),
            ..Resolution::default()
        })
    };
    for (g, kmh) in [
        (Guideway::from(concrete(4, 0.02)), 400.0),
        (Guideway::from(three_spans()), 400.0),
        (Guideway::from(concrete(4, 0.02)), 475.0),
        (shipped_chain(), 475.0),
    ] {
        let a = steady(g.clone(), train.clone(), kmh, &coarse);
        let b = steady(g, train.clone(), kmh, &fine(a.steps_per_unit));
        assert_eq!(b.steps_per_unit, 4 * a.steps_per_unit);
        within_1e4_of_the_finer_step(&a.peaks, &b.peaks, &format!("{kmh} km/h"));
    }
}

#[test]
fn at_the_slow_end_the_default_steps_error_is_rk4s_falling_as_the_fourth_power() {
    // At 50 km/h on problems/tr06_train_continuous.toml's chain the default step is 1.8e-4 off
    // a step four times finer on the frames' peak acceleration (0.030 m/s², small because the
    // passage is slow: docs/performance.md §10), above the 1e-4 of 400 and 475 km/h. That it is
    // RK4's truncation error, and nothing that does not shrink with the step (a joint limit,
    // a corner, a peak read from the samples), shows in the order: with the steps doubled and
    // doubled again, successive differences fall 16-fold. Observed order 4 ± 0.4: the ratio
    // within 12 to 20. (The cabins' peak is 7e-6 off at the default, near where its samples'
    // refinement contributes, and its differences do not fall by a steady ratio.)
    let train = Vehicle::MaglevTrain(tr06_train(2, 7.0));
    let at = |steps: Option<usize>| {
        let a = Analysis::default().with_resolution(Resolution {
            steps_per_unit: steps,
            ..Resolution::default()
        });
        steady(shipped_chain(), train.clone(), 50.0, &a)
    };
    let s0 = at(None);
    let runs = [
        s0.clone(),
        at(Some(2 * s0.steps_per_unit)),
        at(Some(4 * s0.steps_per_unit)),
    ];
    let pick = |p: &Peaks| {
        [
            ("frame", p.primary_acc_max_m_s2.unwrap()),
            ("force min", p.contact_force_min_n),
            ("gap", p.primary_stroke_max_m.unwrap()),
        ]
    };
    let [a, b, c] = runs.map(|r| pick(&r.peaks));
    for ((what, x), ((_, y), (_, z))) in a.iter().zip(b.iter().zip(&c)) {
        let ratio = (x - y).abs() / (y - z).abs();
        assert!(
            (12.0..20.0).contains(&ratio),
            "{what}: {x}, {y}, {z}: differences fall {ratio}-fold"
        );
    }
}

#[test]
fn from_rest_refuses_a_line_whose_record_would_not_fit_and_says_how_many_units_would() {
    // The run from rest keeps every unit's modes at every sample: (u·s + a)·u·n numbers for u
    // units of s steps, a steps after the last and n modes, at most 4e7 (docs/model.md §12).
    // The refusal must name `units`, and the count it offers must be the largest whose record
    // fits, computed here from the time grid alone.
    let train = tr06_train(2, 7.0);
    let loaded_m = train.loaded_length_m();
    let beam = concrete(4, 0.02);
    let s = System::new(Guideway::from(beam), Vehicle::MaglevTrain(train));
    let (v, a) = (kmh_to_m_s(400.0), Analysis::default());
    let steps = maglev_design::time_steps(&s, v, &a).unwrap();
    let unit_m = 24.858;
    let dt = unit_m / v / steps as f64;
    let after = ((loaded_m + unit_m) / (v * dt)).ceil() as usize;
    let record = |u: usize| (u * steps + after) * u * 4;
    for units in [0, 10_000] {
        let e = from_rest(&s, v, units, &a).expect_err("refused");
        let text = e.to_string();
        assert!(text.contains("`units`"), "{text}");
        let most: usize = text
            .split("from 1 to ")
            .nth(1)
            .and_then(|t| t.split_whitespace().next())
            .and_then(|t| t.parse().ok())
            .unwrap_or_else(|| panic!("no count in: {text}"));
        assert!(record(most) <= 40_000_000, "{most} units: {}", record(most));
        assert!(record(most + 1) > 40_000_000, "{} units fit too", most + 1);
    }
}

#[test]
fn from_rest_steps_as_the_steady_state_does() {
    // The step rule's coupling bound must see the whole train on the units. A line's first
    // unit carries only the train's front, so a bound taken there was smaller: at 150 km/h on
    // the 24.858 m span, 488 steps a unit from rest against the steady state's 532. Both now
    // take the steady state's, so the two regimes' peaks differ only by what the approach
    // does, not by their grids.
    let train = Vehicle::MaglevTrain(tr06_train(2, 7.0));
    let s = System::new(Guideway::from(concrete(4, 0.02)), train);
    let (v, a) = (kmh_to_m_s(150.0), Analysis::default());
    let steady = steady_state(&s, v, &a).unwrap();
    let rest = from_rest(&s, v, 2, &a).unwrap();
    assert_eq!(rest.steps_per_unit, steady.steps_per_unit);
    assert_eq!(rest.time_step_s, steady.time_step_s);
}

#[test]
fn a_trains_contraction_factor_and_settling_are_what_its_run_from_rest_shows() {
    // The point vehicle's check (tests/vehicle.rs) for the train, on the report's route from
    // rest rather than the unit map: the cars' entry state approaches the fixed point's by ρ a
    // unit, and reaches it (1e-4 of y_m, velocities of y_m ω_1) when `units_to_settle` says.
    // The run keeps the cars' entry states only, so those are compared.
    let s = System::new(concrete(4, 0.02), Vehicle::MaglevTrain(tr06_train(2, 7.0)));
    let v = kmh_to_m_s(400.0);
    let a = Analysis::default();
    let st = steady_state(&s, v, &a).unwrap();
    assert!(!st.contraction_factor_is_upper_bound);
    let fr = from_rest(&s, v, 40, &a).unwrap();
    let (ym, w1) = (
        s.reference_deflection_m().unwrap(),
        s.guideway.first_omega_rad_s().unwrap(),
    );
    let nv = fr.entry_states[0].len();
    let e = |k: usize| {
        fr.entry_states[k]
            .iter()
            .zip(&st.entry_state[..nv])
            .enumerate()
            .map(|(i, (x, z))| (x - z).abs() / if i < nv / 2 { ym } else { ym * w1 })
            .fold(0.0, f64::max)
    };
    // The error turns about once every three units and beats with the map's next eigenvalues;
    // from unit 20 on the leading pair dominates, and the geometric mean over 20 units stands
    // for its rate. (Over units 10 to 30 the next ones still show: 3 % low.)
    let observed = (e(40) / e(20)).powf(1.0 / 20.0);
    let reached = (0..=40).position(|k| e(k) < 1e-4).expect("never reached");
    assert!(
        rel(observed, st.contraction_factor) < 0.03,
        "observed {observed} vs ρ {}",
        st.contraction_factor
    );
    // The count watches the units' modes too, so it may be later than the cars' alone, but
    // not by more than a unit. (Iterated from flexible units at rest under the train's rear,
    // as it once was, it said 19 units here against the 23 the run from rest takes.)
    assert!(
        reached <= st.units_to_settle && st.units_to_settle <= reached + 1,
        "predicted {} vs {reached}",
        st.units_to_settle
    );
}

#[test]
fn uncoupled_a_long_trains_contraction_factor_is_its_cars_slowest_decay_over_a_unit() {
    // Uncoupled, the units under the train feel its static loads alone, so the unit map is
    // block-triangular: the cars' own motion over a unit, e^{A_car T}, beside the units'
    // shift, which is nilpotent. ρ is then e^{max Re λ(A_car) T}, the first-order car matrix
    // A_car = [0 I; −M⁻¹K −M⁻¹C]. Ten cars on 50 frames with ten units under them: a
    // 160-state map, on which nalgebra's QR stalls and faer's eigenvalues are taken. The map
    // whose ρ is reported is RK4's on the coarse grid (50 steps a unit here, a quarter of the
    // recorded period's 200): its slowest pair (the cabins', |λ| ≈ 5 /s) sees |λ|Δt ≤ 0.024
    // there, so RK4's stability function is e^{λΔt} to (|λ|Δt)⁵/5! ≤ 7e-11 a step, about
    // 3e-9 over a unit: hence 1e-8.
    let (l, g, train) = long_uniform_train();
    let car = train.car_dynamics();
    let d = car.dofs;
    let mut a_car = nalgebra::DMatrix::zeros(2 * d, 2 * d);
    for i in 0..d {
        a_car[(i, d + i)] = 1.0;
        for j in 0..d {
            a_car[(d + i, j)] = -car.minv_k[i * d + j];
            a_car[(d + i, d + j)] = -car.minv_c[i * d + j];
        }
    }
    let slowest = a_car
        .complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let sys = System::new(Guideway::Beam(g), Vehicle::MaglevTrain(train));
    let a = Analysis::default().with_coupling(Coupling::Uncoupled);
    for r in [0.7, 1.2] {
        let v = 5.0 * l / r;
        let st = steady_state(&sys, v, &a).unwrap();
        let expect = (slowest * l / v).exp();
        assert!(!st.contraction_factor_is_upper_bound, "r {r}");
        assert!(
            rel(st.contraction_factor, expect) < 1e-8,
            "r {r}: ρ {} against {expect}",
            st.contraction_factor
        );
    }
}

/// The system with the report's sine irregularity (§3.4, Eq. 42): depth d, r_l half-waves a
/// span, restarting at every span's start.
fn with_sine(g: impl Into<Guideway>, v: Vehicle, depth_m: f64, length_ratio: f64) -> System {
    System::new(g.into(), v).with_irregularity(Arc::new(SineIrregularity {
        depth_m,
        length_ratio,
    }))
}

#[test]
fn over_a_sine_one_central_point_frame_is_the_two_stage_vehicle() {
    // The first limit again, now over a sine irregularity of 2 mm (Eq. 17: the frame meets
    // the deflection plus y0 at its point, as the two-stage vehicle's contact does), with
    // r_l = 3, whose slope jumps at every support. Peaks within 1e-3; and the sine is felt:
    // the frame's peak acceleration differs from the level guideway's by more than 10 %, a
    // hundred times that tolerance, so the agreement is on the sine's effect (a sine ignored
    // by both would pass the comparison alone).
    let t = TwoStage::from_frequencies(32000.0, 29200.0, 7.0, 0.4, 0.8, 0.3).unwrap();
    let train = Vehicle::MaglevTrain(central_point_frame(&t));
    for kmh in [200.0, 400.0] {
        let v = kmh_to_m_s(kmh);
        let run = |veh: &Vehicle| {
            steady_state(
                &with_sine(concrete(5, 0.02), veh.clone(), 0.002, 3.0),
                v,
                &fine(),
            )
            .unwrap()
            .peaks
        };
        let (mt, two) = (run(&train), run(&Vehicle::TwoStage(t.clone())));
        for (what, a, b) in vehicle_pairs(&mt, &two) {
            assert!(rel(a, b) < 1e-3, "{kmh} km/h, {what}: {a} against {b}");
        }
        let level = steady(concrete(5, 0.02), train.clone(), kmh, &fine()).peaks;
        let (felt, flat) = (
            mt.primary_acc_max_m_s2.unwrap(),
            level.primary_acc_max_m_s2.unwrap(),
        );
        assert!(
            (felt - flat).abs() > 0.1 * flat,
            "{kmh} km/h: {felt} against {flat} level"
        );
    }
}

#[test]
fn a_short_magnet_meets_a_sines_step_as_the_two_stage_vehicles_impulse() {
    // With r_l = 2.5 the profile restarts at 0 from d sin 2.5π = d at every support: a step
    // of d. The two-stage vehicle takes it as an impulse c_p d through its primary damper
    // (docs/model.md §4, a limit its own steep ramps converge to). A magnet of length a meets
    // the step as a ramp of length a in its mean, so as a → 0 the train approaches that
    // impulse, its error first order in a: at a = L/300 and L/1000 (the step 16 times finer
    // than the default, so the ramp's error, not the step's, is measured), the error of the
    // cabin's peak and of the gap's shrinks 2.5 to 4.5 times (10/3 for first order), and the
    // limit extrapolated from the two is the two-stage vehicle's within 2e-3, as are the
    // deflection and the support's stroke at L/1000. The frame's force and acceleration have
    // no such limit: the impulse is a delta, which the two-stage vehicle's peaks do not hold,
    // and the ramp a spike of c_p d v/a over a/v, which the train's do: its force's largest
    // excursion from the weight is that within 5 % (the frame's own velocity, 0.13 m/s after
    // the impulse c_p d/m_f against the ramp's d v/a of 4.5 m/s at 200 km/h, and the
    // spring's share). A point magnet on that step is refused (the train's step applies no
    // impulse), by the reader and by `System::validate` alike.
    let t = TwoStage::from_frequencies(32000.0, 29200.0, 7.0, 0.4, 0.8, 0.3).unwrap();
    let span = 24.858;
    let v = kmh_to_m_s(200.0);
    let finest = Analysis::default().with_resolution(Resolution {
        max_omega_dt: 0.1 / 16.0,
        ..Resolution::default()
    });
    let run = |veh: Vehicle, a: &Analysis| {
        steady_state(&with_sine(concrete(5, 0.02), veh, 0.002, 2.5), v, a)
            .unwrap()
            .peaks
    };
    let short = |a_m: f64| MaglevTrain {
        magnet_length_m: a_m,
        ..central_point_frame(&t)
    };
    let two = run(Vehicle::TwoStage(t.clone()), &fine());
    let (p300, p1000) = (
        run(Vehicle::MaglevTrain(short(span / 300.0)), &finest),
        run(Vehicle::MaglevTrain(short(span / 1000.0)), &finest),
    );
    let cabin = |p: &Peaks| p.secondary_acc_max_m_s2.unwrap();
    let gap = |p: &Peaks| p.primary_stroke_max_m.unwrap();
    for (what, get) in [("cabin", &cabin as &dyn Fn(&Peaks) -> f64), ("gap", &gap)] {
        let (limit, e300, e1000) = (get(&two), get(&p300), get(&p1000));
        let order = (limit - e300) / (limit - e1000);
        assert!(
            (2.5..=4.5).contains(&order),
            "{what}: errors fall {order}-fold"
        );
        // Linear in a: the limit is a(1000) + (a(1000) − a(300)) (1/1000)/(1/300 − 1/1000).
        let extrapolated = e1000 + (e1000 - e300) * 3.0 / 7.0;
        assert!(
            rel(extrapolated, limit) < 2e-3,
            "{what}: {extrapolated} against {limit}"
        );
    }
    for (what, a, b) in [
        (
            "midspan",
            p1000.midspan_deflection_max_m,
            two.midspan_deflection_max_m,
        ),
        (
            "support",
            p1000.secondary_stroke_max_m.unwrap(),
            two.secondary_stroke_max_m.unwrap(),
        ),
    ] {
        assert!(rel(a, b) < 2e-3, "{what}: {a} against {b}");
    }
    let tr = short(span / 1000.0);
    let weight = tr.weight_n();
    let spike = (p1000.contact_force_max_n - weight).max(weight - p1000.contact_force_min_n);
    let ramp = passive(&tr).damping_ns_per_m * 0.002 * v / tr.magnet_length_m;
    assert!(rel(spike, ramp) < 0.05, "spike {spike} N against {ramp} N");
    let point = with_sine(
        concrete(5, 0.02),
        Vehicle::MaglevTrain(central_point_frame(&t)),
        0.002,
        2.5,
    );
    let e = steady_state(&point, v, &fine()).unwrap_err();
    assert!(e.to_string().contains("impulse"), "{e}");
}

#[test]
fn from_rest_over_a_sine_one_central_frame_is_the_two_stage_vehicle_from_rest() {
    // The same limit from rest over four units at 400 km/h (r_l = 3, 2 mm): the train's
    // approach is level rigid ground, as the two-stage vehicle's is; unit by unit within 1e-3.
    let t = TwoStage::from_frequencies(32000.0, 29200.0, 7.0, 0.4, 0.8, 0.3).unwrap();
    let run = |veh: Vehicle| {
        let s = with_sine(concrete(5, 0.02), veh, 0.002, 3.0);
        from_rest(&s, kmh_to_m_s(400.0), 4, &fine())
            .unwrap()
            .per_unit
    };
    let mt = run(Vehicle::MaglevTrain(central_point_frame(&t)));
    let two = run(Vehicle::TwoStage(t));
    for (j, (m, w)) in mt.iter().zip(&two).enumerate() {
        for (what, a, b) in vehicle_pairs(m, w) {
            assert!(rel(a, b) < 1e-3, "unit {j}, {what}: {a} against {b}");
        }
    }
}

#[test]
fn a_spread_magnet_feels_the_sines_mean_over_its_length() {
    // A whole wave a span (r_l = 2) is one harmonic of wavenumber k = 2π/L along the whole
    // line, and its mean over a magnet of length a is sin(ka/2)/(ka/2) of it, delayed by a/2.
    // On a guideway so stiff and heavy that it barely deflects (100 Hz, a hundred times the
    // concrete beam's mass a metre: its static deflection some 2e4 times smaller), the car
    // rides the profile alone, and in the steady state each of its dynamic peaks under a
    // magnet of length a is that factor times the point magnet's (its response is linear and
    // harmonic). A quarter and a half wavelength give 0.9003 and 2/π; a magnet a whole
    // wavelength long feels nothing. Within 1e-3 of the point magnet's peak (the finer step's
    // RK4 and the guideway's own residual deflection).
    let t = TwoStage::from_frequencies(32000.0, 29200.0, 7.0, 0.4, 0.8, 0.3).unwrap();
    let span = 24.858;
    let stiff = Beam::from_first_frequency(
        Layout::SingleSpan,
        span,
        100.0 * 36.8e3 / 9.80665,
        100.0,
        0.02,
        1,
    )
    .unwrap();
    let run = |a: f64| {
        let train = MaglevTrain {
            magnet_length_m: a,
            ..central_point_frame(&t)
        };
        let s = with_sine(stiff.clone(), Vehicle::MaglevTrain(train), 0.002, 2.0);
        steady_state(&s, kmh_to_m_s(400.0), &fine()).unwrap().peaks
    };
    let dynamic = |p: &Peaks| {
        [
            ("frame", p.primary_acc_max_m_s2.unwrap()),
            ("cabin", p.secondary_acc_max_m_s2.unwrap()),
            ("gap", p.primary_stroke_max_m.unwrap()),
            ("support", p.secondary_stroke_max_m.unwrap()),
        ]
    };
    let point = dynamic(&run(0.0));
    let k = 2.0 * PI / span;
    for a in [span / 4.0, span / 2.0, span] {
        let x = 0.5 * k * a;
        let sinc = x.sin() / x;
        for ((what, got), (_, at_point)) in dynamic(&run(a)).into_iter().zip(point) {
            assert!(
                (got - sinc * at_point).abs() <= 1e-3 * at_point,
                "a = {a} m, {what}: {got} against {sinc} × {at_point}"
            );
        }
    }
}

#[test]
fn over_a_sine_the_default_time_step_carries_the_peaks_of_one_four_times_finer() {
    // Convergence in the time step as above, for the shipped two-car train on the concrete
    // span over a sine of 2 mm and three half-waves a span (λ = 16.6 m, met at 6.7 Hz at 400
    // km/h, near the 7 Hz primary; its slope jumps at every support, a corner of every
    // frame's signals): every peak within 1e-4, the gap on the deflection's scale.
    let train = Vehicle::MaglevTrain(tr06_train(2, 7.0));
    let s = with_sine(concrete(4, 0.02), train, 0.002, 3.0);
    let v = kmh_to_m_s(400.0);
    let a = steady_state(&s, v, &Analysis::default()).unwrap();
    let finer = Analysis::default().with_resolution(Resolution {
        steps_per_unit: Some(4 * a.steps_per_unit),
        ..Resolution::default()
    });
    let b = steady_state(&s, v, &finer).unwrap();
    within_1e4_of_the_finer_step(&a.peaks, &b.peaks, "over the sine");
}

/// The German low-disturbance spectrum over 1-150 m, as the shipped ride problems use it.
fn german_low() -> Roughness {
    Roughness {
        spectrum: Spectrum::German { a: GERMAN_LOW_A },
        wavelength_min_m: 1.0,
        wavelength_max_m: 150.0,
        seed: 0,
        realisations: 8,
    }
}

/// The r.m.s. values of a spectral result's four channels.
fn spectral_rms(s: &maglev_design::physics::regime::Spectral) -> [(&'static str, f64); 4] {
    [
        ("cabin acceleration", s.spectra.secondary_acc.rms()),
        ("frame acceleration", s.spectra.primary_acc.rms()),
        ("support stroke", s.spectra.secondary_stroke.rms()),
        ("gap", s.spectra.primary_stroke.rms()),
    ]
}

#[test]
fn over_roughness_one_central_point_frame_rides_as_the_two_stage_vehicle() {
    // The first limit once more, now in the spectral regime over random roughness on the
    // flexible concrete span: the train's Floquet lines (its own unit map, Lawson's RK4)
    // against the two-stage vehicle's (its crossing, the exponential integrator), on the same
    // Ω quadrature. Every r.m.s. value, the span-passing part and the random one together,
    // within 1e-3 at 200 and 400 km/h.
    let t = TwoStage::from_frequencies(32000.0, 29200.0, 7.0, 0.4, 0.8, 0.3).unwrap();
    let train = Vehicle::MaglevTrain(central_point_frame(&t));
    for kmh in [200.0, 400.0] {
        let run = |veh: Vehicle| {
            let s =
                System::new(Guideway::from(concrete(5, 0.02)), veh).with_roughness(german_low());
            spectral(&s, &german_low(), kmh_to_m_s(kmh), &Analysis::default()).unwrap()
        };
        let (mt, two) = (run(train.clone()), run(Vehicle::TwoStage(t.clone())));
        assert_eq!(mt.route, SpectralRoute::FloquetLines);
        for ((what, a), (_, b)) in spectral_rms(&mt).into_iter().zip(spectral_rms(&two)) {
            assert!(rel(a, b) < 1e-3, "{kmh} km/h, {what}: {a} against {b}");
        }
    }
}

/// The cabin floor's and the nearest frame's acceleration mean squares of one car of `t` on
/// rigid ground over `roughness` at `v`, in closed form, at the car's nose, centre and tail:
/// each frame meets the line's mean over its magnet, e^{iΩ(vt − o_f − a/2)} sin(Ωa/2)/(Ωa/2)
/// (o_f its front's offset), and the car's (K − ω²M + iωC) Y = −(k_p + iωc_p) r on the
/// frames' rows is solved at ω = Ωv for every node of the Ω quadrature.
fn rigid_ground_mean_squares(
    t: &MaglevTrain,
    roughness: &Roughness,
    v: f64,
    nodes: &[(f64, f64)],
) -> Vec<(f64, f64)> {
    use nalgebra::{Complex, DMatrix, DVector};
    let d = t.car_dynamics();
    let f = t.frames_per_car();
    let offsets = t.magnet_offsets_m();
    let a = t.magnet_length_m;
    let half = 0.5 * t.car_length_m;
    let points = [half, 0.0, -half];
    let nearest = |e: f64| {
        (0..f)
            .min_by(|&i, &j| {
                (d.lever_m[i] - e)
                    .abs()
                    .total_cmp(&(d.lever_m[j] - e).abs())
            })
            .unwrap()
    };
    let mut ms = vec![(0.0, 0.0); points.len()];
    for &(omega, weight) in nodes {
        let w = omega * v;
        let m = DMatrix::from_fn(d.dofs, d.dofs, |i, j| {
            let diag = if i == j { -w * w } else { 0.0 };
            Complex::new(
                diag + d.minv_k[i * d.dofs + j],
                w * d.minv_c[i * d.dofs + j],
            )
        });
        let x = 0.5 * omega * a;
        let sinc = if x == 0.0 { 1.0 } else { x.sin() / x };
        let rhs = DVector::from_fn(d.dofs, |i, _| {
            if i >= f {
                return Complex::new(0.0, 0.0);
            }
            let r = Complex::from_polar(sinc, -omega * (offsets[i] + 0.5 * a));
            -Complex::new(
                passive(t).stiffness_n_per_m,
                w * passive(t).damping_ns_per_m,
            ) * r
                / t.frame_mass_kg
        });
        let y = m.lu().solve(&rhs).unwrap();
        let s = roughness.spectrum.density(omega) * weight;
        for (p, &e) in ms.iter_mut().zip(&points) {
            let pitch = if d.pitch {
                y[f + 1] * e
            } else {
                Complex::new(0.0, 0.0)
            };
            let cabin = (y[f] + pitch) * (-w * w);
            let frame = y[nearest(e)] * (-w * w);
            p.0 += s * cabin.norm_sqr();
            p.1 += s * frame.norm_sqr();
        }
    }
    ms
}

#[test]
fn over_roughness_on_a_stiff_girder_the_train_rides_as_on_rigid_ground_in_closed_form() {
    // The shipped two-car train on the concrete span made 10⁴ times stiffer (one mode, 650
    // Hz): the Floquet lines must give the rigid-ground closed form of the train itself
    // (rigid_ground_mean_squares: each frame's magnet a sin(Ωa/2)/(Ωa/2) filter, its phase its
    // offset, the car's pitch fed by the frames' differences), at the cabin point of the
    // largest r.m.s. acceleration and its nearest frame, within the girder's remaining
    // compliance (1e-3), on the same Ω quadrature. The magnets matter: with point magnets the
    // closed form's cabin r.m.s. is more than 10 % higher, a hundred times that tolerance. And
    // on a rigid guideway the spectral regime's own closed-form route is that closed form, on
    // its finer quadrature, to rounding (1e-12).
    let mut beam = concrete(1, 0.02);
    beam.bending_stiffness_n_m2 *= 1e4;
    let train = tr06_train(2, 7.0);
    let roughness = german_low();
    let (lo, hi) = roughness.band_rad_m();
    let nodes = log_quadrature(lo, hi, FLOQUET_PANELS);
    for kmh in [200.0, 400.0] {
        let v = kmh_to_m_s(kmh);
        let s = System::new(
            Guideway::from(beam.clone()),
            Vehicle::MaglevTrain(train.clone()),
        )
        .with_roughness(roughness);
        let got = spectral(&s, &roughness, v, &Analysis::default()).unwrap();
        let closed = rigid_ground_mean_squares(&train, &roughness, v, &nodes);
        let worst = closed
            .iter()
            .copied()
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap();
        for (what, a, b) in [
            ("cabin", got.spectra.secondary_acc.rms(), worst.0.sqrt()),
            ("frame", got.spectra.primary_acc.rms(), worst.1.sqrt()),
        ] {
            assert!(rel(a, b) < 1e-3, "{kmh} km/h, {what}: {a} against {b}");
        }
        // The rigid guideway's own route is that closed form, on its finer quadrature.
        let on_rigid = System::new(
            Guideway::from(Rigid { span_m: 24.858 }),
            Vehicle::MaglevTrain(train.clone()),
        )
        .with_roughness(roughness);
        let rigid = spectral(&on_rigid, &roughness, v, &Analysis::default()).unwrap();
        assert_eq!(rigid.route, SpectralRoute::RigidClosedForm);
        let fine = log_quadrature(lo, hi, RIGID_PANELS);
        let exact = rigid_ground_mean_squares(&train, &roughness, v, &fine)
            .into_iter()
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap();
        for (what, a, b) in [
            (
                "rigid cabin",
                rigid.spectra.secondary_acc.rms(),
                exact.0.sqrt(),
            ),
            (
                "rigid frame",
                rigid.spectra.primary_acc.rms(),
                exact.1.sqrt(),
            ),
        ] {
            assert!(rel(a, b) < 1e-12, "{kmh} km/h, {what}: {a} against {b}");
        }
        let point = MaglevTrain {
            magnet_length_m: 0.0,
            ..train.clone()
        };
        let unfiltered = rigid_ground_mean_squares(&point, &roughness, v, &nodes);
        let peak = unfiltered.iter().map(|p| p.0).fold(0.0, f64::max).sqrt();
        assert!(
            peak > 1.1 * worst.0.sqrt(),
            "{kmh} km/h: point magnets {peak}"
        );
    }
}

#[test]
fn on_a_rough_line_one_central_point_frame_rides_as_the_two_stage_vehicle() {
    // The first limit in the line regime: realisation 0 of the German low-disturbance
    // roughness over six concrete spans at 300 km/h, the train from rest on a level approach
    // (its own run, every unit of the line in its state, the profile's running integral)
    // against the two-stage vehicle's line run (its unit-by-unit crossing over the same
    // realisation). Every unit's vehicle peaks and the whole run's cabin r.m.s. within 1e-3.
    let t = TwoStage::from_frequencies(32000.0, 29200.0, 7.0, 0.4, 0.8, 0.3).unwrap();
    let train = Vehicle::MaglevTrain(central_point_frame(&t));
    let v = kmh_to_m_s(300.0);
    let run = |veh: Vehicle| {
        let s = System::new(Guideway::from(concrete(5, 0.02)), veh).with_roughness(german_low());
        line(&s, v, 6, 0, &fine()).unwrap()
    };
    let (mt, two) = (run(train), run(Vehicle::TwoStage(t.clone())));
    for (u, (a, b)) in mt.per_unit.iter().zip(&two.per_unit).enumerate() {
        for (what, x, y) in vehicle_pairs(a, b) {
            assert!(rel(x, y) < 1e-3, "unit {u}, {what}: {x} against {y}");
        }
    }
    let rms = |r: &[f64]| (r.iter().map(|x| x * x).sum::<f64>() / r.len() as f64).sqrt();
    let (a, b) = (
        rms(&mt.record.secondary_acc_m_s2),
        rms(&two.record.secondary_acc_m_s2),
    );
    assert!(rel(a, b) < 1e-3, "cabin r.m.s.: {a} against {b}");
}

#[test]
fn in_a_long_sag_the_trains_strokes_settle_to_their_quasi_static_values() {
    // A sag of R = 10 288 m (the steepest the German maglev rules allow at 400 km/h, a =
    // v²/R = 1.2 m/s²) from 50 m on, over 40 units of the concrete span made 10⁴ times
    // stiffer. The last unit's peaks, some 900 m into the curve (the slowest cabin mode has
    // decayed by e^{-10}), must be the car's quasi-static solution in the curve
    // (`MaglevTrain::curve_quasi_static_m`) within 1e-3. That solution, from first principles:
    // each support carries m_c/F of the load v²/R, and the rigid cabin, a straight line fitted
    // to four frames on equal springs, leaves the outer ones the curve's sagitta
    // (max e² − mean e²)/2R from it (1.98 mm on 47.5 mm; the primaries give way by 1e-5 m of
    // it): the stroke within 1e-3 of that sum. The gap is (m_f + m_c/F) a/k_p within the
    // support forces' sagitta share (2 %): within 3 %.
    let mut beam = concrete(1, 0.02);
    beam.bending_stiffness_n_m2 *= 1e4;
    let train = tr06_train(2, 7.0);
    let v = kmh_to_m_s(400.0);
    let (units, radius) = (40, 10_288.0);
    let sag = Alignment {
        curves: vec![VerticalCurve {
            start_m: 50.0,
            length_m: units as f64 * 24.858,
            radius_m: radius,
            kind: CurveKind::Sag,
        }],
    };
    let s =
        System::new(Guideway::from(beam), Vehicle::MaglevTrain(train.clone())).with_alignment(sag);
    let r = line(&s, v, units, 0, &Analysis::default()).unwrap();
    let last = r.per_unit.last().unwrap();
    let (stroke, gap) = (
        last.secondary_stroke_max_m.unwrap(),
        last.primary_stroke_max_m.unwrap(),
    );
    let [qs_stroke, qs_gap] = train.curve_quasi_static_m(-1.0 / radius, v).unwrap();
    assert!(
        rel(stroke, qs_stroke) < 1e-3,
        "stroke {stroke} against {qs_stroke}"
    );
    assert!(rel(gap, qs_gap) < 1e-3, "gap {gap} against {qs_gap}");
    let a = v * v / radius;
    let share = train.cabin_mass_kg / train.frames_per_car() as f64;
    let e2: Vec<f64> = train
        .frame_positions_m
        .iter()
        .map(|x| (0.5 * train.car_length_m - x).powi(2))
        .collect();
    let sagitta =
        (e2.iter().copied().fold(0.0, f64::max) - e2.iter().sum::<f64>() / 4.0) / (2.0 * radius);
    let by_hand = share * a / train.secondary_stiffness_n_per_m + sagitta;
    assert!(
        rel(qs_stroke, by_hand) < 1e-3,
        "{qs_stroke} against {by_hand}"
    );
    let load =
        (train.frame_mass_kg + share) * a / train.levitation.passive().unwrap().stiffness_n_per_m;
    assert!(rel(qs_gap, load) < 3e-2, "{qs_gap} against {load}");
    // Settled in the curve, every unit's passage is the one before's: the last unit too,
    // whose train runs on beyond the line over rigid ground carrying the curve on (on ground
    // left level there, each magnet leaving the last unit met a step of the curve's 5.8 m
    // and its force deflected the unit by metres).
    let before = &r.per_unit[units - 2];
    for (what, x, y) in [
        (
            "midspan",
            last.midspan_deflection_max_m,
            before.midspan_deflection_max_m,
        ),
        ("deflection", last.deflection_max_m, before.deflection_max_m),
    ] {
        assert!(rel(x, y) < 1e-3, "last unit's {what}: {x} against {y}");
    }
}
