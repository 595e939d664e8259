from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define

from ..models.semantics_kind import SemanticsKind
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.argument_dto import ArgumentDto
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
        options (list[str] | None | Unset): Ids of option arguments: when given, the QBAF must be a MUP-QBAF and a
            decision is made.
        preferences (None | Preferences | Unset):
        relations (list[RelationDto] | Unset): At most `--max-evaluate-relations` (default 50000).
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
    """

    arguments: list[ArgumentDto]
    counterfactuals: bool | None | Unset = UNSET
    explain: bool | None | Unset = UNSET
    options: list[str] | None | Unset = UNSET
    preferences: None | Preferences | Unset = UNSET
    relations: list[RelationDto] | Unset = UNSET
    samples: int | None | Unset = UNSET
    seed: int | None | Unset = UNSET
    semantics: None | SemanticsKind | Unset = UNSET
    solver: None | SolverSettings | Unset = UNSET
    target_std_error: float | None | Unset = UNSET
    tie_policy: None | str | Unset = UNSET
    topics: list[str] | None | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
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

        options: list[str] | None | Unset
        if isinstance(self.options, Unset):
            options = UNSET
        elif isinstance(self.options, list):
            options = self.options

        else:
            options = self.options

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
        if options is not UNSET:
            field_dict["options"] = options
        if preferences is not UNSET:
            field_dict["preferences"] = preferences
        if relations is not UNSET:
            field_dict["relations"] = relations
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

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.argument_dto import ArgumentDto  # noqa: PLC0415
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

        evaluate_request = cls(
            arguments=arguments,
            counterfactuals=counterfactuals,
            explain=explain,
            options=options,
            preferences=preferences,
            relations=relations,
            samples=samples,
            seed=seed,
            semantics=semantics,
            solver=solver,
            target_std_error=target_std_error,
            tie_policy=tie_policy,
            topics=topics,
        )

        return evaluate_request
