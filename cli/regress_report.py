"""What `make regress` writes: one row per entry, the quality baseline check, JUnit, summary, HTML report.

A row is a plain dict (it goes into summary.json as it is, and `make regress-merge` reads it back):
name, pair, settings, status ("pass" or "fail"), reasons, the figures of the entry's report.json, the first
mismatch, the baseline's figures and the change against them, and the paths of the entry's folder and its
thumbnails, relative to the run's OUT (so a folder that is moved or downloaded as a CI artifact still works).
"""
from __future__ import annotations

import html
import json
import os
import shutil
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .images_out import colour_map, difference_image, with_colour_bar, write_png
from .regress_suite import Entry, Suite

OWNED = ("results.xml", "summary.json", "summary.md", "index.html")
OWNED_DIRS = ("entries", "thumbs", "pairs")
FIGURES = ("mismatches_vs_model", "mismatches_vs_opencv", "mismatches_depth_vs_model", "bad_0.5px", "bad_1px",
           "bad_2px", "bad_4px", "density", "mae_px", "pixels", "cycles", "pixels_per_clock", "sim_pixels_per_s",
           "build_s", "sim_s", "model_s", "total_s", "width", "height", "ndisp", "block", "mode", "sim", "cost",
           "input_pixels_per_clock")
QUALITY = ("bad_1px", "bad_2px", "density")
SPECKLE_FIGURES = ("bad_1px", "density", "removed", "mismatches_vs_model", "mismatches_vs_opencv")   # make sim SPECKLE=
THROUGHPUT_MIN = 0.99
THUMB_W = 200


def clear(out: Path) -> None:
    """Remove what an earlier run wrote (history.jsonl stays: it is the runs' history)."""
    out.mkdir(parents=True, exist_ok=True)
    for name in OWNED:
        (out / name).unlink(missing_ok=True)
    for name in OWNED_DIRS:
        if (out / name).is_dir():
            shutil.rmtree(out / name)


def quality_check(row: dict, base: dict | None, tolerance: float) -> list[str]:
    """Reasons the entry's quality is worse than its baseline (empty when it is not, or has no baseline)."""
    if not base:
        return []
    if base.get("bad_1px") is not None and row.get("bad_1px") is None:
        return [f"quality: no bad_1px (the baseline has {base['bad_1px']:.4f}): the pair lost its ground truth"]
    if base.get("bad_1px") is not None and row["bad_1px"] - base["bad_1px"] > tolerance:
        return [f"quality: bad_1px {row['bad_1px']:.4f} is worse than the baseline's {base['bad_1px']:.4f} by more "
                f"than {tolerance:g}"]
    return []


def entry_row(suite: Suite, entry: Entry, folder: Path, run: dict) -> dict:
    """The entry's outcome from its folder (report.json, written by cli.sim)."""
    out = folder.parent.parent
    row: dict = {"name": entry.name, "pair": entry.pair, "settings": entry.settings,
                 "folder": os.path.relpath(folder, out),
                 "wall_s": run.get("wall_s"), "seed": 1, "reasons": [], "first_mismatch": None, "thumbs": {}}
    try:
        rep = json.loads((folder / "report.json").read_text())
    except (OSError, ValueError):
        rep = {"status": "failed", "reason": f"no report.json (cli.sim exit code {run.get('rc')}); see console.txt"}
    row.update({k: rep.get(k) for k in FIGURES})
    sp = rep.get("speckle") or {}
    row.update({f"speckle_{k}": sp.get(k) for k in SPECKLE_FIGURES} if sp else {})
    debug_txt = folder / "debug" / "debug.txt"      # make debug's story of the first mismatch (DEBUG=1)
    if debug_txt.exists():
        row["debug"] = debug_txt.read_text()
    if rep.get("status") != "complete":
        row["reasons"].append(f"{rep.get('stage', 'run')}: {rep.get('reason', 'failed')}")
    else:
        errors = rep.get("errors") or []
        if errors:
            row["first_mismatch"] = errors[0]
        if not rep.get("passed"):
            row["reasons"].append(errors[0] if errors else f"failed (status_err {rep.get('status_err')})")
        # the input side's rate over back-to-back frames: the output's pixels per clock also counts the
        # pipeline's latency once, which small frames cannot hide
        if entry.throughput and (rep.get("input_pixels_per_clock") or 0) < THROUGHPUT_MIN:
            row["reasons"].append(f"throughput: {rep.get('input_pixels_per_clock') or 0:.4f} input pixels per clock "
                                  f"< {THROUGHPUT_MIN}")
        base = suite.baseline_entries().get(entry.name)
        row["baseline"] = {k: base.get(k) for k in QUALITY} if base else None
        if base:
            row["delta"] = {k: (row[k] - base[k]) if row.get(k) is not None and base.get(k) is not None else None
                            for k in QUALITY}
        row["reasons"] += quality_check(row, base, suite.tolerance_bad_1px)
        row["thumbs"] = {k: os.path.relpath(v, out) for k, v in thumbnails(folder, rep).items()}
    row["status"] = "pass" if not row["reasons"] else "fail"
    return row


