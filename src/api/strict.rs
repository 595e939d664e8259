//! Strict JSON: a wrapper around serde_json's deserializer refusing what serde lets through and
//! the API never means. Every body goes through it (the body extractor), so the rule has one home:
//! - a key repeated in one object (serde keeps the last silently): refused, naming the key;
//! - a struct written as an array (`{"arguments": [["a"]]}`: serde's derived structs accept a
//!   sequence of their fields in order): refused where a struct is expected.
//!
//! [`parse_body`] is the one parse of a JSON request body, for HTTP and the command line alike.
//! Its errors carry a marker ([`DUPLICATE`], [`SHAPE`]) so the extractor can tell them from
//! serde's own, which it reports as before.

use serde::de::DeserializeOwned;

use crate::app::Rejection;

use super::evaluate::parse_json;
use std::collections::HashSet;

use serde::de::{
    self, DeserializeSeed, Deserializer, EnumAccess, IntoDeserializer, MapAccess, SeqAccess,
    VariantAccess, Visitor,
};

/// The start of the message of a repeated key; the key follows.
pub(crate) const DUPLICATE: &str = "duplicate key: ";
/// The message of a struct written as an array.
pub(crate) const SHAPE: &str = "an object is expected here, not an array";

/// A deserializer whose objects may not repeat a key and whose structs must be objects.
pub(crate) struct Strict<D>(pub D);

/// A visitor passing every nested deserializer on wrapped; `object_only` when a struct is
/// expected.
struct Wrap<V> {
    inner: V,
    object_only: bool,
}

impl<V> Wrap<V> {
    fn new(inner: V) -> Self {
        Wrap {
            inner,
            object_only: false,
        }
    }
}

macro_rules! forward_deserialize {
    ($($method:ident($($arg:ident: $ty:ty),*);)*) => {
        $(
            fn $method<V: Visitor<'de>>(self, $($arg: $ty,)* visitor: V) -> Result<V::Value, Self::Error> {
                self.0.$method($($arg,)* Wrap::new(visitor))
            }
        )*
    };
}

impl<'de, D: Deserializer<'de>> Deserializer<'de> for Strict<D> {
    type Error = D::Error;

    forward_deserialize! {
        deserialize_any(); deserialize_bool(); deserialize_i8(); deserialize_i16();
        deserialize_i32(); deserialize_i64(); deserialize_i128(); deserialize_u8();
        deserialize_u16(); deserialize_u32(); deserialize_u64(); deserialize_u128();
        deserialize_f32(); deserialize_f64(); deserialize_char(); deserialize_str();
        deserialize_string(); deserialize_bytes(); deserialize_byte_buf(); deserialize_option();
        deserialize_unit(); deserialize_unit_struct(name: &'static str);
        deserialize_newtype_struct(name: &'static str); deserialize_seq();
        deserialize_tuple(len: usize); deserialize_tuple_struct(name: &'static str, len: usize);
        deserialize_map();
        deserialize_enum(name: &'static str, variants: &'static [&'static str]);
        deserialize_identifier(); deserialize_ignored_any();
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        let wrap = Wrap {
            inner: visitor,
            object_only: true,
        };
        self.0.deserialize_struct(name, fields, wrap)
    }

    fn is_human_readable(&self) -> bool {
        self.0.is_human_readable()
    }
}

macro_rules! forward_visit {
    ($($method:ident($ty:ty);)*) => {
        $(
            fn $method<E: de::Error>(self, v: $ty) -> Result<Self::Value, E> {
                self.inner.$method(v)
            }
        )*
    };
}

impl<'de, V: Visitor<'de>> Visitor<'de> for Wrap<V> {
    type Value = V::Value;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.inner.expecting(f)
    }

    forward_visit! {
        visit_bool(bool); visit_i8(i8); visit_i16(i16); visit_i32(i32); visit_i64(i64);
        visit_i128(i128); visit_u8(u8); visit_u16(u16); visit_u32(u32); visit_u64(u64);
        visit_u128(u128); visit_f32(f32); visit_f64(f64); visit_char(char); visit_str(&str);
        visit_borrowed_str(&'de str); visit_string(String); visit_bytes(&[u8]);
        visit_borrowed_bytes(&'de [u8]); visit_byte_buf(Vec<u8>);
    }

    fn visit_none<E: de::Error>(self) -> Result<Self::Value, E> {
        self.inner.visit_none()
    }

    fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
        self.inner.visit_unit()
    }

    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        self.inner.visit_some(Strict(d))
    }

    fn visit_newtype_struct<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        self.inner.visit_newtype_struct(Strict(d))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
        if self.object_only {
            return Err(de::Error::custom(SHAPE));
        }
        self.inner.visit_seq(Elements(seq))
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
        self.inner.visit_map(Entries {
            map,
            seen: HashSet::new(),
        })
    }

    fn visit_enum<A: EnumAccess<'de>>(self, data: A) -> Result<Self::Value, A::Error> {
        self.inner.visit_enum(Variants(data))
    }
}

