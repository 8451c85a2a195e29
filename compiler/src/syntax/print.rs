//! A deterministic, S-expression-like text form of the AST, for golden tests and debugging.
//!
//! Items go one per line, indented by nesting; expressions are written on one line in prefix
//! form with every operator explicit, so precedence and associativity can be read off
//! directly: `x * 2 m + 1` prints as `(+ (* x (num 2.0 <m>)) (num 1.0))`. With
//! [`Spans::Show`], every node is followed by `@start..end` (byte offsets) and names by their
//! own span. Numbers use Rust's shortest round-trip formatting.

use std::fmt::Write as _;

use crate::ast::{self, ExprKind, UnOp};
use crate::diag::Span;

/// Whether to print byte spans after nodes and names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spans {
    Show,
    Hide,
}

/// The whole file, one top-level item after the other, ending with a newline.
pub fn file(file: &ast::File, spans: Spans) -> String {
    let mut printer = Printer::new(spans);
    for item in &file.items {
        printer.top_item(item);
    }
    printer.out
}

/// One expression on one line.
pub fn expr(expr: &ast::Expr, spans: Spans) -> String {
    let mut printer = Printer::new(spans);
    printer.expr(expr);
    printer.out
}

struct Printer {
    out: String,
    spans: Spans,
    indent: usize,
}

impl Printer {
    fn new(spans: Spans) -> Printer {
        Printer {
            out: String::new(),
            spans,
            indent: 0,
        }
    }

    fn span(&mut self, span: Span) {
        if self.spans == Spans::Show {
            // Writing to a String cannot fail.
            let _ = write!(self.out, "@{}..{}", span.start, span.end);
        }
    }

    fn text(&mut self, text: &str) {
        self.out.push_str(text);
    }

    fn ident(&mut self, ident: &ast::Ident) {
        self.out.push_str(&ident.name);
        self.span(ident.span);
    }

    fn path(&mut self, path: &ast::Path) {
        self.text("(path");
        for segment in &path.segments {
            self.text(" ");
            self.ident(segment);
        }
        self.text(")");
        self.span(path.span);
    }

    fn unit(&mut self, unit: &ast::UnitExpr) {
        self.text("<");
        if unit.factors.is_empty() {
            self.text("1");
        }
        for (index, factor) in unit.factors.iter().enumerate() {
            if index > 0 {
                self.text(" ");
            }
            self.ident(&factor.name);
            if factor.exponent != 1 {
                let _ = write!(self.out, "^{}", factor.exponent);
            }
        }
        self.text(">");
        self.span(unit.span);
    }

    fn optional_unit(&mut self, unit: Option<&ast::UnitExpr>) {
        if let Some(unit) = unit {
            self.text(" ");
            self.unit(unit);
        }
    }

    fn line_start(&mut self) {
        for _ in 0..self.indent {
            self.out.push_str("  ");
        }
    }

    /// Opens `(head name` on a new line; the caller closes it with [`Printer::close`].
    fn open(&mut self, head: &str) {
        self.line_start();
        self.text("(");
        self.text(head);
    }

    fn close(&mut self, span: Span) {
        self.text(")");
        self.span(span);
        self.text("\n");
    }

    /// Closes a node whose children went on their own lines.
    fn close_block(&mut self, span: Span) {
        self.line_start();
        self.close(span);
    }

    fn top_item(&mut self, item: &ast::TopItem) {
        match item {
            ast::TopItem::Use(use_item) => {
                self.open("use ");
                match &use_item.target {
                    ast::UseTarget::Library(path) => self.path(path),
                    ast::UseTarget::File { path, span } => {
                        let _ = write!(self.out, "(file {path:?})");
                        self.span(*span);
                    }
                }
                self.close(use_item.span);
            }
            ast::TopItem::Component(component) => {
                self.open("component ");
                self.ident(&component.name);
                self.text("\n");
                self.indent += 1;
                for param in &component.params {
                    self.component_param(param);
                }
                self.items(&component.items);
                self.indent -= 1;
                self.close_block(component.span);
            }
            ast::TopItem::Model(model) => {
                self.open("model ");
                self.ident(&model.name);
                self.text("\n");
                self.indent += 1;
                self.items(&model.items);
                self.indent -= 1;
                self.close_block(model.span);
            }
            ast::TopItem::Enum(decl) => {
                self.open("enum ");
                self.ident(&decl.name);
                for variant in &decl.variants {
                    self.text(" ");
                    self.ident(variant);
                }
                self.close(decl.span);
            }
        }
    }

