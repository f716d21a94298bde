//! The architecture rules of ARCHITECTURE.md, checked on `cargo metadata`, so that a dependency
//! against them fails the build instead of waiting for a reviewer to notice:
//! - no robot-side crate links a world-side one (what the real robot cannot know stays out of its
//!   code), not even through a library;
//! - no library depends on a node crate or a test program;
//! - a node crate depends on another only for the pairs ARCHITECTURE.md lists;
//! - nothing depends on the root package, every crate sits in a folder of a known kind, and a node
//!   crate is named after its folder;
//! - no two source files of a crate import each other, directly or in a loop (a loop means neither
//!   file can be read, changed or moved without the other).

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::path::{Path, PathBuf};
use std::process::Command;

/// What a crate is, read from its folder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Library,
    RobotNode,
    WorldNode,
    OtherNode,
    TestProgram,
    Binary,
}

/// A workspace crate and its dependencies on other workspace crates.
#[derive(Debug)]
struct Package {
    name: String,
    /// The manifest's folder relative to the workspace root, `/`-separated; `""` for the root.
    folder: String,
    deps: Vec<Dep>,
}

#[derive(Debug)]
struct Dep {
    name: String,
    /// Dev-dependencies reach only tests and benches, never a shipped program.
    dev: bool,
}

/// `None` for a folder of no known kind: a new kind of folder must be added here, with its rules.
fn kind(folder: &str) -> Option<Kind> {
    let parts: Vec<&str> = folder.split('/').collect();
    match parts.as_slice() {
        [""] => Some(Kind::Binary),
        ["schemas"] | ["libraries", _] => Some(Kind::Library),
        ["nodes", "robot", _] => Some(Kind::RobotNode),
        ["nodes", "world", _] => Some(Kind::WorldNode),
        ["nodes", "view" | "tools", _] => Some(Kind::OtherNode),
        ["tests", "nodes", _] => Some(Kind::TestProgram),
        _ => None,
    }
}

fn is_node(folder: &str) -> bool {
    matches!(kind(folder), Some(Kind::RobotNode | Kind::WorldNode | Kind::OtherNode | Kind::TestProgram))
}

/// The simulator library is the simulated world itself, so it counts as world-side too.
fn is_world_side(folder: &str) -> bool {
    kind(folder) == Some(Kind::WorldNode) || folder == "libraries/sim"
}

/// The workspace as `cargo metadata` describes it.
fn workspace() -> Vec<Package> {
    packages(&metadata())
}

fn metadata() -> Value {
    let output = Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run cargo metadata");
    assert!(output.status.success(), "cargo metadata: {}", String::from_utf8_lossy(&output.stderr));
    serde_json::from_slice(&output.stdout).expect("cargo metadata prints JSON")
}

/// The packages of `cargo metadata --no-deps` output, with only their dependencies on each other.
fn packages(metadata: &Value) -> Vec<Package> {
    let root = Path::new(metadata["workspace_root"].as_str().expect("workspace_root"));
    let mut packages: Vec<Package> =
        metadata["packages"].as_array().expect("packages").iter().map(|p| package(p, root)).collect();
    let names: BTreeSet<String> = packages.iter().map(|p| p.name.clone()).collect();
    for package in &mut packages {
        package.deps.retain(|dep| names.contains(&dep.name));
    }
    packages
}

fn package(package: &Value, root: &Path) -> Package {
    let manifest = Path::new(package["manifest_path"].as_str().expect("manifest_path"));
    let folder = manifest.parent().and_then(|dir| dir.strip_prefix(root).ok()).expect("inside the workspace");
    let deps = package["dependencies"].as_array().expect("dependencies").iter().map(|dep| Dep {
        // `name` is the package's own name even where the dependency renames it.
        name: dep["name"].as_str().expect("dependency name").to_string(),
        dev: dep["kind"].as_str() == Some("dev"),
    });
    Package {
        name: package["name"].as_str().expect("name").to_string(),
        folder: folder.to_string_lossy().into_owned(),
        deps: deps.collect(),
    }
}

