"""One run of one method on one environment, in its run directory.

:mod:`.config` (:class:`RunConfig`: the run schema, ``config.json``), :mod:`.algo_options`
(what ``--algo`` takes), :mod:`.build` (rules, envs, model), :mod:`.training` (:func:`train`),
:mod:`.checkpoints` (saves, resume), :mod:`.model_io` (loading without unpickling),
:mod:`.normalization` (VecNormalize statistics as JSON), :mod:`.progress_log` (``progress.csv``),
:mod:`.evaluation` (``eval.json``), :mod:`.provenance` (the commit a run came from),
and the run directory's plumbing: :mod:`.atomic` (atomic writes), :mod:`.run_lock`, :mod:`.paths`.
Import from the modules; nothing is imported here (the modules need stable-baselines3).
"""
