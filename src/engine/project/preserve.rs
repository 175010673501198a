//! Comment-preserving writing of RON project files.
//!
//! A project file is RON that people also edit by hand: `//` and `/* */` comments, blank
//! lines, their own layout. The program saves a project by serialising it afresh, which
//! would lose all of that. [`merge`] reconciles the two texts: it returns the freshly
//! serialised document laid out like the file on disk wherever both have the same
//! structure, so that saving keeps the user's comments next to the values they describe.
//!
//! How it works. Both texts are split into tokens; comments and white space are not tokens
//! but the gaps between them. The tokens are parsed into a light syntax tree that only
//! records token positions. The two trees are then walked together:
//!
//! - an unchanged value keeps its original text, a changed literal takes the fresh token;
//! - a compound value (struct, tuple, list, map) of the same shape keeps its brackets and
//!   the text around each entry; entries are matched by field name, by map key, by the
//!   `name` field of list elements (so that reordered lists keep their comments) or else by
//!   position, and are merged, removed or inserted one by one;
//! - anything else (another enum variant, `None` becoming `Some(..)`, …) is replaced by the
//!   fresh text, re-indented to sit where the original value was.
//!
//! The result parses to the same value as the fresh text. Every comment of the original
//! that could not be kept (it was inside a removed or replaced value) is listed in
//! [`Merged::dropped`], so that the caller can tell the user.

use std::fmt;

/// Deeper nesting than this is refused (the parser is recursive).
const MAX_DEPTH: usize = 256;

/// The outcome of [`merge`].
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    /// The fresh document with the layout and comments of the original.
    pub text: String,
    /// Comments of the original that are not in `text` (they sat inside a value that was
    /// replaced or removed), in order, as written.
    pub dropped: Vec<String>,
}

/// One of the two texts could not be read; `message` tells which, where (`line:column`,
/// both from 1) and what was wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct PreserveError {
    pub message: String,
}

impl fmt::Display for PreserveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for PreserveError {}

/// The text of `fresh` (a complete RON document as the program writes it) with the layout
/// and comments of `original` (the file as the user wrote it) wherever the two agree in
/// structure. Text before and after the top-level value (header comments, a trailing
/// comment) is kept from the original; `#![enable(..)]` attributes are taken from `fresh`
/// when the two differ, since they change how the value reads.
pub fn merge(original: &str, fresh: &str) -> Result<Merged, PreserveError> {
    let new = Doc::parse(fresh, "fresh text")?;
    let old = Doc::parse(original, "original text")?;
    let Some(f_root) = &new.root else {
        return Err(PreserveError {
            message: "fresh text: it holds no value".to_string(),
        });
    };
    let Some(o_root) = &old.root else {
        // Nothing whose layout could be kept: the fresh text as it is.
        let dropped = old.comments.iter().map(|&(s, e)| old.at(s, e).to_string());
        return Ok(Merged {
            text: fresh.to_string(),
            dropped: dropped.collect(),
        });
    };
    let mut m = Merger {
        o: &old,
        f: &new,
        dropped: Vec::new(),
    };
    let mut text = String::with_capacity(original.len().max(fresh.len()) + 64);
    m.prefix(&mut text);
    m.value(o_root, f_root, &mut text);
    text.push_str(old.at(old.end(o_root), original.len()));
    let mut dropped = m.dropped;
    dropped.sort_unstable();
    dropped.dedup();
    let dropped = dropped.into_iter().map(|(s, e)| old.at(s, e).to_string());
    Ok(Merged {
        text,
        dropped: dropped.collect(),
    })
}

/// Every comment of `text`, as written (none when the text cannot be read).
pub fn comments(text: &str) -> Vec<String> {
    lex(text, "text")
        .map(|(_, spans)| spans.iter().map(|&(s, e)| text[s..e].to_string()).collect())
        .unwrap_or_default()
}

// ---------------------------------------------------------------------------------------
// Tokens

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    /// An identifier, raw (`r#type`) or not: field names, `true`, `None`, `inf`, variants.
    Ident,
    /// A string, plain or raw: the only literal that names list elements.
    Str,
    /// Any other literal: number, char, byte string.
    Lit,
    Open(u8),
    Close(u8),
    Comma,
    Colon,
    /// A whole `#![enable(..)]` attribute.
    Attr,
}

/// Byte offsets `start..end` of a comment.
type Span = (usize, usize);

#[derive(Debug, Clone, Copy)]
struct Token {
    kind: Kind,
    start: usize,
    end: usize,
}

/// An error at byte `pos` of `src`, reported as `line:column`.
fn error(src: &str, which: &str, pos: usize, what: &str) -> PreserveError {
    let before = src.get(..pos).unwrap_or(src);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    PreserveError {
        message: format!("{which} {line}:{column}: {what}"),
    }
}

/// The end of the comment starting at `i` (`//` up to the line break, excluded; `/* */`
/// with nesting), or `None` for an unterminated block comment.
fn comment_end(b: &[u8], i: usize) -> Option<usize> {
    if b.get(i + 1) == Some(&b'/') {
        let end = b[i..]
            .iter()
            .position(|&c| c == b'\n')
            .map_or(b.len(), |p| i + p);
        return Some(if end > i + 2 && b[end - 1] == b'\r' {
            end - 1
        } else {
            end
        });
    }
    let (mut depth, mut j) = (1, i + 2);
    while j < b.len() {
        match (b[j], b.get(j + 1)) {
            (b'/', Some(b'*')) => (depth, j) = (depth + 1, j + 2),
            (b'*', Some(b'/')) => {
                (depth, j) = (depth - 1, j + 2);
                if depth == 0 {
                    return Some(j);
                }
            }
            _ => j += 1,
        }
    }
    None
}

/// The end of a quoted literal whose opening quote `q` is at `i`, honouring `\` escapes.
fn quoted_end(b: &[u8], i: usize, q: u8) -> Option<usize> {
    let mut j = i + 1;
    while j < b.len() {
        match b[j] {
            b'\\' => j += 2,
            c if c == q => return Some(j + 1),
            _ => j += 1,
        }
    }
    None
}

/// The opening quote and the number of `#` of a raw string (`r#".."#`, `br".."`) at `i`.
fn raw_string(b: &[u8], i: usize) -> Option<(usize, usize)> {
    let r = if b[i] == b'b' { i + 1 } else { i };
    if b.get(r) != Some(&b'r') {
        return None;
    }
    let h = b[r + 1..].iter().take_while(|&&c| c == b'#').count();
    (b.get(r + 1 + h) == Some(&b'"')).then_some((r + 1 + h, h))
}

/// The end of a raw string with `h` hashes whose opening quote is at `q`.
fn raw_end(b: &[u8], q: usize, h: usize) -> Option<usize> {
    let mut j = q + 1;
    while j < b.len() {
        if b[j] == b'"' && b.len() >= j + 1 + h && b[j + 1..j + 1 + h].iter().all(|&c| c == b'#') {
            return Some(j + 1 + h);
        }
        j += 1;
    }
    None
}

fn is_ident_byte(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_' || c >= 0x80
}

