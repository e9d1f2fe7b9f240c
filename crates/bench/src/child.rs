//! Running one child process under a wall-clock limit and measuring it: wall time, CPU
//! time and peak resident memory.
//!
//! The child's peak memory is its `ru_maxrss` from `wait4(2)`, the kernel's own
//! high-water mark of the resident set (exact, unlike polling `/proc/<pid>/status`,
//! which can miss a peak between two reads). The wall time runs from just before
//! `spawn` to the return of `wait4`, so it includes process start-up and the reading
//! and writing of artifacts, as a `make` user sees it. A watchdog thread kills the child
//! when the limit passes; the result then says so and carries no figures but the time.

use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// How a child ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ended {
    /// Exited with this code.
    Exit(i32),
    /// Killed by the watchdog when the limit passed.
    TimedOut,
    /// Killed by another signal.
    Signal(i32),
}

/// What one run of a child cost.
#[derive(Debug, Clone)]
pub struct Measured {
    /// How it ended.
    pub ended: Ended,
    /// Wall-clock seconds from spawn to reaping.
    pub wall_s: f64,
    /// User + system CPU seconds.
    pub cpu_s: f64,
    /// Peak resident set, bytes.
    pub peak_rss_bytes: u64,
    /// Everything it printed on stdout.
    pub stdout: String,
    /// Everything it printed on stderr.
    pub stderr: String,
}

impl Measured {
    /// True if it exited with 0.
    pub fn ok(&self) -> bool {
        self.ended == Ended::Exit(0)
    }

    /// Its stdout as one JSON object (the `--json` summary of an `mps` command).
    pub fn json(&self) -> Option<serde_json::Value> {
        serde_json::from_str(self.stdout.trim()).ok()
    }

    /// Its first `error:` line, or the last line of stderr.
    pub fn error_line(&self) -> String {
        let lines: Vec<&str> = self.stderr.lines().collect();
        lines.iter().find(|l| l.starts_with("error:")).or(lines.last()).map(|l| l.to_string()).unwrap_or_default()
    }
}

/// Runs `cmd` to completion or until `limit` passes. stdout and stderr go to files in
/// `scratch` (a pipe that nobody reads could stall a chatty child and distort its time).
pub fn run(cmd: &mut Command, limit: Duration, scratch: &Path) -> std::io::Result<Measured> {
    let out_path = scratch.join("child.stdout");
    let err_path = scratch.join("child.stderr");
    cmd.stdin(Stdio::null()).stdout(std::fs::File::create(&out_path)?).stderr(std::fs::File::create(&err_path)?);
    let started = Instant::now();
    let child = cmd.spawn()?;
    let pid = child.id() as libc::pid_t;
    let (done, watch) = mpsc::channel::<()>();
    let watchdog = std::thread::spawn(move || {
        if watch.recv_timeout(limit).is_err() {
            // SAFETY: plain syscall; the child is not reaped until wait4 below returns,
            // and the main thread signals `done` right after it does.
            unsafe { libc::kill(pid, libc::SIGKILL) };
            true
        } else {
            false
        }
    });
    let (status, usage) = wait4(pid)?;
    let wall_s = started.elapsed().as_secs_f64();
    let _ = done.send(());
    let killed = watchdog.join().unwrap_or(false);
    let ended = if libc::WIFEXITED(status) {
        Ended::Exit(libc::WEXITSTATUS(status))
    } else if killed {
        Ended::TimedOut
    } else {
        Ended::Signal(libc::WTERMSIG(status))
    };
    let secs = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    Ok(Measured {
        ended,
        wall_s,
        cpu_s: secs(usage.ru_utime) + secs(usage.ru_stime),
        // Linux reports ru_maxrss in KiB.
        peak_rss_bytes: usage.ru_maxrss.max(0) as u64 * 1024,
        stdout: std::fs::read_to_string(&out_path).unwrap_or_default(),
        stderr: std::fs::read_to_string(&err_path).unwrap_or_default(),
    })
}

/// Blocks until `pid` ends, retrying on EINTR; returns its status and resource usage.
fn wait4(pid: libc::pid_t) -> std::io::Result<(i32, libc::rusage)> {
    let mut status = 0;
    // SAFETY: rusage is plain old data; wait4 fills it.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    loop {
        // SAFETY: valid pointers to locals; pid is our own child.
        let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
        if r == pid {
            return Ok((status, usage));
        }
        let e = std::io::Error::last_os_error();
        if e.kind() != std::io::ErrorKind::Interrupted {
            return Err(e);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measures_a_quick_child() {
        let dir = std::env::temp_dir().join(format!("mps-bench-quick-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let m = run(Command::new("sh").args(["-c", "echo '{\"a\": 1}'"]), Duration::from_secs(10), &dir).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(m.ok());
        assert_eq!(m.json().unwrap()["a"], 1);
        assert!(m.peak_rss_bytes > 0);
    }

    #[test]
    fn kills_a_child_past_its_limit() {
        let dir = std::env::temp_dir().join(format!("mps-bench-limit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let m = run(Command::new("sleep").arg("30"), Duration::from_millis(200), &dir).unwrap();
        assert_eq!(m.ended, Ended::TimedOut);
        assert!(m.wall_s < 5.0);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