/// Each crate `from` links (normal and build dependencies, transitively), with the chain that
/// reaches it, breadth first so that the chain is a shortest one.
fn linked(index: &BTreeMap<&str, &Package>, from: &str) -> Vec<Vec<String>> {
    let mut chains = vec![vec![from.to_string()]];
    let mut seen = BTreeSet::from([from.to_string()]);
    let mut next = 0;
    while let Some(chain) = chains.get(next).cloned() {
        next += 1;
        let deps = index.get(chain[chain.len() - 1].as_str()).map_or(&[][..], |p| &p.deps[..]);
        for dep in deps.iter().filter(|dep| !dep.dev && seen.insert(dep.name.clone())) {
            chains.push([&chain[..], std::slice::from_ref(&dep.name)].concat());
        }
    }
    chains
}

fn robot_links_world(packages: &[Package]) -> Vec<String> {
    let index: BTreeMap<&str, &Package> = packages.iter().map(|p| (p.name.as_str(), p)).collect();
    let mut found = Vec::new();
    for robot in packages.iter().filter(|p| kind(&p.folder) == Some(Kind::RobotNode)) {
        for chain in linked(&index, &robot.name) {
            let Some(reached) = index.get(chain[chain.len() - 1].as_str()) else { continue };
            if is_world_side(&reached.folder) {
                let path = chain.join(" -> ");
                found.push(format!("robot-side {} links world-side {}: {path}", robot.name, reached.name));
            }
        }
    }
    found
}

/// Each dependency of `packages` (dev ones too when `with_dev`) as (from, to).
fn edges(packages: &[Package], with_dev: bool) -> Vec<(&Package, &Package)> {
    let index: BTreeMap<&str, &Package> = packages.iter().map(|p| (p.name.as_str(), p)).collect();
    let deps = packages.iter().flat_map(|from| from.deps.iter().map(move |dep| (from, dep)));
    let deps = deps.filter(|(_, dep)| with_dev || !dep.dev);
    deps.filter_map(|(from, dep)| Some((from, *index.get(dep.name.as_str())?))).collect()
}

/// Crates other than the simulator's own side (world-side crates and the command line) that
/// depend on the simulator: whoever can see it can see the world's ground truth.
fn sees_simulator(packages: &[Package]) -> Vec<String> {
    edges(packages, false)
        .into_iter()
        .filter(|(from, to)| {
            is_world_side(&to.folder) && !is_world_side(&from.folder) && !from.folder.is_empty()
        })
        .map(|(from, to)| format!("{} ({}) depends on world-side {}", from.name, from.folder, to.name))
        .collect()
}

fn library_on_node(packages: &[Package]) -> Vec<String> {
    edges(packages, false)
        .into_iter()
        .filter(|(from, to)| kind(&from.folder) == Some(Kind::Library) && is_node(&to.folder))
        .map(|(from, to)| format!("library {} depends on node crate {} ({})", from.name, to.name, to.folder))
        .collect()
}

/// The node-to-node dependencies not in `allowed`, and the allowed pairs that are no longer
/// dependencies (so that the list in ARCHITECTURE.md stays true).
fn unlisted_node_pairs(packages: &[Package], allowed: &BTreeSet<(String, String)>) -> Vec<String> {
    let pairs: BTreeSet<(String, String)> = edges(packages, true)
        .into_iter()
        .filter(|(from, to)| is_node(&from.folder) && is_node(&to.folder))
        .map(|(from, to)| (from.name.clone(), to.name.clone()))
        .collect();
    let unlisted = pairs.difference(allowed).map(|(a, b)| format!("{a} -> {b} is not an allowed pair"));
    let stale = allowed.difference(&pairs).map(|(a, b)| format!("{a} -> {b} is listed but not a dependency"));
    unlisted.chain(stale).collect()
}

fn on_root(packages: &[Package]) -> Vec<String> {
    edges(packages, true)
        .into_iter()
        .filter(|(_, to)| kind(&to.folder) == Some(Kind::Binary))
        .map(|(from, to)| format!("{} depends on the root package {}", from.name, to.name))
        .collect()
}

fn unknown_folders(packages: &[Package]) -> Vec<String> {
    let unknown = packages.iter().filter(|p| kind(&p.folder).is_none());
    unknown.map(|p| format!("{} is in {}/, a folder of no known kind", p.name, p.folder)).collect()
}

