//! Discrete values: enumerations, `discrete` variables, `true`/`false`, comparisons of enum
//! values, and `match`.
//!
//! A discrete variable is an input of the generated code placed after the parameters
//! (`Var::Param(n_params + index)`), so expressions that depend only on parameters and modes
//! are computed once per segment of the time diagram. An enum value is its variant's index;
//! a truth value is 0 or 1; an integer is itself.

use emtm_runtime::model::hybrid::DiscreteKind;

use crate::ast;
use crate::diag::{Code, Diagnostic, Span};
use crate::lower::scope::{DeclId, ScopeId};
use crate::lower::value::{Typed, Value};
use crate::lower::{Lowerer, ir};
use crate::symbolic::expr::{CmpOp, ExprId, Var};
use crate::units::Dimension;

/// The type of a discrete variable, resolved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum DiscreteType {
    Enum(u32),
    Int,
    Bool,
}

impl<'a> Lowerer<'a> {
    fn enum_name(&self, enumeration: u32) -> &str {
        &self.enums[enumeration as usize].name.name
    }

    /// The enumeration named `name`.
    pub(super) fn enum_by_name(&self, name: &str) -> Option<u32> {
        self.enums
            .iter()
            .position(|e| e.name.name == name)
            .map(|i| i as u32)
    }

    /// Variant `name` of `enumeration` as a constant.
    fn variant_value(&mut self, enumeration: u32, name: &str) -> Option<Typed> {
        let index = self.enums[enumeration as usize]
            .variants
            .iter()
            .position(|v| v.name == name)?;
        let id = self.arena.constant(index as f64);
        Some(Typed::variant(id, enumeration))
    }

    /// `Valve.extend`, or `extend` where a `Valve` is expected; `None` without a diagnostic
    /// when `name` is no variant there.
    pub(super) fn contextual_variant(&mut self, name: &str) -> Option<Typed> {
        let enumeration = self.expected_enum?;
        self.variant_value(enumeration, name)
    }

    /// `Enum.variant` as a path; reports an unknown variant.
    pub(super) fn qualified_variant(
        &mut self,
        enumeration: u32,
        variant: &ast::Ident,
    ) -> Option<Typed> {
        if let Some(value) = self.variant_value(enumeration, &variant.name) {
            return Some(value);
        }
        self.unknown_variant(enumeration, variant);
        None
    }

    pub(super) fn unknown_variant(&mut self, enumeration: u32, variant: &ast::Ident) {
        let decl = self.enums[enumeration as usize];
        let names: Vec<&str> = decl.variants.iter().map(|v| v.name.as_str()).collect();
        let mut d = Diagnostic::new(
            Code::UnknownVariant,
            format!(
                "enum `{}` has no variant `{}`",
                decl.name.name, variant.name
            ),
        )
        .primary(variant.span, "not a variant of this enum")
        .secondary(decl.name.span, "enum defined here")
        .note(format!("its variants: {}", names.join(", ")));
        if let Some(s) = crate::diag::suggest::did_you_mean(&variant.name, names.iter().copied()) {
            d = d.help(format!("did you mean `{s}`?"));
        }
        self.error(d);
    }

    /// A note for an unknown name that is a variant of some enum, written where no value of
    /// that enum is expected.
    pub(super) fn variant_elsewhere_note(&self, name: &str) -> Option<String> {
        let owner = self
            .enums
            .iter()
            .find(|e| e.variants.iter().any(|v| v.name == name))?;
        Some(format!(
            "`{name}` is a variant of enum `{0}`: compare a `{0}` value with it, or write \
             `{0}.{name}`",
            owner.name.name
        ))
    }

    /// Lower `expr` where a value of `enumeration` is expected, so its variants may be named
    /// bare.
    pub(super) fn expr_expecting(
        &mut self,
        scope: ScopeId,
        expr: &ast::Expr,
        enumeration: Option<u32>,
    ) -> Option<Typed> {
        let saved = std::mem::replace(&mut self.expected_enum, enumeration);
        let typed = self.expr(scope, expr);
        self.expected_enum = saved;
        typed
    }

