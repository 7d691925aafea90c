//! One car's own terms −M⁻¹(K y + C ẏ), support by support, as the train's right-hand side
//! meets them (docs/model.md §12).

use crate::physics::vehicle::{CarDynamics, LinearStage, MaglevTrain};

/// One car's supports as the right-hand side meets them: each frame i hangs from the cabin
/// on a secondary spring and damper at lever arm e_i (stroke δ_i = y_c + e_i θ − y_i) and
/// meets the guideway through its levitation stage, so −M⁻¹(K y + C ẏ) is
/// ÿ_i = (s_i − k_y y_i − c_y ẏ_i)/m_f (the stage's own part, `LinearStage::restoring`),
/// ÿ_c = −Σ s_i/m_c and θ̈ = −Σ e_i s_i/J for the support
/// forces s_i = k_s δ_i + c_s δ̇_i: `MaglevTrain::car_dynamics`' K and C, support by support
/// (about 70 flops a car of four supports, where the matrices' 22 to 24 nonzeros took 96).
#[derive(Clone, Debug)]
pub(super) struct Supports {
    /// Each support's lever arm e_i ahead of the cabin's centre, m.
    lever_m: Vec<f64>,
    /// Whether θ is a degree of freedom (after the frames and y_c).
    pitch: bool,
    /// k_s, N/m, and c_s, N·s/m, of each support.
    ks: f64,
    cs: f64,
    /// Each frame's stage about its operating point (its own part k_y y + c_y ẏ).
    stage: LinearStage,
    /// 1/m_f and 1/m_c, 1/kg, and 1/J, 1/(kg·m²).
    inv_frame_kg: f64,
    inv_cabin_kg: f64,
    inv_pitch_kg_m2: f64,
}

impl Supports {
    /// The supports of `train`'s cars, whose K and C are `car`'s.
    pub(super) fn of(train: &MaglevTrain, car: &CarDynamics) -> Self {
        Supports {
            lever_m: car.lever_m.clone(),
            pitch: car.pitch,
            ks: train.secondary_stiffness_n_per_m,
            cs: train.secondary_damping_ns_per_m,
            stage: car.stage,
            inv_frame_kg: 1.0 / train.frame_mass_kg,
            inv_cabin_kg: 1.0 / train.cabin_mass_kg,
            inv_pitch_kg_m2: 1.0 / train.cabin_pitch_inertia_kg_m2,
        }
    }

    /// One car's ÿ = −M⁻¹(K y + C ẏ) from its y and ẏ (one column).
    #[inline(always)]
    pub(super) fn accelerations(&self, y: &[f64], yd: &[f64], ydd: &mut [f64]) {
        if self.pitch {
            self.one::<true>(y, yd, ydd);
        } else {
            self.one::<false>(y, yd, ydd);
        }
    }

    /// `accelerations` with θ (PITCH) or without, in scalars.
    #[inline(always)]
    fn one<const PITCH: bool>(&self, y: &[f64], yd: &[f64], ydd: &mut [f64]) {
        let nf = self.lever_m.len();
        let (at, rate) = if PITCH {
            ([y[nf], y[nf + 1]], [yd[nf], yd[nf + 1]])
        } else {
            ([y[nf], 0.0], [yd[nf], 0.0])
        };
        let (mut sum, mut moment) = (0.0, 0.0);
        for (i, &e) in self.lever_m.iter().enumerate() {
            let (s, acc) =
                self.support::<PITCH>(e, [at[0], at[1], y[i]], [rate[0], rate[1], yd[i]]);
            ydd[i] = acc;
            sum += s;
            if PITCH {
                moment += e * s;
            }
        }
        ydd[nf] = -sum * self.inv_cabin_kg;
        if PITCH {
            ydd[nf + 1] = -moment * self.inv_pitch_kg_m2;
        }
    }

    /// Support i's force s_i = k_s δ_i + c_s δ̇_i on its frame (δ_i = y_c + e_i θ − y_i, from
    /// [y_c, θ, y_i] and their rates; θ left out without PITCH) and the frame's ÿ_i.
    #[inline(always)]
    fn support<const PITCH: bool>(
        &self,
        e: f64,
        [yc, th, yi]: [f64; 3],
        [vc, vt, vi]: [f64; 3],
    ) -> (f64, f64) {
        let (d, dd) = if PITCH {
            (yc + e * th - yi, vc + e * vt - vi)
        } else {
            (yc - yi, vc - vi)
        };
        let s = self.ks * d + self.cs * dd;
        (s, (s - self.stage.restoring(yi, vi)) * self.inv_frame_kg)
    }

