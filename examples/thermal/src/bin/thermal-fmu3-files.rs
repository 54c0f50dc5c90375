//! The files the thermal chamber's FMI 3.0 FMUs are packaged from (`scripts/build-fmu --package
//! thermal-chamber --fmi3-files-bin thermal-fmu3-files` runs it).

fn main() -> std::process::ExitCode {
    // Linking the library registers its models.
    let _ = thermal_chamber::Thermal;
    fmi3::files::files_main()
}
