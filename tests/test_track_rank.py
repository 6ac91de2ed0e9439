"""How `molmorph track` ranks and groups cavities (issue 12 item 6, issue
14 item 1).

- Persistence: each void's "persistence" in the track JSON is the Å of
  probe radius it survives above the probe, `molmorph cavities`'
  fills_at_probe - probe of the same void (core/persist.c's filtration,
  itself checked against GUDHI), and the CSV carries the same number; a
  track's persistence is the mean over its frames, and its significance =
  presence x mean SA volume x persistence, recomputed here from the frames.
- Both volume models per frame: ms_volume / ms_area of every void are
  cavities' for the same frame, and the text paragraph quotes each family's
  MS volume range recomputed from the JSON frames.
- Families: a split or merge joins two tracks only when both are present in
  3 frames or more and their lining residues overlap by Jaccard >= 0.5;
  the families are recomputed from the events with that rule, and the
  lineage DOT (parsed here, and by Graphviz' dot when it is installed)
  holds exactly the families' edges."""
import csv
import io
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

from oracle import BUILD, MOLMORPH, check, data, report, shared

SAN = BUILD.rstrip("/").endswith("-san")  # the sanitizer build: the small excerpt only

PROBE = 1.4


def run(*args):
    return subprocess.run([MOLMORPH] + list(args), capture_output=True, text=True, check=True)


def test_persistence_models(tmp):
    top, dcd = data("adk/adk_closed.pdb"), data("adk/adk_dims_excerpt.dcd")
    j, c = os.path.join(tmp, "t.json"), os.path.join(tmp, "t.csv")
    run("track", dcd, "--top", top, "--stop", "3", "-q", "-o", j)
    run("track", dcd, "--top", top, "--stop", "3", "-q", "-o", c)
    rep = json.load(open(j))
    rows = list(csv.DictReader(io.StringIO(open(c).read())))
    bad_p, bad_ms, n = [], [], 0
    for fr in rep["frames"]:
        cav = json.loads(run("cavities", dcd, "--top", top, "--frame", str(fr["frame"]), "--json",
                             "-q").stdout)["voids"]
        for v in fr["voids"]:
            near = [w for w in cav if max(abs(a - b) for a, b in zip(w["centre"], v["center"])) < 1e-3]
            if len(near) != 1 or "persistence" not in v:
                bad_p.append((fr["frame"], v["id"], len(near)))
                continue
            n += 1
            w = near[0]
            want = w["persistence"]["fills_at_probe"] - PROBE
            if abs(v["persistence"] - want) > 1e-6:
                bad_p.append((fr["frame"], v["id"], v["persistence"], want))
            if abs(v["ms_volume"] - w["ms_volume"]) > 1e-4 * max(1, w["ms_volume"]) \
                    or abs(v["ms_area"] - w["ms_area"]) > 1e-4 * max(1, w["ms_area"]) \
                    or v["sa_volume"] != v["volume"]:
                bad_ms.append((fr["frame"], v["id"], v["ms_volume"], w["ms_volume"]))
    check(n > 10 and not bad_p, f"{n} voids: persistence = cavities' fills_at_probe - probe "
          f"(off: {bad_p[:3]})")
    check(n > 10 and not bad_ms, f"{n} voids: ms_volume, ms_area = cavities' (off: {bad_ms[:3]})")
    byid = {(fr["frame"], v["id"]): v for fr in rep["frames"] for v in fr["voids"]}
    csv_bad = [r for r in rows
               if abs(float(r["persistence"]) - byid[int(r["frame"]), int(r["void"])]["persistence"]) > 1e-4
               or abs(float(r["ms_volume"]) - byid[int(r["frame"]), int(r["void"])]["ms_volume"]) > 1e-4
               or abs(float(r["sa_volume"]) - byid[int(r["frame"]), int(r["void"])]["volume"]) > 1e-4]
    check(len(rows) == len(byid) and not csv_bad,
          f"CSV sa_volume, ms_volume, persistence = JSON's ({len(rows)} rows, off {csv_bad[:2]})")
    # A track's persistence and significance from the frames.
    per = {}
    for fr in rep["frames"]:
        for v in fr["voids"]:
            per.setdefault(v["track"], []).append(v)
    nf, off = rep["frames_count"], []
    for t in rep["tracks"]:
        vs = per[t["id"]]
        p = sum(v["persistence"] for v in vs) / len(vs)
        sig = len(vs) / nf * (sum(v["volume"] for v in vs) / len(vs)) * p
        if abs(t["persistence"] - p) > 1e-6 or abs(t["significance"] - sig) > 1e-6 * max(1, sig):
            off.append((t["id"], t["persistence"], p, t["significance"], sig))
    check(rep["tracks"] and not off, f"{len(rep['tracks'])} tracks: persistence = mean of its "
          f"voids', significance = presence x mean volume x persistence (off: {off[:2]})")
    order = sorted(rep["tracks"], key=lambda t: (-t["significance"], t["id"]))
    check([t["rank"] for t in order] == list(range(1, len(order) + 1)), "ranks follow significance")