/// Splits `src` into tokens and the spans of its comments.
fn lex(src: &str, which: &str) -> Result<(Vec<Token>, Vec<Span>), PreserveError> {
    let b = src.as_bytes();
    let (mut toks, mut comments) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < b.len() {
        let start = i;
        let fail = |what: &str| error(src, which, start, what);
        let unterminated = || fail("unterminated string (no closing quote)");
        let kind = match b[i] {
            b' ' | b'\t' | b'\n' | b'\r' => {
                i += 1;
                continue;
            }
            b'/' if matches!(b.get(i + 1), Some(b'/' | b'*')) => {
                i = comment_end(b, i).ok_or_else(|| fail("unterminated block comment"))?;
                comments.push((start, i));
                continue;
            }
            b'"' => {
                i = quoted_end(b, i, b'"').ok_or_else(unterminated)?;
                Kind::Str
            }
            b'\'' => {
                i = quoted_end(b, i, b'\'').ok_or_else(|| fail("unterminated char"))?;
                Kind::Lit
            }
            b'b' if matches!(b.get(i + 1), Some(b'"' | b'\'')) => {
                i = quoted_end(b, i + 1, b[i + 1]).ok_or_else(unterminated)?;
                Kind::Lit
            }
            b'b' | b'r' if raw_string(b, i).is_some() => {
                let (quote, hashes) = raw_string(b, i).unwrap_or_default();
                i = raw_end(b, quote, hashes).ok_or_else(unterminated)?;
                // A raw byte string `br".."` is no string for matching names.
                if b[start] == b'r' {
                    Kind::Str
                } else {
                    Kind::Lit
                }
            }
            b'#' if b.get(i + 1) == Some(&b'!') => {
                let mut depth = 0;
                i += 2;
                loop {
                    match b.get(i) {
                        Some(b'[') => depth += 1,
                        Some(b']') if depth > 1 => depth -= 1,
                        Some(b']') if depth == 1 => break,
                        Some(_) if depth > 0 => {}
                        _ => return Err(fail("malformed `#![..]` attribute")),
                    }
                    i += 1;
                }
                i += 1;
                Kind::Attr
            }
            c @ (b'(' | b'[' | b'{' | b')' | b']' | b'}' | b',' | b':') => {
                i += 1;
                match c {
                    b'(' | b'[' | b'{' => Kind::Open(c),
                    b',' => Kind::Comma,
                    b':' => Kind::Colon,
                    _ => Kind::Close(c),
                }
            }
            b'0'..=b'9' | b'+' | b'-' | b'.' => {
                // Digits, `_`, `.`, letters (`0x1F`, `1e3`, `inf`) and an exponent's sign.
                let hex = src[i..].trim_start_matches(['+', '-']).starts_with("0x");
                i += 1;
                while let Some(&c) = b.get(i) {
                    let sign = matches!(c, b'+' | b'-') && matches!(b[i - 1], b'e' | b'E') && !hex;
                    if !(c.is_ascii_alphanumeric() || c == b'_' || c == b'.' || sign) {
                        break;
                    }
                    i += 1;
                }
                Kind::Lit
            }
            c if is_ident_byte(c) => {
                // Like `ron`, no white space beyond ASCII (nor a byte-order mark).
                let ch = src[i..].chars().next().unwrap_or(' ');
                if ch.is_whitespace() || ch == '\u{feff}' {
                    return Err(fail(&format!("unexpected character {ch:?}")));
                }
                if c == b'r' && b.get(i + 1) == Some(&b'#') {
                    i += 2;
                }
                while b.get(i).is_some_and(|&c| is_ident_byte(c)) {
                    i += 1;
                }
                Kind::Ident
            }
            c => return Err(fail(&format!("unexpected character {:?}", c as char))),
        };
        toks.push(Token {
            kind,
            start,
            end: i,
        });
    }
    Ok((toks, comments))
}

// ---------------------------------------------------------------------------------------
// Syntax tree

/// A value: tokens `first..=last` of its document.
#[derive(Debug)]
struct Node {
    first: usize,
    last: usize,
    body: Body,
}

impl Node {
    fn leaf(k: usize) -> Self {
        let body = Body::Leaf;
        Node {
            first: k,
            last: k,
            body,
        }
    }
}

#[derive(Debug)]
enum Body {
    /// One token: a literal or an identifier.
    Leaf,
    Compound(Compound),
}

/// `Name( .. )`, `( .. )`, `[ .. ]` or `{ .. }`.
#[derive(Debug)]
struct Compound {
    /// The leading identifier (struct or variant name), as a token index.
    name: Option<usize>,
    /// The opening bracket character.
    bracket: u8,
    open: usize,
    close: usize,
    /// Entries are `field: value`.
    named: bool,
    items: Vec<Item>,
}

/// One entry: a field (`key` an identifier), a map entry (`key` a value) or a value.
#[derive(Debug)]
struct Item {
    key: Option<Node>,
    value: Node,
    comma: Option<usize>,
}

impl Item {
    fn first(&self) -> usize {
        self.key.as_ref().map_or(self.value.first, |k| k.first)
    }
}

struct Parser<'t> {
    src: &'t str,
    which: &'t str,
    toks: &'t [Token],
    pos: usize,
}

impl Parser<'_> {
    fn peek_at(&self, ahead: usize) -> Option<Kind> {
        self.toks.get(self.pos + ahead).map(|t| t.kind)
    }

    fn peek(&self) -> Option<Kind> {
        self.peek_at(0)
    }

    /// An error at the current token.
    fn err(&self, what: &str) -> PreserveError {
        let (pos, found) = match self.toks.get(self.pos) {
            Some(t) => (
                t.start,
                format!("found `{:.24}`", &self.src[t.start..t.end]),
            ),
            None => (self.src.len(), "but the text ends".to_string()),
        };
        error(self.src, self.which, pos, &format!("{what}, {found}"))
    }

    fn value(&mut self, depth: usize) -> Result<Node, PreserveError> {
        if depth > MAX_DEPTH {
            return Err(self.err("values nested too deeply"));
        }
        let first = self.pos;
        match self.peek() {
            Some(Kind::Ident) if self.peek_at(1) == Some(Kind::Open(b'(')) => {
                self.pos += 1;
                self.compound(first, Some(first), depth)
            }
            Some(Kind::Ident | Kind::Str | Kind::Lit) => {
                self.pos += 1;
                Ok(Node::leaf(first))
            }
            Some(Kind::Open(_)) => self.compound(first, None, depth),
            _ => Err(self.err("expected a value")),
        }
    }

    /// The compound whose opening bracket is the current token.
    fn compound(
        &mut self,
        first: usize,
        name: Option<usize>,
        depth: usize,
    ) -> Result<Node, PreserveError> {
        let open = self.pos;
        let Some(Kind::Open(bracket)) = self.peek() else {
            return Err(self.err("expected a bracket"));
        };
        let close_b = match bracket {
            b'(' => b')',
            b'[' => b']',
            _ => b'}',
        };
        let never_closed = |p: &Self| {
            let what = format!("`{}` is never closed", bracket as char);
            error(p.src, p.which, p.toks[open].start, &what)
        };
        self.pos += 1;
        let named = bracket == b'('
            && self.peek() == Some(Kind::Ident)
            && self.peek_at(1) == Some(Kind::Colon);
        let mut items = Vec::new();
        loop {
            match self.peek() {
                None => return Err(never_closed(self)),
                Some(Kind::Close(c)) if c == close_b => break,
                _ => {}
            }
            let key = if named {
                if self.peek() != Some(Kind::Ident) || self.peek_at(1) != Some(Kind::Colon) {
                    return Err(self.err("expected a field `name: value`"));
                }
                self.pos += 2;
                Some(Node::leaf(self.pos - 2))
            } else if bracket == b'{' {
                let key = self.value(depth + 1)?;
                if self.peek() != Some(Kind::Colon) {
                    return Err(self.err("expected `:` after a map key"));
                }
                self.pos += 1;
                Some(key)
            } else {
                None
            };
            let value = self.value(depth + 1)?;
            let comma = match self.peek() {
                Some(Kind::Comma) => {
                    self.pos += 1;
                    Some(self.pos - 1)
                }
                Some(Kind::Close(c)) if c == close_b => None,
                None => return Err(never_closed(self)),
                Some(_) => return Err(self.err(&format!("expected `,` or `{}`", close_b as char))),
            };
            items.push(Item { key, value, comma });
        }
        let close = self.pos;
        self.pos += 1;
        let body = Body::Compound(Compound {
            name,
            bracket,
            open,
            close,
            named,
            items,
        });
        Ok(Node {
            first,
            last: close,
            body,
        })
    }
}

