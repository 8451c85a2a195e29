//! Units and quantities typed on the command line: `--set m_cargo=450kg`, `--t-end 10s`.
//!
//! `.emtm` files get their units from the grammar (`ast::UnitExpr`); this is the same unit
//! syntax for plain strings, so the binary does not need the parser. Errors are strings
//! because there is no source span to point at; the binary prints them next to the argument.
//!
//! A unit is symbols joined by `*` (or `·`) and `/`, each with an optional power: `kN*m`,
//! `m/s^2`, `N*s/m`, `1/s`, `s^-1`, and a fraction in parentheses, `Pa^(1/2)`, as diagnostics
//! print the dimensions of roots. Every factor after a `/` is divided. A `*` after a
//! `/` is rejected: `W/m*K` reads as W·K/m to a parser and as W/(m·K) to most people, so the
//! user has to write `W/m/K` or `W*K/m`.

use super::catalog::{Unit, lookup_symbol};
use super::mistakes::suggest_unit;
use super::rational::Rational;

/// The unit a string such as `kN*m`, `L/min` or `1/s` denotes.
pub fn parse_unit_str(text: &str) -> Result<Unit, String> {
    let mut scanner = Scanner::new(text);
    scanner.skip_whitespace();
    if scanner.is_at_end() {
        return Err("expected a unit, found nothing".to_owned());
    }
    let mut unit = scanner.factor()?;
    let mut seen_division = false;
    loop {
        scanner.skip_whitespace();
        let Some(operator) = scanner.peek() else {
            return Ok(unit);
        };
        let is_division = match operator {
            '*' | '·' => false,
            '/' => true,
            _ if operator.is_alphanumeric() => {
                return Err(format!(
                    "units are joined with `*` or `/`: write `{}`",
                    text.split_whitespace().collect::<Vec<_>>().join("*")
                ));
            }
            _ => return Err(format!("unexpected `{operator}` in unit `{text}`")),
        };
        if seen_division && !is_division {
            return Err(format!(
                "`*` after `/` is ambiguous in `{text}`: write every divided unit after its own \
                 `/`, as in `W/m/K`"
            ));
        }
        seen_division |= is_division;
        scanner.bump();
        scanner.skip_whitespace();
        let factor = scanner.factor()?;
        let combined = if is_division {
            unit.checked_div(factor)
        } else {
            unit.checked_mul(factor)
        };
        unit = combined.ok_or_else(|| format!("unit `{text}` is out of range"))?;
    }
}

/// A number with an optional unit: `450kg`, `450 kg`, `1.5e3 N*m`, `10 ms`, `0.3`.
///
/// Returns the number as written and its unit (dimensionless when there is none); the SI value
/// is `unit.to_si(value)`.
pub fn parse_quantity(text: &str) -> Result<(f64, Unit), String> {
    let trimmed = text.trim();
    let number_len = number_prefix_len(trimmed);
    if number_len == 0 {
        return Err(format!("expected a number at the start of `{trimmed}`"));
    }
    let (number_text, unit_text) = trimmed.split_at(number_len);
    let value: f64 = number_text
        .parse()
        .map_err(|_| format!("`{number_text}` is not a number"))?;
    let unit_text = unit_text.trim_start();
    if unit_text.is_empty() {
        return Ok((value, Unit::DIMENSIONLESS));
    }
    let unit = parse_unit_str(unit_text)?;
    Ok((value, unit))
}

/// The length of the decimal literal `text` starts with: sign, digits, fraction, exponent.
/// An `e` only belongs to the number when digits follow, so `5em` is 5 followed by `em`.
fn number_prefix_len(text: &str) -> usize {
    let bytes = text.as_bytes();
    let count_digits = |from: usize| {
        bytes[from..]
            .iter()
            .take_while(|byte| byte.is_ascii_digit())
            .count()
    };
    let mut end = usize::from(matches!(bytes.first(), Some(b'+' | b'-')));
    let n_integer_digits = count_digits(end);
    end += n_integer_digits;
    let mut n_fraction_digits = 0;
    if bytes.get(end) == Some(&b'.') {
        n_fraction_digits = count_digits(end + 1);
        end += 1 + n_fraction_digits;
    }
    if n_integer_digits + n_fraction_digits == 0 {
        return 0;
    }
    if matches!(bytes.get(end), Some(b'e' | b'E')) {
        let sign_len = usize::from(matches!(bytes.get(end + 1), Some(b'+' | b'-')));
        let n_exponent_digits = count_digits(end + 1 + sign_len);
        if n_exponent_digits > 0 {
            end += 1 + sign_len + n_exponent_digits;
        }
    }
    end
}

