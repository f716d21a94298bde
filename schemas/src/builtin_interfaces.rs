//! `builtin_interfaces`: ROS 2 time stamps and durations.

use serde::{Deserialize, Serialize};

const NANOS_PER_SEC: u64 = 1_000_000_000;

/// A point in time (ROS 2 `builtin_interfaces/msg/Time`), seconds and nanoseconds since the epoch.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

impl Time {
    /// Saturates at the largest time a signed 32-bit second count holds (year 2038).
    pub fn from_nanos(stamp_nanos: u64) -> Self {
        let sec = (stamp_nanos / NANOS_PER_SEC).min(i32::MAX as u64) as i32;
        Self { sec, nanosec: (stamp_nanos % NANOS_PER_SEC) as u32 }
    }

    /// Times before the epoch count as zero.
    pub fn as_nanos(&self) -> u64 {
        u64::try_from(self.sec).unwrap_or(0) * NANOS_PER_SEC + u64::from(self.nanosec)
    }

    /// The current wall-clock time.
    pub fn now() -> Self {
        let since_epoch =
            std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
        Self::from_nanos(since_epoch.as_nanos().min(u128::from(u64::MAX)) as u64)
    }
}

/// A span of time (ROS 2 `builtin_interfaces/msg/Duration`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Duration {
    pub sec: i32,
    pub nanosec: u32,
}

impl Duration {
    pub fn from_secs_f64(duration_secs: f64) -> Self {
        let whole = duration_secs.floor();
        let nanosec = ((duration_secs - whole) * 1e9).round().min(999_999_999.0) as u32;
        Self { sec: whole as i32, nanosec }
    }

    pub fn as_secs_f64(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}
