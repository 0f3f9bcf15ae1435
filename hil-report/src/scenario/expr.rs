//! The check language of a scenario's `expect` list: a handful of forms,
//! each one line, parsed here into a [`Check`]. It is deliberately not a
//! general-purpose language: no arithmetic, no variables, no nesting
//! beyond `abs(...)` inside an aggregate. docs/SCENARIOS.md is the manual.
//!
//! ```text
//! check    := value | signal | first | fault | problem
//! value    := NAME test                          distance_m >= 2.9, status == completed
//! signal   := AGG "(" series ")" test [window]   max(abs(leg*_tau1)) < 350 for t in [1, 3)
//! first    := "first" "(" series CMP NUMBER ")" (test | "==" "never") [window]
//! fault    := "fault" [CODE] "on" "leg" N ["in" "ticks" interval]
//! problem  := "problem" KIND ["on" "leg" N] ["in" "ticks" interval]
//! series   := COLUMN | "abs" "(" COLUMN ")"     COLUMN: a ticks.csv column; legN_ or leg*_
//! test     := CMP value | "in" interval
//! window   := "for" "t" "in" interval           seconds, on the column t
//! interval := ("[" | "(") NUMBER "," NUMBER ("]" | ")")
//! CMP      := < | <= | > | >= | == | !=
//! AGG      := max | min | mean | rms
//! ```

use std::fmt;

/// The forms of a check, in words: the "allowed" of every parse error.
pub const FORMS: &str = "a check is one of: SUMMARY_VALUE OP VALUE (distance_m >= 2.9, tracking.foot_rms_m < 0.03, status == completed); SUMMARY_VALUE in [LO, HI]; AGG(COLUMN) OP X [for t in [T0, T1)] with AGG one of max, min, mean, rms and COLUMN a ticks.csv column or abs(COLUMN), legN_ or leg*_ for every leg (max(abs(leg*_tau1)) < 350 for t in [1, 3)); first(COLUMN OP X) OP T, or == never (first(body_x >= 1) in [0.9, 1.2]); fault [CODE] on leg N [in ticks [K0, K1]] (fault WATCHDOG on leg 3 in ticks [2000, 2010]); problem KIND [on leg N] [in ticks [K0, K1]] (problem sensor_out_of_range); OP is one of <, <=, >, >=, ==, != (docs/SCENARIOS.md)";

/// A comparison operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cmp {
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// `==`
    Eq,
    /// `!=`
    Ne,
}

impl Cmp {
    /// The operator as written.
    pub fn symbol(self) -> &'static str {
        match self {
            Cmp::Lt => "<",
            Cmp::Le => "<=",
            Cmp::Gt => ">",
            Cmp::Ge => ">=",
            Cmp::Eq => "==",
            Cmp::Ne => "!=",
        }
    }

    /// `a OP b` for numbers; NaN satisfies nothing but `!=`.
    pub fn holds(self, a: f64, b: f64) -> bool {
        match self {
            Cmp::Lt => a < b,
            Cmp::Le => a <= b,
            Cmp::Gt => a > b,
            Cmp::Ge => a >= b,
            Cmp::Eq => a == b,
            Cmp::Ne => a != b,
        }
    }

    /// Whether the operator only says equal or not (the one kind allowed for words).
    pub fn is_equality(self) -> bool {
        matches!(self, Cmp::Eq | Cmp::Ne)
    }
}

/// An interval of numbers, each end open or closed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// `[`: the lower end belongs to it.
    pub lo_closed: bool,
    /// `]`: the upper end belongs to it.
    pub hi_closed: bool,
}

impl Interval {
    /// Whether `x` lies in it (NaN never does).
    pub fn contains(&self, x: f64) -> bool {
        let above = if self.lo_closed {
            x >= self.lo
        } else {
            x > self.lo
        };
        let below = if self.hi_closed {
            x <= self.hi
        } else {
            x < self.hi
        };
        above && below
    }
}

impl fmt::Display for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}{}, {}{}",
            if self.lo_closed { '[' } else { '(' },
            self.lo,
            self.hi,
            if self.hi_closed { ']' } else { ')' }
        )
    }
}

