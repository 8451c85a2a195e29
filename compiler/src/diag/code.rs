//! The diagnostic codes: one enum, and a table giving each code's text, severity and meaning.
//!
//! Codes are part of the interface (scripts and editors match on them, `spec/diagnostics.md`
//! documents them), so they are a closed set: a new diagnostic first gets a row here, and a
//! test checks that the page lists exactly these codes with the same severities.

use super::Severity;

/// Every diagnostic code the compiler can report.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Code {
    SyntaxError,
    InvalidNumber,
    UnknownUnit,
    InvalidUnit,
    NoModel,
    AmbiguousModel,
    UnknownModel,
    UnknownLibrary,
    UnreadableImport,
    DuplicateDefinition,
    ReservedName,
    MisplacedItem,
    UnknownName,
    UnknownFunction,
    WrongArgumentCount,
    NotAValue,
    TypeMismatch,
    UnitMismatch,
    CyclicDefinition,
    NonFiniteValue,
    ParamNotConstant,
    InitialNotConstant,
    DerOfNonState,
    MissingEquation,
    DuplicateEquation,
    InvalidSetting,
    UnconnectedBody,
    JointCycle,
    ClosedLoop,
    MissingProperty,
    UnknownProperty,
    ConflictingProperties,
    MissingInitial,
    ZeroAxis,
    MovingGeometry,
    InvalidOrientation,
    NonPositiveMass,
    InvalidInertia,
    SingularMassMatrix,
    IllConditionedMassMatrix,
    ModelTooLarge,
    InvalidTable,
    InvalidNode,
    UnknownType,
    EmptyEnum,
    UnknownVariant,
    DiscreteInitialNotConstant,
    NonExhaustiveMatch,
    UnreachableArm,
    EventTimeNotConstant,
    UnknownEvent,
    SeveralCrossings,
    EventConditionNotCrossing,
    EventConditionUnits,
    EventNeverFires,
    InvalidHysteresis,
    AssignContinuous,
    ReinitDiscrete,
    ReinitTarget,
    MissingValue,
    UnknownDistribution,
    InvalidDistribution,
    RandomNotAllowed,
    InvalidCorrelation,
    InvalidSummary,
    InvalidBins,
    UnknownComponent,
    UnknownArgument,
    MissingArgument,
    RecursiveComponent,
    TooManyInstances,
    UnknownParameter,
    ParameterNotSettable,
    InternalError,
    CorrelationIgnored,
}

/// One code's row: its kebab-case text, its severity, and what it means in one line.
#[derive(Clone, Copy, Debug)]
pub struct CodeInfo {
    pub code: Code,
    pub text: &'static str,
    pub severity: Severity,
    pub meaning: &'static str,
}

