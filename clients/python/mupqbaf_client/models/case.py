from enum import StrEnum


class Case(StrEnum):
    C_1 = "C.1"
    C_2 = "C.2"
    C_3 = "C.3"
    NC_1 = "NC.1"
    NC_2 = "NC.2"
    NC_3 = "NC.3"
    UNCLASSIFIED = "unclassified"

    def __str__(self) -> str:
        return str(self.value)
