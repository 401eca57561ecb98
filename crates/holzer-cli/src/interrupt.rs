//! An interrupted run leaves no temporary file behind: the temporaries that exist are listed here, and on
//! SIGINT or SIGTERM they are removed and the command exits with 128 + the signal's number (130, 143), as a
//! shell reports a command that a signal ended.
//!
//! `signal-hook` rather than `ctrlc`: ctrlc's handler is not told which signal came, so it could not tell
//! 130 from 143. Its iterator delivers the signal to an ordinary thread, where taking a lock, removing files
//! and exiting are all allowed (a raw signal handler may do none of them).

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

/// The temporary files that exist now. Creating and registering a temporary, and renaming and forgetting it,
/// each happen under this lock, so the handler sees every temporary on disk and none that is gone.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> MutexGuard<'static, Vec<PathBuf>> {
    // A thread that panicked while holding the lock left a usable list: a panic is no reason to leak files.
    LIVE.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Runs `f` on the list of live temporaries, with the handler kept out until it returns.
pub fn with_live<T>(f: impl FnOnce(&mut Vec<PathBuf>) -> T) -> T {
    f(&mut live())
}

/// Removes `path` from the list (the file is renamed or about to be removed).
pub fn forget(list: &mut Vec<PathBuf>, path: &Path) {
    list.retain(|p| p != path);
}

/// Starts the thread that waits for SIGINT and SIGTERM, and returns once it catches them. The thread
/// registers them itself, so that a failure to start it leaves their default action (the process ends as it
/// would have anyway) rather than signals caught by nobody: a failure here is no error of the command.
pub fn install() {
    let (ready, registered) = std::sync::mpsc::channel();
    let spawned = std::thread::Builder::new().name("interrupt".into()).spawn(move || {
        let signals = Signals::new([SIGINT, SIGTERM]);
        let _ = ready.send(());
        let Ok(mut signals) = signals else { return };
        if let Some(signal) = signals.forever().next() {
            // Held until exit: no new temporary can appear after the sweep.
            let list = live();
            for path in list.iter() {
                let _ = std::fs::remove_file(path);
            }
            std::process::exit(128 + signal);
        }
    });
    // Wait for the registration: a temporary created before it would not be removed on a signal.
    if spawned.is_ok() {
        let _ = registered.recv();
    }
}
