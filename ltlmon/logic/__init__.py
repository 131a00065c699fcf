"""Layer 1, formulas: the formula type, parsing and printing (Spot's
syntax), negation normal form, simplification, syntactic classes, and the
reference semantics on lasso words and finite traces.  Needs nothing from
the layers above."""
