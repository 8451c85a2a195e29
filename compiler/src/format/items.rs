//! Writing files, top-level items, model items and the blocks that hold them: one item per
//! line, four spaces per level, `name: unit = value`, a space before `{`. A block written on
//! one line (`point_mass cargo on jib { mass = m; at = tip; }`) stays on one line when it
//! holds no comment and fits.

use super::expr::{BRACES, PARENS, Prec};
use super::writer::{MAX_WIDTH, Writer};
use crate::ast;
use crate::diag::Span;

/// Anything that stands on lines of its own inside a block.
#[derive(Clone, Copy)]
enum Line<'a> {
    Item(&'a ast::Item),
    Property(&'a ast::Property),
    Marker(&'a ast::Marker),
    Event(&'a ast::Event),
    Action(&'a ast::Action),
    Sampling(&'a ast::SamplingEntry),
}

impl Line<'_> {
    fn span(&self) -> Span {
        match self {
            Line::Item(item) => item_span(item),
            Line::Property(property) => property.span,
            Line::Marker(marker) => marker.span,
            Line::Event(event) => event.span,
            Line::Action(action) => action.span(),
            Line::Sampling(entry) => entry.span(),
        }
    }
}

fn item_span(item: &ast::Item) -> Span {
    match item {
        ast::Item::Param(x) => x.span,
        ast::Item::Let(x) => x.span,
        ast::Item::State(x) => x.span,
        ast::Item::Der(x) => x.span,
        ast::Item::Gravity(x) => x.span,
        ast::Item::World(x) => x.span,
        ast::Item::Body(x) => x.span,
        ast::Item::Joint(x) => x.span,
        ast::Item::PointMass(x) => x.span,
        ast::Item::Spring(x) => x.span,
        ast::Item::Actuator(x) => x.span,
        ast::Item::Drive(x) => x.span,
        ast::Item::Table(x) => x.span,
        ast::Item::Output(x) => x.span,
        ast::Item::Instance(x) => x.span,
        ast::Item::Simulation(x) => x.span,
        ast::Item::Discrete(x) => x.span,
        ast::Item::Timeline(x) => x.span,
        ast::Item::Sampling(x) => x.span,
        ast::Item::Node(x) => x.span,
        ast::Item::Flow(x) => x.span,
    }
}

fn top_item_span(item: &ast::TopItem) -> Span {
    match item {
        ast::TopItem::Use(x) => x.span,
        ast::TopItem::Component(x) => x.span,
        ast::TopItem::Model(x) => x.span,
        ast::TopItem::Enum(x) => x.span,
    }
}

impl Writer<'_> {
    pub(super) fn file(&mut self, file: &ast::File) {
        self.open_block();
        let mut previous: Option<&ast::TopItem> = None;
        for item in &file.items {
            let span = top_item_span(item);
            let start = span.start as usize;
            // Top-level items other than consecutive `use`s are separated by a blank line.
            let both_uses = matches!(
                (previous, item),
                (Some(ast::TopItem::Use(_)), ast::TopItem::Use(_))
            );
            if previous.is_some() && !both_uses {
                self.newline_blank();
            }
            self.comments_before(start);
            self.blank_line_before(start);
            self.guarded(start, span.end as usize, |w| w.top_item(item));
            self.code_written(span.end as usize);
            self.trailing(span.end as usize);
            self.newline();
            previous = Some(item);
        }
        self.comments_before(self.src.len());
        while self.out.ends_with("\n\n") {
            self.out.pop();
        }
        if self.out == "\n" {
            self.out.clear();
        }
    }

    /// A blank line unless one was just written.
    fn newline_blank(&mut self) {
        if !self.out.is_empty() && !self.out.ends_with("\n\n") {
            self.out.push('\n');
        }
        self.open_block();
    }

    fn top_item(&mut self, item: &ast::TopItem) {
        match item {
            ast::TopItem::Use(u) => {
                self.write("use ");
                match &u.target {
                    ast::UseTarget::Library(path) => self.write(&path.dotted()),
                    ast::UseTarget::File { path, .. } => self.write(&format!("\"{path}\"")),
                }
                self.write(";");
            }
            ast::TopItem::Component(c) => {
                self.write("component ");
                self.write(&c.name.name);
                let open = self.find_byte(c.name.span.end as usize, b'(');
                self.list(&PARENS, open, &c.params, &|p| p.span, &|w, p| {
                    w.component_param(p);
                });
                let after = c.params.last().map_or(open + 1, |p| p.span.end as usize);
                let lines: Vec<Line<'_>> = c.items.iter().map(Line::Item).collect();
                self.block_after_with(after, c.span, &lines, false);
            }
            ast::TopItem::Model(m) => {
                self.write("model ");
                self.write(&m.name.name);
                let lines: Vec<Line<'_>> = m.items.iter().map(Line::Item).collect();
                self.block_after_with(m.name.span.end as usize, m.span, &lines, false);
            }
            ast::TopItem::Enum(e) => {
                self.write("enum ");
                self.write(&e.name.name);
                self.write(" ");
                let open = self.find_byte(e.name.span.end as usize, b'{');
                self.list(&BRACES, open, &e.variants, &|v| v.span, &|w, v| {
                    w.write(&v.name)
                });
            }
        }
    }

    fn component_param(&mut self, param: &ast::ComponentParam) {
        self.write(&param.name.name);
        match &param.kind {
            ast::ComponentParamKind::Quantity(unit) => {
                self.write(": ");
                let text = self.unit_text(unit).to_owned();
                self.write(&text);
            }
            ast::ComponentParamKind::Dimensionless => {}
            ast::ComponentParamKind::Point => self.write(": point"),
            ast::ComponentParamKind::Body => self.write(": body"),
            ast::ComponentParamKind::Joint => self.write(": joint"),
            ast::ComponentParamKind::Node => self.write(": node"),
            ast::ComponentParamKind::Table { x, y } => {
                let text = format!("{} -> {}", self.unit_text(x), self.unit_text(y));
                self.write(": table(");
                self.write(&text);
                self.write(")");
            }
        }
        if let Some(default) = &param.default {
            self.write(" = ");
            self.expr(default, Prec::If);
        }
    }

    /// ` { lines }` for an item whose header ends at `after` and whose block closes at the end
    /// of `span`, or `;` when the item was written with `;` for an empty block.
    fn block_after(&mut self, after: usize, span: Span, lines: &[Line<'_>]) {
        self.block_after_with(after, span, lines, true);
    }

    fn block_after_with(
        &mut self,
        after: usize,
        span: Span,
        lines: &[Line<'_>],
        may_stay_on_one_line: bool,
    ) {
        let open = self.next_token(after);
        if self.src.as_bytes().get(open) == Some(&b';') {
            self.write(";");
            return;
        }
        let close = (span.end as usize).saturating_sub(1);
        self.write(" ");
        self.block_with(open, close, lines, may_stay_on_one_line);
    }

    /// `{ ... }` with `{` at source offset `open` and `}` at `close`.
    fn block(&mut self, open: usize, close: usize, lines: &[Line<'_>]) {
        self.block_with(open, close, lines, true);
    }

    /// A block; with `may_stay_on_one_line` unset (models and components) always one line
    /// per item.
    fn block_with(
        &mut self,
        open: usize,
        close: usize,
        lines: &[Line<'_>],
        may_stay_on_one_line: bool,
    ) {
        let one_line = may_stay_on_one_line
            && !self.inline_only
            && !lines.is_empty()
            && !self.breaks_between(open, close)
            && !self.has_comment_in(open, close)
            && {
                let mut scratch = Writer::scratch(self.src);
                scratch.block(open, close, lines);
                self.column() + scratch.out.chars().count() <= MAX_WIDTH
            };
        if self.inline_only || one_line {
            self.write("{");
            for line in lines {
                self.write(" ");
                self.line(*line);
            }
            self.write(if lines.is_empty() { "}" } else { " }" });
            return;
        }
        if lines.is_empty() && !self.has_comment_in(open, close) {
            self.write("{}");
            return;
        }
        self.write("{");
        self.code_written(open + 1);
        self.trailing(open + 1);
        self.newline();
        self.indent();
        self.open_block();
        for line in lines {
            let span = line.span();
            let (start, end) = (span.start as usize, span.end as usize);
            self.comments_before(start);
            self.blank_line_before(start);
            self.guarded(start, end, |w| w.line(*line));
            self.code_written(end);
            self.trailing(end);
            self.newline();
        }
        self.comments_before(close);
        self.dedent();
        self.write("}");
        self.code_written(close + 1);
    }

    fn line(&mut self, line: Line<'_>) {
        match line {
            Line::Item(item) => self.item(item),
            Line::Property(property) => {
                self.write(&property.name.name);
                self.write(" = ");
                self.expr(&property.value, Prec::If);
                self.write(";");
            }
            Line::Marker(marker) => {
                self.write("marker ");
                self.write(&marker.name.name);
                self.write(" = ");
                self.expr(&marker.position, Prec::If);
                self.write(";");
            }
            Line::Event(event) => self.event(event),
            Line::Action(action) => self.action(action),
            Line::Sampling(entry) => self.sampling_entry(entry),
        }
    }

    fn sampling_entry(&mut self, entry: &ast::SamplingEntry) {
        match entry {
            ast::SamplingEntry::Setting(property) => self.line(Line::Property(property)),
            ast::SamplingEntry::Correlation {
                first,
                second,
                value,
                ..
            } => {
                self.write("correlation ");
                self.write(&first.dotted());
                self.write(", ");
                self.write(&second.dotted());
                self.write(" = ");
                self.expr(value, Prec::If);
                self.write(";");
            }
            ast::SamplingEntry::Summary(s) => self.summarized("summary", s),
            ast::SamplingEntry::Rainflow(s) => self.summarized("rainflow", s),
        }
    }

    fn summarized(&mut self, keyword: &str, s: &ast::Summarized) {
        self.write(keyword);
        self.write(" ");
        self.write(&s.name.name);
        if let Some(unit) = &s.unit {
            self.write(": ");
            let text = self.unit_text(unit).to_owned();
            self.write(&text);
        }
        self.write(" = ");
        self.expr(&s.value, Prec::If);
        self.props_after(s.value.span.end as usize, s.span, &s.props);
    }

    /// `keyword name: unit = value;`
    fn binding(
        &mut self,
        keyword: &str,
        name: &ast::Ident,
        unit: Option<&ast::UnitExpr>,
        value: &ast::Expr,
    ) {
        self.binding_head(keyword, name, unit, Some(value));
        self.write(";");
    }

    fn binding_head(
        &mut self,
        keyword: &str,
        name: &ast::Ident,
        unit: Option<&ast::UnitExpr>,
        value: Option<&ast::Expr>,
    ) {
        self.write(keyword);
        self.write(" ");
        self.write(&name.name);
        if let Some(unit) = unit {
            self.write(": ");
            let text = self.unit_text(unit).to_owned();
            self.write(&text);
        }
        if let Some(value) = value {
            self.write(" = ");
            self.expr(value, Prec::If);
        }
    }

    fn item(&mut self, item: &ast::Item) {
        match item {
            ast::Item::Param(p) => {
                self.binding_head("param", &p.name, p.unit.as_ref(), p.value.as_ref());
                if let Some(random) = &p.random {
                    self.write(" ~ ");
                    self.expr(&random.distribution, Prec::If);
                    if random.per_cycle.is_some() {
                        self.write(" per cycle");
                    }
                }
                self.write(";");
            }
            ast::Item::Let(l) => self.binding("let", &l.name, l.unit.as_ref(), &l.value),
            ast::Item::State(s) => {
                self.binding_head("state", &s.name, s.unit.as_ref(), Some(&s.initial));
                self.props_after(s.initial.span.end as usize, s.span, &s.props);
            }
            ast::Item::Output(o) => self.binding("output", &o.name, o.unit.as_ref(), &o.value),
            ast::Item::Der(d) => {
                self.write("der(");
                self.write(&d.target.dotted());
                self.write(") = ");
                self.expr(&d.value, Prec::If);
                self.write(";");
            }
            ast::Item::Gravity(g) => {
                self.write("gravity = ");
                self.expr(&g.value, Prec::If);
                self.write(";");
            }
            ast::Item::World(w) => {
                self.write("world");
                let lines: Vec<Line<'_>> = w.markers.iter().map(Line::Marker).collect();
                self.block_after(w.span.start as usize + "world".len(), w.span, &lines);
            }
            ast::Item::Body(b) => {
                self.write("body ");
                self.write(&b.name.name);
                let mut lines: Vec<Line<'_>> = b.props.iter().map(Line::Property).collect();
                lines.extend(b.markers.iter().map(Line::Marker));
                lines.sort_by_key(|line| line.span().start);
                self.block_after(b.name.span.end as usize, b.span, &lines);
            }
            ast::Item::Joint(j) => {
                self.write("joint ");
                self.write(&j.name.name);
                self.write(": ");
                self.write(match j.kind {
                    ast::JointKind::Revolute => "revolute",
                    ast::JointKind::Prismatic => "prismatic",
                    ast::JointKind::Fixed => "fixed",
                });
                self.write("(");
                self.write(&j.parent.name);
                self.write(" -> ");
                self.write(&j.child.name);
                self.write(")");
                let after = self.find_byte(j.child.span.end as usize, b')') + 1;
                self.props_after(after, j.span, &j.props);
            }
            ast::Item::PointMass(p) => {
                self.write("point_mass ");
                self.write(&p.name.name);
                self.write(" on ");
                self.write(&p.body.name);
                self.props_after(p.body.span.end as usize, p.span, &p.props);
            }
            ast::Item::Spring(s) => {
                self.two_point("spring", &s.name, &s.from, &s.to, s.span, &s.props)
            }
            ast::Item::Actuator(a) => {
                self.two_point("actuator", &a.name, &a.from, &a.to, a.span, &a.props);
            }
            ast::Item::Drive(d) => {
                self.write("drive ");
                self.write(&d.name.name);
                self.write(" on ");
                self.write(&d.joint.name);
                self.write(" = ");
                self.expr(&d.value, Prec::If);
                self.write(";");
            }
            ast::Item::Table(t) => {
                self.write("table ");
                self.write(&t.name.name);
                self.write(match t.method {
                    ast::TableMethod::Linear => "(linear)",
                    ast::TableMethod::Cubic => "(cubic)",
                });
                let after = self.find_byte(t.method_span.end as usize, b')') + 1;
                self.props_after(after, t.span, &t.props);
            }
            ast::Item::Instance(i) => {
                self.write("instance ");
                self.write(&i.name.name);
                self.write(": ");
                self.write(&i.component.dotted());
                let open = self.find_byte(i.component.span.end as usize, b'(');
                self.list(&PARENS, open, &i.args, &|a| a.span, &|w, a| {
                    w.write(&a.name.name);
                    w.write(" = ");
                    w.expr(&a.value, Prec::If);
                });
                self.write(";");
            }
            ast::Item::Simulation(s) => {
                self.write("simulation");
                let lines: Vec<Line<'_>> = s.props.iter().map(Line::Property).collect();
                self.block_after(s.span.start as usize + "simulation".len(), s.span, &lines);
            }
            ast::Item::Discrete(d) => {
                self.write("discrete ");
                self.write(&d.name.name);
                self.write(": ");
                self.write(&d.ty.name);
                self.write(" = ");
                self.expr(&d.initial, Prec::If);
                self.write(";");
            }
            ast::Item::Timeline(t) => {
                self.write("timeline");
                let lines: Vec<Line<'_>> = t.events.iter().map(Line::Event).collect();
                self.block_after(t.span.start as usize + "timeline".len(), t.span, &lines);
            }
            ast::Item::Sampling(block) => {
                self.write("sampling");
                let lines: Vec<Line<'_>> = block.entries.iter().map(Line::Sampling).collect();
                self.block_after(
                    block.span.start as usize + "sampling".len(),
                    block.span,
                    &lines,
                );
            }
            ast::Item::Node(n) => {
                self.write("node ");
                self.write(&n.name.name);
                self.props_after(n.name.span.end as usize, n.span, &n.props);
            }
            ast::Item::Flow(f) => {
                self.write("flow ");
                self.write(&f.name.name);
                self.write("(");
                self.write(&f.from.dotted());
                self.write(" -> ");
                self.write(&f.to.dotted());
                self.write(") = ");
                self.expr(&f.value, Prec::If);
                self.write(";");
            }
        }
    }

    fn props_after(&mut self, after: usize, span: Span, props: &[ast::Property]) {
        let lines: Vec<Line<'_>> = props.iter().map(Line::Property).collect();
        self.block_after(after, span, &lines);
    }

    fn two_point(
        &mut self,
        keyword: &str,
        name: &ast::Ident,
        from: &ast::Path,
        to: &ast::Path,
        span: Span,
        props: &[ast::Property],
    ) {
        self.write(keyword);
        self.write(" ");
        self.write(&name.name);
        self.write("(");
        self.write(&from.dotted());
        self.write(" -> ");
        self.write(&to.dotted());
        self.write(")");
        let after = self.find_byte(to.span.end as usize, b')') + 1;
        self.props_after(after, span, props);
    }

    fn event(&mut self, event: &ast::Event) {
        self.write("event ");
        self.write(&event.name.name);
        self.write(" ");
        match &event.trigger {
            ast::Trigger::At { time, .. } => {
                self.write("at ");
                self.expr(time, Prec::If);
            }
            ast::Trigger::After { event, delay, .. } => {
                self.write("after ");
                self.write(&event.name);
                if let Some(delay) = delay {
                    self.write(" + ");
                    self.expr(delay, Prec::If);
                }
            }
            ast::Trigger::When {
                condition,
                hysteresis,
                ..
            } => {
                self.write("when ");
                self.condition(condition);
                if let Some(hysteresis) = hysteresis {
                    self.write(" hysteresis ");
                    self.expr(hysteresis, Prec::If);
                }
            }
        }
        let lines: Vec<Line<'_>> = event.actions.iter().map(Line::Action).collect();
        let after = event.trigger.span().end as usize;
        let open = self.find_byte(after, b'{');
        let close = (event.span.end as usize).saturating_sub(1);
        self.write(" ");
        self.block(open, close, &lines);
    }

    fn action(&mut self, action: &ast::Action) {
        match action {
            ast::Action::Assign { target, value, .. } => {
                self.write(&target.dotted());
                self.write(" = ");
                self.expr(value, Prec::If);
            }
            ast::Action::Reinit {
                target,
                rate,
                value,
                ..
            } => {
                self.write("reinit(");
                if *rate {
                    self.write("der(");
                    self.write(&target.dotted());
                    self.write(")");
                } else {
                    self.write(&target.dotted());
                }
                self.write(", ");
                self.expr(value, Prec::If);
                self.write(")");
            }
            ast::Action::Stop { reason, .. } => {
                self.write("stop");
                if let Some(reason) = reason {
                    self.write(&format!(" \"{reason}\""));
                }
            }
            ast::Action::Log { text, .. } => self.write(&format!("log \"{text}\"")),
            ast::Action::Warn { text, .. } => self.write(&format!("warn \"{text}\"")),
        }
        self.write(";");
    }
}
