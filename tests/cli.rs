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
    assert_eq!(header.join(","), dobscc::plants::acc::CSV_HEADER);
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
        (
            &["simulate", "--mode", "fast"],
            "invalid value 'fast' for '--mode",
        ),
        (&["simulate", "--t-end", "-3"], "--t-end"),
        (&["simulate", "--set"], "a value is required"),
        (
            &["simulate", "--model", "sevro"],
            "a similar value exists: 'servo'",
        ),
        (
            &["simulate", "--modle", "servo"],
            "a similar argument exists: '--mode'",
        ),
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
        (
            &["simulate", "--mode", "fast"],
            "possible values: scc, dobscc, dobscc-sampled",
        ),
        (&["simulate", "--set", "ctrl.mas=1"], "did you mean"),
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

/// Result rows without the wall-time column.
fn rows_without_wall_time(table: &str) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_reader(table.as_bytes());
    let wall = r
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == "wall_time_s")
        .unwrap();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            rec.iter()
                .enumerate()
                .filter(|(i, _)| *i != wall)
                .map(|(_, c)| c.to_string())
                .collect()
        })
        .collect()
}

#[test]
fn sweep_rows_equal_simulate_and_do_not_depend_on_the_job_count() {
    let dir = std::env::temp_dir().join(format!("dobscc-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scenarios = dir.join("in.csv");
    let rows = [
        ("dobscc-sampled", "0.01", "200", "0", "", "8"),
        ("scc", "0.01", "150", "0", "", "8"),
        ("dobscc", "0.05", "0", "1", "6", "8"),
        ("dobscc-sampled", "0.1", "100", "1", "9", "12"),
        ("dobscc-sampled", "0.5", "100", "0", "", "5"),
    ];
    let mut text =
        String::from("id,mode,ctrl.T_s,veh.dist_amp,veh.lead_profile,veh.brake_decel,t_end\n");
    for (i, r) in rows.iter().enumerate() {
        text += &format!("s{i},{},{},{},{},{},{}\n", r.0, r.1, r.2, r.3, r.4, r.5);
    }
    std::fs::write(&scenarios, &text).unwrap();
    let mut tables = Vec::new();
    for jobs in ["1", "2"] {
        let out = dir.join(format!("out{jobs}.csv"));
        let (code, _, err) = dobscc(&[
            "sweep",
            "--scenarios",
            scenarios.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            jobs,
        ]);
        assert_eq!(code, 0, "{err}");
        tables.push(std::fs::read_to_string(&out).unwrap());
    }
    assert_eq!(
        rows_without_wall_time(&tables[0]),
        rows_without_wall_time(&tables[1])
    );
    let mut reader = csv::Reader::from_reader(tables[0].as_bytes());
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for (rec, r) in reader.records().map(Result::unwrap).zip(rows) {
        let mut args = vec!["simulate", "--mode", r.0, "--t-end", r.5, "--json"];
        let sets = [
            format!("ctrl.T_s={}", r.1),
            format!("veh.dist_amp={}", r.2),
            format!("veh.lead_profile={}", r.3),
        ];
        for s in &sets {
            args.extend(["--set", s.as_str()]);
        }
        let decel = format!("veh.brake_decel={}", r.4);
        if !r.4.is_empty() {
            args.extend(["--set", decel.as_str()]);
        }
        let (code, out, err) = dobscc(&args);
        if r.1 == "0.5" {
            assert_eq!(code, 2);
            assert_eq!(&rec[col("status")], "error");
            assert!(
                rec[col("error")].contains("observable"),
                "{}",
                &rec[col("error")]
            );
            assert!(err.contains("observable"));
            continue;
        }
        assert_eq!(code, 0, "{err}");
        assert_eq!(&rec[col("status")], "ok");
        let swept: f64 = rec[col("min_h")].parse().unwrap();
        let single = json_number(&out, "min_h");
        assert!(
            (swept - single).abs() <= 1e-9 * single.abs().max(1.0),
            "{swept} vs {single}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sweep_refuses_an_unknown_column() {
    let dir = std::env::temp_dir().join(format!("dobscc-sweep-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("in.csv");
    std::fs::write(&input, "mode,ctrl.mas\ndobscc,1\n").unwrap();
    let out = dir.join("out.csv");
    let (code, _, err) = dobscc(&[
        "sweep",
        "--scenarios",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown column 'ctrl.mas'"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn help_usage_lines_are_aligned_and_params_columns_hold() {
    let (code, out, _) = dobscc(&["--help"]);
    assert_eq!(code, 0);
    let lines: Vec<&str> = out.lines().take(4).collect();
    assert!(lines[0].starts_with("usage: dobscc "), "{}", lines[0]);
    for l in &lines[1..] {
        assert!(
            l.starts_with("       dobscc "),
            "mis-indented usage line: {l:?}"
        );
    }
    for model in ["acc", "servo"] {
        let (code, out, _) = dobscc(&["params", "--model", model]);
        assert_eq!(code, 0);
        // Every table row keeps its unit column where the header puts it.
        let col = out.lines().find_map(|l| l.find("unit")).expect("header");
        for l in out
            .lines()
            .filter(|l| l.starts_with("  ") && !l.contains("NAME"))
        {
            assert!(
                l.len() > col && l.as_bytes()[col - 1] == b' ' && l.as_bytes()[col - 2] == b' ',
                "{model}: row breaks its columns: {l:?}"
            );
        }
    }
}
