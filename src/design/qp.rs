//! The SQP subproblem, solved by clarabel:
//!
//! minimise ½ dᵀBd + gᵀd [+ ρ Σ s]
//! subject to c + J d ≤ s (inequalities), c + J d = s⁺ − s⁻ (equalities), s ≥ 0,
//!            A (x + d) ≤ b, lower ≤ x + d ≤ upper, |d_j| ≤ Δ.
//!
//! Without slacks first; if that linearisation is infeasible, in elastic mode (ℓ1 slacks with
//! weight ρ), which is always feasible while the bounds and linear rows are.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use super::nlp::{Linear, Linearisation};

/// Why the QP gave no step.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum QpError {
    /// Infeasible even in elastic mode: the bounds, the trust region and the exact linear rows
    /// admit no step.
    #[error("the QP is infeasible even in elastic mode (bounds or linear rows)")]
    Infeasible,
    /// clarabel refused the data or stopped without a solution.
    #[error("the QP solver failed: {0}")]
    Solver(String),
}

/// The QP's answer.
#[derive(Clone, Debug)]
pub struct QpStep {
    /// The step d.
    pub d: Vec<f64>,
    /// Multipliers of the nonlinear constraints (inequalities ≥ 0, equalities signed).
    pub lambda: Vec<f64>,
    /// Multipliers of the linear rows.
    pub linear_multipliers: Vec<f64>,
    /// Multipliers of the active bounds (upper minus lower), per variable.
    pub bound_multipliers: Vec<f64>,
    /// Whether the elastic mode was needed.
    pub elastic: bool,
    /// Sum of slacks in elastic mode.
    pub slack: f64,
}

/// The data of one SQP subproblem.
pub struct QpData<'a> {
    /// f, c and their gradients at the current point.
    pub lin: &'a Linearisation,
    /// Dense symmetric B, row-major n×n.
    pub hessian: &'a [f64],
    /// How many of the constraints are inequalities (the rest are equalities).
    pub inequalities: usize,
    /// The exact linear rows.
    pub linear: &'a [Linear],
    /// Lower bounds on the variables.
    pub lower: &'a [f64],
    /// Upper bounds on the variables.
    pub upper: &'a [f64],
    /// The trust region's radius (∞-norm).
    pub radius: f64,
    /// ρ, the weight of the ℓ1 slacks in elastic mode.
    pub elastic_weight: f64,
}

/// Solves the subproblem, first without slacks and, if its linearisation is infeasible, in
/// elastic mode.
pub fn solve(q: &QpData<'_>) -> Result<QpStep, QpError> {
    match solve_mode(q, false) {
        Ok(step) => Ok(step),
        Err(QpError::Infeasible) => solve_mode(q, true),
        Err(e) => Err(e),
    }
}

/// The QP's constraint rows as triplets of A z ≤ b (nonnegative cone) or A z = b (zero cone),
/// equalities first, and where each block starts.
struct Rows {
    triplets: Vec<(usize, usize, f64)>,
    b: Vec<f64>,
    zero_rows: usize,
    linear_start: usize,
    bound_start: usize,
}

