//! The `maglev-design` command as a user runs it: shipped problems, bad input, exit codes and
//! the summary's keys.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_maglev-design"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("maglev-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn shipped(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("problems")
            .join(name),
    )
    .unwrap()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn every_shipped_problem_runs() {
    let dir = scratch("shipped");
    let problems = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems");
    let mut count = 0;
    for entry in std::fs::read_dir(&problems).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let stem = path.file_stem().unwrap();
            let out = dir.join(stem);
            // A design study replays its shipped evaluations (as the README's main job does):
            // the optimiser is tested on its own; here the whole run and its report are.
            let shipped = problems
                .join("../reports")
                .join(stem)
                .join("evaluations.jsonl");
            if shipped.exists() {
                std::fs::create_dir_all(&out).unwrap();
                std::fs::copy(&shipped, out.join("evaluations.jsonl")).unwrap();
            }
            let o = run(&[
                "run",
                path.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ]);
            // Exit 0, or 3 for a design study that has no feasible design and says so: its
            // summary's status is "infeasible" and its design is written as least_violating.
            let s = json(&out.join("summary.json"));
            let infeasible = s["design"]["status"] == "infeasible";
            let expected = if infeasible { 3 } else { 0 };
            assert_eq!(
                o.status.code(),
                Some(expected),
                "{}: {}",
                path.display(),
                String::from_utf8_lossy(&o.stderr)
            );
            if infeasible {
                assert!(out.join("least_violating.toml").exists());
                assert!(!out.join("optimum.toml").exists());
            }
            assert!(!s["cases"].as_array().unwrap().is_empty());
            // The shipped record must be this code's (its fingerprint matched): otherwise
            // nothing replays, and the committed report is stale.
            if shipped.exists() {
                assert!(
                    s["design"]["evaluations_replayed"].as_u64().unwrap() > 0,
                    "reports/{} is not this code's: rerun the README's main job",
                    stem.display()
                );
                // And it is whole: the same problem on the same numerics takes the same
                // path, so nothing is left to compute.
                assert_eq!(
                    s["design"]["evaluations_computed"],
                    0,
                    "reports/{} misses evaluations this run needed",
                    stem.display()
                );
            }
            let c = run(&["check", path.to_str().unwrap()]);
            assert!(c.status.success());
            count += 1;
        }
    }
    assert!(count >= 4, "only {count} problems found");
}

