//! The manual does not rot. In `docs/`, the README and ARCHITECTURE.md:
//! - every `graspflow` command in a fenced `sh` block, and every `$ graspflow ...` prompt line of a
//!   transcript block, parses with this binary's command line, as `graspflow <cmd> --help` would
//!   accept it;
//! - every repository path named in a code span or a link exists, and so does every pipeline a
//!   command names (a file, or a pipeline built into the binary);
//! - the folder tree printed in ARCHITECTURE.md's `## The tree` is the repository's tree: every
//!   folder it lists exists, every top-level folder and workspace member is in it, and the package
//!   named beside a folder is the one its `Cargo.toml` declares.

use super::Cli;
use clap::{CommandFactory, Parser};
use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};
use std::process::Command;

/// Where a line of Markdown is.
#[derive(Clone, Copy, PartialEq)]
enum Block {
    Prose,
    Sh,
    Other,
}

/// The commands of a Markdown text: each line of an `sh` block and each `$ ` prompt line of any
/// other block (joined where they end in `\`, comments and the prompt removed), from `graspflow`
/// or `cargo run --release --` on.
fn commands(markdown: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut block = Block::Prose;
    let mut pending = String::new();
    for line in markdown.lines() {
        let trimmed = line.trim();
        if let Some(info) = trimmed.strip_prefix("```") {
            block = match (block, info) {
                (Block::Prose, "sh") => Block::Sh,
                (Block::Prose, _) => Block::Other,
                _ => Block::Prose,
            };
            continue;
        }
        let is_command = block == Block::Sh
            || (block == Block::Other && (trimmed.starts_with("$ ") || !pending.is_empty()));
        if !is_command {
            continue;
        }
        let code = trimmed.split(" #").next().unwrap_or("").trim_start_matches("$ ").trim();
        match code.strip_suffix('\\') {
            Some(head) => pending.push_str(head),
            None => {
                pending.push_str(code);
                found.extend(graspflow_command(&pending));
                pending.clear();
            }
        }
    }
    found
}

/// The command from `graspflow` on (also `.../bin/graspflow`), or what follows `cargo run --release --`,
/// up to a pipe or redirection.
fn graspflow_command(line: &str) -> Option<String> {
    let line = [" | ", " > ", " >> ", " 2>", " && "]
        .iter()
        .filter_map(|cut| line.find(cut))
        .min()
        .map_or(line, |end| &line[..end]);
    const CARGO: &str = "cargo run --release -- ";
    if let Some(i) = line.find(CARGO) {
        return Some(format!("graspflow {}", &line[i + CARGO.len()..]));
    }
    let (i, _) =
        line.match_indices("graspflow ").find(|(i, _)| *i == 0 || line[..*i].ends_with([' ', '/']))?;
    Some(line[i..].to_string())
}

/// Splits a command line as a shell would for these simple cases: single and double quotes.
fn words(line: &str) -> Vec<String> {
    let mut words = Vec::new();
    let mut word = String::new();
    let mut quote = None;
    let mut any = false;
    for c in line.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => word.push(c),
            (None, '\'' | '"') => {
                quote = Some(c);
                any = true;
            }
            (None, c) if c.is_whitespace() => {
                if any || !word.is_empty() {
                    words.push(std::mem::take(&mut word));
                }
                any = false;
            }
            (None, c) => word.push(c),
        }
    }
    if any || !word.is_empty() {
        words.push(word);
    }
    words
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn manual() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .expect("docs/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    files.extend(["README.md", "ARCHITECTURE.md"].map(|name| root().join(name)));
    files.sort();
    files
}

/// Every line with its number from 1; the lines of fenced blocks (and the fences) blanked, so
/// that only prose is left and a block ends a paragraph as a blank line does.
fn prose(markdown: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut fenced = false;
    markdown.lines().enumerate().map(move |(i, line)| {
        let fence = line.trim_start().starts_with("```");
        fenced ^= fence;
        (i + 1, if fenced || fence { "" } else { line })
    })
}

/// The code spans of the prose, each with the line it starts on. A span may go on over a line
/// break within its paragraph, which it then reads as a space.
fn code_spans(markdown: &str) -> Vec<(usize, String)> {
    let mut spans = Vec::new();
    let mut open: Option<(usize, String)> = None;
    for (number, line) in prose(markdown) {
        let line = line.trim();
        if line.is_empty() {
            open = None;
            continue;
        }
        if let Some((_, text)) = &mut open {
            text.push(' ');
        }
        for (i, piece) in line.split('`').enumerate() {
            if i > 0 {
                match open.take() {
                    Some(span) => spans.push(span),
                    None => open = Some((number, String::new())),
                }
            }
            if let Some((_, text)) = &mut open {
                text.push_str(piece);
            }
        }
    }
    spans
}