    fn sampling_entry(&mut self, entry: &ast::SamplingEntry) {
        match entry {
            ast::SamplingEntry::Setting(property) => {
                self.properties(std::slice::from_ref(property))
            }
            ast::SamplingEntry::Correlation {
                first,
                second,
                value,
                span,
            } => {
                self.open("correlation ");
                self.path(first);
                self.text(" ");
                self.path(second);
                self.text(" ");
                self.expr(value);
                self.close(*span);
            }
            ast::SamplingEntry::Summary(s) => self.summarized("summary", s),
            ast::SamplingEntry::Rainflow(s) => self.summarized("rainflow", s),
        }
    }

    fn summarized(&mut self, head: &str, s: &ast::Summarized) {
        self.open(head);
        self.text(" ");
        self.ident(&s.name);
        self.optional_unit(s.unit.as_ref());
        self.text(" = ");
        self.expr(&s.value);
        self.block_properties(&s.props, s.span);
    }

    fn event(&mut self, event: &ast::Event) {
        self.open("event ");
        self.ident(&event.name);
        self.text(" ");
        match &event.trigger {
            ast::Trigger::At { time, span } => {
                self.text("(at ");
                self.expr(time);
                self.text(")");
                self.span(*span);
            }
            ast::Trigger::After { event, delay, span } => {
                self.text("(after ");
                self.ident(event);
                if let Some(delay) = delay {
                    self.text(" ");
                    self.expr(delay);
                }
                self.text(")");
                self.span(*span);
            }
            ast::Trigger::When {
                condition,
                hysteresis,
                span,
            } => {
                self.text("(when ");
                self.expr(condition);
                if let Some(hysteresis) = hysteresis {
                    self.text(" hysteresis ");
                    self.expr(hysteresis);
                }
                self.text(")");
                self.span(*span);
            }
        }
        self.text("\n");
        self.indent += 1;
        for action in &event.actions {
            self.action(action);
        }
        self.indent -= 1;
        self.close_block(event.span);
    }

    fn action(&mut self, action: &ast::Action) {
        match action {
            ast::Action::Assign {
                target,
                value,
                span,
            } => {
                self.open("assign ");
                self.path(target);
                self.text(" ");
                self.expr(value);
                self.close(*span);
            }
            ast::Action::Reinit {
                target,
                rate,
                value,
                span,
            } => {
                self.open(if *rate { "reinit-rate " } else { "reinit " });
                self.path(target);
                self.text(" ");
                self.expr(value);
                self.close(*span);
            }
            ast::Action::Stop { reason, span } => {
                self.open("stop");
                if let Some(reason) = reason {
                    let _ = write!(self.out, " {reason:?}");
                }
                self.close(*span);
            }
            ast::Action::Log { text, span } => {
                self.open("log");
                let _ = write!(self.out, " {text:?}");
                self.close(*span);
            }
            ast::Action::Warn { text, span } => {
                self.open("warn");
                let _ = write!(self.out, " {text:?}");
                self.close(*span);
            }
        }
    }

    fn pattern(&mut self, pattern: &ast::Pattern) {
        match pattern {
            ast::Pattern::Name(ident) => self.ident(ident),
            ast::Pattern::Qualified {
                enumeration,
                variant,
            } => {
                self.ident(enumeration);
                self.text(".");
                self.ident(variant);
            }
            ast::Pattern::Int { value, span } => {
                let _ = write!(self.out, "{value}");
                self.span(*span);
            }
            ast::Pattern::Bool { value, span } => {
                let _ = write!(self.out, "{value}");
                self.span(*span);
            }
            ast::Pattern::Wildcard(span) => {
                self.text("_");
                self.span(*span);
            }
        }
    }

    fn component_param(&mut self, param: &ast::ComponentParam) {
        self.open("param ");
        self.ident(&param.name);
        match &param.kind {
            ast::ComponentParamKind::Quantity(unit) => {
                self.text(" ");
                self.unit(unit);
            }
            ast::ComponentParamKind::Dimensionless => self.text(" dimensionless"),
            ast::ComponentParamKind::Point => self.text(" point"),
            ast::ComponentParamKind::Body => self.text(" body"),
            ast::ComponentParamKind::Joint => self.text(" joint"),
            ast::ComponentParamKind::Node => self.text(" node"),
            ast::ComponentParamKind::Table { x, y } => {
                self.text(" table ");
                self.unit(x);
                self.text(" -> ");
                self.unit(y);
            }
        }
        if let Some(default) = &param.default {
            self.text(" = ");
            self.expr(default);
        }
        self.close(param.span);
    }

    fn items(&mut self, items: &[ast::Item]) {
        for item in items {
            self.item(item);
        }
    }

