//! The output folder of a command-line run, written so a reader can always tell a complete
//! run: every file goes into a fresh hidden staging folder beside the target, and only when
//! all of them (with `run.json`, last) are written and synced is the staging folder renamed
//! into place, replacing the previous run's folder as a whole. A failed or killed run leaves
//! the previous outputs untouched; its staging folder is removed on failure, and a staging
//! folder left by a killed process is removed by the next run into the same place.
//!
//! Time series are streamed during the run into one part file per variant in the staging
//! folder ([`PartFiles`]) and joined in project order at the end, so memory does not grow
//! with the simulated duration.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::analysis::SampleSink;
use crate::fsutil;
use crate::output::{self, TimeRows};
use crate::pipeline::{Job, ResultKind, Work};
use crate::project::Project;

/// Every file a run may write.
pub const OUTPUT_FILES: [&str; 9] = [
    "variants.csv",
    "fr_alg1.csv",
    "fr_alg2.csv",
    "indexes.csv",
    "tradeoff.csv",
    "bump.csv",
    "noise.csv",
    "summary.csv",
    "run.json",
];

/// A prepared output folder: checked, with its staging folder created.
pub struct OutDir {
    target: PathBuf,
    parent: PathBuf,
    name: String,
    staging: Option<tempfile::TempDir>,
}

impl OutDir {
    /// Check `target` before anything runs: a folder name (not `.`, `..` or empty), not an
    /// existing file, empty or holding only a previous run's files, in a place where the
    /// staging folder can be created. Errors say what to change.
    pub fn prepare(target: &Path) -> Result<OutDir, String> {
        let shown = target.display();
        if target.as_os_str().is_empty() {
            return Err("--out: the folder name is empty".into());
        }
        let Some(name) = target.file_name().map(|n| n.to_string_lossy().into_owned()) else {
            return Err(format!(
                "--out {shown}: give a folder by name (not `.`, `..` or a root), e.g. results"
            ));
        };
        if target.exists() {
            if !target.is_dir() {
                return Err(format!("--out {shown}: exists and is not a folder"));
            }
            let entries = std::fs::read_dir(target).map_err(|e| format!("--out {shown}: {e}"))?;
            for entry in entries.flatten() {
                let n = entry.file_name().to_string_lossy().into_owned();
                if !OUTPUT_FILES.contains(&n.as_str()) {
                    return Err(format!(
                        "--out {shown}: holds '{n}', which is not a file of a run; the folder \
                         is replaced as a whole, so give an empty or new folder"
                    ));
                }
            }
        }
        let parent = fsutil::parent_dir(target);
        std::fs::create_dir_all(&parent)
            .map_err(|e| format!("--out {shown}: cannot create {}: {e}", parent.display()))?;
        remove_stale(&parent, &name);
        let prefix = format!(".{name}.partial-{}-", std::process::id());
        let staging = fsutil::builder(&prefix, "", true)
            .tempdir_in(&parent)
            .map_err(|e| format!("--out {shown}: cannot write in {}: {e}", parent.display()))?;
        Ok(OutDir {
            target: target.to_path_buf(),
            parent,
            name,
            staging: Some(staging),
        })
    }

    /// The folder the files are written into until [`OutDir::commit`].
    pub fn staging(&self) -> &Path {
        self.staging
            .as_ref()
            .map(|s| s.path())
            .unwrap_or(&self.target)
    }

