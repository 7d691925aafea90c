//! Reports as a reader gets them: well-formed SVG and HTML, the right series, the numbers of
//! summary.json, deterministic output.

use std::path::{Path, PathBuf};
use std::process::Command;

fn run_problem(name: &str, tag: &str) -> PathBuf {
    let out = std::env::temp_dir().join(format!("maglev-report-{}-{tag}", std::process::id()));
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("problems")
        .join(name);
    let o = Command::new(env!("CARGO_BIN_EXE_maglev-design"))
        .args([
            "run",
            p.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn svgs(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    v.sort();
    v
}

/// Polylines drawn for data series (the axes and grid are lines and rectangles).
fn polyline_points(svg: &str) -> Vec<usize> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .map(|n| {
            n.attribute("points")
                .unwrap_or("")
                .split_whitespace()
                .count()
        })
        .collect()
}

#[test]
fn svgs_and_html_are_well_formed_and_complete() {
    let dir = run_problem("tr06_emsland_steel.toml", "steel");
    let files = svgs(&dir);
    let names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for expected in [
        "secondary_acc_vs_speed.svg",
        "primary_acc_vs_speed.svg",
        "midspan_deflection_vs_speed.svg",
        "dynamic_load_factor_vs_speed.svg",
        "history_deflection.svg",
        "history_secondary_acc.svg",
        "history_primary_acc.svg",
        "history_contact_force.svg",
        "history_gap.svg",
    ] {
        assert!(
            names.iter().any(|n| n == expected),
            "missing {expected} in {names:?}"
        );
    }
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
    }
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let doc = roxmltree::Document::parse_with_options(
        &html,
        roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        },
    )
    .expect("report.html is well-formed");
    assert_eq!(
        doc.descendants().filter(|n| n.has_tag_name("svg")).count(),
        files.len(),
        "every SVG inline"
    );
    assert!(!html.contains("<script"), "no scripts");
    // Nothing loaded from elsewhere (the SVG namespace URI is an identifier, not a load).
    for attr in ["src", "href"] {
        assert!(
            doc.descendants().all(|n| n.attribute(attr).is_none()),
            "external {attr} in report.html"
        );
    }
}

