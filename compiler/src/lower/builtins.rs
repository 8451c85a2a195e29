//! Built-in functions and interpolation tables in expressions.

use crate::ast;
use crate::diag::{Code, Diagnostic, Span};
use crate::lower::Lowerer;
use crate::lower::expr::Target;
use crate::lower::ir;
use crate::lower::scope::{DeclId, ScopeId};
use crate::lower::value::{Typed, Value};
use crate::symbolic::expr::{Func1, Func2, TableData, TableId, TableMethod, Var};
use std::ops::{Div as _, Mul as _};

use crate::units::Dimension;

/// A table after checking: its arena id and the dimensions of its argument and value.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TableInfo {
    pub id: TableId,
    pub x_dim: Dimension,
    pub y_dim: Dimension,
}

/// Functions of one dimensionless argument with a dimensionless result.
const TRANSCENDENTAL: &[(&str, Func1)] = &[
    ("sin", Func1::Sin),
    ("cos", Func1::Cos),
    ("tan", Func1::Tan),
    ("asin", Func1::Asin),
    ("acos", Func1::Acos),
    ("atan", Func1::Atan),
    ("sinh", Func1::Sinh),
    ("cosh", Func1::Cosh),
    ("tanh", Func1::Tanh),
    ("exp", Func1::Exp),
    ("log", Func1::Log),
];

