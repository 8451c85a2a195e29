//! The fixed words of the language in one table: keywords, built-in functions, constants and
//! types.
//!
//! The parser's messages (a keyword used as a name, an item written outside a model) and its
//! recovery (where the next item starts), the lowering (which calls are built-in functions,
//! which names are reserved), editor completion and the test of the editor grammar all read
//! these lists, so a word added to the language is added here once. A unit test checks the
//! keywords against `syntax/grammar.pest`.

/// Where a keyword belongs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// Starts a top-level item.
    TopItem,
    /// Starts an item inside a `model` or a `component`.
    Item,
    /// Starts a statement inside an item's block: a marker, a timeline's events and actions,
    /// a `sampling` block's entries.
    Statement,
    /// A word inside an item: joint kinds, table methods, component parameter kinds, the words
    /// of triggers and distributions.
    Modifier,
    /// May begin an expression or stand as one.
    Expression,
    /// Joins the parts of an expression.
    Connective,
}

/// One keyword.
#[derive(Clone, Copy, Debug)]
pub struct Keyword {
    pub word: &'static str,
    pub role: Role,
    /// Never a name: the grammar's `keyword` rule. The other keywords mean something only
    /// where they stand (`log` is also the logarithm, `flow` may name a parameter).
    pub reserved: bool,
}

const fn reserved(word: &'static str, role: Role) -> Keyword {
    Keyword {
        word,
        role,
        reserved: true,
    }
}

const fn contextual(word: &'static str, role: Role) -> Keyword {
    Keyword {
        word,
        role,
        reserved: false,
    }
}

/// Every keyword of the language, by role in the order editors offer them.
pub const KEYWORDS: &[Keyword] = &[
    reserved("model", Role::TopItem),
    reserved("component", Role::TopItem),
    reserved("enum", Role::TopItem),
    reserved("use", Role::TopItem),
    reserved("param", Role::Item),
    reserved("let", Role::Item),
    reserved("state", Role::Item),
    reserved("der", Role::Item),
    reserved("output", Role::Item),
    reserved("gravity", Role::Item),
    reserved("world", Role::Item),
    reserved("body", Role::Item),
    reserved("joint", Role::Item),
    reserved("point_mass", Role::Item),
    reserved("spring", Role::Item),
    reserved("actuator", Role::Item),
    reserved("drive", Role::Item),
    reserved("table", Role::Item),
    reserved("instance", Role::Item),
    reserved("simulation", Role::Item),
    reserved("discrete", Role::Item),
    reserved("timeline", Role::Item),
    reserved("sampling", Role::Item),
    contextual("node", Role::Item),
    contextual("flow", Role::Item),
    reserved("marker", Role::Statement),
    contextual("event", Role::Statement),
    contextual("reinit", Role::Statement),
    contextual("stop", Role::Statement),
    contextual("log", Role::Statement),
    contextual("warn", Role::Statement),
    contextual("correlation", Role::Statement),
    contextual("summary", Role::Statement),
    contextual("rainflow", Role::Statement),
    reserved("revolute", Role::Modifier),
    reserved("prismatic", Role::Modifier),
    reserved("fixed", Role::Modifier),
    reserved("linear", Role::Modifier),
    reserved("cubic", Role::Modifier),
    reserved("on", Role::Modifier),
    reserved("point", Role::Modifier),
    contextual("at", Role::Modifier),
    contextual("after", Role::Modifier),
    contextual("when", Role::Modifier),
    contextual("crosses", Role::Modifier),
    contextual("hysteresis", Role::Modifier),
    contextual("per", Role::Modifier),
    contextual("cycle", Role::Modifier),
    reserved("time", Role::Expression),
    reserved("true", Role::Expression),
    reserved("false", Role::Expression),
    reserved("if", Role::Expression),
    reserved("match", Role::Expression),
    reserved("not", Role::Expression),
    reserved("then", Role::Connective),
    reserved("else", Role::Connective),
    reserved("and", Role::Connective),
    reserved("or", Role::Connective),
];

/// The joint kinds, after `joint name:`.
pub const JOINT_KINDS: &[&str] = &["revolute", "prismatic", "fixed"];

/// The kinds a component parameter may be declared with besides a unit.
pub const COMPONENT_PARAM_KINDS: &[&str] = &["point", "body", "joint", "node", "table"];

/// The keywords of one role, in table order.
pub fn keywords(role: Role) -> impl Iterator<Item = &'static str> {
    KEYWORDS
        .iter()
        .filter(move |k| k.role == role)
        .map(|k| k.word)
}

/// Whether `word` can never be a name.
pub fn is_reserved(word: &str) -> bool {
    KEYWORDS.iter().any(|k| k.reserved && k.word == word)
}

/// Whether `word` is a keyword with role `role`.
pub fn has_role(word: &str, role: Role) -> bool {
    KEYWORDS.iter().any(|k| k.role == role && k.word == word)
}

/// A built-in function.
#[derive(Clone, Copy, Debug)]
pub struct Function {
    pub name: &'static str,
    /// How it is called, with what it means where the name does not say.
    pub signature: &'static str,
}

const fn function(name: &'static str, signature: &'static str) -> Function {
    Function { name, signature }
}

/// The built-in functions. A call by one of these names always means the function, so a table
/// cannot take one.
pub const FUNCTIONS: &[Function] = &[
    function("sin", "sin(x)"),
    function("cos", "cos(x)"),
    function("tan", "tan(x)"),
    function("asin", "asin(x)"),
    function("acos", "acos(x)"),
    function("atan", "atan(x)"),
    function("atan2", "atan2(y, x)"),
    function("sinh", "sinh(x)"),
    function("cosh", "cosh(x)"),
    function("tanh", "tanh(x)"),
    function("exp", "exp(x)"),
    function("log", "log(x)"),
    function("sqrt", "sqrt(x)"),
    function("cbrt", "cbrt(x)"),
    function("abs", "abs(x)"),
    function("sign", "sign(x)"),
    function("min", "min(a, b)"),
    function("max", "max(a, b)"),
    function("pos", "pos(body.marker): position in the world frame"),
    function("vel", "vel(body.marker): velocity in the world frame"),
    function(
        "length",
        "length(element): distance between a spring's or actuator's ends",
    ),
    function("rate", "rate(element): how fast that distance changes"),
    function(
        "der",
        "der(q): time derivative of a joint coordinate or state",
    ),
    function("dot", "dot(a, b)"),
    function("cross", "cross(a, b)"),
    function("norm", "norm(v)"),
    function("diag", "diag(a, b, c): diagonal inertia tensor"),
    function("rot", "rot(axis, angle, v)"),
];

/// Whether `name` is a built-in function.
pub fn is_function(name: &str) -> bool {
    FUNCTIONS.iter().any(|f| f.name == name)
}

/// The names of the built-in functions, in table order.
pub fn function_names() -> impl Iterator<Item = &'static str> {
    FUNCTIONS.iter().map(|f| f.name)
}

/// Built-in constants and what they are.
pub const CONSTANTS: &[(&str, &str)] = &[("pi", "π (dimensionless)")];

/// Names no declaration may take: the world frame, the time and the constants.
pub fn is_reserved_name(name: &str) -> bool {
    matches!(name, "world" | "time") || CONSTANTS.iter().any(|(c, _)| *c == name)
}

/// The built-in types of discrete variables besides enums.
pub const DISCRETE_TYPES: &[&str] = &["int", "bool"];

#[cfg(test)]
mod tests;
