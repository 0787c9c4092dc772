//! Writing an example as a self-contained SSP 1.0 archive (`<name>.ssp`, a zip).
//!
//! The archive holds every file of the example folder (SystemStructure.ssd, its .ssv files, the
//! scenario files, a README) at the same relative path, and each FMU at the path its component's
//! `source` attribute names (e.g. `resources/RobotPlant.fmu`). An FMU the example folder holds
//! at that path is packed as it is; otherwise the file of that name in the FMU directory (the
//! output of `cargo xtask fmus`) is packed there. This is the rule the orchestrator applies to an
//! example folder with `--fmu-dir`, so the folder and the archive run the same FMUs.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Write;
use std::path::{Component, Path, PathBuf};

use anyhow::{Context as _, Result, bail};
use zip::write::SimpleFileOptions;

/// The SSD file name SSP 1.0 requires at the archive's root.
pub const SSD_FILE_NAME: &str = "SystemStructure.ssd";
const SSD_NAMESPACE: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
/// Bounds on what one example folder may hold, so a stray large tree is refused, not packed.
const MAX_FOLDER_FILES: usize = 1_000;
const MAX_FOLDER_DEPTH: usize = 8;

/// One `source` attribute of the SSD.
#[derive(Debug, Clone, PartialEq)]
pub struct SourceRef {
    /// The attribute's value, a relative path inside the archive.
    pub path: String,
    /// Line of the element in the SSD, for messages.
    pub line: u32,
    /// `ssd:Component` (an FMU) or another element (a .ssv, .ssm, ...).
    pub is_component: bool,
}

/// Every `source` attribute of the SSD elements (components, parameter bindings and mappings),
/// each checked to be a relative path that stays inside the archive.
pub fn ssd_sources(ssd: &Path) -> Result<Vec<SourceRef>> {
    let text =
        std::fs::read_to_string(ssd).with_context(|| format!("reading {}", ssd.display()))?;
    let doc = roxmltree::Document::parse(&text)
        .map_err(|e| anyhow::anyhow!("{}: not well-formed XML: {e}", ssd.display()))?;
    let mut sources = Vec::new();
    for node in doc.descendants().filter(|n| n.is_element()) {
        let Some(value) = node.attribute("source") else {
            continue;
        };
        if node.tag_name().namespace() != Some(SSD_NAMESPACE) {
            continue;
        }
        let line = doc.text_pos_at(node.range().start).row;
        let element = node.tag_name().name();
        check_relative(value).map_err(|why| {
            anyhow::anyhow!(
                "{}:{line}: ssd:{element} source=\"{value}\" {why}: a portable .ssp names its files relative to the SSD",
                ssd.display()
            )
        })?;
        sources.push(SourceRef {
            path: value.to_owned(),
            line,
            is_component: element == "Component",
        });
    }
    Ok(sources)
}

/// A URI reference an archive can hold: relative, no scheme, no `..`, no fragment or query.
fn check_relative(value: &str) -> std::result::Result<(), &'static str> {
    if value.is_empty() {
        return Err("is empty");
    }
    if value.contains(':') {
        return Err("is an absolute URI");
    }
    if value.contains(['?', '#', '\\']) {
        return Err("has a query, fragment or backslash");
    }
    let path = Path::new(value);
    if path.is_absolute() {
        return Err("is an absolute path");
    }
    if path
        .components()
        .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
    {
        return Err("leaves the SSD's folder ('..')");
    }
    Ok(())
}

/// A path inside the archive, `/`-separated and without `./`.
fn archive_name(path: &Path) -> String {
    path.components()
        .filter_map(|c| match c {
            Component::Normal(s) => Some(s.to_string_lossy().into_owned()),
            _ => None,
        })
        .collect::<Vec<_>>()
        .join("/")
}

