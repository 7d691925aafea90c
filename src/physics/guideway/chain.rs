//! A guideway unit as a chain of spans by finite elements (`layout = "spans"`): any number of
//! spans of any lengths, continuous over the inner supports or simply supported, on rigid or
//! elastic bearings, each span with its own EI and m (docs/model.md §10).
//!
//! The modes come from `fe` (Hermite elements, consistent mass, faer's Cholesky and
//! self-adjoint eigensolver). They enter the crossing as every other guideway's do, through
//! `ModalBasis`: each mode is the Hermite interpolation of its mass-normalised eigenvector,
//! so ∫ m ψ_m ψ_n dx = δ_mn holds exactly for the interpolated shapes.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

use serde::{Deserialize, Serialize};

use super::fe::{self, ChainGeometry, FeModel};
use super::{ModalBasis, Mode, ModeShape};
use crate::error::{Result, invalid, require_positive};

/// The most spans a chain may have.
pub const MAX_CHAIN_SPANS: usize = 20;
/// The most elements a span may have.
pub const MAX_ELEMENTS_PER_SPAN: usize = 200;
/// The convergence rule's elements per half-wave of the highest mode kept (docs/model.md §10):
/// at 6, Hermite elements put that mode's frequency within 6e-5 of its converged value
/// (5.2e-5 measured on a simple span; the error falls as h⁴), and every lower mode closer.
pub const ELEMENTS_PER_HALF_WAVE: usize = 6;
/// The fewest elements a span gets from the rule.
pub const MIN_ELEMENTS_PER_SPAN: usize = 8;
/// How many chains' modal bases are remembered (`SpanChain::modal_basis`).
const REMEMBERED_BASES: usize = 8;

/// The chains whose modal bases were computed last, newest at the back. One run asks for
/// one chain's modes from several places (the regime, the derived values, the report), and
/// a sweep at every speed; on the shipped 3-span chain each eigenproblem was 15 % of a run
/// at one speed (docs/performance.md §10). A basis is a function of the chain's fields alone,
/// so one remembered for an equal chain is the one that would be computed, bit for bit.
static REMEMBERED: Mutex<VecDeque<(SpanChain, ModalBasis)>> = Mutex::new(VecDeque::new());

/// A chain of spans: the unit that repeats along the line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpanChain {
    /// The spans' lengths, in order, m.
    pub spans_m: Vec<f64>,
    /// Continuous over the inner supports (true) or simply supported spans (false).
    pub continuous: bool,
    /// An elastic vertical bearing at every support, N/m (None: rigid bearings).
    pub bearing_stiffness_n_per_m: Option<f64>,
    /// EI per span, N m².
    pub bending_stiffness_n_m2: Vec<f64>,
    /// m per span, kg/m.
    pub mass_kg_per_m: Vec<f64>,
    /// Modal damping ratio ζ_n, every mode.
    pub damping_ratio: f64,
    /// Modes kept.
    pub modes: usize,
    /// Elements per span (0: the convergence rule, `elements`).
    pub elements_per_span: usize,
}

impl SpanChain {
    /// Spans of one section (one EI and one m for all) on rigid bearings, continuous over the
    /// inner supports or simply supported span by span, their elements by the convergence
    /// rule.
    pub fn uniform(
        spans_m: &[f64],
        continuous: bool,
        bending_stiffness_n_m2: f64,
        mass_kg_per_m: f64,
        damping_ratio: f64,
        modes: usize,
    ) -> SpanChain {
        SpanChain {
            spans_m: spans_m.to_vec(),
            continuous,
            bearing_stiffness_n_per_m: None,
            bending_stiffness_n_m2: vec![bending_stiffness_n_m2; spans_m.len()],
            mass_kg_per_m: vec![mass_kg_per_m; spans_m.len()],
            damping_ratio,
            modes,
            elements_per_span: 0,
        }
    }

