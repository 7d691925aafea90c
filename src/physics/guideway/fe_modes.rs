//! The lowest modes of a span chain's FE model, K φ = ω² M φ, mass-normalised (φᵀ M φ = 1).
//!
//! Two solvers, by the model's size:
//! - `dense`: every mode of the model, by faer's dense Cholesky and self-adjoint eigensolver;
//!   exact to rounding, and the reference of the other (its cost grows as n³);
//! - `subspace`: only the lowest modes, by subspace iteration with a shift at zero (Bathe,
//!   *Finite Element Procedures*, 1996, §11.6): X ← K⁻¹ M X through faer's sparse Cholesky
//!   of the banded K, then Rayleigh–Ritz on the subspace by `dense`. Its cost grows as n.

use faer::linalg::solvers::Solve;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Mat, Par, Side};

use super::fe::{self, FeModel};
use crate::error::{Error, Result};

/// Models up to this many degrees of freedom are solved densely.
pub(crate) const DENSE_LIMIT: usize = 240;
/// The subspace iteration stops when every kept mode's inverse residual (`converged`) is below
/// this relative to the vector (its shape is then accurate to about this over the relative gap
/// to the next mode).
const RESIDUAL_TOLERANCE: f64 = 1e-10;
/// The subspace iteration gives up after this many iterations (it converges in 10–40).
const MAX_ITERATIONS: usize = 300;

/// The lowest `count` modes: ω² ascending and the mass-normalised vectors as columns.
pub(crate) fn lowest_modes(model: &FeModel, count: usize) -> Result<(Vec<f64>, Mat<f64>)> {
    if count > model.dofs {
        return Err(Error::Numerical(format!(
            "{count} modes asked of a model with {} degrees of freedom",
            model.dofs
        )));
    }
    if model.dofs <= DENSE_LIMIT {
        dense(&model.k.dense(), &model.m.dense(), count)
    } else {
        subspace(model, count)
    }
}

/// The lowest `count` eigenpairs of the dense pencil (K, M), solved inverted as M φ = μ K φ
/// with μ = 1/ω²: K = L Lᵀ, the symmetric eigenproblem of B = L⁻¹ M L⁻ᵀ, φ = L⁻ᵀ v/√μ. The
/// lowest modes are then B's *largest* eigenvalues, which a backward-stable eigensolver gives
/// to a relative accuracy of ε; solved the direct way (L_M⁻¹ K L_M⁻ᵀ) they would be the
/// smallest, accurate only to ε ω_max²/ω_1² (7.5e-7 measured on a span of 78 elements).
pub(crate) fn dense(k: &Mat<f64>, m: &Mat<f64>, count: usize) -> Result<(Vec<f64>, Mat<f64>)> {
    let n = k.nrows();
    let llt = k.llt(Side::Lower).map_err(|_| {
        Error::Numerical(
            "the stiffness matrix is not positive definite: is the chain supported?".into(),
        )
    })?;
    let l = llt.L();
    // B = L⁻¹ M L⁻ᵀ: solve L X = M, then L Bᵀ = Xᵀ (B symmetric).
    let mut x = m.clone();
    solve_lower_triangular_in_place(l, x.as_mut(), Par::Seq);
    let mut b = x.transpose().to_owned();
    solve_lower_triangular_in_place(l, b.as_mut(), Par::Seq);
    let evd = b
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| Error::Numerical(format!("the FE eigenproblem did not converge: {e:?}")))?;
    let (s, u) = (evd.S(), evd.U());
    // Ascending μ: the lowest modes are the last columns.
    let mut vectors = Mat::<f64>::zeros(n, count);
    let mut mus = Vec::with_capacity(count);
    for j in 0..count {
        let col = n - 1 - j;
        mus.push(s[col]);
        for i in 0..n {
            vectors[(i, j)] = u[(i, col)];
        }
    }
    if mus.iter().any(|m| !(m.is_finite() && *m > 0.0)) {
        return Err(Error::Numerical(
            "the FE chain has a non-positive mode: is it supported?".into(),
        ));
    }
    solve_upper_triangular_in_place(l.transpose(), vectors.as_mut(), Par::Seq);
    for (j, mu) in mus.iter().enumerate() {
        let scale = 1.0 / mu.sqrt();
        for i in 0..n {
            vectors[(i, j)] *= scale;
        }
    }
    Ok((mus.iter().map(|m| 1.0 / m).collect(), vectors))
}

