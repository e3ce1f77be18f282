"""Connecting to Ray: the optional dependency, a local instance or an existing cluster.

Ray is imported only here and only when a sweep or a ``--ray`` evaluation runs, so the rest of
the package (and its tests) works without it. Without an address, :func:`ray_session` starts a
private local instance limited to this machine's CPUs (``ray.init(address="local")``, never an
auto-detected cluster); with one (``HEAD:6379``, ``ray://…`` or ``auto``) it joins that cluster
as a driver and leaves the cluster running afterwards.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

INSTALL_HINT = "install 'pih-gym[sweep]' (pip install 'pih-gym[sweep]') to use Ray"


class RayUnavailableError(ImportError):
    """Ray is not installed (it is the ``sweep`` extra)."""


def require_ray() -> Any:
    """The ``ray`` module, or :class:`RayUnavailableError` with the install command."""
    try:
        import ray
    except ImportError as exc:
        raise RayUnavailableError(f"Ray is not installed: {INSTALL_HINT}") from exc
    return ray


def local_cpus() -> int:
    """CPUs this process may use (its affinity mask; ``os.cpu_count()`` where unsupported)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


@contextmanager
def ray_session(address: str | None = None, num_cpus: int | None = None) -> Iterator[Any]:
    """``ray`` connected for the duration of the block.

    Args:
        address: an existing cluster (``HEAD:6379``); None starts a local instance that is shut
            down at the end. When Ray is already initialised in this process (a test, a
            notebook), that session is used as it is and left running.
        num_cpus: CPUs of the local instance (default: :func:`local_cpus`); not allowed with an
            address (a cluster's nodes declare their own).
    """
    ray = require_ray()
    if num_cpus is not None and (not isinstance(num_cpus, int) or num_cpus < 1):
        raise ValueError(f"num_cpus must be an integer >= 1, got {num_cpus!r}")
    if address is not None and num_cpus is not None:
        raise ValueError("num_cpus is for a local Ray instance; a cluster's nodes declare "
                         "their CPUs with `ray start --num-cpus`")
    if ray.is_initialized():
        yield ray
        return
    options: dict[str, Any] = {"include_dashboard": False, "logging_level": logging.WARNING,
                               "configure_logging": True}
    if address is None:
        ray.init(address="local", num_cpus=num_cpus or local_cpus(), **options)
    else:
        ray.init(address=address, **options)
    try:
        yield ray
    finally:
        ray.shutdown()


def cluster_cpus(ray: Any) -> int:
    """CPUs of the connected cluster (at least 1)."""
    return max(1, int(ray.cluster_resources().get("CPU", 1)))
