//! Building expressions and units from pest's pairs.
//!
//! The grammar has one rule per precedence level, so the tree pest returns already has the
//! right shape; this file folds each level's operator list (left associative except `^`) into
//! binary nodes. It also checks what the grammar leaves open on purpose:
//!
//! - chained comparisons (`a < b < c`) parse, so the diagnostic can say what is wrong instead
//!   of "expected `;`";
//! - number literals must be finite and unit exponents must fit in `i32`;
//! - expressions may nest at most [`MAX_EXPR_DEPTH`] levels and the tree may be at most
//!   [`MAX_EXPR_HEIGHT`] levels high, so that this builder and every later recursive pass
//!   stay within a normal thread stack on any input.

use pest::iterators::Pair;

use super::build::{Builder, Children};
use super::parse::Rule;
use crate::ast::{self, BinOp, ExprKind, UnOp};
use crate::diag::{Code, Diagnostic, Span};

/// Deepest recursion of the expression builder, counted in nested nodes: brackets, call
/// arguments, prefix operators, `^` and `if` branches.
pub(super) const MAX_EXPR_DEPTH: usize = 256;
/// Highest expression tree, which long operator chains such as `a + b + ... + z` grow too.
pub(super) const MAX_EXPR_HEIGHT: u32 = 1000;

/// An expression with the height of its tree (a leaf has height 1).
struct Built {
    expr: ast::Expr,
    height: u32,
}

impl Builder {
    // expression = { SOI ~ expr ~ EOI }
    pub(super) fn expression_entry(&mut self, pair: Pair<'_, Rule>) -> Option<ast::Expr> {
        let mut children = Children::of(pair);
        self.expr(children.take("an expression"))
    }

    /// Build an `expr` pair.
    pub(super) fn expr(&mut self, pair: Pair<'_, Rule>) -> Option<ast::Expr> {
        self.nested(pair).map(|built| built.expr)
    }

    /// Build any expression-level pair, guarding the recursion depth. Levels that only pass
    /// one operand through (most of them, most of the time) are skipped in a loop, so the
    /// stack grows only with the nesting the user wrote.
    fn nested(&mut self, pair: Pair<'_, Rule>) -> Option<Built> {
        let pair = pass_through(pair);
        if self.depth >= MAX_EXPR_DEPTH {
            let span = self.span(&pair);
            self.too_deep(span);
            return None;
        }
        self.depth += 1;
        let built = self.level(pair);
        self.depth -= 1;
        built
    }

