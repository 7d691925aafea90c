//! Reading typed values from TOML tables, with errors that name the file, the key path, the
//! value and what is allowed, and "did you mean" for unknown keys.

use thiserror::Error;
use toml::{Table, Value};

use super::schema::{MAX_SPEEDS, range, schema};

/// Why a problem file was refused.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ProblemError {
    /// The file could not be read.
    #[error("{file}: cannot read: {message}")]
    Read {
        /// The file.
        file: String,
        /// The system's reason.
        message: String,
    },
    /// The file is not TOML.
    #[error("{file}: not valid TOML: {message}")]
    Syntax {
        /// The file.
        file: String,
        /// The parser's message, with line and column.
        message: String,
    },
    /// A key the table does not have.
    #[error("{file}: unknown key `{key}`{hint}")]
    UnknownKey {
        /// The file.
        file: String,
        /// The key path.
        key: String,
        /// "did you mean", or the keys allowed.
        hint: String,
    },
    /// A required key is absent.
    #[error("{file}: missing key `{key}`: {what}")]
    Missing {
        /// The file.
        file: String,
        /// The key path.
        key: String,
        /// What it stands for.
        what: String,
    },
    /// A value outside what the key allows.
    #[error("{file}: key `{key}` = {value} is not allowed: {allowed}")]
    Invalid {
        /// The file.
        file: String,
        /// The key path.
        key: String,
        /// The value given.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// Keys that exclude each other were given together.
    #[error("{file}: keys {keys} were given together: {why}")]
    Conflict {
        /// The file.
        file: String,
        /// The keys.
        keys: String,
        /// Why only one may be given.
        why: String,
    },
}

/// Parses TOML text; a syntax error gives line and column.
pub(crate) fn parse_table(text: &str, file: &str) -> Result<Table, ProblemError> {
    text.parse::<Table>().map_err(|e| ProblemError::Syntax {
        file: file.to_string(),
        message: e.to_string().trim_end().to_string(),
    })
}

/// Levenshtein distance, for "did you mean".
fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (
        a.to_lowercase().chars().collect(),
        b.to_lowercase().chars().collect(),
    );
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            cur[j] = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
        }
        prev = cur;
    }
    prev[b.len()]
}

pub(crate) fn suggestion(key: &str, allowed: &[&str]) -> String {
    let best = allowed.iter().map(|k| (edit_distance(key, k), *k)).min();
    match best {
        Some((d, k)) if d <= 3.max(key.len() / 3) => format!(" (did you mean `{k}`?)"),
        _ => format!(" (allowed here: {})", allowed.join(", ")),
    }
}

/// The schema's name of a key path: list indices dropped, and a design load case's tables
/// read as the problem's own (`design.case[0].irregularity.seed` is `irregularity.seed`).
pub(crate) fn schema_key(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    let mut skip = false;
    for ch in path.chars() {
        match ch {
            '[' => skip = true,
            ']' => skip = false,
            _ if !skip => out.push(ch),
            _ => {}
        }
    }
    match out.strip_prefix("design.case.") {
        Some(rest) => rest.to_string(),
        None => out,
    }
}

/// Reads typed values from one table, with errors that name the key path.
pub(crate) struct Reader<'a> {
    pub(crate) file: &'a str,
    pub(crate) path: String,
    pub(crate) table: &'a Table,
}

impl<'a> Reader<'a> {
    pub(crate) fn key(&self, k: &str) -> String {
        if self.path.is_empty() {
            k.to_string()
        } else {
            format!("{}.{k}", self.path)
        }
    }

    pub(crate) fn invalid(
        &self,
        k: &str,
        value: impl std::fmt::Display,
        allowed: &str,
    ) -> ProblemError {
        ProblemError::Invalid {
            file: self.file.to_string(),
            key: self.key(k),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }

    pub(crate) fn missing(&self, k: &str, what: &str) -> ProblemError {
        ProblemError::Missing {
            file: self.file.to_string(),
            key: self.key(k),
            what: what.to_string(),
        }
    }

    pub(crate) fn check_keys(&self, schema_name: &str) -> Result<(), ProblemError> {
        let allowed = schema(schema_name);
        for k in self.table.keys() {
            if !allowed.contains(&k.as_str()) {
                return Err(ProblemError::UnknownKey {
                    file: self.file.to_string(),
                    key: self.key(k),
                    hint: suggestion(k, &allowed),
                });
            }
        }
        Ok(())
    }

    pub(crate) fn has(&self, k: &str) -> bool {
        self.table.contains_key(k)
    }

    pub(crate) fn sub(&self, k: &str) -> Result<Option<Reader<'a>>, ProblemError> {
        match self.table.get(k) {
            None => Ok(None),
            Some(Value::Table(t)) => Ok(Some(Reader {
                file: self.file,
                path: self.key(k),
                table: t,
            })),
            Some(v) => Err(self.invalid(k, show(v), "a table")),
        }
    }

    pub(crate) fn number(&self, k: &str) -> Result<Option<f64>, ProblemError> {
        let x = match self.table.get(k) {
            None => return Ok(None),
            Some(Value::Float(x)) => *x,
            Some(Value::Integer(i)) => *i as f64,
            Some(v) => return Err(self.invalid(k, show(v), "a number")),
        };
        self.in_range(k, x)?;
        Ok(Some(x))
    }

