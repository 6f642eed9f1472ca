//! The `railfe` command line: run and check ABAQUS-style decks, generate models, read
//! results and evaluate the source papers' formulas.

use clap::{Parser, Subcommand};
use railfe::run::{self as solver, RunOptions};
use railfe::{deck, Error};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The default example deck, run when `railfe run` is given no deck.
const DEFAULT_DECK: &str = "inputs/jointed_rail_2d.inp";

#[derive(Parser)]
#[command(
    name = "railfe",
    version,
    about = "Explicit finite element program for railway rail joints"
)]
struct Cli {
    /// Without a command, railfe runs the default example deck.
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a deck: VTK frames (.pvd), history.csv, energy.csv, summary.json in the output directory.
    Run {
        /// The input deck (default: the example in inputs/).
        deck: Option<PathBuf>,
        /// Output directory (default: out/<deck stem>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (results are identical for any number).
        #[arg(long, default_value_t = default_threads())]
        threads: usize,
        /// No progress bar or progress lines.
        #[arg(long)]
        quiet: bool,
        /// Safety factor on the stable time increment, in (0, 1].
        #[arg(long, default_value_t = 0.9, value_parser = safety_factor)]
        safety_factor: f64,
        /// Continue the run in the output directory from its last restart point (written by
        /// *Restart, write or when the run was interrupted) instead of starting afresh.
        #[arg(long)]
        restart: bool,
        /// Run a fixed increment (*Dynamic, Explicit, direct user control) above the stable
        /// estimate instead of refusing it.
        #[arg(long)]
        allow_unstable_increment: bool,
        /// Draw the beams (B21, B31) with their sections beside every frame, as
        /// ABAQUS/Viewer's "render beam profiles": <job>_profiles.pvd, solids at the
        /// sections' offsets, turned with the nodes (open it beside <job>.pvd).
        #[arg(long)]
        beam_profiles: bool,
    },
    /// Read and prepare a deck without running it: model size, mass, stable increment, warnings.
    Check {
        deck: Option<PathBuf>,
        #[arg(long, default_value_t = 0.9, value_parser = safety_factor)]
        safety_factor: f64,
        /// Accept a fixed increment above the stable estimate (as `run` does with it).
        #[arg(long)]
        allow_unstable_increment: bool,
    },
    /// Split a deck's elements over MPI ranks (recursive coordinate bisection) without
    /// running it: elements, shared nodes and bytes sent per increment, per rank.
    Partition {
        deck: Option<PathBuf>,
        /// Numbers of ranks, e.g. `-n 2,4,8,64`.
        #[arg(
            short = 'n',
            long = "ranks",
            value_delimiter = ',',
            default_value = "2"
        )]
        ranks: Vec<usize>,
    },
    /// Generate a model deck from a TOML parameter file.
    #[command(subcommand)]
    Mesh(MeshCommand),
    /// Read a run's results: impact peaks, spectra, envelopes, plots.
    #[command(subcommand)]
    Post(railfe::post::cli::PostCommand),
    /// Closed-form impact and track formulas of the source papers (SI units).
    #[command(subcommand)]
    Formula(railfe::post::cli::FormulaCommand),
    /// Run a validation study and write its report.
    #[command(subcommand)]
    Validate(ValidateCommand),
}

#[derive(Subcommand)]
enum MeshCommand {
    /// The 2D jointed-rail track of Girma's thesis (rails, joint bar, pads, sleepers,
    /// Drucker-Prager ballast, wheel and bogie).
    #[command(name = "jointed-rail-2d")]
    JointedRail2d {
        /// Parameter file (TOML); every parameter is optional, defaults are the thesis'.
        params: Option<PathBuf>,
        /// The deck to write; without it the deck goes to standard output (never over a
        /// committed file).
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// Print the parameters with their defaults, units and sources, and exit.
        #[arg(long)]
        print_defaults: bool,
    },
    /// The 3D insulated rail joint of Xiao et al. 2021 (solid rails, end-post, bolted joint
    /// bars, fasteners, sleepers, ballast, a wheelset or the C80 wagon).
    #[command(name = "irj-3d")]
    Irj3d {
        /// Parameter file (TOML); every parameter is optional, defaults are Xiao's model.
        params: Option<PathBuf>,
        /// The deck to write.
        #[arg(short, long, default_value = "inputs/irj_3d.inp")]
        out: PathBuf,
        /// Print the parameters with their defaults, units and sources, and exit.
        #[arg(long)]
        print_defaults: bool,
    },
}

