//! The command line, run as a real process: the files `run` writes and their formats,
//! `--only`, determinism across runs and thread counts, bad input (exit 2, a message, nothing
//! written), `check`, divergence and the nonlinear example.
//!
//! Every run uses a coarse copy of an example project (few grid points, short tests) written
//! to a temporary directory, so that the suite stays fast.

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::OnceLock;

use common::{exec, exec_env, files_in, read, save, shipped, stderr, stdout, tempdir};
use suspension_engine::project::{
    self, ControlLaw, Damper, Project, examples, load_file, to_ron_string,
};
use suspension_engine::validation::{max_damping_for, max_dt_for_vehicle};
use tempfile::TempDir;

/// Grid sizes of the coarse copies.
const SWEEP_POINTS: usize = 12;
const TRADEOFF_POINTS: usize = 6;
const BUMP_DURATION_S: f64 = 1.0;
const NOISE_DURATION_S: f64 = 12.0;

const CONTROLLERS: [&str; 8] = [
    "passive",
    "skyhook",
    "skyhook-la",
    "groundhook",
    "hybrid",
    "add",
    "sh-add",
    "pdd",
];

/// Every file of a full run.
const ALL_FILES: [&str; 14] = [
    "variants.csv",
    "fr_alg1.csv",
    "fr_alg2.csv",
    "indexes.csv",
    "tradeoff.csv",
    "bump.csv",
    "noise.csv",
    "summary.csv",
    "comfort.csv",
    "psd.csv",
    "modes.csv",
    "loops.csv",
    "run.json",
    "timings.json",
];

/// An example project with its grids made coarse (those of [`examples::coarse_book_study`]
/// but for [`TRADEOFF_POINTS`]).
fn coarse(name: &str) -> Project {
    let mut p = load_file(&shipped(name)).unwrap_or_else(|e| panic!("{e}"));
    let s = &mut p.settings;
    s.sine_sweep.points = SWEEP_POINTS;
    s.sine_sweep.settle_min_s = 1.0;
    s.noise.duration_s = NOISE_DURATION_S;
    s.noise.skip_s = 2.0;
    s.noise.welch_resolution_hz = 0.5;
    s.tradeoff.points = TRADEOFF_POINTS;
    s.bump.duration_s = BUMP_DURATION_S;
    p
}

/// The shared coarse book study with this file's trade-off grid: `coarse` of
/// `book-motorcycle.ron`.
fn coarse_book() -> Project {
    let mut p = examples::coarse_book_study();
    p.settings.tradeoff.points = TRADEOFF_POINTS;
    let s = &p.settings;
    assert_eq!(
        (s.sine_sweep.points, s.noise.duration_s, s.bump.duration_s),
        (SWEEP_POINTS, NOISE_DURATION_S, BUMP_DURATION_S),
        "the grids the tests below expect"
    );
    p
}

fn write(dir: &Path, file: &str, text: &str) -> PathBuf {
    let path = dir.join(file);
    std::fs::write(&path, text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    path
}

/// `run project --out out`, asserting success.
fn run_ok(project: &Path, out: &Path, extra: &[&str], env: &[(&str, &str)]) -> Output {
    let (p, o) = (project.to_str().unwrap(), out.to_str().unwrap());
    let mut args = vec!["run", p, "--out", o];
    args.extend_from_slice(extra);
    let output = exec_env(&args, env);
    assert_eq!(
        output.status.code(),
        Some(0),
        "run {p} {extra:?} failed:\n{}",
        stderr(&output)
    );
    assert!(!stderr(&output).contains("panicked"), "{}", stderr(&output));
    output
}

/// A CSV file as header and rows of cells, read with the `csv` crate (strict: every row
/// must have the header's cell count).
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn load(path: &Path) -> Csv {
        let text = read(path);
        assert!(text.ends_with('\n'), "{}: no final newline", path.display());
        let mut r = csv::ReaderBuilder::new()
            .has_headers(true)
            .from_reader(text.as_bytes());
        let header = r
            .headers()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .iter()
            .map(str::to_string)
            .collect();
        let rows = r
            .records()
            .map(|rec| {
                rec.unwrap_or_else(|e| panic!("{}: {e}", path.display()))
                    .iter()
                    .map(str::to_string)
                    .collect()
            })
            .collect();
        Csv { header, rows }
    }

    fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header))
    }

    /// Column `name` as numbers; every cell must be a finite number.
    fn nums(&self, name: &str) -> Vec<f64> {
        let c = self.col(name);
        self.rows
            .iter()
            .map(|r| {
                let x: f64 = r[c]
                    .parse()
                    .unwrap_or_else(|_| panic!("{name}: {:?} is not a number", r[c]));
                assert!(x.is_finite(), "{name}: {x}");
                x
            })
            .collect()
    }

    fn texts(&self, name: &str) -> Vec<&str> {
        let c = self.col(name);
        self.rows.iter().map(|r| r[c].as_str()).collect()
    }
}

/// A header must start with `prefix` (comma-separated).
fn assert_header_starts(csv: &Csv, file: &str, prefix: &str) {
    let want: Vec<&str> = prefix.split(',').collect();
    let got: Vec<&str> = csv.header.iter().map(String::as_str).collect();
    assert!(
        got.len() >= want.len() && got[..want.len()] == want[..],
        "{file}: header {got:?} does not start with {want:?}"
    );
}

fn assert_header_is(csv: &Csv, file: &str, header: &str) {
    let got = csv.header.join(",");
    assert_eq!(got, header, "{file}: header");
}

/// The coarse book project and one default run of it, shared by the tests that read it.
struct BookRun {
    _dir: TempDir,
    project: Project,
    project_path: PathBuf,
    out: PathBuf,
    stderr: String,
}

fn book_run() -> &'static BookRun {
    static RUN: OnceLock<BookRun> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempdir();
        let project = coarse_book();
        let project_path = save(&project, dir.path(), "book.ron");
        let out = dir.path().join("out");
        let o = run_ok(&project_path, &out, &[], &[]);
        BookRun {
            stderr: stderr(&o),
            _dir: dir,
            project,
            project_path,
            out,
        }
    })
}

// --- 1. a full run --------------------------------------------------------------------