/// The targets of the prose's Markdown links and images that are not web addresses or anchors
/// of the same page, with their line.
fn link_targets(markdown: &str) -> Vec<(usize, &str)> {
    let mut targets = Vec::new();
    for (number, line) in prose(markdown) {
        for (_, rest) in line.match_indices("](").map(|(i, _)| line.split_at(i + 2)) {
            let target = rest.split([')', ' ']).next().unwrap_or("");
            if !(target.is_empty() || target.starts_with('#') || target.contains(':')) {
                targets.push((number, target));
            }
        }
    }
    targets
}

/// The top-level folders whose names make a code span a repository path.
const TOP_FOLDERS: &[&str] = &[
    "benches/",
    "docs/",
    "foxglove/",
    "libraries/",
    "models/",
    "nodes/",
    "pipelines/",
    "recordings/",
    "schemas/",
    "src/",
    "tests/",
    ".ci/",
];

/// What a run writes (and .gitignore ignores): the docs name it before it exists.
const CREATED_AT_RUN_TIME: &[&str] = &["recordings/demonstrations."];

/// `path` with `.` and `..` taken out, as far as it stays inside the repository.
fn normalise(path: &Path) -> PathBuf {
    let mut clean = PathBuf::new();
    for part in path.components() {
        match part {
            Component::ParentDir => {
                clean.pop();
            }
            Component::CurDir => {}
            part => clean.push(part),
        }
    }
    clean
}

/// The repository paths a doc names, relative to the root, with their line: code spans that
/// start with a top-level folder, and link targets (relative to the doc's folder).
fn named_paths(doc: &Path, markdown: &str) -> Vec<(usize, PathBuf)> {
    let spans = code_spans(markdown).into_iter().filter(|(_, span)| {
        TOP_FOLDERS.iter().any(|top| span.starts_with(top)) && !span.contains(char::is_whitespace)
    });
    let folder = doc.parent().and_then(|dir| dir.strip_prefix(root()).ok()).unwrap_or(Path::new(""));
    let links = link_targets(markdown).into_iter();
    let links = links.map(|(line, target)| (line, folder.join(target).display().to_string()));
    spans.chain(links).filter_map(|(line, named)| Some((line, repository_path(&named)?))).collect()
}

/// The file or folder a named path means; `None` for globs and placeholders, which name no
/// one file, and for what a run creates.
fn repository_path(named: &str) -> Option<PathBuf> {
    let path = named.split('#').next().unwrap_or("");
    if path.contains(['*', '<']) {
        return None;
    }
    let path = normalise(Path::new(strip_line(path)));
    let made = CREATED_AT_RUN_TIME.iter().any(|made| path.to_string_lossy().starts_with(made));
    (!made).then_some(path)
}

/// `src/main.rs:42` and `src/main.rs:42:7` name `src/main.rs`.
fn strip_line(path: &str) -> &str {
    let mut path = path;
    for _ in 0..2 {
        match path.rsplit_once(':') {
            Some((head, tail)) if !tail.is_empty() && tail.bytes().all(|b| b.is_ascii_digit()) => path = head,
            _ => break,
        }
    }
    path
}

/// The commands whose `pipeline` argument is a pipeline to load (a tap's `--pipeline` may also
/// be the name of a running graph, which a doc need not ship).
const LOADING_A_PIPELINE: &[&str] = &["run", "validate", "graph", "replay", "acl"];

/// The pipeline a command loads, if the command parses and names one that is not a placeholder
/// such as `FILE`.
fn named_pipeline(command: &str) -> Option<String> {
    let matches = Cli::command().try_get_matches_from(words(command)).ok()?;
    let (_, args) = matches.subcommand().filter(|(name, _)| LOADING_A_PIPELINE.contains(name))?;
    let name = args.try_get_raw("pipeline").ok()??.next()?.to_str()?.to_string();
    let placeholder = name.contains('<') || !name.contains(|c: char| c.is_ascii_lowercase());
    (!placeholder).then_some(name)
}

/// The commands of a doc with their pipelines: those of its `sh` blocks and transcripts, and
/// the code spans of its prose that hold a `graspflow` command.
fn named_pipelines(markdown: &str) -> Vec<(String, String)> {
    let spans = code_spans(markdown).into_iter().filter_map(|(_, span)| graspflow_command(&span));
    let commands = commands(markdown).into_iter().chain(spans);
    commands.filter_map(|command| Some((named_pipeline(&command)?, command))).collect()
}

