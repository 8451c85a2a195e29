//! Scatter of a summary against a drawn factor, from `samples.csv`: one point per completed
//! sample, with the Pearson correlation coefficient in the title, so that the factors that
//! drive a summary stand out.
//!
//! r = Σ(x − x̄)(y − ȳ) / √(Σ(x − x̄)² Σ(y − ȳ)²) over the samples where both are finite,
//! computed about the means (two passes) so that large offsets do not cancel digits. It is
//! undefined for fewer than two samples or a constant factor or summary; the title says which.

use std::ops::Range;

use anyhow::{Result, bail};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::{
    BAR_BLUE, Figure, TITLE_SIZE, draw_axes, drawing_error, finite_extent, padded_range,
};
use super::font::FONT_FAMILY;
use super::names::strip_unit;
use super::samples_file::SamplesTable;
use super::text::format_number;

/// Why a correlation could not be computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoCorrelation {
    TooFewSamples,
    ConstantX,
    ConstantY,
}

/// The Pearson correlation of `points`.
pub fn pearson(points: &[(f64, f64)]) -> Result<f64, NoCorrelation> {
    if points.len() < 2 {
        return Err(NoCorrelation::TooFewSamples);
    }
    let n = points.len() as f64;
    let mean_x = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = points.iter().map(|p| p.1).sum::<f64>() / n;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for &(x, y) in points {
        let (dx, dy) = (x - mean_x, y - mean_y);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    if sxx == 0.0 {
        return Err(NoCorrelation::ConstantX);
    }
    if syy == 0.0 {
        return Err(NoCorrelation::ConstantY);
    }
    Ok((sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0))
}

/// Everything a scatter plot shows.
#[derive(Clone, Debug, PartialEq)]
pub struct ScatterFigure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub points: Vec<(f64, f64)>,
    pub correlation: Result<f64, NoCorrelation>,
    pub x_range: Range<f64>,
    pub y_range: Range<f64>,
}

/// The scatter of column `y` against column `x` (full names) of `table`.
pub fn scatter_figure(table: &SamplesTable, x: &str, y: &str) -> Result<ScatterFigure> {
    let column = |name: &str| -> Result<&Vec<f64>> {
        match table.columns.iter().position(|c| c == name) {
            Some(index) => Ok(&table.values[index]),
            None => bail!("{} has no column `{name}`", table.source.display()),
        }
    };
    let points: Vec<(f64, f64)> = column(x)?
        .iter()
        .zip(column(y)?)
        .map(|(&x, &y)| (x, y))
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    if points.is_empty() {
        bail!(
            "{}: no completed sample has finite `{x}` and `{y}` ({} failed)",
            table.source.display(),
            table.n_failed
        );
    }
    let correlation = pearson(&points);
    let (x_name, y_name) = (strip_unit(x), strip_unit(y));
    let r_text = match correlation {
        Ok(r) => format!("r = {}", format_number(r)),
        Err(NoCorrelation::TooFewSamples) => "r undefined (one sample)".to_string(),
        Err(NoCorrelation::ConstantX) => format!("r undefined ({x_name} constant)"),
        Err(NoCorrelation::ConstantY) => format!("r undefined ({y_name} constant)"),
    };
    let mut title = format!("{y_name} against {x_name}: {r_text}, n = {}", points.len());
    if table.n_failed > 0 {
        title.push_str(&format!(", {} failed", table.n_failed));
    }
    let (x_lo, x_hi) = finite_extent(points.iter().map(|p| p.0)).unwrap_or((0.0, 1.0));
    let (y_lo, y_hi) = finite_extent(points.iter().map(|p| p.1)).unwrap_or((0.0, 1.0));
    Ok(ScatterFigure {
        title,
        x_label: x.to_string(),
        y_label: y.to_string(),
        x_range: padded_range(x_lo, x_hi, 0.05),
        y_range: padded_range(y_lo, y_hi, 0.05),
        points,
        correlation,
    })
}

/// Points drawn opaque up to this many; beyond, translucent so that density shows.
const OPAQUE_POINTS: usize = 500;

