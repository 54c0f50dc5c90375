//! What the tests of both FMI libraries share: the cdylib rebuilt for this profile, its exported
//! symbols, and the seeded fuzz run of a C driver from tests/c against every registered model.
//! Included by `fmu/tests/native_library.rs` and `fmu3/tests/native_library.rs`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The cdylib `file` of `package` in this profile, rebuilt first: `cargo test` links the rlib
/// and leaves the cdylib as it was.
pub fn library(package: &str, file: &str) -> PathBuf {
    // target/<profile>/deps/<this test> -> target/<profile>/<file>
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().unwrap().parent().unwrap();
    let mut cmd = Command::new(env!("CARGO"));
    cmd.args(["build", "--quiet", "-p", package, "--lib"]);
    if dir.ends_with("release") {
        cmd.arg("--release");
    }
    assert!(
        cmd.status().expect("cargo runs").success(),
        "building the cdylib failed"
    );
    let lib = dir.join(file);
    assert!(lib.exists(), "{} not built", lib.display());
    lib
}

/// The dynamic symbols `lib` defines (nm from binutils).
pub fn exported_symbols(lib: &Path) -> Vec<String> {
    let out = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(lib)
        .output()
        .expect("nm runs (binutils)");
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().nth(2).map(String::from))
        .collect()
}

/// Calls per model of the seeded fuzz run (`DOBSCC_FUZZ_CALLS` overrides; `scripts/fuzz` runs
/// a million under AddressSanitizer where the toolchain allows).
fn fuzz_calls() -> String {
    std::env::var("DOBSCC_FUZZ_CALLS").unwrap_or_else(|_| "100000".into())
}

/// Compiles the C driver `tests/c/<driver>.c` and runs it against `lib` for every model
/// (identifier, instantiation id, variable signature), seeds 1 and 2: each run must exit 0 and
/// print nothing on stderr.
pub fn fuzz_every_model(driver: &str, lib: &Path, models: &[(String, String, String)]) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let out = std::env::temp_dir().join(format!("dobscc-{driver}-{}", std::process::id()));
    let status = Command::new("gcc")
        .args(["-std=c99", "-O1", "-g", "-Wall", "-Wextra", "-Werror"])
        .arg(root.join(format!("tests/c/{driver}.c")))
        .arg("-o")
        .arg(&out)
        .args(["-ldl", "-lm"])
        .status()
        .expect("gcc runs");
    assert!(status.success(), "{driver}.c does not compile");
    for (identifier, id, signature) in models {
        for seed in ["1", "2"] {
            let run = Command::new(&out)
                .arg(lib)
                .arg(id)
                .arg(signature)
                .arg(fuzz_calls())
                .arg(seed)
                .output()
                .expect("the fuzz driver runs");
            let text = String::from_utf8_lossy(&run.stdout);
            let err = String::from_utf8_lossy(&run.stderr);
            assert!(
                run.status.success(),
                "{identifier} seed {seed}: {:?}\n{text}{err}",
                run.status
            );
            assert!(text.contains("calls"), "{text}");
            assert!(err.is_empty(), "{identifier}: nothing on stderr: {err}");
            println!("{identifier} seed {seed}: {text}");
        }
    }
    let _ = std::fs::remove_file(out);
}