    /// The type named in `discrete name: TYPE = ...`.
    pub(super) fn discrete_type(&mut self, ty: &ast::Ident) -> Option<DiscreteType> {
        match ty.name.as_str() {
            "int" => return Some(DiscreteType::Int),
            "bool" => return Some(DiscreteType::Bool),
            _ => {}
        }
        if let Some(e) = self.enum_by_name(&ty.name) {
            return Some(DiscreteType::Enum(e));
        }
        let mut names: Vec<&str> = vec!["bool", "int"];
        names.extend(self.enums.iter().map(|e| e.name.name.as_str()));
        let mut d = Diagnostic::new(Code::UnknownType, format!("unknown type `{}`", ty.name))
            .primary(ty.span, "not `int`, `bool` or an enum");
        if let Some(s) = crate::diag::suggest::did_you_mean(&ty.name, names.iter().copied()) {
            d = d.help(format!("did you mean `{s}`?"));
        } else {
            d = d.help(format!(
                "declare it at the top of a file (`enum {} {{ ... }}`), or use `int` or `bool`",
                ty.name
            ));
        }
        self.error(d);
        None
    }

    /// The value of a `discrete` declaration inside expressions.
    pub(super) fn discrete_value(&mut self, id: DeclId, decl: &ast::Discrete) -> Option<Typed> {
        let ty = self.discrete_type(&decl.ty)?;
        let index = self.values.params.len() as u32 + self.states.discrete_index[&id];
        let var = self.arena.var(Var::Param(index));
        Some(match ty {
            DiscreteType::Enum(e) => Typed::variant(var, e),
            DiscreteType::Int => Typed::scalar(var, Dimension::DIMENSIONLESS),
            DiscreteType::Bool => Typed::boolean(var),
        })
    }

    /// Check a value for a discrete variable of type `ty` (an initial value or an assigned
    /// one); `what` names it in messages.
    pub(super) fn check_discrete_value(
        &mut self,
        ty: DiscreteType,
        typed: &Typed,
        span: Span,
        what: &str,
    ) -> Option<ExprId> {
        let expected = match ty {
            DiscreteType::Enum(e) => format!("a `{}` variant", self.enum_name(e)),
            DiscreteType::Int => "an integer".to_string(),
            DiscreteType::Bool => "`true` or `false`".to_string(),
        };
        let fits = match ty {
            DiscreteType::Enum(e) => typed.enumeration == Some(e),
            DiscreteType::Int => {
                !typed.boolean
                    && typed.enumeration.is_none()
                    && typed.dim == Dimension::DIMENSIONLESS
                    && typed.as_scalar().is_some()
            }
            DiscreteType::Bool => typed.boolean,
        };
        if !fits {
            let found = match typed.enumeration {
                Some(e) => format!("a `{}` value", self.enum_name(e)),
                None if typed.boolean => "a truth value".to_string(),
                None => format!(
                    "{} with dimension {}",
                    typed.shape_name(),
                    typed.dim.describe()
                ),
            };
            self.error(
                Diagnostic::new(Code::TypeMismatch, format!("{what} must be {expected}"))
                    .primary(span, format!("this is {found}")),
            );
            return None;
        }
        typed.as_scalar()
    }

    /// Lower every `discrete` declaration: types and constant initial values. Runs before
    /// anything else is lowered, since compile-time checks evaluate expressions with the
    /// initial modes.
    pub(super) fn discretes(&mut self, decls: &[DeclId]) -> Option<Vec<ir::Discrete>> {
        let mut ok = true;
        for &id in decls {
            let decl = self.flat.decl(id);
            let ast::Item::Discrete(discrete) = decl.item else {
                continue;
            };
            let Some(lowered) = self.discrete_decl(id, decl.scope, discrete) else {
                ok = false;
                continue;
            };
            let index = self.values.params.len() + self.states.discrete_index[&id] as usize;
            self.values.param_values[index] = lowered.initial;
            self.states.discretes[self.states.discrete_index[&id] as usize] = Some(lowered);
        }
        if !ok {
            return None;
        }
        self.states.discretes.iter().cloned().collect()
    }

