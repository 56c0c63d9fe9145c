"""The learning curve of a training run, from its CSV scalars, as a PNG.

The CSV logger writes ``<log_dir>/scalars/<name>.csv`` (rows ``step,value``, step =
high-level frames). :func:`write_learning_curve` draws the mean reward per goal
step, the SR of training episodes that finished (long series also as a running
mean), and the evaluation SR and SPL.
:func:`prune_scalars` drops rows past a checkpoint, so a resumed run logs no step twice.

>>> import tempfile, pathlib
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> (d / "scalars").mkdir()
>>> _ = (d / "scalars" / "reward.csv").write_text("64,0.1\\n128,0.3\\n")
>>> prune_scalars(d, 64)
>>> read_scalars(d)["reward"]
[(64, 0.1)]
"""

from __future__ import annotations

from pathlib import Path

SMOOTH = 8  # iterations in the running mean drawn over long series
CURVES = (("reward", "mean reward per goal step"), ("train_sr", "SR, training episodes"),
          ("eval_SR", "SR, evaluation"), ("eval_SPL", "SPL, evaluation"))


def read_scalars(log_dir: str | Path) -> dict[str, list[tuple[int, float]]]:
    """Return every scalar series under ``log_dir/scalars``."""
    out = {}
    for f in sorted((Path(log_dir) / "scalars").glob("*.csv")):
        rows = [line.split(",") for line in f.read_text().splitlines() if line.strip()]
        out[f.stem] = [(int(float(s)), float(v)) for s, v in rows]
    return out


def prune_scalars(log_dir: str | Path, last_step: int) -> None:
    """Drop the rows logged after ``last_step`` from every series under ``log_dir``."""
    for name, rows in read_scalars(log_dir).items():
        kept = [f"{s},{v}\n" for s, v in rows if s <= last_step]
        (Path(log_dir) / "scalars" / f"{name}.csv").write_text("".join(kept))


def write_learning_curve(log_dir: str | Path, path: str | Path) -> Path:
    """Draw the run's curves (see the module doc) into the PNG ``path``; return it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = read_scalars(log_dir)
    fig, axes = plt.subplots(1, len(CURVES), figsize=(4 * len(CURVES), 3.2))
    for ax, (name, title) in zip(axes, CURVES, strict=True):
        rows = series.get(name, [])
        steps, values = [s for s, _ in rows], [v for _, v in rows]
        if len(rows) > 2 * SMOOTH:  # raw values thin, a running mean over SMOOTH on top
            ax.plot(steps, values, lw=0.6, alpha=0.4)
            run = [sum(values[max(0, i - SMOOTH + 1):i + 1]) / min(i + 1, SMOOTH)
                   for i in range(len(values))]
            ax.plot(steps, run, lw=2, label=f"mean of last {SMOOTH}")
            ax.legend(fontsize=8)
        elif rows:
            ax.plot(steps, values, marker=".")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("high-level frames")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return Path(path)
