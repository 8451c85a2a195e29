//! Reading `summary.json` (format `emtm-summary-1`) for plotting: only the fields the plots
//! use, each defaulted where the producer may leave it out.
//!
//! These are the plot's own structs rather than the writer's (`crate::summary`), so this
//! module depends on nothing else in the binary and a summary written by another emtm version
//! with extra fields still plots. `serde_json` writes a NaN or an infinity as `null`, so every
//! floating-point statistic is an `Option<f64>` here.

use std::path::Path;

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

/// The `format` value that marks a Monte-Carlo summary.
pub const SUMMARY_FORMAT: &str = "emtm-summary-1";

/// The parts of a summary that are plotted.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SummaryFile {
    /// Always [`SUMMARY_FORMAT`] once read.
    pub format: String,
    /// The model's name, for the titles.
    #[serde(default)]
    pub model: String,
    /// Samples the run was asked for.
    #[serde(default)]
    pub samples: u64,
    /// Samples that finished.
    #[serde(default)]
    pub completed: u64,
    /// Not every sample ran (interrupted, or shards missing).
    #[serde(default)]
    pub partial: bool,
    /// Samples whose simulation failed.
    #[serde(default)]
    pub failed: u64,
    /// The random inputs.
    #[serde(default)]
    pub factors: Vec<QuantityReport>,
    /// The reduced outputs (`max`, `rms`, ...).
    #[serde(default)]
    pub summaries: Vec<QuantityReport>,
    /// The rainflow matrices.
    #[serde(default)]
    pub rainflows: Vec<RainflowReport>,
}

/// One quantity's statistics over the samples, in its unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QuantityReport {
    /// The quantity's name in the model.
    pub name: String,
    /// Its unit's text (`kN`), possibly empty.
    #[serde(default)]
    pub unit: String,
    /// How it was obtained (`max`, or the law it was drawn from).
    #[serde(default)]
    pub kind: String,
    /// Samples with a finite value.
    #[serde(default)]
    pub n: u64,
    /// Samples whose value was NaN.
    #[serde(default)]
    pub n_nan: u64,
    /// Mean of the finite values.
    #[serde(default)]
    pub mean: Option<f64>,
    /// Their standard deviation.
    #[serde(default)]
    pub sd: Option<f64>,
    /// Smallest finite value.
    #[serde(default)]
    pub min: Option<f64>,
    /// Largest finite value.
    #[serde(default)]
    pub max: Option<f64>,
    /// Probabilities of exceeding the model's thresholds.
    #[serde(default)]
    pub exceedance: Vec<ExceedanceReport>,
    /// The classes the model declared, counted exactly.
    #[serde(default)]
    pub histogram: Option<HistogramReport>,
    /// 40 classes from min to max, spread from the quantile sketch.
    #[serde(default)]
    pub sketch_histogram: Option<HistogramReport>,
    /// Fitted distribution laws, best first.
    #[serde(default)]
    pub fits: Vec<FitReport>,
}

/// The estimated probability of exceeding one threshold, with its 95 % interval.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExceedanceReport {
    /// The threshold, in the quantity's unit.
    pub threshold: Option<f64>,
    /// Samples above it.
    #[serde(default)]
    pub count: u64,
    /// Estimated probability.
    #[serde(default)]
    pub probability: Option<f64>,
    /// Lower end of the interval.
    #[serde(default)]
    pub lower: Option<f64>,
    /// Upper end of the interval.
    #[serde(default)]
    pub upper: Option<f64>,
}

/// Equal-width classes from `lo` to `hi`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HistogramReport {
    /// Lower edge of the first class.
    pub lo: Option<f64>,
    /// Upper edge of the last class.
    pub hi: Option<f64>,
    /// Values per class.
    pub counts: Vec<u64>,
    /// Values below `lo`.
    #[serde(default)]
    pub below: u64,
    /// Values above `hi`.
    #[serde(default)]
    pub above: u64,
}