    fn item(&mut self, item: &ast::Item) {
        match item {
            ast::Item::Param(param) => {
                self.open("param");
                self.text(" ");
                self.ident(&param.name);
                self.optional_unit(param.unit.as_ref());
                if let Some(value) = &param.value {
                    self.text(" = ");
                    self.expr(value);
                }
                if let Some(random) = &param.random {
                    self.text(" ~ ");
                    self.expr(&random.distribution);
                    if random.per_cycle.is_some() {
                        self.text(" per-cycle");
                    }
                }
                self.close(param.span);
            }
            ast::Item::Let(binding) => self.binding(
                "let",
                &binding.name,
                binding.unit.as_ref(),
                &binding.value,
                binding.span,
            ),
            ast::Item::State(state) => {
                self.open("state");
                self.text(" ");
                self.ident(&state.name);
                self.optional_unit(state.unit.as_ref());
                self.text(" = ");
                self.expr(&state.initial);
                self.block_properties(&state.props, state.span);
            }
            ast::Item::Output(output) => self.binding(
                "output",
                &output.name,
                output.unit.as_ref(),
                &output.value,
                output.span,
            ),
            ast::Item::Der(der) => {
                self.open("der ");
                self.path(&der.target);
                self.text(" ");
                self.expr(&der.value);
                self.close(der.span);
            }
            ast::Item::Gravity(gravity) => {
                self.open("gravity ");
                self.expr(&gravity.value);
                self.close(gravity.span);
            }
            ast::Item::World(world) => {
                self.open("world\n");
                self.indent += 1;
                for marker in &world.markers {
                    self.marker(marker);
                }
                self.indent -= 1;
                self.close_block(world.span);
            }
            ast::Item::Body(body) => {
                self.open("body ");
                self.ident(&body.name);
                self.text("\n");
                self.indent += 1;
                self.properties(&body.props);
                for marker in &body.markers {
                    self.marker(marker);
                }
                self.indent -= 1;
                self.close_block(body.span);
            }
            ast::Item::Joint(joint) => {
                self.open("joint ");
                self.ident(&joint.name);
                let kind = match joint.kind {
                    ast::JointKind::Revolute => " revolute",
                    ast::JointKind::Prismatic => " prismatic",
                    ast::JointKind::Fixed => " fixed",
                };
                self.text(kind);
                self.span(joint.kind_span);
                self.text(" ");
                self.ident(&joint.parent);
                self.text(" -> ");
                self.ident(&joint.child);
                self.block_properties(&joint.props, joint.span);
            }
            ast::Item::PointMass(point_mass) => {
                self.open("point_mass ");
                self.ident(&point_mass.name);
                self.text(" on ");
                self.ident(&point_mass.body);
                self.block_properties(&point_mass.props, point_mass.span);
            }
            ast::Item::Spring(spring) => {
                self.two_point("spring", &spring.name, &spring.from, &spring.to);
                self.block_properties(&spring.props, spring.span);
            }
            ast::Item::Actuator(actuator) => {
                self.two_point("actuator", &actuator.name, &actuator.from, &actuator.to);
                self.block_properties(&actuator.props, actuator.span);
            }
            ast::Item::Drive(drive) => {
                self.open("drive ");
                self.ident(&drive.name);
                self.text(" on ");
                self.ident(&drive.joint);
                self.text(" ");
                self.expr(&drive.value);
                self.close(drive.span);
            }
            ast::Item::Table(table) => {
                self.open("table ");
                self.ident(&table.name);
                let method = match table.method {
                    ast::TableMethod::Linear => " linear",
                    ast::TableMethod::Cubic => " cubic",
                };
                self.text(method);
                self.span(table.method_span);
                self.block_properties(&table.props, table.span);
            }
            ast::Item::Instance(instance) => {
                self.open("instance ");
                self.ident(&instance.name);
                self.text(" ");
                self.path(&instance.component);
                for argument in &instance.args {
                    self.text(" (arg ");
                    self.ident(&argument.name);
                    self.text(" ");
                    self.expr(&argument.value);
                    self.text(")");
                    self.span(argument.span);
                }
                self.close(instance.span);
            }
            ast::Item::Simulation(simulation) => {
                self.open("simulation");
                self.block_properties(&simulation.props, simulation.span);
            }
            ast::Item::Discrete(discrete) => {
                self.open("discrete ");
                self.ident(&discrete.name);
                self.text(" ");
                self.ident(&discrete.ty);
                self.text(" ");
                self.expr(&discrete.initial);
                self.close(discrete.span);
            }
            ast::Item::Timeline(timeline) => {
                self.open("timeline\n");
                self.indent += 1;
                for event in &timeline.events {
                    self.event(event);
                }
                self.indent -= 1;
                self.close_block(timeline.span);
            }
            ast::Item::Sampling(sampling) => {
                self.open("sampling\n");
                self.indent += 1;
                for entry in &sampling.entries {
                    self.sampling_entry(entry);
                }
                self.indent -= 1;
                self.close_block(sampling.span);
            }
            ast::Item::Node(node) => {
                self.open("node ");
                self.ident(&node.name);
                self.block_properties(&node.props, node.span);
            }
            ast::Item::Flow(flow) => {
                self.two_point("flow", &flow.name, &flow.from, &flow.to);
                self.text(" ");
                self.expr(&flow.value);
                self.close(flow.span);
            }
        }
    }