/// A reader guesses the crate from the folder: `nodes/robot/marker_detector/` is
/// `graspflow-marker-detector`; the test programs of `tests/nodes/` follow the same rule.
fn misnamed(packages: &[Package]) -> Vec<String> {
    let nodes = packages.iter().filter(|p| is_node(&p.folder));
    let wrong = nodes.filter_map(|p| {
        let program = p.folder.rsplit('/').next()?;
        let expected = format!("graspflow-{}", program.replace('_', "-"));
        (p.name != expected).then(|| format!("{} in {}/ should be named {expected}", p.name, p.folder))
    });
    wrong.collect()
}

/// The pairs of the fenced `text` block under `## Node crates that may depend on another`.
fn allowed_pairs(architecture: &str) -> Result<BTreeSet<(String, String)>, String> {
    const HEADING: &str = "## Node crates that may depend on another";
    // A newline first, so that the heading is found on the first line too.
    let text = format!("\n{architecture}");
    let section = text.split_once(&format!("\n{HEADING}\n")).ok_or(format!("no `{HEADING}`"))?.1;
    let section = section.split("\n## ").next().unwrap_or("");
    let block = section.split_once("```text\n").ok_or(format!("no ```text block under `{HEADING}`"))?.1;
    let block = block.split("\n```").next().unwrap_or("");
    let pair = |line: &str| {
        let (from, to) =
            line.split_once("->").ok_or(format!("`{line}` is not `graspflow-a -> graspflow-b`"))?;
        Ok((from.trim().to_string(), to.trim().to_string()))
    };
    block.lines().filter(|line| !line.trim().is_empty()).map(pair).collect()
}

/// One source file of a crate.
struct Source {
    /// Relative to the workspace root, `/`-separated, as the report names it.
    path: String,
    /// `a::b` as `["a", "b"]`; empty for the crate root.
    module: Vec<String>,
    text: String,
}

/// Who imports whom, by file path.
type Graph = BTreeMap<String, BTreeSet<String>>;

/// The source files of each lib and bin target of each workspace crate, as (crate, files).
fn crate_sources(metadata: &Value) -> Vec<(String, Vec<Source>)> {
    let root = Path::new(metadata["workspace_root"].as_str().expect("workspace_root"));
    let mut crates = Vec::new();
    for package in metadata["packages"].as_array().expect("packages") {
        let name = package["name"].as_str().expect("name");
        for (folder, roots) in source_folders(package) {
            let sources = rs_files(&folder).into_iter().map(|file| source(root, &folder, &roots, &file));
            crates.push((name.to_string(), sources.collect()));
        }
    }
    crates
}

/// Each folder holding a lib or bin target's root file, with the root files it holds. Test, bench
/// and example targets and build scripts are crates of their own, outside the shipped module tree.
fn source_folders(package: &Value) -> BTreeMap<PathBuf, BTreeSet<PathBuf>> {
    let mut folders: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
    for target in package["targets"].as_array().expect("targets") {
        let kinds = target["kind"].as_array().expect("kind");
        let skipped =
            |kind: &Value| matches!(kind.as_str(), Some("test" | "bench" | "example" | "custom-build"));
        if kinds.iter().any(skipped) {
            continue;
        }
        let file = Path::new(target["src_path"].as_str().expect("src_path"));
        let (Some(folder), Some(name)) = (file.parent(), file.file_name()) else { continue };
        folders.entry(folder.to_path_buf()).or_default().insert(PathBuf::from(name));
    }
    folders
}

/// The `.rs` files under `folder`, sorted so that the report is the same on every run.
fn rs_files(folder: &Path) -> Vec<PathBuf> {
    let entries = std::fs::read_dir(folder).unwrap_or_else(|err| panic!("read {}: {err}", folder.display()));
    let mut files = Vec::new();
    for path in entries.map(|entry| entry.expect("directory entry").path()) {
        if path.is_dir() {
            files.extend(rs_files(&path));
        } else if path.extension().is_some_and(|ext| ext == "rs") {
            files.push(path);
        }
    }
    files.sort();
    files
}

fn source(root: &Path, folder: &Path, roots: &BTreeSet<PathBuf>, file: &Path) -> Source {
    let text = std::fs::read_to_string(file).unwrap_or_else(|err| panic!("read {}: {err}", file.display()));
    let relative = file.strip_prefix(folder).expect("under its folder");
    let path = file.strip_prefix(root).expect("inside the workspace").to_string_lossy().into_owned();
    Source { path, module: module_of(relative, roots), text }
}

