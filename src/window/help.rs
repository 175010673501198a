//! The window's Help: the product's own documents (`assets/docs/*.md`, built into the
//! program) rendered as headings, paragraphs, lists, code and tables, and searchable; beside
//! them the About page and the conventions of the project that is open.
//!
//! A document is parsed once (pulldown-cmark) into [`Block`]s; a search shows only the
//! sections (a heading and what follows it up to the next heading of the same or a higher
//! level) that contain the query, with every occurrence marked.

use std::sync::OnceLock;

use egui::text::LayoutJob;
use egui::{Align, Color32, FontSelection, RichText, TextFormat, Ui};
use pulldown_cmark::{Event, HeadingLevel, Options, Parser, Tag, TagEnd};

/// One document of `assets/docs`.
#[derive(Clone, Copy, Debug)]
pub struct Doc {
    /// File name without `.md`.
    pub slug: &'static str,
    pub title: &'static str,
    pub text: &'static str,
}

/// The documents the Help shows, in the order of its list.
pub const DOCS: [Doc; 8] = [
    Doc {
        slug: "methods",
        title: "Methods",
        text: include_str!("../../assets/docs/methods.md"),
    },
    Doc {
        slug: "conventions",
        title: "Conventions",
        text: include_str!("../../assets/docs/conventions.md"),
    },
    Doc {
        slug: "window",
        title: "The window",
        text: include_str!("../../assets/docs/window.md"),
    },
    Doc {
        slug: "project-format",
        title: "Project files",
        text: include_str!("../../assets/docs/project-format.md"),
    },
    Doc {
        slug: "cli",
        title: "Command line",
        text: include_str!("../../assets/docs/cli.md"),
    },
    Doc {
        slug: "verification",
        title: "Verification",
        text: include_str!("../../assets/docs/verification.md"),
    },
    Doc {
        slug: "benchmarks",
        title: "Benchmarks",
        text: include_str!("../../assets/docs/benchmarks.md"),
    },
    Doc {
        slug: "architecture",
        title: "Architecture",
        text: include_str!("../../assets/docs/architecture.md"),
    },
];

/// A run of text with one style.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Span {
    pub text: String,
    pub code: bool,
    pub strong: bool,
    pub emph: bool,
}

/// A block of a document.
#[derive(Clone, Debug, PartialEq)]
pub enum Block {
    Heading {
        level: u8,
        text: String,
    },
    Paragraph(Vec<Span>),
    /// A list item at `depth` (0 for the outer list); `number` for an ordered list.
    Item {
        depth: usize,
        number: Option<u64>,
        spans: Vec<Span>,
    },
    Code(String),
    Quote(Vec<Span>),
    Table {
        header: Vec<String>,
        rows: Vec<Vec<String>>,
    },
    Rule,
}

impl Block {
    /// The block's text, for the search.
    pub fn text(&self) -> String {
        let spans = |s: &[Span]| s.iter().map(|s| s.text.as_str()).collect::<String>();
        match self {
            Block::Heading { text, .. } | Block::Code(text) => text.clone(),
            Block::Paragraph(s) | Block::Quote(s) | Block::Item { spans: s, .. } => spans(s),
            Block::Table { header, rows } => {
                let mut t = header.join(" ");
                for r in rows {
                    t.push(' ');
                    t.push_str(&r.join(" "));
                }
                t
            }
            Block::Rule => String::new(),
        }
    }
}

