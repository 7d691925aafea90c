//! How a maglev train's equations are laid out over the units ("slots") and where the entry
//! state sits in the full state: shared by the steady state, the run from rest and the
//! spectral regime.

use super::coupled::Coupled;
use super::series::Run;
use super::shapes::{Slots, Surface};
use crate::physics::System;
use crate::physics::excitation::ProfileIntegral;
use crate::physics::guideway::ModalBasis;
use crate::physics::regime::analysis::Analysis;
use crate::physics::vehicle::MaglevTrain;

/// The train's equations over `slots` on `basis`, with the system's irregularity.
pub(super) fn coupled<'a>(
    basis: &'a ModalBasis,
    system: &'a System,
    train: &MaglevTrain,
    speed_m_s: f64,
    analysis: &Analysis,
    slots: Slots,
) -> Coupled<'a> {
    let surface = match system.irregularity.as_deref() {
        Some(irr) => Surface::Spans(irr),
        None => Surface::Level,
    };
    Coupled::new(basis, train, speed_m_s, analysis.coupling, slots, surface)
}

/// The equations on the line profile `line`, if there is one.
pub(super) fn on_line<'a>(cp: Coupled<'a>, line: Option<&'a ProfileIntegral>) -> Coupled<'a> {
    match line {
        Some(p) => cp.on_surface(Surface::Along(p)),
        None => cp,
    }
}

/// Slot j's q over the run's samples `range`, n a sample.
pub(super) fn slot_series(
    cp: &Coupled<'_>,
    run: &Run,
    j: usize,
    range: std::ops::Range<usize>,
) -> Vec<f64> {
    let (n, ng) = (cp.n, cp.ng());
    let mut q = Vec::with_capacity(range.len() * n);
    for k in range {
        q.extend_from_slice(&run.q[k * ng + j * n..][..n]);
    }
    q
}

/// Where entry component j sits in the full state: the vehicle first, then slots 1..m−1's q,
/// then their q̇ (slot 0 enters at rest).
pub(super) fn embed_index(cp: &Coupled<'_>, j: usize) -> usize {
    let (v, g) = (cp.nv(), cp.n * (cp.slots - 1));
    if j < v {
        j
    } else if j < v + g {
        v + cp.n + (j - v)
    } else {
        v + cp.ng() + cp.n + (j - v - g)
    }
}

/// The exit state as the next entry: the vehicle, and slots 0..m−2 become 1..m−1.
pub(super) fn shift(cp: &Coupled<'_>, x: &[f64]) -> Vec<f64> {
    let (v, g) = (cp.nv(), cp.n * (cp.slots - 1));
    let mut e = Vec::with_capacity(cp.entry_dim());
    e.extend_from_slice(&x[..v]);
    e.extend_from_slice(&x[v..v + g]);
    e.extend_from_slice(&x[v + cp.ng()..v + cp.ng() + g]);
    e
}