def jaccard(a, b):
    a, b = set(a), set(b)
    return len(a & b) / len(a | b) if a | b else 0


def families_from_events(rep):
    """Union-find over split/merge/... events that pass the rule."""
    tr = {t["id"]: t for t in rep["tracks"]}
    parent = {i: i for i in tr}

    def find(i):
        while parent[i] != i:
            i = parent[i]
        return i
    for t in rep["tracks"]:
        for e in t["events"]:
            o = tr.get(e.get("other"))
            if o and min(t["frames_present"], o["frames_present"]) >= 3 \
                    and jaccard(t["lining_residues"], o["lining_residues"]) >= 0.5:
                parent[find(t["id"])] = find(o["id"])
    groups = {}
    for i in tr:
        groups.setdefault(find(i), set()).add(i)
    return sorted(sorted(g) for g in groups.values())


def parse_dot(text):
    """Nodes and edges of the lineage DOT, by a strict line grammar."""
    lines = text.strip().splitlines()
    ok = lines[0] == "digraph lineage {" and lines[-1] == "}"
    nodes, edges = set(), []
    for l in lines[1:-1]:
        m = re.fullmatch(r'  t(\d+) \[label="[^"]*"\];', l)
        e = re.fullmatch(r'  t(\d+) -> t(\d+) \[label="(split|merge) at \d+"\];', l)
        if m:
            nodes.add(int(m.group(1)))
        elif e:
            edges.append((int(e.group(1)), int(e.group(2))))
        elif l not in ("  rankdir=LR;", "  node [shape=box];"):
            ok = False
    return ok and all(a in nodes and b in nodes for a, b in edges), nodes, edges


def test_families(tmp):
    top = data("adk/adk_closed.pdb")
    full = None if SAN else shared("adk/adk_dims.dcd")
    dcd = full or data("adk/adk_dims_excerpt.dcd")
    j, dot = os.path.join(tmp, "f.json"), os.path.join(tmp, "f.dot")
    txt = run("track", dcd, "--top", top, "-q", "--top", "5").stdout
    run("track", dcd, "--top", top, "-q", "-o", j, "--lineage", dot)
    rep = json.load(open(j))
    got = sorted(sorted(f["tracks"]) for f in rep["families"])
    check(got == families_from_events(rep), f"{len(got)} families = the components of the "
          "splits and merges between tracks present >= 3 frames with lining Jaccard >= 0.5")
    fam = {t["id"]: t["family"] for t in rep["tracks"]}
    crossing = [(t["id"], e["other"]) for t in rep["tracks"] for e in t["events"]
                if e["type"] in ("splits", "merges") and fam[e["other"]] == fam[t["id"]]]
    big = max(len(g) for g in got)
    if full:
        # The old rule (every split and merge) gathered 119 tracks here.
        check(big <= 40, f"adk_dims.dcd: the largest family has {big} tracks (119 before)")
    ok, nodes, edges = parse_dot(open(dot).read())
    fam_edges = sorted((e["from"], e["to"]) for f in rep["families"] for e in f["edges"])
    check(ok and sorted(edges) == fam_edges == sorted(crossing),
          f"lineage DOT parses; its {len(edges)} edges = the families' {len(fam_edges)}")
    if shutil.which("dot"):
        p = subprocess.run(["dot", "-Tsvg", dot], capture_output=True)
        check(p.returncode == 0 and b"<svg" in p.stdout, "Graphviz dot renders the lineage")
    # The paragraphs' MS volume ranges from the frames: per frame, the sum
    # of the family's voids' MS volumes.
    per = {}
    for fr in rep["frames"]:
        s = {}
        for v in fr["voids"]:
            s[fam[v["track"]]] = s.get(fam[v["track"]], 0) + v["ms_volume"]
        for f, x in s.items():
            per.setdefault(f, []).append(x)
    by_rank = {f["rank"]: f for f in rep["families"]}
    flat = txt.replace("\n  ", " ")
    quoted = re.findall(r"MS volume (\d+)–(\d+) Å³", flat)
    mains = [int(m) for m in re.findall(r"main track (\d+)", flat)]
    want = []
    for m in mains:
        f = fam[m]
        want.append((f"{min(per[f]):.0f}", f"{max(per[f]):.0f}"))
    check(quoted and quoted == want, f"paragraphs quote each family's MS volume range: "
          f"{quoted} = {want}")
    check(all("persistence" in f and "ms_max_volume" in f for f in by_rank.values()),
          "the JSON families carry persistence and the MS volume range")


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as d:
        test_persistence_models(d)
        test_families(d)
    sys.exit(report())
