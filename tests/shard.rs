//! A run split over processes: `run --shard K/N` for every K, then `merge`, writes the same
//! bytes as one run (every file but `timings.json`), whatever the order of the folders and
//! the thread count, also for a subset of the analyses, with more parts than jobs and for the
//! optimal bound. A set of shards that is not one whole plan — a part missing or given
//! twice, from another project, another split, a damaged shard file or a part file gone or
//! changed — is refused (exit 2, a message naming the folder, nothing written).

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Output;

use common::{
    assert_same_run, bytes, exec, exec_env, files_in, json, save, shipped, stderr, tempdir,
};
use suspension_engine::project::{IsoRoad, IsoTest, Project, RoadClass, examples, load_file};

/// The shared coarse book study with 8 sweep points, a 6 s random road, 5 trade-off points
/// and two ISO 8608 roads: every kind of job output but the bound's, in about a second.
fn project() -> Project {
    let mut p = common::small_book();
    let s = &mut p.settings;
    s.iso_tests = [("class B", RoadClass::B), ("class D", RoadClass::D)]
        .into_iter()
        .map(|(name, class)| IsoTest {
            name: name.into(),
            road: IsoRoad {
                class,
                ..IsoRoad::default()
            },
            duration_s: 6.0,
            skip_s: 1.0,
            profile: None,
        })
        .collect();
    p
}

