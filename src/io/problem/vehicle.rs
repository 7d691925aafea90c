//! The `[vehicle]` table: a moving force, a train of forces, a sprung mass, the two-stage
//! vehicle or a distributed-magnet train, each in its own keys (docs/problem-format.md).

use super::as_key_error;
use crate::io::reader::{ProblemError, Reader, show};
use crate::io::schema::{
    FORCE_KEYS, LEVITATION_MODELS, MAGLEV_ONLY_KEYS, MAXWELL_KEYS, PRIMARY_STAGE_KEYS,
    SINGLE_FORCE_KEYS, SPRUNG_KEYS, TWO_STAGE_KEYS, TWO_STAGE_MASS_KEYS,
};
use crate::physics::guideway::Guideway;
use crate::physics::vehicle::{
    ForceTrain, Levitation, MAX_CARS, MAX_FRAMES_PER_CAR, MaglevTrain, Maxwell, MovingForce,
    Passive, SprungMass, TwoStage, Vehicle, spring_damping, spring_stiffness,
};

pub(super) fn read_vehicle(
    v: &Reader<'_>,
    model: &str,
    g: &Guideway,
) -> Result<Vehicle, ProblemError> {
    let other = |m: &str| format!("not a key of model \"{model}\" (it belongs to \"{m}\")");
    if model != "maglev-train" {
        v.forbid(MAGLEV_ONLY_KEYS, &other("maglev-train"))?;
    }
    match model {
        "two-stage" => {
            v.forbid(SPRUNG_KEYS, &other("sprung-mass"))?;
            v.forbid(FORCE_KEYS, &other("moving-force"))?;
            read_two_stage(v)
        }
        "sprung-mass" => {
            v.forbid(TWO_STAGE_KEYS, &other("two-stage"))?;
            v.forbid(FORCE_KEYS, &other("moving-force"))?;
            read_sprung_mass(v)
        }
        "maglev-train" => {
            v.forbid(SPRUNG_KEYS, &other("sprung-mass"))?;
            v.forbid(FORCE_KEYS, &other("moving-force"))?;
            v.forbid(
                TWO_STAGE_MASS_KEYS,
                "not a key of model \"maglev-train\": its masses are frame_mass_kg and \
                 cabin_mass_kg",
            )?;
            read_maglev_train(v)
        }
        _ => {
            v.forbid(TWO_STAGE_KEYS, &other("two-stage"))?;
            v.forbid(SPRUNG_KEYS, &other("sprung-mass"))?;
            read_moving_force(v, g)
        }
    }
}

pub(super) fn read_two_stage(v: &Reader<'_>) -> Result<Vehicle, ProblemError> {
    let mp = v
        .positive("primary_mass_kg")?
        .ok_or_else(|| v.missing("primary_mass_kg", "m_p, kg"))?;
    let ms = v
        .positive("secondary_mass_kg")?
        .ok_or_else(|| v.missing("secondary_mass_kg", "m_s, kg"))?;
    // Eq. 31: ω_p² = k_p/(m_p+m_s), ζ_p = c_p/(2(m_p+m_s)ω_p); ω_s² = k_s/m_s, ζ_s = c_s/(2 m_s ω_s).
    let primary = read_levitation(v, mp + ms)?;
    let [ks, cs] = spring(v, "secondary", ms)?;
    Ok(Vehicle::TwoStage(TwoStage {
        primary_mass_kg: mp,
        secondary_mass_kg: ms,
        primary,
        secondary_stiffness_n_per_m: ks,
        secondary_damping_ns_per_m: cs,
    }))
}

