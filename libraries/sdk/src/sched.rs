//! How the OS schedules a node's process, as its pipeline asks (`sched:`): a real-time policy and
//! priority, the CPUs it may run on, its memory locked in RAM. A node applies it first thing, before
//! it starts any thread, so every thread it starts inherits it; the launcher tries the same on a
//! thread of its own before it starts the node, so a machine that does not allow it fails the
//! launch with the node's name and why (or, with `if_denied: warn`, warns and runs without).

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SchedPolicy {
    /// The ordinary time-shared policy (`SCHED_OTHER`).
    #[default]
    Other,
    /// Real-time first-in first-out (`SCHED_FIFO`).
    Fifo,
    /// Real-time round robin (`SCHED_RR`).
    Rr,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IfDenied {
    /// The launch fails, naming the node and what was refused.
    #[default]
    Fail,
    /// A warning, and the node runs with what the machine allows.
    Warn,
}

/// A node's scheduling, validated (`priority` 1..=99 under fifo and rr, 0 under other).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Sched {
    pub policy: SchedPolicy,
    pub priority: i32,
    /// CPU numbers; empty: any.
    #[serde(default)]
    pub cpus: Vec<usize>,
    #[serde(default)]
    pub lock_memory: bool,
    #[serde(default)]
    pub if_denied: IfDenied,
}

/// What the machine refused.
#[derive(Debug, thiserror::Error)]
pub enum SchedError {
    #[error("policy {policy:?} priority {priority}: {source} (needs CAP_SYS_NICE, or an RLIMIT_RTPRIO of at least {priority}: `ulimit -r`)")]
    Policy { policy: SchedPolicy, priority: i32, source: std::io::Error },
    #[error("cpus {cpus:?}: {source} (the CPUs this machine lets the process use: `taskset -p $$`)")]
    Cpus { cpus: Vec<usize>, source: std::io::Error },
    #[error("lock_memory: {source} (needs CAP_IPC_LOCK, or an unlimited RLIMIT_MEMLOCK: `ulimit -l`)")]
    LockMemory { source: std::io::Error },
}

impl Sched {
    /// Applies the policy and the CPUs to the calling thread and, with `lock_memory`, locks the
    /// process's memory; the first refusal ends it.
    pub fn apply(&self) -> Result<(), SchedError> {
        self.apply_policy()?;
        self.apply_cpus()?;
        if self.lock_memory {
            lock_memory()?;
        }
        Ok(())
    }

    /// Whether this process may apply it: tried on a thread of its own, which then ends (locked
    /// memory is unlocked again).
    pub fn probe(&self) -> Result<(), SchedError> {
        let sched = self.clone();
        let tried = std::thread::spawn(move || {
            let applied = sched.apply_policy().and_then(|()| sched.apply_cpus());
            if sched.lock_memory && applied.is_ok() {
                return lock_memory().map(|()| unlock_memory());
            }
            applied
        });
        tried.join().unwrap_or(Ok(()))
    }

    #[allow(unsafe_code)]
    fn apply_policy(&self) -> Result<(), SchedError> {
        let policy = match self.policy {
            SchedPolicy::Other => libc::SCHED_OTHER,
            SchedPolicy::Fifo => libc::SCHED_FIFO,
            SchedPolicy::Rr => libc::SCHED_RR,
        };
        let param = libc::sched_param { sched_priority: self.priority };
        // SAFETY: `param` is a valid sched_param for the call's duration; pid 0 is this thread.
        let status = unsafe { libc::sched_setscheduler(0, policy, &param) };
        if status == 0 {
            return Ok(());
        }
        let source = std::io::Error::last_os_error();
        Err(SchedError::Policy { policy: self.policy, priority: self.priority, source })
    }

    #[allow(unsafe_code)]
    fn apply_cpus(&self) -> Result<(), SchedError> {
        if self.cpus.is_empty() {
            return Ok(());
        }
        let refused = |source| SchedError::Cpus { cpus: self.cpus.clone(), source };
        if self.cpus.iter().any(|cpu| *cpu >= libc::CPU_SETSIZE as usize) {
            return Err(refused(std::io::Error::from_raw_os_error(libc::EINVAL)));
        }
        // SAFETY: a zeroed cpu_set_t is the empty set; CPU_SET writes inside it (the numbers are
        // below CPU_SETSIZE); the call reads `size_of` bytes of it; pid 0 is this thread.
        let status = unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            for cpu in &self.cpus {
                libc::CPU_SET(*cpu, &mut set);
            }
            libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set)
        };
        if status == 0 {
            return Ok(());
        }
        Err(refused(std::io::Error::last_os_error()))
    }
}

#[allow(unsafe_code)]
fn lock_memory() -> Result<(), SchedError> {
    // SAFETY: mlockall takes flags only.
    if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } == 0 {
        return Ok(());
    }
    Err(SchedError::LockMemory { source: std::io::Error::last_os_error() })
}

#[allow(unsafe_code)]
fn unlock_memory() {
    // SAFETY: munlockall takes no arguments.
    unsafe { libc::munlockall() };
}
