//! The HTML report: `report` run as a real process on a coarse copy of the book study (its
//! sections, one inline SVG figure per figure kind, no external reference), its index table
//! against the `indexes.csv` of `run`, the escaping of project text, bad input (exit 2,
//! nothing written) and, when `/usr/bin/chromium` is installed, the report as a headless
//! browser reads it.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use common::{exec, read, stderr, tempdir};
use suspension_engine::pipeline::{Analysis, RunResults};
use suspension_engine::project::{IsoRoad, IsoTest, Project, RoadClass, examples, save_file};
use suspension_engine::runner::{self};
use suspension_print::figure::FigureKind;
use suspension_print::report::{self, ReportMeta, SECTION_IDS};
use tempfile::TempDir;

const CHROMIUM: &str = "/usr/bin/chromium";

/// The shared coarse book study with 10 sweep points, a 6 s random road, 5 trade-off points
/// and two ISO 8608 roads (every figure kind but the bound's, the studies' and the MR
/// loops'), in about a second.
fn project() -> Project {
    let mut p = examples::coarse_book_study();
    let s = &mut p.settings;
    s.sine_sweep.points = 10;
    s.noise.duration_s = 6.0;
    s.noise.skip_s = 1.0;
    s.tradeoff.points = 5;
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

fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 path")
}

/// The coarse project saved, `report` and `run` of it, and its results in this process.
struct Fixture {
    _dir: TempDir,
    project: Project,
    /// The report's path and text.
    report: PathBuf,
    html: String,
    /// The folder `run` wrote.
    run: PathBuf,
    results: RunResults,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let dir = tempdir();
        let project = project();
        let file = dir.path().join("book.ron");
        save_file(&project, &file).unwrap_or_else(|e| panic!("{e}"));
        let report = dir.path().join("report.html");
        let o = exec(&["report", s(&file), "--out", s(&report)]);
        assert_eq!(o.status.code(), Some(0), "report failed:\n{}", stderr(&o));
        assert!(stderr(&o).contains("wrote"), "{}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
        let run = dir.path().join("run");
        let o = exec(&["run", s(&file), "--out", s(&run)]);
        assert_eq!(o.status.code(), Some(0), "run failed:\n{}", stderr(&o));
        let results =
            runner::run_project(&project, &Analysis::ALL, &|_| {}, &AtomicBool::new(false))
                .unwrap_or_else(|e| panic!("{e}"));
        Fixture {
            html: read(&report),
            _dir: dir,
            project,
            report,
            run,
            results,
        }
    })
}

/// Undo the character references the report (or a browser's serialisation) writes.
fn unescape(text: &str) -> String {
    text.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&#x27;", "'")
        .replace("&nbsp;", "\u{a0}")
        .replace("&amp;", "&")
}

/// Text of an element's content with the tags inside dropped.
fn strip_tags(html: &str) -> String {
    let mut out = String::new();
    let mut in_tag = false;
    for c in html.chars() {
        match c {
            '<' => in_tag = true,
            '>' => in_tag = false,
            c if !in_tag => out.push(c),
            _ => {}
        }
    }
    unescape(&out)
}

/// The cells of table `id` of `html`, row by row: each cell's text and its `title`.
fn table_cells(html: &str, id: &str) -> Vec<Vec<(String, Option<String>)>> {
    let at = html
        .find(&format!("id=\"{id}\""))
        .unwrap_or_else(|| panic!("no table id=\"{id}\""));
    let start = html[..at].rfind("<table").expect("<table");
    let end = at + html[at..].find("</table>").expect("</table>");
    let body = &html[start..end];
    let mut rows = Vec::new();
    for tr in body.split("<tr").skip(1) {
        let tr = tr.split("</tr>").next().unwrap_or("");
        let mut cells = Vec::new();
        let mut rest = tr;
        while let Some(i) = [rest.find("<td"), rest.find("<th")]
            .into_iter()
            .flatten()
            .min()
        {
            let open_end = i + rest[i..].find('>').expect("cell tag end") + 1;
            let tag = &rest[i..open_end];
            let title = tag.find("title=\"").map(|k| {
                let v = &tag[k + 7..];
                v[..v.find('"').unwrap_or(v.len())].to_string()
            });
            let close = open_end
                + [
                    rest[open_end..].find("</td>"),
                    rest[open_end..].find("</th>"),
                ]
                .into_iter()
                .flatten()
                .min()
                .expect("cell end");
            cells.push((strip_tags(&rest[open_end..close]), title));
            rest = &rest[close + 5..];
        }
        rows.push(cells);
    }
    rows
}

/// The text of each cell of table `id` of `html`.
fn table(html: &str, id: &str) -> Vec<Vec<String>> {
    table_cells(html, id)
        .into_iter()
        .map(|row| row.into_iter().map(|(text, _)| text).collect())
        .collect()
}

