//! Reading and writing project files.
//!
//! A project file is RON text (`//` comments allowed). Loading happens in two steps: a small
//! probe reads only the top-level `version` field and ignores everything else, then
//!
//! - `version == FORMAT_VERSION`: the full [`Project`] is parsed (unknown fields are errors);
//! - `version > FORMAT_VERSION`: [`ProjectError::NewerVersion`] ("written by a newer
//!   version");
//! - `version < FORMAT_VERSION`: the text goes through [`migrate`].
//!
//! Loading never validates: the GUI opens invalid-but-parseable projects so that the user can
//! fix them. Use `crate::validation::load_and_validate_file` (or `validate`) before a run.
//!
//! Saving is atomic: the text is written to a temporary file in the target's directory,
//! flushed and synced, then renamed over the target. On any error the target is untouched.

use std::io::Read;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::ValidationIssue;
use super::document::{FORMAT_VERSION, Project};

#[derive(Debug, thiserror::Error)]
pub enum ProjectError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Not a readable project: `message` starts with `line:column` of the problem.
    #[error("{origin}: {message}")]
    Parse { origin: String, message: String },
    #[error("{origin}: {} problem(s):\n{}", issues.len(), issues.iter().map(|i| format!("  {i}")).collect::<Vec<_>>().join("\n"))]
    Invalid {
        origin: String,
        issues: Vec<ValidationIssue>,
    },
    /// The file declares a format version above [`FORMAT_VERSION`].
    #[error(
        "{origin}: written by a newer version of Suspension Workbench (file format version \
         {found}; this program reads versions up to {FORMAT_VERSION}); update the program to \
         open it"
    )]
    NewerVersion { origin: String, found: u32 },
    /// The file declares an older format version that no migration handles.
    #[error(
        "{origin}: file format version {found} is not supported (this program reads format \
         version {FORMAT_VERSION})"
    )]
    UnsupportedVersion { origin: String, found: u32 },
}

/// Only the `version` field of a project file; every other field is skipped unread.
#[derive(Deserialize)]
#[serde(rename = "Project")]
struct VersionProbe {
    version: u32,
}

/// Whether a field is written in the file at all (whatever its value).
#[derive(Default)]
struct Present(bool);

impl<'de> Deserialize<'de> for Present {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Present, D::Error> {
        serde::de::IgnoredAny::deserialize(d).map(|_| Present(true))
    }
}

/// The fields of format version 2 that version 1 did not have, read from a file that says
/// it is version 1 (everything else is skipped unread). (Version 3's additions are seen on
/// the parsed document: an optional section and a law.)
#[derive(Deserialize, Default)]
#[serde(rename = "Project", default)]
struct NewerFieldsProbe {
    settings: SettingsProbe,
}

#[derive(Deserialize, Default)]
#[serde(rename = "Settings", default)]
struct SettingsProbe {
    ride: Present,
    iso_tests: Present,
    noise: NoiseProbe,
    sine_sweep: SweepProbe,
    optimal_bound: Option<BoundProbe>,
}

#[derive(Deserialize, Default)]
#[serde(rename = "SineSweep", default)]
struct SweepProbe {
    steady_tolerance: Present,
}

/// The optimal bound's fields whose absence an older file gives a meaning of its own.
#[derive(Deserialize, Default)]
#[serde(rename = "OptimalBound", default)]
struct BoundProbe {
    tolerance: Present,
    coarsening: Present,
    fine_iterations: Present,
}

#[derive(Deserialize, Default)]
#[serde(rename = "NoiseTest", default)]
struct NoiseProbe {
    iso_road: Present,
}

fn parse_error_at(origin: &str, text: &str, e: &ron::error::SpannedError) -> ProjectError {
    let (line, col) = (e.span.start.line, e.span.start.col);
    let path = field_path_at(text, line, col);
    let place = if path.is_empty() {
        String::new()
    } else {
        format!(" (in `{path}`)")
    };
    ProjectError::Parse {
        origin: origin.to_string(),
        message: format!("{line}:{col}: {}{place}", e.code),
    }
}

