//! CSV output of a [`Solution`]: a `time,<y names>,<output names>` header, then one row per
//! sample.
//!
//! Numbers are written in Rust's shortest round-trip form, so reading the file back gives the
//! same `f64` bits; very large and very small magnitudes switch to exponent notation because
//! plain `Display` would spell out hundreds of zeros. Names are quoted per RFC 4180 only when
//! they need it.

use std::io::{self, Write};

use super::Solution;

/// Write `solution` with the given column names. Fails with `InvalidInput` if the name counts
/// do not match the solution's widths, and with the writer's error otherwise.
pub fn write_solution(
    out: &mut dyn Write,
    y_names: &[String],
    output_names: &[String],
    solution: &Solution,
) -> io::Result<()> {
    if y_names.len() != solution.n_y || output_names.len() != solution.n_outputs {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "csv header has {} state and {} output names, the solution has {} and {}",
                y_names.len(),
                output_names.len(),
                solution.n_y,
                solution.n_outputs
            ),
        ));
    }
    write_header(out, y_names, output_names)?;
    for sample_idx in 0..solution.n_samples() {
        let (Some(y), Some(outputs)) = (solution.y(sample_idx), solution.outputs_at(sample_idx))
        else {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                "solution holds fewer values than samples",
            ));
        };
        write_row(out, solution.times[sample_idx], y, outputs)?;
    }
    Ok(())
}

/// `time,<y names>,<output names>` and a newline.
pub fn write_header(
    out: &mut dyn Write,
    y_names: &[String],
    output_names: &[String],
) -> io::Result<()> {
    out.write_all(b"time")?;
    for name in y_names.iter().chain(output_names) {
        out.write_all(b",")?;
        write_field(out, name)?;
    }
    out.write_all(b"\n")
}

/// One row: `t`, then `y`, then `outputs`, and a newline.
pub fn write_row(out: &mut dyn Write, t: f64, y: &[f64], outputs: &[f64]) -> io::Result<()> {
    write_number(out, t)?;
    for value in y.iter().chain(outputs) {
        out.write_all(b",")?;
        write_number(out, *value)?;
    }
    out.write_all(b"\n")
}

/// Shortest round-trip digits; exponent form outside `[1e-5, 1e16)` (like JavaScript and ryu).
fn write_number(out: &mut dyn Write, value: f64) -> io::Result<()> {
    let magnitude = value.abs();
    if value == 0.0 || !value.is_finite() || (1e-5..1e16).contains(&magnitude) {
        write!(out, "{value}")
    } else {
        write!(out, "{value:e}")
    }
}

fn write_field(out: &mut dyn Write, name: &str) -> io::Result<()> {
    let needs_quotes = name.contains([',', '"', '\n', '\r']);
    if needs_quotes {
        write!(out, "\"{}\"", name.replace('"', "\"\""))
    } else {
        out.write_all(name.as_bytes())
    }
}
