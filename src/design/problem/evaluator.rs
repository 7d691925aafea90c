//! Evaluating designs: the system of a design from the factory, each load case at its speeds on
//! time grids fixed for the whole study, and the independent dense-grid re-check on the
//! adaptive grid.

use std::sync::Arc;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::log::{CaseValues, Record};
use super::statement::{Constraint, Variable};
use crate::design::status::LimitVerdict;
use crate::physics::System;
use crate::physics::crossing::{ContactVelocity, Coupling, Resolution};
use crate::physics::excitation::{Alignment, Irregularity, MeasuredProfile, Roughness};
use crate::physics::regime::{Analysis, time_steps};
use crate::study::{CaseResult, Quantity, Regime, Study};
use crate::units::m_s_to_kmh;

/// Builds the physical system of a design (variables in physical units).
pub type SystemFactory = Box<dyn Fn(&[f64]) -> crate::Result<System> + Send + Sync>;

/// What a load case runs on: its own excitation, which replaces the design's.
#[derive(Clone, Debug, Default)]
pub struct Excitation {
    /// A per-span irregularity.
    pub irregularity: Option<Arc<dyn Irregularity>>,
    /// Random roughness.
    pub roughness: Option<Roughness>,
    /// A measured profile.
    pub measured: Option<Arc<MeasuredProfile>>,
    /// Vertical curves.
    pub alignment: Option<Alignment>,
}

impl Excitation {
    /// The system with this excitation in place of its own.
    pub fn apply(&self, mut system: System) -> System {
        system.irregularity = self.irregularity.clone();
        system.roughness = self.roughness;
        system.measured = self.measured.clone();
        system.alignment = self.alignment.clone();
        system
    }
}

/// A load case: a regime at its speeds, on the design's excitation or on its own.
#[derive(Clone, Debug)]
pub struct LoadCase {
    /// How it is analysed.
    pub regime: Regime,
    /// Its speeds, m/s.
    pub speeds_m_s: Vec<f64>,
    /// Its own excitation (exactly what it names); `None` keeps the design's (the baseline
    /// case).
    pub excitation: Option<Excitation>,
}

impl LoadCase {
    /// The design's system as this case runs it.
    fn system(&self, design: System) -> System {
        match &self.excitation {
            Some(e) => e.apply(design),
            None => design,
        }
    }
}

/// One case of a dense re-check: the system, the speeds and their results.
type DenseRun = (System, Vec<f64>, Vec<CaseResult>);

/// Evaluates designs in their load cases.
pub struct Evaluator {
    factory: SystemFactory,
    cases: Vec<LoadCase>,
    coupling: Coupling,
    contact_velocity: ContactVelocity,
    /// Per case, fixed time steps per unit for each of its speeds.
    steps: Vec<Vec<usize>>,
}

/// The verdict of the dense re-evaluation of a design.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeasibilityCheck {
    /// The speeds of the re-check, km/h (of the baseline case's; a line case is re-run at its
    /// own speeds).
    pub speeds_kmh: Vec<f64>,
    /// Whether every constraint holds (to `LIMIT_TOLERANCE`) at every one of them.
    pub feasible: bool,
    /// Per constraint: its worst value on the dense grid.
    pub worst: Vec<WorstValue>,
}

/// A limited quantity's worst value on the dense grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorstValue {
    /// The quantity.
    pub quantity: Quantity,
    /// Its load case.
    pub case: usize,
    /// Its worst value.
    pub value: f64,
    /// Where, km/h.
    pub speed_kmh: f64,
    /// Its limit.
    pub limit: f64,
    /// How the value stands against the limit.
    pub verdict: LimitVerdict,
}

