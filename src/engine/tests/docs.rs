//! The product's documents against the code: the field reference of the project format is
//! the field table itself, every RON example in a document is a project that loads and
//! validates, every link resolves, and every `methods.md §N` the code cites exists.
//!
//! `SW_UPDATE_DOCS=1 cargo test --release -p suspension-engine --test docs` rewrites the
//! field reference from the table.

use std::path::{Path, PathBuf};

use suspension_engine::project::{fields, load_str};
use suspension_engine::validation::validate;

fn root() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).to_path_buf()
}

fn documents() -> Vec<PathBuf> {
    let mut v = vec![root().join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("assets/docs"))
        .expect("assets/docs")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    assert!(docs.len() >= 8, "{docs:?}");
    v.extend(docs);
    v
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The fenced blocks of `text` with the given info string.
fn fenced<'a>(text: &'a str, info: &str) -> Vec<&'a str> {
    let open = format!("```{info}\n");
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(a) = rest.find(&open) {
        let body = &rest[a + open.len()..];
        let Some(b) = body.find("\n```") else { break };
        out.push(&body[..b + 1]);
        rest = &body[b + 4..];
    }
    out
}

#[test]
fn the_field_reference_is_the_field_table() {
    let path = root().join("assets/docs/project-format.md");
    let text = read(&path);
    let (begin, end) = ("<!-- fields:begin -->\n", "<!-- fields:end -->");
    let a = text
        .find(begin)
        .expect("the field reference's begin marker")
        + begin.len();
    let b = text.find(end).expect("the field reference's end marker");
    let table = fields::markdown_table();
    if std::env::var_os("SW_UPDATE_DOCS").is_some() {
        let updated = format!("{}{table}{}", &text[..a], &text[b..]);
        std::fs::write(&path, updated).expect("write project-format.md");
        return;
    }
    assert_eq!(
        &text[a..b],
        table,
        "assets/docs/project-format.md's field reference differs from the field table; \
         regenerate it with SW_UPDATE_DOCS=1"
    );
    // One row per field the validation can name.
    assert_eq!(table.lines().count(), fields::Field::ALL.len() + 2);
    for f in fields::Field::ALL {
        assert!(
            table.contains(&format!(".{}` |", f.suffix())),
            "{}",
            f.suffix()
        );
    }
}

#[test]
fn every_ron_example_in_the_documents_loads_and_validates() {
    let mut n = 0;
    for doc in documents() {
        for (k, block) in fenced(&read(&doc), "ron").into_iter().enumerate() {
            let origin = format!("{} (ron block {})", doc.display(), k + 1);
            let p = load_str(block, &origin).unwrap_or_else(|e| panic!("{e}"));
            let issues = validate(&p);
            assert!(issues.is_empty(), "{origin}: {issues:?}");
            n += 1;
        }
    }
    assert!(n >= 2, "the documents hold {n} RON examples");
}

#[test]
fn an_optional_field_reads_with_and_without_some() {
    let base = suspension_engine::project::to_ron_string(
        &suspension_engine::project::examples::default_project(),
    );
    for spelling in [
        "budget: Some((max_steps: 5e10, max_output_mb: 2000.0))",
        "budget: (max_steps: 5e10, max_output_mb: 2000.0)",
    ] {
        let text = base.replacen(
            "settings: (",
            &format!("settings: (\n        {spelling},"),
            1,
        );
        let p = load_str(&text, "budget").unwrap_or_else(|e| panic!("{spelling}: {e}"));
        let b = p.settings.budget.expect("the budget is read");
        assert_eq!((b.max_steps, b.max_output_mb), (5e10, 2000.0), "{spelling}");
    }
}

#[test]
fn every_link_of_the_documents_resolves() {
    for doc in documents() {
        let text = read(&doc);
        let dir = doc.parent().expect("folder");
        let mut rest = text.as_str();
        while let Some(a) = rest.find("](") {
            let body = &rest[a + 2..];
            let Some(b) = body.find(')') else { break };
            let target = &body[..b];
            rest = &body[b..];
            if target.starts_with("http") || target.starts_with('#') || target.contains(' ') {
                continue;
            }
            let file = target.split('#').next().unwrap_or(target);
            assert!(
                dir.join(file).exists(),
                "{}: the link to {target} leads nowhere",
                doc.display()
            );
        }
    }
}

#[test]
fn every_cited_methods_section_exists() {
    let methods = read(&root().join("assets/docs/methods.md"));
    let sections: Vec<u32> = methods
        .lines()
        .filter_map(|l| l.strip_prefix("## "))
        .filter_map(|l| l.split('.').next()?.trim().parse().ok())
        .collect();
    assert!(sections.len() >= 14, "{sections:?}");
    let mut files = Vec::new();
    for dir in ["src", "tests", "projects", "benches"] {
        let mut stack = vec![root().join(dir)];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
                let p = e.path();
                if p.is_dir() {
                    stack.push(p);
                } else if p.extension().is_some_and(|x| x == "rs" || x == "ron") {
                    files.push(p);
                }
            }
        }
    }
    let mut cited = 0;
    for f in files {
        if f.ends_with("tests/docs.rs") {
            continue;
        }
        let text = read(&f);
        for (i, _) in text.match_indices("methods.md §") {
            let n: String = text[i + "methods.md §".len()..]
                .chars()
                .take_while(|c| c.is_ascii_digit())
                .collect();
            let n: u32 = n
                .parse()
                .unwrap_or_else(|_| panic!("{}: a bare §", f.display()));
            assert!(
                sections.contains(&n),
                "{} cites methods.md §{n}",
                f.display()
            );
            cited += 1;
        }
        // Every Markdown document named is one the repository has.
        for (i, _) in text.match_indices(".md") {
            let name: String = text[..i]
                .chars()
                .rev()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '-' || *c == '_')
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect();
            if name.is_empty() {
                continue;
            }
            let file = format!("{name}.md");
            assert!(
                root().join("assets/docs").join(&file).exists() || root().join(&file).exists(),
                "{} cites {file}, which the repository does not have",
                f.display()
            );
        }
    }
    assert!(cited > 30, "{cited} citations");
}