    fn level(&mut self, pair: Pair<'_, Rule>) -> Option<Built> {
        let span = self.span(&pair);
        let rule = pair.as_rule();
        let mut children = Children::of(pair);
        match rule {
            // expr = { if_expr | or_expr }
            Rule::expr => self.nested(children.take("an expression form")),
            // if_expr = { kw_if ~ expr ~ kw_then ~ expr ~ kw_else ~ expr }
            Rule::if_expr => {
                children.skip(Rule::kw_if);
                let cond = self.nested(children.take("the condition"))?;
                children.skip(Rule::kw_then);
                let then = self.nested(children.take("the then branch"))?;
                children.skip(Rule::kw_else);
                let otherwise = self.nested(children.take("the else branch"))?;
                let height = 1 + cond.height.max(then.height).max(otherwise.height);
                let kind = ExprKind::If {
                    cond: Box::new(cond.expr),
                    then: Box::new(then.expr),
                    otherwise: Box::new(otherwise.expr),
                };
                self.node(kind, span, height)
            }
            // or_expr = { and_expr ~ (op_or ~ and_expr)* } and the other left-associative levels
            Rule::or_expr | Rule::and_expr | Rule::add_expr | Rule::mul_expr => {
                self.left_chain(children, false)
            }
            // cmp_expr = { add_expr ~ (op_cmp ~ add_expr)* }: at most one operator
            Rule::cmp_expr => self.left_chain(children, true),
            // not_expr = { op_not ~ not_expr | cmp_expr }
            // unary_expr = { op_neg ~ unary_expr | pow_expr }
            Rule::not_expr | Rule::unary_expr => {
                let first = children.take("an operand or prefix operator");
                let op = match first.as_rule() {
                    Rule::op_not => UnOp::Not,
                    Rule::op_neg => UnOp::Neg,
                    _ => return self.nested(first),
                };
                let operand = self.nested(children.take("the operand"))?;
                let height = operand.height + 1;
                let kind = ExprKind::Unary {
                    op,
                    operand: Box::new(operand.expr),
                };
                self.node(kind, span, height)
            }
            // pow_expr = { postfix_expr ~ (op_pow ~ unary_expr)? }
            Rule::pow_expr => {
                let base = self.nested(children.take("the base"))?;
                if children.next_if(Rule::op_pow).is_none() {
                    return Some(base);
                }
                let exponent = self.nested(children.take("the exponent"))?;
                self.binary(BinOp::Pow, base, exponent)
            }
            // postfix_expr = { (call | paren_expr | vector) ~ field* | number_lit | time | path }
            Rule::postfix_expr => {
                let mut built = self.nested(children.take("an atom"))?;
                // field = { "." ~ ident }
                while let Some(field_pair) = children.next() {
                    let field_span = self.span(&field_pair);
                    let mut field_children = Children::of(field_pair);
                    let field = self.ident(&field_children.take("the field name"));
                    let node_span = built.expr.span.to(field_span);
                    let kind = ExprKind::Field {
                        base: Box::new(built.expr),
                        field,
                    };
                    built = self.node(kind, node_span, built.height + 1)?;
                }
                Some(built)
            }
            // call = ${ call_body ~ (unit_gap ~ unit)? }
            // call_body = !{ callee ~ "(" ~ call_args? ~ rparen }, callee = { kw_der | kw_discrete | ident }
            Rule::call => {
                let body = children.take("the call");
                let unit = children.next().map(|unit_pair| self.unit(unit_pair));
                let call_span = self.span(&body);
                let mut body_children = Children::of(body);
                let func = self.ident(&body_children.take("the function name"));
                let mut args = Vec::new();
                let mut height = 1;
                while let Some(argument_pair) = body_children.next() {
                    let argument = self.nested(argument_pair)?;
                    height = height.max(argument.height + 1);
                    args.push(argument.expr);
                }
                let call = self.node(ExprKind::Call { func, args }, call_span, height)?;
                match unit {
                    None => Some(call),
                    // The AST has no unit on calls: `f(x) kg` means `f(x) * 1 kg`, with the
                    // scale factor spanning the unit text.
                    Some(unit) => {
                        let unit_span = unit.span;
                        let scale = self.node(
                            ExprKind::Number {
                                value: 1.0,
                                unit: Some(unit),
                            },
                            unit_span,
                            1,
                        )?;
                        self.binary(BinOp::Mul, call, scale)
                    }
                }
            }
            // paren_expr = { lparen ~ expr ~ rparen }: no node of its own, but the span of
            // the expression grows to include the parentheses.
            Rule::paren_expr => {
                let mut inner = self.nested(children.take("the parenthesised expression"))?;
                inner.expr.span = span;
                Some(inner)
            }
            // vector = ${ vector_body ~ (unit_gap ~ unit)? }
            // vector_body = !{ lbracket ~ expr ~ (comma ~ expr)* ~ comma? ~ rbracket }
            Rule::vector => {
                let body = children.take("the vector body");
                let unit = children.next().map(|unit_pair| self.unit(unit_pair));
                let mut elements = Vec::new();
                let mut height = 1;
                for element_pair in Children::of(body).pairs() {
                    let element = self.nested(element_pair)?;
                    height = height.max(element.height + 1);
                    elements.push(element.expr);
                }
                self.node(ExprKind::Vector { elements, unit }, span, height)
            }
            // number_lit = ${ number ~ (unit_gap ~ unit)? }
            Rule::number_lit => {
                let number_pair = children.take("the number");
                let value = self.number(&number_pair);
                let unit = children.next().map(|unit_pair| self.unit(unit_pair));
                self.node(ExprKind::Number { value, unit }, span, 1)
            }
            // time = { kw_time }
            Rule::time => self.node(ExprKind::Time, span, 1),
            // bool_lit = { kw_true | kw_false }
            Rule::bool_lit => {
                let value = children.take("true or false").as_rule() == Rule::kw_true;
                self.node(ExprKind::Bool(value), span, 1)
            }
            // match_expr = { kw_match ~ expr ~ lbrace ~ match_arm ~ (comma ~ match_arm)* ~
            //                comma? ~ rbrace }
            Rule::match_expr => {
                children.skip(Rule::kw_match);
                let scrutinee = self.nested(children.take("the matched value"))?;
                let mut height = scrutinee.height + 1;
                let mut arms = Vec::new();
                for arm_pair in children.pairs() {
                    let (arm, arm_height) = self.match_arm(arm_pair)?;
                    height = height.max(arm_height + 1);
                    arms.push(arm);
                }
                let kind = ExprKind::Match {
                    scrutinee: Box::new(scrutinee.expr),
                    arms,
                };
                self.node(kind, span, height)
            }
            // crossing = { add_expr ~ kw_crosses ~ add_expr ~ (op_and ~ not_expr)* }
            Rule::crossing => {
                let lhs = self.nested(children.take("the crossing value"))?;
                children.skip(Rule::kw_crosses);
                let rhs = self.nested(children.take("the crossed level"))?;
                let mut acc = self.binary(BinOp::Crosses, lhs, rhs)?;
                while children.next_if(Rule::op_and).is_some() {
                    let guard = self.nested(children.take("a further condition"))?;
                    acc = self.binary(BinOp::And, acc, guard)?;
                }
                Some(acc)
            }
            Rule::path => {
                // The pair was consumed into `children`; rebuild the path from them.
                let segments = children
                    .pairs()
                    .map(|segment| self.ident(&segment))
                    .collect();
                self.node(ExprKind::Path(ast::Path { segments, span }), span, 1)
            }
            rule => panic!("invariant: {rule:?} is not an expression rule"),
        }
    }

