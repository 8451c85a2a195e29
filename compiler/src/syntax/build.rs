//! Building the owned AST from pest's pairs: files, top-level items and model items.
//!
//! pest has already checked the shape of the text against the grammar, so each builder walks
//! the children of one rule in grammar order. A mismatch would be a bug in this file or in
//! `grammar.pest`, never a user error, hence `expect("invariant: ...")` there. Problems that
//! the grammar cannot express (see `expr.rs`) become diagnostics, and the item that holds them
//! is kept whenever its shape is still sound.

use pest::iterators::Pair;

use super::parse::Rule;
use crate::ast;
use crate::diag::{Code, Diagnostic, FileId, Span};

pub(super) struct Builder {
    pub(super) file: FileId,
    /// Offset of the parsed text within the file, for items re-parsed from a suffix.
    base: usize,
    pub(super) diagnostics: Vec<Diagnostic>,
    /// Current recursion depth of the expression builder; see `expr.rs`.
    pub(super) depth: usize,
    pub(super) reported_too_deep: bool,
}

/// The meaningful children of a pair: punctuation tokens, which exist only for error
/// messages, are dropped.
pub(super) struct Children<'s> {
    pairs: Vec<Pair<'s, Rule>>,
    next_index: usize,
}

impl<'s> Children<'s> {
    pub(super) fn of(pair: Pair<'s, Rule>) -> Children<'s> {
        let pairs = pair
            .into_inner()
            .filter(|child| !is_punctuation(child.as_rule()))
            .collect();
        Children {
            pairs,
            next_index: 0,
        }
    }

    pub(super) fn peek_rule(&self) -> Option<Rule> {
        self.pairs.get(self.next_index).map(Pair::as_rule)
    }

    pub(super) fn next(&mut self) -> Option<Pair<'s, Rule>> {
        let pair = self.pairs.get(self.next_index).cloned();
        if pair.is_some() {
            self.next_index += 1;
        }
        pair
    }

    /// The next child, which the grammar guarantees to exist.
    pub(super) fn take(&mut self, what: &str) -> Pair<'s, Rule> {
        match self.next() {
            Some(pair) => pair,
            None => panic!("invariant: the grammar guarantees {what} here"),
        }
    }

    /// The children not taken yet.
    pub(super) fn pairs(self) -> impl Iterator<Item = Pair<'s, Rule>> {
        self.pairs.into_iter().skip(self.next_index)
    }

    pub(super) fn next_if(&mut self, rule: Rule) -> Option<Pair<'s, Rule>> {
        if self.peek_rule() == Some(rule) {
            self.next()
        } else {
            None
        }
    }

    /// Skip the keyword that introduces an item; its position is in the item's span.
    pub(super) fn skip(&mut self, rule: Rule) {
        let skipped = self.next_if(rule);
        debug_assert!(skipped.is_some(), "invariant: expected {rule:?}");
    }
}

/// Rules that pest matches without skipping trivia inside (`@` and `$` in the grammar).
fn is_atomic(rule: Rule) -> bool {
    matches!(
        rule,
        Rule::string
            | Rule::number_lit
            | Rule::vector
            | Rule::call
            | Rule::unit
            | Rule::annot_unit
            | Rule::unit_factor
            | Rule::unit_op
            | Rule::unit_one
            | Rule::number
            | Rule::ident
            | Rule::qualified_variant
            | Rule::signed_int
            | Rule::wildcard
    )
}

fn is_punctuation(rule: Rule) -> bool {
    matches!(
        rule,
        Rule::semi
            | Rule::colon
            | Rule::comma
            | Rule::assign
            | Rule::arrow
            | Rule::lparen
            | Rule::rparen
            | Rule::lbrace
            | Rule::rbrace
            | Rule::lbracket
            | Rule::rbracket
            | Rule::fat_arrow
            | Rule::plus
            | Rule::tilde
            | Rule::EOI
    )
}

impl Builder {
    pub(super) fn new(file: FileId, base: usize) -> Builder {
        Builder {
            file,
            base,
            diagnostics: Vec::new(),
            depth: 0,
            reported_too_deep: false,
        }
    }

    pub(super) fn finish(self) -> Vec<Diagnostic> {
        self.diagnostics
    }

