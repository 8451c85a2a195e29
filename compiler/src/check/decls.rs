//! The declarations of every loaded file, one flat table in file order.
//!
//! Each declaration knows what it is, where it is (its span carries its file), the
//! declaration it sits in (a model's items, a body's markers, an enum's variants, a
//! timeline's events) and the unit written with it. The order is the order of the text, file
//! by file, so that a file's declarations are one contiguous range of [`DeclId`]s and an
//! outline lists them as written.

use crate::ast;
use crate::diag::Span;
use crate::units::{self, Dimension};

/// A declaration, by its index in [`super::Checked::decls`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DeclId(pub u32);

/// What a name declares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeclKind {
    Model,
    Component,
    Enum,
    Variant,
    /// A component's parameter or port (`k: N/m`, `a: point`); [`Decl::port`] says which.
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

impl DeclKind {
    /// The word the language uses for it.
    pub fn keyword(self) -> &'static str {
        match self {
            DeclKind::Model => "model",
            DeclKind::Component => "component",
            DeclKind::Enum => "enum",
            DeclKind::Variant => "variant",
            DeclKind::ComponentParam => "component parameter",
            DeclKind::Param => "param",
            DeclKind::Let => "let",
            DeclKind::State => "state",
            DeclKind::Output => "output",
            DeclKind::Body => "body",
            DeclKind::Marker => "marker",
            DeclKind::World => "world",
            DeclKind::Joint => "joint",
            DeclKind::PointMass => "point_mass",
            DeclKind::Spring => "spring",
            DeclKind::Actuator => "actuator",
            DeclKind::Drive => "drive",
            DeclKind::Table => "table",
            DeclKind::Instance => "instance",
            DeclKind::Discrete => "discrete",
            DeclKind::Timeline => "timeline",
            DeclKind::Event => "event",
            DeclKind::Node => "node",
            DeclKind::Flow => "flow",
        }
    }

    /// Whether a model or a component: a scope of names.
    pub fn is_container(self) -> bool {
        matches!(self, DeclKind::Model | DeclKind::Component)
    }
}

/// What a component parameter stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Port {
    /// A quantity (of the declared unit's dimension, or dimensionless).
    Quantity,
    Point,
    Body,
    Joint,
    /// A hydraulic node: its pressure as a value, an endpoint of flows.
    Node,
    /// A table, called like one declared in the component.
    Table {
        x: Option<Dimension>,
        y: Option<Dimension>,
    },
}

/// A unit as written in a declaration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WrittenUnit {
    pub span: Span,
    /// Its dimension, when it is a known unit (an unknown one is lowering's to report).
    pub dim: Option<Dimension>,
}

/// One declaration.
#[derive(Clone, Debug, PartialEq)]
pub struct Decl {
    pub name: String,
    pub kind: DeclKind,
    /// The whole declaration; its `file` is the file it lives in.
    pub span: Span,
    /// The declared name (for a `world` block or a timeline: its keyword).
    pub name_span: Span,
    /// The declaration it sits in: a model or component for its items, a body or world block
    /// for markers, an enum for variants, a timeline for events.
    pub parent: Option<DeclId>,
    /// The unit written with it (`param m: kg`, `state p: MPa`, `k: N/m`).
    pub unit: Option<WrittenUnit>,
    /// For a component parameter, what it stands for.
    pub port: Option<Port>,
    /// The type a discrete variable is declared with (`Valve`, `int`, `bool`), and the
    /// component an instance instantiates, as written; what they name is bound like any
    /// other name use.
    pub type_name: Option<String>,
}

impl Decl {
    /// The dimension of the name as a value, where the declaration fixes it: its written
    /// unit's, or what it declares (a node is its pressure, a flow its volume flow rate).
    pub fn dimension(&self) -> Option<Dimension> {
        if let Some(unit) = self.unit {
            return unit.dim;
        }
        match (self.kind, self.port) {
            (DeclKind::Node, _) | (DeclKind::ComponentParam, Some(Port::Node)) => {
                Some(Dimension::PRESSURE)
            }
            (DeclKind::Flow, _) => Some(Dimension::FLOW),
            _ => None,
        }
    }
}

/// Append the declarations of `file` to `decls`.
pub(super) fn collect(file: &ast::File, decls: &mut Vec<Decl>) {
    let mut collector = Collector { decls };
    for item in &file.items {
        collector.top_item(item);
    }
}

struct Collector<'d> {
    decls: &'d mut Vec<Decl>,
}

fn written(unit: &ast::UnitExpr) -> WrittenUnit {
    WrittenUnit {
        span: unit.span,
        dim: units::resolve_unit(unit).ok().map(|u| u.dim),
    }
}