fn solve_mode(q: &QpData<'_>, elastic: bool) -> Result<QpStep, QpError> {
    let n = q.lin.x.len();
    let mc = q.lin.eval.c.len();
    let mi = q.inequalities;
    let me = mc - mi;
    // Variables: d (n), then in elastic mode s (mi), s⁺ (me), s⁻ (me).
    let ns = if elastic { mi + 2 * me } else { 0 };
    let nv = n + ns;
    let p = hessian_matrix(q, nv);
    let mut c_lin = q.lin.grad.clone();
    c_lin.extend(std::iter::repeat_n(q.elastic_weight, ns));
    let rows = constraint_rows(q, elastic, ns);
    let m = rows.b.len();
    let (ti, tj, tv): (Vec<usize>, Vec<usize>, Vec<f64>) = {
        let mut ti = Vec::with_capacity(rows.triplets.len());
        let mut tj = Vec::with_capacity(rows.triplets.len());
        let mut tv = Vec::with_capacity(rows.triplets.len());
        for &(i, j, v) in &rows.triplets {
            ti.push(i);
            tj.push(j);
            tv.push(v);
        }
        (ti, tj, tv)
    };
    let a = CscMatrix::new_from_triplets(m, nv, ti, tj, tv);
    let mut cones = Vec::new();
    if rows.zero_rows > 0 {
        cones.push(SupportedConeT::ZeroConeT(rows.zero_rows));
    }
    cones.push(SupportedConeT::NonnegativeConeT(m - rows.zero_rows));
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .build()
        .map_err(|e| QpError::Solver(format!("{e:?}")))?;
    let mut solver = DefaultSolver::new(&p, &c_lin, &a, &rows.b, &cones, settings)
        .map_err(|e| QpError::Solver(format!("{e:?}")))?;
    solver.solve();
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            return Err(QpError::Infeasible);
        }
        s => return Err(QpError::Solver(format!("status {s:?}"))),
    }
    let z = &sol.z;
    let mut lambda = vec![0.0; mc];
    lambda[mi..].copy_from_slice(&z[..me]);
    lambda[..mi].copy_from_slice(&z[rows.zero_rows..rows.zero_rows + mi]);
    let linear_multipliers = (0..q.linear.len())
        .map(|k| z[rows.linear_start + k])
        .collect();
    let bound_multipliers = (0..n)
        .map(|j| z[rows.bound_start + 2 * j] - z[rows.bound_start + 2 * j + 1])
        .collect();
    let slack = if elastic {
        sol.x[n..].iter().sum()
    } else {
        0.0
    };
    Ok(QpStep {
        d: sol.x[..n].to_vec(),
        lambda,
        linear_multipliers,
        bound_multipliers,
        elastic,
        slack,
    })
}

/// P: the upper triangle of B over the nv variables (a dense pattern, explicit zeros kept, so
/// that every QP of a run has the same sparsity).
fn hessian_matrix(q: &QpData<'_>, nv: usize) -> CscMatrix<f64> {
    let n = q.lin.x.len();
    let mut colptr = vec![0usize];
    let (mut rows, mut vals) = (Vec::new(), Vec::new());
    for j in 0..nv {
        if j < n {
            for i in 0..=j {
                rows.push(i);
                vals.push(0.5 * (q.hessian[i * n + j] + q.hessian[j * n + i]));
            }
        }
        colptr.push(rows.len());
    }
    CscMatrix::new(nv, nv, colptr, rows, vals)
}

/// The rows: equalities (zero cone), inequalities J d − s ≤ −c, slacks ≥ 0, the linear rows
/// a·d ≤ b − a·x, and the bounds with the trust region d ≤ min(u − x, Δ), −d ≤ min(x − l, Δ).
fn constraint_rows(q: &QpData<'_>, elastic: bool, ns: usize) -> Rows {
    let n = q.lin.x.len();
    let mi = q.inequalities;
    let me = q.lin.eval.c.len() - mi;
    let mut trip: Vec<(usize, usize, f64)> = Vec::new();
    let mut b: Vec<f64> = Vec::new();
    let mut row = 0;
    for k in 0..me {
        let i = mi + k;
        for j in 0..n {
            trip.push((row, j, q.lin.jac[i][j]));
        }
        if elastic {
            trip.push((row, n + mi + k, -1.0));
            trip.push((row, n + mi + me + k, 1.0));
        }
        b.push(-q.lin.eval.c[i]);
        row += 1;
    }
    let zero_rows = row;
    for i in 0..mi {
        for j in 0..n {
            trip.push((row, j, q.lin.jac[i][j]));
        }
        if elastic {
            trip.push((row, n + i, -1.0));
        }
        b.push(-q.lin.eval.c[i]);
        row += 1;
    }
    for k in 0..ns {
        trip.push((row, n + k, -1.0));
        b.push(0.0);
        row += 1;
    }
    let linear_start = row;
    for l in q.linear {
        let ax: f64 = l.a.iter().zip(&q.lin.x).map(|(a, x)| a * x).sum();
        for j in 0..n {
            trip.push((row, j, l.a[j]));
        }
        b.push(l.b - ax);
        row += 1;
    }
    let bound_start = row;
    for j in 0..n {
        trip.push((row, j, 1.0));
        b.push((q.upper[j] - q.lin.x[j]).min(q.radius).max(0.0));
        row += 1;
        trip.push((row, j, -1.0));
        b.push((q.lin.x[j] - q.lower[j]).min(q.radius).max(0.0));
        row += 1;
    }
    Rows {
        triplets: trip,
        b,
        zero_rows,
        linear_start,
        bound_start,
    }
}