/// A cursor over the unit text, one character at a time.
struct Scanner<'text> {
    text: &'text str,
    position: usize,
}

impl<'text> Scanner<'text> {
    fn new(text: &'text str) -> Scanner<'text> {
        Scanner { text, position: 0 }
    }

    fn rest(&self) -> &'text str {
        &self.text[self.position..]
    }

    fn peek(&self) -> Option<char> {
        self.rest().chars().next()
    }

    fn is_at_end(&self) -> bool {
        self.position == self.text.len()
    }

    fn bump(&mut self) {
        if let Some(character) = self.peek() {
            self.position += character.len_utf8();
        }
    }

    fn skip_whitespace(&mut self) {
        while self.peek().is_some_and(char::is_whitespace) {
            self.bump();
        }
    }

    fn take_while(&mut self, keep: impl Fn(char) -> bool) -> &'text str {
        let start = self.position;
        while self.peek().is_some_and(&keep) {
            self.bump();
        }
        &self.text[start..self.position]
    }

    /// `symbol` or `symbol^power`, where the power may be negative or parenthesised, and a
    /// parenthesised power may be a fraction: `m^-2`, `s^(-1)`, `Pa^(1/2)`.
    fn factor(&mut self) -> Result<Unit, String> {
        let symbol = match self.peek() {
            Some(character) if is_symbol_start(character) => self
                .take_while(|character| is_symbol_start(character) || character.is_ascii_digit()),
            Some(character) if character.is_ascii_digit() => {
                self.take_while(|character| character.is_ascii_digit())
            }
            Some(character) => return Err(format!("expected a unit symbol, found `{character}`")),
            None => return Err("expected a unit symbol after the operator".to_owned()),
        };
        let unit = lookup_symbol(symbol).ok_or_else(|| unknown_unit_message(symbol))?;
        self.skip_whitespace();
        if self.peek() != Some('^') {
            return Ok(unit);
        }
        self.bump();
        self.skip_whitespace();
        let power = self.power()?;
        unit.checked_pow(power).ok_or_else(|| {
            if power.is_integer() {
                format!("`{symbol}^{power}` is out of range")
            } else {
                format!("`{symbol}^({power})` is out of range")
            }
        })
    }

    fn power(&mut self) -> Result<Rational, String> {
        let is_parenthesised = self.peek() == Some('(');
        if is_parenthesised {
            self.bump();
        }
        let numerator = self.integer()?;
        let mut denominator = 1;
        if is_parenthesised && self.peek() == Some('/') {
            self.bump();
            denominator = self.integer()?;
        }
        let power = Rational::new(i64::from(numerator), i64::from(denominator))
            .ok_or_else(|| format!("the power `{numerator}/{denominator}` is not a fraction"))?;
        if is_parenthesised {
            if self.peek() != Some(')') {
                return Err(format!("expected `)` after the power `{power}`"));
            }
            self.bump();
        }
        Ok(power)
    }

    /// An optionally negative integer, as in a power.
    fn integer(&mut self) -> Result<i32, String> {
        let start = self.position;
        if self.peek() == Some('-') {
            self.bump();
        }
        self.take_while(|character| character.is_ascii_digit());
        let text = &self.text[start..self.position];
        text.parse::<i32>().map_err(|_| {
            format!(
                "expected an integer power after `^`, found `{}`",
                self.rest()
            )
        })
    }
}

fn is_symbol_start(character: char) -> bool {
    character.is_alphabetic() || character == '°'
}

fn unknown_unit_message(symbol: &str) -> String {
    match suggest_unit(symbol) {
        Some(suggestion) => {
            let mut message = format!(
                "unknown unit `{symbol}`: did you mean `{}`?",
                suggestion.replacement
            );
            if let Some(note) = suggestion.note {
                message.push_str(" (");
                message.push_str(note);
                message.push(')');
            }
            message
        }
        None => format!("unknown unit `{symbol}`"),
    }
}
