//! The maglev design problem: design variables (any physical parameter), an objective and
//! constraints over an operating speed envelope, as a smooth NLP.
//!
//! - Variables are scaled to [0, 1] by their bounds.
//! - Each constraint and the objective name a load case (a regime at its speeds, on the
//!   design's excitation or its own); the design's own operating case is case 0.
//! - Every constraint holds at every speed of its case: one smooth row per (constraint,
//!   speed), scaled by its limit, `q(x, v_i)/limit − 1 ≤ 0`. No non-smooth max over speeds.
//! - An objective that is a quantity (a maximum over the speeds) is put in epigraph form: an
//!   extra variable t (in units of the baseline value) with `q(x, v_i)/scale − t ≤ 0`.
//! - Each speed uses a fixed number of time steps during the optimisation (the largest the
//!   variable ranges need), so that the responses are smooth in the variables and finite
//!   differences are meaningful. The independent feasibility check uses the adaptive grid.
//!
//! The problem is split by job: the [`Statement`] (what is asked), the [`Evaluator`] (how a
//! design is computed) and the [`EvaluationLog`] (cache, replay and record).

mod evaluator;
mod log;
mod statement;

pub use evaluator::{Evaluator, Excitation, FeasibilityCheck, LoadCase, SystemFactory, WorstValue};
pub use log::{CaseValues, EvaluationLog, Record, RecordShape};
pub use statement::{CaseSpec, Constraint, LinearRow, Objective, Statement, Variable};

use super::nlp::{Evaluation, Linear, Nlp};
use crate::error::Error;
use crate::physics::System;

/// A design study as an NLP: its statement, its evaluator and the record of its evaluations.
pub struct DesignProblem {
    /// What is asked.
    pub statement: Statement,
    /// How a design is evaluated.
    pub evaluator: Evaluator,
    /// Every evaluation, cached and recorded.
    pub log: EvaluationLog,
    /// The epigraph variable's unit (the baseline objective value).
    pub objective_scale: f64,
}

impl DesignProblem {
    /// Sets up the problem: the evaluator fixes the time grids, and the objective's scale is
    /// the baseline's value.
    pub fn new(statement: Statement, evaluator: Evaluator) -> crate::Result<Self> {
        Self::replaying(statement, evaluator, Vec::new())
    }

    /// As `new`, with the log seeded from an earlier run's evaluations first (`replay`), so
    /// that the baseline's evaluation for the scale is taken from them when they hold it.
    pub fn replaying(
        statement: Statement,
        evaluator: Evaluator,
        records: Vec<Record>,
    ) -> crate::Result<Self> {
        let mut p = DesignProblem {
            statement,
            evaluator,
            log: EvaluationLog::default(),
            objective_scale: 1.0,
        };
        p.replay(records);
        if let Objective::MinimizeQuantity(q) = &p.statement.objective {
            let worst = p
                .record(&p.statement.baseline())?
                .worst(p.statement.objective_case, *q);
            p.objective_scale = if worst.abs() > 1e-300 {
                worst.abs()
            } else {
                1.0
            };
        }
        Ok(p)
    }

    /// The system of a design (physical values).
    pub fn system(&self, x: &[f64]) -> crate::Result<System> {
        self.evaluator.system(x)
    }

    /// The quantities of a design at every operating speed, from the log when possible.
    pub fn record(&self, x: &[f64]) -> crate::Result<Record> {
        if let Some(r) = self.log.get(x) {
            return Ok(r);
        }
        let r = self.evaluator.evaluate(x, &self.statement.quantities())?;
        self.log.insert(r.clone());
        Ok(r)
    }

    /// Seeds the log with earlier evaluations that fit this study; returns how many.
    pub fn replay(&self, records: Vec<Record>) -> usize {
        let quantities = self.statement.quantities();
        let speeds: Vec<usize> = self
            .statement
            .cases
            .iter()
            .map(|c| c.speeds_m_s.len())
            .collect();
        self.log.replay(
            records,
            &RecordShape {
                dim: self.statement.variables.len(),
                quantities: &quantities,
                speeds: &speeds,
            },
        )
    }

    /// Re-evaluates a design on `points` speeds with the adaptive grid.
    pub fn dense_check(&self, x: &[f64], points: usize) -> crate::Result<FeasibilityCheck> {
        self.evaluator
            .dense_check(x, &self.statement.constraints, points)
    }
}

impl Nlp for DesignProblem {
    fn dim(&self) -> usize {
        self.statement.variables.len() + usize::from(self.statement.has_epigraph())
    }
    fn lower(&self) -> Vec<f64> {
        vec![0.0; self.dim()]
    }
    fn upper(&self) -> Vec<f64> {
        let mut u = vec![1.0; self.statement.variables.len()];
        if self.statement.has_epigraph() {
            u.push(1e3);
        }
        u
    }
    fn inequalities(&self) -> usize {
        self.statement.rows()
    }
    fn linear(&self) -> Vec<Linear> {
        let n = self.dim();
        self.statement
            .linear
            .iter()
            .map(|row| {
                let mut a = vec![0.0; n];
                let mut b = row.max;
                for (j, c) in &row.terms {
                    let v = &self.statement.variables[*j];
                    a[*j] += c * (v.max - v.min);
                    b -= c * v.min;
                }
                let norm = a.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
                Linear {
                    a: a.iter().map(|x| x / norm).collect(),
                    b: b / norm,
                }
            })
            .collect()
    }
    /// A start's epigraph variable is set to the objective at its design, t = max_i q_i/scale:
    /// the smallest t the start's design allows. (Drawn in t's box [0, 1e3] instead, a start
    /// would spend its iterations walking t down by the trust radius.)
    fn complete_start(&self, mut u: Vec<f64>) -> crate::Result<Vec<f64>> {
        let s = &self.statement;
        if let Objective::MinimizeQuantity(q) = &s.objective {
            let nv = s.variables.len();
            let x = s.physical(&u[..nv]);
            let t = self.record(&x)?.worst(s.objective_case, *q) / self.objective_scale;
            u.truncate(nv);
            u.push(t);
        }
        Ok(u)
    }

    fn evaluate(&self, u: &[f64]) -> crate::Result<Evaluation> {
        let s = &self.statement;
        let nv = s.variables.len();
        let x = s.physical(&u[..nv]);
        let r = self.record(&x)?;
        let mut c = Vec::with_capacity(self.inequalities());
        for con in &s.constraints {
            for v in r.at_speeds(con.case, con.quantity) {
                c.push(v / con.max - 1.0);
            }
        }
        let f = match &s.objective {
            Objective::MinimizeQuantity(q) => {
                let t = u[nv];
                for v in r.at_speeds(s.objective_case, *q) {
                    c.push(v / self.objective_scale - t);
                }
                t
            }
            Objective::MinimizeVariable(j) => u[*j],
            Objective::MaximizeVariable(j) => -u[*j],
        };
        if c.iter().any(|v| !v.is_finite()) {
            return Err(Error::Numerical(format!(
                "a design quantity is not finite at {x:?}"
            )));
        }
        Ok(Evaluation { f, c })
    }
}
