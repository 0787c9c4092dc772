//! Writing an `.fmu` (a zip): modelDescription.xml, binaries/linux64/<Id>.so, resources/,
//! documentation/index.html.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result, bail};
use fmi2_export::codegen;
use zip::write::SimpleFileOptions;

/// Packs one FMU. `resources` are (source, path under `resources/`) pairs: a directory is
/// copied recursively, a file is stored at that path. The archive is written to a temporary file and renamed, so a failed pack
/// never leaves a truncated `.fmu` behind.
pub fn pack_fmu(
    xml: &Path,
    library: &Path,
    resources: &[(PathBuf, PathBuf)],
    fmu: &Path,
) -> Result<()> {
    let model = codegen::parse_file(xml).map_err(|e| anyhow::anyhow!("{e}"))?;
    let id = &model.model_identifier;
    let expected = format!("{id}.xml");
    if xml.file_name().and_then(|f| f.to_str()) != Some(expected.as_str()) {
        bail!(
            "{}: modelIdentifier '{id}' does not match the file name",
            xml.display()
        );
    }
    let so = std::fs::read(library).with_context(|| format!("reading {}", library.display()))?;
    check_exports(library, &so)?;
    let out_dir = fmu.parent().context("FMU path has no parent directory")?;
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let partial = fmu.with_extension("fmu.partial");
    let written = write_archive(&partial, xml, id, &so, resources, &model);
    if let Err(e) = written {
        let _ = std::fs::remove_file(&partial);
        return Err(e);
    }
    std::fs::rename(&partial, fmu)
        .with_context(|| format!("renaming {} to {}", partial.display(), fmu.display()))?;
    Ok(())
}

