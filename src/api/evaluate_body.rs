//! An evaluate body read in one pass, straight into its [`FrameworkBuilder`]: the arguments and
//! relations are read by hand (`Scanner`) and validated as they are read, their ids borrowed
//! from the body, with no vector of wire arguments in between (`mupqbaf evaluate` of 10^6
//! arguments, issue 21). The other fields are small: their text is read by [`EvaluateRequest`]'s
//! own derived `Deserialize`, strictly.
//!
//! This is only the fast way to an answer the wire type gives too: it answers `None` at the
//! first thing it does not accept (a syntax or type error, a repeated or unknown key, a key
//! written with escapes, an invalid argument or relation), and the caller then reads the body
//! the usual way (`strict::parse_body` into [`EvaluateRequest`], then
//! [`EvaluateRequest::parse`]), which names the problem. Whatever it accepts, that way accepts
//! the same, with the same result: the same strict rules, the same builder (property tests
//! compare the two on random bodies and numbers).

use std::borrow::Cow;
use std::sync::mpsc;

use super::dto::ArgumentFields;
use super::evaluate::{EvaluateRequest, FrameworkBuilder};
use crate::mup::Activation;
use crate::qbaf::RelationKind;

/// Bodies from this size on are read on two threads: this one parses the JSON while another
/// builds the QBAF, whose id lookups are cache misses at that size. Below it a thread costs more
/// than it saves.
const PIPELINED_BYTES: usize = 1 << 20;

/// Items handed from the parse to the builder at a time: enough to amortise the hand-over, few
/// enough that a batch stays a small allocation (about 64 KB).
const BATCH: usize = 512;

/// Number literals up to this length are parsed by Rust's `str::parse` (their exponent has at
/// most a few digits); longer ones by serde_json, which reads any exponent exactly.
const SHORT_NUMBER: usize = 32;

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
        // unused is mostly address space: the tables are zeroed memory, touched where written.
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
    // Checked once here, the body's strings are then borrowed without a check each (a body
    // that is not UTF-8 is one the usual read refuses).
    let text = std::str::from_utf8(body).ok()?;
    Scanner { text, at: 0 }.body(emit)
}

/// Where the parse hands what it reads; `None` stops it.
type Emit<'e, 'de> = dyn FnMut(Item<'de>) -> Option<()> + 'e;

/// What the parse reads, in body order.
enum Item<'de> {
    /// An argument, checked by the builder: the parse is the slower side.
    Argument(Argument<'de>),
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
                // An argument without an id is refused: the usual read names the field.
                let id = a.id.as_ref()?;
                let fields = ArgumentFields {
                    id: &id.0,
                    base_score: a.base_score,
                    label: a.label.as_ref().map(|t| &*t.0),
                    owner: a.owner.as_ref().map(|t| &*t.0),
                    description: a.description.as_ref().map(|t| &*t.0),
                    activation: a.activation,
                };
                self.framework.argument(self.arguments, &fields).ok()?;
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
            Item::Argument(a) => {
                if let Some(id) = &a.id {
                    self.framework.prefetch(&id.0);
                }
            }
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

/// One relation object, its ids borrowed.
struct RelationText<'de> {
    kind: RelationKind,
    from: Text<'de>,
    to: Text<'de>,
}

/// The body read by hand: a JSON object whose `arguments` and `relations` are arrays of flat
/// objects. It reads their keys and values itself, a few bytes at a time, where serde_json's
/// visitors took four times as long (0.45 s of the 10^6-argument command), and hands every
/// other entry's text to the strict reader. It accepts only what the usual read accepts, with
/// the same values: anything else ends it with `None`, and the caller reads the body the usual
/// way.
struct Scanner<'de> {
    text: &'de str,
    at: usize,
}

impl<'de> Scanner<'de> {
    fn peek(&self) -> Option<u8> {
        self.text.as_bytes().get(self.at).copied()
    }

    /// Skips JSON whitespace.
    fn ws(&mut self) {
        while let Some(b' ' | b'\t' | b'\n' | b'\r') = self.peek() {
            self.at += 1;
        }
    }