    /// `accelerations` for m columns component-major (one car's rows, component a of column
    /// c at a·m + c).
    #[inline(always)]
    pub(super) fn accelerations_columns(&self, y: &[f64], yd: &[f64], ydd: &mut [f64], m: usize) {
        if self.pitch {
            self.columns::<true>(y, yd, ydd, m);
        } else {
            self.columns::<false>(y, yd, ydd, m);
        }
    }

    /// `accelerations_columns` with θ (PITCH) or without: each column's arithmetic is `one`'s
    /// in the same order, so a column stepped with others has the bits of one stepped alone.
    #[inline(always)]
    fn columns<const PITCH: bool>(&self, y: &[f64], yd: &[f64], ydd: &mut [f64], m: usize) {
        let nf = self.lever_m.len();
        let (frames, rest) = ydd.split_at_mut(nf * m);
        let (sum, rest) = rest.split_at_mut(m);
        let moment = &mut rest[..if PITCH { m } else { 0 }];
        let (yc, ydc) = (&y[nf * m..][..m], &yd[nf * m..][..m]);
        let (th, thd) = if PITCH {
            (&y[(nf + 1) * m..][..m], &yd[(nf + 1) * m..][..m])
        } else {
            (&y[..0], &yd[..0])
        };
        sum.fill(0.0);
        moment.fill(0.0);
        for (i, &e) in self.lever_m.iter().enumerate() {
            let (yi, ydi) = (&y[i * m..][..m], &yd[i * m..][..m]);
            let row = &mut frames[i * m..][..m];
            for c in 0..m {
                let (pt, vt) = if PITCH { (th[c], thd[c]) } else { (0.0, 0.0) };
                let (s, acc) = self.support::<PITCH>(e, [yc[c], pt, yi[c]], [ydc[c], vt, ydi[c]]);
                row[c] = acc;
                sum[c] += s;
                if PITCH {
                    moment[c] += e * s;
                }
            }
        }
        for s in sum.iter_mut() {
            *s = -*s * self.inv_cabin_kg;
        }
        for t in moment.iter_mut() {
            *t = -*t * self.inv_pitch_kg_m2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::*;
    use super::*;

    #[test]
    fn the_supports_give_the_cars_matrices_terms_and_a_column_among_others_its_own_bits() {
        // `Supports` computes −M⁻¹(K y + C ẏ) support by support; `car_dynamics` assembles
        // K and C from the same supports. They must agree to rounding, the sums being
        // associated differently and M⁻¹ applied at another point: to 1e-14 of the terms' own
        // size (Σ|M⁻¹K_ab y_b| + |M⁻¹C_ab ẏ_b|; measured 6e-16, so some 16 times that for other
        // trains' cancellations, while a wrong or missing term is of the order of a term).
        // With and without the pitch (four supports along the car; one at its centre), and
        // the columns' path at m = 5 must give each column the one-column path's bits.
        let pitched = train();
        let centred = MaglevTrain {
            cars: 1,
            secondary_positions_m: vec![12.75],
            frame_positions_m: vec![12.75],
            ..train()
        };
        for t in [pitched, centred] {
            let car = t.car_dynamics();
            assert_eq!(car.pitch, t.frame_positions_m.len() > 1);
            let sup = Supports::of(&t, &car);
            let d = car.dofs;
            let m = 5;
            let state = |i: usize| 1e-3 * ((i * 7919 % 1009) as f64 / 1009.0 - 0.5);
            let (y, yd): (Vec<f64>, Vec<f64>) = ((0..d * m).map(state).collect(), {
                (0..d * m).map(|i| state(i + 501) * 50.0).collect()
            });
            let mut cols = vec![f64::NAN; d * m];
            sup.accelerations_columns(&y, &yd, &mut cols, m);
            for c in 0..m {
                let (yc, ydc): (Vec<f64>, Vec<f64>) = (
                    (0..d).map(|a| y[a * m + c]).collect(),
                    (0..d).map(|a| yd[a * m + c]).collect(),
                );
                let mut one = vec![f64::NAN; d];
                sup.accelerations(&yc, &ydc, &mut one);
                for a in 0..d {
                    let (mut want, mut size) = (0.0, 0.0);
                    for b in 0..d {
                        let (k, damp) = (
                            car.minv_k[a * d + b] * yc[b],
                            car.minv_c[a * d + b] * ydc[b],
                        );
                        want -= k + damp;
                        size += k.abs() + damp.abs();
                    }
                    assert!(size > 0.0, "row {a} has no terms");
                    assert!(
                        (one[a] - want).abs() <= 1e-14 * size,
                        "dof {a}, column {c}: {:e} against the matrices' {want:e} (terms {size:e})",
                        one[a]
                    );
                    assert_eq!(
                        cols[a * m + c].to_bits(),
                        one[a].to_bits(),
                        "dof {a}, column {c}"
                    );
                }
            }
        }
    }
}
