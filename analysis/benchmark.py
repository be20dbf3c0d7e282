"""The objective benchmark's Table I (the companion benchmark's layout) and its figure, from trial records.

Input is the tidy table of `DIR/trials.csv` (one row per method x object x receiver).
Aggregation as the companion's: trial -> equal object means -> the method's figure.
Columns: SR (% successful), Tplan / Texec / Ttot (mean seconds over trials that have
the time), and the share (%) of trials whose first failure is each check. The
published rows (the companion's "Avg" split) are read from its Table I file and
printed beside ours, labelled as published figures.
"""
from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import pandas as pd

CHECKS = ("stability", "plan", "reach", "affordance", "safe")
TABLE_COLUMNS = ("SR", "Tplan", "Texec", "Ttot", "Fstab", "Fplan", "Freach", "Fafford", "Fsafe")
FAILURE_COLUMN = {"stability": "Fstab", "plan": "Fplan", "reach": "Freach", "affordance": "Fafford", "safe": "Fsafe"}
#: Our method that stands for each published one.
PUBLISHED_COUNTERPART = {"FC-Handover": "fc-handover", "Handover-VA": "handover-va",
                         "Contact-Handover": "contact-handover", "Intent-Handover": "FS"}
REQUIRED = ("method", "object", "receiver", "success", "first_failure", "plan_s", "exec_s")


def default_reference_path() -> Path:
    import protocols

    return Path(protocols.__file__).parent / "benchmark" / "r2handoversim_table1.json"


def check_trials(df: pd.DataFrame, where: str = "trials") -> pd.DataFrame:
    """The columns the table needs, with their types; errors name the column and row."""
    missing = [c for c in REQUIRED if c not in df.columns]
    if missing:
        raise ValueError(f"{where}: missing column(s) {', '.join(missing)}")
    bad = df.index[~df["first_failure"].isna() & ~df["first_failure"].isin(CHECKS)]
    if len(bad):
        raise ValueError(f"{where}: row {int(bad[0]) + 1}: first_failure {df.loc[bad[0], 'first_failure']!r} "
                         f"is not one of {', '.join(CHECKS)}")
    return df


def table_one(trials: pd.DataFrame) -> pd.DataFrame:
    """One row per method (in order of first appearance): SR, times and failure shares (%)."""
    df = check_trials(trials.copy())
    df["success"] = df["success"].astype(bool)
    df["Ttot"] = df["plan_s"] + df["exec_s"]
    for check, col in FAILURE_COLUMN.items():
        df[col] = (df["first_failure"] == check).astype(float)
    df["SR"] = df["success"].astype(float)
    per_object = df.groupby(["method", "object"], sort=False).agg(
        SR=("SR", "mean"), Tplan=("plan_s", "mean"), Texec=("exec_s", "mean"), Ttot=("Ttot", "mean"),
        **{c: (c, "mean") for c in FAILURE_COLUMN.values()}, trials=("SR", "size"))
    out = per_object.groupby(level="method", sort=False).agg(
        {**{c: "mean" for c in TABLE_COLUMNS}, "trials": "sum"})
    for c in ("SR", *FAILURE_COLUMN.values()):
        out[c] = 100.0 * out[c]
    out = out[[*TABLE_COLUMNS, "trials"]]
    out.index.name = "method"
    return out


def published_rows(reference: Path | None = None, split: str = "Avg") -> pd.DataFrame:
    """The companion's Table I rows of one split (published figures), one row per method."""
    p = Path(reference) if reference is not None else default_reference_path()
    data = json.loads(p.read_text(encoding="utf-8"))
    rows = [r for r in data["rows"] if r["split"] == split]
    if not rows:
        raise ValueError(f"{p}: no rows for split {split!r}")
    df = pd.DataFrame(rows).set_index("method")
    return df[list(TABLE_COLUMNS)].astype(float)


def _fmt(v: float, pct: bool) -> str:
    if v is None or (isinstance(v, float) and np.isnan(v)):
        return "-"
    return f"{v:.1f}" if pct else f"{v:.2f}"


def table_markdown(ours: pd.DataFrame, published: pd.DataFrame | None = None) -> str:
    """Table I as markdown: our rows, then the published rows labelled as such."""
    head = ["Method", "SR (%)", "Tplan (s)", "Texec (s)", "Ttot (s)", "Stab (%)", "Plan (%)", "Reach (%)",
            "Afford (%)", "Safe (%)", "Trials"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    order = ("SR", "Tplan", "Texec", "Ttot", "Fstab", "Fplan", "Freach", "Fafford", "Fsafe")
    pct = {"SR", "Fstab", "Fplan", "Freach", "Fafford", "Fsafe"}
    for m, r in ours.iterrows():
        cells = [_fmt(float(r[c]), c in pct) for c in order]
        lines.append(f"| {m} (this harness) | " + " | ".join(cells) + f" | {int(r['trials'])} |")
    if published is not None:
        for m, r in published.iterrows():
            cells = [_fmt(float(r[c]) if pd.notna(r[c]) else float("nan"), c in pct) for c in order]
            lines.append(f"| {m} (published, R2HandoverSim Table I, avg.) | " + " | ".join(cells) + " | - |")
    return "\n".join(lines) + "\n"


def figure_png(ours: pd.DataFrame, published: pd.DataFrame | None = None) -> bytes:
    """Stacked bars per method: success and the first-failure shares (%), ours and the published ones."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    parts = [("SR", "success", (0.45, 0.72, 0.48))] + [
        (FAILURE_COLUMN[c], c, col) for c, col in zip(CHECKS, [(0.93, 0.69, 0.38), (0.86, 0.37, 0.34),
                                                               (0.55, 0.55, 0.85), (0.78, 0.55, 0.78),
                                                               (0.55, 0.55, 0.55)])]
    labels = list(ours.index)
    frames = [ours]
    if published is not None:
        labels += [f"{m}\n(published)" for m in published.index]
        frames.append(published)
    data = pd.concat(frames)
    fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(labels) + 1.5), 4.2), dpi=120)
    x = np.arange(len(labels))
    bottom = np.zeros(len(labels))
    for col, name, colour in parts:
        v = np.nan_to_num(data[col].to_numpy(float))
        ax.bar(x, v, bottom=bottom, color=colour, edgecolor=(0.3, 0.3, 0.3), linewidth=0.5, label=name)
        bottom += v
    if published is not None:
        ax.axvline(len(ours) - 0.5, color=(0.4, 0.4, 0.4), linestyle="--", linewidth=0.8)
    ax.set_xticks(x, labels, rotation=45, ha="right", fontsize=8)
    ax.set_ylabel("trials (%)")
    ax.set_ylim(0, 100)
    ax.set_title("Objective benchmark: success and first failure per method", fontsize=10)
    ax.legend(fontsize=7, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.38))
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()