/// The value of a string token (plain with the usual escapes, or raw).
fn decode_str(tok: &str) -> String {
    if let Some(raw) = tok.strip_prefix('r') {
        let h = raw.len() - raw.trim_start_matches('#').len();
        return raw
            .get(h + 1..raw.len().saturating_sub(h + 1))
            .unwrap_or("")
            .to_string();
    }
    let mut out = String::new();
    let mut chars = tok
        .get(1..tok.len().saturating_sub(1))
        .unwrap_or("")
        .chars();
    while let Some(c) = chars.next() {
        if c != '\\' {
            out.push(c);
            continue;
        }
        let code = |s: String| u32::from_str_radix(&s, 16).ok().and_then(char::from_u32);
        let c = match chars.next() {
            Some('n') => Some('\n'),
            Some('t') => Some('\t'),
            Some('r') => Some('\r'),
            Some('0') => Some('\0'),
            Some('x') => code(chars.by_ref().take(2).collect()),
            Some('u') => code(
                chars
                    .by_ref()
                    .take_while(|&c| c != '}')
                    .filter(|&c| c != '{')
                    .collect(),
            ),
            other => other,
        };
        out.extend(c);
    }
    out
}

/// A parsed text: its tokens, comments, leading attributes and top-level value.
struct Doc<'a> {
    src: &'a str,
    /// The line break (`\r\n` if used anywhere) and the indentation of one level (that
    /// of the first indented token).
    nl: &'static str,
    unit: &'a str,
    toks: Vec<Token>,
    comments: Vec<Span>,
    attrs: Vec<usize>,
    root: Option<Node>,
}

impl<'a> Doc<'a> {
    fn parse(src: &'a str, which: &'static str) -> Result<Self, PreserveError> {
        let (toks, comments) = lex(src, which)?;
        let mut p = Parser {
            src,
            which,
            toks: &toks,
            pos: 0,
        };
        let mut attrs = Vec::new();
        while p.peek() == Some(Kind::Attr) {
            attrs.push(p.pos);
            p.pos += 1;
        }
        let root = if p.peek().is_some() {
            Some(p.value(0)?)
        } else {
            None
        };
        if p.peek().is_some() {
            return Err(p.err("unexpected text after the value"));
        }
        let nl = if src.contains("\r\n") { "\r\n" } else { "\n" };
        let indented = |t: &Token| {
            let indent = line_indent(src, t.start);
            let first = line_start(src, t.start) + indent.len() == t.start;
            (first && !indent.is_empty()).then_some(indent)
        };
        let unit = toks.iter().find_map(indented).unwrap_or("    ");
        Ok(Doc {
            src,
            nl,
            unit,
            toks,
            comments,
            attrs,
            root,
        })
    }

    fn at(&self, start: usize, end: usize) -> &'a str {
        self.src.get(start..end).unwrap_or("")
    }

    fn tok(&self, k: usize) -> &'a str {
        self.at(self.toks[k].start, self.toks[k].end)
    }

    fn start(&self, n: &Node) -> usize {
        self.toks[n.first].start
    }

    fn end(&self, n: &Node) -> usize {
        self.toks[n.last].end
    }

    /// Whether a line comment ends at `pos` (what follows must start a new line).
    fn line_comment_ends_at(&self, pos: usize) -> bool {
        let k = self.comments.binary_search_by_key(&pos, |c| c.1);
        k.is_ok_and(|k| self.at(self.comments[k].0, pos).starts_with("//"))
    }

    /// What entries are matched by: the field name, or the map key's text.
    fn key(&self, it: &Item) -> String {
        match &it.key {
            None => String::new(),
            Some(k) if k.first == k.last && self.toks[k.first].kind == Kind::Str => {
                format!("{:?}", decode_str(self.tok(k.first)))
            }
            Some(k) if k.first == k.last => {
                let t = self.tok(k.first);
                t.strip_prefix("r#").unwrap_or(t).to_string()
            }
            Some(k) => (k.first..=k.last)
                .map(|t| self.tok(t))
                .collect::<Vec<_>>()
                .join(" "),
        }
    }

    /// The `name` fields of the elements, when every element has one and they are unique.
    fn names(&self, c: &Compound) -> Option<Vec<String>> {
        let name = |it: &Item| match &it.value.body {
            Body::Compound(e) if e.named => e
                .items
                .iter()
                .find(|f| self.key(f) == "name")
                .and_then(|f| {
                    let v = &f.value;
                    (v.first == v.last && self.toks[v.first].kind == Kind::Str)
                        .then(|| decode_str(self.tok(v.first)))
                }),
            _ => None,
        };
        let names = c.items.iter().map(name).collect::<Option<Vec<_>>>()?;
        let mut unique = names.clone();
        unique.sort_unstable();
        unique.dedup();
        (unique.len() == names.len()).then_some(names)
    }

    /// Tokens `first..=last` as written, for the text `to`: each line break followed by
    /// `target` instead of the indentation of the first token's line, and the levels of
    /// indentation beyond it in the unit of `to` (line breaks inside strings untouched).
    fn reindent(&self, first: usize, last: usize, target: &str, to: &Doc) -> String {
        let base = line_indent(self.src, self.toks[first].start);
        let mut out = String::new();
        for k in first..=last {
            if k > first {
                let mut lines = self
                    .at(self.toks[k - 1].end, self.toks[k].start)
                    .split('\n');
                out.push_str(lines.next().unwrap_or("").trim_end_matches('\r'));
                for line in lines {
                    out.push_str(to.nl);
                    let line = line.trim_end_matches('\r');
                    let Some(mut rest) = line.strip_prefix(base) else {
                        out.push_str(line);
                        continue;
                    };
                    out.push_str(target);
                    while let Some(r) = rest.strip_prefix(self.unit) {
                        out.push_str(to.unit);
                        rest = r;
                    }
                    out.push_str(rest);
                }
            }
            out.push_str(self.tok(k));
        }
        out
    }

    /// Where the text of each entry of `c` lies.
    fn layout(&self, c: &Compound) -> Layout {
        let src = self.src;
        let open_end = comments_after(src, self.toks[c.open].end);
        let mut prev = open_end;
        let mut slots = Vec::new();
        for it in &c.items {
            let body = self.toks[it.first()].start;
            let end = self.end(&it.value);
            let comma = it.comma.map(|k| (self.toks[k].start, self.toks[k].end));
            let tail = comments_after(src, comma.map_or(end, |c| c.1));
            let lead = lead_start(src, prev, body);
            let value = self.start(&it.value);
            slots.push(Slot {
                sep: prev,
                lead,
                body,
                value,
                end,
                comma,
                tail,
            });
            prev = tail;
        }
        let close = self.toks[c.close].start;
        let multiline = self.at(prev, close).contains('\n')
            || slots.iter().any(|s| self.at(s.sep, s.lead).contains('\n'));
        let indent = match slots.first() {
            Some(s) if self.at(line_start(src, s.body), s.body).trim().is_empty() => {
                line_indent(src, s.body).to_string()
            }
            _ => format!("{}{}", line_indent(src, close), self.unit),
        };
        let trailing_comma = slots.last().is_some_and(|s| s.comma.is_some());
        Layout {
            open_end,
            slots,
            gap: prev,
            multiline,
            indent,
            trailing_comma,
        }
    }
}

/// The text of one entry of an original compound, as byte offsets:
/// `sep..lead` separator (line break, blank lines, comments not attached to the entry),
/// `lead..body` comment lines directly above it and its indentation, `body..value` its key,
/// `value..end` its value, `end..tail` its comma and the comments after it on its line.
struct Slot {
    sep: usize,
    lead: usize,
    body: usize,
    value: usize,
    end: usize,
    comma: Option<(usize, usize)>,
    tail: usize,
}

