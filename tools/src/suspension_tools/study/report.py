"""The report of a study, written beside its results: per design the distribution of head-1 Wk
RMS and RMS force against each varied quantity (box plots), a percentile table and the worst
case of each design (``report.md`` and ``*.png``)."""
from __future__ import annotations

import math
import pathlib

import numpy as np

from ..cosim import DESIGNS

from .spec import PASSIVE

PERCENTILES = (5, 50, 95)
SHOWN = [("head1_wk_rms", "head-1 Wk RMS [m/s²]"), ("rms_force_n", "RMS force [N]")]
#: The percentile table: the simulated metrics and the analytic stationary ones.
TABLED = [SHOWN[0], ("analytic_head1_wk_rms", "head-1 Wk RMS, analytic"), ("head2_wk_rms", "head-2 Wk RMS"),
          SHOWN[1], ("analytic_rms_force_n", "RMS force, analytic")]


def _columns(table):
    return {n: table.column(n).to_pylist() for n in table.column_names}


def _fmt(x):
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.4g}"


def _bins(values, n=5):
    """Labels grouping a varied quantity: its values if they are names (road classes) or few,
    else n quantile bins."""
    if any(isinstance(x, str) for x in values):
        return [str(x) for x in values], sorted({str(x) for x in values})
    v = np.asarray(values, dtype=float)
    uniq = np.unique(v)
    if uniq.size <= 8:
        return [f"{x:.4g}" for x in v], [f"{x:.4g}" for x in uniq]
    edges = np.quantile(v, np.linspace(0, 1, n + 1))
    idx = np.clip(np.searchsorted(edges, v, side="right") - 1, 0, n - 1)
    names = [f"{edges[i]:.3g}–{edges[i + 1]:.3g}" for i in range(n)]
    return [names[i] for i in idx], names


def write_report(table, out_dir, title):
    """Writes report.md and the box plots; returns the path of report.md."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out = pathlib.Path(out_dir)
    c = _columns(table)
    n = len(c.get("key", []))
    ok = [i for i in range(n) if not c["error"][i]]
    order = [PASSIVE] + DESIGNS
    designs = sorted(set(c["design"]) if n else [], key=lambda d: (order.index(d) if d in order else len(order), d))
    varied = [k for k in c if k.startswith("param.")]
    for k in ("road_class", "speed_kmh", "seed"):
        if len(set(c[k])) > 1:
            varied.append(k)
    lines = [f"# Study {title}", "", f"{n} cases, {n - len(ok)} failed. Metrics after the start-up "
             "discard of each case; head-1 Wk RMS is ISO 2631-1 weighted (Wk).", ""]
    lines += ["## Percentiles", "", "| design | metric | cases | " +
              " | ".join(f"p{p}" for p in PERCENTILES) + " | max |", "|---|---|---|" +
              "---|" * (len(PERCENTILES) + 1)]
    for d in designs:
        rows = [i for i in ok if c["design"][i] == d]
        for m, label in TABLED:
            v = np.array([c[m][i] for i in rows], dtype=float)
            v = v[np.isfinite(v)]
            if v.size == 0:
                lines.append(f"| {d} | {label} | 0 |" + " – |" * (len(PERCENTILES) + 1))
                continue
            ps = np.percentile(v, PERCENTILES)
            lines.append(f"| {d} | {label} | {v.size} | " + " | ".join(_fmt(x) for x in ps) +
                         f" | {_fmt(v.max())} |")
    lines += ["", "## Worst case of each design (highest head-1 Wk RMS)", "",
              "| design | head-1 Wk RMS | RMS force [N] | case | " + " | ".join(varied) + " |",
              "|---|---|---|---|" + "---|" * len(varied)]
    for d in designs:
        rows = [i for i in ok if c["design"][i] == d]
        if not rows:
            continue
        w = max(rows, key=lambda i: c["head1_wk_rms"][i])
        lines.append(f"| {d} | {_fmt(c['head1_wk_rms'][w])} | {_fmt(c['rms_force_n'][w])} | "
                     f"`{c['key'][w]}` | " + " | ".join(_fmt(c[k][w]) if not isinstance(c[k][w], str)
                                                         else c[k][w] for k in varied) + " |")
    failed = [i for i in range(n) if c["error"][i]]
    if failed:
        lines += ["", "## Failed cases", "", "| design | case | error |", "|---|---|---|"]
        lines += [f"| {c['design'][i]} | `{c['key'][i]}` | {c['error'][i]} |" for i in failed[:50]]
    lines += ["", "## Distributions", ""]
    for k in varied:
        labels, order = _bins([c[k][i] for i in ok] if ok else [])
        fig, axes = plt.subplots(1, len(SHOWN), figsize=(6 * len(SHOWN), 4), squeeze=False)
        for ax, (m, label) in zip(axes[0], SHOWN):
            width = 0.8 / max(len(designs), 1)
            for j, d in enumerate(designs):
                data = [[c[m][i] for li, i in zip(labels, ok) if li == b and c["design"][i] == d]
                        for b in order]
                pos = [g + (j - (len(designs) - 1) / 2) * width for g in range(len(order))]
                if any(data):
                    bp = ax.boxplot([x if x else [math.nan] for x in data], positions=pos,
                                    widths=width * 0.9, patch_artist=True, manage_ticks=False)
                    for b in bp["boxes"]:
                        b.set_facecolor(f"C{j}")
                    ax.plot([], [], color=f"C{j}", lw=6, label=d)
            ax.set_xticks(range(len(order)), order, rotation=20, fontsize=8)
            ax.set_xlabel(k.removeprefix("param."))
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
        axes[0][0].legend(fontsize=8)
        fig.tight_layout()
        name = f"box_{k.removeprefix('param.').replace('.', '_')}.png"
        fig.savefig(out / name, dpi=100)
        plt.close(fig)
        lines += [f"![{k}]({name})", ""]
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