/// A doc's name for its messages: its path from the root.
fn relative(doc: &Path) -> String {
    doc.strip_prefix(root()).unwrap_or(doc).display().to_string()
}

/// `doc:line: path` for each path the doc names that does not exist.
fn missing_paths(doc: &Path, markdown: &str) -> Vec<String> {
    let named = named_paths(doc, markdown).into_iter().filter(|(_, path)| !root().join(path).exists());
    named.map(|(line, path)| format!("{}:{line}: {}", relative(doc), path.display())).collect()
}

/// A file from the root (where the docs' commands run), or a pipeline built into the binary.
fn pipeline_exists(name: &str) -> bool {
    crate::builtin::find(Path::new(name)).is_some() || root().join(name).is_file()
}

fn missing_pipelines(doc: &Path, markdown: &str) -> Vec<String> {
    let named = named_pipelines(markdown).into_iter().filter(|(pipeline, _)| !pipeline_exists(pipeline));
    named.map(|(pipeline, command)| format!("{}: {pipeline} in `{command}`", relative(doc))).collect()
}

/// A folder that ARCHITECTURE.md's tree lists, and the package it names beside it.
#[derive(Debug)]
struct Listed {
    line: usize,
    /// From the root, ending in `/`.
    folder: String,
    package: Option<String>,
}

/// The lines of the first fenced `text` block in the section under `heading`, with their numbers.
fn fenced_text_under<'a>(markdown: &'a str, heading: &str) -> Option<Vec<(usize, &'a str)>> {
    let mut lines = markdown.lines().enumerate().map(|(i, line)| (i + 1, line));
    lines.by_ref().find(|(_, line)| line.trim_end() == heading)?;
    let mut section = lines.take_while(|(_, line)| !line.starts_with("## "));
    section.by_ref().find(|(_, line)| line.trim() == "```text")?;
    Some(section.take_while(|(_, line)| line.trim() != "```").collect())
}

/// `graspflow` or `graspflow-<lowercase words>`: a description's first word is not taken for one.
fn is_package_name(word: &str) -> bool {
    let rest = word.strip_prefix("graspflow-");
    word == "graspflow"
        || rest.is_some_and(|rest| {
            rest.bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-')
        })
}

const TREE_LINE: &str = "<2 spaces a level><folder>/  [graspflow-<crate>]  [what it holds]";

/// The tree's lines as folders: two spaces of indentation per level, a folder name ending in `/`
/// relative to the line above it one level up, then optionally, after two or more spaces, the
/// package (`graspflow...`) and what the folder holds.
fn listed_folders(lines: &[(usize, &str)]) -> Result<Vec<Listed>, String> {
    let mut parents: Vec<&str> = Vec::new();
    let mut listed = Vec::new();
    for &(line, text) in lines.iter().filter(|(_, text)| !text.trim().is_empty()) {
        let indent = text.len() - text.trim_start_matches(' ').len();
        let (name, rest) = text.trim().split_once("  ").unwrap_or((text.trim(), ""));
        if indent % 2 == 1 || indent / 2 > parents.len() || !name.ends_with('/') {
            return Err(format!("line {line}: `{text}` is not `{TREE_LINE}`"));
        }
        parents.truncate(indent / 2);
        parents.push(name);
        let package = rest.split_whitespace().next().filter(|word| is_package_name(word));
        listed.push(Listed { line, folder: parents.concat(), package: package.map(str::to_string) });
    }
    Ok(listed)
}

/// The `name` of a manifest's `[package]`.
fn package_name(manifest: &str) -> Option<String> {
    let section = manifest.split("[package]").nth(1)?.split("\n[").next()?;
    let mut fields = section.lines().filter_map(|line| line.split_once('='));
    let (_, name) = fields.find(|(key, _)| key.trim() == "name")?;
    Some(name.trim().trim_matches('"').to_string())
}

/// The `members` of the root manifest's `[workspace]`.
fn members(manifest: &str) -> Vec<String> {
    let list = manifest.split_once("members = [").and_then(|(_, rest)| rest.split_once(']'));
    list.map_or("", |(list, _)| list).split('"').skip(1).step_by(2).map(str::to_string).collect()
}