struct Layout {
    /// After the opening bracket and the comments on its line.
    open_end: usize,
    slots: Vec<Slot>,
    /// Start of the text before the closing bracket.
    gap: usize,
    /// Entries are on lines of their own (else all on one line).
    multiline: bool,
    /// The indentation of the entries.
    indent: String,
    /// The last entry is followed by a comma.
    trailing_comma: bool,
}

/// After `pos`, the end of the comments that end its line (or `pos`): a line comment, or
/// block comments followed by nothing but the line break or a closing bracket.
fn comments_after(src: &str, pos: usize) -> usize {
    let b = src.as_bytes();
    let (mut end, mut q) = (pos, pos);
    loop {
        q += b[q.min(b.len())..]
            .iter()
            .take_while(|&&c| c == b' ' || c == b'\t')
            .count();
        match (b.get(q), b.get(q + 1)) {
            (Some(b'/'), Some(b'/' | b'*')) => match comment_end(b, q) {
                Some(e) if b[q + 1] == b'/' => return e,
                Some(e) => (end, q) = (e, e),
                None => return pos,
            },
            (None | Some(b'\n' | b'\r' | b')' | b']' | b'}'), _) => return end,
            _ => return pos,
        }
    }
}

/// The start of the entry beginning at `body`, the gap before it starting at `gap`: its line
/// and the comment lines directly above it (up to a blank line or the previous entry).
fn lead_start(src: &str, gap: usize, body: usize) -> usize {
    let b = src.as_bytes();
    let mut breaks = Vec::new();
    let mut i = gap;
    while i < body {
        match b[i] {
            b'/' => i = comment_end(b, i).unwrap_or(body),
            c => {
                if c == b'\n' {
                    breaks.push(i);
                }
                i += 1;
            }
        }
    }
    let Some(&last) = breaks.last() else {
        return body;
    };
    let mut start = last + 1;
    for w in breaks.windows(2).rev() {
        if src.get(w[0] + 1..w[1]).unwrap_or("").trim().is_empty() {
            break;
        }
        start = w[0] + 1;
    }
    start
}

fn line_start(src: &str, pos: usize) -> usize {
    let before = src.as_bytes().get(..pos).unwrap_or_default();
    before
        .iter()
        .rposition(|&c| c == b'\n')
        .map_or(0, |p| p + 1)
}

/// The spaces and tabs that start the line holding `pos`.
fn line_indent(src: &str, pos: usize) -> &str {
    let line = src.get(line_start(src, pos)..pos).unwrap_or("");
    &line[..line.len() - line.trim_start_matches([' ', '\t']).len()]
}

// ---------------------------------------------------------------------------------------
// Merging

/// Appends `sep` (white space and comments) to `out`. After a line comment (`in_comment`),
/// that is on a new line indented by `indent`, unless `sep` starts one.
fn push_sep(out: &mut String, in_comment: &mut bool, sep: &str, nl: &str, indent: &str) {
    let breaks = sep
        .trim_start_matches([' ', '\t'])
        .starts_with(['\r', '\n']);
    if std::mem::take(in_comment) && !breaks {
        out.push_str(nl);
        out.push_str(indent);
        out.push_str(sep.trim_start());
    } else {
        out.push_str(sep);
    }
}

/// An entry of a merged compound: an original entry merged with a fresh one, or a fresh one.
#[derive(Clone, Copy)]
enum Entry {
    Keep(usize, usize),
    New(usize),
}

struct Merger<'a> {
    o: &'a Doc<'a>,
    f: &'a Doc<'a>,
    /// Spans of the original's comments left out.
    dropped: Vec<Span>,
}

impl<'a> Merger<'a> {
    fn drop_range(&mut self, start: usize, end: usize) {
        let inside = self
            .o
            .comments
            .iter()
            .filter(|&&(s, e)| s >= start && e <= end);
        self.dropped.extend(inside);
    }

    /// The text before the top-level value: the original's, with the fresh attributes if
    /// they differ from the original's.
    fn prefix(&self, out: &mut String) {
        let (od, fd) = (self.o, self.f);
        let start = od.root.as_ref().map_or(0, |r| od.start(r));
        let same = od.attrs.len() == fd.attrs.len()
            && od
                .attrs
                .iter()
                .zip(&fd.attrs)
                .all(|(&a, &b)| od.tok(a) == fd.tok(b));
        if same {
            out.push_str(od.at(0, start));
            return;
        }
        for &a in &fd.attrs {
            out.push_str(fd.tok(a));
            out.push_str(od.nl);
        }
        let mut pos = 0;
        for &a in &od.attrs {
            out.push_str(od.at(pos, od.toks[a].start));
            let rest = od.at(od.toks[a].end, start);
            let blank = rest.len() - rest.trim_start_matches([' ', '\t', '\r']).len();
            pos = od.toks[a].end + blank + usize::from(rest[blank..].starts_with('\n'));
        }
        out.push_str(od.at(pos, start));
    }

    fn value(&mut self, o: &'a Node, f: &'a Node, out: &mut String) {
        let (od, fd) = (self.o, self.f);
        match (&o.body, &f.body) {
            (Body::Leaf, Body::Leaf) if od.tok(o.first) == fd.tok(f.first) => {
                out.push_str(od.tok(o.first))
            }
            (Body::Compound(oc), Body::Compound(fc)) if self.compatible(oc, fc) => {
                self.compound(o, oc, fc, out)
            }
            _ => {
                // Replaced: the fresh text, indented like the original value's line.
                self.drop_range(od.start(o), od.end(o));
                let target = line_indent(od.src, od.start(o));
                out.push_str(&fd.reindent(f.first, f.last, target, od));
            }
        }
    }

    /// Same brackets, same name, entries of the same kind: merged entry by entry.
    fn compatible(&self, oc: &Compound, fc: &Compound) -> bool {
        let name = |d: &Doc<'a>, c: &Compound| c.name.map(|k| d.tok(k).trim_start_matches("r#"));
        oc.bracket == fc.bracket
            && name(self.o, oc) == name(self.f, fc)
            && oc.items.is_empty() == fc.items.is_empty()
            && (oc.items.is_empty() || oc.named == fc.named)
    }

    /// Which original entry goes with which fresh one, in the order of the result.
    fn plan(&self, oc: &Compound, fc: &Compound) -> Vec<Entry> {
        let (od, fd) = (self.o, self.f);
        if oc.named || oc.bracket == b'{' {
            // Fields and map entries by key, in the original's order, new ones last.
            let keys: Vec<String> = fc.items.iter().map(|it| fd.key(it)).collect();
            let mut used = vec![false; keys.len()];
            let mut plan = Vec::new();
            for (i, it) in oc.items.iter().enumerate() {
                let key = od.key(it);
                if let Some(j) = (0..keys.len()).find(|&j| !used[j] && keys[j] == key) {
                    used[j] = true;
                    plan.push(Entry::Keep(i, j));
                }
            }
            plan.extend((0..keys.len()).filter(|&j| !used[j]).map(Entry::New));
            return plan;
        }
        if let (Some(old), Some(new)) = (od.names(oc), fd.names(fc)) {
            // Named elements by name, in the fresh order; an element renamed where it
            // stands (its old name gone, the new one new) keeps its text as well.
            let renamed = |j: usize| {
                (j < old.len() && !new.contains(&old[j]) && !old.contains(&new[j])).then_some(j)
            };
            let pair = |(j, n): (usize, &String)| {
                old.iter()
                    .position(|o| o == n)
                    .or_else(|| renamed(j))
                    .map_or(Entry::New(j), |i| Entry::Keep(i, j))
            };
            return new.iter().enumerate().map(pair).collect();
        }
        let common = oc.items.len().min(fc.items.len());
        (0..fc.items.len())
            .map(|j| {
                if j < common {
                    Entry::Keep(j, j)
                } else {
                    Entry::New(j)
                }
            })
            .collect()
    }

