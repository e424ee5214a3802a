"""Suite-wide: the order test files run in.

Files holding a test marked ``slow`` or ``sitl`` (they start the SITL, a companion, a demo, ...)
are collected first, the quick unit-test files after, each file's tests kept together and in
their order. ``dev.py test`` runs pytest-xdist with ``--dist loadfile --no-loadscope-reorder``, so
the two workers take files in this order: the long runs start early and the short files fill the
end, instead of xdist's default (files with the most tests first), which left the single-test
end-to-end files, the longest, for last.
"""

from __future__ import annotations

import pytest


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    first: dict[object, int] = {}
    heavy: set[object] = set()
    for i, item in enumerate(items):
        first.setdefault(item.path, i)
        if item.get_closest_marker("slow") or item.get_closest_marker("sitl"):
            heavy.add(item.path)
    items.sort(key=lambda item: (item.path not in heavy, first[item.path]))