/// A value a summary entry is compared with.
#[derive(Debug, Clone, PartialEq)]
pub enum Literal {
    /// A number.
    Number(f64),
    /// `true` or `false`.
    Bool(bool),
    /// A word or a quoted text (`completed`, `"08bb42c3..."`).
    Text(String),
}

impl fmt::Display for Literal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Literal::Number(x) => write!(f, "{x}"),
            Literal::Bool(b) => write!(f, "{b}"),
            Literal::Text(t) => write!(f, "{t}"),
        }
    }
}

/// What a value is held to.
#[derive(Debug, Clone, PartialEq)]
pub enum Test {
    /// `OP VALUE`.
    Cmp(Cmp, Literal),
    /// `in [LO, HI]` (any ends open or closed).
    In(Interval),
}

impl fmt::Display for Test {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Test::Cmp(op, v) => write!(f, "{} {v}", op.symbol()),
            Test::In(i) => write!(f, "in {i}"),
        }
    }
}

/// Which legs a column names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Legs {
    /// A body or energy column (`t`, `body_x`, `energy_kinetic`).
    Body,
    /// One leg's column (`leg3_fy`), 1-based.
    One(u8),
    /// Every leg's (`leg*_fy`).
    All,
}

/// A series of ticks.csv values: a column, or its absolute value.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Series {
    /// The column as written (`leg*_tau1`, `body_x`).
    pub column: String,
    /// The legs it names.
    pub legs: Legs,
    /// The column's name without the `legN_` prefix (for leg columns).
    pub base: String,
    /// `abs(...)`.
    pub abs: bool,
}

impl Series {
    /// The ticks.csv columns it reads, given the run's legs.
    pub fn columns(&self, n_legs: usize) -> Vec<(Option<u8>, String)> {
        match self.legs {
            Legs::Body => vec![(None, self.base.clone())],
            Legs::One(l) => vec![(Some(l), format!("leg{l}_{}", self.base))],
            Legs::All => (1..=n_legs as u8)
                .map(|l| (Some(l), format!("leg{l}_{}", self.base)))
                .collect(),
        }
    }
}

impl fmt::Display for Series {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.abs {
            write!(f, "abs({})", self.column)
        } else {
            write!(f, "{}", self.column)
        }
    }
}

/// How a series is reduced to one number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Agg {
    /// The largest value.
    Max,
    /// The smallest value.
    Min,
    /// The arithmetic mean.
    Mean,
    /// The root mean square.
    Rms,
}

impl Agg {
    /// The function's name.
    pub fn name(self) -> &'static str {
        match self {
            Agg::Max => "max",
            Agg::Min => "min",
            Agg::Mean => "mean",
            Agg::Rms => "rms",
        }
    }

    fn parse(word: &str) -> Option<Self> {
        match word {
            "max" => Some(Agg::Max),
            "min" => Some(Agg::Min),
            "mean" => Some(Agg::Mean),
            "rms" => Some(Agg::Rms),
            _ => None,
        }
    }
}

/// One parsed check.
#[derive(Debug, Clone, PartialEq)]
pub enum Check {
    /// A summary value held to a test.
    Value {
        /// Its name ([`hil_engine::values::VALUES`]: `tracking.foot_rms_m`, `peak_torque_nm[0]`).
        path: String,
        /// The test.
        test: Test,
    },
    /// An aggregate of a series over a time window.
    Signal {
        /// The aggregate.
        agg: Agg,
        /// The series.
        series: Series,
        /// The test of the aggregate.
        test: Test,
        /// The time window [s] (None: the whole run).
        window: Option<Interval>,
    },
    /// The first time a series satisfies a condition.
    First {
        /// The series.
        series: Series,
        /// The condition's operator.
        cmp: Cmp,
        /// The condition's threshold.
        threshold: f64,
        /// The test of the time [s]; None: `== never`.
        test: Option<Test>,
        /// The time window [s] searched (None: the whole run).
        window: Option<Interval>,
    },
    /// A fault a leg reports (in summary.json's `faults`).
    Fault {
        /// The fault's name (`WATCHDOG`); None: any fault.
        code: Option<String>,
        /// The leg, 1-based.
        leg: u8,
        /// The ticks it must fall in (the tick the leg reported it).
        ticks: Option<Interval>,
    },
    /// A problem of the run (summary.json's `problems`) of a kind.
    Problem {
        /// The kind ([`hil_engine::summary::PROBLEM_KINDS`]).
        kind: String,
        /// The leg it must concern, 1-based; None: any or none.
        leg: Option<u8>,
        /// The ticks its first tick must fall in.
        ticks: Option<Interval>,
    },
}

