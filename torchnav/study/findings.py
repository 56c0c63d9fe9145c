"""The paper's findings judged on the study's rows (spec: ``conf/study/findings.yaml``).

Each finding is tested by paired comparisons: the per-episode contrast ``sum(plus) -
sum(minus)`` of one metric over the episodes every row named holds, with an expected
sign (+1, -1, or 0 with a margin: an equivalence claim). A comparison's verdict at 95 %
uses the wider of its two intervals (over episodes; resampling houses): ``reproduced``
when the interval lies on the expected side (inside +-margin for sign 0),
``contradicted`` when it lies on the other side (wholly outside the margin),
``inconclusive`` otherwise, ``not run`` when a row has no results (or the rows share no
episode). For the fraction metrics (SR, SPL and their dynamic twins) the half-width is at
least the rule of three's ``3 R / n`` (:func:`~torchnav.study.row_results.rule_of_three`).
A finding is reproduced when all its comparisons are, contradicted when any is, not run when none
ran, and inconclusive otherwise.

>>> verdict(0.10, 0.05, 1), verdict(-0.10, 0.05, 1), verdict(0.01, 0.05, 1)
('reproduced', 'contradicted', 'inconclusive')
>>> verdict(0.0, 0.01, 0, 0.02), verdict(0.1, 0.01, 0, 0.02)
('reproduced', 'contradicted')
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from omegaconf import OmegaConf

from torchnav.study.row_results import (
    FRACTIONS,
    METRIC_KEYS,
    RowData,
    contrast,
    rule_of_three,
)

FINDINGS = Path(__file__).resolve().parents[2] / "conf" / "study" / "findings.yaml"
COMPARISON_FIELDS = ("plus", "minus", "metric", "sign", "margin")


@dataclass(frozen=True)
class Comparison:
    """A paired contrast of rows (``"<table>/<row>"``) expected to have ``sign``."""

    plus: tuple[str, ...]
    minus: tuple[str, ...]
    metric: str
    sign: int
    margin: float = 0.0

    def text(self) -> str:
        """Return the comparison as ``A - B`` (``A + D - B - C`` for an interaction)."""
        return " + ".join(self.plus) + " - " + " - ".join(self.minus)


@dataclass(frozen=True)
class Finding:
    """A claim of the paper and the comparisons that test it."""

    id: str
    claim: str
    tests: tuple[Comparison, ...]


def parse_findings(doc: list) -> list[Finding]:
    """Return the findings of a spec (a list of ``{id, claim, tests}``), checking fields."""
    out = []
    for f in doc:
        tests = []
        for t in f["tests"]:
            bad = [k for k in t if k not in COMPARISON_FIELDS]
            if bad:
                raise ValueError(f"finding {f['id']}: unknown field {bad[0]!r}; allowed: "
                                 f"{list(COMPARISON_FIELDS)}")
            if t["metric"] not in METRIC_KEYS:
                raise ValueError(f"finding {f['id']}: metric={t['metric']!r}; allowed: "
                                 f"{list(METRIC_KEYS)}")
            if t["sign"] not in (-1, 0, 1):
                raise ValueError(f"finding {f['id']}: sign={t['sign']!r}; allowed: -1, 0, 1")
            tests.append(Comparison(tuple(t["plus"]), tuple(t["minus"]), t["metric"],
                                    int(t["sign"]), float(t.get("margin", 0.0))))
        out.append(Finding(str(f["id"]), f["claim"], tuple(tests)))
    return out


def load_findings(path: Path = FINDINGS) -> list[Finding]:
    """Return the findings of a spec file."""
    return parse_findings(OmegaConf.to_container(OmegaConf.load(path)))


def verdict(mean: float, half_width: float, sign: int, margin: float = 0.0) -> str:
    """Return the verdict on a contrast of ``mean`` +- ``half_width`` expected to have
    ``sign`` (0: to lie within +-``margin``)."""
    lo, hi = mean - half_width, mean + half_width
    if sign == 0:
        if -margin < lo and hi < margin:
            return "reproduced"
        return "contradicted" if lo > margin or hi < -margin else "inconclusive"
    if lo * sign > 0 and hi * sign > 0:
        return "reproduced"
    return "contradicted" if lo * sign < 0 and hi * sign < 0 else "inconclusive"


def judge_comparison(c: Comparison, rows: dict[str, RowData]) -> dict:
    """Return a comparison's measured contrast, its test and its verdict."""
    missing = [r for r in (*c.plus, *c.minus) if r not in rows]
    line = {"comparison": c.text(), "metric": c.metric, "expected": c.sign,
            "margin": c.margin}
    if missing:
        return {**line, "verdict": "not run", "missing": missing}
    terms = [(1.0, rows[r]) for r in c.plus] + [(-1.0, rows[r]) for r in c.minus]
    try:
        stats = contrast(terms, METRIC_KEYS[c.metric])
    except ValueError:  # partial runs that hold disjoint episodes
        return {**line, "verdict": "not run", "missing": [], "reason": "no shared episode"}
    half = max(stats["ci"], stats.get("ci_house", 0.0))
    if c.metric in FRACTIONS:
        stats["ci_floor"] = rule_of_three(max(len(c.plus), len(c.minus)),
                                          stats["episodes"])
        half = max(half, stats["ci_floor"])
    return {**line, **stats, "verdict": verdict(stats["mean"], half, c.sign, c.margin)}


def finding_verdict(verdicts: list[str]) -> str:
    """Return a finding's verdict from its comparisons' verdicts."""
    ran = [v for v in verdicts if v != "not run"]
    if not ran:
        return "not run"
    if "contradicted" in ran:
        return "contradicted"
    return "reproduced" if len(ran) == len(verdicts) and set(ran) == {"reproduced"} \
        else "inconclusive"


def judge_findings(findings: list[Finding], rows: dict[str, RowData]) -> list[dict]:
    """Return, per finding, its claim, its comparisons judged and its verdict."""
    out = []
    for f in findings:
        tests = [judge_comparison(c, rows) for c in f.tests]
        out.append({"id": f.id, "claim": f.claim, "tests": tests,
                    "verdict": finding_verdict([t["verdict"] for t in tests])})
    return out


def findings_markdown(judged: list[dict]) -> str:
    """Return the judged findings as markdown: a line per finding, one per comparison."""
    lines = []
    for f in judged:
        lines.append(f"- **({f['id']}) {f['claim']}**: {f['verdict']}")
        for t in f["tests"]:
            want = {1: "> 0", -1: "< 0", 0: f"within ±{t['margin']:g}"}[t["expected"]]
            if t["verdict"] == "not run":
                why = t.get("reason") or f"no results for {', '.join(t['missing'])}"
                lines.append(f"  - {t['metric']} {t['comparison']} (expected {want}): not run "
                             f"({why})")
                continue
            house = f", houses ± {t['ci_house']:.3f}" if "ci_house" in t else ""
            if t.get("ci_floor", 0.0) > max(t["ci"], t.get("ci_house", 0.0)):
                house += f", at least ± {t['ci_floor']:.3f} by the rule of three"
            lines.append(f"  - {t['metric']} {t['comparison']} = {t['mean']:+.3f} (95 % ± "
                         f"{t['ci']:.3f}{house}; sign test {t['won']}:{t['lost']}, p = "
                         f"{'n/a' if t['p'] is None else t['p']}; {t['episodes']} episodes), "
                         f"expected {want}: "
                         f"{t['verdict']}")
    return "\n".join(lines)
