from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define

from ..models.semantics_kind import SemanticsKind
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.argument_dto import ArgumentDto
    from ..models.evaluate_request_orders_type_0 import EvaluateRequestOrdersType0
    from ..models.preferences import Preferences
    from ..models.relation_dto import RelationDto
    from ..models.solver_settings import SolverSettings


T = TypeVar("T", bound="EvaluateRequest")


@_attrs_define
class EvaluateRequest:
    """Body of `POST /v1/evaluate`.

    Example:
        {'arguments': [{'id': 'r', 'label': 'Repeat the test'}, {'id': 'not_r', 'label': 'Do not repeat the test'},
            {'id': 'CG4', 'label': 'The robot sometimes fails to measure tests accurately', 'owner': 'caregiver'}, {'id':
            'CG5', 'label': 'Allow retaking tests after failures', 'owner': 'caregiver'}, {'id': 'CR3', 'label': 'No time to
            repeat the tests', 'owner': 'care_recipient'}, {'id': 'T3', 'label': 'Lost balance in the SPPB standing-balance
            test', 'owner': 'task'}, {'id': 'T1', 'label': 'Risk of falling detected', 'owner': 'task'}], 'explain': True,
            'options': ['r', 'not_r'], 'preferences': {'care_recipient': {'not_r': '+', 'r': '-'}, 'caregiver': {'not_r':
            '-', 'r': '+'}}, 'relations': [{'from': 'CG4', 'to': 'r', 'type': 'support'}, {'from': 'CG4', 'to': 'not_r',
            'type': 'attack'}, {'from': 'CG5', 'to': 'r', 'type': 'support'}, {'from': 'CG5', 'to': 'not_r', 'type':
            'attack'}, {'from': 'CR3', 'to': 'r', 'type': 'attack'}, {'from': 'CR3', 'to': 'not_r', 'type': 'support'},
            {'from': 'T3', 'to': 'T1', 'type': 'support'}, {'from': 'T1', 'to': 'r', 'type': 'attack'}, {'from': 'T1', 'to':
            'not_r', 'type': 'support'}]}

    Attributes:
        arguments (list[ArgumentDto]): At most `--max-evaluate-arguments` (default 10000).
        counterfactuals (bool | None | Unset): Smallest single changes that flip the decision; needs `options`. The
            explanation object
            carries them even when `explain` is false (its `relations` are then empty).
        explain (bool | None | Unset): Include Relation Attribution Explanations.
        extraction (None | str | Unset): The base score extraction function for `orders` (default `from_rank_edged`,
            over [0, 1]):
            `from_rank`, `from_rank_edged[:t_min:t_max]`, `from_rank_edged_a_b:a:b`, `linear`,
            `inverse`, `inverse_quadratic`, `inverse_cubic`, `tanh`, `sigmoid`.
        next_ (bool | None | Unset): Rank the relevant unknowns by how much observing each settles the decision (needs
            `unknown`).
        options (list[str] | None | Unset): Ids of option arguments: when given, the QBAF must be a MUP-QBAF and a
            decision is made.
        orders (EvaluateRequestOrdersType0 | None | Unset): Preference orders instead of base scores: user → order over
            the user's own arguments
            (`"CG1 > CG4 = CG5 >> CG3"`: `>` stronger, `=` as strong, `>>` much stronger), turned into
            base scores by `extraction`. An ordered argument must not also give a `base_score`. Example: {'caregiver': 'CG4
            > CG5'}.
        p_active (list[float] | None | Unset): Prior probability that each unknown is active, in `unknown` order
            (default: none; the
            outcomes then carry no probability and `next` weighs both answers equally).
        preferences (None | Preferences | Unset):
        relations (list[RelationDto] | Unset): At most `--max-evaluate-relations` (default 50000).
        robustness (bool | None | Unset): Add the decision's `margin` (needs `options`).
        samples (int | None | Unset): Sampled explanations: a fixed number of permutations per topic instead of drawing
            until every
            standard error is at most `target_std_error`.
        seed (int | None | Unset): Sampled explanations: the seed (default 42); the same request gives the same
            estimates.
        semantics (None | SemanticsKind | Unset):
        solver (None | SolverSettings | Unset):
        target_std_error (float | None | Unset): Sampled explanations: the largest acceptable standard error (default
            0.005). Example: 0.005.
        tie_policy (None | str | Unset):
        topics (list[str] | None | Unset): Arguments to explain (default: the options); at most `--max-topics` (default
            64).
        unknown (list[str] | None | Unset): Arguments whose activation the robot does not know (issue 25; needs
            `options`): every
            completion (each unknown active or not; derived arguments follow their supporters) is
            evaluated, and the answer says whether the decision is `determined`, the `outcomes` and the
            `relevant` unknowns. The `decision` is the one with every unknown inactive. At most
            20 unknowns with a path to an option (2^20 completions). Example: ['T2', 'T3', 'T4', 'T5'].
    """

    arguments: list[ArgumentDto]
    counterfactuals: bool | None | Unset = UNSET
    explain: bool | None | Unset = UNSET
    extraction: None | str | Unset = UNSET
    next_: bool | None | Unset = UNSET
    options: list[str] | None | Unset = UNSET
    orders: EvaluateRequestOrdersType0 | None | Unset = UNSET
    p_active: list[float] | None | Unset = UNSET
    preferences: None | Preferences | Unset = UNSET
    relations: list[RelationDto] | Unset = UNSET
    robustness: bool | None | Unset = UNSET
    samples: int | None | Unset = UNSET
    seed: int | None | Unset = UNSET
    semantics: None | SemanticsKind | Unset = UNSET
    solver: None | SolverSettings | Unset = UNSET
    target_std_error: float | None | Unset = UNSET
    tie_policy: None | str | Unset = UNSET
    topics: list[str] | None | Unset = UNSET
    unknown: list[str] | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from ..models.evaluate_request_orders_type_0 import EvaluateRequestOrdersType0  # noqa: PLC0415
        from ..models.preferences import Preferences  # noqa: PLC0415
        from ..models.solver_settings import SolverSettings  # noqa: PLC0415

        arguments = []
        for arguments_item_data in self.arguments:
            arguments_item = arguments_item_data.to_dict()
            arguments.append(arguments_item)

        counterfactuals: bool | None | Unset
        if isinstance(self.counterfactuals, Unset):
            counterfactuals = UNSET
        else:
            counterfactuals = self.counterfactuals

        explain: bool | None | Unset
        if isinstance(self.explain, Unset):
            explain = UNSET
        else:
            explain = self.explain

        extraction: None | str | Unset
        if isinstance(self.extraction, Unset):
            extraction = UNSET
        else:
            extraction = self.extraction

        next_: bool | None | Unset
        if isinstance(self.next_, Unset):
            next_ = UNSET
        else:
            next_ = self.next_

        options: list[str] | None | Unset
        if isinstance(self.options, Unset):
            options = UNSET
        elif isinstance(self.options, list):
            options = self.options

        else:
            options = self.options

        orders: dict[str, Any] | None | Unset
        if isinstance(self.orders, Unset):
            orders = UNSET
        elif isinstance(self.orders, EvaluateRequestOrdersType0):
            orders = self.orders.to_dict()
        else:
            orders = self.orders

        p_active: list[float] | None | Unset
        if isinstance(self.p_active, Unset):
            p_active = UNSET
        elif isinstance(self.p_active, list):
            p_active = self.p_active

        else:
            p_active = self.p_active

        preferences: dict[str, Any] | None | Unset
        if isinstance(self.preferences, Unset):
            preferences = UNSET
        elif isinstance(self.preferences, Preferences):
            preferences = self.preferences.to_dict()
        else:
            preferences = self.preferences

        relations: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.relations, Unset):
            relations = []
            for relations_item_data in self.relations:
                relations_item = relations_item_data.to_dict()
                relations.append(relations_item)

        robustness: bool | None | Unset
        if isinstance(self.robustness, Unset):
            robustness = UNSET
        else:
            robustness = self.robustness

        samples: int | None | Unset
        if isinstance(self.samples, Unset):
            samples = UNSET
        else:
            samples = self.samples

        seed: int | None | Unset
        if isinstance(self.seed, Unset):
            seed = UNSET
        else:
            seed = self.seed

        semantics: None | str | Unset
        if isinstance(self.semantics, Unset):
            semantics = UNSET
        elif isinstance(self.semantics, SemanticsKind):
            semantics = self.semantics.value
        else:
            semantics = self.semantics

        solver: dict[str, Any] | None | Unset
        if isinstance(self.solver, Unset):
            solver = UNSET
        elif isinstance(self.solver, SolverSettings):
            solver = self.solver.to_dict()
        else:
            solver = self.solver

        target_std_error: float | None | Unset
        if isinstance(self.target_std_error, Unset):
            target_std_error = UNSET
        else:
            target_std_error = self.target_std_error

        tie_policy: None | str | Unset
        if isinstance(self.tie_policy, Unset):
            tie_policy = UNSET
        else:
            tie_policy = self.tie_policy

        topics: list[str] | None | Unset
        if isinstance(self.topics, Unset):
            topics = UNSET
        elif isinstance(self.topics, list):
            topics = self.topics

        else:
            topics = self.topics

        unknown: list[str] | None | Unset
        if isinstance(self.unknown, Unset):
            unknown = UNSET
        elif isinstance(self.unknown, list):
            unknown = self.unknown

        else:
            unknown = self.unknown

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "arguments": arguments,
            }
        )
        if counterfactuals is not UNSET:
            field_dict["counterfactuals"] = counterfactuals
        if explain is not UNSET:
            field_dict["explain"] = explain
        if extraction is not UNSET:
            field_dict["extraction"] = extraction
        if next_ is not UNSET:
            field_dict["next"] = next_
        if options is not UNSET:
            field_dict["options"] = options
        if orders is not UNSET:
            field_dict["orders"] = orders
        if p_active is not UNSET:
            field_dict["p_active"] = p_active
        if preferences is not UNSET:
            field_dict["preferences"] = preferences
        if relations is not UNSET:
            field_dict["relations"] = relations
        if robustness is not UNSET:
            field_dict["robustness"] = robustness
        if samples is not UNSET:
            field_dict["samples"] = samples
        if seed is not UNSET:
            field_dict["seed"] = seed
        if semantics is not UNSET:
            field_dict["semantics"] = semantics
        if solver is not UNSET:
            field_dict["solver"] = solver
        if target_std_error is not UNSET:
            field_dict["target_std_error"] = target_std_error
        if tie_policy is not UNSET:
            field_dict["tie_policy"] = tie_policy
        if topics is not UNSET:
            field_dict["topics"] = topics
        if unknown is not UNSET:
            field_dict["unknown"] = unknown

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.argument_dto import ArgumentDto  # noqa: PLC0415
        from ..models.evaluate_request_orders_type_0 import EvaluateRequestOrdersType0  # noqa: PLC0415
        from ..models.preferences import Preferences  # noqa: PLC0415
        from ..models.relation_dto import RelationDto  # noqa: PLC0415
        from ..models.solver_settings import SolverSettings  # noqa: PLC0415

        d = dict(src_dict)
        arguments = []
        _arguments = d.pop("arguments")
        for arguments_item_data in _arguments:
            arguments_item = ArgumentDto.from_dict(arguments_item_data)

            arguments.append(arguments_item)

        def _parse_counterfactuals(data: object) -> bool | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(bool | None | Unset, data)

        counterfactuals = _parse_counterfactuals(d.pop("counterfactuals", UNSET))

        def _parse_explain(data: object) -> bool | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(bool | None | Unset, data)

        explain = _parse_explain(d.pop("explain", UNSET))

        def _parse_extraction(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        extraction = _parse_extraction(d.pop("extraction", UNSET))

        def _parse_next_(data: object) -> bool | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(bool | None | Unset, data)

        next_ = _parse_next_(d.pop("next", UNSET))

        def _parse_options(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                options_type_0 = cast(list[str], data)

                return options_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        options = _parse_options(d.pop("options", UNSET))

        def _parse_orders(data: object) -> EvaluateRequestOrdersType0 | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                orders_type_0 = EvaluateRequestOrdersType0.from_dict(data)

                return orders_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(EvaluateRequestOrdersType0 | None | Unset, data)

        orders = _parse_orders(d.pop("orders", UNSET))

        def _parse_p_active(data: object) -> list[float] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                p_active_type_0 = cast(list[float], data)

                return p_active_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[float] | None | Unset, data)

        p_active = _parse_p_active(d.pop("p_active", UNSET))

        def _parse_preferences(data: object) -> None | Preferences | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                preferences_type_0 = Preferences.from_dict(data)

                return preferences_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | Preferences | Unset, data)

        preferences = _parse_preferences(d.pop("preferences", UNSET))

        _relations = d.pop("relations", UNSET)
        relations: list[RelationDto] | Unset = UNSET
        if _relations is not UNSET:
            relations = []
            for relations_item_data in _relations:
                relations_item = RelationDto.from_dict(relations_item_data)

                relations.append(relations_item)

        def _parse_robustness(data: object) -> bool | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(bool | None | Unset, data)

        robustness = _parse_robustness(d.pop("robustness", UNSET))

        def _parse_samples(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        samples = _parse_samples(d.pop("samples", UNSET))

        def _parse_seed(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        seed = _parse_seed(d.pop("seed", UNSET))

        def _parse_semantics(data: object) -> None | SemanticsKind | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                semantics_type_0 = SemanticsKind(data)

                return semantics_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | SemanticsKind | Unset, data)

        semantics = _parse_semantics(d.pop("semantics", UNSET))

        def _parse_solver(data: object) -> None | SolverSettings | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                solver_type_0 = SolverSettings.from_dict(data)

                return solver_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | SolverSettings | Unset, data)

        solver = _parse_solver(d.pop("solver", UNSET))

        def _parse_target_std_error(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        target_std_error = _parse_target_std_error(d.pop("target_std_error", UNSET))

        def _parse_tie_policy(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        tie_policy = _parse_tie_policy(d.pop("tie_policy", UNSET))

        def _parse_topics(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                topics_type_0 = cast(list[str], data)

                return topics_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        topics = _parse_topics(d.pop("topics", UNSET))

        def _parse_unknown(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                unknown_type_0 = cast(list[str], data)

                return unknown_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        unknown = _parse_unknown(d.pop("unknown", UNSET))

        evaluate_request = cls(
            arguments=arguments,
            counterfactuals=counterfactuals,
            explain=explain,
            extraction=extraction,
            next_=next_,
            options=options,
            orders=orders,
            p_active=p_active,
            preferences=preferences,
            relations=relations,
            robustness=robustness,
            samples=samples,
            seed=seed,
            semantics=semantics,
            solver=solver,
            target_std_error=target_std_error,
            tie_policy=tie_policy,
            topics=topics,
            unknown=unknown,
        )

        return evaluate_request