#[test]
fn json_flag_prints_only_the_summary() {
    let dir = scratch("json");
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/yang_wu_sprung_mass.toml");
    let o = run(&[
        "run",
        p.to_str().unwrap(),
        "--out",
        dir.join("o").to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success());
    let v: serde_json::Value =
        serde_json::from_slice(&o.stdout).expect("stdout is exactly the JSON summary");
    assert_eq!(v, json(&dir.join("o/summary.json")));
}

#[test]
fn summary_keys_have_the_documented_meaning() {
    let dir = scratch("keys");
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/report_baseline.toml");
    let out = dir.join("o");
    assert!(
        run(&[
            "run",
            p.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet"
        ])
        .status
        .success()
    );
    let s = json(&out.join("summary.json"));
    let d = &s["derived"];
    let (ym, aref, w) = (
        d["reference_deflection_m"].as_f64().unwrap(),
        d["reference_acceleration_m_s2"].as_f64().unwrap(),
        d["weight_N"].as_f64().unwrap(),
    );
    assert!((d["dimensionless"]["mass_ratio"].as_f64().unwrap() - 0.5).abs() < 1e-12);
    let keys = [
        "coupling",
        "regime",
        "speed_m_s",
        "speed_kmh",
        "speed_ratio",
        "midspan_deflection_ratio_max",
        "second_midspan_deflection_ratio_max",
        "midspan_deflection_max_m",
        "t_at_midspan_max_s",
        "xi_at_midspan_max",
        "deflection_max_m",
        "primary_acc_ratio_max",
        "secondary_acc_ratio_max",
        "primary_acc_max_m_s2",
        "secondary_acc_max_m_s2",
        "secondary_acc_max_g",
        "contact_force_max_N",
        "dynamic_load_factor",
        "primary_stroke_max_m",
        "secondary_stroke_max_m",
    ];
    let cases = s["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4, "two speeds, both couplings");
    for c in cases {
        for k in keys {
            assert!(c.get(k).is_some(), "missing key {k}");
        }
        let f = |k: &str| c[k].as_f64().unwrap();
        assert!(
            (f("midspan_deflection_ratio_max") - f("midspan_deflection_max_m") / ym).abs() < 1e-12
        );
        assert!((f("secondary_acc_ratio_max") - f("secondary_acc_max_m_s2") / aref).abs() < 1e-12);
        assert!((f("secondary_acc_max_g") - f("secondary_acc_max_m_s2") / 9.80665).abs() < 1e-12);
        assert!((f("dynamic_load_factor") - f("contact_force_max_N") / w).abs() < 1e-12);
        assert!((f("speed_kmh") - 3.6 * f("speed_m_s")).abs() < 1e-9);
        assert!(
            (f("xi_at_midspan_max") - f("speed_m_s") * f("t_at_midspan_max_s") / 25.0).abs() < 1e-9
        );
        assert!(f("deflection_max_m") >= f("midspan_deflection_max_m"));
        assert!(
            c["second_midspan_deflection_ratio_max"].is_null(),
            "single span"
        );
        let csv = out.join(c["history_csv"].as_str().unwrap());
        assert!(
            std::fs::read_to_string(csv)
                .unwrap()
                .starts_with("t_s,xi_v,midspan_deflection_m")
        );
    }
    let ratios: Vec<f64> = cases
        .iter()
        .map(|c| c["speed_ratio"].as_f64().unwrap())
        .collect();
    assert_eq!(
        ratios
            .iter()
            .map(|r| (r * 100.0).round() as i64)
            .collect::<Vec<_>>(),
        vec![25, 25, 50, 50]
    );
}

#[test]
fn from_rest_reports_peaks_per_unit() {
    let dir = scratch("per-unit");
    let text = shipped("yang_wu_sprung_mass.toml").replace("units = 1", "units = 3");
    let p = dir.join("p.toml");
    std::fs::write(&p, text).unwrap();
    let out = dir.join("o");
    assert!(
        run(&["run", p.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .status
            .success()
    );
    let s = json(&out.join("summary.json"));
    let c = &s["cases"][0];
    assert_eq!(c["per_unit"].as_array().unwrap().len(), 3);
    assert!(
        c["primary_acc_max_m_s2"].is_null(),
        "a sprung mass has no primary stage"
    );
    assert!(c["secondary_acc_max_m_s2"].as_f64().unwrap() > 0.0);
}

/// Writes `text` as a problem file and runs `check` on it.
fn check_text(name: &str, text: &str) -> Output {
    let dir = scratch(name);
    let p = dir.join("problem.toml");
    std::fs::write(&p, text).unwrap();
    run(&["check", p.to_str().unwrap()])
}

#[test]
fn bad_input_exits_2_and_names_the_key() {
    let base = shipped("tr06_emsland_concrete.toml");
    let yw = shipped("yang_wu_sprung_mass.toml");
    // The same car on a rigid guideway: the girder's keys go, the layout says "rigid".
    let rigid = base
        .replace(
            "layout = \"single-span\"\nspan_m = 24.858\nweight_kN_per_m = 36.8\n\
             first_frequency_hz = 6.5\ndamping_ratio = 0.02\nmodes = 5",
            "layout = \"rigid\"\nspan_m = 24.858",
        )
        .replace("coupling = \"both\"\n", "");
    assert!(rigid.contains("\"rigid\"") && !rigid.contains("coupling"));
    assert_eq!(check_text("rigid-ok", &rigid).status.code(), Some(0));
    // The same car on a finite-element chain of three spans.
    let chain = base.replace(
        "layout = \"single-span\"\nspan_m = 24.858\nweight_kN_per_m = 36.8\n\
         first_frequency_hz = 6.5\ndamping_ratio = 0.02\nmodes = 5",
        "layout = \"spans\"\nspans_m = [24.858, 24.858, 31.0]\nweight_kN_per_m = 36.8\n\
         bending_stiffness_N_m2 = 2.45e10\ndamping_ratio = 0.02\nmodes = 5",
    );
    assert!(chain.contains("\"spans\""));
    assert_eq!(check_text("chain-ok", &chain).status.code(), Some(0));
    // A train of two spread forces on the same girder.
    let force_train = base.split("[vehicle]").next().unwrap().to_string()
        + "[vehicle]\nmodel = \"moving-force\"\nforces_N = [6.0e5, 6.0e5]\noffsets_m = [0.0, 25.5]\n\
           load_length_m = 25.5\n\n[analysis]\nspeeds_kmh = [300.0, 400.0]\n";
    assert_eq!(check_text("train-ok", &force_train).status.code(), Some(0));
    // The shipped distributed-magnet train.
    let maglev = std::fs::read_to_string("problems/tr06_train_emsland_concrete.toml").unwrap();
    assert_eq!(check_text("maglev-ok", &maglev).status.code(), Some(0));
    // Over random roughness: on the concrete span, and on a rigid guideway (spectral only).
    let rough = std::fs::read_to_string("problems/tr06_train_rough_concrete.toml").unwrap();
    assert_eq!(check_text("maglev-rough-ok", &rough).status.code(), Some(0));
    let rough_rigid = rough
        .replace(
            "layout = \"single-span\"\nspan_m = 24.858\nweight_kN_per_m = 36.8\nfirst_frequency_hz = 6.5\ndamping_ratio = 0.02\nmodes = 4",
            "layout = \"rigid\"\nspan_m = 24.858",
        )
        .replace("coupling = \"coupled\"\n", "");
    assert!(rough_rigid.contains("\"rigid\""));
    assert_eq!(
        check_text("maglev-rough-rigid-ok", &rough_rigid)
            .status
            .code(),
        Some(0)
    );
    // Along a line: roughness realisations with a sag (the shipped problem).
    let rough_line = std::fs::read_to_string("problems/tr06_train_rough_line.toml").unwrap();
    assert_eq!(
        check_text("maglev-rough-line-ok", &rough_line)
            .status
            .code(),
        Some(0)
    );
    let from_rest = maglev.replace("regime = \"steady\"", "regime = \"from-rest\"\nunits = 50");
    assert_eq!(
        check_text("maglev-from-rest-ok", &from_rest).status.code(),
        Some(0)
    );
    // The train over a sine (its spread magnets meet the profile's mean), given by r_l or by
    // the report's k.
    let sine = |rl: &str| {
        maglev.replace(
            "[analysis]",
            &format!("[irregularity]\nkind = \"sine\"\ndepth_m = 0.002\n{rl}\n\n[analysis]"),
        )
    };
    for (name, rl) in [
        ("maglev-sine-ok", "length_ratio = 2.5"),
        ("maglev-sine-k-ok", "wavenumber_k = 10.0"),
    ] {
        assert_eq!(check_text(name, &sine(rl)).status.code(), Some(0), "{name}");
    }
    let point_magnets = |t: String| t.replace("magnet_length_m = 6.192", "magnet_length_m = 0.0");
    assert_eq!(
        check_text(
            "maglev-point-sine-ok",
            &point_magnets(sine("length_ratio = 3.0"))
        )
        .status
        .code(),
        Some(0)
    );
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "missing",
            base.replace("span_m = 24.858\n", ""),
            "guideway.span_m",
        ),
        (
            "unknown",
            base.replace("span_m =", "spann_m ="),
            "did you mean `span_m`",
        ),
        (
            "both-forms",
            base.replace(
                "weight_kN_per_m = 36.8",
                "weight_kN_per_m = 36.8\nmass_kg_per_m = 3750.0",
            ),
            "mass_kg_per_m",
        ),
        (
            "negative-mass",
            base.replace("primary_mass_kg = 32000.0", "primary_mass_kg = -1.0"),
            "vehicle.primary_mass_kg",
        ),
        (
            "zero-mass",
            base.replace("primary_mass_kg = 32000.0", "primary_mass_kg = 0.0"),
            "vehicle.primary_mass_kg",
        ),
        (
            "nan-length",
            base.replace("span_m = 24.858", "span_m = nan"),
            "guideway.span_m",
        ),
        (
            "inf-stiffness",
            yw.replace("stiffness_N_per_m = 1595.0e3", "stiffness_N_per_m = inf"),
            "vehicle.stiffness_N_per_m",
        ),
        (
            "negative-speed",
            base.replace(
                "sweep = { kmh_from = 50.0, kmh_to = 500.0, points = 46 }",
                "speeds_kmh = [-400.0]",
            ),
            "analysis.speeds_kmh",
        ),
        (
            "zero-speed",
            base.replace(
                "sweep = { kmh_from = 50.0, kmh_to = 500.0, points = 46 }",
                "speeds_kmh = [0]",
            ),
            "analysis.speeds_kmh",
        ),
        (
            "damping-1",
            base.replace("primary_damping_ratio = 0.4", "primary_damping_ratio = 1.0"),
            "vehicle.primary_damping_ratio",
        ),
        (
            "beam-damping-1",
            base.replace("damping_ratio = 0.02", "damping_ratio = 1.5"),
            "guideway.damping_ratio",
        ),
        (
            "modes-0",
            base.replace("modes = 5", "modes = 0"),
            "guideway.modes",
        ),
        (
            "modes-51",
            base.replace("modes = 5", "modes = 51"),
            "guideway.modes",
        ),
        (
            "empty-sweep",
            base.replace("points = 46", "points = 0"),
            "analysis.sweep.points",
        ),
        (
            "empty-list",
            base.replace(
                "sweep = { kmh_from = 50.0, kmh_to = 500.0, points = 46 }",
                "speeds_kmh = []",
            ),
            "analysis.speeds_kmh",
        ),
        (
            "two-speed-forms",
            base.replace(
                "regime = \"steady\"",
                "regime = \"steady\"\nspeeds_kmh = [400.0]",
            ),
            "analysis.speeds_kmh",
        ),
        (
            "wrong-type",
            base.replace("span_m = 24.858", "span_m = \"long\""),
            "guideway.span_m",
        ),
        (
            "wrong-choice",
            base.replace("coupling = \"both\"", "coupling = \"tight\""),
            "analysis.coupling",
        ),
        (
            "other-model-key",
            base.replace(
                "model = \"two-stage\"",
                "model = \"two-stage\"\nforce_N = 1.0",
            ),
            "vehicle.force_N",
        ),
        (
            "units-without-from-rest",
            base.replace("regime = \"steady\"", "regime = \"steady\"\nunits = 3"),
            "analysis.units",
        ),
        (
            "no-vehicle",
            base.split("[vehicle]").next().unwrap().to_string()
                + "[analysis]\nspeeds_kmh = [400.0]\n",
            "vehicle",
        ),
        // Beyond the ranges a real system could have, and what cannot be computed.
        (
            "speed-1e9",
            base.replace(
                "sweep = { kmh_from = 50.0, kmh_to = 500.0, points = 46 }",
                "speeds_kmh = [1e9]",
            ),
            "analysis.speeds_kmh",
        ),
        (
            "speed-below-1-kmh",
            base.replace(
                "sweep = { kmh_from = 50.0, kmh_to = 500.0, points = 46 }",
                "speeds_kmh = [0.5]",
            ),
            "analysis.speeds_kmh",
        ),
        (
            "speed-above-3-vc",
            base.replace(
                "sweep = { kmh_from = 50.0, kmh_to = 500.0, points = 46 }",
                "speed_ratios = [3.5]",
            ),
            "analysis.speed_ratios",
        ),
        (
            "sweep-above-3-vc",
            base.replace("span_m = 24.858", "span_m = 3.0"),
            "analysis.sweep",
        ),
        (
            "resolution-too-fine",
            base.replace(
                "contact_velocity = \"total\"",
                "contact_velocity = \"total\"\nmax_omega_dt = 1e-6",
            ),
            "analysis.max_omega_dt",
        ),
        (
            "slow-speed-many-modes",
            base.replace("modes = 5", "modes = 50").replace(
                "sweep = { kmh_from = 50.0, kmh_to = 500.0, points = 46 }",
                "speeds_kmh = [5.0]",
            ),
            "analysis.speeds_kmh",
        ),
        (
            "sweep-too-many-points",
            base.replace("points = 46", "points = 20000"),
            "analysis.sweep.points",
        ),
        (
            "span-too-short",
            base.replace("span_m = 24.858", "span_m = 0.1"),
            "guideway.span_m",
        ),
        (
            "span-too-long",
            base.replace("span_m = 24.858", "span_m = 500.0"),
            "guideway.span_m",
        ),
        (
            "girder-weight-absurd",
            base.replace("weight_kN_per_m = 36.8", "weight_kN_per_m = 1e5"),
            "guideway.weight_kN_per_m",
        ),
        (
            "girder-frequency-absurd",
            base.replace("first_frequency_hz = 6.5", "first_frequency_hz = 5000.0"),
            "guideway.first_frequency_hz",
        ),
        (
            "vehicle-too-heavy-for-the-girder",
            base.replace("weight_kN_per_m = 36.8", "weight_kN_per_m = 0.5"),
            "vehicle.model",
        ),
        (
            "cabin-frequency-absurd",
            base.replace(
                "secondary_frequency_hz = 0.8",
                "secondary_frequency_hz = 0.001",
            ),
            "vehicle.secondary_frequency_hz",
        ),
        (
            "mass-absurd",
            base.replace("secondary_mass_kg = 29200.0", "secondary_mass_kg = 1e9"),
            "vehicle.secondary_mass_kg",
        ),
        (
            "report-speed-not-computed",
            base.replace(
                "contact_velocity = \"total\"",
                "contact_velocity = \"total\"\nreport_speed_kmh = 405.0",
            ),
            "analysis.report_speed_kmh",
        ),
        (
            "speed-axis-unknown",
            base.replace(
                "contact_velocity = \"total\"",
                "contact_velocity = \"total\"\nspeed_axis = \"mph\"",
            ),
            "analysis.speed_axis",
        ),
        (
            "irregularity-too-deep",
            base.replace(
                "[analysis]",
                "[irregularity]\nkind = \"sine\"\ndepth_m = 5.0\nlength_ratio = 2.0\n\n[analysis]",
            ),
            "irregularity.depth_m",
        ),
        (
            "irregularity-no-length",
            base.replace(
                "[analysis]",
                "[irregularity]\nkind = \"sine\"\ndepth_m = 0.001\n\n[analysis]",
            ),
            "irregularity.length_ratio",
        ),
        (
            "irregularity-unknown-kind",
            base.replace(
                "[analysis]",
                "[irregularity]\nkind = \"bumpy\"\n\n[analysis]",
            ),
            "irregularity.kind",
        ),
        (
            "unknown-table",
            base.replace("[analysis]", "[analysys]\nspeeds_kmh = [1.0]\n\n[analysis]"),
            "did you mean `analysis`",
        ),
        (
            "units-zero",
            base.replace("regime = \"steady\"", "regime = \"from-rest\"\nunits = 0"),
            "analysis.units",
        ),
        (
            "sweep-ends-reversed",
            base.replace(
                "kmh_from = 50.0, kmh_to = 500.0",
                "kmh_from = 500.0, kmh_to = 50.0",
            ),
            "analysis.sweep.kmh_to",
        ),
        (
            "rigid-with-girder-key",
            rigid.replace("layout = \"rigid\"", "layout = \"rigid\"\nfirst_frequency_hz = 6.5"),
            "guideway.first_frequency_hz",
        ),
        (
            "rigid-with-coupling",
            rigid.replace("[analysis]", "[analysis]\ncoupling = \"both\""),
            "analysis.coupling",
        ),
        (
            "rigid-with-speed-ratios",
            rigid.replace(
                "sweep = { kmh_from = 50.0, kmh_to = 500.0, points = 46 }",
                "speed_ratios = [0.1, 0.2]",
            ),
            "analysis.speed_ratios",
        ),
        (
            "rigid-with-depth-ratio",
            rigid.replace(
                "[analysis]",
                "[irregularity]\nkind = \"sine\"\ndepth_ratio = 0.1\nlength_ratio = 2.0\n\n[analysis]",
            ),
            "irregularity.depth_ratio",
        ),
        (
            "rigid-ratio-axis",
            rigid.replace("[analysis]", "[analysis]\nspeed_axis = \"ratio\""),
            "analysis.speed_axis",
        ),
        (
            "chain-no-spans",
            chain.replace("spans_m = [24.858, 24.858, 31.0]", "spans_m = []"),
            "guideway.spans_m",
        ),
        (
            "chain-negative-span",
            chain.replace("[24.858, 24.858, 31.0]", "[24.858, -24.858, 31.0]"),
            "guideway.spans_m",
        ),
        (
            "chain-mismatched-list",
            chain.replace(
                "bending_stiffness_N_m2 = 2.45e10",
                "bending_stiffness_N_m2 = [2.45e10, 2.45e10]",
            ),
            "guideway.bending_stiffness_N_m2",
        ),
        (
            "chain-too-many-modes",
            chain.replace("modes = 5", "modes = 50\nelements_per_span = 1"),
            "guideway.modes",
        ),
        (
            "chain-with-span_m",
            chain.replace("layout = \"spans\"", "layout = \"spans\"\nspan_m = 24.858"),
            "guideway.span_m",
        ),
        (
            "chain-key-on-a-beam",
            base.replace("modes = 5", "modes = 5\ncontinuous = true"),
            "guideway.continuous",
        ),
        (
            "chain-unknown-key",
            chain.replace("weight_kN_per_m", "weight_kN_per_metre"),
            "did you mean `weight_kN_per_m`",
        ),
        (
            "chain-bearing-absurd",
            chain.replace("modes = 5", "modes = 5\nbearing_stiffness_N_per_m = 10.0"),
            "guideway.bearing_stiffness_N_per_m",
        ),
        (
            "train-offsets-mismatched",
            force_train.replace("offsets_m = [0.0, 25.5]", "offsets_m = [0.0]"),
            "vehicle.offsets_m",
        ),
        (
            "train-offsets-not-from-zero",
            force_train.replace("offsets_m = [0.0, 25.5]", "offsets_m = [1.0, 25.5]"),
            "vehicle.offsets_m",
        ),
        (
            "train-offsets-out-of-order",
            force_train.replace(
                "forces_N = [6.0e5, 6.0e5]\noffsets_m = [0.0, 25.5]",
                "forces_N = [6.0e5, 6.0e5, 6.0e5]\noffsets_m = [0.0, 25.5, 10.0]",
            ),
            "vehicle.offsets_m",
        ),
        (
            "train-negative-length",
            force_train.replace("load_length_m = 25.5", "load_length_m = -1.0"),
            "vehicle.load_length_m",
        ),
        (
            "train-and-force",
            force_train.replace("forces_N =", "force_N = 6.0e5\nforces_N ="),
            "vehicle.force_N",
        ),
        (
            "train-pulsating",
            force_train.replace("load_length_m", "pulsating_ratio = 0.1\nload_length_m"),
            "vehicle.pulsating_ratio",
        ),
        (
            "train-from-rest",
            force_train.replace("[analysis]", "[analysis]\nregime = \"from-rest\""),
            "analysis.regime",
        ),
        (
            "offsets-on-a-vehicle",
            base.replace("model = \"two-stage\"", "model = \"two-stage\"\noffsets_m = [0.0]"),
            "vehicle.offsets_m",
        ),
        (
            "chain-sine-on-unequal-spans",
            chain.replace("[analysis]", "[irregularity]\nkind = \"sine\"\ndepth_m = 0.002\nlength_ratio = 1.0\n\n[analysis]"),
            "irregularity",
        ),
        (
            "maglev-frame-positions-mismatched",
            maglev.replace("frames_per_car = 4\n", "frames_per_car = 4\nframe_positions_m = [3.0, 9.0, 15.0]\n"),
            "vehicle.frame_positions_m",
        ),
        (
            "maglev-support-outside-the-car",
            maglev.replace("frames_per_car = 4\n", "frames_per_car = 4\nsecondary_positions_m = [3.0, 9.0, 15.0, 30.0]\n"),
            "vehicle.secondary_positions_m",
        ),
        (
            "maglev-two-stage-mass",
            maglev.replace("frame_mass_kg = 8000.0", "frame_mass_kg = 8000.0\nprimary_mass_kg = 32000.0"),
            "vehicle.primary_mass_kg",
        ),

        (
            "maglev-line-too-many-units",
            maglev.replace("regime = \"steady\"", "regime = \"line\"\nunits = 101"),
            "analysis.units",
        ),
        (
            "maglev-from-rest-too-many-units",
            maglev.replace("regime = \"steady\"", "regime = \"from-rest\"\nunits = 101"),
            "analysis.units",
        ),
        (
            "maglev-psd-steady",
            maglev.replace(
                "[analysis]",
                "[irregularity]\nkind = \"psd\"\nspectrum = \"german-low\"\n\n[analysis]",
            ),
            "analysis.regime",
        ),
        (
            "maglev-on-rigid-steady",
            maglev.replace(
                "layout = \"single-span\"\nspan_m = 24.858\nweight_kN_per_m = 36.8\nfirst_frequency_hz = 6.5\ndamping_ratio = 0.02\nmodes = 4",
                "layout = \"rigid\"\nspan_m = 24.858",
            )
            .replace("coupling = \"both\"\n", ""),
            "analysis.regime",
        ),
        (
            "maglev-line-over-a-sine",
            sine("length_ratio = 3.0").replace("regime = \"steady\"", "regime = \"line\"\nunits = 10"),
            "analysis.regime",
        ),
        (
            "maglev-point-magnets-on-a-stepping-sine",
            point_magnets(sine("length_ratio = 2.5")),
            "irregularity.length_ratio",
        ),
        (
            "maglev-integrator",
            maglev.replace("regime = \"steady\"", "regime = \"steady\"\nintegrator = \"rk4\""),
            "analysis.integrator",
        ),
        (
            "maglev-report-contact-velocity",
            maglev.replace(
                "regime = \"steady\"",
                "regime = \"steady\"\ncontact_velocity = \"report\"",
            ),
            "analysis.contact_velocity",
        ),
        (
            "maglev-no-cabin-inertia",
            maglev.replace("cabin_pitch_inertia_kg_m2 = 1.6e6\n", ""),
            "vehicle.cabin_pitch_inertia_kg_m2",
        ),
    ];
    same_as_the_shared_suite(&cases);
    for (name, text, key) in cases {
        let o = check_text(name, &text);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains(key),
            "{name}: message does not name `{key}`: {err}"
        );
        assert!(
            err.contains("problem.toml"),
            "{name}: message does not name the file: {err}"
        );
    }
}

/// The bad-input suite is shared with the Python bindings' tests (python/tests), which read it
/// from `tests/bad_inputs.json`: that file must be this table. `MAGLEV_BLESS=1 cargo test
/// --test cli bad_input` writes it after a change to the table.
fn same_as_the_shared_suite(cases: &[(&str, String, &str)]) {
    let table: Vec<serde_json::Value> = cases
        .iter()
        .map(|(name, text, key)| serde_json::json!({ "name": name, "text": text, "names": key }))
        .collect();
    let text = serde_json::to_string_pretty(&table).unwrap() + "\n";
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_inputs.json");
    if std::env::var_os("MAGLEV_BLESS").is_some() {
        std::fs::write(&path, &text).unwrap();
    }
    let shared = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        shared == text,
        "tests/bad_inputs.json is not this suite: run `MAGLEV_BLESS=1 cargo test --test cli bad_input`"
    );
}

