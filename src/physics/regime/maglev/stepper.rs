//! The stepping of a train's coupled equations by Lawson's RK4 (the modes' own motion
//! exactly, the rest by RK4 on top), the tape that keeps a pass's shapes for the next pass
//! over the same grid with its memory kept by the thread, and the time grid over one unit
//! (docs/model.md §12).

use std::cell::RefCell;

use super::coupled::{Coupled, FrameOutputs, Work};
use super::shapes::{Shapes, ShapesRef};
use crate::error::Result;
use crate::physics::crossing::MAX_SAMPLES_PER_UNIT;
use crate::physics::regime::analysis::Analysis;
use crate::physics::regime::peaks::free_propagator;
use crate::physics::step_rule::{StepRule, within_limit};
use crate::physics::vehicle::MaglevTrain;

/// The fewest steps over one unit.
pub(super) const MIN_STEPS_PER_UNIT: usize = 200;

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
        let (v0, ng, n) = (cp.nv() * m, cp.ng() * m, cp.n);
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
        let (v0, ng, n) = (cp.nv() * m, cp.ng() * m, cp.n);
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
    let steps = StepRule {
        rates: &[(rate, r.max_omega_dt)],
        floor: MIN_STEPS_PER_UNIT,
        multiple_of: 1,
    }
    .steps(t_unit, r.steps_per_unit);
    let steps = within_limit(steps, MAX_SAMPLES_PER_UNIT / (cp.ng() + 1), rate, t_unit)?;
    Ok((t_unit / steps as f64, steps))
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::*;
    use super::*;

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
}
