//! The `maglev-design` command: parses arguments, calls the library, maps errors to exit
//! codes (0 success, 2 bad input, 1 numerical failure).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use maglev_design::design::runner::run_design;
use maglev_design::io::design::{self, design_toml};
use maglev_design::io::output::{
    OutputDir, derived, design_summary, history_csv, history_file_name, summary,
};
use maglev_design::io::problem::{self, ProblemError};
use maglev_design::report::analysis::analysis_report;
use maglev_design::report::design::{DesignReportInput, design_report};

#[derive(Parser)]
#[command(
    name = "maglev-design",
    version,
    about = "Maglev vehicle/guideway interaction design assistant (after ANL-92/19)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the studies the problem files describe; write summary.json (and CSVs) for each to
    /// reports/<file stem>/ (or DIR, with one file).
    Run {
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Output folder, with one problem file [default: reports/<file stem>/]
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the summary JSON to stdout (and nothing else there).
        #[arg(long)]
        json: bool,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Validate a problem file and print the derived quantities.
    Check { file: PathBuf },
    /// Reproduce every result figure of ANL-92/19 and check its statements (index.html).
    Paper {
        /// Output folder [default: reports/paper/]
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// A failure, with the exit code it maps to.
enum Failure {
    Input(String),
    Numerical(String),
    Io(String),
}

impl From<ProblemError> for Failure {
    fn from(e: ProblemError) -> Self {
        Failure::Input(e.to_string())
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            files,
            out,
            json,
            quiet,
        } => {
            if files.len() > 1 && (out.is_some() || json) {
                eprintln!("error: --out and --json take one problem file");
                return ExitCode::from(2);
            }
            files
                .iter()
                .try_for_each(|f| run(f, out.clone(), json, quiet))
        }
        Command::Check { file } => check(&file),
        Command::Paper { out } => paper(out.unwrap_or_else(|| Path::new("reports").join("paper"))),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        Err(Failure::Numerical(m)) | Err(Failure::Io(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(1)
        }
    }
}

fn default_out(file: &Path) -> PathBuf {
    let stem = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "study".into());
    Path::new("reports").join(stem)
}

/// The text of a problem file and its stem (the default name and output folder).
fn read_problem(file: &Path) -> Result<(String, String), Failure> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| Failure::Input(format!("{}: cannot read: {e}", file.display())))?;
    let stem = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok((text, stem))
}

