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
            Line::Item(item) => item.span(),
            Line::Property(property) => property.span,
            Line::Marker(marker) => marker.span,
            Line::Event(event) => event.span,
            Line::Action(action) => action.span(),
            Line::Sampling(entry) => entry.span(),
        }
    }
}

impl Writer<'_> {
    pub(super) fn file(&mut self, file: &ast::File) {
        self.open_block();
        let mut previous: Option<&ast::TopItem> = None;
        for item in &file.items {
            let span = item.span();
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
                self.item_keyword(u.span, "use");
                let end = match &u.target {
                    ast::UseTarget::Library(path) => self.header_path(path, " "),
                    ast::UseTarget::File { path, span } => self.header_piece(
                        span.start as usize,
                        span.end as usize,
                        &format!(" \"{path}\""),
                    ),
                };
                self.header_token(end, ";");
            }
            ast::TopItem::Component(c) => {
                self.item_keyword(c.span, "component");
                self.header_name(&c.name);
                let open = self.find_byte(c.name.span.end as usize, b'(');
                self.header_comments(open);
                let close = self.list(&PARENS, open, &c.params, &|p| p.span, &|w, p| {
                    w.component_param(p);
                });
                let lines: Vec<Line<'_>> = c.items.iter().map(Line::Item).collect();
                self.block_after_with(close + 1, c.span, &lines, false);
            }
            ast::TopItem::Model(m) => {
                self.item_keyword(m.span, "model");
                self.header_name(&m.name);
                let lines: Vec<Line<'_>> = m.items.iter().map(Line::Item).collect();
                self.block_after_with(m.name.span.end as usize, m.span, &lines, false);
            }
            ast::TopItem::Enum(e) => {
                self.item_keyword(e.span, "enum");
                self.header_name(&e.name);
                self.write(" ");
                let open = self.find_byte(e.name.span.end as usize, b'{');
                self.header_comments(open);
                self.list(&BRACES, open, &e.variants, &|v| v.span, &|w, v| {
                    w.write(&v.name)
                });
            }
        }
    }

    /// The keyword an item starts with, at the start of its span.
    fn item_keyword(&mut self, span: Span, keyword: &str) {
        self.write(keyword);
        self.code_written(span.start as usize + keyword.len());
    }

    /// ` name` in a header, after the comments in front of it; returns where it ends.
    fn header_name(&mut self, name: &ast::Ident) -> usize {
        self.header_piece(
            name.span.start as usize,
            name.span.end as usize,
            &format!(" {}", name.name),
        )
    }

    /// `path` after `prefix` (a space or nothing) in a header; returns where it ends.
    fn header_path(&mut self, path: &ast::Path, prefix: &str) -> usize {
        self.header_piece(
            path.span.start as usize,
            path.span.end as usize,
            &format!("{prefix}{}", path.dotted()),
        )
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
        self.code_written(after);
        let open = self.next_token(after);
        let commented = self.header_comments(open);
        if self.src.as_bytes().get(open) == Some(&b';') {
            self.write(";");
            return;
        }
        let close = (span.end as usize).saturating_sub(1);
        // A comment in front of the brace already ends in a space or a line break.
        if !commented {
            self.write(" ");
        }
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
                self.code_written(property.name.span.end as usize);
                self.assigned(property.name.span.end as usize, &property.value);
            }
            Line::Marker(marker) => {
                self.item_keyword(marker.span, "marker");
                let end = self.header_name(&marker.name);
                self.assigned(end, &marker.position);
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
        let end = self.binding_head(keyword, &s.name, s.unit.as_ref(), Some(&s.value));
        self.props_after(end, s.span, &s.props);
    }

    /// `keyword name: unit = value;`
    fn binding(
        &mut self,
        keyword: &str,
        name: &ast::Ident,
        unit: Option<&ast::UnitExpr>,
        value: &ast::Expr,
    ) {
        let end = self.binding_head(keyword, name, unit, Some(value));
        self.header_token(end, ";");
    }

    /// `keyword name: unit = value` without the `;`; returns where the last piece ends in the
    /// source.
    fn binding_head(
        &mut self,
        keyword: &str,
        name: &ast::Ident,
        unit: Option<&ast::UnitExpr>,
        value: Option<&ast::Expr>,
    ) -> usize {
        self.write(keyword);
        let mut end = self.header_name(name);
        if let Some(unit) = unit {
            self.header_token(end, ":");
            let text = format!(" {}", self.unit_text(unit));
            end = self.header_piece(unit.span.start as usize, unit.span.end as usize, &text);
        }
        if let Some(value) = value {
            self.header_token(end, " =");
            end = self.header_expr(value);
        }
        end
    }

    /// ` = value;` after the piece that ends at `end`.
    fn assigned(&mut self, end: usize, value: &ast::Expr) {
        self.header_token(end, " =");
        let end = self.header_expr(value);
        self.header_token(end, ";");
    }

    /// An expression in an item, after the comments in front of it and one space; returns
    /// where it ends. Comments inside it make the item be copied as written.
    fn header_expr(&mut self, expr: &ast::Expr) -> usize {
        self.header_comments(expr.span.start as usize);
        self.space();
        self.expr(expr, Prec::If);
        let end = expr.span.end as usize;
        self.code_written(end);
        end
    }

    fn item(&mut self, item: &ast::Item) {
        match item {
            ast::Item::Param(p) => {
                let mut end =
                    self.binding_head("param", &p.name, p.unit.as_ref(), p.value.as_ref());
                if let Some(random) = &p.random {
                    self.header_token(end, " ~");
                    end = self.header_expr(&random.distribution);
                    if let Some(per_cycle) = random.per_cycle {
                        end = self.header_piece(
                            per_cycle.start as usize,
                            per_cycle.end as usize,
                            " per cycle",
                        );
                    }
                }
                self.header_token(end, ";");
            }
            ast::Item::Let(l) => self.binding("let", &l.name, l.unit.as_ref(), &l.value),
            ast::Item::State(s) => {
                self.binding_head("state", &s.name, s.unit.as_ref(), Some(&s.initial));
                self.props_after(s.initial.span.end as usize, s.span, &s.props);
            }
            ast::Item::Output(o) => self.binding("output", &o.name, o.unit.as_ref(), &o.value),
            ast::Item::Der(d) => {
                self.item_keyword(d.span, "der");
                self.header_token(d.span.start as usize + "der".len(), "(");
                let end = self.header_path(&d.target, "");
                let end = self.header_token(end, ")");
                self.assigned(end, &d.value);
            }
            ast::Item::Gravity(g) => {
                self.item_keyword(g.span, "gravity");
                self.assigned(g.span.start as usize + "gravity".len(), &g.value);
            }
            ast::Item::World(w) => {
                self.write("world");
                let lines: Vec<Line<'_>> = w.markers.iter().map(Line::Marker).collect();
                self.block_after(w.span.start as usize + "world".len(), w.span, &lines);
            }
            ast::Item::Body(b) => {
                self.item_keyword(b.span, "body");
                self.header_name(&b.name);
                let mut lines: Vec<Line<'_>> = b.props.iter().map(Line::Property).collect();
                lines.extend(b.markers.iter().map(Line::Marker));
                lines.sort_by_key(|line| line.span().start);
                self.block_after(b.name.span.end as usize, b.span, &lines);
            }
            ast::Item::Joint(j) => {
                self.item_keyword(j.span, "joint");
                let end = self.header_name(&j.name);
                let end = self.header_token(end, ":");
                let kind = match j.kind {
                    ast::JointKind::Revolute => " revolute",
                    ast::JointKind::Prismatic => " prismatic",
                    ast::JointKind::Fixed => " fixed",
                };
                let end = self.header_token(end, kind);
                self.header_token(end, "(");
                self.header_piece(
                    j.parent.span.start as usize,
                    j.parent.span.end as usize,
                    &j.parent.name,
                );
                self.header_token(j.parent.span.end as usize, " -> ");
                self.header_piece(
                    j.child.span.start as usize,
                    j.child.span.end as usize,
                    &j.child.name,
                );
                let after = self.header_token(j.child.span.end as usize, ")");
                self.props_after(after, j.span, &j.props);
            }
            ast::Item::PointMass(p) => {
                self.item_keyword(p.span, "point_mass");
                let end = self.header_name(&p.name);
                self.header_token(end, " on ");
                self.header_piece(
                    p.body.span.start as usize,
                    p.body.span.end as usize,
                    &p.body.name,
                );
                self.props_after(p.body.span.end as usize, p.span, &p.props);
            }
            ast::Item::Spring(s) => {
                self.two_point("spring", &s.name, &s.from, &s.to, s.span, &s.props)
            }
            ast::Item::Actuator(a) => {
                self.two_point("actuator", &a.name, &a.from, &a.to, a.span, &a.props);
            }
            ast::Item::Drive(d) => {
                self.item_keyword(d.span, "drive");
                let end = self.header_name(&d.name);
                self.header_token(end, " on ");
                let end = self.header_piece(
                    d.joint.span.start as usize,
                    d.joint.span.end as usize,
                    &d.joint.name,
                );
                self.assigned(end, &d.value);
            }
            ast::Item::Table(t) => {
                self.item_keyword(t.span, "table");
                let end = self.header_name(&t.name);
                self.header_token(end, "(");
                let method = match t.method {
                    ast::TableMethod::Linear => "linear",
                    ast::TableMethod::Cubic => "cubic",
                };
                self.header_piece(
                    t.method_span.start as usize,
                    t.method_span.end as usize,
                    method,
                );
                let after = self.header_token(t.method_span.end as usize, ")");
                self.props_after(after, t.span, &t.props);
            }
            ast::Item::Instance(i) => {
                self.item_keyword(i.span, "instance");
                let end = self.header_name(&i.name);
                self.header_token(end, ":");
                self.header_path(&i.component, " ");
                let open = self.find_byte(i.component.span.end as usize, b'(');
                self.header_comments(open);
                let close = self.list(&PARENS, open, &i.args, &|a| a.span, &|w, a| {
                    w.write(&a.name.name);
                    w.write(" = ");
                    w.expr(&a.value, Prec::If);
                });
                self.header_token(close + 1, ";");
            }
            ast::Item::Simulation(s) => {
                self.write("simulation");
                let lines: Vec<Line<'_>> = s.props.iter().map(Line::Property).collect();
                self.block_after(s.span.start as usize + "simulation".len(), s.span, &lines);
            }
            ast::Item::Discrete(d) => {
                self.item_keyword(d.span, "discrete");
                let end = self.header_name(&d.name);
                self.header_token(end, ":");
                let end = self.header_name(&d.ty);
                self.assigned(end, &d.initial);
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
                self.item_keyword(n.span, "node");
                self.header_name(&n.name);
                self.props_after(n.name.span.end as usize, n.span, &n.props);
            }
            ast::Item::Flow(f) => {
                self.item_keyword(f.span, "flow");
                let end = self.header_name(&f.name);
                let after = self.connection(end, &f.from, &f.to);
                self.assigned(after, &f.value);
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
        self.item_keyword(span, keyword);
        let end = self.header_name(name);
        let after = self.connection(end, from, to);
        self.props_after(after, span, props);
    }

    /// `(from -> to)` after the header piece that ends at `end`; returns where `)` ends.
    fn connection(&mut self, end: usize, from: &ast::Path, to: &ast::Path) -> usize {
        self.header_token(end, "(");
        let end = self.header_path(from, "");
        self.header_token(end, " -> ");
        let end = self.header_path(to, "");
        self.header_token(end, ")")
    }

    fn event(&mut self, event: &ast::Event) {
        self.item_keyword(event.span, "event");
        let end = self.header_name(&event.name);
        match &event.trigger {
            ast::Trigger::At { time, .. } => {
                self.header_token(end, " at");
                self.header_expr(time);
            }
            ast::Trigger::After { event, delay, .. } => {
                self.header_token(end, " after");
                self.header_piece(
                    event.span.start as usize,
                    event.span.end as usize,
                    &format!(" {}", event.name),
                );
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
                self.header_token(end, " when");
                self.header_comments(condition.span.start as usize);
                self.space();
                self.condition(condition);
                if let Some(hysteresis) = hysteresis {
                    self.write(" hysteresis ");
                    self.expr(hysteresis, Prec::If);
                }
            }
        }
        let lines: Vec<Line<'_>> = event.actions.iter().map(Line::Action).collect();
        let after = event.trigger.span().end as usize;
        self.code_written(after);
        let open = self.find_byte(after, b'{');
        let close = (event.span.end as usize).saturating_sub(1);
        if !self.header_comments(open) {
            self.write(" ");
        }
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