/// The top-level folders git tracks; hidden ones (`.ci/`) are tooling and need not be listed.
fn top_folders() -> Vec<String> {
    let output = Command::new("git").arg("ls-files").current_dir(root()).output().expect("run git ls-files");
    assert!(output.status.success(), "git ls-files: {}", String::from_utf8_lossy(&output.stderr));
    let files = String::from_utf8_lossy(&output.stdout);
    let tops: BTreeSet<&str> = files.lines().filter_map(|file| Some(file.split_once('/')?.0)).collect();
    // A folder whose files are all deleted but not yet staged is gone.
    let tops = tops.into_iter().filter(|top| !top.starts_with('.') && root().join(top).is_dir());
    tops.map(str::to_string).collect()
}

/// What is wrong with one listed folder: missing, or not named as its `Cargo.toml` names it.
fn listed_problem(entry: &Listed) -> Option<String> {
    let dir = root().join(&entry.folder);
    let at = format!("ARCHITECTURE.md:{}: {}", entry.line, entry.folder);
    if !dir.is_dir() {
        return Some(format!("{at} does not exist"));
    }
    let declared = std::fs::read_to_string(dir.join("Cargo.toml")).ok().and_then(|m| package_name(&m));
    match (&entry.package, declared) {
        (None, Some(declared)) => Some(format!("{at} names no package; its Cargo.toml declares {declared}")),
        (Some(named), None) => Some(format!("{at} names {named}, but declares no package")),
        (Some(named), Some(declared)) if *named != declared => {
            Some(format!("{at} names {named}; its Cargo.toml declares {declared}"))
        }
        _ => None,
    }
}

/// How the tree differs from the repository with top-level folders `tops` and workspace
/// members `members` (folders from the root).
fn tree_problems(listed: &[Listed], tops: &[String], members: &[String]) -> Vec<String> {
    let folders: BTreeSet<&str> = listed.iter().map(|entry| entry.folder.as_str()).collect();
    let required = tops.iter().chain(members).map(|folder| format!("{folder}/"));
    let unlisted = required.filter(|folder| !folders.contains(folder.as_str()));
    let unlisted = unlisted.map(|folder| format!("{folder} is not listed"));
    listed.iter().filter_map(listed_problem).chain(unlisted).collect()
}