/// `lib.rs` (or whichever root file `roots` names) is the root, `a.rs` and `a/mod.rs` are `a`,
/// `a/b.rs` is `a::b`.
fn module_of(relative: &Path, roots: &BTreeSet<PathBuf>) -> Vec<String> {
    if roots.contains(relative) {
        return Vec::new();
    }
    let parts = relative.with_extension("");
    let mut module: Vec<String> = parts.iter().map(|part| part.to_string_lossy().into_owned()).collect();
    if module.last().is_some_and(|last| last == "mod") {
        module.pop();
    }
    module
}

/// The code of a file's text: comments and doc comments go (they may name a module they do not
/// import), and so does the inline test module at the end, whose imports no shipped code makes.
fn code(text: &str) -> String {
    let lines = text.lines().take_while(|line| !line.starts_with("#[cfg(test)]"));
    let lines = lines.map(|line| line.split_once("//").map_or(line, |(code, _)| code));
    lines.collect::<Vec<_>>().join("\n")
}

/// Identifiers, `::` and single other characters; spaces and line breaks only separate them, so a
/// `use` that spans lines reads like one on a single line.
fn tokens(code: &str) -> Vec<&str> {
    let word = |c: char| c.is_alphanumeric() || c == '_';
    let mut tokens = Vec::new();
    let mut rest = code.trim_start();
    while let Some(first) = rest.chars().next() {
        let len = if word(first) {
            rest.find(|c: char| !word(c)).unwrap_or(rest.len())
        } else if rest.starts_with("::") {
            2
        } else {
            first.len_utf8()
        };
        tokens.push(&rest[..len]);
        rest = rest[len..].trim_start();
    }
    tokens
}

/// The paths the use tree at `tokens[at..]` names, groups expanded (`a::{b, c::{d, e}}` is `a::b`,
/// `a::c::d` and `a::c::e`), and the index after it. An expression path (`a::f(x)`) is a tree
/// without a group.
fn use_tree(tokens: &[&str], mut at: usize) -> (Vec<Vec<String>>, usize) {
    let mut prefix = Vec::new();
    while let Some(&token) = tokens.get(at) {
        if token == "{" {
            let (paths, end) = group(tokens, at + 1);
            return (paths.into_iter().map(|path| [prefix.clone(), path].concat()).collect(), end);
        }
        if !token.starts_with(|c: char| c.is_alphabetic() || c == '_') {
            break;
        }
        prefix.push(token.to_string());
        at += 1;
        if tokens.get(at) != Some(&"::") {
            break;
        }
        at += 1;
    }
    (vec![prefix], at)
}

/// The items of a group whose `{` is just before `tokens[at]`, and the index after its `}`.
fn group(tokens: &[&str], mut at: usize) -> (Vec<Vec<String>>, usize) {
    let mut paths = Vec::new();
    while at < tokens.len() && tokens[at] != "}" {
        let (item, end) = use_tree(tokens, at);
        paths.extend(item);
        // What is left of the item is an `as name` or a `*`, which names no module.
        at = end + tokens[end..].iter().take_while(|&&token| token != "," && token != "}").count();
        at += usize::from(tokens.get(at) == Some(&","));
    }
    (paths, at + 1)
}

/// Whether a path that names a module of this crate starts at `tokens[at]`: `crate::`, `super::`
/// and `self::` anywhere, and `use child::` for a child module of the file's own.
fn path_start(tokens: &[&str], at: usize, children: &BTreeSet<&str>) -> bool {
    let before = at.checked_sub(1).map(|i| tokens[i]);
    let anchored = matches!(tokens[at], "crate" | "super" | "self")
        || (before == Some("use") && children.contains(tokens[at]));
    anchored && before != Some("::") && tokens.get(at + 1) == Some(&"::")
}

/// `path` as written in `module`, from the crate root.
fn absolute(path: &[String], module: &[String]) -> Vec<String> {
    let mut base = module.to_vec();
    let mut rest = path;
    match path.first().map(String::as_str) {
        Some("crate") => {
            base.clear();
            rest = &path[1..];
        }
        Some("self") => rest = &path[1..],
        _ => {
            while rest.first().is_some_and(|first| first == "super") {
                base.pop();
                rest = &rest[1..];
            }
        }
    }
    [base, rest.to_vec()].concat()
}

