//! SIGINT, SIGTERM and SIGHUP, the same in every command.
//!
//! [`install`] (called once by `main`) starts a thread that receives the three signals. The
//! first one is recorded; long work polls [`requested`] at its checkpoints (the simulation's
//! progress callback, the parallel runner between tasks, the writers between files) and returns
//! [`CliError::interrupted`], whose exit code is 128 + the signal number (130 INT, 143 TERM,
//! 129 HUP). The staging folder and the output lock are removed by their `Drop` as that error
//! travels up, so an interrupted command leaves nothing behind.
//!
//! Paths that must not outlive the process (a staging folder, a lock file) are registered here
//! with [`register`] *before* they are created. When a signal arrives and nothing is registered
//! (nothing is being written: `check`, `modes`, or a command still parsing), the process exits
//! at once. A second signal, or work that does not stop within [`GRACE`], removes every
//! registered path and exits at once: a stuck writer cannot keep a staging folder alive.
//!
//! Memory ordering: [`SIGNAL`] carries no data (only which signal came), so it is stored and
//! loaded `Relaxed`; the registry is a `Mutex`, which is also held while an output is swapped
//! into place ([`critical`]), so a forced exit never interleaves with a rename.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicI32, AtomicU64, Ordering};
use std::time::Duration;

use crate::error::{CliError, CliResult, signal_name};

/// How long a command may take to stop after the first signal before it is stopped by force.
pub const GRACE: Duration = Duration::from_secs(10);

/// The first signal received (0: none).
static SIGNAL: AtomicI32 = AtomicI32::new(0);

/// Paths to remove if the process is stopped by force, by registration id.
static REGISTRY: Mutex<Vec<(u64, PathBuf)>> = Mutex::new(Vec::new());
static NEXT_ID: AtomicU64 = AtomicU64::new(1);

/// Start receiving SIGINT, SIGTERM and SIGHUP (Ctrl-C only, off Unix).
pub fn install() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        if let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) {
            std::thread::spawn(move || {
                for s in signals.forever() {
                    on_signal(s);
                }
            });
        }
    }
    #[cfg(not(unix))]
    {
        let _ = ctrlc::set_handler(|| on_signal(2));
    }
}

/// The signal that asked this process to stop, if one came.
pub fn requested() -> Option<i32> {
    match SIGNAL.load(Ordering::Relaxed) {
        0 => None,
        s => Some(s),
    }
}

/// `Err(interrupted)` once a signal has come: the checkpoint of long work.
pub fn check() -> CliResult<()> {
    match requested() {
        None => Ok(()),
        Some(s) => Err(CliError::interrupted(s)),
    }
}

/// `e`, or the interrupt if a signal came (an error caused by stopping is reported as the stop).
pub fn or_interrupted(e: CliError) -> CliError {
    match requested() {
        Some(s) => CliError::interrupted(s),
        None => e,
    }
}

fn on_signal(s: i32) {
    let first = SIGNAL
        .compare_exchange(0, s, Ordering::Relaxed, Ordering::Relaxed)
        .is_ok();
    let busy = REGISTRY.lock().map(|r| !r.is_empty()).unwrap_or(true);
    if !first || !busy {
        force_exit(s);
    }
    // the command stops at its next checkpoint; if it does not, stop it
    std::thread::spawn(move || {
        std::thread::sleep(GRACE);
        force_exit(s);
    });
}

/// Remove every registered path and exit with 128 + `s`.
fn force_exit(s: i32) -> ! {
    // a poisoned registry still holds the paths
    let registry = REGISTRY.lock().unwrap_or_else(|p| p.into_inner());
    for (_, path) in registry.iter() {
        remove_path(path);
    }
    crate::progress::note(&format!("error: interrupted by {}", signal_name(s)));
    std::process::exit(128 + s);
}

fn remove_path(path: &Path) {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => {
            let _ = std::fs::remove_dir_all(path);
        }
        Ok(_) => {
            let _ = std::fs::remove_file(path);
        }
        Err(_) => {}
    }
}

/// A registered path: removed on a forced exit while this value lives. Dropping it only
/// unregisters (its owner removes the path itself).
#[derive(Debug)]
pub struct Registered {
    id: u64,
}

/// Register `path` for removal on a forced exit; call before creating it.
pub fn register(path: &Path) -> Registered {
    let id = NEXT_ID.fetch_add(1, Ordering::Relaxed);
    let mut registry = REGISTRY.lock().unwrap_or_else(|p| p.into_inner());
    registry.push((id, path.to_path_buf()));
    Registered { id }
}

impl Drop for Registered {
    fn drop(&mut self) {
        let mut registry = REGISTRY.lock().unwrap_or_else(|p| p.into_inner());
        registry.retain(|(id, _)| *id != self.id);
    }
}

/// Run `f` with the registry locked: a forced exit waits until `f` is done. `f` may unregister
/// entries through the handle it is given (dropping a [`Registered`] inside `f` would deadlock).
pub fn critical<R>(f: impl FnOnce(&mut Unregister<'_>) -> R) -> R {
    let mut registry = REGISTRY.lock().unwrap_or_else(|p| p.into_inner());
    f(&mut Unregister(&mut registry))
}

/// Unregistering inside [`critical`].
pub struct Unregister<'a>(&'a mut Vec<(u64, PathBuf)>);

impl Unregister<'_> {
    /// Forget `r` (its path is no longer removed on a forced exit).
    pub fn forget(&mut self, r: Registered) {
        self.0.retain(|(id, _)| *id != r.id);
        // its Drop would lock the registry again
        std::mem::forget(r);
    }
}

/// Test hook: with `SPACEARM_TEST_PHASES` set, print `spacearm: phase NAME` to stderr the
/// first time each phase is reached; with `SPACEARM_TEST_HOLD=NAME`, also wait there until a
/// signal comes (at most two minutes). The signal tests use it to interrupt each phase
/// (`building`, `integrating`, `writing`) without guessing times; `ensemble` also reaches `done`
/// once its output is in place, where the memory test reads the process's peak.
pub fn phase(name: &'static str) {
    static SEEN: Mutex<Vec<&'static str>> = Mutex::new(Vec::new());
    if std::env::var_os("SPACEARM_TEST_PHASES").is_none() {
        return;
    }
    {
        let mut seen = SEEN.lock().unwrap_or_else(|p| p.into_inner());
        if seen.contains(&name) {
            return;
        }
        seen.push(name);
    }
    crate::progress::note(&format!("spacearm: phase {name}"));
    if std::env::var("SPACEARM_TEST_HOLD").is_ok_and(|h| h == name) {
        let start = std::time::Instant::now();
        while requested().is_none() && start.elapsed() < Duration::from_secs(120) {
            std::thread::sleep(Duration::from_millis(5));
        }
    }
}
