//! A train of constant forces moving together: the moving-load train of bridge dynamics
//! (Frýba, *Vibration of Solids and Structures under Moving Loads*, 1972, §1.7; Yang, Yau &
//! Wu, *Vehicle–Bridge Interaction Dynamics*, 2004, Ch. 2). Each force may be spread uniformly
//! over a length, as a magnet's force is over the magnet.
//!
//! The train's loads are positioned by the distance s its front has travelled from the unit's
//! start: load k's front is at s − a_k (a_k its offset behind the first), and it covers
//! [s − a_k − ℓ, s − a_k] for a spread length ℓ (a point at s − a_k when ℓ = 0).

use serde::{Deserialize, Serialize};

use crate::error::{Result, invalid, require_positive};
use crate::physics::guideway::ModalBasis;

/// The most loads a train may have.
pub const MAX_TRAIN_LOADS: usize = 400;

/// A train of constant forces at fixed offsets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForceTrain {
    /// The forces, N (downward positive), from the first.
    pub forces_n: Vec<f64>,
    /// Each force's distance behind the first, m: 0 first, then non-decreasing.
    pub offsets_m: Vec<f64>,
    /// Each force spread uniformly over this length behind its position, m (0: a point).
    pub load_length_m: f64,
}

impl ForceTrain {
    /// Checks every field, naming its key.
    pub fn validate(&self) -> Result<()> {
        let n = self.forces_n.len();
        if n == 0 || n > MAX_TRAIN_LOADS {
            return Err(invalid(
                "forces_N",
                format!("{n} forces"),
                &format!("a list of 1 to {MAX_TRAIN_LOADS} forces"),
            ));
        }
        for &f in &self.forces_n {
            require_positive("forces_N", f)?;
        }
        if self.offsets_m.len() != n {
            return Err(invalid(
                "offsets_m",
                format!("{} offsets", self.offsets_m.len()),
                &format!("one offset per force ({n} here, as forces_N)"),
            ));
        }
        if self.offsets_m[0] != 0.0 {
            return Err(invalid(
                "offsets_m",
                self.offsets_m[0],
                "0 first: the offsets are distances behind the first force",
            ));
        }
        for w in self.offsets_m.windows(2) {
            if !(w[1].is_finite() && w[1] >= w[0]) {
                return Err(invalid(
                    "offsets_m",
                    w[1],
                    "finite distances behind the first, in order (each at least the one before)",
                ));
            }
        }
        if !(self.load_length_m.is_finite() && self.load_length_m >= 0.0) {
            return Err(invalid(
                "load_length_m",
                self.load_length_m,
                "a finite length >= 0 (0: point forces)",
            ));
        }
        Ok(())
    }

    /// The sum of the forces, N.
    pub fn weight_n(&self) -> f64 {
        self.forces_n.iter().sum()
    }

    /// From the first load's front to the last load's rear, m.
    pub fn length_m(&self) -> f64 {
        self.offsets_m.last().copied().unwrap_or(0.0) + self.load_length_m
    }

    /// The generalized forces Q_n = Σ_k F_k ψ̄_n,k into `out`, with the train's front at `s_m`
    /// from the unit's start: ψ̄ is ψ at a point load, or its mean over a spread load's length,
    /// counting only the part on the unit (ψ = 0 off it), from the shapes' exact
    /// antiderivatives (`ModalBasis::spread_shapes`). `scratch` holds three values a mode.
    pub fn generalized_forces(
        &self,
        basis: &ModalBasis,
        s_m: f64,
        out: &mut [f64],
        scratch: &mut [f64],
    ) {
        let n = out.len();
        let (shapes, rest) = scratch.split_at_mut(n);
        let (lo, hi) = rest.split_at_mut(n);
        out.fill(0.0);
        for (&f, &a) in self.forces_n.iter().zip(&self.offsets_m) {
            basis.spread_shapes(s_m - a, self.load_length_m, shapes, None, lo, hi);
            for (o, p) in out.iter_mut().zip(shapes.iter()) {
                *o += f * p;
            }
        }
    }

    /// The loads' total on the unit with the front at `s_m`, N.
    pub fn load_on_unit_n(&self, unit_m: f64, s_m: f64) -> f64 {
        let l = self.load_length_m;
        self.forces_n
            .iter()
            .zip(&self.offsets_m)
            .map(|(&f, &a)| {
                let front = s_m - a;
                if l == 0.0 {
                    if (0.0..=unit_m).contains(&front) {
                        f
                    } else {
                        0.0
                    }
                } else {
                    let on = (front.min(unit_m) - (front - l).max(0.0)).max(0.0);
                    f * on / l
                }
            })
            .sum()
    }
}
