//! The layering of docs/architecture.md, checked on the source: each top-level module imports
//! only the modules the page allows, no two files of `src/` import each other through any chain
//! (at every depth), the core imports nothing of the GPU, window or image stack, only the
//! command line knows clap, and the Python package reaches the library below the command line.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

mod common;

/// Each top-level module and the modules of pivot it may import (the table of
/// docs/architecture.md).
const LAYERS: &[(&str, &[&str])] = &[
    ("limits", &[]),
    ("format", &[]),
    ("output", &[]),
    ("sim", &[]),
    ("scene", &["sim", "limits"]),
    ("report", &["sim", "scene", "limits", "format"]),
    ("export", &["sim", "scene", "limits"]),
    ("figure", &["sim", "scene", "format", "limits", "output"]),
    ("render", &["sim", "limits", "format", "output"]),
    (
        "jobs",
        &[
            "sim", "scene", "limits", "format", "output", "report", "export", "render",
        ],
    ),
    (
        "viewer",
        &[
            "jobs", "render", "scene", "sim", "limits", "output", "format", "report",
        ],
    ),
    (
        "cli",
        &[
            "jobs", "scene", "sim", "report", "render", "limits", "output", "figure", "viewer",
            "export", "format",
        ],
    ),
];

/// External crates the numeric and data layers must not use.
const FRONT_END: &[&str] = &["wgpu", "egui", "winit", "image", "plotters", "glam"];

/// A file of `src/` by its module path (`["sim", "timeline", "plan"]`); `lib.rs` is `[]`.
type ModPath = Vec<String>;

fn src() -> PathBuf {
    common::root().join("src")
}

/// Every `.rs` file under `dir`, recursively.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file of `src/` (None for `main.rs`, the binary).
fn module_of(file: &Path) -> Option<ModPath> {
    let rel = file.strip_prefix(src()).unwrap().with_extension("");
    let mut parts: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into()).collect();
    match parts.as_slice() {
        [only] if only == "main" => return None,
        [only] if only == "lib" => return Some(Vec::new()),
        _ => {}
    }
    if parts.last().is_some_and(|l| l == "mod") {
        parts.pop();
    }
    Some(parts)
}

/// The library's files by module path.
fn library() -> BTreeMap<ModPath, PathBuf> {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    files
        .into_iter()
        .filter_map(|f| Some((module_of(&f)?, f)))
        .collect()
}

/// The text without comments, string and char literals (so that a path in a doc or a message
/// is no import).
fn code_of(text: &str) -> String {
    let b = text.as_bytes();
    let (mut out, mut i) = (String::with_capacity(b.len()), 0);
    while i < b.len() {
        let rest = &text[i..];
        if rest.starts_with("//") {
            i += rest.find('\n').unwrap_or(rest.len());
        } else if rest.starts_with("/*") {
            i += rest.find("*/").map_or(rest.len(), |e| e + 2);
        } else if let Some(n) = raw_string_len(rest) {
            out.push_str("\"\"");
            i += n;
        } else if b[i] == b'"' {
            let mut j = i + 1;
            while j < b.len() && b[j] != b'"' {
                j += if b[j] == b'\\' { 2 } else { 1 };
            }
            out.push_str("\"\"");
            i = j + 1;
        } else if b[i] == b'\'' && char_literal_len(rest).is_some() {
            out.push_str("' '");
            i += char_literal_len(rest).unwrap();
        } else {
            let c = rest.chars().next().unwrap();
            out.push(c);
            i += c.len_utf8();
        }
    }
    out
}

/// `r"..."`, `r#"..."#`, `br"..."`: its length in bytes.
fn raw_string_len(s: &str) -> Option<usize> {
    let start = s.strip_prefix("br").or_else(|| s.strip_prefix('r'))?;
    let hashes = start.len() - start.trim_start_matches('#').len();
    let body = start[hashes..].strip_prefix('"')?;
    let close = format!("\"{}", "#".repeat(hashes));
    let end = body.find(&close)?;
    Some(s.len() - body.len() + end + close.len())
}

/// `'x'`, `'\n'`, `'\u{..}'` (not a lifetime): its length in bytes.
fn char_literal_len(s: &str) -> Option<usize> {
    let inner = &s[1..];
    let len = if inner.starts_with('\\') {
        inner.find('\'')?
    } else {
        inner.chars().next()?.len_utf8()
    };
    (inner[len..].starts_with('\'')).then_some(len + 2)
}

