//! `graspflow run` end to end, with real node processes: messages flow and can be tapped from
//! another process; a SIGKILLed node is restarted and the flow resumes; SIGINT leaves no node
//! process and no iceoryx2 service behind; a crash-looping node ends the run with its name; a
//! node with `start: after-ready` starts once the others said they are ready, and a node that
//! never does ends the run with its name.

use nix::sys::signal::{kill, Signal};
use nix::unistd::Pid;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

const GRASPFLOW: &str = env!("CARGO_BIN_EXE_graspflow");
const DEADLINE: Duration = Duration::from_secs(40);

struct Scenario {
    dir: PathBuf,
    prefix: String,
    rendezvous: String,
}

impl Scenario {
    fn new(name: &str) -> Self {
        let prefix = format!("gf-test-{name}-{}", std::process::id());
        let dir = std::env::temp_dir().join(&prefix);
        std::fs::create_dir_all(&dir).expect("scratch dir");
        let rendezvous = format!("unixsock-stream/{}", dir.join("zenoh.sock").display());
        Self { dir, prefix, rendezvous }
    }

    /// A pipeline: counter -> echo (relay) -> sink, the relay's output over iceoryx2.
    fn chain(&self, count: &str, relay_restart: &str) -> PathBuf {
        let text = format!(
            r#"bus:
  prefix: {prefix}
  zenoh: {{multicast_scouting: false, listen: ["{rendezvous}"]}}
topics:
  /relayed: {{backend: iceoryx2}}
nodes:
  - id: source
    program: counter
    params: {{rate_hz: 50{count}}}
    outputs: {{count: {{topic: /count}}}}
  - id: relay
    program: echo
    inputs: {{x: {{topic: /count}}}}
    outputs: {{x: {{topic: /relayed, type: std_msgs/msg/Header}}}}
    restart: {relay_restart}
  - id: sink
    program: sink
    inputs: {{in: {{topic: /relayed}}}}
"#,
            prefix = self.prefix,
            rendezvous = self.rendezvous,
        );
        self.write("chain.yaml", &text)
    }

    fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.dir.join(name);
        std::fs::write(&path, text).expect("write pipeline");
        path
    }

    fn launch(&self, pipeline: &Path, extra: &[&str]) -> (Child, Receiver<String>) {
        let mut child = Command::new(GRASPFLOW)
            .arg("run")
            .arg(pipeline)
            .args(["--run-dir", self.dir.join("runs").to_str().expect("utf-8")])
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start graspflow run");
        let (tx, rx) = channel();
        for stream in [
            Box::new(child.stdout.take().expect("stdout")) as Box<dyn std::io::Read + Send>,
            Box::new(child.stderr.take().expect("stderr")),
        ] {
            let tx = tx.clone();
            std::thread::spawn(move || {
                for line in BufReader::new(stream).lines().map_while(Result::ok) {
                    let _ = tx.send(line);
                }
            });
        }
        (child, rx)
    }

    fn tap(&self, args: &[&str]) -> std::process::Output {
        Command::new(GRASPFLOW)
            .arg("topic")
            .args(args)
            .args(["--prefix", &self.prefix, "--connect", &self.rendezvous])
            .output()
            .expect("run graspflow topic")
    }
}

/// Waits for a line containing `needle`, returning it.
fn expect_line(lines: &Receiver<String>, needle: &str) -> String {
    let deadline = Instant::now() + DEADLINE;
    while let Some(left) = deadline.checked_duration_since(Instant::now()) {
        match lines.recv_timeout(left) {
            Ok(line) if line.contains(needle) => return line,
            Ok(_) => {}
            Err(_) => break,
        }
    }
    panic!("no line containing {needle:?} within {DEADLINE:?}");
}

