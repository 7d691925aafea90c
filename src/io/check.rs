//! What `check` prints: what the tool understood of a problem file, in words, with every
//! quantity the library derives from it (the guideway's modes, the suspension's frequencies
//! and damping ratios, the design's rows with their sources). It renders; every number comes
//! from the library.

use std::path::Path;

use crate::design::problem::Objective;
use crate::design::status::LIMIT_TOLERANCE;
use crate::io::design::DesignSpec;
use crate::io::output::{Derived, coupling_name, derived};
use crate::physics::vehicle::Vehicle;
use crate::study::{Regime, Study};
use crate::units::m_s_to_kmh;

/// One line of text into `o`.
macro_rules! line {
    ($o:expr, $($t:tt)*) => {{
        $o.push_str(&format!($($t)*));
        $o.push('\n');
    }};
}

/// `check`'s text for a problem file: its study (a design's baseline) and, for a design, its
/// variables, rows and load cases.
pub fn describe(file: &Path, study: &Study, spec: Option<&DesignSpec>) -> String {
    let mut o = String::new();
    study_lines(&mut o, file, study);
    if let Some(spec) = spec {
        design_lines(&mut o, spec);
    }
    o
}

/// What `check` says the study's regime is, in words.
fn regime_phrase(study: &Study) -> String {
    let maglev = matches!(study.system.vehicle, Vehicle::MaglevTrain(_));
    match study.regime {
        Regime::Steady if maglev => "steady state: the fixed point of the unit map, the units \
                                     still under the train carried in its state"
            .to_string(),
        Regime::Steady if study.system.vehicle.is_train() => {
            "steady: the train's passage over one unit (each unit is at rest when the train \
             arrives, so every unit responds alike)"
                .to_string()
        }
        Regime::Steady => {
            "steady state over identical units (the fixed point of the unit map)".to_string()
        }
        Regime::FromRest { units } => format!("from rest over {units} units"),
        Regime::Spectral if maglev && !study.system.guideway.is_flexible() => {
            "spectral: the exact stationary ride, the train's closed-form response on the rigid \
             guideway (each frame meeting a line's mean over its magnet), at the cabin point of \
             the largest r.m.s. acceleration"
                .to_string()
        }
        Regime::Spectral if maglev => "spectral: the exact stationary ride, Floquet-Bloch lines \
                                       of the train's unit map (the units under the train in its \
                                       state), each frame meeting a line's mean over its magnet, \
                                       plus the periodic response, at the cabin point of the \
                                       largest r.m.s. acceleration"
            .to_string(),
        Regime::Spectral => match study.system.guideway.is_flexible() {
            false => "spectral: the exact stationary ride, closed-form response on the rigid \
                     guideway"
                .to_string(),
            true => "spectral: the exact stationary ride, Floquet-Bloch lines of the \
                        periodic vehicle-guideway system plus its periodic response"
                .to_string(),
        },
        Regime::Line { units } => format!(
            "line run from rest over {units} units ({:.0} m), {} realisation(s)",
            units as f64 * study.system.guideway.unit_length_m(),
            study.regime.realisations(&study.system)
        ),
    }
}

