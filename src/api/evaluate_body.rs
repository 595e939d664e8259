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

use serde::Deserialize;
use serde::de::{self, DeserializeSeed, Deserializer, IntoDeserializer, MapAccess, SeqAccess};

use super::dto::ArgumentFields;
use super::evaluate::{EvaluateRequest, FrameworkBuilder};
use super::strict::Seed as StrictSeed;
use crate::mup::Activation;
use crate::qbaf::RelationKind;

/// The body's arguments and relations in `FrameworkBuilder`, and its other fields (with
/// `arguments` and `relations` empty); `None` when the body is not one this pass accepts.
pub fn parse_fast(body: &[u8]) -> Option<(FrameworkBuilder, EvaluateRequest)> {
    let mut de = serde_json::Deserializer::from_slice(body);
    let mut framework = FrameworkBuilder::default();
    let rest = de
        .deserialize_map(Body {
            framework: &mut framework,
        })
        .ok()?;
    de.end().ok()?;
    Some((framework, rest))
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

/// Refused: the caller reads the body again, the usual way, for the problem's words.
fn refused<E: de::Error>(_: crate::app::Rejection) -> E {
    E::custom("refused")
}

/// The top-level object.
struct Body<'f> {
    framework: &'f mut FrameworkBuilder,
}

impl<'de> de::Visitor<'de> for Body<'_> {
    type Value = EvaluateRequest;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a JSON object")
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<EvaluateRequest, A::Error> {
        let mut entries = Entries {
            map,
            framework: self.framework,
            seen: HashSet::new(),
            next: Next::Other,
            arguments_read: false,
            pending: Vec::new(),
        };
        let rest =
            EvaluateRequest::deserialize(de::value::MapAccessDeserializer::new(&mut entries))?;
        // JSON objects are unordered: relations read before the arguments are added after them.
        let Entries {
            framework, pending, ..
        } = entries;
        for (i, (kind, from, to)) in pending.iter().enumerate() {
            framework
                .relation(i, *kind, &from.0, &to.0)
                .map_err(refused)?;
        }
        Ok(rest)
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
struct Entries<'f, 'de, A> {
    map: A,
    framework: &'f mut FrameworkBuilder,
    /// Top-level keys so far: a repeated one is refused (as the strict parse refuses it).
    seen: HashSet<String>,
    next: Next,
    arguments_read: bool,
    /// Relations read before the arguments.
    pending: Vec<(RelationKind, Text<'de>, Text<'de>)>,
}

impl<'de, A: MapAccess<'de>> MapAccess<'de> for Entries<'_, 'de, A> {
    type Error = A::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, A::Error> {
        let Some(key) = self.map.next_key::<String>()? else {
            return Ok(None);
        };
        self.next = match key.as_str() {
            "arguments" => Next::Arguments,
            "relations" => Next::Relations,
            _ => Next::Other,
        };
        if !self.seen.insert(key.clone()) {
            return Err(de::Error::custom("repeated key"));
        }
        seed.deserialize(IntoDeserializer::<A::Error>::into_deserializer(key))
            .map(Some)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, A::Error> {
        let empty = || de::value::SeqDeserializer::<_, A::Error>::new(std::iter::empty::<()>());
        match self.next {
            Next::Arguments => {
                self.map.next_value_seed(Arguments {
                    framework: self.framework,
                })?;
                self.arguments_read = true;
                seed.deserialize(empty())
            }
            Next::Relations => {
                self.map.next_value_seed(Relations {
                    framework: self.arguments_read.then_some(&mut *self.framework),
                    pending: &mut self.pending,
                })?;
                seed.deserialize(empty())
            }
            Next::Other => self.map.next_value_seed(StrictSeed(seed)),
        }
    }
}

/// The `arguments` array, each pushed as it is read.
struct Arguments<'f> {
    framework: &'f mut FrameworkBuilder,
}

impl<'de> DeserializeSeed<'de> for Arguments<'_> {
    type Value = ();

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> de::Visitor<'de> for Arguments<'_> {
    type Value = ();

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("an array of arguments")
    }

    fn visit_seq<S: SeqAccess<'de>>(self, mut seq: S) -> Result<(), S::Error> {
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
            self.framework.argument(i, &fields).map_err(refused)?;
            i += 1;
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

/// The `relations` array: pushed as read once the arguments are in, else kept for later.
struct Relations<'f, 'de> {
    framework: Option<&'f mut FrameworkBuilder>,
    pending: &'f mut Vec<(RelationKind, Text<'de>, Text<'de>)>,
}

impl<'de> DeserializeSeed<'de> for Relations<'_, 'de> {
    type Value = ();

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> de::Visitor<'de> for Relations<'_, 'de> {
    type Value = ();

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("an array of relations")
    }

    fn visit_seq<S: SeqAccess<'de>>(mut self, mut seq: S) -> Result<(), S::Error> {
        let mut i = 0;
        while let Some(r) = seq.next_element::<RelationText<'de>>()? {
            match self.framework.as_deref_mut() {
                Some(framework) => framework
                    .relation(i, r.kind, &r.from.0, &r.to.0)
                    .map_err(refused)?,
                None => self.pending.push((r.kind, r.from, r.to)),
            }
            i += 1;
        }
        Ok(())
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
