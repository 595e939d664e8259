from enum import StrEnum


class DeactivateCounterfactualKind(StrEnum):
    DEACTIVATE = "deactivate"

    def __str__(self) -> str:
        return str(self.value)