    /// Whitespace, then `byte`.
    fn eat(&mut self, byte: u8) -> Option<()> {
        self.ws();
        (self.peek()? == byte).then(|| self.at += 1)
    }

    /// Whitespace, then `,` (`Some(true)`: another item follows) or `close` (`Some(false)`).
    fn next_or(&mut self, close: u8) -> Option<bool> {
        self.ws();
        let b = self.peek()?;
        self.at += 1;
        match b {
            b',' => Some(true),
            b if b == close => Some(false),
            _ => None,
        }
    }

    /// A string; its escapes, if any, decoded by serde_json. A control character (which JSON
    /// strings may not hold) ends the scan.
    fn string(&mut self) -> Option<Text<'de>> {
        self.ws();
        if self.peek()? != b'"' {
            return None;
        }
        let start = self.at;
        let bytes = self.text.as_bytes();
        let mut i = start + 1;
        loop {
            match *bytes.get(i)? {
                b'"' => break,
                b'\\' => return self.escaped(start),
                b if b < 0x20 => return None,
                _ => i += 1,
            }
        }
        self.at = i + 1;
        Some(Text(Cow::Borrowed(&self.text[start + 1..i])))
    }

    /// Where the string opening at `start` closes (its escapes skipped).
    fn string_end(&self, start: usize) -> Option<usize> {
        let bytes = self.text.as_bytes();
        let mut i = start + 1;
        loop {
            match *bytes.get(i)? {
                b'"' => return Some(i),
                b'\\' => i += 2,
                _ => i += 1,
            }
        }
    }

    /// The string opening at `start`, which holds an escape.
    fn escaped(&mut self, start: usize) -> Option<Text<'de>> {
        let end = self.string_end(start)?;
        self.at = end + 1;
        let decoded: String = serde_json::from_str(self.text.get(start..=end)?).ok()?;
        Some(Text(Cow::Owned(decoded)))
    }

    /// A key without escapes (one with them is left to the usual read).
    fn key(&mut self) -> Option<&'de str> {
        let key = self.string()?;
        let Cow::Borrowed(key) = key.0 else {
            return None;
        };
        self.eat(b':')?;
        Some(key)
    }

    /// A JSON number, as serde_json reads it into an `f64`: correctly rounded (`float_roundtrip`),
    /// as Rust's own parse is for a short literal. A long one is left to serde_json itself: Rust
    /// stops counting an exponent's digits at 65,536, serde_json does not, so `1` + 65,536
    /// zeros + `e-655360` would read 1.0 here and 0.0 there.
    fn number(&mut self) -> Option<f64> {
        self.ws();
        let bytes = self.text.as_bytes();
        let start = self.at;
        let mut i = start;
        let digits = |i: &mut usize| {
            let from = *i;
            while bytes.get(*i).is_some_and(u8::is_ascii_digit) {
                *i += 1;
            }
            *i > from
        };
        if bytes.get(i) == Some(&b'-') {
            i += 1;
        }
        match bytes.get(i)? {
            b'0' => i += 1,
            b'1'..=b'9' => {
                digits(&mut i);
            }
            _ => return None,
        }
        if bytes.get(i) == Some(&b'.') {
            i += 1;
            if !digits(&mut i) {
                return None;
            }
        }
        if let Some(b'e' | b'E') = bytes.get(i) {
            i += 1;
            if let Some(b'+' | b'-') = bytes.get(i) {
                i += 1;
            }
            if !digits(&mut i) {
                return None;
            }
        }
        self.at = i;
        let literal = &self.text[start..i];
        let value: f64 = if literal.len() <= SHORT_NUMBER {
            literal.parse().ok()?
        } else {
            serde_json::from_str(literal).ok()?
        };
        // serde_json refuses a number beyond f64's range.
        value.is_finite().then_some(value)
    }

    /// `null`, when it comes next.
    fn null(&mut self) -> bool {
        self.ws();
        let null = self.text[self.at..].starts_with("null");
        if null {
            self.at += 4;
        }
        null
    }

    /// A string, or `null` for none.
    fn optional_string(&mut self) -> Option<Option<Text<'de>>> {
        if self.null() {
            return Some(None);
        }
        self.string().map(Some)
    }

    /// Skips any JSON value and gives its text (checked later, by the strict reader).
    fn value(&mut self) -> Option<&'de str> {
        self.ws();
        let bytes = self.text.as_bytes();
        let start = self.at;
        let mut i = start;
        let mut depth = 0usize;
        loop {
            match *bytes.get(i)? {
                b'"' => i = self.string_end(i)? + 1,
                b'{' | b'[' => {
                    depth += 1;
                    i += 1;
                }
                b'}' | b']' if depth > 0 => {
                    depth -= 1;
                    i += 1;
                }
                b',' | b'}' | b']' | b' ' | b'\t' | b'\n' | b'\r' if depth == 0 => break,
                _ => i += 1,
            }
            // A string or a container at the top ends the value; a scalar ends at a delimiter.
            if depth == 0 && matches!(bytes[i - 1], b'"' | b'}' | b']') {
                break;
            }
        }
        self.at = i;
        (i > start).then(|| &self.text[start..i])
    }

    /// `open item, ... close`, each item read by `item` (an array's or an object's).
    fn items(
        &mut self,
        open: u8,
        close: u8,
        mut item: impl FnMut(&mut Self) -> Option<()>,
    ) -> Option<()> {
        self.eat(open)?;
        self.ws();
        if self.peek()? == close {
            self.at += 1;
            return Some(());
        }
        loop {
            item(self)?;
            if !self.next_or(close)? {
                return Some(());
            }
        }
    }

    /// `[ item, ... ]`, each item read by `item`.
    fn array(&mut self, item: impl FnMut(&mut Self) -> Option<()>) -> Option<()> {
        self.items(b'[', b']', item)
    }

    /// `{ key: value, ... }`, each entry read by `entry` once its key is read.
    fn object(&mut self, mut entry: impl FnMut(&mut Self, &'de str) -> Option<()>) -> Option<()> {
        self.items(b'{', b'}', |s| {
            let key = s.key()?;
            entry(s, key)
        })
    }

    /// An argument object (`ArgumentDto`'s fields, each at most once).
    fn argument(&mut self) -> Option<Argument<'de>> {
        let mut a = Argument::default();
        let mut seen = 0u8;
        self.object(|s, key| {
            let bit = match key {
                "id" => {
                    a.id = Some(s.string()?);
                    1
                }
                // `null` is refused, as `ArgumentDto`'s `present_number` refuses it.
                "base_score" => {
                    a.base_score = Some(s.number()?);
                    2
                }
                "label" => {
                    a.label = s.optional_string()?;
                    4
                }
                "owner" => {
                    a.owner = s.optional_string()?;
                    8
                }
                "description" => {
                    a.description = s.optional_string()?;
                    16
                }
                "activation" => {
                    a.activation = match s.optional_string()? {
                        None => None,
                        Some(t) => Some(match &*t.0 {
                            "explicit" => Activation::Explicit,
                            "any_supporter" => Activation::AnySupporter,
                            _ => return None,
                        }),
                    };
                    32
                }
                _ => return None,
            };
            // A repeated key is refused, as the strict read refuses it.
            (seen & bit == 0).then(|| seen |= bit)
        })?;
        Some(a)
    }

    /// A relation object: `type`, `from` and `to`, each once.
    fn relation(&mut self) -> Option<RelationText<'de>> {
        let (mut kind, mut from, mut to) = (None, None, None);
        self.object(|s, key| {
            let repeated = match key {
                "type" => kind
                    .replace(match &*s.string()?.0 {
                        "attack" => RelationKind::Attack,
                        "support" => RelationKind::Support,
                        _ => return None,
                    })
                    .is_some(),
                "from" => from.replace(s.string()?).is_some(),
                "to" => to.replace(s.string()?).is_some(),
                _ => return None,
            };
            (!repeated).then_some(())
        })?;
        Some(RelationText {
            kind: kind?,
            from: from?,
            to: to?,
        })
    }

    /// The whole body: its arguments and relations handed to `emit`, the other fields read by
    /// the strict reader from their own text.
    fn body(mut self, emit: &mut Emit<'_, 'de>) -> Option<EvaluateRequest> {
        let (mut arguments, mut relations) = (false, false);
        let mut rest = String::from(r#"{"arguments":[]"#);
        self.object(|s, key| match key {
            "arguments" if !arguments => {
                arguments = true;
                s.array(|s| emit(Item::Argument(s.argument()?)))?;
                emit(Item::ArgumentsEnd)
            }
            "relations" if !relations => {
                relations = true;
                s.array(|s| emit(Item::Relation(s.relation()?)))
            }
            "arguments" | "relations" => None,
            _ => {
                let value = s.value()?;
                rest.push_str(&format!(",\"{key}\":{value}"));
                Some(())
            }
        })?;
        self.ws();
        if !arguments || self.at != self.text.len() {
            return None;
        }
        rest.push('}');
        super::strict::parse_body(rest.as_bytes()).ok()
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

    #[test]
    fn a_long_number_reads_as_serde_json_reads_it() {
        let exponent_long = format!("1{}e-655360", "0".repeat(65_536));
        let mantissa_long = format!("0.{}1e700000", "0".repeat(700_000));
        let digits_long = format!("0.{}", "3".repeat(400));
        for text in [&exponent_long, &mantissa_long, &digits_long] {
            let mut scanner = Scanner { text, at: 0 };
            let ours = scanner.number().map(f64::to_bits);
            assert_eq!(scanner.at, text.len());
            let theirs = serde_json::from_str::<f64>(text).ok().map(f64::to_bits);
            assert_eq!(ours, theirs, "{:.40}", text);
        }
        let body = format!(r#"{{"arguments":[{{"id":"a","base_score":{exponent_long}}}]}}"#);
        let got = fast(&body).expect("read in one pass").expect("valid");
        same(&got, &dto(&body).expect("valid"), "a long base score");
        assert_eq!(got.qbaf.base_scores(), [0.0]);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2048))]

        #[test]
        fn a_number_reads_as_serde_json_reads_it(
            text in "-?(0|[1-9][0-9]{0,25})(\\.[0-9]{1,25})?([eE][+-]?[0-9]{1,8})?|[-+.0-9eE]{1,12}"
        ) {
            let mut scanner = Scanner { text: &text, at: 0 };
            let ours = scanner.number().filter(|_| scanner.at == text.len());
            let theirs = serde_json::from_str::<f64>(&text).ok();
            proptest::prop_assert_eq!(ours.map(f64::to_bits), theirs.map(f64::to_bits), "{}", text);
        }

        /// Bodies of random key orders, spacing and awkward values: what the one-pass read
        /// accepts, the wire type accepts with the same result; what it refuses in words, the
        /// wire type refuses in the same words.
        #[test]
        fn a_random_body_reads_as_the_wire_type_reads_it(
            arguments in proptest::collection::vec(
                proptest::collection::vec(
                    (
                        proptest::prop_oneof![1 => proptest::strategy::Just(0usize), 24 => 1usize..6],
                        0usize..64,
                    ),
                    0..3,
                ),
                3..7,
            ),
            relations in proptest::collection::vec(
                proptest::prop_oneof![
                    12 => proptest::strategy::Just(Vec::new()),
                    1 => proptest::collection::vec((0usize..4, 0usize..64), 1..2),
                ],
                0..6,
            ),
            others in proptest::collection::vec(0usize..OTHERS.len(), 0..4),
            spaces in proptest::collection::vec(0usize..4, 64),
            relations_first in proptest::bool::ANY,
        ) {
            let mut gap = spaces.iter().cycle().map(|&k| [" ", "", "\n\t", "  \r\n"][k]);
            let object = |entries: Vec<String>, gap: &mut dyn Iterator<Item = &'static str>| {
                let inner: Vec<String> = entries
                    .into_iter()
                    .map(|e| format!("{}{e}{}", gap.next().unwrap_or(""), gap.next().unwrap_or("")))
                    .collect();
                format!("{{{}}}", inner.join(","))
            };
            let args: Vec<String> = arguments
                .iter()
                .enumerate()
                .map(|(n, keys)| {
                    let mut entries = vec![format!(r#""id":"a{n}""#)];
                    for &(k, v) in keys {
                        let (key, values) = ARGUMENT_VALUES[k];
                        entries.push(format!(r#""{key}":{}"#, values[v % values.len()]));
                    }
                    object(entries, &mut gap)
                })
                .collect();
            let rels: Vec<String> = relations
                .iter()
                .enumerate()
                .map(|(n, keys)| {
                    let mut entries = vec![
                        format!(r#""type":"{}""#, if n % 2 == 0 { "attack" } else { "support" }),
                        format!(r#""from":"a{}""#, n % 3),
                        format!(r#""to":"a{}""#, (n + 1) % 4),
                    ];
                    for &(k, v) in keys {
                        let key = ["type", "from", "to", "weight"][k];
                        entries.push(format!(r#""{key}":{}"#, RELATION_VALUES[v % RELATION_VALUES.len()]));
                    }
                    object(entries, &mut gap)
                })
                .collect();
            let mut top = vec![
                format!(r#""arguments":[{}]"#, args.join(",")),
                format!(r#""relations":[{}]"#, rels.join(",")),
            ];
            if relations_first {
                top.swap(0, 1);
            }
            top.extend(others.iter().map(|&o| OTHERS[o].to_string()));
            let body = object(top, &mut gap);
            let want = dto(&body);
            if let Some(got) = fast(&body) {
                match (got, want) {
                    (Ok(got), Ok(want)) => same(&got, &want, &body),
                    (got, want) => proptest::prop_assert_eq!(got.err(), want.err(), "{}", body),
                }
            }
        }
    }

    /// Values each key of an argument may get in a random body, mostly good (`id` is given
    /// first, so a second one is always refused).
    const ARGUMENT_VALUES: &[(&str, &[&str])] = &[
        ("id", &[r#""a1""#, r#""a 1""#, r#""\u0061\u0039""#]),
        (
            "base_score",
            &[
                "0.25",
                "-0",
                "-0.0",
                "1",
                "0",
                "1e-3",
                "0.10000000000000001",
                "2.5E-1",
                "1.5",
                "null",
            ],
        ),
        ("label", TEXTS),
        ("owner", TEXTS),
        ("description", TEXTS),
        (
            "activation",
            &[
                r#""explicit""#,
                r#""any_supporter""#,
                "null",
                r#""sometimes""#,
            ],
        ),
    ];

    /// Strings, awkward and not.
    const TEXTS: &[&str] = &[
        r#""plain""#,
        r#""a \"quoted\" label ]}""#,
        r#""tab\tand\\""#,
        "null",
        r#""""#,
        r#""caf\u00e9""#,
        "\"caf\u{e9} ok\"",
        "1",
    ];

    /// Values a relation's key may get in a random body.
    const RELATION_VALUES: &[&str] = &[
        r#""attack""#,
        r#""support""#,
        r#""a0""#,
        r#""a9""#,
        "null",
        "1",
        r#""a\u0031""#,
    ];

    /// Other top-level entries, good and bad.
    const OTHERS: &[&str] = &[
        r#""semantics":"df_quad""#,
        r#""semantics":"nonsense""#,
        r#""options":["a0","a1"]"#,
        r#""options":["a]\"0"]"#,
        r#""preferences":{"u":{"a0":"+","a1":"-"}}"#,
        r#""explain" : true"#,
        r#""seed":7"#,
        r#""solver":{"max_steps":50,"epsilon":1e-6}"#,
        r#""bogus":{"x":[1,{"y":"}"}]}"#,
        r#""arguments":[]"#,
        r#""relations":[]"#,
        r#""semantics":"df_quad""#,
    ];
}