    /// Build pairs of a text that starts at `base` in the file from now on.
    pub(super) fn rebase(&mut self, base: usize) {
        self.base = base;
    }

    pub(super) fn base(&self) -> usize {
        self.base
    }

    /// The span of a pair without trailing whitespace and comments. pest keeps the trivia it
    /// skipped before an optional or repeated part that then matched nothing, so a rule's own
    /// end can lie past its last token; the last token's end is the true end. Atomic rules
    /// contain no trivia and end where pest says.
    pub(super) fn span(&self, pair: &Pair<'_, Rule>) -> Span {
        let start = pair.as_span().start();
        let mut last = pair.clone();
        while !is_atomic(last.as_rule()) {
            match last.clone().into_inner().last() {
                Some(child) => last = child,
                None => break,
            }
        }
        let end = last.as_span().end();
        Span::new(self.file, self.base + start, self.base + end)
    }

    /// A name from an `ident` pair, or from a keyword that is used as a name (`world`, `der`).
    pub(super) fn ident(&self, pair: &Pair<'_, Rule>) -> ast::Ident {
        ast::Ident {
            name: pair.as_str().to_owned(),
            span: self.span(pair),
        }
    }

    // file = { SOI ~ top_item* ~ EOI }
    /// The whole-file parse's tree, which the piecewise parse is tested against.
    #[cfg(test)]
    pub(super) fn file(&mut self, pair: Pair<'_, Rule>) -> Vec<ast::TopItem> {
        let mut items = Vec::new();
        let mut children = Children::of(pair);
        while let Some(child) = children.next() {
            items.extend(self.top_item(child));
        }
        items
    }

    // leading_item = { SOI ~ (use_item | component | model | enum_item) }
    #[cfg(test)]
    pub(super) fn leading_item(&mut self, pair: Pair<'_, Rule>) -> Option<ast::TopItem> {
        let mut children = Children::of(pair);
        self.top_item(children.take("a top-level item"))
    }

    pub(super) fn top_item(&mut self, pair: Pair<'_, Rule>) -> Option<ast::TopItem> {
        match pair.as_rule() {
            // use_item = { kw_use ~ (string | path) ~ semi }
            Rule::use_item => {
                let span = self.span(&pair);
                let mut children = Children::of(pair);
                children.skip(Rule::kw_use);
                let target_pair = children.take("a use target");
                let target = if target_pair.as_rule() == Rule::string {
                    let target_span = self.span(&target_pair);
                    let text = target_pair
                        .into_inner()
                        .next()
                        .map_or(String::new(), |text| text.as_str().to_owned());
                    ast::UseTarget::File {
                        path: text,
                        span: target_span,
                    }
                } else {
                    ast::UseTarget::Library(self.path(target_pair))
                };
                Some(ast::TopItem::Use(ast::Use { target, span }))
            }
            // component = { kw_component ~ ident ~ lparen ~ component_params? ~ rparen ~ item_block }
            Rule::component => {
                let span = self.span(&pair);
                let mut children = Children::of(pair);
                children.skip(Rule::kw_component);
                let name = self.ident(&children.take("the component name"));
                let mut params = Vec::new();
                while let Some(param_pair) = children.next_if(Rule::component_param) {
                    params.push(self.component_param(param_pair)?);
                }
                let items = self.items(&mut children);
                Some(ast::TopItem::Component(ast::Component {
                    name,
                    params,
                    items,
                    span,
                }))
            }
            // model = { kw_model ~ ident ~ item_block }
            Rule::model => {
                let span = self.span(&pair);
                let mut children = Children::of(pair);
                children.skip(Rule::kw_model);
                let name = self.ident(&children.take("the model name"));
                let items = self.items(&mut children);
                Some(ast::TopItem::Model(ast::Model { name, items, span }))
            }
            // enum_item = { kw_enum ~ ident ~ lbrace ~ enum_variants? ~ rbrace }
            Rule::enum_item => {
                let span = self.span(&pair);
                let mut children = Children::of(pair);
                children.skip(Rule::kw_enum);
                let name = self.ident(&children.take("the enum name"));
                let variants = children.pairs().map(|v| self.ident(&v)).collect();
                Some(ast::TopItem::Enum(ast::EnumDecl {
                    name,
                    variants,
                    span,
                }))
            }
            rule => panic!("invariant: {rule:?} is not a top-level item"),
        }
    }

