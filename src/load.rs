//! Reading model files and turning command-line settings into compiler inputs.

use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow, bail};
use emtm_compiler::diag::{FileId, SourceMap};
use emtm_compiler::pipeline::Override;
use emtm_compiler::resolve::FileLoader;
use emtm_compiler::units;

/// Loads `use "file";` imports relative to the importing file.
pub struct FsLoader;

impl FileLoader for FsLoader {
    fn load(&self, importer: &str, path: &str) -> Result<(String, String), String> {
        let base = Path::new(importer).parent().unwrap_or(Path::new("."));
        let full: PathBuf = base.join(path);
        let text = read_text(&full)?;
        Ok((full.display().to_string(), text))
    }
}

pub fn read_root(path: &Path) -> Result<(SourceMap, FileId)> {
    let text = read_text(path).map_err(|e| anyhow!(e))?;
    let mut sources = SourceMap::default();
    let id = sources.add(path.display().to_string(), text);
    Ok((sources, id))
}

/// Larger files are refused unread: no model is this big.
pub const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// The text of a model file, without a leading UTF-8 byte-order mark. Only regular files are
/// read (see [`open_regular`]). Shared by `emtm check`/`run`/`compile`, their `use` imports and
/// the language server's imports.
pub fn read_text(path: &Path) -> Result<String, String> {
    use std::io::Read as _;
    let cannot = |e: std::io::Error| format!("cannot read {}: {e}", path.display());
    let too_large = || {
        format!(
            "{} is larger than {} MiB: not a model file",
            path.display(),
            MAX_FILE_BYTES / (1024 * 1024)
        )
    };
    let file = open_regular(path)?;
    if file.metadata().map_err(cannot)?.len() > MAX_FILE_BYTES {
        return Err(too_large());
    }
    // The file may grow while it is read: the cap holds for what is read, too.
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large());
    }
    decode(&path.display().to_string(), bytes)
}

/// `path` opened for reading if it is a regular file. A named pipe, a device (`/dev/stdin`,
/// `/dev/zero`), a socket or a directory is refused, and without waiting: opening a pipe
/// blocks until someone writes to it, and reading a terminal until someone types. The kind is
/// checked before opening and, against a file swapped in between, again on the opened handle,
/// which on Unix is opened non-blocking so that even the swap cannot stall.
pub fn open_regular(path: &Path) -> Result<std::fs::File, String> {
    let cannot = |e: std::io::Error| format!("cannot read {}: {e}", path.display());
    let refuse = |metadata: &std::fs::Metadata| {
        format!(
            "cannot read {}: it is {}, not a regular file",
            path.display(),
            file_kind(metadata)
        )
    };
    let metadata = std::fs::metadata(path).map_err(cannot)?;
    if !metadata.is_file() {
        return Err(refuse(&metadata));
    }
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt as _;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path).map_err(cannot)?;
    let metadata = file.metadata().map_err(cannot)?;
    if !metadata.is_file() {
        return Err(refuse(&metadata));
    }
    Ok(file)
}

/// What a file that is not a regular file is, for a message.
fn file_kind(metadata: &std::fs::Metadata) -> &'static str {
    let kind = metadata.file_type();
    if kind.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        if kind.is_fifo() {
            return "a named pipe (FIFO)";
        }
        if kind.is_char_device() || kind.is_block_device() {
            return "a device";
        }
        if kind.is_socket() {
            return "a socket";
        }
    }
    "a special file"
}

/// `bytes` as UTF-8 text, a leading byte-order mark dropped. Not UTF-8 is an error naming the
/// first bad byte: its offset in the file (from 0) and its line and column (from 1).
pub fn decode(name: &str, mut bytes: Vec<u8>) -> Result<String, String> {
    const BOM: &[u8] = b"\xEF\xBB\xBF";
    let skipped = if bytes.starts_with(BOM) { BOM.len() } else { 0 };
    bytes.drain(..skipped);
    String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        // The bytes before `valid` are UTF-8, so the lossy conversion is exact.
        let before = String::from_utf8_lossy(&e.as_bytes()[..valid]);
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before[line_start..].chars().count() + 1;
        format!(
            "{name}: not valid UTF-8 at byte {} (line {line}, column {column})",
            valid + skipped
        )
    })
}

