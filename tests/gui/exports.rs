//! Exports from the window: a tab's CSV with its sidecar, every tab's CSV, the same tables
//! as the command line, figures (SVG, PDF, PNG, clipboard) and the report, and no export
//! where a tab has no plot.

use std::path::Path;
use std::time::Duration;

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use suspension_print::figure::views::View;
use suspension_window::commands::Command;
use suspension_window::{Startup, WorkbenchApp};

use crate::harness::{
    coarse_project, harness_on, harness_with, open_tab, run_all_and_wait, step_until, write_project,
};

/// Fields of one CSV line (commas inside double quotes do not split).
fn csv_fields(line: &str) -> usize {
    let mut quoted = false;
    1 + line
        .chars()
        .filter(|c| {
            if *c == '"' {
                quoted = !quoted;
            }
            *c == ',' && !quoted
        })
        .count()
}

/// "Export plot data as CSV..." through the window: the tab's table goes to the suggested
/// file, and beside it its sidecar `<name>.csv.json` names the program's version, the project
/// and its file, the table, the settings and every column of the CSV; every number reads
/// back to the text written.
#[test]
fn the_window_exports_a_csv_file_with_its_sidecar() {
    use suspension_engine::output;
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "p.ron", &coarse_project());
    let mut h = harness_with(Startup {
        path: Some(path.clone()),
        fresh_prefs: true,
        in_app_file_prompt: true,
        ..Default::default()
    });
    run_all_and_wait(&mut h);
    open_tab(&mut h, View::Indexes);
    h.state_mut().push(Command::ExportCsv);
    h.run_steps(3);
    assert!(h.query_by_label("File name (or a full path):").is_some());
    h.get_by_label("OK").click();
    step_until(&mut h, Duration::from_secs(60), |a| {
        a.status().starts_with("Exported")
    });
    let csv_path = dir.path().join("p-indexes.csv");
    let csv = std::fs::read_to_string(&csv_path).expect("the CSV file");
    let p = h.state().project().clone();
    let want =
        suspension_window::views::tab_csv(View::Indexes, &p, h.state().results()).expect("csv");
    assert_eq!(csv, want);
    let sidecar = output::sidecar_path(&csv_path);
    assert_eq!(sidecar, dir.path().join("p-indexes.csv.json"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sidecar).expect("the sidecar"))
            .expect("the sidecar parses");
    assert_eq!(json["program"], "suspension-workbench");
    assert_eq!(json["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(json["project_name"], p.name.as_str());
    assert_eq!(json["project_file"], path.display().to_string());
    assert_eq!(json["table"], "indexes.csv");
    assert_eq!(
        json["conventions"]["reference"],
        p.settings.reference.as_str()
    );
    assert_eq!(json["settings"]["reference"], p.settings.reference.as_str());
    let columns = json["columns"].as_array().expect("columns");
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    assert_eq!(columns.len(), header.len());
    for (c, h) in columns.iter().zip(&header) {
        assert_eq!(c["name"], *h);
        assert!(c["unit"].as_str().is_some_and(|u| !u.is_empty()), "{h}");
        assert!(
            c["description"].as_str().is_some_and(|d| !d.is_empty()),
            "{h}"
        );
    }
    for line in csv.lines().skip(1) {
        for (field, c) in line.split(',').zip(columns) {
            if c["unit"] == "text" || field.is_empty() {
                continue;
            }
            let x: f64 = field.parse().unwrap_or_else(|e| panic!("{field}: {e}"));
            assert_eq!(output::format_num(x).as_deref(), Some(field));
        }
    }
    // Every tab's export has a sidecar describing exactly its CSV's columns.
    let opts = h.state_mut().view_options_mut().clone();
    for tab in View::ALL {
        let (csv, json) =
            suspension_window::views::tab_export(tab, &p, h.state().results(), &opts, None)
                .unwrap_or_else(|e| panic!("{tab:?}: {e}"));
        let json: serde_json::Value = serde_json::from_str(&json).expect("parses");
        let names: Vec<&str> = json["columns"]
            .as_array()
            .expect("columns")
            .iter()
            .map(|c| c["name"].as_str().expect("name"))
            .collect();
        let header = csv::ReaderBuilder::new()
            .from_reader(csv.as_bytes())
            .headers()
            .expect("header")
            .clone();
        assert_eq!(header.iter().collect::<Vec<_>>(), names, "{tab:?}");
        assert!(json["project_file"].is_null());
    }
}

#[test]
fn every_tab_exports_its_data_as_csv() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = write_project(dir.path(), "p.ron", &coarse_project());
    let mut h = harness_on(&path);
    run_all_and_wait(&mut h);
    let p = h.state().project().clone();
    let n = p.variants.len();
    // The studies' CSV has a row per study point, the bound's a row per weight (this
    // project has neither; their own tests).
    for tab in View::ALL
        .into_iter()
        .filter(|t| !matches!(t, View::Studies | View::Bound))
    {
        let csv = suspension_window::views::tab_csv(tab, &p, h.state().results()).expect("csv");
        let lines: Vec<&str> = csv.lines().filter(|l| !l.starts_with('#')).collect();
        let rows = if tab == View::Tradeoff {
            p.settings.tradeoff.points
        } else {
            n
        };
        assert!(lines.len() > rows, "{tab:?}: {} lines", lines.len());
        let cols = csv_fields(lines[0]);
        for l in &lines[1..] {
            assert_eq!(csv_fields(l), cols, "{tab:?}: {l}");
        }
        if tab == View::Loops {
            // Every variant's damper, in project order: the first is passive, one curve.
            let first = &p.variants[0];
            assert!(
                lines[1].starts_with(&format!("{},c = ", first.name)),
                "{}",
                lines[1]
            );
        }
        if tab != View::Tradeoff {
            for v in &p.variants {
                assert!(csv.contains(&v.name), "{tab:?} lacks {}", v.name);
            }
        }
    }
}

