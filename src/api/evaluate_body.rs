//! An evaluate body read in one pass, straight into its [`FrameworkBuilder`]: the arguments and
//! relations are validated as they are read, their ids borrowed from the body, with no vector of
//! wire arguments in between (`mupqbaf evaluate` of 10^6 arguments, issue 21). The other fields
//! are small and are read by [`EvaluateRequest`]'s own derived `Deserialize`, strictly.
//!
//! This is only the fast way to an answer the wire type gives too: it answers `None` at the
//! first thing it does not accept (a syntax or type error, a repeated or unknown key, an invalid
//! argument or relation), and the caller then reads the body the usual way
//! (`strict::parse_body` into [`EvaluateRequest`], then [`EvaluateRequest::parse`]), which names
//! the problem. Whatever it accepts, that way accepts the same, with the same result: the same
//! derived fields, the same strict rules, the same builder.

use std::borrow::Cow;
use std::collections::HashSet;
use std::sync::mpsc;

use serde::Deserialize;
use serde::de::{self, DeserializeSeed, Deserializer, IntoDeserializer, MapAccess, SeqAccess};

use super::dto::ArgumentFields;
use super::evaluate::{CheckedArgument, EvaluateRequest, FrameworkBuilder};
use super::strict::{Seed as StrictSeed, next_unique_key};
use crate::mup::Activation;
use crate::qbaf::RelationKind;

/// Bodies from this size on are read on two threads: this one parses the JSON while another
/// builds the QBAF, whose id lookups are cache misses at that size. Below it a thread costs more
/// than it saves.
const PIPELINED_BYTES: usize = 1 << 20;

/// Items handed from the parse to the builder at a time: enough to amortise the hand-over, few
/// enough that a batch stays a small allocation (about 64 KB).
const BATCH: usize = 512;

/// How many items ahead a batch prefetches the ids it will look up: enough to cover a cache
/// miss (a few hundred nanoseconds) with the work of the items in between.
const AHEAD: usize = 8;

/// The body's arguments and relations in `FrameworkBuilder`, and its other fields (with
/// `arguments` and `relations` empty); `None` when the body is not one this pass accepts.
pub fn parse_fast(body: &[u8]) -> Option<(FrameworkBuilder, EvaluateRequest)> {
    if body.len() < PIPELINED_BYTES {
        let mut assembler = Assembler::default();
        let mut emit = |item| assembler.take(item);
        let rest = parse_with(body, &mut emit)?;
        return Some((assembler.end()?, rest));
    }
    std::thread::scope(|scope| {
        let (send, receive) = mpsc::sync_channel::<Vec<Item<'_>>>(8);
        // An argument with its relation takes about 90 bytes as generators write them: room for
        // a few more than that, so the indices never rehash. Room a body of long labels leaves
        // unused is address space, touched only by the tables' control bytes (one per slot).
        let room = body.len() / 64;
        let builder = scope.spawn(move || {
            let mut assembler = Assembler {
                framework: FrameworkBuilder::with_capacity(room, room),
                ..Assembler::default()
            };
            // Stopping drops the receiver: the parse then stops at its next batch.
            for batch in receive {
                assembler.take_batch(batch)?;
            }
            assembler.end()
        });
        let mut batch = Vec::with_capacity(BATCH);
        let mut emit = |item| {
            batch.push(item);
            if batch.len() == BATCH {
                let full = std::mem::replace(&mut batch, Vec::with_capacity(BATCH));
                return send.send(full).ok();
            }
            Some(())
        };
        let rest = parse_with(body, &mut emit);
        // The last, partial batch; then the channel closes and the builder finishes.
        let _ = send.send(batch);
        drop(send);
        let framework = builder.join().ok()??;
        Some((framework, rest?))
    })
}

/// Parses `body`, handing every argument and relation to `emit` in body order.
fn parse_with<'de>(body: &'de [u8], emit: &mut Emit<'_, 'de>) -> Option<EvaluateRequest> {
    let mut de = serde_json::Deserializer::from_slice(body);
    let rest = de.deserialize_map(Body { emit }).ok()?;
    de.end().ok()?;
    Some(rest)
}

