//! The binary outside the checkout, as `cargo install --path .` leaves it: copied into a folder of
//! its own and run from a scratch folder with a fresh home, it runs the main job by the built-in
//! pipeline's name, the robot description and the default model coming from its embedded copies
//! (written into the scratch home's cache, nowhere near the checkout). `.ci/run` also installs it
//! with `cargo install` and runs it the same way.

mod common;

use std::io::ErrorKind;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const BUILT: &str = env!("CARGO_BIN_EXE_graspflow");
const DEADLINE: Duration = Duration::from_secs(300);
const BUSY_DEADLINE: Duration = Duration::from_secs(10);

struct Installed {
    root: PathBuf,
}

impl Installed {
    fn new(name: &str) -> Self {
        let root = std::env::temp_dir().join(format!("gf-test-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        for dir in ["bin", "home", "work", "registry"] {
            std::fs::create_dir_all(root.join(dir)).expect("scratch dirs");
        }
        std::fs::copy(BUILT, root.join("bin/graspflow")).expect("install the binary");
        Self { root }
    }

    /// The installed binary, in the scratch folder, with nothing of the build's environment.
    fn command(&self) -> Command {
        let mut command = Command::new(self.root.join("bin/graspflow"));
        command
            .env_clear()
            .env("PATH", "/usr/bin:/bin")
            .env("HOME", self.root.join("home"))
            .env("GRASPFLOW_RUNTIME_DIR", self.root.join("registry"))
            .current_dir(self.root.join("work"));
        command
    }

    fn run(&self, args: &[&str], extra_env: &[(&str, &Path)]) -> Output {
        let mut command = self.command();
        command.args(args).stdout(Stdio::piped()).stderr(Stdio::piped());
        for (key, value) in extra_env {
            command.env(key, value);
        }
        let child = spawn_when_not_busy(&mut command);
        common::finish(child, &format!("graspflow {args:?}"), DEADLINE)
    }
}

/// Spawns, retrying while the binary is "text file busy": the other test's copy may still hold a
/// write descriptor that a concurrently forked child inherited until its own exec closes it.
fn spawn_when_not_busy(command: &mut Command) -> Child {
    let started = Instant::now();
    loop {
        match command.spawn() {
            Err(e) if e.kind() == ErrorKind::ExecutableFileBusy && started.elapsed() < BUSY_DEADLINE => {
                std::thread::sleep(Duration::from_millis(20));
            }
            result => return result.expect("run the installed binary"),
        }
    }
}

impl Drop for Installed {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.root);
    }
}

fn text(output: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr))
}

#[test]
fn the_installed_binary_runs_the_main_job_from_any_folder() {
    let installed = Installed::new("installed");
    let output = installed.run(&["run", "grasp_sim", "--set", "trials.count=1", "--json"], &[]);
    let printed = text(&output);
    assert!(output.status.success(), "{printed}");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let report: serde_json::Value =
        serde_json::from_str(stdout.lines().last().unwrap_or_default()).expect("a JSON report last");
    assert_eq!(report["trials"], 1, "{report}");
    let cache = installed.root.join("home/.cache/graspflow");
    let data: Vec<PathBuf> = std::fs::read_dir(&cache)
        .expect("the shipped data was written into the home's cache")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    assert_eq!(data.len(), 1, "{data:?}");
    for file in
        ["models/pepper/pepper.urdf", "models/pepper-sim/svm.json", "models/pepper-sim/gru_left.safetensors"]
    {
        assert!(data[0].join(file).is_file(), "{file} not in {}", data[0].display());
    }
    assert!(installed.root.join("work/runs").is_dir(), "run folders go under the folder it was started in");
}

#[test]
fn a_data_folder_that_lacks_the_files_is_a_clear_error() {
    let installed = Installed::new("installed-data");
    let missing = installed.root.join("no-such-data");
    let output = installed.run(&["sim", "snapshot", "-o", "frame.png"], &[("GRASPFLOW_DATA", &missing)]);
    assert!(!output.status.success());
    let printed = text(&output);
    assert!(
        printed.contains("GRASPFLOW_DATA=") && printed.contains("models/pepper/pepper.urdf"),
        "{printed}"
    );
    let fine = installed.run(&["sim", "snapshot", "-o", "frame.png"], &[]);
    assert!(fine.status.success(), "{}", text(&fine));
    assert!(installed.root.join("work/frame.png").is_file());
}