/// Subspace iteration on p = max(2N, N + 8) vectors (Bathe's choice: the convergence rate of
/// mode i is ω_i²/ω_{p+1}², and p well above N keeps it small for the highest mode kept).
///
/// Convergence is judged on the inverted operator the iteration applies: a kept Ritz vector x
/// with Ritz value ω² is converged when ‖K⁻¹Mx − x/ω²‖ ≤ tol ‖x‖/ω². On that side the low
/// modes are well conditioned; the direct residual ‖Kx − ω²Mx‖ has a rounding floor of about
/// ε ω_max²/ω² (1e-7 on a 10-span chain at 40 elements a span) and cannot show 1e-10.
pub(crate) fn subspace(model: &FeModel, count: usize) -> Result<(Vec<f64>, Mat<f64>)> {
    let n = model.dofs;
    let p = (2 * count).max(count + 8).min(n);
    let llt = fe::stiffness_factor(model)?;
    let mut x = start_vectors(n, p);
    let mut mx = Mat::<f64>::zeros(n, p);
    let mut ritz: Option<Vec<f64>> = None;
    for _ in 0..MAX_ITERATIONS {
        // Y = K⁻¹ M X.
        model.m.mul(x.as_ref(), mx.as_mut());
        let mut y = mx.clone();
        llt.solve_in_place(y.as_mut());
        if let Some(lambdas) = &ritz
            && (0..count).all(|j| converged(&y, &x, j, lambdas[j]))
        {
            let vectors = Mat::<f64>::from_fn(n, count, |i, j| x[(i, j)]);
            return Ok((lambdas[..count].to_vec(), vectors));
        }
        // Rayleigh–Ritz: K_r = Yᵀ K Y = Yᵀ (M X) and M_r = Yᵀ M Y.
        let kr = symmetric(y.transpose() * &mx);
        model.m.mul(y.as_ref(), mx.as_mut());
        let mr = symmetric(y.transpose() * &mx);
        let (lambdas, q) = dense(&kr, &mr, p)?;
        x = &y * &q;
        ritz = Some(lambdas);
    }
    Err(Error::Numerical(format!(
        "the FE subspace iteration did not converge in {MAX_ITERATIONS} iterations"
    )))
}

/// Whether column j of X, with Ritz value λ, satisfies ‖Y_j − X_j/λ‖ ≤ tol ‖X_j‖/λ for
/// Y = K⁻¹ M X.
fn converged(y: &Mat<f64>, x: &Mat<f64>, j: usize, lambda: f64) -> bool {
    let (mut r2, mut x2) = (0.0, 0.0);
    for i in 0..x.nrows() {
        r2 += (y[(i, j)] - x[(i, j)] / lambda).powi(2);
        x2 += x[(i, j)].powi(2);
    }
    r2.sqrt() <= RESIDUAL_TOLERANCE * x2.sqrt() / lambda
}

/// (A + Aᵀ)/2: the projections are symmetric to rounding; the eigensolver reads one triangle.
fn symmetric(a: Mat<f64>) -> Mat<f64> {
    let n = a.nrows();
    Mat::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]))
}

/// Deterministic start vectors: pseudo-random entries (a 64-bit LCG; the same chain gives the
/// same modes on every run), so that no mode is orthogonal to the start.
fn start_vectors(n: usize, p: usize) -> Mat<f64> {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    Mat::from_fn(n, p, |_, _| {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::MatRef;

    fn column(m: MatRef<'_, f64>, j: usize) -> Vec<f64> {
        (0..m.nrows()).map(|i| m[(i, j)]).collect()
    }
    use crate::physics::guideway::SpanChain;

    fn ten_spans(elements: usize) -> FeModel {
        SpanChain {
            elements_per_span: elements,
            ..SpanChain::uniform(&[24.768; 10], true, 2.45e10, 3750.0, 0.02, 12)
        }
        .model()
        .unwrap()
    }

    #[test]
    fn subspace_iteration_finds_the_dense_modes() {
        // A 10-span chain's first 12 modes include the whole first family of 10 modes within
        // 1.0–1.56 f1: clustered, the hard case for an iterative solver. The subspace modes
        // equal the dense ones, frequencies to 1e-10 and shapes (sign-aligned) to 1e-7 of
        // their largest entry.
        // At 12 and at 40 elements a span (231 and 791 degrees of freedom).
        for elements in [12, 40] {
            same_modes(&ten_spans(elements));
        }
    }

    fn same_modes(model: &FeModel) {
        let (ld, vd) = dense(&model.k.dense(), &model.m.dense(), 12).unwrap();
        let (ls, vs) = subspace(model, 12).unwrap();
        for j in 0..12 {
            assert!(
                (ls[j] / ld[j] - 1.0).abs() < 1e-10,
                "mode {j}: {} {}",
                ls[j],
                ld[j]
            );
            let (a, b) = (column(vd.as_ref(), j), column(vs.as_ref(), j));
            let dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            let sign = dot.signum();
            let peak = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let diff = a
                .iter()
                .zip(&b)
                .fold(0.0f64, |m, (x, y)| m.max((x - sign * y).abs()));
            assert!(
                diff < 1e-7 * peak,
                "mode {j}: shapes differ by {:e}",
                diff / peak
            );
        }
    }
}
