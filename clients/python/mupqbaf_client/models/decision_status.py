from enum import StrEnum


class DecisionStatus(StrEnum):
    RESOLVED = "resolved"
    TIE = "tie"

    def __str__(self) -> str:
        return str(self.value)