#[test]
fn cli_and_window_write_the_same_tables() {
    let dir = tempfile::tempdir().expect("temp dir");
    let p = coarse_project();
    let path = write_project(dir.path(), "p.ron", &p);
    let out = dir.path().join("out");
    let args = [
        "run",
        path.to_str().expect("utf-8 path"),
        "--out",
        out.to_str().expect("utf-8 path"),
        "--only",
        "alg1,noise,bump,tradeoff",
    ];
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_suspension-workbench"))
        .args(args)
        .status()
        .expect("run the program");
    assert!(status.success(), "{status}");
    let mut h = harness_on(&path);
    run_all_and_wait(&mut h);
    let r = h.state().results();
    for (tab, file) in [
        (View::Indexes, "indexes.csv"),
        (View::ComfortFr, "fr_alg1.csv"),
        (View::Tradeoff, "tradeoff.csv"),
        (View::Checks, "summary.csv"),
    ] {
        let cli = std::fs::read_to_string(out.join(file)).expect("CLI file");
        let gui = suspension_window::views::tab_csv(tab, &p, r).expect("csv");
        assert_eq!(gui, cli, "{file}: the window and the command line disagree");
    }
}

#[test]
fn the_default_project_is_titled_by_its_name_and_ctrl_e_on_checks_says_there_is_no_plot() {
    let mut h = harness_with(Startup {
        fresh_prefs: true,
        in_app_file_prompt: true,
        ..Default::default()
    });
    h.step();
    let name = h.state().project().name.clone();
    assert!(
        h.state().title().starts_with(&format!("{name} - ")),
        "{}",
        h.state().title()
    );
    open_tab(&mut h, View::Checks);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::E);
    h.step();
    h.step();
    let msg = h.state().error_message().unwrap_or_default().to_string();
    assert!(msg.contains("no plot to export"), "{msg}");
    assert!(
        h.query_by_label("Export plot as PNG").is_none(),
        "a path was asked for anyway"
    );
}

/// Type `path` into the in-app file prompt (over the suggested name), confirm, and wait
/// for the export to be written.
fn save_in_prompt(h: &mut Harness<'_, WorkbenchApp>, path: &Path) {
    h.get_by_label("File name (or a full path):").focus();
    h.run_steps(1);
    // The suggested name is selected first, so typing replaces it.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run_steps(1);
    h.get_by_label("File name (or a full path):")
        .type_text(&path.display().to_string());
    h.run_steps(2);
    h.get_by_label("OK").click();
    h.run_steps(2);
    step_until(h, Duration::from_secs(60), |a| {
        a.status().starts_with("Exported") || a.error_message().is_some()
    });
    assert!(
        h.state().error_message().is_none(),
        "{:?}",
        h.state().error_message()
    );
}

/// Export the current tab's figure through the dialog and the in-app file prompt.
fn export_figure_to(h: &mut Harness<'_, WorkbenchApp>, path: &Path) {
    h.get_by_label("Figure…").click();
    h.run_steps(3);
    assert!(h.query_by_label("Export figure").is_some(), "no dialog");
    h.get_by_label("Save…").click();
    h.run_steps(3);
    save_in_prompt(h, path);
}

