//! The files a run writes: one list with each file's name, columns, renderer and the
//! analyses that write it; the sidecars of the window's exports.

use super::csv::Column;
use super::tables::*;
use crate::pipeline::{Analysis, ResultKind, RoadTest, RunResults};
use crate::project::Project;

/// `i` as a run writes an ISO test's index: no leading zero, below the most ISO tests.
pub fn is_iso_index(i: &str) -> bool {
    i.parse::<usize>()
        .ok()
        .filter(|n| n.to_string() == i)
        .is_some_and(|n| n < crate::project::limits::MAX_ISO_TESTS)
}

/// How a file of [`FILES`] is made.
#[derive(Clone, Copy)]
pub enum Render {
    /// A table rendered whole from the assembled results.
    Table(fn(&Project, &RunResults) -> Result<String, String>),
    /// A time series: the command line streams its rows while the run goes (one part file
    /// per result), the window renders it whole ([`Render::Series`]'s function).
    Series(fn(&Project, &RunResults, SeriesOf) -> Result<String, String>),
    /// A file of the command line itself (`run.json`, `timings.json`, `shard.ron`).
    Meta,
}

/// Which time test a series file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeriesOf {
    Bump,
    Noise,
    Iso(usize),
}

impl SeriesOf {
    /// The result kind the series is stored under.
    pub fn kind(self) -> ResultKind {
        match self {
            SeriesOf::Bump => ResultKind::Bump,
            SeriesOf::Noise => ResultKind::Noise,
            SeriesOf::Iso(j) => ResultKind::Iso(j),
        }
    }

    /// The series' file name (`bump.csv`, `noise.csv`, `iso_<j>.csv`).
    pub fn file_name(self) -> String {
        match self {
            SeriesOf::Bump => "bump.csv".into(),
            SeriesOf::Noise => "noise.csv".into(),
            SeriesOf::Iso(j) => format!("iso_{j}.csv"),
        }
    }
}

/// One file a run (or the window's export) may write.
#[derive(Clone, Copy)]
pub struct OutputFile {
    /// The file name; `iso_<i>.csv` stands for every ISO test's series.
    pub name: &'static str,
    /// The columns of a CSV file (`None` for the JSON and RON files).
    pub columns: Option<fn() -> Vec<Column>>,
    pub render: Render,
    /// The analyses whose run writes the file: it is written when any of them runs (an
    /// empty list: every run writes it).
    pub written_by: &'static [Analysis],
    /// A condition on the project and results besides the analyses (the optimal bound's
    /// files need a bound, `study.csv` a study).
    pub only_if: Option<fn(&Project, &RunResults) -> bool>,
}

impl OutputFile {
    /// Whether a run of `analyses` writes this file for `project` and its `results`.
    pub fn written(&self, analyses: &[Analysis], project: &Project, results: &RunResults) -> bool {
        let by = self.written_by.is_empty() || self.written_by.iter().any(|a| analyses.contains(a));
        by && self.only_if.is_none_or(|f| f(project, results))
            && !matches!(self.render, Render::Meta)
    }
}

use crate::pipeline::Analysis as A;

const fn table(
    name: &'static str,
    columns: fn() -> Vec<Column>,
    render: fn(&Project, &RunResults) -> Result<String, String>,
    written_by: &'static [Analysis],
) -> OutputFile {
    OutputFile {
        name,
        columns: Some(columns),
        render: Render::Table(render),
        written_by,
        only_if: None,
    }
}

fn series_csv(p: &Project, r: &RunResults, of: SeriesOf) -> Result<String, String> {
    match of {
        SeriesOf::Bump => time_csv(p, r, |v| v.bump.as_deref()),
        SeriesOf::Noise => time_csv(p, r, |v| RoadTest::Noise.outcome(v).map(|(o, _)| &o.test)),
        SeriesOf::Iso(j) => time_csv(p, r, |v| RoadTest::Iso(j).outcome(v).map(|(o, _)| &o.test)),
    }
}

const fn series(name: &'static str, written_by: &'static [Analysis]) -> OutputFile {
    OutputFile {
        name,
        columns: Some(time_columns),
        render: Render::Series(series_csv),
        written_by,
        only_if: None,
    }
}

const fn meta(name: &'static str) -> OutputFile {
    OutputFile {
        name,
        columns: None,
        render: Render::Meta,
        written_by: &[],
        only_if: None,
    }
}

