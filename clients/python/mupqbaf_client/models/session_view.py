from __future__ import annotations

import datetime
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast
from uuid import UUID

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..models.semantics_kind import SemanticsKind
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.argument_dto import ArgumentDto
    from ..models.preferences import Preferences
    from ..models.relation_dto import RelationDto
    from ..models.session_decision import SessionDecision
    from ..models.session_view_base_scores import SessionViewBaseScores
    from ..models.session_view_labels import SessionViewLabels


T = TypeVar("T", bound="SessionView")


@_attrs_define
class SessionView:
    """A session as `GET /v1/sessions/{id}` shows it.

    Attributes:
        active (list[str]): The effectively active non-option arguments, in framework order: explicitly activated ones
            and
            `any_supporter` ones with an active supporter. Options are always active and not listed.
        added_arguments (list[ArgumentDto]): Arguments added to this session by change sets.
        added_relations (list[RelationDto]): Relations added to this session by change sets.
        base_scores (SessionViewBaseScores): The current base score τ of every argument (options, template and added
            arguments).
        created_at (datetime.datetime): RFC 3339, UTC.
        decision (SessionDecision): A session decision: the MUPCR decision plus the id the event log and `X-Decision-Id`
            repeat.
        explicit (list[str]): The explicitly activated non-option arguments, in framework order.
        framework (str): The framework (template) id.
        framework_revision (int): The revision of `framework` the session runs on (it keeps it until migrated).
        id (UUID): UUID v7.
        labels (SessionViewLabels): The session's labels.
        preferences (Preferences): user id → option id → sign: every user's preferences (p̂ in the paper, Sec. 4.2.1).
            In a
            request, options missing from a user's row mean `"0"`; a session shows every option. Example: {'care_recipient':
            {'not_r': '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}.
        semantics (SemanticsKind): The semantics a request can name.
        tie_policy (str): What to do when options tie: `report` (status tie, selected null), `first` (first tied option
            in framework order), `prefer:<option_id>` (that option when tied, else first).
        updated_at (datetime.datetime): RFC 3339, UTC: time of the latest change set.
        version (int): Accepted change sets so far (1 = just created); the `ETag` repeats it.
        p_active (list[float] | Unset): P(active) of each of `unknown`, when priors were given.
        unknown (list[str] | Unset): The unknown observations (issue 25), in their order; absent when there are none.
    """

    active: list[str]
    added_arguments: list[ArgumentDto]
    added_relations: list[RelationDto]
    base_scores: SessionViewBaseScores
    created_at: datetime.datetime
    decision: SessionDecision
    explicit: list[str]
    framework: str
    framework_revision: int
    id: UUID
    labels: SessionViewLabels
    preferences: Preferences
    semantics: SemanticsKind
    tie_policy: str
    updated_at: datetime.datetime
    version: int
    p_active: list[float] | Unset = UNSET
    unknown: list[str] | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        active = self.active

        added_arguments = []
        for added_arguments_item_data in self.added_arguments:
            added_arguments_item = added_arguments_item_data.to_dict()
            added_arguments.append(added_arguments_item)

        added_relations = []
        for added_relations_item_data in self.added_relations:
            added_relations_item = added_relations_item_data.to_dict()
            added_relations.append(added_relations_item)

        base_scores = self.base_scores.to_dict()

        created_at = self.created_at.isoformat()

        decision = self.decision.to_dict()

        explicit = self.explicit

        framework = self.framework

        framework_revision = self.framework_revision

        id = str(self.id)

        labels = self.labels.to_dict()

        preferences = self.preferences.to_dict()

        semantics = self.semantics.value

        tie_policy = self.tie_policy

        updated_at = self.updated_at.isoformat()

        version = self.version

        p_active: list[float] | Unset = UNSET
        if not isinstance(self.p_active, Unset):
            p_active = self.p_active

        unknown: list[str] | Unset = UNSET
        if not isinstance(self.unknown, Unset):
            unknown = self.unknown

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "active": active,
                "added_arguments": added_arguments,
                "added_relations": added_relations,
                "base_scores": base_scores,
                "created_at": created_at,
                "decision": decision,
                "explicit": explicit,
                "framework": framework,
                "framework_revision": framework_revision,
                "id": id,
                "labels": labels,
                "preferences": preferences,
                "semantics": semantics,
                "tie_policy": tie_policy,
                "updated_at": updated_at,
                "version": version,
            }
        )
        if p_active is not UNSET:
            field_dict["p_active"] = p_active
        if unknown is not UNSET:
            field_dict["unknown"] = unknown

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.argument_dto import ArgumentDto  # noqa: PLC0415
        from ..models.preferences import Preferences  # noqa: PLC0415
        from ..models.relation_dto import RelationDto  # noqa: PLC0415
        from ..models.session_decision import SessionDecision  # noqa: PLC0415
        from ..models.session_view_base_scores import SessionViewBaseScores  # noqa: PLC0415
        from ..models.session_view_labels import SessionViewLabels  # noqa: PLC0415

        d = dict(src_dict)
        active = cast(list[str], d.pop("active"))

        added_arguments = []
        _added_arguments = d.pop("added_arguments")
        for added_arguments_item_data in _added_arguments:
            added_arguments_item = ArgumentDto.from_dict(added_arguments_item_data)

            added_arguments.append(added_arguments_item)

        added_relations = []
        _added_relations = d.pop("added_relations")
        for added_relations_item_data in _added_relations:
            added_relations_item = RelationDto.from_dict(added_relations_item_data)

            added_relations.append(added_relations_item)

        base_scores = SessionViewBaseScores.from_dict(d.pop("base_scores"))

        created_at = datetime.datetime.fromisoformat(d.pop("created_at"))

        decision = SessionDecision.from_dict(d.pop("decision"))

        explicit = cast(list[str], d.pop("explicit"))

        framework = d.pop("framework")

        framework_revision = d.pop("framework_revision")

        id = UUID(d.pop("id"))

        labels = SessionViewLabels.from_dict(d.pop("labels"))

        preferences = Preferences.from_dict(d.pop("preferences"))

        semantics = SemanticsKind(d.pop("semantics"))

        tie_policy = d.pop("tie_policy")

        updated_at = datetime.datetime.fromisoformat(d.pop("updated_at"))

        version = d.pop("version")

        p_active = cast(list[float], d.pop("p_active", UNSET))

        unknown = cast(list[str], d.pop("unknown", UNSET))

        session_view = cls(
            active=active,
            added_arguments=added_arguments,
            added_relations=added_relations,
            base_scores=base_scores,
            created_at=created_at,
            decision=decision,
            explicit=explicit,
            framework=framework,
            framework_revision=framework_revision,
            id=id,
            labels=labels,
            preferences=preferences,
            semantics=semantics,
            tie_policy=tie_policy,
            updated_at=updated_at,
            version=version,
            p_active=p_active,
            unknown=unknown,
        )

        session_view.additional_properties = d
        return session_view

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