    /// Checks every field against its allowed range, naming the key.
    pub fn validate(&self) -> Result<()> {
        let s = self.spans_m.len();
        if s == 0 || s > MAX_CHAIN_SPANS {
            return Err(invalid(
                "spans_m",
                format!("{s} spans"),
                &format!("a list of 1 to {MAX_CHAIN_SPANS} span lengths"),
            ));
        }
        for &l in &self.spans_m {
            require_positive("spans_m", l)?;
        }
        for (key, list) in [
            ("bending_stiffness_N_m2", &self.bending_stiffness_n_m2),
            ("mass_kg_per_m", &self.mass_kg_per_m),
        ] {
            if list.len() != s {
                return Err(invalid(
                    key,
                    format!("{} values", list.len()),
                    &format!("one value, or one per span ({s} here, as spans_m)"),
                ));
            }
            for &v in list.iter() {
                require_positive(key, v)?;
            }
        }
        if let Some(k) = self.bearing_stiffness_n_per_m {
            require_positive("bearing_stiffness_N_per_m", k)?;
        }
        super::validate_modal(self.damping_ratio, self.modes)?;
        if self.elements_per_span > MAX_ELEMENTS_PER_SPAN {
            return Err(invalid(
                "elements_per_span",
                self.elements_per_span,
                &format!("0 (the convergence rule) or 1 to {MAX_ELEMENTS_PER_SPAN}"),
            ));
        }
        Ok(())
    }

    /// The unit's length, the sum of its spans.
    pub fn unit_length_m(&self) -> f64 {
        self.spans_m.iter().sum()
    }

    /// Elements per span. Given, or by the rule: the highest mode kept has about
    /// modes/spans + 1 half-waves on a span of mean length (one per span per mode family, and
    /// the clamped ends of a family shorten its half-waves); a longer span carries
    /// proportionally more. Each half-wave gets `ELEMENTS_PER_HALF_WAVE` elements.
    pub fn elements(&self) -> Vec<usize> {
        let mean = self.unit_length_m() / self.spans_m.len() as f64;
        let half_waves = self.modes.div_ceil(self.spans_m.len()) + 1;
        self.spans_m
            .iter()
            .map(|&l| {
                if self.elements_per_span > 0 {
                    self.elements_per_span
                } else {
                    let by_rule = (ELEMENTS_PER_HALF_WAVE as f64 * half_waves as f64 * l / mean)
                        .ceil() as usize;
                    by_rule.clamp(MIN_ELEMENTS_PER_SPAN, MAX_ELEMENTS_PER_SPAN)
                }
            })
            .collect()
    }

    /// The free degrees of freedom of its FE model (the most modes it has).
    pub fn degrees_of_freedom(&self) -> Result<usize> {
        Ok(self.model()?.dofs)
    }

    /// The assembled FE model.
    pub(crate) fn model(&self) -> Result<FeModel> {
        self.validate()?;
        let elements = self.elements();
        Ok(fe::assemble(&ChainGeometry {
            spans_m: &self.spans_m,
            ei_n_m2: &self.bending_stiffness_n_m2,
            mass_kg_per_m: &self.mass_kg_per_m,
            elements: &elements,
            continuous: self.continuous,
            bearing_n_per_m: self.bearing_stiffness_n_per_m,
        }))
    }

    /// The natural frequencies of the modes kept, Hz.
    pub fn frequencies_hz(&self) -> Result<Vec<f64>> {
        Ok(self
            .modal_basis()?
            .modes
            .iter()
            .map(|m| m.omega_rad_s / (2.0 * std::f64::consts::PI))
            .collect())
    }

    /// The static deflection at each of `points_m` under point forces (x, F) and a uniform load
    /// q over the whole unit (N/m, downward positive), by faer's Cholesky of K: the exact
    /// Euler–Bernoulli statics at the nodes, not a modal sum.
    pub fn static_deflection_m(
        &self,
        forces: &[(f64, f64)],
        uniform_n_per_m: f64,
        points_m: &[f64],
    ) -> Result<Vec<f64>> {
        let model = self.model()?;
        let mut f = model.uniform_load(uniform_n_per_m);
        for &(x, p) in forces {
            for (fi, pi) in f.iter_mut().zip(model.point_load(x, p)) {
                *fi += pi;
            }
        }
        let u = fe::static_solve(&model, &f)?;
        Ok(points_m
            .iter()
            .map(|&x| model.deflection_at(&u, x))
            .collect())
    }

