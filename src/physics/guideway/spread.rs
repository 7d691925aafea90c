//! Every mode of a chain's one finite-element grid evaluated at once under a spread load.

use std::sync::Arc;

use super::chain::integrated_basis;
use super::fe;
use super::{Extent, ModalBasis, ModeShape, zero_shapes};

/// A chain's modes laid out element by element (`ModalBasis::spread_grid`), for
/// `spread_shapes` in the stepping loops: each end of a load is located once and every mode
/// is read from one contiguous row. It does `ModalBasis::spread_shapes`'s arithmetic in the
/// same order, so it gives the same bits; what it saves is the per-mode dispatch and the
/// derivatives that are not asked for.
#[derive(Clone, Debug)]
pub struct SpreadGrid {
    /// Each element's ξ0 (the grid's `HermiteShape::starts`).
    starts: Arc<[f64]>,
    /// Each element's Δξ.
    widths: Vec<f64>,
    /// A first guess at ξ's element (`element`), by which of the unit's equal cells
    /// (`GUESS_CELLS` an element) ξ is in: a cell's is the element its left edge is on.
    guesses: Vec<usize>,
    /// The cells a unit ξ.
    cells_per_xi: f64,
    /// [φ0, φ'0, φ1, φ'1] of each element and mode, `[element·n + mode]`.
    dofs: Vec<[f64; 4]>,
    /// ∫₀^ξ0 φ dξ of each element and mode, `[element·n + mode]`.
    cumulative: Vec<f64>,
    /// Each mode's amplitude, kg^-1/2.
    amplitude: Vec<f64>,
    /// Each mode's amplitude times L_ref: its integrals' scale, m·kg^-1/2.
    integral_scale: Vec<f64>,
    span_m: f64,
    unit_m: f64,
}

/// One end of a load on the grid: its element, and the Hermite basis there with its
/// integral (`HermiteShape::site`'s, without the derivatives).
struct End {
    element: usize,
    values: [f64; 4],
    integral: [f64; 4],
}

impl SpreadGrid {
    /// The grid of `basis`, where every mode is a Hermite shape on one grid (a chain's);
    /// None otherwise.
    pub(super) fn new(basis: &ModalBasis) -> Option<Self> {
        let shapes: Vec<_> = basis
            .modes
            .iter()
            .map(|m| match &m.shape {
                ModeShape::Hermite(h) => Some(h.as_ref()),
                _ => None,
            })
            .collect::<Option<_>>()?;
        let first = *shapes.first()?;
        if !shapes.iter().all(|h| h.shares_grid(first)) {
            return None;
        }
        let n = shapes.len();
        let count = first.starts().len();
        let mut dofs = Vec::with_capacity(count * n);
        let mut cumulative = Vec::with_capacity(count * n);
        for e in 0..count {
            for h in &shapes {
                let el = h.element(e);
                dofs.push([el[2], el[3], el[4], el[5]]);
                cumulative.push(h.cumulative(e));
            }
        }
        let starts = first.starts().clone();
        let (guesses, cells_per_xi) = guesses(&starts, basis.unit_length_m() / basis.span_m);
        Some(SpreadGrid {
            starts,
            widths: (0..count).map(|e| first.element(e)[1]).collect(),
            guesses,
            cells_per_xi,
            dofs,
            cumulative,
            amplitude: basis.modes.iter().map(|m| m.amplitude).collect(),
            integral_scale: basis
                .modes
                .iter()
                .map(|m| m.amplitude * basis.span_m)
                .collect(),
            span_m: basis.span_m,
            unit_m: basis.unit_length_m(),
        })
    }

