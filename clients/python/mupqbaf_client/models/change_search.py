from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

T = TypeVar("T", bound="ChangeSearch")


@_attrs_define
class ChangeSearch:
    """How far the search for explanations went. It visits subsets of the candidates by increasing
    size under a time budget: exact (every subset) while the budget lasts; when it runs out, every
    minimal set up to `max_size` is listed, with those of the next size found before it ran out.

        Attributes:
            evaluated (int): Reversals evaluated.
            exact (bool): Every subset of the candidates was examined: the sets are all the minimal ones.
            max_size (int): Every subset up to this size was examined; larger minimal sets may exist when not exact.
            budget_ms (int | Unset): The time the search was given, in milliseconds. Example: 2000.
            next_size_examined (int | Unset): Subsets of size `max_size` + 1 examined before the budget ran out (0 when
                exact).
            note (str | Unset): Remarks, e.g. that the search was cut.
            subsets_examined (int | Unset): Subsets of the candidates whose sufficiency was decided, the empty set included
                (2^candidates when exact).
    """

    evaluated: int
    exact: bool
    max_size: int
    budget_ms: int | Unset = UNSET
    next_size_examined: int | Unset = UNSET
    note: str | Unset = UNSET
    subsets_examined: int | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        evaluated = self.evaluated

        exact = self.exact

        max_size = self.max_size

        budget_ms = self.budget_ms

        next_size_examined = self.next_size_examined

        note = self.note

        subsets_examined = self.subsets_examined

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "evaluated": evaluated,
                "exact": exact,
                "max_size": max_size,
            }
        )
        if budget_ms is not UNSET:
            field_dict["budget_ms"] = budget_ms
        if next_size_examined is not UNSET:
            field_dict["next_size_examined"] = next_size_examined
        if note is not UNSET:
            field_dict["note"] = note
        if subsets_examined is not UNSET:
            field_dict["subsets_examined"] = subsets_examined

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        evaluated = d.pop("evaluated")

        exact = d.pop("exact")

        max_size = d.pop("max_size")

        budget_ms = d.pop("budget_ms", UNSET)

        next_size_examined = d.pop("next_size_examined", UNSET)

        note = d.pop("note", UNSET)

        subsets_examined = d.pop("subsets_examined", UNSET)

        change_search = cls(
            evaluated=evaluated,
            exact=exact,
            max_size=max_size,
            budget_ms=budget_ms,
            next_size_examined=next_size_examined,
            note=note,
            subsets_examined=subsets_examined,
        )

        change_search.additional_properties = d
        return change_search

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