    // match_arm = { pattern ~ ("|" ~ pattern)* ~ fat_arrow ~ expr }
    fn match_arm(&mut self, pair: Pair<'_, Rule>) -> Option<(ast::MatchArm, u32)> {
        let span = self.span(&pair);
        let mut children = Children::of(pair);
        let mut patterns = Vec::new();
        let mut is_valid = true;
        while let Some(pattern_pair) = children.next_if(Rule::pattern) {
            match self.pattern(pattern_pair) {
                Some(pattern) => patterns.push(pattern),
                None => is_valid = false,
            }
        }
        let value = self.nested(children.take("the arm's value"))?;
        if !is_valid {
            return None;
        }
        let arm = ast::MatchArm {
            patterns,
            value: value.expr,
            span,
        };
        Some((arm, value.height))
    }

    // pattern = { wildcard | bool_lit | signed_int | qualified_variant | ident }
    fn pattern(&mut self, pair: Pair<'_, Rule>) -> Option<ast::Pattern> {
        let mut children = Children::of(pair);
        let inner = children.take("a pattern");
        let span = self.span(&inner);
        let pattern = match inner.as_rule() {
            Rule::wildcard => ast::Pattern::Wildcard(span),
            Rule::bool_lit => {
                let value = inner.as_str() == "true";
                ast::Pattern::Bool { value, span }
            }
            Rule::signed_int => match inner.as_str().parse::<i64>() {
                Ok(value) => ast::Pattern::Int { value, span },
                Err(_) => {
                    self.diagnostics.push(
                        Diagnostic::new(
                            Code::InvalidNumber,
                            format!("`{}` is too large for an integer pattern", inner.as_str()),
                        )
                        .primary(span, "outside the range of a 64-bit signed integer"),
                    );
                    // The arm is dropped: it must not stand in for `_`.
                    return None;
                }
            },
            // qualified_variant = ${ ident ~ "." ~ ident }
            Rule::qualified_variant => {
                let mut parts = Children::of(inner);
                let enumeration = self.ident(&parts.take("the enum name"));
                let variant = self.ident(&parts.take("the variant"));
                ast::Pattern::Qualified {
                    enumeration,
                    variant,
                }
            }
            _ => ast::Pattern::Name(self.ident(&inner)),
        };
        Some(pattern)
    }