def _thumb(img: np.ndarray) -> np.ndarray:
    import cv2

    h, w = img.shape[:2]
    return cv2.resize(img, (THUMB_W, max(1, round(h * THUMB_W / w))), interpolation=cv2.INTER_AREA)


def thumbnails(folder: Path, rep: dict) -> dict:
    """left view, ground truth, the RTL's disparity (viridis, colour bar in px) and the difference against
    the model, as small PNGs in the entry's folder."""
    import cv2

    out = {}
    tdir = folder / "thumbs"
    tdir.mkdir(exist_ok=True)
    dmin = min(int(rep.get("min_disp") or 0), 0)     # the colour scale: min(0, minDisparity) .. maxD
    dmax = max(int(rep.get("ndisp") or 16) - 1 + int(rep.get("min_disp") or 0), dmin + 1)
    invalid = int(rep.get("invalid", -16))          # (minDisparity - 1) * 16
    left = cv2.imread(str(folder / "left_gray.png"), cv2.IMREAD_GRAYSCALE) if (folder / "left_gray.png").exists() \
        else None
    if left is not None:
        write_png(tdir / "left.png", _thumb(left))
        out["left"] = str(tdir / "left.png")
    if (folder / "gt_disparity.npy").exists():
        gt = np.load(folder / "gt_disparity.npy").astype(np.float64)
        write_png(tdir / "gt.png", with_colour_bar(_thumb(colour_map(gt, dmax, np.isfinite(gt), dmin)), dmax, "px",
                                                   vmin=dmin))
        out["gt"] = str(tdir / "gt.png")
    if (folder / "disparity.npy").exists():
        rtl = np.load(folder / "disparity.npy")
        write_png(tdir / "disparity.png", with_colour_bar(_thumb(colour_map(rtl / 16.0, dmax, rtl > invalid, dmin)),
                                                          dmax, "px", vmin=dmin))
        out["disparity"] = str(tdir / "disparity.png")
        if (folder / "model_disparity.npy").exists() and left is not None:
            model = np.load(folder / "model_disparity.npy")
            write_png(tdir / "difference.png", _thumb(difference_image(rtl, model, left)))
            out["difference"] = str(tdir / "difference.png")
    return out


def summarise(suite_name: str, rows: list[dict], shard: str | None) -> dict:
    failed = [r for r in rows if r["status"] != "pass"]
    return {"suite": suite_name, "shard": shard, "date": time.strftime("%Y-%m-%d %H:%M:%S"), "entries": len(rows),
            "passed": len(rows) - len(failed), "failed": len(failed),
            "failures": {r["name"]: r["reasons"] for r in failed}, "rows": rows}


def summary_line(summary: dict) -> str:
    s = summary
    return (f"regress {s['suite']}: {s['passed']} of {s['entries']} entries passed"
            + (f"; FAILED: {', '.join(s['failures'])}" if s["failed"] else ""))


def write_junit(path: Path, summary: dict) -> None:
    """JUnit XML: one test case per entry, its figures as properties, a failure with its reasons."""
    rows = summary["rows"]
    suites = ET.Element("testsuites", name=f"regress.{summary['suite']}")
    ts = ET.SubElement(suites, "testsuite", name=f"regress.{summary['suite']}", tests=str(len(rows)),
                       failures=str(summary["failed"]), errors="0",
                       time=f"{sum(r.get('wall_s') or 0 for r in rows):.2f}")
    for r in rows:
        tc = ET.SubElement(ts, "testcase", classname=f"regress.{summary['suite']}", name=r["name"],
                           time=f"{r.get('wall_s') or 0:.2f}")
        props = ET.SubElement(tc, "properties")
        for k in (*FIGURES, "seed"):
            if r.get(k) is not None:
                ET.SubElement(props, "property", name=k, value=str(r[k]))
        if r["status"] != "pass":
            f = ET.SubElement(tc, "failure", message=r["reasons"][0])
            f.text = "\n".join(r["reasons"] + ([f"first mismatch: {r['first_mismatch']}"] if r["first_mismatch"]
                                               else []) + [f"entry folder: {r['folder']} (in the run's OUT)"]
                                + ([f"waveform of the failing pixel: make debug OUT=<OUT>/{r['folder']}"]
                                   if r["first_mismatch"] and not r.get("debug") else [])
                                + ([f"make debug:\n{r['debug']}"] if r.get("debug") else []))
    ET.indent(suites)
    ET.ElementTree(suites).write(path, encoding="utf-8", xml_declaration=True)