    fn discrete_decl(
        &mut self,
        id: DeclId,
        scope: ScopeId,
        discrete: &ast::Discrete,
    ) -> Option<ir::Discrete> {
        let ty = self.discrete_type(&discrete.ty)?;
        let expected = match ty {
            DiscreteType::Enum(e) => Some(e),
            DiscreteType::Int | DiscreteType::Bool => None,
        };
        let typed = self.expr_expecting(scope, &discrete.initial, expected)?;
        let value = self.check_discrete_value(
            ty,
            &typed,
            discrete.initial.span,
            "the initial value of a discrete variable",
        )?;
        let Some(initial) = self.arena.as_const(value) else {
            self.error(
                Diagnostic::new(
                    Code::DiscreteInitialNotConstant,
                    "the initial value of a discrete variable must be a constant",
                )
                .primary(discrete.initial.span, "this depends on other quantities")
                .help(
                    "write a literal (`1`, `true`) or a variant name; set it later with an event",
                ),
            );
            return None;
        };
        if ty == DiscreteType::Int && initial.abs() >= 9_007_199_254_740_992.0 {
            self.error(
                Diagnostic::new(Code::InvalidNumber, "an `int` this large is not exact").primary(
                    discrete.initial.span,
                    "integers are exact only below 2^53 = 9007199254740992",
                ),
            );
            return None;
        }
        if ty == DiscreteType::Int && initial.fract() != 0.0 {
            self.error(
                Diagnostic::new(Code::TypeMismatch, "an `int` must start at a whole number")
                    .primary(discrete.initial.span, format!("this is {initial}")),
            );
            return None;
        }
        let kind = match ty {
            DiscreteType::Enum(e) => {
                let decl = self.enums[e as usize];
                DiscreteKind::Enum {
                    type_name: decl.name.name.clone(),
                    variants: decl.variants.iter().map(|v| v.name.clone()).collect(),
                }
            }
            DiscreteType::Int => DiscreteKind::Int,
            DiscreteType::Bool => DiscreteKind::Bool,
        };
        Some(ir::Discrete {
            name: self.qualified_name(id),
            kind,
            initial,
            span: discrete.name.span,
        })
    }

    /// `a == b` and `a != b`: enum values compare with variants of the same enum (named bare
    /// on either side), truth values with truth values, quantities as usual.
    pub(super) fn equality(
        &mut self,
        scope: ScopeId,
        op: ast::BinOp,
        lhs: &ast::Expr,
        rhs: &ast::Expr,
    ) -> Option<Option<Typed>> {
        // A bare name that is not in scope on the left may be a variant of the right side's
        // enum: lower the right side first then.
        let lhs_unbound = match &lhs.kind {
            ast::ExprKind::Path(path) if path.segments.len() == 1 => {
                let name = &path.segments[0].name;
                !self.flat.scope(scope).names.contains_key(name)
                    && !matches!(name.as_str(), "pi" | "world")
            }
            _ => false,
        };
        let (a, b) = if lhs_unbound {
            let b = self.expr_expecting(scope, rhs, None)?;
            let a = self.expr_expecting(scope, lhs, b.enumeration)?;
            (a, b)
        } else {
            let a = self.expr_expecting(scope, lhs, None)?;
            let b = self.expr_expecting(scope, rhs, a.enumeration)?;
            (a, b)
        };
        if a.enumeration.is_none() && b.enumeration.is_none() && !(a.boolean && b.boolean) {
            // An ordinary comparison of quantities: the caller handles it.
            return Some(None);
        }
        if a.enumeration != b.enumeration || a.boolean != b.boolean {
            let describe = |this: &Self, t: &Typed| match t.enumeration {
                Some(e) => format!("a `{}` value", this.enum_name(e)),
                None => t.shape_name().to_string(),
            };
            let (found_a, found_b) = (describe(self, &a), describe(self, &b));
            self.error(
                Diagnostic::new(Code::TypeMismatch, "compared values have different types")
                    .primary(rhs.span, format!("this is {found_b}"))
                    .secondary(lhs.span, format!("this is {found_a}")),
            );
            return None;
        }
        let (x, y) = (a.as_scalar()?, b.as_scalar()?);
        let cmp = if op == ast::BinOp::Eq {
            CmpOp::Eq
        } else {
            CmpOp::Ne
        };
        let id = self.arena.cmp(cmp, x, y);
        Some(Some(Typed::boolean(id)))
    }

