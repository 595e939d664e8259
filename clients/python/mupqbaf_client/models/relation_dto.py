from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar

from attrs import define as _attrs_define

T = TypeVar("T", bound="RelationDto")


@_attrs_define
class RelationDto:
    """A relation: `{"type": "attack", "from": "T1", "to": "r"}`.

    Attributes:
        from_ (str):
        to (str):
        type_ (str):  Example: attack.
    """

    from_: str
    to: str
    type_: str

    def to_dict(self) -> dict[str, Any]:
        from_ = self.from_

        to = self.to

        type_ = self.type_

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "from": from_,
                "to": to,
                "type": type_,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        from_ = d.pop("from")

        to = d.pop("to")

        type_ = d.pop("type")

        relation_dto = cls(
            from_=from_,
            to=to,
            type_=type_,
        )

        return relation_dto