/// A document's blocks.
pub fn parse(text: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut spans: Vec<Span> = Vec::new();
    let (mut strong, mut emph) = (0usize, 0usize);
    let mut in_code_block = false;
    let mut code_text = String::new();
    // Lists: the next number of each open list (None: bullets).
    let mut lists: Vec<Option<u64>> = Vec::new();
    let mut item_number: Option<u64> = None;
    let mut in_quote = false;
    // Tables.
    let mut table: Option<(Vec<String>, Vec<Vec<String>>)> = None;
    let mut row: Vec<String> = Vec::new();
    let mut cell = String::new();
    let mut in_cell = false;
    let mut heading: Option<u8> = None;

    let flush = |spans: &mut Vec<Span>,
                 out: &mut Vec<Block>,
                 heading: Option<u8>,
                 lists: &[Option<u64>],
                 item_number: Option<u64>,
                 in_quote: bool| {
        if spans.iter().all(|s| s.text.trim().is_empty()) {
            spans.clear();
            return;
        }
        let taken = std::mem::take(spans);
        let block = if let Some(level) = heading {
            Block::Heading {
                level,
                text: taken.iter().map(|s| s.text.as_str()).collect(),
            }
        } else if !lists.is_empty() {
            Block::Item {
                depth: lists.len() - 1,
                number: item_number,
                spans: taken,
            }
        } else if in_quote {
            Block::Quote(taken)
        } else {
            Block::Paragraph(taken)
        };
        out.push(block);
    };

    let options = Options::ENABLE_TABLES | Options::ENABLE_STRIKETHROUGH;
    for event in Parser::new_ext(text, options) {
        match event {
            Event::Start(Tag::Heading { level, .. }) => {
                heading = Some(match level {
                    HeadingLevel::H1 => 1,
                    HeadingLevel::H2 => 2,
                    HeadingLevel::H3 => 3,
                    HeadingLevel::H4 => 4,
                    HeadingLevel::H5 => 5,
                    HeadingLevel::H6 => 6,
                });
            }
            Event::End(TagEnd::Heading(_)) => {
                flush(&mut spans, &mut out, heading, &lists, item_number, in_quote);
                heading = None;
            }
            Event::End(TagEnd::Paragraph) => {
                flush(&mut spans, &mut out, None, &lists, item_number, in_quote);
            }
            Event::Start(Tag::BlockQuote(_)) => in_quote = true,
            Event::End(TagEnd::BlockQuote(_)) => {
                flush(&mut spans, &mut out, None, &lists, item_number, true);
                in_quote = false;
            }
            Event::Start(Tag::List(first)) => {
                flush(&mut spans, &mut out, None, &lists, item_number, in_quote);
                lists.push(first);
            }
            Event::End(TagEnd::List(_)) => {
                flush(&mut spans, &mut out, None, &lists, item_number, in_quote);
                lists.pop();
            }
            Event::Start(Tag::Item) => {
                flush(&mut spans, &mut out, None, &lists, item_number, in_quote);
                item_number = lists.last_mut().and_then(|n| {
                    let this = *n;
                    if let Some(k) = n {
                        *k += 1;
                    }
                    this
                });
            }
            Event::End(TagEnd::Item) => {
                flush(&mut spans, &mut out, None, &lists, item_number, in_quote);
            }
            Event::Start(Tag::CodeBlock(_)) => {
                flush(&mut spans, &mut out, None, &lists, item_number, in_quote);
                in_code_block = true;
                code_text.clear();
            }
            Event::End(TagEnd::CodeBlock) => {
                in_code_block = false;
                out.push(Block::Code(code_text.trim_end().to_string()));
            }
            Event::Start(Tag::Table(_)) => table = Some((Vec::new(), Vec::new())),
            Event::End(TagEnd::Table) => {
                if let Some((header, rows)) = table.take() {
                    out.push(Block::Table { header, rows });
                }
            }
            Event::Start(Tag::TableHead) | Event::Start(Tag::TableRow) => row.clear(),
            Event::End(TagEnd::TableHead) => {
                if let Some((header, _)) = table.as_mut() {
                    *header = std::mem::take(&mut row);
                }
            }
            Event::End(TagEnd::TableRow) => {
                if let Some((_, rows)) = table.as_mut() {
                    rows.push(std::mem::take(&mut row));
                }
            }
            Event::Start(Tag::TableCell) => {
                in_cell = true;
                cell.clear();
            }
            Event::End(TagEnd::TableCell) => {
                in_cell = false;
                row.push(cell.trim().to_string());
            }
            Event::Start(Tag::Strong) => strong += 1,
            Event::End(TagEnd::Strong) => strong = strong.saturating_sub(1),
            Event::Start(Tag::Emphasis) => emph += 1,
            Event::End(TagEnd::Emphasis) => emph = emph.saturating_sub(1),
            Event::Rule => out.push(Block::Rule),
            Event::Text(t) | Event::Code(t) | Event::InlineMath(t) | Event::DisplayMath(t)
                if in_code_block || in_cell =>
            {
                if in_code_block {
                    code_text.push_str(&t);
                } else {
                    cell.push_str(&t);
                }
            }
            Event::Text(t) | Event::InlineMath(t) | Event::DisplayMath(t) => spans.push(Span {
                text: t.to_string(),
                code: false,
                strong: strong > 0,
                emph: emph > 0,
            }),
            Event::Code(t) => spans.push(Span {
                text: t.to_string(),
                code: true,
                strong: strong > 0,
                emph: emph > 0,
            }),
            Event::SoftBreak | Event::HardBreak => {
                if in_cell {
                    cell.push(' ');
                } else if !in_code_block {
                    spans.push(Span {
                        text: " ".into(),
                        ..Span::default()
                    });
                }
            }
            Event::Html(h) | Event::InlineHtml(h) if in_code_block => code_text.push_str(&h),
            _ => {}
        }
    }
    flush(&mut spans, &mut out, None, &lists, item_number, in_quote);
    out
}