    /// Fold `operand (op operand)*` to the left. With `single`, a second operator is reported
    /// as a chained comparison (the tree is still built, left associated).
    fn left_chain(&mut self, mut children: Children<'_>, single: bool) -> Option<Built> {
        let mut acc = self.nested(children.take("the first operand"))?;
        let mut n_operators = 0;
        while let Some(op_pair) = children.next() {
            n_operators += 1;
            if single && n_operators == 2 {
                let op_span = self.span(&op_pair);
                self.diagnostics.push(
                    Diagnostic::new(Code::SyntaxError, "comparison operators cannot be chained")
                        .primary(op_span, "second comparison")
                        .secondary(acc.expr.span, "this is already a comparison")
                        .help("combine two comparisons with `and`: `a < b and b < c`"),
                );
            }
            let op = binary_op(op_pair.as_str());
            let rhs = self.nested(children.take("the right operand"))?;
            acc = self.binary(op, acc, rhs)?;
        }
        Some(acc)
    }

    fn binary(&mut self, op: BinOp, lhs: Built, rhs: Built) -> Option<Built> {
        let span = lhs.expr.span.to(rhs.expr.span);
        let height = 1 + lhs.height.max(rhs.height);
        let kind = ExprKind::Binary {
            op,
            lhs: Box::new(lhs.expr),
            rhs: Box::new(rhs.expr),
        };
        self.node(kind, span, height)
    }

    fn node(&mut self, kind: ExprKind, span: Span, height: u32) -> Option<Built> {
        if height > MAX_EXPR_HEIGHT {
            self.too_deep(span);
            return None;
        }
        Some(Built {
            expr: ast::Expr { kind, span },
            height,
        })
    }

    fn too_deep(&mut self, span: Span) {
        if self.reported_too_deep {
            return;
        }
        self.reported_too_deep = true;
        self.diagnostics.push(
            Diagnostic::new(Code::SyntaxError, "expression is nested too deeply")
                .primary(span, "this expression")
                .note(format!(
                    "expressions may nest {MAX_EXPR_DEPTH} levels deep and have at most \
                     {MAX_EXPR_HEIGHT} levels of operators"
                ))
                .help("split the expression with `let` bindings"),
        );
    }

    // number = @{ ASCII_DIGIT+ ~ ("." ~ ASCII_DIGIT+)? ~ (^"e" ~ ("+" | "-")? ~ ASCII_DIGIT+)? }
    fn number(&mut self, pair: &Pair<'_, Rule>) -> f64 {
        let text = pair.as_str();
        match text.parse::<f64>() {
            Ok(value) if value.is_finite() => value,
            Ok(value) => {
                let span = self.span(pair);
                self.diagnostics.push(
                    Diagnostic::new(Code::InvalidNumber, format!("number `{text}` is too large"))
                        .primary(span, "does not fit in a 64-bit float")
                        .note("the largest finite number is about 1.8e308"),
                );
                value
            }
            Err(_) => {
                let span = self.span(pair);
                self.diagnostics.push(
                    Diagnostic::new(Code::InvalidNumber, format!("`{text}` is not a number"))
                        .primary(span, "not a number"),
                );
                f64::NAN
            }
        }
    }

    // unit = ${ unit_factor ~ (unit_op ~ unit_factor)* }
    pub(super) fn unit(&mut self, pair: Pair<'_, Rule>) -> ast::UnitExpr {
        let span = self.span(&pair);
        let mut factors = Vec::new();
        self.unit_factors(pair, 1, &mut factors);
        ast::UnitExpr { factors, span }
    }