#[test]
fn speed_charts_carry_one_point_per_speed_and_coupling() {
    let dir = run_problem("tr06_emsland_concrete.toml", "concrete");
    let svg = std::fs::read_to_string(dir.join("secondary_acc_vs_speed.svg")).unwrap();
    // Coupled is a polyline of 46 points; uncoupled is dashed (short segments), so count its
    // points through the summary instead and check the solid one exactly.
    let lines = polyline_points(&svg);
    assert!(
        lines.contains(&46),
        "a 46-point series expected, found {lines:?}"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let cases = s["cases"].as_array().unwrap();
    assert_eq!(
        cases.iter().filter(|c| c["coupling"] == "coupled").count(),
        46
    );
    assert_eq!(
        cases
            .iter()
            .filter(|c| c["coupling"] == "uncoupled")
            .count(),
        46
    );
}

#[test]
fn the_peak_table_holds_the_summary_numbers() {
    let dir = run_problem("tr06_emsland_concrete.toml", "table");
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let top = s["cases"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| (c["speed_kmh"].as_f64().unwrap() - 500.0).abs() < 1e-9);
    for c in top {
        let acc = c["secondary_acc_max_m_s2"].as_f64().unwrap();
        let mid = c["midspan_deflection_max_m"].as_f64().unwrap() * 1e3;
        for value in [acc, mid] {
            let shown = maglev_design::report::html::num(value);
            assert!(
                html.contains(&format!("<td>{shown}</td>")),
                "{shown} not in the table"
            );
        }
    }
}

#[test]
fn reports_are_deterministic() {
    let a = run_problem("report_baseline.toml", "det-a");
    let b = run_problem("report_baseline.toml", "det-b");
    for f in svgs(&a) {
        let name = f.file_name().unwrap();
        assert_eq!(
            std::fs::read(&f).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
            "{name:?} differs"
        );
    }
    assert_eq!(
        std::fs::read(a.join("report.html")).unwrap(),
        std::fs::read(b.join("report.html")).unwrap()
    );
}

#[test]
fn an_analysis_report_has_no_design_sections() {
    let dir = run_problem("report_baseline.toml", "nodesign");
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(!html.contains("Design variables") && !html.contains("Constraints"));
    assert!(html.contains("What was analysed"));
}

#[test]
fn legend_labels_stay_inside_the_picture() {
    // Text is laid out by the viewer; at 13 px a sans-serif character is at most about 7 px
    // wide. Every label, from its anchor, must end within the SVG's width. The span study has
    // the longest labels ("deflection limit (optimum span): ... mm").
    let dir = run_problem("tr06_steel_span_design.toml", "legends");
    for f in svgs(&dir) {
        let svg = std::fs::read_to_string(&f).unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let width: f64 = doc
            .root_element()
            .attribute("width")
            .unwrap()
            .parse()
            .unwrap();
        for t in doc.descendants().filter(|n| n.has_tag_name("text")) {
            if t.attribute("text-anchor") == Some("end")
                || t.attribute("text-anchor") == Some("middle")
            {
                continue;
            }
            let x: f64 = t.attribute("x").unwrap_or("0").parse().unwrap();
            let chars = t.text().unwrap_or("").trim().chars().count() as f64;
            assert!(
                x + 7.0 * chars <= width,
                "{}: \"{}\" runs to {} of {width} px",
                f.display(),
                t.text().unwrap_or("").trim(),
                x + 7.0 * chars
            );
        }
    }
}

#[test]
fn the_summary_written_case_by_case_is_the_summary_serialised_whole() {
    // summary.json is streamed a case at a time (so that a long sweep does not hold its text in
    // memory); the bytes must be those of serialising the whole summary at once.
    use maglev_design::io::problem::ProblemFile;
    use maglev_design::pipeline::{Hooks, run};
    // The rigid ride study: a design with load cases, and quick.
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/tr06_ride_rigid.toml");
    let r = run(ProblemFile::read(&p).unwrap(), None, &Hooks::default()).unwrap();
    let whole = serde_json::to_string_pretty(&serde_json::to_value(&r.summary).unwrap()).unwrap();
    assert_eq!(r.summary.to_json(), whole);
    assert!(r.summary.cases.len() >= 8 && r.summary.design.is_some());
}

#[test]
fn a_report_says_where_the_magnet_would_have_to_push() {
    // TR06 on the Emsland steel guideway: above about 420 km/h the model's force on the
    // guideway falls below zero, which an attractive magnet cannot give. The report says so
    // first, with the count and first speed it reads from summary.json; on concrete, where the
    // force stays positive, it says nothing of the kind.
    for (problem, tag) in [
        ("tr06_emsland_steel.toml", "lift-steel"),
        ("tr06_emsland_concrete.toml", "lift-concrete"),
    ] {
        let out = run_problem(problem, tag);
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        let below: Vec<f64> = s["cases"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|c| c["contact_force_min_N"].as_f64().unwrap() < 0.0)
            .map(|c| c["speed_kmh"].as_f64().unwrap())
            .collect();
        let html = std::fs::read_to_string(out.join("report.html")).unwrap();
        let said = html.contains("Outside the model's validity");
        assert_eq!(said, !below.is_empty(), "{problem}");
        if let Some(first) = below.iter().copied().reduce(f64::min) {
            assert!(
                html.contains(&format!("in {} case(s), from {first:.1} km/h", below.len())),
                "{problem}"
            );
        }
        if problem.contains("steel") {
            assert!(
                !below.is_empty(),
                "the steel guideway's fast cases lift off"
            );
        }
    }
}
