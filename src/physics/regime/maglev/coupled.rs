//! The coupled equations of a maglev train over a set of units ("slots"), and their stepping
//! by Lawson's RK4: the modes' own motion exactly, the rest (the cars, the magnets' coupling
//! and loads) by RK4 on top (docs/model.md §12).

use std::cell::RefCell;

use crate::error::{Error, Result};
use crate::physics::crossing::{Coupling, MAX_SAMPLES_PER_UNIT};
use crate::physics::excitation::{Irregularity, Profile, ProfileIntegral};
use crate::physics::guideway::{ModalBasis, SpreadGrid};
use crate::physics::regime::Analysis;
use crate::physics::regime::peaks::free_propagator;
use crate::physics::vehicle::{CarDynamics, MaglevTrain};

/// The fewest steps over one unit.
pub(super) const MIN_STEPS_PER_UNIT: usize = 200;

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
    /// start: the spectral regime's Bloch input (`regime::maglev::spectral`).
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

/// The train, the unit and the speed, arranged for stepping.
pub(super) struct Coupled<'a> {
    pub(super) basis: &'a ModalBasis,
    /// The basis's modes on their one element grid, where they have one (a chain's): the
    /// magnets' shapes of every mode at once, the same bits as the basis's own.
    grid: Option<SpreadGrid>,
    pub(super) car: CarDynamics,
    /// The car's supports, for its own terms −M⁻¹(K y + C ẏ) support by support.
    supports: Supports,
    /// Each frame's vehicle degree of freedom (`frame_dof`).
    frame_dofs: Vec<usize>,
    /// Modes a slot, slots, frames a car, cars.
    pub(super) n: usize,
    pub(super) slots: usize,
    pub(super) frames_per_car: usize,
    pub(super) cars: usize,
    /// Where slot j starts, relative to slot 0, along the first magnet's travel, m: −jU for
    /// the steady state's slots behind, +jU along a line.
    slot_start_m: f64,
    /// Each frame's magnet front edge behind the first magnet's, m.
    offsets_m: Vec<f64>,
    magnet_m: f64,
    /// Where along a unit the shapes' slope jumps (`corner_supports`), m.
    corner_supports_m: Vec<f64>,
    /// The running surface besides the deflection.
    surface: Surface<'a>,
    /// Each frame's static load, N.
    weights_n: Vec<f64>,
    kp: f64,
    cp: f64,
    frame_mass_kg: f64,
    coupled: bool,
    pub(super) unit_m: f64,
    pub(super) v: f64,
}

/// ψ̄ and dψ̄/dx of every frame over every slot's modes at one instant: [frame][slot·n + k],
/// set only on the slots each frame's magnet is on.
#[derive(Clone)]
pub(super) struct Shapes {
    mean: Vec<f64>,
    rate: Vec<f64>,
    /// Each frame's slots with its magnet on them, [first, last + 1) (empty: none).
    on: Vec<(usize, usize)>,
    /// The irregularity's mean under each frame's magnet on each slot and that mean's rate
    /// d/dx, [frame·slots + slot], set where `on` says (`Coupled::surface_under`).
    surf: Vec<[f64; 2]>,
    /// A line profile under the part of each frame's magnet beyond a line's last unit (rigid
    /// ground that carries the profile on), as `surf` (`Coupled::beyond_line`).
    beyond: Vec<[f64; 2]>,
    scratch: Vec<f64>,
}

/// `Shapes` as `Coupled::rhs` reads them: borrowed from a `Shapes`, or from a step kept on
/// `Lawson4`'s tape.
#[derive(Clone, Copy)]
pub(super) struct ShapesRef<'s> {
    mean: &'s [f64],
    rate: &'s [f64],
    on: &'s [(usize, usize)],
    surf: &'s [[f64; 2]],
    beyond: &'s [[f64; 2]],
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

/// One car's supports as the right-hand side meets them: each frame i hangs from the cabin
/// on a secondary spring and damper at lever arm e_i (stroke δ_i = y_c + e_i θ − y_i) and
/// meets the guideway through its primary suspension, so −M⁻¹(K y + C ẏ) is
/// ÿ_i = (s_i − k_p y_i − c_p ẏ_i)/m_f, ÿ_c = −Σ s_i/m_c and θ̈ = −Σ e_i s_i/J for the support
/// forces s_i = k_s δ_i + c_s δ̇_i: `MaglevTrain::car_dynamics`' K and C, support by support
/// (about 70 flops a car of four supports, where the matrices' 22 to 24 nonzeros took 96).
#[derive(Clone, Debug)]
struct Supports {
    /// Each support's lever arm e_i ahead of the cabin's centre, m.
    lever_m: Vec<f64>,
    /// Whether θ is a degree of freedom (after the frames and y_c).
    pitch: bool,
    /// k_s, N/m, and c_s, N·s/m, of each support.
    ks: f64,
    cs: f64,
    /// k_p, N/m, and c_p, N·s/m, of each frame's primary suspension.
    kp: f64,
    cp: f64,
    /// 1/m_f and 1/m_c, 1/kg, and 1/J, 1/(kg·m²).
    inv_frame_kg: f64,
    inv_cabin_kg: f64,
    inv_pitch_kg_m2: f64,
}

impl Supports {
    /// The supports of `train`'s cars, whose K and C are `car`'s.
    fn of(train: &MaglevTrain, car: &CarDynamics) -> Self {
        Supports {
            lever_m: car.lever_m.clone(),
            pitch: car.pitch,
            ks: train.secondary_stiffness_n_per_m,
            cs: train.secondary_damping_ns_per_m,
            kp: train.primary_stiffness_n_per_m,
            cp: train.primary_damping_ns_per_m,
            inv_frame_kg: 1.0 / train.frame_mass_kg,
            inv_cabin_kg: 1.0 / train.cabin_mass_kg,
            inv_pitch_kg_m2: 1.0 / train.cabin_pitch_inertia_kg_m2,
        }
    }

    /// One car's ÿ = −M⁻¹(K y + C ẏ) from its y and ẏ (one column).
    #[inline(always)]
    fn accelerations(&self, y: &[f64], yd: &[f64], ydd: &mut [f64]) {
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
        (s, (s - (self.kp * yi + self.cp * vi)) * self.inv_frame_kg)
    }