    // component_param = { ident ~ (colon ~ param_kind)? ~ (assign ~ expr)? }
    fn component_param(&mut self, pair: Pair<'_, Rule>) -> Option<ast::ComponentParam> {
        let span = self.span(&pair);
        let mut children = Children::of(pair);
        let name = self.ident(&children.take("the parameter name"));
        let mut kind = ast::ComponentParamKind::Dimensionless;
        let mut default = None;
        while let Some(child) = children.next() {
            match child.as_rule() {
                // param_kind = _{ kw_point | kw_body | kw_joint | kw_node | table_kind | annot_unit }
                Rule::kw_point => kind = ast::ComponentParamKind::Point,
                Rule::kw_body => kind = ast::ComponentParamKind::Body,
                Rule::kw_joint => kind = ast::ComponentParamKind::Joint,
                Rule::kw_node => kind = ast::ComponentParamKind::Node,
                // table_kind = { kw_table ~ lparen ~ annot_unit ~ arrow ~ annot_unit ~ rparen }
                Rule::table_kind => {
                    let mut units = Children::of(child);
                    units.skip(Rule::kw_table);
                    let x = self.annot_unit(units.take("the argument unit"));
                    let y = self.annot_unit(units.take("the result unit"));
                    kind = ast::ComponentParamKind::Table { x, y };
                }
                Rule::annot_unit => {
                    kind = ast::ComponentParamKind::Quantity(self.annot_unit(child));
                }
                Rule::expr => default = Some(self.expr(child)?),
                rule => panic!("invariant: {rule:?} in a component parameter"),
            }
        }
        Some(ast::ComponentParam {
            name,
            kind,
            default,
            span,
        })
    }

    // item_block = _{ lbrace ~ item* ~ rbrace }
    fn items(&mut self, children: &mut Children<'_>) -> Vec<ast::Item> {
        let mut items = Vec::new();
        while let Some(item_pair) = children.next_if(Rule::item) {
            items.extend(self.block_item(item_pair));
        }
        items
    }

    /// One `item` pair.
    pub(super) fn block_item(&mut self, pair: Pair<'_, Rule>) -> Option<ast::Item> {
        let mut inner = Children::of(pair);
        self.item(inner.take("an item"))
    }

    // model_head = { SOI ~ kw_model ~ ident ~ lbrace }
    /// The model's start in the file and its name.
    pub(super) fn model_head(&mut self, pair: Pair<'_, Rule>) -> (usize, ast::Ident) {
        let mut children = Children::of(pair);
        let keyword = children.take("`model`");
        let name = self.ident(&children.take("the model name"));
        (self.base + keyword.as_span().start(), name)
    }

    // component_head = { SOI ~ kw_component ~ ident ~ lparen ~ component_params? ~ rparen ~ lbrace }
    /// The component's start in the file, its name and its parameters (`None` when one of
    /// them is unusable, which drops the component as a whole-file parse does).
    pub(super) fn component_head(
        &mut self,
        pair: Pair<'_, Rule>,
    ) -> (usize, ast::Ident, Option<Vec<ast::ComponentParam>>) {
        let mut children = Children::of(pair);
        let keyword = children.take("`component`");
        let start = self.base + keyword.as_span().start();
        let name = self.ident(&children.take("the component name"));
        let mut params = Vec::new();
        while let Some(param_pair) = children.next_if(Rule::component_param) {
            match self.component_param(param_pair) {
                Some(param) => params.push(param),
                None => return (start, name, None),
            }
        }
        (start, name, Some(params))
    }

    // timeline_head, simulation_head, sampling_head = { SOI ~ kw_... ~ lbrace }
    /// Where the keyword of a block item's head starts in the file.
    pub(super) fn head_start(&self, pair: Pair<'_, Rule>) -> usize {
        let mut children = Children::of(pair);
        self.base + children.take("the item keyword").as_span().start()
    }