/// A token of a check.
#[derive(Debug, Clone, PartialEq)]
enum Tok {
    /// A word, path or number as written.
    Word(String),
    /// A quoted text.
    Quoted(String),
    /// An operator.
    Op(Cmp),
    /// `(`, `)`, `[`, `]`, `,`.
    Punct(char),
}

impl fmt::Display for Tok {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Tok::Word(w) => write!(f, "{w}"),
            Tok::Quoted(q) => write!(f, "{q:?}"),
            Tok::Op(c) => write!(f, "{}", c.symbol()),
            Tok::Punct(c) => write!(f, "{c}"),
        }
    }
}

fn word_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '*' | '+' | '-' | ':')
}

fn tokens(text: &str) -> Result<Vec<Tok>, String> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if matches!(c, '(' | ')' | '[' | ']' | ',') {
            out.push(Tok::Punct(c));
            i += 1;
        } else if matches!(c, '<' | '>' | '=' | '!') {
            let two = chars.get(i + 1) == Some(&'=');
            let op = match (c, two) {
                ('<', false) => Cmp::Lt,
                ('<', true) => Cmp::Le,
                ('>', false) => Cmp::Gt,
                ('>', true) => Cmp::Ge,
                ('=', true) => Cmp::Eq,
                ('!', true) => Cmp::Ne,
                _ => {
                    return Err(format!(
                        "`{c}` alone is no operator (use <, <=, >, >=, == or !=)"
                    ))
                }
            };
            out.push(Tok::Op(op));
            i += 1 + usize::from(two);
        } else if c == '"' || c == '\'' {
            let end = chars[i + 1..]
                .iter()
                .position(|&d| d == c)
                .ok_or_else(|| format!("a text opened with {c} is not closed"))?;
            out.push(Tok::Quoted(chars[i + 1..i + 1 + end].iter().collect()));
            i += end + 2;
        } else if word_char(c) {
            let mut w = String::new();
            while i < chars.len() {
                if word_char(chars[i]) {
                    w.push(chars[i]);
                    i += 1;
                } else if chars[i] == '[' {
                    // An index glued to a path (`peak_torque_nm[0]`); an
                    // interval has a comma and follows a space.
                    let digits: String = chars[i + 1..]
                        .iter()
                        .take_while(|d| d.is_ascii_digit())
                        .collect();
                    if digits.is_empty() || chars.get(i + 1 + digits.len()) != Some(&']') {
                        break;
                    }
                    w.push('[');
                    w.push_str(&digits);
                    w.push(']');
                    i += digits.len() + 2;
                } else {
                    break;
                }
            }
            out.push(Tok::Word(w));
        } else {
            return Err(format!("unexpected character {c:?}"));
        }
    }
    Ok(out)
}

/// Parses a number as written in a check (no `inf`, no `nan`).
fn number(w: &str) -> Option<f64> {
    let first = w.chars().next()?;
    if !(first.is_ascii_digit() || matches!(first, '-' | '+' | '.')) {
        return None;
    }
    w.parse::<f64>().ok().filter(|x| x.is_finite())
}

struct Parser {
    toks: Vec<Tok>,
    at: usize,
}

