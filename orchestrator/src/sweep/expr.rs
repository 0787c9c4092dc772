//! Metric expressions over recorded signals: `abs(leader_plant.tau_applied[4]) / 87`,
//! `|jc.tau[*]| / 87`, `norm(a.e[1], a.e[2], a.e[3])`, `main.phase == 2`.
//!
//! A signal is a column name of the run's results.csv; inside `[...]` it may hold the glob
//! characters `*` and `?`, so `plant.q[*]` names seven columns. An expression evaluates to one or
//! more *lanes* (time series): a pattern gives one lane per matched column, constants and single
//! signals one lane, and binary operations pair lanes in order (n with n, or 1 with n). Operators,
//! by precedence: `or`; `and`; comparisons `== != < <= > >=` (1 or 0); `+ -`; `* /`; unary `-`;
//! `^`. Functions: `abs`, `sqrt`, `min(a, b)`, `max(a, b)`, `norm(a, ...)` (square root of the sum
//! of squares). `time` is the time column (s).

use crate::results::glob_match;

/// Most lanes one expression may produce (a bound on what a pattern can ask for).
pub const MAX_LANES: usize = 4096;
/// Most tokens in one expression: the parse tree's depth, and so the recursion of parsing,
/// evaluating and dropping it, stays far below any thread's stack whatever the text.
pub const MAX_EXPRESSION_TOKENS: usize = 1000;
/// Most levels of nesting (parentheses, bars, function calls, unary minus, `^`) in one
/// expression.
pub const MAX_EXPRESSION_NESTING: usize = 64;

#[derive(Debug, Clone, PartialEq)]
enum Node {
    Number(f64),
    Time,
    Signal(String),
    Neg(Box<Node>),
    Binary(Op, Box<Node>, Box<Node>),
    Call(Func, Vec<Node>),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    And,
    Or,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Func {
    Abs,
    Sqrt,
    Min,
    Max,
    Norm,
}

/// A parsed expression, with the text it came from for messages.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    text: String,
    root: Node,
}

/// Columns of a recorded run: the name of each and its values (one per row).
pub trait Columns {
    fn names(&self) -> &[String];
    fn column(&self, index: usize) -> &[f64];
    fn time(&self) -> &[f64];
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Number(f64),
    Name(String),
    Sym(&'static str),
}

fn tokens(text: &str) -> Result<Vec<Token>, String> {
    const SYMBOLS: [&str; 16] = [
        "==", "!=", "<=", ">=", "<", ">", "+", "-", "*", "/", "^", "(", ")", ",", "|", "&&",
    ];
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let mut j = i + 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    i = j;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let s: String = chars[start..i].iter().collect();
            let v: f64 = s
                .parse()
                .map_err(|_| format!("'{s}' is not a number (at character {})", start + 1))?;
            out.push(Token::Number(v));
        } else if c.is_alphabetic() || c == '_' {
            // A name: letters, digits, '_', '.', and inside brackets also glob characters.
            let start = i;
            let mut depth = 0usize;
            while i < chars.len() {
                let d = chars[i];
                let ok = d.is_alphanumeric()
                    || d == '_'
                    || d == '.'
                    || d == '['
                    || (d == ']' && depth > 0)
                    || (depth > 0 && (d == '*' || d == '?' || d == ','));
                if !ok {
                    break;
                }
                if d == '[' {
                    depth += 1;
                } else if d == ']' {
                    depth -= 1;
                }
                i += 1;
            }
            if depth != 0 {
                return Err(format!(
                    "unclosed '[' in '{}'",
                    chars[start..i].iter().collect::<String>()
                ));
            }
            out.push(Token::Name(chars[start..i].iter().collect()));
        } else {
            let rest: String = chars[i..chars.len().min(i + 2)].iter().collect();
            let Some(sym) = SYMBOLS.iter().find(|s| rest.starts_with(**s)) else {
                return Err(format!("unexpected '{c}' at character {}", i + 1));
            };
            i += sym.chars().count();
            out.push(Token::Sym(if *sym == "&&" { "and" } else { sym }));
        }
    }
    Ok(out)
}

struct Parser {
    tokens: Vec<Token>,
    at: usize,
    /// Depth of `|...|` being parsed: inside, a `|` closes rather than opens.
    bars: usize,
    /// Nesting levels open now (see [`MAX_EXPRESSION_NESTING`]).
    nesting: usize,
}

