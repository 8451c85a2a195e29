//! `--at STATE` of `emtm eval`: the state to evaluate the system at, parsed.

use anyhow::{Result, bail};

/// `q=[..], qd=[..], x=[..], t=..` into y (parts not given keep their values); returns t.
///
/// Parts are separated by commas, each given at most once; list entries are finite numbers
/// separated by single commas (`[]` is the empty list). A part's value may also be a single
/// number without brackets.
pub fn parse_state(text: &str, y: &mut [f64], n_coords: usize, n_states: usize) -> Result<f64> {
    let mut t = 0.0;
    let mut seen: Vec<&str> = Vec::new();
    let mut rest = text.trim_start();
    if rest.is_empty() {
        bail!("`--at`: no state given; expected e.g. `q=[0.1], qd=[0], t=0`");
    }
    loop {
        let key_len = rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        let key = &rest[..key_len];
        if key.is_empty() {
            bail!("`--at`: expected a part (q, qd, x or t) at `{rest}`");
        }
        let (offset, len) = match key {
            "q" => (0, n_coords),
            "qd" => (n_coords, n_coords),
            "x" => (2 * n_coords, n_states),
            "t" => (0, 1),
            other => bail!("`--at`: unknown part `{other}` (expected q, qd, x or t)"),
        };
        if seen.contains(&key) {
            bail!("`--at`: `{key}` is given twice");
        }
        seen.push(key);
        rest = rest[key_len..].trim_start();
        let Some(after) = rest.strip_prefix('=') else {
            bail!("`--at`: expected `=` after `{key}`");
        };
        rest = after.trim_start();
        let values: Vec<f64> = if let Some(inner) = rest.strip_prefix('[') {
            if key == "t" {
                bail!("`--at`: `t` takes one number, not a list");
            }
            let Some(end) = inner.find(']') else {
                bail!("`--at`: missing `]` after `{key}=[`");
            };
            let list = &inner[..end];
            rest = &inner[end + 1..];
            if list.trim().is_empty() {
                Vec::new()
            } else {
                list.split(',')
                    .map(|entry| {
                        if entry.trim().is_empty() {
                            bail!("`--at`: empty entry in `{key}=[{list}]`");
                        }
                        at_number(entry.trim(), key)
                    })
                    .collect::<Result<_>>()?
            }
        } else {
            let end = rest
                .find(|c: char| c == ',' || c.is_whitespace())
                .unwrap_or(rest.len());
            if end == 0 {
                bail!("`--at`: expected a value after `{key}=`");
            }
            let value = at_number(&rest[..end], key)?;
            rest = &rest[end..];
            vec![value]
        };
        if key == "t" {
            t = values[0];
        } else {
            if values.len() != len {
                bail!("`--at`: `{key}` needs {len} values, got {}", values.len());
            }
            y[offset..offset + len].copy_from_slice(&values);
        }
        rest = rest.trim_start();
        if rest.is_empty() {
            return Ok(t);
        }
        let Some(after) = rest.strip_prefix(',') else {
            bail!("`--at`: expected `,` after the `{key}` part, found `{rest}`");
        };
        rest = after.trim_start();
        if rest.is_empty() {
            bail!("`--at`: nothing after the last `,`");
        }
    }
}

/// One number of `--at`: finite.
fn at_number(text: &str, key: &str) -> Result<f64> {
    let value: f64 = text
        .parse()
        .map_err(|_| anyhow::anyhow!("`--at`: `{text}` in `{key}` is not a number"))?;
    if !value.is_finite() {
        bail!("`--at`: `{text}` in `{key}` is not a finite number");
    }
    Ok(value)
}
