//! The finite-element span chain (`layout = "spans"`) against closed forms, against the
//! analytic single- and two-span modes, against beam statics, and in convergence.

use maglev_design::physics::guideway::{ModalBasis, SpanChain};
use maglev_design::physics::moving_force::closed_form;
use maglev_design::physics::tr06::tr06_vehicle;
use maglev_design::{
    Analysis, Beam, Guideway, Layout, MovingForce, Resolution, System, Vehicle, steady_state,
};

const L: f64 = 25.0;
const EI: f64 = 2.0e11;
const M: f64 = 4000.0;

fn chain(spans: &[f64], continuous: bool, elements: usize, modes: usize) -> SpanChain {
    SpanChain {
        elements_per_span: elements,
        ..SpanChain::uniform(spans, continuous, EI, M, 0.02, modes)
    }
}

fn beam(layout: Layout, modes: usize) -> Beam {
    Beam {
        layout,
        span_m: L,
        mass_kg_per_m: M,
        bending_stiffness_n_m2: EI,
        damping_ratio: 0.02,
        modes,
    }
}

fn frequencies(c: &SpanChain) -> Vec<f64> {
    c.frequencies_hz().unwrap()
}

#[test]
fn simple_span_frequencies_are_n_squared_f1() {
    // f_n = n² π/(2L²) √(EI/m). The rule's elements (6 a half-wave of the highest mode) put
    // every kept mode within 1e-4 (Hermite elements converge as h⁴; 5e-5 measured at 6 a
    // half-wave).
    let c = chain(&[L], true, 0, 12);
    let f1 = beam(Layout::SingleSpan, 1).first_frequency_hz();
    for (i, f) in frequencies(&c).iter().enumerate() {
        let n = (i + 1) as f64;
        let err = f / (n * n * f1) - 1.0;
        assert!((0.0..1e-4).contains(&err), "mode {}: {err:e}", i + 1);
    }
}

#[test]
fn continuous_chains_have_the_classical_frequency_ratios() {
    // Two equal continuous spans: f2/f1 = (3.9266/π)² = 1.5622; three: 1.2815 and 1.8712
    // (Blevins, Formulas for Natural Frequency and Mode Shape, Table 8-1; the values).
    // The first mode of equal continuous spans is each span's own sine: f1 as one span's.
    // Four decimals are printed; the converged FE ratios (200 elements a span) are 1.5621910,
    // 1.2815145 and 1.8712768, so the printed 1.8712 is cut, not rounded (Blevins' λ₃ = 4.2975,
    // itself printed to four decimals, gives 1.87126): within one unit of the last place.
    let f_single = beam(Layout::SingleSpan, 1).first_frequency_hz();
    let two = frequencies(&chain(&[L, L], true, 0, 4));
    assert!(
        (two[0] / f_single - 1.0).abs() < 1e-6,
        "{}",
        two[0] / f_single
    );
    assert!(
        (two[1] / f_single - 1.5622).abs() < 1e-4,
        "{}",
        two[1] / f_single
    );
    let three = frequencies(&chain(&[L, L, L], true, 0, 6));
    assert!((three[0] / f_single - 1.0).abs() < 1e-6);
    assert!(
        (three[1] / f_single - 1.2815).abs() < 1e-4,
        "{}",
        three[1] / f_single
    );
    assert!(
        (three[2] / f_single - 1.8712).abs() < 1e-4,
        "{}",
        three[2] / f_single
    );
}

#[test]
fn frequencies_converge_as_h_to_the_fourth() {
    // The error of mode 4 of a simple span at 8, 16 and 32 elements: halving h divides it by
    // 2⁴ = 16 (Strang & Fix §6.3), between 14 and 18 allowing the next term.
    let f4 = 16.0 * beam(Layout::SingleSpan, 1).first_frequency_hz();
    let err = |ne: usize| frequencies(&chain(&[L], true, ne, 4))[3] / f4 - 1.0;
    let (e8, e16, e32) = (err(8), err(16), err(32));
    for (coarse, fine) in [(e8, e16), (e16, e32)] {
        let ratio = coarse / fine;
        assert!(
            (14.0..18.0).contains(&ratio),
            "{coarse:e} / {fine:e} = {ratio}"
        );
    }
}