    /// `match value { pattern | pattern => expr, ..., _ => expr }`.
    pub(super) fn match_expr(
        &mut self,
        scope: ScopeId,
        scrutinee: &ast::Expr,
        arms: &[ast::MatchArm],
        span: Span,
    ) -> Option<Typed> {
        let matched = self.expr_expecting(scope, scrutinee, None)?;
        let Some(matched_id) = matched.as_scalar() else {
            self.error(
                Diagnostic::new(Code::TypeMismatch, "`match` needs a single value")
                    .primary(scrutinee.span, format!("this is {}", matched.shape_name())),
            );
            return None;
        };
        let ty = if let Some(e) = matched.enumeration {
            DiscreteType::Enum(e)
        } else if matched.boolean {
            DiscreteType::Bool
        } else if matched.dim == Dimension::DIMENSIONLESS {
            DiscreteType::Int
        } else {
            self.error(
                Diagnostic::new(
                    Code::TypeMismatch,
                    "`match` needs an enum value, an integer or a truth value",
                )
                .primary(
                    scrutinee.span,
                    format!("this has dimension {}", matched.dim.describe()),
                ),
            );
            return None;
        };

        // Each arm's condition and value; values are lowered even after an error so that
        // their own mistakes are reported too.
        let mut covered: Vec<f64> = Vec::new();
        let mut lowered_arms: Vec<(Option<ExprId>, Typed, Span)> = Vec::new();
        let mut wildcard: Option<Span> = None;
        let mut ok = true;
        for arm in arms {
            if let Some(wildcard_span) = wildcard {
                self.error(
                    Diagnostic::new(Code::UnreachableArm, "this arm can never be chosen")
                        .primary(arm.span, "after the `_` arm")
                        .secondary(wildcard_span, "`_` matches every remaining value"),
                );
                ok = false;
            }
            let mut condition: Option<ExprId> = None;
            let mut is_wildcard = false;
            for pattern in &arm.patterns {
                let Some(value) = self.pattern_value(ty, pattern) else {
                    match pattern {
                        ast::Pattern::Wildcard(_) => is_wildcard = true,
                        _ => ok = false,
                    }
                    continue;
                };
                if covered.contains(&value) {
                    self.error(
                        Diagnostic::new(
                            Code::UnreachableArm,
                            "this pattern is already matched by an earlier arm",
                        )
                        .primary(pattern.span(), "repeated pattern"),
                    );
                    ok = false;
                    continue;
                }
                covered.push(value);
                let constant = self.arena.constant(value);
                let test = self.arena.cmp(CmpOp::Eq, matched_id, constant);
                condition = Some(match condition {
                    Some(previous) => self.arena.or(previous, test),
                    None => test,
                });
            }
            if is_wildcard {
                if ty != DiscreteType::Int && self.missing_patterns(ty, &covered).is_empty() {
                    self.error(
                        Diagnostic::new(Code::UnreachableArm, "this arm can never be chosen")
                            .primary(arm.span, "the arms before it cover every value"),
                    );
                    ok = false;
                }
                wildcard = Some(arm.span);
                condition = None;
            }
            let Some(value) = self.expr_expecting(scope, &arm.value, None) else {
                ok = false;
                continue;
            };
            if let Some((_, first, first_span)) = lowered_arms.first() {
                let first = *first;
                let first_span = *first_span;
                if !self.same_arm_kind(&first, first_span, &value, arm.value.span) {
                    ok = false;
                    continue;
                }
            }
            lowered_arms.push((condition, value, arm.value.span));
        }
        if wildcard.is_none() {
            let missing = self.missing_patterns(ty, &covered);
            if !missing.is_empty() {
                self.error(
                    Diagnostic::new(
                        Code::NonExhaustiveMatch,
                        "`match` does not cover every value",
                    )
                    .primary(span, format!("not covered: {}", missing.join(", ")))
                    .help("add arms for them, or a final `_ => ...` arm"),
                );
                ok = false;
            }
        }
        if !ok {
            return None;
        }
        // Build the selection from the last arm backwards: the last arm (or `_`) is the
        // default of everything before it.
        let (_, last, _) = lowered_arms.pop()?;
        let mut result = last;
        while let Some((condition, value, _)) = lowered_arms.pop() {
            let Some(condition) = condition else {
                continue;
            };
            let selected = self.zip_arms(condition, value.value, result.value)?;
            result = Typed {
                value: selected,
                ..result
            };
        }
        Some(result)
    }