/// The field path (`variants[3].damper.c_min`, as in validation messages) of the value at
/// 1-based `line`:`col` of a RON text: a light scan of the text before that position that
/// tracks brackets, field names and sequence indices, skipping strings and comments. Enum
/// variant and struct names are not part of the path. Empty at the top level.
pub(crate) fn field_path_at(text: &str, line: usize, col: usize) -> String {
    struct Frame {
        seq: bool,
        field: Option<String>,
        index: usize,
    }
    let mut stack: Vec<Frame> = Vec::new();
    let mut chars = text
        .lines()
        .take(line)
        .enumerate()
        .flat_map(|(i, l)| {
            let take = if i + 1 == line {
                col.saturating_sub(1)
            } else {
                usize::MAX
            };
            l.chars().take(take).chain(std::iter::once('\n'))
        })
        .peekable();
    let mut pending_ident: Option<String> = None;
    while let Some(ch) = chars.next() {
        match ch {
            '"' => skip_string(&mut chars),
            '\'' => {
                // Char literal.
                while let Some(c) = chars.next() {
                    match c {
                        '\\' => {
                            chars.next();
                        }
                        '\'' => break,
                        _ => {}
                    }
                }
            }
            '/' if chars.peek() == Some(&'/') => {
                for c in chars.by_ref() {
                    if c == '\n' {
                        break;
                    }
                }
            }
            '/' if chars.peek() == Some(&'*') => {
                chars.next();
                let mut depth = 1usize;
                let mut prev = ' ';
                for c in chars.by_ref() {
                    if prev == '/' && c == '*' {
                        depth += 1;
                        prev = ' ';
                        continue;
                    }
                    if prev == '*' && c == '/' {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                        prev = ' ';
                        continue;
                    }
                    prev = c;
                }
            }
            c if c.is_alphanumeric() || c == '_' => {
                let mut ident = String::from(c);
                while let Some(&n) = chars.peek() {
                    if n.is_alphanumeric() || n == '_' || n == '.' || n == '-' || n == '+' {
                        ident.push(n);
                        chars.next();
                    } else {
                        break;
                    }
                }
                if (ident == "r" || ident == "br")
                    && matches!(chars.peek(), Some(&'"') | Some(&'#'))
                {
                    skip_raw_string(&mut chars);
                } else if ident == "b" && chars.peek() == Some(&'"') {
                    chars.next();
                    skip_string(&mut chars);
                } else {
                    pending_ident = Some(ident);
                }
                continue;
            }
            ':' => {
                if let (Some(frame), Some(name)) = (stack.last_mut(), pending_ident.take()) {
                    frame.field = Some(name);
                }
            }
            '(' | '{' => stack.push(Frame {
                seq: false,
                field: None,
                index: 0,
            }),
            '[' => stack.push(Frame {
                seq: true,
                field: None,
                index: 0,
            }),
            ')' | '}' | ']' => {
                stack.pop();
            }
            ',' => {
                if let Some(frame) = stack.last_mut() {
                    if frame.seq {
                        frame.index += 1;
                    } else {
                        frame.field = None;
                    }
                }
            }
            _ => {}
        }
        if !ch.is_whitespace() {
            pending_ident = None;
        }
    }
    let mut path = String::new();
    for frame in &stack {
        if frame.seq {
            path.push_str(&format!("[{}]", frame.index));
        } else if let Some(f) = &frame.field {
            if !path.is_empty() {
                path.push('.');
            }
            path.push_str(f);
        }
    }
    path
}

fn skip_string(chars: &mut impl Iterator<Item = char>) {
    while let Some(c) = chars.next() {
        match c {
            '\\' => {
                chars.next();
            }
            '"' => break,
            _ => {}
        }
    }
}

/// After `r` (or `br`): `#...#"..."#...#`.
fn skip_raw_string(chars: &mut std::iter::Peekable<impl Iterator<Item = char>>) {
    let mut hashes = 0usize;
    while chars.peek() == Some(&'#') {
        hashes += 1;
        chars.next();
    }
    if chars.next() != Some('"') {
        return;
    }
    let mut closing: Option<usize> = None;
    for c in chars.by_ref() {
        match (c, closing) {
            ('"', _) => {
                if hashes == 0 {
                    return;
                }
                closing = Some(0);
            }
            ('#', Some(n)) => {
                if n + 1 == hashes {
                    return;
                }
                closing = Some(n + 1);
            }
            _ => closing = None,
        }
    }
}