/// The levitation stage: `[vehicle.levitation]`'s `model` ("passive" without the table), a
/// passive stage from the vehicle's `primary_*` keys against the mass it carries, any other
/// from the table's own keys (and then no `primary_*` key).
pub(super) fn read_levitation(v: &Reader<'_>, carried_kg: f64) -> Result<Levitation, ProblemError> {
    let table = v.sub("levitation")?;
    let model = match &table {
        Some(t) => {
            t.check_keys("vehicle.levitation")?;
            t.choice("model", LEVITATION_MODELS)?
                .unwrap_or_else(|| "passive".into())
        }
        None => "passive".into(),
    };
    let (model, t) = match (model.as_str(), table) {
        ("passive", t) => {
            if let Some(t) = t {
                t.forbid(MAXWELL_KEYS, "not a key of levitation model \"passive\", whose spring and damper are the vehicle's primary_* keys")?;
            }
            let [k, c] = spring(v, "primary", carried_kg)?;
            return Ok(Levitation::Passive(Passive {
                stiffness_n_per_m: k,
                damping_ns_per_m: c,
            }));
        }
        (m, Some(t)) => (m.to_string(), t),
        (_, None) => unreachable!("a model other than passive comes from the table"),
    };
    v.forbid(
        PRIMARY_STAGE_KEYS,
        &format!(
            "not a key with levitation model \"{model}\": its stage is given by the keys of \
             [vehicle.levitation]"
        ),
    )?;
    let need = |k: &str, what: &str| t.positive(k)?.ok_or_else(|| t.missing(k, what));
    let stage = Levitation::Maxwell(Maxwell {
        parallel_stiffness_n_per_m: need(
            "parallel_stiffness_N_per_m",
            "k_∞, the spring in parallel with the arm, N/m",
        )?,
        series_stiffness_n_per_m: need("series_stiffness_N_per_m", "k_m, the arm's spring, N/m")?,
        series_damping_ns_per_m: need("series_damping_Ns_per_m", "c_m, the arm's damper, N·s/m")?,
    });
    stage
        .validate()
        .map_err(|e| as_key_error(v, e, "levitation.model", &format!("\"{model}\"")))?;
    Ok(stage)
}

/// A distributed-magnet train (docs/problem-format.md): its cars, frames and magnets, and the
/// two suspensions in either form, per frame against its share of the car (primary) and per
/// support against the cabin's share (secondary), as the two-stage model defines them.
pub(super) fn read_maglev_train(v: &Reader<'_>) -> Result<Vehicle, ProblemError> {
    let need = |k: &str, what: &str| v.missing(k, what);
    let cars = v
        .integer("cars", 1, MAX_CARS as i64)?
        .ok_or_else(|| need("cars", "the number of cars (sections)"))?;
    let car_length = v
        .positive("car_length_m")?
        .ok_or_else(|| need("car_length_m", "each car's length, m"))?;
    let frames = v
        .integer("frames_per_car", 1, MAX_FRAMES_PER_CAR as i64)?
        .ok_or_else(|| need("frames_per_car", "the levitation frames of one car"))?;
    let positions = |k: &str| -> Result<Vec<f64>, ProblemError> {
        match nonnegative_list(v, k)? {
            Some(xs) if xs.len() != frames => Err(v.invalid(
                k,
                format!("{} positions", xs.len()),
                &format!("one position a frame ({frames} here, as frames_per_car)"),
            )),
            Some(xs) => Ok(xs),
            None => Ok(MaglevTrain::evenly_spaced(car_length, frames)),
        }
    };
    let frame_positions_m = positions("frame_positions_m")?;
    let secondary_positions_m = if v.has("secondary_positions_m") {
        positions("secondary_positions_m")?
    } else {
        frame_positions_m.clone()
    };
    let magnet_length_m = match v.number("magnet_length_m")? {
        Some(x) if !(x.is_finite() && x >= 0.0) => {
            return Err(v.invalid("magnet_length_m", x, "a finite length >= 0 (0: a point)"));
        }
        Some(x) => x,
        None => {
            return Err(need(
                "magnet_length_m",
                "each frame's magnet length, m (0: a point force)",
            ));
        }
    };
    let mf = v
        .positive("frame_mass_kg")?
        .ok_or_else(|| need("frame_mass_kg", "one levitation frame with its magnets, kg"))?;
    let mc = v
        .positive("cabin_mass_kg")?
        .ok_or_else(|| need("cabin_mass_kg", "one car's cabin (body), kg"))?;
    let inertia = v.positive("cabin_pitch_inertia_kg_m2")?.ok_or_else(|| {
        need(
            "cabin_pitch_inertia_kg_m2",
            "the cabin's pitch inertia about its centre, kg·m²",
        )
    })?;
    // Eq. 31 frame by frame: the primary against the frame's share of the car, the secondary
    // against the cabin's share of one support.
    let share = mf + mc / frames as f64;
    let cabin_share = mc / frames as f64;
    let levitation = read_levitation(v, share)?;
    let [ks, cs] = spring(v, "secondary", cabin_share)?;
    let train = MaglevTrain {
        cars,
        car_length_m: car_length,
        frame_positions_m,
        secondary_positions_m,
        magnet_length_m,
        frame_mass_kg: mf,
        cabin_mass_kg: mc,
        cabin_pitch_inertia_kg_m2: inertia,
        levitation,
        secondary_stiffness_n_per_m: ks,
        secondary_damping_ns_per_m: cs,
    };
    train
        .validate()
        .map_err(|e| as_key_error(v, e, "model", "\"maglev-train\""))?;
    Ok(Vehicle::MaglevTrain(train))
}

