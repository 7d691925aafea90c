//! A study back to a problem file, in canonical physical form: every key the reader would
//! take to build the same study (stiffnesses and dampings in N/m and N·s/m, speeds in m/s),
//! so that writing and reading again gives the same study to the bit.

use toml::{Table, Value};

use crate::physics::crossing::{ContactVelocity, Coupling, Integrator};
use crate::physics::excitation::{
    Alignment, CurveKind, GERMAN_HIGH_A, GERMAN_LOW_A, Roughness, Spectrum,
};
use crate::physics::guideway::{Guideway, Layout, SpanChain};
use crate::physics::vehicle::Levitation;
use crate::physics::vehicle::Vehicle;
use crate::study::{Regime, Study};
use crate::units::m_s_to_kmh;

fn float(x: f64) -> Value {
    Value::Float(x)
}

fn text(s: &str) -> Value {
    Value::String(s.to_string())
}

/// The study as a problem file (without a `[design]` table). What no key describes is refused:
/// an irregularity other than the report's sine, a German spectrum at another level than the
/// published two, a measured profile (its CSV is not kept).
pub fn to_toml(study: &Study) -> Result<String, String> {
    let mut root = Table::new();
    root.insert("name".into(), text(&study.name));
    root.insert("guideway".into(), Value::Table(guideway(study)));
    root.insert(
        "vehicle".into(),
        Value::Table(vehicle(&study.system.vehicle)),
    );
    if let Some(irr) = &study.system.irregularity {
        let sine = irr
            .as_sine()
            .ok_or_else(|| format!("no problem-file key describes the irregularity {irr:?}"))?;
        let mut t = Table::new();
        t.insert("kind".into(), text("sine"));
        t.insert("depth_m".into(), float(sine.depth_m));
        t.insert("length_ratio".into(), float(sine.length_ratio));
        root.insert("irregularity".into(), Value::Table(t));
    }
    if let Some(r) = &study.system.roughness {
        root.insert("irregularity".into(), Value::Table(roughness(r)?));
    }
    if study.system.measured.is_some() {
        return Err(
            "a measured profile is read from its CSV file, which the study does not keep: \
                    no problem-file key describes it"
                .into(),
        );
    }
    if let Some(a) = &study.system.alignment {
        root.insert("alignment".into(), Value::Table(alignment(a)));
    }
    root.insert("analysis".into(), Value::Table(analysis(study)));
    Ok(toml::to_string(&root).expect("a table serialises"))
}

fn roughness(r: &Roughness) -> Result<Table, String> {
    let mut t = Table::new();
    t.insert("kind".into(), text("psd"));
    match r.spectrum {
        Spectrum::German { a } if a == GERMAN_LOW_A => {
            t.insert("spectrum".into(), text("german-low"));
        }
        Spectrum::German { a } if a == GERMAN_HIGH_A => {
            t.insert("spectrum".into(), text("german-high"));
        }
        Spectrum::German { a } => {
            return Err(format!(
                "the German spectrum with A = {a} m·rad: only the published low and high \
                 levels have keys"
            ));
        }
        Spectrum::PowerLaw {
            coefficient,
            exponent,
        } => {
            t.insert("spectrum".into(), text("power-law"));
            t.insert("coefficient".into(), float(coefficient));
            t.insert("exponent".into(), float(exponent));
        }
    }
    t.insert("wavelength_min_m".into(), float(r.wavelength_min_m));
    t.insert("wavelength_max_m".into(), float(r.wavelength_max_m));
    t.insert("seed".into(), Value::Integer(r.seed as i64));
    t.insert("realisations".into(), Value::Integer(r.realisations as i64));
    Ok(t)
}

fn alignment(a: &Alignment) -> Table {
    let curves = a
        .curves
        .iter()
        .map(|c| {
            let mut t = Table::new();
            t.insert("start_m".into(), float(c.start_m));
            t.insert("length_m".into(), float(c.length_m));
            t.insert("radius_m".into(), float(c.radius_m));
            let kind = match c.kind {
                CurveKind::Sag => "sag",
                CurveKind::Crest => "crest",
            };
            t.insert("kind".into(), text(kind));
            Value::Table(t)
        })
        .collect();
    let mut t = Table::new();
    t.insert("curve".into(), Value::Array(curves));
    t
}