    // annot_unit = ${ unit_one ~ ("/" ~ unit_factor ~ (unit_op ~ unit_factor)*)? | unit }
    pub(super) fn annot_unit(&mut self, pair: Pair<'_, Rule>) -> ast::UnitExpr {
        let span = self.span(&pair);
        let mut factors = Vec::new();
        let mut inner = pair.into_inner().peekable();
        match inner.peek().map(Pair::as_rule) {
            Some(Rule::unit) => {
                if let Some(unit_pair) = inner.next() {
                    self.unit_factors(unit_pair, 1, &mut factors);
                }
            }
            _ => {
                // `1` alone is dimensionless; a factor after `1` follows the unnamed `/`.
                let mut sign = -1;
                for child in inner {
                    match child.as_rule() {
                        Rule::unit_one => {}
                        Rule::unit_op => sign = unit_op_sign(child.as_str()),
                        _ => factors.push(self.unit_factor(&child, sign)),
                    }
                }
            }
        }
        ast::UnitExpr { factors, span }
    }

    fn unit_factors(
        &mut self,
        pair: Pair<'_, Rule>,
        first_sign: i32,
        out: &mut Vec<ast::UnitFactor>,
    ) {
        let mut sign = first_sign;
        for child in pair.into_inner() {
            if child.as_rule() == Rule::unit_op {
                sign = unit_op_sign(child.as_str());
            } else {
                out.push(self.unit_factor(&child, sign));
            }
        }
    }

    // unit_factor = @{ ident ~ ("^" ~ "-"? ~ ASCII_DIGIT+)? }
    fn unit_factor(&mut self, pair: &Pair<'_, Rule>, sign: i32) -> ast::UnitFactor {
        let text = pair.as_str();
        let start = self.span(pair).start as usize;
        let (name_text, exponent_text) = match text.split_once('^') {
            Some((name_text, exponent_text)) => (name_text, Some(exponent_text)),
            None => (text, None),
        };
        let name = ast::Ident {
            name: name_text.to_owned(),
            span: Span::new(self.file, start, start + name_text.len()),
        };
        let written = match exponent_text {
            None => Some(1),
            Some(exponent_text) => exponent_text.parse::<i32>().ok(),
        };
        let exponent = written.and_then(|written| written.checked_mul(sign));
        let exponent = match exponent {
            Some(exponent) => exponent,
            None => {
                let exponent_text = exponent_text.unwrap_or_default();
                let exponent_start = start + name_text.len() + 1;
                let exponent_span = Span::new(
                    self.file,
                    exponent_start,
                    exponent_start + exponent_text.len(),
                );
                self.diagnostics.push(
                    Diagnostic::new(
                        Code::InvalidNumber,
                        format!("unit exponent `{exponent_text}` is out of range"),
                    )
                    .primary(exponent_span, "does not fit in a 32-bit integer"),
                );
                if exponent_text.starts_with('-') == (sign > 0) {
                    i32::MIN
                } else {
                    i32::MAX
                }
            }
        };
        ast::UnitFactor { name, exponent }
    }
}

/// The first pair below `pair` that does more than hand a single operand to the next level.
fn pass_through(mut pair: Pair<'_, Rule>) -> Pair<'_, Rule> {
    loop {
        let is_level = matches!(
            pair.as_rule(),
            Rule::expr
                | Rule::or_expr
                | Rule::and_expr
                | Rule::not_expr
                | Rule::cmp_expr
                | Rule::add_expr
                | Rule::mul_expr
                | Rule::unary_expr
                | Rule::pow_expr
                | Rule::postfix_expr
        );
        if !is_level {
            return pair;
        }
        let mut inner = pair.clone().into_inner();
        match (inner.next(), inner.next()) {
            (Some(only), None) => pair = only,
            _ => return pair,
        }
    }
}

fn unit_op_sign(op: &str) -> i32 {
    if op == "/" { -1 } else { 1 }
}

fn binary_op(op: &str) -> BinOp {
    match op {
        "or" => BinOp::Or,
        "and" => BinOp::And,
        "<" => BinOp::Lt,
        "<=" => BinOp::Le,
        ">" => BinOp::Gt,
        ">=" => BinOp::Ge,
        "==" => BinOp::Eq,
        "!=" => BinOp::Ne,
        "+" => BinOp::Add,
        "-" => BinOp::Sub,
        "*" => BinOp::Mul,
        "/" => BinOp::Div,
        "^" => BinOp::Pow,
        other => panic!("invariant: `{other}` is not a binary operator"),
    }
}
