//! Printing expressions as readable infix text and as LaTeX.
//!
//! Used by `emtm compile --emit equations`, by diagnostics that quote a derived expression and by
//! golden tests, so the output is deterministic: it depends only on the DAG, never on hashing.
//! Parentheses are inserted only where precedence requires them (`a - (b + c)`, `a / (b c)`,
//! `(-x)^2`). Plain printing expands shared subexpressions, which explodes on derived equations;
//! [`to_text_with_shared`], [`text_listing`] and [`latex_listing`] name the shared ones instead
//! (`emtm compile --emit equations`, `json` and `latex`). The printer keeps its own work stack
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
    let listing = text_listing(arena, &root_ids, names, "t");
    let mut out = String::new();
    for (name, body) in &listing.shared {
        let _ = writeln!(out, "let {name} = {body};");
    }
    for ((name, _), body) in roots.iter().zip(&listing.roots) {
        let _ = writeln!(out, "{name} = {body};");
    }
    out
}

/// Roots printed with their shared subexpressions named, so the output grows with the size of
/// the DAG rather than of the expanded trees.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Listing {
    /// `(name, expression)` of each shared subexpression; each uses only the names before it.
    pub shared: Vec<(String, String)>,
    /// Each root, in the order given: its shared name if it has one, else the expression.
    pub roots: Vec<String>,
}

/// [`Listing`] as text, the shared subexpressions named `{prefix}1`, `{prefix}2`, ... by the
/// rule of [`to_text_with_shared`].
pub fn text_listing(
    arena: &Arena,
    roots: &[ExprId],
    names: &dyn Fn(Var) -> String,
    prefix: &str,
) -> Listing {
    listing(arena, roots, names, Flavor::Text, &|k| {
        format!("{prefix}{k}")
    })
}

/// [`Listing`] as LaTeX (math mode), the shared subexpressions named `s_{1}`, `s_{2}`, ... by
/// the rule of [`to_text_with_shared`]. `names` should give valid math-mode LaTeX, e.g.
/// [`latex_name`].
pub fn latex_listing(arena: &Arena, roots: &[ExprId], names: &dyn Fn(Var) -> String) -> Listing {
    listing(arena, roots, names, Flavor::Latex, &|k| {
        format!("s_{{{k}}}")
    })
}

/// The rows of an amsmath `align` environment: `s_{k} &= ... \notag \\` for each shared
/// subexpression, then `LHS &= ...` for each root (`LHS` is LaTeX), separated by `\\`.
///
/// A row wider than about [`LATEX_ROW_WIDTH`] characters as typeset is continued on more rows
/// (`&\quad + ...`, numbered on the last), broken before a `+` or `-` outside braces and
/// environments, its open `\left(` closed with `\right.` and reopened with `\left.`: TeX cannot
/// set a row wider than about 5.7 m at all. Lines longer than about 100 characters are broken at
/// spaces, which TeX reads as spaces: TeX cannot read a line longer than its input buffer.
pub fn to_latex_with_shared(
    arena: &Arena,
    roots: &[(String, ExprId)],
    names: &dyn Fn(Var) -> String,
) -> String {
    let root_ids: Vec<ExprId> = roots.iter().map(|&(_, id)| id).collect();
    let listing = latex_listing(arena, &root_ids, names);
    let mut rows: Vec<(String, &str)> = listing
        .shared
        .iter()
        .map(|(name, body)| (format!("{name} &= {body}"), " \\notag"))
        .collect();
    rows.extend(
        roots
            .iter()
            .zip(&listing.roots)
            .map(|((lhs, _), body)| (format!("{lhs} &= {body}"), "")),
    );
    let mut out = String::new();
    let count = rows.len();
    for (k, (row, tag)) in rows.iter().enumerate() {
        let parts = split_row(row, LATEX_ROW_WIDTH);
        let last = parts.len() - 1;
        for (j, part) in parts.iter().enumerate() {
            wrap_line(&mut out, part, LATEX_LINE_WIDTH);
            if j < last {
                out.push_str(" \\notag \\\\\n");
            }
        }
        out.push_str(tag);
        if k + 1 < count {
            out.push_str(" \\\\");
        }
        out.push('\n');
    }
    out
}

/// Rows of the LaTeX listing are continued on the next row after about this many characters as
/// typeset (a 10 pt article line holds about 70).
pub const LATEX_ROW_WIDTH: usize = 60;

/// Lines of the LaTeX listing are broken at spaces after about this many characters.
const LATEX_LINE_WIDTH: usize = 100;

