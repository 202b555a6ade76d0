"""A small thread-safe LRU of decompressed matches, shared by the API and the viewer (one per app)."""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable
from typing import Generic, TypeVar

V = TypeVar("V")


class LRU(Generic[V]):
    """``size`` values by key, least recently used dropped first. A value missing is loaded once
    however many threads ask for it at the same moment (the others wait for that load): twenty
    readers of one match decompress it once, not twenty times."""

    def __init__(self, size: int = 4):
        self.size = size
        self._items: OrderedDict[object, V] = OrderedDict()
        self._lock = threading.Lock()
        self._gates: dict[object, threading.Lock] = {}

    def _hit(self, key: object) -> tuple[bool, V | None]:
        if key in self._items:
            self._items.move_to_end(key)
            return True, self._items[key]
        return False, None

    def get(self, key: object, load: Callable[[], V]) -> V:
        with self._lock:
            found, value = self._hit(key)
            if found:
                return value  # type: ignore[return-value]
            gate = self._gates.setdefault(key, threading.Lock())
        with gate:
            with self._lock:
                found, value = self._hit(key)
            if found:
                return value  # type: ignore[return-value]
            try:
                value = load()
                self.put(key, value)
            finally:
                with self._lock:
                    self._gates.pop(key, None)
        return value

    def peek(self, key: object) -> V | None:
        """The value if present (counted as a use), else None; never loads."""
        with self._lock:
            return self._hit(key)[1]

    def put(self, key: object, value: V) -> None:
        with self._lock:
            self._items[key] = value
            self._items.move_to_end(key)
            while len(self._items) > self.size:
                self._items.popitem(last=False)

    def discard(self, key: object) -> None:
        with self._lock:
            self._items.pop(key, None)

    def discard_where(self, test: Callable[[object], bool]) -> None:
        with self._lock:
            for key in [k for k in self._items if test(k)]:
                del self._items[key]