fn run(file: &Path, out: Option<PathBuf>, json: bool, quiet: bool) -> Result<(), Failure> {
    let (text, stem) = read_problem(file)?;
    let target = out.unwrap_or_else(|| default_out(file));
    let numerical = |e: String| Failure::Numerical(format!("{}: {e}", file.display()));
    let show_progress = !quiet && std::io::stderr().is_terminal();

    let spec = design::parse_design(&text, &file.display().to_string(), &stem)?;
    let study = match &spec {
        Some(s) => s.baseline.clone(),
        None => problem::parse(&text, &file.display().to_string(), &stem)?,
    };

    // A design study first, so that the analyses below can show baseline and optimum.
    let mut design_result = None;
    if let Some(spec) = &spec {
        // The replay cache is valid only for the same problem and the same numerics.
        let fingerprint = fingerprint(&format!(
            "{}\n{}\n{text}",
            env!("CARGO_PKG_VERSION"),
            maglev_design::NUMERICS_REVISION
        ));
        if let Some(records) = read_evaluations(&target.join("evaluations.jsonl"), fingerprint) {
            spec.problem.replay(records);
        }
        let bar = show_progress.then(|| {
            let b = indicatif::ProgressBar::new_spinner();
            b.set_style(
                indicatif::ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
                    .expect("valid template"),
            );
            b.set_message(format!("{}: optimising", study.name));
            b
        });
        let progress: Option<maglev_design::design::global::ProgressFn> = bar.clone().map(|b| {
            std::sync::Arc::new(move |iter: u64, kv: &argmin::core::KV| {
                let get = |k: &str| kv.get(k).map(|v| v.to_string()).unwrap_or_default();
                b.set_message(format!(
                    "iteration {iter}: objective {} (scaled), worst violation {}",
                    get("objective"),
                    get("max_violation")
                ));
                b.tick();
            }) as maglev_design::design::global::ProgressFn
        });
        let outcome = run_design(&spec.problem, &spec.settings, progress.as_ref())
            .map_err(|e| numerical(e.to_string()))?;
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        if !outcome.feasibility.feasible && !quiet {
            eprintln!(
                "warning: {}: the returned design violates a constraint on the dense speed grid ({} speeds); see summary.json design.dense_check",
                file.display(),
                outcome.feasibility.speeds_kmh.len()
            );
        }
        design_result = Some((outcome, fingerprint));
    }

    let run_study = |s: &maglev_design::study::Study| -> Result<Vec<maglev_design::study::CaseResult>, Failure> {
        let cases = s.cases().len();
        let bar = (show_progress && cases > 1).then(|| {
            let b = indicatif::ProgressBar::new(cases as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} cases, {elapsed}")
                    .expect("valid template")
                    .progress_chars("=> "),
            );
            b.set_message(s.name.clone());
            b
        });
        let r = s
            .run(&|| {
                if let Some(b) = &bar {
                    b.inc(1);
                }
            })
            .map_err(|e| numerical(e.to_string()))?;
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        Ok(r)
    };
    let results = run_study(&study)?;

    let io = |e: std::io::Error| Failure::Io(format!("{}: {e}", target.display()));
    let dir = OutputDir::create(&target).map_err(io)?;
    let mut s = summary(&study, &results);
    for (i, r) in results.iter().enumerate() {
        if let Some(h) = &r.history {
            dir.write(&history_file_name(i, r), history_csv(h).as_bytes())
                .map_err(io)?;
        }
    }
    let histories = study
        .highest_speed_histories()
        .map_err(|e| numerical(e.to_string()))?;
    let mut summary_value = serde_json::to_value(&s).expect("summary serialises");
    let report = match (&spec, &design_result) {
        (Some(spec), Some((outcome, fp))) => {
            let optimum_study = maglev_design::study::Study {
                system: spec
                    .problem
                    .system(&outcome.optimum_values)
                    .map_err(|e| numerical(e.to_string()))?,
                name: format!("{} (optimum)", study.name),
                ..study.clone()
            };
            let optimum_results = run_study(&optimum_study)?;
            let optimum_histories = optimum_study
                .highest_speed_histories()
                .map_err(|e| numerical(e.to_string()))?;
            let optimum_summary = summary(&optimum_study, &optimum_results);
            summary_value["design"] = design_summary(spec, outcome, &optimum_summary.cases);
            let header = format!(
                "# The optimum of {} (maglev-design {}), status {:?}.\n# Generated: run it with `maglev-design run` like any problem file.\n",
                file.display(),
                env!("CARGO_PKG_VERSION"),
                outcome.status
            );
            dir.write(
                "optimum.toml",
                design_toml(spec, &outcome.optimum_values, &header).as_bytes(),
            )
            .map_err(io)?;
            dir.write(
                "evaluations.jsonl",
                evaluations_jsonl(&spec.problem, *fp).as_bytes(),
            )
            .map_err(io)?;
            s.name = study.name.clone();
            design_report(&DesignReportInput {
                study: &study,
                baseline: &results,
                baseline_histories: &histories,
                optimum: &optimum_results,
                optimum_histories: &optimum_histories,
                summary: &s,
                design: &summary_value["design"],
                outcome,
                spec,
            })
            .map_err(|e| numerical(e.to_string()))?
        }
        _ => analysis_report(&study, &results, &histories, &s)
            .map_err(|e| numerical(e.to_string()))?,
    };
    let text = serde_json::to_string_pretty(&summary_value).expect("summary serialises");
    dir.write("summary.json", text.as_bytes()).map_err(io)?;
    for (name, svg, _) in &report.svgs {
        dir.write(name, svg.as_bytes()).map_err(io)?;
    }
    dir.write("report.html", report.html.as_bytes())
        .map_err(io)?;
    let written = dir.commit().map_err(io)?;
    if json {
        println!("{text}");
    } else if !quiet {
        println!(
            "{}: {} cases; report: {}",
            study.name,
            results.len(),
            written.join("report.html").display()
        );
    }
    Ok(())
}

fn paper(target: PathBuf) -> Result<(), Failure> {
    let start = std::time::Instant::now();
    let computed =
        maglev_design::paper::compute().map_err(|e| Failure::Numerical(e.to_string()))?;
    let (files, html) =
        maglev_design::paper::render(&computed).map_err(|e| Failure::Numerical(e.to_string()))?;
    let io = |e: std::io::Error| Failure::Io(format!("{}: {e}", target.display()));
    let dir = OutputDir::create(&target).map_err(io)?;
    for (name, svg) in &files {
        dir.write(name, svg.as_bytes()).map_err(io)?;
    }
    dir.write("index.html", html.as_bytes()).map_err(io)?;
    let written = dir.commit().map_err(io)?;
    let holds = computed.checks.iter().filter(|c| c.holds).count();
    println!(
        "{} figures, {holds} of {} statements hold, in {:.1} s: {}",
        files.len(),
        computed.checks.len(),
        start.elapsed().as_secs_f64(),
        written.join("index.html").display()
    );
    Ok(())
}

