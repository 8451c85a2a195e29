//! Reading model files and turning command-line settings into compiler inputs.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use emtm_compiler::diag::{FileId, SourceMap};
use emtm_compiler::lower::Override;
use emtm_compiler::resolve::FileLoader;
use emtm_compiler::units;

/// Loads `use "file";` imports relative to the importing file.
pub struct FsLoader;

impl FileLoader for FsLoader {
    fn load(&self, importer: &str, path: &str) -> Result<(String, String), String> {
        let base = Path::new(importer).parent().unwrap_or(Path::new("."));
        let full: PathBuf = base.join(path);
        let text = std::fs::read_to_string(&full)
            .map_err(|e| format!("cannot read {}: {e}", full.display()))?;
        Ok((full.display().to_string(), text))
    }
}

pub fn read_root(path: &Path) -> Result<(SourceMap, FileId)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut sources = SourceMap::default();
    let id = sources.add(path.display().to_string(), text);
    Ok((sources, id))
}

/// `NAME=VALUE` with a unit: `m_cargo=450kg`, `theta0=30deg`.
pub fn overrides(settings: &[String]) -> Result<Vec<Override>> {
    let mut out = Vec::new();
    for s in settings {
        let Some((name, value)) = s.split_once('=') else {
            bail!("`--set {s}`: expected NAME=VALUE, e.g. `--set m_cargo=450kg`");
        };
        let (number, unit) =
            units::parse_quantity(value.trim()).map_err(|e| anyhow::anyhow!("`--set {s}`: {e}"))?;
        if out.iter().any(|o: &Override| o.name == name.trim()) {
            bail!("`--set {}` is given twice", name.trim());
        }
        out.push(Override {
            name: name.trim().to_string(),
            value: number * unit.scale,
            dim: unit.dim,
        });
    }
    Ok(out)
}

/// A time such as `10s` or `250ms`, in seconds.
pub fn time(text: &str, what: &str) -> Result<f64> {
    let (number, unit) =
        units::parse_quantity(text).map_err(|e| anyhow::anyhow!("`{what} {text}`: {e}"))?;
    if unit.dim != units::Dimension::TIME && unit.dim != units::Dimension::DIMENSIONLESS {
        bail!(
            "`{what} {text}`: expected a time, got {}",
            unit.dim.describe()
        );
    }
    let seconds = number * unit.scale;
    if !(seconds > 0.0 && seconds.is_finite()) {
        bail!("`{what} {text}`: must be a positive time");
    }
    Ok(seconds)
}
