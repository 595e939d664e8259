from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

T = TypeVar("T", bound="CombinationsRequest")


@_attrs_define
class CombinationsRequest:
    """Body of `POST /v1/sessions/{id}/analysis/combinations`.

    Example:
        {'condition_on': ['T3'], 'vary': ['T2', 'T3', 'T4', 'T5', 'CG1', 'CR1']}

    Attributes:
        condition_on (list[str] | None | Unset): Arguments for which the statistics are repeated over the patterns where
            they are active. Example: ['T1'].
        remove (list[str] | None | Unset): Arguments taken out of the framework, with their relations, before anything
            else.
        vary (list[str] | None | Unset): Free arguments whose every activation pattern is evaluated. Default: every
            argument that is
            neither an option nor `any_supporter` and has a path to an option (after `remove`). Options
            and `any_supporter` arguments are refused. Example: ['CG1', 'CR1', 'CR2', 'T2', 'T3', 'T4', 'T5'].
    """

    condition_on: list[str] | None | Unset = UNSET
    remove: list[str] | None | Unset = UNSET
    vary: list[str] | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        condition_on: list[str] | None | Unset
        if isinstance(self.condition_on, Unset):
            condition_on = UNSET
        elif isinstance(self.condition_on, list):
            condition_on = self.condition_on

        else:
            condition_on = self.condition_on

        remove: list[str] | None | Unset
        if isinstance(self.remove, Unset):
            remove = UNSET
        elif isinstance(self.remove, list):
            remove = self.remove

        else:
            remove = self.remove

        vary: list[str] | None | Unset
        if isinstance(self.vary, Unset):
            vary = UNSET
        elif isinstance(self.vary, list):
            vary = self.vary

        else:
            vary = self.vary

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if condition_on is not UNSET:
            field_dict["condition_on"] = condition_on
        if remove is not UNSET:
            field_dict["remove"] = remove
        if vary is not UNSET:
            field_dict["vary"] = vary

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)

        def _parse_condition_on(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                condition_on_type_0 = cast(list[str], data)

                return condition_on_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        condition_on = _parse_condition_on(d.pop("condition_on", UNSET))

        def _parse_remove(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                remove_type_0 = cast(list[str], data)

                return remove_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        remove = _parse_remove(d.pop("remove", UNSET))

        def _parse_vary(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                vary_type_0 = cast(list[str], data)

                return vary_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        vary = _parse_vary(d.pop("vary", UNSET))

        combinations_request = cls(
            condition_on=condition_on,
            remove=remove,
            vary=vary,
        )

        return combinations_request
