//! Dotted-path overrides, `--set PATH=VALUE`.
//!
//! The scenario is written to RON, read into a small syntax tree that keeps
//! struct, tuple, list, map and enum-variant structure, the value at `PATH`
//! is replaced by `VALUE` (itself RON), and the result is parsed back into a
//! [`Scenario`]. Working on RON rather than JSON keeps non-finite numbers,
//! newtype variants such as `Fixed(1480.0)` and `None` intact.

use std::fmt::Write as _;

use crate::error::ScenarioError;
use crate::load::{ron_options, to_ron_compact};
use crate::schema::Scenario;

/// Applies `overrides` (each `PATH=VALUE`) in order.
///
/// # Errors
/// [`ScenarioError::Override`] for the first override that cannot be
/// applied.
pub fn apply_overrides(mut scenario: Scenario, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    for o in overrides {
        apply_override(&mut scenario, o)?;
    }
    Ok(scenario)
}

/// Applies one override `PATH=VALUE` to `scenario`; on error `scenario` is
/// left unchanged.
///
/// `PATH` is dotted: `time.end`, `materials.water.viscosity`,
/// `bodies.0.velocity` (or `bodies[0].velocity`), `gravity.1` (or
/// `gravity.y`), `walls.1.model.Particles.layers`. An enum's variant name
/// may be omitted (`materials.water.viscosity` reaches into
/// `Water(...)`). `VALUE` is RON: `0.5`, `(1.0, 2.0)`, `WendlandC2`,
/// `"name"`, `true`, `None`; a bare word given for a text field is taken as
/// text. An optional field that is absent (`None`) can be set, a new
/// material added (`materials.sand=Soil(...)`) and an element appended to a
/// list by giving the next index (`probes.4=Pressure(name: "p", at: (0.5, 0.1))`).
///
/// # Errors
/// [`ScenarioError::Override`] when `=` is missing, the path names no
/// field, or the value is not valid RON or has the wrong type.
pub fn apply_override(scenario: &mut Scenario, set: &str) -> Result<(), ScenarioError> {
    let err = |message: String| ScenarioError::Override { set: set.to_string(), message };
    let Some((path, value)) = set.split_once('=') else {
        return Err(err("expected PATH=VALUE, e.g. --set time.end=2.0 (no `=` found)".to_string()));
    };
    let path = path.trim();
    let value = value.trim();
    let keys = split_path(path).map_err(err)?;
    if value.is_empty() {
        return Err(err(format!("no value after `=` for `{path}`")));
    }
    let new_value = parse_value(value).map_err(|m| err(format!("`{value}` is not valid RON: {m}")))?;

    let text = to_ron_compact(scenario);
    let mut tree = parse_value(&text).map_err(|m| {
        err(format!("internal error: cannot read back the scenario ({m}); please report this"))
    })?;
    let (before, value_text, after) = {
        let target = set_at(&mut tree, &keys, new_value).map_err(err)?;
        let mut value_text = String::new();
        target.print(&mut value_text);
        *target = Node::Atom(MARK.to_string());
        let mut out = String::new();
        tree.print(&mut out);
        let Some((before, after)) = out.split_once(MARK) else {
            return Err(err("internal error: lost the value; please report this".into()));
        };
        (before.to_string(), value_text, after.to_string())
    };
    let out = format!("{before}{value_text}{after}");
    let updated = ron_options().from_str::<Scenario>(&out).map_err(|e| {
        // Where in the value RON gave up, if it did so inside the value.
        let at = char_offset(&out, e.position.line, e.position.col);
        let start = before.chars().count();
        let len = value_text.chars().count();
        let place = if at > start && at < start + len {
            let rest: String = value_text.chars().skip(at - start).collect();
            format!(" (stopped at `{rest}`)")
        } else {
            String::new()
        };
        err(format!("cannot use `{value}` for `{path}`: {}{place}", e.code))
    })?;
    *scenario = updated;
    Ok(())
}

/// Placeholder for the new value while the text around it is printed.
const MARK: &str = "\u{0}terrasph-set\u{0}";

/// 0-based char offset of a 1-based (line, column) position in `text`.
fn char_offset(text: &str, line: usize, col: usize) -> usize {
    let mut offset = 0;
    let mut cur_line = 1;
    for c in text.chars() {
        if cur_line == line {
            break;
        }
        offset += 1;
        if c == '\n' {
            cur_line += 1;
        }
    }
    offset + col.saturating_sub(1)
}