/// The table `id` of `html` with each cell read as its full value: a number's `title` (the
/// whole number a cell shows rounded), a header's `title` up to its ':' (the CSV name), else
/// the cell's text.
fn table_values(html: &str, id: &str) -> Vec<Vec<String>> {
    table_cells(html, id)
        .into_iter()
        .enumerate()
        .map(|(r, row)| {
            row.into_iter()
                .map(|(text, title)| match title {
                    Some(t) if r == 0 => t.split(':').next().unwrap_or("").to_string(),
                    Some(t) if t.parse::<f64>().is_ok() => t,
                    _ => text,
                })
                .collect()
        })
        .collect()
}

/// A CSV file as rows of cells, the header first.
fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    let text = read(path);
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(text.as_bytes());
    r.records()
        .map(|rec| {
            rec.unwrap_or_else(|e| panic!("{}: {e}", path.display()))
                .iter()
                .map(str::to_string)
                .collect()
        })
        .collect()
}

/// The `<figure>` element of `kind` in `html` (from its start tag to its end tag).
fn figure_element(html: &str, kind: FigureKind) -> &str {
    let id = report::figure_id(kind);
    let at = html
        .find(&format!("<figure id=\"{id}\""))
        .unwrap_or_else(|| panic!("no <figure id=\"{id}\">"));
    let end = at + html[at..].find("</figure>").expect("</figure>");
    &html[at..end]
}

/// Every section, every figure with its inline SVG and caption, the index table.
fn assert_complete(html: &str, f: &Fixture, what: &str) {
    for id in SECTION_IDS {
        assert!(
            html.contains(&format!("<section id=\"{id}\"")),
            "{what}: no section {id}"
        );
    }
    let kinds = FigureKind::all(&f.project, &f.results);
    assert!(kinds.len() >= 12, "{kinds:?}");
    assert_eq!(
        html.matches("<figure").count(),
        kinds.len(),
        "{what}: one <figure> per figure kind"
    );
    for kind in kinds {
        let fig = figure_element(html, kind);
        assert!(fig.contains("<svg"), "{what}: {kind:?} has no inline <svg");
        assert!(fig.contains("</svg>"), "{what}: {kind:?}: unclosed <svg");
        assert!(
            fig.contains("<figcaption>"),
            "{what}: {kind:?} has no caption"
        );
    }
    assert!(html.contains(&format!("id=\"{}\"", report::INDEX_TABLE_ID)));
}

#[test]
fn the_report_holds_every_section_and_figure_and_nothing_external() {
    let f = fixture();
    let html = &f.html;
    assert!(html.starts_with("<!DOCTYPE html>"), "{}", &html[..40]);
    assert!(html.trim_end().ends_with("</html>"));
    assert_complete(html, f, "report");
    assert!(html.contains(env!("CARGO_PKG_VERSION")));
    assert!(html.contains(" UTC</time>"), "the date it was made");
    assert!(html.contains("Book study: motorcycle front"));
    assert!(html.contains("book.ron"), "the file it came from");
    // Units from the field table; the settings and conventions.
    for needle in [
        "Sprung mass M (kg)",
        "Spring stiffness k (N/m)",
        "Damping c (N·s/m)",
        "c_min (N·s/m)",
        "VarianceGain",
        "GainSquared",
        "Comfort integrand",
        "Wk (vertical)",
        "Time step dt",
        "Frequency grid (log-spaced)",
        "ISO 8608 class B at 20 m/s",
        "settings.noise.seed",
        "<style>",
        "@media print",
        "break-before: page",
    ] {
        assert!(html.contains(needle), "no {needle:?} in the report");
    }
    // Nothing to fetch: no scripts, style sheets, images or links out of the file.
    let lower = html.to_lowercase();
    for bad in [
        "<script",
        "<link",
        "<img",
        "<iframe",
        "<object",
        "<embed",
        " src=",
        "@import",
        "url(http",
        "url(file",
        "href=\"http",
        "href=\"file",
        "href='http",
        "xlink:href=\"http",
        "xlink:href=\"file",
    ] {
        assert!(!lower.contains(bad), "the report holds {bad:?}");
    }
    for (i, _) in lower.match_indices("href=") {
        let rest = &lower[i + 5..];
        assert!(
            rest.starts_with("\"#") || rest.starts_with("'#"),
            "a link out of the file: {}",
            &lower[i..(i + 60).min(lower.len())]
        );
    }
    // Checks with their margins, run times.
    let checks = table(html, "check-table");
    assert_eq!(checks[0][6], "Margin");
    assert_eq!(checks.len() - 1, 3 * f.project.variants.len(), "{checks:?}");
    let timings = table(html, "timing-table");
    assert!(timings.iter().any(|r| r[0] == "All jobs"), "{timings:?}");
    assert!(timings.iter().any(|r| r[1] == "alg1"), "{timings:?}");
    // Only the analyses the project has (this one has no optimal bound).
    let program = &html[html.find("<dt>Analyses</dt>").expect("analyses")..];
    let program = &program[..program.find("</dd>").expect("dd")];
    assert!(!program.contains("optimal bound"), "{program}");
}