/// Every document parsed, once.
pub fn parsed() -> &'static [Vec<Block>] {
    static PARSED: OnceLock<Vec<Vec<Block>>> = OnceLock::new();
    PARSED.get_or_init(|| DOCS.iter().map(|d| parse(d.text)).collect())
}

/// The sections of `blocks`: (start, end) ranges, each a heading with what follows it up to
/// the next heading of the same or a higher level (text before the first heading is a
/// section of its own).
pub fn sections(blocks: &[Block]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, b) in blocks.iter().enumerate() {
        if matches!(b, Block::Heading { level, .. } if *level <= 3) && i > start {
            out.push((start, i));
            start = i;
        }
    }
    if start < blocks.len() {
        out.push((start, blocks.len()));
    }
    out
}

/// The sections of `blocks` whose text holds `query` (case-insensitive).
pub fn matching_sections(blocks: &[Block], query: &str) -> Vec<(usize, usize)> {
    let q = query.trim().to_lowercase();
    sections(blocks)
        .into_iter()
        .filter(|&(a, b)| {
            q.is_empty()
                || blocks[a..b]
                    .iter()
                    .any(|bl| bl.text().to_lowercase().contains(&q))
        })
        .collect()
}

/// The pages of the Help.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HelpPage {
    About,
    /// The conventions of the project that is open (its reference, bands and settings).
    Conventions,
    /// A document of [`DOCS`].
    Doc(usize),
}

impl HelpPage {
    pub fn title(self) -> &'static str {
        match self {
            HelpPage::About => "About Suspension Workbench",
            HelpPage::Conventions => "Conventions of the indexes and plots",
            HelpPage::Doc(_) => "Help",
        }
    }
}

/// What the documents' view remembers between frames.
#[derive(Clone, Debug, Default)]
pub struct DocsView {
    pub query: String,
    /// The sections of every document that hold `.0`, searched once per query.
    found: Option<(String, Vec<Sections>)>,
}

/// A document's sections as (start, end) block ranges.
type Sections = Vec<(usize, usize)>;

impl DocsView {
    /// The matching sections of every document for the current query (searched again only
    /// when the query changed).
    fn found(&mut self) -> &[Sections] {
        let query = self.query.trim().to_string();
        if self.found.as_ref().is_none_or(|(q, _)| *q != query) {
            let found = parsed()
                .iter()
                .map(|b| matching_sections(b, &query))
                .collect();
            self.found = Some((query, found));
        }
        self.found.as_ref().map_or(&[], |(_, f)| f.as_slice())
    }
}

