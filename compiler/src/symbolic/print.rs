//! Printing expressions as readable infix text and as LaTeX.
//!
//! Used by `emtm compile --emit equations`, by diagnostics that quote a derived expression and by
//! golden tests, so the output is deterministic: it depends only on the DAG, never on hashing.
//! Parentheses are inserted only where precedence requires them (`a - (b + c)`, `a / (b c)`,
//! `(-x)^2`). Plain printing expands shared subexpressions, which explodes on derived equations;
//! [`to_text_with_shared`] names the shared ones instead. The printer keeps its own work stack
//! rather than recursing, because derived sums are chains thousands of nodes deep.

use std::fmt::Write as _;

use super::expr::{Arena, CmpOp, ExprId, Func1, Func2, Node, Var};

/// A shared subexpression gets a `let` only if printing it inline would take at least this many
/// nodes: naming `sin(q0)` would make the listing longer, not shorter.
const SHARED_MIN_NODES: usize = 4;

/// Readable infix, minimal parentheses, deterministic.
pub fn to_text(arena: &Arena, root: ExprId, names: &dyn Fn(Var) -> String) -> String {
    Printer::new(arena, names, Flavor::Text, Vec::new()).print(root)
}

pub fn to_latex(arena: &Arena, root: ExprId, names: &dyn Fn(Var) -> String) -> String {
    Printer::new(arena, names, Flavor::Latex, Vec::new()).print(root)
}

/// Shared-subexpression listing: prints `let t1 = ...;` for nodes used more than once (above a
/// size threshold) then the roots — for `emtm compile --emit equations` on large DAGs where
/// plain text would explode.
pub fn to_text_with_shared(
    arena: &Arena,
    roots: &[(String, ExprId)],
    names: &dyn Fn(Var) -> String,
) -> String {
    let root_ids: Vec<ExprId> = roots.iter().map(|&(_, id)| id).collect();
    let order = arena.reachable(&root_ids);
    let mut uses = vec![0usize; arena.len()];
    for &id in &order {
        for child in arena.children(id).iter() {
            uses[child.index()] += 1;
        }
    }
    for &id in &root_ids {
        uses[id.index()] += 1;
    }
    // Inline size of each node when the already named children count as one; ids are
    // topological, so children are sized (and named) before their parents.
    let mut inline_nodes = vec![0usize; arena.len()];
    let mut shared_names: Vec<Option<String>> = vec![None; arena.len()];
    let mut definitions: Vec<ExprId> = Vec::new();
    for &id in &order {
        let size = 1 + arena
            .children(id)
            .iter()
            .map(|child| {
                if shared_names[child.index()].is_some() {
                    1
                } else {
                    inline_nodes[child.index()]
                }
            })
            .sum::<usize>();
        inline_nodes[id.index()] = size;
        if uses[id.index()] > 1 && size >= SHARED_MIN_NODES {
            definitions.push(id);
            shared_names[id.index()] = Some(format!("t{}", definitions.len()));
        }
    }
    let mut printer = Printer::new(arena, names, Flavor::Text, shared_names);
    let mut out = String::new();
    for (number, &id) in definitions.iter().enumerate() {
        let body = printer.print(id);
        let _ = writeln!(out, "let t{} = {body};", number + 1);
    }
    for (name, id) in roots {
        let body = printer.print_reference(*id);
        let _ = writeln!(out, "{name} = {body};");
    }
    out
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Flavor {
    Text,
    Latex,
}

/// Binding strength, loosest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Compare,
    Sum,
    Product,
    Power,
    Atom,
}

/// Where a subexpression is printed: the weakest precedence it may have without parentheses,
/// and whether it follows a binary operator (where a leading minus needs parentheses).
#[derive(Clone, Copy, Debug)]
struct Slot {
    min: Prec,
    after_operator: bool,
}

const TOP: Slot = Slot {
    min: Prec::Compare,
    after_operator: false,
};

enum Task {
    Node(ExprId, Slot),
    /// `-k` printed as `k`: the minus has been written as a subtraction.
    Magnitude(f64),
    Text(&'static str),
    Owned(String),
}

struct Printer<'a> {
    arena: &'a Arena,
    names: &'a dyn Fn(Var) -> String,
    flavor: Flavor,
    /// Nodes printed by name (`t3`) instead of inline.
    shared_names: Vec<Option<String>>,
}

