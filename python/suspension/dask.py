"""The sweep on a Dask distributed cluster: the same rows as :func:`suspension.sweep`, bit for bit.

Example (a real cluster: every worker needs this package installed)::

    from distributed import Client
    import suspension, suspension.dask

    client = Client("tcp://scheduler-host:8786")
    rows = suspension.dask.sweep(client, [{"k2": k2, "seed": s}
                                          for k2 in (30e3, 49.05e3) for s in range(8)])
"""

import json
import math
import numbers

from . import _native, check_cases

__all__ = ["sweep"]


def _run_piece(piece):
    # On a worker: the core's sweep of a run of consecutive cases, rows numbered from `first`.
    first, cases = piece
    return _native.sweep_json(json.dumps(cases), first)


def sweep(client, cases, pieces=None):
    """Run a design sweep on the workers of ``client`` (a ``dask.distributed.Client``).

    The cases are checked here first (:func:`suspension.check_cases`: nothing is sent if one is
    refused), cut into ``pieces`` runs of consecutive cases (default: four per worker), each
    piece run by a worker with the core's sweep (on all of that worker's cores), and the rows
    gathered in case order. Each row is computed by one thread exactly as the serial sweep
    computes it, so the result equals ``suspension.sweep(cases)`` bit for bit.

    Parameters
    ----------
    client : dask.distributed.Client
        A client of a cluster whose workers have this package installed.
    cases : iterable of dict
        As for :func:`suspension.check_cases`.
    pieces : int, optional
        How many tasks to cut the sweep into (≥ 1).

    Returns
    -------
    list of dict
        The rows of :func:`suspension.sweep` (``[]`` for no cases, nothing sent).

    Raises
    ------
    ValueError
        ``pieces`` not a whole number ≥ 1 (checked first), or a refused case: before any
        work, nothing sent to the cluster.
    """
    # Every argument is checked before any work: `pieces` first (cheap), then the cases.
    if pieces is not None and (isinstance(pieces, bool) or not isinstance(pieces, numbers.Integral)
                               or pieces < 1):
        raise ValueError(f"pieces: must be a whole number ≥ 1, got {pieces!r}")
    full = check_cases(cases)
    if not full:
        return []
    if pieces is None:
        pieces = 4 * max(1, len(client.scheduler_info().get("workers", {})))
    size = math.ceil(len(full) / int(pieces))
    work = [(i, full[i:i + size]) for i in range(0, len(full), size)]
    futures = client.map(_run_piece, work, pure=False)
    return [row for rows in client.gather(futures) for row in rows]
