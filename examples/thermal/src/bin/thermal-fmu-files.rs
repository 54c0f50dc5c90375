//! The files the thermal chamber's FMUs are packaged from (`scripts/build-fmu --package
//! thermal-chamber` runs it): `thermal-fmu-files <MODEL> <xml|md|html|guid|signature> | --list`.

fn main() -> std::process::ExitCode {
    // Linking the library registers its models.
    let _ = thermal_chamber::Thermal;
    fmi2::files::files_main()
}
