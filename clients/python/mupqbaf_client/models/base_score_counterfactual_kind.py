from enum import StrEnum


class BaseScoreCounterfactualKind(StrEnum):
    BASE_SCORE = "base_score"

    def __str__(self) -> str:
        return str(self.value)