#[derive(Subcommand)]
enum ValidateCommand {
    /// The thesis' studies on the 2D jointed-rail model (speed, pads, joint support, wheels,
    /// wheel radius, dipped joint): validation/jointed-rail-2d/REPORT.md.
    #[command(name = "jointed-rail-2d")]
    JointedRail2d {
        /// Report directory.
        #[arg(long, default_value = "validation/jointed-rail-2d")]
        dir: PathBuf,
        /// Only the cases whose label contains this text (with the base case).
        #[arg(long)]
        only: Option<String>,
        /// Reuse the runs already in DIR/runs and only rewrite the report (the track
        /// modes, seconds, are recomputed); with any run missing it stops, naming them,
        /// and writes nothing.
        #[arg(long)]
        reuse: bool,
        #[arg(long, default_value_t = default_threads())]
        threads: usize,
    },
}

fn default_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// The safety factor scales the stable increment: it must be in (0, 1].
fn safety_factor(text: &str) -> Result<f64, String> {
    let v: f64 = text
        .parse()
        .map_err(|_| format!("{text:?} is not a number"))?;
    if v > 0.0 && v <= 1.0 {
        Ok(v)
    } else {
        Err(format!("{v} is outside (0, 1]"))
    }
}

/// Exit codes (README "Exit codes"): 0 done, 1 I/O (disk, permissions, a refused restart
/// point), 2 deck error, 3 unstable run, 4 usage, 130 interrupted.
const EXIT_USAGE: u8 = 4;
const EXIT_INTERRUPTED: u8 = 130;

/// SIGINT/SIGTERM: the first asks the run to stop after the current increment with a
/// restart point and flushed files; a second one exits at once.
extern "C" fn on_signal(_: libc::c_int) {
    static SEEN: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
    if SEEN.swap(true, std::sync::atomic::Ordering::SeqCst) {
        // SAFETY: _exit is async-signal-safe; nothing is flushed, as asked.
        unsafe { libc::_exit(i32::from(EXIT_INTERRUPTED)) };
    }
    railfe::run::request_interrupt();
}

fn install_signal_handlers() {
    let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: the handler only does an atomic swap, an atomic store and _exit.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let usage = e.use_stderr();
            let _ = e.print();
            return if usage {
                ExitCode::from(EXIT_USAGE)
            } else {
                ExitCode::SUCCESS // --help, --version
            };
        }
    };
    let command = cli.command.unwrap_or(Command::Run {
        deck: None,
        out: None,
        threads: default_threads(),
        quiet: false,
        safety_factor: 0.9,
        restart: false,
        allow_unstable_increment: false,
        beam_profiles: false,
    });
    match command {
        Command::Run {
            deck,
            out,
            threads,
            quiet,
            safety_factor,
            restart,
            allow_unstable_increment,
            beam_profiles,
        } => {
            let deck = deck.unwrap_or_else(|| PathBuf::from(DEFAULT_DECK));
            install_signal_handlers();
            let flags = RunFlags {
                threads,
                quiet,
                safety_factor,
                restart,
                allow_unstable_increment,
                beam_profiles,
            };
            run(&deck, out, flags)
        }
        Command::Check {
            deck,
            safety_factor,
            allow_unstable_increment,
        } => {
            let deck = deck.unwrap_or_else(|| PathBuf::from(DEFAULT_DECK));
            check(&deck, safety_factor, allow_unstable_increment)
        }
        Command::Partition { deck, ranks } => {
            let deck = deck.unwrap_or_else(|| PathBuf::from(DEFAULT_DECK));
            partition(&deck, &ranks)
        }
        Command::Mesh(MeshCommand::JointedRail2d {
            params,
            out,
            print_defaults,
        }) => mesh_jointed_rail_2d(params.as_deref(), out.as_deref(), print_defaults),
        Command::Mesh(MeshCommand::Irj3d {
            params,
            out,
            print_defaults,
        }) => mesh_irj_3d(params.as_deref(), &out, print_defaults),
        Command::Post(cmd) => print_result(railfe::post::cli::run_post(cmd)),
        Command::Formula(cmd) => print_result(railfe::post::cli::run_formula(cmd)),
        Command::Validate(ValidateCommand::JointedRail2d {
            dir,
            only,
            threads,
            reuse,
        }) => {
            let opts = railfe::studies::jointed_rail_2d::ValidateOptions {
                dir,
                threads,
                only,
                reuse,
            };
            match railfe::studies::jointed_rail_2d::run(&opts) {
                Ok(path) => {
                    println!("report     {}", path.display());
                    ExitCode::SUCCESS
                }
                Err(e) => report(&e),
            }
        }
    }
}