/// Where the parse hands what it reads; `None` stops it.
type Emit<'e, 'de> = dyn FnMut(Item<'de>) -> Option<()> + 'e;

/// What the parse reads, in body order.
enum Item<'de> {
    /// An argument, its own fields checked.
    Argument(CheckedArgument),
    /// The `arguments` array has ended: relations after it are added as they come.
    ArgumentsEnd,
    Relation(RelationText<'de>),
}

/// Adds the items to a builder, each argument and relation with its position in its list.
#[derive(Default)]
struct Assembler<'de> {
    framework: FrameworkBuilder,
    arguments: usize,
    arguments_read: bool,
    relations: usize,
    /// Relations read before the arguments (JSON objects are unordered): added after them.
    pending: Vec<RelationText<'de>>,
    /// The looked-up ends of a batch of relations.
    ends: Vec<Option<(usize, usize)>>,
}

impl<'de> Assembler<'de> {
    fn take(&mut self, item: Item<'de>) -> Option<()> {
        match item {
            Item::Argument(a) => {
                self.framework.add(self.arguments, a).ok()?;
                self.arguments += 1;
            }
            Item::ArgumentsEnd => self.arguments_read = true,
            Item::Relation(r) if self.arguments_read => {
                self.framework
                    .relation(self.relations, r.kind, &r.from.0, &r.to.0)
                    .ok()?;
                self.relations += 1;
            }
            Item::Relation(r) => self.pending.push(r),
        }
        Some(())
    }

    /// A batch of items. Once the arguments are in, a batch holds only relations: their ends
    /// are looked up first, then added, to be checked against each other at the end. Either
    /// way the ids a few items ahead are prefetched, so the lookups' cache misses overlap.
    fn take_batch(&mut self, batch: Vec<Item<'de>>) -> Option<()> {
        if !self.arguments_read {
            let mut items = batch.into_iter();
            items
                .as_slice()
                .iter()
                .take(AHEAD)
                .for_each(|i| self.hint(i));
            while let Some(item) = items.next() {
                if let Some(ahead) = items.as_slice().get(AHEAD - 1) {
                    self.hint(ahead);
                }
                self.take(item)?;
            }
            return Some(());
        }
        self.ends.clear();
        batch.iter().take(AHEAD).for_each(|i| self.hint(i));
        for (k, item) in batch.iter().enumerate() {
            if let Some(ahead) = batch.get(k + AHEAD) {
                self.hint(ahead);
            }
            self.ends.push(match item {
                Item::Relation(r) => self
                    .framework
                    .position(&r.from.0)
                    .zip(self.framework.position(&r.to.0)),
                _ => None,
            });
        }
        for (item, ends) in batch.into_iter().zip(std::mem::take(&mut self.ends)) {
            let (Item::Relation(r), Some((f, t))) = (item, ends) else {
                // An unknown end, or a second `arguments`: refused.
                return None;
            };
            if !self.framework.relation_unchecked(r.kind, f, t) {
                return None;
            }
            self.relations += 1;
        }
        Some(())
    }

    /// Prefetches what adding `item` will look up.
    fn hint(&self, item: &Item<'de>) {
        match item {
            Item::Argument(a) => self.framework.prefetch(a.id()),
            Item::Relation(r) => {
                self.framework.prefetch(&r.from.0);
                self.framework.prefetch(&r.to.0);
            }
            Item::ArgumentsEnd => {}
        }
    }

    fn end(mut self) -> Option<FrameworkBuilder> {
        for (i, r) in self.pending.iter().enumerate() {
            self.framework
                .relation(i, r.kind, &r.from.0, &r.to.0)
                .ok()?;
        }
        // The batches' relations were added unchecked: a duplicate hands the body back.
        self.framework
            .distinct_relations()
            .then_some(self.framework)
    }
}

/// A string from the body: borrowed, unless it holds escapes.
struct Text<'de>(Cow<'de, str>);

impl<'de> Deserialize<'de> for Text<'de> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> de::Visitor<'de> for V {
            type Value = Text<'de>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a string")
            }
            fn visit_borrowed_str<E: de::Error>(self, v: &'de str) -> Result<Text<'de>, E> {
                Ok(Text(Cow::Borrowed(v)))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Text<'de>, E> {
                Ok(Text(Cow::Owned(v.to_string())))
            }
            fn visit_string<E: de::Error>(self, v: String) -> Result<Text<'de>, E> {
                Ok(Text(Cow::Owned(v)))
            }
        }
        d.deserialize_str(V)
    }
}