/// Splits `a.b[2].c` into `["a", "b", "2", "c"]`.
fn split_path(path: &str) -> Result<Vec<String>, String> {
    if path.is_empty() {
        return Err("empty path before `=`".to_string());
    }
    let mut keys = Vec::new();
    for part in path.split('.') {
        let mut rest = part;
        // `name[i][j]` → name, i, j
        let head_end = rest.find('[').unwrap_or(rest.len());
        let head = &rest[..head_end];
        if !head.is_empty() {
            keys.push(head.to_string());
        }
        rest = &rest[head_end..];
        while let Some(stripped) = rest.strip_prefix('[') {
            let Some(close) = stripped.find(']') else {
                return Err(format!("unclosed `[` in path `{path}`"));
            };
            let idx = stripped[..close].trim();
            if idx.is_empty() {
                return Err(format!("empty `[]` in path `{path}`"));
            }
            keys.push(idx.to_string());
            rest = &stripped[close + 1..];
        }
        if !rest.is_empty() {
            return Err(format!("unexpected `{rest}` in path `{path}`"));
        }
        if part.is_empty() {
            return Err(format!("empty component in path `{path}`"));
        }
    }
    Ok(keys)
}

/// A RON value as written, enough to locate and replace sub-values.
#[derive(Debug, Clone, PartialEq)]
enum Node {
    /// Number, boolean, identifier (unit variant, `None`, `NaN`, `inf`):
    /// kept as written.
    Atom(String),
    /// A string or char literal, kept as written with its quotes.
    Str(String),
    /// `[a, b]`
    Seq(Vec<Node>),
    /// `{k: v}`
    Map(Vec<(Node, Node)>),
    /// `Name(a, b)` or `(a, b)`; `()` is the unit.
    Tuple(Option<String>, Vec<Node>),
    /// `Name(k: v)` or `(k: v)`.
    Struct(Option<String>, Vec<(String, Node)>),
}

impl Node {
    fn print(&self, out: &mut String) {
        match self {
            Node::Atom(s) | Node::Str(s) => out.push_str(s),
            Node::Seq(items) => {
                out.push('[');
                for (k, v) in items.iter().enumerate() {
                    if k > 0 {
                        out.push(',');
                    }
                    v.print(out);
                }
                out.push(']');
            }
            Node::Map(entries) => {
                out.push('{');
                for (k, (key, v)) in entries.iter().enumerate() {
                    if k > 0 {
                        out.push(',');
                    }
                    key.print(out);
                    out.push(':');
                    v.print(out);
                }
                out.push('}');
            }
            Node::Tuple(name, items) => {
                if let Some(n) = name {
                    out.push_str(n);
                }
                out.push('(');
                for (k, v) in items.iter().enumerate() {
                    if k > 0 {
                        out.push(',');
                    }
                    v.print(out);
                }
                out.push(')');
            }
            Node::Struct(name, fields) => {
                if let Some(n) = name {
                    out.push_str(n);
                }
                out.push('(');
                for (k, (f, v)) in fields.iter().enumerate() {
                    if k > 0 {
                        out.push(',');
                    }
                    let _ = write!(out, "{f}:");
                    v.print(out);
                }
                out.push(')');
            }
        }
    }

    /// Short description for messages: "a number (2.0)", "a list of 3".
    fn describe(&self) -> String {
        let mut s = String::new();
        self.print(&mut s);
        if s.chars().count() > 40 {
            s = s.chars().take(37).collect::<String>() + "...";
        }
        match self {
            Node::Atom(a) if a == "None" => "not set (None)".to_string(),
            Node::Atom(_) | Node::Str(_) => format!("the value `{s}`"),
            Node::Seq(v) => format!("a list of {} element(s)", v.len()),
            Node::Map(_) => "a map".to_string(),
            Node::Tuple(..) | Node::Struct(..) => format!("the value `{s}`"),
        }
    }
}

/// Human name of the path walked so far.
fn place(keys: &[String]) -> String {
    if keys.is_empty() { "the scenario".to_string() } else { format!("`{}`", keys.join(".")) }
}

/// How one path key moves down the tree.
enum Step {
    /// Into the field or entry at this position.
    Child(usize),
    /// The key named the node's own variant: stay on the node.
    Variant(String),
    /// The key named the variant of a one-element tuple variant such as
    /// `Fixed(1480.0)`: into the element.
    VariantInner(String),
    /// The last key names a new map entry or the next list element: add it.
    Append(Node),
}

