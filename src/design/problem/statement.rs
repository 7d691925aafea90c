//! What a design study asks: its variables with their bounds, the objective, the limits and the
//! exact linear rows, over a set of operating speeds. Plain data, and the scaling between the
//! physical variables and the optimiser's [0, 1].

use serde::{Deserialize, Serialize};

use super::log::Record;
use crate::study::Quantity;

/// A design variable in physical units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Variable {
    /// The problem file's key, e.g. `vehicle.secondary_frequency_hz`.
    pub key: String,
    /// Lower bound, in the key's unit.
    pub min: f64,
    /// Upper bound, in the key's unit.
    pub max: f64,
    /// The baseline problem's value.
    pub baseline: f64,
    /// What the bounds stand for, as the problem file states it (`source`).
    pub source: Option<String>,
}

/// What the study optimises.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Objective {
    /// Minimise the maximum over the speeds of an output quantity.
    MinimizeQuantity(Quantity),
    /// Minimise a variable (by index).
    MinimizeVariable(usize),
    /// Maximise a variable (by index).
    MaximizeVariable(usize),
}

/// quantity ≤ max at every speed of its load case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Constraint {
    /// The limited quantity.
    pub quantity: Quantity,
    /// The load case it applies to (an index into `Statement::cases`).
    pub case: usize,
    /// The limit, in the quantity's unit.
    pub max: f64,
    /// The limit as the problem file gives it, for reports (`L/3800`, or the number).
    pub shown_as: String,
    /// Where the limit comes from, as the problem file states it (`source`).
    pub source: Option<String>,
}

/// Σ coefficient · variable ≤ max, in physical units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinearRow {
    /// (variable index, coefficient) pairs.
    pub terms: Vec<(usize, f64)>,
    /// The right-hand side.
    pub max: f64,
    /// Where the row comes from, as the problem file states it (`source`).
    pub source: Option<String>,
}

/// A load case as the statement sees it: its name and its speeds (what it computes is the
/// evaluator's).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseSpec {
    /// Its name in the problem file (`baseline` for the design's own operating case).
    pub name: String,
    /// Its speeds, m/s.
    pub speeds_m_s: Vec<f64>,
}

/// The statement of a design study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Statement {
    /// The design variables.
    pub variables: Vec<Variable>,
    /// What is optimised.
    pub objective: Objective,
    /// The load case of a quantity objective (an index into `cases`).
    pub objective_case: usize,
    /// The limits, each at every speed of its case.
    pub constraints: Vec<Constraint>,
    /// Exact linear rows on the variables.
    pub linear: Vec<LinearRow>,
    /// The load cases: the design's own operating case first, then those the problem names.
    pub cases: Vec<CaseSpec>,
}

impl Statement {
    /// Whether the objective is a quantity, put in epigraph form with an extra variable t.
    pub fn has_epigraph(&self) -> bool {
        matches!(self.objective, Objective::MinimizeQuantity(_))
    }

    /// The quantities every evaluation must compute, per load case: the constrained ones and
    /// the objective (a case nothing refers to computes nothing).
    pub fn quantities(&self) -> Vec<Vec<Quantity>> {
        let mut q: Vec<Vec<Quantity>> = vec![Vec::new(); self.cases.len()];
        for c in &self.constraints {
            q[c.case].push(c.quantity);
        }
        if let Objective::MinimizeQuantity(o) = &self.objective {
            q[self.objective_case].push(*o);
        }
        for list in &mut q {
            list.sort();
            list.dedup();
        }
        q
    }

    /// The speeds of a load case, m/s.
    pub fn speeds(&self, case: usize) -> &[f64] {
        &self.cases[case].speeds_m_s
    }

    /// The nonlinear rows: every constraint at each speed of its case, then the epigraph at
    /// each speed of the objective's case.
    pub fn rows(&self) -> usize {
        let limits: usize = self
            .constraints
            .iter()
            .map(|c| self.speeds(c.case).len())
            .sum();
        let epigraph = if self.has_epigraph() {
            self.speeds(self.objective_case).len()
        } else {
            0
        };
        limits + epigraph
    }

