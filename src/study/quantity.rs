//! The result vocabulary: one name for every scalar result a case produces and a design may
//! constrain. The string of a quantity lives only in [`Quantity::name`] (and its `FromStr`),
//! so renaming an output key renames the design quantity with it, and a quantity a model
//! cannot produce is refused before anything runs.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use std::collections::BTreeMap;

use super::Regime;
use super::ride::Ride;
use crate::physics::System;
use crate::physics::response::{PeakUnits, Peaks};
use crate::physics::vehicle::Vehicle;
use crate::signal::series::percentile;
use crate::units::G_M_S2;

/// The typed results of one case, as the quantities read them.
#[derive(Clone, Copy, Debug)]
pub struct CaseView<'a> {
    /// The system analysed (for the report's reference values and the span).
    pub system: &'a System,
    /// The case's speed, m/s.
    pub speed_m_s: f64,
    /// The peaks of the crossing (none in the spectral regime, and for a line run, whose
    /// peaks are per realisation, in `spread`).
    pub peaks: Option<&'a Peaks>,
    /// The ride-comfort values (for a line run, in `spread`).
    pub ride: Option<&'a Ride>,
    /// A line run's values per realisation, of which the plain quantities are the mean.
    pub spread: Option<&'a Spread>,
}

/// A line run's plain quantities, one value per realisation.
pub type Spread = BTreeMap<Quantity, Vec<f64>>;

/// What a system must have for a quantity to exist.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Needs {
    /// Every system.
    Nothing,
    /// A two-span unit (the second midspan).
    TwoSpans,
    /// A vehicle with a suspension (not a moving force).
    Suspension,
    /// The two-stage vehicle (a primary and a secondary stage).
    TwoStage,
}

/// What produces a quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Source {
    /// The peaks of a crossing or a run (not the spectral regime).
    Peaks,
    /// The ride-comfort values (every regime).
    Ride,
    /// A record in time: a run from rest or a line run.
    Run,
    /// The vertical curves of a line run.
    Curve,
}

/// Which statistic of a line run's realisations a quantity is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Statistic {
    /// The value; over the realisations of a line run, their mean.
    Plain,
    /// The 95th percentile over a line run's realisations of the quantity named.
    P95(Quantity),
}

