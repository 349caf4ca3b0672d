//! Walking a `--set` path down the tree and putting the value in place; when a key matches
//! nothing, the message lists the fields or entries that are there.

use super::tree::Node;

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

/// Finds the node at `keys` and returns it for replacement by `value`
/// (adjusted: a bare word for a text field becomes text, a struct or tuple
/// for a path ending in a variant name keeps that name); the node already
/// holds the adjusted value.
pub(super) fn set_at<'t>(root: &'t mut Node, keys: &[String], value: Node) -> Result<&'t mut Node, String> {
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
    if tuple_len == 2 || tuple_len == 3 {
        match key {
            "x" => return Some(0),
            "y" => return Some(1),
            "z" if tuple_len == 3 => return Some(2),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::overrides::parse::parse_value;

    fn set(tree: &str, path: &str, value: &str) -> Result<String, String> {
        let mut t = parse_value(tree).unwrap();
        let keys: Vec<String> = path.split('.').map(String::from).collect();
        set_at(&mut t, &keys, parse_value(value).unwrap())?;
        let mut out = String::new();
        t.print(&mut out);
        Ok(out)
    }

    #[test]
    fn sets_fields_elements_and_entries() {
        let t = r#"(a: 1.0, p: (0.0, 1.0), l: [1, 2], m: {"w": Water(d: 1.0)}, s: "x", f: Fixed(3.0))"#;
        assert!(set(t, "a", "2.5").unwrap().starts_with("(a:2.5,"));
        assert!(set(t, "p.y", "-9.81").unwrap().contains("p:(0.0,-9.81)"));
        assert!(set(t, "l.2", "3").unwrap().contains("l:[1,2,3]"), "the next index appends");
        assert!(
            set(t, "m.w.d", "2.0").unwrap().contains(r#"m:{"w":Water(d:2.0)}"#),
            "the variant may be left out"
        );
        assert!(set(t, "m.w.Water.d", "2.0").unwrap().contains(r#"m:{"w":Water(d:2.0)}"#));
        assert!(set(t, "m.s", "Soil(d: 2.0)").unwrap().contains(r#""s":Soil(d:2.0)"#), "a new entry");
        assert!(set(t, "s", "name").unwrap().contains(r#"s:"name""#), "a bare word for text");
        assert!(set(t, "f.Fixed", "4.0").unwrap().contains("f:Fixed(4.0)"));
        assert!(
            set(r#"(w: Particles(layers: 3))"#, "w.Particles", "(layers: 2)")
                .unwrap()
                .contains("w:Particles(layers:2)")
        );
    }

    #[test]
    fn unknown_keys_list_what_is_there() {
        let t = r#"(a: 1.0, p: (0.0, 1.0), l: [1, 2], m: {"w": 1}, n: None)"#;
        assert_eq!(set(t, "b", "1").unwrap_err(), "no field `b` in the scenario (fields: a, p, l, m, n)");
        assert_eq!(set(t, "m.x.y", "1").unwrap_err(), "no entry `x` in `m` (entries: w)");
        assert_eq!(set(t, "l.5", "1").unwrap_err(), "index 5 is out of range: `l` has 2 element(s)");
        assert_eq!(set(t, "l.z", "1").unwrap_err(), "`l` is a list; expected an index (0 to 1), got `z`");
        assert_eq!(set(t, "p.z", "1").unwrap_err(), "`p` is a pair; expected 0 or 1 (or x or y), got `z`");
        assert_eq!(
            set(t, "n.k", "1").unwrap_err(),
            "`n` is not set (None); set it whole, e.g. --set 'n=...'"
        );
        assert_eq!(
            set(t, "a.k", "1").unwrap_err(),
            "`a` is the value `1.0`; it has no field `k` (to replace it, use --set 'a=VALUE')"
        );
    }
}