fn print_result(result: Result<String, Error>) -> ExitCode {
    match result {
        Ok(text) => {
            print!("{text}");
            if !text.ends_with('\n') {
                println!();
            }
            ExitCode::SUCCESS
        }
        Err(e) => report(&e),
    }
}

fn mesh_jointed_rail_2d(
    params: Option<&Path>,
    out: Option<&Path>,
    print_defaults: bool,
) -> ExitCode {
    use railfe::mesh::jointed_rail_2d::{defaults_toml, write_deck, JointedRail2dParams};
    if print_defaults {
        print!("{}", defaults_toml());
        return ExitCode::SUCCESS;
    }
    let p = match params {
        None => JointedRail2dParams::default(),
        Some(path) => {
            let text = match std::fs::read_to_string(path) {
                Ok(t) => t,
                Err(e) => return report(&Error::io(format!("reading {}", path.display()), e)),
            };
            match JointedRail2dParams::from_toml(&text, &path.display().to_string()) {
                Ok(p) => p,
                Err(e) => return report(&Error::Deck(e)),
            }
        }
    };
    let Some(out) = out else {
        print!("{}", write_deck(&p));
        return ExitCode::SUCCESS;
    };
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        if let Err(e) = std::fs::create_dir_all(dir) {
            return report(&Error::io(format!("creating {}", dir.display()), e));
        }
    }
    if let Err(e) = std::fs::write(out, write_deck(&p)) {
        return report(&Error::io(format!("writing {}", out.display()), e));
    }
    println!("deck       {}", out.display());
    ExitCode::SUCCESS
}

fn mesh_irj_3d(params: Option<&Path>, out: &Path, print_defaults: bool) -> ExitCode {
    use railfe::mesh::irj_3d::{defaults_toml, write_deck, Irj3dParams};
    if print_defaults {
        print!("{}", defaults_toml());
        return ExitCode::SUCCESS;
    }
    let (p, file) = match params {
        None => (Irj3dParams::default(), "defaults".to_string()),
        Some(path) => {
            let text = match std::fs::read_to_string(path) {
                Ok(t) => t,
                Err(e) => return report(&Error::io(format!("reading {}", path.display()), e)),
            };
            match Irj3dParams::from_toml(&text, &path.display().to_string()) {
                Ok(p) => (p, path.display().to_string()),
                Err(e) => return report(&Error::Deck(e)),
            }
        }
    };
    let deck = match write_deck(&p) {
        Ok(d) => d,
        Err(e) => {
            let origin = railfe::model::Origin { file, line: 0 };
            return report(&Error::Deck(railfe::error::DeckError::new(origin, None, e)));
        }
    };
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        if let Err(e) = std::fs::create_dir_all(dir) {
            return report(&Error::io(format!("creating {}", dir.display()), e));
        }
    }
    if let Err(e) = std::fs::write(out, deck) {
        return report(&Error::io(format!("writing {}", out.display()), e));
    }
    println!("deck       {}", out.display());
    ExitCode::SUCCESS
}

