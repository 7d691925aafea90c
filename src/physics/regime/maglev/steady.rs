//! A maglev train's periodic steady state: the unit map's fixed point, found on a grid four
//! times coarser and corrected on the recorded period's own by the chord iteration
//! (docs/model.md §12), and the recorded period.

use nalgebra::{DMatrix, DVector};

use super::coupled::Coupled;
use super::layout::{coupled, embed_index, shift, slot_series};
use super::series::{Run, VehicleSeries, record_run, summarise};
use super::shapes::Slots;
use super::stepper::{Lawson4, time_grid};
use crate::error::Result;
use crate::physics::System;
use crate::physics::regime::analysis::{Analysis, check_speed, reference_scales};
use crate::physics::regime::fixed_point::{Radius, scaled_norm, solve_unit_map, units_to_settle};
use crate::physics::regime::outcome::SteadyState;
use crate::physics::regime::peaks::{ModalSeries, free_propagator};
use crate::physics::response::CabinRecord;
use crate::physics::vehicle::MaglevTrain;

/// How many times coarser than the recorded period's the unit map's grid is
/// (`chord_fixed_point`).
const COARSE_RATIO: usize = 4;

/// The unit map's columns are stepped in a multiple of this many (`unit_map`), the extra ones
/// at rest (no forcing, no state: they stay zero, and no column's arithmetic involves
/// another's). The loops over the columns run 8 to a pass of their vector body, and a
/// remainder column by column: 37 columns (the benchmark's train) leave 5, and 40 cost 1.4 %
/// fewer instructions an evaluation than 37 (58.7 M against 59.5 M; 38, 39 and 44 cost more,
/// 41 about the same).
const COLUMN_BLOCK: usize = 8;

/// The chord iteration's tolerance on the entry state, on the entry scales (`entry_scales`).
const CHORD_TOL: f64 = 1e-10;

/// The least shrinking of a correction the chord iteration accepts from one to the next.
const CHORD_MIN_GAIN: f64 = 0.25;

/// The most chord iterations before the fine map is computed instead.
const CHORD_MAX: usize = 12;

/// The largest coarse ρ(A) the chord iteration is taken for (`steady_entry`).
const CHORD_MAX_RADIUS: f64 = 0.95;
/// The most units `units_to_settle` counts for a train.
const MAX_SETTLE_UNITS: usize = 20_000;

/// The RK4 steps over one unit `maglev_steady` and `maglev_from_rest` take at `speed_m_s`.
pub fn maglev_time_steps(
    system: &System,
    train: &MaglevTrain,
    speed_m_s: f64,
    analysis: &Analysis,
) -> Result<usize> {
    let basis = system.guideway.modal_basis()?;
    let cp = coupled(&basis, system, train, speed_m_s, analysis, Slots::Behind);
    Ok(time_grid(&cp, train, analysis)?.1)
}

/// The steady passage of a maglev train at `speed_m_s`: its peaks, histories and the period's
/// cabin record.
pub fn maglev_steady(
    system: &System,
    train: &MaglevTrain,
    speed_m_s: f64,
    analysis: &Analysis,
) -> Result<SteadyState> {
    Ok(steady_with_points(system, train, speed_m_s, analysis, false)?.0)
}