    // event_start = { kw_event ~ ident ~ trigger ~ lbrace }
    /// An event's start in the file, its name and its trigger (`None` when the trigger is
    /// unusable, which drops the event as a whole-file parse does).
    pub(super) fn event_start(
        &mut self,
        pair: Pair<'_, Rule>,
    ) -> (usize, ast::Ident, Option<ast::Trigger>) {
        let start = self.base + pair.as_span().start();
        let mut children = Children::of(pair);
        children.skip(Rule::kw_event);
        let name = self.ident(&children.take("the event name"));
        let trigger = self.trigger(children.take("the trigger"));
        (start, name, trigger)
    }

    fn item(&mut self, pair: Pair<'_, Rule>) -> Option<ast::Item> {
        let span = self.span(&pair);
        let rule = pair.as_rule();
        let mut children = Children::of(pair);
        let item = match rule {
            // param_item = { kw_param ~ ident ~ unit_annotation? ~ (assign ~ expr)? ~ random_spec? ~ semi }
            Rule::param_item => {
                children.skip(Rule::kw_param);
                let name = self.ident(&children.take("the declared name"));
                let unit = children
                    .next_if(Rule::annot_unit)
                    .map(|unit_pair| self.annot_unit(unit_pair));
                let value = match children.peek_rule() {
                    Some(Rule::random_spec) | None => None,
                    Some(_) => Some(self.expr(children.take("the declared value"))?),
                };
                let random = match children.next_if(Rule::random_spec) {
                    Some(pair) => Some(self.random_spec(pair)?),
                    None => None,
                };
                if value.is_none() && random.is_none() {
                    self.diagnostics.push(
                        Diagnostic::new(Code::MissingValue, format!("parameter `{}` has no value", name.name))
                            .primary(name.span, "give it a value (`= 2 kg`) or a distribution (`~ normal(2 kg, 0.1 kg)`)"),
                    );
                    return None;
                }
                ast::Item::Param(ast::Param {
                    name,
                    unit,
                    value,
                    random,
                    span,
                })
            }
            // let_item = { kw_let ~ ident ~ unit_annotation? ~ assign ~ expr ~ semi }
            Rule::let_item => {
                let (name, unit, value) = self.binding(&mut children, Rule::kw_let)?;
                ast::Item::Let(ast::Let {
                    name,
                    unit,
                    value,
                    span,
                })
            }
            // state_item = { kw_state ~ ident ~ unit_annotation? ~ assign ~ expr ~ prop_block }
            Rule::state_item => {
                let (name, unit, initial) = self.binding(&mut children, Rule::kw_state)?;
                let props = self.properties(&mut children)?;
                ast::Item::State(ast::State {
                    name,
                    unit,
                    initial,
                    props,
                    span,
                })
            }
            // output_item = { kw_output ~ ident ~ unit_annotation? ~ assign ~ expr ~ semi }
            Rule::output_item => {
                let (name, unit, value) = self.binding(&mut children, Rule::kw_output)?;
                ast::Item::Output(ast::Output {
                    name,
                    unit,
                    value,
                    span,
                })
            }
            // der_item = { kw_der ~ lparen ~ path ~ rparen ~ assign ~ expr ~ semi }
            Rule::der_item => {
                children.skip(Rule::kw_der);
                let target = self.path(children.take("the derivative target"));
                let value = self.expr(children.take("the derivative value"))?;
                ast::Item::Der(ast::DerEquation {
                    target,
                    value,
                    span,
                })
            }
            // gravity_item = { kw_gravity ~ assign ~ expr ~ semi }
            Rule::gravity_item => {
                children.skip(Rule::kw_gravity);
                let value = self.expr(children.take("the gravity vector"))?;
                ast::Item::Gravity(ast::Gravity { value, span })
            }
            // world_item = { kw_world ~ lbrace ~ marker* ~ rbrace }
            Rule::world_item => {
                children.skip(Rule::kw_world);
                let mut markers = Vec::new();
                while let Some(marker_pair) = children.next() {
                    markers.push(self.marker(marker_pair)?);
                }
                ast::Item::World(ast::WorldBlock { markers, span })
            }
            // body_item = { kw_body ~ ident ~ (lbrace ~ (marker | property)* ~ rbrace | semi) }
            Rule::body_item => {
                children.skip(Rule::kw_body);
                let name = self.ident(&children.take("the body name"));
                let mut props = Vec::new();
                let mut markers = Vec::new();
                while let Some(child) = children.next() {
                    if child.as_rule() == Rule::marker {
                        markers.push(self.marker(child)?);
                    } else {
                        props.push(self.property(child)?);
                    }
                }
                ast::Item::Body(ast::Body {
                    name,
                    props,
                    markers,
                    span,
                })
            }
            // joint_item = { kw_joint ~ ident ~ colon ~ joint_kind ~ lparen ~ body_ref ~ arrow
            //                ~ body_ref ~ rparen ~ prop_block }
            Rule::joint_item => {
                children.skip(Rule::kw_joint);
                let name = self.ident(&children.take("the joint name"));
                let kind_pair = children.take("the joint kind");
                let kind_span = self.span(&kind_pair);
                let kind = match kind_pair.as_rule() {
                    Rule::kw_revolute => ast::JointKind::Revolute,
                    Rule::kw_prismatic => ast::JointKind::Prismatic,
                    Rule::kw_fixed => ast::JointKind::Fixed,
                    rule => panic!("invariant: {rule:?} is not a joint kind"),
                };
                let parent = self.ident(&children.take("the parent body"));
                let child = self.ident(&children.take("the child body"));
                let props = self.properties(&mut children)?;
                ast::Item::Joint(ast::Joint {
                    name,
                    kind,
                    kind_span,
                    parent,
                    child,
                    props,
                    span,
                })
            }
            // point_mass_item = { kw_point_mass ~ ident ~ kw_on ~ ident ~ prop_block }
            Rule::point_mass_item => {
                children.skip(Rule::kw_point_mass);
                let name = self.ident(&children.take("the point mass name"));
                children.skip(Rule::kw_on);
                let body = self.ident(&children.take("the carrying body"));
                let props = self.properties(&mut children)?;
                ast::Item::PointMass(ast::PointMass {
                    name,
                    body,
                    props,
                    span,
                })
            }
            // spring_item = { kw_spring ~ ident ~ lparen ~ path ~ arrow ~ path ~ rparen ~ prop_block }
            Rule::spring_item => {
                children.skip(Rule::kw_spring);
                let (name, from, to, props) = self.two_point_element(&mut children)?;
                ast::Item::Spring(ast::Spring {
                    name,
                    from,
                    to,
                    props,
                    span,
                })
            }
            // actuator_item = { kw_actuator ~ ident ~ lparen ~ path ~ arrow ~ path ~ rparen ~ prop_block }
            Rule::actuator_item => {
                children.skip(Rule::kw_actuator);
                let (name, from, to, props) = self.two_point_element(&mut children)?;
                ast::Item::Actuator(ast::Actuator {
                    name,
                    from,
                    to,
                    props,
                    span,
                })
            }
            // drive_item = { kw_drive ~ ident ~ kw_on ~ ident ~ assign ~ expr ~ semi }
            Rule::drive_item => {
                children.skip(Rule::kw_drive);
                let name = self.ident(&children.take("the drive name"));
                children.skip(Rule::kw_on);
                let joint = self.ident(&children.take("the driven joint"));
                let value = self.expr(children.take("the drive value"))?;
                ast::Item::Drive(ast::Drive {
                    name,
                    joint,
                    value,
                    span,
                })
            }
            // table_item = { kw_table ~ ident ~ lparen ~ table_method ~ rparen ~ prop_block }
            Rule::table_item => {
                children.skip(Rule::kw_table);
                let name = self.ident(&children.take("the table name"));
                let method_pair = children.take("the interpolation method");
                let method_span = self.span(&method_pair);
                let method = if method_pair.as_rule() == Rule::kw_linear {
                    ast::TableMethod::Linear
                } else {
                    ast::TableMethod::Cubic
                };
                let props = self.properties(&mut children)?;
                ast::Item::Table(ast::Table {
                    name,
                    method,
                    method_span,
                    props,
                    span,
                })
            }
            // instance_item = { kw_instance ~ ident ~ colon ~ path ~ lparen ~ arguments? ~ rparen ~ semi }
            Rule::instance_item => {
                children.skip(Rule::kw_instance);
                let name = self.ident(&children.take("the instance name"));
                let component = self.path(children.take("the component path"));
                let mut args = Vec::new();
                // argument = { ident ~ assign ~ expr }
                while let Some(argument_pair) = children.next() {
                    let argument_span = self.span(&argument_pair);
                    let mut argument = Children::of(argument_pair);
                    let argument_name = self.ident(&argument.take("the argument name"));
                    let value = self.expr(argument.take("the argument value"))?;
                    args.push(ast::Argument {
                        name: argument_name,
                        value,
                        span: argument_span,
                    });
                }
                ast::Item::Instance(ast::Instance {
                    name,
                    component,
                    args,
                    span,
                })
            }
            // simulation_item = { kw_simulation ~ lbrace ~ property* ~ rbrace }
            Rule::simulation_item => {
                children.skip(Rule::kw_simulation);
                let props = self.properties(&mut children)?;
                ast::Item::Simulation(ast::Simulation { props, span })
            }
            // sampling_item = { kw_sampling ~ lbrace ~ sampling_entry* ~ rbrace }
            Rule::sampling_item => {
                children.skip(Rule::kw_sampling);
                let mut entries = Vec::new();
                while let Some(entry) = children.next() {
                    entries.push(self.sampling_entry(entry)?);
                }
                ast::Item::Sampling(ast::Sampling { entries, span })
            }
            // discrete_item = { kw_discrete ~ ident ~ colon ~ ident ~ assign ~ expr ~ semi }
            Rule::discrete_item => {
                children.skip(Rule::kw_discrete);
                let name = self.ident(&children.take("the variable name"));
                let ty = self.ident(&children.take("the variable type"));
                let initial = self.expr(children.take("the initial value"))?;
                ast::Item::Discrete(ast::Discrete {
                    name,
                    ty,
                    initial,
                    span,
                })
            }
            // timeline_item = { kw_timeline ~ lbrace ~ event* ~ rbrace }
            Rule::timeline_item => {
                children.skip(Rule::kw_timeline);
                let mut events = Vec::new();
                for event_pair in children.pairs() {
                    events.push(self.event(event_pair)?);
                }
                ast::Item::Timeline(ast::Timeline { events, span })
            }
            // node_item = { kw_node ~ ident ~ lbrace ~ property* ~ rbrace }
            Rule::node_item => {
                children.skip(Rule::kw_node);
                let name = self.ident(&children.take("the node name"));
                let props = self.properties(&mut children)?;
                ast::Item::Node(ast::Node { name, props, span })
            }
            // flow_item = { kw_flow ~ ident ~ lparen ~ path ~ arrow ~ path ~ rparen ~ assign ~ expr ~ semi }
            Rule::flow_item => {
                children.skip(Rule::kw_flow);
                let name = self.ident(&children.take("the flow name"));
                let from = self.path(children.take("the node the flow leaves"));
                let to = self.path(children.take("the node the flow enters"));
                let value = self.expr(children.take("the flow rate"))?;
                ast::Item::Flow(ast::Flow {
                    name,
                    from,
                    to,
                    value,
                    span,
                })
            }
            rule => panic!("invariant: {rule:?} is not an item"),
        };
        Some(item)
    }

