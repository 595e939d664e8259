from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define

from ..models.semantics_kind import SemanticsKind
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.create_session_base_scores_type_0 import CreateSessionBaseScoresType0
    from ..models.create_session_preferences_type_0 import CreateSessionPreferencesType0


T = TypeVar("T", bound="CreateSession")


@_attrs_define
class CreateSession:
    """Body of `POST /v1/sessions`.

    Attributes:
        framework (str): Framework (template) id. Example: frailty-repeat.
        active (list[str] | None | Unset): Arguments to activate (options are always active and cannot be listed).
            Example: ['CG4', 'CG5', 'CR3'].
        actor (None | str | Unset): Who created the session (recorded in the creation event).
        base_scores (CreateSessionBaseScoresType0 | None | Unset): Base scores τ overriding the template's, by argument
            id.
        preferences (CreateSessionPreferencesType0 | None | Unset): user → option → sign, for the framework's declared
            users (missing options mean `"0"`).
        semantics (None | SemanticsKind | Unset):
        tie_policy (None | str | Unset):
    """

    framework: str
    active: list[str] | None | Unset = UNSET
    actor: None | str | Unset = UNSET
    base_scores: CreateSessionBaseScoresType0 | None | Unset = UNSET
    preferences: CreateSessionPreferencesType0 | None | Unset = UNSET
    semantics: None | SemanticsKind | Unset = UNSET
    tie_policy: None | str | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.create_session_base_scores_type_0 import CreateSessionBaseScoresType0  # noqa: PLC0415
        from ..models.create_session_preferences_type_0 import CreateSessionPreferencesType0  # noqa: PLC0415

        framework = self.framework

        active: list[str] | None | Unset
        if isinstance(self.active, Unset):
            active = UNSET
        elif isinstance(self.active, list):
            active = self.active

        else:
            active = self.active

        actor: None | str | Unset
        if isinstance(self.actor, Unset):
            actor = UNSET
        else:
            actor = self.actor

        base_scores: dict[str, Any] | None | Unset
        if isinstance(self.base_scores, Unset):
            base_scores = UNSET
        elif isinstance(self.base_scores, CreateSessionBaseScoresType0):
            base_scores = self.base_scores.to_dict()
        else:
            base_scores = self.base_scores

        preferences: dict[str, Any] | None | Unset
        if isinstance(self.preferences, Unset):
            preferences = UNSET
        elif isinstance(self.preferences, CreateSessionPreferencesType0):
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

        field_dict.update(
            {
                "framework": framework,
            }
        )
        if active is not UNSET:
            field_dict["active"] = active
        if actor is not UNSET:
            field_dict["actor"] = actor
        if base_scores is not UNSET:
            field_dict["base_scores"] = base_scores
        if preferences is not UNSET:
            field_dict["preferences"] = preferences
        if semantics is not UNSET:
            field_dict["semantics"] = semantics
        if tie_policy is not UNSET:
            field_dict["tie_policy"] = tie_policy

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.create_session_base_scores_type_0 import CreateSessionBaseScoresType0  # noqa: PLC0415
        from ..models.create_session_preferences_type_0 import CreateSessionPreferencesType0  # noqa: PLC0415

        d = dict(src_dict)
        framework = d.pop("framework")

        def _parse_active(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                active_type_0 = cast(list[str], data)

                return active_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        active = _parse_active(d.pop("active", UNSET))

        def _parse_actor(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        actor = _parse_actor(d.pop("actor", UNSET))

        def _parse_base_scores(data: object) -> CreateSessionBaseScoresType0 | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                base_scores_type_0 = CreateSessionBaseScoresType0.from_dict(data)

                return base_scores_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(CreateSessionBaseScoresType0 | None | Unset, data)

        base_scores = _parse_base_scores(d.pop("base_scores", UNSET))

        def _parse_preferences(data: object) -> CreateSessionPreferencesType0 | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                preferences_type_0 = CreateSessionPreferencesType0.from_dict(data)

                return preferences_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(CreateSessionPreferencesType0 | None | Unset, data)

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

        create_session = cls(
            framework=framework,
            active=active,
            actor=actor,
            base_scores=base_scores,
            preferences=preferences,
            semantics=semantics,
            tie_policy=tie_policy,
        )

        return create_session