    /// The mass-normalised modal basis: the lowest `modes` FE modes (remembered for the
    /// last few chains asked for: `REMEMBERED`).
    pub fn modal_basis(&self) -> Result<ModalBasis> {
        // A poisoned lock only means a thread panicked while holding it; the list itself is
        // whole at every instant it can be seen (one push or pop at a time).
        let remembered = REMEMBERED
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .iter()
            .find(|(c, _)| c == self)
            .map(|(_, b)| b.clone());
        if let Some(basis) = remembered {
            return Ok(basis);
        }
        // Computed without the lock held: other threads' chains need not wait for this one.
        let basis = self.compute_modal_basis()?;
        let mut list = REMEMBERED.lock().unwrap_or_else(|e| e.into_inner());
        if !list.iter().any(|(c, _)| c == self) {
            if list.len() == REMEMBERED_BASES {
                list.pop_front();
            }
            list.push_back((self.clone(), basis.clone()));
        }
        Ok(basis)
    }

    /// `modal_basis` computed afresh, never remembered (what the modes' benchmark times).
    pub fn compute_modal_basis(&self) -> Result<ModalBasis> {
        let model = self.model()?;
        if self.modes > model.dofs {
            return Err(invalid(
                "modes",
                self.modes,
                &format!(
                    "at most {} for this chain at its elements per span (raise elements_per_span)",
                    model.dofs
                ),
            ));
        }
        let (lambdas, vectors) = super::fe_modes::lowest_modes(&model, self.modes)?;
        let l_ref = self.spans_m[0];
        // The fastest wavenumber of each mode along the chain, k = (ω² m/EI)^(1/4) at its most
        // slender span, as λ = k L_ref: the step rule's forcing rate (as λ_n/L for the
        // analytic modes).
        let slender = self
            .mass_kg_per_m
            .iter()
            .zip(&self.bending_stiffness_n_m2)
            .map(|(m, ei)| m / ei)
            .fold(0.0, f64::max);
        // Every mode's elements start at the same ξ0: one shared grid, located once for all.
        let starts: Arc<[f64]> = model.elements.iter().map(|e| e.x0_m / l_ref).collect();
        let modes = (0..self.modes)
            .map(|j| {
                let shape = HermiteShape::new(&model, vectors.col(j), l_ref, starts.clone());
                let lambda = (lambdas[j] * slender).sqrt().sqrt() * l_ref;
                Mode {
                    shape: ModeShape::Hermite(Arc::new(HermiteShape { lambda, ..shape })),
                    amplitude: 1.0,
                    omega_rad_s: lambdas[j].sqrt(),
                    damping_ratio: self.damping_ratio,
                }
            })
            .collect::<Vec<Mode>>();
        let mut basis = ModalBasis {
            spans_m: self.spans_m.clone(),
            span_m: l_ref,
            modes,
            max_psi_squared: 0.0,
        };
        basis.max_psi_squared = sampled_max_psi_squared(&basis, &self.elements());
        Ok(basis)
    }
}

/// max_x Σ_n ψ_n(x)², sampled at 8 points an element and at the nodes.
fn sampled_max_psi_squared(basis: &ModalBasis, elements: &[usize]) -> f64 {
    let mut best = 0.0f64;
    let mut start = 0.0;
    for (&l, &ne) in basis.spans_m.iter().zip(elements) {
        let points = 8 * ne;
        for i in 0..=points {
            let x = start + l * i as f64 / points as f64;
            let xi = x / basis.span_m;
            let sum: f64 = basis
                .modes
                .iter()
                .map(|m| (m.amplitude * m.shape.eval(xi).0).powi(2))
                .sum();
            best = best.max(sum);
        }
        start += l;
    }
    best
}

