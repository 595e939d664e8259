from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.framework_spec import FrameworkSpec


T = TypeVar("T", bound="ImpactRequest")


@_attrs_define
class ImpactRequest:
    """Body of `POST /v1/frameworks/{id}/impact`: `from` and `to` (two revisions of the framework),
    or `candidate` (a framework body as `POST /v1/frameworks` takes, against the latest revision).

        Example:
            {'candidate': {'arguments': [{'base_score': 0.6, 'id': 'N1', 'label': 'The ward round is running late', 'owner':
                'nurse'}, {'base_score': 0.7, 'id': 'P1', 'label': 'Fast motion frightens me', 'owner': 'patient'},
                {'base_score': 0.3, 'id': 'O1', 'label': 'An obstacle is in the corridor', 'owner': 'task'}], 'id': 'corridor-
                speed', 'name': 'Move fast or slow', 'options': [{'id': 'fast', 'label': 'Move fast'}, {'id': 'slow', 'label':
                'Move slowly'}], 'relations': [{'from': 'N1', 'to': 'fast', 'type': 'support'}, {'from': 'P1', 'to': 'fast',
                'type': 'attack'}, {'from': 'P1', 'to': 'slow', 'type': 'support'}, {'from': 'O1', 'to': 'fast', 'type':
                'attack'}], 'tie_policy': 'prefer:slow', 'users': [{'id': 'nurse', 'label': 'Nurse'}, {'id': 'patient', 'label':
                'Patient'}]}}

        Attributes:
            candidate (FrameworkSpec | Unset): A MUP-QBAF template: the options, users, every argument that may occur and
                the relations. Example: {'arguments': [{'base_score': 0.6, 'id': 'N1', 'label': 'The ward round is running
                late', 'owner': 'nurse'}, {'base_score': 0.7, 'id': 'P1', 'label': 'Fast motion frightens me', 'owner':
                'patient'}, {'base_score': 0.8, 'id': 'O1', 'label': 'An obstacle is in the corridor', 'owner': 'task'}], 'id':
                'corridor-speed', 'name': 'Move fast or slow', 'note': 'First version, agreed with the ward team', 'options':
                [{'id': 'fast', 'label': 'Move fast'}, {'id': 'slow', 'label': 'Move slowly'}], 'relations': [{'from': 'N1',
                'to': 'fast', 'type': 'support'}, {'from': 'P1', 'to': 'fast', 'type': 'attack'}, {'from': 'P1', 'to': 'slow',
                'type': 'support'}, {'from': 'O1', 'to': 'fast', 'type': 'attack'}], 'tests': [{'active': ['N1'], 'expect':
                {'selected': 'fast'}, 'name': 'late round, clear corridor', 'preferences': {'nurse': {'fast': '+', 'slow':
                '-'}}}, {'active': ['P1', 'O1'], 'expect': {'most_influential': {'argument': 'P1'}, 'selected': 'slow'}, 'name':
                'a frightened patient and an obstacle: slow', 'preferences': {'patient': {'fast': '-', 'slow': '+'}}}],
                'tie_policy': 'prefer:slow', 'users': [{'id': 'nurse', 'label': 'Nurse'}, {'id': 'patient', 'label':
                'Patient'}]}.
            from_ (int | Unset): The revision the sessions run on.
            patterns (bool | Unset): Whether to compare every pattern of the observations too (default true; only the first
                page carries them).
            to (int | Unset): The revision they would be carried to.
    """

    candidate: FrameworkSpec | Unset = UNSET
    from_: int | Unset = UNSET
    patterns: bool | Unset = UNSET
    to: int | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        candidate: dict[str, Any] | Unset = UNSET
        if not isinstance(self.candidate, Unset):
            candidate = self.candidate.to_dict()

        from_ = self.from_

        patterns = self.patterns

        to = self.to

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if candidate is not UNSET:
            field_dict["candidate"] = candidate
        if from_ is not UNSET:
            field_dict["from"] = from_
        if patterns is not UNSET:
            field_dict["patterns"] = patterns
        if to is not UNSET:
            field_dict["to"] = to

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.framework_spec import FrameworkSpec  # noqa: PLC0415

        d = dict(src_dict)
        _candidate = d.pop("candidate", UNSET)
        candidate: FrameworkSpec | Unset
        if isinstance(_candidate, Unset):
            candidate = UNSET
        else:
            candidate = FrameworkSpec.from_dict(_candidate)

        from_ = d.pop("from", UNSET)

        patterns = d.pop("patterns", UNSET)

        to = d.pop("to", UNSET)

        impact_request = cls(
            candidate=candidate,
            from_=from_,
            patterns=patterns,
            to=to,
        )

        return impact_request
