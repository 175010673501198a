//! Every CSV file a run writes explains itself: each column is described in `run.json`
//! (unit and meaning, from the same table as the header), numeric columns carry their unit
//! in their name, and every number is the shortest text that reads back to the same `f64`
//! (no `-0`, no long fixed-point strings, counts as integers) — the written values are the
//! computed ones, bit for bit. The window's sidecar is checked here from the engine's side
//! (`output::sidecar_json`); `tests/gui/exports.rs` exports through the window.

mod common;

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use common::{exec, save, stderr};
use suspension_engine::output::{self, Column};
use suspension_engine::pipeline::Analysis;
use suspension_engine::project::{
    BoundTest, IsoRoad, IsoTest, OptimalBound, Project, RoadClass, Study, StudyAxis, StudyValues,
};
use suspension_engine::runner::{self};

/// The shared coarse book study with 8 sweep points, a 6 s random road, 5 trade-off points,
/// one ISO 8608 road, a two-parameter study and the three named optimal bounds: every table
/// a run writes, in seconds.
fn project() -> Project {
    let mut p = common::small_book();
    let s = &mut p.settings;
    s.iso_tests = vec![IsoTest {
        name: "class C".into(),
        road: IsoRoad {
            class: RoadClass::C,
            ..IsoRoad::default()
        },
        duration_s: 5.0,
        skip_s: 1.0,
        profile: None,
    }];
    s.optimal_bound = Some(OptimalBound {
        test: BoundTest::RandomRoad,
        frontier_points: 0,
        max_iterations: 15,
        ..OptimalBound::default()
    });
    p.studies = vec![Study {
        name: "alpha x c_max".into(),
        variant: "skyhook-la".into(),
        axes: vec![
            StudyAxis {
                parameter: "damper.law.alpha".into(),
                values: StudyValues::List(vec![0.25, 0.75]),
            },
            StudyAxis {
                parameter: "damper.c_max".into(),
                values: StudyValues::List(vec![3000.0, 4000.0]),
            },
        ],
        time_indexes: false,
        comfort_weight: 0.5,
    }];
    let issues = suspension_engine::validation::validate(&p);
    assert!(issues.is_empty(), "{issues:?}");
    p
}