/// `row` as align rows, each about `width` characters wide as typeset: broken before a binary
/// ` + ` or ` - ` outside braces and environments, the open `\left` delimiters closed there with
/// `\right.` and reopened with `\left.` on the continuation, which starts `&\quad`. Inside `k`
/// pairs of `\left`/`\right` a row is broken only after `(1 + k / 2) width` characters.
fn split_row(row: &str, width: usize) -> Vec<String> {
    let bytes = row.as_bytes();
    let mut parts = Vec::new();
    let mut current = String::new();
    let mut start = 0;
    let mut braces = 0usize;
    let mut environments = 0usize;
    let mut lefts = 0usize;
    let mut visible = 0usize;
    let mut k = 0;
    while k < bytes.len() {
        match bytes[k] {
            b'\\' => {
                let word_end = k
                    + 1
                    + bytes[k + 1..]
                        .iter()
                        .take_while(|b| b.is_ascii_alphabetic())
                        .count();
                let word = &row[k + 1..word_end];
                match word {
                    "" => {
                        // A control symbol (`\_`, `\,`, `\\`): one character.
                        visible += 1;
                        k += 2;
                        continue;
                    }
                    "left" => lefts += 1,
                    "right" => lefts = lefts.saturating_sub(1),
                    "begin" => environments += 1,
                    "end" => environments = environments.saturating_sub(1),
                    "mathrm" | "text" | "operatorname" | "frac" | "sqrt" | "dot" | "notag"
                    | "quad" => {}
                    "sin" | "cos" | "tan" | "sinh" | "cosh" | "tanh" | "arcsin" | "arccos"
                    | "arctan" | "exp" | "ln" | "min" | "max" => visible += word.len(),
                    _ => visible += 1,
                }
                k = word_end;
                continue;
            }
            b'{' => braces += 1,
            b'}' => braces = braces.saturating_sub(1),
            b' ' => {
                let rest = &row[k..];
                let binary = rest.starts_with(" + ") || rest.starts_with(" - ");
                // Inside `k` parentheses only after `1 + k / 2` times the width: the outer
                // sum is broken first.
                if binary && braces == 0 && environments == 0 && 2 * visible >= width * (2 + lefts)
                {
                    current.push_str(&row[start..k]);
                    current.push_str(&" \\right.".repeat(lefts));
                    parts.push(std::mem::take(&mut current));
                    current.push_str("&\\quad");
                    current.push_str(&" \\left.".repeat(lefts));
                    start = k;
                    visible = 0;
                }
            }
            b'+' | b'-' | b'=' | b'<' | b'>' => visible += 3,
            _ => visible += 1,
        }
        k += 1;
    }
    current.push_str(&row[start..]);
    parts.push(current);
    parts
}

/// `line` indented by two spaces, continued on lines indented by four: broken at the first
/// space after `width` characters; no final newline. Emitted math has no space a line break
/// would change (no comments, no control spaces, none inside `\text{}`).
fn wrap_line(out: &mut String, line: &str, width: usize) {
    out.push_str("  ");
    let mut line_len = 0;
    for (k, word) in line.split(' ').enumerate() {
        if k > 0 {
            if line_len >= width {
                out.push_str("\n    ");
                line_len = 0;
            } else {
                out.push(' ');
                line_len += 1;
            }
        }
        out.push_str(word);
        line_len += word.len();
    }
}

/// A name as upright math-mode LaTeX: `\mathrm{p\_lift\_hold}`, with the characters TeX treats
/// specially (`_ # $ % & { } ~ ^ \`) escaped.
pub fn latex_name(name: &str) -> String {
    format!("\\mathrm{{{}}}", latex_escape(name))
}

/// Text made safe for math mode (in `\mathrm{}`): TeX's special characters escaped.
pub fn latex_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        match c {
            '_' | '#' | '$' | '%' | '&' | '{' | '}' => {
                out.push('\\');
                out.push(c);
            }
            '~' => out.push_str("\\sim{}"),
            '^' => out.push_str("\\text{\\textasciicircum}"),
            '\\' => out.push_str("\\backslash{}"),
            _ => out.push(c),
        }
    }
    out
}

