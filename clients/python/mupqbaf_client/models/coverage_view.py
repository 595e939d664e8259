from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.relation_ends import RelationEnds


T = TypeVar("T", bound="CoverageView")


@_attrs_define
class CoverageView:
    """Which arguments and relations the suite exercised (reached an option with a non-zero
    attribution in some case).

        Attributes:
            arguments (int):
            arguments_exercised (int):
            percent (float): Exercised over all, in percent.
            relations (int):
            relations_exercised (int):
            unexercised_arguments (list[str]):
            unexercised_relations (list[RelationEnds]):
    """

    arguments: int
    arguments_exercised: int
    percent: float
    relations: int
    relations_exercised: int
    unexercised_arguments: list[str]
    unexercised_relations: list[RelationEnds]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        arguments = self.arguments

        arguments_exercised = self.arguments_exercised

        percent = self.percent

        relations = self.relations

        relations_exercised = self.relations_exercised

        unexercised_arguments = self.unexercised_arguments

        unexercised_relations = []
        for unexercised_relations_item_data in self.unexercised_relations:
            unexercised_relations_item = unexercised_relations_item_data.to_dict()
            unexercised_relations.append(unexercised_relations_item)

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "arguments": arguments,
                "arguments_exercised": arguments_exercised,
                "percent": percent,
                "relations": relations,
                "relations_exercised": relations_exercised,
                "unexercised_arguments": unexercised_arguments,
                "unexercised_relations": unexercised_relations,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.relation_ends import RelationEnds  # noqa: PLC0415

        d = dict(src_dict)
        arguments = d.pop("arguments")

        arguments_exercised = d.pop("arguments_exercised")

        percent = d.pop("percent")

        relations = d.pop("relations")

        relations_exercised = d.pop("relations_exercised")

        unexercised_arguments = cast(list[str], d.pop("unexercised_arguments"))

        unexercised_relations = []
        _unexercised_relations = d.pop("unexercised_relations")
        for unexercised_relations_item_data in _unexercised_relations:
            unexercised_relations_item = RelationEnds.from_dict(unexercised_relations_item_data)

            unexercised_relations.append(unexercised_relations_item)

        coverage_view = cls(
            arguments=arguments,
            arguments_exercised=arguments_exercised,
            percent=percent,
            relations=relations,
            relations_exercised=relations_exercised,
            unexercised_arguments=unexercised_arguments,
            unexercised_relations=unexercised_relations,
        )

        coverage_view.additional_properties = d
        return coverage_view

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