    // event = { kw_event ~ ident ~ trigger ~ lbrace ~ action* ~ rbrace }
    fn event(&mut self, pair: Pair<'_, Rule>) -> Option<ast::Event> {
        let span = self.span(&pair);
        let mut children = Children::of(pair);
        children.skip(Rule::kw_event);
        let name = self.ident(&children.take("the event name"));
        let trigger = self.trigger(children.take("the trigger"))?;
        let mut actions = Vec::new();
        for action_pair in children.pairs() {
            actions.push(self.action(action_pair)?);
        }
        Some(ast::Event {
            name,
            trigger,
            actions,
            span,
        })
    }

    fn trigger(&mut self, pair: Pair<'_, Rule>) -> Option<ast::Trigger> {
        let span = self.span(&pair);
        let rule = pair.as_rule();
        let mut children = Children::of(pair);
        let trigger = match rule {
            // at_trigger = { kw_at ~ expr }
            Rule::at_trigger => {
                children.skip(Rule::kw_at);
                let time = self.expr(children.take("the event time"))?;
                ast::Trigger::At { time, span }
            }
            // after_trigger = { kw_after ~ ident ~ (plus ~ expr)? }
            Rule::after_trigger => {
                children.skip(Rule::kw_after);
                let event = self.ident(&children.take("the earlier event"));
                let delay = match children.next() {
                    Some(delay_pair) => Some(self.expr(delay_pair)?),
                    None => None,
                };
                ast::Trigger::After { event, delay, span }
            }
            // when_trigger = { kw_when ~ (crossing | expr) ~ (kw_hysteresis ~ expr)? }
            Rule::when_trigger => {
                children.skip(Rule::kw_when);
                // A `crossing` is built by the expression builder like any other level.
                let condition = self.expr(children.take("the condition"))?;
                let hysteresis = if children.next_if(Rule::kw_hysteresis).is_some() {
                    Some(self.expr(children.take("the hysteresis band"))?)
                } else {
                    None
                };
                ast::Trigger::When {
                    condition,
                    hysteresis,
                    span,
                }
            }
            rule => panic!("invariant: {rule:?} is not a trigger"),
        };
        Some(trigger)
    }

