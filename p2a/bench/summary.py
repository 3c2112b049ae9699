"""Merge per-job benchmark outputs; markdown tables, JSON aggregates and figures.

Everything here reads the flat rows of :mod:`p2a.bench.runner` (as dicts, straight from the
per-case CSVs), so one job's output and a merged multirun are summarised the same way.
"""

from __future__ import annotations

import csv
import json
import math
from collections import defaultdict
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from p2a.datasets.lasa import MIXED_PREFIX

#: Table order (methods not listed come after, alphabetically).
METHOD_ORDER = ("geogp_paper", "geogp", "cartesian_gp", "procrustes_replay", "dmp")
HALVES = ("dev", "test")
INT_COLUMNS = {"reference", "demo", "k", "horizon", "n_common", "steps", "rank", "library_size",
               "matched_length"}
BOOL_COLUMNS = {"oracle_goal", "correct", "ambiguous", "committed", "unknown"}
STRING_COLUMNS = {"method", "label", "case_id", "shape", "half", "stop_reason", "error",
                  "predicted"}


# ----------------------------------------------------------------------------- CSV I/O

def write_csv(path, rows: list[dict]) -> None:
    """Rows (dicts) -> CSV; the header is the union of keys in first-seen order."""
    keys: list[str] = []
    for row in rows:
        for k in row:
            if k not in keys:
                keys.append(k)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for row in rows:
            w.writerow({k: _fmt(row.get(k, "")) for k in keys})


def _fmt(v):
    if isinstance(v, float):
        return repr(v)
    return v


def _parse(key: str, value: str):
    if key in STRING_COLUMNS:
        return value
    if key in BOOL_COLUMNS:
        return value.strip().lower() in ("true", "1")
    if value == "":
        return float("nan") if key not in INT_COLUMNS else 0
    try:
        return int(value) if key in INT_COLUMNS else float(value)
    except ValueError:
        return value


def read_csv(path) -> list[dict]:
    with open(path, newline="") as fh:
        return [{k: _parse(k, v) for k, v in row.items()} for row in csv.DictReader(fh)]


def find_outputs(roots: Iterable, name: str) -> list[Path]:
    """Every file called ``name`` under the ``roots`` (files or folders), sorted."""
    found: set[Path] = set()
    for root in roots:
        root = Path(root)
        if root.is_file() and root.name == name:
            found.add(root.resolve())
        elif root.is_dir():
            found.update(p.resolve() for p in root.rglob(name))
    return sorted(found)


def merge_rows(paths: Iterable, key=("method", "case_id")) -> list[dict]:
    """Concatenate CSVs; a (method, case) seen twice keeps the later file's row."""
    merged: dict[tuple, dict] = {}
    for path in paths:
        for row in read_csv(path):
            merged[tuple(row.get(k) for k in key)] = row
    return list(merged.values())


# ----------------------------------------------------------------------------- aggregates

def _finite(values) -> np.ndarray:
    a = np.asarray([v for v in values if isinstance(v, (int, float))], dtype=float)
    return a[np.isfinite(a)]


def stats(values) -> dict:
    """median, 90th percentile, mean and counts of the finite values."""
    a = _finite(values)
    n_all = len(list(values)) if not isinstance(values, np.ndarray) else len(values)
    if len(a) == 0:
        return {"median": float("nan"), "p90": float("nan"), "mean": float("nan"),
                "n": 0, "n_all": n_all}
    return {"median": float(np.median(a)), "p90": float(np.percentile(a, 90)),
            "mean": float(np.mean(a)), "n": int(len(a)), "n_all": n_all}


def methods_in(rows) -> list[str]:
    """Methods present, in table order; a variant ``name[...]`` follows its base method."""
    present = {r["method"] for r in rows}

    def key(m):
        base = m.split("[", 1)[0]
        rank = METHOD_ORDER.index(base) if base in METHOD_ORDER else len(METHOD_ORDER)
        return (rank, base, m != base, m)

    return sorted(present, key=key)


def _labels(rows) -> dict[str, str]:
    return {r["method"]: r.get("label") or r["method"] for r in rows}


def _group(rows, *keys):
    out = defaultdict(list)
    for r in rows:
        out[tuple(r[k] for k in keys)].append(r)
    return out


