//! Uncertainpy's `.bag` text format for QBAFs, read and written at the edge (`POST /v1/evaluate`
//! with `Content-Type: text/plain`, `mupqbaf evaluate --format bag`, `mupqbaf convert`,
//! `GET /v1/sessions/{id}/framework.bag`).
//!
//! The format, as Uncertainpy's `BAG` reader takes it: one statement per line, `arg(NAME, SCORE)`
//! for an argument with its base score, `att(FROM, TO)` for an attack and `sup(FROM, TO)` for a
//! support, optionally ended by `.`; blank lines are skipped. It has no quoting, so a name is
//! whatever lies between the delimiters (here it must also be a valid argument id). Beyond
//! Uncertainpy, this reader accepts spaces anywhere between tokens, `%` comments to the end of the
//! line (Prolog's) and relations before the arguments they name; it never writes comments, so its
//! output stays readable by Uncertainpy.
//!
//! A bag carries arguments, base scores, attacks and supports only: no labels, options,
//! preferences, semantics or activation. [`parse`] gives the `/v1/evaluate` body of that QBAF (every
//! base score explicit), and [`write`] prints one back: arguments in order, then relations in
//! order, numbers in the shortest form that reads back to the same `f64`. So
//! `parse(write(x)) == x` for every body `parse` can give, and `write` is a fixed point of
//! `write ∘ parse`.

use std::fmt::Write as _;

use crate::app::session::Session;
use crate::mup::activation;
use crate::qbaf::{Qbaf, QbafError, RelationKind};

use super::dto::{ArgumentDto, RelationDto};
use super::evaluate::EvaluateRequest;
use crate::app::rejection::{RejectKind, Rejection};

/// Where a token starts: line and column (in characters), both from 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Pos {
    line: u32,
    column: u32,
}

/// The positions of one statement's parts, to point errors found after parsing at them.
struct Spans {
    statement: Pos,
    first: Pos,
    second: Pos,
}

/// Reads a `.bag` body (UTF-8). A syntax error is a 400 `malformed-bag`; an invalid id or base
/// score, a duplicate argument or relation, an unknown argument in `att`/`sup` and an attack that
/// is also a support are the 422s a JSON body gets, with `field` naming the equivalent JSON path
/// (`relations[2].to`). Every error carries `line` and `column`.
pub fn parse_bytes(body: &[u8]) -> Result<EvaluateRequest, Rejection> {
    match std::str::from_utf8(body) {
        Ok(text) => parse(text),
        Err(e) => {
            let valid = &body[..e.valid_up_to()];
            let line = valid.iter().filter(|&&b| b == b'\n').count() + 1;
            let start = valid.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            let column = String::from_utf8_lossy(&valid[start..]).chars().count() + 1;
            Err(syntax(
                pos(line, column),
                "the body is not UTF-8 text".to_string(),
            ))
        }
    }
}

/// [`parse_bytes`] of a string.
pub fn parse(text: &str) -> Result<EvaluateRequest, Rejection> {
    let mut arguments = Vec::new();
    let mut relations = Vec::new();
    let mut argument_spans = Vec::new();
    let mut relation_spans = Vec::new();
    for (i, raw) in text.split('\n').enumerate() {
        let line = raw.strip_suffix('\r').unwrap_or(raw);
        let mut s = Scanner::new(line, i + 1);
        s.skip_space();
        if s.at_end() {
            continue;
        }
        let statement = s.pos();
        let kind = s.word();
        let kind = match kind.as_str() {
            "arg" => None,
            "att" => Some(RelationKind::Attack),
            "sup" => Some(RelationKind::Support),
            "" => return Err(s.unexpected("a statement (arg, att or sup)")),
            other => {
                return Err(syntax(
                    statement,
                    format!("unknown statement {other:?}; expected arg, att or sup"),
                ));
            }
        };
        s.expect('(')?;
        let first = s.skip_space_then_pos();
        let name = s.name();
        if name.is_empty() {
            return Err(s.unexpected("an argument id"));
        }
        s.expect(',')?;
        let second = s.skip_space_then_pos();
        let spans = Spans {
            statement,
            first,
            second,
        };
        match kind {
            None => {
                let value = s.name();
                if value.is_empty() {
                    return Err(s.unexpected("a base score"));
                }
                let score: f64 = value.parse().map_err(|_| {
                    syntax(
                        second,
                        format!("{value:?} is not a number; a base score is a number in [0, 1]"),
                    )
                    .with_field(format!("arguments[{}].base_score", arguments.len()))
                })?;
                arguments.push(ArgumentDto {
                    id: name,
                    base_score: Some(score),
                    label: None,
                    owner: None,
                    description: None,
                    activation: None,
                });
                argument_spans.push(spans);
            }
            Some(kind) => {
                let to = s.name();
                if to.is_empty() {
                    return Err(s.unexpected("an argument id"));
                }
                relations.push(RelationDto::new(kind, &name, &to));
                relation_spans.push(spans);
            }
        }
        s.expect(')')?;
        s.skip_space();
        s.eat('.');
        s.skip_space();
        if !s.at_end() {
            return Err(s.unexpected("the end of the line (one statement per line)"));
        }
    }
    validate(&arguments, &relations, &argument_spans, &relation_spans)?;
    Ok(EvaluateRequest {
        arguments,
        relations,
        ..EvaluateRequest::default()
    })
}

