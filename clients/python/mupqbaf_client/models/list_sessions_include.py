from enum import StrEnum


class ListSessionsInclude(StrEnum):
    SUMMARY = "summary"

    def __str__(self) -> str:
        return str(self.value)
