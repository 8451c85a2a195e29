//! The declarations of one file, as editors show them.
//!
//! One symbol per declaration the check found in the file ([`crate::check::decls`]), in the
//! same order: its name, kind, spans and parent are the check's; this adds the text the
//! outline and the hover show (unit and value as written, details, the doc comment above it).

use super::docs::doc_comment;
use crate::ast;
use crate::check::Decl;
use crate::diag::Span;

/// What a name declares: the check's kinds.
pub use crate::check::DeclKind as SymbolKind;

/// One declaration.
#[derive(Clone, Debug, PartialEq)]
pub struct Symbol {
    pub name: String,
    pub kind: SymbolKind,
    /// The whole declaration.
    pub span: Span,
    /// The declared name (for a `world` block or a timeline: its keyword).
    pub name_span: Span,
    /// Index of the enclosing symbol in the same list.
    pub parent: Option<usize>,
    /// The unit as written (`kN*m`), or a port's kind (`point`, `body`, `joint`, `node`).
    pub unit: Option<String>,
    /// The value, default or initial value as written.
    pub value: Option<String>,
    /// More about the declaration: a joint's `revolute(world -> column)`, an instance's
    /// component, a discrete variable's type, an event's trigger, a node's properties, a
    /// flow's nodes.
    pub detail: Option<String>,
    pub doc: Option<String>,
}

/// The symbols of one file.
#[derive(Clone, Debug, Default)]
pub struct FileSymbols {
    pub symbols: Vec<Symbol>,
}

impl FileSymbols {
    /// The symbols of `file`, parsed from `source`, whose declarations the check found as
    /// `decls` (the file's range of them), the first of them with id `first`.
    pub fn new(file: &ast::File, source: &str, decls: &[Decl], first: u32) -> FileSymbols {
        let mut collector = Collector {
            source,
            symbols: Vec::new(),
            decls,
            first,
        };
        for item in &file.items {
            collector.top_item(item);
        }
        FileSymbols {
            symbols: collector.symbols,
        }
    }

    /// The symbols whose parent is `parent` (`None`: the top level).
    pub fn children(&self, parent: Option<usize>) -> impl Iterator<Item = (usize, &Symbol)> {
        self.symbols
            .iter()
            .enumerate()
            .filter(move |(_, s)| s.parent == parent)
    }
}

struct Collector<'s> {
    source: &'s str,
    symbols: Vec<Symbol>,
    decls: &'s [Decl],
    first: u32,
}