    /// Refuses a finite value outside the key's physical range (`schema::range`); the other
    /// checks (finite, positive) are the callers'.
    pub(crate) fn in_range(&self, k: &str, x: f64) -> Result<(), ProblemError> {
        if let Some((lo, hi, unit)) = range(&schema_key(&self.key(k)))
            && x.is_finite()
            && !(lo..=hi).contains(&x)
        {
            return Err(self.invalid(
                k,
                x,
                &format!(
                    "a number from {lo} to {hi} {unit}, the range a real system could have \
                     (docs/problem-format.md)"
                ),
            ));
        }
        Ok(())
    }

    /// A number that must be finite and > 0.
    pub(crate) fn positive(&self, k: &str) -> Result<Option<f64>, ProblemError> {
        match self.number(k)? {
            Some(x) if !(x.is_finite() && x > 0.0) => {
                Err(self.invalid(k, x, "a finite number > 0"))
            }
            other => Ok(other),
        }
    }

    /// A number in [lo, hi).
    pub(crate) fn ratio(
        &self,
        k: &str,
        lo: f64,
        hi: f64,
        why: &str,
    ) -> Result<Option<f64>, ProblemError> {
        match self.number(k)? {
            Some(x) if !(x.is_finite() && x >= lo && x < hi) => Err(self.invalid(
                k,
                x,
                &format!("a number from {lo} up to (not including) {hi}{why}"),
            )),
            other => Ok(other),
        }
    }

    pub(crate) fn integer(&self, k: &str, lo: i64, hi: i64) -> Result<Option<usize>, ProblemError> {
        match self.table.get(k) {
            None => Ok(None),
            Some(Value::Integer(i)) if (lo..=hi).contains(i) => Ok(Some(*i as usize)),
            Some(v) => Err(self.invalid(k, show(v), &format!("a whole number from {lo} to {hi}"))),
        }
    }

    pub(crate) fn boolean(&self, k: &str) -> Result<Option<bool>, ProblemError> {
        match self.table.get(k) {
            None => Ok(None),
            Some(Value::Boolean(b)) => Ok(Some(*b)),
            Some(v) => Err(self.invalid(k, show(v), "true or false")),
        }
    }

    pub(crate) fn choice(&self, k: &str, options: &[&str]) -> Result<Option<String>, ProblemError> {
        match self.table.get(k) {
            None => Ok(None),
            Some(Value::String(s)) if options.contains(&s.as_str()) => Ok(Some(s.clone())),
            Some(v) => Err(self.invalid(
                k,
                show(v),
                &format!(
                    "one of {}",
                    options
                        .iter()
                        .map(|o| format!("\"{o}\""))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )),
        }
    }

    pub(crate) fn string(&self, k: &str) -> Result<Option<String>, ProblemError> {
        match self.table.get(k) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.clone())),
            Some(v) => Err(self.invalid(k, show(v), "a string")),
        }
    }

    pub(crate) fn positive_list(&self, k: &str) -> Result<Option<Vec<f64>>, ProblemError> {
        match self.table.get(k) {
            None => Ok(None),
            Some(Value::Array(a)) => {
                if a.is_empty() {
                    return Err(self.invalid(k, "[]", "a non-empty list of numbers > 0"));
                }
                if a.len() > MAX_SPEEDS {
                    return Err(self.invalid(
                        k,
                        format!("a list of {} values", a.len()),
                        &format!("at most {MAX_SPEEDS} values"),
                    ));
                }
                a.iter()
                    .map(|v| match v {
                        Value::Float(x) if x.is_finite() && *x > 0.0 => Ok(*x),
                        Value::Integer(i) if *i > 0 => Ok(*i as f64),
                        other => Err(self.invalid(k, show(other), "a list of finite numbers > 0")),
                    })
                    .map(|x| x.and_then(|x| self.in_range(k, x).map(|_| x)))
                    .collect::<Result<Vec<_>, _>>()
                    .map(Some)
            }
            Some(v) => Err(self.invalid(k, show(v), "a list of numbers")),
        }
    }

    /// Which one of `keys` is given (its index); an error if several are, or if none is and
    /// one is `required`.
    pub(crate) fn exactly_one(
        &self,
        keys: &[&str],
        required: bool,
        what: &str,
    ) -> Result<Option<usize>, ProblemError> {
        let given: Vec<usize> = (0..keys.len()).filter(|&i| self.has(keys[i])).collect();
        match given.len() {
            0 if required => Err(self.missing(
                keys[0],
                &format!(
                    "give exactly one of {} ({what})",
                    list_keys(&self.path, keys)
                ),
            )),
            0 => Ok(None),
            1 => Ok(Some(given[0])),
            _ => Err(ProblemError::Conflict {
                file: self.file.to_string(),
                keys: list_keys(
                    &self.path,
                    &given.iter().map(|&i| keys[i]).collect::<Vec<_>>(),
                ),
                why: format!("give only one of them ({what})"),
            }),
        }
    }

    /// Keys that must not appear (they belong to another model or form).
    pub(crate) fn forbid(&self, keys: &[&str], why: &str) -> Result<(), ProblemError> {
        for k in keys {
            if self.has(k) {
                return Err(self.invalid(k, show(&self.table[*k]), why));
            }
        }
        Ok(())
    }
}

fn list_keys(path: &str, keys: &[&str]) -> String {
    keys.iter()
        .map(|k| {
            if path.is_empty() {
                format!("`{k}`")
            } else {
                format!("`{path}.{k}`")
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

pub(crate) fn show(v: &Value) -> String {
    match v {
        Value::String(s) => format!("\"{s}\""),
        Value::Table(_) => "a table".into(),
        Value::Array(a) if a.len() > 6 => format!("a list of {} values", a.len()),
        other => other.to_string(),
    }
}
