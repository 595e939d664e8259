from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define

from ..models.decision_status import DecisionStatus
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.influential_file import InfluentialFile


T = TypeVar("T", bound="ExpectFile")


@_attrs_define
class ExpectFile:
    """What a case expects; at least one field.

    Attributes:
        most_influential (InfluentialFile | None | Unset):
        selected (None | str | Unset): The selected option; `null` for none (a tie reported).
        status (DecisionStatus | None | Unset):
        summary_contains (None | str | Unset):
        tied (list[str] | None | Unset):
    """

    most_influential: InfluentialFile | None | Unset = UNSET
    selected: None | str | Unset = UNSET
    status: DecisionStatus | None | Unset = UNSET
    summary_contains: None | str | Unset = UNSET
    tied: list[str] | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.influential_file import InfluentialFile  # noqa: PLC0415

        most_influential: dict[str, Any] | None | Unset
        if isinstance(self.most_influential, Unset):
            most_influential = UNSET
        elif isinstance(self.most_influential, InfluentialFile):
            most_influential = self.most_influential.to_dict()
        else:
            most_influential = self.most_influential

        selected: None | str | Unset
        if isinstance(self.selected, Unset):
            selected = UNSET
        else:
            selected = self.selected

        status: None | str | Unset
        if isinstance(self.status, Unset):
            status = UNSET
        elif isinstance(self.status, DecisionStatus):
            status = self.status.value
        else:
            status = self.status

        summary_contains: None | str | Unset
        if isinstance(self.summary_contains, Unset):
            summary_contains = UNSET
        else:
            summary_contains = self.summary_contains

        tied: list[str] | None | Unset
        if isinstance(self.tied, Unset):
            tied = UNSET
        elif isinstance(self.tied, list):
            tied = self.tied

        else:
            tied = self.tied

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if most_influential is not UNSET:
            field_dict["most_influential"] = most_influential
        if selected is not UNSET:
            field_dict["selected"] = selected
        if status is not UNSET:
            field_dict["status"] = status
        if summary_contains is not UNSET:
            field_dict["summary_contains"] = summary_contains
        if tied is not UNSET:
            field_dict["tied"] = tied

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.influential_file import InfluentialFile  # noqa: PLC0415

        d = dict(src_dict)

        def _parse_most_influential(data: object) -> InfluentialFile | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                most_influential_type_0 = InfluentialFile.from_dict(data)

                return most_influential_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(InfluentialFile | None | Unset, data)

        most_influential = _parse_most_influential(d.pop("most_influential", UNSET))

        def _parse_selected(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        selected = _parse_selected(d.pop("selected", UNSET))

        def _parse_status(data: object) -> DecisionStatus | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                status_type_0 = DecisionStatus(data)

                return status_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(DecisionStatus | None | Unset, data)

        status = _parse_status(d.pop("status", UNSET))

        def _parse_summary_contains(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        summary_contains = _parse_summary_contains(d.pop("summary_contains", UNSET))

        def _parse_tied(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                tied_type_0 = cast(list[str], data)

                return tied_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        tied = _parse_tied(d.pop("tied", UNSET))

        expect_file = cls(
            most_influential=most_influential,
            selected=selected,
            status=status,
            summary_contains=summary_contains,
            tied=tied,
        )

        return expect_file
