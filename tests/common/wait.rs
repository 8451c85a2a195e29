//! Waiting on events rather than on the clock: a change in a directory (inotify), a process's
//! exit. Each wait has a generous upper bound, which only a regression reaches: the test then
//! fails instead of hanging.

use std::path::Path;
use std::process::{Child, Output};
use std::time::{Duration, Instant};

/// Return once `ready()` holds; it is asked at the start and after each change to a file of
/// `dir` (written, created, closed, renamed into it). Panics with `what` if `guard` passes
/// first.
pub fn until_changed(dir: &Path, guard: Duration, what: &str, mut ready: impl FnMut() -> bool) {
    let deadline = Instant::now() + guard;
    let watch = DirectoryWatch::new(dir);
    // The watch is set before the first look, so that no change between the two is missed.
    while !ready() {
        let left = deadline.saturating_duration_since(Instant::now());
        assert!(!left.is_zero(), "{what}: not after {guard:?}");
        watch.next_change(left);
    }
}

/// Changes to the files of a directory, from inotify.
#[cfg(target_os = "linux")]
struct DirectoryWatch {
    fd: std::os::fd::OwnedFd,
}

#[cfg(target_os = "linux")]
impl DirectoryWatch {
    fn new(dir: &Path) -> DirectoryWatch {
        use std::os::fd::FromRawFd as _;
        use std::os::unix::ffi::OsStrExt as _;
        // SAFETY: no pointer arguments; a negative result is checked.
        let raw = unsafe { libc::inotify_init1(libc::IN_CLOEXEC | libc::IN_NONBLOCK) };
        assert!(
            raw >= 0,
            "inotify_init1: {}",
            std::io::Error::last_os_error()
        );
        // SAFETY: `raw` is a new descriptor that nothing else owns.
        let fd = unsafe { std::os::fd::OwnedFd::from_raw_fd(raw) };
        let path = std::ffi::CString::new(dir.as_os_str().as_bytes()).expect("a path without NUL");
        let mask = libc::IN_MODIFY | libc::IN_CREATE | libc::IN_CLOSE_WRITE | libc::IN_MOVED_TO;
        // SAFETY: `path` is a NUL-terminated string that outlives the call.
        let added = unsafe {
            libc::inotify_add_watch(std::os::fd::AsRawFd::as_raw_fd(&fd), path.as_ptr(), mask)
        };
        assert!(
            added >= 0,
            "inotify_add_watch {}: {}",
            dir.display(),
            std::io::Error::last_os_error()
        );
        DirectoryWatch { fd }
    }

    /// Block until the directory changes or `limit` passes; the pending events are consumed.
    fn next_change(&self, limit: Duration) {
        use std::os::fd::AsRawFd as _;
        let mut poll = libc::pollfd {
            fd: self.fd.as_raw_fd(),
            events: libc::POLLIN,
            revents: 0,
        };
        let millis = i32::try_from(limit.as_millis()).unwrap_or(i32::MAX).max(1);
        // SAFETY: one valid `pollfd`, for the duration of the call.
        unsafe { libc::poll(&mut poll, 1, millis) };
        let mut events = [0u8; 4096];
        // SAFETY: the buffer is writable for its length; the descriptor is non-blocking.
        while unsafe {
            libc::read(
                self.fd.as_raw_fd(),
                events.as_mut_ptr().cast(),
                events.len(),
            )
        } > 0
        {}
    }
}

/// Without inotify the directory is looked at again after a short pause.
#[cfg(not(target_os = "linux"))]
struct DirectoryWatch;

#[cfg(not(target_os = "linux"))]
impl DirectoryWatch {
    fn new(_dir: &Path) -> DirectoryWatch {
        DirectoryWatch
    }

    fn next_change(&self, limit: Duration) {
        std::thread::sleep(limit.min(Duration::from_millis(20)));
    }
}

/// `child`'s output once it exits; killed, and the test failed with `what`, if it has not
/// exited within `guard`.
pub fn exit_within(child: Child, guard: Duration, what: &str) -> Output {
    let pid = child.id();
    let (sender, exited) = std::sync::mpsc::channel();
    let waiter = std::thread::spawn(move || {
        let _ = sender.send(child.wait_with_output());
    });
    match exited.recv_timeout(guard) {
        Ok(output) => {
            let _ = waiter.join();
            output.expect("the child's output")
        }
        Err(_) => {
            // The waiting thread owns the child: end it by its id, then let the thread reap it.
            let _ = std::process::Command::new("kill")
                .args(["-KILL", &pid.to_string()])
                .status();
            let _ = waiter.join();
            panic!("{what}: still running after {guard:?}");
        }
    }
}
