//! Preferences p: U → 2^(O×{+,−,0}) and their completion p̂ (paper Sec. 4.2.1).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// A user's categorical preference for one option.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Sign {
    #[serde(rename = "+")]
    Plus,
    #[serde(rename = "-")]
    Minus,
    /// Indifferent; p̂ fills every unstated option with it.
    #[default]
    #[serde(rename = "0")]
    Zero,
}

impl Sign {
    pub fn as_str(self) -> &'static str {
        match self {
            Sign::Plus => "+",
            Sign::Minus => "-",
            Sign::Zero => "0",
        }
    }
}

impl fmt::Display for Sign {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Sign {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "+" => Ok(Sign::Plus),
            "-" => Ok(Sign::Minus),
            "0" => Ok(Sign::Zero),
            other => Err(format!(
                "preference sign must be \"+\", \"-\" or \"0\", not {other:?}"
            )),
        }
    }
}

/// The completed preference profile p̂: one sign per (user, option), options in framework order.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Profile {
    users: Vec<String>,
    signs: Vec<Vec<Sign>>,
    options: usize,
}

impl Profile {
    /// Every user indifferent to every one of `options` options.
    pub fn new(users: Vec<String>, options: usize) -> Self {
        let signs = vec![vec![Sign::Zero; options]; users.len()];
        Self {
            users,
            signs,
            options,
        }
    }

    /// Adds a user (indifferent to everything) if unknown; returns its index.
    pub fn user_index_or_insert(&mut self, user: &str) -> usize {
        if let Some(i) = self.users.iter().position(|u| u == user) {
            return i;
        }
        self.users.push(user.to_string());
        self.signs.push(vec![Sign::Zero; self.options]);
        self.users.len() - 1
    }

    pub fn set(&mut self, user: usize, option: usize, sign: Sign) {
        self.signs[user][option] = sign;
    }

    pub fn users(&self) -> &[String] {
        &self.users
    }

    pub fn options(&self) -> usize {
        self.options
    }

    /// p̂(i)(o).
    pub fn sign(&self, user: usize, option: usize) -> Sign {
        self.signs[user][option]
    }

    /// p̂(i) as a row of signs.
    pub fn row(&self, user: usize) -> &[Sign] {
        &self.signs[user]
    }

    /// Options some user marks with `sign` (O⁺, O⁰, O⁻ of Alg. 1), in option order.
    pub fn options_with(&self, sign: Sign) -> Vec<usize> {
        (0..self.options)
            .filter(|&o| self.signs.iter().any(|row| row[o] == sign))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn completion_fills_zero() {
        let mut p = Profile::new(vec!["a".into(), "b".into()], 2);
        p.set(0, 0, Sign::Plus);
        assert_eq!(p.row(0), &[Sign::Plus, Sign::Zero]);
        assert_eq!(p.row(1), &[Sign::Zero, Sign::Zero]);
        assert_eq!(p.options_with(Sign::Plus), vec![0]);
        assert_eq!(p.options_with(Sign::Zero), vec![0, 1]);
        assert!(p.options_with(Sign::Minus).is_empty());
        assert_eq!(p.user_index_or_insert("c"), 2);
        assert_eq!(p.user_index_or_insert("a"), 0);
    }

    #[test]
    fn signs_parse_and_serialise() {
        assert_eq!("+".parse::<Sign>(), Ok(Sign::Plus));
        assert!("plus".parse::<Sign>().is_err());
        assert_eq!(serde_json::to_string(&Sign::Minus).unwrap(), "\"-\"");
    }
}