/// `maglev_steady`, with the period's comfort record at every cabin point (each car's nose,
/// centre and tail, with the frame nearest each), not only at the worst, where `points` asks
/// for them (none otherwise: the spectral regime alone reads them).
pub(super) fn steady_with_points(
    system: &System,
    train: &MaglevTrain,
    speed_m_s: f64,
    analysis: &Analysis,
    points: bool,
) -> Result<(SteadyState, Vec<CabinRecord>)> {
    check_speed(system, speed_m_s)?;
    let basis = system.guideway.modal_basis()?;
    let cp = coupled(&basis, system, train, speed_m_s, analysis, Slots::Behind);
    let (dt, steps) = time_grid(&cp, train, analysis)?;

    let scales = entry_scales(&cp, system);
    let mut rk = Lawson4::new(&cp);
    let SteadyEntry { a, z, rho, start } = steady_entry(&cp, &mut rk, &scales, dt, steps)?;
    let units_to_settle =
        cp.slots - 1 + units_to_settle(&a, &z, DVector::from_vec(start), &scales, MAX_SETTLE_UNITS);

    // The steady period itself, recorded.
    let mut x = vec![0.0; cp.dim()];
    for (j, zj) in z.iter().enumerate() {
        x[embed_index(&cp, j)] = *zj;
    }
    rk.replay();
    let run = record_run(&cp, &mut rk, &mut x, dt, steps, steps);
    let modal = unit_history(&cp, train, &run, &x, dt, steps);
    let vs = VehicleSeries::new(&cp, train, &run, 0..steps + 1, dt);
    let s = summarise(&cp, &vs, &modal, vs.worst_cabin(), dt, true, analysis);
    let cabin_points = if points { vs.cabin_points() } else { 0 };
    let points = (0..cabin_points)
        .map(|c| vs.record(&cp, c, dt, true))
        .collect();
    let steady = SteadyState {
        peaks: s.peaks,
        entry_state: z.iter().copied().collect(),
        contraction_factor: rho.value,
        contraction_factor_is_upper_bound: rho.upper_bound,
        units_to_settle,
        steps_per_unit: steps,
        time_step_s: dt,
        history: s.history,
        record: s.record,
    };
    Ok((steady, points))
}

/// The unit map A and its particular column b on the grid of `steps` steps of `dt` over one
/// unit, stepped by `rk`: the particular column and one a component of the entry state,
/// side by side (component-major: component i of column c at i·m + c), then shifted to the
/// next entry (`shift`). The N + 1 columns are padded with columns at rest to m, a multiple
/// of `COLUMN_BLOCK`.
fn unit_map(
    cp: &Coupled<'_>,
    rk: &mut Lawson4,
    dt: f64,
    steps: usize,
) -> (DMatrix<f64>, DVector<f64>) {
    let (d, ne) = (cp.dim(), cp.entry_dim());
    let m = (ne + 1).next_multiple_of(COLUMN_BLOCK);
    let mut cols = vec![0.0; d * m];
    let mut forcing = vec![0.0; m];
    forcing[0] = 1.0;
    for j in 0..ne {
        cols[embed_index(cp, j) * m + j + 1] = 1.0;
    }
    step_unit(cp, rk, &mut cols, &forcing, dt, steps);
    let exit = |c: usize| shift(cp, &(0..d).map(|i| cols[i * m + c]).collect::<Vec<_>>());
    let mut a = DMatrix::zeros(ne, ne);
    for j in 0..ne {
        a.set_column(j, &DVector::from_vec(exit(j + 1)));
    }
    (a, DVector::from_vec(exit(0)))
}

/// The steady state's entry z* on the grid of `steps` steps of `dt`, with the unit map that
/// stands for A in `units_to_settle` and ρ(A), and the approach's entry on that map's grid
/// (`entry_from_rest`). The map is integrated on a grid `COARSE_RATIO` times coarser and z*
/// found on the fine grid by the chord iteration on it (`chord_fixed_point`), one column a
/// correction; where the coarse map's ρ is not below `CHORD_MAX_RADIUS` (near 1 the coarse
/// map's error could decide whether a steady state exists) or the iteration does not settle,
/// the fine map is integrated and solved directly. Either way `rk`'s tape keeps the fine
/// grid's shapes.
fn steady_entry(
    cp: &Coupled<'_>,
    rk: &mut Lawson4,
    scales: &[f64],
    dt: f64,
    steps: usize,
) -> Result<SteadyEntry> {
    let coarse = steps.div_ceil(COARSE_RATIO);
    let dt_coarse = cp.unit_m / cp.v / coarse as f64;
    let mut rk_coarse = Lawson4::new(cp);
    // The fine grid's shapes first, where the coarse grid's instants are among its own: the
    // coarse map then takes them from its tape rather than computing its own.
    if steps.is_multiple_of(COARSE_RATIO) {
        rk.tabulate_shapes(cp, dt, steps);
    } else {
        rk.keep_shapes(steps);
    }
    if !rk_coarse.take_coarse_tape(rk, COARSE_RATIO, (dt_coarse, coarse)) {
        rk_coarse.keep_shapes(coarse);
    }
    let (a_c, b_c) = unit_map(cp, &mut rk_coarse, dt_coarse, coarse);
    if let Ok((z_c, rho)) = solve_unit_map(&a_c, &b_c)
        && !rho.upper_bound
        && rho.value < CHORD_MAX_RADIUS
    {
        if let Some(z) = chord_fixed_point(cp, rk, &a_c, z_c, scales, (dt, steps)) {
            return Ok(SteadyEntry {
                start: entry_from_rest(cp, &mut rk_coarse, dt_coarse, coarse),
                a: a_c,
                z,
                rho,
            });
        }
        rk.replay();
    }
    let (a, b) = unit_map(cp, rk, dt, steps);
    let (z, rho) = solve_unit_map(&a, &b)?;
    Ok(SteadyEntry {
        start: entry_from_rest(cp, rk, dt, steps),
        a,
        z,
        rho,
    })
}