/// Parse RON text as `T` the way every project file is read: an optional field may be
/// written with or without `Some(…)` (`budget: (max_steps: 5e10)` and
/// `budget: Some((max_steps: 5e10))` read alike).
fn parse<'a, T: serde::Deserialize<'a>>(text: &'a str) -> ron::error::SpannedResult<T> {
    ron::Options::default()
        .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
        .from_str(text)
}

/// Read the `version` field of a project text without parsing the rest.
pub fn probe_version(text: &str, origin: &str) -> Result<u32, ProjectError> {
    parse::<VersionProbe>(text)
        .map(|p| p.version)
        .map_err(|e| parse_error_at(origin, text, &e))
}

/// Parse a project from RON text; `origin` names the file in messages.
///
/// Does not validate: see `crate::validation`.
pub fn load_str(text: &str, origin: &str) -> Result<Project, ProjectError> {
    // A byte-order mark some editors put at the start of UTF-8 files.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.trim().is_empty() {
        return Err(ProjectError::Parse {
            origin: origin.to_string(),
            message: "1:1: the file is empty (expected a project: `(version: 2, ...)`)".into(),
        });
    }
    let version = match probe_version(text, origin) {
        Ok(v) => v,
        Err(probe_err) => {
            // The probe only fails on broken syntax or a bad/missing `version`; the full
            // parser usually says more precisely what is wrong, so prefer its message.
            return Err(match parse::<Project>(text) {
                Err(e) => parse_error_at(origin, text, &e),
                Ok(_) => probe_err,
            });
        }
    };
    match version {
        FORMAT_VERSION => parse::<Project>(text).map_err(|e| parse_error_at(origin, text, &e)),
        v if v > FORMAT_VERSION => Err(ProjectError::NewerVersion {
            origin: origin.to_string(),
            found: v,
        }),
        v => migrate(v, text, origin),
    }
}

/// Upgrade the text of an older format `version` to a current [`Project`].
///
/// Version 1 (the chapter's analyses) is version 2 without the ride fields
/// (`settings.ride`, `settings.iso_tests`, `settings.noise.iso_road`), version 2 is
/// version 3 without the optimal bound (`settings.optimal_bound`) and the `Lq` law,
/// version 3 is version 4 without parameter studies and MR dampers, version 4 is version 5
/// without half cars, and version 5 is version 6 with Algorithm 1's fixed settling rule
/// (`steady_tolerance: 0`) and the bound optimised on the simulator's own grid
/// (`coarsening: 1`, `fine_iterations: 0`, `tolerance` 1e-5 when the file leaves it out),
/// version 6 is version 7 without measured road profiles (`settings.iso_tests[i].profile`):
/// every
/// later field an older file lacks has a default that reproduces what its version
/// computed (unweighted indexes, no ISO test, the shaped noise road, no bound). So an older
/// text parses with the current types, must not use anything its version did not have, and
/// is returned as the current version. When the format next changes incompatibly, freeze
/// the old types in a module of their own and convert from them here.
///
/// Migration happens in memory: the file on disk changes only when the user saves.
pub fn migrate(version: u32, text: &str, origin: &str) -> Result<Project, ProjectError> {
    if !(1..FORMAT_VERSION).contains(&version) {
        return Err(ProjectError::UnsupportedVersion {
            origin: origin.to_string(),
            found: version,
        });
    }
    // Every later version only added fields and variants that default to what the older
    // versions computed, so an older file parses as the current document; what it must
    // not do is use something its version did not have.
    let mut p = parse::<Project>(text).map_err(|e| parse_error_at(origin, text, &e))?;
    let mut newer: Vec<(String, u32)> = Vec::new();
    // The text parsed as a whole, so the probe (which skips everything else) does.
    let probe = parse::<NewerFieldsProbe>(text).unwrap_or_default();
    if version < 2 {
        let s = &probe.settings;
        for (field, used) in [
            ("settings.ride", s.ride.0),
            ("settings.iso_tests", s.iso_tests.0),
            ("settings.noise.iso_road", s.noise.iso_road.0),
        ] {
            if used {
                newer.push((format!("`{field}` is a field"), 2));
            }
        }
    }
    if p.settings.optimal_bound.is_some() {
        newer.push(("`settings.optimal_bound` is a field".into(), 3));
    }
    for (i, v) in p.variants.iter().enumerate() {
        if let super::Damper::SemiActive {
            law: super::ControlLaw::Lq { .. },
            ..
        } = v.damper
        {
            newer.push((
                format!("the law `Lq` of `variants[{i}].damper.law` is a law"),
                3,
            ));
        }
    }
    if !p.studies.is_empty() {
        newer.push(("`studies` is a field".into(), 4));
    }
    for (i, v) in p.variants.iter().enumerate() {
        if v.damper.mr().is_some() {
            newer.push((format!("`variants[{i}].damper.mr` is a field"), 4));
        }
    }
    for (i, v) in p.vehicles.iter().enumerate() {
        if !v.kind.is_quarter() {
            newer.push((format!("`vehicles[{i}].kind` is a field"), 5));
        }
    }
    for (i, v) in p.variants.iter().enumerate() {
        if v.rear_damper.is_some() {
            newer.push((format!("`variants[{i}].rear_damper` is a field"), 5));
        }
    }
    if let (Some(b), Some(found)) = (&mut p.settings.optimal_bound, &probe.settings.optimal_bound) {
        // Before version 6 the bound was optimised on the simulator's grid, to 1e-5.
        for (field, used) in [
            ("coarsening", found.coarsening.0),
            ("fine_iterations", found.fine_iterations.0),
        ] {
            if used {
                newer.push((format!("`settings.optimal_bound.{field}` is a field"), 6));
            }
        }
        b.coarsening = 1;
        b.fine_iterations = 0;
        if !found.tolerance.0 {
            b.tolerance = 1e-5;
        }
    }
    // Before version 6 Algorithm 1 settled and recorded every period.
    if probe.settings.sine_sweep.steady_tolerance.0 {
        newer.push((
            "`settings.sine_sweep.steady_tolerance` is a field".into(),
            6,
        ));
    }
    p.settings.sine_sweep.steady_tolerance = 0.0;
    for (j, t) in p.settings.iso_tests.iter().enumerate() {
        if t.profile.is_some() {
            newer.push((format!("`settings.iso_tests[{j}].profile` is a field"), 7));
        }
    }
    if let Some((what, since)) = newer.iter().find(|(_, since)| *since > version) {
        return Err(ProjectError::Parse {
            origin: origin.to_string(),
            message: format!(
                "{what} of file format version {since}, but the file declares version \
                 {version}; set `version: {FORMAT_VERSION}`"
            ),
        });
    }
    p.version = FORMAT_VERSION;
    Ok(p)
}