/// The largest difference between two bases' shapes over the unit, relative to each analytic
/// shape's largest value (the sign of an eigenvector is a convention: both rise from x = 0).
fn shape_difference(fe: &ModalBasis, exact: &ModalBasis) -> f64 {
    let unit = exact.unit_length_m();
    let (mut a, mut b) = (vec![0.0; fe.len()], vec![0.0; exact.len()]);
    let mut diff = vec![0.0f64; exact.len()];
    let mut peak = vec![0.0f64; exact.len()];
    for i in 0..=400 {
        let x = unit * i as f64 / 400.0;
        fe.shapes_at(x, &mut a);
        exact.shapes_at(x, &mut b);
        for j in 0..exact.len() {
            diff[j] = diff[j].max((a[j] - b[j]).abs());
            peak[j] = peak[j].max(b[j].abs());
        }
    }
    diff.iter()
        .zip(&peak)
        .map(|(d, p)| d / p)
        .fold(0.0, f64::max)
}

#[test]
fn chains_of_one_and_two_spans_reproduce_the_analytic_modes() {
    // Same frequencies (1e-4, as above) and mass-normalised shapes within 1e-3 of the largest
    // value: the shape error of cubic elements is O(h⁴) as well, and the two bases are
    // normalised the same way (∫ m ψ² dx = 1).
    for (layout, spans) in [(Layout::SingleSpan, vec![L]), (Layout::TwoSpan, vec![L, L])] {
        let exact = beam(layout, 8).modal_basis().unwrap();
        let fe = chain(&spans, true, 0, 8).modal_basis().unwrap();
        for (m, e) in fe.modes.iter().zip(&exact.modes) {
            let err = m.omega_rad_s / e.omega_rad_s - 1.0;
            assert!((0.0..1e-4).contains(&err), "{layout:?}: {err:e}");
        }
        let d = shape_difference(&fe, &exact);
        assert!(d < 1e-3, "{layout:?}: shapes differ by {d:e}");
    }
}

#[test]
fn interpolated_modes_are_mass_orthonormal() {
    // ∫ m ψ_i ψ_j dx = δ_ij over an unequal continuous chain on elastic bearings, by 5-point
    // Gauss on 40 panels an element (exact for the piecewise cubic products to rounding).
    let mut c = chain(&[24.768, 24.768, 31.0], true, 0, 8);
    c.bearing_stiffness_n_per_m = Some(2.0e9);
    c.mass_kg_per_m = vec![3750.0, 4200.0, 3900.0];
    let basis = c.modal_basis().unwrap();
    let n = basis.len();
    let gauss = [
        (0.0, 0.568_888_888_888_889),
        (-0.538_469_310_105_683, 0.478_628_670_499_366),
        (0.538_469_310_105_683, 0.478_628_670_499_366),
        (-0.906_179_845_938_664, 0.236_926_885_056_189),
        (0.906_179_845_938_664, 0.236_926_885_056_189),
    ];
    let mut gram = vec![0.0; n * n];
    let mut psi = vec![0.0; n];
    let mut start = 0.0;
    for (s, &len) in c.spans_m.iter().enumerate() {
        let panels = 40 * c.elements()[s];
        let h = len / panels as f64;
        for p in 0..panels {
            for (x, w) in gauss {
                let at = start + (p as f64 + 0.5 + 0.5 * x) * h;
                basis.shapes_at(at, &mut psi);
                for i in 0..n {
                    for j in 0..n {
                        gram[i * n + j] += 0.5 * h * w * c.mass_kg_per_m[s] * psi[i] * psi[j];
                    }
                }
            }
        }
        start += len;
    }
    for i in 0..n {
        for j in 0..n {
            let expect = if i == j { 1.0 } else { 0.0 };
            assert!(
                (gram[i * n + j] - expect).abs() < 1e-9,
                "({i},{j}) {}",
                gram[i * n + j]
            );
        }
    }
}

