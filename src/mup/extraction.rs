//! Base scores from a user's preference order over their own arguments (Civit, Rago, Andriella,
//! Alenyà, Toni, "From User Preferences to Base Score Extraction Functions in Gradual
//! Argumentation", arXiv 2602.14674, 2026).
//!
//! An order such as `CG1 > CG4 = CG5 >> CG3` is walked left to right: the first id gets rank 1,
//! `=` keeps the rank, `>` adds the small gap (1) and `>>` the large gap (3); the last rank is the
//! total R. A named extraction function then maps each rank r to a base score; R = 1 (a single
//! rank) gives 0.5 for every argument, as in the authors' code.
//!
//! The properties the paper asks of an extraction function, checked for every function here by
//! `tests/unknowns.rs`: every score is in [0, 1]; arguments of equal rank get equal scores; a
//! strictly stronger argument (a smaller rank) gets a strictly greater score. The authors'
//! simulator offers `from_rank_edged` (with τ_min, τ_max) and `from_rank_edged_a_b`; the default
//! here is `from_rank_edged` over [0, 1].

use std::fmt;
use std::str::FromStr;

use crate::qbaf::graph::validate_id;

/// The gap `>` adds to the rank.
pub const SMALL_GAP: u32 = 1;
/// The gap `>>` adds to the rank.
pub const LARGE_GAP: u32 = 3;
/// At most this many ids in one order: R ≤ 1 + 3·(64 − 1) = 190 keeps every function strictly
/// decreasing in floating point (e^(2(R − 2)) stays finite and 1/R³ far from underflow).
pub const MAX_ORDER_IDS: usize = 64;

/// How one id relates to the one before it in an order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Relation {
    /// `=`: as strong.
    Equal,
    /// `>`: the one before is stronger.
    Stronger,
    /// `>>`: the one before is much stronger.
    MuchStronger,
}

impl Relation {
    fn gap(self) -> u32 {
        match self {
            Relation::Equal => 0,
            Relation::Stronger => SMALL_GAP,
            Relation::MuchStronger => LARGE_GAP,
        }
    }

    fn as_str(self) -> &'static str {
        match self {
            Relation::Equal => "=",
            Relation::Stronger => ">",
            Relation::MuchStronger => ">>",
        }
    }
}

/// One id of an order, with where it stands in the order string and its rank.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Ranked {
    pub id: String,
    /// Character offset (0-based) of the id in the order string, for errors that name it.
    pub position: usize,
    /// 1 for the strongest.
    pub rank: u32,
}

/// A parsed preference order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PreferenceOrder {
    /// The ids in the order given.
    pub items: Vec<Ranked>,
    /// The relation of `items[i + 1]` to `items[i]`.
    pub relations: Vec<Relation>,
}

/// Why an order string does not parse; `position` is the 0-based character offset it points at.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("at position {position}: {message}")]
pub struct OrderError {
    pub position: usize,
    pub message: String,
}

fn err(position: usize, message: impl Into<String>) -> OrderError {
    OrderError {
        position,
        message: message.into(),
    }
}

fn is_id_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | ':' | '-')
}

