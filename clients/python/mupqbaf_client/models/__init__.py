"""Contains all the data models used in inputs/outputs"""

from .activation import Activation
from .argument_dto import ArgumentDto
from .case import Case
from .change_set import ChangeSet
from .change_set_base_scores_type_0 import ChangeSetBaseScoresType0
from .change_set_preferences_type_0 import ChangeSetPreferencesType0
from .change_set_preferences_type_0_additional_property import ChangeSetPreferencesType0AdditionalProperty
from .combinations_request import CombinationsRequest
from .combinations_response import CombinationsResponse
from .combinations_response_conditions import CombinationsResponseConditions
from .combinations_response_outcomes import CombinationsResponseOutcomes
from .combinations_response_percent import CombinationsResponsePercent
from .condition_statistics import ConditionStatistics
from .condition_statistics_outcomes import ConditionStatisticsOutcomes
from .condition_statistics_percent import ConditionStatisticsPercent
from .counterfactual_type_0 import CounterfactualType0
from .counterfactual_type_0_kind import CounterfactualType0Kind
from .counterfactual_type_1 import CounterfactualType1
from .counterfactual_type_1_kind import CounterfactualType1Kind
from .create_session import CreateSession
from .create_session_base_scores_type_0 import CreateSessionBaseScoresType0
from .create_session_preferences_type_0 import CreateSessionPreferencesType0
from .create_session_preferences_type_0_additional_property import CreateSessionPreferencesType0AdditionalProperty
from .decision import Decision
from .decision_status import DecisionStatus
from .decision_strengths import DecisionStrengths
from .decision_view import DecisionView
from .decision_view_strengths import DecisionViewStrengths
from .difference import Difference
from .evaluate_request import EvaluateRequest
from .evaluate_request_preferences_type_0 import EvaluateRequestPreferencesType0
from .evaluate_request_preferences_type_0_additional_property import EvaluateRequestPreferencesType0AdditionalProperty
from .evaluate_response import EvaluateResponse
from .evaluate_response_strengths import EvaluateResponseStrengths
from .event_list import EventList
from .event_view import EventView
from .explanation import Explanation
from .framework_list import FrameworkList
from .framework_spec import FrameworkSpec
from .framework_view import FrameworkView
from .method import Method
from .openapi_response_200 import OpenapiResponse200
from .problem import Problem
from .relation_attribution import RelationAttribution
from .relation_attribution_contributions import RelationAttributionContributions
from .relation_attribution_std_error_type_0 import RelationAttributionStdErrorType0
from .relation_dto import RelationDto
from .semantics_kind import SemanticsKind
from .session_decision import SessionDecision
from .session_list import SessionList
from .session_summary import SessionSummary
from .session_view import SessionView
from .session_view_base_scores import SessionViewBaseScores
from .session_view_preferences import SessionViewPreferences
from .session_view_preferences_additional_property import SessionViewPreferencesAdditionalProperty
from .sign import Sign
from .solver_settings import SolverSettings
from .sweep_point import SweepPoint
from .sweep_request import SweepRequest
from .sweep_response import SweepResponse
from .user_dto import UserDto
from .warning import Warning_

__all__ = (
    "Activation",
    "ArgumentDto",
    "Case",
    "ChangeSet",
    "ChangeSetBaseScoresType0",
    "ChangeSetPreferencesType0",
    "ChangeSetPreferencesType0AdditionalProperty",
    "CombinationsRequest",
    "CombinationsResponse",
    "CombinationsResponseConditions",
    "CombinationsResponseOutcomes",
    "CombinationsResponsePercent",
    "ConditionStatistics",
    "ConditionStatisticsOutcomes",
    "ConditionStatisticsPercent",
    "CounterfactualType0",
    "CounterfactualType0Kind",
    "CounterfactualType1",
    "CounterfactualType1Kind",
    "CreateSession",
    "CreateSessionBaseScoresType0",
    "CreateSessionPreferencesType0",
    "CreateSessionPreferencesType0AdditionalProperty",
    "Decision",
    "DecisionStatus",
    "DecisionStrengths",
    "DecisionView",
    "DecisionViewStrengths",
    "Difference",
    "EvaluateRequest",
    "EvaluateRequestPreferencesType0",
    "EvaluateRequestPreferencesType0AdditionalProperty",
    "EvaluateResponse",
    "EvaluateResponseStrengths",
    "EventList",
    "EventView",
    "Explanation",
    "FrameworkList",
    "FrameworkSpec",
    "FrameworkView",
    "Method",
    "OpenapiResponse200",
    "Problem",
    "RelationAttribution",
    "RelationAttributionContributions",
    "RelationAttributionStdErrorType0",
    "RelationDto",
    "SemanticsKind",
    "SessionDecision",
    "SessionList",
    "SessionSummary",
    "SessionView",
    "SessionViewBaseScores",
    "SessionViewPreferences",
    "SessionViewPreferencesAdditionalProperty",
    "Sign",
    "SolverSettings",
    "SweepPoint",
    "SweepRequest",
    "SweepResponse",
    "UserDto",
    "Warning_",
)
