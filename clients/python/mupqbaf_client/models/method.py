from enum import StrEnum


class Method(StrEnum):
    EXACT = "exact"
    SAMPLED = "sampled"

    def __str__(self) -> str:
        return str(self.value)
