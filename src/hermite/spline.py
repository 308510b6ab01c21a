"""Layer 2: piecewise cubic Hermite splines in any dimension.

Parameter convention
--------------------
A spline through ``n`` points has ``n_segments = n - 1`` segments when open and ``n`` when closed
(the last segment runs from the last point back to the first). The global parameter ``u`` runs
over ``[0, n_segments]``; segment ``i`` covers ``[i, i + 1)`` with local parameter ``t = u - i``,
and the last segment also owns ``u = n_segments``. Tangents are derivatives with respect to ``u``
(equivalently ``t``), so a segment's Bezier handles are ``P + T / 3`` and ``P1 - T1 / 3``.

Outside ``[0, n_segments]`` a closed spline is periodic. An open spline raises ``ValueError``
(``out_of_range="error"``, the default), evaluates at the nearest end (``"clamp"``) or continues
the first and last cubics (``"extrapolate"``); the tables take the same keyword.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Hashable
from typing import TYPE_CHECKING, Any, Literal, TypeVar

import numpy as np
import numpy.typing as npt

from hermite import _pictures, _spline_kernels
from hermite._attributes import ReadOnly
from hermite._bezier import (
    bezier_from_hermite,
    hermite_from_bezier,
    hermite_from_ppoly,
    last_knot,
    power_coefficients,
    ppoly_from_coefficients,
    replace_segments,
    scipy_cubic,
    segment_end_points,
    svg_path_data,
)
from hermite._cache import DerivedCache, twin
from hermite._deprecation import (
    DEFAULT_OUT_OF_RANGE,
    keyword_only_options,
    resolve_out_of_range,
    warn_renamed,
)
from hermite._knots import check_knots, evaluate_in_x, in_domain
from hermite._validation import (
    FloatArray,
    SplineOutOfRange,
    as_float_array,
    as_points,
    check_derivative_order,
    check_flag,
    read_only,
)

if TYPE_CHECKING:
    from scipy.interpolate import PPoly

__all__ = ["HermiteSpline"]

T = TypeVar("T")


def _same_knots(first: FloatArray | None, second: FloatArray | None) -> bool:
    if first is None or second is None:
        return first is second
    return bool(np.array_equal(first, second))


class HermiteSpline:
    """A piecewise cubic Hermite curve through ``points`` with the given tangents.

    Parameters
    ----------
    points : array_like, shape (n, dim)
        The knots, ``n >= 2`` (``n >= 2`` also when closed), in any dimension ``dim >= 1``.
    tangents : array_like, shape (n, dim) or (n_segments, 2, dim)
        Derivatives with respect to the parameter ``u``. Shape ``(n, dim)`` gives one tangent per
        knot (a C1 curve). Shape ``(n_segments, 2, dim)`` gives each segment its own outgoing
        tangent at its start (``[:, 0]``) and incoming tangent at its end (``[:, 1]``), for broken
        handles or non-uniform parameterisations.
    closed : bool, default False
        Add a segment from the last point back to the first and make ``u`` periodic.
    out_of_range : {"error", "clamp", "extrapolate"}, default "error"
        What an open spline does with ``u`` outside ``[0, n_segments]``: raise ``ValueError``,
        evaluate values and derivatives at ``u`` clipped to the domain, or continue the end
        cubics. Closed splines always wrap. Each call can override it.
    extrapolate : bool, optional
        Deprecated (removed in hermite 0.3): ``True`` is ``out_of_range="extrapolate"``,
        ``False`` is ``out_of_range="error"``. Giving both is a ``TypeError``.

    The read-only properties below give the knots, tangents, coefficients and options back.

    Examples
    --------
    >>> spline = HermiteSpline([[0.0, 0.0], [1.0, 0.0]], [[0.0, 1.0], [0.0, -1.0]])
    >>> spline.n_segments
    1
    >>> spline(0.5)
    array([0.5 , 0.25])
    >>> spline([0.0, 1.0], nu=1)
    array([[ 0.,  1.],
           [ 0., -1.]])
    >>> spline(1.5, out_of_range="clamp")  # the end point
    array([1., 0.])
    """

    __slots__ = (
        "__weakref__",
        "_closed",
        "_coefficients",
        "_end",
        "_given_tangents",
        "_knots",
        "_memo",
        "_out_of_range",
        "_points",
        "_segment_tangents",
    )
    _repr_svg_ = _pictures.spline_picture  # the picture a notebook shows (hermite._pictures)

    @keyword_only_options("closed", "extrapolate")
    def __init__(
        self,
        points: npt.ArrayLike,
        tangents: npt.ArrayLike,
        *,
        knots: npt.ArrayLike | None = None,
        closed: bool = False,
        out_of_range: SplineOutOfRange = DEFAULT_OUT_OF_RANGE,
        extrapolate: bool | None = None,
    ) -> None:
        nodes = as_points(points, "points")
        slopes = as_float_array(tangents, "tangents")
        closed = check_flag(closed, "closed")
        # user -> keyword_only_options' wrapper -> here -> resolve -> warn_renamed
        mode = resolve_out_of_range(out_of_range, extrapolate, "HermiteSpline", stacklevel=5)
        n, dim = nodes.shape
        n_segments = n if closed else n - 1
        if slopes.shape == (n, dim):
            incoming = np.roll(slopes, -1, axis=0) if closed else slopes[1:]
            segment_tangents = np.stack([slopes[:n_segments], incoming[:n_segments]], axis=1)
        elif slopes.shape == (n_segments, 2, dim):
            segment_tangents = slopes
        else:
            raise ValueError(
                f"`tangents` must have shape {(n, dim)} (one per point) or "
                f"{(n_segments, 2, dim)} (two per segment) for {n} points of dimension {dim}"
                f"{' on a closed spline' if closed else ''}, got shape {slopes.shape}"
            )
        self._given_tangents = read_only(np.ascontiguousarray(segment_tangents))
        self._knots = None if knots is None else check_knots(knots, n, closed)
        if self._knots is not None:  # inside: tangents with respect to u, dP/dx times widths
            segment_tangents = segment_tangents * np.diff(self._knots)[:, np.newaxis, np.newaxis]
        starts, ends = segment_end_points(nodes, closed)
        coefficients = power_coefficients(starts, segment_tangents, ends)
        self._points = read_only(nodes)
        self._segment_tangents = read_only(np.ascontiguousarray(segment_tangents))
        self._coefficients = read_only(np.ascontiguousarray(coefficients))
        self._closed = bool(closed)
        self._out_of_range = mode
        self._end = last_knot(self._points, self._segment_tangents, self._closed)
        self._memo = DerivedCache()  # values derived by the layers above: see derived()

    def with_segments(
        self, points: npt.ArrayLike, first: int, stop: int, tangents: npt.ArrayLike
    ) -> HermiteSpline:
        """A copy of this spline with segments ``[first, stop)`` replaced, on knots ``points``.

        The tool of local edits (:class:`hermite.EditablePath`): segments outside the range are
        copied, not recomputed, so an edit costs the copies plus the new segments.

        Parameters
        ----------
        points : array_like, shape (n', dim)
            The knots of the edited curve (this spline's, with some moved, inserted or removed).
        first, stop : int
            The replaced segments of this spline, ``0 <= first <= stop <= n_segments``.
        tangents : array_like, shape (k, 2, dim)
            The new segments' outgoing and incoming tangents; they run between knots
            ``first .. first + k`` of ``points`` (modulo ``n'`` on a closed spline), and
            ``k`` makes the segment count right: ``n_segments - (stop - first) + k`` segments
            for ``n'`` knots.

        Returns
        -------
        HermiteSpline
            Equal to the spline built from scratch on ``points`` with these tangents.
        """
        if self._knots is not None:
            raise ValueError("`with_segments` edits splines without `knots` only")
        knots_all, coefficients, segment_tangents = replace_segments(
            self._coefficients, self._segment_tangents, self._closed, points, first, stop, tangents
        )
        spline = object.__new__(HermiteSpline)
        spline._coefficients, spline._knots = read_only(coefficients), None
        spline._segment_tangents = spline._given_tangents = read_only(segment_tangents)
        spline._points = read_only(knots_all)
        spline._closed = self._closed
        spline._out_of_range = self._out_of_range
        spline._end = last_knot(spline._points, spline._segment_tangents, spline._closed)
        spline._memo = DerivedCache()
        return spline

    def derived(self, key: Hashable, build: Callable[[HermiteSpline], T]) -> T:
        """A value derived from this spline, built once per ``key`` and kept with the spline.

        The accessor the layers above use for what they compute from a spline (arc-length
        tables keyed by their options, closest-point boxes). ``build`` receives an equal twin
        of this spline that shares its arrays but not its cache, so the value kept does not
        refer back to this spline: dropping the spline's last reference frees it at once. At
        most :data:`hermite._cache.MAX_DERIVED` (8) values are kept, the least recently used
        dropped first; threads asking at once share one build. Never part of equality or
        pickling.

        Examples
        --------
        >>> spline = HermiteSpline([[0.0], [1.0]], [[1.0], [1.0]])
        >>> spline.derived("ends", lambda s: s([0.0, 1.0])).tolist()
        [[0.0], [1.0]]
        """
        return self._memo.get(key, lambda: build(twin(self)))

    # -- construction from other forms ---------------------------------------------------------

    @classmethod
    @keyword_only_options("closed", "extrapolate")
    def from_bezier(
        cls,
        control_points: npt.ArrayLike,
        *,
        closed: bool = False,
        out_of_range: SplineOutOfRange = DEFAULT_OUT_OF_RANGE,
        extrapolate: bool | None = None,
    ) -> HermiteSpline:
        """Build a spline from cubic Bezier segments.

        Parameters
        ----------
        control_points : array_like, shape (n_segments, 4, dim)
            ``[P0, handle_out, handle_in, P1]`` of each segment, as Godot and Unity store them.
            Consecutive segments must share their end points (to 1e-12 of the curve's extent);
            the shared point is taken from the later segment. When ``closed``, the last segment
            must end where the first begins.
        closed : bool, default False
            Whether the segments form a loop.
        out_of_range : {"error", "clamp", "extrapolate"}, default "error"
            As for :class:`HermiteSpline`.
        extrapolate : bool, optional
            Deprecated, as for :class:`HermiteSpline`.

        Returns
        -------
        HermiteSpline
            With ``tangents = 3 (handle_out - P0)`` and ``3 (P1 - handle_in)`` per segment.

        Examples
        --------
        >>> control = [[[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]]]
        >>> HermiteSpline.from_bezier(control).segment_tangents
        array([[[ 0.,  3.],
                [ 0., -3.]]])
        """
        control = as_float_array(control_points, "control_points")
        closed = check_flag(closed, "closed")
        mode = resolve_out_of_range(out_of_range, extrapolate, "HermiteSpline.from_bezier", 5)
        points, handles = hermite_from_bezier(control, closed)
        try:
            return cls(points, handles, closed=closed, out_of_range=mode)
        except ValueError as error:  # report it against the argument the caller gave
            raise ValueError(f"`control_points` give no valid spline: {error}") from None

    @classmethod
    def from_scipy(cls, interpolant: object) -> HermiteSpline:
        """The same curve from a scipy cubic: ``PPoly`` or ``BPoly`` and their subclasses.

        ``CubicHermiteSpline``, ``CubicSpline``, ``Akima1DInterpolator`` and
        ``PchipInterpolator`` are ``PPoly``; vector-valued ones give a ``dim``-D spline. The
        breakpoints become the knots, so the spline takes scipy's ``x``; a periodic
        interpolant gives a closed spline, ``extrapolate=True`` gives
        ``out_of_range="extrapolate"`` (else ``"error"``, where scipy returns NaN).

        Examples
        --------
        >>> from scipy.interpolate import CubicHermiteSpline
        >>> ramp = CubicHermiteSpline([0.0, 2.0], [0.0, 4.0], [2.0, 2.0])
        >>> HermiteSpline.from_scipy(ramp)(1.5)
        array([3.])
        """
        x, c, periodic, extrapolate = scipy_cubic(interpolant)
        points, segment_tangents = hermite_from_ppoly(x, c, periodic)
        mode: SplineOutOfRange = "extrapolate" if extrapolate else "error"
        return cls(points, segment_tangents, knots=x, closed=periodic, out_of_range=mode)

    # -- properties ----------------------------------------------------------------------------

    points: ReadOnly[FloatArray] = ReadOnly("Read-only points, shape ``(n, dim)``.")

    knots: ReadOnly[FloatArray | None] = ReadOnly(
        "Read-only parameter values of the points (plus the period's end if closed), or None."
    )

    segment_tangents: ReadOnly[FloatArray] = ReadOnly(
        "Read-only outgoing (``[:, 0]``) and incoming (``[:, 1]``) tangents per segment "
        "(``dP/dx`` with knots).",
        slot="_given_tangents",
    )

    coefficients: ReadOnly[FloatArray] = ReadOnly(
        "Read-only power-basis coefficients, shape ``(n_segments, 4, dim)``."
    )

    @property
    def n_segments(self) -> int:
        """Number of cubic segments."""
        return int(self._coefficients.shape[0])

    @property
    def dim(self) -> int:
        """Dimension of the points."""
        return int(self._points.shape[1])

    closed: ReadOnly[bool] = ReadOnly(
        "Whether the spline loops back to its first point (periodic in ``u``)."
    )

    @property
    def out_of_range(self) -> SplineOutOfRange:
        """``"error"``, ``"clamp"`` or ``"extrapolate"``: an open spline's ``u`` outside."""
        return self._out_of_range

    @property
    def extrapolate(self) -> bool:
        """Deprecated: whether :attr:`out_of_range` is ``"extrapolate"``; removed in 0.3."""
        warn_renamed("HermiteSpline.extrapolate", "HermiteSpline.out_of_range == 'extrapolate'")
        return self._out_of_range == "extrapolate"

    # -- evaluation ----------------------------------------------------------------------------

    def __call__(
        self,
        u: npt.ArrayLike,
        nu: int = 0,
        out_of_range: SplineOutOfRange | None = None,
        *,
        extrapolate: bool | None = None,
    ) -> FloatArray:
        """Evaluate the spline or its ``nu``-th derivative with respect to ``u``.

        Parameters
        ----------
        u : array_like, shape (...)
            Global parameters in ``[0, n_segments]`` (any real value for closed splines).
        nu : int, default 0
            Derivative order, 0 to 3.
        out_of_range : {"error", "clamp", "extrapolate"}, optional
            Override the spline's :attr:`out_of_range` for this call (None keeps it).
        extrapolate : bool, optional
            Deprecated (removed in hermite 0.3): ``True`` is ``out_of_range="extrapolate"``,
            ``False`` is ``out_of_range="error"``.

        Returns
        -------
        ndarray, shape (..., dim)
            A scalar ``u`` gives shape ``(dim,)``.

        Raises
        ------
        ValueError
            If ``u`` holds NaN or infinity, or, on an open spline, a value outside
            ``[0, n_segments]`` with ``"error"`` or one the cubic overflows at with
            ``"extrapolate"``.
        """
        order = check_derivative_order(nu)
        params = as_float_array(u, "u")
        if out_of_range is None and extrapolate is None:
            mode = self._out_of_range
        else:
            mode = self._call_out_of_range(out_of_range, extrapolate)
        if not self._closed and self._knots is None:
            n = self.n_segments
            params = in_domain(params, 0.0, float(n), mode, f"[0, {n}]")
        with np.errstate(over="ignore", invalid="ignore"):  # JIT off: NumPy scalars warn
            if self._knots is not None:  # x, not u: see hermite._knots
                values = evaluate_in_x(self._coefficients, self._end, self._knots,
                                       params.reshape(-1), order, self._closed, mode)  # fmt: skip
            else:
                values = _spline_kernels.spline_evaluate(
                    self._coefficients, self._end, params.reshape(-1), order, self._closed
                )
        if mode == "extrapolate" and not np.isfinite(values).all():
            raise ValueError(
                "`u` is too far outside the domain: the extrapolated cubic overflows float64"
            )
        return values.reshape((*params.shape, self.dim))

    @staticmethod
    def _call_out_of_range(out_of_range: object, extrapolate: object) -> SplineOutOfRange:
        """A call's option; a flag in its place is 0.1's ``spline(u, nu, extrapolate)``."""
        if isinstance(out_of_range, bool | np.bool_) and extrapolate is None:
            out_of_range, extrapolate = DEFAULT_OUT_OF_RANGE, bool(out_of_range)
        elif out_of_range is None:
            out_of_range = DEFAULT_OUT_OF_RANGE  # `extrapolate` alone
        # user -> __call__ -> here -> resolve -> warn_renamed
        return resolve_out_of_range(out_of_range, extrapolate, "spline", stacklevel=5)

    # -- conversion ----------------------------------------------------------------------------

    def to_bezier(self) -> FloatArray:
        """Cubic Bezier control points of every segment.

        Returns
        -------
        ndarray, shape (n_segments, 4, dim)
            ``[P0, P0 + T0 / 3, P1 - T1 / 3, P1]`` per segment.

        Examples
        --------
        >>> spline = HermiteSpline([[0.0], [3.0]], [[3.0], [3.0]])
        >>> spline.to_bezier()[0, :, 0]
        array([0., 1., 2., 3.])
        """
        return bezier_from_hermite(self._points, self._segment_tangents, self._closed)

    def to_svg_path(self) -> str:
        """SVG path data of this 2-D curve, exact: ``M x y``, a ``C`` per segment, ``Z`` if closed.

        Numbers parse back to the same float64. SVG's y axis points down, so a y-up curve shows
        mirrored in a vector editor unless flipped first; nothing is flipped here.

        Examples
        --------
        >>> HermiteSpline([[0.0, 0.0], [3.0, 0.0]], [[3.0, 3.0], [3.0, -3.0]]).to_svg_path()
        'M 0 0 C 1 1 2 1 3 0'
        """
        return svg_path_data(self.to_bezier(), self._closed)

    def to_ppoly(self) -> PPoly:
        """The same curve as a :class:`scipy.interpolate.PPoly` over breakpoints ``0..n_segments``.

        Returns
        -------
        scipy.interpolate.PPoly
            Coefficients of shape ``(4, n_segments, dim)`` (descending powers, as scipy stores
            them), or ``(4, n_segments)`` for a 1-D spline, which gives a scalar-valued PPoly
            whose ``roots()`` and ``solve()`` work. Its ``extrapolate`` is ``"periodic"`` for
            closed splines; for open ones it is True with ``out_of_range="extrapolate"`` and
            False otherwise (scipy has no clamping, so outside the domain a PPoly of a
            ``"clamp"`` or ``"error"`` spline gives NaN).

        Examples
        --------
        >>> spline = HermiteSpline([[0.0, 0.0], [1.0, 0.0]], [[0.0, 1.0], [0.0, -1.0]])
        >>> spline.to_ppoly()(0.5)
        array([0.5 , 0.25])
        """
        mode: bool | Literal["periodic"] = (
            "periodic" if self._closed else self._out_of_range == "extrapolate"
        )
        return ppoly_from_coefficients(self._coefficients, mode, self._knots)

    def __repr__(self) -> str:
        option = "" if self._out_of_range == "error" else f", out_of_range={self._out_of_range!r}"
        k = self._knots
        knots = "" if k is None else f", knots=[{float(k[0])!r} .. {float(k[-1])!r}]"
        return (
            f"HermiteSpline(n_points={self._points.shape[0]}, dim={self.dim}, "
            f"n_segments={self.n_segments}, closed={self._closed}{option}{knots})"
        )

    # -- value semantics: immutable, so equal data means equal splines -------------------------

    def __reduce__(self) -> tuple[Callable[..., HermiteSpline], tuple[FloatArray, FloatArray]]:
        # rebuilt through the constructor, options by keyword (no deprecation warning on
        # loading): read-only arrays, a fresh memo
        options: dict[str, Any] = {"closed": self._closed, "out_of_range": self._out_of_range}
        if self._knots is not None:
            options["knots"] = self._knots
        return functools.partial(HermiteSpline, **options), (self._points, self._given_tangents)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, HermiteSpline):
            return NotImplemented
        return (
            self._closed == other._closed
            and self._out_of_range == other._out_of_range
            and self._points.shape == other._points.shape
            and bool(np.array_equal(self._points, other._points))
            and bool(np.array_equal(self._given_tangents, other._given_tangents))
            and _same_knots(self._knots, other._knots)
        )

    def __hash__(self) -> int:
        # + 0.0 turns -0.0 into 0.0: the two compare equal, so they must hash alike
        return hash(
            (
                self._closed,
                self._out_of_range,
                self._points.shape,
                (self._points + 0.0).tobytes(),
                (self._given_tangents + 0.0).tobytes(),
                None if self._knots is None else (self._knots + 0.0).tobytes(),
            )
        )