/// Largest project file read, bytes. A project is a few kilobytes of settings; anything
/// near this is not a project.
pub(crate) const MAX_PROJECT_FILE_BYTES: u64 = 4 << 20;

/// Read and parse a project file (no validation). Files above
/// `MAX_PROJECT_FILE_BYTES` are refused without being read whole.
pub fn load_file(path: &Path) -> Result<Project, ProjectError> {
    load_file_with_text(path).map(|(p, _)| p)
}

/// [`load_file`] and the text it read (a save lays the project out like it).
pub fn load_file_with_text(path: &Path) -> Result<(Project, String), ProjectError> {
    let io_err = |source: std::io::Error| ProjectError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io_err)?;
    let mut bytes = Vec::new();
    file.take(MAX_PROJECT_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io_err)?;
    if bytes.len() as u64 > MAX_PROJECT_FILE_BYTES {
        return Err(io_err(std::io::Error::other(format!(
            "the file is larger than {} MiB, the most a project file may be",
            MAX_PROJECT_FILE_BYTES >> 20
        ))));
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        io_err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        ))
    })?;
    let mut p = load_str(&text, &path.display().to_string())?;
    p.settings.base_dir = super::BaseDir(Some(crate::fsutil::parent_dir(path)));
    Ok((p, text))
}

/// The formatting of saved files: 4-space indentation, no struct names, one field per line
/// (colours stay on one line as `(r, g, b)`), strings unescaped where RON allows.
pub fn pretty_config() -> ron::ser::PrettyConfig {
    ron::ser::PrettyConfig::new()
        .indentor("    ")
        .struct_names(false)
        .separate_tuple_members(false)
        .enumerate_arrays(false)
        .compact_arrays(false)
        .escape_strings(false)
}