#[test]
fn run_writes_every_file_with_its_format() {
    let r = book_run();
    let p = &r.project;
    let n_var = p.variants.len();
    let names: Vec<&str> = p.variants.iter().map(|v| v.name.as_str()).collect();
    let expected: BTreeSet<String> = ALL_FILES.iter().map(|s| s.to_string()).collect();
    assert_eq!(files_in(&r.out), expected, "files written by a full run");

    // variants.csv: one row per variant, in project order, with known controller ids.
    let variants = Csv::load(&r.out.join("variants.csv"));
    assert_header_starts(
        &variants,
        "variants.csv",
        "variant,controller,m_body_kg,m_wheel_kg,k_spring_n_per_m,k_tire_n_per_m,c_min_ns_per_m,\
         c_max_ns_per_m,c_passive_ns_per_m",
    );
    assert_eq!(variants.texts("variant"), names);
    for c in variants.texts("controller") {
        assert!(CONTROLLERS.contains(&c), "unknown controller {c:?}");
    }
    // The book study uses every law once.
    let used: BTreeSet<&str> = variants.texts("controller").into_iter().collect();
    assert_eq!(used, CONTROLLERS.into_iter().collect::<BTreeSet<_>>());
    let refs = variants.texts("reference");
    for (name, is_ref) in names.iter().zip(&refs) {
        let want = if *name == p.settings.reference {
            "true"
        } else {
            "false"
        };
        assert_eq!(*is_ref, want, "reference flag of {name}");
    }
    assert_eq!(variants.nums("m_body_kg"), vec![100.0; n_var]);

    // fr_alg1.csv: every variant × every grid point, frequencies rising within a variant.
    let fr1 = Csv::load(&r.out.join("fr_alg1.csv"));
    assert_header_is(
        &fr1,
        "fr_alg1.csv",
        "variant,f_hz,z,zdd_per_s4,zdeft,zdef,z_h1,zdd_h1_per_s4,zdeft_h1,zdef_h1,\
         z_phase_deg,zdd_phase_deg,zdeft_phase_deg,zdef_phase_deg",
    );
    for ph in [
        "z_phase_deg",
        "zdd_phase_deg",
        "zdeft_phase_deg",
        "zdef_phase_deg",
    ] {
        assert!(
            fr1.nums(ph).iter().all(|&x| x > -180.0 && x <= 180.0),
            "{ph}: outside (-180, 180]"
        );
    }
    assert_eq!(fr1.rows.len(), n_var * SWEEP_POINTS);
    let f = fr1.nums("f_hz");
    for (i, row) in fr1.rows.iter().enumerate() {
        assert_eq!(row[0], names[i / SWEEP_POINTS], "row {i}: variant order");
        if i % SWEEP_POINTS > 0 {
            assert!(f[i] > f[i - 1], "row {i}: frequencies must rise");
        }
    }
    assert_eq!(f[0], p.settings.sine_sweep.f_min_hz);
    assert_eq!(f[SWEEP_POINTS - 1], p.settings.sine_sweep.f_max_hz);
    for g in [
        "z",
        "zdd_per_s4",
        "zdeft",
        "zdef",
        "z_h1",
        "zdd_h1_per_s4",
        "zdeft_h1",
        "zdef_h1",
    ] {
        assert!(fr1.nums(g).iter().all(|&x| x >= 0.0), "{g}: negative gain");
    }

    // fr_alg2.csv: the same number of Welch bins per variant, up to noise.f_max_hz.
    let fr2 = Csv::load(&r.out.join("fr_alg2.csv"));
    assert_header_is(&fr2, "fr_alg2.csv", "variant,f_hz,z,zdd_per_s4,zdeft,zdef");
    assert!(!fr2.rows.is_empty());
    assert_eq!(fr2.rows.len() % n_var, 0, "bins per variant differ");
    let f2 = fr2.nums("f_hz");
    assert!(
        f2.iter()
            .all(|&x| x > 0.0 && x <= p.settings.noise.f_max_hz + 1e-9)
    );
    for g in ["z", "zdd_per_s4", "zdeft", "zdef"] {
        fr2.nums(g);
    }

    // indexes.csv: one row per variant; the reference is exactly 1 against itself.
    let idx = Csv::load(&r.out.join("indexes.csv"));
    assert_header_starts(
        &idx,
        "indexes.csv",
        "variant,jt_comfort,jt_roadholding,j_comfort,j_roadholding",
    );
    assert_eq!(idx.texts("variant"), names);
    let ref_row = idx
        .rows
        .iter()
        .find(|row| row[0] == p.settings.reference)
        .expect("reference row in indexes.csv");
    for cell in &ref_row[1..5] {
        assert_eq!(
            cell.parse::<f64>().ok(),
            Some(1.0),
            "reference index {cell}"
        );
    }
    for col in ["jt_comfort", "jt_roadholding", "j_comfort", "j_roadholding"] {
        assert!(idx.nums(col).iter().all(|&x| x > 0.0), "{col}");
    }

    // tradeoff.csv: one row per sweep point, damping rising from c_low to c_high.
    let tr = Csv::load(&r.out.join("tradeoff.csv"));
    assert_header_is(
        &tr,
        "tradeoff.csv",
        "c_passive_ns_per_m,jt_comfort,jt_roadholding",
    );
    assert_eq!(tr.rows.len(), TRADEOFF_POINTS);
    let c = tr.nums("c_passive_ns_per_m");
    let (c_low, c_high) = (p.settings.tradeoff.c_low, p.settings.tradeoff.c_high);
    assert!((c[0] - c_low).abs() <= 1e-9 * c_low, "first point {}", c[0]);
    let last = c[TRADEOFF_POINTS - 1];
    assert!((last - c_high).abs() <= 1e-9 * c_high, "last point {last}");
    assert!(c.windows(2).all(|w| w[1] > w[0]));
    tr.nums("jt_comfort");
    tr.nums("jt_roadholding");

    // bump.csv, noise.csv: decimated to 1 kHz, from t = 0 to the end of the test.
    for (file, duration) in [
        ("bump.csv", BUMP_DURATION_S),
        ("noise.csv", NOISE_DURATION_S),
    ] {
        let t = Csv::load(&r.out.join(file));
        assert_header_is(
            &t,
            file,
            "variant,t_s,zr_m,z_m,zdd_m_per_s2,zt_m,zdeft_m,zdef_m,force_n,c_ns_per_m,fn_n",
        );
        let per_variant = (duration * 1000.0).round() as usize + 1;
        assert_eq!(t.rows.len(), n_var * per_variant, "{file}: rows");
        let ts = t.nums("t_s");
        for (i, row) in t.rows.iter().enumerate() {
            assert_eq!(
                row[0],
                names[i / per_variant],
                "{file} row {i}: variant order"
            );
            if i % per_variant == 0 {
                assert_eq!(ts[i], 0.0, "{file} row {i}: a variant starts at t = 0");
            } else {
                assert!(
                    ts[i] - ts[i - 1] >= 1e-3 - 1e-9,
                    "{file} row {i}: step {} s is finer than 1 kHz",
                    ts[i] - ts[i - 1]
                );
            }
        }
        assert!(
            (ts[per_variant - 1] - duration).abs() < 1e-6,
            "{file}: end time"
        );
        for col in [
            "zr_m",
            "z_m",
            "zdd_m_per_s2",
            "zt_m",
            "zdeft_m",
            "zdef_m",
            "force_n",
            "c_ns_per_m",
            "fn_n",
        ] {
            t.nums(col);
        }
    }

    // summary.csv: one row per variant, every number finite.
    let sum = Csv::load(&r.out.join("summary.csv"));
    assert_eq!(sum.header[0], "variant");
    assert_eq!(sum.texts("variant"), names);
    for h in sum.header.iter().skip(1).filter(|h| !h.ends_with("_pass")) {
        sum.nums(h);
    }

    // loops.csv: every variant's damper loops at settings.loops. A passive damper's is the
    // closed form F = c·ẋ: peak c·X·2πf and dissipated energy π·c·ω·X² (the ellipse's area,
    // here summed over the samples, so within the trapezoid rule's error).
    let loops = Csv::load(&r.out.join("loops.csv"));
    let (f_hz, x_m) = (p.settings.loops.f_hz, p.settings.loops.amplitude_m);
    let w = std::f64::consts::TAU * f_hz;
    let (peak, energy, kind) = (
        loops.nums("peak_force_n"),
        loops.nums("energy_j"),
        loops.col("variant"),
    );
    let mut passive_rows = 0;
    for v in &p.variants {
        let rows: Vec<usize> = (0..loops.rows.len())
            .filter(|&j| loops.rows[j][kind] == v.name)
            .collect();
        assert!(!rows.is_empty(), "loops.csv: no rows of {}", v.name);
        if let Damper::Passive { c } = v.damper {
            for &j in &rows {
                assert!(
                    (peak[j] / (c * x_m * w) - 1.0).abs() < 1e-12,
                    "{}: peak {}",
                    v.name,
                    peak[j]
                );
                let e = std::f64::consts::PI * c * w * x_m * x_m;
                assert!(
                    (energy[j] / e - 1.0).abs() < 1e-3,
                    "{}: energy {} vs {e}",
                    v.name,
                    energy[j]
                );
            }
            passive_rows += rows.len();
        }
    }
    assert!(passive_rows > 0, "the book study has a passive variant");

    // run.json: program version, project, analyses; timings.json: the wall time of every
    // analysis that ran (Algorithm 2 is computed within the random-road test, so it has no
    // time of its own) and the other figures of the machine and the run.
    let json: serde_json::Value =
        serde_json::from_str(&read(&r.out.join("run.json"))).expect("run.json parses");
    assert_eq!(json["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(json["project_name"], p.name.as_str());
    let hash = json["project_hash"].as_str().unwrap_or_default();
    assert!(
        hash.len() == 16 && hash.bytes().all(|b| b.is_ascii_hexdigit()),
        "project_hash {hash:?}"
    );
    for moved in [
        "project_file",
        "threads",
        "wall_time_s",
        "total_wall_time_s",
        "peak_memory_mb",
    ] {
        assert!(json.get(moved).is_none(), "{moved} in run.json");
    }
    let timings: serde_json::Value =
        serde_json::from_str(&read(&r.out.join("timings.json"))).expect("timings.json parses");
    assert_eq!(
        json["variants"].as_array().map(Vec::len),
        Some(n_var),
        "variants in run.json"
    );
    let analyses: Vec<&str> = json["analyses"]
        .as_array()
        .expect("analyses")
        .iter()
        .filter_map(|a| a.as_str())
        .collect();
    assert_eq!(
        analyses,
        ["alg1", "alg2", "bump", "noise", "tradeoff", "iso", "loops"]
    );
    for a in ["alg1", "bump", "noise", "tradeoff"] {
        let t = timings["wall_time_s"][a].as_f64();
        assert!(t.is_some_and(|t| t >= 0.0), "wall_time_s.{a}: {t:?}");
    }
    assert!(
        timings["total_wall_time_s"]
            .as_f64()
            .is_some_and(|t| t > 0.0)
    );
    assert!(timings["threads"].as_u64().is_some_and(|t| t >= 1));
    assert_eq!(
        timings["project_file"].as_str(),
        r.project_path.to_str(),
        "the project's path is in timings.json"
    );
    assert_eq!(
        json["sine_grid_hz"].as_array().map(Vec::len),
        Some(SWEEP_POINTS)
    );

    // One progress line per analysis, with its job count, and a final line.
    for (id, jobs) in [
        ("alg1", n_var * SWEEP_POINTS),
        ("tradeoff", TRADEOFF_POINTS),
        ("noise", n_var),
        ("bump", n_var),
    ] {
        let lines: Vec<&str> = r
            .stderr
            .lines()
            .filter(|l| l.trim_start().starts_with(&format!("{id}:")))
            .collect();
        assert_eq!(lines.len(), 1, "progress of {id} in:\n{}", r.stderr);
        assert!(
            lines[0].contains(&format!(" {jobs} jobs done")),
            "{id}: {}",
            lines[0]
        );
    }
    assert!(
        r.stderr
            .contains(&format!("wrote {} files", ALL_FILES.len())),
        "{}",
        r.stderr
    );
}

// --- 2. --only ------------------------------------------------------------------------

#[test]
fn only_writes_the_chosen_analyses_with_the_same_numbers() {
    let full = book_run();
    let dir = tempdir();
    let out = dir.path().join("only");
    let o = run_ok(&full.project_path, &out, &["--only", "alg1,bump"], &[]);
    let files = files_in(&out);
    for absent in ["fr_alg2.csv", "noise.csv", "tradeoff.csv"] {
        assert!(
            !files.contains(absent),
            "{absent} written by --only alg1,bump"
        );
    }
    let expected: BTreeSet<String> = [
        "variants.csv",
        "fr_alg1.csv",
        "indexes.csv",
        "bump.csv",
        "summary.csv",
        "comfort.csv",
        "modes.csv",
        "run.json",
        "timings.json",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    assert_eq!(files, expected);

    // Only the chosen analyses ran.
    let err = stderr(&o);
    for id in ["alg1", "bump"] {
        assert!(err.contains(&format!("{id}:")), "{id} missing in:\n{err}");
    }
    for id in ["noise", "tradeoff"] {
        assert!(!err.contains(&format!("{id}:")), "{id} ran:\n{err}");
    }
    let json: serde_json::Value = serde_json::from_str(&read(&out.join("run.json"))).unwrap();
    assert_eq!(json["analyses"], serde_json::json!(["alg1", "bump"]));

    // The frequency indexes are there, the time indexes (random road) are empty.
    let idx = Csv::load(&out.join("indexes.csv"));
    idx.nums("jt_comfort");
    idx.nums("jt_roadholding");
    assert!(idx.texts("j_comfort").iter().all(|c| c.is_empty()));
    assert!(idx.texts("j_roadholding").iter().all(|c| c.is_empty()));

    // What did run gives the same bytes as in the full run.
    for f in ["variants.csv", "fr_alg1.csv", "bump.csv"] {
        assert!(
            read(&out.join(f)) == read(&full.out.join(f)),
            "{f} differs between --only alg1,bump and the full run"
        );
    }
}

// --- 3. determinism -------------------------------------------------------------------

/// Every CSV of `dir` by name.
fn csv_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    files_in(dir)
        .into_iter()
        .filter(|f| f.ends_with(".csv"))
        .map(|f| {
            let bytes = std::fs::read(dir.join(&f)).unwrap();
            (f, bytes)
        })
        .collect()
}

fn assert_same_csv(a: &Path, b: &Path, what: &str) {
    let (fa, fb) = (csv_files(a), csv_files(b));
    let names = |v: &[(String, Vec<u8>)]| v.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&fa), names(&fb), "{what}: file sets differ");
    assert_eq!(fa.len(), ALL_FILES.len() - 2, "{what}: CSV count");
    for ((name, x), (_, y)) in fa.iter().zip(&fb) {
        assert!(x == y, "{what}: {name} differs");
    }
}