#[test]
fn toml_syntax_errors_give_line_and_column() {
    let o = check_text("syntax", "[guideway]\nlayout = \"single-span\nspan_m = 3\n");
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("not valid TOML") && err.contains("line 2"),
        "{err}"
    );
    let o = check_text("not-toml", "this is not a problem file at all\n");
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn numerical_failure_exits_1_and_leaves_the_old_report() {
    let dir = scratch("numerical");
    // A good run first.
    let good = dir.join("good.toml");
    std::fs::write(&good, shipped("report_baseline.toml")).unwrap();
    let out = dir.join("report");
    assert!(
        run(&[
            "run",
            good.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet"
        ])
        .status
        .success()
    );
    let before = std::fs::read_to_string(out.join("summary.json")).unwrap();
    // Then an undamped uncoupled vehicle: no steady state.
    let bad = shipped("report_baseline.toml")
        .replace(
            "primary_damping_ratio = 0.10",
            "primary_damping_ratio = 0.0",
        )
        .replace(
            "secondary_damping_ratio = 0.25",
            "secondary_damping_ratio = 0.0",
        )
        .replace("coupling = \"both\"", "coupling = \"uncoupled\"");
    let badp = dir.join("bad.toml");
    std::fs::write(&badp, bad).unwrap();
    let o = run(&[
        "run",
        badp.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("no steady state"));
    assert_eq!(
        std::fs::read_to_string(out.join("summary.json")).unwrap(),
        before
    );
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("partial"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn check_prints_what_the_tool_understood() {
    // The expected values follow by hand from Tables 1-3 (one car: m_p 32 t, m_s 29.2 t;
    // concrete 24.858 m, 36.8 kN/m, 6.5 Hz), with Eqs. 7, 30-32 and ω_1 = π²/L² √(EI/m).
    let g = 9.80665;
    let (l, m, f1) = (24.858, 36.8e3 / g, 6.5);
    let w1 = 2.0 * std::f64::consts::PI * f1;
    let total = 32_000.0 + 29_200.0;
    let eps = total / (m * l);
    let omega = f1 / 7.0;
    let ym = 2.0 * total * g / (m * l * w1 * w1);
    let ei = m * (w1 * l * l / std::f64::consts::PI.powi(2)).powi(2);
    let vr = (400.0 / 3.6) / (2.0 * f1 * l);
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/tr06_emsland_concrete.toml");
    let o = run(&["check", p.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    for needle in [
        format!("ε = {eps:.4}"),
        format!("Ω = {omega:.4}"),
        format!("f1 = {f1:.4} Hz"),
        format!("v_r {vr:.4}"),
        format!("reference deflection {:.4} mm", ym * 1e3),
        format!("EI = {ei:.4e}"),
    ] {
        assert!(text.contains(&needle), "missing `{needle}` in:\n{text}");
    }
    // A design: every variable, limit and linear row with the source the file states, so that
    // the engineer can check each against it; the shipped suspension study states one each.
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/tr06_concrete_design.toml");
    let o = run(&["check", p.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<&str> = text.lines().collect();
    let rows: Vec<usize> = (0..lines.len())
        .filter(|&i| {
            let l = lines[i].trim_start();
            l.starts_with("variable ")
                || l.starts_with("constraint ")
                || l.starts_with("linear row ")
        })
        .collect();
    assert_eq!(rows.len(), 4 + 4 + 2, "{text}");
    for i in rows {
        let next = lines.get(i + 1).map_or("", |l| l.trim_start());
        assert!(
            next.starts_with("source: ") && next != "source: none given",
            "{}: {next}",
            lines[i]
        );
    }
    assert!(text.contains("source: ANL-92/19 §3.2: \"ζ_s ranges from 0.1 to 0.75\""));
}

/// The staging folders and other leftovers beside an output folder.
fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial-") || n.contains(".old-"))
        .collect()
}

#[test]
fn a_killed_run_leaves_the_previous_report_intact_and_the_next_run_cleans_up() {
    let dir = scratch("kill");
    let out = dir.join("report");
    let quick = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/report_baseline.toml");
    let slow = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/tr06_steel_design.toml");
    let args = |p: &Path| {
        vec![
            "run".to_string(),
            p.display().to_string(),
            "--out".into(),
            out.display().to_string(),
            "--quiet".into(),
        ]
    };
    assert!(bin().args(args(&quick)).status().unwrap().success());
    let before = std::fs::read_to_string(out.join("summary.json")).unwrap();

    // SIGKILL a design study while it computes (its staging folder exists).
    let mut child = bin().args(args(&slow)).spawn().unwrap();
    let started = std::time::Instant::now();
    while leftovers(&dir).is_empty() && started.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(
        std::fs::read_to_string(out.join("summary.json")).unwrap(),
        before,
        "the previous report is intact"
    );
    assert!(
        !leftovers(&dir).is_empty(),
        "the killed run left its staging folder"
    );

    // The next run cleans up.
    assert!(bin().args(args(&quick)).status().unwrap().success());
    assert_eq!(leftovers(&dir), Vec::<String>::new());
    assert_eq!(
        std::fs::read_to_string(out.join("summary.json")).unwrap(),
        before
    );

    // Two runs into the same folder at once: each commits a whole report, one after the other.
    let a = bin().args(args(&quick)).spawn().unwrap();
    let b = bin().args(args(&quick)).spawn().unwrap();
    for c in [a, b] {
        assert!(c.wait_with_output().unwrap().status.success());
    }
    assert_eq!(
        std::fs::read_to_string(out.join("summary.json")).unwrap(),
        before
    );
    assert!(out.join("report.html").exists());
    assert_eq!(leftovers(&dir), Vec::<String>::new());
}
