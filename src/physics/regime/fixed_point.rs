//! The fixed point of a unit-to-unit map z ↦ A z + b, which every vehicle's steady state
//! solves (docs/model.md §5, §12): z* = (I − A)⁻¹ b, the spectral radius ρ(A) that says
//! whether a disturbance dies out, and the units a start needs to settle.

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};

/// The unit map's spectral radius ρ(A), or an upper bound of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Radius {
    /// ρ(A), or the bound.
    pub value: f64,
    /// True where `value` is Gelfand's upper bound, not ρ(A) from eigenvalues.
    pub upper_bound: bool,
}

impl Radius {
    pub(super) fn exact(value: f64) -> Self {
        Radius {
            value,
            upper_bound: false,
        }
    }
}

/// z* = (I − A)⁻¹ b and ρ(A) (`spectral_radius`) for any unit map; no steady state when
/// ρ ≥ 1.
pub(super) fn solve_unit_map(a: &DMatrix<f64>, b: &DVector<f64>) -> Result<(DVector<f64>, Radius)> {
    let n = b.len();
    let radius = spectral_radius(a);
    require_contraction(radius)?;
    let i_minus_a = DMatrix::identity(n, n) - a;
    let z = i_minus_a
        .lu()
        .solve(b)
        .ok_or_else(|| Error::Numerical("I − A is singular".into()))?;
    Ok((z, radius))
}

/// No steady state unless ρ < 1 is shown: an error where ρ ≥ 1, or where only an upper bound
/// is known and it is not below 1 (it shows neither that the map contracts nor that it does
/// not).
fn require_contraction(radius: Radius) -> Result<()> {
    let rho = radius.value;
    if !rho.is_finite() {
        return Err(Error::Numerical(
            "the unit-to-unit map is not finite".into(),
        ));
    }
    if rho < 1.0 - 1e-9 {
        return Ok(());
    }
    if radius.upper_bound {
        return Err(Error::Numerical(format!(
            "no eigenvalue solver settled on the unit-to-unit map, and Gelfand's upper bound of \
             its spectral radius, {rho:.6}, is not below 1, so no steady state can be shown; run \
             the case with regime = \"from-rest\" instead"
        )));
    }
    Err(Error::NoSteadyState {
        spectral_radius: rho,
    })
}

/// ρ(A) from the real Schur form. Where nalgebra's QR iteration does not settle within its
/// budget (a maglev train's shift of the units under it is nilpotent, which it can stall on),
/// from faer's eigenvalues (its multishift QR with aggressive early deflation); where neither
/// settles, Gelfand's ‖A^k‖^(1/k) at k = 2^9 by repeated squaring, marked as an upper bound
/// (within a factor cond^(1/512) of ρ).
fn spectral_radius(a: &DMatrix<f64>) -> Radius {
    let n = a.nrows();
    if let Some(s) = nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, 100 * n.max(1)) {
        let e = s.complex_eigenvalues();
        return Radius::exact(e.iter().map(|z| z.norm()).fold(0.0, f64::max));
    }
    let f = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    if let Ok(e) = f.eigenvalues() {
        return Radius::exact(e.iter().map(|z| z.norm()).fold(0.0, f64::max));
    }
    Radius {
        value: gelfand_bound(a),
        upper_bound: true,
    }
}

/// ‖A^512‖^(1/512) (Frobenius), by nine squarings each rescaled to norm 1: ≥ ρ(A).
fn gelfand_bound(a: &DMatrix<f64>) -> f64 {
    let mut m = a.clone();
    let mut log_norm = 0.0;
    for j in 0..10 {
        let s = m.norm();
        if !(s.is_finite() && s > 0.0) {
            return if s == 0.0 { 0.0 } else { f64::INFINITY };
        }
        m /= s;
        log_norm = 2.0 * log_norm + s.ln();
        if j < 9 {
            m = &m * &m;
        }
    }
    (log_norm / 512.0).exp()
}

/// Units until the entry state, from `start`, is within 1e-4 of z* by the unit map `a`,
/// each component on its scale (at most `max_units`).
pub(super) fn units_to_settle(
    a: &DMatrix<f64>,
    z: &DVector<f64>,
    start: DVector<f64>,
    scales: &[f64],
    max_units: usize,
) -> usize {
    let mut e = start - z;
    let mut k = 0;
    while scaled_norm(&e, scales) > 1e-4 && k < max_units {
        e = a * e;
        k += 1;
    }
    k
}

/// The largest component of `e` on its scale.
pub(super) fn scaled_norm(e: &DVector<f64>, scales: &[f64]) -> f64 {
    e.iter()
        .zip(scales)
        .map(|(x, s)| (x / s).abs())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rotation scaled by r (eigenvalues r e^{±iθ}) beside a nilpotent shift of size s.
    fn rotation_beside_shift(r: f64, theta: f64, s: usize) -> DMatrix<f64> {
        let mut a = DMatrix::zeros(2 + s, 2 + s);
        let (c, si) = (r * theta.cos(), r * theta.sin());
        a[(0, 0)] = c;
        a[(0, 1)] = -si;
        a[(1, 0)] = si;
        a[(1, 1)] = c;
        for i in 1..s {
            a[(2 + i, 2 + i - 1)] = 1.0;
        }
        a
    }

    #[test]
    fn the_radius_of_a_rotation_beside_a_nilpotent_shift_is_the_rotations_from_eigenvalues() {
        // The shape of a train's unit map: contracting vehicle dynamics beside the shift of the
        // units under the train, which has only zero eigenvalues.
        for s in [0, 3, 12] {
            let r = spectral_radius(&rotation_beside_shift(0.6, 0.7, s));
            assert!(!r.upper_bound, "shift {s}");
            assert!((r.value - 0.6).abs() < 1e-9, "shift {s}: {}", r.value);
        }
    }

    #[test]
    fn only_a_shown_contraction_gives_a_steady_state_and_a_bound_is_not_called_a_radius() {
        let at = |value, upper_bound| require_contraction(Radius { value, upper_bound });
        assert!(at(0.73, false).is_ok());
        assert!(
            at(0.73, true).is_ok(),
            "a bound below 1 shows the contraction"
        );
        // ρ ≥ 1 from eigenvalues: no steady state, with the radius.
        match at(1.02, false) {
            Err(Error::NoSteadyState { spectral_radius }) => assert_eq!(spectral_radius, 1.02),
            other => panic!("{other:?}"),
        }
        // A bound ≥ 1 shows nothing: the error says it is a bound and what to do instead.
        match at(1.02, true) {
            Err(Error::Numerical(m)) => {
                assert!(m.contains("upper bound") && m.contains("1.020000"), "{m}");
                assert!(m.contains("regime = \"from-rest\""), "{m}");
                assert!(!m.contains("  "), "one space between words: {m}");
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(at(f64::NAN, false), Err(Error::Numerical(_))));
    }

    #[test]
    fn gelfands_bound_is_above_the_radius_of_a_non_normal_map_and_close_to_it() {
        // ρ = 0.5 and a coupling 200 times the diagonal: A^k's corner is 500 (0.5^k − 0.3^k),
        // so ‖A^512‖^(1/512) = 0.5 · 500^(1/512) ≈ 0.5 · 1.012.
        let a = DMatrix::from_row_slice(2, 2, &[0.5, 100.0, 0.0, 0.3]);
        let b = gelfand_bound(&a);
        assert!((0.5..0.5 * 1.03).contains(&b), "{b}");
        assert_eq!(gelfand_bound(&DMatrix::zeros(3, 3)), 0.0);
    }
}