/// FNV-1a of the problem text: evaluations are replayed only for the same problem.
fn fingerprint(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// `evaluations.jsonl`: a header line with the problem's fingerprint, then one evaluation a
/// line (variables, quantities at each speed, seconds).
fn evaluations_jsonl(p: &maglev_design::design::problem::DesignProblem, fp: u64) -> String {
    let mut s = serde_json::json!({ "problem_fingerprint": format!("{fp:016x}"), "speeds_m_s": p.speeds_m_s }).to_string();
    s.push('\n');
    let recorded = p.recorded.lock().unwrap_or_else(|e| e.into_inner());
    for r in recorded.iter() {
        s.push_str(&serde_json::to_string(r).expect("a record serialises"));
        s.push('\n');
    }
    s
}

fn read_evaluations(path: &Path, fp: u64) -> Option<Vec<maglev_design::design::problem::Record>> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut lines = text.lines();
    let header: serde_json::Value = serde_json::from_str(lines.next()?).ok()?;
    if header["problem_fingerprint"].as_str()? != format!("{fp:016x}") {
        return None;
    }
    Some(lines.filter_map(|l| serde_json::from_str(l).ok()).collect())
}

fn check(file: &Path) -> Result<(), Failure> {
    let (text, stem) = read_problem(file)?;
    let study = problem::parse(&text, &file.display().to_string(), &stem)?;
    let spec = design::parse_design(&text, &file.display().to_string(), &stem)?;
    let d = derived(&study);
    println!("{} ({})", study.name, file.display());
    println!(
        "  guideway: {}, L = {} m (unit {} m), {} modes",
        d.layout, d.span_m, d.unit_length_m, d.modes
    );
    println!(
        "    m = {:.1} kg/m, EI = {:.4e} N m², f1 = {:.4} Hz",
        d.mass_kg_per_m, d.bending_stiffness_n_m2, d.first_frequency_hz
    );
    println!(
        "    v_c = 2 f1 L = {:.2} m/s = {:.1} km/h",
        d.critical_speed_m_s, d.critical_speed_kmh
    );
    println!("  vehicle: {}, weight {:.1} kN", d.model, d.weight_n / 1e3);
    println!(
        "    reference deflection {:.4} mm, reference acceleration y_m ω1² = {:.4} m/s²",
        d.reference_deflection_m * 1e3,
        d.reference_acceleration_m_s2
    );
    if let Some(g) = &d.dimensionless {
        println!(
            "    ε = {:.4} (ε_p {:.4}, ε_s {:.4}), γ_m = {:.4}, Ω = {:.4}, γ_f = {:.4}, ζ_p = {:.4}, ζ_s = {:.4}, ζ_n = {:.4}",
            g.mass_ratio,
            g.primary_mass_ratio,
            g.secondary_mass_ratio,
            g.primary_secondary_mass_ratio,
            g.frequency_ratio,
            g.suspension_frequency_ratio,
            g.primary_damping_ratio,
            g.secondary_damping_ratio,
            g.guideway_damping_ratio
        );
    }
    println!("  speeds ({}):", d.speeds_m_s.len());
    let all: Vec<String> = d
        .speeds_m_s
        .iter()
        .zip(&d.speed_ratios)
        .map(|(v, r)| format!("{:.1} km/h (v_r {:.4})", v * 3.6, r))
        .collect();
    for row in all.chunks(6) {
        println!("    {}", row.join(", "));
    }
    if let Some(spec) = spec {
        let p = &spec.problem;
        let objective = match &p.objective {
            maglev_design::design::problem::Objective::MinimizeQuantity(q) => {
                format!("minimize {q}")
            }
            maglev_design::design::problem::Objective::MinimizeVariable(j) => {
                format!("minimize {}", p.variables[*j].key)
            }
            maglev_design::design::problem::Objective::MaximizeVariable(j) => {
                format!("maximize {}", p.variables[*j].key)
            }
        };
        let speeds: Vec<String> = p
            .speeds_m_s
            .iter()
            .map(|v| format!("{:.0}", v * 3.6))
            .collect();
        println!(
            "  design: {objective} over {} km/h, method {:?}, {} starts",
            speeds.join(", "),
            spec.settings.method,
            spec.settings.starts
        );
        for v in &p.variables {
            println!(
                "    variable {} in [{}, {}], baseline {:.6}",
                v.key, v.min, v.max, v.baseline
            );
        }
        for c in &p.constraints {
            println!("    constraint {} <= {} at every speed", c.quantity, c.max);
        }
    }
    Ok(())
}