impl Collector<'_> {
    fn push(
        &mut self,
        kind: DeclKind,
        name: &ast::Ident,
        span: Span,
        parent: Option<DeclId>,
    ) -> DeclId {
        self.decls.push(Decl {
            name: name.name.clone(),
            kind,
            span,
            name_span: name.span,
            parent,
            unit: None,
            port: None,
            type_name: None,
        });
        DeclId(self.decls.len() as u32 - 1)
    }

    fn last(&mut self) -> &mut Decl {
        let n = self.decls.len();
        &mut self.decls[n - 1]
    }

    fn top_item(&mut self, item: &ast::TopItem) {
        match item {
            ast::TopItem::Use(_) => {}
            ast::TopItem::Model(m) => {
                let id = self.push(DeclKind::Model, &m.name, m.span, None);
                for item in &m.items {
                    self.item(item, id);
                }
            }
            ast::TopItem::Component(c) => {
                let id = self.push(DeclKind::Component, &c.name, c.span, None);
                for param in &c.params {
                    self.push(DeclKind::ComponentParam, &param.name, param.span, Some(id));
                    let (unit, port) = match &param.kind {
                        ast::ComponentParamKind::Quantity(unit) => {
                            (Some(written(unit)), Port::Quantity)
                        }
                        ast::ComponentParamKind::Dimensionless => (None, Port::Quantity),
                        ast::ComponentParamKind::Point => (None, Port::Point),
                        ast::ComponentParamKind::Body => (None, Port::Body),
                        ast::ComponentParamKind::Joint => (None, Port::Joint),
                        ast::ComponentParamKind::Node => (None, Port::Node),
                        ast::ComponentParamKind::Table { x, y } => (
                            None,
                            Port::Table {
                                x: written(x).dim,
                                y: written(y).dim,
                            },
                        ),
                    };
                    let decl = self.last();
                    decl.unit = unit;
                    decl.port = Some(port);
                }
                for item in &c.items {
                    self.item(item, id);
                }
            }
            ast::TopItem::Enum(e) => {
                let id = self.push(DeclKind::Enum, &e.name, e.span, None);
                for variant in &e.variants {
                    self.push(DeclKind::Variant, variant, variant.span, Some(id));
                }
            }
        }
    }

    fn binding(
        &mut self,
        kind: DeclKind,
        name: &ast::Ident,
        unit: Option<&ast::UnitExpr>,
        span: Span,
        parent: DeclId,
    ) {
        self.push(kind, name, span, Some(parent));
        self.last().unit = unit.map(written);
    }

    fn item(&mut self, item: &ast::Item, parent: DeclId) {
        let simple = |kind| Some(kind);
        let kind = match item {
            ast::Item::Param(p) => {
                return self.binding(DeclKind::Param, &p.name, p.unit.as_ref(), p.span, parent);
            }
            ast::Item::Let(l) => {
                return self.binding(DeclKind::Let, &l.name, l.unit.as_ref(), l.span, parent);
            }
            ast::Item::State(s) => {
                return self.binding(DeclKind::State, &s.name, s.unit.as_ref(), s.span, parent);
            }
            ast::Item::Output(o) => {
                return self.binding(DeclKind::Output, &o.name, o.unit.as_ref(), o.span, parent);
            }
            ast::Item::World(w) => {
                let keyword = keyword_ident("world", w.span);
                let id = self.push(DeclKind::World, &keyword, w.span, Some(parent));
                return self.markers(&w.markers, id);
            }
            ast::Item::Body(b) => {
                let id = self.push(DeclKind::Body, &b.name, b.span, Some(parent));
                return self.markers(&b.markers, id);
            }
            ast::Item::Timeline(t) => {
                let keyword = keyword_ident("timeline", t.span);
                let id = self.push(DeclKind::Timeline, &keyword, t.span, Some(parent));
                for event in &t.events {
                    self.push(DeclKind::Event, &event.name, event.span, Some(id));
                }
                return;
            }
            ast::Item::Instance(i) => {
                self.push(DeclKind::Instance, &i.name, i.span, Some(parent));
                self.last().type_name = Some(i.component.dotted());
                return;
            }
            ast::Item::Discrete(d) => {
                self.push(DeclKind::Discrete, &d.name, d.span, Some(parent));
                self.last().type_name = Some(d.ty.name.clone());
                return;
            }
            ast::Item::Joint(_) => simple(DeclKind::Joint),
            ast::Item::PointMass(_) => simple(DeclKind::PointMass),
            ast::Item::Spring(_) => simple(DeclKind::Spring),
            ast::Item::Actuator(_) => simple(DeclKind::Actuator),
            ast::Item::Drive(_) => simple(DeclKind::Drive),
            ast::Item::Table(_) => simple(DeclKind::Table),
            ast::Item::Node(_) => simple(DeclKind::Node),
            ast::Item::Flow(_) => simple(DeclKind::Flow),
            ast::Item::Der(_)
            | ast::Item::Gravity(_)
            | ast::Item::Simulation(_)
            | ast::Item::Sampling(_) => None,
        };
        if let (Some(kind), Some(name)) = (kind, crate::lower::scope::declared_name(item)) {
            self.push(kind, name, item.span(), Some(parent));
        }
    }

    fn markers(&mut self, markers: &[ast::Marker], parent: DeclId) {
        for marker in markers {
            self.push(DeclKind::Marker, &marker.name, marker.span, Some(parent));
        }
    }
}

/// A block's keyword as its name: `world`, `timeline`.
fn keyword_ident(keyword: &str, block: Span) -> ast::Ident {
    ast::Ident {
        name: keyword.to_owned(),
        span: Span {
            end: (block.start + keyword.len() as u32).min(block.end),
            ..block
        },
    }
}
