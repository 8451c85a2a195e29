//! The page: one HTML file with the viewer's script and style and the frames inside, so it
//! opens from disk with no network. Frames and plotted columns travel as little-endian
//! Float32 in base64 (a quarter of the digits JSON would take; single precision is far finer
//! than a screen pixel); times stay JSON numbers, exact.

use serde::Serialize;

use emtm_compiler::lower::ir::{ElementKind, FigurePointKind};
use emtm_compiler::pipeline::System;

use super::events::Mark;
use super::frames::Frames;

const TEMPLATE: &str = include_str!("viewer.html");
const SCRIPT: &str = include_str!("viewer.js");
const STYLE: &str = include_str!("viewer.css");

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Data<'a> {
    model: &'a str,
    model_file: String,
    trajectory_file: String,
    bodies: Vec<Body<'a>>,
    point_masses: Vec<PointMass<'a>>,
    elements: Vec<Element<'a>>,
    world_markers: Vec<&'a str>,
    /// The body the camera follows at first, if any.
    follow: Option<&'a str>,
    /// The trajectory's rows, of which `times` are the ones kept.
    source_rows: usize,
    stride: usize,
    times: &'a [f64],
    frames: String,
    plots: Vec<Plot>,
    events: &'a [Mark],
}

#[derive(Serialize)]
struct Body<'a> {
    name: &'a str,
    joint: &'a str,
    parent: Option<usize>,
    points: Vec<Point<'a>>,
}

#[derive(Serialize)]
struct Point<'a> {
    name: &'a str,
    /// `joint`, `marker` or `com`.
    kind: &'static str,
}

#[derive(Serialize)]
struct PointMass<'a> {
    name: &'a str,
    body: usize,
}

#[derive(Serialize)]
struct Element<'a> {
    name: &'a str,
    /// `spring` or `actuator`.
    kind: &'static str,
}

/// A plotted column.
#[derive(Serialize)]
pub struct Plot {
    pub name: String,
    /// Float32 values in base64, one per row.
    pub values: String,
}

impl Plot {
    pub fn new(name: String, values: &[f64]) -> Self {
        Plot {
            name,
            values: base64_f32(values),
        }
    }
}

/// What the page is made of besides the system and its frames.
pub struct Sources<'a> {
    pub model_file: &'a std::path::Path,
    pub trajectory_file: &'a std::path::Path,
    pub plots: Vec<Plot>,
    pub events: &'a [Mark],
    pub follow: Option<&'a str>,
}

/// The whole page.
pub fn render(system: &System, frames: &Frames, sources: Sources<'_>) -> String {
    let figure = &system.figure;
    let data = Data {
        model: &system.name,
        model_file: sources.model_file.display().to_string(),
        trajectory_file: sources.trajectory_file.display().to_string(),
        bodies: figure
            .bodies
            .iter()
            .map(|b| Body {
                name: &b.name,
                joint: &b.joint,
                parent: b.parent,
                points: b
                    .points
                    .iter()
                    .map(|p| Point {
                        name: &p.name,
                        kind: match p.kind {
                            FigurePointKind::ChildJoint => "joint",
                            FigurePointKind::Marker => "marker",
                            FigurePointKind::CentreOfMass => "com",
                        },
                    })
                    .collect(),
            })
            .collect(),
        point_masses: figure
            .point_masses
            .iter()
            .map(|m| PointMass {
                name: &m.name,
                body: m.body,
            })
            .collect(),
        elements: figure
            .elements
            .iter()
            .map(|e| Element {
                name: &e.name,
                kind: match e.kind {
                    ElementKind::Spring => "spring",
                    ElementKind::Actuator => "actuator",
                },
            })
            .collect(),
        world_markers: figure
            .world_markers
            .iter()
            .map(|m| m.name.as_str())
            .collect(),
        follow: sources.follow,
        source_rows: frames.source_count,
        stride: frames.stride,
        times: &frames.times,
        frames: base64_f32(&frames.values),
        plots: sources.plots,
        events: sources.events,
    };
    let json = serde_json::to_string(&data).expect("invariant: the page data serialises");
    // `<` occurs in JSON only inside strings, where `\u003c` means the same: no name can close
    // the script element early.
    let json = json.replace('<', "\\u003c");
    let title = html_escape(&format!("{} — emtm view", system.name));
    fill(
        TEMPLATE,
        &[
            ("{{TITLE}}", &title),
            ("/*{{STYLE}}*/", STYLE),
            ("{{DATA}}", &json),
            ("/*{{SCRIPT}}*/", SCRIPT),
        ],
    )
}

/// The template with each marker, in the order they appear, replaced once: what is filled in
/// is never searched for the next marker.
fn fill(template: &str, parts: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + parts.iter().map(|p| p.1.len()).sum::<usize>());
    let mut rest = template;
    for (marker, value) in parts {
        let at = rest
            .find(marker)
            .expect("invariant: the template holds each marker once, in order");
        out.push_str(&rest[..at]);
        out.push_str(value);
        rest = &rest[at + marker.len()..];
    }
    out.push_str(rest);
    out
}

fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `values` as little-endian Float32, base64 (RFC 4648, with padding).
pub fn base64_f32(values: &[f64]) -> String {
    let bytes: Vec<u8> = values
        .iter()
        .flat_map(|&v| (v as f32).to_le_bytes())
        .collect();
    base64(&bytes)
}

fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if i <= chunk.len() {
                out.push(ALPHABET[((n >> shift) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::base64;

    #[test]
    fn view_base64_matches_rfc_4648_test_vectors() {
        // RFC 4648 §10.
        let cases = [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ];
        for (text, encoded) in cases {
            assert_eq!(base64(text.as_bytes()), encoded, "{text:?}");
        }
    }
}
