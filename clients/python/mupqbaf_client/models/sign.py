from enum import StrEnum


class Sign(StrEnum):
    VALUE_0 = "+"
    VALUE_1 = "-"
    VALUE_2 = "0"

    def __str__(self) -> str:
        return str(self.value)
