"""Contains all the data models used in inputs/outputs"""

from .activation import Activation
from .argument_attribution import ArgumentAttribution
from .argument_attribution_removal import ArgumentAttributionRemoval
from .argument_attribution_shapley import ArgumentAttributionShapley
from .argument_attribution_std_error import ArgumentAttributionStdError
from .argument_attributions import ArgumentAttributions
from .argument_attributions_baseline import ArgumentAttributionsBaseline
from .argument_dto import ArgumentDto
from .base_score_counterfactual import BaseScoreCounterfactual
from .base_score_counterfactual_kind import BaseScoreCounterfactualKind
from .case import Case
from .change_explanation_view import ChangeExplanationView
from .change_request import ChangeRequest
from .change_search import ChangeSearch
from .change_set import ChangeSet
from .change_set_base_scores import ChangeSetBaseScores
from .change_set_labels import ChangeSetLabels
from .change_set_orders import ChangeSetOrders
from .combinations_request import CombinationsRequest
from .combinations_response import CombinationsResponse
from .combinations_response_conditions import CombinationsResponseConditions
from .combinations_response_outcomes import CombinationsResponseOutcomes
from .combinations_response_percent import CombinationsResponsePercent
from .condition_statistics import ConditionStatistics
from .condition_statistics_outcomes import ConditionStatisticsOutcomes
from .condition_statistics_percent import ConditionStatisticsPercent
from .create_interaction import CreateInteraction
from .create_interaction_base_scores import CreateInteractionBaseScores
from .create_interaction_features import CreateInteractionFeatures
from .create_interaction_labels import CreateInteractionLabels
from .create_session import CreateSession
from .create_session_base_scores import CreateSessionBaseScores
from .create_session_labels import CreateSessionLabels
from .create_session_orders import CreateSessionOrders
from .deactivate_counterfactual import DeactivateCounterfactual
from .deactivate_counterfactual_kind import DeactivateCounterfactualKind
from .decision import Decision
from .decision_status import DecisionStatus
from .decision_strengths import DecisionStrengths
from .decision_view import DecisionView
from .decision_view_strengths import DecisionViewStrengths
from .decision_warning import DecisionWarning
from .difference import Difference
from .erasure_list import ErasureList
from .erasure_view import ErasureView
from .evaluate_request import EvaluateRequest
from .evaluate_request_orders_type_0 import EvaluateRequestOrdersType0
from .evaluate_response import EvaluateResponse
from .evaluate_response_strengths import EvaluateResponseStrengths
from .event_list import EventList
from .event_view import EventView
from .explanation import Explanation
from .feature_spec import FeatureSpec
from .feature_view import FeatureView
from .framework_list import FrameworkList
from .framework_spec import FrameworkSpec
from .framework_view import FrameworkView
from .interaction_change import InteractionChange
from .interaction_change_base_scores import InteractionChangeBaseScores
from .interaction_event_list import InteractionEventList
from .interaction_event_view import InteractionEventView
from .interaction_event_view_sessions import InteractionEventViewSessions
from .interaction_list import InteractionList
from .interaction_stream_event import InteractionStreamEvent
from .interaction_summary import InteractionSummary
from .interaction_summary_features import InteractionSummaryFeatures
from .interaction_summary_labels import InteractionSummaryLabels
from .interaction_view import InteractionView
from .interaction_view_decisions import InteractionViewDecisions
from .interaction_view_features import InteractionViewFeatures
from .interaction_view_labels import InteractionViewLabels
from .list_sessions_include import ListSessionsInclude
from .list_sessions_order import ListSessionsOrder
from .margin_view import MarginView
from .margin_view_perturbation import MarginViewPerturbation
from .method import Method
from .next_view import NextView
from .observation_view import ObservationView
from .openapi_response_200 import OpenapiResponse200
from .outcome_view import OutcomeView
from .pair_order import PairOrder
from .past_decision_view import PastDecisionView
from .past_decision_view_strengths import PastDecisionViewStrengths
from .preferences import Preferences
from .preferences_additional_property import PreferencesAdditionalProperty
from .problem import Problem
from .problem_limit import ProblemLimit
from .relation_attribution import RelationAttribution
from .relation_attribution_contributions import RelationAttributionContributions
from .relation_attribution_std_error import RelationAttributionStdError
from .relation_dto import RelationDto
from .semantics_kind import SemanticsKind
from .session_decision import SessionDecision
from .session_list import SessionList
from .session_summary import SessionSummary
from .session_summary_labels import SessionSummaryLabels
from .session_view import SessionView
from .session_view_base_scores import SessionViewBaseScores
from .session_view_labels import SessionViewLabels
from .sign import Sign
from .solver_settings import SolverSettings
from .stream_event import StreamEvent
from .sweep_point import SweepPoint
from .sweep_request import SweepRequest
from .sweep_response import SweepResponse
from .user_dto import UserDto
from .ward_erasure import WardErasure
from .ward_event import WardEvent
from .what_if_view import WhatIfView