impl Parser {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.at)
    }

    fn eat_sym(&mut self, sym: &str) -> bool {
        if matches!(self.peek(), Some(Token::Sym(s)) if *s == sym) {
            self.at += 1;
            true
        } else {
            false
        }
    }

    fn eat_word(&mut self, word: &str) -> bool {
        if matches!(self.peek(), Some(Token::Name(n)) if n == word) {
            self.at += 1;
            true
        } else {
            false
        }
    }

    fn or(&mut self) -> Result<Node, String> {
        let mut left = self.and()?;
        while self.eat_word("or") {
            left = Node::Binary(Op::Or, Box::new(left), Box::new(self.and()?));
        }
        Ok(left)
    }

    fn and(&mut self) -> Result<Node, String> {
        let mut left = self.comparison()?;
        while self.eat_word("and") || self.eat_sym("and") {
            left = Node::Binary(Op::And, Box::new(left), Box::new(self.comparison()?));
        }
        Ok(left)
    }

    fn comparison(&mut self) -> Result<Node, String> {
        let left = self.sum()?;
        for (sym, op) in [
            ("==", Op::Eq),
            ("!=", Op::Ne),
            ("<=", Op::Le),
            (">=", Op::Ge),
            ("<", Op::Lt),
            (">", Op::Gt),
        ] {
            if self.eat_sym(sym) {
                return Ok(Node::Binary(op, Box::new(left), Box::new(self.sum()?)));
            }
        }
        Ok(left)
    }

    fn sum(&mut self) -> Result<Node, String> {
        let mut left = self.product()?;
        loop {
            let op = if self.eat_sym("+") {
                Op::Add
            } else if self.eat_sym("-") {
                Op::Sub
            } else {
                return Ok(left);
            };
            left = Node::Binary(op, Box::new(left), Box::new(self.product()?));
        }
    }

    fn product(&mut self) -> Result<Node, String> {
        let mut left = self.unary()?;
        loop {
            let op = if self.eat_sym("*") {
                Op::Mul
            } else if self.eat_sym("/") {
                Op::Div
            } else {
                return Ok(left);
            };
            left = Node::Binary(op, Box::new(left), Box::new(self.unary()?));
        }
    }

    /// Every nesting level passes through here (a parenthesis, bar or call argument is an `or`
    /// that reaches `unary`; `-` and `^` recurse into it), so the depth is counted once.
    fn unary(&mut self) -> Result<Node, String> {
        if self.nesting == MAX_EXPRESSION_NESTING {
            return Err(format!(
                "nested more than MAX_EXPRESSION_NESTING = {MAX_EXPRESSION_NESTING} levels deep"
            ));
        }
        self.nesting += 1;
        let node = self.unary_inner();
        self.nesting -= 1;
        node
    }

    fn unary_inner(&mut self) -> Result<Node, String> {
        if self.eat_sym("-") {
            return Ok(Node::Neg(Box::new(self.unary()?)));
        }
        let base = self.atom()?;
        if self.eat_sym("^") {
            return Ok(Node::Binary(
                Op::Pow,
                Box::new(base),
                Box::new(self.unary()?),
            ));
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Node, String> {
        match self.peek().cloned() {
            Some(Token::Number(v)) => {
                self.at += 1;
                Ok(Node::Number(v))
            }
            Some(Token::Sym("(")) => {
                self.at += 1;
                let inner = self.or()?;
                if !self.eat_sym(")") {
                    return Err("missing ')'".into());
                }
                Ok(inner)
            }
            Some(Token::Sym("|")) if self.bars == 0 || self.next_opens_bar() => {
                self.at += 1;
                self.bars += 1;
                let inner = self.sum()?;
                self.bars -= 1;
                if !self.eat_sym("|") {
                    return Err("missing closing '|'".into());
                }
                Ok(Node::Call(Func::Abs, vec![inner]))
            }
            Some(Token::Name(name)) => {
                self.at += 1;
                let func = match name.as_str() {
                    "abs" => Some(Func::Abs),
                    "sqrt" => Some(Func::Sqrt),
                    "min" => Some(Func::Min),
                    "max" => Some(Func::Max),
                    "norm" => Some(Func::Norm),
                    _ => None,
                };
                if let Some(func) = func
                    && self.eat_sym("(")
                {
                    let mut args = vec![self.or()?];
                    while self.eat_sym(",") {
                        args.push(self.or()?);
                    }
                    if !self.eat_sym(")") {
                        return Err(format!("missing ')' after the arguments of {name}"));
                    }
                    let arity_ok = match func {
                        Func::Abs | Func::Sqrt => args.len() == 1,
                        Func::Min | Func::Max => args.len() == 2,
                        Func::Norm => !args.is_empty(),
                    };
                    if !arity_ok {
                        return Err(format!(
                            "{name} takes {} argument(s), got {}",
                            match func {
                                Func::Abs | Func::Sqrt => "1",
                                Func::Min | Func::Max => "2",
                                Func::Norm => "1 or more",
                            },
                            args.len()
                        ));
                    }
                    return Ok(Node::Call(func, args));
                }
                if name == "time" {
                    return Ok(Node::Time);
                }
                if matches!(name.as_str(), "and" | "or") {
                    return Err(format!("'{name}' needs a value before it"));
                }
                Ok(Node::Signal(name))
            }
            Some(Token::Sym(s)) => Err(format!("unexpected '{s}'")),
            None => Err("unexpected end of the expression".into()),
        }
    }

    /// Inside `|...|`, a `|` directly after an operator or '(' opens a nested bar.
    fn next_opens_bar(&self) -> bool {
        self.at == 0
            || matches!(
                self.tokens.get(self.at - 1),
                Some(Token::Sym(s)) if *s != ")" && *s != "|"
            )
    }
}

impl Expr {
    pub fn parse(text: &str) -> Result<Expr, String> {
        // Messages quote a long text by its start only.
        let shown: String = if text.chars().count() > 80 {
            format!("{}...", text.chars().take(80).collect::<String>())
        } else {
            text.to_owned()
        };
        let tokens = tokens(text).map_err(|e| format!("expression '{shown}': {e}"))?;
        if tokens.len() > MAX_EXPRESSION_TOKENS {
            return Err(format!(
                "expression '{shown}': {} tokens, more than MAX_EXPRESSION_TOKENS = {MAX_EXPRESSION_TOKENS}",
                tokens.len()
            ));
        }
        let mut p = Parser {
            tokens,
            at: 0,
            bars: 0,
            nesting: 0,
        };
        let text_for_errors = &shown;
        let root = p
            .or()
            .map_err(|e| format!("expression '{text_for_errors}': {e}"))?;
        if p.at != p.tokens.len() {
            return Err(format!(
                "expression '{text_for_errors}': unexpected {:?} after a complete expression",
                p.tokens[p.at]
            ));
        }
        Ok(Expr {
            text: text.to_owned(),
            root,
        })
    }

    pub fn text(&self) -> &str {
        &self.text
    }

    /// Every signal pattern the expression reads (for `run --signals`).
    pub fn patterns(&self) -> Vec<String> {
        fn walk(n: &Node, out: &mut Vec<String>) {
            match n {
                Node::Signal(s) if !out.contains(s) => out.push(s.clone()),
                Node::Neg(a) => walk(a, out),
                Node::Binary(_, a, b) => {
                    walk(a, out);
                    walk(b, out);
                }
                Node::Call(_, args) => args.iter().for_each(|a| walk(a, out)),
                _ => {}
            }
        }
        let mut out = Vec::new();
        walk(&self.root, &mut out);
        out
    }

    /// The lanes (time series, one value per row) of the expression over `columns`.
    pub fn evaluate(&self, columns: &dyn Columns) -> Result<Vec<Vec<f64>>, String> {
        eval(&self.root, columns).map_err(|e| format!("expression '{}': {e}", self.text))
    }
}

fn broadcast(
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    f: impl Fn(f64, f64) -> f64,
) -> Result<Vec<Vec<f64>>, String> {
    let lanes = match (a.len(), b.len()) {
        (x, y) if x == y => x,
        (1, y) => y,
        (x, 1) => x,
        (x, y) => return Err(format!("{x} signals cannot be paired with {y}")),
    };
    Ok((0..lanes)
        .map(|l| {
            let (x, y) = (&a[l.min(a.len() - 1)], &b[l.min(b.len() - 1)]);
            x.iter().zip(y).map(|(&u, &v)| f(u, v)).collect()
        })
        .collect())
}

fn truth(v: bool) -> f64 {
    if v { 1.0 } else { 0.0 }
}

fn eval(node: &Node, columns: &dyn Columns) -> Result<Vec<Vec<f64>>, String> {
    let rows = columns.time().len();
    Ok(match node {
        Node::Number(v) => vec![vec![*v; rows]],
        Node::Time => vec![columns.time().to_vec()],
        Node::Signal(pattern) => {
            let matched: Vec<usize> = columns
                .names()
                .iter()
                .enumerate()
                .filter(|(_, n)| glob_match(pattern, n))
                .map(|(i, _)| i)
                .collect();
            if matched.is_empty() {
                return Err(format!("no recorded signal matches '{pattern}'"));
            }
            if matched.len() > MAX_LANES {
                return Err(format!(
                    "'{pattern}' matches {} signals, more than the limit of {MAX_LANES}",
                    matched.len()
                ));
            }
            matched
                .into_iter()
                .map(|i| columns.column(i).to_vec())
                .collect()
        }
        Node::Neg(a) => eval(a, columns)?
            .into_iter()
            .map(|l| l.into_iter().map(|v| -v).collect())
            .collect(),
        Node::Binary(op, a, b) => {
            let (x, y) = (eval(a, columns)?, eval(b, columns)?);
            let op = *op;
            broadcast(x, y, move |u, v| match op {
                Op::Add => u + v,
                Op::Sub => u - v,
                Op::Mul => u * v,
                Op::Div => u / v,
                Op::Pow => u.powf(v),
                Op::Eq => truth(u == v),
                Op::Ne => truth(u != v),
                Op::Lt => truth(u < v),
                Op::Le => truth(u <= v),
                Op::Gt => truth(u > v),
                Op::Ge => truth(u >= v),
                Op::And => truth(u != 0.0 && v != 0.0),
                Op::Or => truth(u != 0.0 || v != 0.0),
            })?
        }
        Node::Call(func, args) => {
            let mut values: Vec<Vec<Vec<f64>>> = args
                .iter()
                .map(|a| eval(a, columns))
                .collect::<Result<_, _>>()?;
            match func {
                Func::Abs => values
                    .remove(0)
                    .into_iter()
                    .map(|l| l.into_iter().map(f64::abs).collect())
                    .collect(),
                Func::Sqrt => values
                    .remove(0)
                    .into_iter()
                    .map(|l| l.into_iter().map(f64::sqrt).collect())
                    .collect(),
                Func::Min => {
                    let b = values.remove(1);
                    broadcast(values.remove(0), b, f64::min)?
                }
                Func::Max => {
                    let b = values.remove(1);
                    broadcast(values.remove(0), b, f64::max)?
                }
                Func::Norm => {
                    let mut sum: Option<Vec<Vec<f64>>> = None;
                    for v in values {
                        let sq: Vec<Vec<f64>> = v
                            .into_iter()
                            .map(|l| l.into_iter().map(|x| x * x).collect())
                            .collect();
                        sum = Some(match sum {
                            None => sq,
                            Some(s) => broadcast(s, sq, |a, b| a + b)?,
                        });
                    }
                    sum.expect("norm has an argument")
                        .into_iter()
                        .map(|l| l.into_iter().map(f64::sqrt).collect())
                        .collect()
                }
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::sweep::metrics::Recorded;

    fn table() -> Recorded {
        Recorded::from_columns(
            vec![
                "jc.tau[1]".into(),
                "jc.tau[2]".into(),
                "main.phase".into(),
                "a.x".into(),
            ],
            vec![
                vec![1.0, -4.0],
                vec![-2.0, 3.0],
                vec![1.0, 2.0],
                vec![3.0, 4.0],
            ],
            vec![0.0, 0.5],
        )
    }

    fn eval_text(text: &str) -> Vec<Vec<f64>> {
        Expr::parse(text).unwrap().evaluate(&table()).unwrap()
    }

    #[test]
    fn precedence_and_functions() {
        assert_eq!(eval_text("1 + 2 * 3 - 4 / 2"), vec![vec![5.0, 5.0]]);
        assert_eq!(eval_text("-2 ^ 2"), vec![vec![-4.0, -4.0]]);
        assert_eq!(eval_text("(1 + 2) * time"), vec![vec![0.0, 1.5]]);
        assert_eq!(eval_text("norm(a.x, 4)"), vec![vec![5.0, 32f64.sqrt()]]);
        assert_eq!(
            eval_text("max(a.x, 3.5) - min(a.x, 3.5)"),
            vec![vec![0.5, 0.5]]
        );
        assert_eq!(eval_text("1.5e1 + .5"), vec![vec![15.5, 15.5]]);
    }

    #[test]
    fn patterns_give_lanes_paired_in_order() {
        assert_eq!(
            eval_text("|jc.tau[*]| / 2"),
            vec![vec![0.5, 2.0], vec![1.0, 1.5]]
        );
        assert_eq!(
            eval_text("abs(jc.tau[*]) - jc.tau[*]"),
            vec![vec![0.0, 8.0], vec![4.0, 0.0]]
        );
        let e = Expr::parse("jc.tau[*] - a.x").unwrap();
        assert_eq!(
            e.patterns(),
            vec!["jc.tau[*]".to_string(), "a.x".to_string()]
        );
    }

    #[test]
    fn comparisons_and_logic_are_one_or_zero() {
        assert_eq!(eval_text("main.phase == 2"), vec![vec![0.0, 1.0]]);
        assert_eq!(
            eval_text("main.phase >= 1 and time > 0.1"),
            vec![vec![0.0, 1.0]]
        );
        assert_eq!(
            eval_text("main.phase == 1 or a.x == 4"),
            vec![vec![1.0, 1.0]]
        );
    }

    #[test]
    fn errors_name_the_problem() {
        let err = Expr::parse("abs(a.x").unwrap_err();
        assert!(err.contains("missing ')'"), "{err}");
        let err = Expr::parse("a.x +").unwrap_err();
        assert!(err.contains("unexpected end"), "{err}");
        let err = Expr::parse("a.x $ 2").unwrap_err();
        assert!(err.contains("unexpected '$'"), "{err}");
        let err = Expr::parse("min(a.x)").unwrap_err();
        assert!(err.contains("min takes 2"), "{err}");
        let err = Expr::parse("nope.y * 2")
            .unwrap()
            .evaluate(&table())
            .unwrap_err();
        assert!(err.contains("no recorded signal matches 'nope.y'"), "{err}");
        // `main.*` is no glob outside brackets: '*' there is multiplication, missing its operand.
        assert!(Expr::parse("jc.tau[*] - main.*").is_err());
        let t = Recorded::from_columns(
            ["jc.tau[1]", "jc.tau[2]", "jc.q[1]", "jc.q[2]", "jc.q[3]"]
                .map(String::from)
                .to_vec(),
            vec![vec![0.0]; 5],
            vec![0.0],
        );
        let one = Expr::parse("jc.tau[*] - jc.q[1]").unwrap().evaluate(&t);
        assert!(one.is_ok(), "one lane pairs with any number");
        let err = Expr::parse("jc.tau[*] - jc.q[*]")
            .unwrap()
            .evaluate(&t)
            .unwrap_err();
        assert!(err.contains("2 signals cannot be paired with 3"), "{err}");
    }

    #[test]
    fn deep_or_long_expressions_are_refused_not_overflowing_a_stack() {
        let nested =
            |open: &str, close: &str, n: usize| format!("{}1{}", open.repeat(n), close.repeat(n));
        for (text, needle) in [
            (nested("(", ")", 10_000), "MAX_EXPRESSION_TOKENS"),
            (nested("(", ")", 100), "MAX_EXPRESSION_NESTING = 64"),
            (nested("abs(", ")", 100), "MAX_EXPRESSION_NESTING"),
            (format!("{}1", "-".repeat(100_000)), "MAX_EXPRESSION_TOKENS"),
            (format!("{}1", "-".repeat(200)), "MAX_EXPRESSION_NESTING"),
            (vec!["2"; 200].join("^"), "MAX_EXPRESSION_NESTING"),
            (vec!["1"; 5_000].join(" + "), "MAX_EXPRESSION_TOKENS"),
        ] {
            let e = Expr::parse(&text).unwrap_err();
            assert!(e.contains(needle), "{}: {e}", &text[..20.min(text.len())]);
            assert!(e.len() < 300, "the message quotes the start only: {e}");
        }
        // Within the limits: parsed and evaluated.
        assert_eq!(eval_text(&nested("(", ")", 60)), vec![vec![1.0, 1.0]]);
        assert_eq!(
            eval_text(&vec!["1"; 400].join(" + ")),
            vec![vec![400.0, 400.0]]
        );
    }
}
