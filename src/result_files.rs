//! Result files on disk: read with a size cap, written atomically to a checked destination.
//!
//! A result is written under a temporary name beside its destination, `.NAME.PID.tmp`, synced,
//! renamed over `NAME` and the directory synced, so that a reader sees the old file or the whole
//! new one. A process killed in between (SIGKILL, a power cut) leaves its temporary behind;
//! the next write of the same `NAME` removes every `.NAME.<digits>.tmp` there first. Two
//! processes writing one `NAME` at once are a conflict anyway: one of them then fails to
//! rename and reports it.
//!
//! The destination must be a regular file or not exist: a rename would replace a symbolic
//! link by a file (instead of writing where it points) and a device or FIFO by a file (as
//! root even `/dev/full`), so both are refused.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use anyhow::{Result, bail};

use crate::run::OutputError;

/// The largest `summary.json` read (256 MiB). An emtm summary holds sketches of bounded size,
/// the first 1000 failures and per-event counts: a few MB even for many summaries and cycles.
pub const MAX_SUMMARY_BYTES: u64 = 256 << 20;

/// The bytes of the regular file `path`, refused if it is anything else (a device, a FIFO, a
/// directory) or larger than `cap` bytes. Symbolic links are followed.
pub fn read_capped(path: &Path, cap: u64) -> Result<Vec<u8>> {
    let shown = path.display();
    let metadata =
        std::fs::metadata(path).map_err(|e| anyhow::anyhow!("cannot read {shown}: {e}"))?;
    if !metadata.is_file() {
        bail!("{shown} is not a regular file");
    }
    if metadata.len() > cap {
        bail!(
            "{shown} has {} bytes, more than the {} a summary may have",
            metadata.len(),
            cap
        );
    }
    let file =
        std::fs::File::open(path).map_err(|e| anyhow::anyhow!("cannot read {shown}: {e}"))?;
    let mut bytes = Vec::with_capacity(metadata.len() as usize);
    // The file may grow after the check: read one byte past the cap to notice.
    file.take(cap + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| anyhow::anyhow!("cannot read {shown}: {e}"))?;
    if bytes.len() as u64 > cap {
        bail!("{shown} has more than the {cap} bytes a summary may have");
    }
    Ok(bytes)
}

/// Refuse a destination that exists and is not a regular file: a symbolic link (even one to
/// a regular file), a directory, a device, a FIFO.
pub fn check_destination(path: &Path) -> Result<()> {
    let shown = path.display();
    match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(OutputError::wrap(shown.to_string(), e)),
        Ok(m) if m.file_type().is_symlink() => bail!(
            "{shown} is a symbolic link; emtm replaces result files by renaming, which would replace the link: give the path it points to, or remove it"
        ),
        Ok(m) if !m.is_file() => bail!(
            "{shown} exists and is not a regular file; results are written only to regular files"
        ),
        Ok(_) => Ok(()),
    }
}

/// The temporary name this process writes `path` under: `.NAME.PID.tmp` beside it.
pub fn temporary_path(path: &Path) -> PathBuf {
    directory_of(path).join(format!(
        "{}{}.tmp",
        temporary_prefix(path),
        std::process::id()
    ))
}

/// Remove the temporaries of `path` left by processes that ended before renaming them
/// (`.NAME.<digits>.tmp`, regular files only). Called before this process creates its own:
/// a container restarted after a kill runs emtm under the same process id again, so even a
/// temporary of this process's name is stale then.
pub fn remove_stale_temporaries(path: &Path) {
    let prefix = temporary_prefix(path);
    let Ok(entries) = std::fs::read_dir(directory_of(path)) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(name) = name.to_str() else {
            continue;
        };
        let is_temporary = name
            .strip_prefix(&prefix)
            .and_then(|rest| rest.strip_suffix(".tmp"))
            .is_some_and(|pid| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()));
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if is_temporary && is_file {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Write `bytes` to `path` atomically (see the module documentation). Every failure —
/// creating, writing, syncing, renaming — is an [`OutputError`], and the temporary is removed.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    check_destination(path)?;
    remove_stale_temporaries(path);
    let temp = temporary_path(path);
    let result = (|| -> std::io::Result<()> {
        // `create_new`: never through a link or over a file planted under the name.
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)?;
        file.write_all(bytes)?;
        file.flush()?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&temp, path)?;
        sync_directory(&directory_of(path))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result.map_err(|e| OutputError::wrap(path.display().to_string(), e))
}

