"""
_worker_plugin.py
-----------------

The Dask worker plugin of the local cluster (imported only when Dask is used):
every worker process it starts -- and every one a nanny restarts after a worker
died -- ignores SIGINT and SIGTERM. A Ctrl-C in the terminal reaches the whole
process group; the campaign alone decides what happens (its workers finish
their units and are shut down by ``cluster.close()``).
"""

from __future__ import annotations

import signal
from typing import Any

from distributed.diagnostics.plugin import WorkerPlugin

__all__ = ["IgnoreTerminalSignals"]


class IgnoreTerminalSignals(WorkerPlugin):
    """Ignore SIGINT / SIGTERM in the worker process (``setup`` runs in its main thread)."""

    name = "ompl-improved-astar-ignore-terminal-signals"

    def setup(self, worker: Any) -> None:
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                signal.signal(sig, signal.SIG_IGN)
            except ValueError:  # pragma: no cover - not the worker's main thread
                pass
