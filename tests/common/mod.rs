//! Helpers shared by the end-to-end tests (each test file includes this module).

use std::process::{Child, Output};
use std::time::{Duration, Instant};

/// Waits for `child` up to `deadline` from now, killing it (and failing) if it overruns.
pub fn finish(mut child: Child, what: &str, deadline: Duration) -> Output {
    let until = Instant::now() + deadline;
    while child.try_wait().expect("wait").is_none() {
        if Instant::now() >= until {
            let _ = child.kill();
            panic!("{what} did not end within {deadline:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().expect("output")
}
