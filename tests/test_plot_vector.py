#!/usr/bin/python3
"""tests/test_plot_vector.py: `molmorph plot` titles, x axes, legends and
vector output, judged on the SVG that VTK's GL2PS exporter writes (parsed
with the standard library's XML reader): the legend box (the white polygons
GL2PS draws under it) holds no point of any data line, the title is the
report's file name, the x axis is time (ps) for a trajectory with times and
the structure names for a list of files; the PDF is a PDF (its header and
trailer) and both are byte-identical across runs.  Vector output is
atomic: a write cut short (a file-size limit, so GL2PS's own writes fail)
leaves the old file whole and no temporary beside it; a FIFO, a symbolic
link and a replaced file's mode are handled as formats/outfile.h says.
"""
import json
import os
import resource
import signal
import stat
import threading
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

from oracle import check, report, data, skipped  # noqa: E402

MOLMORPH = os.environ.get("MOLMORPH", "bin/molmorph")
HERE = os.path.dirname(os.path.abspath(__file__))
DEMO = os.path.join(os.path.dirname(HERE), "data")
TMP = tempfile.mkdtemp(prefix="mm_plotvec_")
NS = "{http://www.w3.org/2000/svg}"


def run(*args):
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    return subprocess.run([MOLMORPH] + [str(a) for a in args], capture_output=True, text=True,
                          env=env, timeout=300)


def points(el):
    nums = el.get("points", "").replace(",", " ").split()
    return [(float(nums[i]), float(nums[i + 1])) for i in range(0, len(nums) - 1, 2)]


def parse(path):
    root = ET.parse(path).getroot()
    texts = [(t.text or "", float(t.get("x")), float(t.get("y"))) for t in root.iter(NS + "text")]
    polys = [points(p) for p in root.iter(NS + "polygon") if p.get("fill") == "#ffffff"]
    lines = [(l.get("stroke"), points(l)) for l in root.iter(NS + "polyline")]
    return texts, polys, lines


def legend_boxes(polys, texts, names):
    """The white boxes behind the legends: GL2PS draws each as two white
    triangles; those that hold a legend label's anchor, merged by overlap."""
    boxes = []
    for tri in polys:
        b = [min(p[0] for p in tri), max(p[0] for p in tri),
             min(p[1] for p in tri), max(p[1] for p in tri)]
        if not any(b[0] <= x <= b[1] and b[2] <= y <= b[3] for t, x, y in texts if t in names):
            continue
        for o in boxes:
            if b[0] <= o[1] and o[0] <= b[1] and b[2] <= o[3] and o[2] <= b[3]:
                o[:] = [min(o[0], b[0]), max(o[1], b[1]), min(o[2], b[2]), max(o[3], b[3])]
                break
        else:
            boxes.append(b)
    return boxes


def series_points(lines, colours):
    """Points of the data lines (the legend's own 2-point samples excluded)."""
    return [p for c, pts in lines if c in colours and len(pts) > 2 for p in pts]


def check_legend_clear(svg, names, colours):
    texts, polys, lines = parse(svg)
    boxes = legend_boxes(polys, texts, names)
    if not check(boxes, f"{svg}: a legend box behind {names[:2]}"):
        return texts
    pts = series_points(lines, colours)
    check(len(pts) > 50, f"{svg}: {len(pts)} data points found")
    for box in boxes:
        inside = [p for p in pts if box[0] <= p[0] <= box[1] and box[2] <= p[1] <= box[3]]
        check(not inside, f"{svg}: legend {box} covers data points {inside[:3]}")
    return texts


def test_cavities_svg():
    dcd, top = data("adk/adk_dims.dcd"), data("adk/adk_closed.pdb")
    if not dcd or not top or not os.path.exists(dcd):
        return skipped("adk_dims.dcd")
    rep = os.path.join(TMP, "adk_tracks.json")
    p = run("track", dcd, "--top", top, "--probe", "1.4", "--json", "-o", rep, "-q")
    if not check(p.returncode == 0, f"track: {p.stderr}"):
        return
    svg = os.path.join(TMP, "cav.svg")
    p = run("plot", rep, "--cavities", "-o", svg)
    if not check(p.returncode == 0 and os.path.exists(svg), f"plot --cavities svg: {p.stderr}"):
        return
    texts = parse(svg)[0]
    names = [t for t, _, _ in texts if t.startswith("track ")]
    check(len(names) == 5, f"five cavities in the legend: {names}")
    # the plot's documented track colours (tab10 purple, orange, brown, pink, olive)
    colours = {"#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#bcbd22"}
    check_legend_clear(svg, names, colours)
    words = [t for t, _, _ in texts]
    check("adk_dims.dcd: cavity volumes" in words, f"title is the file name: {words[:3]}")
    check("time (ps)" in words, "x axis reads time (ps) for a DCD with times")
    # The cavities are the report's most significant tracks: by its ranks
    # (presence x volume x persistence, recomputed in test_track_rank.py),
    # or by volume x presence in a report without ranks.
    j = json.load(open(rep))
    ranks = {t["id"]: t["rank"] for t in j.get("tracks", []) if "rank" in t}
    score = {}
    for fr in j["frames"]:
        for v in fr.get("voids", []):
            score[v["track"]] = score.get(v["track"], 0.0) + v["volume"]
    if ranks:
        best = sorted(ranks, key=lambda t: ranks[t])[:5]
    else:
        best = sorted(score, key=lambda t: (-score[t], t))[:5]
    got = [int(n.split()[1].rstrip(":")) for n in names]
    check(got == best, f"cavities by significance: {got} vs {best}")
    # default two-chart plot, also SVG: legends clear of every line
    svg2 = os.path.join(TMP, "tracks.svg")
    p = run("plot", rep, "-o", svg2)
    if check(p.returncode == 0, f"plot svg: {p.stderr}"):
        texts2 = parse(svg2)[0]
        names2 = [t for t, _, _ in texts2 if t.startswith(("track ", "total", "beta"))]
        check_legend_clear(svg2, names2, colours | {"#1f77b4", "#d62728", "#2ca02c"})
        t2, p2, _ = parse(svg2)
        check(len(legend_boxes(p2, t2, names2)) == 2, "two charts, two legends")
    again = os.path.join(TMP, "cav2.svg")
    run("plot", rep, "--cavities", "-o", again)
    check(open(svg, "rb").read() == open(again, "rb").read(), "same SVG bytes on a second run")
    pdf = os.path.join(TMP, "cav.pdf")
    p = run("plot", rep, "--cavities", "-o", pdf)
    raw = open(pdf, "rb").read() if os.path.exists(pdf) else b""
    check(p.returncode == 0 and raw.startswith(b"%PDF-") and b"%%EOF" in raw[-64:],
          f"a PDF: {raw[:8]!r} {p.stderr}")