impl<'a> Lowerer<'a> {
    pub(super) fn call(
        &mut self,
        scope: ScopeId,
        func: &ast::Ident,
        args: &[ast::Expr],
        span: Span,
    ) -> Option<Typed> {
        let name = func.name.as_str();
        if let Some(&(_, f)) = TRANSCENDENTAL.iter().find(|(n, _)| *n == name) {
            let [x] = self.args::<1>(func, args, span)?;
            let x = self.dimensionless_scalar(scope, x, name)?;
            let id = self.arena.func1(f, x);
            return Some(Typed::scalar(id, Dimension::DIMENSIONLESS));
        }
        match name {
            "sqrt" | "cbrt" => {
                let [x] = self.args::<1>(func, args, span)?;
                let t = self.numeric_scalar(scope, x)?;
                if name == "sqrt" {
                    self.square_root(&t, x.span)
                } else {
                    self.cube_root(&t, x.span)
                }
            }
            "abs" => {
                let [x] = self.args::<1>(func, args, span)?;
                let t = self.numeric_scalar(scope, x)?;
                let id = self.arena.func1(Func1::Abs, t.as_scalar()?);
                Some(Typed::scalar(id, t.dim))
            }
            "sign" => {
                let [x] = self.args::<1>(func, args, span)?;
                let t = self.numeric_scalar(scope, x)?;
                let id = self.arena.func1(Func1::Sign, t.as_scalar()?);
                Some(Typed::scalar(id, Dimension::DIMENSIONLESS))
            }
            "min" | "max" | "atan2" => {
                let [a, b] = self.args::<2>(func, args, span)?;
                let ta = self.numeric_scalar(scope, a);
                let tb = self.numeric_scalar(scope, b);
                let (ta, tb) = (ta?, tb?);
                if ta.dim != tb.dim {
                    self.error(
                        Diagnostic::new(
                            Code::UnitMismatch,
                            format!("the arguments of `{name}` have different dimensions"),
                        )
                        .primary(b.span, format!("this has dimension {}", tb.dim.describe()))
                        .secondary(a.span, format!("this has dimension {}", ta.dim.describe())),
                    );
                    return None;
                }
                let (x, y) = (ta.as_scalar()?, tb.as_scalar()?);
                let (f, dim) = match name {
                    "min" => (Func2::Min, ta.dim),
                    "max" => (Func2::Max, ta.dim),
                    _ => (Func2::Atan2, Dimension::DIMENSIONLESS),
                };
                let id = self.arena.func2(f, x, y);
                Some(Typed::scalar(id, dim))
            }
            "pos" | "vel" | "length" | "rate" if !self.mechanism.frame_geometry.is_empty() => {
                let what = self
                    .mechanism
                    .frame_geometry
                    .last()
                    .cloned()
                    .unwrap_or_default();
                self.cycle_error(
                    Diagnostic::new(
                        Code::CyclicDefinition,
                        format!("`{name}()` cannot be used in {what}"),
                    )
                    .primary(span, "this depends on the mechanism's motion")
                    .note("a frame's geometry (markers, centres of mass, joint origins, axes and orientations) is written in the frame's own axes with numbers and parameters; a position or length from the mechanism would depend on the geometry it is part of")
                    .help("write the point's coordinates in the body's frame, or use a parameter"),
                );
                None
            }
            "pos" | "vel" => {
                let [p] = self.args::<1>(func, args, span)?;
                let point = self.point_arg(scope, p, name)?;
                if name == "pos" {
                    let v = self.point_position(point)?;
                    Some(Typed::vector(v, Dimension::LENGTH))
                } else {
                    let v = self.point_velocity(point)?;
                    Some(Typed::vector(v, Dimension::LENGTH.div(Dimension::TIME)))
                }
            }
            "length" | "rate" => {
                let [e] = self.args::<1>(func, args, span)?;
                let element = self.element_arg(scope, e, name)?;
                let g = self.element_geometry(element)?;
                if name == "length" {
                    Some(Typed::scalar(g.length, Dimension::LENGTH))
                } else {
                    Some(Typed::scalar(
                        g.rate,
                        Dimension::LENGTH.div(Dimension::TIME),
                    ))
                }
            }
            "der" => {
                let [e] = self.args::<1>(func, args, span)?;
                self.der_in_expression(scope, e)
            }
            "dot" | "cross" => {
                let [a, b] = self.args::<2>(func, args, span)?;
                let ta = self.expr(scope, a);
                let tb = self.expr(scope, b);
                let (ta, tb) = (ta?, tb?);
                let (Some(x), Some(y)) = (ta.as_vector(), tb.as_vector()) else {
                    self.error(
                        Diagnostic::new(Code::TypeMismatch, format!("`{name}` takes two vectors"))
                            .primary(
                                span,
                                format!("given {} and {}", ta.shape_name(), tb.shape_name()),
                            ),
                    );
                    return None;
                };
                let dim = ta.dim.mul(tb.dim);
                if name == "dot" {
                    let id = self.dot3(&x, &y);
                    Some(Typed::scalar(id, dim))
                } else {
                    let c = [(1, 2), (2, 0), (0, 1)].map(|(i, j)| {
                        let a = self.arena.mul(x[i], y[j]);
                        let b = self.arena.mul(x[j], y[i]);
                        self.arena.sub(a, b)
                    });
                    Some(Typed::vector(c, dim))
                }
            }
            "rot" => {
                let [a, q] = self.args::<2>(func, args, span)?;
                let axis = self.expr(scope, a);
                let angle = self.dimensionless_scalar(scope, q, "rot");
                let (axis, angle) = (axis?, angle?);
                let Some(v) = axis
                    .as_vector()
                    .filter(|_| axis.dim == Dimension::DIMENSIONLESS)
                else {
                    self.error(
                        Diagnostic::new(
                            Code::TypeMismatch,
                            "`rot` takes a dimensionless axis vector and an angle",
                        )
                        .primary(
                            a.span,
                            format!(
                                "this is {} with dimension {}",
                                axis.shape_name(),
                                axis.dim.describe()
                            ),
                        ),
                    );
                    return None;
                };
                // The axis is normalized; a zero axis gives NaN, which the orientation check
                // reports as not a rotation.
                let sq = self.dot3(&v, &v);
                let n = self.arena.func1(Func1::Sqrt, sq);
                let unit = v.map(|c| self.arena.div(c, n));
                let m = self.axis_rotation(&unit, angle);
                Some(Typed::matrix(m, Dimension::DIMENSIONLESS))
            }
            "norm" => {
                let [a] = self.args::<1>(func, args, span)?;
                let t = self.expr(scope, a)?;
                let Some(v) = t.as_vector() else {
                    self.error(
                        Diagnostic::new(Code::TypeMismatch, "`norm` takes a vector")
                            .primary(a.span, format!("this is {}", t.shape_name())),
                    );
                    return None;
                };
                let sq = self.dot3(&v, &v);
                let id = self.arena.func1(Func1::Sqrt, sq);
                Some(Typed::scalar(id, t.dim))
            }
            "diag" => {
                let [a, b, c] = self.args::<3>(func, args, span)?;
                let parts = [a, b, c].map(|e| self.numeric_scalar(scope, e));
                let [ta, tb, tc] = parts;
                let (ta, tb, tc) = (ta?, tb?, tc?);
                for (t, e) in [(tb, b), (tc, c)] {
                    if t.dim != ta.dim {
                        self.error(
                            Diagnostic::new(
                                Code::UnitMismatch,
                                "the entries of `diag` have different dimensions",
                            )
                            .primary(e.span, format!("this has dimension {}", t.dim.describe()))
                            .secondary(a.span, format!("this has dimension {}", ta.dim.describe())),
                        );
                        return None;
                    }
                }
                let z = self.arena.zero();
                let (x, y, w) = (ta.as_scalar()?, tb.as_scalar()?, tc.as_scalar()?);
                Some(Typed::matrix([[x, z, z], [z, y, z], [z, z, w]], ta.dim))
            }
            _ => self.table_call(scope, func, args, span),
        }
    }

