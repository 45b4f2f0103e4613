"""`rendezvous simulate`'s default worker count: the CPUs the process may use (its affinity mask), else the count."""

from __future__ import annotations

import os

import pytest

from rendezvous.commands import simulate


def test_default_workers_follow_the_affinity_mask(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 3, 5}, raising=False)
    monkeypatch.setattr(os, "cpu_count", lambda: 64)
    assert simulate.available_cpus() == 3  # a container limited to 3 of 64 CPUs


def test_without_an_affinity_call_the_cpu_count(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delattr(os, "sched_getaffinity", raising=False)
    monkeypatch.setattr(os, "cpu_count", lambda: None)
    assert simulate.available_cpus() == 1
    monkeypatch.setattr(os, "cpu_count", lambda: 8)
    assert simulate.available_cpus() == 8
