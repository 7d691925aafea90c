//! What the magnets meet at one instant, as the right-hand side reads it: ψ̄ and dψ̄/dx of
//! every frame over every slot's modes and the running surface under each magnet (`Shapes`,
//! borrowed as `ShapesRef`), over the units a state carries (`Slots`) on a `Surface`.

use crate::physics::excitation::{Irregularity, ProfileIntegral};

/// Which units the state carries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Slots {
    /// The steady state's: slot 0 is the unit the first magnet's front is on, slot j the unit
    /// it entered j units earlier, as many as the train can load at once.
    Behind,
    /// A line of this many units from rest: slot j is unit j of the line, whose start the
    /// first magnet's front reaches j units of travel after t = 0.
    Line(usize),
}

/// The running surface the magnets meet besides the guideway's deflection.
#[derive(Clone, Copy, Debug)]
pub(super) enum Surface<'a> {
    /// Level.
    Level,
    /// Eq. 17's y0, restarting at every span's start (the report's sine).
    Spans(&'a dyn Irregularity),
    /// One line of a random profile along the whole line, cos Ωx (or sin Ωx), x from slot 0's
    /// start: the spectral regime's Bloch input (the maglev `spectral` room).
    Line {
        /// Ω, rad/m.
        omega_rad_m: f64,
        /// sin Ωx rather than cos Ωx.
        sine: bool,
    },
    /// A profile along the whole line (roughness realisations, measured profiles, vertical
    /// curves), x from slot 0's start, with its running integral: the line regime's.
    Along(&'a ProfileIntegral),
}

/// ψ̄ and dψ̄/dx of every frame over every slot's modes at one instant: [frame][slot·n + k],
/// set only on the slots each frame's magnet is on.
#[derive(Clone)]
pub(super) struct Shapes {
    pub(super) mean: Vec<f64>,
    pub(super) rate: Vec<f64>,
    /// Each frame's slots with its magnet on them, [first, last + 1) (empty: none).
    pub(super) on: Vec<(usize, usize)>,
    /// The irregularity's mean under each frame's magnet on each slot and that mean's rate
    /// d/dx, [frame·slots + slot], set where `on` says (`Coupled::surface_under`).
    pub(super) surf: Vec<[f64; 2]>,
    /// A line profile under the part of each frame's magnet beyond a line's last unit (rigid
    /// ground that carries the profile on), as `surf` (`Coupled::beyond_line`).
    pub(super) beyond: Vec<[f64; 2]>,
    pub(super) scratch: Vec<f64>,
}

/// `Shapes` as `Coupled::rhs` reads them: borrowed from a `Shapes`, or from a step kept on
/// `Lawson4`'s tape.
#[derive(Clone, Copy)]
pub(super) struct ShapesRef<'s> {
    pub(super) mean: &'s [f64],
    pub(super) rate: &'s [f64],
    pub(super) on: &'s [(usize, usize)],
    pub(super) surf: &'s [[f64; 2]],
    pub(super) beyond: &'s [[f64; 2]],
}

impl Shapes {
    /// These shapes as `rhs` reads them.
    pub(super) fn view(&self) -> ShapesRef<'_> {
        ShapesRef {
            mean: &self.mean,
            rate: &self.rate,
            on: &self.on,
            surf: &self.surf,
            beyond: &self.beyond,
        }
    }

    /// Takes every magnet off the slots from `slots` on: those are rigid ground (the approach
    /// of a run from rest), neither deflected by the magnets nor felt by them.
    pub(super) fn keep_slots_below(&mut self, slots: usize) {
        for on in &mut self.on {
            on.1 = on.1.min(slots);
            on.0 = on.0.min(on.1);
        }
    }
}