impl Evaluator {
    /// Fixes the time grids: each (case, speed) gets the largest step count that the baseline,
    /// each variable alone at its bounds, and all variables at their lower and at their upper
    /// bounds need, so that the responses are smooth in the variables and finite differences
    /// are meaningful.
    pub fn new(
        factory: SystemFactory,
        variables: &[Variable],
        cases: Vec<LoadCase>,
        coupling: Coupling,
        contact_velocity: ContactVelocity,
    ) -> crate::Result<Self> {
        let base: Vec<f64> = variables.iter().map(|v| v.baseline).collect();
        let mut corners = vec![base.clone()];
        corners.push(variables.iter().map(|v| v.min).collect());
        corners.push(variables.iter().map(|v| v.max).collect());
        for (j, v) in variables.iter().enumerate() {
            for x in [v.min, v.max] {
                let mut c = base.clone();
                c[j] = x;
                corners.push(c);
            }
        }
        let analysis = Analysis {
            coupling,
            contact_velocity,
            ..Analysis::default()
        };
        let mut steps: Vec<Vec<usize>> =
            cases.iter().map(|c| vec![0; c.speeds_m_s.len()]).collect();
        for c in &corners {
            let design = factory(c)?;
            for (case, s) in cases.iter().zip(&mut steps) {
                let system = case.system(design.clone());
                for (i, v) in case.speeds_m_s.iter().enumerate() {
                    s[i] = s[i].max(time_steps(&system, *v, &analysis)?);
                }
            }
        }
        Ok(Evaluator {
            factory,
            cases,
            coupling,
            contact_velocity,
            steps,
        })
    }

    /// The system of a design (physical values), on its own excitation.
    pub fn system(&self, x: &[f64]) -> crate::Result<System> {
        (self.factory)(x)
    }

    /// The system of a design as load case `case` runs it.
    pub fn case_system(&self, x: &[f64], case: usize) -> crate::Result<System> {
        Ok(self.cases[case].system((self.factory)(x)?))
    }

    /// The load cases.
    pub fn cases(&self) -> &[LoadCase] {
        &self.cases
    }

    /// The coupling the design is evaluated with.
    pub fn coupling(&self) -> Coupling {
        self.coupling
    }

    /// Load case `case` of design `x` at `speed_m_s` with its histories and records, on the
    /// adaptive grid of `resolution` with the contact velocity `cv`: what a report shows of
    /// it in time (its system too).
    pub fn case_in_time(
        &self,
        x: &[f64],
        case: usize,
        speed_m_s: f64,
        (cv, resolution): (ContactVelocity, Resolution),
    ) -> crate::Result<(System, CaseResult)> {
        let system = self.case_system(x, case)?;
        let study = Study {
            name: String::new(),
            system: system.clone(),
            couplings: vec![self.coupling],
            regime: self.cases[case].regime,
            contact_velocity: cv,
            resolution,
            speeds_m_s: vec![speed_m_s],
            time_histories: true,
            report_speed_m_s: speed_m_s,
            speed_ratio_axis: false,
        };
        let coupling = system.guideway.is_flexible().then_some(self.coupling);
        let r = study.run_case(coupling, speed_m_s)?;
        Ok((system, r))
    }

    /// One case of a design at one speed: a study of that speed alone, on a fixed grid
    /// (`steps`) or the adaptive one.
    fn run(
        &self,
        system: &System,
        regime: Regime,
        speed_m_s: f64,
        steps: Option<usize>,
    ) -> crate::Result<CaseResult> {
        let coupleable = system.guideway.is_flexible() && system.vehicle.has_suspension();
        let study = Study {
            name: String::new(),
            system: system.clone(),
            couplings: vec![self.coupling],
            regime,
            contact_velocity: self.contact_velocity,
            resolution: Resolution {
                steps_per_unit: steps,
                ..Resolution::default()
            },
            speeds_m_s: vec![speed_m_s],
            time_histories: false,
            report_speed_m_s: speed_m_s,
            speed_ratio_axis: false,
        };
        study.run_case(coupleable.then_some(self.coupling), speed_m_s)
    }