def aggregate(rows: list[dict], class_rows: list[dict] | None = None) -> dict:
    """All the numbers the tables and plots show, as plain JSON-able dicts."""
    class_rows = class_rows or []
    out: dict = {"methods": methods_in(rows) if rows else [], "labels": _labels(rows),
                 "fractions": sorted({r["fraction"] for r in rows}),
                 "jitter": sorted({r["jitter"] for r in rows}),
                 "halves": [h for h in HALVES if any(r["half"] == h for r in rows)],
                 "completion": {}, "classification": {}}
    for (method, half), group in _group(rows, "method", "half").items():
        entry = out["completion"].setdefault(method, {}).setdefault(half, {})
        entry["shapes"] = sorted({r["shape"] for r in group})
        entry["cases"] = len(group)
        entry["failures"] = sum(1 for r in group if r.get("error"))
        for metric in ("E", "shape_error", "endpoint_error", "endpoint_rel", "time_s"):
            entry[metric] = stats([r[metric] for r in group])
        se = _finite([r["shape_error"] for r in group])
        entry["blowups"] = float(np.mean(se > 1.0)) if len(se) else float("nan")
        entry["by_shape"] = {shape: stats([r["shape_error"] for r in g])["median"]
                             for (shape,), g in sorted(_group(group, "shape").items())}
        by_f = _group(group, "fraction")
        entry["by_fraction"] = {
            repr(f): {m: stats([r[m] for r in g]) for m in
                      ("E", "shape_error", "endpoint_error", "endpoint_rel")}
            for (f,), g in sorted(by_f.items())}
        by_fj = _group(group, "fraction", "jitter")
        entry["by_fraction_jitter"] = {
            f"{f!r}|{j!r}": stats([r["shape_error"] for r in g])
            for (f, j), g in sorted(by_fj.items())}
    if class_rows:
        out["class_fractions"] = sorted({r["fraction"] for r in class_rows})
        out["class_labels"] = _labels(class_rows)
    for (method, half, f), group in _group(class_rows, "method", "half", "fraction").items():
        ok = [bool(r["correct"]) for r in group]
        entry = out["classification"].setdefault(method, {}).setdefault(half, {})
        committed = [not bool(r["ambiguous"]) and not r.get("unknown") and not r.get("error")
                     for r in group]
        entry[repr(f)] = {"top1": float(np.mean(ok)) if ok else float("nan"), "n": len(ok),
                          "library_size": int(max(r.get("library_size", 0) for r in group)),
                          "ambiguous": float(np.mean([bool(r["ambiguous"]) for r in group])),
                          # a committed classification: a skill chosen, neither ambiguous
                          # nor unknown to the library's open-set rule
                          "commit_rate": float(np.mean(committed)) if ok else float("nan"),
                          "committed_correct": float(np.mean([c and o for c, o in zip(committed, ok)]))
                          if ok else float("nan"),
                          "failures": sum(1 for r in group if r.get("error"))}
    out["goals"] = goals(out)
    out["paired"] = paired(rows)
    return out


def paired(rows: list[dict], model: str = "geogp", peer: str = "procrustes_replay") -> dict:
    """Per half and fraction: on how many prompts both methods scored, the share on which
    ``model``'s shape error is lower than ``peer``'s, and the two-sided sign test's p-value
    (ties left out). Empty when either method is missing.

    >>> rows = [dict(method=m, case_id=str(i), half="dev", fraction=0.3, shape_error=e + i)
    ...         for i in range(4) for m, e in (("geogp", 0.1), ("procrustes_replay", 0.2))]
    >>> paired(rows)["dev"]["0.3"]["lower"], round(paired(rows)["dev"]["0.3"]["p"], 3)
    (1.0, 0.125)
    """
    from scipy.stats import binomtest

    ours = {r["case_id"]: r for r in rows if r["method"] == model}
    theirs = {r["case_id"]: r for r in rows if r["method"] == peer}
    out: dict = {}
    for cid in sorted(set(ours) & set(theirs)):
        a, b = ours[cid]["shape_error"], theirs[cid]["shape_error"]
        if not (math.isfinite(a) and math.isfinite(b)):
            continue
        cell = out.setdefault(ours[cid]["half"], {}).setdefault(repr(float(ours[cid]["fraction"])),
                                                               {"n": 0, "wins": 0, "ties": 0})
        cell["n"] += 1
        cell["wins"] += a < b
        cell["ties"] += a == b
    for cells in out.values():
        for cell in cells.values():
            decided = cell["n"] - cell["ties"]
            cell["lower"] = cell["wins"] / cell["n"]
            cell["p"] = float(binomtest(cell["wins"], decided).pvalue) if decided else 1.0
    return out