/// A mode shape as its Hermite interpolation, in ξ = x/L_ref: per element ξ0, Δξ and the end
/// values and slopes dφ/dξ.
#[derive(Clone, Debug, PartialEq)]
pub struct HermiteShape {
    /// Per element: [ξ0, Δξ, φ0, φ'0, φ1, φ'1].
    elements: Vec<[f64; 6]>,
    /// ∫₀^ξ0 φ dξ at each element's start.
    cumulative: Vec<f64>,
    /// Each element's ξ0, shared by every mode of one model (`HermiteShape::shares_grid`).
    starts: Arc<[f64]>,
    /// The equivalent λ: the mode's fastest wavenumber along the chain times L_ref.
    pub lambda: f64,
}

impl HermiteShape {
    /// The shape of eigenvector `v` of `model`, signed so that it rises from the unit's start
    /// (the first non-zero of its first values is positive), as the analytic modes do.
    fn new(model: &FeModel, v: faer::ColRef<'_, f64>, l_ref: f64, starts: Arc<[f64]>) -> Self {
        let value = |d: Option<usize>| d.map_or(0.0, |i| v[i]);
        let mut elements: Vec<[f64; 6]> = model
            .elements
            .iter()
            .map(|e| {
                [
                    e.x0_m / l_ref,
                    e.h_m / l_ref,
                    value(e.dofs[0]),
                    value(e.dofs[1]) * l_ref,
                    value(e.dofs[2]),
                    value(e.dofs[3]) * l_ref,
                ]
            })
            .collect();
        let first = elements
            .iter()
            .flat_map(|e| [e[3], e[2]])
            .find(|x| x.abs() > 1e-9 * elements.iter().map(|e| e[2].abs()).fold(0.0, f64::max))
            .unwrap_or(1.0);
        if first < 0.0 {
            for e in &mut elements {
                for x in &mut e[2..] {
                    *x = -*x;
                }
            }
        }
        let mut cumulative = Vec::with_capacity(elements.len());
        let mut sum = 0.0;
        for e in &elements {
            cumulative.push(sum);
            sum += element_integral(e, 1.0);
        }
        HermiteShape {
            elements,
            cumulative,
            starts,
            lambda: 0.0,
        }
    }

    /// ∫₀^ξ φ dξ', exactly (the cubic integrated on each element).
    pub fn integral(&self, xi: f64) -> f64 {
        self.integral_at(&self.site(xi))
    }

    /// φ(ξ), dφ/dξ and d²φ/dξ² (the element to the right at a node; the last at the end).
    pub fn eval(&self, xi: f64) -> (f64, f64, f64) {
        self.eval_at(&self.site(xi))
    }

    /// Each element's ξ0, shared by every mode of one model.
    pub(super) fn starts(&self) -> &Arc<[f64]> {
        &self.starts
    }

    /// Element e: [ξ0, Δξ, φ0, φ'0, φ1, φ'1].
    pub(super) fn element(&self, e: usize) -> &[f64; 6] {
        &self.elements[e]
    }

    /// ∫₀^ξ0 φ dξ at element e's start.
    pub(super) fn cumulative(&self, e: usize) -> f64 {
        self.cumulative[e]
    }

    /// Whether `other`'s elements are this shape's (the modes of one model): a `HermiteSite`
    /// located on one then serves both.
    pub(crate) fn shares_grid(&self, other: &HermiteShape) -> bool {
        Arc::ptr_eq(&self.starts, &other.starts)
    }

    /// ξ's element (the one to the right at a node; the last at the end), its fraction t, and
    /// the Hermite basis there with its integral: what every mode on this grid evaluates with.
    pub(crate) fn site(&self, xi: f64) -> HermiteSite {
        let i = self
            .starts
            .partition_point(|&x0| x0 <= xi)
            .saturating_sub(1);
        let e = &self.elements[i];
        let (h, t) = (e[1], ((xi - e[0]) / e[1]).clamp(0.0, 1.0));
        HermiteSite {
            element: i,
            basis: fe::hermite(t, h),
            integral: integrated_basis(t, h),
        }
    }