    pub(super) fn action(&mut self, pair: Pair<'_, Rule>) -> Option<ast::Action> {
        let span = self.span(&pair);
        let rule = pair.as_rule();
        let mut children = Children::of(pair);
        let action = match rule {
            // reinit_action = { kw_reinit ~ lparen ~ reinit_target ~ comma ~ expr ~ rparen ~ semi }
            // reinit_target = { kw_der ~ lparen ~ path ~ rparen | path }
            Rule::reinit_action => {
                children.skip(Rule::kw_reinit);
                let mut target_children = Children::of(children.take("the reinitialized state"));
                let rate = target_children.next_if(Rule::kw_der).is_some();
                let target = self.path(target_children.take("the state name"));
                let value = self.expr(children.take("the new value"))?;
                ast::Action::Reinit {
                    target,
                    rate,
                    value,
                    span,
                }
            }
            // stop_action = { kw_stop ~ string? ~ semi }
            Rule::stop_action => {
                children.skip(Rule::kw_stop);
                let reason = children.next().map(|text| string_text(text));
                ast::Action::Stop { reason, span }
            }
            // log_action = { kw_log ~ string ~ semi }
            Rule::log_action => {
                children.skip(Rule::kw_log);
                let text = string_text(children.take("the log text"));
                ast::Action::Log { text, span }
            }
            // warn_action = { kw_warn ~ string ~ semi }
            Rule::warn_action => {
                children.skip(Rule::kw_warn);
                let text = string_text(children.take("the warning text"));
                ast::Action::Warn { text, span }
            }
            // assign_action = { path ~ assign ~ expr ~ semi }
            Rule::assign_action => {
                let target = self.path(children.take("the assigned variable"));
                let value = self.expr(children.take("the assigned value"))?;
                ast::Action::Assign {
                    target,
                    value,
                    span,
                }
            }
            rule => panic!("invariant: {rule:?} is not an action"),
        };
        Some(action)
    }

