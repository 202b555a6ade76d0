"""Jobs: analysis runs and simulated games off the request path.

A job is a row in the app database (:class:`matchlab.store.models.JobRow`) plus a message on a
huey queue. Workers (``matchlab worker``, or the pool ``matchlab serve`` starts) execute it with
a :class:`~matchlab.jobs.context.JobContext` that reports progress, honours cancellation and
time limits, and fans pieces out over Dask when ``MATCHLAB_DASK_ADDRESS`` is set. Results are
written in the same transaction that marks the job succeeded, so a worker killed mid-job leaves
nothing half-written and the job is retried.
"""