/// Run `project` from the command line into `dir/out`.
fn run_cli(project: &Project, dir: &Path) -> PathBuf {
    let path = save(project, dir, "book.ron");
    let out = dir.join("out");
    let o = exec(&[Path::new("run"), &path, Path::new("--out"), &out]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    out
}

/// A CSV file as its header and rows (strict: every row has the header's cell count).
fn load(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_path(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header = r
        .headers()
        .expect("header")
        .iter()
        .map(String::from)
        .collect();
    let rows = r
        .records()
        .map(|x| {
            x.unwrap_or_else(|e| panic!("{}: {e}", path.display()))
                .iter()
                .map(String::from)
                .collect()
        })
        .collect();
    (header, rows)
}

/// Significant digits of a number's text (`0.000120` has 2, `1.5e-8` has 2).
fn significant_digits(text: &str) -> usize {
    let mantissa = text
        .trim_start_matches('-')
        .split(['e', 'E'])
        .next()
        .unwrap_or("");
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    digits.trim_start_matches('0').trim_end_matches('0').len()
}

/// Every field of a numeric column: empty (not computed) or a finite number written as the
/// writer writes it, never `-0`, at most 17 significant digits; a count is an integer.
fn check_numbers(file: &str, columns: &[Column], rows: &[Vec<String>]) -> usize {
    let mut checked = 0;
    for (k, row) in rows.iter().enumerate() {
        for (c, field) in columns.iter().zip(row) {
            if matches!(c.unit, "text" | "bool") || field.is_empty() {
                continue;
            }
            let at = format!("{file} row {k} column {}: {field:?}", c.name);
            let x: f64 = field.parse().unwrap_or_else(|e| panic!("{at}: {e}"));
            assert!(x.is_finite(), "{at}");
            assert_eq!(
                output::format_num(x).as_deref(),
                Some(field.as_str()),
                "{at}"
            );
            assert!(
                field != "-0" && !field.starts_with("-0.0") || x != 0.0,
                "{at}"
            );
            assert!(x != 0.0 || field == "0", "{at}: a zero written otherwise");
            assert!(significant_digits(field) <= 17, "{at}");
            assert!(!field.ends_with(".0"), "{at}");
            if c.unit == "count" {
                field.parse::<u64>().unwrap_or_else(|e| panic!("{at}: {e}"));
            }
            checked += 1;
        }
    }
    checked
}

fn same_bits(file: &str, what: &str, written: &str, value: Option<f64>) {
    match value {
        Some(v) => {
            let read: f64 = written
                .parse()
                .unwrap_or_else(|e| panic!("{file} {what}: {written:?}: {e}"));
            // `-0` is written `0`: the one value whose sign does not come back.
            let want = if v == 0.0 { 0.0 } else { v };
            assert_eq!(
                read.to_bits(),
                want.to_bits(),
                "{file} {what}: {written} vs {v:e}"
            );
        }
        None => assert_eq!(
            written, "",
            "{file} {what}: not computed, written {written:?}"
        ),
    }
}

#[test]
fn every_csv_file_of_a_run_is_described_and_its_numbers_round_trip_bit_for_bit() {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = project();
    let out = run_cli(&p, dir.path());
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).expect("run.json"))
            .expect("run.json parses");
    assert_eq!(run["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(run["project_name"], p.name.as_str());
    assert!(
        run["numbers"]
            .as_str()
            .is_some_and(|n| n.contains("shortest"))
    );
    let described = run["columns"].as_object().expect("columns in run.json");

    let mut files: Vec<String> = std::fs::read_dir(&out)
        .expect("out")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".csv"))
        .collect();
    files.sort();
    for want in [
        "variants.csv",
        "fr_alg1.csv",
        "fr_alg2.csv",
        "indexes.csv",
        "tradeoff.csv",
        "bump.csv",
        "noise.csv",
        "iso_0.csv",
        "summary.csv",
        "comfort.csv",
        "psd.csv",
        "modes.csv",
        "frontier.csv",
        "time_plane.csv",
        "study.csv",
    ] {
        assert!(files.iter().any(|f| f == want), "no {want} in {files:?}");
    }
    assert_eq!(
        described.keys().collect::<Vec<_>>(),
        files.iter().collect::<Vec<_>>(),
        "run.json describes exactly the CSV files written"
    );
    let mut total = 0;
    for file in &files {
        let (header, rows) = load(&out.join(file));
        assert!(!rows.is_empty(), "{file}: no rows");
        let columns = output::columns_of(file).unwrap_or_else(|| panic!("{file}: no table"));
        let names: Vec<&str> = columns.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(header, names, "{file}: the header is the described columns");
        // run.json has the same description: name, unit and meaning of every column.
        let listed = described[file.as_str()].as_array().expect("a list");
        assert_eq!(listed.len(), header.len(), "{file}");
        for (h, d) in header.iter().zip(listed) {
            assert_eq!(d["name"], h.as_str(), "{file}");
            assert!(
                d["unit"].as_str().is_some_and(|u| !u.is_empty()),
                "{file}: {h}"
            );
            let text = d["description"].as_str().unwrap_or_default();
            assert!(!text.trim().is_empty(), "{file}: {h} undescribed");
        }
        total += check_numbers(file, &columns, &rows);
    }
    assert!(total > 10_000, "only {total} numbers checked");

    // The numbers written are the numbers computed: the same project run in this process.
    let mut same = p.clone();
    same.settings.budget = None;
    let analyses = [Analysis::Alg1, Analysis::Noise, Analysis::Tradeoff];
    let r = runner::run_project(&same, &analyses, &|_| {}, &AtomicBool::new(false))
        .unwrap_or_else(|e| panic!("{e}"));
    let (header, rows) = load(&out.join("indexes.csv"));
    let at = |name: &str| header.iter().position(|h| h == name).expect(name);
    assert_eq!(rows.len(), p.variants.len());
    for (i, (row, v)) in rows.iter().zip(&r.variants).enumerate() {
        assert_eq!(row[0], p.variants[i].name);
        let x = &v.indexes;
        same_bits(
            "indexes.csv",
            "jt_comfort",
            &row[at("jt_comfort")],
            x.jt_comfort,
        );
        same_bits(
            "indexes.csv",
            "jt_roadholding",
            &row[at("jt_roadholding")],
            x.jt_roadholding,
        );
        same_bits(
            "indexes.csv",
            "j_comfort",
            &row[at("j_comfort")],
            x.j_comfort,
        );
        same_bits(
            "indexes.csv",
            "j_roadholding",
            &row[at("j_roadholding")],
            x.j_roadholding,
        );
    }
    let (_, rows) = load(&out.join("tradeoff.csv"));
    let points = &r.tradeoff.as_ref().expect("tradeoff").points;
    assert_eq!(rows.len(), points.len());
    for (row, pt) in rows.iter().zip(points) {
        same_bits("tradeoff.csv", "c", &row[0], Some(pt.c));
        same_bits("tradeoff.csv", "jt_comfort", &row[1], Some(pt.jt_comfort));
        same_bits(
            "tradeoff.csv",
            "jt_roadholding",
            &row[2],
            Some(pt.jt_roadholding),
        );
    }
    let (_, rows) = load(&out.join("fr_alg1.csv"));
    let grid = r.variants[0].alg1.as_ref().expect("alg1");
    assert!(rows.len() >= grid.len());
    for (row, pt) in rows.iter().zip(grid) {
        same_bits("fr_alg1.csv", "f_hz", &row[1], Some(pt.f_hz));
        same_bits("fr_alg1.csv", "z", &row[2], Some(pt.variance_gain[0]));
        same_bits(
            "fr_alg1.csv",
            "zdd_h1_per_s4",
            &row[7],
            Some(pt.first_harmonic[1]),
        );
    }
}