/// Every file the program writes, in the order a run writes its tables: the command line's
/// tables and series, the window's `loops.csv`, and the command line's own files.
pub const FILES: [OutputFile; 24] = [
    table(
        "variants.csv",
        variants_columns,
        |p, _| variants_csv(p, &crate::runner::models(p).unwrap_or_default()),
        &[],
    ),
    table("fr_alg1.csv", fr_alg1_columns, fr_alg1_csv, &[A::Alg1]),
    table("fr_alg2.csv", fr_alg2_columns, fr_alg2_csv, &[A::Alg2]),
    table(
        "indexes.csv",
        indexes_columns,
        indexes_csv,
        &[A::Alg1, A::Noise],
    ),
    table(
        "tradeoff.csv",
        tradeoff_columns,
        |_, r| tradeoff_csv(r),
        &[A::Tradeoff],
    ),
    table(
        "summary.csv",
        summary_columns,
        summary_csv,
        &[A::Bump, A::Noise, A::Alg1],
    ),
    table(
        "comfort.csv",
        comfort_columns,
        comfort_csv,
        &[A::Bump, A::Noise, A::Iso],
    ),
    table("psd.csv", psd_columns, psd_csv, &[A::Noise, A::Iso]),
    OutputFile {
        only_if: Some(|p, _| !p.settings.iso_tests.is_empty()),
        ..table("roads.csv", roads_columns, roads_csv, &[A::Iso])
    },
    table("modes.csv", modes_columns, modes_csv, &[]),
    OutputFile {
        only_if: Some(|p, _| p.vehicles.iter().any(|v| v.half().is_some())),
        ..table("half_modes.csv", half_modes_columns, half_modes_csv, &[])
    },
    OutputFile {
        only_if: Some(|p, _| p.vehicles.iter().any(|v| v.half().is_some())),
        ..table(
            "half_fr_alg1.csv",
            half_fr_alg1_columns,
            half_fr_alg1_csv,
            &[A::Alg1],
        )
    },
    OutputFile {
        only_if: Some(|p, _| p.vehicles.iter().any(|v| v.half().is_some())),
        ..table(
            "half_summary.csv",
            half_summary_columns,
            half_summary_csv,
            &[A::Bump, A::Noise, A::Iso],
        )
    },
    OutputFile {
        only_if: Some(|p, _| p.vehicles.iter().any(|v| v.half().is_some())),
        ..table(
            "half_indexes.csv",
            half_indexes_columns,
            half_indexes_csv,
            &[A::Alg1, A::Noise],
        )
    },
    OutputFile {
        only_if: Some(|_, r| r.bound.is_some()),
        ..table(
            "frontier.csv",
            frontier_columns,
            |_, r| frontier_csv(r),
            &[A::Bound],
        )
    },
    OutputFile {
        only_if: Some(|_, r| r.bound.is_some()),
        ..table(
            "time_plane.csv",
            time_plane_columns,
            time_plane_csv,
            &[A::Bound],
        )
    },
    OutputFile {
        only_if: Some(|p, _| !p.studies.is_empty()),
        ..table("study.csv", study_columns, |_, r| study_csv(r), &[A::Study])
    },
    series("bump.csv", &[A::Bump]),
    series("noise.csv", &[A::Noise]),
    series("iso_<i>.csv", &[A::Iso]),
    table("loops.csv", loops_columns, loops_csv, &[A::Loops]),
    meta("run.json"),
    meta("timings.json"),
    meta("shard.ron"),
];

/// The entry of [`FILES`] of the file `name` (`iso_3.csv` is the ISO series' entry).
pub fn file(name: &str) -> Option<&'static OutputFile> {
    let is_iso = name
        .strip_prefix("iso_")
        .and_then(|r| r.strip_suffix(".csv"))
        .is_some_and(is_iso_index);
    let key = if is_iso { "iso_<i>.csv" } else { name };
    FILES.iter().find(|f| f.name == key)
}

/// The time series a run of `analyses` writes for `project`, in project order.
pub fn series_written(project: &Project, analyses: &[Analysis]) -> Vec<SeriesOf> {
    let mut out = Vec::new();
    for f in &FILES {
        if !matches!(f.render, Render::Series(_))
            || !f.written_by.iter().any(|a| analyses.contains(a))
        {
            continue;
        }
        match f.name {
            "bump.csv" => out.push(SeriesOf::Bump),
            "noise.csv" => out.push(SeriesOf::Noise),
            _ => out.extend((0..project.settings.iso_tests.len()).map(SeriesOf::Iso)),
        }
    }
    out
}

/// The tables (not the series) a run of `analyses` writes, rendered, in [`FILES`] order.
pub fn tables_written(
    project: &Project,
    analyses: &[Analysis],
    results: &RunResults,
) -> Vec<(&'static str, Result<String, String>)> {
    FILES
        .iter()
        .filter(|f| f.written(analyses, project, results))
        .filter_map(|f| match f.render {
            Render::Table(render) => Some((f.name, render(project, results))),
            _ => None,
        })
        .collect()
}

