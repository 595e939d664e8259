//! Conflict classification (paper Sec. 4.2.1; SPEC §4): C.1-C.3 first, then NC.1-NC.3.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::preferences::{Profile, Sign};

/// The preference situation MUPCR branches on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Case {
    /// An option is `+` for one user and `−` for another.
    #[serde(rename = "C.1")]
    C1,
    /// Two users each prefer an option the other does not.
    #[serde(rename = "C.2")]
    C2,
    /// Two users each reject an option the other does not.
    #[serde(rename = "C.3")]
    C3,
    /// All users have identical p̂.
    #[serde(rename = "NC.1")]
    NC1,
    /// One option preferred by some, the rest unopposed and preferring nothing.
    #[serde(rename = "NC.2")]
    NC2,
    /// No option preferred by anyone; every user indifferent to at least one option.
    #[serde(rename = "NC.3")]
    NC3,
    /// None of the above (decided like a conflict).
    #[serde(rename = "unclassified")]
    Unclassified,
}

impl Case {
    pub fn as_str(self) -> &'static str {
        match self {
            Case::C1 => "C.1",
            Case::C2 => "C.2",
            Case::C3 => "C.3",
            Case::NC1 => "NC.1",
            Case::NC2 => "NC.2",
            Case::NC3 => "NC.3",
            Case::Unclassified => "unclassified",
        }
    }

    /// Conflicts and unclassified profiles maximise over every option.
    pub fn is_conflict_like(self) -> bool {
        matches!(self, Case::C1 | Case::C2 | Case::C3 | Case::Unclassified)
    }
}

impl fmt::Display for Case {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The case MUPCR uses and every matching conflict case.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Classification {
    pub case: Case,
    pub cases: Vec<Case>,
}

/// C.2 (`sign` = +) and C.3 (`sign` = −): users i ≠ j and options o ≠ o′ with (o,s) ∈ p̂(i),
/// (o′,s) ∈ p̂(j), (o,s) ∉ p̂(j), (o′,s) ∉ p̂(i).
fn crossed(p: &Profile, sign: Sign) -> bool {
    let n = p.users().len();
    let m = p.options();
    (0..n).any(|i| {
        (0..n).any(|j| {
            i != j
                && (0..m).any(|o| {
                    p.sign(i, o) == sign
                        && p.sign(j, o) != sign
                        && (0..m)
                            .any(|o2| o2 != o && p.sign(j, o2) == sign && p.sign(i, o2) != sign)
                })
        })
    })
}

/// Classifies p̂. With no users the case is NC.1.
pub fn classify(p: &Profile) -> Classification {
    let n = p.users().len();
    let m = p.options();
    let c1 = (0..m).any(|o| {
        (0..n).any(|i| p.sign(i, o) == Sign::Plus) && (0..n).any(|j| p.sign(j, o) == Sign::Minus)
    });
    let c2 = crossed(p, Sign::Plus);
    let c3 = crossed(p, Sign::Minus);
    let cases: Vec<Case> = [(c1, Case::C1), (c2, Case::C2), (c3, Case::C3)]
        .into_iter()
        .filter_map(|(hit, c)| hit.then_some(c))
        .collect();
    if let Some(&first) = cases.first() {
        return Classification { case: first, cases };
    }
    let case = if (1..n).all(|i| p.row(i) == p.row(0)) {
        Case::NC1
    } else if nc2(p) {
        Case::NC2
    } else if (0..n)
        .all(|i| p.row(i).iter().all(|&s| s != Sign::Plus) && p.row(i).contains(&Sign::Zero))
    {
        Case::NC3
    } else {
        Case::Unclassified
    };
    Classification {
        case,
        cases: Vec::new(),
    }
}

/// NC.2: some option o is `+` for a non-empty set U′ of users who prefer nothing else, and every other
/// user is `0` on o and prefers no option.
fn nc2(p: &Profile) -> bool {
    let n = p.users().len();
    (0..p.options()).any(|o| {
        let fans: Vec<usize> = (0..n).filter(|&i| p.sign(i, o) == Sign::Plus).collect();
        !fans.is_empty()
            && fans.iter().all(|&i| {
                p.row(i)
                    .iter()
                    .enumerate()
                    .all(|(o2, &s)| o2 == o || s != Sign::Plus)
            })
            && (0..n)
                .filter(|i| !fans.contains(i))
                .all(|j| p.sign(j, o) == Sign::Zero && p.row(j).iter().all(|&s| s != Sign::Plus))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Builds p̂ from rows like "+-0" (one character per option).
    fn profile(rows: &[&str]) -> Profile {
        let m = rows.first().map_or(0, |r| r.len());
        let mut p = Profile::new((0..rows.len()).map(|i| format!("u{i}")).collect(), m);
        for (i, row) in rows.iter().enumerate() {
            for (o, c) in row.chars().enumerate() {
                p.set(i, o, c.to_string().parse().unwrap());
            }
        }
        p
    }

    fn case(rows: &[&str]) -> (Case, Vec<Case>) {
        let c = classify(&profile(rows));
        (c.case, c.cases)
    }

    #[test]
    fn conflict_cases() {
        // Paper's frailty scenario: caregiver r+, care recipient r− and not_r+.
        assert_eq!(case(&["+0", "-+"]), (Case::C1, vec![Case::C1, Case::C2]));
        assert_eq!(case(&["+0", "0+"]), (Case::C2, vec![Case::C2]));
        assert_eq!(case(&["-0", "0-"]), (Case::C3, vec![Case::C3]));
        assert_eq!(
            case(&["+-", "-+"]),
            (Case::C1, vec![Case::C1, Case::C2, Case::C3])
        );
    }

    #[test]
    fn no_conflict_cases() {
        assert_eq!(case(&["+-", "+-"]), (Case::NC1, vec![]));
        assert_eq!(case(&[]).0, Case::NC1);
        assert_eq!(case(&["+0", "00"]), (Case::NC2, vec![]));
        assert_eq!(case(&["+0", "+0", "00"]).0, Case::NC2);
        assert_eq!(case(&["-0", "00"]), (Case::NC3, vec![]));
        // NC.3 needs every user to be indifferent to some option.
        assert_eq!(case(&["--", "00"]).0, Case::Unclassified);
        // One user prefers two options, the other is indifferent: not NC.2.
        assert_eq!(case(&["++", "00"]).0, Case::Unclassified);
        // Others may reject other options in NC.2, as long as they prefer none.
        assert_eq!(case(&["+0", "0-"]).0, Case::NC2);
        // A fan of o who also prefers another option breaks NC.2.
        assert_eq!(case(&["+0", "++"]).0, Case::Unclassified);
    }

    #[test]
    fn conflicts_are_checked_before_nc3() {
        // Satisfies NC.3's condition too, but C.3 comes first (SPEC §4).
        assert_eq!(case(&["-0", "0-"]).0, Case::C3);
    }
}
