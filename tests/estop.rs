//! The e-stop holds for an executor that was not running when it was published: the main job
//! (`pipelines/grasp_sim.yaml`, whose `/estop` is latched) with the executor restarted 6 s after a
//! SIGKILL; the stop is published while no executor exists. The new executor comes up stopped:
//! it executes nothing and no set-point reaches the arm until the release, after which the arm
//! moves again.

mod common;

use common::hosts::{run_log, scratch, wait_until, GRASPFLOW};
use common::watched::{pid_in, Watched};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

const DEADLINE: Duration = Duration::from_secs(240);
const RESTART: &str = "    restart: {policy: on-failure, max_restarts: 1, backoff_secs: 6}\n";

/// The main job on a bus of its own, its executor restarted once, 6 s after it dies.
fn pipeline(dir: &Path, prefix: &str) -> std::path::PathBuf {
    let path = common::isolated_grasp_sim(dir, prefix);
    let text = std::fs::read_to_string(&path).expect("the isolated pipeline");
    let executor = "  - id: executor\n    program: executor\n    restart: {policy: on-failure, max_restarts: 3, backoff_secs: 0.2}\n";
    assert!(text.contains(executor), "the executor's entry changed: update this test");
    let slow = format!("  - id: executor\n    program: executor\n{RESTART}");
    std::fs::write(&path, text.replace(executor, &slow)).expect("write pipeline");
    path
}

/// `graspflow run` of the main job for many trials, its lines watched.
fn launch(pipeline: &Path, dir: &Path) -> Watched {
    let mut command = Command::new(GRASPFLOW);
    command.arg("run").arg(pipeline).args(["--set", "trials.count=1000", "--run-dir"]).arg(dir.join("runs"));
    Watched::spawn(command, DEADLINE)
}

/// The pid of the executor's next start.
fn executor_start(launcher: &Watched) -> Option<i32> {
    launcher.next_line("started node=executor").as_deref().and_then(pid_in)
}

struct Bus<'a> {
    prefix: &'a str,
    rendezvous: String,
}

impl Bus<'_> {
    fn topic(&self, args: &[&str]) -> std::process::Output {
        let mut command = Command::new(GRASPFLOW);
        command.arg("topic").args(args).args(["--prefix", self.prefix, "--connect", &self.rendezvous]);
        let child = command.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("graspflow topic");
        common::finish(child, "graspflow topic", Duration::from_secs(60))
    }

    fn estop(&self, engaged: bool) {
        let data = format!(r#"{{"data": {engaged}}}"#);
        let published =
            self.topic(&["pub", "/estop", "std_msgs/msg/Bool", &data, "--times", "3", "--rate", "10"]);
        assert!(published.status.success(), "topic pub /estop: {}", common::hosts::text(&published));
    }

    /// How many set-points reach `/joint_commands` within `secs` (up to `count`).
    fn set_points(&self, count: u32, secs: u32) -> usize {
        let echoed = self.topic(&[
            "echo",
            "/joint_commands",
            "--json",
            "--count",
            &count.to_string(),
            "--for",
            &secs.to_string(),
        ]);
        String::from_utf8_lossy(&echoed.stdout).lines().filter(|l| l.contains("\"position\"")).count()
    }
}

/// What the executor's current process logged (after the last start).
fn current_executor_log(runs: &Path) -> String {
    let log = run_log(runs, "executor.log").unwrap_or_default();
    log.rfind("INFO started").map(|at| log[at..].to_string()).unwrap_or_default()
}

#[test]
fn a_stop_published_while_no_executor_runs_holds_the_next_one_until_released() {
    let (dir, prefix) = scratch("estop");
    let pipeline = pipeline(&dir, &prefix);
    let launcher = launch(&pipeline, &dir);
    let runs = dir.join("runs");
    let executor = executor_start(&launcher).expect("the executor's start");
    wait_until("a first grasp", || {
        run_log(&runs, "trials.log").is_some_and(|l| l.contains("success trial="))
    });
    let bus =
        Bus { prefix: &prefix, rendezvous: format!("unixsock-stream/{}", dir.join("zenoh.sock").display()) };

    let killed = Command::new("kill").args(["-KILL", &executor.to_string()]).status();
    assert!(killed.is_ok_and(|s| s.success()), "SIGKILL the executor");
    bus.estop(true);
    let restarted = executor_start(&launcher).expect("the executor's restart");
    assert_ne!(restarted, executor);
    wait_until("the restarted executor to take the latched stop", || {
        current_executor_log(&runs).contains("emergency stop engaged")
    });
    let latched = format!("latched topic {prefix}/estop: took its last sample from the latch");
    assert!(
        current_executor_log(&runs).contains(&latched),
        "the stop did not come from the latch (published after the restart?): {}",
        current_executor_log(&runs)
    );
    assert_eq!(bus.set_points(1, 5), 0, "a set-point reached the arm while the stop held");

    bus.estop(false);
    wait_until("the release", || current_executor_log(&runs).contains("emergency stop released"));
    assert!(bus.set_points(1, 60) >= 1, "the arm did not move again after the release");
    let log = current_executor_log(&runs);
    let held = &log[..log.find("emergency stop released").expect("released")];
    assert!(!held.contains("state=executing"), "the restarted executor executed a plan while stopped: {log}");
    assert!(held.contains("emergency stop engaged"), "{log}");

    drop(launcher);
    let _ = std::fs::remove_dir_all(&dir);
}