#[derive(Debug, PartialEq)]
enum Token {
    Ident(String),
    PathSep,
    Open,
    Close,
    Semi,
    Comma,
    Other,
}

fn tokens(code: &str) -> Vec<Token> {
    let chars: Vec<char> = code.chars().collect();
    let (mut out, mut i) = (Vec::new(), 0);
    while i < chars.len() {
        let c = chars[i];
        if c.is_alphanumeric() || c == '_' || c == '$' {
            let s: String = chars[i..]
                .iter()
                .take_while(|c| c.is_alphanumeric() || **c == '_' || **c == '$')
                .collect();
            i += s.chars().count();
            out.push(Token::Ident(s));
            continue;
        }
        i += 1;
        out.push(match c {
            ':' if chars.get(i) == Some(&':') => {
                i += 1;
                Token::PathSep
            }
            '{' => Token::Open,
            '}' => Token::Close,
            ';' => Token::Semi,
            ',' => Token::Comma,
            c if c.is_whitespace() => continue,
            _ => Token::Other,
        });
    }
    out
}

/// The paths of a `use` tree starting at `toks[i]` (after `use`, or after a group's `{`),
/// and the token after it.
fn use_paths(toks: &[Token], mut i: usize, prefix: &[String], out: &mut Vec<Vec<String>>) -> usize {
    let mut path = prefix.to_vec();
    // After a group `a::{..}` the prefix `a` itself is no import.
    let mut grouped = false;
    while i < toks.len() {
        match &toks[i] {
            Token::Ident(s) if s == "as" => i += 1,
            Token::Ident(s) => path.push(s.clone()),
            Token::PathSep | Token::Other => {}
            Token::Open => {
                i = use_paths(toks, i + 1, &path, out);
                grouped = true;
                continue;
            }
            Token::Comma | Token::Close | Token::Semi => {
                if !grouped {
                    out.push(path.clone());
                }
                if toks[i] != Token::Comma {
                    return i + 1;
                }
                path = prefix.to_vec();
                grouped = false;
            }
        }
        i += 1;
    }
    i
}