/// Stopped by the receiver of the items (an invalid argument or relation): the caller reads the
/// body again, the usual way, for the problem's words.
fn stopped<E: de::Error>() -> E {
    E::custom("stopped")
}

/// The top-level object.
struct Body<'e, 'de> {
    emit: &'e mut Emit<'e, 'de>,
}

impl<'de> de::Visitor<'de> for Body<'_, 'de> {
    type Value = EvaluateRequest;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a JSON object")
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<EvaluateRequest, A::Error> {
        let mut entries = Entries {
            map,
            emit: self.emit,
            seen: HashSet::new(),
            next: Next::Other,
        };
        EvaluateRequest::deserialize(de::value::MapAccessDeserializer::new(&mut entries))
    }
}

/// Which field the value about to be read belongs to.
enum Next {
    Arguments,
    Relations,
    Other,
}

/// The top-level entries as [`EvaluateRequest`]'s derived visitor sees them: `arguments` and
/// `relations` are read here, into the builder, and handed on as empty lists; every other value
/// is handed on through the strict wrapper, as `strict::parse_body` reads it.
struct Entries<'e, 'de, A> {
    map: A,
    emit: &'e mut Emit<'e, 'de>,
    /// Top-level keys so far: a repeated one is refused (as the strict parse refuses it).
    seen: HashSet<String>,
    next: Next,
}

impl<'de, A: MapAccess<'de>> MapAccess<'de> for Entries<'_, 'de, A> {
    type Error = A::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, A::Error> {
        let Some(key) = next_unique_key(&mut self.map, &mut self.seen)? else {
            return Ok(None);
        };
        self.next = match key.as_str() {
            "arguments" => Next::Arguments,
            "relations" => Next::Relations,
            _ => Next::Other,
        };
        seed.deserialize(IntoDeserializer::<A::Error>::into_deserializer(key))
            .map(Some)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, A::Error> {
        let empty = || de::value::SeqDeserializer::<_, A::Error>::new(std::iter::empty::<()>());
        match self.next {
            Next::Arguments => {
                self.map.next_value_seed(Items {
                    emit: &mut *self.emit,
                    arguments: true,
                })?;
                (self.emit)(Item::ArgumentsEnd).ok_or_else(stopped)?;
                seed.deserialize(empty())
            }
            Next::Relations => {
                self.map.next_value_seed(Items {
                    emit: &mut *self.emit,
                    arguments: false,
                })?;
                seed.deserialize(empty())
            }
            Next::Other => self.map.next_value_seed(StrictSeed(seed)),
        }
    }
}

/// The `arguments` or the `relations` array, each item handed on as it is read.
struct Items<'a, 'e, 'de> {
    emit: &'a mut Emit<'e, 'de>,
    arguments: bool,
}

impl<'de> DeserializeSeed<'de> for Items<'_, '_, 'de> {
    type Value = ();

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> de::Visitor<'de> for Items<'_, '_, 'de> {
    type Value = ();

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("an array")
    }

    fn visit_seq<S: SeqAccess<'de>>(self, mut seq: S) -> Result<(), S::Error> {
        if self.arguments {
            let mut i = 0;
            while let Some(a) = seq.next_element::<Argument<'de>>()? {
                let id = a.id.ok_or_else(|| de::Error::missing_field("id"))?;
                let fields = ArgumentFields {
                    id: &id.0,
                    base_score: a.base_score,
                    label: a.label.as_ref().map(|t| &*t.0),
                    owner: a.owner.as_ref().map(|t| &*t.0),
                    description: a.description.as_ref().map(|t| &*t.0),
                    activation: a.activation,
                };
                let checked = FrameworkBuilder::check(i, &fields).map_err(|_| stopped())?;
                (self.emit)(Item::Argument(checked)).ok_or_else(stopped)?;
                i += 1;
            }
        } else {
            while let Some(r) = seq.next_element::<RelationText<'de>>()? {
                (self.emit)(Item::Relation(r)).ok_or_else(stopped)?;
            }
        }
        Ok(())
    }
}

/// An argument's keys (`ArgumentDto`'s fields).
#[derive(Clone, Copy, Deserialize)]
#[serde(field_identifier, rename_all = "snake_case")]
enum ArgumentKey {
    Id,
    BaseScore,
    Label,
    Owner,
    Description,
    Activation,
}