fn study_lines(o: &mut String, file: &Path, study: &Study) {
    let d = derived(study);
    line!(o, "{} ({})", study.name, file.display());
    guideway_lines(o, study, &d);
    line!(
        o,
        "  vehicle: {}, weight {:.1} kN",
        d.model,
        d.weight_n / 1e3
    );
    vehicle_lines(o, &study.system.vehicle);
    if let (Some(y), Some(a)) = (d.reference_deflection_m, d.reference_acceleration_m_s2) {
        line!(
            o,
            "    reference deflection {:.4} mm, reference acceleration y_m ω1² = {:.4} m/s²",
            y * 1e3,
            a
        );
    }
    match &study.system.irregularity {
        Some(irr) => line!(
            o,
            "  irregularity: {}",
            irr.describe(study.system.guideway.span_m())
        ),
        None if !study.system.has_line_excitation() => {
            line!(o, "  irregularity: none (a level, smooth running surface)")
        }
        None => {}
    }
    if let Some(r) = &study.system.roughness {
        line!(o, "  irregularity: {}", r.describe());
    }
    if let Some(m) = &study.system.measured {
        line!(o, "  irregularity: {}", m.describe());
    }
    if let Some(a) = &study.system.alignment {
        line!(o, "  alignment: {}", a.describe());
        if let Some(c) = a.tightest() {
            let v = study.speeds_m_s.iter().copied().fold(0.0, f64::max);
            line!(
                o,
                "    tightest curve at the top speed {:.1} km/h: v²/R = {:.3} m/s²",
                m_s_to_kmh(v),
                c.centripetal_m_s2(v)
            );
        }
    }
    let couplings: Vec<&str> = study
        .couplings
        .iter()
        .map(|c| coupling_name(Some(*c)))
        .collect();
    let regime = regime_phrase(study);
    let maglev = matches!(study.system.vehicle, Vehicle::MaglevTrain(_));
    let dt = study.resolution.max_omega_dt;
    let integrator =
        if matches!(study.regime, Regime::Spectral) && !study.system.guideway.is_flexible() {
            "none (the closed form)".to_string()
        } else if maglev {
            format!("Lawson RK4, the modes exactly (max ρ·Δt {dt})")
        } else {
            format!("{:?} (max ω·Δt {dt})", study.resolution.integrator)
        };
    line!(
        o,
        "  analysis: {regime}; coupling {}; contact velocity {:?}; integrator {integrator}; report at {:.1} km/h",
        if !study.system.vehicle.has_suspension() {
            "none (a force)".to_string()
        } else if !study.system.guideway.is_flexible() {
            "none (a rigid guideway)".to_string()
        } else {
            couplings.join(" and ")
        },
        study.contact_velocity,
        m_s_to_kmh(study.report_speed_m_s)
    );
    if let Some(g) = &d.dimensionless {
        line!(
            o,
            "    ε = {:.4} (ε_p {:.4}, ε_s {:.4}), γ_m = {:.4}, Ω = {:.4}, γ_f = {:.4}, ζ_p = {:.4}, ζ_s = {:.4}, ζ_n = {:.4}",
            g.mass_ratio,
            g.primary_mass_ratio,
            g.secondary_mass_ratio,
            g.primary_secondary_mass_ratio,
            g.frequency_ratio,
            g.suspension_frequency_ratio,
            g.primary_damping_ratio,
            g.secondary_damping_ratio,
            g.guideway_damping_ratio
        );
    }
    line!(o, "  speeds ({}):", d.speeds_m_s.len());
    let all: Vec<String> = d
        .speeds_m_s
        .iter()
        .zip(&d.speed_ratios)
        .map(|(v, r)| match r {
            Some(r) => format!("{:.1} km/h (v_r {r:.4})", m_s_to_kmh(*v)),
            None => format!("{:.1} km/h", m_s_to_kmh(*v)),
        })
        .collect();
    for row in all.chunks(6) {
        line!(o, "    {}", row.join(", "));
    }
}

/// The guideway's lines of `check`: a beam's properties and modes, a chain's spans, elements
/// and modes, or a rigid surface's pitch.
fn guideway_lines(o: &mut String, study: &Study, d: &Derived) {
    if let Some(c) = study.system.guideway.chain() {
        line!(
            o,
            "  guideway: a chain of {} spans by finite elements, spans {:?} m (unit {} m), {}, \
             {} bearings, {} modes",
            c.spans_m.len(),
            c.spans_m,
            d.unit_length_m,
            if c.continuous {
                "continuous over the inner supports"
            } else {
                "simply supported spans"
            },
            c.bearing_stiffness_n_per_m
                .map_or("rigid".to_string(), |k| format!("elastic ({k:.4e} N/m)")),
            d.modes
        );
        line!(
            o,
            "    per span: m = {:?} kg/m, EI = {:?} N m²; {:?} Hermite elements a span{}",
            c.mass_kg_per_m,
            c.bending_stiffness_n_m2,
            c.elements(),
            if c.elements_per_span == 0 {
                " (the convergence rule, docs/model.md §10)"
            } else {
                ""
            }
        );
        line!(
            o,
            "    ζ_n = {} (every mode); modes at {} Hz",
            c.damping_ratio,
            mode_frequencies(study)
        );
        return;
    }
    let Some(beam) = study.system.guideway.beam() else {
        line!(
            o,
            "  guideway: rigid (it does not deflect), joint pitch {} m; the vehicle rides the \
             irregularity alone",
            d.span_m
        );
        return;
    };
    line!(
        o,
        "  guideway: {}, L = {} m (unit {} m), {} modes",
        d.layout,
        d.span_m,
        d.unit_length_m,
        d.modes
    );
    line!(
        o,
        "    m = {:.1} kg/m, EI = {:.4e} N m², f1 = {:.4} Hz",
        beam.mass_kg_per_m,
        beam.bending_stiffness_n_m2,
        beam.first_frequency_hz()
    );
    line!(
        o,
        "    v_c = 2 f1 L = {:.2} m/s = {:.1} km/h",
        beam.critical_speed_m_s(),
        m_s_to_kmh(beam.critical_speed_m_s())
    );
    line!(
        o,
        "    ζ_n = {} (every mode); modes at {} Hz",
        beam.damping_ratio,
        mode_frequencies(study)
    );
}