fn step(node: &Node, key: &str, here: &[String], last: bool) -> Result<Step, String> {
    match node {
        Node::Struct(name, fields) => {
            if let Some(pos) = fields.iter().position(|(f, _)| f == key) {
                Ok(Step::Child(pos))
            } else if name.as_deref() == Some(key) {
                Ok(Step::Variant(key.to_string()))
            } else {
                let list: Vec<&str> = fields.iter().map(|(f, _)| f.as_str()).collect();
                let in_what = match name {
                    Some(n) if !here.is_empty() => format!("{} ({n})", place(here)),
                    _ => place(here),
                };
                Err(format!("no field `{key}` in {in_what} (fields: {})", list.join(", ")))
            }
        }
        Node::Map(entries) => match entries.iter().position(|(k, _)| map_key_text(k).as_deref() == Some(key))
        {
            Some(pos) => Ok(Step::Child(pos)),
            None if last => Ok(Step::Append(Node::Str(quote(key)))),
            None => Err({
                let list: Vec<String> = entries.iter().filter_map(|(k, _)| map_key_text(k)).collect();
                format!("no entry `{key}` in {} (entries: {})", place(here), list.join(", "))
            }),
        },
        Node::Seq(items) => {
            let len = items.len();
            let idx = parse_index(key, 0).ok_or_else(|| {
                format!(
                    "{} is a list; expected an index (0 to {}), got `{key}`",
                    place(here),
                    len.saturating_sub(1)
                )
            })?;
            if idx == len && last {
                return Ok(Step::Append(Node::Atom(String::new())));
            }
            if idx >= len {
                return Err(format!("index {idx} is out of range: {} has {len} element(s)", place(here)));
            }
            Ok(Step::Child(idx))
        }
        Node::Tuple(name, items) => {
            if name.as_deref() == Some(key) {
                return Ok(if items.len() == 1 {
                    Step::VariantInner(key.to_string())
                } else {
                    Step::Variant(key.to_string())
                });
            }
            let len = items.len();
            let idx = parse_index(key, len).ok_or_else(|| {
                if len == 2 {
                    format!("{} is a pair; expected 0 or 1 (or x or y), got `{key}`", place(here))
                } else {
                    format!("{} is {}; expected an index, got `{key}`", place(here), node.describe())
                }
            })?;
            if idx >= len {
                return Err(format!("index {idx} is out of range: {} has {len} element(s)", place(here)));
            }
            Ok(Step::Child(idx))
        }
        Node::Atom(a) if a == "None" => Err(format!(
            "{} is not set (None); set it whole, e.g. --set '{}=...'",
            place(here),
            here.join(".")
        )),
        other => Err(format!(
            "{} is {}; it has no field `{key}` (to replace it, use --set '{}=VALUE')",
            place(here),
            other.describe(),
            here.join(".")
        )),
    }
}

fn child(node: &mut Node, pos: usize) -> &mut Node {
    match node {
        Node::Struct(_, fields) => &mut fields[pos].1,
        Node::Map(entries) => &mut entries[pos].1,
        Node::Seq(items) | Node::Tuple(_, items) => &mut items[pos],
        // `step` only returns `Child` for the variants above.
        Node::Atom(_) | Node::Str(_) => node,
    }
}

/// Finds the node at `keys` and returns it for replacement by `value`
/// (adjusted: a bare word for a text field becomes text, a struct or tuple
/// for a path ending in a variant name keeps that name); the node already
/// holds the adjusted value.
/// Adds a placeholder entry (map, with `key`) or element (list) and returns
/// it.
fn append(node: &mut Node, key: Node) -> &mut Node {
    match node {
        Node::Map(entries) => {
            entries.push((key, Node::Atom("None".into())));
            let n = entries.len();
            &mut entries[n - 1].1
        }
        Node::Seq(items) => {
            items.push(Node::Atom("None".into()));
            let n = items.len();
            &mut items[n - 1]
        }
        // `step` only returns `Append` for maps and lists.
        _ => node,
    }
}