#[test]
fn runs_are_byte_identical_whatever_the_thread_count() {
    let first = book_run();
    let dir = tempdir();

    let again = dir.path().join("again");
    run_ok(&first.project_path, &again, &[], &[]);
    assert_same_csv(&first.out, &again, "second run");

    let single = dir.path().join("single");
    run_ok(
        &first.project_path,
        &single,
        &[],
        &[("RAYON_NUM_THREADS", "1")],
    );
    assert_same_csv(&first.out, &single, "RAYON_NUM_THREADS=1");
    // The variable did take effect.
    let json: serde_json::Value =
        serde_json::from_str(&read(&single.join("timings.json"))).unwrap();
    assert_eq!(json["threads"], 1);
}

// --- 4. bad input ---------------------------------------------------------------------

/// The saved text of the coarse book project with `from` replaced by `to` (exactly once).
fn edited(base: &str, from: &str, to: &str) -> String {
    assert_eq!(
        base.matches(from).count(),
        1,
        "pattern {from:?} must occur once"
    );
    base.replacen(from, to, 1)
}

/// The bad-input contract: exit 2, the `needles` on stderr, no panic, `out` absent or empty.
fn assert_bad_input(args: &[&str], needles: &[&str], out: Option<&Path>, what: &str) {
    let o = exec(args);
    let err = stderr(&o);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{what}: {args:?} exit status; stderr:\n{err}"
    );
    assert!(!err.contains("panicked"), "{what}: panic:\n{err}");
    assert!(err.starts_with("error: "), "{what}: stderr:\n{err}");
    for n in needles {
        assert!(err.contains(n), "{what}: expected {n:?} in stderr:\n{err}");
    }
    if let Some(out) = out {
        assert!(
            !out.exists() || files_in(out).is_empty(),
            "{what}: {} has files {:?}",
            out.display(),
            files_in(out)
        );
    }
}