fn stem(deck: &Path) -> String {
    deck.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "job".into())
}

fn report(e: &Error) -> ExitCode {
    eprintln!("railfe: error: {e}");
    match e {
        Error::Deck(_) => ExitCode::from(2),
        Error::Run(_) => ExitCode::from(3),
        Error::Io { .. } => ExitCode::from(1),
    }
}

/// The `run` subcommand's switches.
struct RunFlags {
    threads: usize,
    quiet: bool,
    safety_factor: f64,
    restart: bool,
    allow_unstable_increment: bool,
    beam_profiles: bool,
}

fn run(deck_path: &Path, out: Option<PathBuf>, flags: RunFlags) -> ExitCode {
    let RunFlags {
        threads,
        quiet,
        safety_factor,
        restart,
        allow_unstable_increment,
        beam_profiles,
    } = flags;
    let model = match deck::read(deck_path) {
        Ok(m) => m,
        Err(e) => return report(&Error::Deck(e)),
    };
    for w in &model.warnings {
        eprintln!("railfe: warning: {w}");
    }
    let job = stem(deck_path);
    let out_dir = out.unwrap_or_else(|| PathBuf::from("out").join(&job));
    let opts = RunOptions {
        out_dir,
        job,
        threads,
        quiet,
        safety_factor,
        allow_unstable_increment,
        beam_profiles,
    };
    let outcome = if restart {
        solver::restart(model, &opts, solver::RunControl::default())
    } else {
        solver::run(model, &opts)
    };
    match outcome {
        Ok(outcome) if outcome.interrupted => {
            print!(
                "{}",
                railfe::output::summary::print_summary(&outcome.summary)
            );
            eprintln!(
                "railfe: interrupted; continue with: railfe run {} --out {} --restart",
                deck_path.display(),
                opts.out_dir.display()
            );
            ExitCode::from(EXIT_INTERRUPTED)
        }
        Ok(mut outcome) => {
            post_process(&opts.out_dir, &mut outcome.summary);
            match outcome.aborted {
                Some(e) => {
                    eprintln!("railfe: {e}");
                    eprintln!(
                        "railfe: the frames and histories written up to then are kept in {}",
                        opts.out_dir.display()
                    );
                    ExitCode::from(3)
                }
                None => ExitCode::SUCCESS,
            }
        }
        Err(e) => report(&e),
    }
}

/// What `railfe run` does with a run's results (even an aborted run's: they show how it went
/// wrong): the impact peaks (`post::run_impact`), the figures framed by them, summary.json
/// with the figures and the impact, and the printed summary with the energy check, the
/// impact and the joint-bar peak.
fn post_process(dir: &Path, summary: &mut railfe::output::summary::Summary) {
    use railfe::post::{energy, figures, history::History, run_impact};
    let impact = run_impact::run_impact(dir, Some(summary), &run_impact::ImpactRequest::default());
    let found = impact.as_ref().ok().and_then(|i| i.as_ref());
    match figures::run_figures_with(dir, found) {
        Ok(plots) => summary.files.plots = plots.iter().map(|p| p.display().to_string()).collect(),
        Err(e) => eprintln!("railfe: warning: no plots: {e}"),
    }
    let file = railfe::output::summary::SummaryFile {
        summary: summary.clone(),
        impact: found.map(|i| i.columns.clone()).unwrap_or_default(),
    };
    if let Err(e) = railfe::output::summary::write_summary_file(&dir.join("summary.json"), &file) {
        eprintln!("railfe: warning: {e}");
    }
    print!("{}", railfe::output::summary::print_summary(summary));
    match History::read(&dir.join("energy.csv")).map(|e| energy::energy_check_of(&e)) {
        Ok(Ok(check)) => print!("{}", energy::describe(&check)),
        Ok(Err(e)) => println!("  energy    no check: {e}"),
        Err(e) => println!("  energy    no check: {e}"),
    }
    match &impact {
        Ok(Some(i)) => print!("{}", run_impact::describe(i)),
        Ok(None) => {}
        Err(e) => println!("  impact    not computed: {e}"),
    }
    if let Some(line) = History::read(&dir.join("history.csv"))
        .ok()
        .and_then(|h| run_impact::joint_bar_line(&h))
    {
        print!("{line}");
    }
}