fn mode_frequencies(study: &Study) -> String {
    match study.system.guideway.modal_basis() {
        Ok(b) => b
            .modes
            .iter()
            .map(|m| format!("{:.3}", m.omega_rad_s / (2.0 * std::f64::consts::PI)))
            .collect::<Vec<_>>()
            .join(", "),
        Err(e) => format!("(no modal basis: {e})"),
    }
}

/// Every mass, stiffness and damping coefficient, with the frequencies and damping ratios
/// they make.
fn vehicle_lines(o: &mut String, v: &Vehicle) {
    let hz = |w: f64| w / (2.0 * std::f64::consts::PI);
    match v {
        Vehicle::MovingForce(f) => line!(
            o,
            "    p0 = {:.4e} N, p1 = {:.4e} N at Ω = {:.4} rad/s ({:.4} Hz)",
            f.force_n,
            f.force_n * f.pulsating_ratio,
            f.pulsating_frequency_rad_s,
            hz(f.pulsating_frequency_rad_s)
        ),
        Vehicle::ForceTrain(t) => line!(
            o,
            "    a train of {} forces, {:.4e} N in all, over {:.3} m (offsets {:?} m){}",
            t.forces_n.len(),
            t.weight_n(),
            t.length_m(),
            t.offsets_m,
            if t.load_length_m > 0.0 {
                format!(", each spread over {} m", t.load_length_m)
            } else {
                ", point forces".to_string()
            }
        ),
        Vehicle::SprungMass(s) => {
            let r = s.ratios();
            line!(
                o,
                "    m = {:.1} kg, k = {:.4e} N/m, c = {:.4e} N·s/m: f = {:.4} Hz, ζ = {:.4}",
                s.mass_kg,
                s.stiffness_n_per_m,
                s.damping_ns_per_m,
                hz(r.omega_rad_s),
                r.damping_ratio
            );
        }
        Vehicle::MaglevTrain(m) => {
            let r = m.ratios();
            line!(
                o,
                "    {} car(s) of {} m, {} frames a car at {:?} m, magnets of {} m; {:.4e} N in all over {:.3} m",
                m.cars,
                m.car_length_m,
                m.frames_per_car(),
                m.frame_positions_m,
                m.magnet_length_m,
                m.weight_n(),
                m.loaded_length_m()
            );
            line!(
                o,
                "    frame {:.1} kg, cabin {:.1} kg, pitch inertia {:.4e} kg·m²{}",
                m.frame_mass_kg,
                m.cabin_mass_kg,
                m.cabin_pitch_inertia_kg_m2,
                if m.has_pitch() {
                    ""
                } else {
                    " (every support at the centre: no pitch)"
                }
            );
            line!(
                o,
                "    primary per frame: {}: f_p = {:.4} Hz, ζ_p = {:.4} (against the frame's share of the car); secondary: f_s = {:.4} Hz, ζ_s = {:.4} (cabin bounce)",
                stage_text(&m.levitation),
                hz(r.primary_omega_rad_s),
                r.primary_damping_ratio,
                hz(r.secondary_omega_rad_s),
                r.secondary_damping_ratio
            );
        }
        Vehicle::TwoStage(t) => {
            let r = t.ratios();
            line!(
                o,
                "    m_p = {:.1} kg, m_s = {:.1} kg",
                t.primary_mass_kg,
                t.secondary_mass_kg
            );
            line!(
                o,
                "    primary: {}: f_p = {:.4} Hz, ζ_p = {:.4} (Eq. 31, against m_p + m_s)",
                stage_text(&t.primary),
                hz(r.primary_omega_rad_s),
                r.primary_damping_ratio
            );
            line!(
                o,
                "    secondary: k_s = {:.4e} N/m, c_s = {:.4e} N·s/m: f_s = {:.4} Hz, ζ_s = {:.4} (against m_s)",
                t.secondary_stiffness_n_per_m,
                t.secondary_damping_ns_per_m,
                hz(r.secondary_omega_rad_s),
                r.secondary_damping_ratio
            );
        }
    }
}

