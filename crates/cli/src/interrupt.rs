//! How a long run (`collect`, `eval regrasp`) ends early: SIGINT or SIGTERM, of which the first
//! asks the run to stop cleanly and a second stops the process at once; or a write that fails
//! ([`write_failure`]: disk full, file too large).
//!
//! [`Interrupt::install`] starts a thread that waits for the two signals (`signal-hook`'s
//! iterator: the handler only writes to a pipe, everything else runs on that ordinary thread).
//! On the first signal it sets a stop flag, which the run polls (no new grasp is handed out,
//! the ones in flight are finished and written, the output is closed complete), and tells the
//! user so on stderr. On a second signal it exits at once with that signal's code, leaving the
//! output as a kill would (a collect file then recovers with `--resume`).
//!
//! A run that stopped early returns an [`Interrupted`] error; `main` prints its one line (how
//! much is in the output, the exact command that continues it) and exits with the signal's
//! conventional code, 128 + its number (130 for SIGINT, 143 for SIGTERM).

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::sync::Arc;

use anyhow::{Context, Result};
use regrasp_sim::log::GraspFile;
use regrasp_sim::SimError;

/// A signal that stopped a run: its name and the exit code it calls for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Received {
    /// `SIGINT` or `SIGTERM`.
    pub name: &'static str,
    /// The conventional exit code: 128 + the signal's number.
    pub exit_code: i32,
}

impl Received {
    fn of(signal: i32) -> Self {
        Self {
            name: signal_name(signal),
            exit_code: 128 + signal,
        }
    }
}

/// The stop request of a run, set by the first SIGINT or SIGTERM once [`Interrupt::install`]ed.
///
/// The handlers stay installed for the rest of the process (dropping this does not restore the
/// default actions); a signal after the run is over only sets the flag again, and a second one
/// still exits at once.
#[derive(Debug)]
pub struct Interrupt {
    stop: Arc<AtomicBool>,
    signal: Arc<AtomicI32>,
}

impl Interrupt {
    /// Catches SIGINT and SIGTERM from now on. On the first, `on_first` runs (on the signal
    /// thread: it should only print, e.g. through the progress bar) after the stop flag is set;
    /// on a second, `second_note` is printed (`regrasp: SIGINT again: stopping at once; NOTE`)
    /// and the process exits with that signal's code.
    ///
    /// # Errors
    /// The handlers or their thread cannot be set up.
    pub fn install(
        on_first: impl Fn(Received) + Send + 'static,
        second_note: String,
    ) -> Result<Self> {
        let stop = Arc::new(AtomicBool::new(false));
        let signal = Arc::new(AtomicI32::new(0));
        platform::spawn_listener(
            Arc::clone(&stop),
            Arc::clone(&signal),
            on_first,
            second_note,
        )
        .context("cannot install the SIGINT/SIGTERM handlers")?;
        Ok(Self { stop, signal })
    }

    /// [`Self::install`] for a run showing `bar`: the first signal is acknowledged above the
    /// bar as `regrasp: SIGNAL: finishing the grasps in flight, then THEN (SIGNAL again stops
    /// at once)`.
    ///
    /// # Errors
    /// As [`Self::install`].
    pub fn install_with_progress(
        bar: &indicatif::ProgressBar,
        then: String,
        second_note: String,
    ) -> Result<Self> {
        let bar = bar.clone();
        Self::install(
            move |first| {
                bar.suspend(|| {
                    eprintln!(
                        "regrasp: {}: finishing the grasps in flight, then {then} ({} again \
                         stops at once)",
                        first.name, first.name
                    );
                });
            },
            second_note,
        )
    }

    /// The flag the run polls: set once the first signal has come.
    pub fn stop_flag(&self) -> &AtomicBool {
        &self.stop
    }

    /// The first signal, if one has come.
    pub fn received(&self) -> Option<Received> {
        match self.signal.load(Ordering::SeqCst) {
            0 => None,
            s => Some(Received::of(s)),
        }
    }
}

/// A run stopped by a signal before it was done, with the line that says what it left and how
/// to continue; `main` prints the line (`regrasp: LINE`) and exits with `exit_code`.
#[derive(Debug)]
pub struct Interrupted {
    /// What the run left and how to continue it, one line.
    pub line: String,
    /// The exit code: the signal's (128 + its number).
    pub exit_code: i32,
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.line)
    }
}

impl std::error::Error for Interrupted {}