/// The documents: the list on the left (with the number of matching sections while
/// searching), the search field and the chosen document on the right.
pub fn docs_ui(ui: &mut Ui, doc: &mut usize, view: &mut DocsView) {
    let all = parsed();
    ui.horizontal(|ui| {
        ui.label("Search");
        ui.add(
            egui::TextEdit::singleline(&mut view.query)
                .hint_text("e.g. skyhook, dt_s, Wk")
                .desired_width(260.0),
        );
        if !view.query.is_empty() && ui.button("Clear").clicked() {
            view.query.clear();
        }
    });
    ui.separator();
    let query = view.query.trim().to_string();
    let found = view.found().to_vec();
    ui.horizontal_top(|ui| {
        ui.vertical(|ui| {
            ui.set_width(150.0);
            for (i, d) in DOCS.iter().enumerate() {
                let label = if query.is_empty() {
                    d.title.to_string()
                } else {
                    let n = found[i].len();
                    format!("{} ({n})", d.title)
                };
                if ui.selectable_label(*doc == i, label).clicked() {
                    *doc = i;
                }
            }
        });
        ui.separator();
        ui.vertical(|ui| {
            let blocks = &all[(*doc).min(DOCS.len() - 1)];
            let shown = found[(*doc).min(DOCS.len() - 1)].clone();
            if !query.is_empty() {
                ui.label(
                    RichText::new(format!(
                        "{} section(s) of {} hold \"{query}\"",
                        shown.len(),
                        DOCS[*doc].title
                    ))
                    .weak(),
                );
            }
            egui::ScrollArea::vertical()
                .id_salt(("help-doc", *doc))
                .auto_shrink([false, false])
                .show(ui, |ui| {
                    for (a, b) in shown {
                        for block in &blocks[a..b] {
                            block_ui(ui, block, &query);
                        }
                    }
                });
        });
    });
}

fn highlight() -> Color32 {
    Color32::from_rgba_unmultiplied(255, 210, 0, 90)
}

/// `text` appended to `job` in `format`, every occurrence of `query` (case-insensitive)
/// with a marked background.
fn push_marked(job: &mut LayoutJob, text: &str, format: TextFormat, query: &str) {
    if query.is_empty() {
        job.append(text, 0.0, format);
        return;
    }
    let lower = text.to_lowercase();
    let q = query.to_lowercase();
    // Only mark when lowercasing keeps byte offsets (ASCII-only case changes).
    if lower.len() != text.len() {
        job.append(text, 0.0, format);
        return;
    }
    let mut at = 0;
    while let Some(k) = lower[at..].find(&q) {
        let s = at + k;
        let e = s + q.len();
        if !text.is_char_boundary(s) || !text.is_char_boundary(e) {
            break;
        }
        job.append(&text[at..s], 0.0, format.clone());
        let mut marked = format.clone();
        marked.background = highlight();
        job.append(&text[s..e], 0.0, marked);
        at = e;
    }
    job.append(&text[at..], 0.0, format);
}

/// Whether `text` holds combining marks (the dots of z̈), which the monospace font lacks.
fn has_combining_marks(text: &str) -> bool {
    text.chars().any(|c| ('\u{300}'..='\u{36f}').contains(&c))
}

fn spans_job(ui: &Ui, spans: &[Span], query: &str, prefix: &str) -> LayoutJob {
    let style = ui.style();
    let mut job = LayoutJob::default();
    job.wrap.max_width = ui.available_width();
    let base = |rt: RichText| {
        let mut j = LayoutJob::default();
        rt.append_to(&mut j, style, FontSelection::Default, Align::LEFT);
        j.sections
            .first()
            .map(|s| s.format.clone())
            .unwrap_or_default()
    };
    if !prefix.is_empty() {
        job.append(prefix, 0.0, base(RichText::new("")));
    }
    for s in spans {
        let mut rt = RichText::new("");
        if s.code && has_combining_marks(&s.text) {
            // Set in the body font, which has the marks, on the code background.
            rt = rt.background_color(ui.visuals().code_bg_color);
        } else if s.code {
            rt = rt.code();
        }
        if s.strong {
            rt = rt.strong();
        }
        if s.emph {
            rt = rt.italics();
        }
        push_marked(&mut job, &s.text, base(rt), query);
    }
    job
}

