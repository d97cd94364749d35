"""A small SVG plotting module for the report: error distributions on a log10 axis.

No plotting library: the report must be self-contained and offline, and the plots it needs
are simple. :func:`error_strips` draws one horizontal strip per (quantity) row, each a
histogram of log10(rel_err) over the samples, binned at :data:`BIN` decades:

* bars: the number of samples per bin (height relative to the row's fullest bin), green
  where the samples agree, red where they are discrepant (stacked), blue for modelling
  differences (rows without a tolerance);
* a dashed red line at log10(tol) (a shaded band where tol varies per sample, e.g. qdd
  with tol x cond(B));
* exact zeros in a separate "0" bin left of the axis, non-finite errors in a "inf" bin
  right of it;
* at the right, the worst error and the number of discrepant samples.

Every text and attribute is XML-escaped here (robot names and quantities are data); the
result is a :class:`markupsafe.Markup` so that Jinja2's autoescaping leaves it as is.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from html import escape

import numpy as np
from markupsafe import Markup

#: Bin width in decades.
BIN = 0.25
#: Axis range in decades (extended on the right when errors are larger).
LO, HI = -18, 0

GOOD, BAD, MOD, AXIS, TOL = "#3a9a4a", "#d0342c", "#4a78c2", "#666", "#d0342c"


@dataclass(frozen=True)
class StripRow:
    """One row of the plot: the relative errors of one quantity over the samples.

    ``rel_err`` (N,) relative errors (0 and inf allowed, NaN ignored); ``bad`` (N,) True for a
    discrepant (or failed) sample; ``tol`` (N,) the tolerance of each sample, or None (modelling rows).
    """

    label: str
    rel_err: np.ndarray
    bad: np.ndarray
    tol: np.ndarray | None


def _e(text: object) -> str:
    return escape(str(text), quote=True)


def _fmt(x: float) -> str:
    if x == 0:
        return "0"
    if not math.isfinite(x):
        return "inf"
    return f"{x:.1e}"


@dataclass(frozen=True)
class _Layout:
    left: float = 110.0   # label column
    zero: float = 36.0    # the "0" bin and a gap
    plot: float = 560.0   # the decades
    inf: float = 36.0     # a gap and the "inf" bin
    right: float = 150.0  # worst error column
    row: float = 24.0
    top: float = 8.0
    bottom: float = 34.0

    @property
    def width(self) -> float:
        return self.left + self.zero + self.plot + self.inf + self.right


def _x(L: _Layout, lo: float, hi: float, decade: float) -> float:
    return L.left + L.zero + (decade - lo) / (hi - lo) * L.plot


def _range(rows: Sequence[StripRow]) -> tuple[float, float]:
    finite = [r.rel_err[np.isfinite(r.rel_err) & (r.rel_err > 0)] for r in rows]
    tols = [r.tol[np.isfinite(r.tol) & (r.tol > 0)] for r in rows if r.tol is not None]
    vals = np.concatenate([*finite, *tols]) if finite or tols else np.array([])
    hi = float(HI) if not len(vals) else max(float(HI), math.ceil(math.log10(vals.max()) + 1e-9))
    lo = float(LO) if not len(vals) else min(float(LO), math.floor(math.log10(vals.min())))
    return lo, hi


def _bars(L: _Layout, lo: float, hi: float, y0: float, r: StripRow) -> list[str]:
    e = r.rel_err[~np.isnan(r.rel_err)]
    bad = r.bad[~np.isnan(r.rel_err)]
    colour_ok = GOOD if r.tol is not None else MOD
    nb = round((hi - lo) / BIN)
    zero, inf = e == 0, ~np.isfinite(e)
    pos = ~zero & ~inf
    k = np.clip(((np.log10(e[pos]) - lo) / BIN).astype(int), 0, nb - 1) if pos.any() else np.array([], int)
    good_counts = np.bincount(k[~bad[pos]], minlength=nb)
    bad_counts = np.bincount(k[bad[pos]], minlength=nb)
    special = [(L.left + 2, L.zero - 14, zero), (L.left + L.zero + L.plot + 12, L.inf - 14, inf)]
    peak = max(int((good_counts + bad_counts).max(initial=0)), *(int(m.sum()) for _, _, m in special), 1)
    h = L.row - 6
    out = []
    bw = L.plot / nb

    def bar(x: float, w: float, n_good: int, n_bad: int, tip: str) -> None:
        y = y0 + L.row - 3
        for n, colour in ((n_good, colour_ok), (n_bad, BAD)):
            if n:
                hh = max(h * n / peak, 1.5)
                y -= hh
                out.append(f'<rect x="{x:.1f}" y="{y:.1f}" width="{w:.1f}" height="{hh:.1f}" fill="{colour}">'
                           f"<title>{_e(tip)}</title></rect>")

    for b in np.flatnonzero(good_counts + bad_counts):
        a = lo + b * BIN
        tip = f"{r.label}: {good_counts[b] + bad_counts[b]} samples in [1e{a:g}, 1e{a + BIN:g})" + (
            f", {bad_counts[b]} discrepant" if bad_counts[b] else "")
        bar(L.left + L.zero + b * bw + 0.3, bw - 0.6, int(good_counts[b]), int(bad_counts[b]), tip)
    for (x, w, m), what in zip(special, ("exactly 0", "non-finite")):
        if m.any():
            bar(x, w, int((m & ~bad).sum()), int((m & bad).sum()), f"{r.label}: {int(m.sum())} samples {what}")
    return out


def _tolerance(L: _Layout, lo: float, hi: float, y0: float, tol: np.ndarray) -> list[str]:
    t = tol[np.isfinite(tol) & (tol > 0)]
    if not len(t):
        return []
    a, b = math.log10(t.min()), math.log10(t.max())
    xa, xb = _x(L, lo, hi, a), _x(L, lo, hi, b)
    tip = f"tolerance {_fmt(t.min())}" if b - a < 1e-9 else f"tolerance {_fmt(t.min())} .. {_fmt(t.max())} (per sample)"
    out = []
    if xb - xa > 1:
        out.append(f'<rect x="{xa:.1f}" y="{y0 + 1:.1f}" width="{xb - xa:.1f}" height="{L.row - 2:.1f}" '
                   f'fill="{TOL}" fill-opacity="0.12"><title>{_e(tip)}</title></rect>')
    out.append(f'<line x1="{xb:.1f}" x2="{xb:.1f}" y1="{y0 + 1:.1f}" y2="{y0 + L.row - 1:.1f}" stroke="{TOL}" '
               f'stroke-width="1.5" stroke-dasharray="4 2"><title>{_e(tip)}</title></line>')
    return out


def error_strips(rows: Sequence[StripRow], *, title: str, label: str = "relative error") -> Markup:
    """The SVG of ``rows`` (one strip each) on a shared log10 axis; see the module docstring."""
    L = _Layout()
    lo, hi = _range(rows)
    height = L.top + L.row * len(rows) + L.bottom
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" class="strips" viewBox="0 0 {L.width:.0f} {height:.0f}" '
           f'width="{L.width:.0f}" height="{height:.0f}" role="img" aria-label="{_e(title)}">',
           f"<title>{_e(title)}</title>"]
    x0, x1 = _x(L, lo, hi, lo), _x(L, lo, hi, hi)
    y_axis = L.top + L.row * len(rows)
    for d in range(int(lo), int(hi) + 1):
        x = _x(L, lo, hi, d)
        major = d % 2 == 0
        out.append(f'<line x1="{x:.1f}" x2="{x:.1f}" y1="{L.top:.1f}" y2="{y_axis + (4 if major else 2):.1f}" '
                   f'stroke="{"#ddd" if major else "#eee"}"/>')
        if major:
            out.append(f'<text x="{x:.1f}" y="{y_axis + 15:.1f}" class="tick" text-anchor="middle">'
                       f'{"1" if d == 0 else f"1e{d}"}</text>')
    zx = L.left + 2 + (L.zero - 14) / 2
    ix = L.left + L.zero + L.plot + 12 + (L.inf - 14) / 2
    out.append(f'<text x="{zx:.1f}" y="{y_axis + 15:.1f}" class="tick" text-anchor="middle">0</text>')
    out.append(f'<text x="{ix:.1f}" y="{y_axis + 15:.1f}" class="tick" text-anchor="middle">inf</text>')
    out.append(f'<text x="{(x0 + x1) / 2:.1f}" y="{y_axis + 30:.1f}" class="axis" text-anchor="middle">'
               f"{_e(label)} (log scale)</text>")
    key = "worst · discrepant" if any(r.tol is not None for r in rows) else "worst"
    out.append(f'<text x="{L.width - L.right + 8:.1f}" y="{y_axis + 15:.1f}" class="tick">{key}</text>')
    for i, r in enumerate(rows):
        y0 = L.top + L.row * i
        if i % 2:
            out.append(f'<rect x="{L.left:.1f}" y="{y0:.1f}" width="{L.width - L.left - L.right:.1f}" '
                       f'height="{L.row:.1f}" fill="#f7f7f9"/>')
        out.append(f'<text x="{L.left - 8:.1f}" y="{y0 + L.row / 2 + 4:.1f}" class="label" text-anchor="end">'
                   f"{_e(r.label)}</text>")
        if r.tol is not None:
            out += _tolerance(L, lo, hi, y0, r.tol)
        out += _bars(L, lo, hi, y0, r)
        e = r.rel_err[~np.isnan(r.rel_err)]
        n_bad = int(r.bad[~np.isnan(r.rel_err)].sum())
        worst = _fmt(float(e.max())) if len(e) else "-"
        cls = "worst bad" if n_bad else "worst"
        stats = f"{worst} · {n_bad}/{len(e)}" if r.tol is not None else f"{worst} (modelling)"
        out.append(f'<text x="{L.width - L.right + 8:.1f}" y="{y0 + L.row / 2 + 4:.1f}" class="{cls}">'
                   f"{_e(stats)}</text>")
    out.append(f'<line x1="{L.left:.1f}" x2="{L.width - L.right:.1f}" y1="{y_axis:.1f}" y2="{y_axis:.1f}" '
               f'stroke="{AXIS}"/>')
    out.append("</svg>")
    return Markup("\n".join(out))
