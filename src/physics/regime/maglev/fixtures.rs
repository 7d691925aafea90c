//! The train and guideways the maglev wing's unit tests run on.

use super::coupled::Coupled;
use super::shapes::{Slots, Surface};
use crate::physics::crossing::Coupling;
use crate::physics::guideway::{Beam, Guideway, Layout, ModalBasis, SpanChain};
use crate::physics::vehicle::{Levitation, MaglevTrain, Passive};

/// The TR06 train: two cars on four frames, magnets of 6.192 m.
pub(super) fn train() -> MaglevTrain {
    let (mf, mc) = (8000.0, 29_200.0);
    let share = mf + mc / 4.0;
    let wp = 2.0 * std::f64::consts::PI * 7.0;
    let frames = MaglevTrain::evenly_spaced(25.5, 4);
    MaglevTrain {
        cars: 2,
        car_length_m: 25.5,
        secondary_positions_m: frames.clone(),
        frame_positions_m: frames,
        magnet_length_m: 6.192,
        frame_mass_kg: mf,
        cabin_mass_kg: mc,
        cabin_pitch_inertia_kg_m2: 1.6e6,
        levitation: Levitation::Passive(Passive {
            stiffness_n_per_m: share * wp * wp,
            damping_ns_per_m: 2.0 * 0.4 * share * wp,
        }),
        secondary_stiffness_n_per_m: 3.0e5,
        secondary_damping_ns_per_m: 2.0e4,
    }
}

/// The coupled equations of `t` at 400 km/h (111.1 m/s) on a level `basis`, the steady
/// state's slots.
pub(super) fn level_behind<'a>(basis: &'a ModalBasis, t: &MaglevTrain) -> Coupled<'a> {
    Coupled::new(
        basis,
        t,
        111.1,
        Coupling::Coupled,
        Slots::Behind,
        Surface::Level,
    )
}

/// The 3-span continuous concrete chain (six modes) and the single concrete span (four
/// modes) of 24.858 m the train's tests run on.
pub(super) fn chain_and_span() -> [Guideway; 2] {
    [
        concrete_chain(vec![24.858; 3], true),
        Guideway::from(
            Beam::from_first_frequency(Layout::SingleSpan, 24.858, 3752.5, 6.5, 0.02, 4).unwrap(),
        ),
    ]
}

/// A chain of the concrete girder's section (EI 2.45e10 N·m², 3750 kg/m), six modes.
pub(super) fn concrete_chain(spans_m: Vec<f64>, continuous: bool) -> Guideway {
    Guideway::from(SpanChain::uniform(
        &spans_m, continuous, 2.45e10, 3750.0, 0.02, 6,
    ))
}