fn ok(args: &[&Path], env: &[(&str, &str)]) -> String {
    let o = exec_env(args, env);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{args:?}:\n{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

fn p(s: &str) -> &Path {
    Path::new(s)
}

/// `run PROJECT --out OUT EXTRA…`.
fn run(project: &Path, out: &Path, extra: &[&str]) -> String {
    let mut args = vec![p("run"), project, p("--out"), out];
    args.extend(extra.iter().map(|a| p(a)));
    ok(&args, &[])
}

/// `run … --shard K/N` for every K into `dir/K`; the folders.
fn shards(project: &Path, dir: &Path, n: usize, extra: &[&str]) -> Vec<PathBuf> {
    (1..=n)
        .map(|k| {
            let out = dir.join(k.to_string());
            let spec = format!("{k}/{n}");
            let mut args: Vec<&str> = extra.to_vec();
            args.extend(["--shard", &spec]);
            let err = run(project, &out, &args);
            assert!(err.contains(&format!("wrote shard {k} of {n}")), "{err}");
            out
        })
        .collect()
}

fn merge(dirs: &[PathBuf], out: &Path) -> Output {
    let mut args = vec![p("merge")];
    args.extend(dirs.iter().map(PathBuf::as_path));
    args.extend([p("--out"), out]);
    exec(&args)
}

#[test]
fn a_sharded_run_merged_equals_the_single_run_byte_for_byte() {
    let dir = tempdir();
    let project = save(&project(), dir.path(), "book.ron");
    let single = dir.path().join("single");
    run(&project, &single, &[]);
    let expected: BTreeSet<String> = [
        "variants.csv",
        "fr_alg1.csv",
        "fr_alg2.csv",
        "indexes.csv",
        "tradeoff.csv",
        "bump.csv",
        "noise.csv",
        "iso_0.csv",
        "iso_1.csv",
        "summary.csv",
        "comfort.csv",
        "psd.csv",
        "roads.csv",
        "modes.csv",
        "loops.csv",
        "run.json",
        "timings.json",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    assert_eq!(files_in(&single), expected);

    let parts = dir.path().join("parts");
    let dirs = shards(&project, &parts, 3, &[]);
    // A shard's folder: its outputs, its time-series parts, its timings; no table.
    for d in &dirs {
        let names = files_in(d);
        assert!(names.contains("shard.ron") && names.contains("timings.json"));
        assert!(
            names
                .iter()
                .all(|n| n == "shard.ron" || n == "timings.json" || n.ends_with(".part")),
            "{}: {names:?}",
            d.display()
        );
    }
    // The folders in any order.
    let merged = dir.path().join("merged");
    let order = [dirs[2].clone(), dirs[0].clone(), dirs[1].clone()];
    let o = merge(&order, &merged);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains(&format!("wrote {} files", expected.len())));
    assert_same_run(&single, &merged, "3 shards merged");
    // The shards are left as they were.
    for d in &dirs {
        assert!(files_in(d).contains("shard.ron"));
    }
    // timings.json of the merge holds each shard's.
    let t = json(&merged.join("timings.json"));
    let of_shards = t["shards"].as_array().expect("shards in timings.json");
    assert_eq!(of_shards.len(), 3);
    let shard_names: BTreeSet<&str> = of_shards
        .iter()
        .filter_map(|s| s["timings"]["shard"].as_str())
        .collect();
    assert_eq!(shard_names, BTreeSet::from(["1/3", "2/3", "3/3"]));

    // A shard computed on one thread is the same shard.
    let one = dir.path().join("one-thread");
    let spec = "2/3";
    ok(
        &[p("run"), &project, p("--out"), &one, p("--shard"), p(spec)],
        &[("RAYON_NUM_THREADS", "1")],
    );
    assert!(bytes(&one.join("shard.ron")) == bytes(&dirs[1].join("shard.ron")));
    // Merging again into the same folder replaces it.
    let again = merge(&[dirs[0].clone(), one, dirs[2].clone()], &merged);
    assert_eq!(again.status.code(), Some(0), "{}", stderr(&again));
    assert_same_run(&single, &merged, "merged again, one shard on one thread");
}

#[test]
fn a_subset_split_into_more_parts_than_jobs_merges_to_the_single_run() {
    let dir = tempdir();
    let project = save(&project(), dir.path(), "book.ron");
    let only = ["--only", "bump,tradeoff"];
    let single = dir.path().join("single");
    run(&project, &single, &only);
    // More parts than the plan has jobs (bump tests, sweep points and the reference's
    // Algorithm 1, which normalises the sweep): three parts are empty.
    let whole = run(
        &project,
        &dir.path().join("whole"),
        &["--only", "bump,tradeoff", "--shard", "1/1"],
    );
    let jobs: usize = whole
        .split("of the plan's ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no job count in {whole}"));
    assert!(jobs > 10, "{whole}");
    let n = jobs + 3;
    let dirs = shards(&project, &dir.path().join("parts"), n, &only);
    let empty = dirs
        .iter()
        .filter(|d| files_in(d).iter().all(|f| !f.ends_with(".part")))
        .filter(|d| {
            let text = String::from_utf8_lossy(&bytes(&d.join("shard.ron"))).into_owned();
            text.contains("outputs: [],")
        })
        .count();
    assert_eq!(empty, 3, "empty shards");
    let merged = dir.path().join("merged");
    let o = merge(&dirs, &merged);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_same_run(
        &single,
        &merged,
        "--only bump,tradeoff in more parts than jobs",
    );
    assert_eq!(
        json(&merged.join("run.json"))["analyses"],
        serde_json::json!(["bump", "tradeoff"])
    );
}

#[test]
fn the_optimal_bound_and_its_plane_merge_to_the_single_run() {
    let dir = tempdir();
    let path = shipped("optimal-bound.ron");
    let mut b = load_file(&path).unwrap_or_else(|e| panic!("{e}"));
    b.settings.dt_s = 5e-4;
    b.settings.noise.duration_s = 8.0;
    b.settings.noise.skip_s = 1.0;
    b.settings.noise.welch_resolution_hz = 0.5;
    b.settings.tradeoff.points = 4;
    b.settings.sine_sweep.points = 6;
    b.settings.sine_sweep.settle_min_s = 1.0;
    if let Some(o) = b.settings.optimal_bound.as_mut() {
        o.frontier_points = 3;
        o.max_iterations = 60;
    }
    let project = save(&b, dir.path(), "bound.ron");
    let only = ["--only", "bound,alg1"];
    let single = dir.path().join("single");
    run(&project, &single, &only);
    assert!(files_in(&single).contains("frontier.csv"));
    let dirs = shards(&project, &dir.path().join("parts"), 2, &only);
    let merged = dir.path().join("merged");
    let o = merge(&dirs, &merged);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_same_run(&single, &merged, "the bound in 2 parts");
}

/// Exit 2, every needle in the message, no panic, `out` not written.
fn assert_refused(o: &Output, needles: &[&str], out: &Path, what: &str) {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{what}: exit status; stderr:\n{err}"
    );
    assert!(!err.contains("panicked"), "{what}:\n{err}");
    assert!(err.starts_with("error: "), "{what}:\n{err}");
    for n in needles {
        assert!(err.contains(n), "{what}: expected {n:?} in:\n{err}");
    }
    assert!(!out.exists(), "{what}: {} was written", out.display());
}