    /// φ, dφ/dξ and d²φ/dξ² at a site of this shape's grid.
    pub(crate) fn eval_at(&self, s: &HermiteSite) -> (f64, f64, f64) {
        let e = &self.elements[s.element];
        let dof = [e[2], e[3], e[4], e[5]];
        let at = |row: &[f64; 4]| row.iter().zip(&dof).map(|(a, b)| a * b).sum::<f64>();
        (at(&s.basis[0]), at(&s.basis[1]), at(&s.basis[2]))
    }

    /// ∫₀^ξ φ dξ' at a site of this shape's grid: the whole elements before it, then the
    /// cubic integrated over the fraction t of its own.
    pub(crate) fn integral_at(&self, s: &HermiteSite) -> f64 {
        self.cumulative[s.element] + integrated(&self.elements[s.element], &s.integral)
    }
}

/// Where a ξ falls on a Hermite grid, with the basis and its integral there
/// (`HermiteShape::site`).
pub(crate) struct HermiteSite {
    element: usize,
    basis: [[f64; 4]; 3],
    integral: [f64; 4],
}

/// ∫ of the element's cubic from its start to the fraction t of it, in ξ:
/// Δξ ∫₀^t N(τ) dτ · [φ0, φ'0, φ1, φ'1], the Hermite basis integrated.
fn element_integral(e: &[f64; 6], t: f64) -> f64 {
    integrated(e, &integrated_basis(t, e[1]))
}

/// Δξ n · [φ0, φ'0, φ1, φ'1]: an element's cubic integrated, from its integrated basis n.
fn integrated(e: &[f64; 6], n: &[f64; 4]) -> f64 {
    e[1] * (n[0] * e[2] + n[1] * e[3] + n[2] * e[4] + n[3] * e[5])
}

/// ∫₀^t N(τ) dτ, the Hermite basis of an element of length h (in ξ) integrated to the
/// fraction t of it; times h, the integral in ξ.
pub(super) fn integrated_basis(t: f64, h: f64) -> [f64; 4] {
    let (t2, t3, t4) = (t * t, t * t * t, t * t * t * t);
    [
        t - t3 + 0.5 * t4,
        h * (0.5 * t2 - 2.0 * t3 / 3.0 + 0.25 * t4),
        t3 - 0.5 * t4,
        h * (0.25 * t4 - t3 / 3.0),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain() -> SpanChain {
        SpanChain::uniform(&[24.858, 24.858, 31.0], true, 2.4535e10, 3751.0, 0.02, 6)
    }

    #[test]
    fn a_remembered_basis_is_the_computed_one_and_a_changed_chain_gets_its_own() {
        let ch = chain();
        let first = ch.modal_basis().unwrap();
        assert_eq!(first, ch.compute_modal_basis().unwrap());
        assert_eq!(ch.modal_basis().unwrap(), first, "asked again");
        // A field changed after the first basis was remembered: its own modes, not those.
        let mut stiffer = ch.clone();
        stiffer.bending_stiffness_n_m2[2] *= 2.0;
        let other = stiffer.modal_basis().unwrap();
        assert_eq!(other, stiffer.compute_modal_basis().unwrap());
        assert!(other.modes[0].omega_rad_s > first.modes[0].omega_rad_s * 1.01);
        // More chains than are remembered: each still gets its own (the oldest is forgotten
        // and computed again).
        for k in 0..=REMEMBERED_BASES {
            let mut c = ch.clone();
            c.mass_kg_per_m[0] += k as f64;
            assert_eq!(c.modal_basis().unwrap(), c.compute_modal_basis().unwrap());
        }
        assert_eq!(ch.modal_basis().unwrap(), first);
        // An error is not remembered: asked again, the same error.
        let too_many = SpanChain {
            modes: 10_000,
            ..ch
        };
        for _ in 0..2 {
            assert!(
                too_many
                    .modal_basis()
                    .unwrap_err()
                    .to_string()
                    .contains("modes")
            );
        }
    }
}