impl Parser {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.at)
    }

    fn next(&mut self) -> Option<Tok> {
        let t = self.toks.get(self.at).cloned();
        self.at += 1;
        t
    }

    fn found(&self) -> String {
        match self.toks.get(self.at) {
            Some(t) => format!("`{t}`"),
            None => "the end".into(),
        }
    }

    fn expect_punct(&mut self, c: char, what: &str) -> Result<(), String> {
        match self.peek() {
            Some(Tok::Punct(p)) if *p == c => {
                self.at += 1;
                Ok(())
            }
            _ => Err(format!("expected `{c}` {what}, found {}", self.found())),
        }
    }

    fn expect_word(&mut self, w: &str, what: &str) -> Result<(), String> {
        match self.peek() {
            Some(Tok::Word(x)) if x == w => {
                self.at += 1;
                Ok(())
            }
            _ => Err(format!("expected `{w}` {what}, found {}", self.found())),
        }
    }

    fn is_word(&self, w: &str) -> bool {
        matches!(self.peek(), Some(Tok::Word(x)) if x == w)
    }

    fn number(&mut self, what: &str) -> Result<f64, String> {
        match self.peek() {
            Some(Tok::Word(w)) => match number(w) {
                Some(x) => {
                    self.at += 1;
                    Ok(x)
                }
                None => Err(format!("expected a number {what}, found `{w}`")),
            },
            _ => Err(format!("expected a number {what}, found {}", self.found())),
        }
    }

    fn interval(&mut self, what: &str) -> Result<Interval, String> {
        let lo_closed = match self.next() {
            Some(Tok::Punct('[')) => true,
            Some(Tok::Punct('(')) => false,
            _ => {
                self.at -= 1;
                return Err(format!(
                    "expected an interval {what} ([LO, HI], [LO, HI), (LO, HI] or (LO, HI)), found {}",
                    self.found()
                ));
            }
        };
        let lo = self.number(&format!("as the interval's lower end {what}"))?;
        self.expect_punct(',', "between the interval's ends")?;
        let hi = self.number(&format!("as the interval's upper end {what}"))?;
        let hi_closed = match self.next() {
            Some(Tok::Punct(']')) => true,
            Some(Tok::Punct(')')) => false,
            _ => {
                self.at -= 1;
                return Err(format!(
                    "expected `]` or `)` to close the interval, found {}",
                    self.found()
                ));
            }
        };
        let i = Interval {
            lo,
            hi,
            lo_closed,
            hi_closed,
        };
        if lo > hi || (lo == hi && !(lo_closed && hi_closed)) {
            return Err(format!("the interval {i} is empty"));
        }
        Ok(i)
    }

    fn literal(&mut self) -> Result<Literal, String> {
        match self.next() {
            Some(Tok::Word(w)) => Ok(match (number(&w), w.as_str()) {
                (Some(x), _) => Literal::Number(x),
                (None, "true") => Literal::Bool(true),
                (None, "false") => Literal::Bool(false),
                (None, _) => Literal::Text(w),
            }),
            Some(Tok::Quoted(q)) => Ok(Literal::Text(q)),
            _ => {
                self.at -= 1;
                Err(format!(
                    "expected a value (a number, true, false, a word or a quoted text), found {}",
                    self.found()
                ))
            }
        }
    }

    fn test(&mut self, what: &str) -> Result<Test, String> {
        match self.peek() {
            Some(Tok::Op(op)) => {
                let op = *op;
                self.at += 1;
                Ok(Test::Cmp(op, self.literal()?))
            }
            Some(Tok::Word(w)) if w == "in" => {
                self.at += 1;
                Ok(Test::In(self.interval(what)?))
            }
            _ => Err(format!(
                "expected a comparison (<, <=, >, >=, ==, != or in [LO, HI]) after {what}, found {}",
                self.found()
            )),
        }
    }

    fn window(&mut self) -> Result<Option<Interval>, String> {
        if !self.is_word("for") {
            return Ok(None);
        }
        self.at += 1;
        self.expect_word("t", "after `for` (the window is a time: for t in [T0, T1))")?;
        self.expect_word("in", "after `for t`")?;
        Ok(Some(self.interval("for the time window [s]")?))
    }

    fn series(&mut self) -> Result<Series, String> {
        let abs = self.is_word("abs");
        if abs {
            self.at += 1;
            self.expect_punct('(', "after abs")?;
        }
        let column = match self.next() {
            Some(Tok::Word(w)) if number(&w).is_none() => w,
            _ => {
                self.at -= 1;
                return Err(format!(
                    "expected a ticks.csv column (such as leg1_tau1, leg*_fy, body_x), found {}",
                    self.found()
                ));
            }
        };
        if abs {
            self.expect_punct(')', "to close abs(")?;
        }
        let (legs, base) = split_leg(&column)?;
        Ok(Series {
            column,
            legs,
            base,
            abs,
        })
    }

    fn end(&self) -> Result<(), String> {
        match self.peek() {
            None => Ok(()),
            Some(_) => Err(format!("unexpected {} after the check", self.found())),
        }
    }
}

