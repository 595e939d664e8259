from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..models.decision_status import DecisionStatus

if TYPE_CHECKING:
    from ..models.relation_ends import RelationEnds


T = TypeVar("T", bound="ObservedView")


@_attrs_define
class ObservedView:
    """What one case's decision was.

    Attributes:
        most_influential_argument (None | str):
        most_influential_relation (None | RelationEnds):
        selected (None | str):
        status (DecisionStatus): Whether MUPCR found a unique maximum.
        summary (str):
        tied (list[str]):
    """

    most_influential_argument: None | str
    most_influential_relation: None | RelationEnds
    selected: None | str
    status: DecisionStatus
    summary: str
    tied: list[str]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        from ..models.relation_ends import RelationEnds  # noqa: PLC0415

        most_influential_argument: None | str
        most_influential_argument = self.most_influential_argument

        most_influential_relation: dict[str, Any] | None
        if isinstance(self.most_influential_relation, RelationEnds):
            most_influential_relation = self.most_influential_relation.to_dict()
        else:
            most_influential_relation = self.most_influential_relation

        selected: None | str
        selected = self.selected

        status = self.status.value

        summary = self.summary

        tied = self.tied

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "most_influential_argument": most_influential_argument,
                "most_influential_relation": most_influential_relation,
                "selected": selected,
                "status": status,
                "summary": summary,
                "tied": tied,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.relation_ends import RelationEnds  # noqa: PLC0415

        d = dict(src_dict)

        def _parse_most_influential_argument(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        most_influential_argument = _parse_most_influential_argument(d.pop("most_influential_argument"))

        def _parse_most_influential_relation(data: object) -> None | RelationEnds:
            if data is None:
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                most_influential_relation_type_0 = RelationEnds.from_dict(data)

                return most_influential_relation_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | RelationEnds, data)

        most_influential_relation = _parse_most_influential_relation(d.pop("most_influential_relation"))

        def _parse_selected(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        selected = _parse_selected(d.pop("selected"))

        status = DecisionStatus(d.pop("status"))

        summary = d.pop("summary")

        tied = cast(list[str], d.pop("tied"))

        observed_view = cls(
            most_influential_argument=most_influential_argument,
            most_influential_relation=most_influential_relation,
            selected=selected,
            status=status,
            summary=summary,
            tied=tied,
        )

        observed_view.additional_properties = d
        return observed_view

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