/// Names the shared subexpressions of `roots` (`shared_name(k)` for the k-th, from 1) and
/// prints everything with those names.
fn listing(
    arena: &Arena,
    roots: &[ExprId],
    names: &dyn Fn(Var) -> String,
    flavor: Flavor,
    shared_name: &dyn Fn(usize) -> String,
) -> Listing {
    let order = arena.reachable(roots);
    let mut uses = vec![0usize; arena.len()];
    for &id in &order {
        for child in arena.children(id).iter() {
            uses[child.index()] += 1;
        }
    }
    for &id in roots {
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
            shared_names[id.index()] = Some(shared_name(definitions.len()));
        }
    }
    let mut printer = Printer::new(arena, names, flavor, shared_names);
    let shared = definitions
        .iter()
        .map(|&id| {
            let name = printer.shared_name(id).unwrap_or_default().to_owned();
            (name, printer.print(id))
        })
        .collect();
    let roots = roots
        .iter()
        .map(|&id| printer.print_reference(id))
        .collect();
    Listing { shared, roots }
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
    /// An expression that [starts negative](Printer::starts_negative) printed without its
    /// leading minus, which has been written as a subtraction.
    Negated(ExprId),
    /// A term of a sum after its first, with its sign: ` + b`, ` - b`.
    Addend(ExprId),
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
                Task::Negated(id) => self.expand_negated(id, stack),
                Task::Addend(id) => {
                    let mut seq = Vec::with_capacity(4);
                    self.push_addend(id, &mut seq);
                    stack.extend(seq.into_iter().rev());
                }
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

    /// Push the tasks that print `-id` where `id` starts negative: the same walk down the left
    /// operands as [`Printer::starts_negative`], with the first minus dropped.
    fn expand_negated(&self, id: ExprId, stack: &mut Vec<Task>) {
        let right = |min: Prec| Slot {
            min,
            after_operator: true,
        };
        let mut seq = Vec::with_capacity(4);
        match self.arena.node(id) {
            Node::Const(bits) => seq.push(Task::Magnitude(f64::from_bits(bits))),
            Node::Neg(a) => seq.push(Task::Node(a, right(Prec::Product))),
            Node::Mul(a, b) => {
                seq.push(Task::Negated(a));
                seq.push(Task::Text(self.mul_separator(b)));
                seq.push(Task::Node(b, right(Prec::Product)));
            }
            Node::Div(a, b) => {
                seq.push(Task::Negated(a));
                seq.push(Task::Text("/"));
                seq.push(Task::Node(b, right(Prec::Power)));
            }
            // Not reached: `starts_negative` holds only for the nodes above.
            _ => seq.push(Task::Node(id, right(Prec::Product))),
        }
        stack.extend(seq.into_iter().rev());
    }

    /// Between the factors of a product: `*` in text; in LaTeX juxtaposition, except where two
    /// numbers would run together (`2 \cdot 3`, `x \cdot 2 y`).
    fn mul_separator(&self, right: ExprId) -> &'static str {
        match self.flavor {
            Flavor::Text => "*",
            Flavor::Latex if self.starts_with_digit(right) => " \\cdot ",
            Flavor::Latex => " ",
        }
    }

    /// Whether `id`, printed as a right operand of a product, begins with a digit.
    fn starts_with_digit(&self, id: ExprId) -> bool {
        let mut id = id;
        loop {
            if self.shared_name(id).is_some() {
                return false;
            }
            match self.arena.node(id) {
                Node::Const(bits) => return f64::from_bits(bits).is_finite(),
                Node::Mul(a, _) | Node::Powi(a, _) | Node::Func2(Func2::Pow, a, _) => id = a,
                _ => return false,
            }
        }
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
                match self.flavor {
                    Flavor::Text => self.push_addend(b, seq),
                    Flavor::Latex => seq.push(Task::Addend(b)),
                }
            }
            Node::Mul(a, b) => {
                seq.push(Task::Node(a, Slot::left(Prec::Product)));
                seq.push(Task::Text(self.mul_separator(b)));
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
        // LaTeX prints a sum on the right as more terms (`a + (b + c)` as `a + b + c`) and folds
        // every term that starts with a minus (`a - \sin(x) y`, not `a + -\sin(x) y`); text
        // only the simple cases below.
        if self.flavor == Flavor::Latex && self.shared_name(b).is_none() {
            if let Node::Add(c, d) = self.arena.node(b) {
                seq.push(Task::Addend(c));
                seq.push(Task::Addend(d));
                return;
            }
            if self.starts_negative(b) {
                seq.push(Task::Text(" - "));
                seq.push(Task::Negated(b));
                return;
            }
        }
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
                    Func1::Cbrt => "cbrt(",
                    Func1::Abs => "abs(",
                    Func1::Sign => "sign(",
                };
                (name, ")")
            }
            Flavor::Latex => match f {
                Func1::Sqrt => ("\\sqrt{", "}"),
                Func1::Cbrt => ("\\sqrt[3]{", "}"),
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