/// The columns of the CSV file `name` (`iso_3.csv` is an ISO test's series); `None` for a
/// file that is not a table.
pub fn columns_of(name: &str) -> Option<Vec<Column>> {
    file(name)?.columns.map(|c| c())
}

/// How the numbers of every CSV file are written (the `numbers` entry of `run.json` and of
/// the sidecars).
pub const NUMBERS_NOTE: &str = "SI units as each column's unit says; numbers in the shortest \
    decimal that reads back to the same f64 (at most 17 significant digits, an exponent \
    below 1e-5 and from 1e16 on, no .0 on whole numbers, -0 written 0); counts as integers; an \
    empty field: not computed or not applicable";

/// The columns of the files in `names` (the tables among them) as `run.json` lists them:
/// file name → columns.
pub fn columns_json<'a>(names: impl IntoIterator<Item = &'a str>) -> serde_json::Value {
    let map: serde_json::Map<String, serde_json::Value> = names
        .into_iter()
        .filter_map(|n| Some((n.to_string(), serde_json::to_value(columns_of(n)?).ok()?)))
        .collect();
    serde_json::Value::Object(map)
}

/// What an exported CSV file's sidecar describes (see [`sidecar_json`]).
pub struct Sidecar<'a> {
    pub project: &'a Project,
    /// The project's file, when it has one.
    pub project_file: Option<&'a std::path::Path>,
    /// Where the table comes from (e.g. the window's tab).
    pub source: &'a str,
    /// The command line's file of the same table (`fr_alg1.csv`), or the window's own
    /// (`loops.csv`); its columns are the CSV's.
    pub table: &'a str,
    /// What the view chose that the table depends on (the road shown, the loops' motion).
    pub view: serde_json::Value,
}

/// The sidecar of an exported CSV file `<name>.csv`, written beside it as
/// `<name>.csv.json` ([`sidecar_path`]): the program and its version, the project's name
/// and file, the table and where it comes from, the conventions of the indexes, the
/// project's settings, how numbers are written and every column with its unit and meaning.
pub fn sidecar_json(s: &Sidecar) -> Result<String, String> {
    let st = &s.project.settings;
    let columns =
        columns_of(s.table).ok_or_else(|| format!("no description of the table {}", s.table))?;
    let value = serde_json::json!({
        "program": "suspension-workbench",
        "version": env!("CARGO_PKG_VERSION"),
        "project_name": s.project.name,
        "project_file": s.project_file.map(|p| p.display().to_string()),
        "source": s.source,
        "table": s.table,
        "view": s.view,
        "conventions": {
            "estimator": format!("{:?}", st.estimator),
            "integrand": format!("{:?}", st.integrand),
            "comfort_integrand": crate::analysis::comfort_integrand(st),
            "reference": st.reference,
            "summary": crate::analysis::settings_summary(st),
        },
        "settings": st,
        "numbers": NUMBERS_NOTE,
        "columns": columns,
    });
    serde_json::to_string_pretty(&value)
        .map(|t| t + "\n")
        .map_err(|e| e.to_string())
}

/// The sidecar of the CSV file `csv`: its name with `.json` added (`a.csv` → `a.csv.json`).
pub fn sidecar_path(csv: &std::path::Path) -> std::path::PathBuf {
    let mut name = csv.file_name().unwrap_or_default().to_os_string();
    name.push(".json");
    csv.with_file_name(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_file_is_listed_once_and_every_csv_has_its_columns() {
        let mut names: Vec<&str> = FILES.iter().map(|f| f.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), FILES.len());
        for f in &FILES {
            assert_eq!(f.columns.is_some(), f.name.ends_with(".csv"), "{}", f.name);
            if let Some(c) = f.columns {
                assert!(!c().is_empty(), "{}", f.name);
            }
        }
        assert_eq!(file("iso_3.csv").map(|f| f.name), Some("iso_<i>.csv"));
        assert!(file("iso_03.csv").is_none());
        assert!(file("notes.txt").is_none());
    }

    #[test]
    fn a_run_writes_the_files_of_its_analyses() {
        let p = crate::project::examples::default_project();
        let r = RunResults::default();
        let names = |a: &[Analysis]| -> Vec<&str> {
            FILES
                .iter()
                .filter(|f| f.written(a, &p, &r))
                .map(|f| f.name)
                .collect()
        };
        assert_eq!(
            names(&[A::Alg2]),
            ["variants.csv", "fr_alg2.csv", "modes.csv"]
        );
        // No bound in the results: its files are not written even when asked for.
        assert!(!names(&[A::Bound]).contains(&"frontier.csv"));
        assert!(names(&[A::Bump]).contains(&"bump.csv"));
        assert_eq!(
            series_written(&p, &[A::Bump, A::Noise]),
            [SeriesOf::Bump, SeriesOf::Noise]
        );
    }
}
