from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.pattern_outcome_view import PatternOutcomeView


T = TypeVar("T", bound="PatternChangeView")


@_attrs_define
class PatternChangeView:
    """A pattern whose outcome changes: the observations active in it (every other inactive).

    Attributes:
        active (list[str]):
        after (PatternOutcomeView): A pattern's outcome: the option selected alone, or the tied options.
        before (PatternOutcomeView): A pattern's outcome: the option selected alone, or the tied options.
    """

    active: list[str]
    after: PatternOutcomeView
    before: PatternOutcomeView
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        active = self.active

        after = self.after.to_dict()

        before = self.before.to_dict()

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "active": active,
                "after": after,
                "before": before,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.pattern_outcome_view import PatternOutcomeView  # noqa: PLC0415

        d = dict(src_dict)
        active = cast(list[str], d.pop("active"))

        after = PatternOutcomeView.from_dict(d.pop("after"))

        before = PatternOutcomeView.from_dict(d.pop("before"))

        pattern_change_view = cls(
            active=active,
            after=after,
            before=before,
        )

        pattern_change_view.additional_properties = d
        return pattern_change_view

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
