"""A bounded memo of the per-chain work of ``plan_chains`` (docs/planning.md "Speed and limits").

The app re-plans the same chain curves again and again: a change of N, of the particle
mass, a brush stroke on another chain. A chain's gap-closed region, the curve its planner
walks and its fidelity figures depend only on its ChainCurve (immutable), the display's
geometry, the planner and (for the figures) its cells, so they are computed once.

Entries are keyed by the ChainCurve object's identity together with what else the value
depends on, and hold the object itself: an id is never mistaken for a later object's.
The same memo serves other immutable objects re-used across re-plans (the automatic
orientation of a loaded model, planner.display.placement; its outline, .silhouette): with
``weak=True`` it holds such an object by a weak reference, so a model the app has let go
of is freed and its entries go with it.
"""

from __future__ import annotations

import threading
import weakref
from collections import OrderedDict, deque
from collections.abc import Callable, Hashable
from typing import TypeVar

__all__ = ["ChainMemo", "MEMO"]

T = TypeVar("T")


class ChainMemo:
    """Least-recently-used values per (immutable object, key), at most ``size`` of them."""

    def __init__(self, size: int = 1024, *, weak: bool = False) -> None:
        self._entries: OrderedDict = OrderedDict()
        self._size = size
        self._weak = weak
        self._dead: deque = deque()  # weak references whose item died, to purge
        self._lock = threading.Lock()

    def get(self, item: object, key: Hashable, make: Callable[[], T]) -> T:
        """The value for ``item`` and ``key``, made by ``make()`` the first time."""
        slot = (id(item), key)
        with self._lock:
            hit = self._entries.get(slot)
            if hit is not None and self._held(hit[0]) is item:
                self._entries.move_to_end(slot)
                return hit[1]
        value = make()
        held = weakref.ref(item, self._forget) if self._weak else item
        with self._lock:
            self._purge()
            self._entries[slot] = (held, value)
            self._entries.move_to_end(slot)
            while len(self._entries) > self._size:
                self._entries.popitem(last=False)
        return value

    def _held(self, held):
        return held() if self._weak else held

    def _forget(self, ref) -> None:
        """A weakly held item died: its entries go at the next ``get`` (a weakref callback
        may run inside any allocation, even under this memo's lock, so it only notes it)."""
        self._dead.append(ref)

    def _purge(self) -> None:
        """Drop the entries of items that died (under the lock)."""
        if not self._dead:
            return
        dead = set()  # the references' ids: a dead reference may have no hash
        while self._dead:
            dead.add(id(self._dead.popleft()))
        for slot in [s for s, (held, _) in self._entries.items() if id(held) in dead]:
            del self._entries[slot]

    def clear(self) -> None:
        with self._lock:
            self._entries.clear()


#: The memo plan_chains uses.
MEMO = ChainMemo()