/// The modules of `modules` that `text`, the file of `module`, imports: each path resolved to the
/// longest prefix of it that is a module (`crate::a::b::Item` is `a::b` when `a/b.rs` exists).
fn imports(text: &str, module: &[String], modules: &BTreeSet<Vec<String>>) -> BTreeSet<Vec<String>> {
    let code = code(text);
    let tokens = tokens(&code);
    let children: BTreeSet<&str> = modules
        .iter()
        .filter(|m| m.len() == module.len() + 1 && m.starts_with(module))
        .map(|m| m[module.len()].as_str())
        .collect();
    let starts = (0..tokens.len()).filter(|&at| path_start(&tokens, at, &children));
    let paths = starts.flat_map(|at| use_tree(&tokens, at).0);
    let resolve = |path: Vec<String>| {
        let path = absolute(&path, module);
        (1..=path.len()).rev().map(|len| path[..len].to_vec()).find(|prefix| modules.contains(prefix))
    };
    paths.filter_map(resolve).collect()
}

/// File to imported file. The root re-exports its modules and they use its re-exports, the layout
/// of every Rust crate, so edges to and from the root are left out; so are a file's own paths.
fn import_graph(sources: &[Source]) -> Graph {
    let files: BTreeMap<&Vec<String>, &str> = sources.iter().map(|s| (&s.module, &s.path[..])).collect();
    let modules: BTreeSet<Vec<String>> = sources.iter().map(|s| s.module.clone()).collect();
    let mut graph = Graph::new();
    for source in sources.iter().filter(|s| !s.module.is_empty()) {
        let targets = imports(&source.text, &source.module, &modules);
        let targets = targets.iter().filter(|target| !target.is_empty() && **target != source.module);
        let paths = targets.map(|target| files[target].to_string());
        graph.entry(source.path.clone()).or_default().extend(paths);
    }
    graph
}

/// The shortest loop from `start` back to it, as `[start, .., start]`: breadth first, so that the
/// report names the fewest files to look at.
fn shortest_loop(graph: &Graph, start: &str) -> Option<Vec<String>> {
    let mut came_from: BTreeMap<&str, &str> = BTreeMap::new();
    let mut queue = VecDeque::from([start]);
    while let Some(file) = queue.pop_front() {
        for next in graph.get(file).into_iter().flatten() {
            if next == start {
                let mut files = vec![start.to_string(), file.to_string()];
                let mut back = file;
                while let Some(&previous) = came_from.get(back) {
                    files.push(previous.to_string());
                    back = previous;
                }
                files.reverse();
                return Some(files);
            }
            if !came_from.contains_key(next.as_str()) {
                came_from.insert(next, file);
                queue.push_back(next);
            }
        }
    }
    None
}

/// The shortest loop through each file that is on one, each loop once (starting at its first
/// file in sort order), so that every file of a tangle shows up in the report.
fn loops(graph: &Graph) -> BTreeSet<Vec<String>> {
    let found = graph.keys().filter_map(|file| shortest_loop(graph, file));
    let canonical = |mut files: Vec<String>| {
        files.pop();
        let first = (0..files.len()).min_by_key(|&i| &files[i]).unwrap_or(0);
        files.rotate_left(first);
        files.push(files[0].clone());
        files
    };
    found.map(canonical).collect()
}

/// `crate: a.rs -> b.rs -> a.rs` for each loop among the files of crate `name`.
fn file_loops(name: &str, sources: &[Source]) -> Vec<String> {
    loops(&import_graph(sources)).iter().map(|files| format!("{name}: {}", files.join(" -> "))).collect()
}

fn assert_none(rule: &str, violations: Vec<String>) {
    assert!(violations.is_empty(), "{rule}:\n  {}", violations.join("\n  "));
}

#[test]
fn no_robot_side_crate_links_a_world_side_one() {
    assert_none("a robot-side crate depends on a world-side one", robot_links_world(&workspace()));
}

#[test]
fn only_the_simulators_side_depends_on_it() {
    assert_none("a crate outside the simulator's side depends on it", sees_simulator(&workspace()));
}

