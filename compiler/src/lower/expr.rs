//! Lowering expressions: names to entities, operators to arena nodes, with dimension checks.

use crate::ast::{self, BinOp, ExprKind, UnOp};
use crate::diag::{Code, Diagnostic, Span};
use crate::lower::Lowerer;
use crate::lower::ir::Vec3;
use crate::lower::memo::Entry;
use crate::lower::scope::{DeclId, Entity, ScopeId};
use crate::lower::value::{Typed, Value};
use crate::symbolic::expr::{CmpOp, ExprId, Var};
use std::ops::Mul as _;

use crate::units::{self, Dimension};

/// What a (possibly dotted) name denotes.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Target {
    Decl(DeclId),
    World,
    /// A point fixed to a body or to the world, by its world position.
    Point(PointRef),
    Value(Typed),
}

/// A point the mechanics can give a world position (and so a velocity) for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum PointRef {
    /// A point with coordinates in the frame of a body (by declaration).
    OnBody {
        body: DeclId,
        local: Vec3,
    },
    World(Vec3),
}

impl<'a> Lowerer<'a> {
    /// Lower an expression that must be a scalar of the given dimension.
    pub(super) fn scalar_of(
        &mut self,
        scope: ScopeId,
        expr: &ast::Expr,
        dim: Dimension,
        what: &str,
    ) -> Option<ExprId> {
        let typed = self.expr(scope, expr)?;
        let Some(id) = typed.as_scalar() else {
            self.error(
                Diagnostic::new(Code::TypeMismatch, format!("{what} must be a scalar"))
                    .primary(expr.span, format!("this is {}", typed.shape_name())),
            );
            return None;
        };
        if typed.dim != dim {
            self.wrong_dimension(expr.span, typed.dim, dim, what);
            return None;
        }
        Some(id)
    }

    /// Report a value of dimension `found` where `what` needs `expected`.
    pub(super) fn wrong_dimension(
        &mut self,
        span: Span,
        found: Dimension,
        expected: Dimension,
        what: &str,
    ) {
        self.error(
            Diagnostic::new(
                Code::UnitMismatch,
                format!("{what} has the wrong dimension"),
            )
            .primary(span, format!("this has dimension {}", found.describe()))
            .note(format!("expected {}", expected.describe())),
        );
    }

    /// Lower an expression that must be a 3-vector of the given dimension.
    pub(super) fn vector_of(
        &mut self,
        scope: ScopeId,
        expr: &ast::Expr,
        dim: Dimension,
        what: &str,
    ) -> Option<Vec3> {
        let typed = self.expr(scope, expr)?;
        let Some(v) = typed.as_vector() else {
            self.error(
                Diagnostic::new(Code::TypeMismatch, format!("{what} must be a 3-vector"))
                    .primary(expr.span, format!("this is {}", typed.shape_name())),
            );
            return None;
        };
        if typed.dim != dim && !self.all_zero(&v) {
            self.wrong_dimension(expr.span, typed.dim, dim, what);
            return None;
        }
        Some(v)
    }

    fn all_zero(&self, v: &Vec3) -> bool {
        v.iter().all(|&c| self.arena.is_const(c, 0.0))
    }

    pub(super) fn expr(&mut self, scope: ScopeId, expr: &ast::Expr) -> Option<Typed> {
        match &expr.kind {
            ExprKind::Number { value, unit } => {
                let (scale, dim) = match unit {
                    Some(u) => self.unit(u)?,
                    None => (1.0, Dimension::DIMENSIONLESS),
                };
                let id = self.arena.constant(value * scale);
                Some(Typed::scalar(id, dim))
            }
            ExprKind::Vector { elements, unit } => {
                self.vector_literal(scope, expr, elements, unit.as_ref())
            }
            ExprKind::Path(path) => {
                if let [name] = path.segments.as_slice()
                    && self.is_table_param(scope, &name.name)
                {
                    self.error(
                        Diagnostic::new(
                            Code::NotAValue,
                            format!("`{}` is a table parameter, not a value", name.name),
                        )
                        .primary(path.span, "used as a value here")
                        .help("a table is called with its argument: `name(x)`"),
                    );
                    return None;
                }
                let target = self.resolve_path(scope, path)?;
                self.target_value(target, path.span)
            }
            ExprKind::Time => {
                let id = self.arena.var(Var::Time);
                Some(Typed::scalar(id, Dimension::TIME))
            }
            ExprKind::Unary { op, operand } => {
                let inner = self.expr(scope, operand)?;
                match op {
                    UnOp::Neg => {
                        if inner.boolean {
                            self.error(
                                Diagnostic::new(Code::TypeMismatch, "cannot negate a truth value")
                                    .primary(operand.span, "this is a comparison or logic result")
                                    .help("use `not` for logical negation"),
                            );
                            return None;
                        }
                        Some(self.map_value(inner, |arena, x| arena.neg(x)))
                    }
                    UnOp::Not => {
                        let id = self.expect_boolean(&inner, operand.span)?;
                        let r = self.arena.not(id);
                        Some(Typed::boolean(r))
                    }
                }
            }
            ExprKind::Binary { op, lhs, rhs } => self.binary(scope, *op, lhs, rhs, expr.span),
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => {
                let c = self.expr(scope, cond);
                let a = self.expr(scope, then);
                let b = self.expr(scope, otherwise);
                let (c, a, b) = (c?, a?, b?);
                let c = self.expect_boolean(&c, cond.span)?;
                self.same_kind(&a, then.span, &b, otherwise.span, "the branches of `if`")?;
                let value =
                    self.zip_value(a.value, b.value, |arena, x, y| arena.select(c, x, y))?;
                Some(Typed {
                    value,
                    dim: a.dim,
                    boolean: a.boolean && b.boolean,
                    enumeration: a.enumeration,
                })
            }
            ExprKind::Call { func, args } => self.call(scope, func, args, expr.span),
            ExprKind::Field { base, field } => {
                let typed = self.expr(scope, base)?;
                self.field(typed, field)
            }
            ExprKind::Bool(value) => {
                let id = self.arena.constant(if *value { 1.0 } else { 0.0 });
                Some(Typed::boolean(id))
            }
            ExprKind::Match { scrutinee, arms } => {
                self.match_expr(scope, scrutinee, arms, expr.span)
            }
        }
    }