/// Every path a file names: its `use` trees and its `crate::`, `self::`, `super::` and
/// `child::` paths, each with the inline module it is written in.
fn named_paths(toks: &[Token], children: &BTreeSet<String>) -> Vec<(Vec<String>, Vec<String>)> {
    let mut out = Vec::new();
    let mut scopes: Vec<(String, usize)> = Vec::new();
    let (mut depth, mut i) = (0usize, 0usize);
    while i < toks.len() {
        let ident = |k: usize| match toks.get(k) {
            Some(Token::Ident(s)) => Some(s.as_str()),
            _ => None,
        };
        match &toks[i] {
            Token::Open => depth += 1,
            Token::Close => {
                if scopes.last().is_some_and(|s| s.1 == depth) {
                    scopes.pop();
                }
                depth = depth.saturating_sub(1);
            }
            Token::Ident(s) if s == "mod" && toks.get(i + 2) == Some(&Token::Open) => {
                depth += 1;
                scopes.push((ident(i + 1).unwrap_or_default().to_string(), depth));
                i += 3;
                continue;
            }
            Token::Ident(s) if s == "use" => {
                let inside: Vec<String> = scopes.iter().map(|s| s.0.clone()).collect();
                let mut paths = Vec::new();
                i = use_paths(toks, i + 1, &[], &mut paths);
                out.extend(paths.into_iter().map(|p| (inside.clone(), p)));
                continue;
            }
            Token::Ident(s)
                if toks.get(i + 1) == Some(&Token::PathSep)
                    && i.checked_sub(1).is_none_or(|k| toks[k] != Token::PathSep)
                    && (["crate", "self", "super"].contains(&s.as_str())
                        || (scopes.is_empty() && children.contains(s))) =>
            {
                let mut path = vec![s.clone()];
                let mut k = i + 1;
                while toks.get(k) == Some(&Token::PathSep) {
                    match ident(k + 1) {
                        Some(n) => path.push(n.to_string()),
                        None => break,
                    }
                    k += 2;
                }
                out.push((scopes.iter().map(|s| s.0.clone()).collect(), path));
                i = k;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    out
}

/// The file a path names: the deepest module of the library it reaches (None: another crate).
fn resolve(
    files: &BTreeMap<ModPath, PathBuf>,
    module: &[String],
    inside: &[String],
    path: &[String],
    children: &BTreeSet<String>,
) -> Option<ModPath> {
    let here: Vec<String> = module.iter().chain(inside).cloned().collect();
    let (mut full, rest) = match path.first().map(String::as_str) {
        Some("crate") => (Vec::new(), &path[1..]),
        Some("self") => (here, &path[1..]),
        Some("super") => {
            let ups = path.iter().take_while(|s| *s == "super").count();
            (
                here[..here.len().saturating_sub(ups)].to_vec(),
                &path[ups..],
            )
        }
        Some(first) if inside.is_empty() && children.contains(first) => (here, path),
        _ => return None,
    };
    full.extend(rest.iter().cloned());
    (0..=full.len())
        .rev()
        .map(|k| full[..k].to_vec())
        .find(|m| files.contains_key(m))
}

/// The import graph of the library: each file and the files it names.
fn graph() -> BTreeMap<ModPath, BTreeSet<ModPath>> {
    let files = library();
    let mut edges = BTreeMap::new();
    for (module, file) in &files {
        let code = code_of(&std::fs::read_to_string(file).unwrap());
        let toks = tokens(&code);
        let children: BTreeSet<String> = toks
            .windows(3)
            .filter_map(|w| match w {
                [Token::Ident(m), Token::Ident(name), Token::Semi] if m == "mod" => {
                    Some(name.clone())
                }
                _ => None,
            })
            .collect();
        let targets: BTreeSet<ModPath> = named_paths(&toks, &children)
            .iter()
            .filter_map(|(inside, p)| resolve(&files, module, inside, p, &children))
            .filter(|t| t != module)
            .collect();
        edges.insert(module.clone(), targets);
    }
    edges
}

fn shown(m: &ModPath) -> String {
    match m.is_empty() {
        true => "lib.rs".into(),
        false => m.join("::"),
    }
}

/// The cycles of the graph, as its strongly connected components of more than one file
/// (Tarjan's algorithm).
fn cycles(edges: &BTreeMap<ModPath, BTreeSet<ModPath>>) -> Vec<Vec<ModPath>> {
    struct State<'a> {
        edges: &'a BTreeMap<ModPath, BTreeSet<ModPath>>,
        index: BTreeMap<&'a ModPath, usize>,
        low: BTreeMap<&'a ModPath, usize>,
        stack: Vec<&'a ModPath>,
        found: Vec<Vec<ModPath>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a ModPath) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        for w in s.edges.get(v).into_iter().flatten() {
            if !s.index.contains_key(w) {
                visit(s, w);
                let lw = s.low[w];
                s.low.entry(v).and_modify(|l| *l = (*l).min(lw));
            } else if s.stack.contains(&w) {
                let iw = s.index[w];
                s.low.entry(v).and_modify(|l| *l = (*l).min(iw));
            }
        }
        if s.low[v] == s.index[v] {
            let at = s.stack.iter().rposition(|x| *x == v).unwrap();
            let component: Vec<ModPath> = s.stack.drain(at..).cloned().collect();
            if component.len() > 1 {
                s.found.push(component);
            }
        }
    }
    let mut s = State {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        found: Vec::new(),
    };
    for v in edges.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.found
}

#[test]
fn no_two_files_import_each_other_through_any_chain() {
    let edges = graph();
    let found = cycles(&edges);
    let text: Vec<String> = found
        .iter()
        .map(|c| {
            let inside: BTreeSet<&ModPath> = c.iter().collect();
            let arrows: Vec<String> = c
                .iter()
                .flat_map(|m| {
                    edges[m]
                        .iter()
                        .filter(|t| inside.contains(t))
                        .map(move |t| format!("{} -> {}", shown(m), shown(t)))
                })
                .collect();
            arrows.join(", ")
        })
        .collect();
    assert!(found.is_empty(), "import cycles: {}", text.join("; "));
}

#[test]
fn the_graph_sees_every_kind_of_import() {
    let code = code_of(
        "mod child;\nuse crate::{a::b, c};\nuse super::d as e;\n// crate::comment\n\
         fn f() { let s = \"crate::string\"; child::g(); crate::h::i(); }\n\
         mod tests { use super::*; }\n",
    );
    let children = BTreeSet::from(["child".to_string()]);
    let paths: Vec<Vec<String>> = named_paths(&tokens(&code), &children)
        .into_iter()
        .map(|(_, p)| p)
        .collect();
    let words = |s: &str| s.split("::").map(String::from).collect::<Vec<_>>();
    for p in [
        "crate::a::b",
        "crate::c",
        "super::d",
        "child::g",
        "crate::h::i",
        "super",
    ] {
        assert!(paths.contains(&words(p)), "{p} not seen in {paths:?}");
    }
    assert!(!paths.iter().any(|p| p.contains(&"comment".to_string())));
    assert!(!paths.iter().any(|p| p.contains(&"string".to_string())));
    let edges = BTreeMap::from([
        (
            vec!["a".to_string()],
            BTreeSet::from([vec!["b".to_string()]]),
        ),
        (
            vec!["b".to_string()],
            BTreeSet::from([vec!["a".to_string()]]),
        ),
    ]);
    assert_eq!(cycles(&edges).len(), 1, "a two-file circle is a cycle");
}

#[test]
fn each_module_imports_only_what_the_architecture_allows() {
    let edges = graph();
    for (from, targets) in &edges {
        let Some(top) = from.first() else { continue };
        let allowed = LAYERS
            .iter()
            .find(|(m, _)| m == top)
            .unwrap_or_else(|| panic!("src/{top} has no layer in docs/architecture.md"))
            .1;
        for t in targets {
            let Some(used) = t.first() else { continue };
            assert!(
                used == top || allowed.contains(&used.as_str()),
                "src/{} imports crate::{}, which docs/architecture.md does not allow",
                shown(from),
                shown(t)
            );
        }
    }
}

/// Every file of `src/` whose module path starts with one of `tops`, as code.
fn code_under(tops: &[&str]) -> Vec<(String, String)> {
    library()
        .into_iter()
        .filter(|(m, _)| m.first().is_some_and(|t| tops.contains(&t.as_str())))
        .map(|(m, f)| (shown(&m), code_of(&std::fs::read_to_string(f).unwrap())))
        .collect()
}

/// Whether `code` names crate `ext` (`use ext::`, ` ext::`, `&ext::`, `<ext::`, `(ext::`).
fn names_crate(code: &str, ext: &str) -> bool {
    tokens(code).windows(3).any(|w| {
        matches!(w, [prev, Token::Ident(e), Token::PathSep]
            if e == ext && *prev != Token::PathSep)
    })
}

#[test]
fn the_core_and_the_data_layers_use_no_front_end_crate() {
    let layers = [
        "sim", "scene", "report", "limits", "format", "export", "jobs",
    ];
    for (m, code) in code_under(&layers) {
        for ext in FRONT_END {
            assert!(!names_crate(&code, ext), "src/{m} uses {ext}");
        }
    }
}

#[test]
fn only_the_command_line_knows_clap() {
    for (m, code) in library()
        .into_iter()
        .filter(|(m, _)| m.first().is_none_or(|t| t != "cli"))
    {
        let code = code_of(&std::fs::read_to_string(code).unwrap());
        assert!(!names_crate(&code, "clap"), "src/{} uses clap", shown(&m));
    }
}

#[test]
fn the_python_package_calls_the_library_not_the_command_line() {
    let mut files = Vec::new();
    rust_files(&common::root().join("python/src"), &mut files);
    assert!(!files.is_empty());
    for f in files {
        let code = code_of(&std::fs::read_to_string(&f).unwrap());
        let toks = tokens(&code);
        let reaches_cli = toks.windows(3).any(|w| {
            matches!(w, [Token::Ident(p), Token::PathSep, Token::Ident(c)]
                if p == "pivot" && c == "cli")
        });
        assert!(!reaches_cli, "{} imports pivot::cli", f.display());
    }
}

#[test]
fn every_module_of_the_library_has_a_layer() {
    for m in library().keys() {
        if let Some(top) = m.first() {
            assert!(
                LAYERS.iter().any(|(n, _)| n == top),
                "src/{top} is in neither docs/architecture.md nor this test"
            );
        }
    }
}

#[test]
fn the_root_of_src_holds_only_lib_and_main() {
    for e in std::fs::read_dir(src()).unwrap() {
        let p = e.unwrap().path();
        if p.is_file() {
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            assert!(
                name == "lib.rs" || name == "main.rs",
                "src/{name}: a module lives in a folder of its own"
            );
        }
    }
}

#[test]
fn no_file_of_src_is_over_800_lines_and_one_module_style_holds() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    for f in &files {
        let lines = std::fs::read_to_string(f).unwrap().lines().count();
        assert!(lines <= 800, "{}: {lines} lines", f.display());
        let sibling_dir = f.with_extension("");
        let is_mod = f.file_name().is_some_and(|n| n == "mod.rs");
        assert!(
            is_mod || !sibling_dir.is_dir(),
            "{} beside {}/: write {}/mod.rs",
            f.display(),
            sibling_dir.display(),
            sibling_dir.display()
        );
    }
}