    fn zip_arms(&mut self, condition: ExprId, then: Value, otherwise: Value) -> Option<Value> {
        self.zip_value(then, otherwise, |arena, x, y| arena.select(condition, x, y))
    }

    fn same_arm_kind(&mut self, first: &Typed, first_span: Span, arm: &Typed, span: Span) -> bool {
        if first.enumeration != arm.enumeration {
            self.error(
                Diagnostic::new(
                    Code::TypeMismatch,
                    "the arms of `match` have different types",
                )
                .primary(span, format!("this is {}", arm.shape_name()))
                .secondary(first_span, format!("this is {}", first.shape_name())),
            );
            return false;
        }
        self.same_kind(first, first_span, arm, span, "the arms of `match`")
            .is_some()
    }

    /// The value a pattern matches (`None` for `_`, or after reporting a bad pattern).
    fn pattern_value(&mut self, ty: DiscreteType, pattern: &ast::Pattern) -> Option<f64> {
        match (ty, pattern) {
            (_, ast::Pattern::Wildcard(_)) => None,
            (
                DiscreteType::Enum(e),
                ast::Pattern::Qualified {
                    enumeration,
                    variant,
                },
            ) => {
                let Some(named) = self.enum_by_name(&enumeration.name) else {
                    self.error(
                        Diagnostic::new(
                            Code::UnknownType,
                            format!("unknown enum `{}`", enumeration.name),
                        )
                        .primary(enumeration.span, "not a declared enum"),
                    );
                    return None;
                };
                if named != e {
                    let matched = self.enum_name(e).to_string();
                    self.error(
                        Diagnostic::new(
                            Code::TypeMismatch,
                            format!("this pattern must be a variant of `{matched}`"),
                        )
                        .primary(
                            enumeration.span.to(variant.span),
                            format!("a variant of `{}`", enumeration.name),
                        ),
                    );
                    return None;
                }
                self.pattern_value(ty, &ast::Pattern::Name(variant.clone()))
            }
            (DiscreteType::Enum(e), ast::Pattern::Name(name)) => {
                let index = self.enums[e as usize]
                    .variants
                    .iter()
                    .position(|v| v.name == name.name);
                if index.is_none() {
                    self.unknown_variant(e, name);
                }
                index.map(|i| i as f64)
            }
            (DiscreteType::Int, ast::Pattern::Int { value, span }) => {
                // Integers are held as f64, which tells them apart only up to 2^53.
                if value.unsigned_abs() >= 1 << 53 {
                    self.error(
                        Diagnostic::new(
                            Code::InvalidNumber,
                            format!("`{value}` is too large for an integer pattern"),
                        )
                        .primary(
                            *span,
                            "integers are exact only below 2^53 = 9007199254740992",
                        ),
                    );
                    return None;
                }
                Some(*value as f64)
            }
            (DiscreteType::Bool, ast::Pattern::Bool { value, .. }) => {
                Some(if *value { 1.0 } else { 0.0 })
            }
            (ty, pattern) => {
                let expected = match ty {
                    DiscreteType::Enum(e) => format!("a variant of `{}`", self.enum_name(e)),
                    DiscreteType::Int => "an integer".to_string(),
                    DiscreteType::Bool => "`true` or `false`".to_string(),
                };
                self.error(
                    Diagnostic::new(
                        Code::TypeMismatch,
                        format!("this pattern must be {expected}"),
                    )
                    .primary(pattern.span(), "does not fit the matched value"),
                );
                None
            }
        }
    }

    fn missing_patterns(&self, ty: DiscreteType, covered: &[f64]) -> Vec<String> {
        match ty {
            DiscreteType::Enum(e) => self.enums[e as usize]
                .variants
                .iter()
                .enumerate()
                .filter(|(i, _)| !covered.contains(&(*i as f64)))
                .map(|(_, v)| format!("`{}`", v.name))
                .collect(),
            DiscreteType::Bool => [(0.0, "`false`"), (1.0, "`true`")]
                .iter()
                .filter(|(value, _)| !covered.contains(value))
                .map(|(_, name)| name.to_string())
                .collect(),
            DiscreteType::Int => vec!["the other integers".to_string()],
        }
    }
}
