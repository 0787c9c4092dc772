//! FMU import: inspection of the archive, safe extraction, modelDescription, library loading.

pub mod fmi2;
pub mod instance;
pub mod library;
pub mod logger;
pub mod model_description;
pub mod proxy;

pub use instance::FmuInstance;
pub use model_description::{Causality, ModelDescription, ScalarVariable, Variability};

use crate::archive;
use crate::error::{Location, Problem};
use library::Fmi2Library;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// The platform folder under `binaries/` this build loads.
pub const PLATFORM: &str = "linux64";
const MAX_MODEL_DESCRIPTION_BYTES: u64 = 64 << 20;

/// Where a modelDescription inside an FMU is reported in messages.
fn md_label(fmu: &Path) -> PathBuf {
    fmu.join("modelDescription.xml")
}

fn binary_entry(model_identifier: &str) -> String {
    format!("binaries/{PLATFORM}/{model_identifier}.so")
}

/// Reads and checks an FMU without extracting it: modelDescription, FMI 2.0, Co-Simulation and a
/// binary for this platform. Used by `check` and before loading.
pub fn inspect(fmu: &Path) -> Result<ModelDescription, Vec<Problem>> {
    let here = || Some(Location::file(fmu));
    if !fmu.is_file() {
        return Err(vec![Problem::new(here(), "FMU file not found")]);
    }
    let text = archive::read_text_entry(fmu, "modelDescription.xml", MAX_MODEL_DESCRIPTION_BYTES)
        .map_err(|m| vec![Problem::new(here(), m)])?
        .ok_or_else(|| vec![Problem::new(here(), "the FMU has no modelDescription.xml")])?;
    let md = model_description::parse_model_description(&text, &md_label(fmu))?;
    let entries = archive::entry_names(fmu).map_err(|m| vec![Problem::new(here(), m)])?;
    check_capabilities(fmu, &md, |name| entries.iter().any(|e| e == name))?;
    Ok(md)
}

fn check_capabilities(
    fmu: &Path,
    md: &ModelDescription,
    has_entry: impl Fn(&str) -> bool,
) -> Result<(), Vec<Problem>> {
    let here = || Some(Location::file(fmu));
    let mut problems = Vec::new();
    if md.fmi_version != "2.0" {
        problems.push(Problem::new(
            here(),
            format!(
                "fmiVersion is \"{}\"; only FMI 2.0 is supported",
                md.fmi_version
            ),
        ));
    }
    match &md.co_simulation {
        None => problems.push(Problem::new(
            here(),
            "the FMU does not support Co-Simulation (no <CoSimulation> element)",
        )),
        Some(cs) => {
            let binary = binary_entry(&cs.model_identifier);
            if !has_entry(&binary) {
                problems.push(Problem::new(
                    here(),
                    format!("no binary for this platform: {binary} is missing"),
                ));
            }
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems)
    }
}

/// An FMU extracted to its own temporary folder with its library loaded. One `LoadedFmu` may
/// create several instances (one per SSP component using it).
pub struct LoadedFmu {
    pub path: PathBuf,
    pub model_description: ModelDescription,
    library: Rc<Fmi2Library>,
    resource_uri: String,
    // Last: removed after the library is unloaded.
    _folder: tempfile::TempDir,
}

/// An FMU checked and extracted to its own temporary folder, its library not loaded yet. `Send`,
/// so several FMUs can be extracted in parallel.
pub struct ExtractedFmu {
    path: PathBuf,
    model_description: ModelDescription,
    folder: tempfile::TempDir,
}

/// Most threads [`LoadedFmu::load_all`] extracts with (each inflates one FMU at a time).
pub const MAX_EXTRACTION_THREADS: usize = 8;

