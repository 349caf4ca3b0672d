//! The engine's module graph points down its layers (ARCHITECTURE.md, "Layers"): every
//! `crate::`/`super::`/`self::` path of every source file, in `use` items and inline alike,
//! is read with `syn`; the test fails on an edge from a lower layer to a higher one and on a
//! cycle between modules, naming the edge and the file.
//!
//! Layers, lowest first: `ground/` (0), `services/` (1), `physics/` (2), and the top-level
//! modules (3: scene building, the driver, checkpoints, the App glue). A node of the graph
//! is a unit: `ground::<m>`, `services::<m>`, `physics::<m>` (a plugin folder is one unit),
//! or a top-level module. Paths inside one unit are not edges. `lib.rs` (the facade that
//! re-exports the public API) is not a source of edges, and a path through one of its
//! re-exports (`crate::MaterialId`, `crate::cache::…`) is refused: internal code names the real module.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use syn::visit::Visit;

/// The folders that are layers below the top, lowest first.
const LAYERS: [&str; 3] = ["ground", "services", "physics"];

/// Back-edges still in the code, each `(from unit, to unit)`: known debt that the test
/// tolerates and leaves out of the cycle search. Any other back-edge fails, and so does a
/// listed edge that is gone (shorten the list). None is left: the inflow and seepage plugins,
/// which read their setup from the top layer's `Scene`, now read the scene's plain data from
/// `ground::scene_spec` (ARCHITECTURE.md, "Layers").
const KNOWN_BACK_EDGES: &[(&str, &str)] = &[];

fn layer(unit: &str) -> usize {
    let first = unit.split("::").next().unwrap_or("");
    LAYERS.iter().position(|l| *l == first).unwrap_or(LAYERS.len())
}

/// The unit of a module path.
fn unit(module: &[String]) -> String {
    match module {
        [] => String::new(),
        [l, m, ..] if LAYERS.contains(&l.as_str()) => format!("{l}::{m}"),
        [m, ..] => m.clone(),
    }
}

/// Module path of a source file under `src`.
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).expect("under src");
    let mut parts: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
    let last = parts.pop().expect("a file name");
    match last.as_str() {
        "lib.rs" | "mod.rs" => {}
        other => parts.push(other.trim_end_matches(".rs").to_string()),
    }
    parts
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> =
        std::fs::read_dir(dir).expect("read src").map(|e| e.expect("entry").path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// One `crate::`/`super::`/`self::` path found in a file.
struct Use {
    /// The module the path names (the longest prefix that is a module).
    target: Vec<String>,
    /// The path as written, for the message.
    written: String,
}

struct Collector<'a> {
    /// Every module of the crate.
    modules: &'a BTreeSet<Vec<String>>,
    /// The module being read (the file's, plus inline modules).
    here: Vec<String>,
    found: Vec<Use>,
    errors: Vec<String>,
    file: String,
}

impl Collector<'_> {
    fn path(&mut self, segments: &[String]) {
        let Some(first) = segments.first() else { return };
        let mut abs: Vec<String> = match first.as_str() {
            "crate" => Vec::new(),
            "self" => self.here.clone(),
            "super" => self.here.clone(),
            _ => return,
        };
        let mut rest = &segments[1..];
        if first == "super" {
            abs.pop();
            while rest.first().is_some_and(|s| s == "super") {
                abs.pop();
                rest = &rest[1..];
            }
        }
        abs.extend(rest.iter().cloned());
        let written = segments.join("::");
        let mut target = abs.clone();
        while !target.is_empty() && !self.modules.contains(&target) {
            target.pop();
        }
        if target.is_empty() && first == "crate" && !abs.is_empty() {
            self.errors.push(format!(
                "{}: `{written}` goes through a re-export of lib.rs; name the real module",
                self.file
            ));
            return;
        }
        self.found.push(Use { target, written });
    }

    fn use_tree(&mut self, prefix: &mut Vec<String>, tree: &syn::UseTree) {
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push(p.ident.to_string());
                self.use_tree(prefix, &p.tree);
                prefix.pop();
            }
            syn::UseTree::Name(n) => {
                let mut full = prefix.clone();
                if n.ident != "self" {
                    full.push(n.ident.to_string());
                }
                self.path(&full);
            }
            syn::UseTree::Rename(r) => {
                let mut full = prefix.clone();
                full.push(r.ident.to_string());
                self.path(&full);
            }
            syn::UseTree::Glob(_) => self.path(prefix),
            syn::UseTree::Group(g) => {
                for t in &g.items {
                    self.use_tree(prefix, t);
                }
            }
        }
    }
}