def goals(agg: dict, model="geogp", fractions=(0.3, 0.5), factor=0.2,
          class_fraction=0.5, class_target=0.9) -> dict:
    """Issue 3's goals, checked per half: GeoGP default's median shape error <= Procrustes
    replay's and <= ``factor`` x Cartesian GP's at ``fractions``; top-1 >= ``class_target``
    at ``class_fraction``."""
    res: dict = {}
    comp = agg["completion"]

    def med(method, half, f):
        try:
            return comp[method][half]["by_fraction"][repr(float(f))]["shape_error"]["median"]
        except KeyError:
            return float("nan")

    for half in agg["halves"]:
        checks = []
        for f in fractions:
            g, p, c = med(model, half, f), med("procrustes_replay", half, f), \
                med("cartesian_gp", half, f)
            checks.append({"what": f"shape error vs ProcrustesReplay at f={f:g}", "value": g,
                           "bound": p, "ok": _le(g, p)})
            checks.append({"what": f"shape error vs {factor:g} x CartesianGP at f={f:g}",
                           "value": g, "bound": factor * c if math.isfinite(c) else c,
                           "ok": _le(g, factor * c)})
        for method in ("geogp", "geogp_paper"):
            try:
                top1 = agg["classification"][method][half][repr(float(class_fraction))]["top1"]
            except KeyError:
                continue
            checks.append({"what": f"top-1 skill accuracy ({method}) at f={class_fraction:g}",
                           "value": top1, "bound": class_target, "ok": top1 >= class_target})
        res[half] = checks
    return res


def _le(a, b):
    if not (math.isfinite(a) and math.isfinite(b)):
        return None
    return bool(a <= b)


# ----------------------------------------------------------------------------- markdown

