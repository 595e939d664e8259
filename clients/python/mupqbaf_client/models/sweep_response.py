from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.sweep_point import SweepPoint


T = TypeVar("T", bound="SweepResponse")


@_attrs_define
class SweepResponse:
    """Response of the sweep.

    Attributes:
        argument (str):
        points (list[SweepPoint]): One per grid value `from + k·step`, in increasing order.
    """

    argument: str
    points: list[SweepPoint]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        argument = self.argument

        points = []
        for points_item_data in self.points:
            points_item = points_item_data.to_dict()
            points.append(points_item)

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "argument": argument,
                "points": points,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.sweep_point import SweepPoint  # noqa: PLC0415

        d = dict(src_dict)
        argument = d.pop("argument")

        points = []
        _points = d.pop("points")
        for points_item_data in _points:
            points_item = SweepPoint.from_dict(points_item_data)

            points.append(points_item)

        sweep_response = cls(
            argument=argument,
            points=points,
        )

        sweep_response.additional_properties = d
        return sweep_response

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