impl Figure for ScatterFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT_FAMILY, TITLE_SIZE))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d(self.x_range.clone(), self.y_range.clone())
            .map_err(drawing_error)?;
        draw_axes(&mut chart, &self.x_label, &self.y_label)?;
        let opacity = if self.points.len() > OPAQUE_POINTS {
            0.35
        } else {
            0.8
        };
        let fill = BAR_BLUE.mix(opacity).filled();
        chart
            .draw_series(self.points.iter().map(|&point| Circle::new(point, 3, fill)))
            .map_err(drawing_error)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;

    /// x = 1, 2, 3, 4 and y = 2, 4, 5, 4: means 2.5 and 3.75; Σdxdy = 2.625 − 0.125 +
    /// 0.625 + 0.375 = 3.5, Σdx² = 5, Σdy² = 4.75, r = 3.5/√23.75 = 0.718185.
    #[test]
    fn pearson_matches_the_hand_computation() {
        let points = [(1.0, 2.0), (2.0, 4.0), (3.0, 5.0), (4.0, 4.0)];
        let r = pearson(&points).expect("defined");
        assert!((r - 0.718_185).abs() < 1e-6, "{r}");
        // A large offset does not change it (the sums are about the means).
        let shifted: Vec<(f64, f64)> = points.iter().map(|&(x, y)| (x + 1e9, y - 1e9)).collect();
        assert!((pearson(&shifted).expect("defined") - r).abs() < 1e-9);
        let line: Vec<(f64, f64)> = (0..5)
            .map(|i| (f64::from(i), -2.0 * f64::from(i)))
            .collect();
        assert!((pearson(&line).expect("defined") + 1.0).abs() < 1e-15);
        assert_eq!(pearson(&[(1.0, 2.0)]), Err(NoCorrelation::TooFewSamples));
        assert_eq!(
            pearson(&[(1.0, 2.0), (1.0, 3.0)]),
            Err(NoCorrelation::ConstantX)
        );
        assert_eq!(
            pearson(&[(1.0, 2.0), (2.0, 2.0)]),
            Err(NoCorrelation::ConstantY)
        );
    }

    fn table(values: Vec<Vec<f64>>, n_failed: usize) -> SamplesTable {
        SamplesTable {
            source: PathBuf::from("mc/samples.csv"),
            columns: vec!["payload [t]".to_string(), "peak_lift [kN]".to_string()],
            values,
            n_failed,
        }
    }

    #[test]
    fn the_title_carries_r_and_the_counts() {
        let figure = scatter_figure(
            &table(vec![vec![1.0, 2.0, 3.0, 4.0], vec![2.0, 4.0, 5.0, 4.0]], 1),
            "payload [t]",
            "peak_lift [kN]",
        )
        .expect("figure");
        assert_eq!(
            figure.title,
            "peak_lift against payload: r = 0.7182, n = 4, 1 failed"
        );
        assert_eq!(
            (figure.x_label.as_str(), figure.y_label.as_str()),
            ("payload [t]", "peak_lift [kN]")
        );
        // x 1..4 with 5 % of 3 each side; y 2..5 likewise.
        assert!(
            (figure.x_range.start - 0.85).abs() < 1e-12
                && (figure.x_range.end - 4.15).abs() < 1e-12
        );
        assert!(
            (figure.y_range.start - 1.85).abs() < 1e-12
                && (figure.y_range.end - 5.15).abs() < 1e-12
        );
    }

    /// One sample: no correlation, and axes around the point (±5 % of each value).
    #[test]
    fn a_single_sample_is_a_point_with_ranges_around_it() {
        let figure = scatter_figure(
            &table(vec![vec![2.0], vec![10.0]], 0),
            "payload [t]",
            "peak_lift [kN]",
        )
        .expect("figure");
        assert_eq!(
            figure.title,
            "peak_lift against payload: r undefined (one sample), n = 1"
        );
        assert!(
            (figure.x_range.start - 1.9).abs() < 1e-12 && (figure.x_range.end - 2.1).abs() < 1e-12
        );
        assert!(
            (figure.y_range.start - 9.5).abs() < 1e-12 && (figure.y_range.end - 10.5).abs() < 1e-12
        );
    }
}