def _num(x, digits=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    if abs(x) >= 100:
        return f"{x:.0f}"
    return f"{x:.{digits}g}" if abs(x) < 0.01 else f"{x:.{digits}f}"


_INTRO = (
    "Cross-demo protocol on LASA: fit on one demonstration of a shape, complete another "
    "demonstration of the same shape after a random similarity (rotation, scale "
    "0.5–2, shift), cut at a fraction of its arc length. The tables hold the single-shape "
    "sets (the mixed `Multi_Models` sets, when run, are reported apart at the end). "
    "Cells are **median / 90th percentile** over cases (clean and jittered prompts "
    "pooled). *Shape error* = mean distance between the arc-length-resampled true and "
    "predicted continuations ÷ the true continuation's length. Methods marked *oracle "
    "goal* are given the true end point.")


def markdown(agg: dict, title: str = "Benchmark summary") -> str:
    """The summary tables (median / 90th percentile) as markdown."""
    lines = [f"# {title}", "", _INTRO, ""]
    for half in agg["halves"]:
        lines += _completion_section(agg, half)
    lines += _classification_section(agg) + _goals_section(agg) + _paired_section(agg)
    return "\n".join(lines)


def _rows_per_method(agg: dict, half: str):
    """(label, entry) of every method with completion results on ``half``."""
    comp, labels = agg["completion"], agg["labels"]
    for m in agg["methods"]:
        e = comp.get(m, {}).get(half)
        if e is not None:
            yield labels.get(m, m), e


def _completion_section(agg: dict, half: str) -> list[str]:
    comp, labels, fr = agg["completion"], agg["labels"], agg["fractions"]
    any_m = next((m for m in agg["methods"] if half in comp.get(m, {})), None)
    if any_m is None:
        return []
    shapes = comp[any_m][half]["shapes"]
    lines = [f"## {half} half ({len(shapes)} shapes)", "", "Shape error by prompt fraction:", "",
             "| method | " + " | ".join(f"f = {f:g}" for f in fr) + " | cases | failed |",
             "|---|" + "---|" * (len(fr) + 2)]
    for label, e in _rows_per_method(agg, half):
        cells = []
        for f in fr:
            s = e["by_fraction"].get(repr(f), {}).get("shape_error")
            cells.append(f"{_num(s['median'])} / {_num(s['p90'])}" if s else "–")
        lines.append(f"| {label} | " + " | ".join(cells) + f" | {e['cases']} | {e['failures']} |")
    lines += ["", "All fractions pooled (*blow-ups*: cases with shape error > 1):", "",
              "| method | E (m) | endpoint error (m) | endpoint ÷ length | ms / prediction "
              "| blow-ups |", "|---|---|---|---|---|---|"]
    for label, e in _rows_per_method(agg, half):
        cells = [f"{_num(e[k]['median'])} / {_num(e[k]['p90'])}"
                 for k in ("E", "endpoint_error", "endpoint_rel")]
        t = e["time_s"]
        cells.append(f"{_num(1e3 * t['median'])} / {_num(1e3 * t['p90'])}")
        cells.append(f"{100 * e['blowups']:.1f} %" if math.isfinite(e["blowups"]) else "–")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    if len(agg["jitter"]) > 1:
        js = agg["jitter"]
        head = [f"f = {f:g}, jitter {1e3 * j:g} mm" for f in fr for j in js]
        lines += ["", "Median shape error, clean vs jittered prompts:", "",
                  "| method | " + " | ".join(head) + " |", "|---|" + "---|" * len(head)]
        for label, e in _rows_per_method(agg, half):
            cells = [_num(e["by_fraction_jitter"].get(f"{f!r}|{j!r}", {}).get("median"))
                     for f in fr for j in js]
            lines.append(f"| {label} | " + " | ".join(cells) + " |")
    present = [m for m in agg["methods"] if half in comp.get(m, {})]
    lines += ["", "<details><summary>Median shape error per shape (all fractions)</summary>",
              "", "| shape | " + " | ".join(labels.get(m, m) for m in present) + " |",
              "|---|" + "---|" * len(present)]
    for shape in shapes:
        cells = [_num(comp[m][half]["by_shape"].get(shape, float("nan"))) for m in present]
        lines.append(f"| {shape} | " + " | ".join(cells) + " |")
    return lines + ["", "</details>", ""]


def _classification_rows(agg: dict, cell, tail=lambda e: "") -> list[str]:
    """One row per (library model, half); ``cell(entry, fraction)`` gives each fraction's
    cell, ``tail(entry)`` what follows them."""
    cls, cf = agg["classification"], agg.get("class_fractions", [])
    clabels = agg.get("class_labels", agg["labels"])
    lines = []
    for m in [m for m in agg["methods"] if m in cls] + sorted(set(cls) - set(agg["methods"])):
        for half in HALVES:
            e = cls[m].get(half)
            if e:
                lines.append(f"| {clabels.get(m, m)} | {half} | "
                             + " | ".join(cell(e, f) for f in cf) + " |" + tail(e))
    return lines


def _classification_section(agg: dict) -> list[str]:
    if not agg["classification"]:
        return []
    cf = agg.get("class_fractions", [])

    def top1(e, f):
        return f"{100 * e[repr(f)]['top1']:.1f} %" if repr(f) in e else "–"

    def committed(e, f):
        if repr(f) not in e or "commit_rate" not in e[repr(f)]:
            return "–"
        return f"{100 * e[repr(f)]['committed_correct']:.1f} % / {100 * e[repr(f)]['commit_rate']:.1f} %"

    def sizes(e):
        return f" {max(v['library_size'] for v in e.values())} | {sum(v['n'] for v in e.values())} |"

    top_rows = _classification_rows(agg, top1, sizes)
    return (["## Skill classification", "",
             "Top-1 accuracy of a one-demo-per-shape skill library on the same prompts "
             "(the other demonstrations of each shape, moved), by prompt fraction:", "",
             "| library model | half | " + " | ".join(f"f = {f:g}" for f in cf)
             + " | library | prompts |", "|---|---|" + "---|" * (len(cf) + 2)] + top_rows
            + ["", "Committed classifications (a skill chosen, the best two not within the "
               "ambiguity margin, and the best fit good enough for the library's open-set "
               "rule): share of prompts committed *correctly* / share committed at all — the "
               "rest are held as ambiguous or unknown:", "",
               "| library model | half | " + " | ".join(f"f = {f:g}" for f in cf) + " |",
               "|---|---|" + "---|" * len(cf)] + _classification_rows(agg, committed) + [""])


def _goals_section(agg: dict) -> list[str]:
    if not agg.get("goals"):
        return []
    lines = ["## Goals (issue 3)", "", "| half | goal | GeoGP | bound | met |", "|---|---|---|---|---|"]
    for half, checks in agg["goals"].items():
        for c in checks:
            met = {True: "yes", False: "**no**", None: "n/a"}[c["ok"]]
            lines.append(f"| {half} | {c['what']} | {_num(c['value'], 4)} | "
                         f"{_num(c['bound'], 4)} | {met} |")
    return lines + [""]


def _paired_section(agg: dict) -> list[str]:
    pairs = agg.get("paired") or {}
    if not pairs:
        return []
    lines = ["## GeoGP default against ProcrustesReplay, prompt by prompt", "",
             "The goals compare medians; the same prompts compared one by one: the share on which "
             "GeoGP default's shape error is lower, and the two-sided sign test's p-value (ties "
             "left out).", "", "| half | f | prompts | GeoGP lower | sign test p |",
             "|---|---|---|---|---|"]
    for half in HALVES:
        for f, e in sorted((pairs.get(half) or {}).items(), key=lambda kv: float(kv[0])):
            lines.append(f"| {half} | {float(f):g} | {e['n']} | {100 * e['lower']:.0f} % | "
                         f"{e['p']:.2g} |")
    return lines + [""]


def write_json(path, obj) -> None:
    def clean(o):
        if isinstance(o, float) and not math.isfinite(o):
            return None
        if isinstance(o, dict):
            return {str(k): clean(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [clean(v) for v in o]
        if isinstance(o, (np.floating, np.integer)):
            return clean(o.item())
        return o

    Path(path).write_text(json.dumps(clean(obj), indent=2))


# ----------------------------------------------------------------------------- figures

def plot_error_vs_fraction(agg: dict, path, metric: str = "shape_error") -> None:
    """Median (solid) and 90th percentile (dashed) ``metric`` against prompt fraction."""
    import matplotlib.pyplot as plt

    halves = agg["halves"] or ["dev"]
    fig, axes = plt.subplots(1, len(halves), figsize=(5.5 * len(halves), 4.2), squeeze=False,
                             sharey=True)
    for ax, half in zip(axes[0], halves):
        for i, m in enumerate(agg["methods"]):
            e = agg["completion"].get(m, {}).get(half)
            if e is None:
                continue
            fs = [f for f in agg["fractions"] if repr(f) in e["by_fraction"]]
            med = [e["by_fraction"][repr(f)][metric]["median"] for f in fs]
            p90 = [e["by_fraction"][repr(f)][metric]["p90"] for f in fs]
            color = f"C{i}"
            ax.plot(fs, med, "o-", color=color, label=agg["labels"].get(m, m))
            ax.plot(fs, p90, "--", color=color, alpha=0.6)
        ax.set_yscale("log")
        ax.set_xlabel("prompt fraction (of arc length)")
        ax.set_title(f"{half} half")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel(f"{metric.replace('_', ' ')} (median solid, p90 dashed)")
    axes[0][-1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_classification(agg: dict, path) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4))
    labels = agg.get("class_labels", agg["labels"])
    for i, (m, by_half) in enumerate(sorted(agg["classification"].items())):
        for half, style in zip(HALVES, ("o-", "s--")):
            e = by_half.get(half)
            if not e:
                continue
            fs = sorted(float(f) for f in e)
            ax.plot(fs, [100 * e[repr(f)]["top1"] for f in fs], style, color=f"C{i}",
                    label=f"{labels.get(m, m)} ({half}): top-1")
            if all("committed_correct" in e[repr(f)] for f in fs):
                ax.plot(fs, [100 * e[repr(f)]["committed_correct"] for f in fs], style, color=f"C{i}",
                        alpha=0.45, label="… committed correctly")
    ax.axhline(90, color="grey", lw=0.8, ls=":")
    ax.set_xlabel("prompt fraction (of arc length)")
    ax.set_ylabel("top-1 accuracy (%)")
    ax.set_ylim(0, 101)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def merge_galleries(paths: Iterable) -> dict:
    """Merge ``gallery.json`` files into
    ``{"cases": {id: {...}}, "predictions": {method: {id: xy}}, "labels": {method: label}}``."""
    merged: dict = {"cases": {}, "predictions": {}, "labels": {}}
    for p in paths:
        g = json.loads(Path(p).read_text())
        merged["cases"].update(g.get("cases", {}))
        merged["labels"].update(g.get("labels", {}))
        for m, preds in g.get("predictions", {}).items():
            merged["predictions"].setdefault(m, {}).update(preds)
    return merged


def plot_gallery(gallery: dict, path, max_cases: int = 12) -> None:
    """One panel per example case: prompt, true continuation, every method's prediction."""
    import matplotlib.pyplot as plt

    ids = sorted(gallery["cases"])[:max_cases]
    if not ids:
        return
    methods = [m for m in METHOD_ORDER if m in gallery["predictions"]] + sorted(
        set(gallery["predictions"]) - set(METHOD_ORDER))
    ncol = min(4, len(ids))
    nrow = int(math.ceil(len(ids) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 3.4 * nrow), squeeze=False)
    for ax in axes.flat[len(ids):]:
        ax.axis("off")
    for ax, cid in zip(axes.flat, ids):
        c = gallery["cases"][cid]
        prompt, truth = np.asarray(c["prompt"]), np.asarray(c["truth"])
        ax.plot(prompt[:, 0], prompt[:, 1], "k-", lw=2.2, label="prompt")
        ax.plot(truth[:, 0], truth[:, 1], "-", color="0.6", lw=3, alpha=0.6, label="truth")
        for i, m in enumerate(methods):
            xy = gallery["predictions"][m].get(cid)
            if xy is None or len(xy) == 0:
                continue
            xy = np.asarray(xy)
            # earlier methods (the GeoGP rows) on top; replay drawn wide so an overlap shows
            wide = m == "procrustes_replay"
            ax.plot(xy[:, 0], xy[:, 1], "-", color=f"C{i}", lw=3.0 if wide else 1.2,
                    alpha=0.45 if wide else 1.0, zorder=10 - i,
                    label=gallery["labels"].get(m, m))
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(cid.replace("/r0", "").replace("/", " "), fontsize=8)
        ax.tick_params(labelsize=6)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 7), fontsize=8)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _is_mixed(row: dict) -> bool:
    return str(row["shape"]).startswith(MIXED_PREFIX)


