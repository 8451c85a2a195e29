//! Writing expressions: operators with spaces around them, parentheses exactly where the
//! grammar's precedence needs them, and lists (call arguments, vectors, match arms) on one line
//! unless they were written across lines, hold comments, or do not fit.

use super::writer::{MAX_WIDTH, Writer};
use crate::ast::{self, BinOp, ExprKind, UnOp};

/// Binding strength of the grammar's levels, loosest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(super) enum Prec {
    If,
    Or,
    And,
    Not,
    Cmp,
    Add,
    Mul,
    Unary,
    Pow,
    Atom,
}

/// How a list is laid out.
pub(super) struct ListStyle {
    pub(super) open: &'static str,
    pub(super) close: &'static str,
    /// `{ a, b }` rather than `(a, b)` on one line.
    pub(super) padded: bool,
}

pub(super) const PARENS: ListStyle = ListStyle {
    open: "(",
    close: ")",
    padded: false,
};
pub(super) const BRACKETS: ListStyle = ListStyle {
    open: "[",
    close: "]",
    padded: false,
};
pub(super) const BRACES: ListStyle = ListStyle {
    open: "{",
    close: "}",
    padded: true,
};

impl Writer<'_> {
    /// The written number literal (as typed: `1e-3`, `0.50`).
    fn number_text(&self, mut start: usize) -> &str {
        // A parenthesised literal's span starts at its parentheses.
        loop {
            start = self.next_token(start);
            if self.src.as_bytes().get(start) != Some(&b'(') {
                break;
            }
            start += 1;
        }
        let rest = self.src.get(start..).unwrap_or("");
        let bytes = rest.as_bytes();
        let digits = |mut i: usize| {
            while i < bytes.len() && bytes[i].is_ascii_digit() {
                i += 1;
            }
            i
        };
        let mut end = digits(0);
        if bytes.get(end) == Some(&b'.') && bytes.get(end + 1).is_some_and(u8::is_ascii_digit) {
            end = digits(end + 1);
        }
        if matches!(bytes.get(end), Some(b'e' | b'E')) {
            let mut exponent = end + 1;
            if matches!(bytes.get(exponent), Some(b'+' | b'-')) {
                exponent += 1;
            }
            if bytes.get(exponent).is_some_and(u8::is_ascii_digit) {
                end = digits(exponent);
            }
        }
        &rest[..end]
    }

    pub(super) fn unit_text(&self, unit: &ast::UnitExpr) -> &str {
        self.src
            .get(unit.span.start as usize..unit.span.end as usize)
            .unwrap_or("")
    }

    /// Write `expr` where the grammar expects at least `min` binding strength.
    pub(super) fn expr(&mut self, expr: &ast::Expr, min: Prec) {
        let parens = prec(expr) < min;
        if parens {
            self.write("(");
        }
        self.expr_inner(expr);
        if parens {
            self.write(")");
        }
    }

    fn expr_inner(&mut self, expr: &ast::Expr) {
        match &expr.kind {
            ExprKind::Number { unit, .. } => {
                let number = self.number_text(expr.span.start as usize).to_owned();
                self.write(&number);
                if let Some(unit) = unit {
                    self.write(" ");
                    let text = self.unit_text(unit).to_owned();
                    self.write(&text);
                }
            }
            ExprKind::Vector { elements, unit } => {
                let open = expr.span.start as usize;
                self.list(&BRACKETS, open, elements, &|e| e.span, &|w, e| {
                    w.expr(e, Prec::If)
                });
                if let Some(unit) = unit {
                    self.write(" ");
                    let text = self.unit_text(unit).to_owned();
                    self.write(&text);
                }
            }
            ExprKind::Path(path) => self.write(&path.dotted()),
            ExprKind::Time => self.write("time"),
            ExprKind::Bool(value) => self.write(if *value { "true" } else { "false" }),
            ExprKind::Unary { op, operand } => match op {
                UnOp::Neg => {
                    self.write("-");
                    self.expr(operand, Prec::Unary);
                }
                UnOp::Not => {
                    self.write("not ");
                    self.expr(operand, Prec::Not);
                }
            },
            ExprKind::Binary { op, lhs, rhs } => {
                if let Some(unit) = call_unit(self.src, *op, lhs, rhs) {
                    self.expr_inner(lhs);
                    self.write(" ");
                    let text = self.unit_text(unit).to_owned();
                    self.write(&text);
                    return;
                }
                let (left, right) = operand_precs(*op);
                if *op == BinOp::Pow {
                    self.pow_base(lhs);
                    self.write("^");
                    self.expr(rhs, right);
                } else {
                    self.expr(lhs, left);
                    self.write(" ");
                    self.write(op.symbol());
                    self.write(" ");
                    self.expr(rhs, right);
                }
            }
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => {
                self.write("if ");
                self.expr(cond, Prec::If);
                self.write(" then ");
                self.expr(then, Prec::If);
                self.write(" else ");
                self.expr(otherwise, Prec::If);
            }
            ExprKind::Call { func, args } => {
                self.write(&func.name);
                let open = self.find_byte(func.span.end as usize, b'(');
                self.list(&PARENS, open, args, &|e| e.span, &|w, e| {
                    w.expr(e, Prec::If)
                });
            }
            ExprKind::Field { base, field } => {
                let direct = field_base_is_direct(base);
                if direct {
                    self.expr_inner(base);
                } else {
                    self.write("(");
                    self.expr_inner(base);
                    self.write(")");
                }
                self.write(".");
                self.write(&field.name);
            }
            ExprKind::Match { scrutinee, arms } => {
                self.write("match ");
                self.expr(scrutinee, Prec::If);
                self.write(" ");
                let open = self.find_byte(scrutinee.span.end as usize, b'{');
                self.list(&BRACES, open, arms, &|arm| arm.span, &|w, arm| {
                    w.match_arm(arm)
                });
            }
        }
    }

    /// The base of `^`: an atom, and not a literal with a unit (whose unit would take the
    /// exponent).
    fn pow_base(&mut self, base: &ast::Expr) {
        let has_unit = match &base.kind {
            ExprKind::Number { unit, .. } | ExprKind::Vector { unit, .. } => unit.is_some(),
            ExprKind::Binary { op, lhs, rhs } => call_unit(self.src, *op, lhs, rhs).is_some(),
            _ => false,
        };
        if has_unit || prec(base) < Prec::Atom {
            self.write("(");
            self.expr_inner(base);
            self.write(")");
        } else {
            self.expr_inner(base);
        }
    }

    fn match_arm(&mut self, arm: &ast::MatchArm) {
        let patterns: Vec<String> = arm.patterns.iter().map(pattern_text).collect();
        self.write(&patterns.join(" | "));
        self.write(" => ");
        self.expr(&arm.value, Prec::If);
    }

    /// A `when` condition: a crossing (`a crosses b and c`) is not an expression of its own
    /// and is written from its parts.
    pub(super) fn condition(&mut self, condition: &ast::Expr) {
        let mut guards = Vec::new();
        let mut top = condition;
        loop {
            match &top.kind {
                ExprKind::Binary {
                    op: BinOp::And,
                    lhs,
                    rhs,
                } => {
                    guards.push(rhs.as_ref());
                    top = lhs;
                }
                ExprKind::Binary {
                    op: BinOp::Crosses,
                    lhs,
                    rhs,
                } => {
                    self.expr(lhs, Prec::Add);
                    self.write(" crosses ");
                    self.expr(rhs, Prec::Add);
                    for guard in guards.iter().rev() {
                        self.write(" and ");
                        self.expr(guard, Prec::Not);
                    }
                    return;
                }
                _ => break,
            }
        }
        self.expr(condition, Prec::If);
    }

    /// A list of `items` whose opening bracket is at source offset `open`, on one line when
    /// it was written so, holds no comments and fits; else one item per line, each followed
    /// by a comma. Returns the source offset of the closing bracket.
    pub(super) fn list<T>(
        &mut self,
        style: &ListStyle,
        open: usize,
        items: &[T],
        span: &dyn Fn(&T) -> crate::diag::Span,
        item: &dyn Fn(&mut Self, &T),
    ) -> usize {
        let close = match items.last() {
            Some(last) => {
                let after = self.next_token(span(last).end as usize);
                let after = if self.src.as_bytes().get(after) == Some(&b',') {
                    after + 1
                } else {
                    after
                };
                self.next_token(after)
            }
            None => self.next_token(open + 1),
        };
        let broken = !self.inline_only
            && (self.has_comment_in(open, close)
                || items
                    .first()
                    .is_some_and(|first| self.breaks_between(open, span(first).start as usize))
                || (!items.is_empty() && {
                    let mut scratch = Writer::scratch(self.src);
                    scratch.list(style, open, items, span, item);
                    self.column() + scratch.out.chars().count() > MAX_WIDTH
                }));
        if !broken {
            self.write(style.open);
            if style.padded && !items.is_empty() {
                self.write(" ");
            }
            for (index, element) in items.iter().enumerate() {
                if index > 0 {
                    self.write(", ");
                }
                item(self, element);
            }
            if style.padded && !items.is_empty() {
                self.write(" ");
            }
            self.write(style.close);
            return close;
        }
        self.write(style.open);
        self.code_written(open + 1);
        self.trailing(open + 1);
        self.newline();
        self.indent();
        self.open_block();
        for element in items {
            let element_span = span(element);
            self.comments_before(element_span.start as usize);
            item(self, element);
            self.write(",");
            self.code_written(element_span.end as usize);
            self.trailing(element_span.end as usize);
            self.newline();
        }
        self.comments_before(close);
        self.dedent();
        self.write(style.close);
        self.code_written(close + 1);
        close
    }
}