    fn compound(&mut self, o: &'a Node, oc: &'a Compound, fc: &'a Compound, out: &mut String) {
        let (od, fd) = (self.o, self.f);
        let lay = od.layout(oc);
        let plan = self.plan(oc, fc);
        let mut kept = vec![false; oc.items.len()];
        for e in &plan {
            if let Entry::Keep(i, _) = *e {
                kept[i] = true;
            }
        }
        // Removed entries go with the comments directly above them; a separator of theirs
        // holding other comments moves before the next kept entry (or the closing bracket).
        let mut carry = String::new();
        let mut carried = vec![String::new(); oc.items.len()];
        for (i, s) in lay.slots.iter().enumerate() {
            if kept[i] {
                carried[i] = std::mem::take(&mut carry);
                continue;
            }
            self.drop_range(s.lead, s.tail);
            let sep = od.at(s.sep, s.lead);
            if sep.contains('/') {
                let sep = sep.strip_suffix('\n').unwrap_or(sep);
                carry.push_str(sep.trim_end_matches([' ', '\t', '\r']));
            }
        }
        out.push_str(od.at(od.start(o), lay.open_end));
        let line = line_indent(od.src, od.toks[oc.open].start);
        // On one line, plain separators stay in place.
        let plain = |k: usize| {
            let sep = lay
                .slots
                .get(k)
                .map(|s| od.at(s.sep, s.lead))
                .filter(|t| !t.contains('/'));
            sep.unwrap_or(if k == 0 { "" } else { " " })
        };
        let mut in_comment = od.line_comment_ends_at(lay.open_end);
        for (k, &entry) in plan.iter().enumerate() {
            let last = k + 1 == plan.len();
            match entry {
                Entry::Keep(i, j) => {
                    let s = &lay.slots[i];
                    let own = od.at(s.sep, s.lead);
                    // Does the entry still follow the one it followed in the original?
                    let follows = if i == 0 {
                        k == 0
                    } else {
                        k > 0 && matches!(plan[k - 1], Entry::Keep(p, _) if p + 1 == i)
                    };
                    let sep = if lay.multiline && !own.contains('\n') && !follows {
                        // Moved away from the entry it shared a line with: a line of its own.
                        format!("{}{}{}", od.nl, lay.indent, own.trim_start())
                    } else if !lay.multiline && !own.contains('/') {
                        plain(k).to_string()
                    } else {
                        own.to_string()
                    };
                    if !carried[i].is_empty() {
                        push_sep(out, &mut in_comment, &carried[i], od.nl, &lay.indent);
                    }
                    push_sep(out, &mut in_comment, &sep, od.nl, &lay.indent);
                    out.push_str(od.at(s.lead, s.value));
                    self.value(&oc.items[i].value, &fc.items[j].value, out);
                    in_comment = od.line_comment_ends_at(s.tail);
                    match s.comma {
                        None if !last => out.push(','),
                        // A comma that ends the entries where the original had none goes.
                        Some((cs, ce)) if last && !lay.trailing_comma => {
                            out.push_str(od.at(s.end, cs));
                            out.push_str(od.at(ce, s.tail));
                            continue;
                        }
                        _ => {}
                    }
                    out.push_str(od.at(s.end, s.tail));
                }
                Entry::New(j) => {
                    let it = &fc.items[j];
                    let (sep, target) = match lay.multiline {
                        true => (format!("{}{}", od.nl, lay.indent), lay.indent.as_str()),
                        false => (plain(k).to_string(), line),
                    };
                    push_sep(out, &mut in_comment, &sep, od.nl, &lay.indent);
                    out.push_str(&fd.reindent(it.first(), it.value.last, target, od));
                    if !last || lay.trailing_comma {
                        out.push(',');
                    }
                }
            }
        }
        if !carry.is_empty() {
            push_sep(out, &mut in_comment, &carry, od.nl, &lay.indent);
        }
        let close = od.toks[oc.close].start;
        push_sep(out, &mut in_comment, od.at(lay.gap, close), od.nl, line);
        out.push_str(od.tok(oc.close));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::{Deserialize, Serialize};
    use std::collections::BTreeMap;

    /// The text the program writes for `value`.
    fn pretty<T: Serialize>(value: &T) -> String {
        ron::ser::to_string_pretty(value, crate::project::io::pretty_config()).unwrap() + "\n"
    }

    /// The structure of a text beyond `ron::Value` (which forgets struct and variant
    /// names): names kept, fields and map entries sorted by key, strings decoded.
    fn canon(text: &str) -> String {
        fn node(d: &Doc, n: &Node) -> String {
            match &n.body {
                Body::Leaf if d.toks[n.first].kind == Kind::Str => {
                    format!("{:?}", decode_str(d.tok(n.first)))
                }
                Body::Leaf => d.tok(n.first).trim_start_matches("r#").to_string(),
                Body::Compound(c) => {
                    let entry = |it: &Item| {
                        let key = it
                            .key
                            .as_ref()
                            .map(|k| node(d, k) + ":")
                            .unwrap_or_default();
                        key + &node(d, &it.value)
                    };
                    let mut items: Vec<String> = c.items.iter().map(entry).collect();
                    if c.named || c.bracket == b'{' {
                        items.sort();
                    }
                    let name = c.name.map_or("", |k| d.tok(k).trim_start_matches("r#"));
                    format!(
                        "{name}{}{}{}",
                        c.bracket as char,
                        items.join(","),
                        d.tok(c.close)
                    )
                }
            }
        }
        let d = Doc::parse(text, "test").unwrap();
        d.root.as_ref().map(|n| node(&d, n)).unwrap_or_default()
    }

    fn comments(text: &str) -> Vec<String> {
        let d = Doc::parse(text, "test").unwrap();
        d.comments
            .iter()
            .map(|&(s, e)| text[s..e].to_string())
            .collect()
    }

    /// Merges and checks the promises of [`merge`]: same value as `fresh` (for `ron` and
    /// structurally), every comment of the original either in the text or in `dropped`,
    /// and merging the result again with `fresh` changes nothing.
    fn check(original: &str, fresh: &str) -> Merged {
        let m = merge(original, fresh).unwrap_or_else(|e| panic!("{e}"));
        let value =
            |t: &str| ron::from_str::<ron::Value>(t).unwrap_or_else(|e| panic!("{e}:\n{t}"));
        assert_eq!(value(&m.text), value(fresh), "merged:\n{}", m.text);
        assert_eq!(canon(&m.text), canon(fresh), "merged:\n{}", m.text);
        let mut dropped = m.dropped.clone();
        for c in comments(original) {
            match dropped.iter().position(|d| *d == c) {
                Some(p) => drop(dropped.remove(p)),
                None => assert!(m.text.contains(&c), "comment {c:?} lost:\n{}", m.text),
            }
        }
        assert!(
            dropped.is_empty(),
            "reported but not comments of the original: {dropped:?}"
        );
        let again = merge(&m.text, fresh).unwrap();
        assert_eq!(again.text, m.text, "merging twice changes the text");
        m
    }

    #[test]
    fn changed_leaf_keeps_its_trailing_comment() {
        let original = "(\n    version: 7,  // format\n    mass: 315.0, /* kg */ // sprung\n)\n";
        let fresh = "(\n    version: 7,\n    mass: 320.5,\n)\n";
        let m = check(original, fresh);
        assert_eq!(
            m.text,
            "(\n    version: 7,  // format\n    mass: 320.5, /* kg */ // sprung\n)\n"
        );
        assert!(m.dropped.is_empty());
    }

    #[test]
    fn removed_field_drops_its_comments() {
        let original =
            "(\n    a: 1,  // one\n    // about b\n    b: 2,  // two\n    c: 3,  // three\n)";
        let fresh = "(\n    a: 1,\n    c: 3,\n)\n";
        let m = check(original, fresh);
        assert_eq!(m.text, "(\n    a: 1,  // one\n    c: 3,  // three\n)");
        assert_eq!(m.dropped, ["// about b", "// two"]);
    }

    #[test]
    fn inserted_fields_go_before_the_closing_bracket() {
        let original = "(\n  a: 1,  // one\n  b: Passive(c: 2.0),  // two\n)";
        let fresh = "(\n    a: 1,\n    b: Passive(\n        c: 2.0,\n        d: 4.0,\n    ),\n    e: (\n        x: 3,\n    ),\n)\n";
        let m = check(original, fresh);
        let want =
            "(\n  a: 1,  // one\n  b: Passive(c: 2.0, d: 4.0),  // two\n  e: (\n    x: 3,\n  ),\n)";
        assert_eq!(m.text, want);
        // Without a trailing comma in the original, the last new field has none either.
        let m = check("(a: 1 // one\n)", "(\n    a: 1,\n    b: 2,\n)");
        assert_eq!(m.text, "(a: 1, // one\n    b: 2\n)");
        // One-line tuples stay on one line.
        let m = check("(color: (1, 2), /* rgb */)", "(\n    color: (1, 2, 3),\n)");
        assert_eq!(m.text, "(color: (1, 2, 3), /* rgb */)");
        let m = check("(color: (1, 2, 3))", "(\n    color: (1, 2),\n)");
        assert_eq!(m.text, "(color: (1, 2))");
    }

    #[test]
    fn none_becomes_some_reindented() {
        let original = "(\n  settings: (\n    dt_s: 0.001,  // step\n    /* inside */ bound: None,  // not yet\n  ),\n)\n";
        let fresh = "(\n    settings: (\n        dt_s: 0.001,\n        bound: Some((\n            a: 1.0,\n            b: \"x\",\n        )),\n    ),\n)";
        let m = check(original, fresh);
        let want = "(\n  settings: (\n    dt_s: 0.001,  // step\n    /* inside */ bound: Some((\n      a: 1.0,\n      b: \"x\",\n    )),  // not yet\n  ),\n)\n";
        assert_eq!(m.text, want);
        // And back: the comments inside the replaced value are reported.
        let m = check(
            &m.text.replace("a: 1.0,", "a: 1.0, // gain"),
            "(settings: (dt_s: 0.001, bound: None))",
        );
        assert_eq!(m.dropped, ["// gain"]);
        assert!(m.text.contains("bound: None,  // not yet"));
    }

    #[test]
    fn variant_change_replaces_the_value() {
        let original =
            "(\n    damper: Passive(\n        c: 900.0,  // N·s/m\n    ),  // the damper\n)";
        let fresh = "(\n    damper: SemiActive(\n        law: Skyhook(\n            c_sky: 2500.0,\n        ),\n        c_min: 900.0,\n    ),\n)";
        let m = check(original, fresh);
        assert!(m.text.contains(
            "    damper: SemiActive(\n        law: Skyhook(\n            c_sky: 2500.0,\n        ),"
        ));
        assert!(m.text.contains("    ),  // the damper\n)"));
        assert_eq!(m.dropped, ["// N·s/m"]);
    }

    #[test]
    fn an_element_renamed_where_it_stands_keeps_its_comments() {
        let original = "[\n    // about a\n    (name: \"a\", x: 1),  // a's line\n    (name: \"b\", x: 2),\n]\n";
        let fresh = "[\n    (\n        name: \"z\",\n        x: 1,\n    ),\n    (\n        name: \"b\",\n        x: 2,\n    ),\n]\n";
        let m = merge(original, fresh).expect("merges");
        assert_eq!(
            m.text,
            "[\n    // about a\n    (name: \"z\", x: 1),  // a's line\n    (name: \"b\", x: 2),\n]\n"
        );
        assert!(m.dropped.is_empty());
    }

    #[test]
    fn named_list_elements_follow_their_names() {
        let original = "(\n    list: [\n        // about a\n        (name: \"a\", x: 1),\n        // about b\n        (name: \"b\", x: 2),  // b's line\n        // about c\n        (name: \"c\", x: 3),\n        // about d\n        (name: \"d\", x: 4), // d's line\n    ],\n)\n";
        let element = |n: &str, x: i32| {
            format!("        (\n            name: \"{n}\",\n            x: {x},\n        ),\n")
        };
        let fresh = format!(
            "(\n    list: [\n{}{}{}{}    ],\n)\n",
            element("a", 1),
            element("d", 40),
            element("e", 5),
            element("c", 3)
        );
        let m = check(original, &fresh);
        let want = "(\n    list: [\n        // about a\n        (name: \"a\", x: 1),\n        // about d\n        (name: \"d\", x: 40), // d's line\n        (\n            name: \"e\",\n            x: 5,\n        ),\n        // about c\n        (name: \"c\", x: 3),\n    ],\n)\n";
        assert_eq!(m.text, want);
        assert_eq!(m.dropped, ["// about b", "// b's line"]);
    }

    #[test]
    fn detached_comments_of_removed_elements_stay() {
        let original = "[\n    1,\n\n    // Section two\n\n    2,\n    3,\n]";
        let m = check(original, "[\n    1,\n    3,\n]");
        assert_eq!(m.text, "[\n    1,\n\n    // Section two\n\n    3,\n]");
        assert!(m.dropped.is_empty());
    }

    #[test]
    fn nested_comments_and_raw_strings() {
        let original = concat!(
            "// header ( [\n",
            "(\n",
            "    /* outer /* inner ( [ */ still outer ] */\n",
            "    notes: r#\"a ( [ { // \"quoted\" } ] )\"#,  // raw\n",
            "    other: \"x // y ( \\\" ]\",  /* after */\n",
            "    bytes: br##\"b\"#\"##, tag: 'x', esc: '\\'', r#type: 0x1F,\n",
            "    n: -1.5e-3, // number\n",
            ")\n",
            "/* trailing */\n",
        );
        let fresh = concat!(
            "(\n",
            "    notes: r#\"a ( [ { // \"quoted\" } ] )\"#,\n",
            "    other: \"x // y ( \\\" ]\",\n",
            "    bytes: br##\"b\"#\"##,\n",
            "    tag: 'y',\n",
            "    esc: '\\'',\n",
            "    type: 31,\n",
            "    n: +2.5E+3,\n",
            ")\n",
        );
        let m = check(original, fresh);
        assert_eq!(
            m.text,
            original
                .replace("'x'", "'y'")
                .replace("0x1F", "31")
                .replace("-1.5e-3", "+2.5E+3")
        );
        assert!(m.dropped.is_empty());
    }

    #[test]
    fn changed_string_with_escaped_quotes() {
        let original =
            "(\n    name: \"say \\\"hi\\\"\",  // greeting\n    other: \"keep \\\"me\\\"\",\n)";
        let fresh = "(\n    name: r#\"say \"bye\"\"#,\n    other: \"keep \\\"me\\\"\",\n)";
        let m = check(original, fresh);
        assert_eq!(
            m.text,
            "(\n    name: r#\"say \"bye\"\"#,  // greeting\n    other: \"keep \\\"me\\\"\",\n)"
        );
    }

    #[test]
    fn maps_match_by_key() {
        let original = "{\n    \"front\": 1.0,  // f\n    /* inline */ \"rear\": 2.0,  // r\n}";
        let fresh = "{\n    \"mid\": 1.5,\n    \"rear\": 2.5,\n}";
        let m = check(original, fresh);
        assert_eq!(
            m.text,
            "{\n    /* inline */ \"rear\": 2.5,  // r\n    \"mid\": 1.5,\n}"
        );
        assert_eq!(m.dropped, ["// f"]);
    }

    #[test]
    fn one_line_compounds_keep_their_comments_in_place() {
        let original = "(tags: { \"front\": 1.0, /* rear's */ \"rear\": 2.0 }, list: [(name: \"a\"), (name: \"b\")])";
        let fresh = "(\n    tags: {\n        \"mid\": 1.5,\n        \"rear\": 2.5,\n    },\n    list: [\n        (\n            name: \"b\",\n        ),\n        (\n            name: \"a\",\n        ),\n    ],\n)";
        let m = check(original, fresh);
        let want = "(tags: { /* rear's */ \"rear\": 2.5, \"mid\": 1.5 }, list: [(name: \"b\"), (name: \"a\")])";
        assert_eq!(m.text, want);
        // Entries that shared a line get lines of their own when they part.
        let m = check(
            "[\n    (name: \"a\"), /* b */ (name: \"b\"),\n    (name: \"c\"),\n]",
            "[(name: \"b\"), (name: \"c\"), (name: \"a\")]",
        );
        assert_eq!(
            m.text,
            "[\n    /* b */ (name: \"b\"),\n    (name: \"c\"),\n    (name: \"a\"),\n]"
        );
    }

    #[test]
    fn a_closing_bracket_never_ends_up_in_a_comment() {
        let m = check("(\n    a: 1, // c\n    b: 2)", "(\n    a: 1,\n)");
        assert_eq!(m.text, "(\n    a: 1 // c\n)");
        let original = "[\n    (name: \"a\"), // a\n    (name: \"b\")]";
        let m = check(original, "[(name: \"b\"), (name: \"a\")]");
        assert_eq!(m.text, "[\n    (name: \"b\"),\n    (name: \"a\") // a\n]");
        let original = "[\n    (name: \"a\"), // a\n    (name: \"b\"), /* x */ (name: \"c\"),\n]";
        let m = check(original, "[(name: \"b\"), (name: \"a\")]");
        assert_eq!(
            m.text,
            "[\n    (name: \"b\"),\n    (name: \"a\"), // a\n    /* x */\n]"
        );
        let original =
            "[\n    (name: \"a\"), // a\n    (name: \"b\"), /* multi\n  line */ (name: \"c\"),\n]";
        let m = check(original, "[(name: \"a\"), (name: \"c\")]");
        assert_eq!(
            m.text,
            "[\n    (name: \"a\"), // a\n    /* multi\n  line */ (name: \"c\"),\n]"
        );
    }

    #[test]
    fn truncated_or_corrupted_texts_never_panic() {
        let fresh = pretty(&ron::from_str::<Project>(DOC).unwrap());
        let cuts = DOC.char_indices().map(|(i, _)| i);
        for cut in cuts.clone() {
            if merge(&DOC[..cut], &fresh).is_ok() {
                check(&DOC[..cut], &fresh);
            }
            let _ = merge(DOC, &DOC[..cut]);
        }
        for (cut, c) in DOC
            .char_indices()
            .filter(|(_, c)| "([{}])\"',:/*#r".contains(*c))
        {
            let broken = format!("{}{}", &DOC[..cut], &DOC[cut + c.len_utf8()..]);
            if merge(&broken, &fresh).is_ok() {
                check(&broken, &fresh);
            }
        }
    }

    #[test]
    fn malformed_texts_are_errors_with_a_position() {
        let err = |original: &str| merge(original, "(a: 1)").unwrap_err().message;
        assert_eq!(
            err("(\n  a: (1, 2,\n)"),
            "original text 1:1: `(` is never closed"
        );
        assert_eq!(
            err("(\n  a: [1, 2),\n)"),
            "original text 2:11: expected `,` or `]`, found `)`"
        );
        assert_eq!(
            err("(\n  name: \"abc,\n)"),
            "original text 2:9: unterminated string (no closing quote)"
        );
        assert_eq!(
            err("(a: 1) /* x /* y */"),
            "original text 1:8: unterminated block comment"
        );
        assert_eq!(
            err("(a: 1))"),
            "original text 1:7: unexpected text after the value, found `)`"
        );
        assert_eq!(
            err("(a: 1, 2)"),
            "original text 1:8: expected a field `name: value`, found `2`"
        );
        assert_eq!(err("(é: ?)"), "original text 1:5: unexpected character '?'");
        assert_eq!(
            err("\u{feff}(a: 1)"),
            "original text 1:1: unexpected character '\\u{feff}'"
        );
        assert!(err(&"[".repeat(100_000)).contains("nested too deeply"));
        let e = merge("(a: 1)", "(a: r\"x)").unwrap_err();
        assert_eq!(
            e.to_string(),
            "fresh text 1:5: unterminated string (no closing quote)"
        );
        assert!(merge("(a: 1)", "// nothing").is_err());
    }

    #[test]
    fn empty_original_gives_the_fresh_text() {
        let fresh = "(\n    a: 1,\n)\n";
        assert_eq!(check("", fresh).text, fresh);
        let m = check("// only a comment\n", fresh);
        assert_eq!(
            (m.text.as_str(), m.dropped),
            (fresh, vec!["// only a comment".to_string()])
        );
    }

    #[test]
    fn identical_values_keep_the_original_byte_for_byte() {
        assert_eq!(check(DOC, DOC).text, DOC);
        let project: Project = ron::from_str(DOC).unwrap();
        let fresh = pretty(&project);
        assert_ne!(fresh, DOC);
        assert_eq!(check(DOC, &fresh).text, DOC);
        // The original ends without a line break, the fresh text with one.
        let bare = DOC.trim_end();
        assert_eq!(check(bare, &fresh).text, bare);
        let crlf = DOC.replace('\n', "\r\n");
        assert_eq!(check(&crlf, &fresh).text, crlf);
    }

    #[test]
    fn crlf_files_stay_crlf() {
        let m = check(
            "(\r\n    a: 1, // one\r\n)\r\n",
            "(\n    a: 2,\n    b: (\n        c: 3,\n    ),\n)\n",
        );
        assert_eq!(
            m.text,
            "(\r\n    a: 2, // one\r\n    b: (\r\n        c: 3,\r\n    ),\r\n)\r\n"
        );
    }

    #[test]
    fn attributes_follow_the_fresh_text() {
        let original = "#![enable(implicit_some)]\n// header\n(a: 1)";
        assert_eq!(check(original, "(a: 2)").text, "// header\n(a: 2)");
        assert_eq!(
            check(original, "#![enable(implicit_some)]\n(a: 2)").text,
            "#![enable(implicit_some)]\n// header\n(a: 2)"
        );
        assert_eq!(
            check("// header\n(a: 1)", "#![enable(unwrap_newtypes)] (a: 2)").text,
            "#![enable(unwrap_newtypes)]\n// header\n(a: 2)"
        );
    }

    // A project-like document, and edits of it as the program would save them.

    #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
    struct Project {
        version: u32,
        name: String,
        notes: String,
        vehicles: Vec<Vehicle>,
        variants: Vec<Variant>,
        tags: BTreeMap<String, f64>,
        settings: Settings,
    }

    #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
    struct Vehicle {
        name: String,
        m_body_kg: f64,
        m_wheel_kg: f64,
        end_stop_n_per_m: Option<f64>,
        tire_lift_off: bool,
    }

    #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
    struct Variant {
        name: String,
        #[serde(default = "grey", skip_serializing_if = "is_grey")]
        color: (u8, u8, u8),
        damper: Damper,
    }

    fn grey() -> (u8, u8, u8) {
        (127, 127, 127)
    }

    fn is_grey(c: &(u8, u8, u8)) -> bool {
        *c == grey()
    }

    #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
    enum Damper {
        Passive { c: f64 },
        SemiActive { law: Law, c_min: f64, c_max: f64 },
    }

    #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
    enum Law {
        Skyhook { c_sky: f64 },
        Groundhook(f64),
        Off,
    }

    #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
    struct Settings {
        dt_s: f64,
        optimal_bound: Option<Bound>,
        iso_tests: Vec<IsoTest>,
        label: char,
    }

    #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
    struct Bound {
        a: f64,
        b: String,
    }

    #[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
    struct IsoTest {
        name: String,
        class: char,
        speed_kmh: f64,
    }

    const DOC: &str = r##"// Suspension Workbench project file (RON). SI units everywhere.
// Saving keeps these comments.
(
    version: 7,  // file format version
    name: "Book study: car /* not a comment */ // nor this",
    notes: r#"raw "quoted" (text) [with] {brackets} // and slashes"#, // raw string
    /* a block comment /* with a nested one */ still the outer */
    vehicles: [
        // The only vehicle.
        (
            name: "car",
            m_body_kg: 315.0,  // sprung mass, kg
            m_wheel_kg: 37.5,  // unsprung mass, kg
            end_stop_n_per_m: None,  // None = no end-stop
            tire_lift_off: false,
        ),
    ],

    // The configurations compared.
    variants: [
        // Soft passive.
        (
            name: "a",
            color: (1, 2, 3),  // sRGB
            damper: Passive(
                c: 900.0,  // N·s/m
            ),
        ),
        // Skyhook between c_min and c_max.
        (
            name: "b",
            damper: SemiActive(
                law: Skyhook(c_sky: 2500.0),  // sky gain
                c_min: 900.0,
                c_max: 4300.0  // no trailing comma here
            ),
        ),
        (name: "c", color: (4, 5, 6), damper: Passive(c: 1500.0)),  // one-liner
    ],
    tags: { "front": 1.0, /* inline */ "rear": 2.0 },
    settings: (
        dt_s: 0.001,  // time step, s
        optimal_bound: None,  // or Some((a: .., b: ..))
        iso_tests: [],  // none yet
        label: 'x',  // a char
    ),
)
// Trailing comment after the value.
"##;

    fn variant(name: &str, c: f64) -> Variant {
        Variant {
            name: name.into(),
            color: (9, 9, 9),
            damper: Damper::Passive { c },
        }
    }

    fn vehicle(name: &str) -> Vehicle {
        Vehicle {
            name: name.into(),
            m_body_kg: 250.0,
            m_wheel_kg: 30.0,
            end_stop_n_per_m: None,
            tire_lift_off: false,
        }
    }

    type Edit = fn(&mut Project);

    const EDITS: &[Edit] = &[
        |p| p.version = 8,
        |p| p.name = "Renamed \"study\" (v2) // x".into(),
        |p| p.notes = "plain now".into(),
        |p| p.vehicles.iter_mut().for_each(|v| v.m_body_kg = 300.25),
        |p| {
            p.vehicles
                .iter_mut()
                .for_each(|v| v.end_stop_n_per_m = Some(5e4))
        },
        |p| p.vehicles.iter_mut().for_each(|v| v.tire_lift_off = true),
        |p| p.vehicles.push(vehicle("van")),
        |p| p.vehicles.insert(0, vehicle("bike")),
        |p| p.vehicles.clear(),
        |p| p.variants[0].damper = Damper::Passive { c: 1000.0 },
        |p| {
            p.variants[0].damper = Damper::SemiActive {
                law: Law::Off,
                c_min: 1.0,
                c_max: 2.0,
            }
        },
        |p| {
            if let Some(v) = p.variants.get_mut(1) {
                v.damper = Damper::SemiActive {
                    law: Law::Groundhook(3.0),
                    c_min: 900.0,
                    c_max: 4300.0,
                };
            }
        },
        |p| {
            if let Some(Damper::SemiActive { c_max, .. }) =
                p.variants.last_mut().map(|v| &mut v.damper)
            {
                *c_max = 5000.0;
            }
        },
        |p| {
            if p.variants.len() > 2 {
                p.variants.remove(1);
            }
        },
        |p| {
            let n = p.variants.len();
            p.variants.swap(0, n - 1);
        },
        |p| p.variants.insert(1, variant("new", 1234.0)),
        |p| p.variants.reverse(),
        |p| p.variants[0].color = grey(),
        |p| p.variants.iter_mut().for_each(|v| v.color = (10, 20, 30)),
        |p| {
            if let Some(v) = p.variants.last_mut() {
                v.name.push_str("-renamed");
            }
        },
        |p| p.variants.clear(),
        |p| p.variants.push(variant("z", 1.0)),
        |p| p.settings.dt_s = 0.002,
        |p| {
            p.settings.optimal_bound = Some(Bound {
                a: 1.0,
                b: "x".into(),
            })
        },
        |p| p.settings.optimal_bound = None,
        |p| {
            let test = |name: &str| IsoTest {
                name: name.into(),
                class: 'C',
                speed_kmh: 50.0,
            };
            p.settings.iso_tests.extend([test("c50"), test("d80")]);
        },
        |p| p.settings.iso_tests.retain(|t| t.name != "c50"),
        |p| p.settings.label = '\'',
        |p| _ = p.tags.insert("mid".into(), 1.5),
        |p| _ = p.tags.remove("front"),
        |p| p.tags.values_mut().for_each(|v| *v += 0.5),
        |p| p.tags.clear(),
    ];

    #[test]
    fn every_edit_parses_as_fresh_and_keeps_the_other_comments() {
        let start: Project = ron::from_str(DOC).unwrap();
        let merge_check = |original: &str, edited: &Project| {
            let m = check(original, &pretty(edited));
            if std::env::var("SHOW").is_ok() {
                eprintln!("=====\n{}\n--- dropped {:?}", m.text, m.dropped);
            }
            assert_eq!(
                &ron::from_str::<Project>(&m.text).unwrap(),
                edited,
                "merged:\n{}",
                m.text
            );
            m.text
        };
        // Each edit alone.
        for edit in EDITS {
            let mut p = start.clone();
            edit(&mut p);
            merge_check(DOC, &p);
        }
        // Random combinations of edits, each saved over the original, and a long session
        // where every save is over the previous one.
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = |n: usize| {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 33) as usize % n
        };
        let (mut session, mut saved) = (start.clone(), DOC.to_string());
        for _ in 0..60 {
            let mut p = start.clone();
            for _ in 0..1 + next(5) {
                let edit = EDITS[next(EDITS.len())];
                edit(&mut p);
                if p.variants.is_empty() {
                    p.variants.push(variant("again", 2.0));
                }
            }
            merge_check(DOC, &p);
            EDITS[next(EDITS.len())](&mut session);
            if session.variants.is_empty() {
                session.variants.push(variant("again", 2.0));
            }
            saved = merge_check(&saved, &session);
        }
    }

    #[test]
    fn saving_a_real_edit_keeps_the_layout() {
        let mut p: Project = ron::from_str(DOC).unwrap();
        p.vehicles[0].m_body_kg = 320.0;
        p.variants.swap(0, 1);
        p.settings.optimal_bound = Some(Bound {
            a: 2.0,
            b: "y".into(),
        });
        let m = check(DOC, &pretty(&p));
        assert!(
            m.text
                .contains("            m_body_kg: 320.0,  // sprung mass, kg\n")
        );
        let b = m.text.find("// Skyhook between").unwrap();
        let a = m.text.find("// Soft passive.").unwrap();
        assert!(b < a, "{}", m.text);
        let bound = "        optimal_bound: Some((\n            a: 2.0,\n            b: \"y\",\n        )),  // or Some";
        assert!(m.text.contains(bound), "{}", m.text);
        assert!(m.dropped.is_empty());
    }
}
