from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define

from ..models.semantics_kind import SemanticsKind
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.argument_dto import ArgumentDto
    from ..models.change_set_base_scores import ChangeSetBaseScores
    from ..models.change_set_labels import ChangeSetLabels
    from ..models.change_set_orders import ChangeSetOrders
    from ..models.preferences import Preferences
    from ..models.relation_dto import RelationDto


T = TypeVar("T", bound="ChangeSet")


@_attrs_define
class ChangeSet:
    """Body of `PATCH /v1/sessions/{id}`: one change set, applied atomically (all or nothing). Within a
    change set, added arguments and relations come first (so the other fields may name them), then
    deactivations, activations, base scores, preferences, semantics and tie policy.

        Example:
            {'activate': ['T3'], 'actor': 'robot-1'}

        Attributes:
            activate (list[str] | Unset): Arguments to activate explicitly (options are always active and cannot be named
                here).
            actor (str | Unset): Who made the change (robot, app, clinician), recorded in the event. Example: robot-1.
            add_arguments (list[ArgumentDto] | Unset): New arguments for this session only (inactive until activated; the
                template is unchanged).
                A session adds at most `--max-session-added-arguments` (default 1000) over all its change
                sets.
            add_relations (list[RelationDto] | Unset): New relations for this session only; the structure rules are re-
                checked. A session adds at
                most `--max-session-added-relations` (default 5000) over all its change sets.
            base_scores (ChangeSetBaseScores | Unset): New base scores τ, by argument id (finite, in [0, 1]).
            deactivate (list[str] | Unset): Arguments to deactivate. Options cannot be deactivated, nor an `any_supporter`
                argument while
                one of its supporters stays active (422 naming them).
            extraction (str | Unset): The base score extraction function for `orders` (default `from_rank_edged`), named as
                in
                `POST /v1/evaluate`.
            labels (ChangeSetLabels | Unset): Labels to set (a string) or remove (`null`); labels not named keep their
                values
                (`{"room": "4A", "robot": null}`). The same rules as at creation hold for the labels the
                session has afterwards. In the event log, only the labels that changed are listed. Example: {'robot': None,
                'room': '4A'}.
            orders (ChangeSetOrders | Unset): Preference orders instead of base scores: user → order over the user's own
                arguments
                (`"CG1 > CG4 = CG5 >> CG3"`), turned into base scores by `extraction` and recorded in the
                event with the scores they gave. An ordered argument must not also be in `base_scores`. Example: {'caregiver':
                'CG4 > CG5'}.
            p_active (list[float] | Unset): Prior probability that each of `unknown` is active, in its order (needs
                `unknown`).
            preferences (Preferences | Unset): user id → option id → sign: every user's preferences (p̂ in the paper, Sec.
                4.2.1). In a
                request, options missing from a user's row mean `"0"`; a session shows every option. Example: {'care_recipient':
                {'not_r': '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}.
            semantics (SemanticsKind | Unset): The semantics a request can name.
            tie_policy (str | Unset): What to do when options tie: `report` (status tie, selected null), `first` (first tied
                option in framework order), `prefer:<option_id>` (that option when tied, else first).
            unknown (list[str] | Unset): Arguments whose activation the robot does not know (issue 25), replacing the
                session's
                earlier unknowns (`[]` clears them): read as `POST /v1/evaluate` reads `unknown` (never
                active, not options, not derived). Activating or deactivating an unknown later observes it
                and takes it out of the set. The decision read then reports `determined`, `outcomes` and
                `relevant`; at most 20 unknowns per session. Example: ['T2', 'T4'].
    """

    activate: list[str] | Unset = UNSET
    actor: str | Unset = UNSET
    add_arguments: list[ArgumentDto] | Unset = UNSET
    add_relations: list[RelationDto] | Unset = UNSET
    base_scores: ChangeSetBaseScores | Unset = UNSET
    deactivate: list[str] | Unset = UNSET
    extraction: str | Unset = UNSET
    labels: ChangeSetLabels | Unset = UNSET
    orders: ChangeSetOrders | Unset = UNSET
    p_active: list[float] | Unset = UNSET
    preferences: Preferences | Unset = UNSET
    semantics: SemanticsKind | Unset = UNSET
    tie_policy: str | Unset = UNSET
    unknown: list[str] | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        activate: list[str] | Unset = UNSET
        if not isinstance(self.activate, Unset):
            activate = self.activate

        actor = self.actor

        add_arguments: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.add_arguments, Unset):
            add_arguments = []
            for add_arguments_item_data in self.add_arguments:
                add_arguments_item = add_arguments_item_data.to_dict()
                add_arguments.append(add_arguments_item)

        add_relations: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.add_relations, Unset):
            add_relations = []
            for add_relations_item_data in self.add_relations:
                add_relations_item = add_relations_item_data.to_dict()
                add_relations.append(add_relations_item)

        base_scores: dict[str, Any] | Unset = UNSET
        if not isinstance(self.base_scores, Unset):
            base_scores = self.base_scores.to_dict()

        deactivate: list[str] | Unset = UNSET
        if not isinstance(self.deactivate, Unset):
            deactivate = self.deactivate

        extraction = self.extraction

        labels: dict[str, Any] | Unset = UNSET
        if not isinstance(self.labels, Unset):
            labels = self.labels.to_dict()

        orders: dict[str, Any] | Unset = UNSET
        if not isinstance(self.orders, Unset):
            orders = self.orders.to_dict()

        p_active: list[float] | Unset = UNSET
        if not isinstance(self.p_active, Unset):
            p_active = self.p_active

        preferences: dict[str, Any] | Unset = UNSET
        if not isinstance(self.preferences, Unset):
            preferences = self.preferences.to_dict()

        semantics: str | Unset = UNSET
        if not isinstance(self.semantics, Unset):
            semantics = self.semantics.value

        tie_policy = self.tie_policy

        unknown: list[str] | Unset = UNSET
        if not isinstance(self.unknown, Unset):
            unknown = self.unknown

        field_dict: dict[str, Any] = {}

        field_dict.update({})
        if activate is not UNSET:
            field_dict["activate"] = activate
        if actor is not UNSET:
            field_dict["actor"] = actor
        if add_arguments is not UNSET:
            field_dict["add_arguments"] = add_arguments
        if add_relations is not UNSET:
            field_dict["add_relations"] = add_relations
        if base_scores is not UNSET:
            field_dict["base_scores"] = base_scores
        if deactivate is not UNSET:
            field_dict["deactivate"] = deactivate
        if extraction is not UNSET:
            field_dict["extraction"] = extraction
        if labels is not UNSET:
            field_dict["labels"] = labels
        if orders is not UNSET:
            field_dict["orders"] = orders
        if p_active is not UNSET:
            field_dict["p_active"] = p_active
        if preferences is not UNSET:
            field_dict["preferences"] = preferences
        if semantics is not UNSET:
            field_dict["semantics"] = semantics
        if tie_policy is not UNSET:
            field_dict["tie_policy"] = tie_policy
        if unknown is not UNSET:
            field_dict["unknown"] = unknown

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.argument_dto import ArgumentDto  # noqa: PLC0415
        from ..models.change_set_base_scores import ChangeSetBaseScores  # noqa: PLC0415
        from ..models.change_set_labels import ChangeSetLabels  # noqa: PLC0415
        from ..models.change_set_orders import ChangeSetOrders  # noqa: PLC0415
        from ..models.preferences import Preferences  # noqa: PLC0415
        from ..models.relation_dto import RelationDto  # noqa: PLC0415

        d = dict(src_dict)
        activate = cast(list[str], d.pop("activate", UNSET))

        actor = d.pop("actor", UNSET)

        _add_arguments = d.pop("add_arguments", UNSET)
        add_arguments: list[ArgumentDto] | Unset = UNSET
        if _add_arguments is not UNSET:
            add_arguments = []
            for add_arguments_item_data in _add_arguments:
                add_arguments_item = ArgumentDto.from_dict(add_arguments_item_data)

                add_arguments.append(add_arguments_item)

        _add_relations = d.pop("add_relations", UNSET)
        add_relations: list[RelationDto] | Unset = UNSET
        if _add_relations is not UNSET:
            add_relations = []
            for add_relations_item_data in _add_relations:
                add_relations_item = RelationDto.from_dict(add_relations_item_data)

                add_relations.append(add_relations_item)

        _base_scores = d.pop("base_scores", UNSET)
        base_scores: ChangeSetBaseScores | Unset
        if isinstance(_base_scores, Unset):
            base_scores = UNSET
        else:
            base_scores = ChangeSetBaseScores.from_dict(_base_scores)

        deactivate = cast(list[str], d.pop("deactivate", UNSET))

        extraction = d.pop("extraction", UNSET)

        _labels = d.pop("labels", UNSET)
        labels: ChangeSetLabels | Unset
        if isinstance(_labels, Unset):
            labels = UNSET
        else:
            labels = ChangeSetLabels.from_dict(_labels)

        _orders = d.pop("orders", UNSET)
        orders: ChangeSetOrders | Unset
        if isinstance(_orders, Unset):
            orders = UNSET
        else:
            orders = ChangeSetOrders.from_dict(_orders)

        p_active = cast(list[float], d.pop("p_active", UNSET))

        _preferences = d.pop("preferences", UNSET)
        preferences: Preferences | Unset
        if isinstance(_preferences, Unset):
            preferences = UNSET
        else:
            preferences = Preferences.from_dict(_preferences)

        _semantics = d.pop("semantics", UNSET)
        semantics: SemanticsKind | Unset
        if isinstance(_semantics, Unset):
            semantics = UNSET
        else:
            semantics = SemanticsKind(_semantics)

        tie_policy = d.pop("tie_policy", UNSET)

        unknown = cast(list[str], d.pop("unknown", UNSET))

        change_set = cls(
            activate=activate,
            actor=actor,
            add_arguments=add_arguments,
            add_relations=add_relations,
            base_scores=base_scores,
            deactivate=deactivate,
            extraction=extraction,
            labels=labels,
            orders=orders,
            p_active=p_active,
            preferences=preferences,
            semantics=semantics,
            tie_policy=tie_policy,
            unknown=unknown,
        )

        return change_set