fn wait_exit(child: &mut Child) -> std::process::ExitStatus {
    let deadline = Instant::now() + DEADLINE;
    loop {
        if let Some(status) = child.try_wait().expect("wait") {
            return status;
        }
        assert!(Instant::now() < deadline, "graspflow run did not exit");
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn pid_in(line: &str) -> i32 {
    let pid =
        line.split("pid=").nth(1).and_then(|rest| rest.split_whitespace().next()).expect("pid= in line");
    pid.parse().expect("pid")
}

fn alive(pid: i32) -> bool {
    kill(Pid::from_raw(pid), None).is_ok()
}

#[test]
fn a_finite_source_ends_the_run_with_a_summary() {
    let s = Scenario::new("finite");
    let (mut child, lines) = s.launch(&s.chain(", count: 40", "{policy: never}"), &[]);
    expect_line(&lines, "every source node finished");
    let status = wait_exit(&mut child);
    assert!(status.success(), "{status}");
    let logs = std::fs::read_dir(s.dir.join("runs"))
        .expect("run dir")
        .next()
        .expect("one run")
        .expect("entry")
        .path();
    for node in ["source", "relay", "sink"] {
        assert!(logs.join(format!("{node}.log")).is_file(), "per-node log of {node}");
    }
}

#[test]
fn taps_see_the_flow_and_a_killed_node_is_restarted() {
    let s = Scenario::new("restart");
    let (mut child, lines) =
        s.launch(&s.chain("", "{policy: on-failure, max_restarts: 3, backoff_secs: 0.1}"), &[]);
    let relay_pid = pid_in(&expect_line(&lines, "started node=relay"));

    let echoed = s.tap(&["echo", "/relayed", "--count", "3", "--json", "--for", "30"]);
    assert!(echoed.status.success(), "{}", String::from_utf8_lossy(&echoed.stderr));
    let text = String::from_utf8_lossy(&echoed.stdout);
    // Images and long arrays are summarised; a header arrives whole.
    assert_eq!(text.lines().filter(|l| l.contains("\"frame_id\"")).count(), 3, "{text}");

    let hz = s.tap(&["hz", "/count", "--for", "2.5"]);
    assert!(
        String::from_utf8_lossy(&hz.stdout).contains("average rate"),
        "{}",
        String::from_utf8_lossy(&hz.stdout)
    );

    let listed = String::from_utf8_lossy(&s.tap(&["list"]).stdout).into_owned();
    assert!(
        listed.contains("/count") && listed.contains("std_msgs/msg/Header") && listed.contains("/relayed"),
        "{listed}"
    );

    kill(Pid::from_raw(relay_pid), Signal::SIGKILL).expect("SIGKILL relay");
    let restarted = pid_in(&expect_line(&lines, "started node=relay"));
    assert_ne!(restarted, relay_pid);
    let after = s.tap(&["echo", "/relayed", "--count", "2", "--json", "--for", "30"]);
    let resumed = String::from_utf8_lossy(&after.stdout);
    assert_eq!(resumed.lines().count(), 2, "the flow resumes after the restart: {resumed}");

    kill(Pid::from_raw(child.id() as i32), Signal::SIGINT).expect("SIGINT launcher");
    assert!(wait_exit(&mut child).success());
}

#[test]
fn sigint_leaves_no_process_and_no_shared_memory_behind() {
    let s = Scenario::new("sigint");
    let (mut child, lines) = s.launch(&s.chain("", "{policy: always}"), &[]);
    let pids: Vec<i32> = ["source", "relay", "sink"]
        .iter()
        .map(|n| pid_in(&expect_line(&lines, &format!("started node={n}"))))
        .collect();
    expect_line(&lines, "sink |  INFO sink received=");
    kill(Pid::from_raw(child.id() as i32), Signal::SIGINT).expect("SIGINT launcher");
    assert!(wait_exit(&mut child).success());
    for pid in pids {
        assert!(!alive(pid), "node process {pid} outlived the launcher");
    }
    let config = graspflow_transport::BusConfig {
        prefix: s.prefix.clone(),
        zenoh: graspflow_transport::ZenohConfig { multicast_scouting: false, ..Default::default() },
        ..Default::default()
    };
    let topics =
        graspflow_transport::Bus::new("gf-test-probe", config).list_topics(Duration::ZERO).expect("list");
    assert!(
        topics.iter().all(|t| t.backend != graspflow_transport::Backend::Iceoryx2),
        "left behind: {topics:?}"
    );
}

#[test]
fn a_crash_looping_node_stops_the_run_naming_it() {
    let s = Scenario::new("crash");
    let script = s.write("crash.sh", "#!/bin/sh\necho 'about to fail'\nexit 3\n");
    std::fs::set_permissions(&script, std::os::unix::fs::PermissionsExt::from_mode(0o755)).expect("chmod");
    let pipeline = s.write(
        "crash.yaml",
        &format!(
            r#"bus: {{prefix: {}, zenoh: {{multicast_scouting: false, listen: ["{}"]}}}}
nodes:
  - id: flaky
    path: ./crash.sh
    restart: {{policy: on-failure, max_restarts: 2, backoff_secs: 0.05}}
"#,
            s.prefix, s.rendezvous
        ),
    );
    let output = Command::new(GRASPFLOW)
        .arg("run")
        .arg(&pipeline)
        .args(["--run-dir", s.dir.join("runs").to_str().expect("utf-8")])
        .output()
        .expect("run");
    assert!(!output.status.success());
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("node flaky failed"), "{stderr}");
    assert!(stdout.matches("flaky | about to fail").count() == 3, "first start and 2 restarts: {stdout}");
}

#[test]
fn validate_and_graph_describe_the_pipeline() {
    let s = Scenario::new("validate");
    let pipeline = s.chain("", "{policy: never}");
    let out = Command::new(GRASPFLOW).arg("validate").arg(&pipeline).output().expect("validate");
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("3 nodes, 2 topics"));
    let out =
        Command::new(GRASPFLOW).args(["graph", "--format", "dot"]).arg(&pipeline).output().expect("graph");
    let dot = String::from_utf8_lossy(&out.stdout);
    assert!(dot.contains("\"relay\" -> \"sink\"") && dot.contains("iceoryx2"), "{dot}");
    let bad = s.write("bad.yaml", "nodes:\n  - id: a\n    program: counter\n    params: {rate_hz: -1}\n    outputs: {count: {topic: /x}}\n  - id: a\n    program: nope\n");
    let out = Command::new(GRASPFLOW).arg("validate").arg(&bad).output().expect("validate");
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.yaml:4:23")
            && err.contains("duplicate node id")
            && err.contains("no program \"nope\""),
        "every error: {err}"
    );
}

