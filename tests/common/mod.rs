//! Helpers shared by the test targets that run the program as a real process (`mod common;`
//! in `bounded.rs`, `cli.rs`, `cluster.rs`, `csv.rs`, `report.rs` and `shard.rs`):
//! temporary folders, the program binary with optional environment variables, its output as
//! text, files read with their path in every panic message, and the repository's own
//! folders.
//!
//! Cargo builds `tests/common/mod.rs` as a module of each target that declares it, not as a
//! test target of its own. Each target uses only a part of it, hence `dead_code` allowed.
#![allow(dead_code)]

use std::collections::BTreeSet;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use suspension_engine::project::{Project, save_file};
use tempfile::TempDir;

/// The program binary Cargo built for these tests.
pub const BIN: &str = env!("CARGO_BIN_EXE_suspension-workbench");

/// The root of the repository (the root package's manifest folder).
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The shipped example project `projects/<name>`.
pub fn shipped(name: &str) -> PathBuf {
    root().join("projects").join(name)
}

/// A fresh temporary folder, removed when dropped.
pub fn tempdir() -> TempDir {
    tempfile::tempdir().unwrap_or_else(|e| panic!("tempdir: {e}"))
}

/// Run the program with `args` and wait for it. The run does not inherit a thread count
/// from the environment of the tests (`RAYON_NUM_THREADS` is removed).
pub fn exec<S: AsRef<OsStr>>(args: &[S]) -> Output {
    exec_env(args, &[])
}

/// [`exec`] with extra environment variables, set after `RAYON_NUM_THREADS` is removed (so
/// `env` may set it).
pub fn exec_env<S: AsRef<OsStr>>(args: &[S], env: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new(BIN);
    cmd.args(args);
    cmd.env_remove("RAYON_NUM_THREADS");
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output()
        .unwrap_or_else(|e| panic!("cannot start {BIN}: {e}"))
}

/// The standard error of a finished process, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The standard output of a finished process, as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The text of a file (panics naming the file).
pub fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The bytes of a file (panics naming the file).
pub fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A JSON file, parsed (panics naming the file).
pub fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&bytes(path)).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Names of the entries of `dir`, sorted.
pub fn files_in(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect::<Result<_, _>>()
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
}

/// Save `project` as `dir/file` and return the path.
pub fn save(project: &Project, dir: &Path, file: &str) -> PathBuf {
    let path = dir.join(file);
    save_file(project, &path).unwrap_or_else(|e| panic!("{e}"));
    path
}

/// Two output folders of one run: the same set of files, every one but `timings.json` the
/// same bytes (a merged run against the single run).
pub fn assert_same_run(single: &Path, merged: &Path, what: &str) {
    let names = files_in(single);
    assert_eq!(names, files_in(merged), "{what}: the file sets differ");
    assert!(names.contains("timings.json") && names.contains("run.json"));
    for name in names.iter().filter(|n| *n != "timings.json") {
        assert!(
            bytes(&single.join(name)) == bytes(&merged.join(name)),
            "{what}: {name} differs"
        );
    }
}

/// The shared coarse book study with 8 sweep points, a 6 s random road (1 s skipped) and 5
/// trade-off points: the base of the shard, cluster and CSV tests' projects.
pub fn small_book() -> Project {
    let mut p = suspension_engine::project::examples::coarse_book_study();
    let s = &mut p.settings;
    s.sine_sweep.points = 8;
    s.noise.duration_s = 6.0;
    s.noise.skip_s = 1.0;
    s.tradeoff.points = 5;
    p
}