fn block_ui(ui: &mut Ui, block: &Block, query: &str) {
    match block {
        Block::Heading { level, text } => {
            ui.add_space(if *level <= 2 { 8.0 } else { 4.0 });
            let size = match level {
                1 => 22.0,
                2 => 18.0,
                3 => 15.5,
                _ => 14.0,
            };
            ui.label(RichText::new(text).size(size).strong());
        }
        Block::Paragraph(spans) => {
            let job = spans_job(ui, spans, query, "");
            ui.label(job);
            ui.add_space(4.0);
        }
        Block::Quote(spans) => {
            ui.horizontal(|ui| {
                ui.add_space(12.0);
                let job = spans_job(ui, spans, query, "");
                ui.label(job);
            });
        }
        Block::Item {
            depth,
            number,
            spans,
        } => {
            let bullet = match number {
                Some(n) => format!("{n}. "),
                None => "• ".to_string(),
            };
            ui.horizontal_top(|ui| {
                ui.add_space(12.0 + 16.0 * *depth as f32);
                let job = spans_job(ui, spans, query, &bullet);
                ui.label(job);
            });
        }
        Block::Code(text) => {
            egui::Frame::group(ui.style()).show(ui, |ui| {
                ui.set_width(ui.available_width());
                let mut job = LayoutJob::default();
                // The monospace font has no combining marks (the dots of z̈): a block that
                // uses them is set in the body font, which has them.
                let style = if has_combining_marks(text) {
                    egui::TextStyle::Body
                } else {
                    egui::TextStyle::Monospace
                };
                let f = TextFormat {
                    font_id: style.resolve(ui.style()),
                    color: ui.visuals().text_color(),
                    ..Default::default()
                };
                push_marked(&mut job, text, f, query);
                ui.label(job);
            });
            ui.add_space(4.0);
        }
        Block::Table { header, rows } => {
            egui::ScrollArea::horizontal()
                .id_salt(ui.next_auto_id())
                .show(ui, |ui| {
                    egui::Grid::new(ui.next_auto_id())
                        .striped(true)
                        .num_columns(header.len().max(1))
                        .show(ui, |ui| {
                            for h in header {
                                ui.label(RichText::new(h).strong());
                            }
                            ui.end_row();
                            for r in rows {
                                for c in r {
                                    let mut job = LayoutJob::default();
                                    let f = TextFormat {
                                        font_id: egui::TextStyle::Body.resolve(ui.style()),
                                        color: ui.visuals().text_color(),
                                        ..Default::default()
                                    };
                                    push_marked(&mut job, c, f, query);
                                    ui.label(job);
                                }
                                ui.end_row();
                            }
                        });
                });
            ui.add_space(6.0);
        }
        Block::Rule => {
            ui.separator();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_document_parses_into_headed_sections_and_whole_tables() {
        for (d, blocks) in DOCS.iter().zip(parsed()) {
            assert!(
                matches!(blocks.first(), Some(Block::Heading { level: 1, .. })),
                "{} starts with its title",
                d.slug
            );
            assert!(sections(blocks).len() >= 3, "{} has sections", d.slug);
            for b in blocks {
                if let Block::Table { header, rows } = b {
                    assert!(!header.is_empty(), "{}: a table with a header", d.slug);
                    for r in rows {
                        assert_eq!(r.len(), header.len(), "{}: row {r:?}", d.slug);
                    }
                }
            }
        }
    }

    #[test]
    fn a_search_keeps_exactly_the_sections_holding_the_query() {
        let text =
            "# T\n\nintro\n\n## A\n\nskyhook law\n\n## B\n\nother\n\n### B1\n\nSkyHook again\n";
        let blocks = parse(text);
        let all = sections(&blocks);
        assert_eq!(all.len(), 4);
        let hit = matching_sections(&blocks, "skyhook");
        assert_eq!(hit.len(), 2);
        for (a, b) in &hit {
            assert!(
                blocks[*a..*b]
                    .iter()
                    .any(|b| b.text().to_lowercase().contains("skyhook"))
            );
        }
        assert_eq!(matching_sections(&blocks, "").len(), 4);
        assert!(matching_sections(&blocks, "no such words").is_empty());
    }

    #[test]
    fn inline_code_lists_and_tables_keep_their_structure() {
        let text = "# T\n\nSet `dt_s` **now**.\n\n1. one\n2. two\n   - inner\n\n| a | b |\n|---|---|\n| `x` | 2 |\n";
        let b = parse(text);
        let Block::Paragraph(p) = &b[1] else {
            panic!("{b:?}")
        };
        assert!(p.iter().any(|s| s.code && s.text == "dt_s"));
        assert!(p.iter().any(|s| s.strong && s.text == "now"));
        assert!(b.contains(&Block::Item {
            depth: 0,
            number: Some(2),
            spans: vec![Span {
                text: "two".into(),
                ..Span::default()
            }]
        }));
        assert!(b.iter().any(|x| matches!(x, Block::Item { depth: 1, .. })));
        assert!(b.contains(&Block::Table {
            header: vec!["a".into(), "b".into()],
            rows: vec![vec!["x".into(), "2".into()]],
        }));
    }
}