#[test]
fn statics_are_beam_theory() {
    // Hermite elements give the exact Euler–Bernoulli deflection at the nodes for point and
    // uniform loads (consistent load vectors), so to rounding: 1e-9.
    let p = 1.0e5;
    let q = 4.0e4;
    let close = |a: f64, b: f64, what: &str| {
        assert!((a / b - 1.0).abs() < 1e-9, "{what}: {a:e} against {b:e}");
    };
    // One span: P L³/48EI under a midspan load.
    let one = chain(&[L], true, 8, 1);
    let w = one
        .static_deflection_m(&[(0.5 * L, p)], 0.0, &[0.5 * L])
        .unwrap();
    close(w[0], p * L.powi(3) / (48.0 * EI), "simple span, point");
    // On elastic bearings of k each: plus P/(2k), the rigid-body sink of the span.
    let mut soft = one.clone();
    soft.bearing_stiffness_n_per_m = Some(1.0e8);
    let w = soft
        .static_deflection_m(&[(0.5 * L, p)], 0.0, &[0.5 * L])
        .unwrap();
    close(
        w[0],
        p * L.powi(3) / (48.0 * EI) + p / 2.0e8,
        "elastic bearings",
    );
    // Two equal continuous spans, uniform load: q L⁴/192EI at both midspans (support
    // moment qL²/8); point load at one midspan: 23 P L³/1536EI under it (support moment 3PL/32).
    let two = chain(&[L, L], true, 8, 1);
    let w = two
        .static_deflection_m(&[], q, &[0.5 * L, 1.5 * L])
        .unwrap();
    close(w[0], q * L.powi(4) / (192.0 * EI), "two spans, uniform");
    close(
        w[1],
        q * L.powi(4) / (192.0 * EI),
        "two spans, uniform (second)",
    );
    let w = two
        .static_deflection_m(&[(0.5 * L, p)], 0.0, &[0.5 * L])
        .unwrap();
    close(
        w[0],
        23.0 * p * L.powi(3) / (1536.0 * EI),
        "two spans, point",
    );
    // Three equal continuous spans, uniform load: support moments qL²/10, so the end spans'
    // midspans deflect 13 q L⁴/1920EI and the middle one q L⁴/1920EI.
    let three = chain(&[L, L, L], true, 8, 1);
    let w = three
        .static_deflection_m(&[], q, &[0.5 * L, 1.5 * L, 2.5 * L])
        .unwrap();
    close(
        w[0],
        13.0 * q * L.powi(4) / (1920.0 * EI),
        "three spans, end",
    );
    close(w[1], q * L.powi(4) / (1920.0 * EI), "three spans, middle");
    close(
        w[2],
        13.0 * q * L.powi(4) / (1920.0 * EI),
        "three spans, other end",
    );
    // Simply supported spans in a chain are independent: each deflects as one span.
    let apart = chain(&[L, L], false, 8, 1);
    let w = apart
        .static_deflection_m(&[], q, &[0.5 * L, 1.5 * L])
        .unwrap();
    close(
        w[0],
        5.0 * q * L.powi(4) / (384.0 * EI),
        "simply supported spans",
    );
    close(
        w[1],
        5.0 * q * L.powi(4) / (384.0 * EI),
        "simply supported spans (second)",
    );
}

#[test]
fn modal_statics_converge_to_the_fe_statics_with_modes() {
    // Σ ψ_n(x)ψ_n(a)/ω_n² is the modal expansion of the FE flexibility: its error at the
    // loaded midspan of three unequal spans falls with the modes kept (the terms fall as
    // 1/ω_n²), to under 0.5 % at 16 modes.
    let spans = [24.768, 24.768, 31.0];
    let exact = chain(&spans, true, 24, 1)
        .static_deflection_m(&[(12.384, 1.0)], 0.0, &[12.384])
        .unwrap()[0];
    let err = |modes: usize| {
        let b = chain(&spans, true, 24, modes).modal_basis().unwrap();
        (b.static_influence(12.384, 12.384) / exact - 1.0).abs()
    };
    let (e3, e8, e16) = (err(3), err(8), err(16));
    assert!(e3 > e8 && e8 > e16, "{e3:e} {e8:e} {e16:e}");
    assert!(e16 < 5e-3, "{e16:e}");
}

/// The steady peaks of a system at v (moving force or vehicle), with the histories.
fn peaks_of(g: Guideway, vehicle: Vehicle, v: f64) -> maglev_design::SteadyState {
    let res = Resolution {
        max_omega_dt: 0.1,
        min_steps_per_span: 400,
        ..Resolution::default()
    };
    steady_state(
        &System::new(g, vehicle),
        v,
        &Analysis::default().with_resolution(res).with_history(),
    )
    .unwrap()
}

fn force() -> Vehicle {
    Vehicle::MovingForce(MovingForce {
        force_n: 1.0e5,
        pulsating_ratio: 0.0,
        pulsating_frequency_rad_s: 0.0,
    })
}