def mixed_markdown(agg: dict) -> str:
    """The mixed sets' section: median shape error by fraction and top-1, per half."""
    comp, labels, fr = agg["completion"], agg["labels"], agg["fractions"]
    lines = ["## Mixed sets, reported apart", "",
             "LASA's `Multi_Models_1`–`4` each hold demonstrations of *different* shapes (2–3 "
             "demonstrations per motion), so a one-shot model of demo 0 is asked to continue other "
             "motions too (targets are restricted to the same motion, `p2a.datasets.lasa."
             "same_motion`, but the label noise stays in classification). They are kept out of "
             "the tables and goals above. Median shape error by fraction:", "",
             "| method | half | " + " | ".join(f"f = {f:g}" for f in fr) + " | cases |",
             "|---|---|" + "---|" * (len(fr) + 1)]
    for m in agg["methods"]:
        for half in agg["halves"]:
            e = comp.get(m, {}).get(half)
            if e is None:
                continue
            cells = [_num(e["by_fraction"].get(repr(f), {}).get("shape_error", {}).get("median"))
                     for f in fr]
            lines.append(f"| {labels.get(m, m)} | {half} | " + " | ".join(cells)
                         + f" | {e['cases']} |")
    for m, by_half in agg["classification"].items():
        for half, e in by_half.items():
            cells = ", ".join(f"f = {float(f):g}: {100 * v['top1']:.1f} %" for f, v in sorted(e.items()))
            lines.append(f"\nTop-1 of the 30-skill library on these prompts ({labels.get(m, m)}, "
                         f"{half}): {cells}.")
    return "\n".join(lines) + "\n"


