"""Layer 3, constructions on formulas and automata, one per module: the
tableau, reductions, degeneralisation, products, the subset construction,
Moore minimisation, the weak DBA, the LDBA, the LTLf DFA, the LTL3 monitor,
the translation pipeline and its front door :func:`translate`, the
Manna-Pnueli hierarchy and the reach-avoid decomposition."""