impl ExtractedFmu {
    /// Reads and checks `fmu` ([`inspect`]) and unpacks it into a new temporary folder.
    pub fn extract(fmu: &Path) -> Result<Self, Vec<Problem>> {
        let here = || Some(Location::file(fmu));
        let model_description = inspect(fmu)?;
        let folder = tempfile::Builder::new()
            .prefix("orchestrator-fmu-")
            .tempdir()
            .map_err(|e| {
                vec![Problem::new(
                    here(),
                    format!("cannot create a temporary folder: {e}"),
                )]
            })?;
        archive::extract(fmu, folder.path(), archive::Limits::default()).map_err(|m| {
            // A write error (a full or read-only temporary folder) is not the archive's fault.
            let message = if m.starts_with("cannot write") || m.starts_with("cannot create") {
                format!(
                    "cannot extract the FMU to the temporary folder {} (TMPDIR): {m}",
                    std::env::temp_dir().display()
                )
            } else {
                format!("unsafe or unreadable FMU archive: {m}")
            };
            vec![Problem::new(here(), message)]
        })?;
        Ok(Self {
            path: fmu.to_path_buf(),
            model_description,
            folder,
        })
    }

    /// Loads the extracted library and checks its version.
    pub fn load_library(self) -> Result<LoadedFmu, Vec<Problem>> {
        let here = || Some(Location::file(&self.path));
        let id = &self
            .model_description
            .co_simulation
            .as_ref()
            .expect("inspect checked CoSimulation")
            .model_identifier;
        let library_path = self.folder.path().join(binary_entry(id));
        let library =
            Fmi2Library::load(&library_path).map_err(|m| vec![Problem::new(here(), m)])?;
        let version = library.version();
        if version != "2.0" {
            return Err(vec![Problem::new(
                here(),
                format!("fmi2GetVersion returned \"{version}\", expected \"2.0\""),
            )]);
        }
        let resource_uri = file_uri(&self.folder.path().join("resources"));
        Ok(LoadedFmu {
            path: self.path,
            model_description: self.model_description,
            library: Rc::new(library),
            resource_uri,
            _folder: self.folder,
        })
    }
}

impl LoadedFmu {
    pub fn load(fmu: &Path) -> Result<Self, Vec<Problem>> {
        ExtractedFmu::extract(fmu)?.load_library()
    }

    /// [`LoadedFmu::load`] of every file, in order: each is unpacked once (its instances share
    /// the folder), the unpacking spread over up to [`MAX_EXTRACTION_THREADS`] threads (the
    /// inflating is most of a run's set-up), the libraries then loaded on this thread.
    pub fn load_all(fmus: &[PathBuf]) -> Vec<Result<Self, Vec<Problem>>> {
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .clamp(1, MAX_EXTRACTION_THREADS)
            .min(fmus.len());
        let extracted: Vec<Result<ExtractedFmu, Vec<Problem>>> = if threads <= 1 {
            fmus.iter().map(|f| ExtractedFmu::extract(f)).collect()
        } else {
            let next = std::sync::atomic::AtomicUsize::new(0);
            let mut slots: Vec<Option<Result<ExtractedFmu, Vec<Problem>>>> =
                (0..fmus.len()).map(|_| None).collect();
            std::thread::scope(|scope| {
                let workers: Vec<_> = (0..threads)
                    .map(|_| {
                        scope.spawn(|| {
                            let mut done = Vec::new();
                            loop {
                                let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                                let Some(fmu) = fmus.get(k) else { break };
                                done.push((k, ExtractedFmu::extract(fmu)));
                            }
                            done
                        })
                    })
                    .collect();
                for worker in workers {
                    // A panicking extraction is a bug; re-raise it here rather than lose an FMU.
                    let done = worker
                        .join()
                        .unwrap_or_else(|p| std::panic::resume_unwind(p));
                    for (k, result) in done {
                        slots[k] = Some(result);
                    }
                }
            });
            slots
                .into_iter()
                .map(|s| s.expect("every index was taken by one worker"))
                .collect()
        };
        extracted
            .into_iter()
            .map(|e| e.and_then(ExtractedFmu::load_library))
            .collect()
    }

    /// The extracted FMU's `resources/` folder (what fmuResourceLocation points to).
    pub fn resources_dir(&self) -> PathBuf {
        self._folder.path().join("resources")
    }

    pub fn instantiate(
        &self,
        instance_name: &str,
        logging_on: bool,
    ) -> Result<FmuInstance, String> {
        FmuInstance::instantiate(
            self.library.clone(),
            instance_name,
            &self.model_description.guid,
            &self.resource_uri,
            logging_on,
        )
    }
}

/// `file:///…` URI of an absolute path, percent-encoding everything but unreserved characters.
pub fn file_uri(path: &Path) -> String {
    let mut uri = String::from("file://");
    for b in path.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}