/// The sidecar of an export names the program's version, the project and its file, the
/// table's conventions and settings, and every column of the table's CSV.
#[test]
fn a_sidecar_names_the_version_the_project_and_every_column() {
    let p = project();
    let file = Path::new("/some/where/book.ron");
    for (table, first) in [
        ("indexes.csv", "variant"),
        ("iso_0.csv", "variant"),
        ("tradeoff.csv", "c_passive_ns_per_m"),
        ("loops.csv", "variant"),
    ] {
        let json = output::sidecar_json(&output::Sidecar {
            project: &p,
            project_file: Some(file),
            source: "a test",
            table,
            view: serde_json::json!({}),
        })
        .expect("sidecar");
        let v: serde_json::Value = serde_json::from_str(&json).expect("sidecar parses");
        assert_eq!(v["program"], "suspension-workbench");
        assert_eq!(v["version"], env!("CARGO_PKG_VERSION"));
        assert_eq!(v["project_name"], p.name.as_str());
        assert_eq!(v["project_file"], "/some/where/book.ron");
        assert_eq!(v["table"], table);
        assert_eq!(v["conventions"]["reference"], p.settings.reference.as_str());
        assert_eq!(v["settings"]["reference"], p.settings.reference.as_str());
        assert!(v["conventions"]["estimator"].is_string() && v["numbers"].is_string());
        let listed: Vec<&str> = v["columns"]
            .as_array()
            .expect("columns")
            .iter()
            .map(|c| c["name"].as_str().expect("name"))
            .collect();
        let want: Vec<String> = output::columns_of(table)
            .expect("table")
            .into_iter()
            .map(|c| c.name)
            .collect();
        assert_eq!(listed, want, "{table}");
        assert_eq!(listed[0], first);
    }
    assert!(
        output::sidecar_json(&output::Sidecar {
            project: &p,
            project_file: None,
            source: "a test",
            table: "run.json",
            view: serde_json::json!({}),
        })
        .is_err()
    );
    assert_eq!(
        output::sidecar_path(Path::new("/tmp/a-indexes.csv")),
        Path::new("/tmp/a-indexes.csv.json")
    );
}
