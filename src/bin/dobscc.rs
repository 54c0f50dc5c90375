//! `dobscc simulate`: the native closed loop of a registered model (the ACC by default, the
//! servo joint with `--model servo`) from the command line.

use std::io::Write;
use std::process::ExitCode;

use dobscc::model::servo::{ServoPlant, ServoSetup};
use dobscc::params::{
    AccControllerParams, AccVehicleParams, CONTROLLER_PARAMS, ParamSpec, VEHICLE_PARAMS, find,
    set_by_name,
};
use dobscc::setup::{ControllerSetup, PlantSetup};
use dobscc::sim::{CSV_HEADER, simulate, simulate_pair};

const USAGE: &str = "usage: dobscc simulate [--model acc|servo] [--paper] [--mode scc|dobscc|dobscc-sampled] [--set NAME=VALUE]... \
[--t-end SECONDS] [--csv FILE] [--json]\n       dobscc sweep --scenarios IN.csv --out OUT.csv [--jobs N]\n       \
dobscc params [--model acc|servo]\n       dobscc --help | --version\n\
NAME is a controller or plant parameter (see `dobscc params`); a name both have sets both,\n\
`ctrl.NAME` / `veh.NAME` (or `plant.NAME`) set one only. --paper (ACC) starts from the paper's\n\
Section V as published (barrier = 0, exo_bias = 0, a_lead_max = 3) instead of the product defaults.";

struct Args {
    ctrl: AccControllerParams,
    veh: AccVehicleParams,
    t_end: f64,
    csv: Option<String>,
    json: bool,
}

fn parse_value(name: &str, text: &str) -> Result<f64, String> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| format!("value '{text}' of {name} is not a number"))
}

/// Sets `NAME=VALUE` in the controller or plant parameters (both when both have the name).
fn apply_set_in<C, P>(
    tables: (&[ParamSpec<C>], &[ParamSpec<P>]),
    ctrl: &mut C,
    plant: &mut P,
    assignment: &str,
) -> Result<(), String> {
    let (ctrl_table, plant_table) = tables;
    let (name, text) = assignment
        .split_once('=')
        .ok_or_else(|| format!("--set expects NAME=VALUE, got '{assignment}'"))?;
    let value = parse_value(name, text)?;
    let (scope, bare) = match name.split_once('.') {
        Some(("ctrl", n)) => (Some(true), n),
        Some(("veh" | "plant", n)) => (Some(false), n),
        _ => (None, name),
    };
    let in_ctrl = find(ctrl_table, bare).is_some();
    let in_plant = find(plant_table, bare).is_some();
    match scope {
        Some(true) => set_by_name(ctrl_table, ctrl, bare, value),
        Some(false) => set_by_name(plant_table, plant, bare, value),
        None if !in_ctrl && !in_plant => {
            let mut names: Vec<&str> = ctrl_table.iter().map(|p| p.name).collect();
            for p in plant_table {
                if !names.contains(&p.name) {
                    names.push(p.name);
                }
            }
            Err(format!(
                "unknown parameter '{name}'; parameters: {}",
                names.join(", ")
            ))
        }
        None => {
            if in_ctrl {
                set_by_name(ctrl_table, ctrl, bare, value)?;
            }
            if in_plant {
                set_by_name(plant_table, plant, bare, value)?;
            }
            Ok(())
        }
    }
}

fn apply_set(args: &mut Args, assignment: &str) -> Result<(), String> {
    apply_set_in(
        (CONTROLLER_PARAMS, VEHICLE_PARAMS),
        &mut args.ctrl,
        &mut args.veh,
        assignment,
    )
}

/// Which registered model `--model` names (the ACC when absent).
fn model_arg(argv: &[String]) -> Result<&str, String> {
    match argv.iter().position(|a| a == "--model") {
        None => Ok("acc"),
        Some(i) => match argv.get(i + 1).map(String::as_str) {
            Some(m @ ("acc" | "servo")) => Ok(m),
            Some(other) => Err(format!("unknown model '{other}' (acc, servo)")),
            None => Err("--model needs a value (acc, servo)".into()),
        },
    }
}

