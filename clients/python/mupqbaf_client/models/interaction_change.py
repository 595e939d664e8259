from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.interaction_change_base_scores import InteractionChangeBaseScores


T = TypeVar("T", bound="InteractionChange")


@_attrs_define
class InteractionChange:
    """Body of `PATCH /v1/interactions/{id}`: one change set of observations and scores, applied
    atomically to every feature whose framework has the named arguments.

        Example:
            {'activate': ['T3'], 'actor': 'robot-1'}

        Attributes:
            activate (list[str] | Unset): Arguments to activate.
            actor (str | Unset): Who made the change, recorded in the interaction's event and every session's.
            base_scores (InteractionChangeBaseScores | Unset): New base scores τ, by argument id (finite, in [0, 1]).
            deactivate (list[str] | Unset): Arguments to deactivate.
            p_active (list[float] | Unset): Prior probability that each of `unknown` is active, in its order (needs
                `unknown`).
            unknown (list[str] | Unset): The unknown observations from now on (issue 25), as in a session's change set: each
                feature's unknowns become the ones its framework has (`[]` clears them all). Example: ['T2', 'T4'].
    """

    activate: list[str] | Unset = UNSET
    actor: str | Unset = UNSET
    base_scores: InteractionChangeBaseScores | Unset = UNSET
    deactivate: list[str] | Unset = UNSET
    p_active: list[float] | Unset = UNSET
    unknown: list[str] | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        activate: list[str] | Unset = UNSET
        if not isinstance(self.activate, Unset):
            activate = self.activate

        actor = self.actor

        base_scores: dict[str, Any] | Unset = UNSET
        if not isinstance(self.base_scores, Unset):
            base_scores = self.base_scores.to_dict()

        deactivate: list[str] | Unset = UNSET
        if not isinstance(self.deactivate, Unset):
            deactivate = self.deactivate

        p_active: list[float] | Unset = UNSET
        if not isinstance(self.p_active, Unset):
            p_active = self.p_active

        unknown: list[str] | Unset = UNSET
        if not isinstance(self.unknown, Unset):
            unknown = self.unknown

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if activate is not UNSET:
            field_dict["activate"] = activate
        if actor is not UNSET:
            field_dict["actor"] = actor
        if base_scores is not UNSET:
            field_dict["base_scores"] = base_scores
        if deactivate is not UNSET:
            field_dict["deactivate"] = deactivate
        if p_active is not UNSET:
            field_dict["p_active"] = p_active
        if unknown is not UNSET:
            field_dict["unknown"] = unknown

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.interaction_change_base_scores import InteractionChangeBaseScores  # noqa: PLC0415

        d = dict(src_dict)
        activate = cast(list[str], d.pop("activate", UNSET))

        actor = d.pop("actor", UNSET)

        _base_scores = d.pop("base_scores", UNSET)
        base_scores: InteractionChangeBaseScores | Unset
        if isinstance(_base_scores, Unset):
            base_scores = UNSET
        else:
            base_scores = InteractionChangeBaseScores.from_dict(_base_scores)

        deactivate = cast(list[str], d.pop("deactivate", UNSET))

        p_active = cast(list[float], d.pop("p_active", UNSET))

        unknown = cast(list[str], d.pop("unknown", UNSET))

        interaction_change = cls(
            activate=activate,
            actor=actor,
            base_scores=base_scores,
            deactivate=deactivate,
            p_active=p_active,
            unknown=unknown,
        )

        return interaction_change