#[test]
fn shards_that_are_not_one_whole_plan_are_refused() {
    let dir = tempdir();
    let base = project();
    let only = ["--only", "bump,noise"];
    let project = save(&base, dir.path(), "book.ron");
    let dirs = shards(&project, &dir.path().join("parts"), 3, &only);
    let out = dir.path().join("merged");
    let shown = |d: &PathBuf| d.display().to_string();

    let o = merge(&[dirs[0].clone(), dirs[2].clone()], &out);
    assert_refused(&o, &["shard 2 of 3 is missing"], &out, "a part missing");
    let five = shards(&project, &dir.path().join("five"), 5, &only);
    let o = merge(&five[1..4], &out);
    assert_refused(
        &o,
        &["shards 1, 5 of 5 are missing"],
        &out,
        "two parts missing",
    );

    let o = merge(&[dirs[0].clone(), dirs[1].clone(), dirs[0].clone()], &out);
    let again = format!("{}: shard 1 of 3 again", shown(&dirs[0]));
    assert_refused(&o, &[&again], &out, "a part twice");

    // Another split of the same run.
    let o = merge(&[dirs[0].clone(), dirs[1].clone(), five[2].clone()], &out);
    let msg = format!("{}: shard 3 of 5, but", shown(&five[2]));
    assert_refused(&o, &[&msg], &out, "another split");

    // Another project: one damping changed.
    let mut other = base.clone();
    if let Some(v) = other.variants.iter_mut().find(|v| v.name == "passive-cmin")
        && let suspension_engine::project::Damper::Passive { c } = &mut v.damper
    {
        *c += 1.0;
    }
    let other_path = save(&other, dir.path(), "other.ron");
    let foreign = dir.path().join("foreign");
    run(
        &other_path,
        &foreign,
        &["--only", "bump,noise", "--shard", "3/3"],
    );
    let o = merge(&[dirs[0].clone(), dirs[1].clone(), foreign.clone()], &out);
    let msg = format!("{}: from another project", foreign.display());
    assert_refused(&o, &[&msg], &out, "another project");

    // Other analyses of the same project.
    let bump_only = dir.path().join("bump-only");
    run(&project, &bump_only, &["--only", "bump", "--shard", "3/3"]);
    let o = merge(&[dirs[0].clone(), dirs[1].clone(), bump_only.clone()], &out);
    assert_refused(&o, &["from another plan"], &out, "other analyses");

    // A run's folder is not a shard's.
    let whole = dir.path().join("whole");
    run(&project, &whole, &only);
    let o = merge(&[dirs[0].clone(), whole.clone()], &out);
    assert_refused(&o, &["holds no shard.ron"], &out, "a run's folder");
    let o = merge(&[dir.path().join("nowhere")], &out);
    assert_refused(&o, &["is not a folder"], &out, "no folder");

    // The merge may not replace one of its shards.
    let o = merge(&dirs, &dirs[2]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("is the shard folder"), "{err}");
    assert!(files_in(&dirs[2]).contains("shard.ron"));

    let o = merge(&dirs, &out);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::remove_dir_all(&out).unwrap_or_else(|e| panic!("{e}"));
}