/// `dobscc simulate --model servo`: the generic closed loop of a controller setup and a plant.
fn simulate_generic<S: ControllerSetup, P: PlantSetup>(
    model: &str,
    argv: &[String],
) -> Result<(), String> {
    let (mut ctrl, mut plant) = (S::Params::default(), P::Params::default());
    let (mut t_end, mut csv, mut json) = (5.0, None, false);
    let mut it = argv.iter();
    while let Some(a) = it.next() {
        let mut value = || {
            it.next()
                .cloned()
                .ok_or_else(|| format!("{a} needs a value"))
        };
        match a.as_str() {
            "--model" => {
                value()?;
            }
            "--mode" => {
                let m = value()?;
                let index = match m.as_str() {
                    "scc" | "0" => 0.0,
                    "dobscc" | "1" => 1.0,
                    "dobscc-sampled" | "2" => 2.0,
                    _ => return Err(format!("unknown mode '{m}' (scc, dobscc, dobscc-sampled)")),
                };
                set_by_name(S::params(), &mut ctrl, "mode", index)?;
            }
            "--set" => {
                let s = value()?;
                apply_set_in((S::params(), P::params()), &mut ctrl, &mut plant, &s)?;
            }
            "--t-end" => {
                let s = value()?;
                t_end = parse_value("--t-end", &s)?;
                if !(t_end.is_finite() && t_end > 0.0 && t_end <= 1e6) {
                    return Err(format!("--t-end {s} must be in (0, 1e6]"));
                }
            }
            "--csv" => csv = Some(value()?),
            "--json" => json = true,
            "--paper" => {
                return Err(format!(
                    "--paper applies to the ACC only, not --model {model}"
                ));
            }
            other => return Err(format!("unknown argument '{other}'")),
        }
    }
    let result = simulate_pair::<S, P>(&ctrl, &plant, t_end)?;
    if let Some(path) = &csv {
        std::fs::write(path, result.csv()).map_err(|e| format!("cannot write {path}: {e}"))?;
    }
    let period = S::period(&ctrl);
    let mode = S::mode(&ctrl).name();
    if json {
        println!("{}", result.json::<P>(model, mode, period, t_end));
    } else {
        let ranges: Vec<String> = P::outputs()
            .iter()
            .zip(result.plant_min.iter().zip(&result.plant_max))
            .map(|(o, (lo, hi))| format!("{} in [{lo:.6}, {hi:.6}] {}", o.name, o.unit))
            .collect();
        println!(
            "model {model}, mode {mode} T_s {period} s: {}; min h at the samples {:.6}, {} infeasible QP steps ({})",
            ranges.join(", "),
            result.min_h_samples,
            result.fallbacks,
            if result.certified {
                "certified from the first sample"
            } else {
                "NOT certified"
            }
        );
    }
    Ok(())
}