#[test]
fn every_command_of_the_manual_parses() {
    let mut checked = 0;
    let mut failures = Vec::new();
    for file in manual() {
        let text = std::fs::read_to_string(&file).expect("read the manual");
        for command in commands(&text) {
            checked += 1;
            if let Err(err) = Cli::try_parse_from(words(&command)) {
                failures.push(format!("{}: {command}\n{}", file.display(), err.render()));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {checked} commands do not parse:\n{}",
        failures.len(),
        failures.join("\n")
    );
    assert!(checked >= 20, "only {checked} commands found in the manual's sh blocks");
}

#[test]
fn the_extraction_finds_commands_and_a_wrong_one_fails() {
    let markdown = "```sh\n$ graspflow topic echo /marker --count 3 | head   # a comment\ncargo run --release -- run \\\n    grasp_sim\n```\n```\ngraspflow not-a-prompt\n$ graspflow ps\nprinted output\n```\n";
    let found = commands(markdown);
    assert_eq!(found, ["graspflow topic echo /marker --count 3", "graspflow run grasp_sim", "graspflow ps"]);
    assert!(Cli::try_parse_from(words("graspflow topic echo /marker --count 3")).is_ok());
    assert!(Cli::try_parse_from(words("graspflow topic echo /marker --cuont 3")).is_err());
    assert_eq!(words(r#"graspflow topic pub /estop std_msgs/msg/Bool '{"data": true}'"#).len(), 6);
}

#[test]
fn every_path_the_docs_name_exists() {
    let mut checked = 0;
    let mut missing = Vec::new();
    for file in manual() {
        let text = std::fs::read_to_string(&file).expect("read the manual");
        checked += named_paths(&file, &text).len();
        missing.extend(missing_paths(&file, &text));
    }
    assert!(
        missing.is_empty(),
        "{} of {checked} paths the docs name do not exist:\n{}",
        missing.len(),
        missing.join("\n")
    );
    assert!(checked >= 50, "only {checked} repository paths found in the docs");
}

#[test]
fn every_pipeline_the_docs_name_exists() {
    let mut checked = 0;
    let mut missing = Vec::new();
    for file in manual() {
        let text = std::fs::read_to_string(&file).expect("read the manual");
        checked += named_pipelines(&text).len();
        missing.extend(missing_pipelines(&file, &text));
    }
    assert!(missing.is_empty(), "pipelines the docs name do not exist:\n{}", missing.join("\n"));
    assert!(checked >= 10, "only {checked} pipelines found in the docs' commands");
}

#[test]
fn the_tree_in_architecture_md_is_the_repository_tree() {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("read ARCHITECTURE.md");
    let block = fenced_text_under(&text, "## The tree")
        .expect("ARCHITECTURE.md: no ```text block under `## The tree`");
    let listed = listed_folders(&block).unwrap_or_else(|err| panic!("ARCHITECTURE.md's tree: {err}"));
    let manifest = std::fs::read_to_string(root().join("Cargo.toml")).expect("read Cargo.toml");
    let problems = tree_problems(&listed, &top_folders(), &members(&manifest));
    assert!(problems.is_empty(), "ARCHITECTURE.md's tree is not the repository's:\n{}", problems.join("\n"));
}

#[test]
fn the_path_and_pipeline_checks_find_what_is_missing() {
    let doc = root().join("docs/fixture.md");
    let markdown =
        "See `libraries/launch/src/lib.rs:12` and `nodes/robot/nosuch/`,\n`tests/fixtures/valid-*`, \
        `nodes/<role>/`, `recordings/demonstrations.mcap`, [the README](../README.md#two),\n\
        [a page](https://example.invalid/x), [here](#top), `graspflow run\ngrasp_sim`, \
        `graspflow validate pipelines/nosuch.yaml`, `graspflow acl FILE --host a`.\n\
        ```sh\ngraspflow graph pipelines/grasp_sim.yaml\n```\n`src/` `docs/missing.md`\n";
    let named: Vec<_> =
        named_paths(&doc, markdown).into_iter().map(|(n, p)| (n, p.display().to_string())).collect();
    let expected = [
        (1, "libraries/launch/src/lib.rs"),
        (1, "nodes/robot/nosuch"),
        (8, "src"),
        (8, "docs/missing.md"),
        (2, "README.md"),
    ];
    assert_eq!(named, expected.map(|(n, p)| (n, p.to_string())));
    assert_eq!(
        missing_paths(&doc, markdown),
        ["docs/fixture.md:1: nodes/robot/nosuch", "docs/fixture.md:8: docs/missing.md"]
    );
    let pipelines: Vec<String> =
        named_pipelines(markdown).into_iter().map(|(pipeline, _)| pipeline).collect();
    assert_eq!(pipelines, ["pipelines/grasp_sim.yaml", "grasp_sim", "pipelines/nosuch.yaml"]);
    assert_eq!(
        missing_pipelines(&doc, markdown),
        ["docs/fixture.md: pipelines/nosuch.yaml in `graspflow validate pipelines/nosuch.yaml`"]
    );
}

#[test]
fn the_tree_check_finds_what_differs() {
    let markdown = "## The tree\n\n```text\nschemas/            graspflow-schemas  message types\n\
        libraries/\n  sim/              graspflow-vision   the simulated world\n  nosuch/\n  vision/\n\
        src/  the command line\n```\n";
    let block = fenced_text_under(markdown, "## The tree").expect("the fixture's block");
    let listed = listed_folders(&block).expect("the fixture's tree");
    let folders: Vec<&str> = listed.iter().map(|entry| entry.folder.as_str()).collect();
    assert_eq!(
        folders,
        ["schemas/", "libraries/", "libraries/sim/", "libraries/nosuch/", "libraries/vision/", "src/"]
    );
    let tops = ["schemas", "libraries", "src", "pipelines"].map(String::from);
    let crates = ["schemas", "libraries/sim", "libraries/vision", "libraries/robot"].map(String::from);
    let problems = tree_problems(&listed, &tops, &crates);
    assert_eq!(
        problems,
        [
            "ARCHITECTURE.md:6: libraries/sim/ names graspflow-vision; its Cargo.toml declares graspflow-sim",
            "ARCHITECTURE.md:7: libraries/nosuch/ does not exist",
            "ARCHITECTURE.md:8: libraries/vision/ names no package; its Cargo.toml declares graspflow-vision",
            "pipelines/ is not listed",
            "libraries/robot/ is not listed",
        ]
    );
    assert!(listed_folders(&[(1, "   odd/")]).is_err());
    assert!(listed_folders(&[(1, "  too-deep/")]).is_err());
    assert!(listed_folders(&[(1, "no-slash")]).is_err());
    assert_eq!(
        members("[workspace]\nmembers = [\n    \"schemas\",\n    \"nodes/robot/gaze\",\n]\n"),
        ["schemas", "nodes/robot/gaze"]
    );
}