    pub(super) fn unit(&mut self, unit: &ast::UnitExpr) -> Option<(f64, Dimension)> {
        match units::resolve_unit(unit) {
            Ok(u) => Some((u.scale, u.dim)),
            Err(d) => {
                self.error(d);
                None
            }
        }
    }

    fn vector_literal(
        &mut self,
        scope: ScopeId,
        expr: &ast::Expr,
        elements: &[ast::Expr],
        unit: Option<&ast::UnitExpr>,
    ) -> Option<Typed> {
        if elements.len() != 3 {
            self.error(
                Diagnostic::new(Code::TypeMismatch, "vectors have exactly three components")
                    .primary(expr.span, format!("this has {}", elements.len()))
                    .help("write planar models with a zero component, e.g. `[x, 0, z]`"),
            );
            return None;
        }
        let lowered: Vec<Option<Typed>> = elements.iter().map(|e| self.expr(scope, e)).collect();
        let lowered: Vec<Typed> = lowered.into_iter().collect::<Option<Vec<_>>>()?;
        let (scale, unit_dim) = match unit {
            Some(u) => {
                let (scale, dim) = self.unit(u)?;
                if let Some(pos) = lowered
                    .iter()
                    .position(|t| t.dim != Dimension::DIMENSIONLESS)
                {
                    self.error(
                        Diagnostic::new(
                            Code::UnitMismatch,
                            "a vector with a unit must have plain numbers inside",
                        )
                        .primary(
                            elements[pos].span,
                            format!("this already has dimension {}", lowered[pos].dim.describe()),
                        )
                        .secondary(u.span, "unit of the whole vector"),
                    );
                    return None;
                }
                (scale, dim)
            }
            None => (1.0, Dimension::DIMENSIONLESS),
        };
        // Components share one dimension; a bare `0` (no unit) fits any (`[0, 0, l]`). A zero
        // with a unit (`0 s`) or one computed from other values keeps its dimension.
        let mut dim = None;
        for (t, e) in lowered.iter().zip(elements) {
            let is_bare_zero = matches!(
                e.kind,
                ast::ExprKind::Number { value, unit: None } if value == 0.0
            );
            if is_bare_zero {
                continue;
            }
            match dim {
                None => dim = Some((t.dim, e.span)),
                Some((d, first)) if d != t.dim => {
                    self.error(
                        Diagnostic::new(
                            Code::UnitMismatch,
                            "vector components have different dimensions",
                        )
                        .primary(e.span, format!("this has dimension {}", t.dim.describe()))
                        .secondary(first, format!("this has dimension {}", d.describe())),
                    );
                    return None;
                }
                Some(_) => {}
            }
        }
        let inner_dim = dim.map_or(Dimension::DIMENSIONLESS, |(d, _)| d);
        let dim = inner_dim.mul(unit_dim);
        let scaled: Vec<Typed> = lowered
            .into_iter()
            .map(|t| {
                self.map_value(t, |arena, x| {
                    let s = arena.constant(scale);
                    arena.mul(s, x)
                })
            })
            .collect();
        match (scaled[0].value, scaled[1].value, scaled[2].value) {
            (Value::Scalar(a), Value::Scalar(b), Value::Scalar(c)) => {
                Some(Typed::vector([a, b, c], dim))
            }
            (Value::Vector(a), Value::Vector(b), Value::Vector(c)) => {
                Some(Typed::matrix([a, b, c], dim))
            }
            _ => {
                self.error(
                    Diagnostic::new(
                        Code::TypeMismatch,
                        "vector components must all be scalars (or all rows of a matrix)",
                    )
                    .primary(expr.span, "mixed shapes"),
                );
                None
            }
        }
    }