/// A distribution law fitted to the values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    /// `normal`, `lognormal`, `weibull`, ...
    pub law: String,
    /// Named parameters, in the quantity's unit except dimensionless shapes. Read from
    /// `["mean", 12.3]` pairs (what the summary writes) or `{"name": "mean", "value": 12.3}`
    /// objects (the runtime's `FitParameter`).
    #[serde(default, deserialize_with = "parameter_list")]
    pub parameters: Vec<(String, Option<f64>)>,
    /// Kolmogorov–Smirnov distance between the fit and the values.
    #[serde(default, alias = "ks_d")]
    pub ks_distance: Option<f64>,
    /// The KS test's p-value.
    #[serde(default)]
    pub p_value: Option<f64>,
}

/// One fit parameter in either spelling the producers use.
#[derive(Deserialize)]
#[serde(untagged)]
enum ParameterEntry {
    Pair(String, Option<f64>),
    Named { name: String, value: Option<f64> },
}

fn parameter_list<'de, D: serde::Deserializer<'de>>(
    deserializer: D,
) -> std::result::Result<Vec<(String, Option<f64>)>, D::Error> {
    let entries = Vec::<ParameterEntry>::deserialize(deserializer)?;
    Ok(entries
        .into_iter()
        .map(|entry| match entry {
            ParameterEntry::Pair(name, value) | ParameterEntry::Named { name, value } => {
                (name, value)
            }
        })
        .collect())
}

/// Rainflow cycle counts by range and mean class.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RainflowReport {
    /// The counted signal's name.
    pub name: String,
    /// Its unit's text.
    #[serde(default)]
    pub unit: String,
    /// Upper edge of the last range class (the first starts at 0).
    pub range_max: Option<f64>,
    /// Lower edge of the first mean class; `None` with `mean_hi`: one mean class.
    #[serde(default)]
    pub mean_lo: Option<f64>,
    /// Upper edge of the last mean class.
    #[serde(default)]
    pub mean_hi: Option<f64>,
    /// `cycles[range class][mean class]` (half cycles count 0.5).
    #[serde(default)]
    pub cycles: Vec<Vec<f64>>,
    /// All cycles counted.
    #[serde(default)]
    pub total_cycles: f64,
    /// Cycles outside the classes.
    #[serde(default)]
    pub outside: f64,
}

/// Whether `bytes` look like a JSON document (first non-blank byte `{`), so an input without
/// a `.json` extension is still recognised.
pub fn looks_like_json(bytes: &[u8]) -> bool {
    bytes
        .iter()
        .find(|byte| !byte.is_ascii_whitespace())
        .is_some_and(|&byte| byte == b'{')
}

/// Read and check the summary at `path`.
pub fn read_summary(path: &Path) -> Result<SummaryFile> {
    let bytes = crate::result_files::read_capped(path, crate::result_files::MAX_SUMMARY_BYTES)?;
    parse_summary(&bytes, path)
}

