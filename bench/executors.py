"""Where benchmark tasks run: in this process, or on Ray (this machine or a cluster).

A task is plain data in, plain data out: ``fn(task: dict) -> dict`` with only strings,
numbers and lists crossing processes, so nothing of gtsam or OMPL is ever pickled. Each
executor's ``map`` returns the results in the order of the tasks.

- ``serial``: one after another here, in the given order (the planners interleaved seed by
  seed, so a slower spell of the machine weighs on all of them alike).
- ``ray``: ``ray.init()`` starts Ray on this machine with ``workers`` CPUs, or joins the
  cluster at ``address`` (``ray://host:10001`` or ``auto``). Workers import this checkout
  (``PYTHONPATH``), so on a cluster every node needs it at the same path (or a shared disk).
  Plans running side by side share the machine's cores: compare times only within one run.
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

log = logging.getLogger(__name__)
ROOT = Path(__file__).resolve().parents[1]
EXECUTORS = ("serial", "ray")

Task = dict
Fn = Callable[[Task], dict]


class SerialExecutor:
    name = "serial"

    def map(self, fn: Fn, tasks: Sequence[Task]) -> list[dict]:
        return [fn(task) for task in tasks]

    def close(self) -> None:
        pass


class RayExecutor:
    """Ray tasks of one CPU each; ``map`` submits them all, then gathers in order."""

    name = "ray"

    def __init__(self, *, workers: int | None = None, address: str | None = None) -> None:
        import ray

        paths = [str(ROOT), str(ROOT / "bench")]
        old = os.environ.get("PYTHONPATH")
        env = {"PYTHONPATH": os.pathsep.join(paths + ([old] if old else []))}
        kwargs: dict = {"runtime_env": {"env_vars": env}, "include_dashboard": False,
                        "log_to_driver": False, "configure_logging": False}
        if address:
            kwargs["address"] = address
        else:
            kwargs["num_cpus"] = workers or os.cpu_count() or 1
        self._ray = ray
        ray.init(**kwargs)
        self._remote: dict[Fn, object] = {}
        log.info("ray: %s", ray.cluster_resources())

    def map(self, fn: Fn, tasks: Sequence[Task]) -> list[dict]:
        ray = self._ray
        remote = self._remote.get(fn)
        if remote is None:
            remote = self._remote[fn] = ray.remote(num_cpus=1)(_shippable(fn))
        return ray.get([remote.remote(task) for task in tasks])

    def close(self) -> None:
        self._ray.shutdown()


def _shippable(fn: Fn) -> Fn:
    """``fn`` from a module that Ray pickles by value (the bench code itself travels; workers
    only need ``planner`` importable). A script's ``__main__`` is imported again under its
    file's name first, as ``__main__`` means the worker's own entry point over there."""
    import importlib

    import ray

    name = fn.__module__
    if name == "__main__":
        name = Path(sys.modules["__main__"].__file__ or "").stem
        fn = getattr(importlib.import_module(name), fn.__name__)
    ray.cloudpickle.register_pickle_by_value(sys.modules[name])
    return fn


def make_executor(name: str, *, workers: int | None = None,
                  address: str | None = None) -> SerialExecutor | RayExecutor:
    if name == "serial":
        if address:
            raise ValueError("--ray-address needs --executor ray")
        return SerialExecutor()
    if name == "ray":
        try:
            import ray  # noqa: F401
        except ImportError:
            raise ValueError("--executor ray needs ray: install the 'sweep' extra, pip install "
                             "'rrt-gpmp2[sweep]'") from None
        return RayExecutor(workers=workers, address=address)
    raise ValueError(f"unknown executor {name!r}: one of {', '.join(EXECUTORS)}")
