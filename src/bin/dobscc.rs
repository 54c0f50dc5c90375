//! `dobscc simulate|params|sweep`: the native closed loop of any registered model from the
//! command line. Errors are one line on stderr with exit code 2.

use std::process::ExitCode;

use clap::builder::PossibleValuesParser;
use clap::error::ErrorKind;
use clap::{Args, Parser, Subcommand, ValueEnum};
use dobscc::registry::{self, RunRequest};

const USAGE: &str = "dobscc simulate [--model NAME] [--paper] [--mode scc|dobscc|dobscc-sampled] [--set NAME=VALUE]... [--t-end SECONDS] [--csv FILE] [--json]
       dobscc sweep --scenarios IN.csv --out OUT.csv [--jobs N]
       dobscc params [--model NAME]
       dobscc models
       dobscc --help | --version";

const AFTER_HELP: &str = "NAME is a controller or plant parameter (see `dobscc params`); a name both have sets both,
`ctrl.NAME` / `plant.NAME` (or `veh.NAME`) set one only. --paper (ACC) starts from the paper's
Section V as published (barrier = 0, exo_bias = 0, a_lead_max = 3) instead of the product defaults.";

#[derive(Parser)]
#[command(
    name = "dobscc",
    version,
    about = "Disturbance-observer-based safety-critical control: the native closed loop of every registered model",
    override_usage = USAGE,
    after_help = AFTER_HELP,
    help_template = "usage: {usage}\n\n{about}\n\n{all-args}\n\n{after-help}",
    disable_help_subcommand = true
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Runs the closed loop of a model and prints its summary.
    Simulate(Simulate),
    /// Lists the parameters of a model with their defaults, units and meanings.
    Params {
        #[arg(long, default_value = "acc", value_parser = model_names())]
        model: String,
    },
    /// Lists the registered models: name, controller FMU, plant FMU, default run length (s).
    Models,
    /// One native run per scenario row, in parallel, results in input order.
    Sweep {
        /// The scenario table: a column per parameter (ctrl.NAME, plant.NAME or NAME) and any of
        /// id, model, mode, t_end.
        #[arg(long, value_name = "IN.csv")]
        scenarios: String,
        /// Where the result table goes.
        #[arg(long, value_name = "OUT.csv")]
        out: String,
        /// Threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        jobs: usize,
    },
}

#[derive(Args)]
struct Simulate {
    /// The registered model.
    #[arg(long, default_value = "acc", value_parser = model_names())]
    model: String,
    /// Start from the paper's Section V as published (ACC).
    #[arg(long)]
    paper: bool,
    /// The controller.
    #[arg(long, value_enum)]
    mode: Option<ModeArg>,
    /// A parameter: NAME=VALUE, ctrl.NAME=VALUE or plant.NAME=VALUE (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    sets: Vec<String>,
    /// Length of the run in seconds (the model's default when absent).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    t_end: Option<f64>,
    /// Writes one row per sample to FILE.
    #[arg(long, value_name = "FILE")]
    csv: Option<String>,
    /// Prints the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum ModeArg {
    /// SCC, the nominal CBF-CLF QP (mode 0).
    #[value(alias = "0")]
    Scc,
    /// DOBSCC with the continuous constraint (13) (mode 1).
    #[value(alias = "1")]
    Dobscc,
    /// Sampled-data DOBSCC (21), certified over the whole hold (mode 2).
    #[value(name = "dobscc-sampled", alias = "2")]
    DobsccSampled,
}

fn model_names() -> PossibleValuesParser {
    PossibleValuesParser::new(registry::names())
}

/// `NAME=VALUE` with VALUE a number.
fn assignment(text: &str) -> Result<(String, f64), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("--set expects NAME=VALUE, got '{text}'"))?;
    let number = value
        .trim()
        .parse::<f64>()
        .map_err(|_| format!("value '{value}' of {name} is not a number"))?;
    Ok((name.to_string(), number))
}

fn simulate(args: Simulate) -> Result<(), String> {
    let model = registry::model(&args.model)?;
    let mut request = RunRequest {
        paper: args.paper,
        mode: args.mode.map(|m| m as u8 as f64),
        sets: Vec::new(),
        t_end: args.t_end,
        csv: args.csv.is_some(),
    };
    for text in &args.sets {
        request.sets.push(assignment(text)?);
    }
    if let Some(t) = args.t_end
        && !(t.is_finite() && t > 0.0 && t <= 1e6)
    {
        return Err(format!("--t-end {t} must be in (0, 1e6]"));
    }
    let report = model.run(&request)?;
    if let (Some(path), Some(csv)) = (&args.csv, &report.csv) {
        std::fs::write(path, csv).map_err(|e| format!("cannot write {path}: {e}"))?;
    }
    println!(
        "{}",
        if args.json {
            &report.json
        } else {
            &report.line
        }
    );
    Ok(())
}

/// A default as `dobscc params` prints it: the shortest exact form, or 6 significant digits
/// when that is longer than its column (0.0033333333333333335 -> 3.33333e-3).
fn compact(v: f64) -> String {
    let exact = format!("{v}");
    if exact.len() <= 14 {
        exact
    } else {
        format!("{v:.5e}")
    }
}

fn params(name: &str) -> Result<(), String> {
    let model = registry::model(name)?;
    let rows = model.parameters();
    for (scope, title) in [
        (
            "ctrl",
            format!("controller {} (ctrl.NAME):", model.controller().name),
        ),
        (
            "plant",
            format!("plant {} (plant.NAME):", model.plant().name),
        ),
    ] {
        println!("{title}");
        println!("  {:<14} {:>14}  {:<10} meaning", "NAME", "default", "unit");
        for p in rows.iter().filter(|r| r.scope == scope) {
            println!(
                "  {:<14} {:>14}  {:<10} {}",
                p.name,
                compact(p.default),
                p.unit,
                p.description
            );
        }
    }
    Ok(())
}

fn sweep(scenarios: &str, out: &str, jobs: usize) -> Result<(), String> {
    let text =
        std::fs::read_to_string(scenarios).map_err(|e| format!("cannot read {scenarios}: {e}"))?;
    let table = dobscc::sweep::sweep(&text, jobs)?;
    std::fs::write(out, table).map_err(|e| format!("cannot write {out}: {e}"))
}

/// A clap error as one line: its message and, where clap has one, its suggestion.
fn one_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let first = lines.next().unwrap_or("invalid arguments");
    let mut line = first.trim_start_matches("error: ").to_string();
    if e.kind() == ErrorKind::UnknownArgument {
        line = format!("unknown argument: {line}");
    }
    for tip in lines.filter(|l| l.starts_with("tip:") || l.starts_with("[possible values")) {
        line.push_str("; ");
        line.push_str(tip);
    }
    if e.kind() == ErrorKind::MissingSubcommand
        || e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    {
        line = format!("usage: {}", USAGE.lines().next().unwrap_or_default());
    }
    line
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => {
            print!("{}", e.render());
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("dobscc: {}", one_line(&e));
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Simulate(args) => simulate(args),
        Command::Params { model } => params(&model),
        Command::Models => {
            for m in registry::MODELS {
                println!(
                    "{}\t{}\t{}\t{}",
                    m.name(),
                    m.controller().name,
                    m.plant().name,
                    m.default_t_end()
                );
            }
            Ok(())
        }
        Command::Sweep {
            scenarios,
            out,
            jobs,
        } => sweep(&scenarios, &out, jobs),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("dobscc: {e}");
            ExitCode::from(2)
        }
    }
}
