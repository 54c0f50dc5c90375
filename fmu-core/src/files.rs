//! The command line that writes a library's FMUs and the files they are built from, for any
//! library's registered models and any FMI version. A cdylib crate adds a binary whose `main`
//! calls its adapter's `files_main` (e.g. `fmi2::files::files_main`), which calls [`main`]:
//! - `<bin> package --library LIB.so [--target TRIPLE=LIB]... --out DIR [--readme-dir DIR]`:
//!   one `DIR/<model>.fmu` per registered model (modelDescription.xml,
//!   binaries/<platform>/<model>.<so|dll> for the host library and each cross-built one,
//!   documentation/index.html and, when `--readme-dir/<model>/README.md` exists, its README);
//! - `<bin> <MODEL> <xml|md|html|guid|signature>` or `<bin> --list`.
//!
//! Nothing is written while a registered model fails its registration checks.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// What the files tool needs of one registered model, whatever the FMI version.
pub struct ModelFiles {
    pub identifier: &'static str,
    /// GUID (FMI 2.0) or instantiation token (FMI 3.0).
    pub guid: fn() -> String,
    pub model_description: fn() -> String,
    pub documentation_html: fn() -> String,
    pub variables_markdown: fn() -> String,
    /// One code per value reference, see the adapters' registries.
    pub signature: fn() -> String,
    /// The registration checks of [`crate::check::problems`].
    pub problems: fn() -> Vec<String>,
}

/// Where one FMI version puts a platform's binary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Platform {
    /// The Rust target the library is built for.
    pub triple: &'static str,
    /// The folder under `binaries/`.
    pub folder: &'static str,
    /// The library's file suffix.
    pub suffix: &'static str,
}

/// The host's platform (the library `--library` names) comes first.
pub const HOST_TRIPLE: &str = "x86_64-unknown-linux-gnu";

/// Runs the command line over `registry` with the process arguments; `platforms` are the
/// binaries folders of this FMI version, the host's first.
pub fn main(registry: &[ModelFiles], platforms: &[Platform]) -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(registry, platforms, &args) {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{e}");
            ExitCode::from(2)
        }
    }
}

fn run(registry: &[ModelFiles], platforms: &[Platform], args: &[String]) -> Result<String, String> {
    let problems: Vec<String> = registry.iter().flat_map(|e| (e.problems)()).collect();
    if let Some(first) = problems.first() {
        return Err(first.clone());
    }
    let names: Vec<&str> = registry.iter().map(|e| e.identifier).collect();
    match args.first().map(String::as_str) {
        Some("--list") => return Ok(names.iter().map(|n| format!("{n}\n")).collect()),
        Some("package") => return package(registry, platforms, &args[1..]),
        _ => {}
    }
    let (Some(model), Some(what)) = (args.first(), args.get(1)) else {
        return Err(format!(
            "usage: <{}> <xml|md|html|guid|signature> | --list | package --library LIB [--target TRIPLE=LIB]... --out DIR [--readme-dir DIR]",
            names.join("|")
        ));
    };
    let e = registry
        .iter()
        .find(|e| e.identifier == model)
        .ok_or_else(|| format!("unknown model '{model}' (models: {})", names.join(", ")))?;
    Ok(match what.as_str() {
        "xml" => (e.model_description)(),
        "md" => (e.variables_markdown)(),
        "html" => (e.documentation_html)(),
        "guid" => format!("{}\n", (e.guid)()),
        "signature" => format!("{}\n", (e.signature)()),
        _ => {
            return Err(format!(
                "unknown output '{what}' (xml, md, html, guid, signature)"
            ));
        }
    })
}

/// The platform of `triple` in this FMI version.
fn platform_of(platforms: &[Platform], triple: &str) -> Result<Platform, String> {
    platforms
        .iter()
        .find(|p| p.triple == triple)
        .copied()
        .ok_or_else(|| {
            let known: Vec<&str> = platforms.iter().map(|p| p.triple).collect();
            format!(
                "this FMI version names no platform for {triple} (it names: {})",
                known.join(", ")
            )
        })
}

fn package(
    registry: &[ModelFiles],
    platforms: &[Platform],
    args: &[String],
) -> Result<String, String> {
    let (mut out, mut readmes) = (None, None);
    let mut libraries: Vec<(Platform, PathBuf)> = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().cloned().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--library" => libraries.insert(
                0,
                (
                    platform_of(platforms, HOST_TRIPLE)?,
                    PathBuf::from(value()?),
                ),
            ),
            "--target" => {
                let v = value()?;
                let (triple, lib) = v
                    .split_once('=')
                    .ok_or(format!("--target {v}: expected TRIPLE=LIBRARY"))?;
                libraries.push((platform_of(platforms, triple)?, PathBuf::from(lib)));
            }
            "--out" => out = Some(PathBuf::from(value()?)),
            "--readme-dir" => readmes = Some(PathBuf::from(value()?)),
            other => return Err(format!("package: unknown argument '{other}'")),
        }
    }
    if libraries.is_empty() {
        return Err("package needs --library LIB.so".into());
    }
    let out = out.ok_or("package needs --out DIR")?;
    let mut binaries: Vec<(Platform, Vec<u8>)> = Vec::new();
    for (platform, path) in &libraries {
        if binaries.iter().any(|(p, _)| p.folder == platform.folder) {
            return Err(format!("two libraries for {}", platform.triple));
        }
        let bytes =
            std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        binaries.push((*platform, bytes));
    }
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut report = String::new();
    for e in registry {
        let readme = readmes
            .as_ref()
            .map(|d| d.join(e.identifier).join("README.md"))
            .filter(|p| p.is_file());
        let dest = out.join(format!("{}.fmu", e.identifier));
        write_fmu(e, &binaries, readme.as_deref(), &dest)
            .map_err(|err| format!("cannot write {}: {err}", dest.display()))?;
        report.push_str(&format!("wrote {}\n", dest.display()));
    }
    Ok(report)
}

/// One FMU archive: its entries in a fixed order, deflated, with fixed times (the same library
/// gives the same bytes).
fn write_fmu(
    e: &ModelFiles,
    binaries: &[(Platform, Vec<u8>)],
    readme: Option<&Path>,
    dest: &Path,
) -> Result<(), String> {
    let mut entries: Vec<(String, Vec<u8>)> = vec![(
        "modelDescription.xml".into(),
        (e.model_description)().into_bytes(),
    )];
    for (platform, binary) in binaries {
        entries.push((
            format!(
                "binaries/{}/{}{}",
                platform.folder, e.identifier, platform.suffix
            ),
            binary.clone(),
        ));
    }
    entries.push((
        "documentation/index.html".into(),
        (e.documentation_html)().into_bytes(),
    ));
    if let Some(path) = readme {
        let text = std::fs::read(path).map_err(|err| format!("{}: {err}", path.display()))?;
        entries.push(("documentation/README.md".into(), text));
    }
    let temporary = dest.with_extension("fmu.part");
    let file = std::fs::File::create(&temporary).map_err(|err| err.to_string())?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, bytes) in &entries {
        let mode = if name.starts_with("binaries/") {
            0o755
        } else {
            0o644
        };
        zip.start_file(name.as_str(), options.unix_permissions(mode))
            .map_err(|err| err.to_string())?;
        zip.write_all(bytes).map_err(|err| err.to_string())?;
    }
    zip.finish().map_err(|err| err.to_string())?;
    std::fs::rename(&temporary, dest).map_err(|err| err.to_string())
}
