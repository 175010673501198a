//! Measured road profiles (methods.md §10.5) against independent references: a CSV table of a
//! generated ISO 8608 record driven at the record's own speed gives the generated test's
//! figures exactly; an OpenCRG file of a class-B profile, written here in each of the four
//! data formats, reads back to the same RMS and is fitted class B; malformed files are
//! refused with the file, the field and the line; the result keys follow the file's content;
//! an older file may not use the field.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use suspension_engine::analysis::{self, NoiseOutcome};
use suspension_engine::output::road_class_fit;
use suspension_engine::pipeline::{self, Analysis, ResultKind};
use suspension_engine::project::{
    IsoRoad, IsoTest, Project, RoadClass, RoadProfile, examples, load_str,
};
use suspension_engine::runner;

/// The coarse book study with three variants and a generated class-B test at 20 m/s.
fn project() -> Project {
    let mut p = examples::coarse_book_study();
    p.variants
        .retain(|v| ["passive-cnom", "skyhook", "groundhook"].contains(&v.name.as_str()));
    p.settings.noise.welch_resolution_hz = 0.5;
    p.settings.iso_tests = vec![IsoTest {
        name: "generated".into(),
        road: IsoRoad {
            class: RoadClass::B,
            speed_m_s: 20.0,
            seed: 3,
            ..IsoRoad::default()
        },
        profile: None,
        duration_s: 12.0,
        skip_s: 2.0,
    }];
    p
}

fn measured(file: &Path, detrend: bool) -> IsoTest {
    IsoTest {
        name: "measured".into(),
        road: IsoRoad {
            speed_m_s: 20.0,
            ..IsoRoad::default()
        },
        profile: Some(RoadProfile {
            file: file.display().to_string(),
            detrend,
            ..RoadProfile::default()
        }),
        duration_s: 12.0,
        skip_s: 2.0,
    }
}

/// The generated test's road, `zr(k·dt)` for `k = 0 … steps`.
fn generated_road(p: &Project) -> Vec<f64> {
    let t = &p.settings.iso_tests[0];
    analysis::iso_road(&t.road, t.duration_s, p.settings.dt_s)
        .expect("the road")
        .samples()
        .collect()
}

/// The generated test's road as a CSV table, one row per step at its speed (20 m/s):
/// `x = (v·k)·dt`, the very distances the drive computes.
fn generated_table(p: &Project) -> String {
    let (v, dt) = (20.0, p.settings.dt_s);
    let mut text = String::from("x_m,z_m\n");
    for (k, z) in generated_road(p).iter().enumerate() {
        text += &format!("{},{z}\n", (v * k as f64) * dt);
    }
    text
}

fn run(p: &Project) -> suspension_engine::RunResults {
    let issues = suspension_engine::validation::validate(p);
    assert!(issues.is_empty(), "{issues:?}");
    runner::run_project(p, &[Analysis::Iso], &|_| {}, &AtomicBool::new(false))
        .unwrap_or_else(|e| panic!("{e}"))
}

fn outcome(r: &suspension_engine::RunResults, v: usize, j: usize) -> &NoiseOutcome {
    r.variants[v].iso[j]
        .as_ref()
        .expect("an outcome")
        .0
        .as_ref()
}

fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary folder")
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).expect("write");
    path
}

#[test]
fn a_csv_table_of_a_generated_record_gives_the_generated_tests_figures_exactly() {
    let mut p = project();
    let dir = tempdir();
    let file = write(dir.path(), "b.csv", generated_table(&p).as_bytes());
    p.settings.iso_tests.push(measured(&file, false));
    let r = run(&p);
    for i in 0..p.variants.len() {
        let (a, b) = (outcome(&r, i, 0), outcome(&r, i, 1));
        // Serialised whole: every figure, series and spectrum, bit for bit.
        assert_eq!(
            serde_json::to_string(a).unwrap(),
            serde_json::to_string(b).unwrap(),
            "variant {}",
            p.variants[i].name
        );
    }
    // The generated road and the measured one are both fitted class B.
    for j in 0..2 {
        let (fit, rms) = road_class_fit(&p, &r, j).expect("a fit");
        assert_eq!(fit.class, 'B', "{fit:?}");
        assert!((fit.waviness - 2.0).abs() < 0.25, "{fit:?}");
        assert!(rms > 0.0);
    }
    // Detrended, the same table is another road (and another result).
    let k0 = pipeline::variant_key(&p, 0, ResultKind::Iso(1));
    p.settings.iso_tests[1] = measured(&file, true);
    assert_ne!(k0, pipeline::variant_key(&p, 0, ResultKind::Iso(1)));
}