impl<'ast> Visit<'ast> for Collector<'_> {
    fn visit_item_use(&mut self, u: &'ast syn::ItemUse) {
        self.use_tree(&mut Vec::new(), &u.tree);
    }
    fn visit_path(&mut self, p: &'ast syn::Path) {
        let segments: Vec<String> = p.segments.iter().map(|s| s.ident.to_string()).collect();
        self.path(&segments);
        syn::visit::visit_path(self, p);
    }
    fn visit_item_mod(&mut self, m: &'ast syn::ItemMod) {
        if m.content.is_some() {
            self.here.push(m.ident.to_string());
            syn::visit::visit_item_mod(self, m);
            self.here.pop();
        }
    }
}

/// Edges between units: (from, to) → the first (file, path) that makes it.
type Edges = BTreeMap<(String, String), (String, String)>;

fn graph(src: &Path) -> (Edges, Vec<String>) {
    let mut files = Vec::new();
    sources(src, &mut files);
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(src, f)).collect();
    let mut edges = Edges::new();
    let mut errors = Vec::new();
    for f in &files {
        let here = module_of(src, f);
        if here.is_empty() {
            continue; // lib.rs: the facade
        }
        let text = std::fs::read_to_string(f).expect("read source");
        let ast = syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let name = f.strip_prefix(src.parent().expect("crate root")).unwrap_or(f).display().to_string();
        let mut c = Collector {
            modules: &modules,
            here: here.clone(),
            found: Vec::new(),
            errors: Vec::new(),
            file: name.clone(),
        };
        c.visit_file(&ast);
        errors.append(&mut c.errors);
        let from = unit(&here);
        for u in c.found {
            let to = unit(&u.target);
            if to.is_empty() || to == from {
                continue;
            }
            edges.entry((from.clone(), to)).or_insert_with(|| (name.clone(), u.written));
        }
    }
    (edges, errors)
}

/// A cycle of the graph, if any, as its units in order.
fn find_cycle(edges: &BTreeSet<(String, String)>) -> Option<Vec<String>> {
    let mut next: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for (a, b) in edges {
        next.entry(a).or_default().push(b);
    }
    // 0 unseen, 1 on the stack, 2 done
    let mut state: BTreeMap<&str, u8> = BTreeMap::new();
    fn dfs<'a>(
        n: &'a str,
        next: &BTreeMap<&'a str, Vec<&'a str>>,
        state: &mut BTreeMap<&'a str, u8>,
        stack: &mut Vec<&'a str>,
    ) -> Option<Vec<String>> {
        state.insert(n, 1);
        stack.push(n);
        for &m in next.get(n).into_iter().flatten() {
            match state.get(m).copied().unwrap_or(0) {
                1 => {
                    let at = stack.iter().position(|&s| s == m).expect("on the stack");
                    let mut cycle: Vec<String> = stack[at..].iter().map(|s| s.to_string()).collect();
                    cycle.push(m.to_string());
                    return Some(cycle);
                }
                0 => {
                    if let Some(c) = dfs(m, next, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n, 2);
        None
    }
    let nodes: Vec<&str> = next.keys().copied().collect();
    for n in nodes {
        if state.get(n).copied().unwrap_or(0) == 0
            && let Some(c) = dfs(n, &next, &mut state, &mut Vec::new())
        {
            return Some(c);
        }
    }
    None
}

#[test]
fn module_graph_points_down_the_layers_and_has_no_cycle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let (edges, mut problems) = graph(&src);
    let known: BTreeSet<(String, String)> =
        KNOWN_BACK_EDGES.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
    for ((from, to), (file, written)) in &edges {
        if layer(to) > layer(from) && !known.contains(&(from.clone(), to.clone())) {
            problems.push(format!(
                "{file}: `{written}` is an edge {from} -> {to}, from layer {} up to layer {}",
                layer(from),
                layer(to)
            ));
        }
    }
    for (from, to) in &known {
        if !edges.contains_key(&(from.clone(), to.clone())) {
            problems
                .push(format!("the known back-edge {from} -> {to} is gone: remove it from KNOWN_BACK_EDGES"));
        }
    }
    let downward: BTreeSet<(String, String)> =
        edges.keys().filter(|e| !known.contains(*e)).cloned().collect();
    if let Some(cycle) = find_cycle(&downward) {
        let steps: Vec<String> = cycle
            .windows(2)
            .map(|w| {
                let (file, written) = &edges[&(w[0].clone(), w[1].clone())];
                format!("{} -> {} ({file}: `{written}`)", w[0], w[1])
            })
            .collect();
        problems.push(format!("cycle: {}", steps.join(", ")));
    }
    assert!(problems.is_empty(), "the engine's module graph:\n{}", problems.join("\n"));
    // The test sees the graph at all: the driver reaches the ground.
    assert!(edges.keys().any(|(a, b)| a == "simulation" && layer(b) == 0), "{edges:?}");
}
