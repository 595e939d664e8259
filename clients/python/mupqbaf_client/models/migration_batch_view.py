from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.migrated_session import MigratedSession
    from ..models.refused_migration import RefusedMigration


T = TypeVar("T", bound="MigrationBatchView")


@_attrs_define
class MigrationBatchView:
    """One batch of `POST /v1/frameworks/{id}/migrate`.

    Attributes:
        migrated (list[MigratedSession]):
        next_ (None | str): Give it as `cursor` for the next batch; null when none remains.
        refused (list[RefusedMigration]):
    """

    migrated: list[MigratedSession]
    next_: None | str
    refused: list[RefusedMigration]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        migrated = []
        for migrated_item_data in self.migrated:
            migrated_item = migrated_item_data.to_dict()
            migrated.append(migrated_item)

        next_: None | str
        next_ = self.next_

        refused = []
        for refused_item_data in self.refused:
            refused_item = refused_item_data.to_dict()
            refused.append(refused_item)

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "migrated": migrated,
                "next": next_,
                "refused": refused,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.migrated_session import MigratedSession  # noqa: PLC0415
        from ..models.refused_migration import RefusedMigration  # noqa: PLC0415

        d = dict(src_dict)
        migrated = []
        _migrated = d.pop("migrated")
        for migrated_item_data in _migrated:
            migrated_item = MigratedSession.from_dict(migrated_item_data)

            migrated.append(migrated_item)

        def _parse_next_(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        next_ = _parse_next_(d.pop("next"))

        refused = []
        _refused = d.pop("refused")
        for refused_item_data in _refused:
            refused_item = RefusedMigration.from_dict(refused_item_data)

            refused.append(refused_item)

        migration_batch_view = cls(
            migrated=migrated,
            next_=next_,
            refused=refused,
        )

        migration_batch_view.additional_properties = d
        return migration_batch_view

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