macro_rules! quantities {
    ($( $(#[doc = $doc:literal])* $variant:ident = $name:literal, $unit:literal, $needs:ident, $source:ident, $stat:expr, $summary:literal; )*) => {
        /// A scalar result of one case (one speed, one coupling).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum Quantity {
            $( $(#[doc = $doc])* $variant, )*
        }

        impl Quantity {
            /// Every quantity, in the order of the summary.
            pub const ALL: &'static [Quantity] = &[$(Quantity::$variant),*];

            /// The key in `summary.json`, problem files and reports.
            pub fn name(self) -> &'static str {
                match self { $(Quantity::$variant => $name,)* }
            }

            /// Its unit ("1" for a ratio).
            pub fn unit(self) -> &'static str {
                match self { $(Quantity::$variant => $unit,)* }
            }

            fn needs(self) -> Needs {
                match self { $(Quantity::$variant => Needs::$needs,)* }
            }

            fn source(self) -> Source {
                match self { $(Quantity::$variant => Source::$source,)* }
            }

            /// The statistic it is.
            pub fn statistic(self) -> Statistic {
                match self { $(Quantity::$variant => $stat,)* }
            }

            /// Whether each case of `summary.json` carries it (the design-only quantities do
            /// not).
            pub fn in_case_summary(self) -> bool {
                match self { $(Quantity::$variant => $summary,)* }
            }
        }
    };
}

use Statistic::{P95, Plain};

quantities! {
    /// First midspan: u = w/(p0 L³/48EI) for a moving force, Y = y/y_m otherwise.
    MidspanDeflectionRatioMax = "midspan_deflection_ratio_max", "1", Nothing, Peaks, Plain, true;
    /// At 1.5 L, as the first midspan's ratio.
    SecondMidspanDeflectionRatioMax = "second_midspan_deflection_ratio_max", "1", TwoSpans, Peaks, Plain, true;
    /// Largest downward deflection at the first midspan.
    MidspanDeflectionMax = "midspan_deflection_max_m", "m", Nothing, Peaks, Plain, true;
    /// Time from entry of the first midspan's largest deflection.
    TimeAtMidspanMax = "t_at_midspan_max_s", "s", Nothing, Peaks, Plain, true;
    /// Load position ξ_v = vt/L of the first midspan's largest deflection.
    XiAtMidspanMax = "xi_at_midspan_max", "1", Nothing, Peaks, Plain, true;
    /// Largest downward deflection at 1.5 L.
    SecondMidspanDeflectionMax = "second_midspan_deflection_max_m", "m", TwoSpans, Peaks, Plain, true;
    /// Time from entry of the largest deflection at 1.5 L.
    TimeAtSecondMidspanMax = "t_at_second_midspan_max_s", "s", TwoSpans, Peaks, Plain, true;
    /// Load position of the largest deflection at 1.5 L.
    XiAtSecondMidspanMax = "xi_at_second_midspan_max", "1", TwoSpans, Peaks, Plain, true;
    /// Largest downward deflection anywhere on the unit.
    DeflectionMax = "deflection_max_m", "m", Nothing, Peaks, Plain, true;
    /// max |ÿ_p| / (y_m ω_1²).
    PrimaryAccRatioMax = "primary_acc_ratio_max", "1", TwoStage, Peaks, Plain, true;
    /// max |ÿ_s| / (y_m ω_1²).
    SecondaryAccRatioMax = "secondary_acc_ratio_max", "1", Suspension, Peaks, Plain, true;
    /// Peak primary (magnet, bogie) acceleration.
    PrimaryAccMax = "primary_acc_max_m_s2", "m/s²", TwoStage, Peaks, Plain, true;
    /// Peak secondary (cabin) acceleration; the sprung mass's acceleration.
    SecondaryAccMax = "secondary_acc_max_m_s2", "m/s²", Suspension, Peaks, Plain, true;
    /// Peak secondary acceleration in units of standard gravity.
    SecondaryAccMaxG = "secondary_acc_max_g", "g", Suspension, Peaks, Plain, true;
    /// Largest force on the guideway.
    ContactForceMax = "contact_force_max_N", "N", Nothing, Peaks, Plain, true;
    /// Smallest force on the guideway.
    ContactForceMin = "contact_force_min_N", "N", Nothing, Peaks, Plain, true;
    /// Largest force on the guideway over the weight (or p0).
    DynamicLoadFactor = "dynamic_load_factor", "1", Nothing, Peaks, Plain, true;
    /// max |y_p + u|: the change of the magnet gap (the sprung mass's spring).
    PrimaryStrokeMax = "primary_stroke_max_m", "m", Suspension, Peaks, Plain, true;
    /// max |y_s − y_p|: the cabin suspension's travel.
    SecondaryStrokeMax = "secondary_stroke_max_m", "m", TwoStage, Peaks, Plain, true;
    /// deflection_max_m over the span length L (a design quantity; limits such as L/3800).
    DeflectionOverSpan = "deflection_over_span", "1", Nothing, Peaks, Plain, false;
    /// r.m.s. cabin (secondary) acceleration.
    SecondaryAccRms = "secondary_acc_rms_m_s2", "m/s²", Suspension, Ride, Plain, true;
    /// r.m.s. primary acceleration.
    PrimaryAccRms = "primary_acc_rms_m_s2", "m/s²", TwoStage, Ride, Plain, true;
    /// r.m.s. secondary stroke y_s − y_p.
    SecondaryStrokeRms = "secondary_stroke_rms_m", "m", TwoStage, Ride, Plain, true;
    /// r.m.s. gap change y_p + u.
    PrimaryStrokeRms = "primary_stroke_rms_m", "m", Suspension, Ride, Plain, true;
    /// a_w, the Wk-weighted r.m.s. cabin acceleration (ISO 2631-1:1997 comfort).
    ComfortWkRms = "comfort_wk_rms_m_s2", "m/s²", Suspension, Ride, Plain, true;
    /// Sperling's vertical ride index Wz.
    SperlingWz = "sperling_wz", "1", Suspension, Ride, Plain, true;
    /// The Wf-weighted r.m.s. cabin acceleration (ISO 2631-1 Annex D, motion sickness).
    MotionSicknessWfRms = "motion_sickness_wf_rms_m_s2", "m/s²", Suspension, Ride, Plain, true;
    /// The 95th percentile of the Wb-weighted 5-s r.m.s. values (EN 12299), over a run.
    ComfortWbP95 = "comfort_wb_p95_m_s2", "m/s²", Suspension, Run, Plain, true;
    /// The motion sickness dose value over a run (ISO 2631-1 Annex D).
    MotionSicknessDose = "motion_sickness_dose_m_s1_5", "m/s^1.5", Suspension, Run, Plain, true;
    /// m_s v²/(R k_s): the secondary stroke a vertical curve of radius R imposes at speed v,
    /// once settled (the tightest curve of the line).
    SecondaryStrokeQuasiStatic = "secondary_stroke_quasi_static_m", "m", TwoStage, Curve, Plain, true;
    /// (m_p + m_s) v²/(R k_p): the gap change the tightest curve imposes once settled (m v²/(R k)
    /// for the sprung mass; k_p the stage's static stiffness).
    PrimaryStrokeQuasiStatic = "primary_stroke_quasi_static_m", "m", Suspension, Curve, Plain, true;
    /// 95th percentile over realisations: largest deflection.
    DeflectionMaxP95 = "deflection_max_m_p95", "m", Nothing, Peaks, P95(Quantity::DeflectionMax), true;
    /// 95th percentile over realisations: peak primary acceleration.
    PrimaryAccMaxP95 = "primary_acc_max_m_s2_p95", "m/s²", TwoStage, Peaks, P95(Quantity::PrimaryAccMax), true;
    /// 95th percentile over realisations: peak cabin acceleration.
    SecondaryAccMaxP95 = "secondary_acc_max_m_s2_p95", "m/s²", Suspension, Peaks, P95(Quantity::SecondaryAccMax), true;
    /// 95th percentile over realisations: peak cabin acceleration in g.
    SecondaryAccMaxGP95 = "secondary_acc_max_g_p95", "g", Suspension, Peaks, P95(Quantity::SecondaryAccMaxG), true;
    /// 95th percentile over realisations: largest force on the guideway.
    ContactForceMaxP95 = "contact_force_max_N_p95", "N", Nothing, Peaks, P95(Quantity::ContactForceMax), true;
    /// 95th percentile over realisations: largest gap change.
    PrimaryStrokeMaxP95 = "primary_stroke_max_m_p95", "m", Suspension, Peaks, P95(Quantity::PrimaryStrokeMax), true;
    /// 95th percentile over realisations: largest secondary stroke.
    SecondaryStrokeMaxP95 = "secondary_stroke_max_m_p95", "m", TwoStage, Peaks, P95(Quantity::SecondaryStrokeMax), true;
    /// 95th percentile over realisations: r.m.s. cabin acceleration.
    SecondaryAccRmsP95 = "secondary_acc_rms_m_s2_p95", "m/s²", Suspension, Ride, P95(Quantity::SecondaryAccRms), true;
    /// 95th percentile over realisations: r.m.s. secondary stroke.
    SecondaryStrokeRmsP95 = "secondary_stroke_rms_m_p95", "m", TwoStage, Ride, P95(Quantity::SecondaryStrokeRms), true;
    /// 95th percentile over realisations: r.m.s. gap change.
    PrimaryStrokeRmsP95 = "primary_stroke_rms_m_p95", "m", Suspension, Ride, P95(Quantity::PrimaryStrokeRms), true;
    /// 95th percentile over realisations: a_w.
    ComfortWkRmsP95 = "comfort_wk_rms_m_s2_p95", "m/s²", Suspension, Ride, P95(Quantity::ComfortWkRms), true;
    /// 95th percentile over realisations: Wz.
    SperlingWzP95 = "sperling_wz_p95", "1", Suspension, Ride, P95(Quantity::SperlingWz), true;
}

impl Quantity {
    /// Its value for one case, or `None` where the case does not produce it. Over a line
    /// run's realisations a plain quantity is their mean and a `_p95` one their 95th
    /// percentile.
    pub fn value(self, case: &CaseView<'_>) -> Option<f64> {
        if self.describes_beam() && !case.system.guideway.is_flexible() {
            return None;
        }
        match (self.statistic(), case.spread) {
            (Statistic::P95(base), Some(spread)) => percentile(spread.get(&base)?, 95.0),
            (Statistic::P95(_), None) => None,
            (Statistic::Plain, Some(spread)) if self.source() != Source::Curve => {
                let v = spread.get(&self)?;
                (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
            }
            (Statistic::Plain, _) => self.direct(case),
        }
    }

    /// The value of one crossing, run or realisation (`spread` not consulted).
    pub fn direct(self, case: &CaseView<'_>) -> Option<f64> {
        match self.source() {
            Source::Peaks => self.of_peaks(case.system, case.peaks?),
            Source::Ride | Source::Run => self.of_ride(case.ride?),
            Source::Curve => self.of_curve(case.system, case.speed_m_s),
        }
    }

    fn of_peaks(self, system: &System, p: &Peaks) -> Option<f64> {
        use Quantity as Q;
        let yref = || system.reference_deflection_m();
        let aref = || system.reference_acceleration_m_s2();
        match self {
            Q::MidspanDeflectionRatioMax => Some(p.midspan_deflection_max_m / yref()?),
            Q::SecondMidspanDeflectionRatioMax => {
                Some(p.second_midspan_deflection_max_m? / yref()?)
            }
            Q::MidspanDeflectionMax => Some(p.midspan_deflection_max_m),
            Q::TimeAtMidspanMax => Some(p.t_at_midspan_max_s),
            Q::XiAtMidspanMax => Some(p.xi_at_midspan_max),
            Q::SecondMidspanDeflectionMax => p.second_midspan_deflection_max_m,
            Q::TimeAtSecondMidspanMax => p.t_at_second_midspan_max_s,
            Q::XiAtSecondMidspanMax => p.xi_at_second_midspan_max,
            Q::DeflectionMax => Some(p.deflection_max_m),
            Q::PrimaryAccRatioMax => Some(p.primary_acc_max_m_s2? / aref()?),
            Q::SecondaryAccRatioMax => Some(p.secondary_acc_max_m_s2? / aref()?),
            Q::PrimaryAccMax => p.primary_acc_max_m_s2,
            Q::SecondaryAccMax => p.secondary_acc_max_m_s2,
            Q::SecondaryAccMaxG => p.secondary_acc_max_m_s2.map(|a| a / G_M_S2),
            Q::ContactForceMax => Some(p.contact_force_max_n),
            Q::ContactForceMin => Some(p.contact_force_min_n),
            // A train's forces are given, not computed: no load factor to report; a maglev
            // train's is its largest frame force over the largest static frame load.
            Q::DynamicLoadFactor => {
                Some(p.contact_force_max_n / system.vehicle.contact_static_load_n()?)
            }
            Q::PrimaryStrokeMax => p.primary_stroke_max_m,
            Q::SecondaryStrokeMax => p.secondary_stroke_max_m,
            Q::DeflectionOverSpan => Some(deflection_over_span(system, p)),
            _ => None,
        }
    }

    fn of_ride(self, r: &Ride) -> Option<f64> {
        use Quantity as Q;
        match self {
            Q::SecondaryAccRms => Some(r.secondary_acc_rms_m_s2),
            Q::PrimaryAccRms => Some(r.primary_acc_rms_m_s2),
            Q::SecondaryStrokeRms => Some(r.secondary_stroke_rms_m),
            Q::PrimaryStrokeRms => Some(r.primary_stroke_rms_m),
            Q::ComfortWkRms => Some(r.comfort_wk_rms_m_s2),
            Q::SperlingWz => Some(r.sperling_wz),
            Q::MotionSicknessWfRms => Some(r.motion_sickness_wf_rms_m_s2),
            Q::ComfortWbP95 => r.comfort_wb_p95_m_s2,
            Q::MotionSicknessDose => r.motion_sickness_dose_m_s1_5,
            _ => None,
        }
    }

    /// The settled strokes in the line's tightest vertical curve: the suspension carries the
    /// curve's v²/R on top of gravity.
    fn of_curve(self, system: &System, speed_m_s: f64) -> Option<f64> {
        let curve = system.alignment.as_ref()?.tightest()?;
        let a = curve.centripetal_m_s2(speed_m_s);
        match (self, &system.vehicle) {
            (Quantity::SecondaryStrokeQuasiStatic, Vehicle::TwoStage(t)) => {
                Some(t.secondary_mass_kg * a / t.secondary_stiffness_n_per_m)
            }
            (Quantity::PrimaryStrokeQuasiStatic, Vehicle::TwoStage(t)) => {
                Some(t.total_mass_kg() * a / t.primary.static_stiffness())
            }
            (Quantity::PrimaryStrokeQuasiStatic, Vehicle::SprungMass(m)) => {
                Some(m.mass_kg * a / m.stiffness_n_per_m)
            }
            // A train's car carries the load v²/R and the curve's sagitta across its length.
            (
                Quantity::SecondaryStrokeQuasiStatic | Quantity::PrimaryStrokeQuasiStatic,
                Vehicle::MaglevTrain(t),
            ) => {
                let kappa = match curve.kind {
                    crate::physics::excitation::CurveKind::Sag => -1.0,
                    crate::physics::excitation::CurveKind::Crest => 1.0,
                } / curve.radius_m;
                let [stroke, gap] = t.curve_quasi_static_m(kappa, speed_m_s)?;
                Some(if self == Quantity::SecondaryStrokeQuasiStatic {
                    stroke
                } else {
                    gap
                })
            }
            _ => None,
        }
    }

    /// In a run over several units, the unit (from 0) where the quantity's extreme occurred.
    /// `None` for the quantities of no single peak.
    pub fn unit_of(self, u: &PeakUnits) -> Option<usize> {
        use Quantity as Q;
        Some(match self {
            Q::MidspanDeflectionRatioMax
            | Q::MidspanDeflectionMax
            | Q::TimeAtMidspanMax
            | Q::XiAtMidspanMax => u.midspan_deflection,
            Q::SecondMidspanDeflectionRatioMax
            | Q::SecondMidspanDeflectionMax
            | Q::TimeAtSecondMidspanMax
            | Q::XiAtSecondMidspanMax => u.second_midspan_deflection,
            Q::DeflectionMax | Q::DeflectionOverSpan => u.deflection,
            Q::PrimaryAccRatioMax | Q::PrimaryAccMax => u.primary_acc,
            Q::SecondaryAccRatioMax | Q::SecondaryAccMax | Q::SecondaryAccMaxG => u.secondary_acc,
            Q::ContactForceMax | Q::DynamicLoadFactor => u.contact_force_max,
            Q::ContactForceMin => u.contact_force_min,
            Q::PrimaryStrokeMax => u.primary_stroke,
            Q::SecondaryStrokeMax => u.secondary_stroke,
            _ => return None,
        })
    }

    /// Whether it is a ratio to the report's references (P L³/48EI, y_m, y_m ω_1²), which
    /// only the analytic beam defines.
    fn refers_to_beam_reference(self) -> bool {
        use Quantity as Q;
        matches!(
            self,
            Q::MidspanDeflectionRatioMax
                | Q::SecondMidspanDeflectionRatioMax
                | Q::PrimaryAccRatioMax
                | Q::SecondaryAccRatioMax
        )
    }

    /// Whether it describes a flexible guideway: its deflection, or a ratio referred to the
    /// beam's static deflection y_m. A rigid guideway has neither.
    fn describes_beam(self) -> bool {
        use Quantity as Q;
        let base = match self.statistic() {
            Statistic::P95(b) => b,
            Statistic::Plain => self,
        };
        base.source() == Source::Peaks
            && !matches!(
                base,
                Q::PrimaryAccMax
                    | Q::SecondaryAccMax
                    | Q::SecondaryAccMaxG
                    | Q::ContactForceMax
                    | Q::ContactForceMin
                    | Q::DynamicLoadFactor
                    | Q::PrimaryStrokeMax
                    | Q::SecondaryStrokeMax
            )
    }

    /// Whether cases of this system produce the quantity, whatever their regime.
    pub fn available(self, system: &System) -> bool {
        if self.describes_beam() && !system.guideway.is_flexible() {
            return false;
        }
        if self.refers_to_beam_reference() && system.guideway.beam().is_none() {
            return false;
        }
        if self == Quantity::DynamicLoadFactor && system.vehicle.contact_static_load_n().is_none() {
            return false;
        }
        let spans = system.guideway.spans();
        match self.needs() {
            Needs::Nothing => true,
            Needs::TwoSpans => spans >= 2,
            Needs::Suspension => system.vehicle.has_suspension(),
            Needs::TwoStage => matches!(
                system.vehicle,
                Vehicle::TwoStage(_) | Vehicle::MaglevTrain(_)
            ),
        }
    }

    /// Whether cases of this system in this regime produce the quantity.
    pub fn available_in(self, system: &System, regime: &Regime) -> bool {
        if !self.available(system) {
            return false;
        }
        let from_source = match self.source() {
            Source::Peaks => !matches!(regime, Regime::Spectral),
            Source::Ride => true,
            Source::Run => matches!(regime, Regime::FromRest { .. } | Regime::Line { .. }),
            Source::Curve => matches!(regime, Regime::Line { .. }) && system.alignment.is_some(),
        };
        let statistic = match self.statistic() {
            Statistic::Plain => true,
            Statistic::P95(_) => regime.realisations(system) > 1,
        };
        from_source && statistic
    }

    /// The quantities cases of this system produce, in any regime.
    pub fn available_for(system: &System) -> Vec<Quantity> {
        Quantity::ALL
            .iter()
            .copied()
            .filter(|q| q.available(system))
            .collect()
    }

    /// The quantities cases of this system produce in this regime.
    pub fn available_in_regime(system: &System, regime: &Regime) -> Vec<Quantity> {
        Quantity::ALL
            .iter()
            .copied()
            .filter(|q| q.available_in(system, regime))
            .collect()
    }

    /// Every name, for "did you mean" and error messages.
    pub fn names() -> Vec<&'static str> {
        Quantity::ALL.iter().map(|q| q.name()).collect()
    }
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is no quantity.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not a result quantity")]
pub struct UnknownQuantity(pub String);

impl FromStr for Quantity {
    type Err = UnknownQuantity;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Quantity::ALL
            .iter()
            .copied()
            .find(|q| q.name() == s)
            .ok_or_else(|| UnknownQuantity(s.to_string()))
    }
}

impl Serialize for Quantity {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for Quantity {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

/// The case-summary quantities of one case with their values (`None` where the model does not
/// produce one); serialises as `{ name: value or null }`.
#[derive(Clone, Debug, PartialEq)]
pub struct PeakSummary {
    values: Vec<(Quantity, Option<f64>)>,
}

impl PeakSummary {
    /// Every case-summary quantity of a case in `regime`: each peak quantity (null where the
    /// model has none, as the summary has always listed them), and the others where the
    /// case's regime produces them (a line run's `_p95` statistics, a run's dose, a curve's
    /// quasi-static strokes) and the case carries ride values (a unit's peaks alone do not).
    pub fn new(case: &CaseView<'_>, regime: &Regime) -> Self {
        PeakSummary {
            values: Quantity::ALL
                .iter()
                .filter(|q| q.in_case_summary())
                .filter(|q| {
                    let has_ride = case.ride.is_some() || case.spread.is_some();
                    (q.source() == Source::Peaks && q.statistic() == Statistic::Plain)
                        || (q.available_in(case.system, regime)
                            && (q.source() == Source::Peaks
                                || q.source() == Source::Curve
                                || has_ride))
                })
                .map(|&q| (q, q.value(case)))
                .collect(),
        }
    }

    /// The value of one quantity (`None` if the model does not produce it or the summary does
    /// not carry it).
    pub fn get(&self, q: Quantity) -> Option<f64> {
        self.values
            .iter()
            .find(|(k, _)| *k == q)
            .and_then(|(_, v)| *v)
    }

    /// The quantities and their values, in summary order.
    pub fn iter(&self) -> impl Iterator<Item = (Quantity, Option<f64>)> + '_ {
        self.values.iter().copied()
    }
}

impl Serialize for PeakSummary {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.values.len()))?;
        for (q, v) in &self.values {
            m.serialize_entry(q.name(), v)?;
        }
        m.end()
    }
}

