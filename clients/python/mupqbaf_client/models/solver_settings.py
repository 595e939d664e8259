from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

T = TypeVar("T", bound="SolverSettings")


@_attrs_define
class SolverSettings:
    """RK4 settings for cyclic graphs: dσ/dt = f(σ) − σ is integrated from σ(0) = τ.

    Attributes:
        epsilon (float | None | Unset): Stop once the largest |dσ/dt| is below this (default 1e-10). Values below 1e-15,
            which
            double precision cannot resolve on strengths in [0, 1], are raised to 1e-15. Example: 1e-10.
        max_steps (int | None | Unset): Give up after this many steps (default 100000, at most 1000000) and report
            `converged: false`.
        step (float | None | Unset): Step size h (default 0.1), 0 < h ≤ 1. Example: 0.1.
    """

    epsilon: float | None | Unset = UNSET
    max_steps: int | None | Unset = UNSET
    step: float | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        epsilon: float | None | Unset
        if isinstance(self.epsilon, Unset):
            epsilon = UNSET
        else:
            epsilon = self.epsilon

        max_steps: int | None | Unset
        if isinstance(self.max_steps, Unset):
            max_steps = UNSET
        else:
            max_steps = self.max_steps

        step: float | None | Unset
        if isinstance(self.step, Unset):
            step = UNSET
        else:
            step = self.step

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if epsilon is not UNSET:
            field_dict["epsilon"] = epsilon
        if max_steps is not UNSET:
            field_dict["max_steps"] = max_steps
        if step is not UNSET:
            field_dict["step"] = step

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)

        def _parse_epsilon(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        epsilon = _parse_epsilon(d.pop("epsilon", UNSET))

        def _parse_max_steps(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        max_steps = _parse_max_steps(d.pop("max_steps", UNSET))

        def _parse_step(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        step = _parse_step(d.pop("step", UNSET))

        solver_settings = cls(
            epsilon=epsilon,
            max_steps=max_steps,
            step=step,
        )

        return solver_settings
