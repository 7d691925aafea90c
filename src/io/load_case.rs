//! `[[design.case]]`: the load cases of a design study, each a regime at its speeds with its
//! own excitation (exactly the irregularity and alignment it names, none if it names none).
//! Case 0 is the design's own operating case: the baseline problem at the design's speeds.

use toml::Value;

use super::excitation::{read_alignment, read_irregularity};
use super::problem::read_regime;
use super::reader::{ProblemError, Reader, show};
use super::schema::MAX_DESIGN_SPEEDS;
use crate::design::problem::{CaseSpec, Excitation, LoadCase};
use crate::physics::System;
use crate::study::{Regime, Study};
use crate::units::kmh_to_m_s;

/// A load case as read: what the statement, the evaluator and the checks need.
pub(crate) struct ReadCase {
    /// Its name and speeds.
    pub spec: CaseSpec,
    /// What it runs.
    pub case: LoadCase,
    /// The baseline design's system as the case runs it (to check which quantities exist).
    pub system: System,
}

/// The most load cases a design may have.
const MAX_CASES: usize = 16;

/// Case 0 and those of `design.case`. Case 0 analyses the baseline problem in its own regime
/// (the steady state for a steady or from-rest problem) at the design's speeds.
pub(crate) fn read_cases(
    d: &Reader<'_>,
    baseline: &Study,
    speeds_kmh: &[f64],
) -> Result<Vec<ReadCase>, ProblemError> {
    let regime = match baseline.regime {
        Regime::Steady | Regime::FromRest { .. } => Regime::Steady,
        other => other,
    };
    let speeds_m_s: Vec<f64> = speeds_kmh.iter().map(|v| kmh_to_m_s(*v)).collect();
    let mut cases = vec![ReadCase {
        spec: CaseSpec {
            name: "baseline".into(),
            speeds_m_s: speeds_m_s.clone(),
        },
        case: LoadCase {
            regime,
            speeds_m_s,
            excitation: None,
        },
        system: baseline.system.clone(),
    }];
    let list = match d.table.get("case") {
        None => return Ok(cases),
        Some(Value::Array(a)) if a.len() <= MAX_CASES => a,
        Some(v) => {
            return Err(d.invalid(
                "case",
                show(v),
                &format!("a list of at most {MAX_CASES} load cases [[design.case]]"),
            ));
        }
    };
    for (i, v) in list.iter().enumerate() {
        let Value::Table(t) = v else {
            return Err(d.invalid(&format!("case[{i}]"), show(v), "a table [[design.case]]"));
        };
        let r = Reader {
            file: d.file,
            path: format!("design.case[{i}]"),
            table: t,
        };
        let c = read_case(&r, baseline)?;
        if cases.iter().any(|k| k.spec.name == c.spec.name) {
            return Err(r.invalid(
                "name",
                format!("\"{}\"", c.spec.name),
                "a name no other case has (\"baseline\" is the design's own operating case)",
            ));
        }
        cases.push(c);
    }
    Ok(cases)
}

/// One `[[design.case]]`: name, regime (with units or line_length_m), speeds_kmh,
/// irregularity, alignment.
fn read_case(r: &Reader<'_>, baseline: &Study) -> Result<ReadCase, ProblemError> {
    r.check_keys("design.case")?;
    let name = r.string("name")?.ok_or_else(|| {
        r.missing(
            "name",
            "the case's name, which objectives and constraints give as `case`",
        )
    })?;
    let speeds_kmh = r
        .positive_list("speeds_kmh")?
        .ok_or_else(|| r.missing("speeds_kmh", "the case's speeds, km/h"))?;
    if speeds_kmh.len() > MAX_DESIGN_SPEEDS {
        return Err(r.invalid(
            "speeds_kmh",
            format!("a list of {} speeds", speeds_kmh.len()),
            &format!("at most {} speeds", MAX_DESIGN_SPEEDS),
        ));
    }
    // The case's excitation is exactly what it names.
    let mut system = Excitation::default().apply(baseline.system.clone());
    if let Some(irr) = r.sub("irregularity")? {
        irr.check_keys("irregularity")?;
        system = read_irregularity(&irr, system)?;
    }
    if let Some(al) = r.sub("alignment")? {
        system = system.with_alignment(read_alignment(&al)?);
    }
    let regime = read_regime(r, &system)?;
    system
        .validate()
        .map_err(|e| r.invalid("(case)", "", &e.to_string()))?;
    let speeds_m_s: Vec<f64> = speeds_kmh.iter().map(|v| kmh_to_m_s(*v)).collect();
    Ok(ReadCase {
        spec: CaseSpec {
            name,
            speeds_m_s: speeds_m_s.clone(),
        },
        case: LoadCase {
            regime,
            speeds_m_s,
            excitation: Some(Excitation {
                irregularity: system.irregularity.clone(),
                roughness: system.roughness,
                measured: system.measured.clone(),
                alignment: system.alignment.clone(),
            }),
        },
        system,
    })
}

/// The index of the case a constraint or the objective names (`case`, default the design's
/// own, 0).
pub(crate) fn case_index(r: &Reader<'_>, cases: &[ReadCase]) -> Result<usize, ProblemError> {
    match r.string("case")? {
        None => Ok(0),
        Some(name) => cases
            .iter()
            .position(|c| c.spec.name == name)
            .ok_or_else(|| {
                let names: Vec<String> = cases
                    .iter()
                    .map(|c| format!("\"{}\"", c.spec.name))
                    .collect();
                r.invalid(
                    "case",
                    format!("\"{name}\""),
                    &format!("one of the load cases: {}", names.join(", ")),
                )
            }),
    }
}
