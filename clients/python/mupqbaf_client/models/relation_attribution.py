from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.relation_attribution_contributions import RelationAttributionContributions
    from ..models.relation_attribution_std_error import RelationAttributionStdError


T = TypeVar("T", bound="RelationAttribution")


@_attrs_define
class RelationAttribution:
    """One relation's contribution to each topic (API.md "Explanation").

    Attributes:
        contributions (RelationAttributionContributions): Topic id → Shapley value; exactly 0.0 when the relation has no
            path to the topic.
        from_ (str):
        to (str):
        type_ (str):  Example: attack.
        std_error (RelationAttributionStdError | Unset): Topic id → standard error of the sampled estimate (0 for exact
            topics); only when sampled.
    """

    contributions: RelationAttributionContributions
    from_: str
    to: str
    type_: str
    std_error: RelationAttributionStdError | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        contributions = self.contributions.to_dict()

        from_ = self.from_

        to = self.to

        type_ = self.type_

        std_error: dict[str, Any] | Unset = UNSET
        if not isinstance(self.std_error, Unset):
            std_error = self.std_error.to_dict()

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "contributions": contributions,
                "from": from_,
                "to": to,
                "type": type_,
            }
        )
        if std_error is not UNSET:
            field_dict["std_error"] = std_error

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.relation_attribution_contributions import RelationAttributionContributions  # noqa: PLC0415
        from ..models.relation_attribution_std_error import RelationAttributionStdError  # noqa: PLC0415

        d = dict(src_dict)
        contributions = RelationAttributionContributions.from_dict(d.pop("contributions"))

        from_ = d.pop("from")

        to = d.pop("to")

        type_ = d.pop("type")

        _std_error = d.pop("std_error", UNSET)
        std_error: RelationAttributionStdError | Unset
        if isinstance(_std_error, Unset):
            std_error = UNSET
        else:
            std_error = RelationAttributionStdError.from_dict(_std_error)

        relation_attribution = cls(
            contributions=contributions,
            from_=from_,
            to=to,
            type_=type_,
            std_error=std_error,
        )

        relation_attribution.additional_properties = d
        return relation_attribution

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
