//! Why a config value cannot be used, and the range checks every section runs.

/// A config value out of its range; every variant names the key (`section.key`, as in the
/// file) and the value.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum InvalidValue {
    #[error("{key} = {value} must be positive")]
    NotPositive { key: &'static str, value: f64 },
    #[error("{key} = {value} must be zero or more")]
    Negative { key: &'static str, value: f64 },
    #[error("{key} = {value} must be at most {max}")]
    AboveMax { key: &'static str, value: f64, max: f64 },
    /// A number outside a range stated in words (`in (0, 1]`).
    #[error("{key} = {value} must be {range}")]
    Range { key: &'static str, value: f64, range: &'static str },
    /// A count (iterations, threads, particles) outside `min..=max`.
    #[error("{key} = {value} must be {}", count_rule(*min, *max))]
    Count { key: &'static str, value: usize, min: usize, max: usize },
    /// A list of the wrong length.
    #[error("{key} has {len} values; it needs {needs}, one per joint s0 … w2")]
    Length { key: &'static str, len: usize, needs: &'static str },
    /// One entry of a list.
    #[error("{key}[{index}] = {value} must be {rule}")]
    Entry { key: &'static str, index: usize, value: String, rule: &'static str },
    /// A list out of order at `index`.
    #[error("{key}[{index}]: {rule}")]
    Order { key: &'static str, index: usize, rule: &'static str },
}

impl InvalidValue {
    /// The key, as in the file.
    pub fn key(&self) -> &'static str {
        match self {
            InvalidValue::NotPositive { key, .. }
            | InvalidValue::Negative { key, .. }
            | InvalidValue::AboveMax { key, .. }
            | InvalidValue::Range { key, .. }
            | InvalidValue::Count { key, .. }
            | InvalidValue::Length { key, .. }
            | InvalidValue::Entry { key, .. }
            | InvalidValue::Order { key, .. } => key,
        }
    }
}

fn count_rule(min: usize, max: usize) -> String {
    match (min, max) {
        (0, max) => format!("at most {max}"),
        (min, usize::MAX) => format!("at least {min}"),
        (min, max) => format!("{min} to {max}"),
    }
}

pub(super) fn positive(key: &'static str, value: f64) -> Result<(), InvalidValue> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(InvalidValue::NotPositive { key, value })
    }
}

pub(super) fn non_negative(key: &'static str, value: f64) -> Result<(), InvalidValue> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(InvalidValue::Negative { key, value })
    }
}

pub(super) fn at_most(key: &'static str, value: f64, max: f64) -> Result<(), InvalidValue> {
    if value <= max {
        Ok(())
    } else {
        Err(InvalidValue::AboveMax { key, value, max })
    }
}

pub(super) fn count_in(key: &'static str, value: usize, min: usize, max: usize) -> Result<(), InvalidValue> {
    if (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(InvalidValue::Count { key, value, min, max })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_rule_names_the_key_the_value_and_the_range() {
        assert_eq!(positive("a.b", -1.0).unwrap_err().to_string(), "a.b = -1 must be positive");
        assert_eq!(non_negative("a.b", f64::NAN).unwrap_err().to_string(), "a.b = NaN must be zero or more");
        assert_eq!(at_most("a.b", 0.5, 0.2).unwrap_err().to_string(), "a.b = 0.5 must be at most 0.2");
        assert_eq!(count_in("a.n", 0, 1, usize::MAX).unwrap_err().to_string(), "a.n = 0 must be at least 1");
        assert_eq!(count_in("a.n", 65, 0, 64).unwrap_err().to_string(), "a.n = 65 must be at most 64");
        assert_eq!(count_in("a.n", 65, 1, 64).unwrap_err().to_string(), "a.n = 65 must be 1 to 64");
        assert!(positive("a.b", 1e-300).is_ok() && count_in("a.n", 64, 1, 64).is_ok());
        assert_eq!(count_in("a.n", 0, 1, 2).unwrap_err().key(), "a.n");
    }
}
