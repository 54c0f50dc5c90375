//! The files the battery pack's FMI 2.0 FMUs are packaged from (`scripts/build-fmu --package
//! battery-pack --files-bin battery-fmu-files` runs it).

fn main() -> std::process::ExitCode {
    // Linking the library registers its models.
    let _ = battery_pack::Battery;
    fmi2::files::files_main()
}
