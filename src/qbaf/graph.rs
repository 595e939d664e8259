//! QBAF ⟨A, τ, R⁻, R⁺⟩ (paper Def. "QBAF"; SPEC §1) with validated ids and base scores.

use std::fmt;
use std::hash::BuildHasher;
use std::sync::OnceLock;

use foldhash::fast::RandomState;
use hashbrown::HashTable;
use serde::{Deserialize, Serialize};

use super::ids::IdIndex;

/// Maximum length of an argument (or user) id.
pub const MAX_ID_LEN: usize = 64;

/// An argument id: 1-64 characters of `[A-Za-z0-9_.:-]`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(transparent)]
pub struct ArgumentId(String);

impl ArgumentId {
    /// Validates `s` as an id; the error says what is wrong with it.
    pub fn parse(s: &str) -> Result<Self, QbafError> {
        validate_id(s).map_err(|reason| QbafError::InvalidId {
            id: s.to_string(),
            reason,
        })?;
        Ok(Self(s.to_string()))
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The id's text, without a copy.
    pub fn into_string(self) -> String {
        self.0
    }
}

impl<'de> Deserialize<'de> for ArgumentId {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        ArgumentId::parse(&s).map_err(serde::de::Error::custom)
    }
}

impl fmt::Display for ArgumentId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl AsRef<str> for ArgumentId {
    fn as_ref(&self) -> &str {
        &self.0
    }
}

impl std::borrow::Borrow<str> for ArgumentId {
    fn borrow(&self) -> &str {
        &self.0
    }
}

/// Checks the id grammar shared by arguments and users; returns the reason on failure.
pub fn validate_id(s: &str) -> Result<(), &'static str> {
    if s.is_empty() {
        return Err("must not be empty");
    }
    if s.len() > MAX_ID_LEN {
        return Err("must be at most 64 characters");
    }
    if !s
        .bytes()
        .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'_' | b'.' | b':' | b'-'))
    {
        return Err("may only contain A-Z, a-z, 0-9, '_', '.', ':' and '-'");
    }
    Ok(())
}

/// A base score τ(a): finite and within [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Serialize)]
#[serde(transparent)]
pub struct BaseScore(f64);

impl BaseScore {
    /// Rejects NaN, ±∞ and values outside [0, 1].
    pub fn new(value: f64) -> Result<Self, QbafError> {
        if value.is_finite() && (0.0..=1.0).contains(&value) {
            Ok(Self(value))
        } else {
            Err(QbafError::InvalidBaseScore { value })
        }
    }

    pub fn get(self) -> f64 {
        self.0
    }
}

impl Default for BaseScore {
    /// 0.5, the paper's neutral default.
    fn default() -> Self {
        Self(0.5)
    }
}

/// Attack (R⁻) or support (R⁺).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RelationKind {
    Attack,
    Support,
}

impl RelationKind {
    pub fn as_str(self) -> &'static str {
        match self {
            RelationKind::Attack => "attack",
            RelationKind::Support => "support",
        }
    }
}

