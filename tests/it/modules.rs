//! The module graph of both crates has no circle (ARCHITECTURE.md): no module
//! imports one that imports it back, directly or around a loop. A module's
//! imports are the `crate::` and `super::` paths its file names outside its
//! `#[cfg(test)]` modules and its comments and strings; a path counts for the
//! deepest module it names. A module and its own submodules may name each
//! other (a parent declares and re-exports its children, which use its types).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The text of a Rust file with its comments, string and char literals
/// blanked (so that braces and paths inside them do not count).
fn code_only(src: &str) -> String {
    let c: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let at = |k: usize| c.get(k).copied();
    let mut i = 0;
    while i < c.len() {
        if c[i] == '/' && at(i + 1) == Some('/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if c[i] == '/' && at(i + 1) == Some('*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && at(i + 1) == Some('*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && at(i + 1) == Some('/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            out.push(' ');
        } else if c[i] == 'r'
            && (at(i + 1) == Some('"') || at(i + 1) == Some('#'))
            && (i == 0 || !(c[i - 1].is_alphanumeric() || c[i - 1] == '_'))
        {
            // A raw string: r"..." or r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= c.len() {
                    break;
                }
                if c[j] == '"' && (0..hashes).all(|h| c.get(j + 1 + h) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            out.push_str("\"\"");
            i = j;
        } else if c[i] == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if c[i] == '\'' && (at(i + 1) == Some('\\') || at(i + 2) == Some('\'')) {
            // A char literal ('{', '\n', '\''), not a lifetime.
            i += 1;
            while i < c.len() && c[i] != '\'' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("' '");
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// `code` without its `#[cfg(test)] mod name { ... }` blocks.
fn without_test_modules(code: &str) -> String {
    let mut out = String::new();
    let mut rest = code;
    while let Some(at) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..at]);
        let after = &rest[at + "#[cfg(test)]".len()..];
        let trimmed = after.trim_start();
        let is_block = trimmed.starts_with("mod ")
            && trimmed
                .find(['{', ';'])
                .is_some_and(|k| trimmed.as_bytes()[k] == b'{');
        if !is_block {
            rest = after;
            continue;
        }
        let open = after.find('{').unwrap();
        let mut depth = 0;
        let mut end = after.len();
        for (k, ch) in after[open..].char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + k + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

/// Every path a `use` tree or an expression names from `start` on: `a::b::C`,
/// and `a::{b, c::{D, E}}` as `a::b`, `a::c::D`, `a::c::E`.
fn paths_from(text: &str) -> Vec<Vec<String>> {
    fn tree(t: &[u8], i: &mut usize, prefix: Vec<String>, out: &mut Vec<Vec<String>>) {
        let mut path = prefix;
        loop {
            while *i < t.len() && t[*i].is_ascii_whitespace() {
                *i += 1;
            }
            if *i < t.len() && t[*i] == b'{' {
                *i += 1;
                loop {
                    tree(t, i, path.clone(), out);
                    while *i < t.len() && t[*i].is_ascii_whitespace() {
                        *i += 1;
                    }
                    match t.get(*i) {
                        Some(b',') => *i += 1,
                        Some(b'}') => {
                            *i += 1;
                            return;
                        }
                        _ => return,
                    }
                    while *i < t.len() && t[*i].is_ascii_whitespace() {
                        *i += 1;
                    }
                    if t.get(*i) == Some(&b'}') {
                        *i += 1;
                        return;
                    }
                }
            }
            let start = *i;
            while *i < t.len() && (t[*i].is_ascii_alphanumeric() || t[*i] == b'_') {
                *i += 1;
            }
            if *i == start {
                out.push(path);
                return;
            }
            path.push(String::from_utf8_lossy(&t[start..*i]).into_owned());
            if t[*i..].starts_with(b"::") {
                *i += 2;
            } else {
                out.push(path);
                return;
            }
        }
    }
    let mut out = Vec::new();
    let mut i = 0;
    tree(text.as_bytes(), &mut i, Vec::new(), &mut out);
    out
}

/// The module path of each `.rs` file under `root` (`a/b.rs` and `a/b/mod.rs`
/// are `a::b`; `lib.rs`, or `main.rs` without one, the crate's root, "").
fn modules(root: &Path) -> BTreeMap<String, std::path::PathBuf> {
    let mut out = BTreeMap::new();
    let mut dirs = vec![root.to_path_buf()];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            // A binary beside a library is a crate of its own.
            if path == root.join("main.rs") && root.join("lib.rs").exists() {
                continue;
            }
            let rel = path.strip_prefix(root).unwrap().with_extension("");
            let mut parts: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            if matches!(
                parts.last().map(String::as_str),
                Some("mod" | "lib" | "main")
            ) {
                parts.pop();
            }
            out.insert(parts.join("::"), path);
        }
    }
    out
}

/// Whether `a` is `b` or one lies inside the other.
fn related(a: &str, b: &str) -> bool {
    let inside = |x: &str, y: &str| y.is_empty() || x == y || x.starts_with(&format!("{y}::"));
    inside(a, b) || inside(b, a)
}

/// Each module's imports of modules it is not nested with, for the crate
/// whose source root is `root`.
fn graph(root: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mods = modules(root);
    let code: BTreeMap<&String, String> = mods
        .iter()
        .map(|(name, file)| (name, code_only(&std::fs::read_to_string(file).unwrap())))
        .collect();
    // Files that only tests compile (`#[cfg(test)] mod reference;`).
    let mut test_only = BTreeSet::new();
    for (name, text) in &code {
        for (at, _) in text.match_indices("#[cfg(test)]") {
            let decl = text[at + "#[cfg(test)]".len()..].trim_start();
            if let Some(child) = decl.strip_prefix("mod ").and_then(|d| d.split_once(';')) {
                let child = child.0.trim();
                if child.chars().all(|c| c.is_alphanumeric() || c == '_') {
                    test_only.insert(if name.is_empty() {
                        child.to_string()
                    } else {
                        format!("{name}::{child}")
                    });
                }
            }
        }
    }
    let mut g = BTreeMap::new();
    for (name, text) in &code {
        if test_only
            .iter()
            .any(|t| *name == t || name.starts_with(&format!("{t}::")))
        {
            continue;
        }
        let code = without_test_modules(text);
        let me: Vec<&str> = if name.is_empty() {
            Vec::new()
        } else {
            name.split("::").collect()
        };
        let mut edges = BTreeSet::new();
        for (at, _) in code
            .match_indices("crate::")
            .chain(code.match_indices("super::"))
        {
            let before = code[..at].chars().next_back();
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                continue;
            }
            let mut base: Vec<String> = Vec::new();
            let mut text = &code[at..];
            if let Some(t) = text.strip_prefix("crate::") {
                text = t;
            } else {
                let mut up = me.len();
                while let Some(t) = text.strip_prefix("super::") {
                    up = up.saturating_sub(1);
                    text = t;
                }
                base = me[..up].iter().map(|s| s.to_string()).collect();
            }
            for tail in paths_from(text) {
                let full: Vec<String> = base.iter().cloned().chain(tail).collect();
                let target = (0..=full.len())
                    .rev()
                    .map(|k| full[..k].join("::"))
                    .find(|m| mods.contains_key(m))
                    .unwrap_or_default();
                if !related(name, &target) {
                    edges.insert(target);
                }
            }
        }
        g.insert((*name).clone(), edges);
    }
    g
}