impl PreferenceOrder {
    /// Parses `CG1 > CG4 = CG5 >> CG3` (spaces optional). Errors name the character position: an
    /// empty order, a missing id, an unexpected character, an invalid or repeated id, more than
    /// [`MAX_ORDER_IDS`] ids.
    pub fn parse(s: &str) -> Result<Self, OrderError> {
        let chars: Vec<char> = s.chars().collect();
        let mut i = 0;
        let skip = |i: &mut usize| {
            while *i < chars.len() && chars[*i].is_whitespace() {
                *i += 1;
            }
        };
        let mut items: Vec<Ranked> = Vec::new();
        let mut relations = Vec::new();
        let mut rank = 1;
        loop {
            skip(&mut i);
            let start = i;
            while i < chars.len() && is_id_char(chars[i]) {
                i += 1;
            }
            if start == i {
                let what = match chars.get(i) {
                    None if items.is_empty() => {
                        "the order is empty: expected an argument id".into()
                    }
                    None => format!(
                        "expected an argument id after '{}'",
                        relations.last().map_or(">", |r: &Relation| r.as_str())
                    ),
                    Some(c) => format!("expected an argument id, found {c:?}"),
                };
                return Err(err(start, what));
            }
            let id: String = chars[start..i].iter().collect();
            validate_id(&id).map_err(|reason| err(start, format!("id {id:?} {reason}")))?;
            if let Some(first) = items.iter().find(|r| r.id == id) {
                return Err(err(
                    start,
                    format!(
                        "{id} appears twice (first at position {}); each argument has one place",
                        first.position
                    ),
                ));
            }
            if items.len() == MAX_ORDER_IDS {
                return Err(err(
                    start,
                    format!("an order ranks at most {MAX_ORDER_IDS} arguments"),
                ));
            }
            if let Some(r) = relations.last() {
                rank += Relation::gap(*r);
            }
            items.push(Ranked {
                id,
                position: start,
                rank,
            });
            skip(&mut i);
            let Some(&c) = chars.get(i) else {
                break;
            };
            let relation = match (c, chars.get(i + 1)) {
                ('>', Some('>')) => {
                    i += 2;
                    Relation::MuchStronger
                }
                ('>', _) => {
                    i += 1;
                    Relation::Stronger
                }
                ('=', _) => {
                    i += 1;
                    Relation::Equal
                }
                _ => {
                    return Err(err(
                        i,
                        format!(
                            "expected '>', '>>' or '=' after {}, found {c:?}",
                            items[items.len() - 1].id
                        ),
                    ));
                }
            };
            relations.push(relation);
        }
        Ok(Self { items, relations })
    }

    /// The total R: the last (largest) rank.
    pub fn total(&self) -> u32 {
        self.items.last().map_or(1, |r| r.rank)
    }

    /// Each id with its base score under `f`, in order.
    pub fn base_scores(&self, f: Extraction) -> Vec<(String, f64)> {
        let total = self.total();
        self.items
            .iter()
            .map(|r| (r.id.clone(), f.score(r.rank, total)))
            .collect()
    }
}

impl fmt::Display for PreferenceOrder {
    /// The canonical spelling (`a > b = c >> d`), as the event log records it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, r) in self.items.iter().enumerate() {
            if i > 0 {
                write!(f, " {} ", self.relations[i - 1].as_str())?;
            }
            f.write_str(&r.id)?;
        }
        Ok(())
    }
}

/// A base score extraction function: rank r of R → base score.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Extraction {
    /// (R − r + 1)/(R + 1).
    FromRank,
    /// τ_min + (τ_max − τ_min)(R − r)/(R − 1), with 0 ≤ τ_min < τ_max ≤ 1.
    FromRankEdged { t_min: f64, t_max: f64 },
    /// (R − r + a)/(R − 1 + b), with 0 < a < b.
    FromRankEdgedAB { a: f64, b: f64 },
    /// 1 + (1 − r)/R.
    Linear,
    /// 1/r.
    Inverse,
    /// 1/r².
    InverseQuadratic,
    /// 1/r³.
    InverseCubic,
    /// (1 − tanh(r − 2))/2.
    Tanh,
    /// 1/(1 + e^(r − 2)).
    Sigmoid,
}

impl Default for Extraction {
    fn default() -> Self {
        Extraction::FromRankEdged {
            t_min: 0.0,
            t_max: 1.0,
        }
    }
}

impl Extraction {
    /// Every function's name, as a request spells it (parameterised forms: `from_rank_edged:0.1:0.9`,
    /// `from_rank_edged_a_b:1:2`).
    pub const NAMES: [&'static str; 9] = [
        "from_rank",
        "from_rank_edged",
        "from_rank_edged_a_b",
        "linear",
        "inverse",
        "inverse_quadratic",
        "inverse_cubic",
        "tanh",
        "sigmoid",
    ];

