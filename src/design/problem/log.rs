//! The record of a study's evaluations: a cache keyed by the exact variable values (so that
//! finite differences and restarts never recompute a design), and the ordered list of every
//! evaluation, replayed ones first, which io persists as `evaluations.jsonl`.

use std::collections::{BTreeMap, HashMap};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde::{Deserialize, Serialize};

use crate::study::Quantity;

/// One load case's quantities: each one's value at each of the case's speeds (NaN where a
/// model has none).
pub type CaseValues = BTreeMap<Quantity, Vec<f64>>;

/// One evaluation: the variables and, per load case and speed, every quantity the study needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The design, in physical units.
    pub variables: Vec<f64>,
    /// Per load case (in the statement's order), its quantities at its speeds.
    pub cases: Vec<CaseValues>,
    /// Wall time of the evaluation, s.
    pub seconds: f64,
}

impl Record {
    /// The largest value of `q` over the speeds of `case` (−∞ if the record lacks it).
    pub fn worst(&self, case: usize, q: Quantity) -> f64 {
        self.at_speeds(case, q)
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The values of `q` at each speed of `case` (empty if the record lacks it).
    pub fn at_speeds(&self, case: usize, q: Quantity) -> &[f64] {
        self.cases
            .get(case)
            .and_then(|c| c.get(&q))
            .map_or(&[], |v| v.as_slice())
    }
}

/// What a study's records look like: their number of variables, and per load case its
/// quantities and its number of speeds.
#[derive(Clone, Copy, Debug)]
pub struct RecordShape<'a> {
    /// Design variables.
    pub dim: usize,
    /// Per case, the quantities each record must hold.
    pub quantities: &'a [Vec<Quantity>],
    /// Per case, its speeds.
    pub speeds: &'a [usize],
}

impl RecordShape<'_> {
    /// Whether a record fits.
    pub fn fits(&self, r: &Record) -> bool {
        r.variables.len() == self.dim
            && r.variables.iter().all(|v| v.is_finite())
            && r.cases.len() == self.quantities.len()
            && self
                .quantities
                .iter()
                .zip(self.speeds)
                .zip(&r.cases)
                .all(|((qs, n), values)| {
                    qs.iter()
                        .all(|q| values.get(q).is_some_and(|v| v.len() == *n))
                })
    }
}

/// The cache and the ordered record of a study's evaluations. Shared by the parallel
/// evaluations of a study (interior mutability behind mutexes).
#[derive(Debug, Default)]
pub struct EvaluationLog {
    cache: Mutex<HashMap<Vec<u64>, Record>>,
    recorded: Mutex<Vec<Record>>,
    replayed: AtomicUsize,
}

fn key(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

impl EvaluationLog {
    /// The cached evaluation of exactly these variables.
    pub fn get(&self, x: &[f64]) -> Option<Record> {
        self.cache
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(&key(x))
            .cloned()
    }

    /// Caches and records a new evaluation.
    pub fn insert(&self, r: Record) {
        self.cache
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(key(&r.variables), r.clone());
        self.recorded
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(r);
    }

    /// Seeds the cache with earlier evaluations (hot start); returns how many were taken. They
    /// are kept in the record ahead of new ones, so that the next record file still holds
    /// them. A record is taken only if it fits the study: `shape.dim` finite variables, and
    /// each of the study's quantities with one value per speed (a record file edited by hand
    /// or cut short must not feed the optimiser rows of the wrong length). Repeats are skipped.
    pub fn replay(&self, records: Vec<Record>, shape: &RecordShape<'_>) -> usize {
        let mut cache = self.cache.lock().unwrap_or_else(|e| e.into_inner());
        let mut recorded = self.recorded.lock().unwrap_or_else(|e| e.into_inner());
        let mut taken = 0;
        for r in records {
            if shape.fits(&r) && !cache.contains_key(&key(&r.variables)) {
                cache.insert(key(&r.variables), r.clone());
                recorded.push(r);
                taken += 1;
            }
        }
        self.replayed.fetch_add(taken, Ordering::Relaxed);
        taken
    }

    /// Every evaluation in order, replayed ones first.
    pub fn records(&self) -> Vec<Record> {
        self.recorded
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    /// Evaluations taken from an earlier run's record.
    pub fn replayed(&self) -> usize {
        self.replayed.load(Ordering::Relaxed)
    }

    /// Evaluations computed by this run (not replayed).
    pub fn computed(&self) -> usize {
        self.recorded
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .len()
            .saturating_sub(self.replayed())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(x: f64, q: f64) -> Record {
        Record {
            variables: vec![x, 1.0],
            cases: vec![BTreeMap::from([(
                Quantity::SecondaryAccMaxG,
                vec![q, 2.0 * q],
            )])],
            seconds: 0.0,
        }
    }

    #[test]
    fn an_inserted_evaluation_is_found_by_its_exact_variables() {
        let log = EvaluationLog::default();
        log.insert(record(0.5, 0.1));
        assert_eq!(log.get(&[0.5, 1.0]), Some(record(0.5, 0.1)));
        // The key is the exact bits: the nearest other double is another design.
        assert_eq!(log.get(&[0.5f64.next_up(), 1.0]), None);
        assert_eq!(log.computed(), 1);
        assert_eq!(log.replayed(), 0);
    }

    #[test]
    fn replayed_evaluations_come_first_and_are_not_counted_as_computed() {
        let log = EvaluationLog::default();
        let earlier = vec![record(0.1, 1.0), record(0.2, 2.0), record(0.1, 9.0)];
        // The repeat of 0.1 and a record of another dimension are not taken.
        let mut odd = record(0.3, 3.0);
        odd.variables.push(0.0);
        let mut all = earlier.clone();
        all.push(odd);
        // A record missing a value at a speed does not fit either.
        let mut short = record(0.5, 5.0);
        short.cases[0]
            .get_mut(&Quantity::SecondaryAccMaxG)
            .unwrap()
            .pop();
        all.push(short);
        let shape = RecordShape {
            dim: 2,
            quantities: &[vec![Quantity::SecondaryAccMaxG]],
            speeds: &[2],
        };
        assert_eq!(log.replay(all, &shape), 2);
        log.insert(record(0.4, 4.0));
        let order: Vec<f64> = log.records().iter().map(|r| r.variables[0]).collect();
        assert_eq!(order, vec![0.1, 0.2, 0.4]);
        assert_eq!((log.replayed(), log.computed()), (2, 1));
        assert_eq!(
            log.get(&[0.1, 1.0])
                .unwrap()
                .worst(0, Quantity::SecondaryAccMaxG),
            2.0
        );
    }

    #[test]
    fn a_record_serialises_with_quantity_names_and_reads_back() {
        let r = record(0.5, 0.25);
        let text = serde_json::to_string(&r).unwrap();
        assert!(
            text.contains("\"secondary_acc_max_g\":[0.25,0.5]"),
            "{text}"
        );
        let back: Record = serde_json::from_str(&text).unwrap();
        assert_eq!(back, r);
        assert_eq!(back.at_speeds(0, Quantity::SecondaryAccMaxG), &[0.25, 0.5]);
        assert!(back.at_speeds(0, Quantity::PrimaryAccMax).is_empty());
        assert!(back.at_speeds(1, Quantity::SecondaryAccMaxG).is_empty());
    }
}
