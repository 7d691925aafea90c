//! The time-step scan behind the default resolution (docs/model.md §4): for the report's
//! baseline (single and two spans, v_r 0.1 to 1), both TR06 cases and the corners of the
//! design studies' primary suspension range, coupled and uncoupled,
//! the worst relative peak error of the exponential integrator against an independent
//! reference, classical RK4 on a grid with ω·Δt ≤ 0.1, for several step controls.
//! Cases above 1e-4 are listed. Run: `cargo run --release --example scan`; the first argument
//! lists step controls as `max_omega_dt:max_mode_omega_dt,...`, and `MODES=N` sets the mode
//! count of every case.

use maglev_design::kmh_to_m_s;
use maglev_design::physics::tr06::*;
use maglev_design::physics::vehicle::{Levitation, Passive};
use maglev_design::*;
fn main() {
    let mut cases = vec![];
    for beam in [EmslandBeam::Concrete, EmslandBeam::Steel] {
        for kmh in [200.0, 400.0] {
            cases.push((
                format!("{beam:?} {kmh} km/h"),
                tr06_system(beam).unwrap(),
                kmh_to_m_s(kmh),
            ));
        }
    }
    // Corners of the design studies' suspension ranges: a stiff, heavily damped primary is
    // where the coupling rate sets the step.
    for beam in [EmslandBeam::Concrete, EmslandBeam::Steel] {
        for (fp, zp) in [(12.0, 0.8), (3.0, 0.8)] {
            let mut sys = tr06_system(beam).unwrap();
            if let Vehicle::TwoStage(t) = &mut sys.vehicle {
                let m = t.total_mass_kg();
                let w = 2.0 * std::f64::consts::PI * fp;
                t.primary = Levitation::Passive(Passive {
                    stiffness_n_per_m: m * w * w,
                    damping_ns_per_m: 2.0 * zp * m * w,
                });
            }
            for kmh in [150.0, 400.0] {
                cases.push((
                    format!("{beam:?} f_p {fp} Hz ζ_p {zp} {kmh} km/h"),
                    sys.clone(),
                    kmh_to_m_s(kmh),
                ));
            }
        }
    }
    for layout in [Layout::SingleSpan, Layout::TwoSpan] {
        let g = Beam::dimensionless_reference(layout, 5).unwrap();
        let (g, v) = Dimensionless::report_baseline().realise(&g).unwrap();
        let sys = System::new(g.clone(), Vehicle::TwoStage(v));
        for vr in [0.1, 0.25, 0.5, 1.0] {
            cases.push((
                format!("base {layout:?} vr {vr}"),
                sys.clone(),
                g.speed_from_ratio(vr),
            ));
        }
    }
    // MODES=N runs every case with N modes instead of its own count.
    if let Some(n) = std::env::var("MODES")
        .ok()
        .and_then(|s| s.parse::<usize>().ok())
    {
        for (_, sys, _) in &mut cases {
            if let Some(beam) = sys.guideway.beam_mut() {
                beam.modes = n;
            }
        }
    }
    let reference_grid = Resolution {
        max_omega_dt: 0.1,
        min_steps_per_span: 100,
        integrator: Integrator::RungeKutta4,
        ..Resolution::default()
    };
    let mut references = vec![];
    for (_, sys, v) in &cases {
        for coupling in [Coupling::Coupled, Coupling::Uncoupled] {
            let a = Analysis::default()
                .with_coupling(coupling)
                .with_resolution(reference_grid);
            references.push(steady_state(sys, *v, &a).unwrap().peaks);
        }
    }
    let controls: Vec<(Integrator, f64, f64)> = std::env::args()
        .nth(1)
        .map(|s| {
            s.split(',')
                .map(|p| {
                    let mut it = p.split(':').map(|x| x.parse::<f64>().unwrap());
                    (
                        Integrator::Exponential,
                        it.next().unwrap(),
                        it.next().unwrap(),
                    )
                })
                .collect()
        })
        .unwrap_or_else(|| {
            let mut c = vec![(Integrator::RungeKutta4, 0.45, 1.0)];
            for odt in [0.3, 0.45, 0.6] {
                for mode in [0.6, 1.0, 1.5] {
                    c.push((Integrator::Exponential, odt, mode));
                }
            }
            c
        });
    for (integrator, odt, mode) in controls {
        let mut worst: f64 = 0.0;
        let mut steps = vec![];
        let mut k = 0;
        for (name, sys, v) in &cases {
            for coupling in [Coupling::Coupled, Coupling::Uncoupled] {
                let q = &references[k];
                k += 1;
                let res = Resolution {
                    max_omega_dt: odt,
                    max_mode_omega_dt: mode,
                    integrator,
                    ..Resolution::default()
                };
                let a = Analysis::default()
                    .with_coupling(coupling)
                    .with_resolution(res);
                let s = steady_state(sys, *v, &a).unwrap();
                let r = |a: f64, b: f64| ((a - b) / b).abs();
                let p = &s.peaks;
                let e = [
                    r(p.midspan_deflection_max_m, q.midspan_deflection_max_m),
                    r(
                        p.primary_acc_max_m_s2.unwrap(),
                        q.primary_acc_max_m_s2.unwrap(),
                    ),
                    r(
                        p.secondary_acc_max_m_s2.unwrap(),
                        q.secondary_acc_max_m_s2.unwrap(),
                    ),
                    r(p.contact_force_max_n, q.contact_force_max_n),
                    r(p.deflection_max_m, q.deflection_max_m),
                ];
                let m = e.iter().cloned().fold(0.0, f64::max);
                if m > 1e-4 {
                    println!("  {name} {coupling:?} {:?}", e.map(|x| format!("{x:.1e}")));
                }
                worst = worst.max(m);
                steps.push(s.steps_per_unit);
            }
        }
        println!(
            "{integrator:?} max_omega_dt {odt} max_mode_omega_dt {mode}: worst rel err \
             {worst:.2e}; steps {steps:?}"
        );
    }
}