    /// Write one whole file into the staging folder.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<(), String> {
        let path = self.staging().join(name);
        fsutil::write_bytes_atomic(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Put the staging folder in place of the target (the previous run's folder is removed).
    pub fn commit(mut self) -> Result<(), String> {
        let Some(staging) = self.staging.take() else {
            return Ok(());
        };
        fsutil::sync_dir(staging.path());
        let staged = staging.keep();
        let result = self.swap_in(&staged);
        if result.is_err() {
            let _ = std::fs::remove_dir_all(&staged);
        }
        fsutil::sync_dir(&self.parent);
        result
    }

    fn swap_in(&self, staged: &Path) -> Result<(), String> {
        let shown = self.target.display();
        // Another run may put its folder in place between two steps: retry a few times.
        for attempt in 0..8 {
            let mut aside = None;
            if self.target.exists() {
                let old = self.parent.join(format!(
                    ".{}.old-{}-{attempt}",
                    self.name,
                    std::process::id()
                ));
                match std::fs::rename(&self.target, &old) {
                    Ok(()) => aside = Some(old),
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                    Err(e) => return Err(format!("{shown}: cannot replace it: {e}")),
                }
            }
            match std::fs::rename(staged, &self.target) {
                Ok(()) => {
                    if let Some(old) = aside {
                        let _ = std::fs::remove_dir_all(old);
                    }
                    return Ok(());
                }
                Err(e) => {
                    if let Some(old) = &aside {
                        let _ = std::fs::rename(old, &self.target);
                    }
                    if !self.target.exists() {
                        return Err(format!("{shown}: {e}"));
                    }
                }
            }
        }
        Err(format!("{shown}: another process keeps replacing it"))
    }
}

/// Remove staging and set-aside folders of `name` left in `parent` by processes that no
/// longer run (Linux: `/proc/PID`; elsewhere nothing is removed).
fn remove_stale(parent: &Path, name: &str) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let n = entry.file_name().to_string_lossy().into_owned();
        let rest = [".partial-", ".old-"]
            .iter()
            .find_map(|tag| n.strip_prefix(&format!(".{name}{tag}")));
        let Some(pid) = rest.and_then(|r| r.split('-').next()?.parse::<u32>().ok()) else {
            continue;
        };
        if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

/// One part file per (time test, variant) in the staging folder.
pub struct PartFiles {
    dir: PathBuf,
    variants: Vec<String>,
    kinds: Vec<ResultKind>,
}

fn kind_tag(kind: ResultKind) -> &'static str {
    match kind {
        ResultKind::Bump => "bump",
        _ => "noise",
    }
}

impl PartFiles {
    /// Part files in `dir` for the time tests in `kinds` (the files the run writes).
    pub fn new(dir: &Path, project: &Project, kinds: &[ResultKind]) -> PartFiles {
        PartFiles {
            dir: dir.to_path_buf(),
            variants: project.variants.iter().map(|v| v.name.clone()).collect(),
            kinds: kinds.to_vec(),
        }
    }

    fn path(&self, kind: ResultKind, index: usize) -> PathBuf {
        self.dir.join(format!(".{}-{index}.part", kind_tag(kind)))
    }

    /// The sink of a time-test job: its variant's rows, written as they are produced
    /// (`None` when its file is not written).
    pub fn sink_for(&self, job: &Job) -> Result<Option<Box<dyn SampleSink + Send>>, String> {
        let kind = match job.work {
            Work::Bump { .. } => ResultKind::Bump,
            _ => ResultKind::Noise,
        };
        if !self.kinds.contains(&kind) {
            return Ok(None);
        }
        let name = job.variant.as_deref().unwrap_or("");
        let index = self
            .variants
            .iter()
            .position(|v| v == name)
            .ok_or_else(|| format!("no variant named '{name}'"))?;
        let path = self.path(kind, index);
        let file = File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Some(Box::new(PartSink {
            rows: Some(TimeRows::new(BufWriter::with_capacity(1 << 16, file), name)),
            path,
        })))
    }

    /// Join the parts of `kind` in project order under one header into `dest`, removing
    /// them.
    pub fn join(&self, kind: ResultKind, dest: &Path) -> Result<(), String> {
        let err = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
        let mut out = File::create(dest).map_err(|e| err(dest, e))?;
        let header = output::time_csv_header();
        out.write_all(header.as_bytes()).map_err(|e| err(dest, e))?;
        for index in 0..self.variants.len() {
            let part = self.path(kind, index);
            let mut f = match File::open(&part) {
                Ok(f) => f,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
                Err(e) => return Err(err(&part, e)),
            };
            std::io::copy(&mut f, &mut out).map_err(|e| err(dest, e))?;
            let _ = std::fs::remove_file(&part);
        }
        out.sync_all().map_err(|e| err(dest, e))
    }
}

struct PartSink {
    rows: Option<TimeRows<BufWriter<File>>>,
    path: PathBuf,
}

impl SampleSink for PartSink {
    fn push(&mut self, p: &crate::sim::Sample) -> Result<(), String> {
        match self.rows.as_mut() {
            Some(r) => r
                .push(p)
                .map_err(|e| format!("{}: {e}", self.path.display())),
            None => Err(format!("{}: already finished", self.path.display())),
        }
    }

    fn finish(&mut self) -> Result<(), String> {
        let shown = self.path.display();
        let rows = self
            .rows
            .take()
            .ok_or_else(|| format!("{shown}: already finished"))?;
        let mut w = rows.into_inner().map_err(|e| format!("{shown}: {e}"))?;
        w.flush().map_err(|e| format!("{shown}: {e}"))
    }
}
