from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast
from uuid import UUID

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.change_explanation_view import ChangeExplanationView
    from ..models.decision import Decision
    from ..models.problem import Problem
    from ..models.session_impact_view_labels import SessionImpactViewLabels


T = TypeVar("T", bound="SessionImpactView")


@_attrs_define
class SessionImpactView:
    """One stored session's impact.

    Attributes:
        before (Decision): A MUPCR decision as the API shows it.
        decision_changed (bool): Whether the selected option (or the tie) would change.
        id (UUID):
        labels (SessionImpactViewLabels):
        version (int): The session's version the impact was computed on.
        after (Decision | Unset): A MUPCR decision as the API shows it.
        deactivated (list[str] | Unset): Arguments the session activated that the other revision no longer has: they
            would be
            deactivated.
        explanation (ChangeExplanationView | Unset): Why the decision changed from one state to another (Kampik, Čyras &
            Ruiz Alarcón 2024): the
            minimal sets of arguments (ids) that explain the change of the options' order.
        problem (Problem | Unset): An RFC 9457 problem document (`application/problem+json`). `type` is
            `https://mupqbaf.org/problems/<kind>` (an identifier, not fetched), with these kinds:
            `malformed-json` (400, the body is not JSON), `unreadable-body` (400), `invalid-if-match` (400,
            an unquoted entity tag), `unauthorized` (401, no or an unknown API key), `forbidden` (403, the key's role may
            not do
            this), `not-found` (404, no resource with this id), `unknown-route` (404),
            `method-not-allowed` (405), `framework-exists` (409), `contended` (409, the session kept
            changing; retry), `invalid-idempotency-key` (400), `idempotency-key-in-flight` (409, a request
            with this key is still running), `idempotency-key-reused` (422, the key was used for another
            request), `stale-version` (412, `If-Match` names another version; `ETag` has the
            current one), `too-large` (413), `uri-too-long` (414), `headers-too-large` (431),
            `limit-exceeded` (413 or 422, a growth limit of the server; `limit` names it),
            `unsupported-media-type` (415), `malformed-bag` (400, a `.bag` body that is not the format;
            `line`/`column` say where), `invalid-value` (422, a value
            is invalid; `field` names it), `invalid-query` (422), `empty-change` (422, a change set that changes nothing),
            `unknown-argument` (422), `duplicate-argument`
            (422), `duplicate-relation` (422), `attack-and-support` (422), `observation-conflict` (422,
            an interaction change that would leave a shared observation different between features;
            `argument` names it), `shared-observation` (409, a session's own change naming an observation
            other features of its interaction share; `field` and `argument` name it),
            `interaction-label` (409, a change of the labels linking a session to its interaction),
            `interaction-feature` (409, erasing an interaction's session on its own),
            `invalid-structure` (422, a
            MUP-QBAF structure rule; `argument`/`arguments`/`relation` name what breaks it),
            `too-many-patterns` (422, an analysis above the server's limit), `internal` (500, details in the
            server log under `instance`), `storage-full` (507, the disk is full; nothing was written), `timeout` (503),
            `too-many-connections` (503, at `--max-connections`), `not-ready` (503), `http-error` (any other status). `not-
            acceptable` (406, `Accept` names no type the endpoint answers). `too-many-streams` (503, at `--max-streams` live
            streams; `Retry-After`). `busy` (503, the heavy-work queue is full; `Retry-After`). `shutting-down` (503, the
            server is stopping; retry on another replica or once it is back).
        sentence (str | Unset): The explanation's sentence, repeated for lists.
        unknown_dropped (list[str] | Unset): Unknown observations the other revision no longer has.
    """

    before: Decision
    decision_changed: bool
    id: UUID
    labels: SessionImpactViewLabels
    version: int
    after: Decision | Unset = UNSET
    deactivated: list[str] | Unset = UNSET
    explanation: ChangeExplanationView | Unset = UNSET
    problem: Problem | Unset = UNSET
    sentence: str | Unset = UNSET
    unknown_dropped: list[str] | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        before = self.before.to_dict()

        decision_changed = self.decision_changed

        id = str(self.id)

        labels = self.labels.to_dict()

        version = self.version

        after: dict[str, Any] | Unset = UNSET
        if not isinstance(self.after, Unset):
            after = self.after.to_dict()

        deactivated: list[str] | Unset = UNSET
        if not isinstance(self.deactivated, Unset):
            deactivated = self.deactivated

        explanation: dict[str, Any] | Unset = UNSET
        if not isinstance(self.explanation, Unset):
            explanation = self.explanation.to_dict()

        problem: dict[str, Any] | Unset = UNSET
        if not isinstance(self.problem, Unset):
            problem = self.problem.to_dict()

        sentence = self.sentence

        unknown_dropped: list[str] | Unset = UNSET
        if not isinstance(self.unknown_dropped, Unset):
            unknown_dropped = self.unknown_dropped

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "before": before,
                "decision_changed": decision_changed,
                "id": id,
                "labels": labels,
                "version": version,
            }
        )
        if after is not UNSET:
            field_dict["after"] = after
        if deactivated is not UNSET:
            field_dict["deactivated"] = deactivated
        if explanation is not UNSET:
            field_dict["explanation"] = explanation
        if problem is not UNSET:
            field_dict["problem"] = problem
        if sentence is not UNSET:
            field_dict["sentence"] = sentence
        if unknown_dropped is not UNSET:
            field_dict["unknown_dropped"] = unknown_dropped

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.change_explanation_view import ChangeExplanationView  # noqa: PLC0415
        from ..models.decision import Decision  # noqa: PLC0415
        from ..models.problem import Problem  # noqa: PLC0415
        from ..models.session_impact_view_labels import SessionImpactViewLabels  # noqa: PLC0415

        d = dict(src_dict)
        before = Decision.from_dict(d.pop("before"))

        decision_changed = d.pop("decision_changed")

        id = UUID(d.pop("id"))

        labels = SessionImpactViewLabels.from_dict(d.pop("labels"))

        version = d.pop("version")

        _after = d.pop("after", UNSET)
        after: Decision | Unset
        if isinstance(_after, Unset):
            after = UNSET
        else:
            after = Decision.from_dict(_after)

        deactivated = cast(list[str], d.pop("deactivated", UNSET))

        _explanation = d.pop("explanation", UNSET)
        explanation: ChangeExplanationView | Unset
        if isinstance(_explanation, Unset):
            explanation = UNSET
        else:
            explanation = ChangeExplanationView.from_dict(_explanation)

        _problem = d.pop("problem", UNSET)
        problem: Problem | Unset
        if isinstance(_problem, Unset):
            problem = UNSET
        else:
            problem = Problem.from_dict(_problem)

        sentence = d.pop("sentence", UNSET)

        unknown_dropped = cast(list[str], d.pop("unknown_dropped", UNSET))

        session_impact_view = cls(
            before=before,
            decision_changed=decision_changed,
            id=id,
            labels=labels,
            version=version,
            after=after,
            deactivated=deactivated,
            explanation=explanation,
            problem=problem,
            sentence=sentence,
            unknown_dropped=unknown_dropped,
        )

        session_impact_view.additional_properties = d
        return session_impact_view

    @property
    def additional_keys(self) -> list[str]:
        return list(self.additional_properties.keys())

    def __getitem__(self, key: str) -> Any:
        return self.additional_properties[key]

    def __setitem__(self, key: str, value: Any) -> None:
        self.additional_properties[key] = value

    def __delitem__(self, key: str) -> None:
        del self.additional_properties[key]

    def __contains__(self, key: str) -> bool:
        return key in self.additional_properties
