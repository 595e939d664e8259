from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.interaction_view import InteractionView


T = TypeVar("T", bound="InteractionMigrationView")


@_attrs_define
class InteractionMigrationView:
    """An interaction after `POST /v1/interactions/{id}/migrate`.

    Attributes:
        interaction (InteractionView): `GET /v1/interactions/{id}`: the interaction with every feature's decision.
            Example: {'created_at': '2026-12-15T09:30:00.000Z', 'decisions': {'repeat': 'not_r', 'speed': 'very_slow'},
            'features': {}, 'id': '01930c4e-8f5a-7b3c-9d2e-4f6a8b0c1d2e', 'labels': {'room': '3B'}, 'observations': [],
            'updated_at': '2026-12-15T09:31:00.000Z', 'version': 2}.
        migrated (bool): False when every named feature ran on its revision already (nothing was written).
    """

    interaction: InteractionView
    migrated: bool
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        interaction = self.interaction.to_dict()

        migrated = self.migrated

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "interaction": interaction,
                "migrated": migrated,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.interaction_view import InteractionView  # noqa: PLC0415

        d = dict(src_dict)
        interaction = InteractionView.from_dict(d.pop("interaction"))

        migrated = d.pop("migrated")

        interaction_migration_view = cls(
            interaction=interaction,
            migrated=migrated,
        )

        interaction_migration_view.additional_properties = d
        return interaction_migration_view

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
