"""Reference values from scipy.stats for core/tests/it/stats_scipy.rs.

Reads the cases (JSON) from the file named by argv[1] and prints, for each, what
scipy computes with the method pathlab says it used (scipy's own choice where
the two agree; see the Rust test). Nothing here is pathlab's code.
"""
import json
import sys

import numpy as np
from scipy import special, stats

cases = json.load(open(sys.argv[1]))
out = {"scipy": __import__("scipy").__version__, "two_sample": [], "paired": [],
       "fisher": [], "wilson": []}

for c in cases["two_sample"]:
    a, b = np.array(c["a"]), np.array(c["b"])
    method = "exact" if c["exact"] else "asymptotic"
    mw = stats.mannwhitneyu(a, b, alternative="two-sided", method=method)
    auto = stats.mannwhitneyu(a, b, alternative="two-sided")
    na, nb = len(a), len(b)
    df = na + nb - 2
    pooled = np.sqrt(((na - 1) * a.var(ddof=1) + (nb - 1) * b.var(ddof=1)) / df)
    j = np.exp(special.gammaln(df / 2) - special.gammaln((df - 1) / 2)) / np.sqrt(df / 2)
    out["two_sample"].append({
        "u": float(mw.statistic), "p": float(mw.pvalue), "p_auto": float(auto.pvalue),
        "a12": float(mw.statistic) / (na * nb),
        "hedges_g": float(j * (a.mean() - b.mean()) / pooled),
    })

for c in cases["paired"]:
    a, b = np.array(c["a"]), np.array(c["b"])
    method = "exact" if c["exact"] else "asymptotic"
    w = stats.wilcoxon(a, b, zero_method="wilcox", correction=False,
                       alternative="two-sided", method=method)
    out["paired"].append({"w": float(w.statistic), "p": float(w.pvalue)})

for t in cases["fisher"]:
    out["fisher"].append(float(stats.fisher_exact(t).pvalue))

for k, n in cases["wilson"]:
    ci = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    out["wilson"].append([float(ci.low), float(ci.high)])

def finite(v):
    """NaN and infinities as null (JSON has neither)."""
    if isinstance(v, float):
        return v if np.isfinite(v) else None
    if isinstance(v, list):
        return [finite(x) for x in v]
    if isinstance(v, dict):
        return {k: finite(x) for k, x in v.items()}
    return v


json.dump(finite(out), sys.stdout, allow_nan=False)
