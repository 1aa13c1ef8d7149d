//! The module layers of the agents crate, as lib.rs's table lists them (and, for the env crate and the
//! bindings, no import cycle either): no import cycle between
//! modules, and no module uses one in a layer above it. A module is a file or folder under `src/` (`sac/loss.rs`
//! belongs to `sac`); a use is any `crate::<module>` path in code (comments are skipped).

use std::collections::BTreeMap;
use std::path::Path;

/// The layers of lib.rs's table, bottom (0) to top: module → layer. The table is the one place that
/// says which module sits where; `lib` itself is above every layer.
fn layers(lib_rs: &str) -> BTreeMap<String, usize> {
    let rows = lib_rs.lines().filter_map(|l| l.strip_prefix("//! |")).skip(2); // the header and its rule
    let mut out = BTreeMap::new();
    for (layer, row) in rows.enumerate() {
        let modules = row.split('|').nth(1).expect("a module column");
        for m in modules.split(',') {
            out.insert(m.trim().trim_matches('`').to_string(), layer);
        }
    }
    out.insert("lib".to_string(), usize::MAX);
    out
}

type Graph = BTreeMap<String, Vec<String>>;

/// The `crate::<name>` paths of one source text, comments removed.
fn uses(text: &str) -> Vec<String> {
    let mut out = vec![];
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            let after = &rest[i + "crate::".len()..];
            // `$crate::` in macros and `rapierworld_agents::` are not module paths of this crate
            let preceded = rest[..i].chars().last().is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$');
            if !preceded {
                out.extend(leading_names(after));
            }
            rest = after;
        }
    }
    out
}

/// The first path segment after `crate::`: one name, or each item of a `{a, b::c}` group.
fn leading_names(after: &str) -> Vec<String> {
    let ident = |s: &str| -> String { s.trim_start().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect() };
    let Some(group) = after.strip_prefix('{') else {
        return vec![ident(after)].into_iter().filter(|n| !n.is_empty()).collect();
    };
    let (mut depth, mut items, mut start) = (0usize, vec![], 0usize);
    for (i, c) in group.char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => {
                items.push(&group[start..i]);
                break;
            }
            '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(&group[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    items.into_iter().map(ident).filter(|n| !n.is_empty()).collect()
}

/// Module → the modules it uses, from the files under `src` (bin/ is the CLI, above the crate).
fn graph(src: &Path) -> Graph {
    fn walk(dir: &Path, module: Option<&str>, g: &mut Graph) {
        for e in std::fs::read_dir(dir).expect("readable src").flatten() {
            let p = e.path();
            let name = p.file_stem().and_then(|s| s.to_str()).expect("utf-8 names").to_string();
            if p.is_dir() {
                if module.is_none() && name == "bin" {
                    continue;
                }
                walk(&p, Some(module.unwrap_or(&name)), g);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let m = module.unwrap_or(&name).to_string();
                let text = std::fs::read_to_string(&p).expect("readable source");
                let deps = g.entry(m.clone()).or_default();
                for u in uses(&text) {
                    if u != m && !deps.contains(&u) {
                        deps.push(u);
                    }
                }
            }
        }
    }
    let mut g = Graph::new();
    walk(src, None, &mut g);
    g
}

/// One import cycle of `g` (as the path m₀ → … → m₀), if any.
fn find_cycle(g: &Graph) -> Option<Vec<String>> {
    fn visit(m: &str, g: &Graph, stack: &mut Vec<String>, done: &mut Vec<String>) -> Option<Vec<String>> {
        if let Some(i) = stack.iter().position(|s| s == m) {
            let mut cycle = stack[i..].to_vec();
            cycle.push(m.to_string());
            return Some(cycle);
        }
        if done.iter().any(|d| d == m) {
            return None;
        }
        stack.push(m.to_string());
        for d in g.get(m).into_iter().flatten() {
            if let Some(c) = visit(d, g, stack, done) {
                return Some(c);
            }
        }
        stack.pop();
        done.push(m.to_string());
        None
    }
    let mut done = vec![];
    g.keys().find_map(|m| visit(m, g, &mut vec![], &mut done))
}

#[test]
fn the_detector_finds_cycles_and_ignores_comments() {
    let g: Graph = [("a", vec!["b"]), ("b", vec!["c"]), ("c", vec!["a"]), ("d", vec!["a"])]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v.into_iter().map(String::from).collect()))
        .collect();
    assert_eq!(find_cycle(&g), Some(["a", "b", "c", "a"].map(String::from).to_vec()));
    let acyclic: Graph = [("a".to_string(), vec!["b".to_string()]), ("b".to_string(), vec![])].into_iter().collect();
    assert_eq!(find_cycle(&acyclic), None);
    let text = "use crate::sac::Learner;\n// crate::hasac is mentioned only here\nlet x = $crate::nn::f(); use crate::{nn::{A, B}, runner};";
    assert_eq!(uses(text), ["sac", "nn", "runner"].map(String::from).to_vec());
}

#[test]
fn agents_modules_have_no_import_cycle_and_respect_the_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let g = graph(&src);
    assert!(g.len() >= 10, "found only {:?}", g.keys());
    let table = layers(&std::fs::read_to_string(src.join("lib.rs")).expect("lib.rs"));
    assert!(table.len() >= 13 && table["nn"] == 0 && table["train"] == 6, "lib.rs's layer table: {table:?}");
    if let Some(cycle) = find_cycle(&g) {
        panic!("import cycle between agents modules: {}", cycle.join(" -> "));
    }
    let layer = |m: &str| table.get(m).copied();
    for (m, deps) in &g {
        let lm = layer(m).unwrap_or_else(|| panic!("module '{m}' is in no layer: add it to lib.rs's table"));
        for d in deps {
            let ld = layer(d).unwrap_or_else(|| panic!("'{m}' uses '{d}', which is in no layer"));
            assert!(ld <= lm, "'{m}' (layer {lm}) uses '{d}' (layer {ld}), a layer above it");
        }
    }
}

#[test]
fn the_env_crate_and_the_bindings_have_no_import_cycle_either() {
    // the other two crates have no layer table, but the same rule: no module uses one that uses it back
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("the workspace");
    for krate in ["env", "bindings"] {
        let g = graph(&root.join(krate).join("src"));
        assert!(g.len() >= 5, "{krate}: found only {:?}", g.keys());
        if let Some(cycle) = find_cycle(&g) {
            panic!("import cycle between {krate} modules: {}", cycle.join(" -> "));
        }
    }
}
