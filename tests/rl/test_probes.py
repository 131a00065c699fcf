"""ltlmon_rl.experiments.probes: a probe's records are reused only for the same model and settings."""

from ltlmon_rl.experiments.probes import cached_probe


def _run(tmp_path, model=b"weights"):
    run = tmp_path / "run"
    run.mkdir(exist_ok=True)
    (run / "model.zip").write_bytes(model)
    return run


def test_records_are_played_once_and_reused_for_the_same_model_and_settings(tmp_path):
    run = _run(tmp_path)
    plays = []

    def play():
        plays.append(1)
        return {"shielded": [{"reward": float(len(plays)), "violated": {"r": False}}]}

    first = cached_probe(run, "shield", {"episodes": 1}, play)
    again = cached_probe(run, "shield", {"episodes": 1}, play)
    assert first == again == {"shielded": [{"reward": 1.0, "violated": {"r": False}}]}
    assert len(plays) == 1 and (run / "probe-shield.json").exists()
    assert cached_probe(run, "shield", {"episodes": 1}, play, fresh=True)["shielded"][0]["reward"] == 2.0


def test_a_changed_model_setting_or_damaged_file_is_played_again(tmp_path):
    run = _run(tmp_path)
    plays = []

    def play():
        plays.append(1)
        return {"hidden": [{"reward": float(len(plays))}]}

    cached_probe(run, "memory", {"episodes": 1}, play)
    assert cached_probe(run, "memory", {"episodes": 2}, play)["hidden"][0]["reward"] == 2.0
    _run(tmp_path, model=b"retrained")
    assert cached_probe(run, "memory", {"episodes": 2}, play)["hidden"][0]["reward"] == 3.0
    (run / "probe-memory.json").write_text("{not json")
    assert cached_probe(run, "memory", {"episodes": 2}, play)["hidden"][0]["reward"] == 4.0
    assert cached_probe(run, "memory", {"episodes": 2}, play)["hidden"][0]["reward"] == 4.0
