"""The study's tables: one YAML file per table of the seed paper in ``conf/study/table/``.

A table file holds ``title``, ``paper_table`` (its key in ``conf/study/paper_values.yaml``),
``reference`` (the row every other row is compared with), optionally ``split`` (a split
the table always runs on, e.g. ``multifloor_val``), ``train_frames`` (the PPO budget
of its RL rows) and ``dose_axes`` (axis name -> what the ``dose`` of its rows on that
axis measures), and ``rows``: name -> row. A row holds ``eval`` (overrides of
``recipes/evaluate.py``) and, for a trained policy, ``train`` (overrides of
``recipes/train_ppo.py``); optionally ``label``, ``paper`` (its row in the paper's
table), ``vs`` (another reference row), ``needs`` (files it needs, e.g. a detector
checkpoint), ``blocked`` (why it cannot run yet) and ``dose`` (``[axis, curve, x]``: the
row is the point at ``x`` of a dose-response curve on one of the table's ``dose_axes``,
e.g. ``[miss, Corner, 0.2]`` for a miss rate of 0.2; or a list of such points, for a row
on several axes, such as the noisy detector at its default rates). A user adds a row by
adding an entry.

>>> t = load_table("frontier")
>>> t.reference, list(t.rows)[:2], t.rows["nearest"].eval[0]
('default', ['default', 'nearest'], 'policy=frontier_nearest')
>>> load_table("frontiers")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
ValueError: table='frontiers'; allowed: [...] or 'all'; did you mean 'frontier'?
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from pathlib import Path

from omegaconf import OmegaConf

TABLE_DIR = Path(__file__).resolve().parents[2] / "conf" / "study" / "table"
TABLE_FIELDS = ("title", "paper_table", "reference", "split", "train_frames", "dose_axes",
                "rows")
ROW_FIELDS = ("label", "paper", "eval", "train", "vs", "needs", "blocked", "dose")


@dataclass(frozen=True)
class Row:
    """One row of a table: an evaluation, after a training for a trained policy."""

    name: str
    eval: tuple[str, ...]
    train: tuple[str, ...] | None = None
    label: str = ""
    paper: str | None = None
    vs: str | None = None
    needs: tuple[str, ...] = ()
    blocked: str | None = None
    dose: tuple[tuple[str, str, float], ...] = ()  # its (axis, curve, x) dose-response points

    @property
    def is_rl(self) -> bool:
        """Whether the row evaluates a policy it trains first."""
        return self.train is not None


@dataclass(frozen=True)
class Table:
    """A table of the study: its rows and the row each is compared with."""

    name: str
    title: str
    paper_table: str | None
    reference: str
    rows: dict[str, Row]
    split: str | None = None
    train_frames: int = 2000
    dose_axes: dict[str, str] | None = None  # axis name -> what its x measures

    def reference_of(self, row: Row) -> str:
        """Return the name of the row ``row`` is compared with."""
        return row.vs or self.reference


def table_names(directory: Path = TABLE_DIR) -> list[str]:
    """Return the names of the table files in ``directory``, sorted."""
    return sorted(p.stem for p in directory.glob("*.yaml"))


def _unknown(where: str, keys: list[str], allowed: tuple[str, ...]) -> None:
    bad = [k for k in keys if k not in allowed]
    if bad:
        raise ValueError(f"{where}: unknown field {bad[0]!r}; allowed: {list(allowed)}")


def _strings(where: str, value: object) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ValueError(f"{where} must be a list of override strings, got {value!r}")
    return tuple(value)


def _dose_point(where: str, value: object, axes: object) -> tuple[str, str, float]:
    if not (isinstance(value, list) and len(value) == 3
            and all(isinstance(v, str) for v in value[:2])
            and isinstance(value[2], int | float) and not isinstance(value[2], bool)):
        raise ValueError(f"{where}: dose must be [axis, curve name, x], e.g. "
                         f"[miss, Corner, 0.2], or a list of them; got {value!r}")
    if not isinstance(axes, dict) or value[0] not in axes:
        raise ValueError(f"{where}: dose axis {value[0]!r} is not one of the table's "
                         f"dose_axes {list(axes or {})} (axis name -> what x measures, "
                         "e.g. dose_axes: {miss: miss rate})")
    return value[0], value[1], float(value[2])


def _doses(where: str, value: object, axes: object) -> tuple[tuple[str, str, float], ...]:
    if value is None:
        return ()
    several = isinstance(value, list) and bool(value) and all(isinstance(v, list) for v in value)
    return tuple(_dose_point(where, v, axes) for v in (value if several else [value]))


def parse_table(name: str, doc: dict) -> Table:
    """Return the :class:`Table` of a table file's content (a dict), checking its fields."""
    _unknown(f"table {name}", list(doc), TABLE_FIELDS)
    axes = doc.get("dose_axes")
    if axes is not None and not (isinstance(axes, dict)
                                 and all(isinstance(v, str) for v in axes.values())):
        raise ValueError(f"table {name}: dose_axes must map an axis name to what its x "
                         f"measures, e.g. {{miss: miss rate}}; got {axes!r}")
    rows = {}
    for row_name, r in (doc.get("rows") or {}).items():
        where = f"table {name}, row {row_name}"
        if not isinstance(r, dict) or "eval" not in r:
            raise ValueError(f"{where}: a row is a mapping with at least 'eval' (overrides)")
        _unknown(where, list(r), ROW_FIELDS)
        rows[row_name] = Row(
            row_name, _strings(f"{where}: eval", r["eval"]),
            None if r.get("train") is None else _strings(f"{where}: train", r["train"]),
            r.get("label") or row_name, r.get("paper"), r.get("vs"),
            _strings(f"{where}: needs", r.get("needs") or []), r.get("blocked"),
            _doses(where, r.get("dose"), doc.get("dose_axes")))
    if not rows:
        raise ValueError(f"table {name}: no rows")
    reference = doc.get("reference")
    for row in rows.values():
        ref = row.vs or reference
        if ref not in rows:
            raise ValueError(f"table {name}, row {row.name}: reference row {ref!r} is not a "
                             f"row; rows: {list(rows)}")
    return Table(name, doc.get("title", name), doc.get("paper_table"), reference, rows,
                 doc.get("split"), int(doc.get("train_frames", 2000)), doc.get("dose_axes"))


def load_table(name: str, directory: Path = TABLE_DIR) -> Table:
    """Return the table ``conf/study/table/<name>.yaml``; an unknown name is refused."""
    names = table_names(directory)
    if name not in names:
        near = difflib.get_close_matches(name, names, n=1)
        hint = f"; did you mean {near[0]!r}?" if near else ""
        raise ValueError(f"table={name!r}; allowed: {names} or 'all'{hint}")
    doc = OmegaConf.to_container(OmegaConf.load(directory / f"{name}.yaml"))
    return parse_table(name, doc)


def selected_tables(name: str, directory: Path = TABLE_DIR) -> list[Table]:
    """Return the tables ``table=<name>`` selects: one, or every table for ``all``."""
    names = table_names(directory) if name == "all" else [name]
    return [load_table(n, directory) for n in names]
