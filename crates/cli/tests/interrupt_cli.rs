//! `regrasp collect` ended early, as real processes: SIGINT or SIGTERM (the file is closed
//! complete, with its summary, the exit code is the signal's and the printed command resumes
//! it), a second signal (an immediate stop, recovered by `--resume`), and a write that fails
//! mid-run (a file size limit, and a full tmpfs where one can be mounted). In each case
//! `--resume` ends with the bytes of the uninterrupted run.
#![cfg(unix)]

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::sync::{mpsc, OnceLock};
use std::time::{Duration, Instant};

use regrasp_sim::log::read_log;

/// Eight metal_bar grasps of seed 3 on one worker (about 0.2 s each in a debug build): long
/// enough to be stopped after the first.
const COLLECT: [&str; 9] = [
    "collect",
    "--objects",
    "metal_bar",
    "--grasps-per-object",
    "8",
    "--seed",
    "3",
    "--threads",
    "1",
];
const GRASPS: usize = 8;

fn command(out: &str, cwd: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_regrasp"));
    c.args(COLLECT).args(["--out", out]).current_dir(cwd);
    c
}

/// The bytes of the uninterrupted run (collected once for all tests).
fn reference() -> &'static [u8] {
    static REFERENCE: OnceLock<Vec<u8>> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let out = command("whole.mcap", dir.path()).output().unwrap();
        assert!(out.status.success(), "{out:?}");
        std::fs::read(dir.path().join("whole.mcap")).unwrap()
    })
}

/// A running collect whose stderr lines arrive on a channel.
struct Running {
    child: Child,
    stderr: mpsc::Receiver<String>,
    lines: Vec<String>,
}

impl Running {
    fn start(out: &str, cwd: &Path) -> Self {
        let mut child = command(out, cwd)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let pipe = child.stderr.take().unwrap();
        let (tx, stderr) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(pipe).lines().map_while(Result::ok) {
                let _ = tx.send(line);
            }
        });
        Self {
            child,
            stderr,
            lines: Vec::new(),
        }
    }

    fn signal(&self, signal: i32) {
        let pid = i32::try_from(self.child.id()).unwrap();
        // SAFETY: kill(2) on our own child's pid; no memory is involved.
        assert_eq!(unsafe { libc::kill(pid, signal) }, 0);
    }

    /// Waits for a stderr line containing `needle` (at most 60 s).
    fn wait_for_line(&mut self, needle: &str) {
        let deadline = Instant::now() + Duration::from_secs(60);
        while Instant::now() < deadline {
            if let Ok(line) = self.stderr.recv_timeout(Duration::from_millis(100)) {
                let found = line.contains(needle);
                self.lines.push(line);
                if found {
                    return;
                }
            }
        }
        panic!("no stderr line with {needle:?}: {:?}", self.lines);
    }

    /// Waits for the process; its exit code and every stderr line.
    fn finish(mut self) -> (Option<i32>, Vec<String>) {
        let status = self.child.wait().unwrap();
        self.lines.extend(self.stderr.iter());
        (status.code(), self.lines)
    }
}

/// Waits until the file at `path` holds at least one complete grasp (at most 60 s).
fn wait_for_a_grasp(path: &Path) {
    let deadline = Instant::now() + Duration::from_secs(60);
    while Instant::now() < deadline {
        if read_log(path).is_ok_and(|log| !log.grasps.is_empty()) {
            return;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    panic!("{}: no grasp written within 60 s", path.display());
}

/// The file reads to its end with the project's reader and with the official one (whose
/// summary section and footer must be there); the number of grasps.
fn assert_complete(path: &Path) -> usize {
    let log = read_log(path).unwrap();
    assert!(log.tail.is_none(), "{:?}", log.tail);
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("an MCAP summary");
    let messages: u64 = summary.stats.as_ref().map_or(0, |s| s.message_count);
    let read = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.map(|_| ()))
        .collect::<Result<Vec<()>, _>>()
        .unwrap();
    assert_eq!(read.len() as u64, messages);
    log.grasps.len()
}

/// The text after `marker` on the last stderr line, and that line.
fn after<'a>(lines: &'a [String], marker: &str) -> &'a str {
    let last = lines.last().map(String::as_str).unwrap_or_default();
    let Some((_, rest)) = last.split_once(marker) else {
        panic!("no {marker:?} on the last stderr line: {lines:?}");
    };
    rest
}

/// Runs the printed resume command in `cwd`; it must succeed.
fn run_resume(command: &str, cwd: &Path) -> Output {
    let out = Command::new("sh")
        .arg("-c")
        .arg(command)
        .current_dir(cwd)
        .output()
        .unwrap();
    assert!(out.status.success(), "{command}: {out:?}");
    out
}

