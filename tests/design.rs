//! The design assistant on maglev problems: against brute force, infeasible studies, bad
//! input, and the outputs a user reads.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use maglev_design::design::Status;
use maglev_design::design::runner::{DesignSettings, run_design};
use maglev_design::io::design::parse_design;
use maglev_design::study::Quantity;

fn shipped(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("problems")
            .join(name),
    )
    .unwrap()
}

/// TR06 concrete at 400 km/h with a two-variable design section.
fn two_variable(design: &str) -> String {
    let base = shipped("tr06_emsland_concrete.toml");
    let body = &base[..base.find("[analysis]").unwrap()];
    format!("{body}[analysis]\nspeeds_kmh = [400.0]\n\n{design}")
}

const BRUTE: &str = r#"[design]
objective = { minimize = "secondary_stroke_max_m" }
speeds_kmh = [400.0]
starts = 4
variables = [
  { key = "vehicle.secondary_frequency_hz", min = 0.4, max = 1.5 },
  { key = "vehicle.secondary_damping_ratio", min = 0.05, max = 0.75 },
]
constraints = [ { quantity = "secondary_acc_max_g", max = 0.05 } ]
"#;

/// The design run from four starts, which must converge.
fn converged_from_four_starts(
    p: &maglev_design::design::problem::DesignProblem,
) -> maglev_design::design::runner::DesignOutcome {
    let out = run_design(
        p,
        &DesignSettings {
            starts: 4,
            ..DesignSettings::default()
        },
        None,
    )
    .unwrap();
    assert_eq!(out.status, Status::Converged);
    out
}

/// The optimum `out` of minimising the cabin's stroke under 0.05 g at the cabin, over two
/// variables in `boxes`, against an n × n grid of the same box on the same time grid: no worse
/// than the grid's best feasible point, and within a cell of it.
fn matches_the_grid(
    p: &maglev_design::design::problem::DesignProblem,
    out: &maglev_design::design::runner::DesignOutcome,
    n: usize,
    boxes: [(f64, f64); 2],
) {
    let cell = boxes.map(|(lo, hi)| (hi - lo) / (n - 1) as f64);
    let mut best = (f64::INFINITY, 0.0, 0.0);
    for i in 0..n {
        for j in 0..n {
            let x = [
                boxes[0].0 + i as f64 * cell[0],
                boxes[1].0 + j as f64 * cell[1],
            ];
            let r = p.record(&x).unwrap();
            let q = |k: &str| r.at_speeds(0, k.parse().unwrap())[0];
            if q("secondary_acc_max_g") <= 0.05 && q("secondary_stroke_max_m") < best.0 {
                best = (q("secondary_stroke_max_m"), x[0], x[1]);
            }
        }
    }
    assert!(
        out.optimum.objective <= best.0 * (1.0 + 1e-9),
        "SQP {} worse than the grid's best {}",
        out.optimum.objective,
        best.0
    );
    let (a, b) = (out.optimum_values[0], out.optimum_values[1]);
    assert!(
        (a - best.1).abs() <= cell[0] && (b - best.2).abs() <= cell[1],
        "SQP ({a}, {b}) vs grid ({}, {})",
        best.1,
        best.2
    );
}

#[test]
fn two_variable_maglev_optimum_matches_brute_force() {
    // A stiffer cabin suspension follows the magnets (small stroke) but transmits more
    // acceleration: the ride limit is active at the optimum.
    let spec = parse_design(&two_variable(BRUTE), "brute.toml", "brute")
        .unwrap()
        .unwrap();
    let p = &spec.problem;
    let out = converged_from_four_starts(p);
    let acc = out.optimum.quantity(0, Quantity::SecondaryAccMaxG).unwrap();
    assert!(
        (acc / 0.05 - 1.0).abs() < 1e-6,
        "active constraint holds to 1e-6: {acc}"
    );

    // Dense grid on the same (fixed) time grid as the optimiser.
    matches_the_grid(p, &out, 41, [(0.4, 1.5), (0.05, 0.75)]);
    // The multiplier says what the ride limit costs: positive when active.
    assert!(out.multipliers.iter().any(|m| m.active && m.value > 0.0));
}