/// `steady_entry`'s answer.
struct SteadyEntry {
    /// The unit map A: the coarse grid's, or the fine one's where the chord iteration was not
    /// taken.
    a: DMatrix<f64>,
    /// The fine grid's fixed point z*.
    z: DVector<f64>,
    /// ρ(A).
    rho: Radius,
    /// The entry on reaching unit m − 1 from rest, stepped on A's grid.
    start: Vec<f64>,
}

/// The fine grid's unit map F(z) = A z + b applied to z: one column stepped over the unit
/// from the entry z, its exit as the next entry, with the shapes `rk`'s tape keeps or
/// replays.
fn fine_exit(
    cp: &Coupled<'_>,
    rk: &mut Lawson4,
    z: &DVector<f64>,
    dt: f64,
    steps: usize,
) -> DVector<f64> {
    let mut x = vec![0.0; cp.dim()];
    for (j, zj) in z.iter().enumerate() {
        x[embed_index(cp, j)] = *zj;
    }
    step_unit(cp, rk, &mut x, &[1.0], dt, steps);
    DVector::from_vec(shift(cp, &x))
}

/// The columns `cols` (with their `forcing`, as `Lawson4::step`) stepped over one unit from
/// the first magnet's entry: `steps` steps of `dt`, the start shapes set first.
fn step_unit(
    cp: &Coupled<'_>,
    rk: &mut Lawson4,
    cols: &mut [f64],
    forcing: &[f64],
    dt: f64,
    steps: usize,
) {
    cp.shapes_at(cp.joint_eps_m(), rk.start_shapes_mut());
    for k in 0..steps {
        rk.step(cp, k as f64 * dt, dt, cols, forcing);
    }
}

/// The fine grid's fixed point z* = F(z*) by the chord (simplified Newton) iteration on the
/// coarse map: z ← z + (I − A_c)⁻¹ (F(z) − z), from the coarse fixed point `z`. Its error
/// contracts by about ‖(I − A_c)⁻¹ (A − A_c)‖ an iteration, of the order of RK4's error on
/// the coarse grid (corrections shrank 6e-4- to 1e-10-fold an iteration for the shipped train
/// on the 3-span chain and the single span at 50 and 400 km/h), and each correction costs one
/// column where the fine map costs 1 + N. It stops once the next correction is expected
/// below `CHORD_TOL` on the entry scales (ten times the last correction times the gain seen
/// over it); None where a correction fails to shrink by `CHORD_MIN_GAIN` or `CHORD_MAX` do
/// not settle it.
fn chord_fixed_point(
    cp: &Coupled<'_>,
    rk: &mut Lawson4,
    a_coarse: &DMatrix<f64>,
    mut z: DVector<f64>,
    scales: &[f64],
    (dt, steps): (f64, usize),
) -> Option<DVector<f64>> {
    let n = z.len();
    let lu = (DMatrix::identity(n, n) - a_coarse).lu();
    let mut last = f64::INFINITY;
    for k in 0..CHORD_MAX {
        // The first run keeps its shapes (`rk` keeps them on entry) and the later ones replay
        // them.
        if k > 0 {
            rk.replay();
        }
        let residual = fine_exit(cp, rk, &z, dt, steps) - &z;
        let dz = lu.solve(&residual)?;
        let size = scaled_norm(&dz, scales);
        z += dz;
        let gain = if last.is_finite() {
            size / last
        } else {
            CHORD_MIN_GAIN
        };
        if !(size.is_finite() && gain <= CHORD_MIN_GAIN) {
            return None;
        }
        // The next correction as this one times the last gain, ten times over: a gain read
        // from two corrections can understate the next (5-fold on the single span at
        // 400 km/h, where the first correction's error was in other directions).
        if 10.0 * size * gain <= CHORD_TOL || size == 0.0 {
            return Some(z);
        }
        last = size;
    }
    None
}