def _pct(v) -> str:
    return "" if v is None else f"{100 * v:.2f} %"


def _delta(r: dict, key: str) -> str:
    d = (r.get("delta") or {}).get(key)
    return "" if d is None else f" ({100 * d:+.2f})"


def write_markdown(path: Path, summary: dict) -> None:
    lines = [f"# Regression: {summary['suite']}" + (f" (shard {summary['shard']})" if summary["shard"] else ""), "",
             summary_line(summary), "",
             "| entry | result | mismatches (model / OpenCV / depth) | bad 1 px (vs baseline) | density | px/clk | "
             "build s | sim s |", "|---|---|---|---|---|---|---|---|"]
    for r in summary["rows"]:
        res = "pass" if r["status"] == "pass" else "FAIL: " + "; ".join(r["reasons"]).replace("|", "/")
        ppc = "" if r.get("pixels_per_clock") is None else f"{r['pixels_per_clock']:.4f}"
        lines.append(f"| {r['name']} | {res} | {r.get('mismatches_vs_model')} / {r.get('mismatches_vs_opencv')} / "
                     f"{r.get('mismatches_depth_vs_model')} | {_pct(r.get('bad_1px'))}{_delta(r, 'bad_1px')} | "
                     f"{_pct(r.get('density'))} | {ppc} | {r.get('build_s')} | {r.get('sim_s')} |")
    speckled = [r for r in summary["rows"] if r.get("speckle_removed") is not None]
    if speckled:
        lines += ["", "With the speckle filter (a software step after the RTL, OpenCV's filterSpeckles):", "",
                  "| entry | bad 1 px | density | pixels removed | mismatches (model / OpenCV StereoBM) |",
                  "|---|---|---|---|---|"]
        for r in speckled:
            lines.append(f"| {r['name']} | {_pct(r.get('speckle_bad_1px'))} | {_pct(r.get('speckle_density'))} | "
                         f"{r['speckle_removed']} | {r.get('speckle_mismatches_vs_model')} / "
                         f"{r.get('speckle_mismatches_vs_opencv')} |")
    path.write_text("\n".join(lines) + "\n")


def _history_svg(history: list[dict], key: str = "mean_bad_1px") -> str:
    vals = [h.get(key) for h in history if h.get(key) is not None]
    if len(vals) < 2:
        return ""
    w, h = 320, 60
    lo, hi = min(vals), max(vals)
    span = (hi - lo) or 1.0
    pts = " ".join(f"{i * (w - 10) / (len(vals) - 1) + 5:.1f},{h - 5 - (v - lo) * (h - 10) / span:.1f}"
                   for i, v in enumerate(vals))
    return (f'<p>History of the mean bad-1-px rate over {len(vals)} runs ({100 * vals[0]:.2f} % to '
            f'{100 * vals[-1]:.2f} %):</p><svg width="{w}" height="{h}" style="background:#f4f4f4">'
            f'<polyline fill="none" stroke="#440154" stroke-width="2" points="{pts}"/></svg>')