#[test]
fn bad_input_exits_2_with_a_message_and_writes_nothing() {
    let dir = tempdir();
    let base = to_ron_string(&coarse_book());
    let good = write(dir.path(), "good.ron", &base);

    let cut = base.len() / 2;
    let cut = (0..=cut).rev().find(|&i| base.is_char_boundary(i)).unwrap();
    let start = base.find("    variants: [").expect("variants");
    let end = base.find("    settings: (").expect("settings");
    let no_variants = format!("{}    variants: [],\n{}", &base[..start], &base[end..]);

    let cases: Vec<(&str, Option<String>, Vec<&str>)> = vec![
        (
            "missing file",
            None,
            vec!["missing file.ron", "No such file"],
        ),
        (
            "truncated file",
            Some(base[..cut].to_string()),
            vec!["truncated file.ron:", "variants["],
        ),
        (
            "wrong type",
            Some(edited(&base, "m_body_kg: 100.0", "m_body_kg: \"heavy\"")),
            vec!["vehicles[0].m_body_kg"],
        ),
        (
            "unknown field",
            Some(edited(
                &base,
                "tire_lift_off: false,",
                "tire_lift_off: false,\n            colour: 3,",
            )),
            vec!["colour"],
        ),
        (
            "negative mass",
            Some(edited(&base, "m_wheel_kg: 20.0", "m_wheel_kg: -20.0")),
            vec!["vehicles[0].m_wheel_kg", "-20"],
        ),
        (
            "c_min above c_max",
            Some(edited(
                &base,
                "c_max: 4300.0,\n                actuator_hz: None,\n                controller_rate_hz: None,\n                law: Skyhook,",
                "c_max: 800.0,\n                actuator_hz: None,\n                controller_rate_hz: None,\n                law: Skyhook,",
            )),
            vec!["variants[3].damper.c_min", "c_max"],
        ),
        (
            "NaN stiffness",
            Some(edited(
                &base,
                "k_spring_n_per_m: 10000.0",
                "k_spring_n_per_m: NaN",
            )),
            vec!["vehicles[0].k_spring_n_per_m", "NaN"],
        ),
        (
            "empty variant list",
            Some(no_variants),
            vec!["variants:", "at least one variant"],
        ),
        (
            "unknown reference",
            Some(edited(
                &base,
                "reference: \"passive-cnom\"",
                "reference: \"passive-c-nom\"",
            )),
            vec!["settings.reference", "passive-c-nom"],
        ),
        (
            "unknown vehicle",
            Some(edited(
                &base,
                "name: \"pdd\",\n            vehicle: \"motorcycle\"",
                "name: \"pdd\",\n            vehicle: \"moped\"",
            )),
            vec!["variants[9].vehicle", "moped"],
        ),
        (
            "duplicate variant names",
            Some(edited(&base, "name: \"hybrid\"", "name: \"skyhook\"")),
            vec!["variants[6].name", "unique"],
        ),
        (
            "absurd grid size",
            Some(edited(
                &base,
                &format!("points: {SWEEP_POINTS},"),
                "points: 100000000,",
            )),
            vec!["settings.sine_sweep.points", "100000000"],
        ),
        (
            "version 99",
            Some(edited(&base, "version: 7,", "version: 99,")),
            vec!["newer version", "99"],
        ),
    ];

    for (i, (what, text, needles)) in cases.iter().enumerate() {
        let file = format!("{what}.ron");
        let path = match text {
            Some(t) => write(dir.path(), &file, t),
            None => dir.path().join(&file),
        };
        let p = path.to_str().unwrap();
        // Half the cases with an existing empty --out directory, half without one.
        let out = dir.path().join(format!("out-{i}"));
        if i % 2 == 1 {
            std::fs::create_dir(&out).unwrap();
        }
        assert_bad_input(
            &["run", p, "--out", out.to_str().unwrap()],
            needles,
            Some(&out),
            &format!("run, {what}"),
        );
        assert_bad_input(&["check", p], needles, None, &format!("check, {what}"));
        let c = exec(&["check", p]);
        assert!(
            stdout(&c).is_empty(),
            "check, {what}: stdout {:?}",
            stdout(&c)
        );
    }

    // The command line itself.
    let g = good.to_str().unwrap();
    let out = dir.path().join("out-args");
    let o = out.to_str().unwrap();
    let arg_cases: Vec<(&str, Vec<&str>, Vec<&str>)> = vec![
        (
            "bad --only value",
            vec!["run", g, "--out", o, "--only", "alg1,alg3"],
            vec!["--only", "alg3"],
        ),
        (
            "empty --only list",
            vec!["run", g, "--out", o, "--only", ","],
            vec!["--only", "empty"],
        ),
        (
            "missing --out",
            vec!["run", g],
            vec!["required", "--out <DIR>"],
        ),
        (
            "--out without a directory",
            vec!["run", g, "--out"],
            vec!["a value is required for '--out <DIR>'"],
        ),
        (
            "unknown option",
            vec!["run", g, "--out", o, "--fast"],
            vec!["--fast"],
        ),
        (
            "two project files",
            vec!["run", g, g, "--out", o],
            vec!["unexpected argument"],
        ),
        (
            "unknown command",
            vec!["frobnicate", g],
            vec!["unrecognized subcommand 'frobnicate'"],
        ),
        (
            "check without a file",
            vec!["check"],
            vec!["required", "<PROJECT>"],
        ),
    ];
    for (what, args, needles) in arg_cases {
        assert_bad_input(&args, &needles, Some(&out), what);
    }

    // --out naming an existing file: refused, and the file is left alone.
    let file = write(dir.path(), "not-a-dir", "keep me");
    assert_bad_input(
        &["run", g, "--out", file.to_str().unwrap()],
        &["not a folder"],
        None,
        "--out is a file",
    );
    assert_eq!(read(&file), "keep me");

    // And the good project passes `check`.
    let c = exec(&["check", g]);
    assert_eq!(c.status.code(), Some(0), "check good.ron: {}", stderr(&c));
}