#[test]
fn no_library_depends_on_a_node_crate() {
    assert_none("a library depends on a node crate", library_on_node(&workspace()));
}

#[test]
fn node_crates_depend_on_each_other_only_as_listed() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("ARCHITECTURE.md");
    let text = std::fs::read_to_string(&file).expect("read ARCHITECTURE.md");
    let allowed = allowed_pairs(&text).unwrap_or_else(|err| panic!("{}: {err}", file.display()));
    let violations = unlisted_node_pairs(&workspace(), &allowed);
    assert_none("node crates against ARCHITECTURE.md's allowed pairs", violations);
}

#[test]
fn nothing_depends_on_the_root_package() {
    assert_none("a crate depends on the root package", on_root(&workspace()));
}

#[test]
fn every_crate_is_in_a_folder_of_a_known_kind() {
    let packages = workspace();
    assert!(packages.len() > 10, "only {} workspace packages found", packages.len());
    assert_none("a crate outside the known folders", unknown_folders(&packages));
}

#[test]
fn node_crates_are_named_after_their_folder() {
    assert_none("a node crate's name does not follow its folder", misnamed(&workspace()));
}

#[test]
fn no_two_files_of_a_crate_import_each_other() {
    let crates = crate_sources(&metadata());
    // A scanner that finds no imports would find no loops either: make sure it reads the tree.
    let edges: usize = crates
        .iter()
        .map(|(_, sources)| import_graph(sources).values().map(BTreeSet::len).sum::<usize>())
        .sum();
    assert!(edges > 100, "only {edges} imports between the files of the workspace crates");
    let found = crates.iter().flat_map(|(name, sources)| file_loops(name, sources)).collect();
    assert_none("files of a crate import each other", found);
}

/// A synthetic package for the checks below: `deps` as (name, dev).
fn synthetic(name: &str, folder: &str, deps: &[(&str, bool)]) -> Package {
    let deps = deps.iter().map(|&(name, dev)| Dep { name: name.to_string(), dev }).collect();
    Package { name: name.to_string(), folder: folder.to_string(), deps }
}

#[test]
fn the_checks_report_forbidden_edges() {
    let packages = [
        synthetic("graspflow-executor", "nodes/robot/executor", &[("graspflow-vision", false)]),
        synthetic("graspflow-gaze", "nodes/robot/gaze", &[("graspflow-sim", true)]),
        synthetic(
            "graspflow-vision",
            "libraries/vision",
            &[("graspflow-sim", false), ("graspflow-gaze", false)],
        ),
        synthetic("graspflow-sim", "libraries/sim", &[("graspflow", true)]),
        synthetic("graspflow", "", &[]),
        synthetic("graspflow-stray", "stray/crate", &[]),
        synthetic("graspflow-trial", "nodes/world/trials", &[("graspflow-gaze", true)]),
    ];
    // Through a library, and only by normal dependencies: gaze's dev-dependency on sim is fine.
    let robot = robot_links_world(&packages);
    let chain = "graspflow-executor -> graspflow-vision -> graspflow-sim";
    assert_eq!(robot, [format!("robot-side graspflow-executor links world-side graspflow-sim: {chain}")]);
    assert_eq!(
        library_on_node(&packages),
        ["library graspflow-vision depends on node crate graspflow-gaze (nodes/robot/gaze)"]
    );
    assert_eq!(
        sees_simulator(&packages),
        ["graspflow-vision (libraries/vision) depends on world-side graspflow-sim"]
    );
    assert_eq!(on_root(&packages), ["graspflow-sim depends on the root package graspflow"]);
    assert_eq!(unknown_folders(&packages), ["graspflow-stray is in stray/crate/, a folder of no known kind"]);
    assert_eq!(
        misnamed(&packages),
        ["graspflow-trial in nodes/world/trials/ should be named graspflow-trials"]
    );
}