    /// The base score of rank `r` (1 = strongest) when the last rank is `total`; 0.5 for all when
    /// `total` is 1.
    pub fn score(self, r: u32, total: u32) -> f64 {
        if total <= 1 {
            return 0.5;
        }
        let (r, big_r) = (f64::from(r), f64::from(total));
        let v = match self {
            Extraction::FromRank => (big_r - r + 1.0) / (big_r + 1.0),
            Extraction::FromRankEdged { t_min, t_max } => {
                t_min + (t_max - t_min) * (big_r - r) / (big_r - 1.0)
            }
            Extraction::FromRankEdgedAB { a, b } => (big_r - r + a) / (big_r - 1.0 + b),
            Extraction::Linear => 1.0 + (1.0 - r) / big_r,
            Extraction::Inverse => 1.0 / r,
            Extraction::InverseQuadratic => 1.0 / (r * r),
            Extraction::InverseCubic => 1.0 / (r * r * r),
            // (1 − tanh x)/2 = 1/(1 + e^(2x)) exactly; this form does not round to 0 once tanh
            // reaches 1.0 in floating point (r ≥ 21), so ranks stay distinct.
            Extraction::Tanh => 1.0 / (1.0 + (2.0 * (r - 2.0)).exp()),
            Extraction::Sigmoid => 1.0 / (1.0 + (r - 2.0).exp()),
        };
        v.clamp(0.0, 1.0)
    }
}

impl fmt::Display for Extraction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Extraction::FromRank => f.write_str("from_rank"),
            Extraction::FromRankEdged { t_min, t_max } if t_min == 0.0 && t_max == 1.0 => {
                f.write_str("from_rank_edged")
            }
            Extraction::FromRankEdged { t_min, t_max } => {
                write!(f, "from_rank_edged:{t_min}:{t_max}")
            }
            Extraction::FromRankEdgedAB { a, b } => write!(f, "from_rank_edged_a_b:{a}:{b}"),
            Extraction::Linear => f.write_str("linear"),
            Extraction::Inverse => f.write_str("inverse"),
            Extraction::InverseQuadratic => f.write_str("inverse_quadratic"),
            Extraction::InverseCubic => f.write_str("inverse_cubic"),
            Extraction::Tanh => f.write_str("tanh"),
            Extraction::Sigmoid => f.write_str("sigmoid"),
        }
    }
}

impl FromStr for Extraction {
    type Err = String;

