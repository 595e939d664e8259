from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define

from ..models.semantics_kind import SemanticsKind
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.case_file_base_scores_type_0 import CaseFileBaseScoresType0
    from ..models.expect_file import ExpectFile
    from ..models.preferences import Preferences


T = TypeVar("T", bound="CaseFile")


@_attrs_define
class CaseFile:
    """One case: the state of a new session of the framework and what its decision must be.

    Attributes:
        expect (ExpectFile): What a case expects; at least one field.
        name (str):
        active (list[str] | None | Unset):
        base_scores (CaseFileBaseScoresType0 | None | Unset):
        description (None | str | Unset):
        preferences (None | Preferences | Unset):
        semantics (None | SemanticsKind | Unset):
        tie_policy (None | str | Unset):
    """

    expect: ExpectFile
    name: str
    active: list[str] | None | Unset = UNSET
    base_scores: CaseFileBaseScoresType0 | None | Unset = UNSET
    description: None | str | Unset = UNSET
    preferences: None | Preferences | Unset = UNSET
    semantics: None | SemanticsKind | Unset = UNSET
    tie_policy: None | str | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.case_file_base_scores_type_0 import CaseFileBaseScoresType0  # noqa: PLC0415
        from ..models.preferences import Preferences  # noqa: PLC0415

        expect = self.expect.to_dict()

        name = self.name

        active: list[str] | None | Unset
        if isinstance(self.active, Unset):
            active = UNSET
        elif isinstance(self.active, list):
            active = self.active

        else:
            active = self.active

        base_scores: dict[str, Any] | None | Unset
        if isinstance(self.base_scores, Unset):
            base_scores = UNSET
        elif isinstance(self.base_scores, CaseFileBaseScoresType0):
            base_scores = self.base_scores.to_dict()
        else:
            base_scores = self.base_scores

        description: None | str | Unset
        if isinstance(self.description, Unset):
            description = UNSET
        else:
            description = self.description

        preferences: dict[str, Any] | None | Unset
        if isinstance(self.preferences, Unset):
            preferences = UNSET
        elif isinstance(self.preferences, Preferences):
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
                "expect": expect,
                "name": name,
            }
        )
        if active is not UNSET:
            field_dict["active"] = active
        if base_scores is not UNSET:
            field_dict["base_scores"] = base_scores
        if description is not UNSET:
            field_dict["description"] = description
        if preferences is not UNSET:
            field_dict["preferences"] = preferences
        if semantics is not UNSET:
            field_dict["semantics"] = semantics
        if tie_policy is not UNSET:
            field_dict["tie_policy"] = tie_policy

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.case_file_base_scores_type_0 import CaseFileBaseScoresType0  # noqa: PLC0415
        from ..models.expect_file import ExpectFile  # noqa: PLC0415
        from ..models.preferences import Preferences  # noqa: PLC0415

        d = dict(src_dict)
        expect = ExpectFile.from_dict(d.pop("expect"))

        name = d.pop("name")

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

        def _parse_base_scores(data: object) -> CaseFileBaseScoresType0 | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                base_scores_type_0 = CaseFileBaseScoresType0.from_dict(data)

                return base_scores_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(CaseFileBaseScoresType0 | None | Unset, data)

        base_scores = _parse_base_scores(d.pop("base_scores", UNSET))

        def _parse_description(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        description = _parse_description(d.pop("description", UNSET))

        def _parse_preferences(data: object) -> None | Preferences | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                preferences_type_0 = Preferences.from_dict(data)

                return preferences_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | Preferences | Unset, data)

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

        case_file = cls(
            expect=expect,
            name=name,
            active=active,
            base_scores=base_scores,
            description=description,
            preferences=preferences,
            semantics=semantics,
            tie_policy=tie_policy,
        )

        return case_file