fn write_archive(
    partial: &Path,
    xml: &Path,
    id: &str,
    so: &[u8],
    resources: &[(PathBuf, PathBuf)],
    model: &codegen::ModelDescription,
) -> Result<()> {
    let file = File::create(partial).with_context(|| format!("creating {}", partial.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);

    add_file(
        &mut zip,
        "modelDescription.xml",
        &std::fs::read(xml)?,
        options,
    )?;
    // The binary is stored, not deflated: every importer unpacks it before loading it, and
    // inflating the five binaries was most of a run's set-up (about 20 of 45 ms of CPU for the
    // dual scan), for 0.8 MB saved per FMU.
    add_file(
        &mut zip,
        &format!("binaries/linux64/{id}.so"),
        so,
        options
            .compression_method(zip::CompressionMethod::Stored)
            .unix_permissions(0o755),
    )?;
    zip.add_directory("resources/", options)?;
    for (source, under) in resources {
        if source.is_file() {
            let bytes =
                std::fs::read(source).with_context(|| format!("reading {}", source.display()))?;
            let name = Path::new("resources").join(under);
            add_file(
                &mut zip,
                &name.to_string_lossy().replace('\\', "/"),
                &bytes,
                options,
            )?;
            continue;
        }
        if !source.is_dir() {
            bail!("resource directory {} does not exist", source.display());
        }
        add_tree(
            &mut zip,
            source,
            &Path::new("resources").join(under),
            options,
        )?;
    }
    let html = crate::docs::index_html(model);
    add_file(
        &mut zip,
        "documentation/index.html",
        html.as_bytes(),
        options,
    )?;
    zip.finish().context("finishing the zip archive")?;
    Ok(())
}

/// Refuses a library that lacks any FMI 2.0 CS function name (e.g. a crate that forgot
/// `export_fmi2!`): the names must appear in its dynamic symbol table.
fn check_exports(library: &Path, bytes: &[u8]) -> Result<()> {
    let missing: Vec<&str> = fmi2_export::types::C_PROTOTYPES
        .iter()
        .map(|p| p.0)
        .filter(|name| {
            let mut needle = name.as_bytes().to_vec();
            needle.push(0);
            !bytes.windows(needle.len()).any(|w| w == needle)
        })
        .collect();
    if missing.len() == fmi2_export::types::C_PROTOTYPES.len() {
        bail!(
            "{} exports none of the FMI 2.0 functions (did the crate invoke fmi2_export::export_fmi2!?)",
            library.display()
        );
    }
    if !missing.is_empty() {
        bail!(
            "{} does not export {} (did the crate invoke fmi2_export::export_fmi2!?)",
            library.display(),
            missing.join(", ")
        );
    }
    Ok(())
}

fn add_file(
    zip: &mut zip::ZipWriter<File>,
    name: &str,
    bytes: &[u8],
    options: SimpleFileOptions,
) -> Result<()> {
    zip.start_file(name, options)
        .with_context(|| format!("adding {name}"))?;
    zip.write_all(bytes)
        .with_context(|| format!("writing {name}"))?;
    Ok(())
}

/// Adds every file below `dir` under `prefix`, in sorted order (reproducible archives).
fn add_tree(
    zip: &mut zip::ZipWriter<File>,
    dir: &Path,
    prefix: &Path,
    options: SimpleFileOptions,
) -> Result<()> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .collect::<std::io::Result<_>>()?;
    entries.sort_by_key(|e| e.file_name());
    for entry in entries {
        let path = entry.path();
        let name = prefix.join(entry.file_name());
        let zip_name = name.to_string_lossy().replace('\\', "/");
        if path.is_dir() {
            zip.add_directory(format!("{zip_name}/"), options)?;
            add_tree(zip, &path, &name, options)?;
        } else {
            let bytes =
                std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
            add_file(zip, &zip_name, &bytes, options)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    fn test_block_xml() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../fmus/fmi2/tests/test-block/modelDescriptions/Fmi2TestBlock.xml")
    }

    /// A file holding every FMI function name, as a real library's symbol table would.
    fn fake_library(dir: &Path) -> PathBuf {
        let lib = dir.join("libx.so");
        let mut fake = b"\x7fELF fake\0".to_vec();
        for (name, _, _) in fmi2_export::types::C_PROTOTYPES {
            fake.extend_from_slice(name.as_bytes());
            fake.push(0);
        }
        std::fs::write(&lib, fake).unwrap();
        lib
    }

    #[test]
    fn packs_the_standard_layout() {
        let dir = tempfile::tempdir().unwrap();
        let lib = fake_library(dir.path());
        let res = dir.path().join("res");
        std::fs::create_dir_all(res.join("sub")).unwrap();
        std::fs::write(res.join("sub/a.urdf"), b"<robot/>").unwrap();
        let fmu = dir.path().join("out/Fmi2TestBlock.fmu");
        pack_fmu(
            &test_block_xml(),
            &lib,
            &[(res, PathBuf::from("robots"))],
            &fmu,
        )
        .unwrap();

        let mut archive = zip::ZipArchive::new(File::open(&fmu).unwrap()).unwrap();
        let names: Vec<String> = archive
            .file_names()
            .map(|n| n.unwrap().into_owned())
            .collect();
        for wanted in [
            "modelDescription.xml",
            "binaries/linux64/Fmi2TestBlock.so",
            "resources/robots/sub/a.urdf",
            "documentation/index.html",
        ] {
            assert!(
                names.iter().any(|n| n == wanted),
                "{wanted} missing in {names:?}"
            );
        }
        let mut html = String::new();
        archive
            .by_name("documentation/index.html")
            .unwrap()
            .read_to_string(&mut html)
            .unwrap();
        assert!(
            html.contains("<td>u[1]</td>") && html.contains("<td>m.s</td>"),
            "{html}"
        );
        assert!(!dir.path().join("out/Fmi2TestBlock.fmu.partial").exists());
        // The binary is stored (nothing to inflate when a run unpacks it), the text deflated.
        let method = |archive: &mut zip::ZipArchive<File>, name: &str| {
            archive.by_name(name).unwrap().compression()
        };
        assert_eq!(
            method(&mut archive, "binaries/linux64/Fmi2TestBlock.so"),
            zip::CompressionMethod::Stored
        );
        assert_eq!(
            method(&mut archive, "modelDescription.xml"),
            zip::CompressionMethod::Deflated
        );
    }

    #[test]
    fn packs_a_single_file_resource_at_its_path() {
        let dir = tempfile::tempdir().unwrap();
        let lib = fake_library(dir.path());
        let scan = dir.path().join("scan.toml");
        std::fs::write(&scan, b"[[phase]]\n").unwrap();
        let fmu = dir.path().join("Fmi2TestBlock.fmu");
        pack_fmu(
            &test_block_xml(),
            &lib,
            &[(scan, PathBuf::from("scenarios/x.toml"))],
            &fmu,
        )
        .unwrap();
        let mut archive = zip::ZipArchive::new(File::open(&fmu).unwrap()).unwrap();
        let mut text = String::new();
        archive
            .by_name("resources/scenarios/x.toml")
            .unwrap()
            .read_to_string(&mut text)
            .unwrap();
        assert_eq!(text, "[[phase]]\n");
    }

    #[test]
    fn refuses_a_library_without_the_fmi_functions() {
        let dir = tempfile::tempdir().unwrap();
        let lib = dir.path().join("libx.so");
        std::fs::write(&lib, b"\x7fELF fmi2DoStep\0").unwrap();
        let err = pack_fmu(
            &test_block_xml(),
            &lib,
            &[],
            &dir.path().join("Fmi2TestBlock.fmu"),
        )
        .unwrap_err();
        assert!(err.to_string().contains("fmi2Instantiate"), "{err}");
    }

    #[test]
    fn refuses_a_missing_resource_directory() {
        let dir = tempfile::tempdir().unwrap();
        let lib = fake_library(dir.path());
        let err = pack_fmu(
            &test_block_xml(),
            &lib,
            &[(dir.path().join("nope"), PathBuf::new())],
            &dir.path().join("Fmi2TestBlock.fmu"),
        )
        .unwrap_err();
        assert!(err.to_string().contains("does not exist"), "{err}");
        assert!(!dir.path().join("Fmi2TestBlock.fmu.partial").exists());
        assert!(!dir.path().join("Fmi2TestBlock.fmu").exists());
    }
}
