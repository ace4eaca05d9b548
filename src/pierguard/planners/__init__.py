"""Tree planners: strategies, the named recipes and the one-call :func:`plan`."""

from pierguard.planners.api import plan
from pierguard.planners.registry import ALL_PLANNERS, PLANNERS, VARIANTS, PlannerSpec
from pierguard.planners.result import Budget, Metrics, PlanResult, Status
from pierguard.planners.strategies import BiRRTStar, CostModel, RRTStar

__all__ = ["ALL_PLANNERS", "PLANNERS", "VARIANTS", "BiRRTStar", "Budget", "CostModel", "Metrics", "PlanResult", "PlannerSpec", "RRTStar", "Status", "plan"]
