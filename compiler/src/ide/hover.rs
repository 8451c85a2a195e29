//! Hover texts (Markdown): what a name declares, and what a unit or a quantity is in SI.

use super::analysis::{Analysis, SymbolRef};
use super::symbols::{Symbol, SymbolKind};
use super::walk::{WrittenUnit, units};
use crate::check::Port;
use crate::units::{self, Dimension, Unit};

/// The hover text for the root file at byte `offset`.
pub fn hover(analysis: &Analysis, offset: usize) -> Option<String> {
    let root = analysis.root();
    if let Some(written) = unit_at(analysis, offset) {
        return quantity_hover(&root.source, &written);
    }
    let target = super::definition(analysis, offset)?;
    Some(symbol_hover(analysis, target))
}

/// The written unit whose literal (number and unit) holds `offset`, innermost first.
pub(super) fn unit_at(analysis: &Analysis, offset: usize) -> Option<WrittenUnit> {
    let offset = offset as u32;
    units(&analysis.root().ast)
        .into_iter()
        .filter(|w| {
            let in_unit = w.unit.start <= offset && offset <= w.unit.end;
            let in_number = w.value.is_some() && w.span.start <= offset && offset < w.span.end;
            in_unit || in_number
        })
        .min_by_key(|w| w.span.end - w.span.start)
}

fn quantity_hover(source: &str, written: &WrittenUnit) -> Option<String> {
    let unit_text = source.get(written.unit.start as usize..written.unit.end as usize)?;
    let unit = units::parse_unit_str(unit_text).ok()?;
    let dimension = unit.dim.describe();
    let is_call_unit = written.span == written.unit;
    match written.value {
        Some(value) if !is_call_unit => {
            let literal = source
                .get(written.span.start as usize..written.span.end as usize)
                .unwrap_or(unit_text);
            Some(format!(
                "`{literal}` = `{}`\n\n{dimension}",
                si_text(value * unit.scale, unit.dim)
            ))
        }
        _ => Some(format!(
            "`{unit_text}` = `{}`\n\n{dimension}",
            si_text(unit.scale, unit.dim)
        )),
    }
}

/// `value_si` with the SI unit of `dim`: `150000 Pa`, `600 N*m`, `0.001 m^3/s`.
pub fn si_text(value_si: f64, dim: Dimension) -> String {
    let value = round12(value_si);
    let unit = si_unit(dim);
    if unit.is_empty() {
        format!("{value}")
    } else {
        format!("{value} {unit}")
    }
}

fn round12(value: f64) -> f64 {
    if !value.is_finite() {
        return value;
    }
    format!("{value:.11e}").parse().unwrap_or(value)
}

/// The SI unit emtm writes for a dimension: a named derived unit where one is customary.
pub fn si_unit(dim: Dimension) -> String {
    const NAMED: &[(Dimension, &str)] = &[
        (Dimension::LENGTH, "m"),
        (Dimension::MASS, "kg"),
        (Dimension::TIME, "s"),
        (Dimension::CURRENT, "A"),
        (Dimension::TEMPERATURE, "K"),
        (Dimension::AMOUNT, "mol"),
        (Dimension::LUMINOUS_INTENSITY, "cd"),
        (Dimension::FORCE, "N"),
        (Dimension::PRESSURE, "Pa"),
        // Energy and torque share a dimension; machines talk about torque more.
        (Dimension::ENERGY, "N*m"),
        (Dimension::POWER, "W"),
        (Dimension::CHARGE, "C"),
        (Dimension::VOLTAGE, "V"),
        (Dimension::STIFFNESS, "N/m"),
        (Dimension::DAMPING, "N*s/m"),
    ];
    if dim.is_dimensionless() {
        return String::new();
    }
    match NAMED.iter().find(|(d, _)| *d == dim) {
        Some((_, symbol)) => (*symbol).to_owned(),
        None => dim.unit_syntax(),
    }
}

/// The dimension of a unit as written, if it is a known unit.
fn dimension_of(unit_text: &str) -> Option<Unit> {
    match unit_text {
        "point" | "body" | "joint" | "node" => None,
        text => units::parse_unit_str(text).ok(),
    }
}

pub(super) fn symbol_hover(analysis: &Analysis, target: SymbolRef) -> String {
    let symbol = analysis.symbol(target);
    let file = &analysis.files[target.file];
    let mut text = String::new();
    text.push_str("```emtm\n");
    text.push_str(&signature(analysis, target));
    text.push_str("\n```\n");
    let container = symbol
        .parent
        .map(|p| &file.symbols.symbols[p])
        .filter(|p| !matches!(p.kind, SymbolKind::Timeline | SymbolKind::World));
    let mut facts = Vec::new();
    facts.push(match container {
        Some(parent) => format!(
            "{} in {} `{}`",
            kind_word(symbol),
            parent.kind.keyword(),
            parent.name
        ),
        None => kind_word(symbol).to_owned(),
    });
    // The dimensions the check found; else those of a unit the outline shows (a joint's) or
    // of a value written as one literal.
    let decl = analysis.checked.decl(analysis.decl_of(target));
    if let Some(Port::Table {
        x: Some(x),
        y: Some(y),
    }) = decl.port
    {
        facts.push(format!(
            "argument: {} · result: {}",
            x.describe(),
            y.describe()
        ));
    } else if let Some(dim) = decl.dimension() {
        facts.push(format!("dimension: {}", dim.describe()));
    } else if let Some(unit) = symbol.unit.as_deref().and_then(dimension_of) {
        facts.push(format!("dimension: {}", unit.dim.describe()));
    } else if symbol.unit.is_none()
        && let Some(unit) = value_unit(symbol).and_then(|u| dimension_of(&u))
    {
        facts.push(format!("dimension: {}", unit.dim.describe()));
    }
    if let Some(module) = &file.library {
        facts.push(format!("from `{module}`"));
    }
    text.push('\n');
    text.push_str(&facts.join(" · "));
    text.push('\n');
    if let Some(doc) = &symbol.doc {
        text.push('\n');
        text.push_str(doc);
        text.push('\n');
    }
    text
}

