//! `dobscc simulate` parses, validates and reports; bad input gives a message and a non-zero exit.

use std::process::Command;

fn dobscc(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_dobscc"))
        .args(args)
        .output()
        .expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn json_number(json: &str, key: &str) -> f64 {
    let at = json
        .find(&format!("\"{key}\":"))
        .unwrap_or_else(|| panic!("{key} missing in {json}"));
    let rest = &json[at + key.len() + 3..];
    let end = rest.find([',', '}']).unwrap();
    rest[..end]
        .parse()
        .unwrap_or_else(|_| panic!("{key} not a number in {json}"))
}

#[test]
fn json_summary_has_every_field() {
    let (code, out, err) = dobscc(&[
        "simulate",
        "--mode",
        "dobscc-sampled",
        "--t-end",
        "5",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    for key in [
        "min_h",
        "t_min_h",
        "final_v",
        "final_z",
        "u_min",
        "u_max",
        "qp_infeasible_steps",
        "he0",
        "max_abs_e_after_2s",
    ] {
        json_number(&out, key);
    }
    assert!(json_number(&out, "min_h") >= 0.0);
}

#[test]
fn csv_has_one_row_per_sample_and_the_documented_columns() {
    let path = std::env::temp_dir().join(format!("dobscc-cli-{}.csv", std::process::id()));
    let (code, _, err) = dobscc(&[
        "simulate",
        "--set",
        "T_s=0.05",
        "--t-end",
        "2",
        "--csv",
        path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_file(&path).ok();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.join(","), dobscc::sim::CSV_HEADER);
    for col in [
        "t",
        "p",
        "v",
        "z",
        "v_l",
        "u",
        "u_bar",
        "dtheta",
        "d_hat",
        "h",
        "h_min",
        "V",
        "delta",
        "phi",
        "psi",
        "qp_status",
        "certified",
    ] {
        assert!(header.contains(&col), "column {col} missing");
    }
    assert_eq!(lines.count(), 40);
}

#[test]
fn shared_names_set_both_models_and_prefixes_set_one() {
    let heavy_both = dobscc(&["simulate", "--set", "m=1800", "--t-end", "3", "--json"]).1;
    let heavy_veh = dobscc(&["simulate", "--set", "veh.m=1800", "--t-end", "3", "--json"]).1;
    let default = dobscc(&["simulate", "--t-end", "3", "--json"]).1;
    let (a, b, c) = (
        json_number(&heavy_both, "final_v"),
        json_number(&heavy_veh, "final_v"),
        json_number(&default, "final_v"),
    );
    assert!(a != b && b != c && a != c, "{a} {b} {c}");
}

#[test]
fn bad_input_is_refused_with_a_message() {
    let cases: &[(&[&str], &str)] = &[
        (&["simulate", "--set", "nonsense=1"], "unknown parameter"),
        (&["simulate", "--set", "T_s=abc"], "not a number"),
        (&["simulate", "--set", "T_s=-1"], "T_s"),
        (&["simulate", "--set", "m=0"], "m = 0"),
        (&["simulate", "--set", "beta_c=30"], "2 beta_e > beta_c"),
        (&["simulate", "--set", "mode=7"], "mode"),
        (&["simulate", "--set", "veh.dist_freq=nan"], "not finite"),
        (&["simulate", "--mode", "fast"], "unknown mode"),
        (&["simulate", "--t-end", "-3"], "--t-end"),
        (&["simulate", "--set"], "needs a value"),
        (&["simulate", "--bogus"], "unknown argument"),
        (&[], "usage"),
    ];
    for (args, needle) in cases {
        let (code, _, err) = dobscc(args);
        assert_eq!(code, 2, "{args:?} should fail");
        assert!(err.contains(needle), "{args:?}: '{err}' lacks '{needle}'");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    }
}

#[test]
fn help_and_version_exit_zero() {
    for args in [&["--help"][..], &["simulate", "--help"], &["--version"]] {
        let (code, out, err) = dobscc(args);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert!(out.contains("dobscc"), "{args:?}: {out}");
    }
    let (_, out, _) = dobscc(&["--version"]);
    assert_eq!(out.trim(), format!("dobscc {}", env!("CARGO_PKG_VERSION")));
}

#[test]
fn errors_are_one_line_with_exit_code_2() {
    for (args, needle) in [
        (&["simulate", "--set", "mas=1"][..], "parameters: mode"),
        (&["simulate", "--set", "m=-5"], "valid: 1 <= m <= 1000000"),
        (&["simulate", "--set", "T_s=0.5"], "observable"),
        (&["simulate", "--t-end", "0"], "--t-end"),
        (&["simulate", "--mode", "fast"], "unknown mode"),
    ] {
        let (code, out, err) = dobscc(args);
        assert_eq!(code, 2, "{args:?}");
        assert!(out.is_empty(), "{args:?}: {out}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn times_are_written_without_float_noise() {
    let (code, out, _) = dobscc(&["simulate", "--paper", "--mode", "scc", "--json"]);
    assert_eq!(code, 0);
    let t = json_number(&out, "t_min_h");
    assert_eq!(
        t,
        (t * 100.0).round() / 100.0,
        "t_min_h {t} is a communication point"
    );
}
