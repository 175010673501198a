//! Every accepted project finishes in bounded time and memory, and normal shell use cannot
//! break a run: the inputs that used to exhaust the machine are refused with the field, the
//! estimate and the limit; long time tests are streamed (peak memory measured by the run
//! itself); closed pipes, tiny numbers, non-finite results and awkward output folders are
//! handled. The command line runs as a real process.

mod common;

use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};

use common::{BIN, exec, files_in, save, stderr, tempdir};
use suspension_engine::analysis::{self};
use suspension_engine::project::{self, Project, examples, load_file, to_ron_string};
use suspension_engine::sim::Model;
use suspension_engine::sim::SimError;
use suspension_engine::validation::validate;

/// The book project, made quick: few grid points, short tests.
fn quick() -> Project {
    let mut p = examples::default_project();
    let s = &mut p.settings;
    s.sine_sweep.points = 8;
    s.sine_sweep.settle_min_s = 0.5;
    s.noise.duration_s = 6.0;
    s.noise.skip_s = 1.0;
    s.noise.welch_resolution_hz = 1.0;
    s.tradeoff.points = 3;
    s.bump.duration_s = 1.0;
    p
}

/// Exit 2, every needle on stderr, no panic, a short message (no payload echoed back).
fn assert_refused(args: &[&str], needles: &[&str]) -> String {
    let o = exec(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: stderr:\n{err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: expected {n:?} in:\n{err}");
    }
    assert!(
        err.len() < 20_000,
        "{args:?}: {} bytes of message",
        err.len()
    );
    err
}

/// `run PROJECT --out OUT --only ONLY`, asserting success.
fn run_only(project: &Path, out: &Path, only: &str) {
    let o = exec(&[
        "run",
        project.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--only",
        only,
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

fn run_json(dir: &Path) -> serde_json::Value {
    common::json(&dir.join("run.json"))
}

/// Names of the entries of `dir`, sorted.
fn names_in(dir: &Path) -> Vec<String> {
    files_in(dir).into_iter().collect()
}

// --- the inputs that exhausted the machine ---------------------------------------------

#[test]
fn a_megabyte_name_is_refused_without_being_echoed() {
    let dir = tempdir();
    let mut p = quick();
    let old = p.variants[4].name.clone();
    let long = "x".repeat(1 << 20);
    p.variants[4].name = long.clone();
    if p.settings.reference == old {
        p.settings.reference = long;
    }
    let path = save(&p, dir.path(), "long-name.ron");
    let out = dir.path().join("out");
    let (ps, os) = (path.to_str().unwrap(), out.to_str().unwrap());
    let needles = ["variants[4].name", "at most 64 characters"];
    assert_refused(&["check", ps], &needles);
    for only in ["noise", "bump"] {
        assert_refused(&["run", ps, "--out", os, "--only", only], &needles);
    }
    assert!(!out.exists());
    // Control characters are refused too: a name is a label.
    let mut p = quick();
    p.variants[2].name = "line\nbreak".into();
    let issues = validate(&p);
    assert!(
        issues
            .iter()
            .any(|i| i.path == "variants[2].name" && i.message.contains("control")),
        "{issues:?}"
    );
}

#[test]
fn too_many_variants_are_refused() {
    let mut p = quick();
    let template = p.variants[0].clone();
    p.variants = (0..10_000)
        .map(|i| {
            let mut v = template.clone();
            v.name = format!("v{i}");
            v
        })
        .collect();
    p.settings.reference = "v0".into();
    let issues = validate(&p);
    assert!(
        issues
            .iter()
            .any(|i| i.path == "variants" && i.message.contains("at most 500")),
        "{:?}",
        issues.first()
    );
}

#[test]
fn a_huge_welch_segment_is_refused_naming_the_field() {
    let mut p = quick();
    // 1.8e7 samples: dt 1e-4 s would need a resolution of 5.6e-4 Hz (below the field's own
    // range); with a finer step the segment limit is what refuses it.
    p.settings.dt_s = 5e-6;
    p.settings.noise.welch_resolution_hz = 0.011;
    p.settings.noise.duration_s = 400.0;
    let issues = validate(&p);
    let hit = issues
        .iter()
        .find(|i| i.path == "settings.noise.welch_resolution_hz")
        .unwrap_or_else(|| panic!("{issues:?}"));
    assert!(hit.message.contains("Welch segment"), "{}", hit.message);
    assert!(hit.message.contains("1048576"), "{}", hit.message);
}

#[test]
fn long_time_tests_are_refused_above_the_budget_with_the_estimate() {
    let dir = tempdir();
    let mut p = quick();
    // A one-hour random road on every variant: ~9 GB of noise.csv.
    p.settings.noise.duration_s = 3600.0;
    let path = save(&p, dir.path(), "hour.ron");
    let ps = path.to_str().unwrap();
    let out = dir.path().join("out");
    let err = assert_refused(
        &["run", ps, "--out", out.to_str().unwrap()],
        &[
            "MB of CSV",
            "above the budget of 2000 MB",
            "--max-output-mb",
        ],
    );
    assert!(err.contains("integration steps"), "{err}");
    assert!(!out.exists(), "nothing is written");
    // `check` says the same, and prints the estimate when the budget is raised knowingly.
    assert_refused(&["check", ps], &["above the budget"]);
    let o = exec(&["check", ps, "--max-output-mb", "100000"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("work estimate"), "{text}");
    let est =
        suspension_engine::pipeline::estimate(&p, &suspension_engine::pipeline::Analysis::ALL);
    // 10 variants × 3.6e7 steps, plus the road's scaling pass, each a time-test step.
    let weight = 1.0 + suspension_engine::pipeline::budget::TIME_TEST_STEP_EXTRA;
    assert!(
        (est.noise_steps - 11.0 * 3.6e7 * weight).abs() < 1e3,
        "{est:?}"
    );
    assert!(text.contains("time estimate: about"), "{text}");
    assert!(est.output_bytes > 5e9, "{est:?}");
    // Other analyses of the same project stay within the budget.
    let o = exec(&["check", ps, "--only", "alg1,bump"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // A steps budget from the project file refuses too.
    let mut q = quick();
    q.settings.budget = Some(project::WorkBudget {
        max_steps: 1e6,
        ..Default::default()
    });
    let path = save(&q, dir.path(), "small-budget.ron");
    assert_refused(
        &["check", path.to_str().unwrap()],
        &["above the budget of 1.00e6", "integration steps"],
    );
}

/// A 600 s bump (6 million steps, 600 001 rows) streams to disk: the run's own peak memory,
/// written in timings.json, stays far below what storing it would take.
#[test]
fn a_600_s_bump_is_streamed_with_bounded_memory() {
    let dir = tempdir();
    let mut p = quick();
    p.variants
        .retain(|v| v.name == "passive-cnom" || v.name == "skyhook");
    p.settings.bump.duration_s = 600.0;
    let path = save(&p, dir.path(), "bump600.ron");
    let out = dir.path().join("out");
    run_only(&path, &out, "bump");
    let text = std::fs::read_to_string(out.join("timings.json")).expect("timings.json");
    let json: serde_json::Value = serde_json::from_str(&text).expect("timings.json parses");
    let peak = json["peak_memory_mb"].as_f64().expect("peak memory");
    assert!(peak < 300.0, "peak {peak} MB");
    let mut rows = 0usize;
    let mut longest = 0usize;
    let mut last_z = f64::NAN;
    let mut r = csv::Reader::from_path(out.join("bump.csv")).expect("bump.csv");
    for rec in r.records() {
        let rec = rec.expect("row");
        rows += 1;
        last_z = rec[3].parse().expect("z");
        for cell in rec.iter().skip(1) {
            longest = longest.max(cell.len());
            let v: f64 = cell.parse().expect("number");
            assert!(v.is_finite());
        }
    }
    assert_eq!(rows, 2 * 600_001);
    // Ten minutes after the bump the response is far below any physical size: the state is
    // flushed to zero instead of decaying into subnormal numbers.
    assert_eq!(last_z, 0.0);
    // The long decay reaches tiny magnitudes; they are written with an exponent.
    assert!(longest <= 24, "a cell of {longest} characters");
}

// --- shell use ---------------------------------------------------------------------------

/// `run … 2>&1 | head -1` and `check … | head -1`: the reader goes away; the program does
/// not panic, and the run still writes its files.
#[test]
fn closed_pipes_do_not_stop_a_run() {
    let dir = tempdir();
    let path = save(&quick(), dir.path(), "q.ron");
    let out = dir.path().join("out");
    let mut child = Command::new(BIN)
        .args([
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    // Read one byte of the progress, then hang up both ends.
    let mut one = [0u8; 1];
    let _ = child.stderr.take().map(|mut e| e.read(&mut one));
    drop(child.stdout.take());
    let status = child.wait().expect("wait");
    assert_eq!(status.code(), Some(0));
    assert!(run_json(&out)["complete"].as_bool().unwrap_or(false));

    let mut child = Command::new(BIN)
        .args(["check", path.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    drop(child.stdout.take());
    let mut err = String::new();
    let _ = child.stderr.take().map(|mut e| e.read_to_string(&mut err));
    let status = child.wait().expect("wait");
    assert_eq!(status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

// --- non-finite results ----------------------------------------------------------------

#[test]
fn values_whose_results_would_not_be_finite_are_refused() {
    for (what, edit, field) in [
        (
            "subnormal sine amplitude",
            (|p: &mut Project| p.settings.sine_sweep.amplitude_m = 1e-200) as fn(&mut Project),
            "settings.sine_sweep.amplitude_m",
        ),
        (
            "overflowing masses",
            |p| p.vehicles[0].m_body_kg = 1e308,
            "vehicles[0].m_body_kg",
        ),
        (
            "tiny road RMS",
            |p| p.settings.noise.rms_m = 1e-300,
            "settings.noise.rms_m",
        ),
        (
            "tiny bump",
            |p| p.settings.bump.height_m = 1e-300,
            "settings.bump.height_m",
        ),
    ] {
        let mut p = quick();
        edit(&mut p);
        let issues = validate(&p);
        assert!(issues.iter().any(|i| i.path == field), "{what}: {issues:?}");
    }
}

/// The exact LTI path checks its results too: a zero-amplitude sine (which validation never
/// lets through) gives 0/0 gains, reported as an error naming the variant.
#[test]
fn a_non_finite_gain_is_an_error_naming_the_variant_and_analysis() {
    let mut p = quick();
    p.settings.sine_sweep.amplitude_m = 0.0;
    for name in ["passive-cnom", "skyhook"] {
        let m = Model::new(&p, p.variant(name).expect("variant")).expect("model");
        let cancel = std::sync::atomic::AtomicBool::new(false);
        let e = analysis::alg1_point(&m, &p.settings, 2.0, &cancel).expect_err("not finite");
        assert!(matches!(e, SimError::NotFinite { .. }), "{e:?}");
        let msg = e.to_string();
        assert!(msg.contains(name) && msg.contains("Algorithm 1"), "{msg}");
    }
}

// --- the output folder -----------------------------------------------------------------

#[test]
fn a_new_run_replaces_the_whole_set_of_an_earlier_one() {
    let dir = tempdir();
    let path = save(&quick(), dir.path(), "q.ron");
    let (ps, out) = (path.to_str().unwrap(), dir.path().join("out"));
    let os = out.to_str().unwrap();
    assert_eq!(exec(&["run", ps, "--out", os]).status.code(), Some(0));
    assert_eq!(names_in(&out).len(), 14);
    assert_eq!(
        exec(&["run", ps, "--out", os, "--only", "bump"])
            .status
            .code(),
        Some(0)
    );
    assert_eq!(
        names_in(&out),
        [
            "bump.csv",
            "comfort.csv",
            "modes.csv",
            "run.json",
            "summary.csv",
            "timings.json",
            "variants.csv"
        ],
        "no file of the earlier run is left beside the new set"
    );
    // Nothing else is left beside the folder either.
    assert_eq!(names_in(dir.path()), ["out", "q.ron"]);
}

#[test]
fn unusable_output_folders_are_refused_before_the_run() {
    let dir = tempdir();
    let path = save(&quick(), dir.path(), "q.ron");
    let ps = path.to_str().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "keep").expect("write");
    let under = file.join("out");
    let t = std::time::Instant::now();
    assert_refused(&["run", ps, "--out", under.to_str().unwrap()], &["--out"]);
    assert_refused(&["run", ps, "--out", ""], &["a value is required"]);
    assert_refused(
        &["run", ps, "--out", file.to_str().unwrap()],
        &["not a folder"],
    );
    // A folder holding anything but a run's files is not replaced.
    let mine = dir.path().join("mine");
    std::fs::create_dir(&mine).expect("mkdir");
    std::fs::write(mine.join("notes.txt"), "mine").expect("write");
    assert_refused(
        &["run", ps, "--out", mine.to_str().unwrap()],
        &["notes.txt"],
    );
    assert_eq!(names_in(&mine), ["notes.txt"]);
    assert!(t.elapsed().as_secs_f64() < 5.0, "refused before running");
    assert_eq!(std::fs::read_to_string(&file).expect("read"), "keep");
}

/// A run killed mid-way leaves the previous complete set untouched; the next run removes
/// the killed run's staging folder.
#[test]
fn a_killed_run_leaves_the_previous_outputs_and_its_leftovers_are_cleaned() {
    let dir = tempdir();
    let path = save(&quick(), dir.path(), "q.ron");
    let (ps, out) = (path.to_str().unwrap(), dir.path().join("out"));
    let os = out.to_str().unwrap();
    assert_eq!(
        exec(&["run", ps, "--out", os, "--only", "bump"])
            .status
            .code(),
        Some(0)
    );
    let before = std::fs::read(out.join("bump.csv")).expect("bump.csv");
    let mut long = quick();
    long.settings.noise.duration_s = 400.0;
    let long_path = save(&long, dir.path(), "long.ron");
    let mut child = Command::new(BIN)
        .args([
            "run",
            long_path.to_str().unwrap(),
            "--out",
            os,
            "--only",
            "noise",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn");
    // Wait until the killed run has started writing its staging folder.
    let started = std::time::Instant::now();
    while names_in(dir.path())
        .iter()
        .all(|n| !n.contains(".partial-"))
    {
        assert!(
            started.elapsed().as_secs() < 20,
            "no staging folder appeared"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    child.kill().expect("kill");
    let _ = child.wait();
    assert_eq!(
        names_in(&out),
        [
            "bump.csv",
            "comfort.csv",
            "modes.csv",
            "run.json",
            "summary.csv",
            "timings.json",
            "variants.csv"
        ]
    );
    assert_eq!(
        std::fs::read(out.join("bump.csv")).expect("bump.csv"),
        before
    );
    assert!(names_in(dir.path()).iter().any(|n| n.contains(".partial-")));
    assert_eq!(
        exec(&["run", ps, "--out", os, "--only", "bump"])
            .status
            .code(),
        Some(0)
    );
    assert_eq!(names_in(dir.path()), ["long.ron", "out", "q.ron"]);
}

/// Two runs into one folder at once: the folder ends up holding exactly one run's set.
#[test]
fn two_runs_into_one_folder_never_mix() {
    let dir = tempdir();
    let path = save(&quick(), dir.path(), "q.ron");
    let (ps, out) = (path.to_str().unwrap(), dir.path().join("out"));
    let os = out.to_str().unwrap();
    for _ in 0..3 {
        let a = Command::new(BIN)
            .args(["run", ps, "--out", os, "--only", "bump,noise"])
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn");
        let b = Command::new(BIN)
            .args(["run", ps, "--out", os, "--only", "alg1"])
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn");
        for mut c in [a, b] {
            assert_eq!(c.wait().expect("wait").code(), Some(0));
        }
        let names = names_in(&out);
        let json = run_json(&out);
        let analyses: Vec<String> = json["analyses"]
            .as_array()
            .expect("analyses")
            .iter()
            .map(|a| a.as_str().unwrap_or_default().to_string())
            .collect();
        let expected: &[&str] = if analyses == ["alg1"] {
            &[
                "fr_alg1.csv",
                "indexes.csv",
                "modes.csv",
                "run.json",
                "summary.csv",
                "timings.json",
                "variants.csv",
            ]
        } else {
            &[
                "bump.csv",
                "comfort.csv",
                "indexes.csv",
                "modes.csv",
                "noise.csv",
                "psd.csv",
                "run.json",
                "summary.csv",
                "timings.json",
                "variants.csv",
            ]
        };
        assert_eq!(names, expected, "run.json says {analyses:?}");
    }
    assert_eq!(names_in(dir.path()), ["out", "q.ron"]);
}

// --- project files -----------------------------------------------------------------------

#[test]
fn project_files_are_size_limited_and_may_start_with_a_bom() {
    let dir = tempdir();
    let text = to_ron_string(&quick());
    let bom = dir.path().join("bom.ron");
    std::fs::write(&bom, format!("\u{feff}{text}")).expect("write");
    let p = load_file(&bom).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(p, quick());
    let big = dir.path().join("big.ron");
    let padding = format!("// {}\n", "x".repeat(1000)).repeat(5000);
    std::fs::write(&big, format!("{padding}{text}")).expect("write");
    let e = load_file(&big).expect_err("too big").to_string();
    assert!(e.contains("big.ron") && e.contains("4 MiB"), "{e}");
    assert_refused(&["check", big.to_str().unwrap()], &["big.ron", "4 MiB"]);
}

/// The last guard before writing: any non-finite number in the assembled results is found
/// and named (the command line then fails with exit 1 instead of writing an empty cell).
#[test]
fn a_non_finite_result_anywhere_is_named_before_writing() {
    use suspension_engine::pipeline::Analysis;
    let p = quick();
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let clean =
        suspension_engine::runner::run_project(&p, &Analysis::ALL, &|_| {}, &cancel).expect("run");
    assert_eq!(clean.first_non_finite(&p), None);
    let mut r = clean.clone();
    let noise = r.variants[3].noise.as_mut().expect("noise");
    std::sync::Arc::make_mut(noise).alg2.gain[1][5] = f64::NAN;
    let what = r.first_non_finite(&p).expect("found");
    assert!(
        what.contains("skyhook") && what.contains("Algorithm 2"),
        "{what}"
    );
    let mut r = clean.clone();
    let bump = r.variants[0].bump.as_mut().expect("bump");
    std::sync::Arc::make_mut(bump).summary.rms[1] = f64::INFINITY;
    let what = r.first_non_finite(&p).expect("found");
    assert!(
        what.contains("passive-cmin") && what.contains("bump"),
        "{what}"
    );
    let mut r = clean;
    if let Some(t) = r.tradeoff.as_mut() {
        t.points[1].jt_comfort = f64::NAN;
    }
    assert!(r.first_non_finite(&p).expect("found").contains("trade-off"));
}

/// Variants with the same inputs share one time-test job; each still gets its rows.
#[test]
fn variants_sharing_a_time_test_each_get_their_rows() {
    let dir = tempdir();
    let mut p = quick();
    let mut twin = p.variant("passive-cnom").expect("variant").clone();
    twin.name = "passive-twin".into();
    p.variants.insert(2, twin);
    let path = save(&p, dir.path(), "twin.ron");
    let out = dir.path().join("out");
    run_only(&path, &out, "bump,noise");
    for file in ["bump.csv", "noise.csv"] {
        let mut rows: std::collections::BTreeMap<String, Vec<String>> = Default::default();
        let mut r = csv::Reader::from_path(out.join(file)).expect("csv");
        for rec in r.records() {
            let rec = rec.expect("row");
            let rest: Vec<&str> = rec.iter().skip(1).collect();
            rows.entry(rec[0].to_string())
                .or_default()
                .push(rest.join(","));
        }
        let names: Vec<&str> = p.variants.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(rows.len(), names.len(), "{file}: {:?}", rows.keys());
        assert_eq!(rows["passive-twin"], rows["passive-cnom"], "{file}");
        assert!(!rows["passive-twin"].is_empty());
    }
    // No part file is left in the folder put in place.
    assert!(
        names_in(&out).iter().all(|n| !n.starts_with('.')),
        "{:?}",
        names_in(&out)
    );
}

#[cfg(unix)]
#[test]
fn a_symbolic_link_as_out_is_refused() {
    let dir = tempdir();
    let path = save(&quick(), dir.path(), "q.ron");
    let real = dir.path().join("real");
    std::fs::create_dir(&real).expect("mkdir");
    let link = dir.path().join("link");
    std::os::unix::fs::symlink(&real, &link).expect("symlink");
    let dangling = dir.path().join("dangling");
    std::os::unix::fs::symlink(dir.path().join("nowhere"), &dangling).expect("symlink");
    for l in [&link, &dangling] {
        assert_refused(
            &["run", path.to_str().unwrap(), "--out", l.to_str().unwrap()],
            &["symbolic link"],
        );
    }
    assert!(
        std::fs::symlink_metadata(&link)
            .expect("link")
            .file_type()
            .is_symlink()
    );
}

#[test]
fn budget_flags_are_range_checked_and_the_trade_off_counts_its_reference() {
    let dir = tempdir();
    let path = save(&quick(), dir.path(), "q.ron");
    let ps = path.to_str().unwrap();
    assert_refused(
        &["check", ps, "--max-steps", "1e20"],
        &["--max-steps", "1e14"],
    );
    assert_refused(&["check", ps, "--max-output-mb=0"], &["--max-output-mb"]);
    // A semi-active reference: `--only tradeoff` still runs its Algorithm 1 (the sweep is
    // normalised by it), and the estimate counts it.
    let mut p = quick();
    p.settings.reference = "skyhook".into();
    let only = suspension_engine::pipeline::estimate(
        &p,
        &[suspension_engine::pipeline::Analysis::Tradeoff],
    );
    let m = Model::new(&p, p.variant("skyhook").expect("variant")).expect("model");
    let reference: u64 = analysis::sine_grid(&p.settings.sine_sweep)
        .iter()
        .map(|&f| analysis::alg1::cost_steps(&m, &p.settings, f))
        .sum();
    assert!(only.steps() >= reference as f64, "{only:?} vs {reference}");
}