/// The RON text of a project, pretty-printed; [`load_str`] reads it back equal.
pub fn to_ron_string(project: &Project) -> String {
    try_to_ron_string(project).unwrap_or_default()
}

/// As [`to_ron_string`], reporting a serialisation failure instead of returning "".
pub fn try_to_ron_string(project: &Project) -> Result<String, ron::Error> {
    let mut text = ron::ser::to_string_pretty(project, pretty_config())?;
    text.push('\n');
    Ok(text)
}

/// Write a project file atomically (`fsutil::write_atomic`): on error the previous file is
/// untouched and no temporary file is left.
pub fn save_file(project: &Project, path: &Path) -> Result<(), ProjectError> {
    save_file_laid_out(project, path, None).map(|_| ())
}

/// The text a save of `project` writes when the file was `layout` (the text as loaded or
/// last saved): the project's RON laid out like `layout`, its comments kept next to the
/// values they describe ([`super::preserve`]); the comments that sat inside values now
/// replaced or removed are listed. Without a layout, or when the layout cannot be read, or
/// when the merge would not read back as `project`, the plain text (and every comment of
/// the layout listed as dropped).
pub fn laid_out_text(project: &Project, layout: Option<&str>) -> Result<LaidOut, ron::Error> {
    let fresh = try_to_ron_string(project)?;
    let Some(layout) = layout else {
        return Ok(LaidOut {
            text: fresh,
            dropped: Vec::new(),
            note: None,
        });
    };
    // A layout that cannot be kept costs its comments; without any there is nothing to
    // ask about.
    let plain = |why: String| {
        let dropped = super::preserve::comments(layout);
        LaidOut {
            text: fresh.clone(),
            note: (!dropped.is_empty()).then_some(why),
            dropped,
        }
    };
    Ok(match super::preserve::merge(layout, &fresh) {
        Ok(m) => match load_str(&m.text, "the merged text") {
            Ok(back) if back == *project => LaidOut {
                text: m.text,
                dropped: m.dropped,
                note: None,
            },
            _ => plain("the file's layout could not be kept exactly".into()),
        },
        Err(e) => plain(e.to_string()),
    })
}

/// What [`laid_out_text`] gives.
#[derive(Clone, Debug, PartialEq)]
pub struct LaidOut {
    pub text: String,
    /// Comments of the layout the text no longer has, as written.
    pub dropped: Vec<String>,
    /// Why the layout was not used at all, when it was not and that lost comments.
    pub note: Option<String>,
}

/// [`save_file`] keeping the layout and comments of `layout` ([`laid_out_text`]). Returns
/// what was written.
pub fn save_file_laid_out(
    project: &Project,
    path: &Path,
    layout: Option<&str>,
) -> Result<LaidOut, ProjectError> {
    let io_err = |source: std::io::Error| ProjectError::Io {
        path: path.to_path_buf(),
        source,
    };
    let out = laid_out_text(project, layout).map_err(|e| {
        io_err(std::io::Error::other(format!(
            "cannot write the project: {e}"
        )))
    })?;
    crate::fsutil::write_bytes_atomic(path, out.text.as_bytes()).map_err(io_err)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_paths_skip_strings_comments_and_enum_names() {
        let text = "// a (comment [with brackets\n(\n  version: 1, /* (nested /* x */ ) */\n  \
                    name: \"a ( [ string, \\\" with: quotes\",\n  variants: [\n    (name: r#\"raw \
                    \"( x\"#, damper: Passive(c: 1.0)),\n    (damper: SemiActive(law: \
                    SkyhookLa(alpha: X";
        let last_line = text.lines().count();
        let last_col = text.lines().last().map_or(0, |l| l.chars().count()) + 1;
        assert_eq!(
            field_path_at(text, last_line, last_col - 1),
            "variants[1].damper.law.alpha"
        );
        assert_eq!(field_path_at(text, 3, 3), "");
        assert_eq!(field_path_at(text, 4, 10), "name");
    }

    #[test]
    fn parse_errors_in_commented_files_name_the_field() {
        let text =
            crate::project::examples::BOOK_MOTORCYCLE.replacen("alpha: 0.5", "alpha: \"x\"", 1);
        let msg = load_str(&text, "b.ron")
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(msg.contains("variants[4].damper.law.alpha"), "{msg}");
        assert!(msg.starts_with("b.ron: "), "{msg}");
    }
}