/// The command line of this process with `--resume` added (if it is not there), quoted for a
/// POSIX shell: the exact command that continues the run, from the same folder.
pub fn resume_command() -> String {
    let mut args: Vec<String> = crate::host::args()
        .into_iter()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    if !args.iter().skip(1).any(|a| a == "--resume") {
        args.push("--resume".to_string());
    }
    shell_words(&args)
}

/// `words` joined by spaces, each quoted for a POSIX shell where it needs it.
pub fn shell_words(words: &[String]) -> String {
    words
        .iter()
        .map(|w| shell_quote(w))
        .collect::<Vec<_>>()
        .join(" ")
}

fn shell_quote(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-+=/.,:@%".contains(c));
    if plain {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// SIGINT's and SIGTERM's numbers (the same on every POSIX system).
const SIGINT: i32 = 2;
const SIGTERM: i32 = 15;

fn signal_name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}

/// The error of a failed `collect`. A write to `out` that failed (disk full, file too large,
/// I/O error) says so on one line with how many complete grasps the file keeps and how to
/// resume; any other error keeps its own message.
pub fn write_failure(e: SimError, out: &Path) -> anyhow::Error {
    match &e {
        SimError::Io { path, source } if path == out => {
            let kept = complete_grasps(out);
            let resume = if kept > 0 {
                format!(
                    "; it holds the {kept} grasps completed before, resume with: {}",
                    resume_command()
                )
            } else {
                String::new()
            };
            anyhow::anyhow!("{}: cannot write: {source}{resume}", out.display())
        }
        _ => anyhow::Error::new(e).context(format!("collect into {}", out.display())),
    }
}

/// How many complete grasps the log at `path` holds (0 if it cannot be read).
fn complete_grasps(path: &Path) -> usize {
    let Ok(mut file) = GraspFile::open(path) else {
        return 0;
    };
    let mut n = 0;
    while let Some(Ok(_)) = file.next_raw() {
        n += 1;
    }
    n
}

#[cfg(unix)]
mod platform {
    use super::{Received, SIGNALS};
    use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
    use std::sync::Arc;

    pub(super) fn spawn_listener(
        stop: Arc<AtomicBool>,
        signal: Arc<AtomicI32>,
        on_first: impl Fn(Received) + Send + 'static,
        second_note: String,
    ) -> std::io::Result<()> {
        let mut signals = signal_hook::iterator::Signals::new(SIGNALS)?;
        std::thread::Builder::new()
            .name("regrasp-signals".into())
            .spawn(move || {
                for s in signals.forever() {
                    if stop.load(Ordering::SeqCst) {
                        let again = Received::of(s);
                        eprintln!(
                            "regrasp: {} again: stopping at once; {second_note}",
                            again.name
                        );
                        // Not a signal handler: an ordinary thread, where exiting is safe.
                        signal_hook::low_level::exit(again.exit_code);
                    }
                    signal.store(s, Ordering::SeqCst);
                    stop.store(true, Ordering::SeqCst);
                    on_first(Received::of(s));
                }
            })?;
        Ok(())
    }
}

#[cfg(unix)]
const SIGNALS: [i32; 2] = [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM];
#[cfg(unix)]
const _: () = assert!(SIGNALS[0] == SIGINT && SIGNALS[1] == SIGTERM);

#[cfg(not(unix))]
mod platform {
    use super::Received;
    use std::sync::atomic::{AtomicBool, AtomicI32};
    use std::sync::Arc;

    /// No signals to catch here: Ctrl-C keeps its default action.
    pub(super) fn spawn_listener(
        _stop: Arc<AtomicBool>,
        _signal: Arc<AtomicI32>,
        _on_first: impl Fn(Received) + Send + 'static,
        _second_note: String,
    ) -> std::io::Result<()> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_are_quoted_only_where_a_shell_needs_it() {
        let words: Vec<String> = ["regrasp", "--out", "my run.mcap", "it's", "a=b/c.d", ""]
            .map(String::from)
            .to_vec();
        assert_eq!(
            shell_words(&words),
            r"regrasp --out 'my run.mcap' 'it'\''s' a=b/c.d ''"
        );
    }

    #[test]
    fn exit_codes_are_128_plus_the_signal() {
        assert_eq!(Received::of(2).exit_code, 130);
        assert_eq!(Received::of(15).exit_code, 143);
        assert_eq!(Received::of(15).name, "SIGTERM");
    }
}
