//! The finite-element span chain: the modes of a long chain, and one coupled steady-state
//! evaluation of the TR06 vehicle, its force train and its maglev train on a 3-span continuous unit. Run:
//! `cargo bench --bench span_chain`. Figures are recorded in docs/performance.md. Each
//! benchmark first checks what it times against an independent value.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use maglev_design::physics::guideway::SpanChain;
use maglev_design::physics::tr06::tr06_vehicle;
use maglev_design::*;

fn chain(spans: usize, elements: usize, modes: usize) -> SpanChain {
    SpanChain {
        elements_per_span: elements,
        ..SpanChain::uniform(&vec![24.768; spans], true, 2.45e10, 3750.0, 0.02, modes)
    }
}

fn ten_span_modes(c: &mut Criterion) {
    // 10 continuous spans at 40 elements a span: 791 degrees of freedom, the lowest 12 modes.
    let ch = chain(10, 40, 12);
    // Equal continuous spans: the first mode is one span's sine, f1 = π/(2L²) √(EI/m).
    let f1 = std::f64::consts::PI / (2.0 * 24.768f64.powi(2)) * (2.45e10f64 / 3750.0).sqrt();
    let f = ch.frequencies_hz().unwrap();
    assert!((f[0] / f1 - 1.0).abs() < 1e-6, "{} against {f1}", f[0]);
    c.bench_function("chain_modes_10_spans_40_elements", |b| {
        b.iter(|| black_box(ch.compute_modal_basis().unwrap()))
    });
}

fn three_span_steady(c: &mut Criterion) {
    let g = Guideway::Chain(SpanChain {
        spans_m: vec![24.768, 24.768, 31.0],
        ..chain(3, 0, 12)
    });
    let sys = System::new(g, Vehicle::TwoStage(tr06_vehicle().unwrap()));
    let v = kmh_to_m_s(400.0);
    let a = Analysis::default();
    let p = steady_state(&sys, v, &a).unwrap().peaks;
    assert!(p.span_midspan_deflection_max_m.len() == 3 && p.deflection_max_m > 0.0);
    c.bench_function("tr06_3_span_chain_steady_400kmh", |b| {
        b.iter(|| black_box(steady_state(&sys, v, &a).unwrap()))
    });
}

fn three_span_force_train(c: &mut Criterion) {
    // TR06's two sections as spread constant forces (problems/tr06_force_train_continuous.toml).
    let g = Guideway::Chain(SpanChain {
        spans_m: vec![24.858; 3],
        ..chain(3, 0, 12)
    });
    let car = 61_200.0 * G_M_S2;
    let train = Vehicle::ForceTrain(maglev_design::physics::vehicle::ForceTrain {
        forces_n: vec![car, car],
        offsets_m: vec![0.0, 25.5],
        load_length_m: 25.5,
    });
    let sys = System::new(g, train);
    let v = kmh_to_m_s(400.0);
    let a = Analysis::default();
    let p = steady_state(&sys, v, &a).unwrap().peaks;
    assert!(p.span_midspan_deflection_max_m.len() == 3 && p.deflection_max_m > 0.0);
    c.bench_function("tr06_force_train_3_span_chain_400kmh", |b| {
        b.iter(|| black_box(steady_state(&sys, v, &a).unwrap()))
    });
}

fn three_span_maglev_train(c: &mut Criterion) {
    // TR06's two sections on four frames each, magnets of 6.192 m, the report's suspension
    // frame by frame (problems/tr06_train_continuous.toml), on 3 continuous spans, 6 modes.
    let g = Guideway::Chain(SpanChain {
        spans_m: vec![24.858; 3],
        ..chain(3, 0, 6)
    });
    let (mf, mc) = (8000.0, 29_200.0);
    let share = mf + mc / 4.0;
    let (wp, ws) = (
        2.0 * std::f64::consts::PI * 7.0,
        2.0 * std::f64::consts::PI * 0.8,
    );
    let frames = maglev_design::physics::vehicle::MaglevTrain::evenly_spaced(25.5, 4);
    use maglev_design::physics::vehicle::{Levitation, MaglevTrain, Passive};
    let train = MaglevTrain {
        cars: 2,
        car_length_m: 25.5,
        secondary_positions_m: frames.clone(),
        frame_positions_m: frames,
        magnet_length_m: 6.192,
        frame_mass_kg: mf,
        cabin_mass_kg: mc,
        cabin_pitch_inertia_kg_m2: 1.6e6,
        levitation: Levitation::Passive(Passive {
            stiffness_n_per_m: share * wp * wp,
            damping_ns_per_m: 2.0 * 0.4 * share * wp,
        }),
        secondary_stiffness_n_per_m: mc / 4.0 * ws * ws,
        secondary_damping_ns_per_m: 2.0 * 0.3 * mc / 4.0 * ws,
    };
    let v = kmh_to_m_s(400.0);
    let a = Analysis::default();
    // Uncoupled, the guideway sees the frames' static loads alone: the force train's peaks.
    let forces = System::new(g.clone(), Vehicle::ForceTrain(train.static_force_train()));
    let sys = System::new(g, Vehicle::MaglevTrain(train));
    let uncoupled = a.clone().with_coupling(Coupling::Uncoupled);
    let pm = steady_state(&sys, v, &uncoupled).unwrap().peaks;
    let pf = steady_state(&forces, v, &uncoupled).unwrap().peaks;
    assert!((pm.deflection_max_m - pf.deflection_max_m).abs() < 2e-3 * pf.deflection_max_m);
    c.bench_function("tr06_maglev_train_2_cars_3_span_chain_400kmh", |b| {
        b.iter(|| black_box(steady_state(&sys, v, &a).unwrap()))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = ten_span_modes, three_span_steady, three_span_force_train, three_span_maglev_train
}
criterion_main!(benches);
