"""Jobs: analysis runs and simulated games off the request path.

A job is a row in the app database (:class:`matchlab.store.models.JobRow`) plus a message on a
huey queue. Workers (``matchlab worker``, or the pool ``matchlab serve`` starts) execute it with
a :class:`~matchlab.jobs.context.JobContext` that reports progress, honours cancellation and
time limits, and fans pieces out over Dask when ``MATCHLAB_DASK_ADDRESS`` is set. Results are
written in the same transaction that marks the job succeeded, so a worker killed mid-job leaves
nothing half-written and the job is retried.

Every job has a bounded cost (issue 27). Adding a job kind means one registry entry::

    def _cost(p: MyParams, session, settings) -> Cost:
        frames = ...  # from p (and the store, through session)
        if frames > settings.max_frames:
            raise ParamRefused("minutes", "... at most N minutes")   # a 422 naming the parameter
        return Cost(BASE_MEMORY_BYTES + 8_192 * frames,   # peak address space, bytes
                    2e-3 * frames,                        # seconds of one core here
                    ("minutes", "games"),                 # what it grows with (a refusal names the first)
                    f"{n} matches of {p.minutes:g} minutes")  # how much work, in words

    register(JobKind(name="my-kind", params=MyParams, run=_run, cost=_cost, time_limit_s=6 * 3600))

``submit`` refuses an estimate over ``MATCHLAB_JOB_MEMORY_BYTES`` or ``MATCHLAB_JOB_MAX_SECONDS``
(a 422 with the estimate and the setting), the job's time limit is ``4 x seconds + 60`` (at most
``time_limit_s``), and its worker runs it under an address-space limit of
``MATCHLAB_JOB_MEMORY_BYTES``. Measure the coefficients (``benchmarks/job_caps.py`` prints each
kind's estimate beside its peak RSS) and say where they come from in a comment.
"""