/// One argument object, its strings borrowed.
#[derive(Default)]
struct Argument<'de> {
    id: Option<Text<'de>>,
    base_score: Option<f64>,
    label: Option<Text<'de>>,
    owner: Option<Text<'de>>,
    description: Option<Text<'de>>,
    activation: Option<Activation>,
}

impl<'de> Deserialize<'de> for Argument<'de> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> de::Visitor<'de> for V {
            type Value = Argument<'de>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("an argument object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Argument<'de>, A::Error> {
                let mut a = Argument::default();
                let mut seen = 0u8;
                while let Some(key) = map.next_key::<ArgumentKey>()? {
                    let bit = 1u8 << key as u8;
                    if seen & bit != 0 {
                        return Err(de::Error::custom("repeated key"));
                    }
                    seen |= bit;
                    match key {
                        ArgumentKey::Id => a.id = Some(map.next_value()?),
                        // `null` is refused, as `ArgumentDto`'s `present_number` refuses it.
                        ArgumentKey::BaseScore => a.base_score = Some(map.next_value()?),
                        ArgumentKey::Label => a.label = map.next_value()?,
                        ArgumentKey::Owner => a.owner = map.next_value()?,
                        ArgumentKey::Description => a.description = map.next_value()?,
                        ArgumentKey::Activation => a.activation = map.next_value()?,
                    }
                }
                Ok(a)
            }
        }
        // An object only: the strict parse refuses an argument written as an array.
        d.deserialize_map(V)
    }
}

/// A relation's keys (`RelationDto`'s fields).
#[derive(Clone, Copy, Deserialize)]
#[serde(field_identifier, rename_all = "snake_case")]
enum RelationKey {
    #[serde(rename = "type")]
    Kind,
    From,
    To,
}

/// One relation object, its ids borrowed.
struct RelationText<'de> {
    kind: RelationKind,
    from: Text<'de>,
    to: Text<'de>,
}