    fn args<'e, const N: usize>(
        &mut self,
        func: &ast::Ident,
        args: &'e [ast::Expr],
        span: Span,
    ) -> Option<[&'e ast::Expr; N]> {
        if args.len() != N {
            self.error(
                Diagnostic::new(
                    Code::WrongArgumentCount,
                    format!(
                        "`{}` takes {N} argument{}",
                        func.name,
                        if N == 1 { "" } else { "s" }
                    ),
                )
                .primary(span, format!("given {}", args.len())),
            );
            return None;
        }
        Some(std::array::from_fn(|i| &args[i]))
    }

    fn numeric_scalar(&mut self, scope: ScopeId, e: &ast::Expr) -> Option<Typed> {
        let t = self.expr(scope, e)?;
        if t.boolean || t.as_scalar().is_none() {
            self.error(
                Diagnostic::new(Code::TypeMismatch, "expected a number")
                    .primary(e.span, format!("this is {}", t.shape_name())),
            );
            return None;
        }
        Some(t)
    }

    fn dimensionless_scalar(
        &mut self,
        scope: ScopeId,
        e: &ast::Expr,
        func: &str,
    ) -> Option<crate::symbolic::expr::ExprId> {
        let t = self.numeric_scalar(scope, e)?;
        if t.dim != Dimension::DIMENSIONLESS {
            self.error(
                Diagnostic::new(Code::UnitMismatch, format!("`{func}` needs a dimensionless argument"))
                    .primary(e.span, format!("this has dimension {}", t.dim.describe()))
                    .help("angles are dimensionless (`30 deg`); divide other quantities by a reference value"),
            );
            return None;
        }
        t.as_scalar()
    }

    fn point_arg(
        &mut self,
        scope: ScopeId,
        e: &ast::Expr,
        func: &str,
    ) -> Option<crate::lower::expr::PointRef> {
        let ast::ExprKind::Path(path) = &e.kind else {
            self.error(
                Diagnostic::new(Code::TypeMismatch, format!("`{func}` takes a point"))
                    .primary(e.span, "expected `body.marker` or `world.marker`"),
            );
            return None;
        };
        self.point(scope, path)
    }

    fn element_arg(&mut self, scope: ScopeId, e: &ast::Expr, func: &str) -> Option<DeclId> {
        let found = match &e.kind {
            ast::ExprKind::Path(path) => match self.resolve_path(scope, path)? {
                Target::Decl(id)
                    if matches!(
                        self.flat.decl(id).item,
                        ast::Item::Spring(_) | ast::Item::Actuator(_)
                    ) =>
                {
                    Some(id)
                }
                _ => None,
            },
            _ => None,
        };
        if found.is_none() {
            self.error(
                Diagnostic::new(
                    Code::TypeMismatch,
                    format!("`{func}` takes a spring or an actuator"),
                )
                .primary(e.span, "not a two-point element"),
            );
        }
        found
    }

    fn der_in_expression(&mut self, scope: ScopeId, e: &ast::Expr) -> Option<Typed> {
        let ast::ExprKind::Path(path) = &e.kind else {
            self.error(
                Diagnostic::new(
                    Code::DerOfNonState,
                    "`der` takes the name of a joint coordinate",
                )
                .primary(e.span, "not a name"),
            );
            return None;
        };
        let target = self.resolve_path(scope, path)?;
        if let Target::Decl(id) = target
            && let Some(&k) = self.mechanism.coord_index.get(&id)
        {
            let dim = self.mechanism.coord_dims[k as usize].div(Dimension::TIME);
            let v = self.arena.var(Var::Rate(k));
            return Some(Typed::scalar(v, dim));
        }
        let mut d = Diagnostic::new(
            Code::DerOfNonState,
            format!(
                "`der({})` in an expression needs a joint coordinate",
                path.dotted()
            ),
        )
        .primary(e.span, "not a joint coordinate");
        if let Target::Decl(id) = target
            && matches!(self.flat.decl(id).item, ast::Item::State(_))
        {
            d = d.help("a state's rate is its equation's right-hand side: bind it with `let` and use that name");
        }
        if let Target::Decl(id) = target
            && matches!(self.flat.decl(id).item, ast::Item::Node(_))
        {
            d = d.note("a node's pressure rate is generated from the flows into and out of it");
        }
        self.error(d);
        None
    }

    fn table_call(
        &mut self,
        scope: ScopeId,
        func: &ast::Ident,
        args: &[ast::Expr],
        span: Span,
    ) -> Option<Typed> {
        let path = ast::Path {
            segments: vec![func.clone()],
            span: func.span,
        };
        use crate::lower::scope::Entity;
        // A table declared here, or a `table` parameter, which names a table elsewhere.
        let (is_table, via_param) = match self.flat.scope(scope).names.get(&func.name) {
            Some((Entity::Decl(id), _)) => (
                matches!(self.flat.decl(*id).item, ast::Item::Table(_)),
                None,
            ),
            Some((Entity::Alias { param, .. }, _)) => (
                matches!(param.kind, ast::ComponentParamKind::Table { .. }),
                Some(*param),
            ),
            // A parameter left without an argument is already reported.
            Some((Entity::Missing, _)) => return None,
            _ => (false, None),
        };
        if !is_table {
            let mut candidates: Vec<String> = crate::lexicon::function_names()
                .map(str::to_owned)
                .collect();
            let mut names: Vec<String> = self.flat.scope(scope).names.keys().cloned().collect();
            names.sort_unstable();
            candidates.extend(names);
            let mut d = Diagnostic::new(
                Code::UnknownFunction,
                format!("unknown function `{}`", func.name),
            )
            .primary(func.span, "not a built-in function or a table");
            if let Some(s) = crate::diag::suggest::did_you_mean(
                &func.name,
                candidates.iter().map(String::as_str),
            ) {
                d = d.help(format!("did you mean `{s}`?"));
            }
            self.error(d);
            return None;
        }
        let Some(Target::Decl(id)) = self.resolve_path(scope, &path) else {
            return None;
        };
        let [x] = self.args::<1>(func, args, span)?;
        let info = self.table(id)?;
        let t = self.numeric_scalar(scope, x)?;
        if t.dim != info.x_dim {
            // Through a parameter, the declaration the component's writer sees is the parameter.
            let (table_span, label) = match via_param {
                Some(param) => (param.span, "the table's argument has dimension"),
                None => (self.decl_span(id), "the table's `x` has dimension"),
            };
            self.error(
                Diagnostic::new(
                    Code::UnitMismatch,
                    format!("table `{}` is called with the wrong dimension", func.name),
                )
                .primary(x.span, format!("this has dimension {}", t.dim.describe()))
                .secondary(table_span, format!("{label} {}", info.x_dim.describe())),
            );
            return None;
        }
        let id = self.arena.table(info.id, t.as_scalar()?);
        Some(Typed::scalar(id, info.y_dim))
    }

    /// Check a table declaration and add its data to the arena (once).
    pub(super) fn table(&mut self, id: DeclId) -> Option<TableInfo> {
        self.memoized(
            |l| &mut l.values.table_slots,
            id,
            |l| {
                Diagnostic::new(
                    Code::CyclicDefinition,
                    format!("table `{}` depends on itself", l.qualified_name(id)),
                )
                .primary(l.decl_span(id), "its data points call this table")
            },
            |l| l.lower_table(id),
        )
    }

    fn lower_table(&mut self, id: DeclId) -> Option<TableInfo> {
        let decl = self.flat.decl(id);
        let ast::Item::Table(t) = decl.item else {
            return None;
        };
        let mut columns = [None, None];
        for prop in &t.props {
            let slot = match prop.name.name.as_str() {
                "x" => 0,
                "y" => 1,
                other => {
                    self.unknown_property(&prop.name, other, &["x", "y"], "a table");
                    continue;
                }
            };
            columns[slot] = Some(prop);
        }
        let (Some(xp), Some(yp)) = (columns[0], columns[1]) else {
            self.error(
                Diagnostic::new(
                    Code::MissingProperty,
                    format!("table `{}` needs both `x` and `y`", t.name.name),
                )
                .primary(t.name.span, "e.g. `x = [0, 1000] rpm; y = [0, 400] N*m;`"),
            );
            return None;
        };
        let (xs, x_dim) = self.table_column(decl.scope, xp)?;
        let (ys, y_dim) = self.table_column(decl.scope, yp)?;
        if xs.len() != ys.len() || xs.len() < 2 {
            self.error(
                Diagnostic::new(
                    Code::InvalidTable,
                    format!(
                        "table `{}` needs two equally long columns of at least two points",
                        t.name.name
                    ),
                )
                .primary(xp.value.span, format!("{} points", xs.len()))
                .secondary(yp.value.span, format!("{} points", ys.len())),
            );
            return None;
        }
        for (column, values, prop) in [("x", &xs, xp), ("y", &ys, yp)] {
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                self.error(
                    Diagnostic::new(
                        Code::NonFiniteValue,
                        format!(
                            "point {} of the `{column}` column of table `{}` is {}",
                            i + 1,
                            t.name.name,
                            values[i]
                        ),
                    )
                    .primary(prop.value.span, "every point must be a finite number"),
                );
                return None;
            }
        }
        // Interpolation divides by the spacing of neighbouring points, which must be finite.
        if let Some(i) = (1..xs.len()).find(|&i| !(xs[i] - xs[i - 1]).is_finite()) {
            self.error(
                Diagnostic::new(
                    Code::InvalidTable,
                    format!(
                        "points {i} and {} of the `x` column of table `{}` are too far apart",
                        i + 1,
                        t.name.name
                    ),
                )
                .primary(xp.value.span, "their difference is not a finite number"),
            );
            return None;
        }
        if let Some(i) = (1..xs.len())
            .find(|&i| xs[i].partial_cmp(&xs[i - 1]) != Some(std::cmp::Ordering::Greater))
        {
            self.error(
                Diagnostic::new(
                    Code::InvalidTable,
                    format!(
                        "the `x` column of table `{}` is not strictly increasing",
                        t.name.name
                    ),
                )
                .primary(
                    xp.value.span,
                    format!("point {} is not greater than point {}", i + 1, i),
                ),
            );
            return None;
        }
        let method = match t.method {
            ast::TableMethod::Linear => TableMethod::Linear,
            ast::TableMethod::Cubic => TableMethod::Cubic,
        };
        let table_id = self.arena.add_table(TableData::new(xs, ys, method));
        Some(TableInfo {
            id: table_id,
            x_dim,
            y_dim,
        })
    }

    /// A table column: a list of constants, optionally with one unit for the whole list.
    fn table_column(
        &mut self,
        scope: ScopeId,
        prop: &ast::Property,
    ) -> Option<(Vec<f64>, Dimension)> {
        self.constant_list(scope, &prop.value, ConstantList::TABLE_COLUMN)
    }

    /// A list of constants `[a, b, ...] unit` (each entry may carry its own unit instead),
    /// with its dimension.
    pub(super) fn constant_list(
        &mut self,
        scope: ScopeId,
        list: &ast::Expr,
        kind: ConstantList,
    ) -> Option<(Vec<f64>, Dimension)> {
        let ast::ExprKind::Vector { elements, unit } = &list.kind else {
            self.error(
                Diagnostic::new(
                    kind.code,
                    format!("{} is a list `[a, b, ...] unit`", kind.list),
                )
                .primary(list.span, "not a list"),
            );
            return None;
        };
        let (scale, unit_dim) = match unit {
            Some(u) => self.unit(u)?,
            None => (1.0, Dimension::DIMENSIONLESS),
        };
        let mut values = Vec::with_capacity(elements.len());
        let mut dim: Option<Dimension> = None;
        for e in elements {
            let t = self.numeric_scalar(scope, e)?;
            if t.as_scalar()
                .is_some_and(|id| self.frozen_random(id, e.span, kind.entry))
            {
                return None;
            }
            let Some(v) = t
                .as_scalar()
                .and_then(|id| self.folded_value(id, e.span, ir::FoldSlot::Fixed))
            else {
                self.error(
                    Diagnostic::new(
                        Code::InitialNotConstant,
                        format!("{} must be known before the run", kind.entries),
                    )
                    .primary(e.span, "depends on a coordinate, state or time"),
                );
                return None;
            };
            let is_zero = v == 0.0;
            match dim {
                _ if is_zero => {}
                None => dim = Some(t.dim),
                Some(d) if d != t.dim => {
                    self.error(
                        Diagnostic::new(
                            Code::UnitMismatch,
                            format!("{} have different dimensions", kind.entries),
                        )
                        .primary(e.span, format!("this has dimension {}", t.dim.describe())),
                    );
                    return None;
                }
                Some(_) => {}
            }
            values.push(v * scale);
        }
        let inner = dim.unwrap_or(Dimension::DIMENSIONLESS);
        if unit.is_some() && inner != Dimension::DIMENSIONLESS {
            self.error(
                Diagnostic::new(
                    Code::UnitMismatch,
                    format!("{} with a unit must have plain numbers inside", kind.list),
                )
                .primary(
                    list.span,
                    "points carry their own units and the column has one too",
                ),
            );
            return None;
        }
        let _ = Value::Scalar;
        Some((values, inner.mul(unit_dim)))
    }
}

/// What a list of constants is, for its messages.
#[derive(Clone, Copy)]
pub(super) struct ConstantList {
    pub code: Code,
    /// "a table column"
    pub list: &'static str,
    /// "table points"
    pub entries: &'static str,
    /// "a table point"
    pub entry: &'static str,
}

impl ConstantList {
    pub const TABLE_COLUMN: ConstantList = ConstantList {
        code: Code::InvalidTable,
        list: "a table column",
        entries: "table points",
        entry: "a table point",
    };
    pub const SETTING: ConstantList = ConstantList {
        code: Code::InvalidSetting,
        list: "this setting",
        entries: "the list's entries",
        entry: "a list entry",
    };
    pub const DISTRIBUTION: ConstantList = ConstantList {
        code: Code::InvalidDistribution,
        list: "a distribution's list",
        entries: "its entries",
        entry: "a distribution's list",
    };
}