/// The entry state on reaching unit m − 1 from rest: the train approaches on rigid ground in
/// static equilibrium and its front reaches unit 0 at t = 0 (as `maglev_from_rest`). Unit m − 1
/// is the first whose entry has the whole train on the line, so from there on the unit map
/// holds; before, the train's rear is on rigid ground, which the map (flexible units at rest
/// under it) does not describe. On unit k the slots beyond k are that rigid approach; one
/// column is stepped over each of the m − 1 units on the map's grid, with its kept shapes.
fn entry_from_rest(cp: &Coupled<'_>, rk: &mut Lawson4, dt: f64, steps: usize) -> Vec<f64> {
    let mut x = vec![0.0; cp.dim()];
    // A train within one unit (a point frame) is on the line from its first entry: at rest.
    let mut entry = vec![0.0; cp.entry_dim()];
    for k in 0..cp.slots - 1 {
        rk.rigid_from(Some(k + 1));
        rk.replay();
        cp.shapes_at(cp.joint_eps_m(), rk.start_shapes_mut());
        rk.start_shapes_mut().keep_slots_below(k + 1);
        for s in 0..steps {
            rk.step(cp, s as f64 * dt, dt, &mut x, &[1.0]);
        }
        // The exit as the next entry: slot j becomes slot j + 1, and slot 0 a unit at rest.
        entry = shift(cp, &x);
        x.fill(0.0);
        for (j, e) in entry.iter().enumerate() {
            x[embed_index(cp, j)] = *e;
        }
    }
    rk.rigid_from(None);
    entry
}

/// Each entry component's scale: vehicle displacements y_m, velocities y_m ω_1; a stage's
/// internal state its size when the frame moves by y_m at ω_1 (`LinearStage::state_scales`);
/// a mode's q y_m/ψ_max (y_m √M_n) and q̇ that times ω_1 (y_m the reference deflection, ω_1
/// the first mode's circular frequency).
fn entry_scales(cp: &Coupled<'_>, system: &System) -> Vec<f64> {
    let (ym, w1) = reference_scales(system);
    let (nd, v, g) = (cp.nd(), cp.nv(), cp.n * (cp.slots - 1));
    let (ns, states) = (cp.stage_states(), cp.stage().state_scales(ym, w1));
    let mode_scale = |k: usize| ym / cp.basis.modes[k].amplitude;
    (0..cp.entry_dim())
        .map(|j| {
            if j < nd {
                ym
            } else if j < 2 * nd {
                ym * w1
            } else if j < v {
                states[(j - 2 * nd) % ns]
            } else if j < v + g {
                mode_scale((j - v) % cp.n)
            } else {
                mode_scale((j - v - g) % cp.n) * w1
            }
        })
        .collect()
}