    /// `ModalBasis::spread_shapes`, bit for bit: each mode's mean ψ̄_n over a load spread
    /// uniformly over [front − ℓ, front] and, when `rate` is given, dψ̄_n/d(front). `lo` and
    /// `hi` are scratch, one value a mode.
    pub fn spread_shapes(
        &self,
        front_m: f64,
        length_m: f64,
        mean: &mut [f64],
        rate: Option<&mut [f64]>,
        lo: &mut [f64],
        hi: &mut [f64],
    ) {
        let (x0, x1) = match Extent::of(front_m, length_m, self.unit_m) {
            Extent::Off => return zero_shapes(mean, rate),
            Extent::Point => {
                self.values(&self.locate(front_m / self.span_m), mean);
                if let Some(r) = rate {
                    self.slopes(front_m / self.span_m, r);
                }
                return;
            }
            Extent::Over { x0_m, x1_m } => (x0_m, x1_m),
        };
        let (end0, end1) = (self.locate(x0 / self.span_m), self.locate(x1 / self.span_m));
        if let Some(r) = rate {
            return self.mean_and_rate(front_m, length_m, [&end0, &end1], mean, r);
        }
        self.integrals(&end0, lo);
        self.integrals(&end1, hi);
        for ((o, a0), a1) in mean.iter_mut().zip(lo.iter()).zip(hi.iter()) {
            *o = (a1 - a0) / length_m;
        }
    }

    /// A spread load's ψ̄_n and dψ̄_n/d(front) with its ends located, every mode in one pass:
    /// each mode's integrals and values at both ends as `integrals` and `values` give them,
    /// then (a1 − a0)/ℓ. d/d(front) of (1/ℓ)∫_{x0}^{x1} ψ counts only the ends that move with
    /// the load (a value of 0 for one that does not, as `spread_shapes` takes it).
    #[inline]
    fn mean_and_rate(
        &self,
        front_m: f64,
        length_m: f64,
        [end0, end1]: [&End; 2],
        mean: &mut [f64],
        rate: &mut [f64],
    ) {
        let (front_moves, rear_moves) = (front_m <= self.unit_m, front_m - length_m >= 0.0);
        let (rows0, rows1) = (self.rows(end0), self.rows(end1));
        let (h0, h1) = (self.widths[end0.element], self.widths[end1.element]);
        let ends = self.dofs[rows0.clone()]
            .iter()
            .zip(&self.dofs[rows1.clone()])
            .zip(self.cumulative[rows0].iter().zip(&self.cumulative[rows1]));
        let scales = self.integral_scale.iter().zip(&self.amplitude);
        for (((o, r), ((e0, e1), (c0, c1))), (&s, &a)) in
            mean.iter_mut().zip(rate.iter_mut()).zip(ends).zip(scales)
        {
            let a0 = integral(e0, &end0.integral, h0, *c0, s);
            let a1 = integral(e1, &end1.integral, h1, *c1, s);
            *o = (a1 - a0) / length_m;
            let v1 = if front_moves {
                value(e1, &end1.values, a)
            } else {
                0.0
            };
            let v0 = if rear_moves {
                value(e0, &end0.values, a)
            } else {
                0.0
            };
            *r = (v1 - v0) / length_m;
        }
    }

    /// ξ's element (the one to the right at a node; the last at the end) and the basis there,
    /// as `HermiteShape::site` locates it.
    #[inline]
    fn locate(&self, xi: f64) -> End {
        let (i, t, h) = self.site(xi);
        let [values, ..] = fe::hermite(t, h);
        End {
            element: i,
            values,
            integral: integrated_basis(t, h),
        }
    }

    /// ξ's element i (as `locate`), its fraction t and its Δξ h.
    #[inline(always)]
    fn site(&self, xi: f64) -> (usize, f64, f64) {
        let i = self.element(xi);
        let h = self.widths[i];
        (i, ((xi - self.starts[i]) / h).clamp(0.0, 1.0), h)
    }

    /// The last element whose start is at or before ξ (the first where none is): a binary
    /// search's answer (`HermiteShape::site`'s), found from the cell's guess by stepping over
    /// the starts between, whatever the guess, so its rounding decides nothing. A search cost
    /// a quarter of `spread_shapes`' time, its steps waiting on each other's loads.
    #[inline(always)]
    fn element(&self, xi: f64) -> usize {
        let s = &self.starts;
        let mut i = self.guesses[self.cell(xi)];
        while i > 0 && s[i] > xi {
            i -= 1;
        }
        while i + 1 < s.len() && s[i + 1] <= xi {
            i += 1;
        }
        i
    }