impl<'de> Deserialize<'de> for RelationText<'de> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> de::Visitor<'de> for V {
            type Value = RelationText<'de>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a relation object")
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<RelationText<'de>, A::Error> {
                let (mut kind, mut from, mut to) = (None, None, None);
                while let Some(key) = map.next_key::<RelationKey>()? {
                    let repeated = match key {
                        RelationKey::Kind => kind.replace(map.next_value()?).is_some(),
                        RelationKey::From => from.replace(map.next_value()?).is_some(),
                        RelationKey::To => to.replace(map.next_value()?).is_some(),
                    };
                    if repeated {
                        return Err(de::Error::custom("repeated key"));
                    }
                }
                Ok(RelationText {
                    kind: kind.ok_or_else(|| de::Error::missing_field("type"))?,
                    from: from.ok_or_else(|| de::Error::missing_field("from"))?,
                    to: to.ok_or_else(|| de::Error::missing_field("to"))?,
                })
            }
        }
        d.deserialize_map(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::evaluate::{Parsed, evaluate_parsed};
    use crate::api::strict::parse_body;
    use crate::app::Rejection;

    /// The usual way: the wire type, strictly, then its validation.
    fn dto(body: &str) -> Result<Parsed, Rejection> {
        parse_body::<EvaluateRequest>(body.as_bytes())?.parse()
    }

    /// The one-pass way, or `None` where it hands the body back.
    fn fast(body: &str) -> Option<Result<Parsed, Rejection>> {
        parse_fast(body.as_bytes()).map(|(framework, rest)| rest.finish(framework))
    }

    /// Everything a validated request holds, compared field by field (`Parsed` holds the QBAF's
    /// hash tables, which compare by seed).
    fn same(a: &Parsed, b: &Parsed, body: &str) {
        let q = |p: &Parsed| {
            (
                p.qbaf.ids().to_vec(),
                p.qbaf.base_scores().to_vec(),
                p.qbaf.relations().to_vec(),
            )
        };
        assert_eq!(q(a), q(b), "{body}");
        for r in a.qbaf.relations() {
            assert_eq!(
                a.qbaf.relation_between(r.from, r.to),
                b.qbaf.relation_between(r.from, r.to)
            );
        }
        assert_eq!(a.info.to_vec(), b.info.to_vec(), "{body}");
        assert_eq!(a.semantics, b.semantics, "{body}");
        assert_eq!(
            a.mup
                .as_ref()
                .map(|(f, s)| (f.options().to_vec(), s.base.clone())),
            b.mup
                .as_ref()
                .map(|(f, s)| (f.options().to_vec(), s.base.clone())),
            "{body}"
        );
        assert_eq!(
            (&a.topics, a.counterfactuals, &a.explain, &a.solver),
            (&b.topics, b.counterfactuals, &b.explain, &b.solver),
            "{body}"
        );
        assert_eq!(
            (&a.unknown, a.next, a.robustness),
            (&b.unknown, b.next, b.robustness),
            "{body}"
        );
        assert_eq!(
            evaluate_parsed(a).map(|r| serde_json::to_string(&r).unwrap_or_default()),
            evaluate_parsed(b).map(|r| serde_json::to_string(&r).unwrap_or_default()),
            "{body}"
        );
    }

    /// Example 1 with labels, owners, an activation and preferences, in the given key order.
    fn example(arguments_first: bool, extra: &str) -> String {
        let arguments = r#""arguments": [
            {"id": "r", "label": "Repeat the test"}, {"id": "not_r", "label": "Do not \"repeat\"\n"},
            {"id": "CG4", "owner": "caregiver"},
            {"owner": "caregiver", "id": "CG\u0035", "description": "retake after failures"},
            {"id": "CR3", "owner": "care_recipient", "label": "No time \u00e9", "base_score": 0.7},
            {"id": "T3", "owner": "task", "base_score": 1},
            {"id": "T1", "owner": "task", "activation": "any_supporter", "label": null}]"#;
        let relations = r#""relations": [
            {"type": "support", "from": "CG4", "to": "r"}, {"from": "CG4", "to": "not_r", "type": "attack"},
            {"type": "support", "from": "CG5", "to": "r"}, {"type": "attack", "from": "C\u0047\u0035", "to": "not_r"},
            {"type": "attack", "from": "CR3", "to": "r"}, {"type": "support", "from": "CR3", "to": "not_r"},
            {"type": "support", "from": "T3", "to": "T1"},
            {"type": "attack", "from": "T1", "to": "r"}, {"type": "support", "from": "T1", "to": "not_r"}]"#;
        let (first, second) = if arguments_first {
            (arguments, relations)
        } else {
            (relations, arguments)
        };
        format!(
            r#"{{{first}, "options": ["r", "not_r"],
              "preferences": {{"caregiver": {{"r": "+", "not_r": "-"}}, "care_recipient": {{"r": "-", "not_r": "+"}}}},
              {second}{extra}}}"#
        )
    }

    /// A chain body of `n` arguments (over 1 MB from about 20,000: the two-thread path).
    fn chain(n: usize, relations_first: bool) -> String {
        let arguments: Vec<String> = (0..n)
            .map(|i| format!(r#"{{"id":"arg_{i}","base_score":0.{}}}"#, i % 10))
            .collect();
        let relations: Vec<String> = (1..n)
            .map(|i| {
                let kind = if i % 3 == 0 { "support" } else { "attack" };
                format!(
                    r#"{{"type":"{kind}","from":"arg_{i}","to":"arg_{}"}}"#,
                    i / 2
                )
            })
            .collect();
        let (a, r) = (arguments.join(","), relations.join(","));
        if relations_first {
            format!(r#"{{"relations":[{r}],"semantics":"df_quad","arguments":[{a}]}}"#)
        } else {
            format!(r#"{{"arguments":[{a}],"relations":[{r}]}}"#)
        }
    }

    #[test]
    fn the_one_pass_read_gives_what_the_wire_type_gives() {
        let mut bodies = vec![
            example(true, ""),
            example(false, ""),
            example(true, r#", "explain": true, "counterfactuals": true, "samples": 64, "seed": 7"#),
            example(
                false,
                r#", "unknown": ["T3"], "p_active": [0.25], "next": true, "robustness": true"#,
            ),
            example(
                true,
                r#", "orders": {"caregiver": "CG5 > CG4"}, "extraction": "linear", "tie_policy": "report""#,
            ),
            r#"{"arguments":[{"id":"a"},{"id":"b","base_score":0.8}],
               "relations":[{"type":"attack","from":"a","to":"b"},{"type":"attack","from":"b","to":"a"}],
               "solver":{"max_steps":50,"epsilon":1e-6},"explain":true,"topics":["b"]}"#
                .to_string(),
            r#"{"arguments":[{"id":"only"}]}"#.to_string(),
            r#"  {"relations":[],"arguments":[]}  "#.to_string(),
            chain(300, false),
            chain(300, true),
            chain(30_000, false),
            chain(30_000, true),
        ];
        bodies.push(
            chain(25_000, false)
                .replace(r#""relations""#, r#""semantics":"euler_based","relations""#),
        );
        for body in &bodies {
            let want = dto(body).unwrap_or_else(|p| panic!("{p:?}: {body:.300}"));
            let got = fast(body)
                .unwrap_or_else(|| panic!("handed back: {body:.300}"))
                .unwrap_or_else(|p| panic!("{p:?}: {body:.300}"));
            same(&got, &want, &body[..body.len().min(300)]);
        }
        assert!(chain(30_000, true).len() > PIPELINED_BYTES);
    }

    #[test]
    fn what_the_one_pass_read_refuses_the_wire_type_refuses_with_the_words() {
        let big = chain(30_000, false);
        let bodies = [
            r#"{"arguments":[{"id":"a"},{"id":"a"}]}"#.to_string(),
            r#"{"arguments":[{"id":"a","id":"b"}]}"#.to_string(),
            r#"{"arguments":[{"id":"a","bogus":1}]}"#.to_string(),
            r#"{"arguments":[["a"]]}"#.to_string(),
            r#"{"arguments":[{"base_score":0.5}]}"#.to_string(),
            r#"{"arguments":[{"id":"a","base_score":null}]}"#.to_string(),
            r#"{"arguments":[{"id":"a","base_score":1.5}]}"#.to_string(),
            r#"{"arguments":[{"id":"a b"}]}"#.to_string(),
            format!(r#"{{"arguments":[{{"id":"a","label":"{}"}}]}}"#, "x".repeat(300)),
            r#"{"arguments":[{"id":"a"}],"relations":[{"type":"attack","from":"a","to":"b"}]}"#
                .to_string(),
            r#"{"relations":[{"type":"attack","from":"b","to":"a"}],"arguments":[{"id":"a"}]}"#
                .to_string(),
            r#"{"arguments":[{"id":"a"},{"id":"b"}],"relations":[{"type":"attack","from":"a","to":"b"},{"type":"support","from":"a","to":"b"}]}"#.to_string(),
            r#"{"arguments":[{"id":"a"},{"id":"b"}],"relations":[{"type":"attack","from":"a","to":"b"},{"type":"attack","from":"a","to":"b"}]}"#.to_string(),
            r#"{"arguments":[{"id":"a"}],"relations":[{"type":"undercut","from":"a","to":"a"}]}"#
                .to_string(),
            r#"{"arguments":[{"id":"a"}],"relations":[{"type":"attack","from":"a","to":"a","type":"attack"}]}"#.to_string(),
            r#"{"arguments":[{"id":"a"}],"arguments":[{"id":"b"}]}"#.to_string(),
            r#"{"arguments":[{"id":"a"}],"preferences":{"u":{"a":"+","a":"-"}},"options":["a"]}"#
                .to_string(),
            r#"{"arguments":[{"id":"a"}],"solver":[0.1]}"#.to_string(),
            r#"{"arguments":[{"id":"a"}],"features":[]}"#.to_string(),
            r#"{"arguments":[{"id":"a"}],"options":["zz"]}"#.to_string(),
            r#"{"arguments":[{"id":"a"}],"topics":["a"]}"#.to_string(),
            r#"{"arguments":[{"id":"a"}],"relations":null}"#.to_string(),
            r#"{"arguments":[{"id":"a"}]} []"#.to_string(),
            r#"{"arguments":[{"id":"a"}]"#.to_string(),
            r#"[{"arguments":[]}]"#.to_string(),
            "{}".to_string(),
            big.replace(r#""id":"arg_29999""#, r#""id":"arg 29999""#),
            big.replace(r#""to":"arg_14999"}"#, r#""to":"nowhere"}"#),
            big.replacen(r#""from":"arg_7""#, r#""from":"arg_6""#, 1),
        ];
        for body in &bodies {
            let want = dto(body);
            assert!(want.is_err(), "{body:.200}");
            // Either handed back (the caller then reads it the usual way) or refused in the same
            // words by the shared rules.
            if let Some(got) = fast(body) {
                assert_eq!(got.err(), want.err(), "{body:.200}");
            }
        }
    }
}
