//! The `[guideway]` table: a rigid guideway, the report's beam, or a chain of spans by finite
//! elements (docs/problem-format.md).

use crate::io::reader::{ProblemError, Reader, show};
use crate::io::schema::CHAIN_ONLY_KEYS;
use crate::physics::guideway::{
    Beam, Guideway, Layout, MAX_CHAIN_SPANS, MAX_ELEMENTS_PER_SPAN, Rigid, SpanChain,
};
use crate::units::G_M_S2;

/// A rigid guideway: no girder keys; `span_m`, optional, the joint pitch over which a
/// per-span profile repeats (and the unit of a steady state).
pub(super) fn read_rigid(g: &Reader<'_>) -> Result<Guideway, ProblemError> {
    g.forbid(
        crate::io::schema::GIRDER_KEYS,
        "not with layout = \"rigid\": a rigid guideway has no girder to describe",
    )?;
    Ok(Guideway::Rigid(Rigid {
        span_m: g.positive("span_m")?.unwrap_or(RIGID_JOINT_PITCH_M),
    }))
}

/// A rigid guideway's joint pitch when none is given: the standard Transrapid girder of
/// 24.768 m (../shared/notes/distributed-vehicles-and-ems.md §1.2).
pub const RIGID_JOINT_PITCH_M: f64 = 24.768;

/// A chain of spans by finite elements (`layout = "spans"`): `spans_m`, and per span (one
/// value for all, or a list as long as `spans_m`) EI and the mass or weight per metre.
pub(super) fn read_chain(g: &Reader<'_>, modes: usize) -> Result<SpanChain, ProblemError> {
    g.forbid(
        CHAIN_FORBIDS,
        "not with layout = \"spans\": give spans_m (the chain's span lengths) and \
         bending_stiffness_N_m2 (per span or one for all)",
    )?;
    let spans_m = g
        .positive_list("spans_m")?
        .ok_or_else(|| g.missing("spans_m", "the chain's span lengths, m, in order"))?;
    if spans_m.len() > MAX_CHAIN_SPANS {
        return Err(g.invalid(
            "spans_m",
            format!("{} spans", spans_m.len()),
            &format!("a list of 1 to {MAX_CHAIN_SPANS} span lengths"),
        ));
    }
    let n = spans_m.len();
    let mass_kg_per_m = match g.exactly_one(
        &["weight_kN_per_m", "mass_kg_per_m"],
        true,
        "the girders' weight or mass per metre, one value or one per span",
    )? {
        Some(0) => per_span(g, "weight_kN_per_m", n)?
            .iter()
            .map(|w| w * 1e3 / G_M_S2)
            .collect(),
        _ => per_span(g, "mass_kg_per_m", n)?,
    };
    let bending_stiffness_n_m2 = per_span(g, "bending_stiffness_N_m2", n)?;
    let damping_ratio = g
        .ratio("damping_ratio", 0.0, 1.0, " (modal damping ratio ζ_n)")?
        .ok_or_else(|| g.missing("damping_ratio", "ζ_n, every mode"))?;
    let chain = SpanChain {
        spans_m,
        continuous: g.boolean("continuous")?.unwrap_or(true),
        bearing_stiffness_n_per_m: g.positive("bearing_stiffness_N_per_m")?,
        bending_stiffness_n_m2,
        mass_kg_per_m,
        damping_ratio,
        modes,
        elements_per_span: g
            .integer("elements_per_span", 0, MAX_ELEMENTS_PER_SPAN as i64)?
            .unwrap_or(0),
    };
    let dofs = chain
        .degrees_of_freedom()
        .map_err(|e| g.invalid("spans_m", show(&g.table["spans_m"]), &e.to_string()))?;
    if modes > dofs {
        return Err(g.invalid(
            "modes",
            modes,
            &format!(
                "at most {dofs}, the degrees of freedom of this chain at {:?} elements a span \
                 (raise elements_per_span)",
                chain.elements()
            ),
        ));
    }
    Ok(chain)
}

/// The keys a chain does not take: one span's length and the first-frequency form of EI
/// (a chain's frequencies follow from its spans; `guideway_frequencies_hz` reports them).
pub(super) const CHAIN_FORBIDS: &[&str] = &["span_m", "first_frequency_hz"];

/// A per-span value: one number for every span, or a list with one per span.
pub(super) fn per_span(g: &Reader<'_>, k: &str, spans: usize) -> Result<Vec<f64>, ProblemError> {
    match g.table.get(k) {
        Some(toml::Value::Array(_)) => {
            let list = g.positive_list(k)?.unwrap_or_default();
            if list.len() != spans {
                return Err(g.invalid(
                    k,
                    format!("a list of {} values", list.len()),
                    &format!(
                        "one value for every span, or a list of {spans} (one per span of spans_m)"
                    ),
                ));
            }
            Ok(list)
        }
        Some(_) => Ok(vec![g.positive(k)?.unwrap_or(0.0); spans]),
        None => Err(g.missing(k, "one value for every span, or a list with one per span")),
    }
}

pub(super) fn read_beam(
    g: &Reader<'_>,
    layout: Layout,
    modes: usize,
) -> Result<Beam, ProblemError> {
    g.forbid(
        CHAIN_ONLY_KEYS,
        "only with layout = \"spans\" (a finite-element chain of spans)",
    )?;
    let span = g
        .positive("span_m")?
        .ok_or_else(|| g.missing("span_m", "one span's length L, m"))?;
    let mass = match g.exactly_one(
        &["weight_kN_per_m", "mass_kg_per_m"],
        true,
        "the beam's weight or mass per metre",
    )? {
        Some(0) => g.positive("weight_kN_per_m")?.unwrap_or(0.0) * 1e3 / G_M_S2,
        _ => g.positive("mass_kg_per_m")?.unwrap_or(0.0),
    };
    let zeta = g
        .ratio("damping_ratio", 0.0, 1.0, " (modal damping ratio ζ_n)")?
        .ok_or_else(|| g.missing("damping_ratio", "ζ_n, every mode"))?;
    let ei = match g.exactly_one(
        &["first_frequency_hz", "bending_stiffness_N_m2"],
        true,
        "the beam's stiffness",
    )? {
        Some(0) => {
            let f1 = g.positive("first_frequency_hz")?.unwrap_or(0.0);
            let c = 2.0 * std::f64::consts::PI * f1 * span * span
                / (std::f64::consts::PI * std::f64::consts::PI);
            mass * c * c
        }
        _ => g.positive("bending_stiffness_N_m2")?.unwrap_or(0.0),
    };
    Ok(Beam {
        layout,
        span_m: span,
        mass_kg_per_m: mass,
        bending_stiffness_n_m2: ei,
        damping_ratio: zeta,
        modes,
    })
}