    /// `accelerations` for m columns component-major (one car's rows, component a of column
    /// c at a·m + c).
    #[inline(always)]
    fn accelerations_columns(&self, y: &[f64], yd: &[f64], ydd: &mut [f64], m: usize) {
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

/// What the right-hand side also returns for recording: each frame's ū, ū̇ and force.
#[derive(Default)]
pub(super) struct FrameOutputs {
    pub(super) u: Vec<f64>,
    pub(super) ud: Vec<f64>,
    pub(super) force: Vec<f64>,
}

/// One frame's values in every column, `Coupled::rhs`'s scratch.
#[derive(Default)]
pub(super) struct Work {
    u: Vec<f64>,
    ud: Vec<f64>,
    input: Vec<f64>,
    dynamic: Vec<f64>,
    force: Vec<f64>,
}

impl Work {
    fn resize(&mut self, m: usize) {
        for v in [
            &mut self.u,
            &mut self.ud,
            &mut self.input,
            &mut self.dynamic,
            &mut self.force,
        ] {
            v.resize(m, 0.0);
        }
    }
}

impl<'a> Coupled<'a> {
    pub(super) fn new(
        basis: &'a ModalBasis,
        train: &MaglevTrain,
        v: f64,
        coupling: Coupling,
        slots: Slots,
        surface: Surface<'a>,
    ) -> Self {
        let unit_m = basis.unit_length_m();
        let loaded = train.loaded_length_m();
        let (slots, slot_start_m) = match slots {
            Slots::Behind => ((loaded / unit_m).ceil() as usize + 1, -unit_m),
            Slots::Line(units) => (units, unit_m),
        };
        let car = train.car_dynamics();
        let d = car.dofs;
        let frames_per_car = train.frames_per_car();
        let frame_dofs = (0..train.cars * frames_per_car)
            .map(|f| (f / frames_per_car) * d + f % frames_per_car)
            .collect();
        Coupled {
            basis,
            grid: basis.spread_grid(),
            supports: Supports::of(train, &car),
            car,
            frame_dofs,
            n: basis.len(),
            slots,
            slot_start_m,
            frames_per_car,
            cars: train.cars,
            offsets_m: train.magnet_offsets_m(),
            magnet_m: train.magnet_length_m,
            corner_supports_m: Self::corner_supports(basis, matches!(surface, Surface::Spans(_))),
            surface,
            weights_n: train.static_frame_loads_n(),
            kp: train.primary_stiffness_n_per_m,
            cp: train.primary_damping_ns_per_m,
            frame_mass_kg: train.frame_mass_kg,
            coupled: coupling == Coupling::Coupled,
            unit_m,
            v,
        }
    }

    /// The same equations without the static loads: the random part's alone, whose columns
    /// then feel nothing but the surface (and, with a level one, are homogeneous).
    pub(super) fn without_weights(mut self) -> Self {
        self.weights_n.fill(0.0);
        self
    }

    /// The same equations on another running surface.
    pub(super) fn on_surface(mut self, surface: Surface<'a>) -> Self {
        self.corner_supports_m =
            Self::corner_supports(self.basis, matches!(surface, Surface::Spans(_)));
        self.surface = surface;
        self
    }

    /// Each frame's magnet length, m (0: a point).
    pub(super) fn magnet_length_m(&self) -> f64 {
        self.magnet_m
    }
    pub(super) fn frames(&self) -> usize {
        self.offsets_m.len()
    }
    /// Vehicle degrees of freedom.
    pub(super) fn nd(&self) -> usize {
        self.cars * self.car.dofs
    }
    /// Guideway coordinates q over every slot.
    pub(super) fn ng(&self) -> usize {
        self.n * self.slots
    }
    /// The full state's length.
    pub(super) fn dim(&self) -> usize {
        2 * self.nd() + 2 * self.ng()
    }
    /// The entry state's length: the vehicle and slots 1..m−1.
    pub(super) fn entry_dim(&self) -> usize {
        2 * self.nd() + 2 * self.n * (self.slots - 1)
    }
    /// The vehicle dof of frame f.
    pub(super) fn frame_dof(&self, f: usize) -> usize {
        self.frame_dofs[f]
    }

    pub(super) fn shapes(&self) -> Shapes {
        let w = self.frames() * self.ng();
        Shapes {
            mean: vec![0.0; w],
            rate: vec![0.0; w],
            on: vec![(0, 0); self.frames()],
            surf: vec![[0.0; 2]; self.frames() * self.slots],
            beyond: vec![[0.0; 2]; self.frames()],
            scratch: vec![0.0; 2 * self.n],
        }
    }

    /// ψ̄ and dψ̄/dx of every frame on every slot its magnet is on, with the first magnet's
    /// front `s_m` along its travel from slot 0's start.
    pub(super) fn shapes_at(&self, s_m: f64, sh: &mut Shapes) {
        self.shapes_with(s_m, sh, true);
    }

    /// `shapes_at`, with the rates only where `rates` asks (else they are left as they were).
    #[inline(always)]
    fn shapes_with(&self, s_m: f64, sh: &mut Shapes, rates: bool) {
        let (n, ng) = (self.n, self.ng());
        let (lo, hi) = sh.scratch.split_at_mut(n);
        for (f, &a) in self.offsets_m.iter().enumerate() {
            let (mut first, mut last) = (usize::MAX, 0);
            for j in 0..self.slots {
                let front = s_m - j as f64 * self.slot_start_m - a;
                if !self.on_unit(front) {
                    continue;
                }
                let at = f * ng + j * n;
                let (mean, rate) = (&mut sh.mean[at..at + n], &mut sh.rate[at..at + n]);
                let rate = rates.then_some(rate);
                match &self.grid {
                    Some(g) => g.spread_shapes(front, self.magnet_m, mean, rate, lo, hi),
                    None => self
                        .basis
                        .spread_shapes(front, self.magnet_m, mean, rate, lo, hi),
                }
                if let Some(v) = self.surface_value(j, front) {
                    sh.surf[f * self.slots + j] = v;
                }
                first = first.min(j);
                last = j + 1;
            }
            sh.beyond[f] = self.beyond_line(s_m - a);
            // The magnet's slots are contiguous (the fronts are monotone in j).
            sh.on[f] = if first == usize::MAX {
                (0, 0)
            } else {
                (first, last)
            };
        }
    }

    /// The surface under a magnet with its front `front_m` into slot j (none on a level one).
    fn surface_value(&self, j: usize, front_m: f64) -> Option<[f64; 2]> {
        match self.surface {
            Surface::Level => None,
            Surface::Spans(irr) => Some(self.surface_under(irr, front_m)),
            Surface::Line { omega_rad_m, sine } => {
                let x0 = j as f64 * self.slot_start_m;
                Some(self.line_under(omega_rad_m, sine, front_m, x0))
            }
            Surface::Along(p) => Some(self.profile_under(p, front_m, j as f64 * self.slot_start_m)),
        }
    }

    /// A line profile under a magnet with its front `front_m` into a unit that starts at
    /// `x0_m` along the line: as `line_under`, by the profile's running integral (a point
    /// magnet: its value and slope at the front).
    fn profile_under(&self, p: &ProfileIntegral, front_m: f64, x0_m: f64) -> [f64; 2] {
        self.mean_under(front_m, |x| {
            let (y, slope) = p.at(x0_m + x);
            (y, slope, p.integral_to(x0_m + x))
        })
    }

    /// The mean under a magnet with its front `front_m` into a unit of a profile given at a
    /// point of the unit as (value, slope, antiderivative): over the part of the magnet on
    /// the unit, and that mean's rate d/dx, (y(front) − y(rear))/a over the ends on it; a
    /// point magnet's value and slope at its front.
    fn mean_under(&self, front_m: f64, at: impl Fn(f64) -> (f64, f64, f64)) -> [f64; 2] {
        let (u, a) = (self.unit_m, self.magnet_m);
        if a == 0.0 {
            let (y, slope, _) = at(front_m);
            return [y, slope];
        }
        let (lo, hi) = ((front_m - a).max(0.0), front_m.min(u));
        let integral = if hi > lo { at(hi).2 - at(lo).2 } else { 0.0 };
        let mut rate = 0.0;
        if front_m < u {
            rate += at(front_m).0;
        }
        if front_m - a > 0.0 {
            rate -= at(front_m - a).0;
        }
        [integral / a, rate / a]
    }

    /// A line profile under the part of a magnet with its front `front_m` (along the line from
    /// its first unit's start) that is beyond a line's last unit: there the train runs on
    /// rigid ground that carries the profile on, so a magnet leaving the last unit meets no
    /// step. Zero but on a line of units (`Slots::Line`) under a line profile.
    fn beyond_line(&self, front_m: f64) -> [f64; 2] {
        let (Surface::Along(p), true) = (self.surface, self.slot_start_m > 0.0) else {
            return [0.0; 2];
        };
        let end = self.slots as f64 * self.unit_m;
        let a = self.magnet_m;
        if front_m <= end {
            return [0.0; 2];
        }
        if a == 0.0 {
            let (y, slope) = p.at(front_m);
            return [y, slope];
        }
        let rear = front_m - a;
        let integral = p.integral_to(front_m) - p.integral_to(rear.max(end));
        let rate = p.at(front_m).0 - if rear > end { p.at(rear).0 } else { 0.0 };
        [integral / a, rate / a]
    }

    /// The surface values of shapes (their `surf` and `beyond`, with their `on`) set afresh
    /// for this surface, on the slots each magnet is on there, with the first magnet's front
    /// `s_m` along its travel: shapes kept under one surface (`Lawson4::replay`) then serve
    /// another, since the shapes themselves do not depend on it.
    fn surface_at(
        &self,
        s_m: f64,
        on: &[(usize, usize)],
        surf: &mut [[f64; 2]],
        beyond: &mut [[f64; 2]],
    ) {
        if matches!(self.surface, Surface::Level) {
            return;
        }
        for (f, &a) in self.offsets_m.iter().enumerate() {
            let (j0, j1) = on[f];
            beyond[f] = self.beyond_line(s_m - a);
            for j in j0..j1 {
                let front = s_m - j as f64 * self.slot_start_m - a;
                if let Some(v) = self.surface_value(j, front) {
                    surf[f * self.slots + j] = v;
                }
            }
        }
    }

    /// The irregularity under a magnet with its front `front_m` into a unit (Eq. 17's y0, from
    /// each span's start): its mean over the part of the magnet on the unit, (1/a)∫y0 dx (the
    /// part off it is on another slot, which carries its own, or on the level approach), and
    /// that mean's rate d/dx, (y0(front) − y0(rear))/a over the ends on the unit; a point
    /// magnet's y0 and dy0/dx at its front. So a magnet of the sine's wavelength feels none
    /// of it: the mean of a harmonic of wavenumber k over a is sin(ka/2)/(ka/2) of it.
    fn surface_under(&self, irr: &dyn Irregularity, front_m: f64) -> [f64; 2] {
        let (l, u, a) = (self.basis.span_m, self.unit_m, self.magnet_m);
        let spans = self.basis.spans_m.len();
        // Where along its span a point of the unit is (the unit's end is its last span's).
        let local = |x: f64| x - ((x / l).floor().max(0.0) as usize).min(spans - 1) as f64 * l;
        if a == 0.0 {
            let (y, slope) = irr.at(local(front_m), l);
            return [y, slope];
        }
        let (lo, hi) = ((front_m - a).max(0.0), front_m.min(u));
        let mut integral = 0.0;
        for i in 0..spans {
            let s0 = i as f64 * l;
            let s1 = if i + 1 == spans { u } else { s0 + l };
            let (x0, x1) = (lo.max(s0), hi.min(s1));
            if x1 > x0 {
                integral += irr.integral(x0 - s0, x1 - s0, l);
            }
        }
        let mut rate = 0.0;
        if front_m < u {
            rate += irr.at(local(front_m), l).0;
        }
        if front_m - a > 0.0 {
            rate -= irr.at(local(front_m - a), l).0;
        }
        [integral / a, rate / a]
    }

    /// A line cos Ωx (sin Ωx) under a magnet with its front `front_m` into a unit that starts
    /// at `x0_m` along the line: as `surface_under`, its mean over the part of the magnet on
    /// the unit, (sin Ωx₁ − sin Ωx₀)/(Ωa) in closed form, and that mean's rate d/dx; a point
    /// magnet's value and slope at its front. The line runs on across the joints, so the
    /// parts on neighbouring slots add up to the mean over the whole magnet.
    fn line_under(&self, omega: f64, sine: bool, front_m: f64, x0_m: f64) -> [f64; 2] {
        self.mean_under(front_m, |x| {
            let (s, c) = (omega * (x + x0_m)).sin_cos();
            if sine {
                (s, omega * c, -c / omega)
            } else {
                (c, -omega * s, s / omega)
            }
        })
    }

    /// The first magnet's travel, m, where a step from t over h takes its stage shapes: its
    /// middle, and its end's left limit (`joint_eps_m` before it).
    pub(super) fn stage_fronts_m(&self, t: f64, h: f64) -> [f64; 2] {
        [
            self.v * (t + 0.5 * h),
            self.v * (t + h) - self.joint_eps_m(),
        ]
    }

    /// A sliver of travel, m: shapes taken this far after or before a joint are its right
    /// or left limit. A point magnet's ū̇ jumps there (ψ' ≠ 0 at the support), and the
    /// first magnet's front is on a joint at every sample that starts a unit; the sliver is
    /// far above the rounding of v·t and far below anything the shapes resolve.
    pub(super) fn joint_eps_m(&self) -> f64 {
        1e-9 * self.unit_m
    }

    /// The first magnet's travels s in (s0, s1], ascending, at which an end of frame f's
    /// magnet is on a support where the shapes' slope jumps (`corner_supports`), as (s, f).
    /// There ψ̄' (the difference of ψ at the magnet's ends over its length) turns a corner,
    /// and with it ū̇, the frame's acceleration and its force; a point magnet's ū̇ jumps.
    /// Samples either side do not resolve a peak there (docs/model.md §12).
    pub(super) fn corners_between(&self, s0: f64, s1: f64, out: &mut Vec<(f64, usize)>) {
        out.clear();
        let u = self.unit_m;
        let ends: &[f64] = if self.magnet_m > 0.0 {
            &[0.0, self.magnet_m]
        } else {
            &[0.0]
        };
        for &support in &self.corner_supports_m {
            for (f, &a) in self.offsets_m.iter().enumerate() {
                for &e in ends {
                    // s − a − e ≡ support (mod U): the first such s beyond s0.
                    let base = support + a + e;
                    let s = base + ((s0 - base) / u).floor() * u + u;
                    let s = if s - u > s0 { s - u } else { s };
                    if s > s0 && s <= s1 {
                        out.push((s, f));
                    }
                }
            }
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    }

    /// Where along a unit the shapes' slope jumps, m: its joint (one unit's shapes meet the
    /// next's there, at rest or not) and each inner support where a mode's slope differs
    /// either side by more than 1e-6 of the largest (a span simply supported on its own; a
    /// continuous chain's slope is continuous there). Under an irregularity every support:
    /// the profile restarts there, so its slope (and, for a fractional number of half-waves
    /// a span, its value) jumps.
    fn corner_supports(basis: &ModalBasis, irregular: bool) -> Vec<f64> {
        let (n, unit) = (basis.len(), basis.unit_length_m());
        let delta = 1e-9 * unit;
        let (mut left, mut right) = (vec![0.0; n], vec![0.0; n]);
        let mut at = vec![0.0];
        let mut support = 0.0;
        for span in &basis.spans_m[..basis.spans_m.len().saturating_sub(1)] {
            support += span;
            basis.slopes_at(support - delta, &mut left);
            basis.slopes_at(support + delta, &mut right);
            let scale = left
                .iter()
                .chain(&right)
                .fold(0.0f64, |m, x| m.max(x.abs()));
            let jump = left
                .iter()
                .zip(&right)
                .fold(0.0f64, |m, (l, r)| m.max((l - r).abs()));
            if irregular || jump > 1e-6 * scale {
                at.push(support);
            }
        }
        at
    }

    /// Whether a magnet with its front `front_m` into a unit has any of its length on it
    /// (where `ModalBasis::spread_shapes` is not zero).
    fn on_unit(&self, front_m: f64) -> bool {
        if self.magnet_m == 0.0 {
            (0.0..=self.unit_m).contains(&front_m)
        } else {
            front_m > 0.0 && front_m - self.magnet_m < self.unit_m
        }
    }

    /// N(x), the part of ẋ = L x + N(x) that the modes' exact propagation L leaves, with the
    /// shapes of the instant, for `forcing.len()` columns at once, stored component-major
    /// (component i of column c at `i·m + c`): the cars' own motion and what the magnets put
    /// on the cars and the modes. A column's static loads are scaled by its forcing (1: the
    /// particular column; 0: a homogeneous one). Its vehicle half is the whole of ẏ and ÿ.
    /// `rec` records column 0's frame outputs. Each column's arithmetic is the one-column
    /// sum in the same order, so the columns run side by side on the vector units with the
    /// one-column values (a sum here starts from its first term and there from +0, so a sum
    /// that is zero may differ in its sign alone). `dx` must come zeroed: its q̇ part is left
    /// as it is.
    #[inline(always)]
    pub(super) fn rhs(
        &self,
        sh: ShapesRef<'_>,
        x: &[f64],
        forcing: &[f64],
        dx: &mut [f64],
        work: &mut Work,
        rec: Option<&mut FrameOutputs>,
    ) {
        let m = forcing.len();
        if m == 1 {
            return self.rhs_one(sh, x, forcing[0], dx, rec);
        }
        let ([y, yd, q, qd], dyd, dqd) = self.split(x, dx, m);
        self.car_terms(y, yd, dyd, m);
        work.resize(m);
        let mut rec = rec;
        for f in 0..self.frames() {
            self.magnet(sh, f, (y, yd, q, qd), forcing, work);
            let (dof, w) = (self.frame_dof(f), &*work);
            for (a, input) in dyd[dof * m..][..m].iter_mut().zip(&w.input) {
                *a += input / self.frame_mass_kg;
            }
            // Only the slots the magnet is on: elsewhere its ψ̄ is zero.
            let (j0, j1) = sh.on[f];
            let pm = &sh.mean[f * self.ng() + j0 * self.n..f * self.ng() + j1 * self.n];
            for (k, &p) in (j0 * self.n..j1 * self.n).zip(pm) {
                for (d, force) in dqd[k * m..][..m].iter_mut().zip(&w.force) {
                    *d += force * p;
                }
            }
            if let Some(r) = rec.as_deref_mut() {
                r.u[f] = w.u[0];
                r.ud[f] = w.ud[0];
                r.force[f] = forcing[0] * self.weights_n[f] + w.dynamic[0];
            }
        }
    }

    /// The state's parts [y, ẏ, q, q̇] for m columns, and the derivative's ÿ and q̈ parts
    /// once its ẏ part is set (dy = ẏ) and its q̈ part cleared: q̇ and the modes' own
    /// −2ζω q̇ − ω² q are L's. Its q̇ part is N's zero, never written: every derivative
    /// `rhs` is given starts at zero (`Lawson4`'s stages, the recorded runs' own).
    #[allow(clippy::type_complexity)]
    #[inline(always)]
    fn split<'x>(
        &self,
        x: &'x [f64],
        dx: &'x mut [f64],
        m: usize,
    ) -> ([&'x [f64]; 4], &'x mut [f64], &'x mut [f64]) {
        let (nd, ng) = (self.nd() * m, self.ng() * m);
        let (y, rest) = x.split_at(nd);
        let (yd, rest) = rest.split_at(nd);
        let (q, qd) = rest.split_at(ng);
        let (dy, drest) = dx.split_at_mut(nd);
        let (dyd, drest) = drest.split_at_mut(nd);
        let (dq, dqd) = drest.split_at_mut(ng);
        dy.copy_from_slice(yd);
        debug_assert!(dq.iter().all(|&d| d == 0.0), "N has no q̇ part");
        dqd.fill(0.0);
        ([y, yd, q, qd], dyd, dqd)
    }

    /// `rhs` for one column (the recorded runs and the approach from rest), by the same
    /// arithmetic in the same order, so bit for bit the same, without the columns' loops and
    /// slices, which cost more than the sums at m = 1.
    #[inline(always)]
    fn rhs_one(
        &self,
        sh: ShapesRef<'_>,
        x: &[f64],
        forcing: f64,
        dx: &mut [f64],
        rec: Option<&mut FrameOutputs>,
    ) {
        let (ng, n) = (self.ng(), self.n);
        let ([y, yd, q, qd], dyd, dqd) = self.split(x, dx, 1);
        let d = self.car.dofs;
        for ((dyd, y), yd) in dyd
            .chunks_exact_mut(d)
            .zip(y.chunks_exact(d))
            .zip(yd.chunks_exact(d))
        {
            self.supports.accelerations(y, yd, dyd);
        }
        let mut rec = rec;
        for f in 0..self.frames() {
            let (j0, j1) = sh.on[f];
            let (lo, hi) = (f * ng + j0 * n, f * ng + j1 * n);
            let (pm, pr) = (&sh.mean[lo..hi], &sh.rate[lo..hi]);
            let (qs, qds) = (&q[j0 * n..j1 * n], &qd[j0 * n..j1 * n]);
            let (mut u, mut ud) = (0.0, 0.0);
            for (((&p, &r), &a), &b) in pm.iter().zip(pr).zip(qs).zip(qds) {
                u += p * a;
                ud += p * b + self.v * r * a;
            }
            if !matches!(self.surface, Surface::Level) {
                let [r, vr] = self.surface_sum(sh, f);
                u += forcing * r;
                ud += forcing * vr;
            }
            let dof = self.frame_dof(f);
            let input = -self.kp * u - self.cp * ud;
            let dynamic = input - self.kp * y[dof] - self.cp * yd[dof];
            let force = forcing * self.weights_n[f] + if self.coupled { dynamic } else { 0.0 };
            dyd[dof] += input / self.frame_mass_kg;
            for (dst, &p) in dqd[j0 * n..j1 * n].iter_mut().zip(pm) {
                *dst += force * p;
            }
            if let Some(r) = rec.as_deref_mut() {
                r.u[f] = u;
                r.ud[f] = ud;
                r.force[f] = forcing * self.weights_n[f] + dynamic;
            }
        }
    }

    /// Frame f's irregularity over the slots its magnet is on: the mean y0 and its total
    /// rate v dȳ0/dx. It is forcing (a column's share scales it, as it does the weight),
    /// added to ū and ū̇ after their modal sums in both `rhs` paths alike.
    #[inline(always)]
    fn surface_sum(&self, sh: ShapesRef<'_>, f: usize) -> [f64; 2] {
        let (j0, j1) = sh.on[f];
        let (mut r, mut rate) = (0.0, 0.0);
        for s in &sh.surf[f * self.slots + j0..f * self.slots + j1] {
            r += s[0];
            rate += s[1];
        }
        r += sh.beyond[f][0];
        rate += sh.beyond[f][1];
        [r, self.v * rate]
    }

    /// ÿ's own part, −M⁻¹(K y + C ẏ), car by car, into `dyd` (m columns component-major).
    #[inline(always)]
    fn car_terms(&self, y: &[f64], yd: &[f64], dyd: &mut [f64], m: usize) {
        let dm = self.car.dofs * m;
        for ((dyd, y), yd) in dyd
            .chunks_exact_mut(dm)
            .zip(y.chunks_exact(dm))
            .zip(yd.chunks_exact(dm))
        {
            self.supports.accelerations_columns(y, yd, dyd, m);
        }
    }

    /// Frame f's magnet in every column: what it meets of the guideway, ū = Σ ψ̄ q and
    /// ū̇ = Σ ψ̄ q̇ + v Σ ψ̄' q over the slots it is on, the suspension's input −k_p ū − c_p ū̇
    /// to the frame, and the force it puts on the guideway (the static load scaled by the
    /// column's forcing, with the suspension's dynamic force when coupled), into `w`.
    #[inline(always)]
    fn magnet(
        &self,
        sh: ShapesRef<'_>,
        f: usize,
        (y, yd, q, qd): (&[f64], &[f64], &[f64], &[f64]),
        forcing: &[f64],
        w: &mut Work,
    ) {
        let (n, ng, m) = (self.n, self.ng(), forcing.len());
        let (j0, j1) = sh.on[f];
        let (pm, pr) = (
            &sh.mean[f * ng + j0 * n..f * ng + j1 * n],
            &sh.rate[f * ng + j0 * n..f * ng + j1 * n],
        );
        // Each sum starts from its first term, not from columns cleared first (a memset a
        // frame and stage); `rhs_one`'s start from +0: the same values, but for a zero's sign.
        let mut terms = (j0 * n..j1 * n).zip(pm).zip(pr);
        match terms.next() {
            None => {
                w.u.fill(0.0);
                w.ud.fill(0.0);
            }
            Some(((k, &p), &r)) => {
                let vr = self.v * r;
                let (qk, qdk) = (&q[k * m..][..m], &qd[k * m..][..m]);
                for (((u, ud), a), b) in w.u.iter_mut().zip(w.ud.iter_mut()).zip(qk).zip(qdk) {
                    *u = p * a;
                    *ud = p * b + vr * a;
                }
            }
        }
        for ((k, &p), &r) in terms {
            let vr = self.v * r;
            let (qk, qdk) = (&q[k * m..][..m], &qd[k * m..][..m]);
            for (((u, ud), a), b) in w.u.iter_mut().zip(w.ud.iter_mut()).zip(qk).zip(qdk) {
                *u += p * a;
                *ud += p * b + vr * a;
            }
        }
        if !matches!(self.surface, Surface::Level) {
            let [r, vr] = self.surface_sum(sh, f);
            for ((u, ud), g) in w.u.iter_mut().zip(w.ud.iter_mut()).zip(forcing) {
                *u += g * r;
                *ud += g * vr;
            }
        }
        let dof = self.frame_dof(f);
        let (ys, yds) = (&y[dof * m..][..m], &yd[dof * m..][..m]);
        for c in 0..m {
            let input = -self.kp * w.u[c] - self.cp * w.ud[c];
            let dynamic = input - self.kp * ys[c] - self.cp * yds[c];
            w.input[c] = input;
            w.dynamic[c] = dynamic;
            w.force[c] = forcing[c] * self.weights_n[f] + if self.coupled { dynamic } else { 0.0 };
        }
    }

    /// The fastest rate RK4 meets in N, 1/s (an estimate from above): the car's own (a
    /// Gershgorin bound), the stiffening and damping the magnets add to the modes, and the
    /// rates the magnets meet the modes with. The modes' own frequencies are L's, exact.
    pub(super) fn explicit_rate(&self, train: &MaglevTrain) -> f64 {
        let lambda_n = self.basis.modes.last().map_or(0.0, |m| m.shape.lambda());
        let mut load = lambda_n / self.basis.span_m * self.v;
        if self.magnet_m > 0.0 {
            load = load.max(self.v / self.magnet_m);
        }
        // The irregularity's own rate as the magnets meet it.
        match self.surface {
            Surface::Level => {}
            Surface::Spans(irr) => {
                load = load.max(irr.max_wavenumber_rad_per_m(self.basis.span_m) * self.v);
            }
            Surface::Line { omega_rad_m, .. } => load = load.max(omega_rad_m * self.v),
            Surface::Along(p) => load = load.max(p.max_wavenumber_rad_per_m() * self.v),
        }
        // Coupled, the suspension stiffens and damps the modes by k_p G and c_p G, G = Σ_f
        // ψ̄_f ψ̄_fᵀ over every slot's modes; its largest eigenvalue is at most its trace.
        let coupling = if self.coupled {
            let g = self.coupling_trace();
            (self.kp * g).sqrt() + self.cp * g
        } else {
            0.0
        };
        (train.highest_rate() + coupling).max(load)
    }

    /// The largest trace Σ_f |ψ̄_f|² of the coupling over the first magnet's travel along one
    /// unit, sampled at `COUPLING_SAMPLES` positions (the traces vary on the scale of the
    /// highest mode's half wave, several samples apart). On the shipped trains it is 4 to 7
    /// times G's largest eigenvalue; that eigenvalue in its place takes 31 % fewer steps on
    /// the 3-span chain, but its peaks are then four times further from a step four times
    /// finer at 50 km/h (7.5e-4 against 1.8e-4: docs/performance.md §10).
    fn coupling_trace(&self) -> f64 {
        let mut sh = self.shapes();
        let ng = self.ng();
        (0..COUPLING_SAMPLES)
            .map(|k| {
                // ψ̄ alone: the trace needs no rates.
                self.shapes_with(
                    self.unit_m * k as f64 / COUPLING_SAMPLES as f64,
                    &mut sh,
                    false,
                );
                (0..self.frames())
                    .map(|f| {
                        let (j0, j1) = sh.on[f];
                        sh.mean[f * ng + j0 * self.n..f * ng + j1 * self.n]
                            .iter()
                            .map(|p| p * p)
                            .sum::<f64>()
                    })
                    .sum::<f64>()
            })
            .fold(0.0, f64::max)
    }
}

/// Where `Coupled::coupling_trace` samples the first magnet's travel over one unit.
const COUPLING_SAMPLES: usize = 64;

/// Lawson's RK4 over every column at once (the shapes are shared by the columns): with E(τ)
/// the modes' exact free propagation over τ (`free_propagator`; the identity on the vehicle),
/// x(t + h) = E(h) x + h/6 [E(h) k1 + 2 E(h/2) (k2 + k3) + k4], each k_i = N at the stage
/// state the modes have been carried to (J. D. Lawson, SIAM J. Numer. Anal. 4, 1967, 372-380:
/// RK4's order, with the modes' frequencies no longer bounding the step).
pub(super) struct Lawson4 {
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    carried: Vec<f64>,
    /// E(h/2) of each mode, for the step `half_step_s` was built for.
    half: Vec<[f64; 4]>,
    half_step_s: f64,
    /// The start, middle and end shapes of a step computed afresh (`stage_shapes`).
    sh: [Shapes; 3],
    /// Where the next step's start shapes are: `sh[0]`, or a kept step's end on the tape.
    start: Start,
    work: Work,
    tape: Tape,
    /// The slots from this one on are rigid ground (`Shapes::keep_slots_below`).
    rigid_from: usize,
}

/// Where `Lawson4`'s start shapes are. A replayed step's shapes are read on the tape where
/// they are kept; they are copied out only to be limited to rigid ground, or when the tape
/// is about to change.
#[derive(Clone, Copy)]
enum Start {
    Own,
    Tape(usize),
}

impl Start {
    /// The start shapes: `sh[0]`, or the end of the tape's step i.
    fn shapes<'s>(self, tape: &'s Tape, sh: &'s [Shapes; 3]) -> ShapesRef<'s> {
        match (self, tape) {
            (Start::Tape(i), Tape::Keep(t) | Tape::Replay(t, _)) => t.get(2 * i + 1),
            _ => sh[0].view(),
        }
    }
}

/// The shapes each step takes at its middle and end, kept from one pass over a grid for the
/// next pass over the same grid (the steady state's columns, then its recorded period): the
/// same numbers, computed once. Each is kept with its step's t and h, and replayed only for
/// the same step: any other is computed afresh.
enum Tape {
    Off,
    Keep(Kept),
    Replay(Kept, usize),
}

/// The kept steps' shapes, laid end to end: each step's middle and end (shape 2i and 2i + 1),
/// every field of each in one array for all (no allocation a step), with the step (t, h)
/// each belongs to. Its arrays come from and go back to the thread's spares (`TapeArrays`).
struct Kept {
    /// The steps to make room for at the first push.
    room: usize,
    /// Each shape's length in `mean` (and `rate`), `on` (and `beyond`) and `surf`, set at
    /// the first push.
    widths: [usize; 3],
    /// The steps and their shapes.
    a: TapeArrays,
}

/// A tape's arrays: its steps (t, h) and each field of their shapes. A dropped tape's go
/// back to its thread, emptied, for the thread's next tape (`SPARE`). A steady state's fine
/// tape is about 2 MB (the benchmark's train: 472 steps of two shapes of 2 kB), written once
/// an evaluation: fresh from the allocator each time, its pages could be mapped anew at
/// their first write (in the benchmark's loop about 470 page faults an evaluation, a sixth
/// of its time, all of it in the kernel), where reused they are mapped already.
#[derive(Default)]
struct TapeArrays {
    steps: Vec<(f64, f64)>,
    mean: Vec<f64>,
    rate: Vec<f64>,
    on: Vec<(usize, usize)>,
    surf: Vec<[f64; 2]>,
    beyond: Vec<[f64; 2]>,
}

/// The most tapes' arrays a thread keeps: a steady state steps on two tapes at once (the fine
/// grid's and the coarse one's).
const SPARE_TAPES: usize = 2;
/// The most bytes a kept tape's arrays may hold: a larger tape is given back to the allocator
/// rather than held by the thread.
const SPARE_TAPE_BYTES: usize = 32 << 20;

thread_local! {
    /// This thread's spare tapes' arrays (`TapeArrays`).
    static SPARE: RefCell<Vec<TapeArrays>> = const { RefCell::new(Vec::new()) };
}

impl TapeArrays {
    /// The bytes the arrays hold.
    fn bytes(&self) -> usize {
        use std::mem::size_of;
        self.steps.capacity() * size_of::<(f64, f64)>()
            + (self.mean.capacity() + self.rate.capacity()) * size_of::<f64>()
            + self.on.capacity() * size_of::<(usize, usize)>()
            + (self.surf.capacity() + self.beyond.capacity()) * size_of::<[f64; 2]>()
    }

    /// A spare tape's arrays for a tape of `room` steps: the smallest with room for as many
    /// steps, else the largest (grown at the tape's first push); new ones if there is none.
    fn take(room: usize) -> Self {
        SPARE
            .try_with(|spare| {
                let mut spare = spare.try_borrow_mut().ok()?;
                let fits = |a: &TapeArrays| a.steps.capacity() >= room;
                let i = (0..spare.len())
                    .filter(|&i| fits(&spare[i]))
                    .min_by_key(|&i| spare[i].steps.capacity())
                    .or_else(|| (0..spare.len()).max_by_key(|&i| spare[i].steps.capacity()))?;
                Some(spare.swap_remove(i))
            })
            .ok()
            .flatten()
            .unwrap_or_default()
    }

    /// The arrays emptied and kept for the thread's next tape, unless it keeps enough already
    /// or they are larger than `SPARE_TAPE_BYTES`.
    fn give_back(mut self) {
        if self.bytes() > SPARE_TAPE_BYTES {
            return;
        }
        self.steps.clear();
        self.mean.clear();
        self.rate.clear();
        self.on.clear();
        self.surf.clear();
        self.beyond.clear();
        // A thread being torn down keeps nothing: the arrays are then freed.
        let _ = SPARE.try_with(|spare| {
            if let Ok(mut spare) = spare.try_borrow_mut()
                && spare.len() < SPARE_TAPES
            {
                spare.push(self);
            }
        });
    }
}

impl Drop for Kept {
    fn drop(&mut self) {
        std::mem::take(&mut self.a).give_back();
    }
}

impl Kept {
    /// An empty tape that makes room for `room` steps at its first push, in a spare tape's
    /// arrays where the thread has one.
    fn with_room(room: usize) -> Self {
        Kept {
            room,
            widths: [0; 3],
            a: TapeArrays::take(room),
        }
    }

    /// Keeps step (t, h)'s middle and end shapes.
    fn push(&mut self, t: f64, h: f64, shapes: [ShapesRef<'_>; 2]) {
        if self.a.steps.is_empty() {
            let (n, s) = (2 * self.room, shapes[0]);
            self.widths = [s.mean.len(), s.on.len(), s.surf.len()];
            self.a.steps.reserve(self.room);
            self.a.mean.reserve(n * s.mean.len());
            self.a.rate.reserve(n * s.rate.len());
            self.a.on.reserve(n * s.on.len());
            self.a.surf.reserve(n * s.surf.len());
            self.a.beyond.reserve(n * s.beyond.len());
        }
        self.a.steps.push((t, h));
        for s in shapes {
            self.a.mean.extend_from_slice(s.mean);
            self.a.rate.extend_from_slice(s.rate);
            self.a.on.extend_from_slice(s.on);
            self.a.surf.extend_from_slice(s.surf);
            self.a.beyond.extend_from_slice(s.beyond);
        }
    }

    /// Whether kept step i is the step (t, h).
    fn is_step(&self, i: usize, t: f64, h: f64) -> bool {
        self.a.steps.get(i) == Some(&(t, h))
    }

    /// Kept shape k.
    fn get(&self, k: usize) -> ShapesRef<'_> {
        let [w, f, fs] = self.widths;
        ShapesRef {
            mean: &self.a.mean[k * w..][..w],
            rate: &self.a.rate[k * w..][..w],
            on: &self.a.on[k * f..][..f],
            surf: &self.a.surf[k * fs..][..fs],
            beyond: &self.a.beyond[k * f..][..f],
        }
    }

    /// Kept shape k's surface values set for `cp`'s surface, with the first magnet's front
    /// `s_m` (`Coupled::surface_at`).
    fn set_surface(&mut self, cp: &Coupled<'_>, k: usize, s_m: f64) {
        let [_, f, fs] = self.widths;
        let (surf, beyond) = (
            &mut self.a.surf[k * fs..][..fs],
            &mut self.a.beyond[k * f..][..f],
        );
        cp.surface_at(s_m, &self.a.on[k * f..][..f], surf, beyond);
    }

    /// Kept shape k copied into `sh`.
    fn copy_into(&self, k: usize, sh: &mut Shapes) {
        let r = self.get(k);
        sh.mean.copy_from_slice(r.mean);
        sh.rate.copy_from_slice(r.rate);
        sh.on.copy_from_slice(r.on);
        sh.surf.copy_from_slice(r.surf);
        sh.beyond.copy_from_slice(r.beyond);
    }
}

impl Lawson4 {
    pub(super) fn new(cp: &Coupled<'_>) -> Self {
        Lawson4 {
            k: Default::default(),
            tmp: Vec::new(),
            carried: Vec::new(),
            half: Vec::new(),
            half_step_s: f64::NAN,
            sh: [cp.shapes(), cp.shapes(), cp.shapes()],
            start: Start::Own,
            work: Work::default(),
            tape: Tape::Off,
            rigid_from: usize::MAX,
        }
    }

    /// The steps that follow take the slots from `slots` on as rigid ground (None: none is).
    /// The start shapes (`start_shapes_mut`) are the caller's to limit alike.
    pub(super) fn rigid_from(&mut self, slots: Option<usize>) {
        self.rigid_from = slots.unwrap_or(usize::MAX);
    }

    /// Keeps the shapes of the steps that follow, for `replay`: room is made for `steps`
    /// steps at the first (the tape does not grow by copying itself on a pass of that many).
    pub(super) fn keep_shapes(&mut self, steps: usize) {
        self.own_start();
        self.tape = Tape::Keep(Kept::with_room(steps));
    }

    /// Computes and keeps the shapes of `steps` steps of `dt` from t = 0, as `keep_shapes` and
    /// a pass over those steps would, without the pass: the steps that follow replay them.
    pub(super) fn tabulate_shapes(&mut self, cp: &Coupled<'_>, dt: f64, steps: usize) {
        self.own_start();
        let mut kept = Kept::with_room(steps);
        let [_, mid, end] = &mut self.sh;
        for k in 0..steps {
            let t = k as f64 * dt;
            let [s_mid, s_end] = cp.stage_fronts_m(t, dt);
            cp.shapes_at(s_mid, mid);
            cp.shapes_at(s_end, end);
            kept.push(t, dt, [mid.view(), end.view()]);
        }
        self.tape = Tape::Replay(kept, 0);
    }

    /// Takes for its tape the shapes of a grid `ratio` times coarser than the one `fine` keeps
    /// (`steps` steps of `dt`): its step K at t = K·dt is the fine steps ratio·K.. ratio·K +
    /// ratio − 1, so its middle is at the end of fine step ratio·K + ratio/2 − 1 and its end at
    /// the end of fine step ratio·K + ratio − 1. The fine ends are left limits, a sliver
    /// (`Coupled::joint_eps_m`) before their instant: the end is what the coarse grid takes of
    /// its own, but its middle, taken at the instant on its own, is the sliver early. Over a
    /// magnet length that sliver moves the shapes by some 1e-8, and the coarse grid serves only
    /// the unit map the chord iteration corrects (`maglev::steady_entry`). False, and the tape
    /// is left alone, where `fine` keeps no such grid (`ratio` even, and `ratio · steps` steps
    /// kept).
    pub(super) fn take_coarse_tape(
        &mut self,
        fine: &Lawson4,
        ratio: usize,
        (dt, steps): (f64, usize),
    ) -> bool {
        let kept = match &fine.tape {
            Tape::Keep(t) | Tape::Replay(t, _) => t,
            Tape::Off => return false,
        };
        if ratio == 0 || !ratio.is_multiple_of(2) || kept.a.steps.len() != ratio * steps {
            return false;
        }
        self.own_start();
        let mut coarse = Kept::with_room(steps);
        for k in 0..steps {
            let end_of = |i: usize| kept.get(2 * i + 1);
            let (mid, end) = (
                end_of(ratio * k + ratio / 2 - 1),
                end_of(ratio * k + ratio - 1),
            );
            coarse.push(k as f64 * dt, dt, [mid, end]);
        }
        self.tape = Tape::Replay(coarse, 0);
        true
    }

    /// The steps that follow take the kept shapes, from the first kept step on, as long as
    /// they are the same steps (t and h) as those kept; from the first that is not, the
    /// shapes are computed.
    pub(super) fn replay(&mut self) {
        self.own_start();
        self.tape = match std::mem::replace(&mut self.tape, Tape::Off) {
            Tape::Keep(t) | Tape::Replay(t, _) => Tape::Replay(t, 0),
            Tape::Off => Tape::Off,
        };
    }

    /// The start shapes copied off the tape into `sh[0]`, before the tape changes.
    fn own_start(&mut self) {
        if let (Start::Tape(i), Tape::Keep(t) | Tape::Replay(t, _)) = (self.start, &self.tape) {
            t.copy_into(2 * i + 1, &mut self.sh[0]);
        }
        self.start = Start::Own;
    }

    /// The start shapes to be set by the caller (`Coupled::shapes_at`).
    pub(super) fn start_shapes_mut(&mut self) -> &mut Shapes {
        self.start = Start::Own;
        &mut self.sh[0]
    }

    /// `Coupled::rhs` for one column `x` at the start shapes, with its frame outputs (`dx`
    /// as `rhs` takes it: zeroed once, then only ever given to `rhs`).
    pub(super) fn rhs_at_start(
        &mut self,
        cp: &Coupled<'_>,
        x: &[f64],
        dx: &mut [f64],
        rec: &mut FrameOutputs,
    ) {
        let sh = self.start.shapes(&self.tape, &self.sh);
        cp.rhs(sh, x, &[1.0], dx, &mut self.work, Some(rec));
    }

    /// The shapes at the step's middle and end (the end's left limit): the tape's step
    /// where a kept one is replayed (its index), else computed into `sh[1]` and `sh[2]`
    /// (None). With slots of rigid ground, replayed shapes are copied out and limited.
    fn stage_shapes(&mut self, cp: &Coupled<'_>, t: f64, h: f64) -> Option<usize> {
        // Off the kept grid: the rest is not replayed, and a start read on the tape is
        // copied off it before the tape goes.
        if let Tape::Replay(tape, next) = &self.tape
            && !tape.is_step(*next, t, h)
        {
            self.own_start();
            self.tape = Tape::Off;
        }
        let [_, mid, end] = &mut self.sh;
        let rigid = self.rigid_from != usize::MAX;
        let replayed = match &mut self.tape {
            Tape::Replay(tape, next) if tape.is_step(*next, t, h) => {
                let i = *next;
                *next += 1;
                // The kept shapes may have been taken under another surface.
                let [s_mid, s_end] = cp.stage_fronts_m(t, h);
                tape.set_surface(cp, 2 * i, s_mid);
                tape.set_surface(cp, 2 * i + 1, s_end);
                if !rigid {
                    return Some(i);
                }
                tape.copy_into(2 * i, mid);
                tape.copy_into(2 * i + 1, end);
                true
            }
            _ => false,
        };
        if !replayed {
            let [s_mid, s_end] = cp.stage_fronts_m(t, h);
            cp.shapes_at(s_mid, mid);
            cp.shapes_at(s_end, end);
            if let Tape::Keep(kept) = &mut self.tape {
                kept.push(t, h, [mid.view(), end.view()]);
            }
        }
        if rigid {
            mid.keep_slots_below(self.rigid_from);
            end.keep_slots_below(self.rigid_from);
        }
        None
    }

    /// x ← E(h/2) x for m columns component-major: every slot's modes carried freely over
    /// half a step.
    #[inline(always)]
    fn carry(cp: &Coupled<'_>, half: &[[f64; 4]], x: &mut [f64], m: usize) {
        let (v0, ng, n) = (2 * cp.nd() * m, cp.ng() * m, cp.n);
        if n == 0 {
            return;
        }
        let (q, qd) = x[v0..].split_at_mut(ng);
        // Slot by slot, mode by mode: component s·n + k takes mode k's propagator.
        for (qs, qds) in q.chunks_exact_mut(n * m).zip(qd.chunks_exact_mut(n * m)) {
            if m == 1 {
                for ((a, b), p) in qs.iter_mut().zip(qds.iter_mut()).zip(half) {
                    (*a, *b) = (p[0] * *a + p[1] * *b, p[2] * *a + p[3] * *b);
                }
                continue;
            }
            for ((a, b), p) in qs
                .chunks_exact_mut(m)
                .zip(qds.chunks_exact_mut(m))
                .zip(half)
            {
                for (a, b) in a.iter_mut().zip(b) {
                    (*a, *b) = (p[0] * *a + p[1] * *b, p[2] * *a + p[3] * *b);
                }
            }
        }
    }

    /// `dst` ← E(h/2) `src` for m columns component-major: `carry` from `src` into `dst`
    /// rather than in place (no copy of `src` first; the same products, so the same bits).
    #[inline(always)]
    fn carry_into(cp: &Coupled<'_>, half: &[[f64; 4]], src: &[f64], dst: &mut [f64], m: usize) {
        let (v0, ng, n) = (2 * cp.nd() * m, cp.ng() * m, cp.n);
        dst[..v0].copy_from_slice(&src[..v0]);
        if n == 0 {
            return;
        }
        let ((q, qd), (dq, dqd)) = (src[v0..].split_at(ng), dst[v0..].split_at_mut(ng));
        let rotate = |p: &[f64; 4], a: f64, b: f64| (p[0] * a + p[1] * b, p[2] * a + p[3] * b);
        let slots = (q.chunks_exact(n * m).zip(qd.chunks_exact(n * m)))
            .zip(dq.chunks_exact_mut(n * m).zip(dqd.chunks_exact_mut(n * m)));
        for ((qs, qds), (dqs, dqds)) in slots {
            if m == 1 {
                for (((a, b), (da, db)), p) in
                    qs.iter().zip(qds).zip(dqs.iter_mut().zip(dqds)).zip(half)
                {
                    (*da, *db) = rotate(p, *a, *b);
                }
                continue;
            }
            let modes = (qs.chunks_exact(m).zip(qds.chunks_exact(m)))
                .zip(dqs.chunks_exact_mut(m).zip(dqds.chunks_exact_mut(m)))
                .zip(half);
            for (((a, b), (da, db)), p) in modes {
                for ((a, b), (da, db)) in a.iter().zip(b).zip(da.iter_mut().zip(db)) {
                    (*da, *db) = rotate(p, *a, *b);
                }
            }
        }
    }

    /// Steps the columns `cols` (m = `forcing.len()` of them, component-major: component i
    /// of column c at `i·m + c`, each column with its forcing) from t to t + h; the start
    /// shapes must be those at t (their right limit), and those at t + h (their left limit,
    /// `Coupled::joint_eps_m` before) are left as the next start.
    pub(super) fn step(
        &mut self,
        cp: &Coupled<'_>,
        t: f64,
        h: f64,
        cols: &mut [f64],
        forcing: &[f64],
    ) {
        self.step_recording(cp, t, h, cols, forcing, None);
    }

    /// `step`, with column 0's frame outputs at the start taken from the step's first stage
    /// into `rec` (what `Coupled::rhs` gives with them: the same numbers, without a
    /// right-hand side of their own); its derivative is then `start_derivative`.
    pub(super) fn step_recording(
        &mut self,
        cp: &Coupled<'_>,
        t: f64,
        h: f64,
        cols: &mut [f64],
        forcing: &[f64],
        rec: Option<&mut FrameOutputs>,
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: `step_avx2` needs AVX2 alone, and this CPU has it (detected above).
            unsafe { self.step_avx2(cp, t, h, (cols, forcing), rec) };
            return;
        }
        self.step_body(cp, t, h, (cols, forcing), rec);
    }

    /// The derivative at the start of the last step (its first stage), every column.
    pub(super) fn start_derivative(&self) -> &[f64] {
        &self.k[0]
    }

    /// `step_body` compiled for AVX2 as well as the baseline x86-64 the crate is built for:
    /// the same operations, the columns' loops four lanes wide instead of two. Every result
    /// is bit for bit the baseline's (no operation is fused or reordered; only the vectors
    /// widen), so the choice is the CPU's alone.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn step_avx2(
        &mut self,
        cp: &Coupled<'_>,
        t: f64,
        h: f64,
        cols: (&mut [f64], &[f64]),
        rec: Option<&mut FrameOutputs>,
    ) {
        self.step_body(cp, t, h, cols, rec);
    }

    /// `step`'s arithmetic, inlined into each of its builds with the right-hand side and the
    /// modes' propagation.
    #[inline(always)]
    fn step_body(
        &mut self,
        cp: &Coupled<'_>,
        t: f64,
        h: f64,
        (cols, forcing): (&mut [f64], &[f64]),
        rec: Option<&mut FrameOutputs>,
    ) {
        if self.half_step_s != h {
            self.half = cp
                .basis
                .modes
                .iter()
                .map(|m| free_propagator(m.omega_rad_s, m.damping_ratio, 0.5 * h))
                .collect();
            self.half_step_s = h;
        }
        let m = forcing.len();
        // Sized afresh (and zeroed) when the column count changes: the stages' q̇ parts are
        // never written (`Coupled::split`), and a buffer of another width holds other parts
        // where this width's q̇ parts are.
        for v in self.k.iter_mut().chain([&mut self.tmp, &mut self.carried]) {
            if v.len() != cols.len() {
                v.clear();
                v.resize(cols.len(), 0.0);
            }
        }
        let replayed = self.stage_shapes(cp, t, h);
        let Lawson4 {
            k: [k1, k2, k3, k4],
            tmp,
            carried: ex,
            half: e,
            sh,
            start,
            work: w,
            tape,
            ..
        } = self;
        let s0 = start.shapes(tape, sh);
        let [s1, s2] = match (replayed, &*tape) {
            (Some(i), Tape::Keep(t) | Tape::Replay(t, _)) => [t.get(2 * i), t.get(2 * i + 1)],
            _ => [sh[1].view(), sh[2].view()],
        };
        let x = cols;
        cp.rhs(s0, x, forcing, k1, w, rec);
        // k2 at E(h/2)(x + h/2 k1).
        for ((t, x), k) in tmp.iter_mut().zip(&*x).zip(&*k1) {
            *t = x + 0.5 * h * k;
        }
        Self::carry(cp, e, tmp, m);
        cp.rhs(s1, tmp, forcing, k2, w, None);
        // k3 at E(h/2) x + h/2 k2.
        Self::carry_into(cp, e, x, ex, m);
        for ((t, x), k) in tmp.iter_mut().zip(&*ex).zip(&*k2) {
            *t = x + 0.5 * h * k;
        }
        cp.rhs(s1, tmp, forcing, k3, w, None);
        // k4 at E(h/2)(E(h/2) x + h k3).
        for ((t, x), k) in tmp.iter_mut().zip(&*ex).zip(&*k3) {
            *t = x + h * k;
        }
        Self::carry(cp, e, tmp, m);
        cp.rhs(s2, tmp, forcing, k4, w, None);
        // x ← E(h/2)[E(h/2)(x + h/6 k1) + h/3 (k2 + k3)] + h/6 k4.
        for (x, k) in x.iter_mut().zip(&*k1) {
            *x += h / 6.0 * k;
        }
        Self::carry(cp, e, x, m);
        for ((x, a), b) in x.iter_mut().zip(&*k2).zip(&*k3) {
            *x += h / 3.0 * (a + b);
        }
        Self::carry(cp, e, x, m);
        for (x, k) in x.iter_mut().zip(&*k4) {
            *x += h / 6.0 * k;
        }
        // The end is the next step's start.
        *start = match replayed {
            Some(i) => Start::Tape(i),
            None => {
                sh.swap(0, 2);
                Start::Own
            }
        };
    }
}

/// The steps over one unit: ρ·Δt ≤ `max_omega_dt` for the fastest rate of N, and the highest
/// mode sampled at ω_N·Δt ≤ `max_mode_omega_dt` for the peaks read from the samples, at least
/// `MIN_STEPS_PER_UNIT` (or the analysis's explicit count).
pub(super) fn time_grid(
    cp: &Coupled<'_>,
    train: &MaglevTrain,
    analysis: &Analysis,
) -> Result<(f64, usize)> {
    let t_unit = cp.unit_m / cp.v;
    let r = &analysis.resolution;
    let wn = cp.basis.modes.last().map_or(0.0, |m| m.omega_rad_s);
    let rate = cp
        .explicit_rate(train)
        .max(wn * r.max_omega_dt / r.max_mode_omega_dt);
    let steps = match r.steps_per_unit {
        Some(s) => s.max(1),
        None => ((rate * t_unit / r.max_omega_dt).ceil() as usize).max(MIN_STEPS_PER_UNIT),
    };
    let limit = MAX_SAMPLES_PER_UNIT / (cp.ng() + 1);
    if steps > limit {
        return Err(Error::TooManySteps {
            steps,
            limit,
            fastest_rate_rad_s: rate,
            crossing_s: t_unit,
        });
    }
    Ok((t_unit / steps as f64, steps))
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::physics::guideway::{Beam, Guideway, Layout, SpanChain};
    use nalgebra::DMatrix;

    /// The TR06 train: two cars on four frames, magnets of 6.192 m.
    pub(in super::super) fn train() -> MaglevTrain {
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
            primary_stiffness_n_per_m: share * wp * wp,
            primary_damping_ns_per_m: 2.0 * 0.4 * share * wp,
            secondary_stiffness_n_per_m: 3.0e5,
            secondary_damping_ns_per_m: 2.0e4,
        }
    }

