//! The declarations of one file, as editors show and look them up.
//!
//! A flat list in source order: each symbol knows its parent (a model's items, a body's
//! markers, an enum's variants, a timeline's events), the name's span for navigation, and the
//! text the hover shows (unit and value as written, and the doc comment above it).

use super::docs::doc_comment;
use crate::ast;
use crate::diag::Span;

/// What a name declares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SymbolKind {
    Model,
    Component,
    Enum,
    Variant,
    /// A component's parameter or port (`k: N/m`, `a: point`).
    ComponentParam,
    Param,
    Let,
    State,
    Output,
    Body,
    Marker,
    World,
    Joint,
    PointMass,
    Spring,
    Actuator,
    Drive,
    Table,
    Instance,
    Discrete,
    Timeline,
    Event,
    /// A hydraulic node: its name is its pressure.
    Node,
    /// A volume flow between two nodes.
    Flow,
}

impl SymbolKind {
    /// The word the language uses for it.
    pub fn keyword(self) -> &'static str {
        match self {
            SymbolKind::Model => "model",
            SymbolKind::Component => "component",
            SymbolKind::Enum => "enum",
            SymbolKind::Variant => "variant",
            SymbolKind::ComponentParam => "component parameter",
            SymbolKind::Param => "param",
            SymbolKind::Let => "let",
            SymbolKind::State => "state",
            SymbolKind::Output => "output",
            SymbolKind::Body => "body",
            SymbolKind::Marker => "marker",
            SymbolKind::World => "world",
            SymbolKind::Joint => "joint",
            SymbolKind::PointMass => "point_mass",
            SymbolKind::Spring => "spring",
            SymbolKind::Actuator => "actuator",
            SymbolKind::Drive => "drive",
            SymbolKind::Table => "table",
            SymbolKind::Instance => "instance",
            SymbolKind::Discrete => "discrete",
            SymbolKind::Timeline => "timeline",
            SymbolKind::Event => "event",
            SymbolKind::Node => "node",
            SymbolKind::Flow => "flow",
        }
    }
}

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
    /// Collect the declarations of `file`, parsed from `source`.
    pub fn new(file: &ast::File, source: &str) -> FileSymbols {
        let mut collector = Collector {
            source,
            symbols: Vec::new(),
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

    /// The names visible inside the model or component `container`: its items, its
    /// parameters and its events.
    pub fn scope(&self, container: usize) -> impl Iterator<Item = (usize, &Symbol)> {
        self.symbols.iter().enumerate().filter(move |(_, s)| {
            s.parent == Some(container)
                && !matches!(s.kind, SymbolKind::Timeline | SymbolKind::World)
                || s.kind == SymbolKind::Event
                    && s.parent.and_then(|p| self.symbols[p].parent) == Some(container)
        })
    }

    /// The top-level model or component whose text holds `offset`.
    pub fn container_at(&self, offset: usize) -> Option<usize> {
        self.children(None)
            .find(|(_, s)| {
                matches!(s.kind, SymbolKind::Model | SymbolKind::Component)
                    && (s.span.start as usize) <= offset
                    && offset <= s.span.end as usize
            })
            .map(|(i, _)| i)
    }
}

struct Collector<'s> {
    source: &'s str,
    symbols: Vec<Symbol>,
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
        self.symbols.push(Symbol {
            name: name.name.clone(),
            kind,
            span,
            name_span: name.span,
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
