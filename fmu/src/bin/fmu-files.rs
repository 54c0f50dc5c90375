//! Writes the files an FMU is built from, generated from the variable tables:
//! `fmu-files <MODEL> <xml|md|html|guid|signature>`, `fmu-files --list` (the registered models).

fn main() -> std::process::ExitCode {
    // Linking the library registers its models.
    let _ = dobscc_fmu::registry;
    fmi2::files::files_main()
}