#[test]
fn the_index_table_equals_indexes_csv() {
    let f = fixture();
    // Every value of the table is the file's (the whole number on hover), shown to four
    // significant digits, headed as the window names the indexes.
    let from_report = table_values(&f.html, report::INDEX_TABLE_ID);
    let from_run = csv_rows(&f.run.join("indexes.csv"));
    assert_eq!(from_report.len(), 1 + f.project.variants.len());
    assert_eq!(
        from_report, from_run,
        "the report's index table is not indexes.csv"
    );
    let shown = table(&f.html, report::INDEX_TABLE_ID);
    assert_eq!(shown[0][1], "J̃c (freq.)");
    for (row, full) in shown.iter().zip(&from_run).skip(1) {
        for (cell, value) in row.iter().zip(full) {
            if let (Ok(a), Ok(b)) = (cell.parse::<f64>(), value.parse::<f64>()) {
                assert!(
                    (a - b).abs() <= 5e-4 * b.abs().max(1e-300),
                    "{cell} shows {value}"
                );
                let digits = cell.chars().filter(|c| c.is_ascii_digit()).count();
                assert!(digits <= 5, "{cell}: more than four significant digits");
            }
        }
    }
    // The reference row is marked, and every normalised value below 1 is highlighted.
    let reference = &f.project.settings.reference;
    let rows: Vec<&str> = f
        .html
        .split("<tr")
        .filter(|r| r.contains("class=\"reference\""))
        .collect();
    assert!(
        rows.iter()
            .any(|r| r.contains(&format!(">{reference}</td>"))),
        "the reference row is not marked"
    );
    let header = &from_run[0];
    let mut below = 0;
    for row in &from_run[1..] {
        for (c, cell) in row.iter().enumerate() {
            let normalised = header[c].starts_with("jt_") || header[c].starts_with("j_");
            if normalised && cell.parse::<f64>().is_ok_and(|x| x < 1.0) {
                below += 1;
                assert!(
                    f.html
                        .contains(&format!("<td class=\"num below-one\" title=\"{cell}\">")),
                    "{cell} ({}) is not highlighted",
                    header[c]
                );
            }
        }
    }
    assert!(below > 0, "the book study has indexes below 1");
    assert_eq!(f.html.matches("below-one\"").count(), below);
}

