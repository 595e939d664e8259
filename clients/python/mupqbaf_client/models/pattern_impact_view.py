from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.pattern_change_view import PatternChangeView
    from ..models.transition_view import TransitionView


T = TypeVar("T", bound="PatternImpactView")


@_attrs_define
class PatternImpactView:
    """The impact over every activation pattern of the observations, on each revision's initial
    state (every user indifferent, the framework's base scores).

        Attributes:
            changed (int): Patterns whose outcome differs between the two.
            ignored (list[str]): Such arguments without a path to an option: they change no outcome.
            observations (list[str]): The observations enumerated: arguments that are neither options nor `any_supporter`
                and
                have a path to an option in either revision.
            patterns (int): 2^observations.
            smallest (list[PatternChangeView]): The changing patterns with the fewest active observations, at most 10.
            transitions (list[TransitionView]): Every pair of outcomes with its pattern count, most patterns first.
    """

    changed: int
    ignored: list[str]
    observations: list[str]
    patterns: int
    smallest: list[PatternChangeView]
    transitions: list[TransitionView]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        changed = self.changed

        ignored = self.ignored

        observations = self.observations

        patterns = self.patterns

        smallest = []
        for smallest_item_data in self.smallest:
            smallest_item = smallest_item_data.to_dict()
            smallest.append(smallest_item)

        transitions = []
        for transitions_item_data in self.transitions:
            transitions_item = transitions_item_data.to_dict()
            transitions.append(transitions_item)

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "changed": changed,
                "ignored": ignored,
                "observations": observations,
                "patterns": patterns,
                "smallest": smallest,
                "transitions": transitions,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.pattern_change_view import PatternChangeView  # noqa: PLC0415
        from ..models.transition_view import TransitionView  # noqa: PLC0415

        d = dict(src_dict)
        changed = d.pop("changed")

        ignored = cast(list[str], d.pop("ignored"))

        observations = cast(list[str], d.pop("observations"))

        patterns = d.pop("patterns")

        smallest = []
        _smallest = d.pop("smallest")
        for smallest_item_data in _smallest:
            smallest_item = PatternChangeView.from_dict(smallest_item_data)

            smallest.append(smallest_item)

        transitions = []
        _transitions = d.pop("transitions")
        for transitions_item_data in _transitions:
            transitions_item = TransitionView.from_dict(transitions_item_data)

            transitions.append(transitions_item)

        pattern_impact_view = cls(
            changed=changed,
            ignored=ignored,
            observations=observations,
            patterns=patterns,
            smallest=smallest,
            transitions=transitions,
        )

        pattern_impact_view.additional_properties = d
        return pattern_impact_view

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