    /// The cell ξ is in: a negative or NaN ξ in the first, one past the unit in the last (`as`
    /// saturates).
    #[inline(always)]
    fn cell(&self, xi: f64) -> usize {
        ((xi * self.cells_per_xi) as usize).min(self.guesses.len() - 1)
    }

    /// The modes' rows of the end's element.
    #[inline]
    fn rows(&self, end: &End) -> std::ops::Range<usize> {
        let n = self.amplitude.len();
        end.element * n..(end.element + 1) * n
    }

    /// ψ_n at the end, every mode.
    #[inline]
    fn values(&self, end: &End, out: &mut [f64]) {
        let rows = &self.dofs[self.rows(end)];
        for ((o, dof), &a) in out.iter_mut().zip(rows).zip(&self.amplitude) {
            *o = value(dof, &end.values, a);
        }
    }

    /// ∫₀^x ψ_n dx' at the end, every mode: the whole elements before it, then the cubic
    /// integrated over its own.
    #[inline]
    fn integrals(&self, end: &End, out: &mut [f64]) {
        let r = self.rows(end);
        let (rows, cum) = (&self.dofs[r.clone()], &self.cumulative[r]);
        let (h, n) = (self.widths[end.element], &end.integral);
        for (((o, e), &c), &s) in out.iter_mut().zip(rows).zip(cum).zip(&self.integral_scale) {
            *o = integral(e, n, h, c, s);
        }
    }

    /// dψ_n/dx at ξ, every mode (a point load's rate).
    fn slopes(&self, xi: f64, out: &mut [f64]) {
        let (i, t, h) = self.site(xi);
        let [_, d, _] = fe::hermite(t, h);
        let n = self.amplitude.len();
        let rows = &self.dofs[i * n..(i + 1) * n];
        for ((o, dof), a) in out.iter_mut().zip(rows).zip(&self.amplitude) {
            *o = a * d.iter().zip(dof).map(|(b, x)| b * x).sum::<f64>() / self.span_m;
        }
    }
}

/// `SpreadGrid::element`'s cells an element: a chain's elements are equal within a span, so
/// where its spans differ little a guess is at most an element or two off.
const GUESS_CELLS: usize = 2;

/// `SpreadGrid::element`'s guesses over a unit `unit_xi` long (in ξ, spans): for each cell,
/// the element its left edge is on, and the cells a unit ξ.
fn guesses(starts: &[f64], unit_xi: f64) -> (Vec<usize>, f64) {
    let cells = GUESS_CELLS * starts.len().max(1);
    let cell_xi = unit_xi / cells as f64;
    let guesses = (0..cells)
        .map(|c| {
            let edge = c as f64 * cell_xi;
            starts.partition_point(|&x0| x0 <= edge).saturating_sub(1)
        })
        .collect();
    (guesses, 1.0 / cell_xi)
}

/// A mode's value at an end: its amplitude times the Hermite basis `b` there dotted with its
/// element's [φ0, φ'0, φ1, φ'1] (`HermiteShape::eval_at`'s sum, scaled as `shapes_with`).
#[inline(always)]
fn value(dof: &[f64; 4], b: &[f64; 4], amplitude: f64) -> f64 {
    amplitude * b.iter().zip(dof).map(|(b, d)| b * d).sum::<f64>()
}

/// A mode's ∫₀^x ψ dx' at an end: the element's start's cumulative integral `c` plus Δξ `h`
/// times the integrated basis `n` dotted with its [φ0, φ'0, φ1, φ'1], times its scale `s`
/// (`HermiteShape::integral_at`, scaled as `integrals_with`).
#[inline(always)]
fn integral(e: &[f64; 4], n: &[f64; 4], h: f64, c: f64, s: f64) -> f64 {
    s * (c + h * (n[0] * e[0] + n[1] * e[1] + n[2] * e[2] + n[3] * e[3]))
}

#[cfg(test)]
mod tests {
    use crate::physics::guideway::{Beam, Guideway, Layout, SpanChain};

