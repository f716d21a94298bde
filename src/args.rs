//! Argument values that several commands take.

use anyhow::Result;
use std::time::Duration;

/// A flag's seconds as a duration; a negative or non-finite value is an error naming the flag.
pub fn seconds(flag: &str, secs: f64) -> Result<Duration> {
    Duration::try_from_secs_f64(secs)
        .map_err(|_| anyhow::anyhow!("{flag} must be a number of seconds, 0 or more, not {secs}"))
}
