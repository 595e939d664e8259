from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.pattern_impact_view import PatternImpactView
    from ..models.session_impact_view import SessionImpactView


T = TypeVar("T", bound="ImpactView")


@_attrs_define
class ImpactView:
    """The impact report: a page of sessions and, on the first page, the patterns.

    Attributes:
        candidate (bool): Whether `to` is a candidate body, not a stored revision.
        changed (list[str]): The ids of the page's sessions whose decision would change.
        framework (str):
        from_ (int): The revision the sessions run on.
        next_ (None | str): The cursor of the next page (with the same body and filters), when there is one.
        not_carried (list[str]): The ids of the page's sessions that cannot be carried.
        sessions (list[SessionImpactView]): The page's sessions, in the session list's order (newest first).
        patterns (PatternImpactView | Unset): The impact over every activation pattern of the observations, on each
            revision's initial
            state (every user indifferent, the framework's base scores).
        to (int | Unset): The revision compared with; absent for a candidate.
    """

    candidate: bool
    changed: list[str]
    framework: str
    from_: int
    next_: None | str
    not_carried: list[str]
    sessions: list[SessionImpactView]
    patterns: PatternImpactView | Unset = UNSET
    to: int | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        candidate = self.candidate

        changed = self.changed

        framework = self.framework

        from_ = self.from_

        next_: None | str
        next_ = self.next_

        not_carried = self.not_carried

        sessions = []
        for sessions_item_data in self.sessions:
            sessions_item = sessions_item_data.to_dict()
            sessions.append(sessions_item)

        patterns: dict[str, Any] | Unset = UNSET
        if not isinstance(self.patterns, Unset):
            patterns = self.patterns.to_dict()

        to = self.to

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "candidate": candidate,
                "changed": changed,
                "framework": framework,
                "from": from_,
                "next": next_,
                "not_carried": not_carried,
                "sessions": sessions,
            }
        )
        if patterns is not UNSET:
            field_dict["patterns"] = patterns
        if to is not UNSET:
            field_dict["to"] = to

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.pattern_impact_view import PatternImpactView  # noqa: PLC0415
        from ..models.session_impact_view import SessionImpactView  # noqa: PLC0415

        d = dict(src_dict)
        candidate = d.pop("candidate")

        changed = cast(list[str], d.pop("changed"))

        framework = d.pop("framework")

        from_ = d.pop("from")

        def _parse_next_(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        next_ = _parse_next_(d.pop("next"))

        not_carried = cast(list[str], d.pop("not_carried"))

        sessions = []
        _sessions = d.pop("sessions")
        for sessions_item_data in _sessions:
            sessions_item = SessionImpactView.from_dict(sessions_item_data)

            sessions.append(sessions_item)

        _patterns = d.pop("patterns", UNSET)
        patterns: PatternImpactView | Unset
        if isinstance(_patterns, Unset):
            patterns = UNSET
        else:
            patterns = PatternImpactView.from_dict(_patterns)

        to = d.pop("to", UNSET)

        impact_view = cls(
            candidate=candidate,
            changed=changed,
            framework=framework,
            from_=from_,
            next_=next_,
            not_carried=not_carried,
            sessions=sessions,
            patterns=patterns,
            to=to,
        )

        impact_view.additional_properties = d
        return impact_view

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