def write_html(path: Path, summary: dict, history: list[dict]) -> None:
    """One page that opens from disk: a row per entry with its thumbnails, figures and result."""
    def rel(p: str) -> str:
        return html.escape(p)

    rows = []
    for r in summary["rows"]:
        ok = r["status"] == "pass"
        imgs = "".join(f'<td><img src="{rel(r["thumbs"][k])}" alt="{k}"></td>' if k in r["thumbs"] else "<td>-</td>"
                       for k in ("left", "gt", "disparity", "difference"))
        why = "" if ok else "<br>" + "<br>".join(html.escape(x) for x in r["reasons"])
        fig = (f"mismatches {r.get('mismatches_vs_model')} / OpenCV {r.get('mismatches_vs_opencv')} / depth "
               f"{r.get('mismatches_depth_vs_model')}<br>bad 1 px {_pct(r.get('bad_1px'))}{_delta(r, 'bad_1px')}"
               f"<br>density {_pct(r.get('density'))}<br>px/clk {r.get('pixels_per_clock')}<br>"
               f"build {r.get('build_s')} s, sim {r.get('sim_s')} s")
        rows.append(f'<tr class="{"pass" if ok else "fail"}"><td><a href="{rel(r["folder"])}">'
                    f'{html.escape(r["name"])}</a><br><b>{"PASS" if ok else "FAIL"}</b>{why}</td>{imgs}'
                    f"<td>{fig}</td></tr>")
    page = f"""<!doctype html><html><head><meta charset="utf-8"><title>regress {html.escape(summary['suite'])}</title>
<style>body{{font-family:sans-serif}} td{{vertical-align:top;padding:4px}} tr.fail{{background:#fdd}}
tr.pass{{background:#efe}} img{{width:{THUMB_W}px}}</style></head><body>
<h1>Regression: {html.escape(summary['suite'])}{' shard ' + html.escape(summary['shard']) if summary['shard'] else ''}</h1>
<p>{html.escape(summary_line(summary))} ({summary['date']}). Disparity in the viridis map, 0 to NDISP-1 pixels
(colour bar below each); difference: the left view dimmed, red where the RTL is larger than the model, blue
where it is smaller.</p>{_history_svg(history)}
<table><tr><th>entry</th><th>left view</th><th>ground truth</th><th>RTL disparity</th><th>RTL - model</th>
<th>figures</th></tr>{''.join(rows)}</table></body></html>
"""
    path.write_text(page)


def read_history(out: Path) -> list[dict]:
    path = out / "history.jsonl"
    if not path.exists():
        return []
    runs = []
    for line in path.read_text().splitlines():
        try:
            runs.append(json.loads(line))
        except ValueError:
            continue
    return runs


def history_record(summary: dict) -> dict:
    vals = [r["bad_1px"] for r in summary["rows"] if r.get("bad_1px") is not None]
    return {"date": summary["date"], "suite": summary["suite"], "entries": summary["entries"],
            "failed": summary["failed"], "mean_bad_1px": float(np.mean(vals)) if vals else None,
            "bad_1px": {r["name"]: r.get("bad_1px") for r in summary["rows"]}}


def write_baseline(suite: Suite, rows: list[dict]) -> Path | None:
    if suite.baseline is None:
        return None
    old = dict(suite.baseline_entries())
    for r in rows:
        if r.get("bad_1px") is not None or r.get("density") is not None:
            old[r["name"]] = {k: r.get(k) for k in QUALITY}
    suite.baseline.write_text(json.dumps({"suite": suite.name, "entries": dict(sorted(old.items()))}, indent=1)
                              + "\n")
    suite._baseline = None
    return suite.baseline


def write_reports(out: Path, summary: dict, history: list[dict]) -> None:
    write_junit(out / "results.xml", summary)
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    write_markdown(out / "summary.md", summary)
    write_html(out / "index.html", summary, [h for h in history if h.get("suite") == summary["suite"]])


def write_all(out: Path, suite: Suite, rows: list[dict], shard: str | None, costs: dict, update_baseline: bool,
              history: bool) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    summary = summarise(suite.name, rows, shard)
    summary["expected_cost_s"] = {r["name"]: round(costs.get(r["name"], 0.0), 1) for r in rows}
    runs = read_history(out)
    if history:
        rec = history_record(summary)
        with open(out / "history.jsonl", "a") as f:
            f.write(json.dumps(rec) + "\n")
        runs.append(rec)
    write_reports(out, summary, runs)
    if update_baseline:
        path = write_baseline(suite, rows)
        print(f"baseline: {path}" if path else "baseline: the suite names no baseline file; nothing written")
    return summary


def merge(dirs: list[Path], out: Path) -> dict:
    """Shard outputs merged: one summary, JUnit and report over all their entries (each exactly once)."""
    rows, suites = [], set()
    for d in dirs:
        path = d / "summary.json"
        if not path.is_file():
            raise FileNotFoundError(f"{d}: no summary.json (not a make regress output folder)")
        s = json.loads(path.read_text())
        suites.add(s["suite"])
        for r in s["rows"]:
            r["folder"] = os.path.relpath((d / r["folder"]).resolve(), out)
            r["thumbs"] = {k: os.path.relpath((d / v).resolve(), out) for k, v in r["thumbs"].items()}
            rows.append(r)
    names = [r["name"] for r in rows]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ValueError(f"entries in more than one input: {dup}")
    out.mkdir(parents=True, exist_ok=True)
    for name in OWNED:
        (out / name).unlink(missing_ok=True)
    summary = summarise("+".join(sorted(suites)), sorted(rows, key=lambda r: r["name"]), None)
    write_reports(out, summary, [])
    return summary