#[test]
fn node_pairs_come_from_architecture_md() {
    let text = "# A\n\n## Node crates that may depend on another\n\nOnly:\n\n```text\n\
        graspflow-trial -> graspflow-gaze\ngraspflow-a -> graspflow-b\n```\n\n## Next\n";
    let allowed = allowed_pairs(text).expect("the fixture's pairs");
    let packages = [
        synthetic("graspflow-trial", "nodes/world/trials", &[("graspflow-gaze", true)]),
        synthetic("graspflow-gaze", "nodes/robot/gaze", &[("graspflow-echo", true)]),
        synthetic("graspflow-echo", "tests/nodes/echo", &[]),
    ];
    let violations = unlisted_node_pairs(&packages, &allowed);
    assert_eq!(
        violations,
        [
            "graspflow-gaze -> graspflow-echo is not an allowed pair",
            "graspflow-a -> graspflow-b is listed but not a dependency"
        ]
    );
    assert!(allowed_pairs("# A\n\n## Other\n").is_err());
    assert!(allowed_pairs("## Node crates that may depend on another\n```text\nno arrow\n```\n").is_err());
}

/// Synthetic files of a crate whose root is `src/lib.rs`, as (path, text).
fn synthetic_sources(files: &[(&str, &str)]) -> Vec<Source> {
    let roots = BTreeSet::from([PathBuf::from("lib.rs")]);
    let source = |&(path, text): &(&str, &str)| {
        let module = module_of(Path::new(path).strip_prefix("src").expect("under src/"), &roots);
        Source { path: path.to_string(), module, text: text.to_string() }
    };
    files.iter().map(source).collect()
}

/// Module paths written `a::b`, `""` for the root.
fn module_paths(paths: &[&str]) -> BTreeSet<Vec<String>> {
    paths
        .iter()
        .map(|path| path.split("::").filter(|s| !s.is_empty()).map(str::to_string).collect())
        .collect()
}

#[test]
fn imports_are_read_from_code_only() {
    let modules = module_paths(&["", "a", "b", "c", "x", "x::y", "x::z"]);
    let text = "//! Not crate::c.\nuse crate::{a::A, b::{B, C as D}};\n/// Nor crate::c.\n\
        fn f() -> super::z::Z { self::inner::g() } // nor crate::c\n\
        #[cfg(test)]\nmod tests {\n    use crate::c::*;\n}\n";
    let in_y = imports(text, &["x".to_string(), "y".to_string()], &modules);
    assert_eq!(in_y, module_paths(&["a", "b", "x::y", "x::z"]));
    // Only a module with children reads `use child::`; anywhere else it names another crate.
    let in_x = imports("use y::Y;\npub use z::*;\nuse c::C;\n", &["x".to_string()], &modules);
    assert_eq!(in_x, module_paths(&["x::y", "x::z"]));
    assert_eq!(module_of(Path::new("a/mod.rs"), &BTreeSet::new()), ["a"]);
}

#[test]
fn the_check_reports_files_that_import_each_other() {
    let two = synthetic_sources(&[
        ("src/lib.rs", "pub mod a;\npub mod b;\npub use a::A;\n"),
        ("src/a.rs", "use crate::b::B;\npub struct A;\n"),
        ("src/b.rs", "pub struct B(pub crate::a::A);\n"),
    ]);
    assert_eq!(file_loops("two", &two), ["two: src/a.rs -> src/b.rs -> src/a.rs"]);
    // Through a child `use` in a mod.rs, a `super::` and a group.
    let three = synthetic_sources(&[
        ("src/lib.rs", "mod p;\n"),
        ("src/p/mod.rs", "mod q;\nmod r;\npub use q::Q;\npub struct P;\n"),
        ("src/p/q.rs", "pub struct Q(super::r::R);\n"),
        ("src/p/r.rs", "use crate::{p::{self, P}, Root};\npub struct R(P);\n"),
    ]);
    assert_eq!(
        file_loops("three", &three),
        ["three: src/p/mod.rs -> src/p/q.rs -> src/p/r.rs -> src/p/mod.rs"]
    );
    // The root both ways, a file's own paths, comments and the test module make no loop.
    let clean = synthetic_sources(&[
        ("src/lib.rs", "mod c;\nmod d;\npub use c::C;\npub struct Root;\n"),
        (
            "src/c.rs",
            "/// Unlike crate::d.\nuse crate::Root;\nuse crate::c::C2; // crate::d\npub struct C;\n\
            #[cfg(test)]\nmod tests {\n    use crate::d::D;\n}\n",
        ),
        ("src/d.rs", "use crate::{c::C, Root};\npub struct D(C);\n"),
    ]);
    assert_eq!(file_loops("clean", &clean), Vec::<String>::new());
}