/// A circle in `g`, as the modules around it, if there is one.
fn circle(g: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        g: &BTreeMap<String, BTreeSet<String>>,
        node: &str,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(node.to_string(), 1);
        stack.push(node.to_string());
        for next in g.get(node).into_iter().flatten() {
            match state.get(next.as_str()) {
                Some(1) => {
                    let from = stack.iter().position(|m| m == next).unwrap();
                    let mut around = stack[from..].to_vec();
                    around.push(next.clone());
                    return Some(around);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(g, next, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(node.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for node in g.keys() {
        if !state.contains_key(node.as_str()) {
            if let Some(c) = visit(g, node, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn no_module_imports_one_that_imports_it_back() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for src in ["core/src", "src"] {
        let g = graph(&root.join(src));
        assert!(g.len() > 30, "{src}: {} modules read", g.len());
        let edges: usize = g.values().map(BTreeSet::len).sum();
        assert!(edges > 50, "{src}: {edges} imports read");
        if let Some(around) = circle(&g) {
            panic!("{src}: a circle of imports: {}", around.join(" -> "));
        }
    }
}

/// The reading above on a small crate written here: a circle through a
/// braced `use` and a `super::` path is found; imports in comments, strings
/// and `#[cfg(test)]` modules, and between a module and its children, are not
/// edges.
#[test]
fn the_module_graph_reads_what_a_module_imports() {
    let dir = crate::common::scratch("module-graph");
    let write = |rel: &str, text: &str| {
        let p = dir.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    };
    write("lib.rs", "mod a;\nmod b;\nmod c;\n#[cfg(test)]\nmod d;\n");
    write("d.rs", "use crate::a::X;\n");
    write("a/mod.rs", "mod inner;\nuse crate::{c::X, b::{self, Y}};\n");
    write("a/inner.rs", "use super::Thing; // crate::c in a comment\n");
    write(
        "b.rs",
        "pub(crate) fn f() { let s = \"crate::a\"; let c = '{'; }\n\
         #[cfg(test)]\nmod tests { use crate::a::inner; fn g() { let x = '}'; } }\n",
    );
    write(
        "c.rs",
        "pub struct X;\n/* super::a */ fn h() -> r#\"crate::b\"# {}\n",
    );
    let g = graph(&dir);
    let set = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<BTreeSet<_>>();
    assert_eq!(g["a"], set(&["b", "c"]));
    assert_eq!(g["a::inner"], set(&[]));
    assert_eq!(g["b"], set(&[]));
    assert_eq!(g["c"], set(&[]));
    assert!(!g.contains_key("d"), "a module only tests compile");
    assert_eq!(circle(&g), None);
    // c now calls into a's child: a -> c -> a::inner, and a::inner is a's.
    write("c.rs", "pub struct X;\nfn h() { super::a::inner::go() }\n");
    let g = graph(&dir);
    assert_eq!(g["c"], set(&["a::inner"]));
    assert_eq!(circle(&g), None, "a::inner imports nothing");
    write("a/inner.rs", "pub fn go() { crate::c::X; }\n");
    let around = circle(&graph(&dir)).expect("a circle");
    assert!(
        around.contains(&"c".to_string()) && around.contains(&"a::inner".to_string()),
        "{around:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
