//! The `maglev-design` command: parses arguments, calls the library, maps errors to exit
//! codes (0 success, 2 bad input, 1 numerical failure).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use maglev_design::design::problem::Objective;
use maglev_design::design::runner::DesignOutcome;
use maglev_design::design::status::LimitVerdict;
use maglev_design::io::design::{self, DesignSpec};
use maglev_design::io::output::{OutputDir, coupling_name, derived};
use maglev_design::io::problem::{ProblemError, ProblemFile};
use maglev_design::physics::vehicle::Vehicle;
use maglev_design::pipeline::{self, DesignProgress, Hooks, RunError};
use maglev_design::report::html::num;
use maglev_design::study::{Regime, Study};
use maglev_design::units::m_s_to_kmh;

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

/// How a run ended that did not fail: with a result, or with a design that meets no limit set.
#[derive(PartialEq)]
enum Ran {
    Done,
    Infeasible,
}

impl From<ProblemError> for Failure {
    fn from(e: ProblemError) -> Self {
        Failure::Input(e.to_string())
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: Result<(), Failure> = match cli.command {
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
            // An infeasible design is a result (its files are written): the other files still
            // run, and the exit code says it at the end.
            let mut infeasible = false;
            let r = files.iter().try_for_each(|f| {
                infeasible |= run(f, out.clone(), json, quiet)? == Ran::Infeasible;
                Ok(())
            });
            if r.is_ok() && infeasible {
                return ExitCode::from(3);
            }
            r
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

fn run(file: &Path, out: Option<PathBuf>, json: bool, quiet: bool) -> Result<Ran, Failure> {
    let problem = ProblemFile::read(file)?;
    let target = out.unwrap_or_else(|| default_out(file));
    let progress = std::sync::Arc::new(Progress::new(quiet));
    let on_case = |name: &str, done: usize, total: usize| progress.case(name, done, total);
    let on_iteration = progress.clone();
    let hooks = Hooks {
        case_done: Some(&on_case),
        design_iteration: Some(std::sync::Arc::new(move |p: &DesignProgress| {
            on_iteration.iteration(p)
        })),
    };
    // The output folder is staged (and locked) from the start, so that a run killed while it
    // computes leaves a staging folder that the next run removes, and never a half report.
    let io = |e: std::io::Error| Failure::Io(format!("writing {}: {e}", target.display()));
    let dir = OutputDir::create(&target).map_err(io)?;
    let run = pipeline::run(problem, Some(&target), &hooks).map_err(|e| match e {
        RunError::Input(e) => Failure::Input(e.to_string()),
        e @ RunError::Numerical { .. } => Failure::Numerical(e.to_string()),
    })?;
    progress.finish();
    run.write_into(&dir).map_err(io)?;
    let written = dir.commit().map_err(io)?;
    let mut ran = Ran::Done;
    if let Some(d) = &run.design {
        if !d.outcome.is_feasible() {
            ran = Ran::Infeasible;
            report_infeasible(file, &d.outcome, &written);
        } else if !d.outcome.status.is_converged() && !quiet {
            eprintln!(
                "warning: {}: the design study {}",
                file.display(),
                d.outcome.status.describe()
            );
        }
    }
    if json {
        println!("{}", run.summary.to_json());
    } else if !quiet {
        println!(
            "{}: {} cases; report: {}",
            run.study.name,
            run.results.len(),
            written.join("report.html").display()
        );
    }
    Ok(ran)
}

/// An infeasible design on stderr: every limit it violates, by how much and where, and the
/// file it was written to.
fn report_infeasible(file: &Path, outcome: &DesignOutcome, written: &Path) {
    let mut violated: Vec<_> = outcome
        .feasibility
        .worst
        .iter()
        .filter(|w| w.verdict == LimitVerdict::Violated)
        .collect();
    violated.sort_by(|a, b| (b.value / b.limit).total_cmp(&(a.value / a.limit)));
    let what: Vec<String> = violated
        .iter()
        .map(|w| {
            format!(
                "{} = {:.4e} exceeds its limit {:.4e} by {:.3} % at {:.0} km/h",
                w.quantity,
                w.value,
                w.limit,
                100.0 * (w.value / w.limit - 1.0),
                w.speed_kmh
            )
        })
        .collect();
    eprintln!(
        "infeasible: {}: no design within the bounds meets every limit ({}): {}; the least-violating design is {}, not an optimum",
        file.display(),
        outcome.status.key(),
        if what.is_empty() {
            outcome.status.reason().unwrap_or_default()
        } else {
            what.join("; ")
        },
        written.join(outcome.file_name()).display()
    );
}

/// Progress: on a terminal a bar per study's cases and a spinner while a design optimises;
/// otherwise (CI, a pipe) a short line every few seconds, so that a long run is not silent.
struct Progress {
    terminal: bool,
    quiet: bool,
    bar: std::sync::Mutex<Option<(String, indicatif::ProgressBar)>>,
    spinner: Option<indicatif::ProgressBar>,
    last_line: std::sync::Mutex<std::time::Instant>,
}

/// Seconds between progress lines when stderr is not a terminal.
const LINE_EVERY_S: u64 = 5;

impl Progress {
    fn new(quiet: bool) -> Self {
        let terminal = !quiet && std::io::stderr().is_terminal();
        let spinner = terminal.then(|| {
            let b = indicatif::ProgressBar::new_spinner();
            b.set_style(
                indicatif::ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
                    .expect("valid template"),
            );
            b
        });
        Progress {
            terminal,
            quiet,
            bar: std::sync::Mutex::new(None),
            spinner,
            last_line: std::sync::Mutex::new(std::time::Instant::now()),
        }
    }

    /// Prints `line` if stderr is no terminal and the last line is a few seconds old.
    fn line(&self, line: impl FnOnce() -> String) {
        if self.quiet || self.terminal {
            return;
        }
        let mut last = self.last_line.lock().unwrap_or_else(|e| e.into_inner());
        if last.elapsed().as_secs() >= LINE_EVERY_S {
            *last = std::time::Instant::now();
            eprintln!("maglev-design: {}", line());
        }
    }

    /// A case of `name` finished: `done` of `total`.
    fn case(&self, name: &str, done: usize, total: usize) {
        self.line(|| format!("{name}: {done} of {total} cases"));
        if !self.terminal || total < 2 {
            return;
        }
        if let Some(s) = &self.spinner {
            s.finish_and_clear();
        }
        let mut bar = self.bar.lock().unwrap_or_else(|e| e.into_inner());
        if bar.as_ref().is_none_or(|(n, _)| n != name) {
            if let Some((_, old)) = bar.take() {
                old.finish_and_clear();
            }
            let b = indicatif::ProgressBar::new(total as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{msg} [{bar:40}] {pos}/{len} cases, {elapsed}",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            b.set_message(name.to_string());
            *bar = Some((name.to_string(), b));
        }
        if let Some((_, b)) = bar.as_ref() {
            b.set_position(done as u64);
        }
    }

    /// One design iteration: the objective in its own unit, 4 significant figures.
    fn iteration(&self, p: &DesignProgress) {
        let text = format!(
            "optimising: iteration {}, {} {} {}, worst violation {:.2} % of a limit",
            p.iteration,
            p.name,
            num(p.objective),
            p.unit,
            100.0 * p.worst_violation
        );
        if let Some(b) = &self.spinner {
            b.set_message(text.clone());
            b.tick();
        }
        self.line(|| text);
    }

    fn finish(&self) {
        if let Some(s) = &self.spinner {
            s.finish_and_clear();
        }
        if let Some((_, b)) = self.bar.lock().unwrap_or_else(|e| e.into_inner()).take() {
            b.finish_and_clear();
        }
    }
}

fn paper(target: PathBuf) -> Result<(), Failure> {
    let start = std::time::Instant::now();
    let computed =
        maglev_design::paper::compute().map_err(|e| Failure::Numerical(e.to_string()))?;
    let (files, html) =
        maglev_design::paper::render(&computed).map_err(|e| Failure::Numerical(e.to_string()))?;
    let io = |e: std::io::Error| Failure::Io(format!("writing {}: {e}", target.display()));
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

fn check(file: &Path) -> Result<(), Failure> {
    let problem = ProblemFile::read(file)?;
    let spec = design::parse_design(&problem.text, &problem.file, &problem.stem)?;
    // A design's baseline is the study its report shows (at the design speed).
    let study = match &spec {
        Some(s) => s.baseline.clone(),
        None => problem.study()?,
    };
    print_study(file, &study);
    if let Some(spec) = spec {
        print_design(&spec);
    }
    Ok(())
}

/// What `check` says the study's regime is, in words.
fn regime_phrase(study: &Study) -> String {
    let maglev = matches!(study.system.vehicle, Vehicle::MaglevTrain(_));
    match study.regime {
        Regime::Steady if maglev => "steady state: the fixed point of the unit map, the units \
                                     still under the train carried in its state"
            .to_string(),
        Regime::Steady if study.system.vehicle.is_train() => {
            "steady: the train's passage over one unit (each unit is at rest when the train \
             arrives, so every unit responds alike)"
                .to_string()
        }
        Regime::Steady => {
            "steady state over identical units (the fixed point of the unit map)".to_string()
        }
        Regime::FromRest { units } => format!("from rest over {units} units"),
        Regime::Spectral if maglev && !study.system.guideway.is_flexible() => {
            "spectral: the exact stationary ride, the train's closed-form response on the rigid \
             guideway (each frame meeting a line's mean over its magnet), at the cabin point of \
             the largest r.m.s. acceleration"
                .to_string()
        }
        Regime::Spectral if maglev => "spectral: the exact stationary ride, Floquet-Bloch lines \
                                       of the train's unit map (the units under the train in its \
                                       state), each frame meeting a line's mean over its magnet, \
                                       plus the periodic response, at the cabin point of the \
                                       largest r.m.s. acceleration"
            .to_string(),
        Regime::Spectral => match study.system.guideway.is_flexible() {
            false => "spectral: the exact stationary ride, closed-form response on the rigid \
                     guideway"
                .to_string(),
            true => "spectral: the exact stationary ride, Floquet-Bloch lines of the \
                        periodic vehicle-guideway system plus its periodic response"
                .to_string(),
        },
        Regime::Line { units } => format!(
            "line run from rest over {units} units ({:.0} m), {} realisation(s)",
            units as f64 * study.system.guideway.unit_length_m(),
            study.regime.realisations(&study.system)
        ),
    }
}

fn print_study(file: &Path, study: &Study) {
    let d = derived(study);
    println!("{} ({})", study.name, file.display());
    print_guideway(study, &d);
    println!("  vehicle: {}, weight {:.1} kN", d.model, d.weight_n / 1e3);
    print_vehicle(&study.system.vehicle);
    if let (Some(y), Some(a)) = (d.reference_deflection_m, d.reference_acceleration_m_s2) {
        println!(
            "    reference deflection {:.4} mm, reference acceleration y_m ω1² = {:.4} m/s²",
            y * 1e3,
            a
        );
    }
    match &study.system.irregularity {
        Some(irr) => println!(
            "  irregularity: {}",
            irr.describe(study.system.guideway.span_m())
        ),
        None if !study.system.has_line_excitation() => {
            println!("  irregularity: none (a level, smooth running surface)")
        }
        None => {}
    }
    if let Some(r) = &study.system.roughness {
        println!("  irregularity: {}", r.describe());
    }
    if let Some(m) = &study.system.measured {
        println!("  irregularity: {}", m.describe());
    }
    if let Some(a) = &study.system.alignment {
        println!("  alignment: {}", a.describe());
        if let Some(c) = a.tightest() {
            let v = study.speeds_m_s.iter().copied().fold(0.0, f64::max);
            println!(
                "    tightest curve at the top speed {:.1} km/h: v²/R = {:.3} m/s²",
                m_s_to_kmh(v),
                c.centripetal_m_s2(v)
            );
        }
    }
    let couplings: Vec<&str> = study
        .couplings
        .iter()
        .map(|c| coupling_name(Some(*c)))
        .collect();
    let regime = regime_phrase(study);
    let maglev = matches!(study.system.vehicle, Vehicle::MaglevTrain(_));
    let dt = study.resolution.max_omega_dt;
    let integrator =
        if matches!(study.regime, Regime::Spectral) && !study.system.guideway.is_flexible() {
            "none (the closed form)".to_string()
        } else if maglev {
            format!("Lawson RK4, the modes exactly (max ρ·Δt {dt})")
        } else {
            format!("{:?} (max ω·Δt {dt})", study.resolution.integrator)
        };
    println!(
        "  analysis: {regime}; coupling {}; contact velocity {:?}; integrator {integrator}; report at {:.1} km/h",
        if !study.system.vehicle.has_suspension() {
            "none (a force)".to_string()
        } else if !study.system.guideway.is_flexible() {
            "none (a rigid guideway)".to_string()
        } else {
            couplings.join(" and ")
        },
        study.contact_velocity,
        m_s_to_kmh(study.report_speed_m_s)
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
        .map(|(v, r)| match r {
            Some(r) => format!("{:.1} km/h (v_r {r:.4})", m_s_to_kmh(*v)),
            None => format!("{:.1} km/h", m_s_to_kmh(*v)),
        })
        .collect();
    for row in all.chunks(6) {
        println!("    {}", row.join(", "));
    }
}

/// The guideway's lines of `check`: a beam's properties and modes, a chain's spans, elements
/// and modes, or a rigid surface's pitch.
fn print_guideway(study: &Study, d: &maglev_design::io::output::Derived) {
    if let Some(c) = study.system.guideway.chain() {
        println!(
            "  guideway: a chain of {} spans by finite elements, spans {:?} m (unit {} m), {}, \
             {} bearings, {} modes",
            c.spans_m.len(),
            c.spans_m,
            d.unit_length_m,
            if c.continuous {
                "continuous over the inner supports"
            } else {
                "simply supported spans"
            },
            c.bearing_stiffness_n_per_m
                .map_or("rigid".to_string(), |k| format!("elastic ({k:.4e} N/m)")),
            d.modes
        );
        println!(
            "    per span: m = {:?} kg/m, EI = {:?} N m²; {:?} Hermite elements a span{}",
            c.mass_kg_per_m,
            c.bending_stiffness_n_m2,
            c.elements(),
            if c.elements_per_span == 0 {
                " (the convergence rule, docs/model.md §10)"
            } else {
                ""
            }
        );
        println!(
            "    ζ_n = {} (every mode); modes at {} Hz",
            c.damping_ratio,
            mode_frequencies(study)
        );
        return;
    }
    let Some(beam) = study.system.guideway.beam() else {
        println!(
            "  guideway: rigid (it does not deflect), joint pitch {} m; the vehicle rides the \
             irregularity alone",
            d.span_m
        );
        return;
    };
    println!(
        "  guideway: {}, L = {} m (unit {} m), {} modes",
        d.layout, d.span_m, d.unit_length_m, d.modes
    );
    println!(
        "    m = {:.1} kg/m, EI = {:.4e} N m², f1 = {:.4} Hz",
        beam.mass_kg_per_m,
        beam.bending_stiffness_n_m2,
        beam.first_frequency_hz()
    );
    println!(
        "    v_c = 2 f1 L = {:.2} m/s = {:.1} km/h",
        beam.critical_speed_m_s(),
        m_s_to_kmh(beam.critical_speed_m_s())
    );
    println!(
        "    ζ_n = {} (every mode); modes at {} Hz",
        beam.damping_ratio,
        mode_frequencies(study)
    );
}

fn mode_frequencies(study: &Study) -> String {
    match study.system.guideway.modal_basis() {
        Ok(b) => b
            .modes
            .iter()
            .map(|m| format!("{:.3}", m.omega_rad_s / (2.0 * std::f64::consts::PI)))
            .collect::<Vec<_>>()
            .join(", "),
        Err(e) => format!("(no modal basis: {e})"),
    }
}

/// Every mass, stiffness and damping coefficient, with the frequencies and damping ratios
/// they make.
fn print_vehicle(v: &maglev_design::Vehicle) {
    use maglev_design::Vehicle;
    let hz = |w: f64| w / (2.0 * std::f64::consts::PI);
    match v {
        Vehicle::MovingForce(f) => println!(
            "    p0 = {:.4e} N, p1 = {:.4e} N at Ω = {:.4} rad/s ({:.4} Hz)",
            f.force_n,
            f.force_n * f.pulsating_ratio,
            f.pulsating_frequency_rad_s,
            hz(f.pulsating_frequency_rad_s)
        ),
        Vehicle::ForceTrain(t) => println!(
            "    a train of {} forces, {:.4e} N in all, over {:.3} m (offsets {:?} m){}",
            t.forces_n.len(),
            t.weight_n(),
            t.length_m(),
            t.offsets_m,
            if t.load_length_m > 0.0 {
                format!(", each spread over {} m", t.load_length_m)
            } else {
                ", point forces".to_string()
            }
        ),
        Vehicle::SprungMass(s) => {
            let w = (s.stiffness_n_per_m / s.mass_kg).sqrt();
            println!(
                "    m = {:.1} kg, k = {:.4e} N/m, c = {:.4e} N·s/m: f = {:.4} Hz, ζ = {:.4}",
                s.mass_kg,
                s.stiffness_n_per_m,
                s.damping_ns_per_m,
                hz(w),
                s.damping_ns_per_m / (2.0 * s.mass_kg * w)
            );
        }
        Vehicle::MaglevTrain(m) => {
            let share = m.frame_mass_kg + m.cabin_mass_kg / m.frames_per_car() as f64;
            let wp = (m.primary_stiffness_n_per_m / share).sqrt();
            let cabin_share = m.cabin_mass_kg / m.frames_per_car() as f64;
            let ws = (m.secondary_stiffness_n_per_m / cabin_share).sqrt();
            println!(
                "    {} car(s) of {} m, {} frames a car at {:?} m, magnets of {} m; {:.4e} N in all over {:.3} m",
                m.cars,
                m.car_length_m,
                m.frames_per_car(),
                m.frame_positions_m,
                m.magnet_length_m,
                m.weight_n(),
                m.loaded_length_m()
            );
            println!(
                "    frame {:.1} kg, cabin {:.1} kg, pitch inertia {:.4e} kg·m²{}",
                m.frame_mass_kg,
                m.cabin_mass_kg,
                m.cabin_pitch_inertia_kg_m2,
                if m.has_pitch() {
                    ""
                } else {
                    " (every support at the centre: no pitch)"
                }
            );
            println!(
                "    primary per frame: f_p = {:.4} Hz, ζ_p = {:.4} (against the frame's share of the car); secondary: f_s = {:.4} Hz, ζ_s = {:.4} (cabin bounce)",
                hz(wp),
                m.primary_damping_ns_per_m / (2.0 * share * wp),
                hz(ws),
                m.secondary_damping_ns_per_m / (2.0 * cabin_share * ws)
            );
        }
        Vehicle::TwoStage(t) => {
            let r = t.ratios();
            println!(
                "    m_p = {:.1} kg, m_s = {:.1} kg",
                t.primary_mass_kg, t.secondary_mass_kg
            );
            println!(
                "    primary: k_p = {:.4e} N/m, c_p = {:.4e} N·s/m: f_p = {:.4} Hz, ζ_p = {:.4} (Eq. 31, against m_p + m_s)",
                t.primary_stiffness_n_per_m,
                t.primary_damping_ns_per_m,
                hz(r.primary_omega_rad_s),
                r.primary_damping_ratio
            );
            println!(
                "    secondary: k_s = {:.4e} N/m, c_s = {:.4e} N·s/m: f_s = {:.4} Hz, ζ_s = {:.4} (against m_s)",
                t.secondary_stiffness_n_per_m,
                t.secondary_damping_ns_per_m,
                hz(r.secondary_omega_rad_s),
                r.secondary_damping_ratio
            );
        }
    }
}

fn print_design(spec: &DesignSpec) {
    let s = &spec.problem.statement;
    let kmh = |speeds: &[f64]| -> String {
        speeds
            .iter()
            .map(|v| format!("{:.0}", m_s_to_kmh(*v)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let objective = match &s.objective {
        Objective::MinimizeQuantity(q) => format!(
            "minimize {q} in case \"{}\" over {} km/h",
            s.cases[s.objective_case].name,
            kmh(s.speeds(s.objective_case))
        ),
        Objective::MinimizeVariable(j) => format!("minimize {}", s.variables[*j].key),
        Objective::MaximizeVariable(j) => format!("maximize {}", s.variables[*j].key),
    };
    println!(
        "  design: {objective}, method {:?}, {} starts",
        spec.settings.method, spec.settings.starts
    );
    for (spec_case, case) in s.cases.iter().zip(spec.problem.evaluator.cases()) {
        let excitation = match &case.excitation {
            None => "the problem's own excitation".to_string(),
            Some(e) => {
                let mut parts = Vec::new();
                if let Some(i) = &e.irregularity {
                    parts.push(i.describe(spec.baseline.system.guideway.span_m()));
                }
                if let Some(r) = &e.roughness {
                    parts.push(r.describe());
                }
                if let Some(m) = &e.measured {
                    parts.push(m.describe());
                }
                if let Some(a) = &e.alignment {
                    parts.push(a.describe());
                }
                if parts.is_empty() {
                    "no excitation (a level, smooth line)".to_string()
                } else {
                    parts.join("; ")
                }
            }
        };
        println!(
            "    load case \"{}\": {} at {} km/h; {excitation}",
            spec_case.name,
            case.regime.name(),
            kmh(&spec_case.speeds_m_s)
        );
    }
    // Each row with where it comes from, so that the engineer can check it against its source.
    let from = |source: &Option<String>| match source {
        Some(text) => format!("\n      source: {text}"),
        None => "\n      source: none given".into(),
    };
    for v in &s.variables {
        println!(
            "    variable {} in [{}, {}], baseline {:.6}{}",
            v.key,
            v.min,
            v.max,
            v.baseline,
            from(&v.source)
        );
    }
    for c in &s.constraints {
        println!(
            "    constraint {} <= {} ({}) in case \"{}\" at every speed, to {} % of the limit{}",
            c.quantity,
            c.shown_as,
            c.quantity.unit(),
            s.cases[c.case].name,
            100.0 * maglev_design::design::status::LIMIT_TOLERANCE,
            from(&c.source)
        );
    }
    for row in &s.linear {
        let terms: Vec<String> = row
            .terms
            .iter()
            .map(|(j, a)| format!("{a} · {}", s.variables[*j].key))
            .collect();
        println!(
            "    linear row {} <= {}, exactly{}",
            terms.join(" + "),
            row.max,
            from(&row.source)
        );
    }
}
