//! A study: one system analysed at several speeds and couplings. This layer runs the cases
//! (in parallel) on top of the physics; it knows nothing of files.

pub mod quantity;
pub mod ride;

pub use quantity::{CaseView, PeakSummary, Quantity, Spread, Statistic, UnknownQuantity};
pub use ride::Ride;

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::Serialize;

use crate::error::Result;
use crate::physics::System;
use crate::physics::crossing::{ContactVelocity, Coupling, Resolution};
use crate::physics::regime::{Analysis, SpectralRoute, from_rest, line, spectral, steady_state};
use crate::physics::response::{CabinRecord, CabinSpectra, History, PeakUnits, Peaks};
use crate::signal::LineSpectrum;

/// How a case is analysed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Regime {
    /// The periodic steady state over identical units.
    Steady,
    /// From rest over a line of identical units.
    FromRest {
        /// Units crossed.
        units: usize,
    },
    /// The stationary ride over random roughness, by the frequency-domain integral.
    Spectral,
    /// From rest along a line whose profile runs on from span to span (roughness, a measured
    /// profile, vertical curves), over the roughness's realisations.
    Line {
        /// Units crossed (on a rigid guideway, joint pitches covering `line_length_m`).
        units: usize,
    },
}

impl Regime {
    /// The regime's key.
    pub fn name(&self) -> &'static str {
        match self {
            Regime::Steady => "steady",
            Regime::FromRest { .. } => "from-rest",
            Regime::Spectral => "spectral",
            Regime::Line { .. } => "line",
        }
    }

    /// The realisations a case of this system runs: the roughness's count for a line run
    /// over random roughness, 1 otherwise.
    pub fn realisations(&self, system: &System) -> usize {
        match (self, &system.roughness) {
            (Regime::Line { .. }, Some(r)) => r.realisations,
            _ => 1,
        }
    }
}

/// What a problem file describes, validated and in SI units.
#[derive(Clone, Debug)]
pub struct Study {
    /// The problem's name.
    pub name: String,
    /// The system.
    pub system: System,
    /// Couplings to run; a moving force has no coupling and runs once per speed.
    pub couplings: Vec<Coupling>,
    /// The regime.
    pub regime: Regime,
    /// How the contact velocity is formed.
    pub contact_velocity: ContactVelocity,
    /// Time-step control.
    pub resolution: Resolution,
    /// The speeds, m/s.
    pub speeds_m_s: Vec<f64>,
    /// Keep time histories of every case.
    pub time_histories: bool,
    /// The speed of the report's peak table and histories, m/s: the design speed (one of
    /// `speeds_m_s`).
    pub report_speed_m_s: f64,
    /// Plot against v/v_c rather than km/h (`analysis.speed_axis`; the default for a problem
    /// given by the report's groups).
    pub speed_ratio_axis: bool,
}

/// The result of one case (speed and coupling).
#[derive(Clone, Debug)]
pub struct CaseResult {
    /// None for a moving force or a rigid guideway.
    pub coupling: Option<Coupling>,
    /// The regime.
    pub regime: Regime,
    /// The speed, m/s.
    pub speed_m_s: f64,
    /// Peaks of the steady crossing; from rest, the largest over every unit crossed. None in
    /// the spectral regime, and for a line run (its peaks are per realisation, in `spread`).
    pub peaks: Option<Peaks>,
    /// The ride-comfort values (for a line run, per realisation in `spread`).
    pub ride: Option<Ride>,
    /// A line run: every plain quantity per realisation.
    pub spread: Option<Spread>,
    /// The spectral regime's route.
    pub spectral_route: Option<SpectralRoute>,
    /// From rest: the unit (from 0) where each peak occurred.
    pub peak_units: Option<PeakUnits>,
    /// Steady state: the unit map's spectral radius.
    pub contraction_factor: Option<f64>,
    /// Steady state: whether `contraction_factor` is only an upper bound of the radius.
    pub contraction_factor_is_upper_bound: Option<bool>,
    /// Steady state: units from rest until the entry state is within 1e-4 of the steady one.
    pub units_to_settle: Option<usize>,
    /// From rest: peaks on every unit.
    pub per_unit: Option<Vec<Peaks>>,
    /// Time steps per unit crossing.
    pub steps_per_unit: usize,
    /// The time step, s.
    pub time_step_s: f64,
    /// Histories of the case, when asked for: of the steady crossing, from rest of the last
    /// unit, of a line run the last unit of realisation 0.
    pub history: Option<History>,
    /// The cabin acceleration's mean-square lines (exact for the steady and spectral
    /// regimes; a run's periodogram, of realisation 0 for a line run), when histories are
    /// asked for.
    pub acc_spectrum: Option<LineSpectrum>,
    /// The vehicle's signals over the whole run (realisation 0 of a line run), when histories
    /// are asked for.
    pub record: Option<CabinRecord>,
}