pub(super) fn read_sprung_mass(v: &Reader<'_>) -> Result<Vehicle, ProblemError> {
    let m = v
        .positive("mass_kg")?
        .ok_or_else(|| v.missing("mass_kg", "the sprung mass, kg"))?;
    let k = match v.exactly_one(&["stiffness_N_per_m", "frequency_hz"], true, "the spring")? {
        Some(0) => v.positive("stiffness_N_per_m")?.unwrap_or(0.0),
        _ => m * (2.0 * std::f64::consts::PI * v.positive("frequency_hz")?.unwrap_or(0.0)).powi(2),
    };
    let c = match v.exactly_one(
        &["damping_Ns_per_m", "damping_ratio"],
        false,
        "the damper; none means undamped",
    )? {
        Some(0) => nonnegative(v, "damping_Ns_per_m")?,
        Some(_) => {
            2.0 * v
                .ratio("damping_ratio", 0.0, 1.0, " (ζ = c/(2 m ω))")?
                .unwrap_or(0.0)
                * (k * m).sqrt()
        }
        None => 0.0,
    };
    Ok(Vehicle::SprungMass(SprungMass {
        mass_kg: m,
        stiffness_n_per_m: k,
        damping_ns_per_m: c,
    }))
}

pub(super) fn read_moving_force(v: &Reader<'_>, g: &Guideway) -> Result<Vehicle, ProblemError> {
    if v.exactly_one(
        &["force_N", "forces_N"],
        true,
        "one force, or a train of forces",
    )? == Some(1)
    {
        return read_force_train(v);
    }
    v.forbid(
        &["offsets_m", "load_length_m"],
        "only with forces_N (a train of forces)",
    )?;
    let p0 = v
        .positive("force_N")?
        .ok_or_else(|| v.missing("force_N", "p0, N"))?;
    let ratio = match v.number("pulsating_ratio")? {
        Some(x) if !(x.is_finite() && x >= 0.0) => {
            return Err(v.invalid("pulsating_ratio", x, "a finite number >= 0 (p1/p0)"));
        }
        Some(x) => x,
        None => 0.0,
    };
    let forms = [
        "pulsating_frequency_ratio",
        "pulsating_frequency_hz",
        "pulsating_frequency_rad_s",
    ];
    let given = v.exactly_one(&forms, false, "the pulsation frequency")?;
    let omega = match given {
        Some(0) => {
            let w1 = g.first_omega_rad_s().ok_or_else(|| {
                v.invalid(
                    forms[0],
                    "given",
                    "a beam's ω_1 to refer to: use pulsating_frequency_hz",
                )
            })?;
            nonnegative(v, forms[0])? * w1
        }
        Some(1) => nonnegative(v, forms[1])? * 2.0 * std::f64::consts::PI,
        Some(_) => nonnegative(v, forms[2])?,
        None => 0.0,
    };
    if ratio > 0.0 && given.is_none() {
        return Err(v.missing(
            "pulsating_frequency_ratio",
            "a pulsating force needs its frequency (or pulsating_frequency_hz)",
        ));
    }
    Ok(Vehicle::MovingForce(MovingForce {
        force_n: p0,
        pulsating_ratio: ratio,
        pulsating_frequency_rad_s: omega,
    }))
}

