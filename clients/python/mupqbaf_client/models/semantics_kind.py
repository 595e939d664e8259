from enum import StrEnum


class SemanticsKind(StrEnum):
    DF_QUAD = "df_quad"
    EULER_BASED = "euler_based"
    EULER_BASED_TOP = "euler_based_top"
    MLP_BASED = "mlp_based"
    QUADRATIC_ENERGY = "quadratic_energy"
    SQUARED_DF_QUAD = "squared_df_quad"

    def __str__(self) -> str:
        return str(self.value)