impl fmt::Display for RelationKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A relation between two arguments, by index into [`Qbaf::ids`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Relation {
    pub kind: RelationKind,
    pub from: usize,
    pub to: usize,
}

/// Everything that makes a QBAF invalid. Each variant names the offending argument or relation; the
/// `index` fields are positions in the input lists so callers can point at the exact field.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum QbafError {
    #[error("invalid id {id:?}: {reason}")]
    InvalidId { id: String, reason: &'static str },
    #[error("base score {value} is not a finite number in [0, 1]")]
    InvalidBaseScore { value: f64 },
    #[error("argument {id:?} is declared more than once")]
    DuplicateArgument { id: String, index: usize },
    #[error("relation {kind} {from} -> {to} names unknown argument {unknown:?}")]
    UnknownArgument {
        index: usize,
        kind: RelationKind,
        from: String,
        to: String,
        unknown: String,
    },
    #[error("relation {kind} {from} -> {to} appears more than once")]
    DuplicateRelation {
        index: usize,
        kind: RelationKind,
        from: String,
        to: String,
    },
    #[error("{from} -> {to} is both an attack and a support (R⁻ and R⁺ must be disjoint)")]
    AttackAndSupport {
        index: usize,
        from: String,
        to: String,
    },
}

/// A validated QBAF. Arguments are indexed 0..n in declaration order.
#[derive(Clone, Debug, Default)]
pub struct Qbaf {
    ids: Vec<ArgumentId>,
    /// Positions in `ids`, found by the id's text: the ids are not stored twice.
    index: IdIndex,
    base: Vec<f64>,
    relations: Vec<Relation>,
    /// Every relation's ends and kind, hashed by `(from, to)`; built from `relations` when first
    /// needed (the evaluation never asks, and a million random inserts are a tenth of a second).
    pairs: OnceLock<HashTable<PairSlot>>,
    /// The pair index's hash, randomly seeded: a client could choose colliding pairs.
    hasher: RandomState,
}

/// An entry of the pair index: a relation's ends and kind, so neither a lookup nor a rehash
/// reads the relation list.
#[derive(Clone, Copy, Debug)]
struct PairSlot {
    from: u32,
    to: u32,
    kind: RelationKind,
}

/// The pair index of `relations`, which have distinct ends.
fn pair_table(relations: &[Relation], hasher: &RandomState) -> HashTable<PairSlot> {
    let mut pairs = HashTable::with_capacity(relations.len());
    for r in relations {
        // Positions are below MAX_ARGUMENTS.
        let slot = PairSlot {
            from: r.from as u32,
            to: r.to as u32,
            kind: r.kind,
        };
        pairs.insert_unique(hasher.hash_one((slot.from, slot.to)), slot, |p| {
            hasher.hash_one((p.from, p.to))
        });
    }
    pairs
}

/// Positions are kept in 32 bits: a QBAF of 2^32 arguments would take a body of over 40 GB.
const MAX_ARGUMENTS: usize = u32::MAX as usize;

impl Qbaf {
    pub fn builder() -> QbafBuilder {
        QbafBuilder::default()
    }

    /// An empty QBAF with room for `arguments` and `relations` (a large body's estimate: its
    /// indices then never rehash; room never used costs address space, not memory).
    pub fn with_capacity(arguments: usize, relations: usize) -> Qbaf {
        let (ids, base, relations) = (
            Vec::with_capacity(arguments),
            Vec::with_capacity(arguments),
            Vec::with_capacity(relations),
        );
        // Fewer page faults while a large body fills them.
        super::pages::advise(&ids);
        super::pages::advise(&base);
        super::pages::advise(&relations);
        Qbaf {
            ids,
            index: IdIndex::with_capacity(arguments),
            base,
            relations,
            pairs: OnceLock::new(),
            hasher: RandomState::default(),
        }
    }

    pub fn len(&self) -> usize {
        self.ids.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    pub fn ids(&self) -> &[ArgumentId] {
        &self.ids
    }

    /// The ids, giving the QBAF up (the response of a large evaluation keeps them, uncopied).
    pub fn into_ids(self) -> Vec<ArgumentId> {
        self.ids
    }

    pub fn id(&self, i: usize) -> &ArgumentId {
        &self.ids[i]
    }

    pub fn index_of(&self, id: &str) -> Option<usize> {
        self.index.find(id, &self.ids)
    }

    /// A hint that `id` will be looked up (or added) soon: a caller with many ids hints a few
    /// ahead of the one it looks up, so the cache misses of a large QBAF's lookups overlap.
    pub fn prefetch(&self, id: &str) {
        self.index.prefetch(id);
    }

    /// Base scores τ, by argument index.
    pub fn base_scores(&self) -> &[f64] {
        &self.base
    }

    pub fn relations(&self) -> &[Relation] {
        &self.relations
    }

    /// The kind of the relation from `from` to `to`, if any.
    pub fn relation_between(&self, from: usize, to: usize) -> Option<RelationKind> {
        let (Ok(f), Ok(t)) = (u32::try_from(from), u32::try_from(to)) else {
            return None;
        };
        self.pairs()
            .find(self.hasher.hash_one((f, t)), |p| p.from == f && p.to == t)
            .map(|p| p.kind)
    }

    /// The pair index, built on first use.
    fn pairs(&self) -> &HashTable<PairSlot> {
        self.pairs
            .get_or_init(|| pair_table(&self.relations, &self.hasher))
    }

    /// Replaces one base score (already validated by [`BaseScore`]).
    pub fn set_base_score(&mut self, i: usize, score: BaseScore) {
        self.base[i] = score.get();
    }

    /// Adds an argument after construction (dynamic changes, Sec. 4.2.4).
    pub fn push_argument(&mut self, id: ArgumentId, score: BaseScore) -> Result<usize, QbafError> {
        let Qbaf { ids, index, .. } = self;
        let i = ids.len();
        if i >= MAX_ARGUMENTS {
            return Err(QbafError::InvalidId {
                id: id.to_string(),
                reason: "cannot be added: a QBAF holds at most 4294967295 arguments",
            });
        }
        // `i` is below MAX_ARGUMENTS.
        if index.insert(id.as_str(), i as u32, ids).is_err() {
            return Err(QbafError::DuplicateArgument {
                id: id.to_string(),
                index: i,
            });
        }
        ids.push(id);
        self.base.push(score.get());
        Ok(i)
    }

    /// Adds a relation by ids; `index` is the caller's position of this relation for error reports.
    pub fn push_relation(
        &mut self,
        kind: RelationKind,
        from: &str,
        to: &str,
        index: usize,
    ) -> Result<(), QbafError> {
        let unknown = |name: &str| QbafError::UnknownArgument {
            index,
            kind,
            from: from.to_string(),
            to: to.to_string(),
            unknown: name.to_string(),
        };
        let f = self.index_of(from).ok_or_else(|| unknown(from))?;
        let t = self.index_of(to).ok_or_else(|| unknown(to))?;
        // Positions are below MAX_ARGUMENTS.
        let (fp, tp) = (f as u32, t as u32);
        let mut pairs = self
            .pairs
            .take()
            .unwrap_or_else(|| pair_table(&self.relations, &self.hasher));
        let hasher = &self.hasher;
        let added = match pairs.entry(
            hasher.hash_one((fp, tp)),
            |p| p.from == fp && p.to == tp,
            |p| hasher.hash_one((p.from, p.to)),
        ) {
            hashbrown::hash_table::Entry::Occupied(o) => Err(if o.get().kind == kind {
                QbafError::DuplicateRelation {
                    index,
                    kind,
                    from: from.to_string(),
                    to: to.to_string(),
                }
            } else {
                QbafError::AttackAndSupport {
                    index,
                    from: from.to_string(),
                    to: to.to_string(),
                }
            }),
            hashbrown::hash_table::Entry::Vacant(slot) => {
                slot.insert(PairSlot {
                    from: fp,
                    to: tp,
                    kind,
                });
                Ok(())
            }
        };
        self.pairs = OnceLock::from(pairs);
        added?;
        self.relations.push(Relation {
            kind,
            from: f,
            to: t,
        });
        Ok(())
    }

    /// Adds a relation between the arguments at `f` and `t` without checking it against the
    /// others: a large body's relations are checked all at once by [`Qbaf::distinct_pairs`],
    /// which the caller must ask before the QBAF is used.
    pub(crate) fn push_relation_unchecked(&mut self, kind: RelationKind, f: usize, t: usize) {
        debug_assert!(f < self.len() && t < self.len());
        // An index built before would no longer cover every relation.
        self.pairs = OnceLock::new();
        self.relations.push(Relation {
            kind,
            from: f,
            to: t,
        });
    }

    /// Whether no two relations have the same ends (no relation twice, R⁻ and R⁺ disjoint):
    /// the rule [`Qbaf::push_relation`] checks one relation at a time, for all at once.
    pub(crate) fn distinct_pairs(&self) -> bool {
        let mut keys: Vec<u64> = self
            .relations
            .iter()
            .map(|r| ((r.from as u64) << 32) | r.to as u64)
            .collect();
        keys.sort_unstable();
        keys.windows(2).all(|w| w[0] != w[1])
    }

    /// The same arguments with only the relations whose positions `keep` selects (RAE coalitions).
    pub fn with_relations(&self, keep: impl Fn(usize) -> bool) -> Qbaf {
        let relations: Vec<Relation> = self
            .relations
            .iter()
            .enumerate()
            .filter(|(i, _)| keep(*i))
            .map(|(_, r)| *r)
            .collect();
        Qbaf {
            ids: self.ids.clone(),
            index: self.index.clone(),
            base: self.base.clone(),
            relations,
            pairs: OnceLock::new(),
            hasher: self.hasher.clone(),
        }
    }
}

#[cfg(test)]
impl Qbaf {
    /// A small test QBAF: `ids` with the neutral base score 0.5, and `relations` as
    /// `(kind, from, to)`. Panics on invalid input.
    pub(crate) fn of(ids: &[&str], relations: &[(RelationKind, &str, &str)]) -> Qbaf {
        let mut b = Qbaf::builder();
        for id in ids {
            b = b.argument(id, 0.5).expect("valid argument");
        }
        for &(kind, from, to) in relations {
            b = b.relation(kind, from, to).expect("valid relation");
        }
        b.build()
    }
}

/// Builds a [`Qbaf`] argument by argument, validating as it goes.
#[derive(Default)]
pub struct QbafBuilder {
    qbaf: Qbaf,
}

impl QbafBuilder {
    pub fn argument(mut self, id: &str, base_score: f64) -> Result<Self, QbafError> {
        let id = ArgumentId::parse(id)?;
        let score = BaseScore::new(base_score)?;
        self.qbaf.push_argument(id, score)?;
        Ok(self)
    }

    pub fn attack(self, from: &str, to: &str) -> Result<Self, QbafError> {
        self.relation(RelationKind::Attack, from, to)
    }

    pub fn support(self, from: &str, to: &str) -> Result<Self, QbafError> {
        self.relation(RelationKind::Support, from, to)
    }

    pub fn relation(mut self, kind: RelationKind, from: &str, to: &str) -> Result<Self, QbafError> {
        let index = self.qbaf.relations.len();
        self.qbaf.push_relation(kind, from, to, index)?;
        Ok(self)
    }

    pub fn build(self) -> Qbaf {
        self.qbaf
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_follow_the_grammar() {
        assert!(ArgumentId::parse("CG1").is_ok());
        assert!(ArgumentId::parse("a.b:c-d_e").is_ok());
        assert!(ArgumentId::parse("").is_err());
        assert!(ArgumentId::parse("has space").is_err());
        assert!(ArgumentId::parse(&"x".repeat(65)).is_err());
        assert!(ArgumentId::parse(&"x".repeat(64)).is_ok());
    }

    #[test]
    fn base_scores_must_be_finite_in_unit_interval() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.01, 1.01] {
            assert!(BaseScore::new(bad).is_err(), "{bad}");
        }
        for ok in [0.0, 0.5, 1.0] {
            assert_eq!(BaseScore::new(ok).map(BaseScore::get), Ok(ok));
        }
    }

    #[test]
    fn relation_errors_name_the_relation() {
        let b = Qbaf::builder().argument("a", 0.5).unwrap();
        let err = b.attack("a", "zz").err().unwrap();
        assert!(matches!(err, QbafError::UnknownArgument { ref unknown, .. } if unknown == "zz"));

        let b = Qbaf::builder()
            .argument("a", 0.5)
            .unwrap()
            .argument("b", 0.5)
            .unwrap();
        let b = b.attack("a", "b").unwrap();
        let err = b.support("a", "b").err().unwrap();
        assert!(matches!(err, QbafError::AttackAndSupport { index: 1, .. }));

        let b = Qbaf::builder()
            .argument("a", 0.5)
            .unwrap()
            .argument("b", 0.5)
            .unwrap();
        let err = b.attack("a", "b").unwrap().attack("a", "b").err().unwrap();
        assert!(matches!(err, QbafError::DuplicateRelation { index: 1, .. }));

        let err = Qbaf::builder()
            .argument("a", 0.5)
            .unwrap()
            .argument("a", 0.1)
            .err()
            .unwrap();
        assert!(matches!(err, QbafError::DuplicateArgument { .. }));
    }
}