// --- 5. check on the examples ---------------------------------------------------------

#[test]
fn check_accepts_every_example_project() {
    let dir = common::root().join("projects");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    // Every embedded example is shipped as a file.
    for (name, _) in project::examples::ALL {
        assert!(files.contains(&dir.join(name)), "{name} not in projects/");
    }
    for path in files {
        let p = path.to_str().unwrap();
        let o = exec(&["check", p]);
        let out = stdout(&o);
        assert_eq!(o.status.code(), Some(0), "check {p}:\n{}", stderr(&o));
        assert!(out.contains(&format!("{p}: valid")), "check {p}: {out}");
        // It says what a run would do for every variant.
        let project = load_file(&path).unwrap();
        for v in &project.variants {
            assert!(
                out.contains(&format!("variant {}", v.name)),
                "check {p}: no line for variant {}:\n{out}",
                v.name
            );
        }
        assert!(out.contains("run would do:"), "{out}");
        assert!(!stderr(&o).contains("panicked"));
    }
}

// --- 6. divergence --------------------------------------------------------------------

/// A one-vehicle project from the coarse book settings with the given vehicle masses and
/// dampers; the first variant is the reference.
fn small_project(m_body: f64, m_wheel: f64, dampers: Vec<(&str, Damper)>) -> Project {
    let mut p = coarse_book();
    p.vehicles.truncate(1);
    let v = &mut p.vehicles[0];
    v.m_body_kg = m_body;
    v.m_wheel_kg = m_wheel;
    let template = p.variants[0].clone();
    p.variants = dampers
        .into_iter()
        .map(|(name, damper)| {
            let mut var = template.clone();
            var.name = name.to_string();
            var.damper = damper;
            var
        })
        .collect();
    p.settings.reference = p.variants[0].name.clone();
    p
}

fn skyhook(c_min: f64, c_max: f64) -> Damper {
    Damper::SemiActive {
        mr: None,
        c_min,
        c_max,
        actuator_hz: None,
        controller_rate_hz: None,
        law: ControlLaw::Skyhook,
    }
}

#[test]
fn a_diverging_simulation_is_reported_cleanly() {
    let dir = tempdir();
    // A micro-gram chassis on the motorcycle spring: its own mode, sqrt(k/M)/2π ≈ 16 kHz, is
    // far beyond what dt = 1e-4 s resolves. The validator bounds dt by the wheel mode only,
    // and the damping by c·(1/m + 1/M)·dt <= 1, which a near-zero damping satisfies.
    let mut p = small_project(
        1e-6,
        20.0,
        vec![
            ("soft", Damper::Passive { c: 0.001 }),
            ("sky", skyhook(0.0, 0.001)),
        ],
    );
    p.settings.tradeoff.c_low = 1e-4;
    p.settings.tradeoff.c_high = 1e-3;
    let path = save(&p, dir.path(), "diverging.ron");
    let ps = path.to_str().unwrap();
    let out = dir.path().join("out");

    let check = exec(&["check", ps]);
    let check_err = stderr(&check);
    assert!(!check_err.contains("panicked"), "{check_err}");
    match check.status.code() {
        // Accepted by the validator: the run must stop with status 1, naming the variant,
        // and write nothing.
        Some(0) => {
            let o = exec(&["run", ps, "--out", out.to_str().unwrap()]);
            let err = stderr(&o);
            assert_eq!(
                o.status.code(),
                Some(1),
                "run of a diverging project:\n{err}"
            );
            assert!(!err.contains("panicked"), "{err}");
            assert!(
                err.contains("diverged") && err.contains("variant 'sky'"),
                "{err}"
            );
            assert!(!out.exists(), "a failed run wrote {:?}", files_in(&out));
        }
        // Refused by the validator: it must name the chassis mass or the time step.
        Some(2) => assert!(
            check_err.contains("vehicles[0].m_body_kg") || check_err.contains("settings.dt_s"),
            "{check_err}"
        ),
        other => panic!("check exit status {other:?}:\n{check_err}"),
    }
}