/// The QBAF rules a JSON body meets (ids, scores, duplicates, known ends, R⁻ ∩ R⁺ = ∅), checked by
/// the same builder, with each error pointed at its token.
fn validate(
    arguments: &[ArgumentDto],
    relations: &[RelationDto],
    argument_spans: &[Spans],
    relation_spans: &[Spans],
) -> Result<(), Rejection> {
    let mut qbaf = Qbaf::default();
    for (i, (a, span)) in arguments.iter().zip(argument_spans).enumerate() {
        let field = format!("arguments[{i}]");
        let (id, score, _) = a.parse(&field).map_err(|p| {
            let at = if p
                .field
                .as_deref()
                .is_some_and(|f| f.ends_with(".base_score"))
            {
                span.second
            } else {
                span.first
            };
            located(p, at)
        })?;
        qbaf.push_argument(id, score).map_err(|e| {
            located(
                Rejection::from_qbaf(&e, "arguments", "relations")
                    .with_field(format!("{field}.id")),
                span.first,
            )
        })?;
    }
    for (i, (r, span)) in relations.iter().zip(relation_spans).enumerate() {
        qbaf.push_relation(r.kind, &r.from, &r.to, i).map_err(|e| {
            let at = match &e {
                QbafError::UnknownArgument { unknown, from, .. } if unknown == from => span.first,
                QbafError::UnknownArgument { .. } => span.second,
                _ => span.statement,
            };
            located(Rejection::from_qbaf(&e, "arguments", "relations"), at)
        })?;
    }
    Ok(())
}

/// The bag of a `/v1/evaluate` body's QBAF: every argument with its base score (0.5 when absent),
/// then every relation, in the body's order. Labels, options and the other fields have no place
/// in the format and are left out.
pub fn write(req: &EvaluateRequest) -> String {
    let mut out = String::new();
    for a in &req.arguments {
        // `{}` of an f64 is the shortest decimal that reads back to the same value.
        let _ = writeln!(out, "arg({}, {}).", a.id, a.base_score.unwrap_or(0.5));
    }
    for r in &req.relations {
        let kind = match r.kind {
            RelationKind::Attack => "att",
            RelationKind::Support => "sup",
        };
        let _ = writeln!(out, "{kind}({}, {}).", r.from, r.to);
    }
    out
}

/// A session's current QBAF as a `/v1/evaluate` body: the effectively active arguments (options
/// always) with their current base scores, and the relations between them, in framework order.
/// Inactive arguments and their relations are left out, since they take no part in the
/// evaluation (SPEC §3): the body evaluates to the session's strengths under its semantics, which
/// the body names.
pub fn session_request(session: &Session) -> EvaluateRequest {
    let framework = session.framework();
    let state = session.state();
    let active = activation::closure(framework, &state.explicit, &[]);
    let q = framework.qbaf();
    let arguments = (0..q.len())
        .filter(|&a| active[a])
        .map(|a| ArgumentDto {
            id: q.id(a).to_string(),
            base_score: Some(state.base[a]),
            label: None,
            owner: None,
            description: None,
            activation: None,
        })
        .collect();
    let relations = q
        .relations()
        .iter()
        .filter(|r| active[r.from] && active[r.to])
        .map(|r| RelationDto::new(r.kind, q.id(r.from).as_str(), q.id(r.to).as_str()))
        .collect();
    EvaluateRequest {
        arguments,
        relations,
        semantics: Some(state.semantics),
        ..EvaluateRequest::default()
    }
}

fn pos(line: usize, column: usize) -> Pos {
    let clamp = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
    Pos {
        line: clamp(line),
        column: clamp(column),
    }
}

/// The problem at `at`: the members, and the detail starting with the position for people.
fn located(mut p: Rejection, at: Pos) -> Rejection {
    p.detail = format!("line {}, column {}: {}", at.line, at.column, p.detail);
    p.at(at.line, at.column)
}

fn syntax(at: Pos, detail: String) -> Rejection {
    located(Rejection::new(RejectKind::MalformedBag, detail), at)
}