#[test]
fn a_figure_exports_from_the_results_with_the_hidden_variants_and_the_zoom() {
    use suspension_print::figure::Format as FigureFormat;
    let dir = tempfile::tempdir().expect("temp dir");
    let mut h = harness_with(Startup {
        project: Some(coarse_project()),
        fresh_prefs: true,
        in_app_file_prompt: true,
        ..Default::default()
    });
    run_all_and_wait(&mut h);
    open_tab(&mut h, View::ComfortFr);
    // A legend click hides a variant; the figure leaves it out.
    let hidden = h.state().project().variants[3].name.clone();
    h.state_mut()
        .view_options_mut()
        .hidden
        .insert(hidden.clone());
    h.run_steps(2);
    h.state_mut().prefs_mut().figure.format = FigureFormat::Svg;
    let svg_path = dir.path().join("comfort.svg");
    export_figure_to(&mut h, &svg_path);
    let svg = std::fs::read_to_string(&svg_path).expect("svg written");
    let tree = suspension_print::figure::parse_svg(&svg).expect("valid SVG");
    assert!(tree.size().width() > 100.0);
    assert!(svg.contains("frequency [Hz]"));
    for v in &h.state().project().variants {
        let named = svg.contains(&format!(">\n{}\n</text>", v.name));
        assert_eq!(named, v.name != hidden, "legend entry of '{}'", v.name);
    }
    // PDF of the same tab: a PDF file.
    h.state_mut().prefs_mut().figure.format = FigureFormat::Pdf;
    let pdf_path = dir.path().join("comfort.pdf");
    export_figure_to(&mut h, &pdf_path);
    let pdf = std::fs::read(&pdf_path).expect("pdf written");
    assert!(pdf.starts_with(b"%PDF-"), "not a PDF");
    // PNG at 150 dpi of a page-wide figure: 170 mm is 1004 pixels.
    h.state_mut().prefs_mut().figure.format = FigureFormat::Png;
    h.state_mut().prefs_mut().figure.dpi = 150.0;
    let png_path = dir.path().join("comfort.png");
    export_figure_to(&mut h, &png_path);
    let img = image::open(&png_path).expect("png written");
    assert!(
        (i64::from(img.width()) - 1004).abs() <= 1,
        "{} px",
        img.width()
    );
    // The job the window hands to the worker carries the plots' zoom: here each plot's
    // own fitted range, in Hz.
    let job = h.state().figure_job_for_tests().expect("a figure");
    let z = job.view.zoom.first().copied().flatten().expect("a zoom");
    assert!(z.x[0] > 0.1 && z.x[1] < 100.0, "{z:?}");
    // Copy to the clipboard: the image is handed over and the status says so.
    h.state_mut().push(Command::CopyFigure);
    h.run_steps(2);
    step_until(&mut h, Duration::from_secs(60), |a| {
        a.status().starts_with("Copied the figure")
    });
}

#[test]
fn the_report_exports_from_the_window_without_running_again() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut h = harness_with(Startup {
        project: Some(coarse_project()),
        fresh_prefs: true,
        in_app_file_prompt: true,
        ..Default::default()
    });
    run_all_and_wait(&mut h);
    let jobs = h.state().jobs_started().len();
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::R,
    );
    h.run_steps(3);
    let path = dir.path().join("report.html");
    save_in_prompt(&mut h, &path);
    assert_eq!(h.state().jobs_started().len(), jobs, "the report ran jobs");
    let html = std::fs::read_to_string(&path).expect("report written");
    for id in suspension_print::report::SECTION_IDS {
        assert!(html.contains(&format!("id=\"{id}\"")), "no section {id}");
    }
    let figures =
        suspension_print::figure::FigureKind::all(h.state().project(), h.state().results());
    assert_eq!(html.matches("<svg").count(), figures.len());
    // No run of its own to time (not "All jobs 0.000 s"), and only the analyses this
    // project has (no optimal bound, no studies).
    assert!(html.contains("Not recorded"), "run times");
    assert!(!html.contains("All jobs"), "a timing table of no run");
    let program = &html[html.find("<dt>Analyses</dt>").expect("analyses")..];
    let program = &program[..program.find("</dd>").expect("dd")];
    assert!(
        !program.contains("optimal bound") && !program.contains("parameter studies"),
        "{program}"
    );
}