/// Whether `base.field` can be written without parentheses: fields follow a call, a vector
/// without a unit, or another field of those.
fn field_base_is_direct(base: &ast::Expr) -> bool {
    match &base.kind {
        ExprKind::Call { .. } => true,
        ExprKind::Vector { unit, .. } => unit.is_none(),
        ExprKind::Field { base, .. } => field_base_is_direct(base),
        _ => false,
    }
}

/// `f(x) kg` is built as `f(x) * 1 kg` with the `1 kg` spanning only the unit: the unit that
/// follows a call.
fn call_unit<'e>(
    src: &str,
    op: BinOp,
    lhs: &ast::Expr,
    rhs: &'e ast::Expr,
) -> Option<&'e ast::UnitExpr> {
    if op != BinOp::Mul || !matches!(lhs.kind, ExprKind::Call { .. }) {
        return None;
    }
    let ExprKind::Number {
        unit: Some(unit), ..
    } = &rhs.kind
    else {
        return None;
    };
    let starts_with_digit = src
        .as_bytes()
        .get(rhs.span.start as usize)
        .is_some_and(u8::is_ascii_digit);
    (rhs.span == unit.span && !starts_with_digit).then_some(unit)
}

pub(super) fn prec(expr: &ast::Expr) -> Prec {
    match &expr.kind {
        ExprKind::If { .. } => Prec::If,
        ExprKind::Unary { op: UnOp::Not, .. } => Prec::Not,
        ExprKind::Unary { op: UnOp::Neg, .. } => Prec::Unary,
        ExprKind::Binary { op, .. } => match op {
            BinOp::Or => Prec::Or,
            BinOp::And => Prec::And,
            BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge | BinOp::Eq | BinOp::Ne => Prec::Cmp,
            BinOp::Crosses => Prec::Cmp,
            BinOp::Add | BinOp::Sub => Prec::Add,
            // A call with a unit (`f(x) kg`, built as a product) counts as a product too: it
            // may get parentheses it does not need, which change nothing.
            BinOp::Mul | BinOp::Div => Prec::Mul,
            BinOp::Pow => Prec::Pow,
        },
        _ => Prec::Atom,
    }
}

/// The weakest binding each operand of `op` may have without parentheses.
fn operand_precs(op: BinOp) -> (Prec, Prec) {
    match op {
        BinOp::Or => (Prec::Or, Prec::And),
        BinOp::And => (Prec::And, Prec::Not),
        BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge | BinOp::Eq | BinOp::Ne | BinOp::Crosses => {
            (Prec::Add, Prec::Add)
        }
        BinOp::Add | BinOp::Sub => (Prec::Add, Prec::Mul),
        BinOp::Mul | BinOp::Div => (Prec::Mul, Prec::Unary),
        BinOp::Pow => (Prec::Atom, Prec::Unary),
    }
}

fn pattern_text(pattern: &ast::Pattern) -> String {
    match pattern {
        ast::Pattern::Name(ident) => ident.name.clone(),
        ast::Pattern::Qualified {
            enumeration,
            variant,
        } => format!("{}.{}", enumeration.name, variant.name),
        ast::Pattern::Int { value, .. } => value.to_string(),
        ast::Pattern::Bool { value, .. } => value.to_string(),
        ast::Pattern::Wildcard(_) => "_".to_owned(),
    }
}
