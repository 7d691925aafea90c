//! `evaluations.jsonl`: every evaluation of a design study, written beside its report and
//! replayed by the next run of the same problem with the same numerics (a hot start). The
//! first line holds the problem's fingerprint; a record of another problem, another tool
//! version or other numerics is ignored.

use std::path::Path;

use crate::design::problem::{CaseSpec, EvaluationLog, Record};

/// The replay key of a problem: FNV-1a of the tool's version, the numerics revision and the
/// problem text, so that a solver change never replays old evaluations.
pub fn fingerprint(problem_text: &str) -> u64 {
    let keyed = format!(
        "{}\n{}\n{problem_text}",
        env!("CARGO_PKG_VERSION"),
        crate::NUMERICS_REVISION
    );
    keyed.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The record file's text: a header line with the fingerprint and the load cases (names and
/// speeds), then one evaluation a line.
pub fn evaluations_jsonl(log: &EvaluationLog, cases: &[CaseSpec], fingerprint: u64) -> String {
    let mut s = serde_json::json!({
        "problem_fingerprint": format!("{fingerprint:016x}"),
        "cases": cases,
    })
    .to_string();
    s.push('\n');
    for r in log.records() {
        s.push_str(&serde_json::to_string(&r).expect("a record serialises"));
        s.push('\n');
    }
    s
}

/// The evaluations of a record file, if it exists and belongs to this fingerprint. Lines that
/// do not parse are skipped (a record cut short by a crash loses only its last line).
pub fn read_evaluations(path: &Path, fingerprint: u64) -> Option<Vec<Record>> {
    parse_evaluations(&std::fs::read_to_string(path).ok()?, fingerprint)
}

/// The evaluations of a record file's text, if it belongs to this fingerprint.
pub fn parse_evaluations(text: &str, fingerprint: u64) -> Option<Vec<Record>> {
    let mut lines = text.lines();
    let header: serde_json::Value = serde_json::from_str(lines.next()?).ok()?;
    if header["problem_fingerprint"].as_str()? != format!("{fingerprint:016x}") {
        return None;
    }
    Some(lines.filter_map(|l| serde_json::from_str(l).ok()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::Quantity;
    use std::collections::BTreeMap;

    #[test]
    fn a_record_file_reads_back_only_under_its_own_fingerprint() {
        let log = EvaluationLog::default();
        log.insert(Record {
            variables: vec![0.8, 0.3],
            cases: vec![BTreeMap::from([(
                Quantity::SecondaryStrokeMax,
                vec![0.011, 0.012],
            )])],
            seconds: 0.5,
        });
        let fp = fingerprint("[guideway]\nspan_m = 24.858\n");
        assert_ne!(fp, fingerprint("[guideway]\nspan_m = 24.859\n"));
        let dir = std::env::temp_dir().join(format!("maglev-replay-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("evaluations.jsonl");
        let cases = [CaseSpec {
            name: "baseline".into(),
            speeds_m_s: vec![100.0],
        }];
        let mut text = evaluations_jsonl(&log, &cases, fp);
        text.push_str("{\"variables\": [1.0, cut short\n");
        std::fs::write(&path, text).unwrap();
        let back = read_evaluations(&path, fp).expect("same fingerprint");
        assert_eq!(back, log.records(), "the cut line is skipped");
        assert!(read_evaluations(&path, fp ^ 1).is_none());
        assert!(read_evaluations(&dir.join("missing.jsonl"), fp).is_none());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