    #[test]
    fn a_dropped_tapes_arrays_serve_the_threads_next_tape_and_change_no_bit() {
        // A tape's arrays go back to the thread when it is dropped and the next tape takes
        // them (already written, so no page is mapped anew): the pass on them must be the
        // pass on fresh ones, bit for bit, and the thread keeps no more than two.
        SPARE.with(|s| s.borrow_mut().clear());
        let g = concrete_chain(vec![24.858; 3], true);
        let basis = g.modal_basis().unwrap();
        let t = train();
        let cp = level_behind(&basis, &t);
        let dt = cp.unit_m / cp.v / 300.0;
        let start: Vec<f64> = (0..cp.dim()).map(|i| 1e-4 * (i % 7) as f64).collect();
        // 300 steps kept, then replayed: the states of both passes.
        let pass = |rk: &mut Lawson4| {
            rk.keep_shapes(300);
            let mut states = Vec::new();
            for _ in 0..2 {
                cp.shapes_at(cp.joint_eps_m(), rk.start_shapes_mut());
                let mut x = start.clone();
                for k in 0..300 {
                    rk.step(&cp, k as f64 * dt, dt, &mut x, &[1.0]);
                }
                states.extend_from_slice(&x);
                rk.replay();
            }
            states
        };
        let fresh = pass(&mut Lawson4::new(&cp));
        let kept = SPARE.with(|s| {
            s.borrow()
                .iter()
                .map(|a| a.mean.as_ptr())
                .collect::<Vec<_>>()
        });
        assert_eq!(kept.len(), 1, "the dropped tape's arrays are kept");
        let mut rk = Lawson4::new(&cp);
        let reused = pass(&mut rk);
        let Tape::Replay(tape, _) = &rk.tape else {
            panic!("the pass ends replaying")
        };
        assert_eq!(
            tape.a.mean.as_ptr(),
            kept[0],
            "the next tape took the spare arrays"
        );
        assert!(SPARE.with(|s| s.borrow().is_empty()));
        assert!(fresh.iter().any(|&v| v != 0.0));
        for (i, (a, b)) in reused.iter().zip(&fresh).enumerate() {
            assert!(a.to_bits() == b.to_bits(), "value {i}: {a:e} against {b:e}");
        }
        // Three tapes in use at once, then dropped: two are kept.
        drop(rk);
        let mut held: Vec<_> = (0..3)
            .map(|_| {
                let mut rk = Lawson4::new(&cp);
                rk.keep_shapes(300);
                cp.shapes_at(cp.joint_eps_m(), rk.start_shapes_mut());
                rk.step(&cp, 0.0, dt, &mut start.clone(), &[1.0]);
                rk
            })
            .collect();
        held.clear();
        assert_eq!(SPARE.with(|s| s.borrow().len()), SPARE_TAPES);
    }