/// One value in a text field of `width` characters.
fn field(z: f64, width: usize) -> String {
    if z.is_nan() {
        return "*".repeat(width);
    }
    let s = format!("{z:>w$.p$}", w = width, p = width - 3);
    assert_eq!(s.len(), width, "{s}");
    s
}

/// An OpenCRG file of `rows` cross sections `du` apart, in `format`: three long sections at
/// v = −0.5, 0 and 0.5 m (the profile's half, the profile and its negative) or, `wide`,
/// nine at v = −1, −0.75, … 1 m (the profile times cos(4π·v): itself at 0, its negative at
/// ±0.25 m), so that a text record (a reference-line channel first) wraps over two lines
/// (`LRFI`) or three (`LDFI`).
fn crg_file(format: &str, du: f64, mid: &[f64]) -> Vec<u8> {
    crg_file_of(format, du, mid, false)
}

fn crg_file_of(format: &str, du: f64, mid: &[f64], wide: bool) -> Vec<u8> {
    let rows = mid.len();
    let positions: Vec<f64> = if wide {
        (0..9).map(|j| -1.0 + 0.25 * j as f64).collect()
    } else {
        vec![-0.5, 0.0, 0.5]
    };
    let factor = |v: f64| -> f64 {
        if wide {
            (4.0 * std::f64::consts::PI * v).cos().round()
        } else {
            [0.5, 1.0, -1.0][((v + 0.5) / 0.5).round() as usize]
        }
    };
    let mut head = format!(
        "$CT\nA class-B profile written for the tests\n$\n$ROAD_CRG\n\
         REFERENCE_LINE_START_U = 0.0\nREFERENCE_LINE_END_U = {}\n\
         REFERENCE_LINE_INCREMENT = {du}  ! metres\n$\n* a comment line\n$KD_Definition\n#:{format}\n\
         D:reference line phi,rad\n",
        (rows - 1) as f64 * du
    );
    for v in &positions {
        head += &format!("D:long section at v = {v:6.3},m\n");
    }
    head += "$\n";
    head += &"$".repeat(72);
    head += "\n";
    let mut bytes = head.into_bytes();
    let record = |i: usize| -> Vec<f64> {
        std::iter::once(0.0)
            .chain(positions.iter().map(|v| mid[i] * factor(*v)))
            .collect()
    };
    match format {
        "LRFI" | "LDFI" => {
            let (w, per) = if format == "LRFI" { (10, 8) } else { (20, 4) };
            for i in 0..rows {
                let r = record(i);
                let mut line = String::new();
                for (k, z) in r.iter().enumerate() {
                    line += &field(*z, w);
                    if (k + 1) % per == 0 || k + 1 == r.len() {
                        line.push('\n');
                    }
                }
                bytes.extend_from_slice(line.as_bytes());
            }
        }
        _ => {
            let start = bytes.len();
            for i in 0..rows {
                for z in record(i) {
                    if format == "KRBI" {
                        bytes.extend_from_slice(&(z as f32).to_be_bytes());
                    } else {
                        bytes.extend_from_slice(&z.to_be_bytes());
                    }
                }
            }
            // NaN padding to a multiple of 80 bytes.
            while (bytes.len() - start) % 80 != 0 {
                if format == "KRBI" {
                    bytes.extend_from_slice(&f32::NAN.to_be_bytes());
                } else {
                    bytes.extend_from_slice(&f64::NAN.to_be_bytes());
                }
            }
        }
    }
    bytes
}