impl Code {
    /// Every code, in the order of `spec/diagnostics.md`.
    pub const ALL: &'static [CodeInfo] = &[
        CodeInfo {
            code: Code::SyntaxError,
            text: "syntax-error",
            severity: Severity::Error,
            meaning: "The text does not follow the grammar",
        },
        CodeInfo {
            code: Code::InvalidNumber,
            text: "invalid-number",
            severity: Severity::Error,
            meaning: "A numeric literal does not fit a 64-bit float",
        },
        CodeInfo {
            code: Code::UnknownUnit,
            text: "unknown-unit",
            severity: Severity::Error,
            meaning: "A unit symbol is not in the catalogue (`spec/units.md`)",
        },
        CodeInfo {
            code: Code::InvalidUnit,
            text: "invalid-unit",
            severity: Severity::Error,
            meaning: "A unit or a dimension is out of range",
        },
        CodeInfo {
            code: Code::NoModel,
            text: "no-model",
            severity: Severity::Error,
            meaning: "The file declares no `model` (only components or nothing)",
        },
        CodeInfo {
            code: Code::AmbiguousModel,
            text: "ambiguous-model",
            severity: Severity::Error,
            meaning: "The file declares several models and none was chosen",
        },
        CodeInfo {
            code: Code::UnknownModel,
            text: "unknown-model",
            severity: Severity::Error,
            meaning: "`--model NAME` names no model in the file",
        },
        CodeInfo {
            code: Code::UnknownLibrary,
            text: "unknown-library",
            severity: Severity::Error,
            meaning: "`use std.x;` names no standard library",
        },
        CodeInfo {
            code: Code::UnreadableImport,
            text: "unreadable-import",
            severity: Severity::Error,
            meaning: "`use \"file.emtm\";` could not be read",
        },
        CodeInfo {
            code: Code::DuplicateDefinition,
            text: "duplicate-definition",
            severity: Severity::Error,
            meaning: "A name is defined twice in one scope",
        },
        CodeInfo {
            code: Code::ReservedName,
            text: "reserved-name",
            severity: Severity::Error,
            meaning: "A declaration takes a reserved or built-in name",
        },
        CodeInfo {
            code: Code::MisplacedItem,
            text: "misplaced-item",
            severity: Severity::Error,
            meaning: "An item that only a model may hold (`gravity`) appears in a component",
        },
        CodeInfo {
            code: Code::UnknownName,
            text: "unknown-name",
            severity: Severity::Error,
            meaning: "A name is not defined in scope (with a did-you-mean when one is close)",
        },
        CodeInfo {
            code: Code::UnknownFunction,
            text: "unknown-function",
            severity: Severity::Error,
            meaning: "A call names neither a built-in function nor a table",
        },
        CodeInfo {
            code: Code::WrongArgumentCount,
            text: "wrong-argument-count",
            severity: Severity::Error,
            meaning: "A built-in function is called with the wrong number of arguments",
        },
        CodeInfo {
            code: Code::NotAValue,
            text: "not-a-value",
            severity: Severity::Error,
            meaning: "Something that is not a number or vector is used as one",
        },
        CodeInfo {
            code: Code::TypeMismatch,
            text: "type-mismatch",
            severity: Severity::Error,
            meaning: "A value has the wrong shape or kind: a scalar for a vector, a truth value for a number, a wrong argument kind",
        },
        CodeInfo {
            code: Code::UnitMismatch,
            text: "unit-mismatch",
            severity: Severity::Error,
            meaning: "Physical dimensions do not agree",
        },
        CodeInfo {
            code: Code::CyclicDefinition,
            text: "cyclic-definition",
            severity: Severity::Error,
            meaning: "A definition depends on itself",
        },
        CodeInfo {
            code: Code::NonFiniteValue,
            text: "non-finite-value",
            severity: Severity::Error,
            meaning: "A parameter evaluates to infinity or NaN",
        },
        CodeInfo {
            code: Code::ParamNotConstant,
            text: "param-not-constant",
            severity: Severity::Error,
            meaning: "A parameter's value depends on a state, coordinate or time",
        },
        CodeInfo {
            code: Code::InitialNotConstant,
            text: "initial-not-constant",
            severity: Severity::Error,
            meaning: "An initial value, a mass or a table point changes during the run",
        },
        CodeInfo {
            code: Code::DerOfNonState,
            text: "der-of-non-state",
            severity: Severity::Error,
            meaning: "`der(name) = ...` for a name that is not a state, or `der(name)` in an expression for something that is not a joint coordinate",
        },
        CodeInfo {
            code: Code::MissingEquation,
            text: "missing-equation",
            severity: Severity::Error,
            meaning: "A state has no `der(x) = ...`",
        },
        CodeInfo {
            code: Code::DuplicateEquation,
            text: "duplicate-equation",
            severity: Severity::Error,
            meaning: "A state has two `der(x) = ...`",
        },
        CodeInfo {
            code: Code::InvalidSetting,
            text: "invalid-setting",
            severity: Severity::Error,
            meaning: "A `simulation` setting is not a positive constant",
        },
        CodeInfo {
            code: Code::UnconnectedBody,
            text: "unconnected-body",
            severity: Severity::Error,
            meaning: "A body is the child of no joint, so it has no path to `world`",
        },
        CodeInfo {
            code: Code::JointCycle,
            text: "joint-cycle",
            severity: Severity::Error,
            meaning: "Joints form a cycle that does not reach `world`",
        },
        CodeInfo {
            code: Code::ClosedLoop,
            text: "closed-loop",
            severity: Severity::Error,
            meaning: "A body is the child of two joints (a closed kinematic loop)",
        },
        CodeInfo {
            code: Code::MissingProperty,
            text: "missing-property",
            severity: Severity::Error,
            meaning: "A required property is absent",
        },
        CodeInfo {
            code: Code::UnknownProperty,
            text: "unknown-property",
            severity: Severity::Error,
            meaning: "A block has a property it does not know (with the list of known ones and a did-you-mean)",
        },
        CodeInfo {
            code: Code::ConflictingProperties,
            text: "conflicting-properties",
            severity: Severity::Error,
            meaning: "Properties that exclude each other are given together",
        },
        CodeInfo {
            code: Code::MissingInitial,
            text: "missing-initial",
            severity: Severity::Error,
            meaning: "A joint coordinate has no `init`",
        },
        CodeInfo {
            code: Code::ZeroAxis,
            text: "zero-axis",
            severity: Severity::Error,
            meaning: "A joint axis is the zero vector",
        },
        CodeInfo {
            code: Code::MovingGeometry,
            text: "moving-geometry",
            severity: Severity::Error,
            meaning: "Geometry that must be fixed depends on time, a state or a coordinate",
        },
        CodeInfo {
            code: Code::InvalidOrientation,
            text: "invalid-orientation",
            severity: Severity::Error,
            meaning: "A joint's `orientation` is not a proper rotation",
        },
        CodeInfo {
            code: Code::NonPositiveMass,
            text: "non-positive-mass",
            severity: Severity::Error,
            meaning: "A mass is zero, negative, or too small to compute with",
        },
        CodeInfo {
            code: Code::InvalidInertia,
            text: "invalid-inertia",
            severity: Severity::Error,
            meaning: "An inertia tensor is not symmetric positive (semi-)definite or breaks the triangle inequality",
        },
        CodeInfo {
            code: Code::SingularMassMatrix,
            text: "singular-mass-matrix",
            severity: Severity::Error,
            meaning: "Some coordinate moves no mass or inertia at the initial state",
        },
        CodeInfo {
            code: Code::IllConditionedMassMatrix,
            text: "ill-conditioned-mass-matrix",
            severity: Severity::Warning,
            meaning: "The mass matrix is regular at the initial state but its condition number exceeds 1e12",
        },
        CodeInfo {
            code: Code::ModelTooLarge,
            text: "model-too-large",
            severity: Severity::Error,
            meaning: "The mechanism couples more than 100 000 entries of the mass matrix",
        },
        CodeInfo {
            code: Code::InvalidTable,
            text: "invalid-table",
            severity: Severity::Error,
            meaning: "A table's columns are not lists of equal length, two or more points, `x` increasing",
        },
        CodeInfo {
            code: Code::InvalidNode,
            text: "invalid-node",
            severity: Severity::Error,
            meaning: "A hydraulic node or flow is ill-formed",
        },
        CodeInfo {
            code: Code::UnknownType,
            text: "unknown-type",
            severity: Severity::Error,
            meaning: "A `discrete` variable's type is not `int`, `bool` or a declared enum",
        },
        CodeInfo {
            code: Code::EmptyEnum,
            text: "empty-enum",
            severity: Severity::Error,
            meaning: "An `enum` lists no variants",
        },
        CodeInfo {
            code: Code::UnknownVariant,
            text: "unknown-variant",
            severity: Severity::Error,
            meaning: "A name is compared with, assigned to, or matched against an enum value but is none of its variants",
        },
        CodeInfo {
            code: Code::DiscreteInitialNotConstant,
            text: "discrete-initial-not-constant",
            severity: Severity::Error,
            meaning: "A discrete variable starts at something other than a literal or a variant",
        },
        CodeInfo {
            code: Code::NonExhaustiveMatch,
            text: "non-exhaustive-match",
            severity: Severity::Error,
            meaning: "A `match` leaves values of its enum or truth value without an arm, or matches integers without `_`",
        },
        CodeInfo {
            code: Code::UnreachableArm,
            text: "unreachable-arm",
            severity: Severity::Error,
            meaning: "A `match` arm comes after `_`, or repeats a pattern",
        },
        CodeInfo {
            code: Code::EventTimeNotConstant,
            text: "event-time-not-constant",
            severity: Severity::Error,
            meaning: "An `at` time depends on something that changes during the run (a state, `time`, a discrete variable)",
        },
        CodeInfo {
            code: Code::UnknownEvent,
            text: "unknown-event",
            severity: Severity::Error,
            meaning: "`after NAME` names no event of the same timeline scope",
        },
        CodeInfo {
            code: Code::SeveralCrossings,
            text: "several-crossings",
            severity: Severity::Error,
            meaning: "A `when` condition joins two comparisons that both change continuously",
        },
        CodeInfo {
            code: Code::EventConditionNotCrossing,
            text: "event-condition-not-crossing",
            severity: Severity::Error,
            meaning: "A continuous part of a `when` condition is not an inequality or `crosses`",
        },
        CodeInfo {
            code: Code::EventConditionUnits,
            text: "event-condition-units",
            severity: Severity::Error,
            meaning: "The sides of a crossing differ in dimension or are not scalars",
        },
        CodeInfo {
            code: Code::EventNeverFires,
            text: "event-never-fires",
            severity: Severity::Error,
            meaning: "A `when` condition involves only constants and parameters, so it cannot change during a run",
        },
        CodeInfo {
            code: Code::InvalidHysteresis,
            text: "invalid-hysteresis",
            severity: Severity::Error,
            meaning: "A hysteresis band is negative, not constant within a segment, or has no crossing to apply to",
        },
        CodeInfo {
            code: Code::AssignContinuous,
            text: "assign-continuous",
            severity: Severity::Error,
            meaning: "An event assigns something that is not a discrete variable",
        },
        CodeInfo {
            code: Code::ReinitDiscrete,
            text: "reinit-discrete",
            severity: Severity::Error,
            meaning: "`reinit` names a discrete variable",
        },
        CodeInfo {
            code: Code::ReinitTarget,
            text: "reinit-target",
            severity: Severity::Error,
            meaning: "`reinit` names something that is not a state, coordinate or joint rate",
        },
        CodeInfo {
            code: Code::MissingValue,
            text: "missing-value",
            severity: Severity::Error,
            meaning: "A `param` has neither a value nor a distribution",
        },
        CodeInfo {
            code: Code::UnknownDistribution,
            text: "unknown-distribution",
            severity: Severity::Error,
            meaning: "The law after `~` is not one emtm knows, or not a call (with the list of laws and a did-you-mean)",
        },
        CodeInfo {
            code: Code::InvalidDistribution,
            text: "invalid-distribution",
            severity: Severity::Error,
            meaning: "A law's arguments break its conditions",
        },
        CodeInfo {
            code: Code::RandomNotAllowed,
            text: "random-not-allowed",
            severity: Severity::Error,
            meaning: "A value fixed before the run depends on a random parameter",
        },
        CodeInfo {
            code: Code::InvalidCorrelation,
            text: "invalid-correlation",
            severity: Severity::Error,
            meaning: "A `correlation` is ill-formed or the correlations are not positive definite",
        },
        CodeInfo {
            code: Code::InvalidSummary,
            text: "invalid-summary",
            severity: Severity::Error,
            meaning: "A `summary` value is not one of the reductions",
        },
        CodeInfo {
            code: Code::InvalidBins,
            text: "invalid-bins",
            severity: Severity::Error,
            meaning: "Classes are not valid `bins(lo, hi, count)`",
        },
        CodeInfo {
            code: Code::UnknownComponent,
            text: "unknown-component",
            severity: Severity::Error,
            meaning: "`instance i: Name(...)` names no component in scope",
        },
        CodeInfo {
            code: Code::UnknownArgument,
            text: "unknown-argument",
            severity: Severity::Error,
            meaning: "An instance passes an argument the component does not declare",
        },
        CodeInfo {
            code: Code::MissingArgument,
            text: "missing-argument",
            severity: Severity::Error,
            meaning: "An instance omits a component parameter that has no default",
        },
        CodeInfo {
            code: Code::RecursiveComponent,
            text: "recursive-component",
            severity: Severity::Error,
            meaning: "A component contains an instance of itself, directly or through other components (reported where the cycle closes)",
        },
        CodeInfo {
            code: Code::TooManyInstances,
            text: "too-many-instances",
            severity: Severity::Error,
            meaning: "Components nest deeper than 32 levels or a model expands to more than 20000 instances",
        },
        CodeInfo {
            code: Code::UnknownParameter,
            text: "unknown-parameter",
            severity: Severity::Error,
            meaning: "A parameter override (`--set name=value`) names no parameter of the model (with a did-you-mean)",
        },
        CodeInfo {
            code: Code::ParameterNotSettable,
            text: "parameter-not-settable",
            severity: Severity::Error,
            meaning: "A `--set` names a parameter computed from others, or changes a value the compiled model fixes (a `sampling` setting, a table entry, a distribution's argument, a class bound)",
        },
        CodeInfo {
            code: Code::InternalError,
            text: "internal-error",
            severity: Severity::Error,
            meaning: "Compilation failed without any other diagnostic explaining why",
        },
        CodeInfo {
            code: Code::CorrelationIgnored,
            text: "correlation-ignored",
            severity: Severity::Warning,
            meaning: "A `--set` fixed one of the parameters a `correlation` names, so that correlation no longer applies",
        },
    ];

    pub fn info(self) -> &'static CodeInfo {
        // `ALL` lists the variants in declaration order, so the discriminant is the index
        // (a unit test checks it).
        &Code::ALL[self as usize]
    }

    /// The stable kebab-case text, e.g. `unit-mismatch`.
    pub fn as_str(self) -> &'static str {
        self.info().text
    }

    pub fn severity(self) -> Severity {
        self.info().severity
    }

    pub fn meaning(self) -> &'static str {
        self.info().meaning
    }

    /// The code spelled `text`, if any.
    pub fn from_text(text: &str) -> Option<Code> {
        Code::ALL
            .iter()
            .find(|row| row.text == text)
            .map(|row| row.code)
    }
}

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::Code;

    #[test]
    fn the_table_lists_every_code_once_at_its_own_index() {
        for (index, row) in Code::ALL.iter().enumerate() {
            assert_eq!(row.code as usize, index, "`{}` is out of place", row.text);
            assert_eq!(Code::from_text(row.text), Some(row.code));
            assert!(
                !row.meaning.is_empty() && !row.meaning.ends_with('.'),
                "{}",
                row.text
            );
        }
    }

    #[test]
    fn texts_are_kebab_case() {
        for row in Code::ALL {
            assert!(
                row.text.split('-').all(|part| !part.is_empty()
                    && part
                        .bytes()
                        .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit())),
                "`{}`",
                row.text
            );
        }
    }
}
