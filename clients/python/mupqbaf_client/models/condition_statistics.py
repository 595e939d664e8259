from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.condition_statistics_outcomes import ConditionStatisticsOutcomes
    from ..models.condition_statistics_percent import ConditionStatisticsPercent
    from ..models.difference import Difference


T = TypeVar("T", bound="ConditionStatistics")


@_attrs_define
class ConditionStatistics:
    """The statistics restricted to the patterns where one argument is (effectively) active.

    Attributes:
        difference (Difference | None):
        outcomes (ConditionStatisticsOutcomes): Patterns per selected option, and `tie`.
        patterns (int): Patterns where the argument is active.
        percent (ConditionStatisticsPercent): The same as percentages (0-100) of `patterns`; all 0 when `patterns` is 0.
    """

    difference: Difference | None
    outcomes: ConditionStatisticsOutcomes
    patterns: int
    percent: ConditionStatisticsPercent
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        from ..models.difference import Difference  # noqa: PLC0415

        difference: dict[str, Any] | None
        if isinstance(self.difference, Difference):
            difference = self.difference.to_dict()
        else:
            difference = self.difference

        outcomes = self.outcomes.to_dict()

        patterns = self.patterns

        percent = self.percent.to_dict()

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "difference": difference,
                "outcomes": outcomes,
                "patterns": patterns,
                "percent": percent,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.condition_statistics_outcomes import ConditionStatisticsOutcomes  # noqa: PLC0415
        from ..models.condition_statistics_percent import ConditionStatisticsPercent  # noqa: PLC0415
        from ..models.difference import Difference  # noqa: PLC0415

        d = dict(src_dict)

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

        outcomes = ConditionStatisticsOutcomes.from_dict(d.pop("outcomes"))

        patterns = d.pop("patterns")

        percent = ConditionStatisticsPercent.from_dict(d.pop("percent"))

        condition_statistics = cls(
            difference=difference,
            outcomes=outcomes,
            patterns=patterns,
            percent=percent,
        )

        condition_statistics.additional_properties = d
        return condition_statistics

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