impl CaseResult {
    /// The typed view the quantities read.
    pub fn view<'a>(&'a self, system: &'a System) -> CaseView<'a> {
        CaseView {
            system,
            speed_m_s: self.speed_m_s,
            peaks: self.peaks.as_ref(),
            ride: self.ride.as_ref(),
            spread: self.spread.as_ref(),
        }
    }

    fn empty(coupling: Option<Coupling>, regime: Regime, speed_m_s: f64) -> Self {
        CaseResult {
            coupling,
            regime,
            speed_m_s,
            peaks: None,
            ride: None,
            spread: None,
            spectral_route: None,
            peak_units: None,
            contraction_factor: None,
            contraction_factor_is_upper_bound: None,
            units_to_settle: None,
            per_unit: None,
            steps_per_unit: 0,
            time_step_s: 0.0,
            history: None,
            acc_spectrum: None,
            record: None,
        }
    }
}

impl Study {
    /// The (coupling, speed) pairs in output order: by speed, then coupling.
    pub fn cases(&self) -> Vec<(Option<Coupling>, f64)> {
        // A force has no states to couple, a rigid guideway none to couple to: one case each.
        let uncoupleable =
            !self.system.vehicle.has_suspension() || !self.system.guideway.is_flexible();
        let couplings: Vec<Option<Coupling>> = if uncoupleable {
            vec![None]
        } else {
            self.couplings.iter().map(|c| Some(*c)).collect()
        };
        self.speeds_m_s
            .iter()
            .flat_map(|&v| couplings.iter().map(move |&c| (c, v)))
            .collect()
    }

    /// The tasks a run takes: every case, times the realisations of a line run.
    pub fn tasks(&self) -> usize {
        self.cases().len() * self.regime.realisations(&self.system)
    }

    /// Runs every case in parallel; `progress` is called once per finished task (a case, or
    /// one realisation of a line run's case).
    pub fn run(&self, progress: &(dyn Fn() + Sync)) -> Result<Vec<CaseResult>> {
        self.cases()
            .into_par_iter()
            .map(|(coupling, v)| self.run_case_with(coupling, v, progress))
            .collect()
    }

    /// The cases at the report speed, with time histories (for reports).
    pub fn report_speed_histories(&self) -> Result<Vec<CaseResult>> {
        let with = Study {
            time_histories: true,
            ..self.clone()
        };
        self.cases()
            .into_iter()
            .filter(|(_, v)| *v == self.report_speed_m_s)
            .map(|(c, v)| with.run_case(c, v))
            .collect()
    }

    /// One case: one coupling at one speed.
    pub fn run_case(&self, coupling: Option<Coupling>, speed_m_s: f64) -> Result<CaseResult> {
        self.run_case_with(coupling, speed_m_s, &|| {})
    }