    /// The coupled equations of `t` at 400 km/h (111.1 m/s) on a level `basis`, the steady
    /// state's slots.
    fn level_behind<'a>(basis: &'a ModalBasis, t: &MaglevTrain) -> Coupled<'a> {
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
    pub(in super::super) fn chain_and_span() -> [Guideway; 2] {
        [
            concrete_chain(vec![24.858; 3], true),
            Guideway::from(
                Beam::from_first_frequency(Layout::SingleSpan, 24.858, 3752.5, 6.5, 0.02, 4)
                    .unwrap(),
            ),
        ]
    }

    /// A chain of the concrete girder's section (EI 2.45e10 N·m², 3750 kg/m), six modes.
    pub(in super::super) fn concrete_chain(spans_m: Vec<f64>, continuous: bool) -> Guideway {
        Guideway::from(SpanChain::uniform(
            &spans_m, continuous, 2.45e10, 3750.0, 0.02, 6,
        ))
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_avx2_step_gives_the_baseline_steps_bits() {
        // `step` takes its AVX2 build where the CPU has it; the baseline build is
        // `step_body` called here directly. Both step the same 37 columns (each with its own
        // start, the particular one forced) over a tenth of a unit on the 3-span chain, and
        // every value must be the same, bit for bit. On a CPU without AVX2 the AVX2 build is
        // never taken, and the test says so rather than compare a build with itself.
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: step takes the baseline build alone");
            return;
        }
        let g = concrete_chain(vec![24.858; 3], true);
        let basis = g.modal_basis().unwrap();
        let t = train();
        let cp = level_behind(&basis, &t);
        let (d, m) = (cp.dim(), cp.entry_dim() + 1);
        let mut forcing = vec![0.0; m];
        forcing[0] = 1.0;
        let start: Vec<f64> = (0..d * m)
            .map(|i| 1e-3 * ((i * 7919 % 1009) as f64 / 1009.0 - 0.5))
            .collect();
        let dt = cp.unit_m / cp.v / 400.0;
        let run = |avx2: bool, start: &[f64], forcing: &[f64]| {
            let mut rk = Lawson4::new(&cp);
            cp.shapes_at(cp.joint_eps_m(), rk.start_shapes_mut());
            let mut x = start.to_vec();
            for k in 0..40 {
                let t = k as f64 * dt;
                if avx2 {
                    rk.step(&cp, t, dt, &mut x, forcing);
                } else {
                    rk.step_body(&cp, t, dt, (&mut x, forcing), None);
                }
            }
            x
        };
        // The columns side by side, and one column alone (`rhs_one`'s path).
        for (start, forcing) in [(&start[..], &forcing[..]), (&start[..d], &[1.0][..])] {
            let (wide, base) = (run(true, start, forcing), run(false, start, forcing));
            assert!(wide != start, "nothing was stepped");
            for (i, (a, b)) in wide.iter().zip(&base).enumerate() {
                assert!(
                    a.to_bits() == b.to_bits(),
                    "component {i}: {a:e} against {b:e}"
                );
            }
        }
    }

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

    #[test]
    fn a_replay_gives_the_computed_shapes_bits_on_and_off_the_kept_grid() {
        // One column stepped 30 steps with its shapes kept, then the same start replayed:
        // 20 steps on the kept grid, then 10 of another length, where the tape no longer
        // serves and the shapes are computed (the step that leaves it starts from the last
        // replayed step's end). Every value must be a stepper's without a tape, bit for bit.
        let g = concrete_chain(vec![24.858; 3], true);
        let basis = g.modal_basis().unwrap();
        let t = train();
        let cp = level_behind(&basis, &t);
        let start: Vec<f64> = (0..cp.dim())
            .map(|i| 1e-3 * ((i * 7919 % 1009) as f64 / 1009.0 - 0.5))
            .collect();
        let dt = cp.unit_m / cp.v / 400.0;
        let run = |rk: &mut Lawson4, steps: &[(f64, f64)]| {
            cp.shapes_at(cp.joint_eps_m(), rk.start_shapes_mut());
            let mut x = start.clone();
            let mut states = Vec::new();
            for &(t, h) in steps {
                rk.step(&cp, t, h, &mut x, &[1.0]);
                states.extend_from_slice(&x);
            }
            states
        };
        let kept: Vec<(f64, f64)> = (0..30).map(|k| (k as f64 * dt, dt)).collect();
        let mut off = kept[..20].to_vec();
        off.extend((0..10).map(|k| (20.0 * dt + k as f64 * 0.7 * dt, 0.7 * dt)));
        let mut taped = Lawson4::new(&cp);
        taped.keep_shapes(kept.len());
        let first = run(&mut taped, &kept);
        assert_eq!(
            first,
            run(&mut Lawson4::new(&cp), &kept),
            "keeping changed a value"
        );
        taped.replay();
        let replayed = run(&mut taped, &off);
        let fresh = run(&mut Lawson4::new(&cp), &off);
        assert!(replayed.iter().any(|&v| v != 0.0));
        for (i, (a, b)) in replayed.iter().zip(&fresh).enumerate() {
            assert!(a.to_bits() == b.to_bits(), "value {i}: {a:e} against {b:e}");
        }
        // Replayed again on the kept grid after all: the tape was given up where it no
        // longer served, so this pass computes its shapes, and still agrees.
        taped.replay();
        assert_eq!(run(&mut taped, &kept), first);
    }

    #[test]
    fn the_corners_are_every_magnet_ends_crossing_of_every_support_with_a_slope_jump() {
        // Over one unit of the first magnet's travel, taken in 397 unequal pieces, each end
        // of each frame's magnet crosses each support where the slope jumps exactly once:
        // frames × ends × supports corners, each at an s with s − a_f − e ≡ support (mod U)
        // to rounding for its own frame f. Spans simply supported one by one have a slope
        // jump at every support; a continuous chain's inner supports have none, only its
        // joint.
        let t = train();
        let offsets = t.magnet_offsets_m();
        for (continuous, supports) in [(false, vec![0.0, 24.768, 49.536]), (true, vec![0.0])] {
            let chain = concrete_chain(vec![24.768, 24.768, 31.0], continuous);
            let basis = chain.modal_basis().unwrap();
            let cp = level_behind(&basis, &t);
            assert_eq!(cp.corner_supports_m, supports);
            let (u, start) = (cp.unit_m, 3.7);
            let cuts: Vec<f64> = (0..=397)
                .map(|k| start + u * (k as f64 / 397.0).powf(1.3))
                .collect();
            let (mut all, mut piece) = (Vec::new(), Vec::new());
            for w in cuts.windows(2) {
                cp.corners_between(w[0], w[1], &mut piece);
                assert!(piece.iter().all(|&(s, _)| s > w[0] && s <= w[1]));
                all.extend_from_slice(&piece);
            }
            assert_eq!(all.len(), offsets.len() * 2 * supports.len());
            for &(s, f) in &all {
                let a = offsets[f];
                let hits = [0.0, t.magnet_length_m]
                    .iter()
                    .flat_map(|e| supports.iter().map(move |c| (s - a - e - c).rem_euclid(u)))
                    .filter(|r| r.min(u - r) < 1e-9 * u)
                    .count();
                assert_eq!(hits, 1, "s = {s}, frame {f}");
            }
        }
        // Under an irregularity every support is one, a continuous chain's inner ones too:
        // the profile restarts at each.
        let sine = crate::physics::excitation::SineIrregularity {
            depth_m: 0.001,
            length_ratio: 2.0,
        };
        let chain = concrete_chain(vec![24.768; 3], true);
        let basis = chain.modal_basis().unwrap();
        let cp = Coupled::new(
            &basis,
            &t,
            111.1,
            Coupling::Coupled,
            Slots::Behind,
            Surface::Spans(&sine),
        );
        assert_eq!(cp.corner_supports_m, vec![0.0, 24.768, 49.536]);
    }

    #[test]
    fn the_sampled_coupling_trace_bounds_the_couplings_largest_eigenvalue_along_the_travel() {
        // The step rule takes g, the largest trace of G = Σ_f ψ̄_f ψ̄_fᵀ at 64 positions of the
        // first magnet over a unit, for G's largest eigenvalue anywhere. Against G itself
        // (every slot's modes) at 2048 positions: the sampled trace within 3 % of the densely
        // sampled one (3 % on g is at most 3 % on the rate) and never above it, and above G's
        // largest eigenvalue at every position.
        let t = train();
        for g in chain_and_span() {
            let basis = g.modal_basis().unwrap();
            let cp = level_behind(&basis, &t);
            let sampled = cp.coupling_trace();
            let (ng, mut sh) = (cp.ng(), cp.shapes());
            let (mut dense, mut top) = (0.0f64, 0.0f64);
            for k in 0..2048 {
                cp.shapes_at(cp.unit_m * k as f64 / 2048.0, &mut sh);
                let mut gm = DMatrix::<f64>::zeros(ng, ng);
                for f in 0..cp.frames() {
                    // Only the slots the magnet is on hold this position's values.
                    let (j0, j1) = sh.on[f];
                    let mut p = nalgebra::DVector::<f64>::zeros(ng);
                    for i in j0 * cp.n..j1 * cp.n {
                        p[i] = sh.mean[f * ng + i];
                    }
                    gm += &p * p.transpose();
                }
                dense = dense.max(gm.trace());
                top = top.max(gm.symmetric_eigenvalues().max());
            }
            assert!(sampled <= dense * (1.0 + 1e-12), "{sampled} > {dense}");
            assert!(sampled >= 0.97 * dense, "{sampled} against {dense}");
            assert!(
                top <= sampled,
                "largest eigenvalue {top} above the bound {sampled}"
            );
        }
    }
}