fn stop_once_and_resume(signal: i32, name: &str, exit_code: i32) {
    let reference = reference();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut run = Running::start("run.mcap", d);
    wait_for_a_grasp(&d.join("run.mcap"));
    run.signal(signal);
    run.wait_for_line("finishing the grasps in flight");
    let (code, lines) = run.finish();
    assert_eq!(code, Some(exit_code), "{lines:?}");
    assert!(lines.iter().all(|l| !l.contains("panicked")), "{lines:?}");
    let line = lines.last().unwrap();
    assert!(line.starts_with(&format!("regrasp: interrupted by {name}: run.mcap holds ")));
    let held: usize = after(&lines, "holds ")
        .split_whitespace()
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap();
    assert!((1..GRASPS).contains(&held), "{line}");
    assert!(
        line.contains(&format!("of the run's {GRASPS} grasps")),
        "{line}"
    );
    assert_eq!(assert_complete(&d.join("run.mcap")), held);

    let resume = after(&lines, "resume with: ");
    assert!(resume.ends_with(" --resume"), "{resume}");
    run_resume(resume, d);
    assert!(std::fs::read(d.join("run.mcap")).unwrap() == reference);
    assert!(!d.join("run.mcap.lock").exists());
}

#[test]
fn sigint_closes_the_file_complete_and_resume_finishes_it() {
    stop_once_and_resume(libc::SIGINT, "SIGINT", 130);
}

#[test]
fn sigterm_closes_the_file_complete_and_resume_finishes_it() {
    stop_once_and_resume(libc::SIGTERM, "SIGTERM", 143);
}

#[test]
fn a_second_signal_stops_at_once_and_resume_recovers() {
    let reference = reference();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut run = Running::start("run.mcap", d);
    wait_for_a_grasp(&d.join("run.mcap"));
    run.signal(libc::SIGINT);
    run.wait_for_line("finishing the grasps in flight");
    run.signal(libc::SIGTERM);
    let (code, lines) = run.finish();
    assert_eq!(code, Some(143), "{lines:?}");
    let line = lines.last().unwrap();
    assert!(line.contains("SIGTERM again: stopping at once"), "{line}");
    // As after a kill: the complete grasps are there (no summary, or the summary of a close
    // that raced the signal), and `--resume` recovers the run.
    let kept = read_log(d.join("run.mcap")).unwrap().grasps.len();
    assert!((1..GRASPS).contains(&kept), "{kept}");
    run_resume(after(&lines, "resume with: "), d);
    assert!(std::fs::read(d.join("run.mcap")).unwrap() == reference);
}

/// Checks a collect that ended on a failed write: exit 2, one line naming the file and the
/// problem (`problem`), no panic, the grasps before it complete; then `--resume` (the printed
/// command, with room to write) ends with the uninterrupted bytes.
fn assert_write_failure_resumes(out: &Output, file: &Path, problem: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(
        stderr.starts_with("regrasp: error: run.mcap: cannot write: ") && stderr.contains(problem),
        "{stderr}"
    );
    let held: usize = stderr
        .split_once("it holds the ")
        .and_then(|(_, rest)| rest.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no grasp count: {stderr}"));
    assert!((1..GRASPS).contains(&held), "{stderr}");
    assert_eq!(read_log(file).unwrap().grasps.len(), held);
    let resume = stderr
        .trim_end()
        .split_once("resume with: ")
        .map(|(_, c)| c)
        .unwrap();
    run_resume(resume, file.parent().unwrap());
    assert!(std::fs::read(file).unwrap() == reference());
}

/// A file size limit (RLIMIT_FSIZE, SIGXFSZ ignored) at 5/8 of the run's bytes: every
/// write past it fails with EFBIG, as a full disk fails with ENOSPC.
#[test]
fn a_write_that_fails_mid_run_is_one_line_and_the_file_resumes() {
    let reference = reference();
    let limit_bytes = (reference.len() * 5 / 8) as libc::rlim_t;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut cmd = command("run.mcap", d);
    use std::os::unix::process::CommandExt;
    // SAFETY: between fork and exec only async-signal-safe calls (setrlimit, signal), on the
    // child's own limits and dispositions (an ignored signal stays ignored across exec).
    unsafe {
        cmd.pre_exec(move || {
            let limit = libc::rlimit {
                rlim_cur: limit_bytes,
                rlim_max: limit_bytes,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            Ok(())
        });
    }
    let out = cmd.output().unwrap();
    assert_write_failure_resumes(&out, &d.join("run.mcap"), "File too large");
}

/// A tmpfs too small for the run, mounted in a mount namespace of its own (`unshare`; skipped
/// where that is not allowed, e.g. without root).
#[test]
fn a_full_disk_mid_run_is_one_line_and_the_file_resumes() {
    let reference = reference();
    let probe = Command::new("unshare")
        .args([
            "--mount",
            "sh",
            "-c",
            "mount -t tmpfs -o size=64k tmpfs /mnt",
        ])
        .output();
    if !probe.is_ok_and(|o| o.status.success()) {
        eprintln!("SKIP: cannot mount a tmpfs in a mount namespace (needs root and unshare)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("small")).unwrap();
    // Room for the lock file's page and about half the run.
    let size_kib = reference.len() * 5 / 8 / 1024 + 4;
    let script = format!(
        "mount -t tmpfs -o size={size_kib}k tmpfs small && cd small && \"$0\" \"$@\"; rc=$?; \
         cp run.mcap ../run.mcap; exit $rc"
    );
    let out = Command::new("unshare")
        .args([
            "--mount",
            "sh",
            "-c",
            &script,
            env!("CARGO_BIN_EXE_regrasp"),
        ])
        .args(COLLECT)
        .args(["--out", "run.mcap"])
        .current_dir(d)
        .output()
        .unwrap();
    assert_write_failure_resumes(&out, &d.join("run.mcap"), "No space left on device");
}