fn set_at<'t>(root: &'t mut Node, keys: &[String], value: Node) -> Result<&'t mut Node, String> {
    let mut node = root;
    // The variant name consumed by the last key, if the last key named one.
    let mut last_variant: Option<String> = None;
    for (depth, key) in keys.iter().enumerate() {
        let here = &keys[..depth];
        last_variant = None;
        node = match step(node, key, here, depth + 1 == keys.len())? {
            Step::Child(pos) => child(node, pos),
            Step::Append(key_node) => append(node, key_node),
            Step::Variant(name) => {
                last_variant = Some(name);
                node
            }
            Step::VariantInner(name) => {
                last_variant = Some(name);
                child(node, 0)
            }
        };
    }
    let value = match (node_is_text(node), value) {
        // A bare word (or number) for a text field is taken as text.
        (true, Node::Atom(a)) => Node::Str(quote(&a)),
        (_, v) => v,
    };
    let value = match (last_variant, value) {
        // `model.Particles=(layers: 2)`: keep the variant name the path went
        // through.
        (Some(n), Node::Struct(None, f)) if is_named(node) => Node::Struct(Some(n), f),
        (Some(n), Node::Tuple(None, items)) if is_named(node) => Node::Tuple(Some(n), items),
        (_, v) => v,
    };
    *node = value;
    Ok(node)
}

fn is_named(node: &Node) -> bool {
    matches!(node, Node::Tuple(Some(_), _) | Node::Struct(Some(_), _))
}

fn node_is_text(node: &Node) -> bool {
    matches!(node, Node::Str(s) if s.starts_with('"'))
}

fn quote(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn parse_index(key: &str, tuple_len: usize) -> Option<usize> {
    if tuple_len == 2 {
        match key {
            "x" => return Some(0),
            "y" => return Some(1),
            _ => {}
        }
    }
    key.parse().ok()
}

/// The text of a map key, unquoted.
fn map_key_text(k: &Node) -> Option<String> {
    match k {
        Node::Str(s) => ron::from_str::<String>(s).ok(),
        Node::Atom(a) => Some(a.clone()),
        _ => None,
    }
}

const MAX_DEPTH: usize = 64;

/// Parses one RON value (surrounded by optional whitespace, comments and
/// `#![enable(...)]` attributes).
fn parse_value(text: &str) -> Result<Node, String> {
    let mut p = Parser { s: text.as_bytes(), pos: 0 };
    p.skip_attributes()?;
    let v = p.value(0)?;
    p.ws()?;
    if p.pos < p.s.len() {
        return Err(format!("unexpected `{}` after the value", p.rest_preview()));
    }
    Ok(v)
}

struct Parser<'a> {
    s: &'a [u8],
    pos: usize,
}

