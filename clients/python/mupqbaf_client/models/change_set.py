from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define

from ..models.semantics_kind import SemanticsKind
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.argument_dto import ArgumentDto
    from ..models.change_set_base_scores_type_0 import ChangeSetBaseScoresType0
    from ..models.change_set_preferences_type_0 import ChangeSetPreferencesType0
    from ..models.relation_dto import RelationDto


T = TypeVar("T", bound="ChangeSet")


@_attrs_define
class ChangeSet:
    """Body of `PATCH /v1/sessions/{id}`: one change set, applied atomically (all or nothing). Within a
    change set, added arguments and relations come first (so the other fields may name them), then
    deactivations, activations, base scores, preferences, semantics and tie policy.

        Attributes:
            activate (list[str] | None | Unset): Arguments to activate explicitly (options are always active and cannot be
                named here).
            actor (None | str | Unset): Who made the change (robot, app, clinician), recorded in the event. Example:
                robot-1.
            add_arguments (list[ArgumentDto] | None | Unset): New arguments for this session only (inactive until activated;
                the template is unchanged).
            add_relations (list[RelationDto] | None | Unset): New relations for this session only; the structure rules are
                re-checked.
            base_scores (ChangeSetBaseScoresType0 | None | Unset): New base scores τ, by argument id (finite, in [0, 1]).
            deactivate (list[str] | None | Unset): Arguments to deactivate. Options cannot be deactivated, nor an
                `any_supporter` argument while
                one of its supporters stays active (422 naming them).
            preferences (ChangeSetPreferencesType0 | None | Unset): Replaces the preferences of each named user (options
                missing from a user's row become `"0"`);
                users not named keep theirs.
            semantics (None | SemanticsKind | Unset):
            tie_policy (None | str | Unset):
    """

    activate: list[str] | None | Unset = UNSET
    actor: None | str | Unset = UNSET
    add_arguments: list[ArgumentDto] | None | Unset = UNSET
    add_relations: list[RelationDto] | None | Unset = UNSET
    base_scores: ChangeSetBaseScoresType0 | None | Unset = UNSET
    deactivate: list[str] | None | Unset = UNSET
    preferences: ChangeSetPreferencesType0 | None | Unset = UNSET
    semantics: None | SemanticsKind | Unset = UNSET
    tie_policy: None | str | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.change_set_base_scores_type_0 import ChangeSetBaseScoresType0  # noqa: PLC0415
        from ..models.change_set_preferences_type_0 import ChangeSetPreferencesType0  # noqa: PLC0415

        activate: list[str] | None | Unset
        if isinstance(self.activate, Unset):
            activate = UNSET
        elif isinstance(self.activate, list):
            activate = self.activate

        else:
            activate = self.activate

        actor: None | str | Unset
        if isinstance(self.actor, Unset):
            actor = UNSET
        else:
            actor = self.actor

        add_arguments: list[dict[str, Any]] | None | Unset
        if isinstance(self.add_arguments, Unset):
            add_arguments = UNSET
        elif isinstance(self.add_arguments, list):
            add_arguments = []
            for add_arguments_type_0_item_data in self.add_arguments:
                add_arguments_type_0_item = add_arguments_type_0_item_data.to_dict()
                add_arguments.append(add_arguments_type_0_item)

        else:
            add_arguments = self.add_arguments

        add_relations: list[dict[str, Any]] | None | Unset
        if isinstance(self.add_relations, Unset):
            add_relations = UNSET
        elif isinstance(self.add_relations, list):
            add_relations = []
            for add_relations_type_0_item_data in self.add_relations:
                add_relations_type_0_item = add_relations_type_0_item_data.to_dict()
                add_relations.append(add_relations_type_0_item)

        else:
            add_relations = self.add_relations

        base_scores: dict[str, Any] | None | Unset
        if isinstance(self.base_scores, Unset):
            base_scores = UNSET
        elif isinstance(self.base_scores, ChangeSetBaseScoresType0):
            base_scores = self.base_scores.to_dict()
        else:
            base_scores = self.base_scores

        deactivate: list[str] | None | Unset
        if isinstance(self.deactivate, Unset):
            deactivate = UNSET
        elif isinstance(self.deactivate, list):
            deactivate = self.deactivate

        else:
            deactivate = self.deactivate

        preferences: dict[str, Any] | None | Unset
        if isinstance(self.preferences, Unset):
            preferences = UNSET
        elif isinstance(self.preferences, ChangeSetPreferencesType0):
            preferences = self.preferences.to_dict()
        else:
            preferences = self.preferences

        semantics: None | str | Unset
        if isinstance(self.semantics, Unset):
            semantics = UNSET
        elif isinstance(self.semantics, SemanticsKind):
            semantics = self.semantics.value
        else:
            semantics = self.semantics

        tie_policy: None | str | Unset
        if isinstance(self.tie_policy, Unset):
            tie_policy = UNSET
        else:
            tie_policy = self.tie_policy

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if activate is not UNSET:
            field_dict["activate"] = activate
        if actor is not UNSET:
            field_dict["actor"] = actor
        if add_arguments is not UNSET:
            field_dict["add_arguments"] = add_arguments
        if add_relations is not UNSET:
            field_dict["add_relations"] = add_relations
        if base_scores is not UNSET:
            field_dict["base_scores"] = base_scores
        if deactivate is not UNSET:
            field_dict["deactivate"] = deactivate
        if preferences is not UNSET:
            field_dict["preferences"] = preferences
        if semantics is not UNSET:
            field_dict["semantics"] = semantics
        if tie_policy is not UNSET:
            field_dict["tie_policy"] = tie_policy

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.argument_dto import ArgumentDto  # noqa: PLC0415
        from ..models.change_set_base_scores_type_0 import ChangeSetBaseScoresType0  # noqa: PLC0415
        from ..models.change_set_preferences_type_0 import ChangeSetPreferencesType0  # noqa: PLC0415
        from ..models.relation_dto import RelationDto  # noqa: PLC0415

        d = dict(src_dict)

        def _parse_activate(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                activate_type_0 = cast(list[str], data)

                return activate_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        activate = _parse_activate(d.pop("activate", UNSET))

        def _parse_actor(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        actor = _parse_actor(d.pop("actor", UNSET))

        def _parse_add_arguments(data: object) -> list[ArgumentDto] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                add_arguments_type_0 = []
                _add_arguments_type_0 = data
                for add_arguments_type_0_item_data in _add_arguments_type_0:
                    add_arguments_type_0_item = ArgumentDto.from_dict(add_arguments_type_0_item_data)

                    add_arguments_type_0.append(add_arguments_type_0_item)

                return add_arguments_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[ArgumentDto] | None | Unset, data)

        add_arguments = _parse_add_arguments(d.pop("add_arguments", UNSET))

        def _parse_add_relations(data: object) -> list[RelationDto] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                add_relations_type_0 = []
                _add_relations_type_0 = data
                for add_relations_type_0_item_data in _add_relations_type_0:
                    add_relations_type_0_item = RelationDto.from_dict(add_relations_type_0_item_data)

                    add_relations_type_0.append(add_relations_type_0_item)

                return add_relations_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[RelationDto] | None | Unset, data)

        add_relations = _parse_add_relations(d.pop("add_relations", UNSET))

        def _parse_base_scores(data: object) -> ChangeSetBaseScoresType0 | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                base_scores_type_0 = ChangeSetBaseScoresType0.from_dict(data)

                return base_scores_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(ChangeSetBaseScoresType0 | None | Unset, data)

        base_scores = _parse_base_scores(d.pop("base_scores", UNSET))

        def _parse_deactivate(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                deactivate_type_0 = cast(list[str], data)

                return deactivate_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        deactivate = _parse_deactivate(d.pop("deactivate", UNSET))

        def _parse_preferences(data: object) -> ChangeSetPreferencesType0 | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                preferences_type_0 = ChangeSetPreferencesType0.from_dict(data)

                return preferences_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(ChangeSetPreferencesType0 | None | Unset, data)

        preferences = _parse_preferences(d.pop("preferences", UNSET))

        def _parse_semantics(data: object) -> None | SemanticsKind | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                semantics_type_0 = SemanticsKind(data)

                return semantics_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | SemanticsKind | Unset, data)

        semantics = _parse_semantics(d.pop("semantics", UNSET))

        def _parse_tie_policy(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        tie_policy = _parse_tie_policy(d.pop("tie_policy", UNSET))

        change_set = cls(
            activate=activate,
            actor=actor,
            add_arguments=add_arguments,
            add_relations=add_relations,
            base_scores=base_scores,
            deactivate=deactivate,
            preferences=preferences,
            semantics=semantics,
            tie_policy=tie_policy,
        )

        return change_set
