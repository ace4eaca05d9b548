"""The open list of grid A*: a binary heap of rows ``(f, h, node)`` for the current bucket of ``f``.

Later buckets are linked lists of rows in a pool (see :func:`pierguard.search.astar._search`);
this module holds the heap's order and its push and pop, compiled and inlined into the search.
"""

from __future__ import annotations

import numpy as np
from numba import njit

uindex = np.uint64
"""Index cast: numba drops its negative-index wraparound on unsigned indices. Used only
where the index is known to be non-negative."""


@njit(cache=True, inline="always")
def before(f1, h1, n1, f2, h2, n2):
    """Whether entry ``(f1, h1, n1)`` orders before ``(f2, h2, n2)``: smaller ``f``, then ``h``, then node."""
    if f1 != f2:
        return f1 < f2
    if h1 != h2:
        return h1 < h2
    return n1 < n2


@njit(cache=True, inline="always")
def _shift(heap, dst, src):
    """Copy heap slot ``src`` into slot ``dst``."""
    d, s = uindex(dst), uindex(src)
    heap[d, 0], heap[d, 1], heap[d, 2] = heap[s, 0], heap[s, 1], heap[s, 2]


@njit(cache=True, inline="always")
def push(heap, count, f, h, node):
    """Insert entry ``(f, h, node)`` into the binary heap of ``count`` entries."""
    i = count
    while i > 0:
        up = (i - 1) >> 1
        row = uindex(up)
        if not before(f, h, node, heap[row, 0], heap[row, 1], heap[row, 2]):
            break
        _shift(heap, i, up)
        i = up
    row = uindex(i)
    heap[row, 0], heap[row, 1], heap[row, 2] = f, h, node


@njit(cache=True, inline="always")
def sift_down(heap, count, f, h, node):
    """Place entry ``(f, h, node)`` from the root down a binary heap of ``count`` entries."""
    i = 0
    while True:
        child = 2 * i + 1
        if child >= count:
            break
        left, right = uindex(child), uindex(child + 1)
        if child + 1 < count and before(
            heap[right, 0], heap[right, 1], heap[right, 2], heap[left, 0], heap[left, 1], heap[left, 2]
        ):
            child += 1
        row = uindex(child)
        if not before(heap[row, 0], heap[row, 1], heap[row, 2], f, h, node):
            break
        _shift(heap, i, child)
        i = child
    row = uindex(i)
    heap[row, 0], heap[row, 1], heap[row, 2] = f, h, node


@njit(cache=True, inline="always")
def pop(heap, count):
    """Take the root off the heap of ``count`` entries; return its node and the new count."""
    node = np.int64(heap[0, 2])
    count -= 1
    if count > 0:
        last = uindex(count)
        sift_down(heap, count, heap[last, 0], heap[last, 1], heap[last, 2])
    return node, count