/// `leg3_fy` -> (One(3), "fy"); `leg*_fy` -> (All, "fy"); `body_x` -> (Body, "body_x").
fn split_leg(column: &str) -> Result<(Legs, String), String> {
    let Some(rest) = column.strip_prefix("leg") else {
        return Ok((Legs::Body, column.to_string()));
    };
    let Some((n, base)) = rest.split_once('_') else {
        return Ok((Legs::Body, column.to_string()));
    };
    if n == "*" {
        return Ok((Legs::All, base.to_string()));
    }
    match n.parse::<u8>() {
        Ok(l) if l >= 1 && !n.starts_with('0') => Ok((Legs::One(l), base.to_string())),
        _ if n.bytes().all(|b| b.is_ascii_digit()) => Err(format!(
            "{column}: legs are numbered from 1 (leg1_..., or leg*_ for every leg)"
        )),
        _ => Ok((Legs::Body, column.to_string())),
    }
}

/// Whether `text` is written as a summary value's name: `a.b[2].c`.
fn path(text: &str) -> Result<(), String> {
    for part in text.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        let ok = !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !ok {
            return Err(format!(
                "`{text}` is no summary value's name (names of letters, digits and _, joined by dots, with [i] for a list element: tracking.foot_rms_m, peak_torque_nm[0])"
            ));
        }
        while let Some(r) = rest.strip_prefix('[') {
            let (i, after) = r.split_once(']').unwrap_or((r, ""));
            i.parse::<usize>()
                .map_err(|_| format!("`{text}`: a list element is written [i], i = 0, 1, ..."))?;
            rest = after;
        }
    }
    Ok(())
}

/// Parses one check (its text as written in `expect`).
pub fn parse(text: &str) -> Result<Check, String> {
    let toks = tokens(text)?;
    if toks.is_empty() {
        return Err("the check is empty".into());
    }
    let mut p = Parser { toks, at: 0 };
    let head = match p.peek() {
        Some(Tok::Word(w)) => w.clone(),
        _ => return Err(format!("a check starts with a name, found {}", p.found())),
    };
    let call = matches!(p.toks.get(1), Some(Tok::Punct('(')));
    let check = if head == "fault" && !call {
        p.at += 1;
        fault(&mut p)?
    } else if head == "problem" && !call {
        p.at += 1;
        problem(&mut p)?
    } else if call {
        p.at += 2;
        if head == "first" {
            let series = p.series()?;
            let cmp = match p.next() {
                Some(Tok::Op(op)) => op,
                _ => {
                    p.at -= 1;
                    return Err(format!(
                        "first(COLUMN OP X): expected an operator after {series}, found {}",
                        p.found()
                    ));
                }
            };
            let threshold = p.number("as the threshold of first(...)")?;
            p.expect_punct(')', "to close first(")?;
            let test = if matches!(p.peek(), Some(Tok::Op(Cmp::Eq)))
                && matches!(p.toks.get(p.at + 1), Some(Tok::Word(w)) if w == "never")
            {
                p.at += 2;
                None
            } else {
                let t = p.test("first(...)")?;
                if let Test::Cmp(_, l) = &t {
                    if !matches!(l, Literal::Number(_)) {
                        return Err(format!(
                            "first(...) is a time [s]: compare it with a number or `== never`, not `{l}`"
                        ));
                    }
                }
                Some(t)
            };
            let window = p.window()?;
            Check::First {
                series,
                cmp,
                threshold,
                test,
                window,
            }
        } else {
            let agg = Agg::parse(&head).ok_or_else(|| {
                format!("unknown function `{head}`: the functions are max, min, mean, rms, first (abs inside them)")
            })?;
            let series = p.series()?;
            p.expect_punct(')', &format!("to close {head}("))?;
            let test = p.test(&format!("{head}(...)"))?;
            if let Test::Cmp(_, l) = &test {
                if !matches!(l, Literal::Number(_)) {
                    return Err(format!(
                        "{head}(...) is a number: compare it with a number, not `{l}`"
                    ));
                }
            }
            let window = p.window()?;
            Check::Signal {
                agg,
                series,
                test,
                window,
            }
        }
    } else {
        p.at += 1;
        path(&head)?;
        let test = p.test(&format!("`{head}`"))?;
        if let Test::Cmp(op, Literal::Text(_) | Literal::Bool(_)) = &test {
            if !op.is_equality() {
                return Err(format!(
                    "a word or true/false is compared with == or !=, not {}",
                    op.symbol()
                ));
            }
        }
        if p.is_word("for") {
            return Err(format!(
                "`for t in ...` windows a ticks.csv column inside max, min, mean, rms or first; `{head}` is a summary value of the whole run"
            ));
        }
        Check::Value { path: head, test }
    };
    p.end()?;
    Ok(check)
}