fn guideway(study: &Study) -> Table {
    let mut t = Table::new();
    let g = match &study.system.guideway {
        Guideway::Beam(b) => b,
        Guideway::Rigid(r) => {
            t.insert("layout".into(), text("rigid"));
            t.insert("span_m".into(), float(r.span_m));
            return t;
        }
        Guideway::Chain(c) => return chain(c),
    };
    let layout = match g.layout {
        Layout::SingleSpan => "single-span",
        Layout::TwoSpan => "two-span",
    };
    t.insert("layout".into(), text(layout));
    t.insert("span_m".into(), float(g.span_m));
    t.insert("mass_kg_per_m".into(), float(g.mass_kg_per_m));
    t.insert(
        "bending_stiffness_N_m2".into(),
        float(g.bending_stiffness_n_m2),
    );
    t.insert("damping_ratio".into(), float(g.damping_ratio));
    t.insert("modes".into(), Value::Integer(g.modes as i64));
    t
}

/// A span chain: per-span lists as one value where every span has the same.
fn chain(c: &SpanChain) -> Table {
    let mut t = Table::new();
    let list = |v: &[f64]| -> Value {
        if v.iter().all(|x| *x == v[0]) {
            float(v[0])
        } else {
            Value::Array(v.iter().map(|x| float(*x)).collect())
        }
    };
    t.insert("layout".into(), text("spans"));
    t.insert(
        "spans_m".into(),
        Value::Array(c.spans_m.iter().map(|x| float(*x)).collect()),
    );
    t.insert("continuous".into(), Value::Boolean(c.continuous));
    if let Some(k) = c.bearing_stiffness_n_per_m {
        t.insert("bearing_stiffness_N_per_m".into(), float(k));
    }
    t.insert(
        "bending_stiffness_N_m2".into(),
        list(&c.bending_stiffness_n_m2),
    );
    t.insert("mass_kg_per_m".into(), list(&c.mass_kg_per_m));
    t.insert("damping_ratio".into(), float(c.damping_ratio));
    t.insert("modes".into(), Value::Integer(c.modes as i64));
    t.insert(
        "elements_per_span".into(),
        Value::Integer(c.elements_per_span as i64),
    );
    t
}

fn vehicle(v: &Vehicle) -> Table {
    let mut t = Table::new();
    match v {
        Vehicle::MovingForce(f) => {
            t.insert("model".into(), text("moving-force"));
            t.insert("force_N".into(), float(f.force_n));
            if f.pulsating_ratio != 0.0 || f.pulsating_frequency_rad_s != 0.0 {
                t.insert("pulsating_ratio".into(), float(f.pulsating_ratio));
                t.insert(
                    "pulsating_frequency_rad_s".into(),
                    float(f.pulsating_frequency_rad_s),
                );
            }
        }
        Vehicle::ForceTrain(f) => {
            t.insert("model".into(), text("moving-force"));
            t.insert(
                "forces_N".into(),
                Value::Array(f.forces_n.iter().map(|x| float(*x)).collect()),
            );
            t.insert(
                "offsets_m".into(),
                Value::Array(f.offsets_m.iter().map(|x| float(*x)).collect()),
            );
            if f.load_length_m != 0.0 {
                t.insert("load_length_m".into(), float(f.load_length_m));
            }
        }
        Vehicle::SprungMass(s) => {
            t.insert("model".into(), text("sprung-mass"));
            t.insert("mass_kg".into(), float(s.mass_kg));
            t.insert("stiffness_N_per_m".into(), float(s.stiffness_n_per_m));
            t.insert("damping_Ns_per_m".into(), float(s.damping_ns_per_m));
        }
        Vehicle::TwoStage(v) => {
            t.insert("model".into(), text("two-stage"));
            t.insert("primary_mass_kg".into(), float(v.primary_mass_kg));
            t.insert("secondary_mass_kg".into(), float(v.secondary_mass_kg));
            stage(&mut t, &v.primary);
            t.insert(
                "secondary_stiffness_N_per_m".into(),
                float(v.secondary_stiffness_n_per_m),
            );
            t.insert(
                "secondary_damping_Ns_per_m".into(),
                float(v.secondary_damping_ns_per_m),
            );
        }
        Vehicle::MaglevTrain(m) => maglev_train(&mut t, m),
    }
    t
}