#[test]
fn a_moving_force_on_a_two_span_chain_is_the_closed_form_two_span_solution() {
    // The chain's 6 FE modes against the report's analytic two-span closed form (Duhamel on
    // the exact modes), sampled along the whole history at both midspans: within 2e-4 of
    // P L³/48EI, the FE modes' own error (frequencies 1e-4, shapes below 1e-3 and smaller on
    // the low modes that carry the response).
    let b = beam(Layout::TwoSpan, 6);
    let c = chain(&[L, L], true, 0, 6);
    let p = MovingForce {
        force_n: 1.0e5,
        pulsating_ratio: 0.0,
        pulsating_frequency_rad_s: 0.0,
    };
    for vr in [0.3, 0.9] {
        let v = b.speed_from_ratio(vr);
        let h = peaks_of(Guideway::Chain(c.clone()), force(), v)
            .history
            .unwrap();
        let exact = closed_form(&b, &p, v, &[0.5 * L, 1.5 * L], &h.t_s).unwrap();
        let reference = b.static_midspan_deflection_m(1.0e5);
        let worst = h
            .t_s
            .iter()
            .enumerate()
            .map(|(i, _)| {
                ((h.midspan_deflection_m[i] - exact[0][i]).abs())
                    .max((h.second_midspan_deflection_m[i] - exact[1][i]).abs())
                    / reference
            })
            .fold(0.0, f64::max);
        assert!(worst < 2e-4, "v_r {vr}: worst {worst:e} of P L³/48EI");
    }
}

#[test]
fn the_tr06_vehicle_rides_a_one_span_chain_as_the_analytic_span() {
    // The coupled two-stage vehicle, steady state over identical units at 300 and 450 km/h:
    // the chain's peaks are the analytic beam's within 5e-4 relative (the FE modes' 1e-4 in
    // frequency, through the near-resonant coupling of the modes with the suspension).
    let vehicle = Vehicle::TwoStage(tr06_vehicle().unwrap());
    for kmh in [300.0, 450.0] {
        let v = kmh / 3.6;
        let a = peaks_of(
            Guideway::Beam(beam(Layout::SingleSpan, 6)),
            vehicle.clone(),
            v,
        )
        .peaks;
        let f = peaks_of(Guideway::Chain(chain(&[L], true, 0, 6)), vehicle.clone(), v).peaks;
        let pairs = [
            (
                "midspan",
                a.midspan_deflection_max_m,
                f.midspan_deflection_max_m,
            ),
            ("deflection", a.deflection_max_m, f.deflection_max_m),
            ("force", a.contact_force_max_n, f.contact_force_max_n),
            (
                "cabin",
                a.secondary_acc_max_m_s2.unwrap(),
                f.secondary_acc_max_m_s2.unwrap(),
            ),
            (
                "primary",
                a.primary_acc_max_m_s2.unwrap(),
                f.primary_acc_max_m_s2.unwrap(),
            ),
        ];
        for (what, x, y) in pairs {
            assert!(
                (y / x - 1.0).abs() < 5e-4,
                "{kmh} km/h {what}: {x:e} against {y:e}"
            );
        }
        assert_eq!(f.span_midspan_deflection_max_m.len(), 1);
    }
}

#[test]
fn a_slow_force_on_unequal_spans_gives_the_static_influence_envelope() {
    // At 2 m/s (v/v_c ≈ 0.01) a moving force deflects each midspan by its static influence
    // line's largest value (the FE statics, exact at the nodes), within 1 %: the dynamic
    // increment at this speed ratio is of order v/v_c.
    let spans = [24.768, 24.768, 31.0];
    let c = chain(&spans, true, 0, 10);
    let peaks = peaks_of(Guideway::Chain(c.clone()), force(), 2.0).peaks;
    let unit: f64 = spans.iter().sum();
    let mids = [12.384, 37.152, 49.536 + 15.5];
    for (k, &x) in mids.iter().enumerate() {
        let envelope = (0..=400)
            .map(|i| {
                c.static_deflection_m(&[(unit * i as f64 / 400.0, 1.0e5)], 0.0, &[x])
                    .unwrap()[0]
            })
            .fold(f64::NEG_INFINITY, f64::max);
        let got = peaks.span_midspan_deflection_max_m[k];
        assert!(
            (got / envelope - 1.0).abs() < 0.01,
            "span {k}: {got:e} against {envelope:e}"
        );
    }
    assert!(peaks.deflection_max_m >= peaks.span_midspan_deflection_max_m[2]);
}