/// What goes into one example's archive: archive name -> file on disk.
pub fn plan(folder: &Path, fmu_dirs: &[PathBuf]) -> Result<BTreeMap<String, PathBuf>> {
    let ssd = folder.join(SSD_FILE_NAME);
    if !ssd.is_file() {
        bail!("{}: no {SSD_FILE_NAME}", folder.display());
    }
    let mut entries = BTreeMap::new();
    let mut count = 0;
    collect_folder(folder, folder, 0, &mut count, &mut entries)?;
    for source in ssd_sources(&ssd)? {
        let name = archive_name(Path::new(&source.path));
        if entries.contains_key(&name) {
            continue;
        }
        let found = if source.is_component {
            Path::new(&source.path)
                .file_name()
                .and_then(|file| fmu_dirs.iter().map(|d| d.join(file)).find(|p| p.is_file()))
        } else {
            None
        };
        let Some(found) = found else {
            let looked = if source.is_component {
                format!(
                    " nor in {}",
                    fmu_dirs
                        .iter()
                        .map(|d| d.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            } else {
                String::new()
            };
            bail!(
                "{}:{}: source \"{}\" is not in {}{looked}",
                ssd.display(),
                source.line,
                source.path,
                folder.display()
            );
        };
        entries.insert(name, found);
    }
    Ok(entries)
}

/// Every regular, non-hidden file below `dir`, keyed by its path relative to `root`.
fn collect_folder(
    root: &Path,
    dir: &Path,
    depth: usize,
    count: &mut usize,
    entries: &mut BTreeMap<String, PathBuf>,
) -> Result<()> {
    if depth > MAX_FOLDER_DEPTH {
        bail!(
            "{}: folders nested deeper than {MAX_FOLDER_DEPTH} levels",
            dir.display()
        );
    }
    for entry in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let entry = entry?;
        if entry.file_name().to_string_lossy().starts_with('.') {
            continue;
        }
        let path = entry.path();
        let kind = entry.file_type()?;
        if kind.is_dir() {
            collect_folder(root, &path, depth + 1, count, entries)?;
        } else if kind.is_file() {
            *count += 1;
            if *count > MAX_FOLDER_FILES {
                bail!("{}: more than {MAX_FOLDER_FILES} files", root.display());
            }
            let relative = path.strip_prefix(root).unwrap_or(&path);
            entries.insert(archive_name(relative), path);
        }
        // Symbolic links are left out: an archive entry is a copy, never a link.
    }
    Ok(())
}

/// Writes `ssp` from the planned entries (via a `.partial` file renamed at the end, so a failed
/// pack never leaves a truncated archive). FMUs are stored (they are zips already), text
/// deflated; entries are in sorted order with the zip format's fixed default time, so the same
/// inputs give the same bytes.
pub fn write_ssp(entries: &BTreeMap<String, PathBuf>, ssp: &Path) -> Result<()> {
    write_ssp_with(entries, &BTreeMap::new(), ssp)
}

/// [`write_ssp`] with some entries given as bytes instead of files (`texts` wins over `entries`
/// for the same name): the flat SSD of an example.
pub fn write_ssp_with(
    entries: &BTreeMap<String, PathBuf>,
    texts: &BTreeMap<String, Vec<u8>>,
    ssp: &Path,
) -> Result<()> {
    let out_dir = ssp.parent().context("SSP path has no parent directory")?;
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let partial = ssp.with_extension("ssp.partial");
    let written = write_entries(entries, texts, &partial);
    if let Err(e) = written {
        let _ = std::fs::remove_file(&partial);
        return Err(e);
    }
    std::fs::rename(&partial, ssp)
        .with_context(|| format!("renaming {} to {}", partial.display(), ssp.display()))
}

fn write_entries(
    entries: &BTreeMap<String, PathBuf>,
    texts: &BTreeMap<String, Vec<u8>>,
    partial: &Path,
) -> Result<()> {
    let file = File::create(partial).with_context(|| format!("creating {}", partial.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let text = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let stored = text.compression_method(zip::CompressionMethod::Stored);
    let names: std::collections::BTreeSet<&String> = entries.keys().chain(texts.keys()).collect();
    for name in names {
        let bytes = match (texts.get(name), entries.get(name)) {
            (Some(text), _) => text.clone(),
            (None, Some(path)) => {
                std::fs::read(path).with_context(|| format!("reading {}", path.display()))?
            }
            (None, None) => unreachable!("a name of one of the maps"),
        };
        let options = if name.ends_with(".fmu") || name.ends_with(".ssp") {
            stored
        } else {
            text
        };
        zip.start_file(name.as_str(), options)
            .with_context(|| format!("adding {name}"))?;
        zip.write_all(&bytes)
            .with_context(|| format!("writing {name}"))?;
    }
    zip.finish().context("finishing the zip archive")?;
    Ok(())
}

/// The example folders under `examples_dir` (those holding a SystemStructure.ssd), sorted.
pub fn example_names(examples_dir: &Path) -> Result<Vec<String>> {
    let mut names: Vec<String> = std::fs::read_dir(examples_dir)
        .with_context(|| format!("reading {}", examples_dir.display()))?
        .filter_map(|e| e.ok())
        .filter(|e| e.path().join(SSD_FILE_NAME).is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    Ok(names)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    const SSD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="s">
  <ssd:System name="s">
    <ssd:ParameterBindings><ssd:ParameterBinding source="p.ssv"/></ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="a" source="resources/A.fmu"/>
      <ssd:Component name="b" source="./resources/B.fmu"/>
    </ssd:Elements>
  </ssd:System>
</ssd:SystemStructureDescription>
"#;

    fn example(dir: &Path, ssd: &str) -> PathBuf {
        let folder = dir.join("ex");
        std::fs::create_dir_all(folder.join("resources")).unwrap();
        std::fs::write(folder.join(SSD_FILE_NAME), ssd).unwrap();
        std::fs::write(folder.join("p.ssv"), "<ssv/>").unwrap();
        std::fs::write(folder.join("scan.toml"), "phases = []").unwrap();
        std::fs::write(folder.join(".hidden"), "x").unwrap();
        // B comes with the example; A from the FMU directory.
        std::fs::write(folder.join("resources/B.fmu"), "own B").unwrap();
        folder
    }

    #[test]
    fn packs_the_folder_and_the_fmus_at_their_sources() {
        let dir = tempfile::tempdir().unwrap();
        let folder = example(dir.path(), SSD);
        let fmus = dir.path().join("fmus");
        std::fs::create_dir(&fmus).unwrap();
        std::fs::write(fmus.join("A.fmu"), "built A").unwrap();
        std::fs::write(fmus.join("B.fmu"), "built B").unwrap();
        let entries = plan(&folder, &[fmus]).unwrap();
        let names: Vec<&str> = entries.keys().map(String::as_str).collect();
        assert_eq!(
            names,
            [
                "SystemStructure.ssd",
                "p.ssv",
                "resources/A.fmu",
                "resources/B.fmu",
                "scan.toml"
            ]
        );
        let ssp = dir.path().join("out/ex.ssp");
        write_ssp(&entries, &ssp).unwrap();
        let mut archive = zip::ZipArchive::new(File::open(&ssp).unwrap()).unwrap();
        let mut read = |name: &str| {
            let mut s = String::new();
            archive
                .by_name(name)
                .unwrap()
                .read_to_string(&mut s)
                .unwrap();
            s
        };
        assert_eq!(read("resources/A.fmu"), "built A");
        assert_eq!(
            read("resources/B.fmu"),
            "own B",
            "the folder's own FMU wins"
        );
        assert_eq!(read("SystemStructure.ssd"), SSD);
        assert!(!dir.path().join("out/ex.ssp.partial").exists());
    }

    #[test]
    fn names_the_line_of_a_missing_fmu() {
        let dir = tempfile::tempdir().unwrap();
        let folder = example(dir.path(), SSD);
        let err = plan(&folder, &[dir.path().join("nofmus")]).unwrap_err();
        let message = err.to_string();
        assert!(
            message.contains("SystemStructure.ssd:6:") && message.contains("resources/A.fmu"),
            "{message}"
        );
    }

    #[test]
    fn refuses_sources_outside_the_archive() {
        for bad in [
            "/abs/A.fmu",
            "../A.fmu",
            "file:///elsewhere/A.fmu",
            "resources/../../A.fmu",
        ] {
            let dir = tempfile::tempdir().unwrap();
            let folder = example(dir.path(), &SSD.replace("resources/A.fmu", bad));
            let err = plan(&folder, &[]).unwrap_err().to_string();
            assert!(
                err.contains(":6:") && err.contains(bad) && err.contains("relative"),
                "{bad}: {err}"
            );
        }
    }

    #[test]
    fn lists_the_examples() {
        let dir = tempfile::tempdir().unwrap();
        example(dir.path(), SSD);
        std::fs::create_dir(dir.path().join("not_an_example")).unwrap();
        assert_eq!(example_names(dir.path()).unwrap(), ["ex"]);
    }
}