    fn binary(
        &mut self,
        scope: ScopeId,
        op: BinOp,
        lhs: &ast::Expr,
        rhs: &ast::Expr,
        span: Span,
    ) -> Option<Typed> {
        if op == BinOp::Crosses {
            self.error(
                Diagnostic::new(
                    Code::SyntaxError,
                    "`crosses` can only start a `when` condition",
                )
                .primary(span, "not at the top of an event trigger")
                .help("write `event name when x crosses 1 m { ... }`"),
            );
            return None;
        }
        if matches!(op, BinOp::Eq | BinOp::Ne) {
            // Enum and truth values are compared here; quantities fall through.
            if let Some(typed) = self.equality(scope, op, lhs, rhs)? {
                return Some(typed);
            }
        }
        let a = self.expr(scope, lhs);
        let b = self.expr(scope, rhs);
        let (a, b) = (a?, b?);
        for (t, t_span) in [(&a, lhs.span), (&b, rhs.span)] {
            if let Some(e) = t.enumeration {
                let name = self.enums[e as usize].name.name.clone();
                self.error(
                    Diagnostic::new(Code::TypeMismatch, "an enum value is not a number")
                        .primary(t_span, format!("this is a `{name}` value"))
                        .help("compare it with `==` or `!=`, or select on it with `match`"),
                );
                return None;
            }
        }
        match op {
            BinOp::Add | BinOp::Sub => {
                self.no_booleans(&a, lhs.span, &b, rhs.span)?;
                self.same_kind(
                    &a,
                    lhs.span,
                    &b,
                    rhs.span,
                    if op == BinOp::Add {
                        "added quantities"
                    } else {
                        "subtracted quantities"
                    },
                )?;
                let value = self.zip_value(a.value, b.value, |arena, x, y| {
                    if op == BinOp::Add {
                        arena.add(x, y)
                    } else {
                        arena.sub(x, y)
                    }
                })?;
                Some(Typed {
                    value,
                    dim: a.dim,
                    boolean: false,
                    enumeration: None,
                })
            }
            BinOp::Mul => {
                self.no_booleans(&a, lhs.span, &b, rhs.span)?;
                let dim = self.product_dimension(a.dim, "times", b.dim, span)?;
                let value = match (a.value, b.value) {
                    (Value::Scalar(s), other) | (other, Value::Scalar(s)) => {
                        self.map_value(
                            Typed {
                                value: other,
                                dim,
                                boolean: false,
                                enumeration: None,
                            },
                            |arena, x| arena.mul(s, x),
                        )
                        .value
                    }
                    (Value::Matrix(m), Value::Vector(v)) => Value::Vector(self.mat_vec(&m, &v)),
                    (Value::Matrix(m), Value::Matrix(n)) => Value::Matrix(self.mat_mat(&m, &n)),
                    (Value::Vector(_), _) => {
                        self.error(
                            Diagnostic::new(Code::TypeMismatch, "cannot multiply these shapes")
                                .primary(
                                    span,
                                    format!("{} times {}", a.shape_name(), b.shape_name()),
                                )
                                .help("use `dot(a, b)` or `cross(a, b)` for vectors"),
                        );
                        return None;
                    }
                };
                Some(Typed {
                    value,
                    dim,
                    boolean: false,
                    enumeration: None,
                })
            }
            BinOp::Div => {
                self.no_booleans(&a, lhs.span, &b, rhs.span)?;
                let Some(d) = b.as_scalar() else {
                    self.error(
                        Diagnostic::new(Code::TypeMismatch, "can only divide by a scalar")
                            .primary(rhs.span, format!("this is {}", b.shape_name())),
                    );
                    return None;
                };
                let dim = self.product_dimension(a.dim, "divided by", b.dim, span)?;
                let t = self.map_value(a, |arena, x| arena.div(x, d));
                Some(Typed { dim, ..t })
            }
            BinOp::Pow => self.power(&a, lhs.span, &b, rhs),
            BinOp::Crosses => None,
            BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge | BinOp::Eq | BinOp::Ne => {
                self.no_booleans(&a, lhs.span, &b, rhs.span)?;
                let (Some(x), Some(y)) = (a.as_scalar(), b.as_scalar()) else {
                    self.error(
                        Diagnostic::new(Code::TypeMismatch, "only scalars can be compared")
                            .primary(
                                span,
                                format!("{} compared with {}", a.shape_name(), b.shape_name()),
                            ),
                    );
                    return None;
                };
                self.same_kind(&a, lhs.span, &b, rhs.span, "compared quantities")?;
                let cmp = match op {
                    BinOp::Lt => CmpOp::Lt,
                    BinOp::Le => CmpOp::Le,
                    BinOp::Gt => CmpOp::Gt,
                    BinOp::Ge => CmpOp::Ge,
                    BinOp::Eq => CmpOp::Eq,
                    _ => CmpOp::Ne,
                };
                let id = self.arena.cmp(cmp, x, y);
                Some(Typed::boolean(id))
            }
            BinOp::And | BinOp::Or => {
                let x = self.expect_boolean(&a, lhs.span);
                let y = self.expect_boolean(&b, rhs.span);
                let (x, y) = (x?, y?);
                let id = if op == BinOp::And {
                    self.arena.and(x, y)
                } else {
                    self.arena.or(x, y)
                };
                Some(Typed::boolean(id))
            }
        }
    }