    /// A name of [`Extraction::NAMES`]; `from_rank_edged` takes optional `:t_min:t_max`
    /// (default 0 and 1, 0 ≤ t_min < t_max ≤ 1), `from_rank_edged_a_b` requires `:a:b` (0 < a < b).
    fn from_str(s: &str) -> Result<Self, String> {
        let mut parts = s.split(':');
        let name = parts.next().unwrap_or_default();
        let params: Vec<&str> = parts.collect();
        let numbers = || -> Result<Vec<f64>, String> {
            params
                .iter()
                .map(|p| {
                    p.parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| format!("{p:?} in {s:?} is not a number"))
                })
                .collect()
        };
        let plain = |f: Extraction| {
            if params.is_empty() {
                Ok(f)
            } else {
                Err(format!("{name} takes no parameters ({s:?})"))
            }
        };
        match name {
            "from_rank" => plain(Extraction::FromRank),
            "linear" => plain(Extraction::Linear),
            "inverse" => plain(Extraction::Inverse),
            "inverse_quadratic" => plain(Extraction::InverseQuadratic),
            "inverse_cubic" => plain(Extraction::InverseCubic),
            "tanh" => plain(Extraction::Tanh),
            "sigmoid" => plain(Extraction::Sigmoid),
            "from_rank_edged" => match numbers()?.as_slice() {
                [] => Ok(Extraction::default()),
                &[t_min, t_max] if 0.0 <= t_min && t_min < t_max && t_max <= 1.0 => {
                    Ok(Extraction::FromRankEdged { t_min, t_max })
                }
                _ => Err(format!(
                    "from_rank_edged takes :t_min:t_max with 0 <= t_min < t_max <= 1, not {s:?}"
                )),
            },
            "from_rank_edged_a_b" => match numbers()?.as_slice() {
                &[a, b] if 0.0 < a && a < b => Ok(Extraction::FromRankEdgedAB { a, b }),
                _ => Err(format!(
                    "from_rank_edged_a_b takes :a:b with 0 < a < b, not {s:?}"
                )),
            },
            _ => Err(format!(
                "extraction must be one of {}, not {s:?}",
                Extraction::NAMES.join(", ")
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranks_follow_the_gaps() {
        let o = PreferenceOrder::parse("CG1 > CG4 = CG5 >> CG3").unwrap();
        let ranks: Vec<(&str, u32)> = o.items.iter().map(|r| (r.id.as_str(), r.rank)).collect();
        assert_eq!(ranks, [("CG1", 1), ("CG4", 2), ("CG5", 2), ("CG3", 5)]);
        assert_eq!(o.total(), 5);
        assert_eq!(o.to_string(), "CG1 > CG4 = CG5 >> CG3");
        // Spaces are optional.
        let tight = PreferenceOrder::parse("CG1>CG4=CG5>>CG3").unwrap();
        assert_eq!(tight.to_string(), o.to_string());
        assert_eq!(tight.items[2].position, 8);
    }

    #[test]
    fn formulas_by_hand() {
        // R = 5: from_rank (5 − 2 + 1)/6 = 2/3; edged (5 − 2)/4 = 0.75; linear 1 − 1/5 = 0.8.
        let close = |a: f64, b: f64| (a - b).abs() < 1e-15;
        assert!(close(Extraction::FromRank.score(2, 5), 4.0 / 6.0));
        assert!(close(Extraction::default().score(2, 5), 0.75));
        assert!(close(Extraction::Linear.score(2, 5), 0.8));
        assert!(close(Extraction::Inverse.score(2, 5), 0.5));
        assert!(close(Extraction::InverseCubic.score(2, 5), 0.125));
        // tanh(0) = 0 and e^0 = 1: both give 0.5 at r = 2.
        assert!(close(Extraction::Tanh.score(2, 5), 0.5));
        assert!(close(Extraction::Sigmoid.score(2, 5), 0.5));
        assert!(close(
            Extraction::Tanh.score(3, 5),
            (1.0 - 1.0f64.tanh()) / 2.0
        ));
        assert!(close(
            Extraction::FromRankEdgedAB { a: 1.0, b: 2.0 }.score(5, 5),
            1.0 / 6.0
        ));
        // R = 1: 0.5 for all.
        let one = PreferenceOrder::parse("a = b").unwrap();
        for name in Extraction::NAMES {
            let f: Extraction = match name {
                "from_rank_edged_a_b" => "from_rank_edged_a_b:1:2".parse().unwrap(),
                n => n.parse().unwrap(),
            };
            assert_eq!(one.base_scores(f), [("a".into(), 0.5), ("b".into(), 0.5)]);
        }
    }

    #[test]
    fn errors_name_the_position() {
        let e = |s: &str| PreferenceOrder::parse(s).unwrap_err();
        assert_eq!(e("").position, 0);
        assert_eq!(e("a > ").position, 4);
        assert!(
            e("a > ").message.contains("after '>'"),
            "{}",
            e("a > ").message
        );
        assert_eq!(e("a > b ? c").position, 6);
        assert_eq!(e("a > > b").position, 4);
        let twice = e("a > b = a");
        assert_eq!(twice.position, 8);
        assert!(twice.message.contains("first at position 0"), "{twice}");
        assert_eq!(e("a >>> b").position, 4);
        let long = (0..=MAX_ORDER_IDS)
            .map(|i| format!("a{i}"))
            .collect::<Vec<_>>()
            .join(">");
        assert!(e(&long).message.contains("at most 64"));
    }

    #[test]
    fn extraction_names_parse_and_print() {
        for name in Extraction::NAMES
            .iter()
            .filter(|n| **n != "from_rank_edged_a_b")
        {
            let f: Extraction = name.parse().unwrap();
            assert_eq!(f.to_string(), *name);
        }
        let f: Extraction = "from_rank_edged:0.1:0.9".parse().unwrap();
        assert_eq!(
            f,
            Extraction::FromRankEdged {
                t_min: 0.1,
                t_max: 0.9
            }
        );
        assert_eq!(f.to_string(), "from_rank_edged:0.1:0.9");
        assert!("from_rank_edged:0.9:0.1".parse::<Extraction>().is_err());
        assert!("from_rank_edged_a_b".parse::<Extraction>().is_err());
        assert!("from_rank_edged_a_b:2:1".parse::<Extraction>().is_err());
        assert!("linear:3".parse::<Extraction>().is_err());
        assert!(
            "cubic"
                .parse::<Extraction>()
                .unwrap_err()
                .contains("sigmoid")
        );
    }
}