/// A train of forces: `forces_N` and `offsets_m` (behind the first, 0 first), and optionally
/// `load_length_m`, each force spread over that length behind its position.
pub(super) fn read_force_train(v: &Reader<'_>) -> Result<Vehicle, ProblemError> {
    v.forbid(
        &SINGLE_FORCE_KEYS[1..],
        "not with forces_N: a train's forces are constant (a pulsating force is one force_N)",
    )?;
    let forces_n = v.positive_list("forces_N")?.unwrap_or_default();
    let offsets_m = nonnegative_list(v, "offsets_m")?.ok_or_else(|| {
        v.missing(
            "offsets_m",
            "each force's distance behind the first, m (0 first)",
        )
    })?;
    let train = ForceTrain {
        forces_n,
        offsets_m,
        load_length_m: match v.number("load_length_m")? {
            Some(x) if !(x.is_finite() && x >= 0.0) => {
                return Err(v.invalid(
                    "load_length_m",
                    x,
                    "a finite length >= 0 (0: point forces)",
                ));
            }
            Some(x) => x,
            None => 0.0,
        },
    };
    train
        .validate()
        .map_err(|e| as_key_error(v, e, "forces_N", "given"))?;
    Ok(Vehicle::ForceTrain(train))
}

/// A list of finite numbers ≥ 0 (each within the key's range).
pub(super) fn nonnegative_list(v: &Reader<'_>, k: &str) -> Result<Option<Vec<f64>>, ProblemError> {
    let Some(value) = v.table.get(k) else {
        return Ok(None);
    };
    let toml::Value::Array(items) = value else {
        return Err(v.invalid(k, show(value), "a list of numbers"));
    };
    items
        .iter()
        .map(|item| {
            let x = match item {
                toml::Value::Float(x) => *x,
                toml::Value::Integer(i) => *i as f64,
                other => return Err(v.invalid(k, show(other), "a list of finite numbers >= 0")),
            };
            if !(x.is_finite() && x >= 0.0) {
                return Err(v.invalid(k, x, "a list of finite numbers >= 0"));
            }
            v.in_range(k, x)?;
            Ok(x)
        })
        .collect::<Result<Vec<f64>, _>>()
        .map(Some)
}

pub(super) fn nonnegative(r: &Reader<'_>, k: &str) -> Result<f64, ProblemError> {
    match r.number(k)? {
        Some(x) if x.is_finite() && x >= 0.0 => Ok(x),
        Some(x) => Err(r.invalid(k, x, "a finite number >= 0")),
        None => Ok(0.0),
    }
}

/// A suspension stage's spring and damper [k, c] from `<stage>_stiffness_N_per_m` or
/// `<stage>_frequency_hz`, and `<stage>_damping_Ns_per_m` or `<stage>_damping_ratio`, against
/// the mass it carries (Eq. 31: `physics::vehicle::spring_stiffness`, `spring_damping`).
pub(super) fn spring(v: &Reader<'_>, stage: &str, mass: f64) -> Result<[f64; 2], ProblemError> {
    let keys = [
        format!("{stage}_stiffness_N_per_m"),
        format!("{stage}_frequency_hz"),
        format!("{stage}_damping_Ns_per_m"),
        format!("{stage}_damping_ratio"),
    ];
    let k = match v.exactly_one(&[&keys[0], &keys[1]], true, &format!("the {stage} spring"))? {
        Some(0) => v.positive(&keys[0])?.unwrap_or(0.0),
        _ => spring_stiffness(mass, v.positive(&keys[1])?.unwrap_or(0.0)),
    };
    let c = match v.exactly_one(&[&keys[2], &keys[3]], true, &format!("the {stage} damper"))? {
        Some(0) => nonnegative(v, &keys[2])?,
        _ => spring_damping(
            k,
            mass,
            v.ratio(&keys[3], 0.0, 1.0, " (a damping ratio; 1 is critical)")?
                .unwrap_or(0.0),
        ),
    };
    Ok([k, c])
}