    /// The dimension of `a times b` or `a divided by b`, or an error where an exponent leaves
    /// the range (`(1 m^100) * (1 m^100)`) or its fraction does not fit 32 bits.
    fn product_dimension(
        &mut self,
        a: Dimension,
        operation: &str,
        b: Dimension,
        span: Span,
    ) -> Option<Dimension> {
        let dim = if operation == "times" {
            a.checked_mul(b)
        } else {
            a.checked_div(b)
        };
        if dim.is_none() {
            self.error(
                Diagnostic::new(
                    Code::InvalidUnit,
                    "the dimension of this product is out of range",
                )
                .primary(
                    span,
                    format!("{} {operation} {}", a.describe(), b.describe()),
                )
                .note(format!(
                    "dimension exponents must stay within ±{}",
                    Dimension::MAX_EXPONENT
                )),
            );
        }
        dim
    }

    pub(super) fn no_booleans(
        &mut self,
        a: &Typed,
        a_span: Span,
        b: &Typed,
        b_span: Span,
    ) -> Option<()> {
        for (t, span) in [(a, a_span), (b, b_span)] {
            if t.boolean {
                self.error(
                    Diagnostic::new(Code::TypeMismatch, "a truth value is not a number")
                        .primary(span, "this is a comparison or logic result")
                        .help("use `if cond then 1 else 0` to turn a condition into a number"),
                );
                return None;
            }
        }
        Some(())
    }

    pub(super) fn expect_boolean(&mut self, t: &Typed, span: Span) -> Option<ExprId> {
        if !t.boolean {
            self.error(
                Diagnostic::new(Code::TypeMismatch, "expected a condition")
                    .primary(
                        span,
                        format!(
                            "this is {} with dimension {}",
                            t.shape_name(),
                            t.dim.describe()
                        ),
                    )
                    .help("compare it with something, e.g. `x > 0 m`"),
            );
            return None;
        }
        t.as_scalar()
    }

    /// Both operands must have the same shape and dimension.
    pub(super) fn same_kind(
        &mut self,
        a: &Typed,
        a_span: Span,
        b: &Typed,
        b_span: Span,
        what: &str,
    ) -> Option<()> {
        let same_shape = std::mem::discriminant(&a.value) == std::mem::discriminant(&b.value);
        if !same_shape || a.boolean != b.boolean || a.enumeration != b.enumeration {
            self.error(
                Diagnostic::new(Code::TypeMismatch, format!("{what} have different shapes"))
                    .primary(b_span, format!("this is {}", b.shape_name()))
                    .secondary(a_span, format!("this is {}", a.shape_name())),
            );
            return None;
        }
        if a.dim != b.dim {
            self.error(
                Diagnostic::new(
                    Code::UnitMismatch,
                    format!("{what} have different dimensions"),
                )
                .primary(b_span, format!("this has dimension {}", b.dim.describe()))
                .secondary(a_span, format!("this has dimension {}", a.dim.describe())),
            );
            return None;
        }
        Some(())
    }

    pub(super) fn map_value(
        &mut self,
        t: Typed,
        mut f: impl FnMut(&mut crate::symbolic::expr::Arena, ExprId) -> ExprId,
    ) -> Typed {
        let arena = &mut self.arena;
        let value = match t.value {
            Value::Scalar(x) => Value::Scalar(f(arena, x)),
            Value::Vector(v) => Value::Vector(v.map(|x| f(arena, x))),
            Value::Matrix(m) => Value::Matrix(m.map(|row| row.map(|x| f(arena, x)))),
        };
        Typed { value, ..t }
    }

    pub(super) fn zip_value(
        &mut self,
        a: Value,
        b: Value,
        mut f: impl FnMut(&mut crate::symbolic::expr::Arena, ExprId, ExprId) -> ExprId,
    ) -> Option<Value> {
        let arena = &mut self.arena;
        match (a, b) {
            (Value::Scalar(x), Value::Scalar(y)) => Some(Value::Scalar(f(arena, x, y))),
            (Value::Vector(x), Value::Vector(y)) => Some(Value::Vector([
                f(arena, x[0], y[0]),
                f(arena, x[1], y[1]),
                f(arena, x[2], y[2]),
            ])),
            (Value::Matrix(x), Value::Matrix(y)) => {
                let mut m = x;
                for i in 0..3 {
                    for j in 0..3 {
                        m[i][j] = f(arena, x[i][j], y[i][j]);
                    }
                }
                Some(Value::Matrix(m))
            }
            _ => None,
        }
    }

    pub(super) fn mat_vec(&mut self, m: &[[ExprId; 3]; 3], v: &Vec3) -> Vec3 {
        let mut out = [ExprId(0); 3];
        for (i, row) in m.iter().enumerate() {
            out[i] = self.dot3(row, v);
        }
        out
    }

    pub(super) fn dot3(&mut self, a: &Vec3, b: &Vec3) -> ExprId {
        let terms: Vec<ExprId> = (0..3).map(|k| self.arena.mul(a[k], b[k])).collect();
        self.arena.sum(terms)
    }

    fn mat_mat(&mut self, a: &[[ExprId; 3]; 3], b: &[[ExprId; 3]; 3]) -> [[ExprId; 3]; 3] {
        let mut out = [[ExprId(0); 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let col = [b[0][j], b[1][j], b[2][j]];
                out[i][j] = self.dot3(&a[i], &col);
            }
        }
        out
    }

