from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.combinations_response_conditions import CombinationsResponseConditions
    from ..models.combinations_response_outcomes import CombinationsResponseOutcomes
    from ..models.combinations_response_percent import CombinationsResponsePercent
    from ..models.difference import Difference


T = TypeVar("T", bound="CombinationsResponse")


@_attrs_define
class CombinationsResponse:
    """Response of the combination analysis.

    Attributes:
        conditions (CombinationsResponseConditions): Per `condition_on` argument: the statistics over the patterns where
            it is active.
        difference (Difference | None):
        ignored (list[str]): Free arguments not enumerated because they have no path to an option (after `remove`).
        outcomes (CombinationsResponseOutcomes): Patterns per selected option, and `tie` (a tie whatever the tie
            policy).
        patterns (int): Patterns evaluated: 2^|varied|.
        percent (CombinationsResponsePercent): The same as percentages (0-100).
        varied (list[str]): The enumerated free arguments.
    """

    conditions: CombinationsResponseConditions
    difference: Difference | None
    ignored: list[str]
    outcomes: CombinationsResponseOutcomes
    patterns: int
    percent: CombinationsResponsePercent
    varied: list[str]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        from ..models.difference import Difference  # noqa: PLC0415

        conditions = self.conditions.to_dict()

        difference: dict[str, Any] | None
        if isinstance(self.difference, Difference):
            difference = self.difference.to_dict()
        else:
            difference = self.difference

        ignored = self.ignored

        outcomes = self.outcomes.to_dict()

        patterns = self.patterns

        percent = self.percent.to_dict()

        varied = self.varied

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "conditions": conditions,
                "difference": difference,
                "ignored": ignored,
                "outcomes": outcomes,
                "patterns": patterns,
                "percent": percent,
                "varied": varied,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.combinations_response_conditions import CombinationsResponseConditions  # noqa: PLC0415
        from ..models.combinations_response_outcomes import CombinationsResponseOutcomes  # noqa: PLC0415
        from ..models.combinations_response_percent import CombinationsResponsePercent  # noqa: PLC0415
        from ..models.difference import Difference  # noqa: PLC0415

        d = dict(src_dict)
        conditions = CombinationsResponseConditions.from_dict(d.pop("conditions"))

        def _parse_difference(data: object) -> Difference | None:
            if data is None:
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                difference_type_0 = Difference.from_dict(data)

                return difference_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(Difference | None, data)

        difference = _parse_difference(d.pop("difference"))

        ignored = cast(list[str], d.pop("ignored"))

        outcomes = CombinationsResponseOutcomes.from_dict(d.pop("outcomes"))

        patterns = d.pop("patterns")

        percent = CombinationsResponsePercent.from_dict(d.pop("percent"))

        varied = cast(list[str], d.pop("varied"))

        combinations_response = cls(
            conditions=conditions,
            difference=difference,
            ignored=ignored,
            outcomes=outcomes,
            patterns=patterns,
            percent=percent,
            varied=varied,
        )

        combinations_response.additional_properties = d
        return combinations_response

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
