//! The manual does not rot: every `graspflow` command in a fenced `sh` block of `docs/` and of
//! the README, and every `$ graspflow ...` prompt line of a transcript block, parses with this
//! binary's command line, as `graspflow <cmd> --help` would accept it.

use super::Cli;
use clap::Parser;
use std::path::{Path, PathBuf};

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

fn manual() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .expect("docs/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    files.push(root.join("README.md"));
    files.sort();
    files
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