fn fault(p: &mut Parser) -> Result<Check, String> {
    let code = match p.peek() {
        Some(Tok::Word(w)) if w != "on" => {
            let w = w.clone();
            let known: Vec<&str> = protocol::FaultCode::ALL
                .iter()
                .filter(|f| **f != protocol::FaultCode::None)
                .map(|f| f.name())
                .collect();
            if !known.contains(&w.as_str()) {
                return Err(format!(
                    "unknown fault `{w}`: the faults are {}",
                    known.join(", ")
                ));
            }
            p.at += 1;
            Some(w)
        }
        _ => None,
    };
    p.expect_word("on", "in `fault [CODE] on leg N`")?;
    p.expect_word("leg", "in `fault [CODE] on leg N`")?;
    let leg = leg(p)?;
    let ticks = ticks(p)?;
    Ok(Check::Fault { code, leg, ticks })
}

fn leg(p: &mut Parser) -> Result<u8, String> {
    match p.next() {
        Some(Tok::Word(w)) => w
            .parse::<u8>()
            .ok()
            .filter(|l| *l >= 1)
            .ok_or_else(|| format!("expected a leg number (1, 2, ...), found `{w}`")),
        _ => {
            p.at -= 1;
            Err(format!("expected a leg number, found {}", p.found()))
        }
    }
}

/// `in ticks [K0, K1]`, if it follows.
fn ticks(p: &mut Parser) -> Result<Option<Interval>, String> {
    if !p.is_word("in") {
        return Ok(None);
    }
    p.at += 1;
    p.expect_word(
        "ticks",
        "after `in` (the window is in ticks: in ticks [K0, K1])",
    )?;
    Ok(Some(p.interval("of ticks")?))
}

