from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.relation_file import RelationFile


T = TypeVar("T", bound="InfluentialFile")


@_attrs_define
class InfluentialFile:
    """The most influential relation and/or argument.

    Attributes:
        argument (None | str | Unset):
        relation (None | RelationFile | Unset):
    """

    argument: None | str | Unset = UNSET
    relation: None | RelationFile | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.relation_file import RelationFile  # noqa: PLC0415

        argument: None | str | Unset
        if isinstance(self.argument, Unset):
            argument = UNSET
        else:
            argument = self.argument

        relation: dict[str, Any] | None | Unset
        if isinstance(self.relation, Unset):
            relation = UNSET
        elif isinstance(self.relation, RelationFile):
            relation = self.relation.to_dict()
        else:
            relation = self.relation

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if argument is not UNSET:
            field_dict["argument"] = argument
        if relation is not UNSET:
            field_dict["relation"] = relation

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.relation_file import RelationFile  # noqa: PLC0415

        d = dict(src_dict)

        def _parse_argument(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        argument = _parse_argument(d.pop("argument", UNSET))

        def _parse_relation(data: object) -> None | RelationFile | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                relation_type_0 = RelationFile.from_dict(data)

                return relation_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | RelationFile | Unset, data)

        relation = _parse_relation(d.pop("relation", UNSET))

        influential_file = cls(
            argument=argument,
            relation=relation,
        )

        return influential_file
