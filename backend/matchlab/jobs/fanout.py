"""Fan-out of independent pieces: in-process by default, on a Dask cluster when an address is set."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TypeVar

T = TypeVar("T")
R = TypeVar("R")


def fan_out(fn: Callable[[T], R], items: Sequence[T], *, address: str = "",
            on_done: Callable[[int], None] | None = None) -> list[R]:
    """``[fn(x) for x in items]``, in order. With ``address`` the pieces run on that Dask
    scheduler (``fn`` and the items must be picklable); ``on_done(n)`` is called as pieces finish,
    which is where a job's cancellation check happens."""
    if not address:
        out = []
        for i, item in enumerate(items):
            out.append(fn(item))
            if on_done:
                on_done(i + 1)
        return out
    from distributed import Client, as_completed

    with Client(address) as client:
        futures = client.map(fn, list(items), pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        results: list = [None] * len(futures)
        try:
            for n, fut in enumerate(as_completed(futures), start=1):
                results[index[fut.key]] = fut.result()
                if on_done:
                    on_done(n)
        except BaseException:
            client.cancel(futures)
            raise
        return results