/// A levitation stage in words: its model and every parameter it has (`Levitation::keys`).
fn stage_text(l: &crate::physics::vehicle::Levitation) -> String {
    let keys: Vec<String> = l
        .keys()
        .iter()
        .map(|(k, v)| format!("{} = {v:.4e}", k.trim_start_matches("levitation.")))
        .collect();
    format!("{} stage, {}", l.model_name(), keys.join(", "))
}

fn design_lines(o: &mut String, spec: &DesignSpec) {
    let s = &spec.problem.statement;
    let kmh = |speeds: &[f64]| -> String {
        speeds
            .iter()
            .map(|v| format!("{:.0}", m_s_to_kmh(*v)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let objective = match &s.objective {
        Objective::MinimizeQuantity(q) => format!(
            "minimize {q} in case \"{}\" over {} km/h",
            s.cases[s.objective_case].name,
            kmh(s.speeds(s.objective_case))
        ),
        Objective::MinimizeVariable(j) => format!("minimize {}", s.variables[*j].key),
        Objective::MaximizeVariable(j) => format!("maximize {}", s.variables[*j].key),
    };
    line!(
        o,
        "  design: {objective}, method {:?}, {} starts",
        spec.settings.method,
        spec.settings.starts
    );
    for (spec_case, case) in s.cases.iter().zip(spec.problem.evaluator.cases()) {
        let excitation = match &case.excitation {
            None => "the problem's own excitation".to_string(),
            Some(e) => {
                let mut parts = Vec::new();
                if let Some(i) = &e.irregularity {
                    parts.push(i.describe(spec.baseline.system.guideway.span_m()));
                }
                if let Some(r) = &e.roughness {
                    parts.push(r.describe());
                }
                if let Some(m) = &e.measured {
                    parts.push(m.describe());
                }
                if let Some(a) = &e.alignment {
                    parts.push(a.describe());
                }
                if parts.is_empty() {
                    "no excitation (a level, smooth line)".to_string()
                } else {
                    parts.join("; ")
                }
            }
        };
        line!(
            o,
            "    load case \"{}\": {} at {} km/h; {excitation}",
            spec_case.name,
            case.regime.name(),
            kmh(&spec_case.speeds_m_s)
        );
    }
    // Each row with where it comes from, so that the engineer can check it against its source.
    let from = |source: &Option<String>| match source {
        Some(text) => format!("\n      source: {text}"),
        None => "\n      source: none given".into(),
    };
    for v in &s.variables {
        line!(
            o,
            "    variable {} in [{}, {}], baseline {:.6}{}",
            v.key,
            v.min,
            v.max,
            v.baseline,
            from(&v.source)
        );
    }
    for c in &s.constraints {
        line!(
            o,
            "    constraint {} <= {} ({}) in case \"{}\" at every speed, to {} % of the limit{}",
            c.quantity,
            c.shown_as,
            c.quantity.unit(),
            s.cases[c.case].name,
            100.0 * LIMIT_TOLERANCE,
            from(&c.source)
        );
    }
    for row in &s.linear {
        let terms: Vec<String> = row
            .terms
            .iter()
            .map(|(j, a)| format!("{a} · {}", s.variables[*j].key))
            .collect();
        line!(
            o,
            "    linear row {} <= {}, exactly{}",
            terms.join(" + "),
            row.max,
            from(&row.source)
        );
    }
}
