//! The one interrupt flag of the process: Ctrl-C, SIGTERM and SIGHUP stop a run cleanly.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by Ctrl-C, SIGTERM or SIGHUP: the running model stops at its next step, the logs are
/// finished and closed (a sweep keeps its finished rows). A second signal exits at once
/// (status 130), leaving whatever `.tmp` files are open (`windaxis recover` completes an MCAP).
/// One handler per process, shared by every caller.
pub(crate) fn interrupt_flag() -> Arc<AtomicBool> {
    static FLAG: std::sync::OnceLock<Arc<AtomicBool>> = std::sync::OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let f = flag.clone();
        let installed = ctrlc::set_handler(move || {
            if f.swap(true, Ordering::SeqCst) {
                eprintln!("windaxis: second signal: aborting at once");
                std::process::exit(130);
            }
            eprintln!(
                "windaxis: interrupted: finishing the files (a second signal aborts at once)"
            );
        });
        if let Err(e) = installed {
            eprintln!("warning: cannot handle Ctrl-C/SIGTERM/SIGHUP: {e}");
        }
        flag
    })
    .clone()
}