impl Collector<'_> {
    fn text(&self, span: Span) -> String {
        let text = self
            .source
            .get(span.start as usize..span.end as usize)
            .unwrap_or("");
        // Values written across lines are shown on one.
        text.split_whitespace().collect::<Vec<_>>().join(" ")
    }

    fn push(
        &mut self,
        kind: SymbolKind,
        name: &ast::Ident,
        span: Span,
        parent: Option<usize>,
    ) -> usize {
        // The check walked the file in the same order: its declaration is this symbol's.
        let (name, kind, span, name_span, parent) = match self.decls.get(self.symbols.len()) {
            Some(decl) if decl.name_span == name.span && decl.kind == kind => (
                decl.name.clone(),
                decl.kind,
                decl.span,
                decl.name_span,
                decl.parent
                    .and_then(|p| p.0.checked_sub(self.first))
                    .map(|p| p as usize),
            ),
            _ => (name.name.clone(), kind, span, name.span, parent),
        };
        self.symbols.push(Symbol {
            name,
            kind,
            span,
            name_span,
            parent,
            unit: None,
            value: None,
            detail: None,
            doc: doc_comment(self.source, span.start as usize),
        });
        self.symbols.len() - 1
    }

    fn set(
        &mut self,
        index: usize,
        unit: Option<String>,
        value: Option<String>,
        detail: Option<String>,
    ) {
        let symbol = &mut self.symbols[index];
        symbol.unit = unit;
        symbol.value = value;
        symbol.detail = detail;
    }

    fn unit(&self, unit: Option<&ast::UnitExpr>) -> Option<String> {
        unit.map(|u| self.text(u.span))
    }

    fn top_item(&mut self, item: &ast::TopItem) {
        match item {
            ast::TopItem::Use(_) => {}
            ast::TopItem::Model(m) => {
                let index = self.push(SymbolKind::Model, &m.name, m.span, None);
                for item in &m.items {
                    self.item(item, index);
                }
            }
            ast::TopItem::Component(c) => {
                let index = self.push(SymbolKind::Component, &c.name, c.span, None);
                let params: Vec<String> = c.params.iter().map(|p| self.text(p.span)).collect();
                self.set(
                    index,
                    None,
                    None,
                    Some(format!("{}({})", c.name.name, params.join(", "))),
                );
                for param in &c.params {
                    let p = self.push(
                        SymbolKind::ComponentParam,
                        &param.name,
                        param.span,
                        Some(index),
                    );
                    let unit = match &param.kind {
                        ast::ComponentParamKind::Quantity(unit) => Some(self.text(unit.span)),
                        ast::ComponentParamKind::Dimensionless => None,
                        ast::ComponentParamKind::Point => Some("point".to_owned()),
                        ast::ComponentParamKind::Body => Some("body".to_owned()),
                        ast::ComponentParamKind::Joint => Some("joint".to_owned()),
                        ast::ComponentParamKind::Node => Some("node".to_owned()),
                        ast::ComponentParamKind::Table { x, y } => Some(format!(
                            "table({} -> {})",
                            self.text(x.span),
                            self.text(y.span)
                        )),
                    };
                    let value = param.default.as_ref().map(|d| self.text(d.span));
                    self.set(p, unit, value, None);
                }
                for item in &c.items {
                    self.item(item, index);
                }
            }
            ast::TopItem::Enum(e) => {
                let index = self.push(SymbolKind::Enum, &e.name, e.span, None);
                let names: Vec<&str> = e.variants.iter().map(|v| v.name.as_str()).collect();
                self.set(
                    index,
                    None,
                    None,
                    Some(format!("{{ {} }}", names.join(", "))),
                );
                for variant in &e.variants {
                    let v = self.push(SymbolKind::Variant, variant, variant.span, Some(index));
                    self.set(v, None, None, Some(e.name.name.clone()));
                }
            }
        }
    }

    fn binding(
        &mut self,
        kind: SymbolKind,
        name: &ast::Ident,
        unit: Option<&ast::UnitExpr>,
        value: Span,
        span: Span,
        parent: usize,
    ) {
        let index = self.push(kind, name, span, Some(parent));
        let unit = self.unit(unit);
        let value = Some(self.text(value));
        self.set(index, unit, value, None);
    }

    fn item(&mut self, item: &ast::Item, parent: usize) {
        match item {
            ast::Item::Param(p) => self.binding(
                SymbolKind::Param,
                &p.name,
                p.unit.as_ref(),
                param_value_span(p),
                p.span,
                parent,
            ),
            ast::Item::Let(l) => self.binding(
                SymbolKind::Let,
                &l.name,
                l.unit.as_ref(),
                l.value.span,
                l.span,
                parent,
            ),
            ast::Item::State(s) => self.binding(
                SymbolKind::State,
                &s.name,
                s.unit.as_ref(),
                s.initial.span,
                s.span,
                parent,
            ),
            ast::Item::Output(o) => self.binding(
                SymbolKind::Output,
                &o.name,
                o.unit.as_ref(),
                o.value.span,
                o.span,
                parent,
            ),
            ast::Item::Der(_) | ast::Item::Gravity(_) => {}
            ast::Item::World(w) => {
                let keyword = ast::Ident {
                    name: "world".to_owned(),
                    span: Span {
                        end: w.span.start + 5,
                        ..w.span
                    },
                };
                let index = self.push(SymbolKind::World, &keyword, w.span, Some(parent));
                self.markers(&w.markers, index);
            }
            ast::Item::Body(b) => {
                let index = self.push(SymbolKind::Body, &b.name, b.span, Some(parent));
                let mass = b.props.iter().find(|p| p.name.name == "mass");
                let value = mass.map(|m| format!("mass = {}", self.text(m.value.span)));
                self.set(index, None, value, None);
                self.markers(&b.markers, index);
            }
            ast::Item::Joint(j) => {
                let index = self.push(SymbolKind::Joint, &j.name, j.span, Some(parent));
                let kind = match j.kind {
                    ast::JointKind::Revolute => "revolute",
                    ast::JointKind::Prismatic => "prismatic",
                    ast::JointKind::Fixed => "fixed",
                };
                let init = j.props.iter().find(|p| p.name.name == "init");
                let value = init.map(|i| self.text(i.value.span));
                let detail = format!("{kind}({} -> {})", j.parent.name, j.child.name);
                let unit = match j.kind {
                    ast::JointKind::Revolute => Some("rad".to_owned()),
                    ast::JointKind::Prismatic => Some("m".to_owned()),
                    ast::JointKind::Fixed => None,
                };
                self.set(index, unit, value, Some(detail));
            }
            ast::Item::PointMass(p) => {
                let index = self.push(SymbolKind::PointMass, &p.name, p.span, Some(parent));
                self.set(index, None, None, Some(format!("on {}", p.body.name)));
            }
            ast::Item::Spring(s) => {
                let index = self.push(SymbolKind::Spring, &s.name, s.span, Some(parent));
                let detail = format!("{} -> {}", s.from.dotted(), s.to.dotted());
                self.set(index, None, None, Some(detail));
            }
            ast::Item::Actuator(a) => {
                let index = self.push(SymbolKind::Actuator, &a.name, a.span, Some(parent));
                let detail = format!("{} -> {}", a.from.dotted(), a.to.dotted());
                self.set(index, None, None, Some(detail));
            }
            ast::Item::Drive(d) => {
                let index = self.push(SymbolKind::Drive, &d.name, d.span, Some(parent));
                let value = Some(self.text(d.value.span));
                self.set(index, None, value, Some(format!("on {}", d.joint.name)));
            }
            ast::Item::Table(t) => {
                let index = self.push(SymbolKind::Table, &t.name, t.span, Some(parent));
                let method = match t.method {
                    ast::TableMethod::Linear => "linear",
                    ast::TableMethod::Cubic => "cubic",
                };
                self.set(index, None, None, Some(method.to_owned()));
            }
            ast::Item::Instance(i) => {
                let index = self.push(SymbolKind::Instance, &i.name, i.span, Some(parent));
                self.set(index, None, None, Some(i.component.dotted()));
            }
            ast::Item::Simulation(_) | ast::Item::Sampling(_) => {}
            ast::Item::Discrete(d) => {
                let index = self.push(SymbolKind::Discrete, &d.name, d.span, Some(parent));
                let value = Some(self.text(d.initial.span));
                self.set(index, None, value, Some(d.ty.name.clone()));
            }
            ast::Item::Node(n) => {
                let index = self.push(SymbolKind::Node, &n.name, n.span, Some(parent));
                let props: Vec<String> = n
                    .props
                    .iter()
                    .map(|p| format!("{} = {};", p.name.name, self.text(p.value.span)))
                    .collect();
                self.set(index, None, None, Some(props.join(" ")));
            }
            ast::Item::Flow(f) => {
                let index = self.push(SymbolKind::Flow, &f.name, f.span, Some(parent));
                let value = Some(self.text(f.value.span));
                let detail = format!("{} -> {}", f.from.dotted(), f.to.dotted());
                self.set(index, None, value, Some(detail));
            }
            ast::Item::Timeline(t) => {
                let keyword = ast::Ident {
                    name: "timeline".to_owned(),
                    span: Span {
                        end: t.span.start + 8,
                        ..t.span
                    },
                };
                let index = self.push(SymbolKind::Timeline, &keyword, t.span, Some(parent));
                for event in &t.events {
                    let e = self.push(SymbolKind::Event, &event.name, event.span, Some(index));
                    let detail = Some(self.text(event.trigger.span()));
                    self.set(e, None, None, detail);
                }
            }
        }
    }

    fn markers(&mut self, markers: &[ast::Marker], parent: usize) {
        for marker in markers {
            let index = self.push(SymbolKind::Marker, &marker.name, marker.span, Some(parent));
            let value = Some(self.text(marker.position.span));
            self.set(index, None, value, None);
        }
    }
}

/// What a parameter's hover shows as its value: the value, the distribution, or both.
fn param_value_span(p: &ast::Param) -> Span {
    match (&p.value, &p.random) {
        (Some(value), Some(random)) => Span {
            end: random.span.end,
            ..value.span
        },
        (Some(value), None) => value.span,
        (None, Some(random)) => random.distribution.span,
        (None, None) => p.name.span,
    }
}
