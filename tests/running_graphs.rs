//! Finding running graphs, with real launchers: two pipelines run side by side (each on a free
//! rendezvous port), `ps` lists them, taps without flags list both and ask to choose, `--pipeline`
//! chooses, and with one left a tap needs no flag; a second run of a running prefix is refused; a
//! dead launcher's entry is ignored. Each test has a registry folder of its own
//! (`GRASPFLOW_RUNTIME_DIR`), so pipelines of other tests never show up in it.

use nix::sys::signal::{kill, Signal};
use nix::unistd::Pid;
mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const GRASPFLOW: &str = env!("CARGO_BIN_EXE_graspflow");
const DEADLINE: Duration = Duration::from_secs(60);

struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("gf-test-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("registry")).expect("scratch dir");
        Self { dir }
    }

    fn command(&self) -> Command {
        let mut command = Command::new(GRASPFLOW);
        command.env("GRASPFLOW_RUNTIME_DIR", self.dir.join("registry")).current_dir(&self.dir);
        command
    }

    /// A counter feeding a sink, under `prefix`, with no rendezvous named: the launcher picks one.
    fn counter_pipeline(&self, name: &str, prefix: &str) -> PathBuf {
        let text = format!(
            "name: {name}\nbus:\n  prefix: {prefix}\n  zenoh: {{multicast_scouting: false}}\nnodes:\n  \
             - id: source\n    program: counter\n    params: {{rate_hz: 50}}\n    outputs: {{count: {{topic: /count}}}}\n  \
             - id: sink\n    program: sink\n    inputs: {{in: {{topic: /count}}}}\n"
        );
        let path = self.dir.join(format!("{name}.yaml"));
        std::fs::write(&path, text).expect("write pipeline");
        path
    }

    fn launch(&self, pipeline: &Path) -> Child {
        self.command()
            .args(["run", path(pipeline), "--for", "120"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("graspflow run")
    }

    fn graspflow(&self, args: &[&str]) -> Output {
        let child = self.command().args(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn();
        common::finish(child.expect("spawn graspflow"), &args.join(" "), DEADLINE)
    }

    /// The registry's entries as `ps --json` prints them, once `count` pipelines have every node running.
    fn wait_running(&self, count: usize) -> Vec<serde_json::Value> {
        let deadline = Instant::now() + DEADLINE;
        loop {
            let out = self.graspflow(&["ps", "--json"]);
            let entries: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).expect("ps --json");
            let running = |e: &serde_json::Value| {
                let nodes = e["nodes"].as_array().cloned().unwrap_or_default();
                !nodes.is_empty() && nodes.iter().all(|n| n["state"] == "running")
            };
            if entries.len() == count && entries.iter().all(running) {
                return entries;
            }
            assert!(Instant::now() < deadline, "{count} running pipelines not registered: {entries:?}");
            std::thread::sleep(Duration::from_millis(200));
        }
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn path(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn stop(mut child: Child) {
    let _ = kill(Pid::from_raw(child.id() as i32), Signal::SIGINT);
    let deadline = Instant::now() + DEADLINE;
    while child.try_wait().expect("wait").is_none() {
        assert!(Instant::now() < deadline, "graspflow run did not stop");
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn text(output: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr))
}

#[test]
fn two_pipelines_run_side_by_side_and_taps_find_them() {
    let s = Scratch::new("side-by-side");
    let prefix = |name: &str| format!("gf-test-{name}-{}", std::process::id());
    let first = s.launch(&s.counter_pipeline("first", &prefix("first")));
    let second = s.launch(&s.counter_pipeline("second", &prefix("second")));
    let entries = s.wait_running(2);
    let endpoints: Vec<&str> = entries.iter().map(|e| e["endpoints"][0].as_str().unwrap_or("")).collect();
    assert_ne!(endpoints[0], endpoints[1], "each launcher has a rendezvous of its own");

    let ps = s.graspflow(&["ps"]);
    let listed = text(&ps);
    assert!(listed.contains("first") && listed.contains("second") && listed.contains("counter"), "{listed}");

    let list = s.graspflow(&["topic", "list"]);
    let listed = text(&list);
    assert!(list.status.success(), "{listed}");
    assert!(listed.contains("pipeline first") && listed.contains("pipeline second"), "{listed}");
    assert_eq!(listed.matches("/count").count(), 2, "{listed}");

    let ambiguous = s.graspflow(&["topic", "echo", "/count", "--count", "1"]);
    assert!(!ambiguous.status.success(), "a tap of two graphs must ask which");
    let message = text(&ambiguous);
    assert!(message.contains("running now (2)") && message.contains("--pipeline NAME"), "{message}");

    let chosen = s.graspflow(&["topic", "echo", "/count", "--count", "2", "--json", "--pipeline", "second"]);
    assert!(chosen.status.success(), "{}", text(&chosen));
    assert_eq!(String::from_utf8_lossy(&chosen.stdout).lines().count(), 2);

    let twice = s.graspflow(&["run", path(&s.dir.join("first.yaml")), "--for", "5"]);
    assert!(!twice.status.success(), "a second run of a running prefix must be refused");
    assert!(text(&twice).contains("is taken by pipeline \"first\""), "{}", text(&twice));

    stop(first);
    s.wait_running(1);
    let alone = s.graspflow(&["topic", "echo", "/count", "--count", "2", "--json"]);
    assert!(alone.status.success(), "with one graph left a tap needs no flag: {}", text(&alone));
    stop(second);
    s.wait_running(0);
    let none = s.graspflow(&["topic", "list"]);
    assert!(!none.status.success() && text(&none).contains("no pipeline is running"), "{}", text(&none));
}

#[test]
fn a_dead_launchers_entry_is_ignored_and_removed() {
    let s = Scratch::new("dead-entry");
    let mut gone = Command::new("true").spawn().expect("spawn true");
    let pid = gone.id();
    gone.wait().expect("wait");
    let entry = s.dir.join("registry").join(format!("{pid}.json"));
    std::fs::write(&entry, "{\"name\": \"ghost\"}").expect("write entry");
    let ps = s.graspflow(&["ps", "--json"]);
    assert!(ps.status.success(), "{}", text(&ps));
    assert_eq!(String::from_utf8_lossy(&ps.stdout).trim(), "[]");
    assert!(!entry.exists(), "the dead launcher's entry is removed");
}
