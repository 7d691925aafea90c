//! Trains of moving forces (`model = "moving-force"` with `forces_N` and `offsets_m`): against
//! the closed-form single force, superposition, the spread load's modal factor, and the
//! residual vibration a long uniform train leaves.

use maglev_design::io::problem::parse;
use maglev_design::io::writer::to_toml;
use maglev_design::physics::guideway::SpanChain;
use maglev_design::physics::moving_force::closed_form;
use maglev_design::physics::vehicle::ForceTrain;
use maglev_design::{Analysis, Beam, Guideway, Layout, MovingForce, System, Vehicle, steady_state};

const L: f64 = 25.0;
const P: f64 = 1.0e5;

fn beam(modes: usize, zeta: f64) -> Beam {
    Beam::from_first_frequency(Layout::SingleSpan, L, 4000.0, 5.0, zeta, modes).unwrap()
}

fn train(forces: &[f64], offsets: &[f64], length: f64) -> ForceTrain {
    ForceTrain {
        forces_n: forces.to_vec(),
        offsets_m: offsets.to_vec(),
        load_length_m: length,
    }
}

fn passage(g: impl Into<Guideway>, t: ForceTrain, v: f64) -> maglev_design::SteadyState {
    steady_state(
        &System::new(g.into(), Vehicle::ForceTrain(t)),
        v,
        &Analysis::default().with_history(),
    )
    .unwrap()
}

fn single(p: f64) -> MovingForce {
    MovingForce {
        force_n: p,
        pulsating_ratio: 0.0,
        pulsating_frequency_rad_s: 0.0,
    }
}

/// The worst difference between a passage's midspan history and the closed-form superposition
/// of single forces F_k delayed by a_k/v, relative to P L³/48EI.
fn against_superposition(g: &Beam, t: &ForceTrain, v: f64) -> f64 {
    let s = passage(g.clone(), t.clone(), v);
    let h = s.history.unwrap();
    let mut exact = vec![0.0; h.t_s.len()];
    for (&f, &a) in t.forces_n.iter().zip(&t.offsets_m) {
        let shifted: Vec<f64> = h.t_s.iter().map(|&tt| tt - a / v).collect();
        let w = closed_form(g, &single(f), v, &[0.5 * L], &shifted).unwrap();
        for (e, wi) in exact.iter_mut().zip(&w[0]) {
            *e += wi;
        }
    }
    let reference = g.static_midspan_deflection_m(P);
    h.midspan_deflection_m
        .iter()
        .zip(&exact)
        .map(|(a, b)| (a - b).abs() / reference)
        .fold(0.0, f64::max)
}

#[test]
fn one_force_is_the_closed_form_moving_force() {
    // The first-order hold at ρΔt ≤ 0.05 is within (ρΔt)²/8 ≈ 3e-4 of the load it integrates;
    // the history within 5e-4 of P L³/48EI of the report's closed form (§2, Eqs. 4-7).
    let g = beam(5, 0.02);
    for vr in [0.2, 0.6, 1.1] {
        let worst = against_superposition(&g, &train(&[P], &[0.0], 0.0), g.speed_from_ratio(vr));
        assert!(worst < 5e-4, "v_r {vr}: {worst:e}");
    }
}

#[test]
fn one_force_gives_the_moving_force_peaks() {
    // The same force through today's crossing (one contact point) and as a train of one: the
    // midspan peak agrees within 5e-4 (the two integrators' errors).
    let g = beam(5, 0.02);
    for vr in [0.3, 0.8] {
        let v = g.speed_from_ratio(vr);
        let a = steady_state(
            &System::new(g.clone(), Vehicle::MovingForce(single(P))),
            v,
            &Analysis::default(),
        )
        .unwrap()
        .peaks;
        let b = passage(g.clone(), train(&[P], &[0.0], 0.0), v).peaks;
        let rel = b.midspan_deflection_max_m / a.midspan_deflection_max_m - 1.0;
        assert!(rel.abs() < 5e-4, "v_r {vr}: {rel:e}");
    }
}

#[test]
fn a_train_is_the_superposition_of_its_forces() {
    // Three unequal forces at unequal offsets, some of them on the span together: the passage
    // equals the delayed, scaled closed-form single-force responses (linearity), within 5e-4.
    let g = beam(6, 0.02);
    let t = train(&[P, 0.6 * P, 1.3 * P], &[0.0, 7.5, 31.0], 0.0);
    for vr in [0.25, 0.7] {
        let worst = against_superposition(&g, &t, g.speed_from_ratio(vr));
        assert!(worst < 5e-4, "v_r {vr}: {worst:e}");
    }
}