#[test]
fn infeasible_design_is_reported_as_infeasible() {
    // No cabin suspension in these bounds reaches 0.001 g at 400 km/h.
    let text = two_variable(
        &BRUTE
            .replace("max = 0.05 }", "max = 0.001 }")
            .replace("min = 0.4, max = 1.5", "min = 1.0, max = 1.5"),
    );
    let spec = parse_design(&text, "infeasible.toml", "infeasible")
        .unwrap()
        .unwrap();
    let out = run_design(
        &spec.problem,
        &DesignSettings {
            starts: 3,
            ..DesignSettings::default()
        },
        None,
    )
    .unwrap();
    assert!(
        matches!(out.status, Status::Infeasible { .. }),
        "{:?}",
        out.status
    );
    assert!(out.runs.iter().all(|r| r.status != Status::Converged));
    assert!(!out.feasibility.feasible);
    // The least-violating point: the softest, as the acceleration falls with the frequency.
    assert!(
        (out.optimum_values[0] - 1.0).abs() < 1e-3,
        "{:?}",
        out.optimum_values
    );
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_maglev-design"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("maglev-design-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run_text(name: &str, text: &str, out: &Path) -> Output {
    let dir = scratch(name);
    let p = dir.join("problem.toml");
    std::fs::write(&p, text).unwrap();
    bin()
        .args([
            "run",
            p.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap()
}

#[test]
fn bad_design_input_exits_2_with_a_clear_message() {
    let good = two_variable(BRUTE);
    let cases = [
        ("unknown-key", good.replace("starts = 4", "startz = 4"), "did you mean `starts`"),
        ("unknown-variable", good.replace("vehicle.secondary_damping_ratio", "vehicle.secondary_dampng_ratio"), "vehicle.secondary_damping_ratio"),
        ("unknown-quantity", good.replace("quantity = \"secondary_acc_max_g\"", "quantity = \"cabin_comfort\""), "cabin_comfort"),
        // A single span has no second midspan: refused, with the list of what it has.
        ("unavailable-quantity", good.replace("quantity = \"secondary_acc_max_g\"", "quantity = \"second_midspan_deflection_max_m\""), "a quantity the model produces in load case \"baseline\" (steady regime): midspan_deflection_ratio_max, midspan_deflection_max_m"),
        ("min-above-max", good.replace("min = 0.4, max = 1.5", "min = 1.5, max = 0.4"), "design.variables[0].max"),
        ("empty-variables", good.replace(
            "variables = [\n  { key = \"vehicle.secondary_frequency_hz\", min = 0.4, max = 1.5 },\n  { key = \"vehicle.secondary_damping_ratio\", min = 0.05, max = 0.75 },\n]",
            "variables = []",
        ), "design.variables"),
        ("linear-no-variable", good.replace("constraints =", "linear = [ { terms = { \"vehicle.primary_frequency_hz\" = 1.0 }, max = 5.0 } ]\nconstraints ="), "vehicle.primary_frequency_hz"),
        ("limit-not-a-ratio", good.replace("max = 0.05 }", "max = \"L/3800\" }"), "design.constraints[0].max"),
        ("limit-bad-ratio", good.replace("quantity = \"secondary_acc_max_g\", max = 0.05", "quantity = \"deflection_over_span\", max = \"L/abc\""), "design.constraints[0].max"),
        ("bound-beyond-the-key's-range", good.replace("min = 0.4, max = 1.5", "min = 0.4, max = 5000.0"), "design.variables[0].max"),
        ("too-many-design-speeds", good.replace("speeds_kmh = [400.0]\nstarts", &format!("speeds_kmh = [{}]\nstarts", vec!["400.0"; 60].join(", "))), "design.speeds_kmh"),
        ("objective-unavailable", good.replace("minimize = \"secondary_stroke_max_m\"", "minimize = \"xi_at_second_midspan_max\""), "design.objective.minimize"),
        ("objective-unknown", good.replace("minimize = \"secondary_stroke_max_m\"", "minimize = \"stroke\""), "design.objective.minimize"),
        // A train's counts set its geometry: not a continuous variable, and said so.
        ("a-trains-count", train_design().replace("vehicle.secondary_frequency_hz\", min = 0.4, max = 1.5", "vehicle.frames_per_car\", min = 2.0, max = 6.0"), "not a count"),
    ];
    for (name, text, needle) in cases {
        assert_ne!(text, good, "{name}: the mutation did not apply");
        let o = run_text(name, &text, &scratch(name).join("out"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(needle), "{name}: `{needle}` not in: {err}");
    }
}

#[test]
fn a_design_run_writes_its_outputs_and_replays_its_evaluations() {
    let text = two_variable(&BRUTE.replace("starts = 4", "starts = 2")).replace(
        "[analysis]\nspeeds_kmh = [400.0]",
        "[analysis]\nspeeds_kmh = [300.0, 350.0, 400.0, 450.0]",
    );
    assert!(
        text.contains("350.0, 400.0"),
        "the analysis speeds were replaced"
    );
    let out = scratch("outputs").join("out");
    let o = run_text("outputs", &text, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let d = &s["design"];
    for k in [
        "status",
        "baseline",
        "optimum",
        "active_constraints",
        "multipliers",
        "iterations",
        "evaluations",
        "feasible_on_dense_grid",
    ] {
        assert!(d.get(k).is_some(), "design.{k} missing");
    }
    assert_eq!(d["status"], "converged");
    assert_eq!(d["feasible_on_dense_grid"], true);
    // One operating speed has no range to span: the re-check runs it on the adaptive grid.
    let dense = d["dense_check"]["speeds_kmh"].as_array().unwrap();
    assert!(!dense.is_empty());
    assert!(
        dense
            .iter()
            .all(|v| d["speeds_kmh"].as_array().unwrap().contains(v))
    );
    assert_eq!(d["active_constraints"][0], "secondary_acc_max_g");
    let computed = d["evaluations_computed"].as_u64().unwrap();
    assert!(computed > 10);

    // The optimum is a runnable problem file with the optimum's values.
    let opt = out.join("optimum.toml");
    let o2 = bin()
        .args(["check", opt.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        o2.status.success(),
        "{}",
        String::from_utf8_lossy(&o2.stderr)
    );
    let t: toml::Table = std::fs::read_to_string(&opt).unwrap().parse().unwrap();
    let fs = t["vehicle"]["secondary_frequency_hz"].as_float().unwrap();
    assert!(
        (fs - d["optimum"]["variables"]["vehicle.secondary_frequency_hz"]
            .as_f64()
            .unwrap())
        .abs()
            < 1e-12
    );

    // The report has the design sections, and both the baseline and the optimum series.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    for needle in [
        "Design variables",
        "Constraints",
        "Convergence",
        "Feasible on the dense re-evaluation",
        "baseline, coupled",
        "optimum, coupled",
    ] {
        assert!(html.contains(needle), "report lacks `{needle}`");
    }
    // Baseline and optimum are each one solid polyline of one point per analysis speed (4).
    let svg = std::fs::read_to_string(out.join("secondary_acc_vs_speed.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let four_point_lines = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .filter(|n| {
            n.attribute("points")
                .is_some_and(|p| p.split_whitespace().count() == 4)
        })
        .count();
    assert_eq!(
        four_point_lines, 2,
        "baseline and optimum series with 4 points each"
    );

    // A rerun replays the recorded evaluations, the baseline's for the objective's scale
    // among them: nothing is computed again.
    let o3 = run_text("outputs-again", &text, &out);
    assert!(o3.status.success());
    let s2: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        s2["design"]["evaluations_computed"], 0,
        "replayed {}",
        s2["design"]["evaluations_replayed"]
    );
    assert_eq!(
        s2["design"]["evaluations_replayed"], d["evaluations_computed"],
        "every evaluation of the first run is replayed"
    );
    assert_eq!(
        s2["design"]["optimum"], d["optimum"],
        "a replayed run reaches the same optimum"
    );
}

#[test]
fn a_stalled_start_is_reported_as_stalled_in_the_summary_and_the_report() {
    // Responses that are not smooth in the design (the cabin frequency jittered by 1e-3,
    // pseudo-randomly in the bits of the design): the finite-difference gradients are noise,
    // no step decreases the merit function, and the trust region collapses. The SQP must say
    // "stalled", with its reason, and never "converged" or "iteration limit".
    use maglev_design::design::problem::{DesignProblem, Evaluator, SystemFactory};
    use maglev_design::io::problem::ProblemFile;
    use maglev_design::pipeline::{Hooks, run_parsed};
    use maglev_design::{System, TwoStage, Vehicle};

    // The ride limit loose enough that the baseline is feasible: only the noise is in the way.
    let text = two_variable(
        &BRUTE
            .replace("starts = 4", "starts = 1\nmax_iterations = 400")
            .replace("max = 0.05 }", "max = 0.2 }"),
    );
    let mut spec = parse_design(&text, "stall.toml", "stall").unwrap().unwrap();
    let base = spec.baseline.system.clone();
    let factory: SystemFactory = Box::new(move |x: &[f64]| {
        let h = x.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, v| {
            (h ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3)
        });
        let jitter = 1.0 + 1e-3 * ((h >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
        let v = TwoStage::from_frequencies(32_000.0, 29_200.0, 7.0, 0.4, x[0] * jitter, x[1])?;
        Ok(System::new(base.guideway.clone(), Vehicle::TwoStage(v)))
    });
    let statement = spec.problem.statement.clone();
    let evaluator = Evaluator::new(
        factory,
        &statement.variables,
        spec.problem.evaluator.cases().to_vec(),
        maglev_design::Coupling::Coupled,
        spec.baseline.contact_velocity,
    )
    .unwrap();
    spec.problem = DesignProblem::new(statement, evaluator).unwrap();
    spec.settings.starts = 1;
    let problem = ProblemFile {
        file: "stall.toml".into(),
        stem: "stall".into(),
        text,
    };
    let study = spec.baseline.clone();
    let run = run_parsed(problem, study, Some(spec), &Hooks::default()).unwrap();
    let d = run.design.as_ref().unwrap();
    let Status::Stalled { reason } = &d.outcome.runs[0].status else {
        panic!(
            "expected a stalled start, got {:?}",
            d.outcome.runs[0].status
        );
    };
    assert!(
        reason.contains("trust region collapsed"),
        "the reason says what happened: {reason}"
    );
    assert!(
        d.outcome.runs[0].iterations < 400,
        "it stopped before the limit"
    );
    // summary.json says so, with the reason, for the start and for the study.
    let s: serde_json::Value = serde_json::from_str(&run.summary.to_json()).unwrap();
    let design = &s["design"];
    assert_eq!(design["runs"][0]["status"], "stalled");
    assert_eq!(design["runs"][0]["reason"].as_str(), Some(reason.as_str()));
    assert_eq!(design["status"], "stalled");
    assert_eq!(design["starts_converged"], 0);
    // The report says "stalled" with the reason, and not "converged".
    let html = &run.report.html;
    assert!(
        html.contains("stalled</span> before meeting the KKT conditions"),
        "report status"
    );
    assert!(html.contains("0 of 1 starts ended on a KKT point"));
    assert!(!html.contains("class=\"ok\">converged"));
}

#[test]
fn every_start_begins_on_the_epigraph() {
    // A start drawn in the box has its epigraph variable t anywhere in [0, 1e3]; the SQP then
    // spent its iterations walking t down by the trust radius (6 of 8 starts of the concrete
    // suspension study ended at the iteration limit). Completed, t is the objective at the
    // start's design, max_i q_i / scale.
    use maglev_design::design::nlp::Nlp;
    let spec = parse_design(&two_variable(BRUTE), "epi.toml", "epi")
        .unwrap()
        .unwrap();
    let p = &spec.problem;
    let u = p.complete_start(vec![0.3, 0.6, 994.0]).unwrap();
    let x = p.statement.physical(&u[..2]);
    let worst = p.record(&x).unwrap().worst(0, Quantity::SecondaryStrokeMax);
    assert_eq!(u.len(), 3);
    assert_eq!(&u[..2], &[0.3, 0.6]);
    assert!((u[2] - worst / p.objective_scale).abs() < 1e-15, "{u:?}");
    // On the epigraph, the objective rows (the last, one per speed) are active at the worst
    // speed: their maximum is 0.
    let e = p.evaluate(&u).unwrap();
    let speeds = p.statement.speeds(0).len();
    let top = e.c[e.c.len() - speeds..]
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(top.abs() < 1e-12, "{top}");
}

#[test]
fn an_infeasible_design_exits_3_names_the_violated_limit_and_is_not_written_as_an_optimum() {
    // No cabin suspension in these bounds reaches 0.001 g at 400 km/h.
    let text = two_variable(
        &BRUTE
            .replace("max = 0.05 }", "max = 0.001 }")
            .replace("min = 0.4, max = 1.5", "min = 1.0, max = 1.5")
            .replace("starts = 4", "starts = 2"),
    );
    let out = scratch("infeasible-cli").join("out");
    let o = run_text("infeasible-cli", &text, &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains("infeasible")
            && err.contains("secondary_acc_max_g")
            && err.contains("% at 400 km/h"),
        "stderr names the violated limit, by how much and where: {err}"
    );
    assert!(err.contains("least_violating.toml"), "{err}");
    assert!(out.join("least_violating.toml").exists());
    assert!(
        !out.join("optimum.toml").exists(),
        "nothing called an optimum"
    );
    let head = std::fs::read_to_string(out.join("least_violating.toml")).unwrap();
    assert!(head.starts_with("# NOT FEASIBLE"), "{head}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["design"]["status"], "infeasible");
    assert_eq!(s["design"]["feasible_on_dense_grid"], false);
}

#[test]
fn a_comfort_optimum_with_a_curve_travel_limit_matches_brute_force() {
    // The rigid-guideway ride study with two variables (the cabin suspension) and the design
    // speed alone: a_w over low-disturbance roughness against the travel in the steepest sag
    // MbBO allows at 400 km/h. Softer and less damped is more comfortable; the sag's travel
    // limit stops it, so the optimum lies on that limit, inside the box. Brute force along the
    // limit: at each of 111 cabin frequencies, the least damping the travel allows (bisection
    // to 1e-6, the travel falling as damping rises), and the best a_w among them. The SQP must
    // find nothing worse than it and lie within one frequency step of it.
    let text = shipped("tr06_ride_rigid.toml");
    let text = text.replace("speeds_kmh = [200.0, 300.0, 400.0]", "speeds_kmh = [400.0]");
    // The primary stage's two variables leave the study (their lines, whatever their sources).
    let text: String = text
        .lines()
        .filter(|l| {
            !l.contains("{ key = \"vehicle.primary_frequency_hz\"")
                && !l.contains("{ key = \"vehicle.primary_damping_ratio\"")
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let text = text[..text.find("# γ_f = f_s/f_p").unwrap()].to_string()
        + &text[text.find("constraints = [").unwrap()..];
    let spec = parse_design(&text, "comfort.toml", "comfort")
        .unwrap()
        .unwrap();
    let p = &spec.problem;
    assert_eq!(p.statement.variables.len(), 2);
    let out = converged_from_four_starts(p);
    let (fs, zs) = (out.optimum_values[0], out.optimum_values[1]);
    let sag = p
        .statement
        .cases
        .iter()
        .position(|c| c.name == "sag")
        .unwrap();
    let stroke = out
        .optimum
        .quantity(sag, Quantity::SecondaryStrokeMax)
        .unwrap();
    assert!(
        (stroke / 0.066 - 1.0).abs() < 1e-6,
        "the travel limit is active: {stroke}"
    );
    assert!(
        fs > 0.4 && fs < 1.5 && zs > 0.1 && zs < 0.75,
        "interior: ({fs}, {zs})"
    );

    let record = |f: f64, z: f64| p.record(&[f, z]).unwrap();
    let travel = |f: f64, z: f64| record(f, z).worst(sag, Quantity::SecondaryStrokeMax);
    let df = 0.01;
    let mut best = (f64::INFINITY, 0.0, 0.0);
    for i in 0..=110 {
        let f = 0.4 + i as f64 * df;
        // The least damping within the travel limit at this frequency.
        let z = if travel(f, 0.1) <= 0.066 {
            0.1
        } else if travel(f, 0.75) > 0.066 {
            continue;
        } else {
            let (mut lo, mut hi) = (0.1, 0.75);
            while hi - lo > 1e-6 {
                let mid = 0.5 * (lo + hi);
                if travel(f, mid) > 0.066 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            hi
        };
        let r = record(f, z);
        let aw = r.worst(0, Quantity::ComfortWkRms);
        if r.worst(0, Quantity::PrimaryStrokeRms) <= 0.00167 && aw < best.0 {
            best = (aw, f, z);
        }
    }
    assert!(
        out.optimum.objective <= best.0 * (1.0 + 1e-6),
        "SQP {} worse than the brute force's best {}",
        out.optimum.objective,
        best.0
    );
    assert!(
        (fs - best.1).abs() <= df,
        "SQP ({fs}, {zs}) vs brute force ({}, {})",
        best.1,
        best.2
    );
}

/// The shipped two-car train on the concrete span at 400 km/h, designing its secondary: the
/// cabin's stroke under the report's 0.05 g (§4.2).
fn train_design() -> String {
    let base = shipped("tr06_train_emsland_concrete.toml");
    let body = &base[..base.find("[analysis]").unwrap()];
    format!(
        "{body}[analysis]\nspeeds_kmh = [400.0]\n\n[design]\n\
         objective = {{ minimize = \"secondary_stroke_max_m\" }}\n\
         speeds_kmh = [400.0]\ncoupling = \"coupled\"\nstarts = 4\nvariables = [\n\
         {{ key = \"vehicle.secondary_frequency_hz\", min = 0.4, max = 1.5 }},\n\
         {{ key = \"vehicle.secondary_damping_Ns_per_m\", min = 5.0e3, max = 5.0e4 }},\n]\n\
         constraints = [ {{ quantity = \"secondary_acc_max_g\", max = 0.05 }} ]\n"
    )
}

#[test]
fn a_trains_suspension_is_designed_as_a_grid_search_finds_it() {
    // The distributed-magnet train's suspension keys as design variables: its secondary per
    // support against the cabin's share (Eq. 31 frame by frame, as the reader defines it). Each
    // variable's baseline is the file's value in the variable's form, the other form derived
    // (c_s = 2 ζ_s (m_c/F) ω_s); every candidate is the file re-parsed with the variables set.
    // The optimum of the cabin's stroke under the report's 0.05 g (§4.2) at 400 km/h matches
    // a 17 × 17 grid over the same box: no worse than its best point, and within a cell of
    // it.
    let text = train_design();
    let spec = parse_design(&text, "train.toml", "train").unwrap().unwrap();
    let p = &spec.problem;
    let v = &p.statement.variables;
    let cabin_share = 29200.0 / 4.0;
    let ws = 2.0 * std::f64::consts::PI * 0.8;
    assert!((v[0].baseline - 0.8).abs() < 1e-12, "{}", v[0].baseline);
    let cs = 2.0 * 0.3 * cabin_share * ws;
    assert!(
        (v[1].baseline / cs - 1.0).abs() < 1e-12,
        "{} against {cs}",
        v[1].baseline
    );
    let out = converged_from_four_starts(p);
    matches_the_grid(p, &out, 17, [(0.4, 1.5), (5.0e3, 5.0e4)]);
}