    /// The quantities of a design in every case that needs some, at its speeds, on the fixed
    /// grids. `quantities[c]` are case c's.
    pub fn evaluate(&self, x: &[f64], quantities: &[Vec<Quantity>]) -> crate::Result<Record> {
        let start = std::time::Instant::now();
        let design = (self.factory)(x)?;
        let systems: Vec<System> = self
            .cases
            .iter()
            .map(|c| c.system(design.clone()))
            .collect();
        let tasks: Vec<(usize, usize)> = self
            .cases
            .iter()
            .enumerate()
            .filter(|(c, _)| !quantities[*c].is_empty())
            .flat_map(|(c, case)| (0..case.speeds_m_s.len()).map(move |i| (c, i)))
            .collect();
        let results: Vec<CaseResult> = tasks
            .par_iter()
            .map(|&(c, i)| {
                let case = &self.cases[c];
                self.run(
                    &systems[c],
                    case.regime,
                    case.speeds_m_s[i],
                    Some(self.steps[c][i]),
                )
            })
            .collect::<crate::Result<_>>()?;
        let mut cases: Vec<CaseValues> = vec![CaseValues::new(); self.cases.len()];
        for (&(c, _), r) in tasks.iter().zip(&results) {
            for &q in &quantities[c] {
                let v = q.value(&r.view(&systems[c])).unwrap_or(f64::NAN);
                cases[c].entry(q).or_default().push(v);
            }
        }
        Ok(Record {
            variables: x.to_vec(),
            cases,
            seconds: start.elapsed().as_secs_f64(),
        })
    }

    /// The speeds of the dense re-check of a case: `points` speeds spanning its envelope plus
    /// its own; a line case's own speeds only (each is a set of realisations of a long run).
    fn dense_speeds(&self, case: usize, points: usize) -> Vec<f64> {
        let c = &self.cases[case];
        if matches!(c.regime, Regime::Line { .. }) || c.speeds_m_s.len() < 2 {
            return c.speeds_m_s.clone();
        }
        let (lo, hi) = c
            .speeds_m_s
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
        (0..points)
            .map(|i| lo + (hi - lo) * i as f64 / (points.max(2) - 1) as f64)
            .chain(c.speeds_m_s.iter().copied())
            .collect()
    }

    /// Re-evaluates a design, independent of the optimisation's fixed grid: every constrained
    /// case at `points` speeds spanning its envelope (plus its own speeds), on the default
    /// adaptive time grid.
    pub fn dense_check(
        &self,
        x: &[f64],
        constraints: &[Constraint],
        points: usize,
    ) -> crate::Result<FeasibilityCheck> {
        let design = self.system(x)?;
        let mut used: Vec<usize> = constraints.iter().map(|c| c.case).collect();
        used.sort();
        used.dedup();
        let mut per_case: Vec<Option<DenseRun>> = (0..self.cases.len()).map(|_| None).collect();
        for &c in &used {
            let system = self.cases[c].system(design.clone());
            let speeds = self.dense_speeds(c, points);
            let results: Vec<CaseResult> = speeds
                .par_iter()
                .map(|v| self.run(&system, self.cases[c].regime, *v, None))
                .collect::<crate::Result<_>>()?;
            per_case[c] = Some((system, speeds, results));
        }
        let mut feasible = true;
        let mut worst = Vec::new();
        for con in constraints {
            let (system, speeds, results) = per_case[con.case].as_ref().expect("run above");
            let (mut w, mut at) = (f64::NEG_INFINITY, 0.0);
            for (r, v) in results.iter().zip(speeds) {
                let q = con.quantity.value(&r.view(system)).unwrap_or(f64::NAN);
                // A NaN quantity counts as the worst (and so as infeasible).
                if q.is_nan() || q > w {
                    (w, at) = (q, *v);
                }
            }
            let verdict = LimitVerdict::of(w, con.max);
            feasible &= verdict.holds();
            worst.push(WorstValue {
                quantity: con.quantity,
                case: con.case,
                value: w,
                speed_kmh: m_s_to_kmh(at),
                limit: con.max,
                verdict,
            });
        }
        let speeds_kmh = per_case
            .first()
            .and_then(|c| c.as_ref())
            .or_else(|| per_case.iter().flatten().next())
            .map(|(_, s, _)| s.iter().map(|v| m_s_to_kmh(*v)).collect())
            .unwrap_or_default();
        Ok(FeasibilityCheck {
            speeds_kmh,
            feasible,
            worst,
        })
    }
}