/// A cursor over one line, counting columns in characters.
struct Scanner<'a> {
    chars: std::iter::Peekable<std::str::Chars<'a>>,
    line: usize,
    column: usize,
}

impl<'a> Scanner<'a> {
    fn new(text: &'a str, line: usize) -> Self {
        Self {
            chars: text.chars().peekable(),
            line,
            column: 1,
        }
    }

    fn pos(&self) -> Pos {
        pos(self.line, self.column)
    }

    /// The next character; a `%` comment reads as the end of the line.
    fn peek(&mut self) -> Option<char> {
        self.chars.peek().copied().filter(|&c| c != '%')
    }

    fn bump(&mut self) {
        self.chars.next();
        self.column += 1;
    }

    fn at_end(&mut self) -> bool {
        self.peek().is_none()
    }

    fn skip_space(&mut self) {
        while self.peek().is_some_and(char::is_whitespace) {
            self.bump();
        }
    }

    fn skip_space_then_pos(&mut self) -> Pos {
        self.skip_space();
        self.pos()
    }

    fn eat(&mut self, c: char) -> bool {
        let hit = self.peek() == Some(c);
        if hit {
            self.bump();
        }
        hit
    }

    /// Letters of a statement keyword.
    fn word(&mut self) -> String {
        let mut w = String::new();
        while let Some(c) = self.peek().filter(char::is_ascii_alphabetic) {
            w.push(c);
            self.bump();
        }
        w
    }

    /// A name or number: everything up to a delimiter, space or comment.
    fn name(&mut self) -> String {
        let mut w = String::new();
        while let Some(c) = self
            .peek()
            .filter(|&c| !matches!(c, '(' | ')' | ',') && !c.is_whitespace())
        {
            w.push(c);
            self.bump();
        }
        w
    }

    fn expect(&mut self, c: char) -> Result<(), Rejection> {
        self.skip_space();
        if self.eat(c) {
            Ok(())
        } else {
            Err(self.unexpected(&format!("{c:?}")))
        }
    }