fn rms(z: &[f64]) -> f64 {
    (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt()
}

#[test]
fn an_opencrg_class_b_profile_round_trips_in_every_format_to_its_rms_and_class() {
    let p0 = project();
    // The generated record as a profile 2 cm apart (every 10th sample at 20 m/s, 1e-4 s).
    let road = generated_road(&p0);
    let mut mid: Vec<f64> = road.iter().step_by(10).copied().collect();
    let want = rms(&mid);
    // One missing value, filled from its neighbours.
    mid[100] = f64::NAN;
    let dir = tempdir();
    for format in ["LRFI", "LDFI", "KRBI", "KDBI"] {
        let file = write(
            dir.path(),
            &format!("b-{format}.crg"),
            &crg_file_of(format, 0.02, &mid, true),
        );
        let spec = RoadProfile {
            file: file.display().to_string(),
            detrend: false,
            ..RoadProfile::default()
        };
        let base = Default::default();
        let got = suspension_engine::profile::load(&spec, &base).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(got.x.len(), mid.len(), "{format}");
        assert_eq!(got.filled, 1, "{format}");
        assert!((got.x[1] - 0.02).abs() < 1e-12);
        let tol = if format.starts_with('L') { 1e-4 } else { 1e-6 };
        assert!(
            (rms(&got.z) / want - 1.0).abs() < tol,
            "{format}: RMS {} against {want}",
            rms(&got.z)
        );
        // Halfway between the profile and its negative: nothing.
        let zero = suspension_engine::profile::load(
            &RoadProfile {
                v_m: 0.125,
                ..spec.clone()
            },
            &base,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert!(zero.z.iter().all(|z| z.abs() < 1e-6), "{format}");
        // Driven as a test: class B.
        let mut p = project();
        p.variants.truncate(1);
        p.settings.reference = p.variants[0].name.clone();
        p.settings.iso_tests = vec![measured(&file, false)];
        let r = run(&p);
        let (fit, _) = road_class_fit(&p, &r, 0).expect("a fit");
        assert_eq!(fit.class, 'B', "{format}: {fit:?}");
    }
}

/// A test on `bytes` written as `name`: the validation's message about its file.
fn refusal(name: &str, bytes: &[u8]) -> String {
    let dir = tempdir();
    let file = write(dir.path(), name, bytes);
    let mut p = project();
    p.settings.iso_tests = vec![measured(&file, true)];
    let issues = suspension_engine::validation::validate(&p);
    let issue = issues
        .iter()
        .find(|i| i.path == "settings.iso_tests[0].profile.file")
        .unwrap_or_else(|| panic!("{name}: not refused at its field: {issues:?}"));
    assert!(
        issue.message.contains(name),
        "{name}: the file unnamed: {}",
        issue.message
    );
    issue.message.clone()
}

#[test]
fn malformed_profiles_are_refused_with_the_file_the_field_and_the_line() {
    let mid: Vec<f64> = (0..200).map(|k| 0.01 * (k as f64 * 0.3).sin()).collect();
    let text = String::from_utf8(crg_file("LRFI", 0.05, &mid)).unwrap();
    let head_end = text.find(&"$".repeat(72)).unwrap() + 73;
    let header_lines = text[..head_end].lines().count();
    let binary = crg_file("KRBI", 0.05, &mid);
    let bin_head = binary
        .windows(73)
        .position(|w| w == format!("{}\n", "$".repeat(72)).as_bytes())
        .unwrap()
        + 73;
    let mut nan_run = mid.clone();
    for z in &mut nan_run[50..57] {
        *z = f64::NAN;
    }
    let mut little = binary[..bin_head].to_vec();
    for m in &mid {
        for z in [0.0, 0.5 * m, *m, -m] {
            little.extend_from_slice(&(z as f32 + 312.5).to_le_bytes());
        }
    }
    let first_data = format!("line {}", header_lines + 1);
    let last_line = format!("line {}", text.lines().count());
    let format_line = format!(
        "line {}",
        text.lines().position(|l| l.starts_with("#:")).unwrap() + 1
    );
    let cases: Vec<(&str, Vec<u8>, Vec<&str>)> = vec![
        (
            "row.csv",
            b"x_m,z_m\n0,0\n0.1,0.1\n0.2\n".to_vec(),
            vec!["line 4", "1 value(s)"],
        ),
        (
            "header.csv",
            b"x,z\n0,0\n".to_vec(),
            vec!["line 1", "in metres"],
        ),
        (
            "order.csv",
            b"x_m,z_m\n0,0\n0.1,0\n0.1,0\n".to_vec(),
            vec!["line 4", "must increase"],
        ),
        (
            "nan.csv",
            b"x_m,z_m\n0,0\n0.1,nan\n".to_vec(),
            vec!["line 3", "finite"],
        ),
        ("empty.crg", Vec::new(), vec!["no `$$$$` line"]),
        (
            "cut.crg",
            text.as_bytes()[..text.len() - 36].to_vec(),
            vec![&last_line[..], "character(s)"],
        ),
        (
            "format.crg",
            text.replace("#:LRFI", "#:XXXX").into_bytes(),
            vec![&format_line[..], "data format `XXXX`"],
        ),
        (
            "open.crg",
            text.replacen("$\n* a comment", "* a comment", 1)
                .into_bytes(),
            vec!["$ROAD_CRG (line 4) is not closed", "`$` line"],
        ),
        (
            "short.crg",
            {
                let mut t = text.clone();
                let at = head_end + 5;
                t.replace_range(at..at + 20, "");
                t.into_bytes()
            },
            vec![&first_data[..], "character(s)"],
        ),
        (
            "field.crg",
            {
                let mut t = text.clone();
                t.replace_range(head_end + 12..head_end + 17, "ab#cd");
                t.into_bytes()
            },
            vec![&first_data[..], "not a number"],
        ),
        (
            "nanrun.crg",
            crg_file("LRFI", 0.05, &nan_run),
            vec!["7 missing value(s)"],
        ),
        (
            "payload.crg",
            binary[..binary.len() - 400].to_vec(),
            vec!["record", "complete record(s)"],
        ),
        (
            "claim.crg",
            {
                let head = String::from_utf8_lossy(&binary[..bin_head]).into_owned();
                let at = head.find("REFERENCE_LINE_END_U").unwrap();
                let end = at + head[at..].find('\n').unwrap();
                let mut b = format!("{}REFERENCE_LINE_END_U = 1e9{}", &head[..at], &head[end..])
                    .into_bytes();
                b.extend_from_slice(&binary[bin_head..]);
                b
            },
            vec!["claims"],
        ),
        ("little.crg", little, vec!["big-endian"]),
        (
            "sections.crg",
            text.replace("D:long section", "D:something").into_bytes(),
            vec!["no `D:long section`"],
        ),
    ];
    for (name, bytes, needles) in cases {
        let m = refusal(name, &bytes);
        for n in needles {
            assert!(m.contains(n), "{name}: {n:?} not in: {m}");
        }
    }
    // A file that is not there.
    let mut p = project();
    p.settings.iso_tests = vec![measured(Path::new("/nonexistent/road.csv"), true)];
    let issues = suspension_engine::validation::validate(&p);
    assert!(
        issues.iter().any(
            |i| i.path.ends_with("profile.file") && i.message.contains("/nonexistent/road.csv")
        ),
        "{issues:?}"
    );
    // Too short for the drive: named at start_m with the length needed.
    let dir = tempdir();
    let file = write(dir.path(), "short.csv", b"x_m,z_m\n0,0\n1,0\n2,0\n");
    let mut p = project();
    p.settings.iso_tests = vec![measured(&file, true)];
    let issues = suspension_engine::validation::validate(&p);
    assert!(
        issues
            .iter()
            .any(|i| i.path.ends_with("profile.start_m") && i.message.contains("needs 240 m")),
        "{issues:?}"
    );
}

#[test]
fn a_binary_payload_starting_with_a_line_feed_byte_is_read_from_the_byte_after_the_header() {
    // 0x0A as the first byte of the first value (big-endian float32 0x0A000000).
    let first = f32::from_bits(0x0A00_0000) as f64;
    let mid: Vec<f64> = (0..100)
        .map(|k| if k == 0 { first } else { 0.001 * k as f64 })
        .collect();
    let mut bytes = crg_file("KRBI", 0.1, &mid);
    // The phi channel's first value is the record's first bytes: make it 0x0A… too.
    let head = bytes
        .windows(73)
        .position(|w| w == format!("{}\n", "$".repeat(72)).as_bytes())
        .unwrap()
        + 73;
    bytes[head..head + 4].copy_from_slice(&0x0A00_0000u32.to_be_bytes());
    let dir = tempdir();
    let file = write(dir.path(), "lf.crg", &bytes);
    let spec = RoadProfile {
        file: file.display().to_string(),
        detrend: false,
        ..RoadProfile::default()
    };
    let p = suspension_engine::profile::load(&spec, &Default::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(p.z[0], first);
    assert!((p.z[99] - 0.099).abs() < 1e-7);
}

#[test]
fn the_results_follow_the_files_content_and_an_older_file_may_not_name_one() {
    let dir = tempdir();
    let file = write(dir.path(), "r.csv", b"x_m,z_m\n0,0\n0.5,0.001\n");
    let mut p = project();
    p.settings.iso_tests = vec![measured(&file, true)];
    let key = |p: &Project| pipeline::variant_key(p, 0, ResultKind::Iso(0));
    let k0 = key(&p);
    assert_eq!(k0, key(&p), "an unchanged file keeps its key");
    std::fs::write(&file, b"x_m,z_m\n0,0\n0.5,0.002\n").unwrap();
    assert_ne!(k0, key(&p), "an edited file (same length) is another road");
    // Relative to the project file's folder.
    let ron = suspension_engine::project::to_ron_string(&Project {
        settings: suspension_engine::project::Settings {
            iso_tests: vec![IsoTest {
                profile: Some(RoadProfile {
                    file: "r.csv".into(),
                    ..RoadProfile::default()
                }),
                ..p.settings.iso_tests[0].clone()
            }],
            ..p.settings.clone()
        },
        ..p.clone()
    });
    let path = write(dir.path(), "p.ron", ron.as_bytes());
    let loaded = suspension_engine::load_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let spec = loaded.settings.iso_tests[0].profile.as_ref().unwrap();
    assert!(suspension_engine::profile::load(spec, &loaded.settings.base_dir).is_ok());
    // Version 6 had no profiles.
    let old = ron.replacen(
        &format!("version: {}", suspension_engine::project::FORMAT_VERSION),
        "version: 6",
        1,
    );
    let e = load_str(&old, "old.ron").expect_err("a version-7 field in version 6");
    assert!(
        e.to_string().contains("settings.iso_tests[0].profile")
            && e.to_string().contains("version 7"),
        "{e}"
    );
}

/// A half car on the same two roads: the measured one gives the generated test's figures
/// for both corners and the pitch, bit for bit (the rear wheel reads the same record the
/// wheelbase over the speed later).
#[test]
fn a_half_car_on_the_csv_table_of_a_generated_record_gives_the_generated_figures() {
    let mut p = project();
    let car = examples::mid_size_car_side();
    let name = car.name.clone();
    p.vehicles.push(car);
    for v in &mut p.variants {
        v.vehicle = name.clone();
    }
    for v in &mut p.variants {
        if let suspension_engine::project::Damper::SemiActive { c_min, c_max, .. } = &mut v.damper {
            (*c_min, *c_max) = (300.0, 4000.0);
        }
    }
    let dir = tempdir();
    let file = write(dir.path(), "b.csv", generated_table(&p).as_bytes());
    p.settings.iso_tests.push(measured(&file, false));
    let r = run(&p);
    for i in 0..p.variants.len() {
        let (a, b) = (outcome(&r, i, 0), outcome(&r, i, 1));
        assert!(a.other.is_some(), "the rear corner's figures");
        assert_eq!(
            serde_json::to_string(a).unwrap(),
            serde_json::to_string(b).unwrap(),
            "variant {}",
            p.variants[i].name
        );
    }
}

/// The edge cases a review found: the last long section read alone (its neighbour's
/// missing values do not leak into it), a `$CT` block closed by the next section's keyword,
/// values beyond a record's on its line, a spacing above a metre, stray bytes after binary
/// records, the right track of a one-track table, a high-pass above the sample rate.
#[test]
fn the_edges_of_the_readers_are_read_or_refused_as_documented() {
    let dir = tempdir();
    let head = |code: &str, extra: &str| {
        format!(
            "$ROAD_CRG\nREFERENCE_LINE_END_U = 0.9\nREFERENCE_LINE_INCREMENT = 0.1\n{extra}$\n\
             $KD_Definition\n#:{code}\nD:long section at v = -1.000,m\nD:long section at v = 1.000,m\n$\n$$$$\n"
        )
    };
    // The right-hand section complete, the left one with seven missing values.
    let mut text = head("LRFI", "");
    for k in 0..10 {
        let left = if (1..8).contains(&k) {
            field(f64::NAN, 10)
        } else {
            field(0.0, 10)
        };
        text += &format!("{left}{}\n", field(0.001 * k as f64, 10));
    }
    let file = write(dir.path(), "edge.crg", text.as_bytes());
    let spec = RoadProfile {
        file: file.display().to_string(),
        v_m: 1.0,
        detrend: false,
        ..RoadProfile::default()
    };
    let p = suspension_engine::profile::load(&spec, &Default::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(p.filled, 0);
    assert!((p.z[9] - 0.009).abs() < 1e-9);
    // A comment closed by `$ROAD_CRG`: its keys are read.
    let ct = format!(
        "$CT\nmeasured\n{}",
        head("LRFI", "")
            .replace("INCREMENT = 0.1", "INCREMENT = 0.5")
            .replace("END_U = 0.9", "END_U = 4.5")
    );
    let mut t2 = ct.clone();
    for _ in 0..10 {
        t2 += &format!("{}{}\n", field(0.0, 10), field(0.0, 10));
    }
    let file = write(dir.path(), "ct.crg", t2.as_bytes());
    let p = suspension_engine::profile::load(
        &RoadProfile {
            file: file.display().to_string(),
            ..spec.clone()
        },
        &Default::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        (p.x[1] - 0.5).abs() < 1e-12,
        "the increment was not read: {}",
        p.x[1]
    );
    // Refusals.
    let mut extra = head("LRFI", "");
    for _ in 0..10 {
        extra += &format!("{}{}{}\n", field(0.0, 10), field(0.0, 10), field(1.0, 10));
    }
    let m = refusal("extra.crg", extra.as_bytes());
    assert!(
        m.contains("line 11") && m.contains("more than the 2 value(s)"),
        "{m}"
    );
    let wide = head("LRFI", "")
        .replace("INCREMENT = 0.1", "INCREMENT = 50")
        .replace("END_U = 0.9", "END_U = 450");
    let m = refusal(
        "wide.crg",
        (wide + &format!("{}{}\n", field(0.0, 10), field(0.0, 10)).repeat(10)).as_bytes(),
    );
    assert!(m.contains("INCREMENT = 50"), "{m}");
    let mut bin = head("KRBI", "").into_bytes();
    for _ in 0..20 {
        bin.extend_from_slice(&0.001f32.to_be_bytes());
    }
    bin.extend_from_slice(&[0x7f, 0xc0]);
    let m = refusal("stray.crg", &bin);
    assert!(m.contains("2 stray byte(s)"), "{m}");
    // One track named otherwise than z_m, driven on the right: refused at the track.
    let file = write(dir.path(), "h.csv", b"x_m,h_m\n0,0\n1,0\n");
    let mut p = project();
    p.settings.iso_tests = vec![measured(&file, true)];
    let prof = p.settings.iso_tests[0].profile.as_mut().unwrap();
    prof.track = suspension_engine::project::ProfileTrack::Right;
    prof.high_pass_m = Some(1e-3);
    let issues = suspension_engine::validation::validate(&p);
    for (field, needle) in [
        ("track", "one track"),
        ("high_pass_m", "quarter of the sample rate"),
    ] {
        assert!(
            issues.iter().any(
                |i| i.path.ends_with(&format!("profile.{field}")) && i.message.contains(needle)
            ),
            "{field}: {issues:?}"
        );
    }
}