#[test]
fn a_spread_load_scales_each_mode_by_the_sinc_factor() {
    // F spread over a, centred at c, wholly on a simple span: Q_n = F ψ_n(c) sin(nπa/2L)/(nπa/2L)
    // (the mean of sin(nπx/L) over the length), from the shapes' antiderivatives: to 1e-9.
    let basis = beam(6, 0.02).modal_basis().unwrap();
    let (mut q, mut scratch, mut psi) = (vec![0.0; 6], vec![0.0; 18], vec![0.0; 6]);
    for (a, c) in [(3.096, 9.0), (6.192, 12.5), (20.0, 12.5)] {
        let t = train(&[P], &[0.0], a);
        // The front is at c + a/2.
        t.generalized_forces(&basis, c + 0.5 * a, &mut q, &mut scratch);
        basis.shapes_at(c, &mut psi);
        for n in 1..=6 {
            let x = n as f64 * std::f64::consts::PI * a / (2.0 * L);
            let expect = P * psi[n - 1] * x.sin() / x;
            let scale = P * psi.iter().fold(0.0f64, |m, p| m.max(p.abs()));
            assert!(
                (q[n - 1] - expect).abs() < 1e-9 * scale,
                "a {a}, mode {n}: {} against {expect}",
                q[n - 1]
            );
        }
    }
}

#[test]
fn a_long_uniform_train_leaves_the_residual_of_the_closed_form() {
    // An undamped span, one mode, under a uniform load 20 spans long: once its front has
    // crossed the span, mode 1 oscillates about its static value with amplitude
    // |cos πr| / |4r² − 1| of it, r = f1 L / V (derived in docs/model.md §11). Read off the
    // midspan history between the front's exit and the tail's entry: within 2e-3.
    let g = beam(1, 0.0);
    let f1 = g.first_frequency_hz();
    for r in [0.3, 0.7, 1.2] {
        let v = f1 * L / r;
        let h = passage(g.clone(), train(&[20.0 * P], &[0.0], 20.0 * L), v)
            .history
            .unwrap();
        let window: Vec<f64> = h
            .t_s
            .iter()
            .zip(&h.midspan_deflection_m)
            .filter(|(t, _)| **t > 1.05 * L / v && **t < 19.5 * L / v)
            .map(|(_, w)| *w)
            .collect();
        let (lo, hi) = window
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), w| {
                (a.min(*w), b.max(*w))
            });
        let ratio = (hi - lo) / (hi + lo);
        let pi_r = std::f64::consts::PI * r;
        let expect = pi_r.cos().abs() / (4.0 * r * r - 1.0).abs();
        assert!(
            (ratio - expect).abs() < 2e-3,
            "r {r}: {ratio} against {expect}"
        );
    }
}

#[test]
fn a_spread_train_on_a_chain_deflects_less_than_its_point_loads() {
    // The same two forces as points and spread over 24 m, on three continuous spans: the
    // spread train's every midspan peak is below the point train's (a spread load's modal
    // factors are all below 1), and at 2 m/s (v/v_c ≈ 0.01) both are the static envelope (within 1 %).
    let chain = SpanChain::uniform(&[24.768, 24.768, 31.0], true, 2.45e10, 3750.0, 0.02, 12);
    let point = train(&[3.0e5, 3.0e5], &[0.0, 25.5], 0.0);
    let spread = train(&[3.0e5, 3.0e5], &[0.0, 25.5], 24.0);
    let v = 400.0 / 3.6;
    let a = passage(chain.clone(), point.clone(), v).peaks;
    let b = passage(chain.clone(), spread.clone(), v).peaks;
    for (p, s) in a
        .span_midspan_deflection_max_m
        .iter()
        .zip(&b.span_midspan_deflection_max_m)
    {
        assert!(s < p, "spread {s:e} against point {p:e}");
    }
    for t in [point, spread] {
        let sys = System::new(
            Guideway::Chain(chain.clone()),
            Vehicle::ForceTrain(t.clone()),
        );
        let slow = passage(chain.clone(), t, 2.0).peaks;
        let stat = sys.static_deflection_max_m(12.384).unwrap();
        let rel = slow.span_midspan_deflection_max_m[0] / stat - 1.0;
        assert!(rel.abs() < 0.01, "{rel:e}");
    }
}

#[test]
fn a_train_problem_reads_writes_and_reads_the_same() {
    let text = "name = \"t\"\n[guideway]\nlayout = \"single-span\"\nspan_m = 24.858\n\
        weight_kN_per_m = 36.8\nfirst_frequency_hz = 6.5\ndamping_ratio = 0.02\n\n[vehicle]\n\
        model = \"moving-force\"\nforces_N = [3.0e5, 2.5e5]\noffsets_m = [0.0, 25.5]\n\
        load_length_m = 6.192\n\n[analysis]\nspeeds_kmh = [300.0]\n";
    let study = parse(text, "t.toml", "t").unwrap();
    assert!(matches!(study.system.vehicle, Vehicle::ForceTrain(_)));
    let written = to_toml(&study).unwrap();
    let again = parse(&written, "w.toml", "w").unwrap();
    assert_eq!(again.system.vehicle, study.system.vehicle);
    assert_eq!(to_toml(&again).unwrap(), written);
}