    fn field(&mut self, typed: Typed, field: &ast::Ident) -> Option<Typed> {
        let Some(v) = typed.as_vector() else {
            self.error(
                Diagnostic::new(
                    Code::TypeMismatch,
                    format!("`.{}` needs a vector", field.name),
                )
                .primary(field.span, format!("applied to {}", typed.shape_name())),
            );
            return None;
        };
        let k = match field.name.as_str() {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            other => {
                self.error(
                    Diagnostic::new(
                        Code::UnknownName,
                        format!("vectors have no component `{other}`"),
                    )
                    .primary(field.span, "expected `x`, `y` or `z`"),
                );
                return None;
            }
        };
        Some(Typed::scalar(v[k], typed.dim))
    }

    /// Resolve a dotted name written in `scope`: instances are entered (`lift.pressure`), then
    /// bodies give markers (`jib.tip`) and vectors give components (`v.x`).
    pub(super) fn resolve_path(&mut self, scope: ScopeId, path: &ast::Path) -> Option<Target> {
        // A declaration, of this scope or through instances, as the check bound it.
        if let Some(id) = self.bound_decl(scope, path) {
            return Some(Target::Decl(id));
        }
        let segments = &path.segments;
        let mut current_scope = scope;
        let mut index = 0;
        while let Some(Entity::Instance(child)) = self
            .flat
            .scope(current_scope)
            .names
            .get(&segments[index].name)
            .map(|(e, _)| *e)
        {
            if index + 1 == segments.len() {
                self.error(
                    Diagnostic::new(
                        Code::NotAValue,
                        format!("`{}` is a component instance", path.dotted()),
                    )
                    .primary(path.span, "name one of its members, e.g. `instance.member`"),
                );
                return None;
            }
            current_scope = child;
            index += 1;
        }
        let first = &segments[index];
        // `Valve.extend`: an enum's name is never shadowed by a missing declaration.
        if segments.len() == index + 2
            && !self
                .flat
                .scope(current_scope)
                .names
                .contains_key(&first.name)
            && let Some(e) = self.enum_by_name(&first.name)
        {
            let variant = self.qualified_variant(e, &segments[index + 1])?;
            return Some(Target::Value(variant));
        }
        let mut target = self.lookup(current_scope, first)?;
        for seg in &segments[index + 1..] {
            target = match target {
                Target::World => {
                    if seg.name == "origin" {
                        let z = self.arena.zero();
                        Target::Point(PointRef::World([z, z, z]))
                    } else if let Some(p) = self.world_marker(current_scope, &seg.name) {
                        // A marker whose position was reported wrong stays silent here.
                        Target::Point(PointRef::World(p?))
                    } else {
                        self.error(
                            Diagnostic::new(
                                Code::UnknownName,
                                format!("the world has no marker `{}`", seg.name),
                            )
                            .primary(seg.span, "not declared in a `world { marker ... }` block"),
                        );
                        return None;
                    }
                }
                Target::Decl(id) => match self.flat.decl(id).item {
                    ast::Item::Body(_) => Target::Point(self.body_point(id, seg)?),
                    _ => {
                        let value = self.target_value(Target::Decl(id), first.span.to(seg.span))?;
                        Target::Value(self.field(value, seg)?)
                    }
                },
                Target::Value(v) => Target::Value(self.field(v, seg)?),
                Target::Point(_) => {
                    self.error(
                        Diagnostic::new(
                            Code::UnknownName,
                            format!("a point has no member `{}`", seg.name),
                        )
                        .primary(seg.span, "use `pos(point).x` for a coordinate"),
                    );
                    return None;
                }
            };
        }
        Some(target)
    }

    /// Look up the first segment of a name; instances are entered and aliases followed.
    fn lookup(&mut self, scope: ScopeId, name: &ast::Ident) -> Option<Target> {
        if name.name == "world" {
            return Some(Target::World);
        }
        match self
            .flat
            .scope(scope)
            .names
            .get(&name.name)
            .map(|(e, _)| *e)
        {
            Some(Entity::Decl(id)) => Some(Target::Decl(id)),
            Some(Entity::Instance(_)) => {
                self.error(
                    Diagnostic::new(
                        Code::NotAValue,
                        format!("`{}` is a component instance", name.name),
                    )
                    .primary(name.span, "name one of its members, e.g. `instance.member`"),
                );
                None
            }
            Some(Entity::Missing) => None,
            Some(Entity::Alias {
                scope: alias_scope,
                expr,
                param,
            }) => self.alias(alias_scope, expr, param),
            None => {
                if name.name == "pi" {
                    let id = self.arena.constant(std::f64::consts::PI);
                    return Some(Target::Value(Typed::scalar(id, Dimension::DIMENSIONLESS)));
                }
                if let Some(variant) = self.contextual_variant(&name.name) {
                    return Some(Target::Value(variant));
                }
                // The check reports the names that bind to nothing. A variant written where
                // no value of its enumeration is expected binds (the editor shows it) but is
                // no value here; any other name is one the check's rules bound and
                // lowering's could not.
                if !self.checked.reported(name.span) {
                    let mut d =
                        Diagnostic::new(Code::UnknownName, format!("unknown name `{}`", name.name))
                            .primary(name.span, "not defined in this model");
                    if let Some(note) = self.variant_elsewhere_note(&name.name) {
                        d = d.note(note);
                    }
                    self.error(d);
                }
                None
            }
        }
    }