    #[test]
    fn the_grids_shapes_are_the_bases_own_bit_for_bit() {
        // A chain's modes share one grid: `SpreadGrid` must give what `ModalBasis::
        // spread_shapes` gives, bit for bit, for loads spread and at a point, wholly on the
        // unit, over either end, off it, and with their ends on nodes and supports.
        let chain = SpanChain::uniform(&[24.858, 24.858, 31.0], true, 2.45e10, 3750.0, 0.02, 8);
        let basis = Guideway::Chain(chain).modal_basis().unwrap();
        let grid = basis.spread_grid().expect("a chain's modes share one grid");
        let n = basis.len();
        let unit = basis.unit_length_m();
        let node = unit / basis.spans_m.len() as f64;
        let mut fronts: Vec<f64> = (0..=997)
            .map(|k| -7.0 + (unit + 14.0) * k as f64 / 997.0)
            .collect();
        fronts.extend([
            0.0,
            6.192,
            node,
            node + 6.192,
            24.858,
            49.716,
            unit,
            unit + 6.192,
        ]);
        let buffers = || [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let mut nonzero = 0;
        for length in [6.192, 0.0, 0.3, 40.0] {
            for &front in &fronts {
                let [mut m0, mut r0, mut lo, mut hi] = buffers();
                basis.spread_shapes(front, length, &mut m0, Some(&mut r0), &mut lo, &mut hi);
                let [mut m1, mut r1, mut lo, mut hi] = buffers();
                grid.spread_shapes(front, length, &mut m1, Some(&mut r1), &mut lo, &mut hi);
                for (a, b) in m0.iter().chain(&r0).zip(m1.iter().chain(&r1)) {
                    assert!(
                        a.to_bits() == b.to_bits(),
                        "ℓ = {length} m, front {front} m: {a:e} against {b:e}"
                    );
                }
                nonzero += m0.iter().chain(&r0).filter(|&&v| v != 0.0).count();
            }
        }
        // Not a comparison of zeros: most loads are on the unit.
        assert!(nonzero > 4 * 2 * n * 800, "{nonzero} values not zero");
        // Shapes on other grids, or none, have no shared grid.
        let beam = Guideway::Beam(Beam {
            layout: Layout::TwoSpan,
            span_m: 24.768,
            mass_kg_per_m: 3750.0,
            bending_stiffness_n_m2: 2.45e10,
            damping_ratio: 0.02,
            modes: 4,
        });
        assert!(beam.modal_basis().unwrap().spread_grid().is_none());
    }

    #[test]
    fn the_guessed_element_is_the_binary_searchs_everywhere() {
        // `element` starts from a cell's guess: whatever the guess, it must end where a binary
        // search over the starts ends, on spans as unequal as 4 to 1 (elements of three
        // widths), on every node, a rounding either side of it, and off the unit both ways.
        let chain = SpanChain::uniform(&[10.0, 40.0, 25.0], true, 2.45e10, 3750.0, 0.02, 6);
        let basis = Guideway::Chain(chain).modal_basis().unwrap();
        let grid = basis.spread_grid().unwrap();
        let search = |xi: f64| {
            grid.starts
                .partition_point(|&x0| x0 <= xi)
                .saturating_sub(1)
        };
        let unit_xi = basis.unit_length_m() / basis.span_m;
        let mut xis: Vec<f64> = (0..=20_011)
            .map(|k| -0.2 + (unit_xi + 0.4) * k as f64 / 20_011.0)
            .collect();
        for &x0 in grid.starts.iter() {
            xis.extend([x0, x0.next_up(), x0.next_down()]);
        }
        xis.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, unit_xi, -0.0]);
        let mut moved = 0;
        for &xi in &xis {
            let (guess, found) = (grid.guesses[grid.cell(xi)], grid.element(xi));
            assert_eq!(found, search(xi), "ξ = {xi}");
            moved += usize::from(guess != found);
        }
        // The guesses differ in width (10 m elements and 40 m ones), so some are corrected.
        assert!(
            grid.starts.len() > 30 && moved > 100,
            "{moved} guesses corrected"
        );
    }
}
