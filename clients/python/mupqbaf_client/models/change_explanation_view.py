from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.change_search import ChangeSearch
    from ..models.decision import Decision
    from ..models.pair_order import PairOrder


T = TypeVar("T", bound="ChangeExplanationView")


@_attrs_define
class ChangeExplanationView:
    """Why the decision changed from one state to another (Kampik, Čyras & Ruiz Alarcón 2024): the
    minimal sets of arguments (ids) that explain the change of the options' order.

        Attributes:
            after (Decision): A MUPCR decision as the API shows it.
            before (Decision): A MUPCR decision as the API shows it.
            candidates (list[str]): The arguments searched: those that differ between the states and reach an option.
            counterfactual (list[list[str]]): Minimal sufficient S such that reverting S alone restores the earlier order.
            counterfactual_sentences (list[str]): One sentence per counterfactual set, in the same order.
            decision_changed (bool): Whether the selected option (or the tie) differs.
            order_after (list[PairOrder]):
            order_before (list[PairOrder]):
            order_changed (bool): Whether the options' order differs (a strength inconsistency): explanations other than
                the empty set exist exactly then.
            search (ChangeSearch): How far the search for explanations went. It visits subsets of the candidates by
                increasing
                size under a time budget: exact (every subset) while the budget lasts; when it runs out, every
                minimal set up to `max_size` is listed, with those of the next size found before it ran out.
            sentence (str): The change in one sentence ("The robot changed its mind because ...").
            sufficient (list[list[str]]): Minimal S such that reverting everything outside S keeps the order changed.
            necessary (list[list[str]] | Unset): Minimal necessary S (the paper's Sec. 4: sufficient, and no sufficient set
                avoids it);
                absent when the search was not exact.
    """

    after: Decision
    before: Decision
    candidates: list[str]
    counterfactual: list[list[str]]
    counterfactual_sentences: list[str]
    decision_changed: bool
    order_after: list[PairOrder]
    order_before: list[PairOrder]
    order_changed: bool
    search: ChangeSearch
    sentence: str
    sufficient: list[list[str]]
    necessary: list[list[str]] | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        after = self.after.to_dict()

        before = self.before.to_dict()

        candidates = self.candidates

        counterfactual = []
        for counterfactual_item_data in self.counterfactual:
            counterfactual_item = counterfactual_item_data

            counterfactual.append(counterfactual_item)

        counterfactual_sentences = self.counterfactual_sentences

        decision_changed = self.decision_changed

        order_after = []
        for order_after_item_data in self.order_after:
            order_after_item = order_after_item_data.to_dict()
            order_after.append(order_after_item)

        order_before = []
        for order_before_item_data in self.order_before:
            order_before_item = order_before_item_data.to_dict()
            order_before.append(order_before_item)

        order_changed = self.order_changed

        search = self.search.to_dict()

        sentence = self.sentence

        sufficient = []
        for sufficient_item_data in self.sufficient:
            sufficient_item = sufficient_item_data

            sufficient.append(sufficient_item)

        necessary: list[list[str]] | Unset = UNSET
        if not isinstance(self.necessary, Unset):
            necessary = []
            for necessary_item_data in self.necessary:
                necessary_item = necessary_item_data

                necessary.append(necessary_item)

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "after": after,
                "before": before,
                "candidates": candidates,
                "counterfactual": counterfactual,
                "counterfactual_sentences": counterfactual_sentences,
                "decision_changed": decision_changed,
                "order_after": order_after,
                "order_before": order_before,
                "order_changed": order_changed,
                "search": search,
                "sentence": sentence,
                "sufficient": sufficient,
            }
        )
        if necessary is not UNSET:
            field_dict["necessary"] = necessary

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.change_search import ChangeSearch  # noqa: PLC0415
        from ..models.decision import Decision  # noqa: PLC0415
        from ..models.pair_order import PairOrder  # noqa: PLC0415

        d = dict(src_dict)
        after = Decision.from_dict(d.pop("after"))

        before = Decision.from_dict(d.pop("before"))

        candidates = cast(list[str], d.pop("candidates"))

        counterfactual = []
        _counterfactual = d.pop("counterfactual")
        for counterfactual_item_data in _counterfactual:
            counterfactual_item = cast(list[str], counterfactual_item_data)

            counterfactual.append(counterfactual_item)

        counterfactual_sentences = cast(list[str], d.pop("counterfactual_sentences"))

        decision_changed = d.pop("decision_changed")

        order_after = []
        _order_after = d.pop("order_after")
        for order_after_item_data in _order_after:
            order_after_item = PairOrder.from_dict(order_after_item_data)

            order_after.append(order_after_item)

        order_before = []
        _order_before = d.pop("order_before")
        for order_before_item_data in _order_before:
            order_before_item = PairOrder.from_dict(order_before_item_data)

            order_before.append(order_before_item)

        order_changed = d.pop("order_changed")

        search = ChangeSearch.from_dict(d.pop("search"))

        sentence = d.pop("sentence")

        sufficient = []
        _sufficient = d.pop("sufficient")
        for sufficient_item_data in _sufficient:
            sufficient_item = cast(list[str], sufficient_item_data)

            sufficient.append(sufficient_item)

        _necessary = d.pop("necessary", UNSET)
        necessary: list[list[str]] | Unset = UNSET
        if _necessary is not UNSET:
            necessary = []
            for necessary_item_data in _necessary:
                necessary_item = cast(list[str], necessary_item_data)

                necessary.append(necessary_item)

        change_explanation_view = cls(
            after=after,
            before=before,
            candidates=candidates,
            counterfactual=counterfactual,
            counterfactual_sentences=counterfactual_sentences,
            decision_changed=decision_changed,
            order_after=order_after,
            order_before=order_before,
            order_changed=order_changed,
            search=search,
            sentence=sentence,
            sufficient=sufficient,
            necessary=necessary,
        )

        change_explanation_view.additional_properties = d
        return change_explanation_view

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
