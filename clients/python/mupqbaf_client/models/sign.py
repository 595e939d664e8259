from enum import StrEnum


class Sign(StrEnum):
    MINUS = "-"
    PLUS = "+"
    ZERO = "0"

    def __str__(self) -> str:
        return str(self.value)