/// A copy of shard folder `from` as `to`, with its shard file changed by `edit`.
fn damaged(from: &Path, to: &Path, edit: impl Fn(String) -> String) {
    std::fs::create_dir_all(to).unwrap_or_else(|e| panic!("{e}"));
    for name in files_in(from) {
        std::fs::copy(from.join(&name), to.join(&name)).unwrap_or_else(|e| panic!("{e}"));
    }
    let file = to.join("shard.ron");
    let text = String::from_utf8_lossy(&bytes(&file)).into_owned();
    std::fs::write(&file, edit(text)).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn damaged_shards_are_refused_with_a_message_naming_the_file() {
    let dir = tempdir();
    let project = save(&project(), dir.path(), "book.ron");
    let only = ["--only", "bump,alg1"];
    let dirs = shards(&project, &dir.path().join("parts"), 2, &only);
    let out = dir.path().join("merged");
    let bad = dir.path().join("bad");
    let with = |edit: &dyn Fn(String) -> String| {
        let _ = std::fs::remove_dir_all(&bad);
        damaged(&dirs[1], &bad, edit);
        merge(&[dirs[0].clone(), bad.clone()], &out)
    };
    let file = bad.join("shard.ron").display().to_string();

    let o = with(&|t| t[..t.len() / 2].to_string());
    assert_refused(&o, &[&file, "damaged"], &out, "a truncated shard file");
    let o = with(&|_| String::new());
    assert_refused(
        &o,
        &[&file, "not a shard file"],
        &out,
        "an empty shard file",
    );
    let o = with(&|t| t.replace("variance_gain: (", "variance_gain: (1"));
    assert_refused(&o, &[&file, "checksum"], &out, "a changed number");
    let o = with(&|t| t.replacen("format: \"suspension-workbench shard\"", "format: \"x\"", 1));
    assert_refused(&o, &[&file, "not a shard file"], &out, "another format");
    let o = with(&|t| {
        t.replacen(
            &format!("program_version: \"{}\"", env!("CARGO_PKG_VERSION")),
            "program_version: \"0.0.1\"",
            1,
        )
    });
    assert_refused(
        &o,
        &[&file, "written by suspension-workbench 0.0.1"],
        &out,
        "another version",
    );
    std::fs::write(&file, [0xff, 0xfe, 0x00]).unwrap_or_else(|e| panic!("{e}"));
    let o = merge(&[dirs[0].clone(), bad.clone()], &out);
    assert_refused(&o, &[&file, "not UTF-8"], &out, "a binary shard file");

    // A time-series part gone or cut short.
    let part = |d: &Path| {
        files_in(d)
            .into_iter()
            .find(|n| n.ends_with(".part"))
            .unwrap_or_else(|| panic!("no part in {}", d.display()))
    };
    let with_part = |edit: &dyn Fn(&Path)| {
        let _ = std::fs::remove_dir_all(&bad);
        damaged(&dirs[1], &bad, |t| t);
        edit(&bad.join(part(&bad)));
        merge(&[dirs[0].clone(), bad.clone()], &out)
    };
    let o = with_part(&|p| std::fs::remove_file(p).unwrap_or_else(|e| panic!("{e}")));
    assert_refused(&o, &["is missing"], &out, "a part file removed");
    let o = with_part(&|p| {
        let b = bytes(p);
        std::fs::write(p, &b[..b.len() / 2]).unwrap_or_else(|e| panic!("{e}"))
    });
    assert_refused(
        &o,
        &["bytes, shard.ron says"],
        &out,
        "a part file cut short",
    );
    // One digit of a number changed, the length the same.
    let o = with_part(&|p| {
        let mut b = bytes(p);
        let at = b.len() / 2
            + b[b.len() / 2..]
                .iter()
                .position(|c| c.is_ascii_digit() && *c != b'9')
                .unwrap_or_else(|| panic!("no digit in {}", p.display()));
        b[at] += 1;
        std::fs::write(p, &b).unwrap_or_else(|e| panic!("{e}"))
    });
    let name = part(&bad);
    assert_refused(
        &o,
        &[&name, "do not match their checksum"],
        &out,
        "a digit of a part file changed",
    );
}

#[test]
fn bad_shard_arguments_are_refused() {
    let dir = tempdir();
    let project = save(&project(), dir.path(), "book.ron");
    let out = dir.path().join("out");
    for spec in ["0/3", "4/3", "1/10001", "3", "a/b", "1/0", "2/3x"] {
        let o = exec(&[p("run"), &project, p("--out"), &out, p("--shard"), p(spec)]);
        assert_refused(&o, &["--shard", "1 <= K <= N <= 10000"], &out, spec);
    }
    let o = exec(&[p("merge"), p("--out"), &out]);
    assert_refused(&o, &[], &out, "merge without folders");
}

#[test]
fn parameter_studies_merge_to_the_single_run() {
    use suspension_engine::project::{Study, StudyAxis, StudyValues};
    let dir = tempdir();
    let mut b = project();
    b.settings.iso_tests.clear();
    b.studies = vec![
        Study {
            name: "alpha".into(),
            variant: "skyhook-la".into(),
            axes: vec![StudyAxis {
                parameter: "damper.law.alpha".into(),
                values: StudyValues::Linear {
                    from: 0.0,
                    to: 1.0,
                    points: 4,
                },
            }],
            time_indexes: true,
            comfort_weight: 0.5,
        },
        Study {
            name: "wheel x c_max".into(),
            variant: "add".into(),
            axes: vec![
                StudyAxis {
                    parameter: "vehicle.m_wheel_kg".into(),
                    values: StudyValues::List(vec![15.0, 25.0]),
                },
                StudyAxis {
                    parameter: "damper.c_max".into(),
                    values: StudyValues::Log {
                        from: 2000.0,
                        to: 8000.0,
                        points: 3,
                    },
                },
            ],
            time_indexes: false,
            comfort_weight: 0.3,
        },
    ];
    let project = save(&b, dir.path(), "studies.ron");
    let single = dir.path().join("single");
    run(&project, &single, &[]);
    assert!(files_in(&single).contains("study.csv"));
    let dirs = shards(&project, &dir.path().join("parts"), 3, &[]);
    let merged = dir.path().join("merged");
    let o = merge(&dirs, &merged);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_same_run(&single, &merged, "two studies in 3 parts");
    // The study points' random roads leave no part file in the shards.
    for d in &dirs {
        let parts = files_in(d)
            .into_iter()
            .filter(|f| f.ends_with(".part"))
            .count();
        assert!(
            parts <= b.variants.len(),
            "{}: {parts} part files",
            d.display()
        );
    }
}

#[test]
fn a_half_car_project_merges_to_the_single_run() {
    // The shipped half car, coarse: Algorithm 1, the time tests on its delayed rear road,
    // the passive sweep scaling both dampers, in 3 parts.
    let dir = tempdir();
    let mut b = suspension_engine::load_str(examples::HALF_CAR, "half-car.ron").expect("loads");
    let s = &mut b.settings;
    s.sine_sweep.points = 8;
    s.noise.duration_s = 25.0;
    s.noise.skip_s = 2.0;
    s.tradeoff.points = 5;
    for t in &mut s.iso_tests {
        t.duration_s = 25.0;
        t.skip_s = 2.0;
    }
    let project = save(&b, dir.path(), "half.ron");
    let single = dir.path().join("single");
    run(&project, &single, &[]);
    let dirs = shards(&project, &dir.path().join("parts"), 3, &[]);
    let merged = dir.path().join("merged");
    let o = merge(&dirs, &merged);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_same_run(&single, &merged, "the half car in 3 parts");
}

/// Two variants with the same inputs share one time-test job and so one part, whose rows
/// carry the first one's name: the second one's rows in `bump.csv` and `noise.csv` are the
/// same rows under its own name (quoted, as it holds a comma and a quote), in a single run
/// and in a merge of shards alike.
#[test]
fn a_twin_variant_shares_the_rows_of_its_twin_under_its_own_name() {
    let mut project = project();
    let first = project.variants[3].clone();
    let mut twin = first.clone();
    twin.name = "twin, \"of\" the fourth".into();
    project.variants.push(twin.clone());
    let dir = tempdir();
    let path = save(&project, dir.path(), "twins.ron");
    let single = dir.path().join("single");
    run(&path, &single, &["--only", "bump,noise"]);
    for file in ["bump.csv", "noise.csv"] {
        let text = String::from_utf8(bytes(&single.join(file))).unwrap();
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
        let of = |name: &str| -> Vec<Vec<String>> {
            rows.iter()
                .filter(|x| &x[0] == name)
                .map(|x| x.iter().skip(1).map(str::to_string).collect())
                .collect()
        };
        let (a, b) = (of(&first.name), of(&twin.name));
        assert!(a.len() > 100, "{file}: {} rows of {}", a.len(), first.name);
        assert_eq!(a, b, "{file}: the twin's rows");
        let quoted = "\"twin, \"\"of\"\" the fourth\",";
        assert_eq!(
            text.lines().filter(|l| l.starts_with(quoted)).count(),
            b.len(),
            "{file}: the twin's name as the CSV writer quotes it"
        );
    }
    let merged = dir.path().join("merged");
    let dirs = shards(
        &path,
        &dir.path().join("parts"),
        2,
        &["--only", "bump,noise"],
    );
    let o = merge(&dirs, &merged);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_same_run(&single, &merged, "twins, 2 shards merged");
}

/// A measured road profile named relative to the project file: every part reads it from
/// the project's folder, and so does the merge, from another working folder; the merged
/// folder is the single run's.
#[test]
fn a_relative_measured_profile_is_found_by_every_part_and_by_the_merge() {
    let dir = tempdir();
    let mut text = String::from("x_m,z_m\n");
    for k in 0..=4000 {
        let x = k as f64 * 0.05;
        text += &format!("{x},{}\n", 0.01 * (0.9 * x).sin() + 0.002 * (7.3 * x).sin());
    }
    std::fs::write(dir.path().join("road.csv"), text).unwrap_or_else(|e| panic!("{e}"));
    let mut p = project();
    p.settings.iso_tests.truncate(1);
    p.settings.iso_tests[0].profile = Some(suspension_engine::project::RoadProfile {
        file: "road.csv".into(),
        ..Default::default()
    });
    let project = save(&p, dir.path(), "book.ron");
    let single = dir.path().join("single");
    run(&project, &single, &["--only", "iso"]);
    let dirs = shards(&project, &dir.path().join("parts"), 2, &["--only", "iso"]);
    let merged = dir.path().join("merged");
    let o = merge(&dirs, &merged);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_same_run(&single, &merged, "a relative profile, 2 shards merged");
    assert!(files_in(&merged).contains("roads.csv"));
}