fn parse(argv: &[String]) -> Result<Args, String> {
    let paper = argv.iter().any(|a| a == "--paper");
    let mut args = Args {
        ctrl: if paper {
            AccControllerParams::paper()
        } else {
            AccControllerParams::default()
        },
        veh: if paper {
            AccVehicleParams::paper()
        } else {
            AccVehicleParams::default()
        },
        t_end: 20.0,
        csv: None,
        json: false,
    };
    let mut it = argv.iter();
    let next = |flag: &str, it: &mut std::slice::Iter<String>| {
        it.next()
            .cloned()
            .ok_or_else(|| format!("{flag} needs a value"))
    };
    while let Some(a) = it.next() {
        match a.as_str() {
            "--mode" => {
                let m = next(a, &mut it)?;
                args.ctrl.mode = match m.as_str() {
                    "scc" | "0" => 0.0,
                    "dobscc" | "1" => 1.0,
                    "dobscc-sampled" | "2" => 2.0,
                    _ => return Err(format!("unknown mode '{m}' (scc, dobscc, dobscc-sampled)")),
                }
            }
            "--set" => {
                let s = next(a, &mut it)?;
                apply_set(&mut args, &s)?;
            }
            "--t-end" => {
                let s = next(a, &mut it)?;
                args.t_end = parse_value("--t-end", &s)?;
                if !(args.t_end.is_finite() && args.t_end > 0.0 && args.t_end <= 1e6) {
                    return Err(format!("--t-end {s} must be in (0, 1e6]"));
                }
            }
            "--paper" => {}
            "--model" => {
                next(a, &mut it)?;
            }
            "--csv" => args.csv = Some(next(a, &mut it)?),
            "--json" => args.json = true,
            other => return Err(format!("unknown argument '{other}'")),
        }
    }
    Ok(args)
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

fn print_params(model: &str) {
    fn table<S>(title: &str, specs: &[dobscc::params::ParamSpec<S>], defaults: &S) {
        println!("{title}");
        println!("  {:<14} {:>14}  {:<9} meaning", "NAME", "default", "unit");
        for p in specs {
            println!(
                "  {:<14} {:>14}  {:<9} {}",
                p.name,
                compact((p.get)(defaults)),
                p.unit,
                p.description
            );
        }
    }
    if model == "servo" {
        table(
            "controller (ctrl.NAME):",
            ServoSetup::params(),
            &Default::default(),
        );
        table(
            "plant (plant.NAME):",
            ServoPlant::params(),
            &Default::default(),
        );
        return;
    }
    table(
        "controller (ctrl.NAME):",
        CONTROLLER_PARAMS,
        &AccControllerParams::default(),
    );
    table(
        "vehicle (veh.NAME):",
        VEHICLE_PARAMS,
        &AccVehicleParams::default(),
    );
}

fn run(argv: &[String]) -> Result<(), String> {
    match argv.first().map(String::as_str) {
        Some("--help" | "-h" | "help") => {
            println!("{USAGE}");
            return Ok(());
        }
        Some("--version" | "-V") => {
            println!("dobscc {}", env!("CARGO_PKG_VERSION"));
            return Ok(());
        }
        Some("simulate") if argv.iter().any(|a| a == "--help" || a == "-h") => {
            println!("{USAGE}");
            return Ok(());
        }
        Some("simulate") => {
            if model_arg(argv)? == "servo" {
                return simulate_generic::<ServoSetup, ServoPlant>("servo", &argv[1..]);
            }
        }
        Some("sweep") => return sweep(&argv[1..]),
        Some("params") => {
            print_params(model_arg(argv)?);
            return Ok(());
        }
        _ => return Err(USAGE.into()),
    }
    let args = parse(&argv[1..])?;
    let result = simulate(&args.ctrl, &args.veh, args.t_end)?;
    if let Some(path) = &args.csv {
        let mut f = std::fs::File::create(path).map_err(|e| format!("cannot write {path}: {e}"))?;
        let mut text = String::with_capacity(result.rows.len() * 200);
        text.push_str(CSV_HEADER);
        text.push('\n');
        for r in &result.rows {
            text.push_str(&r.csv());
            text.push('\n');
        }
        f.write_all(text.as_bytes())
            .map_err(|e| format!("cannot write {path}: {e}"))?;
    }
    let s = &result.summary;
    if args.json {
        println!("{}", s.json());
    } else {
        println!(
            "mode {} T_s {} s: min h {:.6} m at t = {:.3} s, final v {:.4} m/s, final z {:.3} m, u in [{:.1}, {:.1}] N, {} infeasible QP steps, h(x0) = {:.3} m ({})",
            s.mode,
            s.period,
            s.min_h,
            s.t_min_h,
            s.final_v,
            s.final_z,
            s.u_min,
            s.u_max,
            s.qp_infeasible_steps,
            s.h0,
            if s.certified {
                "certified from the first sample"
            } else {
                "NOT certified"
            }
        );
    }
    Ok(())
}

/// `dobscc sweep`: one native run per scenario row, in parallel, results in input order.
fn sweep(argv: &[String]) -> Result<(), String> {
    let (mut input, mut output, mut jobs) = (None, None, 0usize);
    let mut it = argv.iter();
    while let Some(a) = it.next() {
        let mut value = || {
            it.next()
                .cloned()
                .ok_or_else(|| format!("{a} needs a value"))
        };
        match a.as_str() {
            "--scenarios" => input = Some(value()?),
            "--out" => output = Some(value()?),
            "--jobs" => {
                let v = value()?;
                jobs = v
                    .parse()
                    .map_err(|_| format!("--jobs {v} is not a count"))?;
            }
            "--help" | "-h" => {
                println!("{USAGE}");
                return Ok(());
            }
            other => return Err(format!("unknown argument '{other}'")),
        }
    }
    let input = input.ok_or("sweep needs --scenarios IN.csv")?;
    let output = output.ok_or("sweep needs --out OUT.csv")?;
    let text = std::fs::read_to_string(&input).map_err(|e| format!("cannot read {input}: {e}"))?;
    let table = dobscc::sweep::sweep(&text, jobs)?;
    std::fs::write(&output, table).map_err(|e| format!("cannot write {output}: {e}"))?;
    Ok(())
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    match run(&argv) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("dobscc: {e}");
            ExitCode::from(2)
        }
    }
}