/// The unit of a value that is a single literal with a unit (`450 kg`).
fn value_unit(symbol: &Symbol) -> Option<String> {
    let value = symbol.value.as_deref()?;
    let (number, unit) = value.split_once(' ')?;
    if number.parse::<f64>().is_err() || unit.contains(' ') {
        return None;
    }
    Some(unit.to_owned())
}

fn kind_word(symbol: &Symbol) -> &'static str {
    match symbol.kind {
        SymbolKind::Model => "model",
        SymbolKind::Component => "component",
        SymbolKind::Enum => "enumeration",
        SymbolKind::Variant => "enum variant",
        SymbolKind::ComponentParam => match symbol.unit.as_deref() {
            Some("point") | Some("body") | Some("joint") | Some("node") => "component port",
            Some(kind) if kind.starts_with("table(") => "table parameter",
            _ => "component parameter",
        },
        SymbolKind::Param => "parameter",
        SymbolKind::Let => "let binding",
        SymbolKind::State => "first-order state",
        SymbolKind::Output => "output",
        SymbolKind::Body => "rigid body",
        SymbolKind::Marker => "marker",
        SymbolKind::World => "world frame",
        SymbolKind::Joint => "joint",
        SymbolKind::PointMass => "point mass",
        SymbolKind::Spring => "spring",
        SymbolKind::Actuator => "actuator",
        SymbolKind::Drive => "drive",
        SymbolKind::Table => "table",
        SymbolKind::Instance => "component instance",
        SymbolKind::Discrete => "discrete variable",
        SymbolKind::Timeline => "timeline",
        SymbolKind::Event => "event",
        SymbolKind::Node => "hydraulic node",
        SymbolKind::Flow => "volume flow",
    }
}

/// The declaration as a line of emtm (`param m: kg = 1 kg`).
fn signature(analysis: &Analysis, target: SymbolRef) -> String {
    let s = analysis.symbol(target);
    let unit = s
        .unit
        .as_deref()
        .map(|u| format!(": {u}"))
        .unwrap_or_default();
    let value = s
        .value
        .as_deref()
        .map(|v| format!(" = {v}"))
        .unwrap_or_default();
    let detail = s.detail.as_deref().unwrap_or("");
    match s.kind {
        SymbolKind::Param | SymbolKind::Let | SymbolKind::State | SymbolKind::Output => {
            format!("{} {}{unit}{value}", s.kind.keyword(), s.name)
        }
        SymbolKind::ComponentParam => format!("{}{unit}{value}", s.name),
        SymbolKind::Marker => format!("marker {}{value}", s.name),
        SymbolKind::Joint => {
            let init = s
                .value
                .as_deref()
                .map(|v| format!(" {{ init = {v}; }}"))
                .unwrap_or_default();
            format!("joint {}: {detail}{init}", s.name)
        }
        SymbolKind::Body => {
            let mass = s
                .value
                .as_deref()
                .map(|v| format!(" {{ {v}; }}"))
                .unwrap_or_default();
            format!("body {}{mass}", s.name)
        }
        SymbolKind::Discrete => format!("discrete {}: {detail}{value}", s.name),
        SymbolKind::Instance => format!("instance {}: {detail}(..)", s.name),
        SymbolKind::Component => format!("component {detail}"),
        SymbolKind::Enum => format!("enum {} {detail}", s.name),
        SymbolKind::Variant => format!("enum {detail} {{ .., {}, .. }}", s.name),
        SymbolKind::Event => format!("event {} {detail}", s.name),
        SymbolKind::PointMass | SymbolKind::Drive => {
            format!("{} {} {detail}{value}", s.kind.keyword(), s.name)
        }
        SymbolKind::Spring | SymbolKind::Actuator => {
            format!("{} {}({detail})", s.kind.keyword(), s.name)
        }
        SymbolKind::Table => format!("table {}({detail})", s.name),
        SymbolKind::Node => format!("node {} {{ {detail} }}", s.name),
        SymbolKind::Flow => format!("flow {}({detail}){value}", s.name),
        SymbolKind::Model | SymbolKind::World | SymbolKind::Timeline => {
            format!("{} {}", s.kind.keyword(), s.name)
        }
    }
}
