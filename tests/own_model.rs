//! The fourth plant, built from docs/own-model.md alone: the guide's code is the DC motor's
//! file and its registration line, and the motor then runs through every front end with no
//! other edit: `dobscc simulate|params|sweep --model dc_motor` here, both FMUs and the fmpy
//! closed loop in tests/python/test_own_model.py.

use std::path::Path;
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The fenced code blocks of the guide tagged `file=PATH`, as (path, text).
fn guide_files() -> Vec<(String, String)> {
    let guide = std::fs::read_to_string(root().join("docs/own-model.md")).unwrap();
    let mut out = Vec::new();
    let mut lines = guide.lines();
    while let Some(line) = lines.next() {
        if let Some(path) = line
            .strip_prefix("```rust file=")
            .or_else(|| line.strip_prefix("```text file="))
        {
            let body: Vec<&str> = lines.by_ref().take_while(|l| *l != "```").collect();
            out.push((path.trim().to_string(), body.join("\n") + "\n"));
        }
    }
    out
}

#[test]
fn the_guide_is_the_dc_motor_and_its_registration() {
    let files = guide_files();
    let motor = files
        .iter()
        .find(|(p, _)| p == "src/plants/dc_motor.rs")
        .expect("the guide writes src/plants/dc_motor.rs");
    // Every file the guide shows whole (the motor, the second example) is the file as it is;
    // the registration is two lines of src/plants/mod.rs.
    for (path, text) in files.iter().filter(|(p, _)| p != "src/plants/mod.rs") {
        let source = std::fs::read_to_string(root().join(path)).unwrap();
        assert_eq!(text, &source, "docs/own-model.md and {path} differ");
    }
    assert!(
        files
            .iter()
            .any(|(p, _)| p == "examples/battery/src/lib.rs")
    );
    let _ = motor;
    // The registration: the module line and the registry line, as the guide gives them.
    let registry = std::fs::read_to_string(root().join("src/plants/mod.rs")).unwrap();
    let lines = files
        .iter()
        .find(|(p, _)| p == "src/plants/mod.rs")
        .expect("the guide gives the registration lines");
    for line in lines.1.lines().filter(|l| !l.trim().is_empty()) {
        assert!(
            registry.contains(line.trim()),
            "src/plants/mod.rs lacks {line:?}"
        );
    }
}

fn dobscc(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_dobscc"))
        .args(args)
        .output()
        .expect("runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn json_number(json: &str, path: &[&str]) -> f64 {
    let mut rest = json;
    for key in path {
        let at = rest
            .find(&format!("\"{key}\":"))
            .unwrap_or_else(|| panic!("{key} in {json}"));
        rest = &rest[at + key.len() + 3..];
    }
    let end = rest.find([',', '}']).unwrap();
    rest[..end].parse().unwrap()
}

#[test]
fn the_motor_runs_through_the_cli_and_keeps_its_speed_limit() {
    let (ok, out, err) = dobscc(&["simulate", "--model", "dc_motor", "--json"]);
    assert!(ok, "{err}");
    assert!(out.contains("\"certified\":true"), "{out}");
    // The peak over every RK4 sub-step, not only the samples.
    let peak = json_number(&out, &["max", "w_peak"]);
    assert!(peak <= 300.0 && peak > 299.0, "{out}");
    // SCC ignores the load torque and overshoots the limit.
    let (ok, out, _) = dobscc(&["simulate", "--model", "dc_motor", "--mode", "scc", "--json"]);
    assert!(ok);
    assert!(json_number(&out, &["max", "w_peak"]) > 300.0, "{out}");
    let (ok, out, _) = dobscc(&["params", "--model", "dc_motor"]);
    assert!(
        ok && out.contains("k_t") && out.contains("w0") && out.contains("beta_c"),
        "{out}"
    );
    let (ok, _, err) = dobscc(&["simulate", "--model", "dc_motor", "--set", "i_max=0.5"]);
    assert!(
        !ok && err.contains("cannot dominate the declared load"),
        "{err}"
    );
}

#[test]
fn the_motor_runs_in_a_sweep_beside_the_acc() {
    let dir = std::env::temp_dir().join(format!("dobscc-own-model-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (scenarios, results) = (dir.join("in.csv"), dir.join("out.csv"));
    std::fs::write(
        &scenarios,
        "id,model,mode,t_end,ctrl.w_ref,plant.dist_amp\n\
         1,dc_motor,dobscc-sampled,0.5,,\n\
         2,dc_motor,scc,1,,0.05\n\
         3,dc_motor,dobscc-sampled,0.5,250,\n\
         4,acc,dobscc-sampled,2,,\n",
    )
    .unwrap();
    let (ok, _, err) = dobscc(&[
        "sweep",
        "--scenarios",
        scenarios.to_str().unwrap(),
        "--out",
        results.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let table = std::fs::read_to_string(&results).unwrap();
    let rows: Vec<Vec<&str>> = table.lines().map(|l| l.split(',').collect()).collect();
    let col = |name: &str| rows[0].iter().position(|c| *c == name).unwrap();
    let (status, certified, min_h) = (col("status"), col("certified"), col("min_h"));
    for r in &rows[1..] {
        assert_eq!(r[status], "ok", "{r:?}");
    }
    assert_eq!(rows[1][certified], "1");
    assert!(rows[1][min_h].parse::<f64>().unwrap() >= 0.0);
    assert_eq!(rows[2][certified], "0", "SCC makes no claim");
    assert!(
        rows[2][min_h].parse::<f64>().unwrap() < 0.0,
        "SCC overshoots"
    );
    assert_eq!(rows[3][certified], "1");
    assert_eq!(rows[4][certified], "1", "the ACC row of the same table");
    std::fs::remove_dir_all(&dir).ok();
}
