"""Tables 1 and 2 and the claims ledger, rebuilt from the result files.

The experiment chapters write ``<prefix>_metrics.csv`` (Max and AUC with 95%
intervals per method) and entries of ``claims.json``; this module reads them
back, so that the summary changes whenever an experiment's parameters do. A
domain whose file is missing is reported as missing, and a claim that no
chapter tested is listed as *not tested*, never dropped.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from .claims import CLAIMS, NOT_TESTED, VERDICTS

__all__ = ["TABLE1", "TABLE2", "PAPER", "TABLE_METHODS", "read_metrics", "build_table",
           "repeated_values", "ledger", "scorecard"]

#: Table columns -> the prefix of the result file that holds them.
TABLE1 = {"2D-MP-1": "2dmp1", "2D-MP-2": "2dmp2", "Two-Rooms": "tworooms",
          "RC(FO)": "parking_fo", "RC(PO)": "parking_po", "Acrobot": "acrobot"}
TABLE2 = {"Maze": "maze", "Pinball": "pinball"}
TABLE_METHODS = ["RL", "IRL", "TSC+Endpoints", "HIRL"]

#: The paper's printed (Max, AUC) values.
PAPER = {
    "2D-MP-1": {"RL": (0.984, 10.976), "IRL": (0.987, 299.556), "TSC+Endpoints": (1.830, 322.125), "HIRL": (1.835, 514.113)},
    "2D-MP-2": {"RL": (0.861, 15.440), "IRL": (0.861, 16.956), "TSC+Endpoints": (1.764, 14.07), "HIRL": (1.827, 28.632)},
    "Two-Rooms": {"RL": (1.090, 16.270), "IRL": (0.759, 16.270), "TSC+Endpoints": (1.751, 18.953), "HIRL": (1.577, 17.141)},
    "RC(FO)": {"RL": (0.911, 109.76), "IRL": (0.950, 299.556), "TSC+Endpoints": (0.991, 164.127), "HIRL": (0.965, 514.113)},
    "RC(PO)": {"RL": (0.311, 27.419), "IRL": (0.444, 33.128), "TSC+Endpoints": (0.934, 123.115), "HIRL": (0.958, 333.897)},
    "Acrobot": {"RL": (0.944, 3.447), "IRL": (0.920, 44.111), "TSC+Endpoints": (0.906, 20.935), "HIRL": (0.987, 65.512)},
    "Maze": {"RL": (0.960, 2.575), "IRL": (0.914, 3.575), "TSC+Endpoints": (0.944, -0.448), "HIRL": (0.924, 1.448)},
    "Pinball": {"RL": (0.481, 6.941), "IRL": (0.424, 10.904), "TSC+Endpoints": (0.793, 9.315), "HIRL": (0.722, 8.331)},
}


def read_metrics(results: Path, prefix: str) -> dict | None:
    """method -> {"max": (mean, low, high), "auc": (...), "n": n} or None if missing."""
    path = Path(results) / f"{prefix}_metrics.csv"
    if not path.exists():
        return None
    out = {}
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            f = {k: float(v) for k, v in row.items() if k != "method"}
            out[row["method"]] = {"max": (f["max_mean"], f["max_ci_low"], f["max_ci_high"]),
                                  "auc": (f["auc_mean"], f["auc_ci_low"], f["auc_ci_high"]),
                                  "n": int(f["n_seeds"])}
    return out


def build_table(results: Path, columns: dict) -> list[dict]:
    """One row per (domain, method) of ``TABLE_METHODS``: ours and the paper's.

    Missing domains or methods give rows with ``None`` measurements and
    ``missing=True``.
    """
    rows = []
    for domain, prefix in columns.items():
        met = read_metrics(results, prefix)
        for m in TABLE_METHODS:
            paper_max, paper_auc = PAPER[domain][m]
            ours = None if met is None else met.get(m)
            rows.append({
                "domain": domain, "method": m, "paper_max": paper_max, "paper_auc": paper_auc,
                "max": None if ours is None else ours["max"], "auc": None if ours is None else ours["auc"],
                "n_seeds": None if ours is None else ours["n"], "missing": ours is None,
            })
    return rows


def repeated_values(table: dict = PAPER) -> list[tuple[float, list[tuple[str, str, str]]]]:
    """Printed values that appear in more than one cell of the paper's tables.

    Returns ``[(value, [(domain, method, "Max"|"AUC"), ...]), ...]``: the AUC
    299.556 (IRL, 2D-MP-1 and RC(FO)) and 514.113 (HIRL, same two columns) look
    like copy errors; 16.270 (Two-Rooms RL and IRL) may be a coincidence.
    """
    seen: dict[float, list] = {}
    for domain, methods in table.items():
        for m, (mx, auc) in methods.items():
            seen.setdefault(auc, []).append((domain, m, "AUC"))
            seen.setdefault(mx, []).append((domain, m, "Max"))
    # Equal Max values of different methods in one column are plausible (0.861);
    # a value repeated across *domains*, or an AUC repeated at all, is suspicious.
    out = []
    for v, cells in seen.items():
        if len(cells) > 1 and (len({c[0] for c in cells}) > 1 or cells[0][2] == "AUC"):
            out.append((v, cells))
    return sorted(out, key=lambda x: -x[0])


def ledger(claims_path: Path) -> list[dict]:
    """Every claim C1..C16 with its entries; untested claims get verdict 'not tested'.

    A claim checked in several scopes gets an overall verdict: *reproduced* if
    every scope reproduced it, *not reproduced* if none did even partly, else *partly*.
    """
    entries = json.loads(Path(claims_path).read_text()) if Path(claims_path).exists() else []
    entries = [e for e in entries if e.get("verdict") != NOT_TESTED]
    for e in entries:
        if e.get("verdict") not in VERDICTS:
            raise ValueError(f"claim entry {e.get('id')}/{e.get('scope')} has verdict {e.get('verdict')!r}")
    out = []
    for cid, text in CLAIMS.items():
        mine = [e for e in entries if e["id"] == cid]
        if not mine:
            overall = NOT_TESTED
        else:
            v = {e["verdict"] for e in mine}
            if v == {"reproduced"}:
                overall = "reproduced"
            elif v == {"not reproduced"}:
                overall = "not reproduced"
            else:
                overall = "partly"
        out.append({"id": cid, "claim": text, "verdict": overall, "entries": mine})
    return out


def scorecard(ledger_rows: list[dict]) -> dict:
    """Counts of overall verdicts: reproduced, partly, not reproduced, not tested."""
    keys = list(VERDICTS) + [NOT_TESTED]
    return {k: int(np.sum([r["verdict"] == k for r in ledger_rows])) for k in keys}