__all__ = (
    "Activation",
    "ArgumentAttribution",
    "ArgumentAttributionRemoval",
    "ArgumentAttributions",
    "ArgumentAttributionsBaseline",
    "ArgumentAttributionShapley",
    "ArgumentAttributionStdError",
    "ArgumentDto",
    "BaseScoreCounterfactual",
    "BaseScoreCounterfactualKind",
    "Case",
    "ChangeExplanationView",
    "ChangeRequest",
    "ChangeSearch",
    "ChangeSet",
    "ChangeSetBaseScores",
    "ChangeSetLabels",
    "ChangeSetOrders",
    "CombinationsRequest",
    "CombinationsResponse",
    "CombinationsResponseConditions",
    "CombinationsResponseOutcomes",
    "CombinationsResponsePercent",
    "ConditionStatistics",
    "ConditionStatisticsOutcomes",
    "ConditionStatisticsPercent",
    "CreateInteraction",
    "CreateInteractionBaseScores",
    "CreateInteractionFeatures",
    "CreateInteractionLabels",
    "CreateSession",
    "CreateSessionBaseScores",
    "CreateSessionLabels",
    "CreateSessionOrders",
    "DeactivateCounterfactual",
    "DeactivateCounterfactualKind",
    "Decision",
    "DecisionStatus",
    "DecisionStrengths",
    "DecisionView",
    "DecisionViewStrengths",
    "DecisionWarning",
    "Difference",
    "ErasureList",
    "ErasureView",
    "EvaluateRequest",
    "EvaluateRequestOrdersType0",
    "EvaluateResponse",
    "EvaluateResponseStrengths",
    "EventList",
    "EventView",
    "Explanation",
    "FeatureSpec",
    "FeatureView",
    "FrameworkList",
    "FrameworkSpec",
    "FrameworkView",
    "InteractionChange",
    "InteractionChangeBaseScores",
    "InteractionEventList",
    "InteractionEventView",
    "InteractionEventViewSessions",
    "InteractionList",
    "InteractionStreamEvent",
    "InteractionSummary",
    "InteractionSummaryFeatures",
    "InteractionSummaryLabels",
    "InteractionView",
    "InteractionViewDecisions",
    "InteractionViewFeatures",
    "InteractionViewLabels",
    "ListSessionsInclude",
    "ListSessionsOrder",
    "MarginView",
    "MarginViewPerturbation",
    "Method",
    "NextView",
    "ObservationView",
    "OpenapiResponse200",
    "OutcomeView",
    "PairOrder",
    "PastDecisionView",
    "PastDecisionViewStrengths",
    "Preferences",
    "PreferencesAdditionalProperty",
    "Problem",
    "ProblemLimit",
    "RelationAttribution",
    "RelationAttributionContributions",
    "RelationAttributionStdError",
    "RelationDto",
    "SemanticsKind",
    "SessionDecision",
    "SessionList",
    "SessionSummary",
    "SessionSummaryLabels",
    "SessionView",
    "SessionViewBaseScores",
    "SessionViewLabels",
    "Sign",
    "SolverSettings",
    "StreamEvent",
    "SweepPoint",
    "SweepRequest",
    "SweepResponse",
    "UserDto",
    "WardErasure",
    "WardEvent",
    "WhatIfView",
)
