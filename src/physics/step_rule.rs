//! The one step rule every time-stepped regime uses: how many steps a unit crossing takes
//! from the rates its integrator must resolve, and the bound on what a crossing may record.
//! Each model finds its own rates (`crossing::steps_per_unit` for a point vehicle,
//! `Coupled::explicit_rate` for a maglev train, a train of forces' load rates); this turns them
//! into a count alike for all.

use crate::error::{Error, Result};

/// The steps over one unit's crossing time t: the explicit count if one is given (at least 1),
/// else the most over the rates of ⌈ρ t / (ρΔt)⌉ for each rate ρ and the ρΔt it must keep, and
/// at least `floor`; then rounded up to a multiple of `multiple_of` (a point vehicle's: the
/// spans, so that every inner support of equal spans is a node).
#[derive(Clone, Copy, Debug)]
pub struct StepRule<'a> {
    /// Each rate ρ (rad/s or 1/s) with the largest ρ·Δt it may take.
    pub rates: &'a [(f64, f64)],
    /// The fewest steps over a unit.
    pub floor: usize,
    /// The count is a multiple of this (1: any count).
    pub multiple_of: usize,
}

impl StepRule<'_> {
    /// The steps over a crossing of `t_unit_s`, or `explicit` where the case sets them.
    pub fn steps(&self, t_unit_s: f64, explicit: Option<usize>) -> usize {
        let mut steps = match explicit {
            Some(s) => s.max(1),
            None => {
                let by_rate = self
                    .rates
                    .iter()
                    .map(|&(rate, rate_dt)| rate * t_unit_s / rate_dt)
                    .fold(0.0, f64::max);
                (by_rate.ceil() as usize).max(self.floor)
            }
        };
        let k = self.multiple_of.max(1);
        if !steps.is_multiple_of(k) {
            steps += k - steps % k;
        }
        steps
    }
}

/// Refuses a count of steps above `limit` (what a crossing may record), with the fastest rate
/// ρ that set it and the crossing time: an input's consequence (a very slow speed, a very fine
/// resolution, many modes), not a failure of the numerics.
pub fn within_limit(steps: usize, limit: usize, rate_rad_s: f64, crossing_s: f64) -> Result<usize> {
    if steps > limit {
        return Err(Error::TooManySteps {
            steps,
            limit,
            fastest_rate_rad_s: rate_rad_s,
            crossing_s,
        });
    }
    Ok(steps)
}
