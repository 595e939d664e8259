from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

T = TypeVar("T", bound="SweepRequest")


@_attrs_define
class SweepRequest:
    """Body of `POST /v1/sessions/{id}/analysis/sweep`: a grid for one argument's base score, plus the
    combination fields.

        Example:
            {'argument': 'CG4', 'condition_on': ['T3'], 'from': 0.0, 'step': 0.25, 'to': 1.0, 'vary': ['T2', 'T3', 'CG1',
                'CR1']}

        Attributes:
            argument (str): The argument whose base score runs over the grid (not an option). Example: T1.
            from_ (float): First grid value, in [0, 1]. Example: 0.0.
            step (float): Grid spacing, greater than 0; at most 1001 points. Example: 0.05.
            to (float): Last grid value (included within 1e-9), in [0, 1], at least `from`. Example: 1.0.
            condition_on (list[str] | None | Unset): As in the combination analysis.
            remove (list[str] | None | Unset): As in the combination analysis.
            vary (list[str] | None | Unset): As in the combination analysis.
    """

    argument: str
    from_: float
    step: float
    to: float
    condition_on: list[str] | None | Unset = UNSET
    remove: list[str] | None | Unset = UNSET
    vary: list[str] | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        argument = self.argument

        from_ = self.from_

        step = self.step

        to = self.to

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

        field_dict.update(
            {
                "argument": argument,
                "from": from_,
                "step": step,
                "to": to,
            }
        )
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
        argument = d.pop("argument")

        from_ = d.pop("from")

        step = d.pop("step")

        to = d.pop("to")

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

        sweep_request = cls(
            argument=argument,
            from_=from_,
            step=step,
            to=to,
            condition_on=condition_on,
            remove=remove,
            vary=vary,
        )

        return sweep_request
