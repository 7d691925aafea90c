//! The coupled equations of a maglev train over a set of units ("slots"): the cars, the
//! magnets' coupling to every slot's modes and their loads, on a running surface
//! (docs/model.md §12). Their stepping is `stepper`'s, the cars' own terms `supports`'.

use crate::physics::crossing::Coupling;
use crate::physics::excitation::{Irregularity, Profile, ProfileIntegral};
use crate::physics::guideway::{ModalBasis, SpreadGrid};
use crate::physics::vehicle::{CarDynamics, LinearStage, MAX_STAGE_STATES, MaglevTrain};

use super::shapes::{Shapes, ShapesRef, Slots, Surface};
use super::supports::Supports;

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
    /// Each frame's levitation stage about its operating point.
    stage: LinearStage,
    frame_mass_kg: f64,
    coupled: bool,
    pub(super) unit_m: f64,
    pub(super) v: f64,
}

/// The state's parts for m columns, component-major: the cars' y and ẏ, the stages' states z
/// (frame by frame), every slot's q and q̇.
pub(super) struct Parts<'x> {
    y: &'x [f64],
    yd: &'x [f64],
    z: &'x [f64],
    q: &'x [f64],
    qd: &'x [f64],
}

/// The derivative's parts N writes: ÿ, ż and q̈.
struct Rates<'x> {
    dyd: &'x mut [f64],
    dz: &'x mut [f64],
    dqd: &'x mut [f64],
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
        let stage = car.stage;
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
            stage,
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
    /// The stages' internal states over every frame (`stage_states` a frame).
    pub(super) fn nz(&self) -> usize {
        self.frames() * self.stage.states
    }
    /// Each frame's stage about its operating point.
    pub(super) fn stage(&self) -> &LinearStage {
        &self.stage
    }
    /// The internal states of one frame's stage.
    pub(super) fn stage_states(&self) -> usize {
        self.stage.states
    }
    /// The vehicle's part of the state: [y, ẏ, z], the stages' states z after the cars'.
    pub(super) fn nv(&self) -> usize {
        2 * self.nd() + self.nz()
    }
    /// The full state's length, [y, ẏ, z, q, q̇].
    pub(super) fn dim(&self) -> usize {
        self.nv() + 2 * self.ng()
    }
    /// The entry state's length: the vehicle and slots 1..m−1.
    pub(super) fn entry_dim(&self) -> usize {
        self.nv() + 2 * self.n * (self.slots - 1)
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
    pub(super) fn surface_at(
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
    /// (component i of column c at `i·m + c`): the cars' own motion, the stages' internal
    /// states and what the magnets put on the cars and the modes. A column's static loads are
    /// scaled by its forcing (1: the particular column; 0: a homogeneous one). Its vehicle
    /// part is the whole of ẏ, ÿ and ż. `rec` records column 0's frame outputs. Each
    /// column's arithmetic is the one-column sum in the same order, so the columns run side
    /// by side on the vector units with the one-column values (a sum here starts from its
    /// first term and there from +0, so a sum that is zero may differ in its sign alone).
    /// `dx` must come zeroed: its q̇ part is left as it is.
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
        // A stage without states takes the paths compiled without them (STATES false), whose
        // arithmetic is the passive spring's alone.
        match (forcing.len(), self.stage.states > 0) {
            (1, false) => self.rhs_one::<false>(sh, x, forcing[0], dx, rec),
            (1, true) => self.rhs_one::<true>(sh, x, forcing[0], dx, rec),
            (_, false) => self.rhs_columns::<false>(sh, x, forcing, dx, work, rec),
            (_, true) => self.rhs_columns::<true>(sh, x, forcing, dx, work, rec),
        }
    }

    /// `rhs` for m > 1 columns; STATES: whether the stage has internal states.
    #[inline(always)]
    fn rhs_columns<const STATES: bool>(
        &self,
        sh: ShapesRef<'_>,
        x: &[f64],
        forcing: &[f64],
        dx: &mut [f64],
        work: &mut Work,
        rec: Option<&mut FrameOutputs>,
    ) {
        let m = forcing.len();
        let (p, r) = self.split(x, dx, m);
        self.car_terms(p.y, p.yd, r.dyd, m);
        work.resize(m);
        let mut rec = rec;
        for f in 0..self.frames() {
            self.magnet::<STATES>(sh, f, &p, forcing, work);
            let (dof, w) = (self.frame_dof(f), &*work);
            for (a, input) in r.dyd[dof * m..][..m].iter_mut().zip(&w.input) {
                *a += input / self.frame_mass_kg;
            }
            if STATES {
                self.stage_rates_columns(f, &p, &w.u, &w.ud, &*r.dyd, &mut *r.dz, m);
            }
            // Only the slots the magnet is on: elsewhere its ψ̄ is zero.
            let (j0, j1) = sh.on[f];
            let pm = &sh.mean[f * self.ng() + j0 * self.n..f * self.ng() + j1 * self.n];
            for (k, &p) in (j0 * self.n..j1 * self.n).zip(pm) {
                for (d, force) in r.dqd[k * m..][..m].iter_mut().zip(&w.force) {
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

    /// The state's parts for m columns, and the derivative's parts ÿ, ż and q̈ once its ẏ part
    /// is set (dy = ẏ) and its q̈ part cleared: q̇ and the modes' own −2ζω q̇ − ω² q are L's.
    /// Its q̇ part is N's zero, never written: every derivative `rhs` is given starts at zero
    /// (`Lawson4`'s stages, the recorded runs' own).
    #[inline(always)]
    fn split<'x>(&self, x: &'x [f64], dx: &'x mut [f64], m: usize) -> (Parts<'x>, Rates<'x>) {
        let (nd, nz, ng) = (self.nd() * m, self.nz() * m, self.ng() * m);
        let (y, rest) = x.split_at(nd);
        let (yd, rest) = rest.split_at(nd);
        let (z, rest) = rest.split_at(nz);
        let (q, qd) = rest.split_at(ng);
        let (dy, drest) = dx.split_at_mut(nd);
        let (dyd, drest) = drest.split_at_mut(nd);
        let (dz, drest) = drest.split_at_mut(nz);
        let (dq, dqd) = drest.split_at_mut(ng);
        dy.copy_from_slice(yd);
        debug_assert!(dq.iter().all(|&d| d == 0.0), "N has no q̇ part");
        dqd.fill(0.0);
        (Parts { y, yd, z, q, qd }, Rates { dyd, dz, dqd })
    }

    /// `rhs` for one column (the recorded runs and the approach from rest), by the same
    /// arithmetic in the same order, so bit for bit the same, without the columns' loops and
    /// slices, which cost more than the sums at m = 1.
    #[inline(always)]
    fn rhs_one<const STATES: bool>(
        &self,
        sh: ShapesRef<'_>,
        x: &[f64],
        forcing: f64,
        dx: &mut [f64],
        rec: Option<&mut FrameOutputs>,
    ) {
        let (ng, n, ns) = (self.ng(), self.n, self.stage.states);
        let (Parts { y, yd, z, q, qd }, Rates { dyd, dz, dqd }) = self.split(x, dx, 1);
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
            let mut input = self.stage.input(u, ud);
            if STATES {
                // The states' force h·z state by state, as the columns' path adds it.
                for (h, z) in self.stage.h[..ns].iter().zip(&z[f * ns..][..ns]) {
                    input += h * z;
                }
            }
            let dynamic = self.stage.dynamic(input, y[dof], yd[dof]);
            let force = forcing * self.weights_n[f] + if self.coupled { dynamic } else { 0.0 };
            dyd[dof] += input / self.frame_mass_kg;
            if STATES {
                let inputs = [y[dof], yd[dof], u, ud, dyd[dof]];
                let zf = &z[f * ns..][..ns];
                self.stage.state_rates(zf, inputs, &mut dz[f * ns..][..ns]);
            }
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

    /// Frame f's stage states' rates ż = A z + B [y, ẏ, ū, ū̇, ÿ] in every column, with the
    /// frame's ū, ū̇ and its whole ÿ (m columns component-major; z of frame f, state i at
    /// (f·s + i)·m).
    #[allow(clippy::too_many_arguments)]
    fn stage_rates_columns(
        &self,
        f: usize,
        p: &Parts<'_>,
        u: &[f64],
        ud: &[f64],
        dyd: &[f64],
        dz: &mut [f64],
        m: usize,
    ) {
        let (ns, dof) = (self.stage.states, self.frame_dof(f));
        let (mut zc, mut dzc) = ([0.0; MAX_STAGE_STATES], [0.0; MAX_STAGE_STATES]);
        for c in 0..m {
            for i in 0..ns {
                zc[i] = p.z[(f * ns + i) * m + c];
            }
            let inputs = [
                p.y[dof * m + c],
                p.yd[dof * m + c],
                u[c],
                ud[c],
                dyd[dof * m + c],
            ];
            self.stage.state_rates(&zc[..ns], inputs, &mut dzc[..ns]);
            for i in 0..ns {
                dz[(f * ns + i) * m + c] = dzc[i];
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
    /// ū̇ = Σ ψ̄ q̇ + v Σ ψ̄' q over the slots it is on, the stage's input −k_u ū − c_u ū̇ + h·z
    /// to the frame, and the force it puts on the guideway (the static load scaled by the
    /// column's forcing, with the stage's dynamic force when coupled), into `w`.
    #[inline(always)]
    fn magnet<const STATES: bool>(
        &self,
        sh: ShapesRef<'_>,
        f: usize,
        p: &Parts<'_>,
        forcing: &[f64],
        w: &mut Work,
    ) {
        let (Parts { y, yd, q, qd, .. }, n, ng, m) = (p, self.n, self.ng(), forcing.len());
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
        let (st, ns) = (&self.stage, self.stage.states);
        if !STATES {
            // One pass over the columns, the vector loop a stateless stage's sums need.
            for c in 0..m {
                let input = st.input(w.u[c], w.ud[c]);
                let dynamic = st.dynamic(input, ys[c], yds[c]);
                w.input[c] = input;
                w.dynamic[c] = dynamic;
                w.force[c] =
                    forcing[c] * self.weights_n[f] + if self.coupled { dynamic } else { 0.0 };
            }
            return;
        }
        let force = |dynamic: f64, c: usize| {
            forcing[c] * self.weights_n[f] + if self.coupled { dynamic } else { 0.0 }
        };
        // The states' force h·z added state by state, as `rhs_one` adds it.
        for c in 0..m {
            w.input[c] = st.input(w.u[c], w.ud[c]);
        }
        for i in 0..ns {
            let (h, z) = (st.h[i], &p.z[(f * ns + i) * m..][..m]);
            for (input, z) in w.input.iter_mut().zip(z) {
                *input += h * z;
            }
        }
        for c in 0..m {
            let dynamic = st.dynamic(w.input[c], ys[c], yds[c]);
            w.dynamic[c] = dynamic;
            w.force[c] = force(dynamic, c);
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
        // Coupled, the stage stiffens and damps the modes by k_u G and c_u G, G = Σ_f
        // ψ̄_f ψ̄_fᵀ over every slot's modes; its largest eigenvalue is at most its trace.
        let coupling = if self.coupled {
            self.stage.coupling_rate(self.coupling_trace())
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

#[cfg(test)]
mod tests {
    use super::super::fixtures::*;
    use super::*;
    use nalgebra::DMatrix;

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
