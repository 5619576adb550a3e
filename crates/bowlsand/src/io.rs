//! What every command shares: reading numbers from arguments or stdin lines,
//! printing them in shortest round-trip form, and answering failures with
//! `error: KIND: message` (per line in batch mode, on stderr with exit 2 otherwise).

use std::io::{BufRead, Write};

/// A failed request: a kind word (`invalid-input`, `out-of-reach`, …) and a message.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// One word naming the class of failure.
    pub kind: &'static str,
    /// What was wrong, with the value and where.
    pub message: String,
}

impl Failure {
    /// An `invalid-input` failure.
    pub fn invalid(message: impl Into<String>) -> Self {
        Failure {
            kind: "invalid-input",
            message: message.into(),
        }
    }

    /// The failure as `error: KIND: message`.
    pub fn line(&self) -> String {
        format!("error: {}: {}", self.kind, self.message)
    }

    /// The failure as a JSON object `{"error": {"kind", "message"}}`.
    pub fn json(&self) -> serde_json::Value {
        serde_json::json!({ "error": { "kind": self.kind, "message": self.message } })
    }
}

/// One answer, printable as text or JSON.
pub struct Answer {
    /// The text form: one or more lines without the final newline.
    pub text: String,
    /// The JSON form.
    pub json: serde_json::Value,
}

/// −0 as 0 (so neither text nor JSON shows a sign on zero); other values unchanged.
pub fn tidy(v: f64) -> f64 {
    if v == 0.0 { 0.0 } else { v }
}

/// A number in Rust's shortest round-trip form, with −0 printed as 0.
pub fn number(v: f64) -> String {
    format!("{}", tidy(v))
}

/// Numbers separated by single spaces.
pub fn numbers(values: impl IntoIterator<Item = f64>) -> String {
    values.into_iter().map(number).collect::<Vec<_>>().join(" ")
}

/// Parses `tokens` as exactly `names.len()` numbers (finite unless `allow_non_finite`),
/// naming the first bad one.
pub fn parse_numbers(tokens: &[&str], names: &[&str]) -> Result<Vec<f64>, Failure> {
    if tokens.len() != names.len() {
        return Err(Failure::invalid(format!(
            "expected {} numbers ({}), got {}",
            names.len(),
            names.join(" "),
            tokens.len()
        )));
    }
    tokens
        .iter()
        .zip(names)
        .map(|(t, name)| {
            let v: f64 = t
                .parse()
                .map_err(|_| Failure::invalid(format!("{name} is `{t}`, which is not a number")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(Failure::invalid(format!(
                    "{name} is {v}, which is not a finite number"
                )))
            }
        })
        .collect()
}

/// Runs `answer` once on the command-line tokens, or once per stdin line in batch
/// mode, and prints the results. Returns the process exit status: 0 when every
/// request was answered (batch lines that fail print their error in place), 2
/// when a single request failed.
pub fn serve(
    batch: bool,
    json: bool,
    args: &[String],
    mut answer: impl FnMut(&[&str]) -> Result<Answer, Failure>,
) -> anyhow::Result<i32> {
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if !batch {
        let tokens: Vec<&str> = args.iter().map(String::as_str).collect();
        return match answer(&tokens) {
            Ok(a) => {
                if json {
                    writeln!(out, "{}", a.json)?;
                } else {
                    writeln!(out, "{}", a.text)?;
                }
                Ok(0)
            }
            Err(f) => {
                if json {
                    writeln!(out, "{}", f.json())?;
                }
                out.flush()?;
                eprintln!("{}", f.line());
                Ok(2)
            }
        };
    }
    if !args.is_empty() {
        let f = Failure::invalid(format!(
            "--batch reads its inputs from stdin, but {} argument(s) were given",
            args.len()
        ));
        eprintln!("{}", f.line());
        return Ok(2);
    }
    for line in std::io::stdin().lock().lines() {
        let line = line?;
        let tokens: Vec<&str> = line.split_whitespace().collect();
        let result = if tokens.is_empty() {
            Err(Failure::invalid("empty line"))
        } else {
            answer(&tokens)
        };
        match (result, json) {
            (Ok(a), false) => writeln!(out, "{}", a.text)?,
            (Ok(a), true) => writeln!(out, "{}", a.json)?,
            (Err(f), false) => writeln!(out, "{}", f.line())?,
            (Err(f), true) => writeln!(out, "{}", f.json())?,
        }
    }
    out.flush()?;
    Ok(0)
}