impl Parser<'_> {
    fn peek(&self) -> Option<u8> {
        self.s.get(self.pos).copied()
    }

    fn rest_preview(&self) -> String {
        let rest = &self.s[self.pos.min(self.s.len())..];
        let rest = String::from_utf8_lossy(rest);
        rest.chars().take(20).collect()
    }

    fn text(&self, from: usize) -> String {
        String::from_utf8_lossy(&self.s[from..self.pos]).into_owned()
    }

    fn ws(&mut self) -> Result<(), String> {
        loop {
            match self.peek() {
                Some(c) if c.is_ascii_whitespace() => self.pos += 1,
                Some(b'/') if self.s.get(self.pos + 1) == Some(&b'/') => {
                    while let Some(c) = self.peek() {
                        if c == b'\n' {
                            break;
                        }
                        self.pos += 1;
                    }
                }
                Some(b'/') if self.s.get(self.pos + 1) == Some(&b'*') => {
                    self.pos += 2;
                    let mut depth = 1;
                    while depth > 0 {
                        match (self.peek(), self.s.get(self.pos + 1)) {
                            (None, _) => return Err("unclosed block comment".to_string()),
                            (Some(b'*'), Some(b'/')) => {
                                depth -= 1;
                                self.pos += 2;
                            }
                            (Some(b'/'), Some(b'*')) => {
                                depth += 1;
                                self.pos += 2;
                            }
                            _ => self.pos += 1,
                        }
                    }
                }
                _ => return Ok(()),
            }
        }
    }

    fn skip_attributes(&mut self) -> Result<(), String> {
        loop {
            self.ws()?;
            if self.s[self.pos..].starts_with(b"#!") {
                while let Some(c) = self.peek() {
                    self.pos += 1;
                    if c == b']' {
                        break;
                    }
                }
            } else {
                return Ok(());
            }
        }
    }

    fn expect(&mut self, c: u8) -> Result<(), String> {
        self.ws()?;
        if self.peek() == Some(c) {
            self.pos += 1;
            Ok(())
        } else if self.pos >= self.s.len() {
            Err(format!("expected `{}` but the text ended", c as char))
        } else {
            Err(format!("expected `{}` at `{}`", c as char, self.rest_preview()))
        }
    }

    fn value(&mut self, depth: usize) -> Result<Node, String> {
        if depth > MAX_DEPTH {
            return Err("value nested too deeply".to_string());
        }
        self.ws()?;
        let Some(c) = self.peek() else {
            return Err("expected a value but the text ended".to_string());
        };
        match c {
            b'"' | b'\'' => self.quoted(c),
            b'[' => {
                self.pos += 1;
                let mut items = Vec::new();
                loop {
                    self.ws()?;
                    if self.peek() == Some(b']') {
                        self.pos += 1;
                        return Ok(Node::Seq(items));
                    }
                    items.push(self.value(depth + 1)?);
                    self.ws()?;
                    match self.peek() {
                        Some(b',') => self.pos += 1,
                        Some(b']') => {}
                        _ => return Err(self.expected_one_of("`,` or `]`")),
                    }
                }
            }
            b'{' => {
                self.pos += 1;
                let mut entries = Vec::new();
                loop {
                    self.ws()?;
                    if self.peek() == Some(b'}') {
                        self.pos += 1;
                        return Ok(Node::Map(entries));
                    }
                    let k = self.value(depth + 1)?;
                    self.expect(b':')?;
                    let v = self.value(depth + 1)?;
                    entries.push((k, v));
                    self.ws()?;
                    match self.peek() {
                        Some(b',') => self.pos += 1,
                        Some(b'}') => {}
                        _ => return Err(self.expected_one_of("`,` or `}`")),
                    }
                }
            }
            b'(' => self.parens(None, depth),
            c if c.is_ascii_digit() || c == b'-' || c == b'+' || c == b'.' => {
                let from = self.pos;
                self.pos += 1;
                while let Some(c) = self.peek() {
                    let exp_sign = (c == b'-' || c == b'+')
                        && matches!(self.s[self.pos - 1], b'e' | b'E')
                        && !self.s[from..self.pos].starts_with(b"0x");
                    if c.is_ascii_alphanumeric() || c == b'_' || c == b'.' || exp_sign {
                        self.pos += 1;
                    } else {
                        break;
                    }
                }
                Ok(Node::Atom(self.text(from)))
            }
            c if c.is_ascii_alphabetic() || c == b'_' => {
                let from = self.pos;
                // Raw identifiers `r#name` and raw strings `r"..."`, `r#"..."#`.
                if c == b'r' && matches!(self.s.get(self.pos + 1), Some(b'"') | Some(b'#')) {
                    let mut hashes = 0;
                    let mut q = self.pos + 1;
                    while self.s.get(q) == Some(&b'#') {
                        hashes += 1;
                        q += 1;
                    }
                    if self.s.get(q) == Some(&b'"') {
                        return self.raw_string(from, q + 1, hashes);
                    }
                    self.pos = q;
                }
                while let Some(c) = self.peek() {
                    if c.is_ascii_alphanumeric() || c == b'_' {
                        self.pos += 1;
                    } else {
                        break;
                    }
                }
                let name = self.text(from);
                if name.is_empty() || name.ends_with('#') {
                    return Err(format!("invalid identifier at `{}`", self.rest_preview()));
                }
                let save = self.pos;
                self.ws()?;
                if self.peek() == Some(b'(') {
                    self.parens(Some(name), depth)
                } else {
                    self.pos = save;
                    Ok(Node::Atom(name))
                }
            }
            _ => Err(format!("unexpected `{}`", self.rest_preview())),
        }
    }

    fn expected_one_of(&self, what: &str) -> String {
        if self.pos >= self.s.len() {
            format!("expected {what} but the text ended")
        } else {
            format!("expected {what} at `{}`", self.rest_preview())
        }
    }

    fn quoted(&mut self, q: u8) -> Result<Node, String> {
        let from = self.pos;
        self.pos += 1;
        loop {
            match self.peek() {
                None => return Err("unclosed string".to_string()),
                Some(b'\\') => self.pos += 2,
                Some(c) if c == q => {
                    self.pos += 1;
                    break;
                }
                Some(_) => self.pos += 1,
            }
        }
        self.pos = self.pos.min(self.s.len());
        Ok(Node::Str(self.text(from)))
    }

    fn raw_string(&mut self, from: usize, body: usize, hashes: usize) -> Result<Node, String> {
        let mut k = body;
        loop {
            match self.s.get(k) {
                None => return Err("unclosed raw string".to_string()),
                Some(b'"')
                    if self.s[k + 1..].iter().take(hashes).filter(|&&c| c == b'#').count() == hashes =>
                {
                    self.pos = k + 1 + hashes;
                    return Ok(Node::Str(self.text(from)));
                }
                Some(_) => k += 1,
            }
        }
    }

    /// After an optional name, at `(`: a struct `(k: v, ...)`, a tuple
    /// `(a, ...)` or the unit `()`.
    fn parens(&mut self, name: Option<String>, depth: usize) -> Result<Node, String> {
        self.expect(b'(')?;
        self.ws()?;
        if self.peek() == Some(b')') {
            self.pos += 1;
            return Ok(Node::Tuple(name, Vec::new()));
        }
        // Struct if the first item is `ident :` (but not `ident ::`).
        let save = self.pos;
        let is_struct = self.field_name().is_some() && {
            let _ = self.ws();
            self.peek() == Some(b':')
        };
        self.pos = save;
        if is_struct {
            let mut fields = Vec::new();
            loop {
                self.ws()?;
                if self.peek() == Some(b')') {
                    self.pos += 1;
                    return Ok(Node::Struct(name, fields));
                }
                let Some(f) = self.field_name() else {
                    return Err(self.expected_one_of("a field name"));
                };
                self.expect(b':')?;
                let v = self.value(depth + 1)?;
                fields.push((f, v));
                self.ws()?;
                match self.peek() {
                    Some(b',') => self.pos += 1,
                    Some(b')') => {}
                    _ => return Err(self.expected_one_of("`,` or `)`")),
                }
            }
        }
        let mut items = Vec::new();
        loop {
            self.ws()?;
            if self.peek() == Some(b')') {
                self.pos += 1;
                return Ok(Node::Tuple(name, items));
            }
            items.push(self.value(depth + 1)?);
            self.ws()?;
            match self.peek() {
                Some(b',') => self.pos += 1,
                Some(b')') => {}
                _ => return Err(self.expected_one_of("`,` or `)`")),
            }
        }
    }

    /// An identifier (optionally `r#`-prefixed), advancing past it.
    fn field_name(&mut self) -> Option<String> {
        let from = self.pos;
        if self.s[self.pos..].starts_with(b"r#") {
            self.pos += 2;
        }
        match self.peek() {
            Some(c) if c.is_ascii_alphabetic() || c == b'_' => {}
            _ => {
                self.pos = from;
                return None;
            }
        }
        while let Some(c) = self.peek() {
            if c.is_ascii_alphanumeric() || c == b'_' {
                self.pos += 1;
            } else {
                break;
            }
        }
        Some(self.text(from))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_prints_structures() {
        let t = parse_value(
            r#"(a: 1.0, b: [1, 2], c: Water(density: 1.0), d: {"x": (1, 2)}, e: None, f: Fixed(3.0), g: ())"#,
        )
        .unwrap();
        let mut s = String::new();
        t.print(&mut s);
        assert_eq!(s, r#"(a:1.0,b:[1,2],c:Water(density:1.0),d:{"x":(1,2)},e:None,f:Fixed(3.0),g:())"#);
    }

    #[test]
    fn numbers_with_exponents_and_signs() {
        assert_eq!(parse_value("-1.5e-3").unwrap(), Node::Atom("-1.5e-3".into()));
        assert_eq!(parse_value("inf").unwrap(), Node::Atom("inf".into()));
        assert_eq!(parse_value("-inf").unwrap(), Node::Atom("-inf".into()));
        assert_eq!(
            parse_value("(1, -2)").unwrap(),
            Node::Tuple(None, vec![Node::Atom("1".into()), Node::Atom("-2".into())])
        );
    }

    #[test]
    fn garbage_is_an_error() {
        for s in ["(", "[1,", "{1 2}", "(a: )", "\"abc", "/* x", "@", "(1 2)"] {
            assert!(parse_value(s).is_err(), "{s}");
        }
        let deep = "(".repeat(1000);
        assert!(parse_value(&deep).is_err());
    }

    #[test]
    fn split_paths() {
        assert_eq!(split_path("a.b.c").unwrap(), ["a", "b", "c"]);
        assert_eq!(split_path("bodies[1].shape").unwrap(), ["bodies", "1", "shape"]);
        assert_eq!(split_path("x[1][2]").unwrap(), ["x", "1", "2"]);
        assert!(split_path("a..b").is_err());
        assert!(split_path("").is_err());
        assert!(split_path("a[1").is_err());
        assert!(split_path("a[1]b").is_err());
    }
}