    fn run_case_with(
        &self,
        coupling: Option<Coupling>,
        speed_m_s: f64,
        progress: &(dyn Fn() + Sync),
    ) -> Result<CaseResult> {
        let analysis = Analysis {
            coupling: coupling.unwrap_or(Coupling::Coupled),
            contact_velocity: self.contact_velocity,
            resolution: self.resolution,
            keep_history: self.time_histories,
            ..Analysis::default()
        };
        let mut out = CaseResult::empty(coupling, self.regime, speed_m_s);
        match self.regime {
            Regime::Steady => {
                let s = steady_state(&self.system, speed_m_s, &analysis)?;
                // The moving force's steady state is the beam's alone (no vehicle map).
                let has_map = self.system.vehicle.has_suspension();
                out.ride = has_map.then(|| Ride::from_record(&s.record));
                self.keep_signals(&mut out, s.record);
                out.peaks = Some(s.peaks);
                out.contraction_factor = has_map.then_some(s.contraction_factor);
                out.contraction_factor_is_upper_bound =
                    has_map.then_some(s.contraction_factor_is_upper_bound);
                out.units_to_settle = has_map.then_some(s.units_to_settle);
                out.steps_per_unit = s.steps_per_unit;
                out.time_step_s = s.time_step_s;
                out.history = s.history;
            }
            Regime::FromRest { units } => {
                let r = from_rest(&self.system, speed_m_s, units, &analysis)?;
                // The headline is the whole run's: each peak the largest over the units.
                let (peaks, peak_units) = Peaks::envelope(&r.per_unit).expect("a unit");
                out.ride = self.has_suspension().then(|| Ride::from_record(&r.record));
                self.keep_signals(&mut out, r.record);
                out.peaks = Some(peaks);
                out.peak_units = Some(peak_units);
                out.per_unit = Some(r.per_unit);
                out.steps_per_unit = r.steps_per_unit;
                out.time_step_s = r.time_step_s;
                out.history = r.history;
            }
            Regime::Spectral => {
                let roughness = self.system.roughness.ok_or_else(|| {
                    crate::error::invalid(
                        "regime",
                        "spectral",
                        "a random roughness (irregularity kind = \"psd\") to integrate over",
                    )
                })?;
                let s = spectral(&self.system, &roughness, speed_m_s, &analysis)?;
                out.ride = Some(Ride::from_spectra(&s.spectra));
                if self.time_histories {
                    out.acc_spectrum = Some(s.spectra.secondary_acc);
                }
                out.spectral_route = Some(s.route);
                out.steps_per_unit = s.steps_per_unit;
            }
            Regime::Line { units } => self.run_line(&mut out, units, &analysis, progress)?,
        }
        if !matches!(self.regime, Regime::Line { .. }) {
            progress();
        }
        Ok(out)
    }

    /// Keeps a record and its cabin spectrum for the report, when histories are asked for.
    fn keep_signals(&self, out: &mut CaseResult, record: CabinRecord) {
        if self.time_histories && self.has_suspension() {
            out.acc_spectrum = Some(CabinSpectra::of_record(&record).secondary_acc);
            out.record = Some(record);
        }
    }

    fn has_suspension(&self) -> bool {
        self.system.vehicle.has_suspension()
    }

    /// A line run over every realisation in parallel: each gives its peaks (the envelope of
    /// its units) and its ride, and the case keeps every plain quantity per realisation.
    fn run_line(
        &self,
        out: &mut CaseResult,
        units: usize,
        analysis: &Analysis,
        progress: &(dyn Fn() + Sync),
    ) -> Result<()> {
        let n = self.regime.realisations(&self.system);
        let runs: Vec<_> = (0..n)
            .into_par_iter()
            .map(|k| {
                let a = Analysis {
                    keep_history: analysis.keep_history && k == 0,
                    ..analysis.clone()
                };
                let r = line(&self.system, out.speed_m_s, units, k, &a);
                progress();
                r
            })
            .collect::<Result<_>>()?;
        let mut spread = Spread::new();
        let plain: Vec<Quantity> = Quantity::ALL
            .iter()
            .copied()
            .filter(|q| q.statistic() == Statistic::Plain)
            .collect();
        for (k, r) in runs.into_iter().enumerate() {
            let (peaks, _) = Peaks::envelope(&r.per_unit).expect("a unit");
            let ride = self.has_suspension().then(|| Ride::from_record(&r.record));
            let view = CaseView {
                system: &self.system,
                speed_m_s: out.speed_m_s,
                peaks: Some(&peaks),
                ride: ride.as_ref(),
                spread: None,
            };
            for &q in &plain {
                if let Some(v) = q.direct(&view) {
                    spread.entry(q).or_default().push(v);
                }
            }
            if k == 0 {
                out.steps_per_unit = r.steps_per_unit;
                out.time_step_s = r.time_step_s;
                out.history = r.history;
                self.keep_signals(out, r.record);
            }
        }
        out.spread = Some(spread);
        Ok(())
    }
}

/// The mean and the 95th percentile of each plain quantity of a spread (for reports).
pub fn spread_statistics(spread: &Spread) -> BTreeMap<Quantity, (f64, f64)> {
    spread
        .iter()
        .filter(|(_, v)| !v.is_empty())
        .map(|(q, v)| {
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let p95 = crate::signal::series::percentile(v, 95.0).unwrap_or(mean);
            (*q, (mean, p95))
        })
        .collect()
}