#[test]
fn mode_shape_antiderivatives_are_their_integrals() {
    // ∫₀^ξ φ by the closed forms (sine, clamped-pinned on both spans, Hermite per element)
    // against 5-point Gauss on 2000 panels of the shape itself: to 1e-10 of the span.
    let gauss = |f: &dyn Fn(f64) -> f64, b: f64| {
        let x = [
            0.0,
            -0.538_469_310_105_683,
            0.538_469_310_105_683,
            -0.906_179_845_938_664,
            0.906_179_845_938_664,
        ];
        let w = [
            0.568_888_888_888_889,
            0.478_628_670_499_366,
            0.478_628_670_499_366,
            0.236_926_885_056_189,
            0.236_926_885_056_189,
        ];
        let h = b / 2000.0;
        (0..2000)
            .map(|p| {
                let mid = (p as f64 + 0.5) * h;
                x.iter()
                    .zip(&w)
                    .map(|(xi, wi)| wi * f(mid + 0.5 * h * xi))
                    .sum::<f64>()
                    * 0.5
                    * h
            })
            .sum::<f64>()
    };
    let bases = [
        beam(Layout::TwoSpan, 6).modal_basis().unwrap(),
        chain(&[24.768, 24.768, 31.0], true, 0, 6)
            .modal_basis()
            .unwrap(),
    ];
    for basis in &bases {
        let ends = basis.unit_length_m() / basis.span_m;
        for m in &basis.modes {
            for frac in [0.13, 0.5, 0.77, 1.0] {
                let b = frac * ends;
                let exact = m.shape.integral(b);
                let numeric = gauss(&|xi| m.shape.eval(xi).0, b);
                assert!(
                    (exact - numeric).abs() < 1e-10,
                    "{:?} at ξ {b}: {exact} against {numeric}",
                    m.shape.lambda()
                );
            }
        }
    }
}

#[test]
fn a_slow_force_traces_the_static_envelope_along_the_whole_chain() {
    // The history's deflection envelope at 2 m/s against the static influence lines' extremes
    // at the same stations (FE statics, the load every unit/800): a slow load is quasi-static,
    // so both the largest deflection and the uplift of the spans next to the loaded one (a
    // continuous chain lifts them) follow the static envelope, within 1 % of its largest value
    // (the dynamic increment at v/v_c ≈ 0.01 and the modal truncation at 10 modes).
    let spans = [24.768, 24.768, 31.0];
    let c = chain(&spans, true, 0, 10);
    let s = peaks_of(Guideway::Chain(c.clone()), force(), 2.0);
    let e = s.history.unwrap().envelope;
    let unit: f64 = spans.iter().sum();
    assert_eq!(e.x_m.len(), 3 * Analysis::default().stations_per_span + 1);
    assert!(e.x_m[0] == 0.0 && (e.x_m[e.x_m.len() - 1] - unit).abs() < 1e-9);
    let (mut hi, mut lo) = (
        vec![f64::NEG_INFINITY; e.x_m.len()],
        vec![f64::INFINITY; e.x_m.len()],
    );
    for i in 0..=800 {
        let w = c
            .static_deflection_m(&[(unit * i as f64 / 800.0, 1.0e5)], 0.0, &e.x_m)
            .unwrap();
        for (k, w) in w.into_iter().enumerate() {
            hi[k] = hi[k].max(w);
            lo[k] = lo[k].min(w);
        }
    }
    let scale = hi.iter().copied().fold(0.0, f64::max);
    let uplift = lo.iter().copied().fold(0.0, f64::min);
    assert!(
        uplift < -0.1 * scale,
        "the chain lifts: {uplift:e} of {scale:e}"
    );
    for k in 0..e.x_m.len() {
        assert!(
            (e.max_m[k] - hi[k]).abs() < 0.01 * scale && (e.min_m[k] - lo[k]).abs() < 0.01 * scale,
            "x = {:.3} m: max {:e} against {:e}, min {:e} against {:e}",
            e.x_m[k],
            e.max_m[k],
            hi[k],
            e.min_m[k],
            lo[k]
        );
    }
}