#[test]
fn project_text_is_escaped() {
    let f = fixture();
    let mut p = f.project.clone();
    let evil_name = "<script>alert(\"x\")</script> & 'Co'";
    p.name = evil_name.into();
    p.description = "Tom & \"Jerry\" </p><img src=x onerror=alert(1)> 'quoted'".into();
    p.vehicles[0].description = "<b>bold</b> & more".into();
    p.variants[1].name = "c<nom>&\"x\"".into();
    p.settings.reference = p.variants[1].name.clone();
    let html = report::html(
        &p,
        Some(Path::new("a<b>&.ron")),
        &f.results,
        &ReportMeta::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    for raw in [
        "<script",
        "<img",
        "<b>bold",
        "c<nom>",
        "a<b>&.ron",
        "alert(\"x\")",
    ] {
        assert!(!html.contains(raw), "unescaped {raw:?}");
    }
    for escaped in [
        "&lt;script&gt;alert(&quot;x&quot;)&lt;/script&gt; &amp; &#39;Co&#39;",
        "Tom &amp; &quot;Jerry&quot; &lt;/p&gt;&lt;img src=x onerror=alert(1)&gt; &#39;quoted&#39;",
        "&lt;b&gt;bold&lt;/b&gt; &amp; more",
        "c&lt;nom&gt;&amp;&quot;x&quot;",
        "a&lt;b&gt;&amp;.ron",
    ] {
        assert!(html.contains(escaped), "no {escaped:?}");
    }
    // Without a date, the same inputs give the same document.
    let again = report::html(
        &p,
        Some(Path::new("a<b>&.ron")),
        &f.results,
        &ReportMeta::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(html, again);
    assert!(!html.contains("made-at"));
}

#[test]
fn a_report_of_some_analyses_is_complete_too() {
    let f = fixture();
    let dir = tempdir();
    let file = dir.path().join("book.ron");
    save_file(&f.project, &file).unwrap_or_else(|e| panic!("{e}"));
    let out = dir.path().join("alg1.html");
    let o = exec(&["report", s(&file), "--out", s(&out), "--only", "alg1,bump"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let html = read(&out);
    for id in SECTION_IDS {
        assert!(html.contains(&format!("<section id=\"{id}\"")), "no {id}");
    }
    assert!(html.contains("Algorithm 1 (sine sweep), bump test"));
    let rows = table(&html, report::INDEX_TABLE_ID);
    assert_eq!(rows.len(), 1 + f.project.variants.len());
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let dir = tempdir();
    let out = dir.path().join("report.html");
    // Not a project.
    let bad = dir.path().join("bad.ron");
    std::fs::write(&bad, "(version: 4, name: ").expect("write");
    let o = exec(&["report", s(&bad), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("error"), "{}", stderr(&o));
    assert!(!out.exists());
    // A project that does not validate.
    let mut p = project();
    p.vehicles[0].m_body_kg = -1.0;
    let invalid = dir.path().join("invalid.ron");
    save_file(&p, &invalid).unwrap_or_else(|e| panic!("{e}"));
    let o = exec(&["report", s(&invalid), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("m_body_kg"), "{}", stderr(&o));
    assert!(!out.exists());
    // A missing project file.
    let o = exec(&["report", s(&dir.path().join("none.ron")), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!out.exists());
    // A budget too small for the run.
    let good = dir.path().join("good.ron");
    save_file(&project(), &good).unwrap_or_else(|e| panic!("{e}"));
    let o = exec(&["report", s(&good), "--out", s(&out), "--max-steps", "1000"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("budget"), "{}", stderr(&o));
    assert!(!out.exists());
    // An unknown analysis.
    let o = exec(&["report", s(&good), "--out", s(&out), "--only", "alg9"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!out.exists());
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .expect("list")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.iter().all(|n| n.ends_with(".ron")),
        "left behind: {names:?}"
    );
}

#[test]
fn an_out_path_in_a_missing_folder_or_on_a_folder_is_refused_before_the_run() {
    let dir = tempdir();
    let good = dir.path().join("good.ron");
    save_file(&project(), &good).unwrap_or_else(|e| panic!("{e}"));
    let missing = dir.path().join("no-such-folder").join("report.html");
    let started = Instant::now();
    let o = exec(&["report", s(&good), "--out", s(&missing)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("no-such-folder") && e.contains("does not exist"),
        "not a clear message: {e}"
    );
    assert!(!e.contains("jobs done"), "the run started: {e}");
    assert!(!dir.path().join("no-such-folder").exists());
    assert!(started.elapsed() < Duration::from_secs(20));
    // A folder where the file should be.
    let o = exec(&["report", s(&good), "--out", s(dir.path())]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is a folder"), "{}", stderr(&o));
    // The library says the same.
    let err = report::write_file(&missing, "<!DOCTYPE html>").expect_err("missing folder");
    assert!(err.to_string().contains("does not exist"), "{err}");
    assert!(!missing.exists());
}

/// Run chromium headless on `args` (a fresh profile, no network services), with a bound on
/// the time; `None` when it did not finish.
fn chromium(args: &[&str], profile: &Path) -> Option<Output> {
    let mut cmd = Command::new(CHROMIUM);
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-dev-shm-usage",
    ])
    .arg(format!("--user-data-dir={}", profile.display()))
    .args(args)
    .stdin(Stdio::null())
    .stdout(Stdio::piped())
    .stderr(Stdio::piped());
    let child = cmd.spawn().unwrap_or_else(|e| panic!("{CHROMIUM}: {e}"));
    let (tx, rx) = std::sync::mpsc::channel();
    let id = child.id();
    std::thread::spawn(move || {
        let _ = tx.send(child.wait_with_output());
    });
    match rx.recv_timeout(Duration::from_secs(120)) {
        Ok(o) => Some(o.unwrap_or_else(|e| panic!("{CHROMIUM}: {e}"))),
        Err(_) => {
            let _ = Command::new("kill").arg(id.to_string()).status();
            None
        }
    }
}

#[test]
fn a_headless_browser_reads_the_sections_figures_and_index_table() {
    if !Path::new(CHROMIUM).exists() {
        println!("skipped: {CHROMIUM} is not installed (apt-get install chromium)");
        return;
    }
    let f = fixture();
    let profile = tempdir();
    let url = format!("file://{}", f.report.display());
    let o = chromium(&["--dump-dom", &url], profile.path()).expect("chromium finished");
    assert!(o.status.success(), "chromium: {}", stderr(&o));
    let dom = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(dom.contains("<body>"), "no DOM: {}", stderr(&o));
    assert_complete(&dom, f, "DOM");
    let kinds = FigureKind::all(&f.project, &f.results);
    assert!(dom.matches("<svg").count() >= kinds.len());
    let from_dom = table_values(&dom, report::INDEX_TABLE_ID);
    let from_run = csv_rows(&f.run.join("indexes.csv"));
    assert_eq!(from_dom, from_run, "the browser's index table");
}
