//! The output folder of a command-line run, written so a reader can always tell a complete
//! run: every file goes into a fresh hidden staging folder beside the target, and only when
//! all of them (with `run.json`, last) are written and synced is the staging folder renamed
//! into place, replacing the previous run's folder as a whole. A failed or killed run leaves
//! the previous outputs untouched; its staging folder is removed on failure, and a staging
//! folder left by a killed process is removed by the next run into the same place.
//!
//! Time series are streamed during the run into one part file per result in the staging
//! folder ([`PartFiles`]) and joined in project order, so memory does not grow with the
//! simulated duration.

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

use suspension_engine::analysis::SampleSink;
use suspension_engine::fsutil;
use suspension_engine::output::{self, TimeRows, is_iso_index};
use suspension_engine::pipeline::{self, Job, ResultKey, ResultKind, Work};
use suspension_engine::project::Project;

/// Whether a run may have written a file of this name: one of `output::FILES`, the
/// time series `iso_<i>.csv` of ISO test `i` (`i` as the run writes it: no leading zero,
/// below the most ISO tests a project may have), or a part file a shard keeps
/// ([`PartFiles::part_name`]).
pub fn is_output_file(name: &str) -> bool {
    output::file(name).is_some_and(|f| f.name == name)
        || name
            .strip_prefix("iso_")
            .and_then(|r| r.strip_suffix(".csv"))
            .is_some_and(is_iso_index)
        || is_part_name(name)
}

/// `.bump-<16 hex digits>.part`, `.noise-…` or `.iso<i>-…`.
fn is_part_name(name: &str) -> bool {
    let Some((tag, hash)) = name
        .strip_prefix('.')
        .and_then(|n| n.strip_suffix(".part"))
        .and_then(|n| n.split_once('-'))
    else {
        return false;
    };
    let tag_ok =
        tag == "bump" || tag == "noise" || tag.strip_prefix("iso").is_some_and(is_iso_index);
    tag_ok && hash.len() == 16 && hash.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f'))
}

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
        if let Ok(meta) = std::fs::symlink_metadata(target) {
            // The folder is replaced by renaming: a link would be replaced, not followed.
            if meta.file_type().is_symlink() {
                return Err(format!(
                    "--out {shown}: is a symbolic link; give the folder it points to"
                ));
            }
            if !meta.is_dir() {
                return Err(format!("--out {shown}: exists and is not a folder"));
            }
            let entries = std::fs::read_dir(target).map_err(|e| format!("--out {shown}: {e}"))?;
            for entry in entries.flatten() {
                let n = entry.file_name().to_string_lossy().into_owned();
                if !is_output_file(&n) {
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
        // Linux: one atomic exchange of the two folders, so the target always holds a
        // complete set; the previous set is then at the staging name and removed.
        #[cfg(target_os = "linux")]
        if self.target.is_dir() && exchange(staged, &self.target).is_ok() {
            let _ = std::fs::remove_dir_all(staged);
            return Ok(());
        }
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

/// Swap two folders atomically (`renameat2` with `RENAME_EXCHANGE`).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| {
        CString::new(p.as_os_str().as_bytes()).map_err(|_| std::io::Error::other("NUL in path"))
    };
    let (a, b) = (c(a)?, c(b)?);
    // SAFETY: both are valid NUL-terminated paths that live across the call.
    let r = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            a.as_ptr(),
            libc::AT_FDCWD,
            b.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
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

/// One part file per time-test result in the staging folder. Variants whose time test has
/// the same inputs share one job and so one part; its rows carry the name of the first of
/// them (its owner), and the join copies the part whole for the owner and renames the rows
/// for the others.
pub struct PartFiles {
    dir: PathBuf,
    /// Name of each variant and the key of its result of each kind in `kinds` (`None`:
    /// the variant has none).
    variants: Vec<(String, Vec<Option<ResultKey>>)>,
    kinds: Vec<ResultKind>,
    /// Parts read from another folder than `dir` (a merge reads its shards' parts, and
    /// leaves them in place).
    sources: HashMap<ResultKey, PathBuf>,
}

fn kind_tag(kind: ResultKind) -> String {
    match kind {
        ResultKind::Bump => "bump".into(),
        ResultKind::Iso(j) => format!("iso{j}"),
        _ => "noise".into(),
    }
}

impl PartFiles {
    /// Part files in `dir` for the time tests in `kinds` (the files the run writes).
    pub fn new(dir: &Path, project: &Project, kinds: &[ResultKind]) -> PartFiles {
        let variants = project
            .variants
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let keys = kinds
                    .iter()
                    .map(|&k| pipeline::variant_key(project, i, k))
                    .collect();
                (v.name.clone(), keys)
            })
            .collect();
        PartFiles {
            dir: dir.to_path_buf(),
            variants,
            kinds: kinds.to_vec(),
            sources: HashMap::new(),
        }
    }

    /// The name of the part file of `key`.
    pub fn part_name(key: ResultKey) -> String {
        format!(".{}-{:016x}.part", kind_tag(key.kind), key.hash)
    }

    /// Whether the rows of `key` are written to a part: a project variant's result of a
    /// kind the run writes.
    pub fn has_part(&self, key: ResultKey) -> bool {
        // Only the project's variants have rows in the files (a study point's random road
        // gives its indexes, not a time series).
        self.kinds.contains(&key.kind)
            && self
                .variants
                .iter()
                .any(|(_, keys)| keys.contains(&Some(key)))
    }

    /// Join the part of `key` from `dir` instead of this folder (it is left there).
    pub fn read_from(&mut self, key: ResultKey, dir: &Path) {
        self.sources.insert(key, dir.to_path_buf());
    }

    fn path(&self, key: ResultKey) -> PathBuf {
        self.sources
            .get(&key)
            .unwrap_or(&self.dir)
            .join(Self::part_name(key))
    }

    /// The sink of a time-test job: its result's rows, written as they are produced
    /// (`None` when its file is not written).
    pub fn sink_for(&self, job: &Job) -> Result<Option<Box<dyn SampleSink + Send>>, String> {
        if !matches!(
            job.work,
            Work::Bump { .. } | Work::Noise { .. } | Work::Iso { .. }
        ) || !self.has_part(job.key)
        {
            return Ok(None);
        }
        let path = self.path(job.key);
        let owner = self.owner(job.key).unwrap_or_default();
        let file = File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Some(Box::new(PartSink {
            rows: Some(TimeRows::new(
                BufWriter::with_capacity(1 << 16, file),
                owner,
            )),
            path,
        })))
    }

    /// The variant whose name a part's rows carry: the first in the project with the
    /// result `key`.
    fn owner(&self, key: ResultKey) -> Option<&str> {
        let slot = self.kinds.iter().position(|k| *k == key.kind)?;
        self.variants
            .iter()
            .find(|(_, keys)| keys.get(slot).copied().flatten() == Some(key))
            .map(|(name, _)| name.as_str())
    }

    /// Join the rows of `kind` in project order under one header into `dest`: each
    /// variant's rows from its result's part, copied whole when they carry its name (the
    /// part's owner), else with the owner's name replaced by the variant's.
    pub fn join(&self, kind: ResultKind, dest: &Path) -> Result<(), String> {
        let err = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
        let mut out = File::create(dest).map_err(|e| err(dest, e))?;
        out.write_all(output::time_csv_header().as_bytes())
            .map_err(|e| err(dest, e))?;
        let slot = self.kinds.iter().position(|k| *k == kind);
        let key_of = |keys: &[Option<ResultKey>]| slot.and_then(|i| keys.get(i).copied().flatten());
        for (name, keys) in &self.variants {
            let Some(key) = key_of(keys) else {
                return Err(format!(
                    "{}: variant '{name}' has no {} result",
                    dest.display(),
                    kind_tag(kind)
                ));
            };
            let part = self.path(key);
            let mut f = File::open(&part).map_err(|e| {
                format!(
                    "{}: the rows of variant '{name}' are missing: {e}",
                    dest.display()
                )
            })?;
            let owner = self.owner(key).unwrap_or_default();
            if owner == name {
                // The kernel copies the bytes (`copy_file_range` on Linux).
                std::io::copy(&mut f, &mut out).map_err(|e| err(dest, e))?;
            } else {
                renamed_rows(f, &part, owner, name, &mut out, dest)?;
            }
            start_writeback(&out);
        }
        out.sync_all().map_err(|e| err(dest, e))?;
        // The parts are not outputs: none is left in the folder put in place.
        for (_, keys) in &self.variants {
            if let Some(key) = key_of(keys).filter(|k| !self.sources.contains_key(k)) {
                let _ = std::fs::remove_file(self.path(key));
            }
        }
        Ok(())
    }
}