/// A maglev train in the stiffness form, with its frames' and supports' positions.
fn maglev_train(t: &mut Table, m: &crate::physics::vehicle::MaglevTrain) {
    let list = |xs: &[f64]| Value::Array(xs.iter().map(|x| float(*x)).collect());
    t.insert("model".into(), text("maglev-train"));
    t.insert("cars".into(), Value::Integer(m.cars as i64));
    t.insert("car_length_m".into(), float(m.car_length_m));
    t.insert(
        "frames_per_car".into(),
        Value::Integer(m.frames_per_car() as i64),
    );
    t.insert("frame_positions_m".into(), list(&m.frame_positions_m));
    t.insert(
        "secondary_positions_m".into(),
        list(&m.secondary_positions_m),
    );
    t.insert("magnet_length_m".into(), float(m.magnet_length_m));
    t.insert("frame_mass_kg".into(), float(m.frame_mass_kg));
    t.insert("cabin_mass_kg".into(), float(m.cabin_mass_kg));
    t.insert(
        "cabin_pitch_inertia_kg_m2".into(),
        float(m.cabin_pitch_inertia_kg_m2),
    );
    stage(t, &m.levitation);
    for (k, v) in [
        ("secondary_stiffness_N_per_m", m.secondary_stiffness_n_per_m),
        ("secondary_damping_Ns_per_m", m.secondary_damping_ns_per_m),
    ] {
        t.insert(k.into(), float(v));
    }
}

/// A levitation stage's keys (`Levitation::keys`): a passive one's in `[vehicle]`, any other's
/// in `[vehicle.levitation]` with its model.
fn stage(t: &mut Table, l: &Levitation) {
    for (k, v) in l.keys() {
        match k.split_once('.') {
            Some((sub, key)) => {
                let entry = t
                    .entry(sub.to_string())
                    .or_insert_with(|| Value::Table(Table::new()));
                if let Value::Table(sub) = entry {
                    sub.insert("model".into(), text(l.model_name()));
                    sub.insert(key.into(), float(v));
                }
            }
            None => {
                t.insert(k.into(), float(v));
            }
        }
    }
}

fn analysis(study: &Study) -> Table {
    let mut t = Table::new();
    let coupling = match study.couplings.as_slice() {
        [Coupling::Coupled] => "coupled",
        [Coupling::Uncoupled] => "uncoupled",
        _ => "both",
    };
    // A rigid guideway takes no coupling (the reader refuses one).
    if study.system.guideway.is_flexible() {
        t.insert("coupling".into(), text(coupling));
    }
    match study.regime {
        Regime::Steady => {
            t.insert("regime".into(), text("steady"));
        }
        Regime::FromRest { units } => {
            t.insert("regime".into(), text("from-rest"));
            t.insert("units".into(), Value::Integer(units as i64));
        }
        Regime::Spectral => {
            t.insert("regime".into(), text("spectral"));
        }
        Regime::Line { units } => {
            t.insert("regime".into(), text("line"));
            if study.system.guideway.is_flexible() {
                t.insert("units".into(), Value::Integer(units as i64));
            } else {
                let pitch = study.system.guideway.unit_length_m();
                t.insert("line_length_m".into(), float(units as f64 * pitch));
            }
        }
    }
    let cv = match study.contact_velocity {
        ContactVelocity::Total => "total",
        ContactVelocity::Report => "report",
    };
    t.insert("contact_velocity".into(), text(cv));
    t.insert(
        "speeds_m_s".into(),
        Value::Array(study.speeds_m_s.iter().map(|v| float(*v)).collect()),
    );
    t.insert(
        "report_speed_kmh".into(),
        float(m_s_to_kmh(study.report_speed_m_s)),
    );
    t.insert(
        "time_histories".into(),
        Value::Boolean(study.time_histories),
    );
    t.insert("max_omega_dt".into(), float(study.resolution.max_omega_dt));
    // A maglev train has no choice of integrator (its reader refuses the key).
    if !matches!(study.system.vehicle, Vehicle::MaglevTrain(_)) {
        let integrator = match study.resolution.integrator {
            Integrator::Exponential => "exponential",
            Integrator::RungeKutta4 => "rk4",
        };
        t.insert("integrator".into(), text(integrator));
    }
    let axis = if study.speed_ratio_axis {
        "ratio"
    } else {
        "kmh"
    };
    t.insert("speed_axis".into(), text(axis));
    t
}