fn problem(p: &mut Parser) -> Result<Check, String> {
    let kinds = hil_engine::summary::PROBLEM_KINDS;
    let kind = match p.next() {
        Some(Tok::Word(w)) if kinds.contains(&w.as_str()) => w,
        t => {
            let found = t.map_or("the end".to_string(), |t| format!("`{t}`"));
            return Err(format!(
                "expected a problem kind after `problem`, found {found}: the kinds are {}",
                kinds.join(", ")
            ));
        }
    };
    let leg = if p.is_word("on") {
        p.at += 1;
        p.expect_word("leg", "in `problem KIND on leg N`")?;
        Some(leg(p)?)
    } else {
        None
    };
    let ticks = ticks(p)?;
    Ok(Check::Problem { kind, leg, ticks })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_checks() {
        let c = parse("distance_m >= 2.9").unwrap();
        assert_eq!(
            c,
            Check::Value {
                path: "distance_m".into(),
                test: Test::Cmp(Cmp::Ge, Literal::Number(2.9)),
            }
        );
        let Check::Value { path, test } = parse("peak_torque_nm[0] in [100, 2e2)").unwrap() else {
            panic!()
        };
        assert_eq!(path, "peak_torque_nm[0]");
        assert_eq!(test.to_string(), "in [100, 200)");
        let Check::Value { test, .. } = parse("status == completed").unwrap() else {
            panic!()
        };
        assert_eq!(test, Test::Cmp(Cmp::Eq, Literal::Text("completed".into())));
        let Check::Value { test, .. } = parse("log_sha256 != \"08bb42c3\"").unwrap() else {
            panic!()
        };
        assert_eq!(test, Test::Cmp(Cmp::Ne, Literal::Text("08bb42c3".into())));
        assert!(parse("tracking.foot_rms_m<0.03").is_ok());
        assert!(parse("bus.frames_rejected == -1").is_ok());
    }

    #[test]
    fn signal_first_and_fault_checks() {
        let Check::Signal {
            agg,
            series,
            test,
            window,
        } = parse("max(abs(leg*_tau1)) < 350 for t in [1, 3)").unwrap()
        else {
            panic!()
        };
        assert_eq!(agg, Agg::Max);
        assert_eq!(
            (series.legs, series.base.as_str(), series.abs),
            (Legs::All, "tau1", true)
        );
        assert_eq!(test, Test::Cmp(Cmp::Lt, Literal::Number(350.0)));
        assert_eq!(window.unwrap().to_string(), "[1, 3)");
        let Check::First {
            series,
            cmp,
            threshold,
            test,
            window,
        } = parse("first(body_x >= 1.0) in [0.9, 1.2]").unwrap()
        else {
            panic!()
        };
        assert_eq!((series.legs, cmp, threshold), (Legs::Body, Cmp::Ge, 1.0));
        assert!(test.is_some() && window.is_none());
        let Check::First { test, .. } = parse("first(leg3_fault != 0) == never").unwrap() else {
            panic!()
        };
        assert_eq!(test, None);
        assert_eq!(
            parse("fault WATCHDOG on leg 3 in ticks [2000, 2010]").unwrap(),
            Check::Fault {
                code: Some("WATCHDOG".into()),
                leg: 3,
                ticks: Some(Interval {
                    lo: 2000.0,
                    hi: 2010.0,
                    lo_closed: true,
                    hi_closed: true
                }),
            }
        );
        assert_eq!(
            parse("fault on leg 2").unwrap(),
            Check::Fault {
                code: None,
                leg: 2,
                ticks: None
            }
        );
        assert_eq!(
            parse("problem sensor_out_of_range on leg 4 in ticks [0, 100)").unwrap(),
            Check::Problem {
                kind: "sensor_out_of_range".into(),
                leg: Some(4),
                ticks: Some(Interval {
                    lo: 0.0,
                    hi: 100.0,
                    lo_closed: true,
                    hi_closed: false
                }),
            }
        );
        assert_eq!(
            parse("problem missing_commands").unwrap(),
            Check::Problem {
                kind: "missing_commands".into(),
                leg: None,
                ticks: None
            }
        );
    }

    #[test]
    fn mistakes_say_what_is_wrong() {
        let e = |t: &str| parse(t).unwrap_err();
        assert!(e("median(leg1_fy) > 3").contains("unknown function `median`"));
        assert!(e("distance_m = 3").contains("`=` alone"));
        assert!(e("distance_m").contains("expected a comparison"));
        assert!(e("distance_m > 3 for t in [0, 1)").contains("summary value"));
        assert!(e("max(leg1_fy) < 3 for t in [2, 1)").contains("empty"));
        assert!(e("max(leg1_fy) < 3 for x in [0, 1)").contains("expected `t`"));
        assert!(e("max(leg1_fy) < big").contains("compare it with a number"));
        assert!(e("status < completed").contains("== or !="));
        assert!(e("fault WATCHDG on leg 3").contains("the faults are"));
        assert!(e("fault on leg 0").contains("leg number"));
        assert!(e("max(leg0_fy) < 3").contains("numbered from 1"));
        assert!(e("distance_m > 3 extra").contains("unexpected `extra`"));
        assert!(e("").contains("empty"));
        assert!(e("max(abs(leg1_fy) < 3").contains("expected `)`"));
        assert!(e("x > 'open").contains("not closed"));
        assert!(e("a..b > 1").contains("summary value's name"));
        assert!(e("problem leg_faults").contains("the kinds are leg_fault, "));
        assert!(e("problem").contains("found the end"));
    }
}