/// Parse a summary; `source` names the file in errors.
pub fn parse_summary(bytes: &[u8], source: &Path) -> Result<SummaryFile> {
    let document: serde_json::Value = serde_json::from_slice(bytes)
        .with_context(|| format!("{} is not JSON", source.display()))?;
    match document.get("format").and_then(serde_json::Value::as_str) {
        Some(SUMMARY_FORMAT) => {}
        Some(other) => bail!(
            "{} has format `{other}`; emtm plot reads `{SUMMARY_FORMAT}`",
            source.display()
        ),
        None => bail!(
            "{} is not an emtm summary (no \"format\": \"{SUMMARY_FORMAT}\")",
            source.display()
        ),
    }
    serde_json::from_value(document)
        .with_context(|| format!("{} is a malformed emtm summary", source.display()))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// [`CRANE_SUMMARY`] parsed, for the plots' tests.
    pub(crate) fn crane() -> SummaryFile {
        parse_summary(CRANE_SUMMARY.as_bytes(), Path::new("summary.json")).expect("parses")
    }

    /// A summary as the producer writes it, cut down by hand, with the fields plots ignore
    /// (`state`, `work`, `quantiles`, ...) kept so that they are shown to be ignored.
    pub(crate) const CRANE_SUMMARY: &str = r#"{
      "format": "emtm-summary-1", "emtm_version": "0.1.0", "model": "CraneLoading",
      "model_hash": "ab12", "seed": 7, "samples": 1000, "completed": 1000,
      "partial": false, "failed": 0, "shard": null,
      "factors": [
        { "name": "payload", "unit": "t", "kind": "normal (per sample)", "n": 1000,
          "n_nan": 0, "mean": 2.0, "sd": 0.1, "mean_error": 0.003, "min": 1.7, "max": 2.3,
          "quantiles": [ {"p": 0.5, "value": 2.0} ], "quantile_resolution": 0.01,
          "exceedance": [], "histogram": null,
          "sketch_histogram": { "lo": 1.7, "hi": 2.3, "counts": [100, 300, 400, 200],
                                "below": 0, "above": 0 },
          "fits": [ {"law": "normal", "parameters": [["mean", 2.0], ["sd", 0.1]],
                     "ks_distance": 0.01, "p_value": 0.9} ] }
      ],
      "summaries": [
        { "name": "peak_lift", "unit": "kN", "kind": "max", "n": 1000, "n_nan": 2,
          "mean": 12.3, "sd": 0.8, "mean_error": 0.025, "min": 10.1, "max": 15.2,
          "quantiles": [ {"p": 0.05, "value": 11.0}, {"p": 0.95, "value": 13.6} ],
          "quantile_resolution": 0.01,
          "exceedance": [ {"threshold": 14.0, "count": 30, "probability": 0.03,
                           "lower": 0.021, "upper": 0.043} ],
          "histogram": { "lo": 10.0, "hi": 16.0, "counts": [50, 400, 450, 60, 30, 5],
                         "below": 0, "above": 5 },
          "sketch_histogram": { "lo": 10.1, "hi": 15.2, "counts": [3, 10], "below": 0,
                                "above": 0 },
          "fits": [
            {"law": "lognormal", "parameters": [["median", 12.2], ["sigma", 0.065]],
             "ks_distance": 0.03, "p_value": 0.4},
            {"law": "normal", "parameters": [["mean", 12.3], ["sd", 0.8]],
             "ks_distance": 0.02, "p_value": 0.7},
            {"law": "weibull", "parameters": [["scale", 12.7], ["shape", 17.0]],
             "ks_distance": null, "p_value": null} ] }
      ],
      "rainflows": [
        { "name": "lift_blocks", "unit": "kN", "range_max": 40.0, "mean_lo": -20.0,
          "mean_hi": 20.0, "cycles": [[0.0, 1.5], [2.0, 0.5], [0.0, 10.0]],
          "total_cycles": 14.0, "outside": 0.0 },
        { "name": "fold_blocks", "unit": "kN", "range_max": 10.0, "mean_lo": null,
          "mean_hi": null, "cycles": [[4.0], [1.0]], "total_cycles": 5.0, "outside": 0.5 }
      ],
      "failures": [], "work": {"steps": 1, "rejected_steps": 0, "rhs_evaluations": 6,
      "events": 0}, "state": {"anything": [1, 2, 3]}
    }"#;

    #[test]
    fn a_hand_written_summary_parses() {
        let summary =
            parse_summary(CRANE_SUMMARY.as_bytes(), Path::new("summary.json")).expect("parses");
        assert_eq!(summary.model, "CraneLoading");
        assert_eq!(
            (summary.samples, summary.completed, summary.partial),
            (1000, 1000, false)
        );
        assert_eq!(summary.factors.len(), 1);
        assert_eq!(summary.factors[0].histogram, None);
        let peak = &summary.summaries[0];
        assert_eq!(
            (peak.name.as_str(), peak.unit.as_str(), peak.n, peak.n_nan),
            ("peak_lift", "kN", 1000, 2)
        );
        assert_eq!(peak.mean, Some(12.3));
        assert_eq!(peak.exceedance[0].threshold, Some(14.0));
        let declared = peak.histogram.as_ref().expect("declared histogram");
        assert_eq!(
            (declared.lo, declared.hi, declared.above),
            (Some(10.0), Some(16.0), 5)
        );
        assert_eq!(declared.counts, vec![50, 400, 450, 60, 30, 5]);
        assert_eq!(peak.fits.len(), 3);
        assert_eq!(
            peak.fits[0].parameters[0],
            ("median".to_string(), Some(12.2))
        );
        assert_eq!(peak.fits[2].ks_distance, None);
        let blocks = &summary.rainflows[0];
        assert_eq!((blocks.mean_lo, blocks.mean_hi), (Some(-20.0), Some(20.0)));
        assert_eq!(blocks.cycles[2][1], 10.0);
        assert_eq!(summary.rainflows[1].mean_lo, None);
        assert_eq!(summary.rainflows[1].outside, 0.5);
    }

    #[test]
    fn fit_parameters_read_as_pairs_or_as_named_objects() {
        let text = r#"{"format": "emtm-summary-1", "summaries": [{"name": "x", "fits": [
            {"law": "lognormal", "parameters": [{"name": "mu", "value": 2.5},
                                                {"name": "sigma", "value": null}],
             "ks_d": 0.04},
            {"law": "normal", "parameters": [["mean", 1.0], ["sd", 0.5]]}]}]}"#;
        let summary = parse_summary(text.as_bytes(), Path::new("s.json")).expect("parses");
        let fits = &summary.summaries[0].fits;
        assert_eq!(
            fits[0].parameters,
            vec![("mu".to_string(), Some(2.5)), ("sigma".to_string(), None)]
        );
        assert_eq!(fits[0].ks_distance, Some(0.04));
        assert_eq!(fits[1].parameters[1], ("sd".to_string(), Some(0.5)));
        assert_eq!(fits[1].ks_distance, None);
    }

    #[test]
    fn missing_optional_fields_default() {
        let text = r#"{"format": "emtm-summary-1", "summaries": [{"name": "x"}]}"#;
        let summary = parse_summary(text.as_bytes(), Path::new("s.json")).expect("parses");
        assert_eq!(summary.model, "");
        assert!(!summary.partial);
        assert_eq!(summary.summaries[0].n, 0);
        assert_eq!(summary.summaries[0].sketch_histogram, None);
    }

    #[test]
    fn json_that_is_not_a_summary_is_refused_by_name() {
        let error = parse_summary(br#"{"name": "x"}"#, Path::new("dir/other.json"))
            .expect_err("not a summary");
        let message = format!("{error:#}");
        assert!(message.contains("dir/other.json"), "{message}");
        assert!(message.contains("not an emtm summary"), "{message}");

        let error = parse_summary(br#"{"format": "emtm-summary-9"}"#, Path::new("new.json"))
            .expect_err("other format");
        let message = format!("{error:#}");
        assert!(
            message.contains("new.json has format `emtm-summary-9`"),
            "{message}"
        );

        let error = parse_summary(b"{ nope", Path::new("broken.json")).expect_err("not JSON");
        assert!(format!("{error:#}").contains("broken.json is not JSON"));

        let error = parse_summary(
            br#"{"format": "emtm-summary-1", "summaries": [{"unit": "kN"}]}"#,
            Path::new("bad.json"),
        )
        .expect_err("quantity without a name");
        let message = format!("{error:#}");
        assert!(
            message.contains("bad.json is a malformed emtm summary"),
            "{message}"
        );
        assert!(message.contains("name"), "{message}");
    }

    #[test]
    fn json_is_sniffed_by_its_first_byte() {
        assert!(looks_like_json(b"  \n{\"format\": 1}"));
        assert!(!looks_like_json(b"time,x\n0,1\n"));
        assert!(!looks_like_json(b""));
    }
}