def test_structure_names():
    files = [os.path.join(DEMO, f) for f in ("c60.pdb", "cnt66.pdb", "c60.pdb")]
    rep = os.path.join(TMP, "list.json")
    p = run("track", *files, "--json", "-o", rep, "-q")
    if not check(p.returncode == 0, f"track a list: {p.stderr}"):
        return
    svg = os.path.join(TMP, "list.svg")
    p = run("plot", rep, "-o", svg)
    if not check(p.returncode == 0, f"plot list: {p.stderr}"):
        return
    words = [t for t, _, _ in parse(svg)[0]]
    check("structure" in words and "c60.pdb" in words and "cnt66.pdb" in words,
          f"x axis names the structures: {words}")


def run_limited(limit, *args):
    """run() with writes beyond `limit` bytes failing (EFBIG: SIGXFSZ is
    ignored, so the process lives to clean up).  The X server is started
    here, unlimited (Xvfb writes its keymap, which the limit would cut)."""
    rfd, wfd = os.pipe()
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(wfd), "-screen", "0", "1280x1024x24",
                             "-nolisten", "tcp"], pass_fds=(wfd,), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    os.close(wfd)
    with os.fdopen(rfd) as f:
        display = f.readline().strip()

    def lim():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    env = dict(os.environ, DISPLAY=":" + display)
    try:
        return subprocess.run([MOLMORPH] + [str(a) for a in args], capture_output=True,
                              text=True, env=env, timeout=300, preexec_fn=lim)
    finally:
        xvfb.terminate()
        xvfb.wait()


def check_cut_short(rep, ext, full):
    d = tempfile.mkdtemp(dir=TMP)
    out = os.path.join(d, "keep" + ext)
    with open(out, "w") as f:
        f.write("OLD\n")
    os.chmod(out, 0o640)
    p = run_limited(len(full) // 2, "plot", rep, "-o", out)
    check(p.returncode != 0 and "write error" in p.stderr,
          f"{ext}: a cut-short export fails with a write error: rc {p.returncode} {p.stderr!r}")
    check(open(out).read() == "OLD\n", f"{ext}: the old file survives a failed export")
    check(os.listdir(d) == ["keep" + ext], f"{ext}: no temporary left: {os.listdir(d)}")
    p = run("plot", rep, "-o", out)
    check(p.returncode == 0 and open(out, "rb").read() == full,
          f"{ext}: a good run replaces it whole: {p.stderr}")
    check(stat.S_IMODE(os.stat(out).st_mode) == 0o640, f"{ext}: the replaced file keeps its mode")


def check_fifo_link(rep, full):
    fifo = os.path.join(TMP, "pipe.svg")
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(open(fifo, "rb").read()))
    reader.start()
    p = run("plot", rep, "-o", fifo)
    reader.join(timeout=300)
    check(p.returncode == 0 and got and got[0] == full,
          f"a FIFO gets the whole SVG: {p.stderr} {len(got[0]) if got else None}")
    check(stat.S_ISFIFO(os.lstat(fifo).st_mode), "the FIFO stays a FIFO")
    real, link = os.path.join(TMP, "real.svg"), os.path.join(TMP, "link.svg")
    os.symlink("real.svg", link)
    p = run("plot", rep, "-o", link)
    check(p.returncode == 0 and os.path.islink(link) and open(real, "rb").read() == full,
          f"a link's target gets the SVG, the link stays: {p.stderr}")


def test_atomic():
    files = [os.path.join(DEMO, f) for f in ("c60.pdb", "cnt66.pdb")]
    rep = os.path.join(TMP, "atomic.json")
    p = run("track", *files, "--json", "-o", rep, "-q")
    if not check(p.returncode == 0, f"track a list: {p.stderr}"):
        return
    for ext in (".svg", ".pdf"):
        ref = os.path.join(TMP, "ref" + ext)
        p = run("plot", rep, "-o", ref)
        if not check(p.returncode == 0, f"plot {ext}: {p.stderr}"):
            continue
        full = open(ref, "rb").read()
        check_cut_short(rep, ext, full)
        if ext == ".svg":
            check_fifo_link(rep, full)


def main():
    for t in (test_cavities_svg, test_structure_names, test_atomic)[int(os.environ.get("MM_ONLY", "0")):]:
        try:
            t()
        except Exception as e:  # a crash in one test is a failure, not an abort
            check(False, f"{t.__name__} raised {e!r}")
    shutil.rmtree(TMP, ignore_errors=True)
    return report()


if __name__ == "__main__":
    sys.exit(main())
