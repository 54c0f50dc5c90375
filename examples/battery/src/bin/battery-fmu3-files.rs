//! The files the battery pack's FMI 3.0 FMUs are packaged from (`scripts/build-fmu --package
//! battery-pack --fmi3-files-bin battery-fmu3-files` runs it).

fn main() -> std::process::ExitCode {
    // Linking the library registers its models.
    let _ = battery_pack::Battery;
    fmi3::files::files_main()
}
