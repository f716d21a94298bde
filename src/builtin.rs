//! The pipelines of `pipelines/`, built into the binary, so that an installed `graspflow` runs
//! them from any folder: `graspflow run grasp_sim`. A file path always wins over a built-in name.

use anyhow::{bail, Result};
use graspflow_launch::Graph;
use std::path::{Path, PathBuf};

/// One built-in pipeline: the stem of its file in `pipelines/`, and its text.
#[derive(Debug)]
pub struct Builtin {
    pub name: &'static str,
    pub text: &'static str,
}

macro_rules! builtin {
    ($name:literal) => {
        Builtin { name: $name, text: include_str!(concat!("../pipelines/", $name, ".yaml")) }
    };
}

pub const PIPELINES: &[Builtin] = &[
    builtin!("grasp_sim"),
    builtin!("grasp_sim_two_hosts"),
    builtin!("grasp_pepper"),
    builtin!("sim_detect"),
    builtin!("sim_camera"),
    builtin!("counter_chain"),
];

/// How errors and the registry name a built-in pipeline.
const LABEL_DIR: &str = "<built-in>";

impl Builtin {
    pub fn label(&self) -> PathBuf {
        Path::new(LABEL_DIR).join(format!("{}.yaml", self.name))
    }

    /// The first sentence of the file's opening comment.
    pub fn summary(&self) -> String {
        let comment: Vec<&str> = self
            .text
            .lines()
            .map_while(|line| line.strip_prefix("# "))
            .take_while(|l| !l.is_empty())
            .collect();
        let text = comment.join(" ");
        // A sentence ends at ". " before a capital ("Fig. 4" does not end one).
        let end = text.match_indices(". ").find(|(i, _)| text[i + 2..].starts_with(char::is_uppercase));
        match end {
            Some((i, _)) => text[..=i].to_string(),
            None => text,
        }
    }
}

/// The built-in pipeline `name` (`grasp_sim`, `grasp_sim.yaml` or `<built-in>/grasp_sim.yaml`).
pub fn find(name: &Path) -> Option<&'static Builtin> {
    let name = name.strip_prefix(LABEL_DIR).unwrap_or(name).to_str()?;
    let name = name.strip_suffix(".yaml").unwrap_or(name);
    PIPELINES.iter().find(|p| p.name == name)
}

/// A pipeline file, or the name of a pipeline built into the binary (`graspflow pipelines`).
pub fn load(file: &Path, overrides: &[String]) -> Result<Graph> {
    let catalog = crate::programs::catalog();
    match instead_of(file)? {
        Some(builtin) => {
            Ok(graspflow_launch::load_text(&builtin.label(), builtin.text, overrides, &catalog)?)
        }
        None => Ok(graspflow_launch::load(file, overrides, &catalog)?),
    }
}

/// The built-in pipeline `file` names when there is no such file; an error that says so when
/// only its file name is one (`pipelines/grasp_sim.yaml` from another folder).
pub fn instead_of(file: &Path) -> Result<Option<&'static Builtin>> {
    if file.exists() {
        return Ok(None);
    }
    if let Some(builtin) = find(file) {
        return Ok(Some(builtin));
    }
    if let Some(builtin) = file.file_name().and_then(|name| find(Path::new(name))) {
        bail!(
            "{}: no such file; {:?} is also a pipeline built into graspflow: `graspflow run {}`",
            file.display(),
            builtin.name,
            builtin.name
        );
    }
    Ok(None)
}

pub fn names() -> String {
    PIPELINES.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
}

/// List the pipelines built into this binary, or print one to start a file of your own from.
#[derive(clap::Args, Debug)]
pub struct PipelinesArgs {
    /// Print this pipeline's file (e.g. `graspflow pipelines grasp_sim > my_graph.yaml`).
    name: Option<String>,
}

impl PipelinesArgs {
    pub fn run(self) -> Result<()> {
        let Some(name) = self.name else {
            let width = PIPELINES.iter().map(|p| p.name.len()).max().unwrap_or(0);
            for pipeline in PIPELINES {
                println!("{:<width$} {}", pipeline.name, pipeline.summary());
            }
            return Ok(());
        };
        match find(Path::new(&name)) {
            Some(pipeline) => print!("{}", pipeline.text),
            None => bail!("no built-in pipeline {name:?}; they are: {}", names()),
        }
        Ok(())
    }
}
