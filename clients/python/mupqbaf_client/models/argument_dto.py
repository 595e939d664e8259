from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define

from ..models.activation import Activation
from ..types import UNSET, Unset

T = TypeVar("T", bound="ArgumentDto")


@_attrs_define
class ArgumentDto:
    """An argument: `{"id": "T1", "base_score": 0.5, "label": "...", "owner": "task"}`.

    Attributes:
        id (str): 1-64 characters of `[A-Za-z0-9_.:-]`. Example: T1.
        activation (Activation | None | Unset):
        base_score (float | None | Unset): τ: finite, 0 ≤ x ≤ 1 (default 0.5). Example: 0.5.
        description (None | str | Unset):
        label (None | str | Unset):
        owner (None | str | Unset): A user id, `task` or `option`.
    """

    id: str
    activation: Activation | None | Unset = UNSET
    base_score: float | None | Unset = UNSET
    description: None | str | Unset = UNSET
    label: None | str | Unset = UNSET
    owner: None | str | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        id = self.id

        activation: None | str | Unset
        if isinstance(self.activation, Unset):
            activation = UNSET
        elif isinstance(self.activation, Activation):
            activation = self.activation.value
        else:
            activation = self.activation

        base_score: float | None | Unset
        if isinstance(self.base_score, Unset):
            base_score = UNSET
        else:
            base_score = self.base_score

        description: None | str | Unset
        if isinstance(self.description, Unset):
            description = UNSET
        else:
            description = self.description

        label: None | str | Unset
        if isinstance(self.label, Unset):
            label = UNSET
        else:
            label = self.label

        owner: None | str | Unset
        if isinstance(self.owner, Unset):
            owner = UNSET
        else:
            owner = self.owner

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "id": id,
            }
        )
        if activation is not UNSET:
            field_dict["activation"] = activation
        if base_score is not UNSET:
            field_dict["base_score"] = base_score
        if description is not UNSET:
            field_dict["description"] = description
        if label is not UNSET:
            field_dict["label"] = label
        if owner is not UNSET:
            field_dict["owner"] = owner

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        id = d.pop("id")

        def _parse_activation(data: object) -> Activation | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                activation_type_0 = Activation(data)

                return activation_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(Activation | None | Unset, data)

        activation = _parse_activation(d.pop("activation", UNSET))

        def _parse_base_score(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        base_score = _parse_base_score(d.pop("base_score", UNSET))

        def _parse_description(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        description = _parse_description(d.pop("description", UNSET))

        def _parse_label(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        label = _parse_label(d.pop("label", UNSET))

        def _parse_owner(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        owner = _parse_owner(d.pop("owner", UNSET))

        argument_dto = cls(
            id=id,
            activation=activation,
            base_score=base_score,
            description=description,
            label=label,
            owner=owner,
        )

        return argument_dto