/// `NAME=VALUE` with a unit: `m_cargo=450kg`, `theta0=30deg`.
pub fn overrides(settings: &[String]) -> Result<Vec<Override>> {
    let mut out = Vec::new();
    for s in settings {
        let Some((name, value)) = s.split_once('=') else {
            bail!("`--set {s}`: expected NAME=VALUE, e.g. `--set m_cargo=450kg`");
        };
        let (name, value) = (name.trim(), value.trim());
        if name.is_empty() {
            bail!("`--set {s}`: the parameter name before `=` is missing");
        }
        if value.is_empty() {
            bail!("`--set {s}`: the value after `=` is missing, e.g. `--set {name}=2.5kg`");
        }
        if names_non_finite(value) {
            bail!("`--set {s}`: the value is not a finite number");
        }
        let (number, unit) =
            units::parse_quantity(value).map_err(|e| anyhow!("`--set {s}`: {e}"))?;
        let si = number * unit.scale;
        // Checked here, not left to the compiler, whose message would point at the model's
        // default value instead of at the override.
        if !si.is_finite() {
            bail!("`--set {s}`: the value is not a finite number");
        }
        if out.iter().any(|o: &Override| o.name == name) {
            bail!("`--set {name}` is given twice");
        }
        out.push(Override {
            name: name.to_string(),
            value: si,
            dim: unit.dim,
        });
    }
    Ok(out)
}

/// `nan`, `inf`, `-infinity`, ... at the start of `text`, which Rust's float parser would read
/// but which are not values.
fn names_non_finite(text: &str) -> bool {
    let unsigned = text.trim_start_matches(['+', '-']).to_ascii_lowercase();
    unsigned.starts_with("nan") || unsigned.starts_with("inf")
}

/// A time such as `10s` or `250ms`, in seconds.
pub fn time(text: &str, what: &str) -> Result<f64> {
    if names_non_finite(text.trim()) {
        bail!("`{what} {text}`: must be a finite positive time");
    }
    let (number, unit) =
        units::parse_quantity(text).map_err(|e| anyhow!("`{what} {text}`: {e}"))?;
    if unit.dim != units::Dimension::TIME && unit.dim != units::Dimension::DIMENSIONLESS {
        bail!(
            "`{what} {text}`: expected a time, got {}",
            unit.dim.describe()
        );
    }
    let seconds = number * unit.scale;
    if !seconds.is_finite() {
        bail!("`{what} {text}`: must be a finite positive time");
    }
    if seconds <= 0.0 {
        bail!("`{what} {text}`: must be a positive time");
    }
    Ok(seconds)
}

/// A plain number such as `1e-9` (a tolerance).
pub fn number(text: &str, what: &str) -> Result<f64> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| anyhow!("`{what} {text}`: not a number"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_byte_order_mark_is_dropped() {
        let text = decode("a.emtm", b"\xEF\xBB\xBFmodel M {}".to_vec());
        assert_eq!(text.as_deref(), Ok("model M {}"));
    }

    #[test]
    fn the_first_bad_byte_is_located() {
        let error = decode("a.emtm", b"ab\ncd\xC3\xA9f\xFFx".to_vec());
        assert_eq!(
            error,
            Err("a.emtm: not valid UTF-8 at byte 8 (line 2, column 5)".to_string())
        );
        let error = decode("a.emtm", b"\xEF\xBB\xBF\xFF".to_vec());
        assert_eq!(
            error,
            Err("a.emtm: not valid UTF-8 at byte 3 (line 1, column 1)".to_string())
        );
    }
}
