from enum import StrEnum


class CounterfactualType0Kind(StrEnum):
    BASE_SCORE = "base_score"

    def __str__(self) -> str:
        return str(self.value)