/// Start writing what `f` holds to the disk without waiting for it (Linux), so the sync
/// at the end of a long file waits only for its last part.
fn start_writeback(f: &File) {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        // SAFETY: a valid open descriptor; the call only schedules writes of its pages.
        unsafe {
            libc::sync_file_range(f.as_raw_fd(), 0, 0, libc::SYNC_FILE_RANGE_WRITE);
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = f;
}

/// The rows of `part`, which start with `owner`'s cell, into `out` with `name`'s instead.
fn renamed_rows(
    f: File,
    part: &Path,
    owner: &str,
    name: &str,
    out: &mut File,
    dest: &Path,
) -> Result<(), String> {
    let err = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    let (from, to) = (output::variant_cell(owner), output::variant_cell(name));
    let mut r = BufReader::with_capacity(1 << 20, f);
    let mut w = BufWriter::with_capacity(1 << 20, out);
    let mut line = Vec::new();
    loop {
        line.clear();
        let n = r.read_until(b'\n', &mut line).map_err(|e| err(part, e))?;
        if n == 0 {
            break;
        }
        let Some(rest) = line.strip_prefix(from.as_bytes()) else {
            return Err(format!(
                "{}: a row does not start with variant '{owner}'",
                part.display()
            ));
        };
        w.write_all(to.as_bytes())
            .and_then(|()| w.write_all(rest))
            .map_err(|e| err(dest, e))?;
    }
    w.flush().map_err(|e| err(dest, e))
}

struct PartSink {
    rows: Option<TimeRows<BufWriter<File>>>,
    path: PathBuf,
}

impl SampleSink for PartSink {
    fn push(&mut self, p: &suspension_engine::sim::Sample) -> Result<(), String> {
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
        let mut w = rows.into_inner();
        w.flush().map_err(|e| format!("{shown}: {e}"))
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn only_the_iso_files_a_run_writes_count_as_outputs() {
        for ok in [
            "iso_0.csv",
            "iso_7.csv",
            "iso_49.csv",
            "psd.csv",
            "run.json",
            "timings.json",
            "shard.ron",
            ".bump-0123456789abcdef.part",
            ".iso3-0123456789abcdef.part",
        ] {
            assert!(super::is_output_file(ok), "{ok}");
        }
        for not in [
            "iso_8608.csv",
            "iso_07.csv",
            "iso_.csv",
            "iso_50.csv",
            "iso_x.csv",
            ".bump-0123.part",
            ".iso03-0123456789abcdef.part",
            ".psd-0123456789abcdef.part",
            ".noise-0123456789ABCDEF.part",
        ] {
            assert!(!super::is_output_file(not), "{not}");
        }
    }
}
