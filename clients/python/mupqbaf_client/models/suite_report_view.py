from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.case_report_view import CaseReportView
    from ..models.coverage_view import CoverageView


T = TypeVar("T", bound="SuiteReportView")


@_attrs_define
class SuiteReportView:
    """A framework's test suite run on the server: the same report as `mupqbaf test --json`.

    Attributes:
        cases (list[CaseReportView]):
        coverage (CoverageView): Which arguments and relations the suite exercised (reached an option with a non-zero
            attribution in some case).
        failed (int):
        framework (str):
        passed (int):
        revision (int): The revision whose cases ran.
    """

    cases: list[CaseReportView]
    coverage: CoverageView
    failed: int
    framework: str
    passed: int
    revision: int
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        cases = []
        for cases_item_data in self.cases:
            cases_item = cases_item_data.to_dict()
            cases.append(cases_item)

        coverage = self.coverage.to_dict()

        failed = self.failed

        framework = self.framework

        passed = self.passed

        revision = self.revision

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "cases": cases,
                "coverage": coverage,
                "failed": failed,
                "framework": framework,
                "passed": passed,
                "revision": revision,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.case_report_view import CaseReportView  # noqa: PLC0415
        from ..models.coverage_view import CoverageView  # noqa: PLC0415

        d = dict(src_dict)
        cases = []
        _cases = d.pop("cases")
        for cases_item_data in _cases:
            cases_item = CaseReportView.from_dict(cases_item_data)

            cases.append(cases_item)

        coverage = CoverageView.from_dict(d.pop("coverage"))

        failed = d.pop("failed")

        framework = d.pop("framework")

        passed = d.pop("passed")

        revision = d.pop("revision")

        suite_report_view = cls(
            cases=cases,
            coverage=coverage,
            failed=failed,
            framework=framework,
            passed=passed,
            revision=revision,
        )

        suite_report_view.additional_properties = d
        return suite_report_view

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