#[test]
fn every_committed_pipeline_validates() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/pipelines");
    let mut checked = 0;
    for entry in std::fs::read_dir(dir).expect("pipelines/").flatten() {
        let path = entry.path();
        if path.extension().is_some_and(|e| e == "yaml") {
            let out = Command::new(GRASPFLOW).arg("validate").arg(&path).output().expect("validate");
            assert!(out.status.success(), "{}: {}", path.display(), String::from_utf8_lossy(&out.stderr));
            checked += 1;
        }
    }
    assert!(checked >= 5, "only {checked} pipelines found");
}

/// The executor's table, broken two ways in a copy of the main pipeline: each refused with the
/// file, line and column of the value.
#[test]
fn a_table_of_negative_size_or_not_a_number_is_refused_where_it_is_written() {
    let s = Scenario::new("table");
    let main = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/pipelines/grasp_sim.yaml"))
        .expect("grasp_sim.yaml");
    assert!(main.contains("table_x_m: [0.12, 0.70]") && main.contains("table_top_z_m: 0.010"));
    // The YAML reader itself refuses a NaN, at its line and column; a reversed extent is the
    // validator's to refuse.
    let cases = [
        (
            "reversed.yaml",
            main.replace("table_x_m: [0.12, 0.70]", "table_x_m: [0.70, 0.12]"),
            "table_x_m",
            "node executor: parameter table_x_m must be [lower, upper]",
        ),
        (
            "nan.yaml",
            main.replace("table_top_z_m: 0.010", "table_top_z_m: .nan"),
            "table_top_z_m",
            "non-finite float `.nan`",
        ),
    ];
    for (name, text, param, why) in cases {
        let line = text.lines().position(|l| l.contains(&format!("{param}:"))).expect("the line") + 1;
        let file = s.write(name, &text);
        let out = Command::new(GRASPFLOW).arg("validate").arg(&file).output().expect("validate");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name}: {err}");
        let place = format!("{name}:{line}:");
        assert!(err.contains(&place) && err.contains(why), "{name}: expected {place} and {why:?}: {err}");
    }
}

/// A pipeline with a `start: after-ready` sink behind a node `slow` whose program is `script`.
fn held_behind(s: &Scenario, script: &str) -> PathBuf {
    let path = s.write("slow.sh", script);
    std::fs::set_permissions(&path, std::os::unix::fs::PermissionsExt::from_mode(0o755)).expect("chmod");
    s.write(
        "held.yaml",
        &format!(
            r#"bus: {{prefix: {}, zenoh: {{multicast_scouting: false, listen: ["{}"]}}}}
nodes:
  - id: source
    program: counter
    params: {{rate_hz: 50, count: 20}}
    outputs: {{count: {{topic: /count}}}}
  - id: slow
    path: ./slow.sh
  - id: sink
    program: sink
    start: after-ready
    inputs: {{in: {{topic: /count}}}}
"#,
            s.prefix, s.rendezvous
        ),
    )
}

