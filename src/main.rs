//! The `maglev-design` command: parses arguments, calls the library, maps errors to exit
//! codes (0 success, 2 bad input, 1 numerical failure).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use maglev_design::design::runner::DesignOutcome;
use maglev_design::design::status::LimitVerdict;
use maglev_design::io::design::{self};
use maglev_design::io::output::OutputDir;
use maglev_design::io::problem::{ProblemError, ProblemFile};
use maglev_design::pipeline::{self, DesignProgress, Hooks, RunError};
use maglev_design::report::html::num;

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
        e => Failure::Numerical(e.to_string()),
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
    print!(
        "{}",
        maglev_design::io::check::describe(file, &study, spec.as_ref())
    );
    Ok(())
}
