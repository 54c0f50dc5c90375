//! Writes the FMI 3.0 FMUs and the files they are built from, generated from the variable
//! tables: `fmu3-files package --library LIB --out DIR`, `fmu3-files <MODEL> <xml|md|html|guid|signature>`,
//! `fmu3-files --list`.

fn main() -> std::process::ExitCode {
    // Linking the library registers its models.
    let _ = dobscc_fmu3::registry;
    fmi3::files::files_main()
}
