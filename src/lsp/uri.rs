//! `file://` URIs and paths, and where the embedded standard library is shown to editors.
//!
//! Library modules are embedded strings, so there is no file to jump to; the first time one is
//! needed it is written to `emtm-stdlib-VERSION/NAME.emtm` under the user's cache directory
//! (`$XDG_CACHE_HOME`, else `~/.cache`, else the temporary directory) and served under that
//! file's URI, which every editor can open.

use std::path::{Component, Path, PathBuf};
use std::str::FromStr;

use lsp_types::Uri;

/// The path of a `file://` URI, percent-decoded.
pub fn to_path(uri: &Uri) -> Option<PathBuf> {
    let rest = uri.as_str().strip_prefix("file://")?;
    let rest = rest.strip_prefix("localhost").unwrap_or(rest);
    let bytes = percent_decode(rest)?;
    let text = String::from_utf8(bytes).ok()?;
    // `file:///C:/x` on Windows: drop the slash in front of the drive letter.
    let text = match text.as_bytes() {
        [b'/', drive, b':', ..] if drive.is_ascii_alphabetic() && cfg!(windows) => {
            text[1..].to_owned()
        }
        _ => text,
    };
    Some(PathBuf::from(text))
}

/// The `file://` URI of an absolute path.
pub fn from_path(path: &Path) -> Option<Uri> {
    let text = path.to_str()?.replace('\\', "/");
    let mut encoded = String::from("file://");
    if !text.starts_with('/') {
        encoded.push('/');
    }
    for byte in text.bytes() {
        if byte.is_ascii_alphanumeric() || b"/-._~:".contains(&byte) {
            encoded.push(byte as char);
        } else {
            encoded.push_str(&format!("%{byte:02X}"));
        }
    }
    Uri::from_str(&encoded).ok()
}

fn percent_decode(text: &str) -> Option<Vec<u8>> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = text.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Some(out)
}

/// `a/b/../c` as `a/c`, without touching the file system.
pub fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for component in path.components() {
        match component {
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// The file a library module (`std.mechanics`) is shown as, written on first use.
pub fn library_file(module: &str, text: &str) -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|home| PathBuf::from(home).join(".cache")))
        .unwrap_or_else(std::env::temp_dir);
    library_file_in(&base, module, text)
}

/// [`library_file`] under the cache directory `base`. What is there already is read only if it
/// is a regular file (a named pipe would block the server) and replaced only through a
/// temporary file renamed over it, never through a symbolic link or into a special file: the
/// fallback, the temporary directory, is shared with other users.
fn library_file_in(base: &Path, module: &str, text: &str) -> Option<PathBuf> {
    let dir = base.join(format!("emtm-stdlib-{}", env!("CARGO_PKG_VERSION")));
    let name = module.strip_prefix("std.").unwrap_or(module);
    let path = dir.join(format!("{name}.emtm"));
    match std::fs::symlink_metadata(&path) {
        Ok(metadata) if !metadata.is_file() => return None,
        Ok(_) if crate::load::read_text(&path).ok().as_deref() == Some(text) => return Some(path),
        _ => {}
    }
    std::fs::create_dir_all(&dir).ok()?;
    // `create_new`: never through a link or into a file planted under the temporary's name;
    // the rename replaces the directory entry, never what it points to.
    let temp = dir.join(format!(".{name}.emtm.{}.tmp", std::process::id()));
    let _ = std::fs::remove_file(&temp);
    let written = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&temp)
        .and_then(|mut file| std::io::Write::write_all(&mut file, text.as_bytes()))
        .and_then(|()| std::fs::rename(&temp, &path));
    if written.is_err() {
        let _ = std::fs::remove_file(&temp);
        return None;
    }
    Some(path)
}

/// Whether `path` is one of the library files written by [`library_file`].
pub fn is_library_file(path: &Path) -> bool {
    path.parent()
        .and_then(Path::file_name)
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.starts_with("emtm-stdlib-"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_survive_the_round_trip() {
        let path = Path::new("/tmp/a b/µm #1.emtm");
        let uri = from_path(path).expect("a uri");
        assert_eq!(uri.as_str(), "file:///tmp/a%20b/%C2%B5m%20%231.emtm");
        assert_eq!(to_path(&uri).as_deref(), Some(path));
    }

    #[test]
    fn library_files_are_written_and_kept_and_special_files_refused() {
        let base = std::env::temp_dir().join(format!("emtm-uri-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        let path = library_file_in(&base, "std.mechanics", "model A {}\n").expect("written");
        assert_eq!(
            std::fs::read_to_string(&path).ok().as_deref(),
            Some("model A {}\n")
        );
        // A stale copy is replaced.
        let again = library_file_in(&base, "std.mechanics", "model B {}\n").expect("written");
        assert_eq!(again, path);
        assert_eq!(
            std::fs::read_to_string(&path).ok().as_deref(),
            Some("model B {}\n")
        );
        #[cfg(unix)]
        {
            // A link planted at the file's place is neither followed nor replaced.
            let target = base.join("elsewhere.txt");
            std::fs::write(&target, "keep").expect("target");
            let linked = path.with_file_name("hydraulics.emtm");
            std::os::unix::fs::symlink(&target, &linked).expect("link");
            assert_eq!(library_file_in(&base, "std.hydraulics", "x"), None);
            assert_eq!(
                std::fs::read_to_string(&target).ok().as_deref(),
                Some("keep")
            );
            // A named pipe there is refused at once instead of blocking the server.
            let pipe = path.with_file_name("soil.emtm");
            let made = std::process::Command::new("mkfifo").arg(&pipe).status();
            if made.is_ok_and(|s| s.success()) {
                assert_eq!(library_file_in(&base, "std.soil", "x"), None);
            }
        }
        let _ = std::fs::remove_dir_all(&base);
    }

    #[test]
    fn dot_dot_is_resolved() {
        assert_eq!(
            normalize(Path::new("/a/b/../c/./d")),
            PathBuf::from("/a/c/d")
        );
    }
}