/// A seed deserializing through [`Strict`].
struct Seed<S>(S);

impl<'de, S: DeserializeSeed<'de>> DeserializeSeed<'de> for Seed<S> {
    type Value = S::Value;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        self.0.deserialize(Strict(d))
    }
}

struct Elements<A>(A);

impl<'de, A: SeqAccess<'de>> SeqAccess<'de> for Elements<A> {
    type Error = A::Error;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, A::Error> {
        self.0.next_element_seed(Seed(seed))
    }

    fn size_hint(&self) -> Option<usize> {
        self.0.size_hint()
    }
}

/// An object's entries, with the keys seen so far.
struct Entries<A> {
    map: A,
    seen: HashSet<String>,
}

impl<'de, A: MapAccess<'de>> MapAccess<'de> for Entries<A> {
    type Error = A::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, A::Error> {
        // JSON keys are strings: read it, check it, then hand it to the key's own type.
        let Some(key) = self.map.next_key::<String>()? else {
            return Ok(None);
        };
        if !self.seen.insert(key.clone()) {
            return Err(de::Error::custom(format!("{DUPLICATE}{key}")));
        }
        seed.deserialize(IntoDeserializer::<A::Error>::into_deserializer(key))
            .map(Some)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, A::Error> {
        self.map.next_value_seed(Seed(seed))
    }

    fn size_hint(&self) -> Option<usize> {
        self.map.size_hint()
    }
}

struct Variants<A>(A);

impl<'de, A: EnumAccess<'de>> EnumAccess<'de> for Variants<A> {
    type Error = A::Error;
    type Variant = Variant<A::Variant>;

    fn variant_seed<S: DeserializeSeed<'de>>(
        self,
        seed: S,
    ) -> Result<(S::Value, Self::Variant), A::Error> {
        let (value, variant) = self.0.variant_seed(seed)?;
        Ok((value, Variant(variant)))
    }
}

struct Variant<A>(A);

impl<'de, A: VariantAccess<'de>> VariantAccess<'de> for Variant<A> {
    type Error = A::Error;

    fn unit_variant(self) -> Result<(), A::Error> {
        self.0.unit_variant()
    }

    fn newtype_variant_seed<S: DeserializeSeed<'de>>(self, seed: S) -> Result<S::Value, A::Error> {
        self.0.newtype_variant_seed(Seed(seed))
    }

    fn tuple_variant<V: Visitor<'de>>(self, len: usize, visitor: V) -> Result<V::Value, A::Error> {
        self.0.tuple_variant(len, Wrap::new(visitor))
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, A::Error> {
        let wrap = Wrap {
            inner: visitor,
            object_only: true,
        };
        self.0.struct_variant(fields, wrap)
    }
}

/// Why a body was refused by the strict rules: the field path and the message.
#[derive(Debug, PartialEq)]
pub(crate) struct Refused {
    /// Where (serde_path_to_error's path; `.` is the body itself).
    pub path: String,
    /// The repeated key, for a duplicate.
    pub key: Option<String>,
}

/// Deserializes `body` strictly. `Ok(None)` when it fails for a reason of serde's own (the caller
/// reports that as it always has); `Err` when a strict rule refuses it.
pub(crate) fn deserialize<T: serde::de::DeserializeOwned>(
    body: &[u8],
) -> Result<Option<T>, Refused> {
    let mut de = serde_json::Deserializer::from_slice(body);
    match serde_path_to_error::deserialize::<_, T>(Strict(&mut de)) {
        Ok(value) => Ok(de.end().is_ok().then_some(value)),
        Err(e) => {
            // A key refused before it was read whole is the path's last segment, `?`: the
            // place is the object holding it.
            let path = e.path().to_string();
            let path = match path.strip_suffix("?").map(|p| p.trim_end_matches('.')) {
                Some("") => ".".to_string(),
                Some(parent) => parent.to_string(),
                None => path,
            };
            let message = e.into_inner().to_string();
            // serde_json adds " at line L column C" to every message.
            let message = message
                .rfind(" at line ")
                .map_or(message.as_str(), |at| &message[..at]);
            if let Some(key) = message.strip_prefix(DUPLICATE) {
                return Err(Refused {
                    path,
                    key: Some(key.to_string()),
                });
            }
            if message == SHAPE {
                return Err(Refused { path, key: None });
            }
            Ok(None)
        }
    }
}

