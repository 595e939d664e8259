from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define

from ..models.semantics_kind import SemanticsKind
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.create_session_base_scores import CreateSessionBaseScores
    from ..models.create_session_labels import CreateSessionLabels
    from ..models.create_session_orders import CreateSessionOrders
    from ..models.preferences import Preferences


T = TypeVar("T", bound="CreateSession")


@_attrs_define
class CreateSession:
    """Body of `POST /v1/sessions`.

    Example:
        {'active': ['CG4', 'CG5', 'CR3'], 'actor': 'tablet', 'framework': 'frailty-repeat', 'preferences':
            {'care_recipient': {'not_r': '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}}

    Attributes:
        framework (str): Framework (template) id. Example: frailty-repeat.
        active (list[str] | Unset): Arguments to activate (options are always active and cannot be listed). Example:
            ['CG4', 'CG5', 'CR3'].
        actor (str | Unset): Who created the session (recorded in the creation event).
        base_scores (CreateSessionBaseScores | Unset): Base scores τ overriding the template's, by argument id.
        extraction (str | Unset): The base score extraction function for `orders` (default `from_rank_edged`), named as
            in
            `POST /v1/evaluate`.
        labels (CreateSessionLabels | Unset): What the session is about, as key → value (`{"subject": "p-0042", "room":
            "3B"}`): at most
            16 labels; keys 1-63 characters of `a-z 0-9 _ . - /`; values 1-256 characters without
            control characters. `GET /v1/sessions?label=key=value` finds sessions by them. Example: {'robot': 'tiago-2',
            'room': '3B', 'subject': 'p-0042'}.
        orders (CreateSessionOrders | Unset): Preference orders instead of base scores: user → order over the user's own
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

    framework: str
    active: list[str] | Unset = UNSET
    actor: str | Unset = UNSET
    base_scores: CreateSessionBaseScores | Unset = UNSET
    extraction: str | Unset = UNSET
    labels: CreateSessionLabels | Unset = UNSET
    orders: CreateSessionOrders | Unset = UNSET
    p_active: list[float] | Unset = UNSET
    preferences: Preferences | Unset = UNSET
    semantics: SemanticsKind | Unset = UNSET
    tie_policy: str | Unset = UNSET
    unknown: list[str] | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        framework = self.framework

        active: list[str] | Unset = UNSET
        if not isinstance(self.active, Unset):
            active = self.active

        actor = self.actor

        base_scores: dict[str, Any] | Unset = UNSET
        if not isinstance(self.base_scores, Unset):
            base_scores = self.base_scores.to_dict()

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

        field_dict.update(
            {
                "framework": framework,
            }
        )
        if active is not UNSET:
            field_dict["active"] = active
        if actor is not UNSET:
            field_dict["actor"] = actor
        if base_scores is not UNSET:
            field_dict["base_scores"] = base_scores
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
        from ..models.create_session_base_scores import CreateSessionBaseScores  # noqa: PLC0415
        from ..models.create_session_labels import CreateSessionLabels  # noqa: PLC0415
        from ..models.create_session_orders import CreateSessionOrders  # noqa: PLC0415
        from ..models.preferences import Preferences  # noqa: PLC0415

        d = dict(src_dict)
        framework = d.pop("framework")

        active = cast(list[str], d.pop("active", UNSET))

        actor = d.pop("actor", UNSET)

        _base_scores = d.pop("base_scores", UNSET)
        base_scores: CreateSessionBaseScores | Unset
        if isinstance(_base_scores, Unset):
            base_scores = UNSET
        else:
            base_scores = CreateSessionBaseScores.from_dict(_base_scores)

        extraction = d.pop("extraction", UNSET)

        _labels = d.pop("labels", UNSET)
        labels: CreateSessionLabels | Unset
        if isinstance(_labels, Unset):
            labels = UNSET
        else:
            labels = CreateSessionLabels.from_dict(_labels)

        _orders = d.pop("orders", UNSET)
        orders: CreateSessionOrders | Unset
        if isinstance(_orders, Unset):
            orders = UNSET
        else:
            orders = CreateSessionOrders.from_dict(_orders)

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

        create_session = cls(
            framework=framework,
            active=active,
            actor=actor,
            base_scores=base_scores,
            extraction=extraction,
            labels=labels,
            orders=orders,
            p_active=p_active,
            preferences=preferences,
            semantics=semantics,
            tie_policy=tie_policy,
            unknown=unknown,
        )

        return create_session
