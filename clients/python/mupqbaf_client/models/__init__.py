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
from .case_file import CaseFile
from .case_file_base_scores_type_0 import CaseFileBaseScoresType0
from .case_report_view import CaseReportView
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
from .coverage_view import CoverageView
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
from .expect_file import ExpectFile
from .explanation import Explanation
from .feature_spec import FeatureSpec
from .feature_view import FeatureView
from .framework_list import FrameworkList
from .framework_spec import FrameworkSpec
from .framework_view import FrameworkView
from .id_changes_view import IdChangesView
from .impact_request import ImpactRequest
from .impact_view import ImpactView
from .influential_file import InfluentialFile
from .interaction_change import InteractionChange
from .interaction_change_base_scores import InteractionChangeBaseScores
from .interaction_event_list import InteractionEventList
from .interaction_event_view import InteractionEventView
from .interaction_event_view_sessions import InteractionEventViewSessions
from .interaction_list import InteractionList
from .interaction_migration_view import InteractionMigrationView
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
from .migrate_batch_request import MigrateBatchRequest
from .migrate_interaction_request import MigrateInteractionRequest
from .migrate_interaction_request_revisions import MigrateInteractionRequestRevisions
from .migrate_request import MigrateRequest
from .migrated_session import MigratedSession
from .migration_batch_view import MigrationBatchView
from .migration_event_view import MigrationEventView
from .migration_view import MigrationView
from .next_view import NextView
from .observation_view import ObservationView
from .observed_view import ObservedView
from .openapi_response_200 import OpenapiResponse200
from .outcome_view import OutcomeView
from .pair_order import PairOrder
from .past_decision_view import PastDecisionView
from .past_decision_view_strengths import PastDecisionViewStrengths
from .pattern_change_view import PatternChangeView
from .pattern_impact_view import PatternImpactView
from .pattern_outcome_view import PatternOutcomeView
from .preferences import Preferences
from .preferences_additional_property import PreferencesAdditionalProperty
from .problem import Problem
from .problem_limit import ProblemLimit
from .refused_migration import RefusedMigration
from .relation_attribution import RelationAttribution
from .relation_attribution_contributions import RelationAttributionContributions
from .relation_attribution_std_error import RelationAttributionStdError
from .relation_dto import RelationDto
from .relation_ends import RelationEnds
from .relation_file import RelationFile
from .revision_changes import RevisionChanges
from .revision_changes_base_scores import RevisionChangesBaseScores
from .revision_list import RevisionList
from .revision_view import RevisionView
from .score_change import ScoreChange
from .semantics_kind import SemanticsKind
from .session_decision import SessionDecision
from .session_impact_view import SessionImpactView
from .session_impact_view_labels import SessionImpactViewLabels
from .session_list import SessionList
from .session_summary import SessionSummary
from .session_summary_labels import SessionSummaryLabels
from .session_view import SessionView
from .session_view_base_scores import SessionViewBaseScores
from .session_view_labels import SessionViewLabels
from .sign import Sign
from .solver_settings import SolverSettings
from .stream_event import StreamEvent
from .suite_report_view import SuiteReportView
from .sweep_point import SweepPoint
from .sweep_request import SweepRequest
from .sweep_response import SweepResponse
from .transition_view import TransitionView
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
    "CaseFile",
    "CaseFileBaseScoresType0",
    "CaseReportView",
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
    "CoverageView",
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
    "ExpectFile",
    "Explanation",
    "FeatureSpec",
    "FeatureView",
    "FrameworkList",
    "FrameworkSpec",
    "FrameworkView",
    "IdChangesView",
    "ImpactRequest",
    "ImpactView",
    "InfluentialFile",
    "InteractionChange",
    "InteractionChangeBaseScores",
    "InteractionEventList",
    "InteractionEventView",
    "InteractionEventViewSessions",
    "InteractionList",
    "InteractionMigrationView",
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
    "MigrateBatchRequest",
    "MigratedSession",
    "MigrateInteractionRequest",
    "MigrateInteractionRequestRevisions",
    "MigrateRequest",
    "MigrationBatchView",
    "MigrationEventView",
    "MigrationView",
    "NextView",
    "ObservationView",
    "ObservedView",
    "OpenapiResponse200",
    "OutcomeView",
    "PairOrder",
    "PastDecisionView",
    "PastDecisionViewStrengths",
    "PatternChangeView",
    "PatternImpactView",
    "PatternOutcomeView",
    "Preferences",
    "PreferencesAdditionalProperty",
    "Problem",
    "ProblemLimit",
    "RefusedMigration",
    "RelationAttribution",
    "RelationAttributionContributions",
    "RelationAttributionStdError",
    "RelationDto",
    "RelationEnds",
    "RelationFile",
    "RevisionChanges",
    "RevisionChangesBaseScores",
    "RevisionList",
    "RevisionView",
    "ScoreChange",
    "SemanticsKind",
    "SessionDecision",
    "SessionImpactView",
    "SessionImpactViewLabels",
    "SessionList",
    "SessionSummary",
    "SessionSummaryLabels",
    "SessionView",
    "SessionViewBaseScores",
    "SessionViewLabels",
    "Sign",
    "SolverSettings",
    "StreamEvent",
    "SuiteReportView",
    "SweepPoint",
    "SweepRequest",
    "SweepResponse",
    "TransitionView",
    "UserDto",
    "WardErasure",
    "WardEvent",
    "WhatIfView",
)
