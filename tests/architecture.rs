//! The architecture rules of ARCHITECTURE.md, checked on `cargo metadata`, so that a dependency
//! against them fails the build instead of waiting for a reviewer to notice:
//! - no robot-side crate links a world-side one (what the real robot cannot know stays out of its
//!   code), not even through a library;
//! - no library depends on a node crate or a test program;
//! - a node crate depends on another only for the pairs ARCHITECTURE.md lists;
//! - nothing depends on the root package, every crate sits in a folder of a known kind, and a node
//!   crate is named after its folder.

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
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
    let output = Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run cargo metadata");
    assert!(output.status.success(), "cargo metadata: {}", String::from_utf8_lossy(&output.stderr));
    let metadata: Value = serde_json::from_slice(&output.stdout).expect("cargo metadata prints JSON");
    packages(&metadata)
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

fn assert_none(rule: &str, violations: Vec<String>) {
    assert!(violations.is_empty(), "{rule}:\n  {}", violations.join("\n  "));
}

#[test]
fn no_robot_side_crate_links_a_world_side_one() {
    assert_none("a robot-side crate depends on a world-side one", robot_links_world(&workspace()));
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
