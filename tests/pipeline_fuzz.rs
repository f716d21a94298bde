//! Property-based fuzzing of the pipeline loader on mutated real files: every shipped pipeline
//! (`pipelines/*.yaml`) with characters that matter to YAML inserted, spans deleted, lines
//! doubled or characters replaced. Every case loads to a graph or fails with an error that names
//! the file, never a panic. `GRASPFLOW_FUZZ_CASES` sets the number of cases (default 1000).

mod common;

use common::catalog;
use graspflow_launch::load_text;
use proptest::prelude::*;
use std::path::PathBuf;
use std::sync::OnceLock;

const SIGNIFICANT: &[char] =
    &[':', '-', '{', '}', '[', ']', '&', '*', '!', '"', '\'', '#', '\t', '\n', ' ', '|', '>', '0'];

fn cases() -> u32 {
    std::env::var("GRASPFLOW_FUZZ_CASES").ok().and_then(|n| n.parse().ok()).unwrap_or(1000)
}

fn shipped() -> &'static [(PathBuf, String)] {
    static SHIPPED: OnceLock<Vec<(PathBuf, String)>> = OnceLock::new();
    SHIPPED.get_or_init(|| {
        let files = common::shipped_pipelines().into_iter();
        files.map(|path| (path.clone(), std::fs::read_to_string(&path).expect("read"))).collect()
    })
}

#[derive(Clone, Debug)]
enum Mutation {
    Insert(prop::sample::Index, prop::sample::Index),
    Delete(prop::sample::Index, usize),
    DoubleLine(prop::sample::Index),
    Replace(prop::sample::Index, char),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<prop::sample::Index>(), any::<prop::sample::Index>())
            .prop_map(|(a, c)| Mutation::Insert(a, c)),
        (any::<prop::sample::Index>(), 1..40usize).prop_map(|(a, n)| Mutation::Delete(a, n)),
        any::<prop::sample::Index>().prop_map(Mutation::DoubleLine),
        (any::<prop::sample::Index>(), any::<char>()).prop_map(|(a, c)| Mutation::Replace(a, c)),
    ]
}

/// `text` with `mutation` applied, on character boundaries.
fn apply(text: &str, mutation: &Mutation) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    match mutation {
        Mutation::Insert(at, which) => {
            chars.insert(at.index(chars.len() + 1), SIGNIFICANT[which.index(SIGNIFICANT.len())]);
        }
        Mutation::Delete(at, n) => {
            let start = at.index(chars.len());
            chars.drain(start..(start + n).min(chars.len()));
        }
        Mutation::DoubleLine(at) => {
            let lines: Vec<&str> = text.lines().collect();
            let k = at.index(lines.len());
            let doubled: Vec<&str> = lines[..=k].iter().chain(&lines[k..]).copied().collect();
            return doubled.join("\n");
        }
        Mutation::Replace(at, c) => {
            let at = at.index(chars.len());
            chars[at] = *c;
        }
    }
    chars.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    #[test]
    fn mutated_pipelines_load_or_fail_naming_the_file(
        which in any::<prop::sample::Index>(),
        mutations in proptest::collection::vec(mutation(), 1..4),
    ) {
        let files = shipped();
        let (path, text) = &files[which.index(files.len())];
        let mutated = mutations.iter().fold(text.clone(), |text, m| apply(&text, m));
        if let Err(err) = load_text(path, &mutated, &[], &catalog()) {
            let shown = err.to_string();
            prop_assert!(shown.starts_with(&path.display().to_string()), "{shown}");
        }
    }
}