    fn binding(
        &mut self,
        head: &str,
        name: &ast::Ident,
        unit: Option<&ast::UnitExpr>,
        value: &ast::Expr,
        span: Span,
    ) {
        self.open(head);
        self.text(" ");
        self.ident(name);
        self.optional_unit(unit);
        self.text(" = ");
        self.expr(value);
        self.close(span);
    }

    fn two_point(&mut self, head: &str, name: &ast::Ident, from: &ast::Path, to: &ast::Path) {
        self.open(head);
        self.text(" ");
        self.ident(name);
        self.text(" ");
        self.path(from);
        self.text(" -> ");
        self.path(to);
    }

    /// Ends an opened item with its properties, each on its own line.
    fn block_properties(&mut self, props: &[ast::Property], span: Span) {
        if props.is_empty() {
            self.close(span);
            return;
        }
        self.text("\n");
        self.indent += 1;
        self.properties(props);
        self.indent -= 1;
        self.close_block(span);
    }

    fn properties(&mut self, props: &[ast::Property]) {
        for property in props {
            self.open("prop ");
            self.ident(&property.name);
            self.text(" ");
            self.expr(&property.value);
            self.close(property.span);
        }
    }

    fn marker(&mut self, marker: &ast::Marker) {
        self.open("marker ");
        self.ident(&marker.name);
        self.text(" ");
        self.expr(&marker.position);
        self.close(marker.span);
    }

    fn expr(&mut self, expr: &ast::Expr) {
        match &expr.kind {
            ExprKind::Number { value, unit } => {
                let _ = write!(self.out, "(num {value:?}");
                self.optional_unit(unit.as_ref());
                self.text(")");
            }
            ExprKind::Vector { elements, unit } => {
                self.text("(vec");
                for element in elements {
                    self.text(" ");
                    self.expr(element);
                }
                self.optional_unit(unit.as_ref());
                self.text(")");
            }
            ExprKind::Path(path) => {
                // The path's span equals the expression's, so print it once.
                self.text("(path");
                for segment in &path.segments {
                    self.text(" ");
                    self.ident(segment);
                }
                self.text(")");
            }
            ExprKind::Time => self.text("time"),
            ExprKind::Unary { op, operand } => {
                self.text(match op {
                    UnOp::Neg => "(neg ",
                    UnOp::Not => "(not ",
                });
                self.expr(operand);
                self.text(")");
            }
            ExprKind::Binary { op, lhs, rhs } => {
                self.text("(");
                self.text(op.symbol());
                self.text(" ");
                self.expr(lhs);
                self.text(" ");
                self.expr(rhs);
                self.text(")");
            }
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => {
                self.text("(if ");
                self.expr(cond);
                self.text(" ");
                self.expr(then);
                self.text(" ");
                self.expr(otherwise);
                self.text(")");
            }
            ExprKind::Call { func, args } => {
                self.text("(call ");
                self.ident(func);
                for argument in args {
                    self.text(" ");
                    self.expr(argument);
                }
                self.text(")");
            }
            ExprKind::Field { base, field } => {
                self.text("(field ");
                self.expr(base);
                self.text(" ");
                self.ident(field);
                self.text(")");
            }
            ExprKind::Bool(value) => {
                let _ = write!(self.out, "{value}");
            }
            ExprKind::Match { scrutinee, arms } => {
                self.text("(match ");
                self.expr(scrutinee);
                for arm in arms {
                    self.text(" (arm");
                    for pattern in &arm.patterns {
                        self.text(" ");
                        self.pattern(pattern);
                    }
                    self.text(" => ");
                    self.expr(&arm.value);
                    self.text(")");
                    self.span(arm.span);
                }
                self.text(")");
            }
        }
        self.span(expr.span);
    }
}
