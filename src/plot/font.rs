//! The font every plot's text is measured and drawn with, compiled into the binary.
//!
//! The product requires plots that come out the same on a machine with no fonts installed, so
//! plotters is built with its `ab_glyph` text engine and without `ttf` (which goes through
//! font-kit and fontconfig): text is laid out and rasterised from the DejaVu Sans bytes that
//! the `dejavu` crate ships (DejaVu fonts licence, a free licence derived from the Bitstream
//! Vera one; the crate itself is MIT/Apache-2.0). SVG files name the family `sans-serif` and
//! leave the glyphs to the viewer; their layout (label widths, legend boxes) still comes from
//! the embedded font.

use std::sync::OnceLock;

use anyhow::{Result, anyhow};
use plotters::style::{FontStyle, register_font};

/// The family name the plots ask for: the generic one, so an SVG viewer picks its own sans
/// serif face for it.
pub const FONT_FAMILY: &str = "sans-serif";

/// Family names plotters may ask for on its own (default label styles); all get the one face
/// so that no lookup can miss.
const REGISTERED_FAMILIES: [&str; 3] = [FONT_FAMILY, "serif", "monospace"];

/// Make the embedded font known to plotters, once per process. Every style falls back to the
/// normal face, so bold or italic requests draw upright regular text rather than fail.
pub fn register_embedded_font() -> Result<()> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let bytes = dejavu::sans::regular();
            for family in REGISTERED_FAMILIES {
                register_font(family, FontStyle::Normal, bytes).map_err(|_| {
                    format!(
                        "the embedded DejaVu Sans font ({} bytes) does not parse",
                        bytes.len()
                    )
                })?;
            }
            Ok(())
        })
        .clone()
        .map_err(|message| anyhow!(message))
}

#[cfg(test)]
mod tests {
    use plotters::prelude::*;

    use super::*;

    /// Text drawn into a bare pixel buffer comes out as dark pixels: the glyphs come from the
    /// embedded bytes, as nothing else is reachable from this build of plotters.
    #[test]
    fn text_renders_from_the_embedded_font() {
        register_embedded_font().expect("font registers");
        let (width, height) = (200_u32, 60_u32);
        let mut pixels = vec![255_u8; (width * height * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
            root.draw(&Text::new(
                "Hg 42 kN",
                (10, 10),
                (FONT_FAMILY, 30).into_font(),
            ))
            .expect("text draws");
            root.present().expect("present");
        }
        let dark = pixels
            .chunks(3)
            .filter(|rgb| rgb.iter().all(|&c| c < 128))
            .count();
        // 8 glyphs at 30 px cover some hundreds of pixels; an empty rendering gives 0.
        assert!(dark > 200, "only {dark} dark pixels");
        // Nothing is drawn outside the box the text can occupy (x < 10 + 8 * 30, y < 10 + 40).
        let stray = pixels
            .chunks(3)
            .enumerate()
            .filter(|(index, rgb)| {
                let (x, y) = (*index as u32 % width, *index as u32 / width);
                rgb.iter().any(|&c| c < 250) && (y >= 50 || x < 8)
            })
            .count();
        assert_eq!(stray, 0);
    }

    /// After drawing, no font library and no font file is mapped into the process: the
    /// text above came from the bytes in the binary alone.
    #[cfg(target_os = "linux")]
    #[test]
    fn no_system_font_machinery_is_loaded() {
        text_renders_from_the_embedded_font();
        let maps = std::fs::read_to_string("/proc/self/maps").expect("maps");
        for needle in ["fontconfig", "freetype", ".ttf", ".otf", "/fonts/"] {
            assert!(!maps.contains(needle), "{needle} is mapped");
        }
    }

    #[test]
    fn registering_twice_is_harmless() {
        register_embedded_font().expect("first");
        register_embedded_font().expect("second");
    }
}