#[test]
fn a_node_that_never_says_ready_holds_back_those_that_wait_and_is_named() {
    let s = Scenario::new("notready");
    let pipeline = held_behind(&s, "#!/bin/sh\nexec sleep 30\n");
    let (mut child, lines) = s.launch(&pipeline, &["--ready-timeout", "1"]);
    let failure = expect_line(&lines, "did not say ready");
    assert!(failure.contains("slow") && !failure.contains("source"), "{failure}");
    assert!(!wait_exit(&mut child).success());
    let runs = std::fs::read_dir(s.dir.join("runs")).expect("runs").flatten().next().expect("a run folder");
    assert!(!runs.path().join("sink.ready").exists(), "the sink was never started");
}

#[test]
fn a_node_that_waits_starts_once_the_others_are_ready() {
    let s = Scenario::new("ready");
    // Says ready after half a second as the SDK would (the mark named in its spec), then stays.
    let script = "#!/bin/sh\nsleep 0.5\nmark=$(sed -n 's/.*\"ready\": *\"\\([^\"]*\\)\".*/\\1/p' \"$2\")\n: > \"$mark\"\nexec sleep 30\n";
    let pipeline = held_behind(&s, script);
    let (mut child, lines) = s.launch(&pipeline, &["--for", "5"]);
    let ready = expect_line(&lines, "graph ready in");
    assert!(ready.contains("last: slow"), "{ready}");
    let started = expect_line(&lines, "node=sink");
    assert!(started.contains("started"), "{started}");
    let _ = wait_exit(&mut child);
}

/// A counter under `sched`, feeding a sink.
fn scheduled(s: &Scenario, sched: &str) -> PathBuf {
    s.write(
        "sched.yaml",
        &format!(
            r#"bus: {{prefix: {}, zenoh: {{multicast_scouting: false, listen: ["{}"]}}}}
nodes:
  - id: source
    program: counter
    params: {{rate_hz: 50}}
    outputs: {{count: {{topic: /count}}}}
    sched: {sched}
  - id: sink
    program: sink
    inputs: {{in: {{topic: /count}}}}
"#,
            s.prefix, s.rendezvous
        ),
    )
}

/// The scheduling policy of every thread of `pid` (field 41 of `/proc/PID/task/TID/stat`).
fn thread_policies(pid: i32) -> Vec<u32> {
    let tasks = std::fs::read_dir(format!("/proc/{pid}/task")).expect("the node's threads");
    let policy = |stat: String| {
        let after_name = stat.rsplit(')').next().unwrap_or_default().to_string();
        after_name.split_whitespace().nth(38).and_then(|f| f.parse().ok()).unwrap_or(u32::MAX)
    };
    tasks
        .flatten()
        .map(|t| policy(std::fs::read_to_string(t.path().join("stat")).unwrap_or_default()))
        .collect()
}

#[test]
fn a_node_runs_under_its_sched_in_every_thread_and_a_refusal_names_it() {
    let s = Scenario::new("sched");
    let pipeline = scheduled(&s, "{policy: fifo, priority: 10}");
    let (mut child, lines) = s.launch(&pipeline, &["--for", "4"]);
    let pid = pid_in(&expect_line(&lines, "node=source"));
    // The policy is set before the node starts its first thread: wait for a second one.
    let until = Instant::now() + DEADLINE;
    let mut policies = thread_policies(pid);
    while policies.len() < 2 && Instant::now() < until {
        std::thread::sleep(Duration::from_millis(20));
        policies = thread_policies(pid);
    }
    assert!(
        policies.len() > 1 && policies.iter().all(|p| *p == 1),
        "SCHED_FIFO (1) in every thread: {policies:?}"
    );
    let _ = wait_exit(&mut child);

    let refused = scheduled(&s, "{cpus: [4000]}");
    let output = Command::new(GRASPFLOW)
        .args([
            "run",
            refused.to_str().expect("utf-8"),
            "--run-dir",
            s.dir.join("runs").to_str().expect("utf-8"),
        ])
        .output()
        .expect("run");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "{stderr}");
    assert!(
        stderr.contains("node source: sched: cpus [4000]") && stderr.contains("if_denied: warn"),
        "{stderr}"
    );

    let warned = scheduled(&s, "{cpus: [4000], if_denied: warn}");
    let (mut child, lines) = s.launch(&warned, &["--for", "2"]);
    let warning = expect_line(&lines, "runs without it");
    assert!(warning.contains("source"), "{warning}");
    assert!(wait_exit(&mut child).success());
}