/// One unit's modal coordinates from the train's arrival: slot j's over the period is the
/// unit's j periods later; then the unit vibrates freely from the period's end state `x_end`
/// until the last magnet has left and travelled one more unit length.
fn unit_history<'b>(
    cp: &Coupled<'b>,
    train: &MaglevTrain,
    run: &Run,
    x_end: &[f64],
    dt: f64,
    steps: usize,
) -> ModalSeries<'b> {
    let (n, v0) = (cp.n, cp.nv());
    let mut q = Vec::with_capacity((cp.slots * steps + 1) * n);
    for j in 0..cp.slots {
        let last = if j + 1 == cp.slots { steps } else { steps - 1 };
        q.extend(slot_series(cp, run, j, 0..last + 1));
    }
    let j = cp.slots - 1;
    let mut state: Vec<f64> = x_end[v0 + j * n..][..n].to_vec();
    state.extend_from_slice(&x_end[v0 + cp.ng() + j * n..][..n]);
    let t_end = (2.0 * cp.unit_m + train.loaded_length_m()) / cp.v;
    let done = cp.slots * steps;
    let tail = ((t_end / dt).ceil() as usize).saturating_sub(done);
    let props: Vec<[f64; 4]> = cp
        .basis
        .modes
        .iter()
        .map(|m| free_propagator(m.omega_rad_s, m.damping_ratio, dt))
        .collect();
    for _ in 0..tail {
        for (k, pr) in props.iter().enumerate() {
            let (x, xd) = (state[k], state[n + k]);
            state[k] = pr[0] * x + pr[1] * xd;
            state[n + k] = pr[2] * x + pr[3] * xd;
        }
        q.extend_from_slice(&state[..n]);
    }
    let t_s: Vec<f64> = (0..q.len() / n.max(1)).map(|k| k as f64 * dt).collect();
    ModalSeries::new(cp.basis, q, t_s)
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{chain_and_span, train};
    use super::*;
    use crate::physics::vehicle::Vehicle;

    #[test]
    fn the_coarse_map_on_the_fine_tapes_shapes_is_the_map_on_its_own() {
        // Where the fine steps are a multiple of `COARSE_RATIO`, the coarse grid takes its
        // stage shapes off the fine tape: the fine grid's left limits at the coarse instants,
        // a sliver of 1e-9 of the unit before its middle instant. The shapes move by about
        // that sliver over a magnet length there (some 1e-8), so the map, its particular
        // column and ρ must be within 1e-7 of the map on its own shapes (measured: 2.4e-8,
        // 1.2e-8 and 8e-14); a middle taken one fine step late was 6.5e-3 off. The fine tape,
        // tabulated before any step, must replay the bits a pass computing its shapes gives.
        let t = train();
        for g in chain_and_span() {
            let system = System::new(g, Vehicle::MaglevTrain(t.clone()));
            let basis = system.guideway.modal_basis().unwrap();
            for kmh in [50.0, 400.0] {
                let v = kmh / 3.6;
                let mut a = Analysis::default();
                let cp = coupled(&basis, &system, &t, v, &a, Slots::Behind);
                let steps = time_grid(&cp, &t, &a).unwrap().1;
                a.resolution.steps_per_unit = Some(steps.next_multiple_of(COARSE_RATIO));
                let (dt, steps) = time_grid(&cp, &t, &a).unwrap();
                let coarse = steps / COARSE_RATIO;
                let dt_c = cp.unit_m / cp.v / coarse as f64;
                let mut fine = Lawson4::new(&cp);
                fine.tabulate_shapes(&cp, dt, steps);
                let mut taped = Lawson4::new(&cp);
                assert!(taped.take_coarse_tape(&fine, COARSE_RATIO, (dt_c, coarse)));
                let (a_t, b_t) = unit_map(&cp, &mut taped, dt_c, coarse);
                let (a_o, b_o) = unit_map(&cp, &mut Lawson4::new(&cp), dt_c, coarse);
                let off = |x: &DMatrix<f64>, y: &DMatrix<f64>| (x - y).amax() / y.amax();
                let (da, db) = (off(&a_t, &a_o), (&b_t - &b_o).amax() / b_o.amax());
                assert!(da < 1e-7 && db < 1e-7, "{kmh} km/h: A {da:e}, b {db:e}");
                assert!(
                    da > 0.0,
                    "{kmh} km/h: the same bits, so no shapes were taken"
                );
                let rho = |a: &DMatrix<f64>, b: &DVector<f64>| solve_unit_map(a, b).unwrap().1;
                let (r_t, r_o) = (rho(&a_t, &b_t).value, rho(&a_o, &b_o).value);
                assert!(
                    (r_t - r_o).abs() < 1e-7 * r_o,
                    "{kmh} km/h: ρ {r_t} against {r_o}"
                );
                // A coarse grid the fine tape does not hold is refused.
                let mut odd = Lawson4::new(&cp);
                assert!(!odd.take_coarse_tape(&fine, COARSE_RATIO, (dt_c, coarse + 1)));
                // The tabulated tape against a pass that computes its shapes, bit for bit.
                let z = DVector::from_vec(vec![0.0; cp.entry_dim()]);
                let replayed = fine_exit(&cp, &mut fine, &z, dt, steps);
                let computed = fine_exit(&cp, &mut Lawson4::new(&cp), &z, dt, steps);
                assert!(
                    replayed
                        .iter()
                        .zip(&computed)
                        .all(|(x, y)| x.to_bits() == y.to_bits()),
                    "{kmh} km/h: the tabulated tape's exit is not the computed one's"
                );
            }
        }
    }

    #[test]
    fn the_chord_iterations_entry_is_the_fine_maps_fixed_point() {
        // The TR06 train of the tests in `coupled`, on the 3-span chain and the single span,
        // against the route the chord iteration replaced: the fine map's 37 columns (49 on
        // the single span of four modes) integrated on the recorded period's own grid and
        // (I − A) z = b solved directly.
        // The chord iteration stops once its next correction is expected below 1e-10 on the
        // entry scales, so its z* is within 1e-9 of that solve (the margin is the
        // expectation's: the next correction is estimated from the last two). The coarse map's
        // ρ, which the steady state reports, is held to 1e-4 of the fine map's: a settling
        // count ln(1e-4)/ln ρ then moves by under 0.02 of a unit at these ρ (≤ 0.76).
        let t = train();
        let a = Analysis::default();
        for g in chain_and_span() {
            let system = System::new(g, Vehicle::MaglevTrain(t.clone()));
            let basis = system.guideway.modal_basis().unwrap();
            for kmh in [50.0, 400.0] {
                let v = kmh / 3.6;
                let cp = coupled(&basis, &system, &t, v, &a, Slots::Behind);
                let (dt, steps) = time_grid(&cp, &t, &a).unwrap();
                let scales = entry_scales(&cp, &system);
                let coarse = steps.div_ceil(COARSE_RATIO);
                let dt_c = cp.unit_m / cp.v / coarse as f64;
                let (a_c, b_c) = unit_map(&cp, &mut Lawson4::new(&cp), dt_c, coarse);
                let (z_c, rho_c) = solve_unit_map(&a_c, &b_c).unwrap();
                let mut rk = Lawson4::new(&cp);
                rk.keep_shapes(steps);
                let z = chord_fixed_point(&cp, &mut rk, &a_c, z_c.clone(), &scales, (dt, steps))
                    .expect("the chord iteration settles");
                let (a_f, b_f) = unit_map(&cp, &mut Lawson4::new(&cp), dt, steps);
                let (z_f, rho_f) = solve_unit_map(&a_f, &b_f).unwrap();
                let off = scaled_norm(&(&z - &z_f), &scales);
                assert!(off < 1e-9, "{kmh} km/h: z* off by {off:e}");
                // The coarse fixed point itself is not the fine one: the iteration does work.
                let coarse_off = scaled_norm(&(&z_c - &z_f), &scales);
                assert!(
                    coarse_off > 1e3 * off,
                    "{kmh} km/h: {coarse_off:e} against {off:e}"
                );
                let drho = (rho_c.value - rho_f.value).abs() / rho_f.value;
                assert!(
                    drho < 1e-4,
                    "{kmh} km/h: ρ {} against {}",
                    rho_c.value,
                    rho_f.value
                );
            }
        }
    }
}