    /// `kw name (: unit)? = expr ;`, shared by param, let, state and output.
    fn binding(
        &mut self,
        children: &mut Children<'_>,
        introducer: Rule,
    ) -> Option<(ast::Ident, Option<ast::UnitExpr>, ast::Expr)> {
        children.skip(introducer);
        let name = self.ident(&children.take("the declared name"));
        let unit = children
            .next_if(Rule::annot_unit)
            .map(|unit_pair| self.annot_unit(unit_pair));
        let value = self.expr(children.take("the declared value"))?;
        Some((name, unit, value))
    }

    /// `name(a.p -> b.q) { props }`, shared by springs and actuators.
    fn two_point_element(
        &mut self,
        children: &mut Children<'_>,
    ) -> Option<(ast::Ident, ast::Path, ast::Path, Vec<ast::Property>)> {
        let name = self.ident(&children.take("the element name"));
        let from = self.path(children.take("the first end point"));
        let to = self.path(children.take("the second end point"));
        let props = self.properties(children)?;
        Some((name, from, to, props))
    }

    // prop_block = _{ lbrace ~ property* ~ rbrace | semi }
    fn properties(&mut self, children: &mut Children<'_>) -> Option<Vec<ast::Property>> {
        let mut props = Vec::new();
        while let Some(property_pair) = children.next() {
            props.push(self.property(property_pair)?);
        }
        Some(props)
    }

