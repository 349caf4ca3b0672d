//! The RON syntax tree an override is applied to, and how it prints back.

use std::fmt::Write as _;

/// A RON value as written, enough to locate and replace sub-values.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Node {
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
    pub(super) fn print(&self, out: &mut String) {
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
    pub(super) fn describe(&self) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn descriptions_for_messages() {
        assert_eq!(Node::Atom("None".into()).describe(), "not set (None)");
        assert_eq!(Node::Atom("2.0".into()).describe(), "the value `2.0`");
        assert_eq!(Node::Seq(vec![Node::Atom("1".into()); 3]).describe(), "a list of 3 element(s)");
        assert_eq!(Node::Map(Vec::new()).describe(), "a map");
        let long = Node::Str(format!("\"{}\"", "x".repeat(50)));
        assert_eq!(long.describe(), format!("the value `\"{}...`", "x".repeat(36)));
        let named = Node::Struct(Some("Water".into()), vec![("density".into(), Node::Atom("1.0".into()))]);
        let mut s = String::new();
        named.print(&mut s);
        assert_eq!(s, "Water(density:1.0)");
    }
}