/// The largest deflection over the span: w_max/L on equal spans; on a chain of unequal spans,
/// span by span at the midspans, max_k w_k/L_k (each span against its own length, as a
/// deflection limit L/n is applied).
fn deflection_over_span(system: &System, p: &Peaks) -> f64 {
    match system.guideway.chain() {
        Some(c) if c.spans_m.iter().any(|l| *l != c.spans_m[0]) => p
            .span_midspan_deflection_max_m
            .iter()
            .zip(&c.spans_m)
            .map(|(w, l)| w / l)
            .fold(f64::NEG_INFINITY, f64::max),
        _ => p.deflection_max_m / system.guideway.span_m(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_parses_back_to_its_quantity() {
        for &q in Quantity::ALL {
            assert_eq!(q.name().parse::<Quantity>(), Ok(q));
        }
        assert!("cabin_comfort".parse::<Quantity>().is_err());
        let mut names = Quantity::names();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), Quantity::ALL.len(), "names are unique");
    }

    #[test]
    fn every_name_carries_its_unit() {
        // Keys name their unit: a quantity in m ends in `_m`, in m/s² in `_m_s2`, and so on.
        for &q in Quantity::ALL {
            let suffix = match q.unit() {
                "m" => "_m",
                "s" => "_s",
                "m/s²" => "_m_s2",
                "m/s^1.5" => "_m_s1_5",
                "N" => "_N",
                "g" => "_g",
                "1" => "",
                other => panic!("{q}: unexpected unit {other}"),
            };
            // A statistic's name is its quantity's, with the statistic after the unit.
            let name = match q.statistic() {
                Statistic::P95(base) => {
                    assert_eq!(q.name(), format!("{}_p95", base.name()));
                    assert_eq!(q.unit(), base.unit());
                    base.name()
                }
                Statistic::Plain => q.name(),
            };
            assert!(name.ends_with(suffix), "{q} in {}", q.unit());
        }
    }
}
