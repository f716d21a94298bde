//! Helpers for the tests that run `pipelines/grasp_sim_two_hosts.yaml` as two launchers, on one
//! machine (`two_hosts.rs`) or in network namespaces (`netns.rs`): `ns` names the namespace a
//! command runs in (`ip netns exec`), `None` this one.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

pub const GRASPFLOW: &str = env!("CARGO_BIN_EXE_graspflow");
pub const DEADLINE: Duration = Duration::from_secs(240);

/// `graspflow`, in the network namespace `ns` when one is named.
pub fn graspflow(ns: Option<&str>) -> Command {
    match ns {
        None => Command::new(GRASPFLOW),
        Some(ns) => {
            let mut command = Command::new("ip");
            command.args(["netns", "exec", ns, GRASPFLOW]);
            command
        }
    }
}

/// The committed two-host pipeline on a bus prefix of its own, and the robot's rendezvous.
pub fn isolated(dir: &Path, prefix: &str) -> (PathBuf, String) {
    let committed =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/pipelines/grasp_sim_two_hosts.yaml"))
            .expect("read pipelines/grasp_sim_two_hosts.yaml");
    let text = committed.replace("  prefix: grasp-sim-2h\n", &format!("  prefix: {prefix}\n"));
    assert_ne!(text, committed, "the pipeline's bus section changed: update this test");
    let path = dir.join("pipeline.yaml");
    std::fs::write(&path, text).expect("write pipeline");
    (path, format!("unixsock-stream/{}", dir.join("robot.sock").display()))
}

/// A scratch folder and a bus prefix of the test's own.
pub fn scratch(name: &str) -> (PathBuf, String) {
    let prefix = format!("gf-test-{name}-{}", std::process::id());
    let dir = std::env::temp_dir().join(&prefix);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    (dir, prefix)
}

/// `graspflow run PIPELINE --host HOST ARGS... --run-dir DIR/runs`, not yet started.
pub fn run_command(ns: Option<&str>, pipeline: &Path, dir: &Path, host: &str, args: &[&str]) -> Command {
    let mut command = graspflow(ns);
    command.arg("run").arg(pipeline).args(["--host", host]).args(args).arg("--run-dir").arg(dir.join("runs"));
    command
}

/// [`run_command`] on this machine, started with its output piped.
pub fn launcher(pipeline: &Path, dir: &Path, host: &str, args: &[&str]) -> Launcher {
    let child = run_command(None, pipeline, dir, host, args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("graspflow run");
    Launcher { child: Some(child) }
}

/// A launcher that is ended when the test lets go of it without waiting for it (an assertion
/// failed): interrupted, then killed past [`GRACE`], so that no graph outlives its test.
pub struct Launcher {
    child: Option<Child>,
}

/// How long an abandoned launcher is given to end its nodes after the interrupt.
const GRACE: Duration = Duration::from_secs(10);

impl Launcher {
    pub fn id(&self) -> u32 {
        self.child.as_ref().map_or(0, Child::id)
    }

    /// Waits for the launcher to end by itself ([`super::finish`]).
    pub fn finish(mut self, what: &str) -> Output {
        super::finish(self.child.take().expect("a launcher not yet waited for"), what, DEADLINE)
    }
}

impl Drop for Launcher {
    fn drop(&mut self) {
        let Some(mut child) = self.child.take() else { return };
        let _ = Command::new("kill").args(["-INT", &child.id().to_string()]).status();
        let until = Instant::now() + GRACE;
        while child.try_wait().ok().flatten().is_none() && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(100));
        }
        let _ = child.kill();
        let _ = child.wait();
    }
}

pub fn text(output: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr))
}

/// The text of `file` in the first of the launchers' run folders under `runs` that has it.
pub fn run_log(runs: &Path, file: &str) -> Option<String> {
    std::fs::read_dir(runs)
        .into_iter()
        .flatten()
        .flatten()
        .find_map(|run| std::fs::read_to_string(run.path().join(file)).ok())
}

/// Waits until a launcher's run folder's `file` holds `needle`.
pub fn wait_for_log(runs: &Path, file: &str, needle: &str) {
    wait_until(&format!("{file} under {} to say {needle:?}", runs.display()), || {
        run_log(runs, file).is_some_and(|log| log.contains(needle))
    });
}

/// Waits until `done` holds, failing past [`DEADLINE`].
pub fn wait_until(what: &str, mut done: impl FnMut() -> bool) {
    let until = Instant::now() + DEADLINE;
    while !done() {
        assert!(Instant::now() < until, "waited {DEADLINE:?} for {what}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// `graspflow certs init` for the two hosts and an operator, under `dir`.
pub fn make_certs(dir: &Path) -> PathBuf {
    let certs = dir.join("certs");
    let made = graspflow(None)
        .args(["certs", "init", "--hosts", "robot,workstation", "--operator", "operator", "--out"])
        .arg(&certs)
        .output()
        .expect("certs init");
    assert!(made.status.success(), "{}", text(&made));
    certs
}

/// A UDP port free a moment ago (QUIC runs over UDP).
pub fn free_udp_port() -> u16 {
    std::net::UdpSocket::bind(("127.0.0.1", 0)).and_then(|s| s.local_addr()).expect("a free port").port()
}

/// One `graspflow topic pub` from outside the graph.
pub struct Intrusion<'a> {
    pub endpoint: &'a str,
    pub prefix: &'a str,
    pub certs: &'a Path,
    /// The certificate presented, or none.
    pub identity: Option<&'a str>,
}

impl Intrusion<'_> {
    /// Publishes `json` (of type `ty`) on `topic` three times from `ns`: whether the client
    /// connected and published (not whether anything was delivered).
    pub fn publish(&self, ns: Option<&str>, topic: &str, ty: &str, json: &str) -> bool {
        let mut command = graspflow(ns);
        command.args(["topic", "pub", topic, ty, json, "--times", "3", "--rate", "10"]);
        command.args(["--connect", self.endpoint, "--prefix", self.prefix]);
        if let Some(identity) = self.identity {
            command.arg("--certs").arg(self.certs).args(["--identity", identity]);
        }
        let child =
            command.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("graspflow topic pub");
        super::finish(child, "graspflow topic pub", Duration::from_secs(60)).status.success()
    }
}