impl<'a> Printer<'a> {
    fn new(
        arena: &'a Arena,
        names: &'a dyn Fn(Var) -> String,
        flavor: Flavor,
        shared_names: Vec<Option<String>>,
    ) -> Printer<'a> {
        Printer {
            arena,
            names,
            flavor,
            shared_names,
        }
    }

    /// The expression itself, with shared children printed by name.
    fn print(&mut self, root: ExprId) -> String {
        let mut out = String::new();
        let mut stack = Vec::new();
        self.expand(root, TOP, &mut stack);
        self.drain(&mut stack, &mut out);
        out
    }

    /// The root's name if it has one, else the expression.
    fn print_reference(&mut self, root: ExprId) -> String {
        match self.shared_name(root) {
            Some(name) => name.to_owned(),
            None => self.print(root),
        }
    }

    fn shared_name(&self, id: ExprId) -> Option<&str> {
        self.shared_names.get(id.index()).and_then(|n| n.as_deref())
    }

    fn drain(&mut self, stack: &mut Vec<Task>, out: &mut String) {
        while let Some(task) = stack.pop() {
            match task {
                Task::Text(text) => out.push_str(text),
                Task::Owned(text) => out.push_str(&text),
                Task::Magnitude(value) => out.push_str(&self.number(value.abs())),
                Task::Node(id, slot) => {
                    if let Some(name) = self.shared_name(id) {
                        out.push_str(name);
                    } else {
                        self.expand(id, slot, stack);
                    }
                }
            }
        }
    }

    /// Push the tasks that print `id` in `slot` (in reverse, as the stack pops them).
    fn expand(&self, id: ExprId, slot: Slot, stack: &mut Vec<Task>) {
        let parens = self.prec(id) < slot.min || (slot.after_operator && self.starts_negative(id));
        let mut seq = Vec::with_capacity(8);
        if parens {
            seq.push(Task::Text(self.open()));
        }
        self.body(id, &mut seq);
        if parens {
            seq.push(Task::Text(self.close()));
        }
        stack.extend(seq.into_iter().rev());
    }

    fn open(&self) -> &'static str {
        match self.flavor {
            Flavor::Text => "(",
            Flavor::Latex => "\\left(",
        }
    }

    fn close(&self) -> &'static str {
        match self.flavor {
            Flavor::Text => ")",
            Flavor::Latex => "\\right)",
        }
    }

    fn prec(&self, id: ExprId) -> Prec {
        match self.arena.node(id) {
            Node::Const(bits) if f64::from_bits(bits) < 0.0 => Prec::Product,
            Node::Const(_) | Node::Var(_) => Prec::Atom,
            Node::Add(..) => Prec::Sum,
            Node::Mul(..) | Node::Neg(_) => Prec::Product,
            Node::Div(..) => match self.flavor {
                Flavor::Text => Prec::Product,
                // \frac groups itself but still needs parentheses as the base of a power.
                Flavor::Latex => Prec::Power,
            },
            Node::Powi(..) => Prec::Power,
            Node::Cmp(..) => Prec::Compare,
            Node::Func1(..)
            | Node::Func2(..)
            | Node::Select(..)
            | Node::Table(..)
            | Node::TableSlope(..) => Prec::Atom,
        }
    }

    /// Whether the printed form begins with a minus sign.
    fn starts_negative(&self, id: ExprId) -> bool {
        // Walks down the left operands of a product chain, which can be long: a loop, not
        // recursion.
        let mut id = id;
        loop {
            match self.arena.node(id) {
                Node::Const(bits) => return f64::from_bits(bits) < 0.0,
                Node::Neg(_) => return true,
                Node::Mul(a, _) if self.shared_name(a).is_none() => id = a,
                Node::Div(a, _) if self.flavor == Flavor::Text && self.shared_name(a).is_none() => {
                    id = a;
                }
                _ => return false,
            }
        }
    }

    fn negative_const(&self, id: ExprId) -> Option<f64> {
        self.arena.as_const(id).filter(|&value| value < 0.0)
    }

    fn number(&self, value: f64) -> String {
        match self.flavor {
            Flavor::Latex if value.is_infinite() => {
                if value > 0.0 { "\\infty" } else { "-\\infty" }.to_owned()
            }
            Flavor::Latex if value.is_nan() => "\\mathrm{NaN}".to_owned(),
            Flavor::Text | Flavor::Latex => format!("{value}"),
        }
    }

    fn body(&self, id: ExprId, seq: &mut Vec<Task>) {
        let operand = |min: Prec| Slot {
            min,
            after_operator: true,
        };
        let inside = TOP;
        let latex = self.flavor == Flavor::Latex;
        match self.arena.node(id) {
            Node::Const(bits) => seq.push(Task::Owned(self.number(f64::from_bits(bits)))),
            Node::Var(var) => seq.push(Task::Owned((self.names)(var))),
            Node::Add(a, b) => {
                seq.push(Task::Node(a, Slot::left(Prec::Sum)));
                self.push_addend(b, seq);
            }
            Node::Mul(a, b) => {
                seq.push(Task::Node(a, Slot::left(Prec::Product)));
                let separator = match self.flavor {
                    Flavor::Text => "*",
                    // Juxtaposition, except where two numbers would run together.
                    Flavor::Latex if self.arena.as_const(b).is_some() => " \\cdot ",
                    Flavor::Latex => " ",
                };
                seq.push(Task::Text(separator));
                seq.push(Task::Node(b, operand(Prec::Product)));
            }
            Node::Div(a, b) if latex => {
                seq.push(Task::Text("\\frac{"));
                seq.push(Task::Node(a, inside));
                seq.push(Task::Text("}{"));
                seq.push(Task::Node(b, inside));
                seq.push(Task::Text("}"));
            }
            Node::Div(a, b) => {
                seq.push(Task::Node(a, Slot::left(Prec::Product)));
                seq.push(Task::Text("/"));
                seq.push(Task::Node(b, operand(Prec::Power)));
            }
            Node::Neg(a) => {
                seq.push(Task::Text("-"));
                seq.push(Task::Node(a, operand(Prec::Product)));
            }
            Node::Powi(a, n) => {
                seq.push(Task::Node(a, operand(Prec::Atom)));
                seq.push(Task::Owned(match (self.flavor, n < 0) {
                    (Flavor::Text, false) => format!("^{n}"),
                    (Flavor::Text, true) => format!("^({n})"),
                    (Flavor::Latex, _) => format!("^{{{n}}}"),
                }));
            }
            Node::Func1(f, a) => {
                let (name, close) = self.func1_syntax(f);
                seq.push(Task::Text(name));
                seq.push(Task::Node(a, inside));
                seq.push(Task::Text(close));
            }
            Node::Func2(Func2::Pow, a, b) if latex => {
                seq.push(Task::Node(a, operand(Prec::Atom)));
                seq.push(Task::Text("^{"));
                seq.push(Task::Node(b, inside));
                seq.push(Task::Text("}"));
            }
            Node::Func2(f, a, b) => {
                let name = match (f, self.flavor) {
                    (Func2::Atan2, Flavor::Text) => "atan2(",
                    (Func2::Atan2, Flavor::Latex) => "\\operatorname{atan2}\\left(",
                    (Func2::Min, Flavor::Text) => "min(",
                    (Func2::Min, Flavor::Latex) => "\\min\\left(",
                    (Func2::Max, Flavor::Text) => "max(",
                    (Func2::Max, Flavor::Latex) => "\\max\\left(",
                    (Func2::Pow, _) => "pow(",
                };
                seq.push(Task::Text(name));
                seq.push(Task::Node(a, inside));
                seq.push(Task::Text(", "));
                seq.push(Task::Node(b, inside));
                seq.push(Task::Text(self.close()));
            }
            Node::Cmp(op, a, b) => {
                seq.push(Task::Node(a, Slot::left(Prec::Sum)));
                seq.push(Task::Text(self.cmp_syntax(op)));
                seq.push(Task::Node(b, operand(Prec::Sum)));
            }
            Node::Select(cond, then, otherwise) if latex => {
                seq.push(Task::Text("\\begin{cases} "));
                seq.push(Task::Node(then, inside));
                seq.push(Task::Text(" & "));
                seq.push(Task::Node(cond, inside));
                seq.push(Task::Text(" \\\\ "));
                seq.push(Task::Node(otherwise, inside));
                seq.push(Task::Text(" & \\text{otherwise} \\end{cases}"));
            }
            Node::Select(cond, then, otherwise) => {
                seq.push(Task::Text("select("));
                seq.push(Task::Node(cond, inside));
                seq.push(Task::Text(", "));
                seq.push(Task::Node(then, inside));
                seq.push(Task::Text(", "));
                seq.push(Task::Node(otherwise, inside));
                seq.push(Task::Text(")"));
            }
            Node::Table(table, x) | Node::TableSlope(table, x) => {
                let slope = matches!(self.arena.node(id), Node::TableSlope(..));
                seq.push(Task::Owned(match (self.flavor, slope) {
                    (Flavor::Text, false) => format!("table{}(", table.0),
                    (Flavor::Text, true) => format!("table{}'(", table.0),
                    (Flavor::Latex, false) => format!("\\mathrm{{table}}_{{{}}}\\left(", table.0),
                    (Flavor::Latex, true) => format!("\\mathrm{{table}}'_{{{}}}\\left(", table.0),
                }));
                seq.push(Task::Node(x, inside));
                seq.push(Task::Text(self.close()));
            }
        }
    }

    /// The right operand of a sum: `a - b` for `a + (-b)`, `a - 2*b` for `a + (-2)*b`.
    fn push_addend(&self, b: ExprId, seq: &mut Vec<Task>) {
        let right = Slot {
            min: Prec::Product,
            after_operator: true,
        };
        if self.shared_name(b).is_none() {
            match self.arena.node(b) {
                Node::Neg(x) => {
                    seq.push(Task::Text(" - "));
                    seq.push(Task::Node(x, right));
                    return;
                }
                Node::Const(bits) if f64::from_bits(bits) < 0.0 => {
                    seq.push(Task::Text(" - "));
                    seq.push(Task::Magnitude(f64::from_bits(bits)));
                    return;
                }
                Node::Mul(k, x) if self.negative_const(k).is_some() => {
                    let value = self.negative_const(k).unwrap_or(-1.0);
                    seq.push(Task::Text(" - "));
                    seq.push(Task::Magnitude(value));
                    seq.push(Task::Text(match self.flavor {
                        Flavor::Text => "*",
                        Flavor::Latex => " ",
                    }));
                    seq.push(Task::Node(x, right));
                    return;
                }
                _ => {}
            }
        }
        seq.push(Task::Text(" + "));
        seq.push(Task::Node(
            b,
            Slot {
                min: Prec::Sum,
                after_operator: true,
            },
        ));
    }

    fn func1_syntax(&self, f: Func1) -> (&'static str, &'static str) {
        match self.flavor {
            Flavor::Text => {
                let name = match f {
                    Func1::Sin => "sin(",
                    Func1::Cos => "cos(",
                    Func1::Tan => "tan(",
                    Func1::Asin => "asin(",
                    Func1::Acos => "acos(",
                    Func1::Atan => "atan(",
                    Func1::Sinh => "sinh(",
                    Func1::Cosh => "cosh(",
                    Func1::Tanh => "tanh(",
                    Func1::Exp => "exp(",
                    Func1::Log => "log(",
                    Func1::Sqrt => "sqrt(",
                    Func1::Abs => "abs(",
                    Func1::Sign => "sign(",
                };
                (name, ")")
            }
            Flavor::Latex => match f {
                Func1::Sqrt => ("\\sqrt{", "}"),
                Func1::Abs => ("\\left|", "\\right|"),
                Func1::Sin => ("\\sin\\left(", "\\right)"),
                Func1::Cos => ("\\cos\\left(", "\\right)"),
                Func1::Tan => ("\\tan\\left(", "\\right)"),
                Func1::Asin => ("\\arcsin\\left(", "\\right)"),
                Func1::Acos => ("\\arccos\\left(", "\\right)"),
                Func1::Atan => ("\\arctan\\left(", "\\right)"),
                Func1::Sinh => ("\\sinh\\left(", "\\right)"),
                Func1::Cosh => ("\\cosh\\left(", "\\right)"),
                Func1::Tanh => ("\\tanh\\left(", "\\right)"),
                Func1::Exp => ("\\exp\\left(", "\\right)"),
                Func1::Log => ("\\ln\\left(", "\\right)"),
                Func1::Sign => ("\\operatorname{sign}\\left(", "\\right)"),
            },
        }
    }

    fn cmp_syntax(&self, op: CmpOp) -> &'static str {
        match (op, self.flavor) {
            (CmpOp::Lt, _) => " < ",
            (CmpOp::Gt, _) => " > ",
            (CmpOp::Le, Flavor::Text) => " <= ",
            (CmpOp::Le, Flavor::Latex) => " \\le ",
            (CmpOp::Ge, Flavor::Text) => " >= ",
            (CmpOp::Ge, Flavor::Latex) => " \\ge ",
            (CmpOp::Eq, Flavor::Text) => " == ",
            (CmpOp::Eq, Flavor::Latex) => " = ",
            (CmpOp::Ne, Flavor::Text) => " != ",
            (CmpOp::Ne, Flavor::Latex) => " \\ne ",
        }
    }
}

impl Slot {
    /// The left operand of a left-associative operator of precedence `min`.
    fn left(min: Prec) -> Slot {
        Slot {
            min,
            after_operator: false,
        }
    }
}