/// `railfe check`: read the deck and run every check `run` makes before its first
/// increment (railfe::preflight), then print the model's size, mass and per-step
/// increments. Passing means `run` starts.
/// `railfe partition`: the report of each number of ranks.
fn partition(deck_path: &Path, ranks: &[usize]) -> ExitCode {
    let model = match deck::read(deck_path) {
        Ok(m) => m,
        Err(e) => return report(&Error::Deck(e)),
    };
    let engine = match railfe::engine::prepare(&model) {
        Ok((engine, _)) => engine,
        Err(e) => return report(&Error::Deck(e)),
    };
    println!("deck       {}", deck_path.display());
    println!(
        "elements   {} ({} with internal force), nodes {}",
        engine.element_count(),
        engine.active_element_count(),
        engine.node_count()
    );
    for &n in ranks {
        match railfe::partition::Partition::build(&model, &engine, n) {
            Ok(p) => print!("{}", railfe::partition::volume::report(&p, &engine)),
            Err(e) => {
                eprintln!("railfe: error: {e}");
                return ExitCode::from(2);
            }
        }
    }
    ExitCode::SUCCESS
}

fn check(deck_path: &Path, safety_factor: f64, allow_unstable: bool) -> ExitCode {
    let model = match deck::read(deck_path) {
        Ok(m) => m,
        Err(e) => return report(&Error::Deck(e)),
    };
    let pre = match railfe::preflight::check(&model, safety_factor, allow_unstable) {
        Ok(p) => p,
        Err(e) => return report(&e),
    };
    let m = &model;
    println!("deck       {}", deck_path.display());
    println!("nodes      {}", m.nodes.len());
    let mut by_type = std::collections::BTreeMap::new();
    for el in &m.elements {
        *by_type.entry(el.etype.name()).or_insert(0usize) += 1;
    }
    let types: Vec<String> = by_type.iter().map(|(t, n)| format!("{n} {t}")).collect();
    println!("elements   {} ({})", m.elements.len(), types.join(", "));
    println!(
        "model      {}",
        if pre.engine.planar {
            "planar (x-y)"
        } else {
            "three-dimensional"
        }
    );
    println!("mass       {:.6e} kg", pre.engine.total_mass());
    let mut warnings: Vec<String> = m
        .warnings
        .iter()
        .chain(&pre.engine.warnings)
        .cloned()
        .collect();
    for (step, plan) in m.steps.iter().zip(&pre.steps) {
        let Some(plan) = plan else {
            println!(
                "step       {}: *Frequency (the operator factorises)",
                step.name
            );
            continue;
        };
        let at = plan
            .stable
            .element
            .map(|e| {
                format!(
                    "element {} ({})",
                    m.element_name(e),
                    m.elements[e].etype.name()
                )
            })
            .unwrap_or_else(|| "no element".into());
        let how = if plan.fixed {
            "fixed by direct user control".to_string()
        } else {
            format!("x safety {safety_factor}")
        };
        println!("step       {} ({} s)", step.name, step.explicit.time_period);
        println!(
            "stable dt  {:.6e} s ({how}; element estimate {:.6e} s set by {at}), about {:.0} increments",
            plan.dt, plan.stable.dt, plan.increments
        );
        let smallest: Vec<String> = plan
            .smallest
            .iter()
            .map(|&(e, dt)| format!("{} {dt:.4e} s", m.element_name(e)))
            .collect();
        if !smallest.is_empty() {
            println!("smallest   {}", smallest.join(", "));
        }
        for line in &plan.mass_scaling {
            println!("scaling    {line}");
        }
        warnings.extend(plan.warnings.iter().cloned());
    }
    if m.steps.is_empty() {
        println!("steps      (none)");
    }
    for w in &warnings {
        println!("warning    {w}");
    }
    ExitCode::SUCCESS
}