def write_report(out_dir, rows: list[dict], class_rows: list[dict] | None = None,
                 gallery: dict | None = None, title: str = "Benchmark summary") -> dict:
    """Write ``summary.md``, ``results.json`` and the figures into ``out_dir``. The tables,
    figures and goals use the single-shape LASA sets; the four mixed ``Multi_Models`` sets,
    whose demonstrations show different shapes, get their own section (``agg["mixed"]``)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    class_rows = class_rows or []
    single = [r for r in rows if not _is_mixed(r)]
    headline = single if single else rows
    agg = aggregate(headline, [r for r in class_rows if not _is_mixed(r)] if single else class_rows)
    text = markdown(agg, title)
    mixed = [r for r in rows if _is_mixed(r)]
    if single and mixed:
        agg["mixed"] = aggregate(mixed, [r for r in class_rows if _is_mixed(r)])
        text += "\n" + mixed_markdown(agg["mixed"])
    (out_dir / "summary.md").write_text(text)
    write_json(out_dir / "results.json", agg)
    if rows:
        plot_error_vs_fraction(agg, out_dir / "error_vs_fraction.png")
    if agg["classification"]:
        plot_classification(agg, out_dir / "classification_vs_fraction.png")
    if gallery and gallery.get("cases"):
        plot_gallery(gallery, out_dir / "gallery.png")
    return agg


# ----------------------------------------------------------------------------- takeover sweeps

#: the columns of a takeover sweep's table (one row per job's metrics.json)
TAKEOVER_COLUMNS = ("job", "scenario", "outcome", "error_mm", "coverage", "tracking_rms_mm",
                    "takeover_latency_ms", "skill", "probability_at_commit", "goals_missed",
                    "reason", "folder")


def is_takeover_metrics(path) -> bool:
    """Whether ``path`` is the ``metrics.json`` of a takeover run (``experiments.takeover``)."""
    try:
        m = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return False
    return isinstance(m, dict) and {"scenario", "outcome", "reason"} <= set(m)


def _job_label(folder: Path) -> str:
    """A job's overrides (``.hydra/overrides.yaml``), else its folder's name."""
    try:
        import yaml

        ov = yaml.safe_load((folder / ".hydra" / "overrides.yaml").read_text())
    except Exception:  # noqa: BLE001 - none or a broken one: the folder's name
        ov = None
    return " ".join(map(str, ov)) if isinstance(ov, list) and ov else folder.name


def takeover_rows(paths: Iterable) -> list[dict]:
    """One row per takeover ``metrics.json``: the job, its outcome and key measurements (the
    ink's error and coverage on the board, the pen's path in the air for spatial), the skill
    and the probability of the classification the arm acted on (active)."""
    rows = []
    for p in map(Path, paths):
        m = json.loads(p.read_text())
        spatial = "path_error_mm" in m and "ink_error_mm" not in m
        skill = m.get("skill")
        probs = m.get("probabilities_at_commit") or {}
        rows.append(dict(
            job=_job_label(p.parent), scenario=m["scenario"], outcome=m["outcome"],
            error_mm=m.get("path_error_mm" if spatial else "ink_error_mm"),
            coverage=m.get("path_coverage" if spatial else "ink_coverage"),
            tracking_rms_mm=m.get("tracking_rms_mm"),
            takeover_latency_ms=m.get("takeover_latency_ms"),
            skill=skill or "", probability_at_commit=probs.get(skill) if skill else None,
            goals_missed="; ".join(m.get("goals_missed") or []), reason=m["reason"],
            folder=str(p.parent)))
    return rows


def takeover_markdown(rows: list[dict], title: str = "Takeover sweep") -> str:
    """The takeover sweep's table (``error`` is the ink's on the board, the path's for
    spatial), with the outcome counts.

    >>> print(takeover_markdown([dict(job="scenario=active", scenario="active",
    ...     outcome="completed", error_mm=0.51, coverage=1.0, tracking_rms_mm=0.22,
    ...     takeover_latency_ms=8.0, skill="s", probability_at_commit=1.0, goals_missed="",
    ...     reason="done")]).splitlines()[-1])
    | scenario=active | active | completed | 0.51 | 1.00 | 0.22 | 8 | s (1.00) | – | done |
    """
    def f(v, fmt="{:.2f}"):
        return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else fmt.format(v)

    counts = defaultdict(int)
    for r in rows:
        counts[r["outcome"]] += 1
    lines = [f"# {title}", "",
             f"{len(rows)} jobs: " + ", ".join(f"{n} {k}" for k, n in sorted(counts.items())) + ".",
             "Error and coverage: the ink against the intended shape (spatial: the pen's path "
             "against the intended path); latency: takeover to the first autonomous motion; "
             "skill: the one the arm acted on, with its probability at the commit.", "",
             "| job | scenario | outcome | error (mm) | coverage | tracking RMS (mm) | "
             "latency (ms) | skill | goals missed | reason |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        skill = (f"{r['skill']} ({f(r['probability_at_commit'])})" if r["skill"] else "–")
        lines.append(" | ".join([
            f"| {r['job'] or '–'}", r["scenario"], r["outcome"], f(r["error_mm"]),
            f(r["coverage"]), f(r["tracking_rms_mm"]), f(r["takeover_latency_ms"], "{:.0f}"),
            skill, (r["goals_missed"] or "–").replace("|", "/"),
            str(r["reason"]).replace("|", "/")]) + " |")
    return "\n".join(lines) + "\n"
