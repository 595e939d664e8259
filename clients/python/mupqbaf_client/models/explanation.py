from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..models.method import Method
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.counterfactual_type_0 import CounterfactualType0
    from ..models.counterfactual_type_1 import CounterfactualType1
    from ..models.relation_attribution import RelationAttribution


T = TypeVar("T", bound="Explanation")


@_attrs_define
class Explanation:
    """Relation Attribution Explanations of a set of topics, with a summary and, on request,
    counterfactuals (API.md "Explanation").

        Attributes:
            method (Method): How the contributions were computed.
            relations (list[RelationAttribution]): Every relation among active arguments, in framework order.
            samples (int): Permutations drawn per sampled topic (the largest count when several were sampled); 0 when
                exact.
            summary (str): Two or three sentences for the people involved.
            counterfactuals (list[CounterfactualType0 | CounterfactualType1] | None | Unset): Only when requested.
            seed (int | None | Unset): The seed of the sampler, when sampled: the same request gives the same estimates.
    """

    method: Method
    relations: list[RelationAttribution]
    samples: int
    summary: str
    counterfactuals: list[CounterfactualType0 | CounterfactualType1] | None | Unset = UNSET
    seed: int | None | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        from ..models.counterfactual_type_0 import CounterfactualType0  # noqa: PLC0415

        method = self.method.value

        relations = []
        for relations_item_data in self.relations:
            relations_item = relations_item_data.to_dict()
            relations.append(relations_item)

        samples = self.samples

        summary = self.summary

        counterfactuals: list[dict[str, Any]] | None | Unset
        if isinstance(self.counterfactuals, Unset):
            counterfactuals = UNSET
        elif isinstance(self.counterfactuals, list):
            counterfactuals = []
            for counterfactuals_type_0_item_data in self.counterfactuals:
                counterfactuals_type_0_item: dict[str, Any]
                if isinstance(counterfactuals_type_0_item_data, CounterfactualType0):
                    counterfactuals_type_0_item = counterfactuals_type_0_item_data.to_dict()
                else:
                    counterfactuals_type_0_item = counterfactuals_type_0_item_data.to_dict()

                counterfactuals.append(counterfactuals_type_0_item)

        else:
            counterfactuals = self.counterfactuals

        seed: int | None | Unset
        if isinstance(self.seed, Unset):
            seed = UNSET
        else:
            seed = self.seed

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "method": method,
                "relations": relations,
                "samples": samples,
                "summary": summary,
            }
        )
        if counterfactuals is not UNSET:
            field_dict["counterfactuals"] = counterfactuals
        if seed is not UNSET:
            field_dict["seed"] = seed

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.counterfactual_type_0 import CounterfactualType0  # noqa: PLC0415
        from ..models.counterfactual_type_1 import CounterfactualType1  # noqa: PLC0415
        from ..models.relation_attribution import RelationAttribution  # noqa: PLC0415

        d = dict(src_dict)
        method = Method(d.pop("method"))

        relations = []
        _relations = d.pop("relations")
        for relations_item_data in _relations:
            relations_item = RelationAttribution.from_dict(relations_item_data)

            relations.append(relations_item)

        samples = d.pop("samples")

        summary = d.pop("summary")

        def _parse_counterfactuals(data: object) -> list[CounterfactualType0 | CounterfactualType1] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                counterfactuals_type_0 = []
                _counterfactuals_type_0 = data
                for counterfactuals_type_0_item_data in _counterfactuals_type_0:

                    def _parse_counterfactuals_type_0_item(data: object) -> CounterfactualType0 | CounterfactualType1:
                        try:
                            if not isinstance(data, dict):
                                raise TypeError()
                            componentsschemas_counterfactual_type_0 = CounterfactualType0.from_dict(data)

                            return componentsschemas_counterfactual_type_0
                        except (TypeError, ValueError, AttributeError, KeyError):
                            pass
                        if not isinstance(data, dict):
                            raise TypeError()
                        componentsschemas_counterfactual_type_1 = CounterfactualType1.from_dict(data)

                        return componentsschemas_counterfactual_type_1

                    counterfactuals_type_0_item = _parse_counterfactuals_type_0_item(counterfactuals_type_0_item_data)

                    counterfactuals_type_0.append(counterfactuals_type_0_item)

                return counterfactuals_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[CounterfactualType0 | CounterfactualType1] | None | Unset, data)

        counterfactuals = _parse_counterfactuals(d.pop("counterfactuals", UNSET))

        def _parse_seed(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        seed = _parse_seed(d.pop("seed", UNSET))

        explanation = cls(
            method=method,
            relations=relations,
            samples=samples,
            summary=summary,
            counterfactuals=counterfactuals,
            seed=seed,
        )

        explanation.additional_properties = d
        return explanation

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