    /// A component argument: a reference (point, body, joint) or a value, in the writer's scope,
    /// checked against the parameter's declared kind.
    fn alias(
        &mut self,
        scope: ScopeId,
        expr: &'a ast::Expr,
        param: &'a ast::ComponentParam,
    ) -> Option<Target> {
        use ast::ComponentParamKind as Kind;
        let expected_dim = match &param.kind {
            Kind::Table { x, y } => return self.table_argument(scope, expr, param, x, y),
            Kind::Point | Kind::Body | Kind::Joint | Kind::Node => {
                let ExprKind::Path(path) = &expr.kind else {
                    let label = if matches!(param.kind, Kind::Node) {
                        "a value, not a node"
                    } else {
                        "not a name"
                    };
                    self.reference_mismatch(param, expr.span, label.to_owned());
                    return None;
                };
                // A default that names its own parameter (`b: body = b`), directly or through
                // others, would resolve forever: guard it like a value argument.
                let key = (scope, expr as *const ast::Expr as usize);
                if !matches!(self.enter_alias(key, expr), Entry::New) {
                    return None;
                }
                let target = self.resolve_path(scope, path);
                self.values.alias_slots.forget(&key);
                let target = target?;
                let fits = match (&param.kind, target) {
                    (Kind::Point, Target::Point(_)) => true,
                    (Kind::Body, Target::World) => true,
                    (Kind::Body, Target::Decl(id)) => {
                        matches!(self.flat.decl(id).item, ast::Item::Body(_))
                    }
                    (Kind::Joint, Target::Decl(id)) => self.mechanism.coord_index.contains_key(&id),
                    (Kind::Node, Target::Decl(id)) => {
                        matches!(self.flat.decl(id).item, ast::Item::Node(_))
                    }
                    _ => false,
                };
                if !fits {
                    let what = match target {
                        Target::Decl(id) => item_kind_name(self.flat.decl(id).item),
                        Target::Point(_) => "a point",
                        Target::World => "the world frame",
                        Target::Value(_) => "a value",
                    };
                    let label = format!(
                        "`{}` is {what}, not a {}",
                        path.dotted(),
                        kind_word(&param.kind)
                    );
                    self.reference_mismatch(param, expr.span, label);
                    return None;
                }
                return Some(target);
            }
            Kind::Quantity(unit) => self.unit(unit)?.1,
            Kind::Dimensionless => Dimension::DIMENSIONLESS,
        };
        let key = (scope, expr as *const ast::Expr as usize);
        match self.enter_alias(key, expr) {
            Entry::Done(v) => return v.map(Target::Value),
            Entry::Cycle => return None,
            Entry::New => {}
        }
        let mut v = self.expr(scope, expr);
        if let Some(t) = v
            && t.dim != expected_dim
        {
            self.error(
                Diagnostic::new(
                    Code::UnitMismatch,
                    format!("argument `{}` has the wrong dimension", param.name.name),
                )
                .primary(
                    expr.span,
                    format!("this has dimension {}", t.dim.describe()),
                )
                .secondary(
                    param.span,
                    format!("declared as {}", expected_dim.describe()),
                ),
            );
            v = None;
        }
        self.values.alias_slots.finish(key, v);
        v.map(Target::Value)
    }

    /// Start lowering the argument `expr` (slot `key`): its earlier result if it is done, a
    /// reported `cyclic-definition` if it is being lowered (it depends on itself), else marks
    /// it in progress.
    fn enter_alias(&mut self, key: (ScopeId, usize), expr: &ast::Expr) -> Entry<Typed> {
        let entry = self.values.alias_slots.enter(key);
        if matches!(entry, Entry::Cycle) {
            self.cycle_error(
                Diagnostic::new(Code::CyclicDefinition, "this argument depends on itself")
                    .primary(expr.span, "cycle through this argument"),
            );
        }
        entry
    }

    /// Whether `name` is a `table` parameter of the component that `scope` instantiates.
    fn is_table_param(&self, scope: ScopeId, name: &str) -> bool {
        matches!(
            self.flat.scope(scope).names.get(name),
            Some((Entity::Alias { param, .. }, _))
                if matches!(param.kind, ast::ComponentParamKind::Table { .. })
        )
    }

    /// Check every table argument, also those of parameters the component never calls, so
    /// that a wrong table is reported whether or not the component uses it yet.
    pub(super) fn check_table_arguments(&mut self) {
        let mut arguments: Vec<(ScopeId, &'a ast::Expr, &'a ast::ComponentParam)> = Vec::new();
        for scope in &self.flat.scopes {
            for (entity, _) in scope.names.values() {
                if let Entity::Alias { scope, expr, param } = *entity
                    && matches!(param.kind, ast::ComponentParamKind::Table { .. })
                {
                    arguments.push((scope, expr, param));
                }
            }
        }
        // In source order, whatever order the name maps hold them in.
        arguments.sort_by_key(|(scope, expr, _)| (expr.span.file, expr.span.start, *scope));
        for (scope, expr, param) in arguments {
            let _ = self.alias(scope, expr, param);
        }
    }

