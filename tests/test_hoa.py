"""ltlmon.io.hoa: writing HOA v1."""

from ltlmon import translate


def test_hoa_header_and_body():
    hoa = translate("G(a -> F b)").to_hoa()
    lines = hoa.splitlines()
    assert lines[0] == "HOA: v1"
    assert 'name: "G(a -> F b)"' in lines
    assert "States: 2" in lines and "Start: 0" in lines
    assert 'AP: 2 "a" "b"' in lines
    assert "acc-name: Buchi" in lines and "Acceptance: 1 Inf(0)" in lines
    props = next(line for line in lines if line.startswith("properties:"))
    assert "state-acc" in props and "explicit-labels" in props
    assert lines[-1] == "--END--" and "--BODY--" in lines
    assert sum(1 for line in lines if line.startswith("State:")) == 2


def test_hoa_generalised_and_trivial_acceptance():
    gen = translate("GF a & GF b", "tgba").to_hoa()
    assert "acc-name: generalized-Buchi 2" in gen and "Acceptance: 2 Inf(0)&Inf(1)" in gen
    assert "trans-acc" in gen and "{0 1}" in gen
    triv = translate("G a", "tgba").to_hoa()
    assert "acc-name: all" in triv and "Acceptance: 0 t" in triv
    assert "deterministic" in triv


def test_hoa_quotes_atom_names():
    hoa = translate('G("lane \\"left\\"" -> F ok)').to_hoa()
    assert 'AP: 2 "lane \\"left\\"" "ok"' in hoa