    // random_spec = { tilde ~ expr ~ per_cycle? }
    fn random_spec(&mut self, pair: Pair<'_, Rule>) -> Option<ast::RandomSpec> {
        let span = self.span(&pair);
        let mut children = Children::of(pair);
        let distribution = self.expr(children.take("the distribution"))?;
        let per_cycle = children.next_if(Rule::per_cycle).map(|p| self.span(&p));
        Some(ast::RandomSpec {
            distribution,
            per_cycle,
            span,
        })
    }

    // sampling_entry = _{ correlation_entry | summary_entry | rainflow_entry | property }
    pub(super) fn sampling_entry(&mut self, pair: Pair<'_, Rule>) -> Option<ast::SamplingEntry> {
        let span = self.span(&pair);
        let rule = pair.as_rule();
        if rule == Rule::property {
            return Some(ast::SamplingEntry::Setting(self.property(pair)?));
        }
        let mut children = Children::of(pair);
        match rule {
            // correlation_entry = { kw_correlation ~ path ~ comma ~ path ~ assign ~ expr ~ semi }
            Rule::correlation_entry => {
                children.skip(Rule::kw_correlation);
                let first = self.path(children.take("the first parameter"));
                let second = self.path(children.take("the second parameter"));
                let value = self.expr(children.take("the correlation"))?;
                Some(ast::SamplingEntry::Correlation {
                    first,
                    second,
                    value,
                    span,
                })
            }
            // summary_entry = { kw_summary ~ ident ~ unit_annotation? ~ assign ~ expr ~ prop_block }
            Rule::summary_entry => {
                children.skip(Rule::kw_summary);
                Some(ast::SamplingEntry::Summary(
                    self.summarized(&mut children, span)?,
                ))
            }
            // rainflow_entry = { kw_rainflow ~ ident ~ unit_annotation? ~ assign ~ expr ~ prop_block }
            Rule::rainflow_entry => {
                children.skip(Rule::kw_rainflow);
                Some(ast::SamplingEntry::Rainflow(
                    self.summarized(&mut children, span)?,
                ))
            }
            rule => panic!("invariant: {rule:?} is not a sampling entry"),
        }
    }

    fn summarized(&mut self, children: &mut Children<'_>, span: Span) -> Option<ast::Summarized> {
        let name = self.ident(&children.take("the name"));
        let unit = children
            .next_if(Rule::annot_unit)
            .map(|unit_pair| self.annot_unit(unit_pair));
        let value = self.expr(children.take("the value"))?;
        let props = self.properties(children)?;
        Some(ast::Summarized {
            name,
            unit,
            value,
            props,
            span,
        })
    }

    // property = { ident ~ assign ~ expr ~ semi }
    pub(super) fn property(&mut self, pair: Pair<'_, Rule>) -> Option<ast::Property> {
        let span = self.span(&pair);
        let mut children = Children::of(pair);
        let name = self.ident(&children.take("the property name"));
        let value = self.expr(children.take("the property value"))?;
        Some(ast::Property { name, value, span })
    }

    // marker = { kw_marker ~ ident ~ assign ~ expr ~ semi }
    fn marker(&mut self, pair: Pair<'_, Rule>) -> Option<ast::Marker> {
        let span = self.span(&pair);
        let mut children = Children::of(pair);
        children.skip(Rule::kw_marker);
        let name = self.ident(&children.take("the marker name"));
        let position = self.expr(children.take("the marker position"))?;
        Some(ast::Marker {
            name,
            position,
            span,
        })
    }

    // path = { path_head ~ ("." ~ ident)* }, path_head = _{ kw_world | ident }
    pub(super) fn path(&self, pair: Pair<'_, Rule>) -> ast::Path {
        let span = self.span(&pair);
        let segments = pair
            .into_inner()
            .map(|segment| self.ident(&segment))
            .collect();
        ast::Path { segments, span }
    }
}

/// The text between the quotes of a `string` pair.
fn string_text(pair: Pair<'_, Rule>) -> String {
    pair.into_inner()
        .next()
        .map_or(String::new(), |text| text.as_str().to_owned())
}
