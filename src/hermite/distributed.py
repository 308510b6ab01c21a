"""Batches of paths sharded over a Dask cluster: tables built and queried on the workers.

A :class:`~hermite.SplineBatch` is split into contiguous shards of about equal segment counts
(:meth:`~hermite.SplineBatch.split`); each shard travels to a worker as its points, offsets and
tangent options (a pickled batch is those and nothing else), the worker builds the shard's
:class:`~hermite.BatchTable` and keeps it, and queries go to the shards that hold their paths.
Results come back in the caller's order and equal the one-process ``BatchTable``'s bit for bit:
a path's table and answers do not depend on the other paths beside it.

This module does not import dask or distributed. Its functions take a ``client``, anything with
the futures API of :class:`distributed.Client` that they use (``scatter``, ``map``, ``gather``
and ``nthreads``; see :class:`Client`): a ``distributed.Client`` connected to a
``LocalCluster`` or to a scheduler's address (``Client("tcp://host:8786")``), or
:class:`SerialClient`, which runs the same code in this process and needs no Dask. The workers
need hermite installed (the same version), since they unpickle batches and tables by
reference to :mod:`hermite.batch`, and the functions they run are this module's.
``pip install 'hermite[dask]'`` installs dask and distributed. The guide ``docs/guides/dask``
walks through a cluster run; ``tests/test_distributed.py`` is its tested example.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterable, Mapping
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from hermite._spline_batch import as_path_index, refuse_outside
from hermite._validation import (
    OUT_OF_RANGE,
    FloatArray,
    OutOfRange,
    as_float_array,
    check_choice,
    check_derivative_order,
)
from hermite.batch import BatchTable, PaddedPoints, RaggedPoints, SplineBatch

__all__ = ["Client", "SerialClient", "ShardedTable", "evenly_spaced_on", "sample_on"]


class Client(Protocol):
    """What hermite uses of a Dask client (:class:`distributed.Client` has all of it).

    A future is whatever ``scatter`` and ``map`` return; hermite passes futures back
    to ``map`` and ``gather`` only, never reads them itself.
    """

    def scatter(self, data: list[Any], *, hash: bool = True) -> list[Any]:
        """Send each object of ``data`` to a worker; one future per object.

        hermite passes ``hash=False``: new keys each time, so that the client does not hash
        the shards first (Dask would pickle each once more to hash it).
        """
        ...

    def map(self, func: Callable[..., Any], *iterables: Iterable[Any]) -> list[Any]:
        """Run ``func`` on the workers, once per item of the iterables; one future per call."""
        ...

    def gather(self, futures: list[Any]) -> list[Any]:
        """The results of ``futures``, in their order (a task's exception is raised here)."""
        ...

    def nthreads(self) -> Mapping[str, int]:
        """Threads per worker, by worker address."""
        ...


class _Done:
    """A :class:`SerialClient`'s future: the result, already computed."""

    __slots__ = ("value",)

    def __init__(self, value: object) -> None:
        self.value = value

    def result(self) -> object:
        """The task's result (the name Dask's futures use)."""
        return self.value


def _value(item: object) -> object:
    return item.value if isinstance(item, _Done) else item


class SerialClient:
    """A stand-in for a Dask client that runs every task at once, in this process.

    It has the part of :class:`distributed.Client`'s API that this module uses, so the code that
    runs on a cluster runs here unchanged: for tests, for debugging a task, and for machines
    without Dask. It has one "worker" with one thread.

    Examples
    --------
    >>> from hermite.distributed import SerialClient
    >>> client = SerialClient()
    >>> futures = client.map(abs, client.scatter([-1, 2, -3]))
    >>> client.gather(futures)
    [1, 2, 3]
    """

    def scatter(self, data: list[Any], *, hash: bool = True) -> list[Any]:
        """Wrap each object of ``data`` in a future (nothing is copied; ``hash`` is ignored)."""
        return [_Done(item) for item in data]

    def map(self, func: Callable[..., Any], *iterables: Iterable[Any]) -> list[Any]:
        """Call ``func`` once per item of the iterables (futures stand for their results)."""
        return [
            _Done(func(*(_value(item) for item in items))) for items in zip(*iterables, strict=True)
        ]

    def gather(self, futures: list[Any]) -> list[Any]:
        """The results of ``futures``, in their order."""
        return [_value(future) for future in futures]

    def nthreads(self) -> Mapping[str, int]:
        """One worker, ``"serial"``, with one thread."""
        return {"serial": 1}


def _shards(client: Client, batch: SplineBatch, parts: int | None) -> list[SplineBatch]:
    """``batch`` split in ``parts``, by default one shard per worker thread of ``client``.

    With about equal segment counts, each thread gets about equal work.
    """
    if not isinstance(batch, SplineBatch):
        raise TypeError(f"`batch` must be a SplineBatch, got {type(batch).__name__}")
    if parts is None:
        parts = sum(int(count) for count in client.nthreads().values())
        if parts < 1:
            raise ValueError("`client` has no workers: start some, or pass `parts`")
    return batch.split(parts)


# -- what the workers run: module functions, so that they pickle by reference -------------------


def _build(
    part: SplineBatch,
    samples_per_segment: int | None,
    tolerance: float | None,
    out_of_range: OutOfRange,
) -> BatchTable:
    return BatchTable(
        part,
        samples_per_segment=samples_per_segment,
        tolerance=tolerance,
        out_of_range=out_of_range,
    )


def _lengths(table: BatchTable) -> FloatArray:
    return np.asarray(table.lengths)


def _evenly_spaced(
    table: BatchTable, n: int | None, spacing: float | None, nu: int
) -> RaggedPoints:
    points = table.evenly_spaced(n=n, spacing=spacing, nu=nu)
    assert isinstance(points, RaggedPoints), "padded=False gives RaggedPoints"
    return points


def _build_and_sample(
    part: SplineBatch,
    n: int | None,
    spacing: float | None,
    nu: int,
    samples_per_segment: int | None,
    tolerance: float | None,
) -> RaggedPoints:
    return _evenly_spaced(_build(part, samples_per_segment, tolerance, "clamp"), n, spacing, nu)


def _query(
    table: BatchTable,
    query: tuple[npt.NDArray[np.int64], FloatArray],
    nu: int | None,
    out_of_range: OutOfRange | None,
) -> FloatArray:
    path_index, d = query
    if nu is None:
        return table.param_at(path_index, d, out_of_range=out_of_range)
    return table.sample_by_distance(path_index, d, nu=nu, out_of_range=out_of_range)


class ShardedTable:
    """A :class:`~hermite.BatchTable` in shards, each built and kept on a worker of ``client``.

    ``ShardedTable(client, batch)`` splits ``batch`` (:meth:`~hermite.SplineBatch.split`),
    scatters the shards (their points, offsets and options), builds each shard's table on the
    worker that holds it and waits for the tables' lengths, so a bad option raises here, as
    ``BatchTable`` would. The tables stay on the workers while this object lives; its queries
    are checked here, sent to the shards that hold their paths, and answered there, equal to
    ``BatchTable(batch, ...)``'s answers bit for bit.

    Parameters
    ----------
    client : Client
        A ``distributed.Client``, a :class:`SerialClient`, or anything with their ``scatter``,
        ``map``, ``gather`` and ``nthreads``.
    batch : SplineBatch
        The paths.
    parts : int, optional
        How many shards; by default one per worker thread (``client.nthreads()``).
    samples_per_segment, tolerance, out_of_range
        As for :class:`~hermite.BatchTable` (certified to 1e-10 by default).

    Attributes
    ----------
    n_paths : int
    dim : int
    parts : int
        How many shards there are (at most ``parts``: each holds at least one path).
    path_offsets : ndarray of int64, shape (parts + 1,)
        Shard ``k`` holds paths ``path_offsets[k]`` to ``path_offsets[k + 1] - 1``.
    lengths : ndarray, shape (n_paths,)
        Each path's length, from its shard's table.
    futures : list
        The client's futures of the shards' tables, in order (for ``client.who_has``, or tasks
        of your own: ``client.map(func, tables.futures)`` runs ``func`` on each table where it
        lives).

    Examples
    --------
    The same code runs on a cluster with ``client = distributed.Client(...)``:

    >>> import numpy as np
    >>> from hermite import SplineBatch
    >>> from hermite.distributed import SerialClient, ShardedTable
    >>> batch = SplineBatch([[[0.0, 0.0], [2.0, 0.0], [4.0, 0.0]], [[0.0, 1.0], [0.0, 5.0]]])
    >>> tables = ShardedTable(SerialClient(), batch, parts=2)
    >>> tables.parts, tables.lengths
    (2, array([4., 4.]))
    >>> tables.evenly_spaced(n=3).path(1)
    array([[0., 1.],
           [0., 3.],
           [0., 5.]])
    >>> tables.sample_by_distance([1, 0], 2.0)
    array([[0., 3.],
           [2., 0.]])
    """

    def __init__(
        self,
        client: Client,
        batch: SplineBatch,
        *,
        parts: int | None = None,
        samples_per_segment: int | None = None,
        tolerance: float | None = None,
        out_of_range: OutOfRange = "clamp",
    ) -> None:
        shards = _shards(client, batch, parts)
        self._client = client
        self.futures = client.map(
            functools.partial(
                _build,
                samples_per_segment=samples_per_segment,
                tolerance=tolerance,
                out_of_range=out_of_range,
            ),
            client.scatter(shards, hash=False),
        )
        self.n_paths = len(batch)
        self.dim = batch.dim
        self._closed = batch.closed
        self._out_of_range = out_of_range
        self.parts = len(shards)
        self.path_offsets = np.cumsum([0, *(len(part) for part in shards)], dtype=np.int64)
        self.path_offsets.flags.writeable = False
        lengths = client.gather(client.map(_lengths, self.futures))
        self.lengths = np.concatenate(lengths) if lengths else np.zeros(0)
        self.lengths.flags.writeable = False

    def __len__(self) -> int:
        return self.n_paths

    def __repr__(self) -> str:
        return f"ShardedTable(n_paths={self.n_paths}, dim={self.dim}, parts={self.parts})"

    def evenly_spaced(
        self, n: int | None = None, spacing: float | None = None, nu: int = 0,
        padded: bool = False,
    ) -> RaggedPoints | PaddedPoints:  # fmt: skip
        """Points at equal distances along every path, each shard's on its worker.

        Parameters
        ----------
        n, spacing, nu, padded
            As for :meth:`BatchTable.evenly_spaced <hermite.BatchTable.evenly_spaced>`.

        Returns
        -------
        RaggedPoints or PaddedPoints
            Values ``(K, dim)`` and offsets ``(n_paths + 1,)``, paths in the batch's order (or
            padded with NaN, and their mask).
        """
        task = functools.partial(_evenly_spaced, n=n, spacing=spacing, nu=nu)
        parts = self._client.gather(self._client.map(task, self.futures))
        ragged = RaggedPoints.concatenate(parts)
        return ragged.padded() if padded else ragged

    def sample_by_distance(
        self,
        path_index: npt.ArrayLike,
        d: npt.ArrayLike,
        nu: int = 0,
        out_of_range: OutOfRange | None = None,
    ) -> FloatArray:
        """Points (``nu=0``) or derivatives along paths at distances, routed to their shards.

        Parameters
        ----------
        path_index : array_like of int, shape (...)
            Which path each query is on; broadcast against ``d``.
        d : array_like, shape (...)
            Distances along those paths.
        nu : int, default 0
            As for :meth:`BatchTable.sample_by_distance
            <hermite.BatchTable.sample_by_distance>`.
        out_of_range : {"clamp", "error"}, optional
            Override the tables' policy for distances outside an open path; with ``"error"``
            the distances are checked here, before any is sent, against :attr:`lengths`.

        Returns
        -------
        ndarray, shape (..., dim)
            In the order of the queries.
        """
        return self._route(path_index, d, check_derivative_order(nu, 2), out_of_range)

    def param_at(
        self, path_index: npt.ArrayLike, d: npt.ArrayLike, out_of_range: OutOfRange | None = None
    ) -> FloatArray:
        """Each query's spline parameter on its path, routed to the path's shard.

        Parameters
        ----------
        path_index, d, out_of_range
            As for :meth:`sample_by_distance`.

        Returns
        -------
        ndarray, shape (...)
            As :meth:`BatchTable.param_at <hermite.BatchTable.param_at>` returns them.
        """
        return self._route(path_index, d, None, out_of_range)

    def _route(
        self,
        path_index: npt.ArrayLike,
        d: npt.ArrayLike,
        nu: int | None,
        out_of_range: OutOfRange | None,
    ) -> FloatArray:
        """Group the queries by shard, ask each shard that has some, put the answers back."""
        index, distances = np.broadcast_arrays(
            as_path_index(path_index, self.n_paths), as_float_array(d, "d")
        )
        flat_index = index.ravel()
        flat_d = distances.ravel()
        policy = self._out_of_range if out_of_range is None else out_of_range
        if check_choice(policy, "out_of_range", OUT_OF_RANGE) == "error" and not self._closed:
            # on the client: the shards would name their own paths and positions
            refuse_outside(flat_d, flat_index, self.lengths, distances.shape)
        owner = np.searchsorted(self.path_offsets, flat_index, side="right") - 1
        order = np.argsort(owner, kind="stable")
        bounds = np.searchsorted(owner[order], np.arange(self.parts + 1))
        asked = [k for k in range(self.parts) if bounds[k] < bounds[k + 1]]
        tail = () if nu is None else (self.dim,)
        out = np.empty((flat_index.size, *tail))
        if asked:  # (a client cannot scatter an empty list)
            queries = []
            for k in asked:
                rows = order[bounds[k] : bounds[k + 1]]
                queries.append((flat_index[rows] - self.path_offsets[k], flat_d[rows]))
            task = functools.partial(_query, nu=nu, out_of_range=out_of_range)
            tables = [self.futures[k] for k in asked]
            answers = self._client.gather(
                self._client.map(task, tables, self._client.scatter(queries, hash=False))
            )
            out[order] = np.concatenate(answers)
        return out.reshape(index.shape + tail)


def evenly_spaced_on(
    client: Client,
    batch: SplineBatch,
    *,
    n: int | None = None,
    spacing: float | None = None,
    nu: int = 0,
    parts: int | None = None,
    samples_per_segment: int | None = None,
    tolerance: float | None = None,
) -> RaggedPoints:
    """Points at equal distances along every path of ``batch``, computed on ``client``'s workers.

    One task per shard: the shards travel to the workers, each worker builds its shard's table,
    samples it and drops it, and the points come back joined in the batch's order
    (:class:`ShardedTable` keeps the tables on the workers for more queries).

    Parameters
    ----------
    client : Client
        A ``distributed.Client`` or a :class:`SerialClient`.
    batch : SplineBatch
    n, spacing, nu
        As for :meth:`BatchTable.evenly_spaced <hermite.BatchTable.evenly_spaced>`.
    parts : int, optional
        How many shards; by default one per worker thread.
    samples_per_segment, tolerance
        The tables' options, as for :class:`~hermite.BatchTable`.

    Returns
    -------
    RaggedPoints
        Equal to ``BatchTable(batch, ...).evenly_spaced(...)`` bit for bit.

    Examples
    --------
    >>> from hermite import SplineBatch
    >>> from hermite.distributed import SerialClient, evenly_spaced_on
    >>> batch = SplineBatch([[[0.0, 0.0], [4.0, 0.0]], [[0.0, 1.0], [0.0, 5.0]]])
    >>> points = evenly_spaced_on(SerialClient(), batch, spacing=2.0)
    >>> points.offsets
    array([0, 3, 6])
    >>> points.path(0)
    array([[0., 0.],
           [2., 0.],
           [4., 0.]])
    """
    task = functools.partial(
        _build_and_sample,
        n=n,
        spacing=spacing,
        nu=nu,
        samples_per_segment=samples_per_segment,
        tolerance=tolerance,
    )
    shards = client.scatter(_shards(client, batch, parts), hash=False)
    return RaggedPoints.concatenate(client.gather(client.map(task, shards)))


def sample_on(
    client: Client,
    batch: SplineBatch,
    path_index: npt.ArrayLike,
    d: npt.ArrayLike,
    *,
    nu: int = 0,
    parts: int | None = None,
    samples_per_segment: int | None = None,
    tolerance: float | None = None,
) -> FloatArray:
    """Points along paths of ``batch`` at distances, each query answered by its path's shard.

    Parameters
    ----------
    client : Client
        A ``distributed.Client`` or a :class:`SerialClient`.
    batch : SplineBatch
    path_index : array_like of int, shape (...)
        Which path each query is on; broadcast against ``d``.
    d : array_like, shape (...)
        Distances along those paths.
    nu : int, default 0
        As for :meth:`BatchTable.sample_by_distance <hermite.BatchTable.sample_by_distance>`.
    parts, samples_per_segment, tolerance
        As for :func:`evenly_spaced_on`.

    Returns
    -------
    ndarray, shape (..., dim)
        In the caller's order, equal to ``BatchTable(batch, ...).sample_by_distance(path_index,
        d, nu=nu)`` bit for bit.

    Examples
    --------
    >>> from hermite import SplineBatch
    >>> from hermite.distributed import SerialClient, sample_on
    >>> batch = SplineBatch([[[0.0, 0.0], [4.0, 0.0]], [[0.0, 1.0], [0.0, 5.0]]])
    >>> sample_on(SerialClient(), batch, [[1], [0]], [1.0, 3.0], parts=2).shape
    (2, 2, 2)
    >>> sample_on(SerialClient(), batch, 1, 3.0)
    array([0., 4.])
    """
    tables = ShardedTable(
        client, batch, parts=parts, samples_per_segment=samples_per_segment, tolerance=tolerance
    )
    return tables.sample_by_distance(path_index, d, nu=nu)
