from enum import StrEnum


class Activation(StrEnum):
    ANY_SUPPORTER = "any_supporter"
    EXPLICIT = "explicit"

    def __str__(self) -> str:
        return str(self.value)