#[test]
fn an_extreme_but_valid_project_runs_to_finite_results() {
    let dir = tempdir();
    let mut p = small_project(100.0, 1.0, vec![("stiffest", Damper::Passive { c: 0.0 })]);
    let dt = p.settings.dt_s;
    // The lightest wheel the time step allows, the stiffest damping allowed on it.
    let v = &mut p.vehicles[0];
    // Bisection on the wheel mass for the edge of the time-step limit.
    let (mut lo, mut hi) = (1e-6, 100.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        v.m_wheel_kg = mid;
        if max_dt_for_vehicle(v) >= dt {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    v.m_wheel_kg = hi;
    assert!(max_dt_for_vehicle(v) >= dt);
    assert!(hi < 1.1 * lo && hi < 1.0, "edge wheel mass {hi} kg");
    v.tire_lift_off = true;
    let c_max = max_damping_for(v, dt);
    let template = p.variants[0].clone();
    let variant = |name: &str, damper: Damper| {
        let mut var = template.clone();
        var.name = name.into();
        var.damper = damper;
        var
    };
    p.variants = vec![
        variant("stiffest", Damper::Passive { c: c_max }),
        variant("undamped", Damper::Passive { c: 0.0 }),
        variant("sky", skyhook(0.0, c_max)),
        variant(
            "add",
            Damper::SemiActive {
                mr: None,
                c_min: 0.0,
                c_max,
                actuator_hz: None,
                controller_rate_hz: None,
                law: ControlLaw::Add,
            },
        ),
        variant(
            "pdd",
            Damper::SemiActive {
                mr: None,
                c_min: 0.0,
                c_max,
                actuator_hz: None,
                controller_rate_hz: None,
                law: ControlLaw::Pdd,
            },
        ),
    ];
    p.settings.reference = "stiffest".into();
    p.settings.tradeoff.c_low = c_max / 100.0;
    p.settings.tradeoff.c_high = c_max;
    p.settings.sine_sweep.amplitude_m = 0.2;
    p.settings.bump.height_m = 0.5;
    p.settings.noise.rms_m = 0.5;
    assert!(
        suspension_engine::validation::validate(&p).is_empty(),
        "{:?}",
        suspension_engine::validation::validate(&p)
    );
    let path = save(&p, dir.path(), "extreme.ron");
    let out = dir.path().join("out");
    run_ok(&path, &out, &[], &[]);

    // Every cell of every numeric column is a finite number (non-finite values would be
    // written as empty cells).
    for f in [
        "fr_alg1.csv",
        "fr_alg2.csv",
        "tradeoff.csv",
        "bump.csv",
        "noise.csv",
    ] {
        let csv = Csv::load(&out.join(f));
        assert!(!csv.rows.is_empty(), "{f} is empty");
        for h in csv.header.iter().filter(|h| *h != "variant") {
            csv.nums(h);
        }
    }
    let idx = Csv::load(&out.join("indexes.csv"));
    for h in ["jt_comfort", "jt_roadholding", "j_comfort", "j_roadholding"] {
        idx.nums(h);
    }
    // The time-test figures are finite (the comfort check is skipped for A > 3 cm).
    let sum = Csv::load(&out.join("summary.csv"));
    for h in sum
        .header
        .iter()
        .filter(|h| h.starts_with("bump_") || h.starts_with("noise_"))
    {
        sum.nums(h);
    }
}

// --- 7. the nonlinear example ---------------------------------------------------------

#[test]
fn nonlinear_example_reaches_the_end_stop_and_lifts_off() {
    let dir = tempdir();
    let p = coarse("nonlinear.ron");
    let v = &p.vehicles[0];
    assert!(v.tire_lift_off && v.end_stop_n_per_m.is_some());
    let path = save(&p, dir.path(), "nonlinear.ron");
    let out = dir.path().join("out");
    run_ok(&path, &out, &["--only", "bump"], &[]);

    let sum = Csv::load(&out.join("summary.csv"));
    let names = sum.texts("variant");
    let end_stop = sum.nums("bump_end_stop_s");
    let min_fn = sum.nums("bump_min_fn_n");
    let lift_off = sum.nums("bump_lift_off_s");
    assert!(
        end_stop.iter().any(|&t| t > 0.0),
        "no variant reaches the end-stop on the bump: {names:?} {end_stop:?}"
    );
    // Unilateral contact: the tire force never pulls, and the bump throws the wheel off.
    assert!(min_fn.iter().all(|&f| f >= 0.0), "{names:?} {min_fn:?}");
    assert!(lift_off.iter().any(|&t| t > 0.0), "{names:?} {lift_off:?}");
    // The deflection leaves the free stroke exactly when the end-stop time is non-zero.
    let zmin = sum.nums("bump_zdef_min_m");
    let zmax = sum.nums("bump_zdef_max_m");
    for i in 0..names.len() {
        let outside = zmin[i] < v.stroke_min_m || zmax[i] > v.stroke_max_m;
        assert_eq!(outside, end_stop[i] > 0.0, "{}", names[i]);
    }
    // The recorded tire force is never negative either.
    let bump = Csv::load(&out.join("bump.csv"));
    assert!(bump.nums("fn_n").iter().all(|&f| f >= 0.0));
}

// --- ride figures -----------------------------------------------------------------------

#[test]
fn run_writes_comfort_spectra_and_modes() {
    let r = book_run();
    let p = &r.project;
    let names: Vec<&str> = p.variants.iter().map(|v| v.name.as_str()).collect();

    // comfort.csv: a bump and a noise row per variant, ISO 2631-1 figures of a real record.
    let comfort = Csv::load(&r.out.join("comfort.csv"));
    assert_header_is(
        &comfort,
        "comfort.csv",
        "variant,test,road,weighting,window_s,a_w_m_per_s2,crest_factor,mtvv_m_per_s2,\
         vdv_m_per_s1_75,comfort_reactions,rms_zdd_m_per_s2,tire_load_rms_ratio,low_load_fraction,low_load_threshold,j_comfort,\
         j_roadholding",
    );
    assert_eq!(comfort.rows.len(), 2 * names.len());
    let tests: BTreeSet<&str> = comfort.texts("test").into_iter().collect();
    assert_eq!(tests, ["bump", "noise"].into_iter().collect());
    let (a_w, rms) = (
        comfort.nums("a_w_m_per_s2"),
        comfort.nums("rms_zdd_m_per_s2"),
    );
    for (k, row) in comfort.rows.iter().enumerate() {
        assert!(a_w[k] > 0.0, "row {k}: a_w");
        // |Wk| < 1.06 everywhere: the weighted RMS cannot exceed the unweighted by more.
        assert!(
            a_w[k] <= 1.06 * rms[k],
            "row {k}: a_w {} vs rms {}",
            a_w[k],
            rms[k]
        );
        assert_eq!(row[comfort.col("weighting")], "Wk");
        assert!(
            !row[comfort.col("comfort_reactions")].is_empty(),
            "row {k}: reaction"
        );
    }
    assert!(comfort.nums("crest_factor").iter().all(|&c| c >= 1.0));
    assert!(comfort.nums("vdv_m_per_s1_75").iter().all(|&v| v > 0.0));
    assert!(comfort.nums("mtvv_m_per_s2").iter().all(|&v| v > 0.0));

    // psd.csv: the noise test's spectra, positive, on rising bins per variant.
    let psd = Csv::load(&r.out.join("psd.csv"));
    assert_header_is(
        &psd,
        "psd.csv",
        "variant,test,f_hz,zdd_m2_per_s4_per_hz,wzdd_m2_per_s4_per_hz,zdeft_m2_per_hz,\
         zdef_m2_per_hz,zr_m2_per_hz",
    );
    assert!(!psd.rows.is_empty() && psd.rows.len().is_multiple_of(names.len()));
    for col in [
        "zdd_m2_per_s4_per_hz",
        "wzdd_m2_per_s4_per_hz",
        "zdeft_m2_per_hz",
        "zdef_m2_per_hz",
        "zr_m2_per_hz",
    ] {
        assert!(psd.nums(col).iter().all(|&g| g >= 0.0), "{col}");
    }

    // modes.csv: one row per passive variant, two (c_min, c_max) per semi-active one; the
    // body mode below the wheel hop.
    let modes = Csv::load(&r.out.join("modes.csv"));
    let passive = p
        .variants
        .iter()
        .filter(|v| v.damper.bounds().is_none())
        .count();
    assert_eq!(modes.rows.len(), passive + 2 * (names.len() - passive));
    // Each row at its own coefficient; the body mode near the undamped two-mass value.
    let (c, body) = (modes.nums("c_ns_per_m"), modes.nums("body_f_n_hz"));
    let at = modes.texts("at");
    for (k, v) in modes.texts("variant").iter().enumerate() {
        let d = &p.variant(v).expect("variant").damper;
        let want = match (d, at[k]) {
            (suspension_engine::project::Damper::Passive { c }, "c") => *c,
            (_, "c_min") => d.bounds().expect("bounds").0,
            (_, "c_max") => d.bounds().expect("bounds").1,
            other => panic!("row {k}: {other:?}"),
        };
        assert_eq!(c[k], want, "row {k}");
    }
    let (k, kt, m) = (10_000.0_f64, 150_000.0, 100.0);
    let undamped = (k * kt / (k + kt) / m).sqrt() / std::f64::consts::TAU;
    // (Up to c_nom: much stiffer damping locks the wheel to the body and moves the mode.)
    for (b, _) in body.iter().zip(&c).filter(|(_, c)| **c <= 1500.0) {
        assert!(
            (b / undamped - 1.0).abs() < 0.25,
            "body mode {b} Hz against {undamped}"
        );
    }
}

#[test]
fn iso_roads_run_alone_and_a_class_step_doubles_every_response() {
    let dir = tempdir();
    let mut project = coarse("iso-roads.ron");
    for t in &mut project.settings.iso_tests {
        t.duration_s = 12.0;
        t.skip_s = 2.0;
    }
    let path = save(&project, dir.path(), "iso.ron");
    let out = dir.path().join("out");
    run_ok(&path, &out, &["--only", "iso"], &[]);
    let expected: BTreeSet<String> = [
        "variants.csv",
        "iso_0.csv",
        "iso_1.csv",
        "iso_2.csv",
        "comfort.csv",
        "psd.csv",
        "roads.csv",
        "modes.csv",
        "run.json",
        "timings.json",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    assert_eq!(files_in(&out), expected);
    // Each road is fitted the class it was generated from, with waviness about 2.
    let roads = Csv::load(&out.join("roads.csv"));
    assert_eq!(roads.rows.len(), project.settings.iso_tests.len());
    let fitted = roads.texts("iso_class");
    let waviness = roads.nums("waviness");
    for (k, t) in project.settings.iso_tests.iter().enumerate() {
        let class = t.road.class.letter().map(String::from).unwrap_or_default();
        assert_eq!(fitted[k], class, "{}: fitted {}", t.name, fitted[k]);
        assert!(
            (waviness[k] - 2.0).abs() < 0.3,
            "{}: w = {}",
            t.name,
            waviness[k]
        );
        assert_eq!(roads.texts("source")[k], "generated");
    }
    let comfort = Csv::load(&out.join("comfort.csv"));
    assert_eq!(comfort.rows.len(), 3 * project.variants.len());
    // Classes A, B, C differ by 4x in Gd(n0): the same phases, twice the amplitude. The
    // passive car is linear and skyhook and ADD switch on signs only, so every response
    // (and every figure of it) doubles from one class to the next.
    let a_w = comfort.nums("a_w_m_per_s2");
    let vdv = comfort.nums("vdv_m_per_s1_75");
    let tests = comfort.texts("test");
    let variants = comfort.texts("variant");
    for v in &project.variants {
        let of = |test: &str, x: &[f64]| {
            (0..comfort.rows.len())
                .find(|&k| variants[k] == v.name && tests[k] == test)
                .map(|k| x[k])
                .unwrap_or_else(|| panic!("no row for {} on {test}", v.name))
        };
        let names: Vec<String> = project
            .settings
            .iso_tests
            .iter()
            .map(|t| format!("iso:{}", t.name))
            .collect();
        for pair in names.windows(2) {
            for (what, x) in [("a_w", &a_w), ("vdv", &vdv)] {
                let ratio = of(&pair[1], x) / of(&pair[0], x);
                assert!(
                    (ratio - 2.0).abs() < 1e-6,
                    "{}: {what} from {} to {} scales by {ratio}",
                    v.name,
                    pair[0],
                    pair[1]
                );
            }
        }
    }
    // The reference is 1 against itself on every road.
    let jc = comfort.nums("j_comfort");
    for k in 0..comfort.rows.len() {
        if variants[k] == project.settings.reference {
            assert!((jc[k] - 1.0).abs() < 1e-12);
        }
    }
    let series = Csv::load(&out.join("iso_1.csv"));
    assert_header_starts(&series, "iso_1.csv", "variant,t_s,zr_m,z_m,zdd_m_per_s2");
}

/// The optimal bound from the command line: `check` describes it, `run --only bound`
/// writes `frontier.csv` (every weight, the named bounds marked) and `time_plane.csv`
/// (the passive sweep, every variant and every bound), and nothing else computes.
#[test]
fn the_optimal_bound_writes_its_frontier_and_its_plane() {
    let dir = tempdir();
    let mut p = coarse("optimal-bound.ron");
    p.settings.dt_s = 5e-4;
    p.settings.noise.duration_s = 12.0;
    if let Some(b) = p.settings.optimal_bound.as_mut() {
        b.frontier_points = 3;
    }
    let path = save(&p, dir.path(), "bound.ron");
    let check = exec(&["check", path.to_str().unwrap()]);
    assert_eq!(check.status.code(), Some(0), "{}", stderr(&check));
    assert!(
        stdout(&check).contains("optimal bound: on the random road")
            && stdout(&check).contains("non-causal"),
        "{}",
        stdout(&check)
    );
    let out = dir.path().join("out");
    run_ok(&path, &out, &["--only", "bound"], &[]);
    let files = files_in(&out);
    for f in ["frontier.csv", "time_plane.csv", "variants.csv", "run.json"] {
        assert!(files.contains(f), "no {f} in {files:?}");
    }
    assert!(!files.contains("fr_alg1.csv") && !files.contains("noise.csv"));
    let frontier = Csv::load(&out.join("frontier.csv"));
    assert_header_is(
        &frontier,
        "frontier.csv",
        "weight_comfort,bound,j_comfort,j_roadholding,cost,iterations,evaluations,converged,\
         at_bounds_fraction,test,window_start_s,window_end_s",
    );
    assert_eq!(frontier.nums("weight_comfort"), [0.0, 0.5, 1.0]);
    assert_eq!(
        frontier.texts("bound"),
        [
            "optimal bound (road holding)",
            "optimal bound (balanced)",
            "optimal bound (comfort)"
        ]
    );
    assert!(frontier.texts("converged").iter().all(|c| *c == "true"));
    let (jc, jrh, cost) = (
        frontier.nums("j_comfort"),
        frontier.nums("j_roadholding"),
        frontier.nums("cost"),
    );
    for (i, w) in [0.0, 0.5, 1.0].into_iter().enumerate() {
        assert!((cost[i] - (w * jc[i] + (1.0 - w) * jrh[i])).abs() < 1e-12);
        assert!(
            cost[i] < 1.0,
            "w = {w}: the bound is not below the reference"
        );
    }
    let plane = Csv::load(&out.join("time_plane.csv"));
    let kinds = plane.texts("kind");
    let count = |k: &str| kinds.iter().filter(|x| **x == k).count();
    assert_eq!(count("passive"), TRADEOFF_POINTS);
    assert_eq!(count("variant"), p.variants.len());
    assert_eq!(count("bound"), 3);
    // The reference sits at (1, 1) on its own plane; every LQ variant has a point.
    let names = plane.texts("name");
    let j = plane.col("j_comfort");
    let r = names
        .iter()
        .position(|n| *n == p.settings.reference)
        .expect("reference row");
    assert_eq!(plane.rows[r][j], "1");
    let variants = Csv::load(&out.join("variants.csv"));
    let k2 = variants.col("lq_k2_ns_per_m");
    let lq_rows = variants
        .rows
        .iter()
        .filter(|row| row[variants.col("controller")] == "lq")
        .count();
    assert_eq!(lq_rows, 3);
    assert!(
        variants
            .rows
            .iter()
            .filter(|row| row[variants.col("controller")] == "lq")
            .all(|row| row[k2].parse::<f64>().is_ok_and(|k| k < 0.0))
    );
}

#[test]
fn only_study_writes_study_csv_with_every_point_and_one_best_per_study() {
    let dir = tempdir();
    let mut p = coarse("tuning.ron");
    // Two small studies: a curve and a 2 × 2 map.
    p.studies
        .retain(|s| s.name == "skyhook-LA alpha" || s.name == "ADD wheel mass");
    p.studies[0].axes[0].values = project::StudyValues::Linear {
        from: 0.0,
        to: 1.0,
        points: 3,
    };
    p.studies[1].axes[0].values = project::StudyValues::List(vec![15.0, 25.0]);
    p.studies[1].axes.push(project::StudyAxis {
        parameter: "damper.c_max".into(),
        values: project::StudyValues::List(vec![3000.0, 6000.0]),
    });
    let path = save(&p, dir.path(), "studies.ron");
    let out = dir.path().join("out");
    run_ok(&path, &out, &["--only", "study"], &[]);
    assert_eq!(
        files_in(&out),
        [
            "run.json",
            "study.csv",
            "variants.csv",
            "modes.csv",
            "timings.json"
        ]
        .map(String::from)
        .into_iter()
        .collect()
    );
    let text = read(&out.join("study.csv"));
    let mut rows = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = rows.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header[0], "study");
    assert!(header.contains(&"value_2".to_string()) && header.contains(&"best".to_string()));
    let records: Vec<csv::StringRecord> = rows.records().map(|r| r.unwrap()).collect();
    assert_eq!(records.len(), 3 + 4);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for study in ["skyhook-LA alpha", "ADD wheel mass"] {
        let mine: Vec<&csv::StringRecord> = records.iter().filter(|r| &r[0] == study).collect();
        let best: Vec<&&csv::StringRecord> =
            mine.iter().filter(|r| &r[col("best")] == "true").collect();
        assert_eq!(best.len(), 1, "{study}: one best point");
        // The best has the lowest score, recomputed here from the two indexes.
        let score = |r: &csv::StringRecord| {
            let x = |n: &str| r[col(n)].parse::<f64>().unwrap();
            0.5 * x("jt_comfort") + 0.5 * x("jt_roadholding")
        };
        for r in &mine {
            assert!((score(r) - r[col("score")].parse::<f64>().unwrap()).abs() < 1e-12);
            assert!(score(best[0]) <= score(r));
        }
    }
    let map: Vec<&csv::StringRecord> = records
        .iter()
        .filter(|r| &r[0] == "ADD wheel mass")
        .collect();
    assert_eq!(&map[0][col("parameter_1")], "vehicle.m_wheel_kg");
    assert_eq!(&map[0][col("unit_1")], "kg");
    assert_eq!(&map[1][col("parameter_2")], "damper.c_max");
    // The second axis varies fastest.
    assert_eq!(
        (&map[0][col("value_1")], &map[0][col("value_2")]),
        ("15", "3000")
    );
    assert_eq!(
        (&map[1][col("value_1")], &map[1][col("value_2")]),
        ("15", "6000")
    );
    assert_eq!(
        (&map[2][col("value_1")], &map[2][col("value_2")]),
        ("25", "3000")
    );
    let json = read(&out.join("run.json"));
    assert!(json.contains("\"study\""), "{json}");
}

// --- MR dampers ---------------------------------------------------------------------------

#[test]
fn check_prints_the_mr_dampers_and_variants_csv_names_them() {
    let dir = tempdir();
    let mut p = coarse("mr-damper.ron");
    p.settings.sine_sweep.f_min_hz = 1.0;
    let path = save(&p, dir.path(), "mr.ron");
    let o = exec(&["check", path.to_str().unwrap()]);
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        out.contains("MR damper, Bouc-Wen model, v_max = 2.25 V: c0a = 2100 N·s/m")
            && out.contains("η = 190 1/s")
            && out.contains("MR damper, tanh model, v_max = 2.25 V: c_va = 1785 N·s/m")
            && out.contains("at least 5 sub-steps per step"),
        "{out}"
    );
    let run = dir.path().join("out");
    run_ok(&path, &run, &["--only", "bump"], &[]);
    let variants = Csv::load(&run.join("variants.csv"));
    let (model, v_max) = (variants.col("mr_model"), variants.col("mr_v_max_v"));
    assert_eq!(model + 1, v_max);
    assert_eq!(
        v_max + 1,
        variants.rows[0].len(),
        "the MR columns come last"
    );
    let shown: Vec<(&str, &str)> = variants
        .rows
        .iter()
        .map(|r| (r[model].as_str(), r[v_max].as_str()))
        .collect();
    assert_eq!(
        shown,
        [
            ("", ""),
            ("", ""),
            ("bouc-wen", "2.25"),
            ("tanh", "2.25"),
            ("bouc-wen", "2.25")
        ]
    );
}
