//! The library's modules import each other without cycles (issue 18; `docs/architecture.md`,
//! "Layers"): read from the sources, every `crate::a::b` and `super::b` path outside
//! comments and test modules is an edge from the file's module to the module it names, and
//! the graph of those edges has no cycle (a parent reached from its own child, as `super::`
//! does, is not an edge).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

fn sources(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// `src/a/b.rs` and `src/a/b/mod.rs` → `a::b`.
fn module_of(src: &Path, p: &Path) -> String {
    let rel = p.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel.iter().map(|c| c.to_string_lossy().to_string()).collect();
    if parts.last().is_some_and(|l| l == "mod") {
        parts.pop();
    }
    parts.join("::")
}

/// The identifiers of a path after `prefix` (`crate::a::b::C` → ["a", "b"]; lower case only).
fn paths_after<'a>(text: &'a str, prefix: &str) -> Vec<Vec<&'a str>> {
    let mut out = Vec::new();
    for (i, _) in text.match_indices(prefix) {
        let before = text[..i].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let rest = &text[i + prefix.len()..];
        let segs: Vec<&str> = rest
            .split("::")
            .map(|s| s.split(|c: char| !(c.is_alphanumeric() || c == '_')).next().unwrap_or(""))
            .take_while(|s| !s.is_empty() && s.chars().all(|c| c.is_lowercase() || c.is_ascii_digit() || c == '_'))
            .collect();
        out.push(segs);
    }
    out
}

#[test]
fn the_library_modules_import_each_other_without_cycles() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let modules: BTreeSet<String> = files.iter().map(|p| module_of(&src, p)).collect();
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for p in &files {
        let me = module_of(&src, p);
        if me == "lib" || me == "main" {
            continue;
        }
        let text = std::fs::read_to_string(p).unwrap();
        let text = text.split("#[cfg(test)]").next().unwrap();
        let code: String = text.lines().map(|l| l.split("//").next().unwrap()).collect::<Vec<_>>().join("\n");
        let is_mod_file = p.file_name().is_some_and(|f| f == "mod.rs");
        let parent =
            if is_mod_file { me.clone() } else { me.rsplit_once("::").map_or(String::new(), |(a, _)| a.into()) };
        let mut targets = Vec::new();
        for segs in paths_after(&code, "crate::") {
            // The longest prefix of the path that is a module of the crate.
            if let Some(t) = (1..=segs.len()).rev().map(|k| segs[..k].join("::")).find(|m| modules.contains(m)) {
                targets.push(t);
            }
        }
        for segs in paths_after(&code, "super::") {
            if let Some(first) = segs.first() {
                let t = if parent.is_empty() { first.to_string() } else { format!("{parent}::{first}") };
                if modules.contains(&t) {
                    targets.push(t);
                }
            }
        }
        for t in targets {
            // A module and its own ancestors or descendants are one unit here.
            let related = t == me || me.starts_with(&format!("{t}::")) || t.starts_with(&format!("{me}::"));
            if !related {
                edges.entry(me.clone()).or_default().insert(t);
            }
        }
    }
    // Lift file edges to their top-level modules too: `a::x → b::y` is `a → b`.
    let top = |m: &str| m.split("::").next().unwrap().to_string();
    let mut top_edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (a, bs) in &edges {
        for b in bs {
            if top(a) != top(b) {
                top_edges.entry(top(a)).or_default().insert(top(b));
            }
        }
    }
    for graph in [&edges, &top_edges] {
        for (a, bs) in graph {
            for b in bs {
                // a → b closes a cycle when b reaches a.
                let mut seen = BTreeSet::new();
                let mut todo = vec![b.clone()];
                while let Some(x) = todo.pop() {
                    assert!(&x != a, "import cycle through {a} → {b}: {b} reaches {a} again");
                    if seen.insert(x.clone()) {
                        todo.extend(graph.get(&x).into_iter().flatten().cloned());
                    }
                }
            }
        }
    }
    // `io` (output files, capped reads) is the bottom layer; `params` sits on it alone.
    assert!(top_edges.get("io").is_none_or(|e| e.is_empty()), "io is the bottom layer: {:?}", top_edges["io"]);
    assert!(
        top_edges.get("params").is_none_or(|e| e.iter().all(|m| m == "io")),
        "params imports only io: {:?}",
        top_edges["params"]
    );
    assert!(top_edges["cli"].contains("batch"), "the graph was read (cli uses batch)");
}
