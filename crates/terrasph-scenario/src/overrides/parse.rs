//! A small RON reader that keeps the structure as written (a `Node` tree).

use super::tree::Node;

const MAX_DEPTH: usize = 64;

/// Parses one RON value (surrounded by optional whitespace, comments and
/// `#![enable(...)]` attributes).
pub(super) fn parse_value(text: &str) -> Result<Node, String> {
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
}
