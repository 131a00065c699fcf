"""Experiment sweeps: many training runs on one backend, with a run cache and a live progress line.

The modules, each with one job (the driver is :func:`ltlmon_rl.experiments.run_experiment`):

``job``       :class:`~ltlmon_rl.sweep.job.RunJob` (one run: its config, directory, budget) and
              :func:`~ltlmon_rl.sweep.job.run_job`, what a worker does with it (train, evaluate,
              write ``eval.json``, logging to the run's ``train.log``, state in its status file);
              ``python -m ltlmon_rl.sweep`` runs one job read from stdin (the local backend's worker)
``keys``      run keys (configuration, spec contents, settings, code version) and the code version
``cache``     reuse of a finished run with the same key from any experiment under the results root
``backends``  where jobs run: ``LocalBackend`` (a process per run on this machine) and
              ``RayBackend`` (a Ray task per run, on an in-process Ray or a cluster)
``progress``  the live line: runs done/running/queued, steps/s, time left
``runner``    a sweep: check and prepare every run directory, reuse cached runs, hand the rest
              to a backend, report each outcome as it comes

Nothing here imports Ray at module level: it is an optional extra (``ltlmon[cluster]``).
"""
