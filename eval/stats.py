"""The benchmark's statistics: Wilson intervals of rates, percentile bootstrap intervals, paired differences."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np

#: Bootstrap resamples per interval.
BOOTSTRAP = 2000


def wilson(k: int, n: int, z: float = 1.959964) -> list[float]:
    """Wilson score 95 % interval of a rate ``k / n``."""
    if n == 0:
        return [float("nan"), float("nan")]
    p = k / n
    den = 1 + z**2 / n
    c = (p + z**2 / (2 * n)) / den
    h = z * math.sqrt(p * (1 - p) / n + z**2 / (4 * n * n)) / den
    return [max(0.0, c - h), min(1.0, c + h)]


def bootstrap_ci(x: np.ndarray, stat, rng: np.random.Generator, n: int = BOOTSTRAP) -> list[float]:
    """Percentile bootstrap 95 % interval of ``stat(x)``."""
    x = np.asarray(x, dtype=float)
    if len(x) < 2:
        return [float("nan"), float("nan")]
    idx = rng.integers(0, len(x), size=(n, len(x)))
    vals = np.array([stat(x[i]) for i in idx])
    return [float(np.percentile(vals, 2.5)), float(np.percentile(vals, 97.5))]


def summarize(eps: list[dict], rng: np.random.Generator) -> dict:
    """The metrics of one (condition, controller) cell.

    A request the planner refused (``e["refused"]``) is counted apart (``requests``, ``refused``,
    ``refusal_rate``, ``refusals`` by limit, ``kicked_without_fall_rate`` over all requests); every other
    metric is over the kicked episodes (``episodes``, of which ``stepped`` after a step of the support foot).
    """
    requests = len(eps)
    limits = Counter(e.get("limit") for e in eps if e.get("refused"))
    eps = [e for e in eps if not e.get("refused")]
    n = len(eps)
    out: dict = {"requests": requests, "episodes": n, "refused": requests - n, "refusals": dict(limits)}
    out["refusal_rate"] = {"mean": (requests - n) / requests if requests else float("nan"),
                           "ci95": wilson(requests - n, requests)}  # fmt: skip
    standing = sum(not e["fell"] for e in eps)
    out["kicked_without_fall_rate"] = {"mean": standing / requests if requests else float("nan"),
                                       "ci95": wilson(standing, requests)}  # fmt: skip
    for key, field in (("success_rate", "success"), ("fall_rate", "fell"), ("ball_touched_rate", "ball_touched")):
        k = sum(e[field] for e in eps)
        out[key] = {"mean": k / n if n else float("nan"), "ci95": wilson(k, n)}
    for name, field in (("direction_error_deg", "direction_error_deg"), ("speed_error_pct", "speed_error_pct")):
        x = np.array([e[field] for e in eps], dtype=float)
        x = x[np.isfinite(x)]
        out[f"{name}_mean"] = {"mean": float(np.mean(x)) if len(x) else float("nan"),
                               "ci95": bootstrap_ci(x, np.mean, rng)}  # fmt: skip
        out[f"{name}_p95"] = {"mean": float(np.percentile(x, 95)) if len(x) else float("nan"),
                              "ci95": bootstrap_ci(x, lambda v: np.percentile(v, 95), rng)}  # fmt: skip
    x = np.array([e["foot_tracking_rmse_m"] for e in eps], dtype=float)
    out["foot_tracking_rmse_m"] = {"mean": float(np.mean(x)) if n else float("nan"),
                                   "ci95": bootstrap_ci(x, np.mean, rng)}  # fmt: skip
    out["controller_failures"] = int(sum(e["controller_failure"] for e in eps))
    out["stepped"] = int(sum(e.get("stepped", False) for e in eps))
    return out


def paired(base: list[dict], res: list[dict], rng: np.random.Generator) -> dict:
    """Paired differences (residual - model-based) over the same kicked episodes, with bootstrap intervals."""
    by_seed = {e["seed"]: e for e in base if not e.get("refused")}
    pairs = [(by_seed[e["seed"]], e) for e in res if e["seed"] in by_seed and not e.get("refused")]
    out = {"episodes": len(pairs)}
    for field in ("direction_error_deg", "speed_error_pct", "foot_tracking_rmse_m"):
        d = np.array([r[field] - b[field] for b, r in pairs], dtype=float)
        d = d[np.isfinite(d)]
        ci = bootstrap_ci(d, np.mean, rng)
        out[field] = {"mean": float(np.mean(d)) if len(d) else float("nan"), "ci95": ci,
                      "significant": bool(len(d) > 1 and (ci[0] > 0 or ci[1] < 0))}  # fmt: skip
    for field in ("fell", "success"):
        d = np.array([float(r[field]) - float(b[field]) for b, r in pairs])
        ci = bootstrap_ci(d, np.mean, rng)
        out[field] = {"mean": float(np.mean(d)) if len(d) else float("nan"), "ci95": ci,
                      "significant": bool(len(d) > 1 and (ci[0] > 0 or ci[1] < 0))}  # fmt: skip
    return out