    /// The argument of a `table(X -> Y)` parameter: it must name a table (or the writer's own
    /// table parameter) whose columns have the declared dimensions. The parameter then denotes
    /// that very table, so a call through it lowers exactly like a call of the table itself.
    /// A rejected argument is remembered, so that every call through it stays silent after
    /// the first report.
    fn table_argument(
        &mut self,
        scope: ScopeId,
        expr: &'a ast::Expr,
        param: &'a ast::ComponentParam,
        x: &ast::UnitExpr,
        y: &ast::UnitExpr,
    ) -> Option<Target> {
        let key = (scope, expr as *const ast::Expr as usize);
        if !matches!(self.enter_alias(key, expr), Entry::New) {
            return None;
        }
        let table = self.table_argument_decl(scope, expr, param, x, y);
        if table.is_some() {
            self.values.alias_slots.forget(&key);
        } else {
            self.values.alias_slots.finish(key, None);
        }
        table.map(Target::Decl)
    }

    fn table_argument_decl(
        &mut self,
        scope: ScopeId,
        expr: &'a ast::Expr,
        param: &'a ast::ComponentParam,
        x: &ast::UnitExpr,
        y: &ast::UnitExpr,
    ) -> Option<DeclId> {
        let ExprKind::Path(path) = &expr.kind else {
            self.reference_mismatch(param, expr.span, "not a name".to_owned());
            return None;
        };
        let id = match self.resolve_path(scope, path)? {
            Target::Decl(id) if matches!(self.flat.decl(id).item, ast::Item::Table(_)) => id,
            target => {
                let what = match target {
                    Target::Decl(id) => item_kind_name(self.flat.decl(id).item),
                    Target::Point(_) => "a point",
                    Target::World => "the world frame",
                    Target::Value(_) => "a value",
                };
                let label = format!("`{}` is {what}, not a table", path.dotted());
                self.reference_mismatch(param, expr.span, label);
                return None;
            }
        };
        let x_dim = self.unit(x)?.1;
        let y_dim = self.unit(y)?.1;
        let info = self.table(id)?;
        if info.x_dim != x_dim || info.y_dim != y_dim {
            self.error(
                Diagnostic::new(
                    Code::UnitMismatch,
                    format!("argument `{}` has the wrong dimensions", param.name.name),
                )
                .primary(
                    expr.span,
                    format!(
                        "table `{}` maps {} to {}",
                        path.dotted(),
                        info.x_dim.describe(),
                        info.y_dim.describe()
                    ),
                )
                .secondary(
                    param.span,
                    format!(
                        "declared as a table from {} to {}",
                        x_dim.describe(),
                        y_dim.describe()
                    ),
                ),
            );
            return None;
        }
        Some(id)
    }

    /// An argument of a point, body, joint, node or table parameter that names no such thing.
    fn reference_mismatch(&mut self, param: &ast::ComponentParam, span: Span, label: String) {
        let mut d = Diagnostic::new(
            Code::TypeMismatch,
            format!(
                "argument `{}` must name a {}",
                param.name.name,
                kind_word(&param.kind)
            ),
        )
        .primary(span, label)
        .secondary(param.span, "parameter declared here");
        if matches!(param.kind, ast::ComponentParamKind::Node) {
            d = d.help("a port is connected to a node: one of this model's, an instance's (`lift.cap`) or a `node` parameter; inside the component its name is the node's pressure");
        }
        if matches!(param.kind, ast::ComponentParamKind::Table { .. }) {
            d = d.help("pass a table of this model, an instance's (`gearbox.ratio`) or a `table` parameter");
        }
        self.error(d);
    }

    /// The value a resolved name denotes, or a diagnostic when it names something else.
    pub(super) fn target_value(&mut self, target: Target, span: Span) -> Option<Typed> {
        match target {
            Target::Value(v) => Some(v),
            Target::World => {
                self.error(
                    Diagnostic::new(Code::NotAValue, "`world` is a frame, not a value")
                        .primary(span, "use `pos(world.marker)` for a point"),
                );
                None
            }
            Target::Point(_) => {
                self.error(
                    Diagnostic::new(Code::NotAValue, "a point is not a value").primary(
                        span,
                        "use `pos(...)` or `vel(...)` for its position or velocity",
                    ),
                );
                None
            }
            Target::Decl(id) => self.decl_value(id, span),
        }
    }

