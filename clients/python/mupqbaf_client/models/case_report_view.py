from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.observed_view import ObservedView


T = TypeVar("T", bound="CaseReportView")


@_attrs_define
class CaseReportView:
    """One case's outcome: passed when `failures` is empty.

    Attributes:
        failures (list[str]): One sentence per expectation not met.
        name (str):
        observed (ObservedView): What one case's decision was.
        passed (bool):
    """

    failures: list[str]
    name: str
    observed: ObservedView
    passed: bool
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        failures = self.failures

        name = self.name

        observed = self.observed.to_dict()

        passed = self.passed

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "failures": failures,
                "name": name,
                "observed": observed,
                "passed": passed,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.observed_view import ObservedView  # noqa: PLC0415

        d = dict(src_dict)
        failures = cast(list[str], d.pop("failures"))

        name = d.pop("name")

        observed = ObservedView.from_dict(d.pop("observed"))

        passed = d.pop("passed")

        case_report_view = cls(
            failures=failures,
            name=name,
            observed=observed,
            passed=passed,
        )

        case_report_view.additional_properties = d
        return case_report_view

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