    fn unexpected(&mut self, expected: &str) -> Rejection {
        let at = self.pos();
        let found = match self.peek() {
            Some(c) => format!("{c:?}"),
            None => "the end of the line".to_string(),
        };
        syntax(at, format!("expected {expected}, found {found}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn err(text: &str) -> Rejection {
        parse(text).expect_err("refused")
    }

    #[test]
    fn reads_uncertainpy_files_with_and_without_full_stops() {
        let req = parse("arg(Buy, 0.5)\narg(1, 0.8).\n\natt(Buy, 1)\nsup(1,Buy).\r\n").unwrap();
        let ids: Vec<&str> = req.arguments.iter().map(|a| a.id.as_str()).collect();
        assert_eq!(ids, ["Buy", "1"]);
        assert_eq!(req.arguments[1].base_score, Some(0.8));
        assert_eq!(
            req.relations,
            [
                RelationDto::new(RelationKind::Attack, "Buy", "1"),
                RelationDto::new(RelationKind::Support, "1", "Buy"),
            ]
        );
    }

    #[test]
    fn comments_spaces_and_forward_references_are_accepted() {
        let req =
            parse("% the pair\n  sup ( b , a ) . % b helps\narg( a ,1e-1)\narg(b,1)").unwrap();
        assert_eq!(req.arguments.len(), 2);
        assert_eq!(req.arguments[0].base_score, Some(0.1));
        assert_eq!(req.relations.len(), 1);
    }

    #[test]
    fn syntax_errors_name_line_and_column() {
        let p = err("arg(a, 0.5).\narg(b 0.5).");
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.line, p.column),
            (400, Some(2), Some(7))
        );
        assert!(
            crate::api::Problem::from(&p)
                .type_
                .ends_with("/malformed-bag"),
            "{p:?}"
        );
        assert!(
            p.detail.starts_with("line 2, column 7: expected ','"),
            "{}",
            p.detail
        );

        let p = err("arg(a, 0.5).\n\n  foo(a, b).");
        assert_eq!((p.line, p.column), (Some(3), Some(3)));
        assert!(
            p.detail.contains("unknown statement \"foo\""),
            "{}",
            p.detail
        );

        let p = err("arg(a, 0.5). arg(b, 0.5).");
        assert_eq!((p.line, p.column), (Some(1), Some(14)));

        let p = err("arg(a, half).");
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.line, p.column),
            (400, Some(1), Some(8))
        );
        assert_eq!(p.field.as_deref(), Some("arguments[0].base_score"));

        let p = err("arg(a, 0.5");
        assert_eq!((p.line, p.column), (Some(1), Some(11)));
        assert!(
            p.detail.contains("found the end of the line"),
            "{}",
            p.detail
        );

        let p = parse_bytes(b"arg(a, 0.5).\nar\xffg").expect_err("not UTF-8");
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.line, p.column),
            (400, Some(2), Some(3))
        );
    }

    #[test]
    fn invalid_values_are_422s_at_their_token() {
        let p = err("arg(a, 0.5).\narg(b, 1.5).");
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.line, p.column),
            (422, Some(2), Some(8))
        );
        assert_eq!(p.field.as_deref(), Some("arguments[1].base_score"));
        assert_eq!(p.argument.as_deref(), Some("b"));

        let p = err("arg(a, NaN).");
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.column),
            (422, Some(8))
        );

        let p = err("arg(a, 0.5).\n arg(a, 0.2).");
        assert!(
            crate::api::Problem::from(&p)
                .type_
                .ends_with("/duplicate-argument")
        );
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.line, p.column),
            (422, Some(2), Some(6))
        );
        assert_eq!(p.field.as_deref(), Some("arguments[1].id"));

        let p = err("arg(a, 0.5).\natt(a, zz).");
        assert!(
            crate::api::Problem::from(&p)
                .type_
                .ends_with("/unknown-argument")
        );
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.line, p.column),
            (422, Some(2), Some(8))
        );
        assert_eq!(p.field.as_deref(), Some("relations[0].to"));
        assert_eq!(p.argument.as_deref(), Some("zz"));
        assert!(
            p.detail
                .starts_with("line 2, column 8: relation attack a -> zz"),
            "{}",
            p.detail
        );

        let p = err("arg(a, 0.5).\nsup(zz, a).");
        assert_eq!((p.line, p.column), (Some(2), Some(5)));
        assert_eq!(p.field.as_deref(), Some("relations[0].from"));

        let p = err("arg(a, 0.5).\narg(b, 0.5).\natt(a, b).\nsup(a, b).");
        assert!(
            crate::api::Problem::from(&p)
                .type_
                .ends_with("/attack-and-support")
        );
        assert_eq!((p.line, p.column), (Some(4), Some(1)));

        let p = err("arg(a/b, 0.5).");
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.column),
            (422, Some(5))
        );
        assert_eq!(p.field.as_deref(), Some("arguments[0].id"));
    }

    #[test]
    fn writes_canonically() {
        let req = parse("arg(r,0.50)\narg(T1, 1.0)\natt(T1,r)").unwrap();
        assert_eq!(write(&req), "arg(r, 0.5).\narg(T1, 1).\natt(T1, r).\n");
        assert_eq!(write(&EvaluateRequest::default()), "");
    }

    /// Bodies `parse` can give: distinct valid ids, scores in [0, 1] (round numbers, long
    /// fractions and tiny values), relations between them without duplicates or att/sup pairs.
    fn bodies() -> impl Strategy<Value = EvaluateRequest> {
        let score = prop_oneof![
            (0u32..=20).prop_map(|k| f64::from(k) / 20.0),
            0.0f64..=1.0,
            (1e-300f64..1e-3),
        ];
        proptest::collection::vec(score, 0..12).prop_flat_map(|scores| {
            let n = scores.len();
            let pairs = if n == 0 {
                proptest::collection::vec((Just(0), Just(0), any::<bool>()), 0..1).boxed()
            } else {
                proptest::collection::vec((0..n, 0..n, any::<bool>()), 0..3 * n).boxed()
            };
            (Just(scores), pairs).prop_map(|(scores, pairs)| {
                let id = |i: usize| format!("a{i}:x.{}", i % 3);
                let mut seen = std::collections::HashSet::new();
                let relations = pairs
                    .into_iter()
                    .filter(|&(f, t, _)| seen.insert((f, t)))
                    .map(|(f, t, attack)| {
                        let kind = if attack {
                            RelationKind::Attack
                        } else {
                            RelationKind::Support
                        };
                        RelationDto::new(kind, &id(f), &id(t))
                    })
                    .collect();
                EvaluateRequest {
                    arguments: scores
                        .iter()
                        .enumerate()
                        .map(|(i, &s)| ArgumentDto {
                            id: id(i),
                            base_score: Some(s),
                            label: None,
                            owner: None,
                            description: None,
                            activation: None,
                        })
                        .collect(),
                    relations,
                    ..EvaluateRequest::default()
                }
            })
        })
    }

    proptest! {
        #[test]
        fn parse_of_write_is_the_identity(body in bodies()) {
            let text = write(&body);
            let back = parse(&text).expect("a written bag reads back");
            prop_assert_eq!(&back, &body);
            for (a, b) in back.arguments.iter().zip(&body.arguments) {
                // Bit for bit, not only ==.
                prop_assert_eq!(a.base_score.map(f64::to_bits), b.base_score.map(f64::to_bits));
            }
            prop_assert_eq!(write(&back), text);
        }
    }
}