    fn decl_value(&mut self, id: DeclId, span: Span) -> Option<Typed> {
        let item = self.flat.decl(id).item;
        match item {
            ast::Item::Param(_) => self.param(id),
            ast::Item::Let(_) | ast::Item::Output(_) => self.let_value(id),
            ast::Item::State(s) => {
                let k = self.states.state_index[&id];
                let dim = self.declared_dim(s.unit.as_ref())?;
                let dim = match dim {
                    Some(d) => d,
                    None => self.state_initial_dim(id)?,
                };
                let v = self.arena.var(Var::State(k));
                Some(Typed::scalar(v, dim))
            }
            ast::Item::Joint(j) if j.kind != ast::JointKind::Fixed => {
                let k = self.mechanism.coord_index[&id];
                let dim = self.mechanism.coord_dims[k as usize];
                let v = self.coord_var(k);
                Some(Typed::scalar(v, dim))
            }
            ast::Item::Discrete(discrete) => self.discrete_value(id, discrete),
            ast::Item::Node(_) => self.node_value(id),
            ast::Item::Flow(_) => self.flow_value(id),
            other => {
                let what = item_kind_name(other);
                let name = self.qualified_name(id);
                let mut d =
                    Diagnostic::new(Code::NotAValue, format!("`{name}` is {what}, not a value"))
                        .primary(span, "used as a value here");
                if matches!(other, ast::Item::Table(_)) {
                    d = d.help("a table is called with its argument: `name(x)`");
                }
                self.error(d);
                None
            }
        }
    }

    pub(super) fn declared_dim(
        &mut self,
        unit: Option<&ast::UnitExpr>,
    ) -> Option<Option<Dimension>> {
        match unit {
            Some(u) => Some(Some(self.unit(u)?.1)),
            None => Some(None),
        }
    }

    /// Marker `seg` of a body: a declared marker, or the implicit `origin` and `com`.
    fn body_point(&mut self, body: DeclId, seg: &ast::Ident) -> Option<PointRef> {
        let ast::Item::Body(b) = self.flat.decl(body).item else {
            return None;
        };
        if let Some(index) = b.markers.iter().position(|m| m.name.name == seg.name) {
            let local = self.marker_position(body, index)?;
            return Some(PointRef::OnBody { body, local });
        }
        match seg.name.as_str() {
            "origin" => {
                let z = self.arena.zero();
                Some(PointRef::OnBody {
                    body,
                    local: [z, z, z],
                })
            }
            "com" => {
                let local = self.body_com(body)?;
                Some(PointRef::OnBody { body, local })
            }
            _ => {
                let names: Vec<&str> = b
                    .markers
                    .iter()
                    .map(|m| m.name.name.as_str())
                    .chain(["origin", "com"])
                    .collect();
                let mut d = Diagnostic::new(
                    Code::UnknownName,
                    format!("body `{}` has no marker `{}`", b.name.name, seg.name),
                )
                .primary(seg.span, "unknown marker")
                .secondary(b.name.span, "body declared here");
                if let Some(s) = crate::diag::suggest::did_you_mean(&seg.name, names) {
                    d = d.help(format!("did you mean `{s}`?"));
                }
                self.error(d);
                None
            }
        }
    }

    /// A point reference: `jib.tip`, `world.anchor`, or a component argument naming one.
    pub(super) fn point(&mut self, scope: ScopeId, path: &ast::Path) -> Option<PointRef> {
        match self.resolve_path(scope, path)? {
            Target::Point(p) => Some(p),
            _ => {
                self.error(
                    Diagnostic::new(
                        Code::TypeMismatch,
                        format!("`{}` is not a point", path.dotted()),
                    )
                    .primary(path.span, "expected `body.marker` or `world.marker`"),
                );
                None
            }
        }
    }
}

pub(crate) fn item_kind_name(item: &ast::Item) -> &'static str {
    match item {
        ast::Item::Param(_) => "a parameter",
        ast::Item::Let(_) => "a let binding",
        ast::Item::State(_) => "a state",
        ast::Item::Der(_) => "an equation",
        ast::Item::Gravity(_) => "gravity",
        ast::Item::World(_) => "the world block",
        ast::Item::Body(_) => "a body",
        ast::Item::Joint(j) => match j.kind {
            ast::JointKind::Fixed => "a fixed joint",
            ast::JointKind::Revolute => "a revolute joint's coordinate",
            ast::JointKind::Prismatic => "a prismatic joint's coordinate",
        },
        ast::Item::PointMass(_) => "a point mass",
        ast::Item::Spring(_) => "a spring",
        ast::Item::Actuator(_) => "an actuator",
        ast::Item::Drive(_) => "a drive",
        ast::Item::Table(_) => "a table",
        ast::Item::Output(_) => "an output",
        ast::Item::Instance(_) => "a component instance",
        ast::Item::Simulation(_) => "the simulation block",
        ast::Item::Discrete(_) => "a discrete variable",
        ast::Item::Timeline(_) => "the timeline",
        ast::Item::Sampling(_) => "the sampling block",
        ast::Item::Node(_) => "a hydraulic node",
        ast::Item::Flow(_) => "a flow",
    }
}

fn kind_word(kind: &ast::ComponentParamKind) -> &'static str {
    match kind {
        ast::ComponentParamKind::Point => "point",
        ast::ComponentParamKind::Body => "body",
        ast::ComponentParamKind::Joint => "joint",
        ast::ComponentParamKind::Node => "node",
        ast::ComponentParamKind::Table { .. } => "table",
        ast::ComponentParamKind::Quantity(_) | ast::ComponentParamKind::Dimensionless => "quantity",
    }
}