/// Sync a directory, so that a rename in it survives a crash. File systems that cannot sync
/// a directory say so with `EINVAL`; that is not a failure of the write.
pub fn sync_directory(dir: &Path) -> std::io::Result<()> {
    match std::fs::File::open(dir).and_then(|d| d.sync_all()) {
        Err(e)
            if matches!(
                e.kind(),
                std::io::ErrorKind::InvalidInput | std::io::ErrorKind::Unsupported
            ) =>
        {
            Ok(())
        }
        other => other,
    }
}

fn directory_of(path: &Path) -> PathBuf {
    path.parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf()
}

/// `.NAME.`: what every temporary of `path` starts with.
fn temporary_prefix(path: &Path) -> String {
    let name = path
        .file_name()
        .map_or("result".into(), |n| n.to_string_lossy().into_owned());
    format!(".{name}.")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("emtm-files-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("scratch dir");
        dir
    }

    #[test]
    fn stale_temporaries_of_the_same_name_are_removed_and_nothing_else() {
        let dir = scratch("stale");
        let target = dir.join("summary.json");
        let own = temporary_path(&target);
        std::fs::write(&own, "left by an earlier process of this id").expect("write");
        for name in [
            ".summary.json.4242.tmp",
            ".summary.json.notes.tmp",
            ".summary.json..tmp",
            ".other.json.4242.tmp",
            "summary.json.4242.tmp",
        ] {
            std::fs::write(dir.join(name), "x").expect("write");
        }
        write_atomically(&target, b"{}\n").expect("written");
        let mut left: Vec<String> = std::fs::read_dir(&dir)
            .expect("dir")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(
            left,
            [
                ".other.json.4242.tmp",
                ".summary.json..tmp",
                ".summary.json.notes.tmp",
                "summary.json",
                "summary.json.4242.tmp"
            ]
        );
        assert_eq!(std::fs::read(&target).expect("read"), b"{}\n");
    }

    #[test]
    fn links_and_special_files_are_refused_as_destinations() {
        let dir = scratch("destinations");
        let real = dir.join("real.json");
        std::fs::write(&real, "old").expect("write");
        let link = dir.join("link.json");
        std::os::unix::fs::symlink(&real, &link).expect("symlink");
        let error = write_atomically(&link, b"new").expect_err("a link is refused");
        assert!(error.to_string().contains("is a symbolic link"), "{error}");
        assert!(std::fs::symlink_metadata(&link).expect("link").is_symlink());
        assert_eq!(std::fs::read(&real).expect("read"), b"old");
        let error = write_atomically(&dir, b"new").expect_err("a directory is refused");
        assert!(error.to_string().contains("not a regular file"), "{error}");
        // A failed write is an output error and leaves no temporary.
        let missing = dir.join("no-such-dir").join("out.json");
        let error = write_atomically(&missing, b"new").expect_err("no directory");
        assert!(error.chain().any(|c| c.is::<OutputError>()), "{error}");
    }

    #[test]
    fn reading_refuses_special_and_oversized_files() {
        let dir = scratch("read");
        let error = read_capped(Path::new("/dev/zero"), MAX_SUMMARY_BYTES).expect_err("device");
        assert!(error.to_string().contains("not a regular file"), "{error}");
        let big = dir.join("big.json");
        std::fs::write(&big, vec![b' '; 101]).expect("write");
        let error = read_capped(&big, 100).expect_err("too large");
        assert!(error.to_string().contains("101 bytes"), "{error}");
        assert_eq!(read_capped(&big, 101).expect("at the cap").len(), 101);
    }
}