    /// The baseline design, in physical units.
    pub fn baseline(&self) -> Vec<f64> {
        self.variables.iter().map(|v| v.baseline).collect()
    }

    /// Physical values from scaled ones (the first `variables.len()` entries).
    pub fn physical(&self, u: &[f64]) -> Vec<f64> {
        self.variables
            .iter()
            .zip(u)
            .map(|(v, s)| v.min + s * (v.max - v.min))
            .collect()
    }

    /// Scaled values in [0, 1] from physical ones.
    pub fn scaled(&self, x: &[f64]) -> Vec<f64> {
        self.variables
            .iter()
            .zip(x)
            .map(|(v, p)| (p - v.min) / (v.max - v.min))
            .collect()
    }

    /// The physical objective of a design: the largest value over the speeds of the objective
    /// quantity, or the variable.
    pub fn objective_value(&self, x: &[f64], r: &Record) -> f64 {
        match &self.objective {
            Objective::MinimizeQuantity(q) => r.worst(self.objective_case, *q),
            Objective::MinimizeVariable(j) | Objective::MaximizeVariable(j) => x[*j],
        }
    }

    /// The objective's unit for multipliers: what one unit of the scaled objective is worth.
    pub fn objective_unit(&self, objective_scale: f64) -> f64 {
        match &self.objective {
            Objective::MinimizeQuantity(_) => objective_scale,
            Objective::MinimizeVariable(j) | Objective::MaximizeVariable(j) => {
                self.variables[*j].max - self.variables[*j].min
            }
        }
    }

    /// The physical objective from the optimiser's scaled one (f = t, u_j or −u_j).
    pub fn objective_from_scaled(&self, f: f64, objective_scale: f64) -> f64 {
        match &self.objective {
            Objective::MinimizeQuantity(_) => f * objective_scale,
            Objective::MinimizeVariable(j) => {
                self.variables[*j].min + f * (self.variables[*j].max - self.variables[*j].min)
            }
            Objective::MaximizeVariable(j) => {
                self.variables[*j].min - f * (self.variables[*j].max - self.variables[*j].min)
            }
        }
    }

    /// Index of the nonlinear row for (constraint j, speed i of its case).
    pub fn row(&self, constraint: usize, speed: usize) -> usize {
        let before: usize = self.constraints[..constraint]
            .iter()
            .map(|c| self.speeds(c.case).len())
            .sum();
        before + speed
    }

    /// The objective's unit: the quantity's, or the variable key's (read from its suffix).
    pub fn objective_unit_name(&self) -> &'static str {
        match &self.objective {
            Objective::MinimizeQuantity(q) => q.unit(),
            Objective::MinimizeVariable(j) | Objective::MaximizeVariable(j) => {
                key_unit(&self.variables[*j].key)
            }
        }
    }

    /// The objective as the problem file states it: ("minimize" | "maximize", name).
    pub fn objective_key(&self) -> (&'static str, String) {
        match &self.objective {
            Objective::MinimizeQuantity(q) => ("minimize", q.name().to_string()),
            Objective::MinimizeVariable(j) => ("minimize", self.variables[*j].key.clone()),
            Objective::MaximizeVariable(j) => ("maximize", self.variables[*j].key.clone()),
        }
    }
}

/// The unit a problem-file key names by its suffix (`span_m` is in m, `frequency_hz` in Hz).
pub fn key_unit(key: &str) -> &'static str {
    const SUFFIXES: [(&str, &str); 10] = [
        ("_N_per_m", "N/m"),
        ("_Ns_per_m", "N·s/m"),
        ("_N_m2", "N·m²"),
        ("_kN_per_m", "kN/m"),
        ("_kg_per_m", "kg/m"),
        ("_kg", "kg"),
        ("_hz", "Hz"),
        ("_kmh", "km/h"),
        ("_m", "m"),
        ("_ratio", "1"),
    ];
    SUFFIXES
        .iter()
        .find(|(s, _)| key.ends_with(s))
        .map_or("", |(_, u)| u)
}
