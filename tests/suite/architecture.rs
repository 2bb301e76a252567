//! The code's shape, held as tests: no import circle between the files of `src/`, every
//! layer using only the layers below it (`mujoco` < `world` < `sim` < `robust` < `planner`
//! < `closed` < `app` < the CLI), no function over 100 lines, loops nested at most 3 deep.
//!
//! The imports are read as text (`use` items and inline `crate::` / `super::` paths), with
//! a module's `pub use` re-exports followed to the file that defines the name, so that a
//! parent re-exporting its children is not a circle but a child using what its parent
//! defines, while the parent uses the child, is.
use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// The layers, lowest first.
const LAYERS: [&str; 7] = [
    "mujoco", "world", "sim", "robust", "planner", "closed", "app",
];
const MAX_FN_LINES: usize = 100;
const MAX_LOOP_DEPTH: usize = 3;

/// One source file: its module path and its code with comments and strings blanked.
struct Source {
    path: PathBuf,
    module: Vec<String>,
    code: String,
}

fn sources() -> Vec<Source> {
    let mut files = Vec::new();
    walk(Path::new("src"), &mut files);
    files.sort();
    files
        .into_iter()
        .map(|path| {
            let rel = path.strip_prefix("src").unwrap().with_extension("");
            let mut module: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            if matches!(module.last().map(String::as_str), Some("mod" | "lib")) {
                module.pop();
            }
            let code = without_test_modules(&strip(&fs::read_to_string(&path).unwrap()));
            Source { path, module, code }
        })
        .collect()
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            walk(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code with comments, string and char literals replaced by spaces (line breaks kept),
/// so braces and paths inside them are not read.
fn strip(s: &str) -> String {
    let b: Vec<char> = s.chars().collect();
    let mut out = String::with_capacity(s.len());
    let mut i = 0;
    let blank = |c: char| if c == '\n' { '\n' } else { ' ' };
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            while i < b.len() && !(b[i] == '*' && b.get(i + 1) == Some(&'/')) {
                out.push(blank(b[i]));
                i += 1;
            }
            out.push_str("  ");
            i += 2;
        } else if c == 'r'
            && (next == Some('"') || next == Some('#'))
            && !ident(b.get(i.wrapping_sub(1)))
        {
            // Raw string: r"..." or r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= b.len() {
                    break;
                }
                if b[j] == '"' && (0..hashes).all(|k| b.get(j + 1 + k) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            for &ch in &b[i..j.min(b.len())] {
                out.push(blank(ch));
            }
            i = j;
        } else if c == '"' {
            out.push(' ');
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < b.len() {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c == '\'' && char_literal(&b, i) {
            let end = b[i + 1..].iter().position(|&x| x == '\'').unwrap() + i + 1;
            let end = if b[i + 1] == '\\' && b[i + 2] == '\'' {
                i + 3
            } else {
                end
            };
            for _ in i..=end {
                out.push(' ');
            }
            i = end + 1;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// The code without its `#[cfg(test)] mod ... { }` blocks (blanked, line breaks kept):
/// unit tests are not part of the structure, and their `super::` is their own file.
fn without_test_modules(code: &str) -> String {
    let mut out = code.to_string();
    let mut from = 0;
    while let Some(k) = out[from..].find("#[cfg(test)]") {
        let at = from + k;
        let after = out[at + 12..].trim_start();
        if !(after.starts_with("mod ") || after.starts_with("pub mod ")) {
            from = at + 12;
            continue;
        }
        let Some(open) = out[at..].find('{').map(|o| at + o) else {
            break;
        };
        let mut depth = 0;
        let mut end = out.len();
        for (i, c) in out[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + i + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        let blank: String = out[at..end]
            .chars()
            .map(|c| if c == '\n' { '\n' } else { ' ' })
            .collect();
        out.replace_range(at..end, &blank);
        from = end;
    }
    out
}

fn ident(c: Option<&char>) -> bool {
    c.is_some_and(|c| c.is_alphanumeric() || *c == '_')
}

/// A `'` opening a char literal (not a lifetime): `'x'`, `'\n'`, `'\''`, `'\u{..}'`.
fn char_literal(b: &[char], i: usize) -> bool {
    matches!(
        (b.get(i + 1), b.get(i + 2)),
        (Some('\\'), _) | (Some(_), Some('\''))
    )
}

/// Paths a file names: every `crate::a::b`, `super::a` (made absolute), and each leaf of a
/// `use` tree. `pub use` items of a file's own children are re-exports, returned apart.
struct Refs {
    uses: Vec<Vec<String>>,
    reexports: BTreeMap<String, Vec<String>>,
}

fn refs(src: &Source, krate: &str) -> Refs {
    let mut uses = Vec::new();
    let mut reexports = BTreeMap::new();
    let code = &src.code;
    // `use` items, whole (they may span lines and nest braces).
    let mut rest = code.as_str();
    let mut spans = Vec::new();
    while let Some(k) = find_word(rest, "use") {
        let start = code.len() - rest.len() + k;
        let end = code[start..].find(';').map_or(code.len(), |e| start + e);
        let public = code[..start].trim_end().ends_with("pub")
            || code[..start].trim_end().ends_with(')') && code[..start].contains("pub(");
        spans.push((start, end, public));
        rest = &code[end.min(code.len())..];
    }
    for &(start, end, public) in &spans {
        let tree = code[start + 3..end].replace(char::is_whitespace, "");
        for leaf in expand(&tree) {
            let Some(abs) = absolute(&leaf, &src.module, krate) else {
                continue;
            };
            let own_child = abs.len() > src.module.len() && abs.starts_with(&src.module);
            if public && own_child {
                let name = leaf.last().unwrap().clone();
                reexports.insert(name, abs);
            } else {
                uses.push(abs);
            }
        }
    }
    // Inline paths outside `use` items.
    let mut outside = String::new();
    let mut at = 0;
    for &(start, end, _) in &spans {
        outside.push_str(&code[at..start]);
        at = end.min(code.len());
    }
    outside.push_str(&code[at..]);
    for head in [krate, "super", "$crate"] {
        let mut rest = outside.as_str();
        let pat = format!("{head}::");
        while let Some(k) = rest.find(&pat) {
            let before = outside.len() - rest.len() + k;
            let boundary = before == 0 || !ident(outside[..before].chars().last().as_ref());
            let tail = &rest[k..];
            let len = tail
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':' || c == '$'))
                .unwrap_or(tail.len());
            if boundary {
                let segs: Vec<String> = tail[..len]
                    .split("::")
                    .filter(|s| !s.is_empty())
                    .map(str::to_string)
                    .collect();
                if let Some(abs) = absolute(&segs, &src.module, krate) {
                    uses.push(abs);
                }
            }
            rest = &tail[len.max(1)..];
        }
    }
    Refs { uses, reexports }
}

fn find_word(s: &str, w: &str) -> Option<usize> {
    let mut from = 0;
    while let Some(k) = s[from..].find(w) {
        let i = from + k;
        let before = s[..i].chars().last();
        let after = s[i + w.len()..].chars().next();
        if !ident(before.as_ref()) && after.is_some_and(char::is_whitespace) {
            return Some(i);
        }
        from = i + w.len();
    }
    None
}

/// The leaves of a `use` tree without spaces: `a::{b,c::{d,e}}` -> a::b, a::c::d, a::c::e.
fn expand(tree: &str) -> Vec<Vec<String>> {
    let Some(open) = tree.find('{') else {
        let t = tree.split(" as ").next().unwrap_or(tree);
        let t = t.split("as").next().unwrap_or(t);
        return vec![t
            .split("::")
            .filter(|s| !s.is_empty())
            .map(str::to_string)
            .collect()];
    };
    let prefix: Vec<String> = tree[..open]
        .split("::")
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect();
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    let mut out = Vec::new();
    for p in parts.into_iter().filter(|p| !p.is_empty()) {
        for leaf in expand(p) {
            let mut v = prefix.clone();
            if leaf.first().map(String::as_str) == Some("self") {
                v.extend(leaf.into_iter().skip(1));
            } else {
                v.extend(leaf);
            }
            out.push(v);
        }
    }
    out
}

/// A path made absolute in the crate (None: another crate's, or std's).
fn absolute(segs: &[String], module: &[String], krate: &str) -> Option<Vec<String>> {
    let first = segs.first()?;
    if first == krate || first == "$crate" {
        return Some(segs[1..].to_vec());
    }
    if first == "super" {
        let mut base = module.to_vec();
        let mut i = 0;
        while segs.get(i).map(String::as_str) == Some("super") {
            base.pop();
            i += 1;
        }
        base.extend_from_slice(&segs[i..]);
        return Some(base);
    }
    if first == "self" {
        let mut base = module.to_vec();
        base.extend_from_slice(&segs[1..]);
        return Some(base);
    }
    // A path starting at a child module of this file (`use rrt::Tree` in planner/mod.rs).
    None
}

/// The file-level import graph: module -> modules it uses, re-exports followed.
fn graph() -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let srcs = sources();
    let modules: BTreeSet<Vec<String>> = srcs.iter().map(|s| s.module.clone()).collect();
    let mut all = Vec::new();
    for s in &srcs {
        let main = s.path.ends_with("main.rs");
        let mut r = refs(s, if main { "contact_rrt" } else { "crate" });
        // A child module named at the start of a path in a mod.rs (`use rrt::Tree`).
        for child in modules
            .iter()
            .filter(|m| m.len() == s.module.len() + 1 && m.starts_with(&s.module))
        {
            let name = child.last().unwrap();
            let pat = format!("{name}::");
            for line in s.code.lines() {
                let t = line.trim_start();
                let t = t.strip_prefix("pub ").unwrap_or(t);
                if t.starts_with(&format!("use {pat}")) {
                    let tree = t[4..]
                        .trim_end_matches(';')
                        .replace(char::is_whitespace, "");
                    for leaf in expand(&tree) {
                        let mut abs = s.module.clone();
                        abs.extend(leaf);
                        if line.trim_start().starts_with("pub ") {
                            r.reexports.insert(abs.last().unwrap().clone(), abs);
                        } else {
                            r.uses.push(abs);
                        }
                    }
                }
            }
        }
        let module = if main {
            vec!["main".to_string()]
        } else {
            s.module.clone()
        };
        all.push((module, r));
    }
    let reexports: BTreeMap<Vec<String>, BTreeMap<String, Vec<String>>> = all
        .iter()
        .map(|(m, r)| (m.clone(), r.reexports.clone()))
        .collect();
    // The file defining `path`: the longest module prefix, following re-exports.
    let resolve = |path: &[String]| -> Option<Vec<String>> {
        let mut path = path.to_vec();
        for _ in 0..8 {
            let m = (0..=path.len())
                .rev()
                .map(|n| path[..n].to_vec())
                .find(|p| modules.contains(p))?;
            match path
                .get(m.len())
                .and_then(|name| reexports.get(&m)?.get(name))
            {
                Some(target) if *target != path => {
                    let mut t = target.clone();
                    t.extend_from_slice(&path[m.len() + 1..]);
                    path = t;
                }
                _ => return Some(m),
            }
        }
        None
    };
    let mut g: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (m, r) in &all {
        let entry = g.entry(m.clone()).or_default();
        for u in &r.uses {
            if let Some(target) = resolve(u) {
                if target != *m && !target.is_empty() {
                    entry.insert(target);
                }
            }
        }
    }
    g
}

fn name(m: &[String]) -> String {
    if m.is_empty() {
        "crate".into()
    } else {
        m.join("::")
    }
}

#[test]
fn the_files_of_src_import_one_another_without_a_circle() {
    let g = graph();
    assert!(g.len() > 40, "read only {} modules", g.len());
    // Depth-first search for a back edge; report the circle it closes.
    let mut state: BTreeMap<&Vec<String>, u8> = BTreeMap::new();
    let mut stack: Vec<&Vec<String>> = Vec::new();
    let mut circles = Vec::new();
    fn visit<'g>(
        n: &'g Vec<String>,
        g: &'g BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<&'g Vec<String>, u8>,
        stack: &mut Vec<&'g Vec<String>>,
        circles: &mut Vec<String>,
    ) {
        state.insert(n, 1);
        stack.push(n);
        for m in g.get(n).into_iter().flatten() {
            match state.get(m).copied().unwrap_or(0) {
                0 => visit(m, g, state, stack, circles),
                1 => {
                    let at = stack.iter().position(|x| *x == m).unwrap();
                    let names: Vec<String> = stack[at..].iter().map(|x| name(x)).collect();
                    circles.push(format!("{} -> {}", names.join(" -> "), name(m)));
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n, 2);
    }
    for n in g.keys() {
        if state.get(n).copied().unwrap_or(0) == 0 {
            visit(n, &g, &mut state, &mut stack, &mut circles);
        }
    }
    assert!(
        circles.is_empty(),
        "import circles:\n{}",
        circles.join("\n")
    );
}

#[test]
fn each_layer_uses_only_the_layers_below_it() {
    let rank = |m: &[String]| -> usize {
        match m.first().map(String::as_str) {
            Some("main") => LAYERS.len(),
            Some(top) => LAYERS
                .iter()
                .position(|l| *l == top)
                .unwrap_or_else(|| panic!("src/{top} belongs to no layer of {LAYERS:?}")),
            None => LAYERS.len(),
        }
    };
    let mut wrong = Vec::new();
    for (m, uses) in graph() {
        if m.is_empty() {
            continue; // lib.rs declares and re-exports the layers
        }
        for u in uses {
            if rank(&u) > rank(&m) {
                wrong.push(format!("{} uses {}", name(&m), name(&u)));
            }
        }
    }
    assert!(wrong.is_empty(), "upward imports:\n{}", wrong.join("\n"));
}

#[test]
fn the_circle_check_sees_a_circle() {
    // The reader itself: a child using its parent's item while the parent uses the child.
    let parent = Source {
        path: "src/x/mod.rs".into(),
        module: vec!["x".into()],
        code: strip("mod a;\nuse a::Thing;\npub fn helper() {}\n"),
    };
    let child = Source {
        path: "src/x/a.rs".into(),
        module: vec!["x".into(), "a".into()],
        code: strip(
            "use super::helper; // super::nothing\npub struct Thing;\nfn f() { crate::y::z(); }\n",
        ),
    };
    let r = refs(&child, "crate");
    assert!(r
        .uses
        .contains(&vec!["x".to_string(), "helper".to_string()]));
    assert!(r.uses.contains(&vec!["y".to_string(), "z".to_string()]));
    assert!(!r
        .uses
        .iter()
        .any(|u| u.last().map(String::as_str) == Some("nothing")));
    let p = refs(&parent, "crate");
    assert!(p.reexports.is_empty());
    assert_eq!(
        expand("a::{b,c::{d,self}}"),
        vec![
            vec!["a".to_string(), "b".into()],
            vec!["a".to_string(), "c".into(), "d".into()],
            vec!["a".to_string(), "c".into()],
        ]
    );
}

/// Every function's length in lines and deepest loop nesting, from the blanked code.
fn functions(src: &Source) -> Vec<(String, usize, usize, usize)> {
    let lines: Vec<&str> = src.code.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let Some(k) = find_word(line, "fn") else {
            continue;
        };
        let name: String = line[k + 3..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        if name.is_empty() {
            continue;
        }
        // From the line of `fn` to the brace closing its body (none: a declaration).
        let (mut depth, mut opened, mut end) = (0i32, false, None);
        let mut loops: Vec<i32> = Vec::new();
        let mut deepest = 0;
        let mut pending_loops = 0;
        'body: for (j, l) in lines.iter().enumerate().skip(i) {
            let l = if j == i { &l[k..] } else { l };
            let words = l.split(|c: char| !(c.is_alphanumeric() || c == '_'));
            if opened {
                pending_loops += words
                    .filter(|w| matches!(*w, "for" | "while" | "loop"))
                    .count();
            }
            for c in l.chars() {
                match c {
                    '{' => {
                        depth += 1;
                        opened = true;
                        if pending_loops > 0 {
                            loops.push(depth);
                            deepest = deepest.max(loops.len());
                            pending_loops -= 1;
                        }
                    }
                    '}' => {
                        if loops.last() == Some(&depth) {
                            loops.pop();
                        }
                        depth -= 1;
                        if opened && depth == 0 {
                            end = Some(j);
                            break 'body;
                        }
                    }
                    ';' if !opened => break 'body,
                    _ => {}
                }
            }
        }
        if let Some(end) = end {
            out.push((name, i + 1, end - i + 1, deepest));
        }
    }
    out
}

#[test]
fn no_function_in_src_is_over_100_lines_or_nests_loops_over_3_deep() {
    let mut long = Vec::new();
    let mut all = Vec::new();
    for s in sources() {
        for (f, line, n, loops) in functions(&s) {
            let at = format!("{}:{line} {f}", s.path.display());
            if n > MAX_FN_LINES {
                long.push(format!("{at}: {n} lines"));
            }
            if loops > MAX_LOOP_DEPTH {
                long.push(format!("{at}: loops {loops} deep"));
            }
            all.push((n, at));
        }
    }
    assert!(all.len() > 500, "read only {} functions", all.len());
    all.sort();
    let longest: Vec<String> = all
        .iter()
        .rev()
        .take(5)
        .map(|(n, at)| format!("{at}: {n}"))
        .collect();
    println!("the five longest functions:\n{}", longest.join("\n"));
    assert!(long.is_empty(), "split these:\n{}", long.join("\n"));
}

#[test]
fn the_function_reader_counts_lines_and_loops() {
    let s = Source {
        path: "x.rs".into(),
        module: vec![],
        code: strip(
            "fn a() {\n    for i in 0..3 {\n        while x { loop { for j in y { let s = \"}\"; } } }\n    }\n}\nfn decl();\nfn b() { }\n",
        ),
    };
    let f = functions(&s);
    assert_eq!(f.len(), 2, "{f:?}");
    assert_eq!((f[0].0.as_str(), f[0].2, f[0].3), ("a", 5, 4));
    assert_eq!((f[1].0.as_str(), f[1].2, f[1].3), ("b", 1, 0));
}
