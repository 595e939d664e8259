from enum import StrEnum


class CounterfactualType1Kind(StrEnum):
    DEACTIVATE = "deactivate"

    def __str__(self) -> str:
        return str(self.value)
