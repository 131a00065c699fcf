"""Operator names of the formula tree, shared by :mod:`.formula` and :mod:`.printer`.

Kept as short strings so that they read well in reprs (``Formula.op``).
"""

TRUE_OP, FALSE_OP, AP = "true", "false", "ap"
NOT, X_OP, F_OP, G_OP = "!", "X", "F", "G"
AND, OR, XOR, IMPLIES, EQUIV = "&", "|", "xor", "->", "<->"
U_OP, R_OP, W_OP, M_OP = "U", "R", "W", "M"
# past time (NuSMV's names): yesterday, weak yesterday, once, historically, since, triggered
Y_OP, Z_OP, O_OP, H_OP, S_OP, T_OP = "Y", "Z", "O", "H", "S", "T"

UNARY_OPS = frozenset({NOT, X_OP, F_OP, G_OP, Y_OP, Z_OP, O_OP, H_OP})
NARY_OPS = frozenset({AND, OR})
BINARY_OPS = frozenset({XOR, IMPLIES, EQUIV, U_OP, R_OP, W_OP, M_OP, S_OP, T_OP})
TEMPORAL_BINARY_OPS = frozenset({U_OP, R_OP, W_OP, M_OP})
PAST_OPS = frozenset({Y_OP, Z_OP, O_OP, H_OP, S_OP, T_OP})
FUTURE_OPS = frozenset({X_OP, F_OP, G_OP, U_OP, R_OP, W_OP, M_OP})