/// A JSON body as `T`, strictly (this module); any other error is reported as [`parse_json`]
/// reports it (a body that is no object, syntax, types, missing fields).
pub fn parse_body<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, Rejection> {
    if !bytes.trim_ascii_start().starts_with(b"{") {
        return parse_json(bytes);
    }
    match deserialize::<T>(bytes) {
        Ok(Some(value)) => Ok(value),
        Ok(None) => parse_json(bytes),
        Err(Refused {
            path,
            key: Some(key),
        }) => {
            let field = if path == "." {
                key.clone()
            } else {
                format!("{path}.{key}")
            };
            let place = if path == "." {
                "the body".to_string()
            } else {
                path
            };
            Err(Rejection::invalid(
                field,
                format!(
                    "the key {key:?} appears more than once in {place}; each key may appear once \
                     (JSON objects with repeated keys are ambiguous)"
                ),
            ))
        }
        Err(Refused { path, key: None }) => Err(Rejection::invalid(
            path.clone(),
            format!("{path} must be a JSON object, not an array"),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;
    use std::collections::BTreeMap;

    #[derive(Debug, Deserialize, PartialEq)]
    struct Argument {
        id: String,
        #[serde(default)]
        base_score: Option<f64>,
    }

    #[derive(Debug, Deserialize, PartialEq)]
    struct Body {
        #[serde(default)]
        arguments: Vec<Argument>,
        #[serde(default)]
        labels: BTreeMap<String, String>,
        #[serde(default)]
        preferences: BTreeMap<String, BTreeMap<String, String>>,
    }

    fn refused(body: &str) -> Refused {
        deserialize::<Body>(body.as_bytes()).expect_err(body)
    }

    #[test]
    fn a_repeated_key_is_refused_with_its_place_and_name() {
        let r = refused(r#"{"labels": {"room": "3B", "room": "4A"}}"#);
        assert_eq!(
            (r.path.as_str(), r.key.as_deref()),
            ("labels", Some("room"))
        );
        let r = refused(r#"{"preferences": {"u": {"a": "+", "a": "-"}}}"#);
        assert_eq!(
            (r.path.as_str(), r.key.as_deref()),
            ("preferences.u", Some("a"))
        );
        let r = refused(r#"{"arguments": [{"id": "a"}, {"id": "b", "id": "c"}]}"#);
        assert_eq!(
            (r.path.as_str(), r.key.as_deref()),
            ("arguments[1]", Some("id"))
        );
        let r = refused(r#"{"labels": {}, "labels": {}}"#);
        assert_eq!((r.path.as_str(), r.key.as_deref()), (".", Some("labels")));
    }

    #[test]
    fn a_struct_written_as_an_array_is_refused() {
        let r = refused(r#"{"arguments": [["a"]]}"#);
        assert_eq!((r.path.as_str(), r.key), ("arguments[0]", None));
        assert_eq!(refused(r#"[[]]"#).key, None);
    }

    #[test]
    fn what_serde_accepts_otherwise_is_read_the_same_and_its_errors_left_to_it() {
        let body = r#"{"arguments": [{"id": "a", "base_score": 0.5}], "labels": {"room": "3B"},
            "preferences": {"u": {"a": "+", "b": "-"}, "v": {"a": "-"}}}"#;
        let strict: Body = deserialize(body.as_bytes()).unwrap().unwrap();
        assert_eq!(strict, serde_json::from_str::<Body>(body).unwrap());
        // Serde's own errors (a wrong type, bad syntax, trailing data) are not strict refusals.
        for body in [r#"{"arguments": 3}"#, r#"{"labels": "#, r#"{} x"#] {
            assert_eq!(deserialize::<Body>(body.as_bytes()), Ok(None), "{body}");
        }
    }
}
