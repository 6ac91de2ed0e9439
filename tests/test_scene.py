"""Viewer scenes (--pymol OUT.pml, --chimerax OUT.cxc on morph, voids and
track).  The .pml scripts are run by PyMOL itself, after the whole folder
has been moved and from another working folder: PyMOL's own count of states,
its per-state pseudo-atoms (occupancy, B-factor, the vdw radius the script
set, the spheres shown) must match the frames and tracks of our JSON, and it
renders a PNG.  ChimeraX is not in Debian: every .cxc line is checked against
an allow-list grammar of the commands' documented forms (ChimeraX User Guide,
commands open, hide, show, cartoon, color, color byattribute, transparency,
style, size byattribute, view, coordset), and the files it opens must exist."""
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib
from oracle import check, report, data, MOLMORPH  # noqa: E402

MOLMORPH = os.path.abspath(MOLMORPH)

PYMOL = ["env", "PATH=/usr/bin:/bin", "pymol", "-cq"]

# Loads the scene, then writes what PyMOL holds, state by state, as JSON.
DRIVER = r'''
import json, sys
from pymol import cmd, stored
pml, out, png = sys.argv[1], sys.argv[2], sys.argv[3]
cmd.load(pml)
res = {"objects": cmd.get_names("objects"), "states": {}, "cartoon": 0}
cav = "protein and resn VOI" if "cavities" not in res["objects"] else "cavities"
if "protein" in res["objects"]:
    res["states"]["protein"] = cmd.count_states("protein")
    res["cartoon"] = cmd.count_atoms("protein and not resn VOI and rep cartoon")
    res["protein_atoms"] = cmd.count_atoms("protein and not resn VOI")
n = cmd.count_states(cav)
res["states"]["cavities"] = n
res["per_state"] = []
for k in range(1, n + 1):
    stored.a = []
    cmd.iterate_state(k, cav, "stored.a.append((resv, q, b, vdw, color))")
    shown = cmd.count_atoms("(%s) and rep spheres" % cav, state=k)
    res["per_state"].append({"atoms": stored.a, "spheres": shown})
cmd.png(png, width=320, height=240, ray=1)
json.dump(res, open(out, "w"))
'''


def data_abs(rel):
    return os.path.abspath(data(rel))


def run(*args, cwd=None):
    return subprocess.run([MOLMORPH, *args], capture_output=True, cwd=cwd)


def pymol_scene(pml, tmp):
    """Runs the scene from a folder other than its own; PyMOL's view of it."""
    drv = os.path.join(tmp, "driver.py")
    with open(drv, "w") as f:
        f.write(DRIVER)
    out, png = os.path.join(tmp, "pymol.json"), os.path.join(tmp, "scene.png")
    for p in (out, png):
        if os.path.exists(p):
            os.remove(p)
    p = subprocess.run(PYMOL + [drv, "--", os.path.abspath(pml), out, png], capture_output=True,
                       cwd="/")
    if not check(os.path.exists(out), f"pymol ran {pml}: {p.stderr.decode()[-400:]}"):
        return None, None
    return json.load(open(out)), png


def png_pixels(path):
    """Width, height and the distinct RGB colours of an 8-bit PNG (zlib
    alone, so that the test needs no imaging library)."""
    raw = open(path, "rb").read()
    check(raw[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is a PNG")
    pos, idat, w = 8, b"", 0
    while pos < len(raw):
        n, kind = struct.unpack(">I4s", raw[pos:pos + 8])
        body = raw[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    bpp = {2: 3, 6: 4}[ctype]
    data_ = zlib.decompress(idat)
    stride, prev, colours = w * bpp, bytearray(w * bpp), set()
    for y in range(h):
        ft, line = data_[y * (stride + 1)], bytearray(data_[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if ft == 1:
                line[i] = (line[i] + a) & 255
            elif ft == 2:
                line[i] = (line[i] + b) & 255
            elif ft == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif ft == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        colours.update(bytes(line[i:i + 3]) for i in range(0, stride, bpp))
        prev = line
    return w, h, colours


def radius(volume):
    return (3 * volume / (4 * math.pi)) ** (1 / 3)


def check_tracks(view, rep, what):
    """PyMOL's states and pseudo-atoms against a track JSON report."""
    frames, tracks = rep["frames"], rep["tracks"]
    check(view["states"]["cavities"] == len(frames),
          f"{what}: {view['states']['cavities']} cavity states, {len(frames)} frames")
    colour_of = {}
    for k, (st, fr) in enumerate(zip(view["per_state"], frames), 1):
        atoms = st["atoms"]
        check(sorted(a[0] for a in atoms) == [t["id"] for t in tracks],
              f"{what} state {k}: one pseudo-atom per track")
        present = {v["track"]: v["volume"] for v in fr["voids"]}
        on = {a[0] for a in atoms if a[1] > 0}
        check(on == set(present), f"{what} state {k}: occupied pseudo-atoms {sorted(on)} "
              f"are the tracks present {sorted(present)}")
        check(st["spheres"] == len(present), f"{what} state {k}: {st['spheres']} spheres shown, "
              f"{len(present)} tracks present")
        for resv, q, b, vdw, colour in atoms:
            check(abs(vdw - b) < 1e-4, f"{what} state {k} track {resv}: vdw {vdw} = b {b}")
            if resv in present:
                # The radius is that of the molecular-surface volume, which
                # the track JSON does not carry (its volumes are SA); MS is at
                # least SA, so the radius is at least the SA sphere's.
                check(b >= radius(present[resv]) - 0.006,
                      f"{what} state {k} track {resv}: radius {b} of volume {present[resv]}")
            check(colour_of.setdefault(resv, colour) == colour,
                  f"{what}: track {resv} keeps its colour in state {k}")
    check(len(set(colour_of.values())) > min(len(tracks), 8) // 2,
          f"{what}: {len(set(colour_of.values()))} colours for {len(tracks)} tracks")


def check_render(png, what):
    w, h, colours = png_pixels(png)
    check((w, h) == (320, 240), f"{what}: PNG {w}x{h}")
    tinted = {c for c in colours if max(c) - min(c) > 60}
    check(len(colours) > 50 and tinted, f"{what}: PNG shows grey cartoon and coloured spheres "
          f"({len(colours)} colours, {len(tinted)} saturated)")


# --- ChimeraX: allow-list grammar --------------------------------------

SPEC = r"(#\d+(,\d+)*)?(:[A-Za-z0-9]+)?(&~?(#\d+)?:[A-Za-z0-9]+)?"
NUM = r"-?\d+(\.\d+)?"
GRAMMAR = [
    ("open", rf"(?P<path>\S+)( coordsets (true|false))?( structureModel #\d+)?"),
    ("hide", rf"({SPEC} )?(atoms|cartoons|surfaces|models)"),
    ("show", rf"({SPEC} )?(atoms|cartoons|surfaces|models)"),
    ("cartoon", rf"{SPEC}"),
    ("color", rf"byattribute ([ar]:)?\w+ {SPEC}( palette \w+)"),
    ("color", rf"{SPEC} [a-z]+"),
    ("transparency", rf"{SPEC} {NUM}( target [acsrbpf]+)?"),
    ("style", rf"{SPEC} (sphere|ball|stick)"),
    ("size", rf"byattribute \w+ {SPEC}( {NUM},{NUM})+"),
    ("size", rf"{SPEC} atomRadius {NUM}"),
    ("view", r"()"),
    ("coordset", rf"#\d+(,\d+)* \d+(,\d+(,\d+)?)?"),
]


def check_cxc(path, what):
    """Every line a documented command form; opened files exist; models
    named are ones the script opened.  Returns the number of models."""
    base, models, ok = os.path.dirname(path), 0, True
    for n, line in enumerate(open(path), 1):
        line = line.rstrip("\n")
        if not line or line.startswith("#"):
            continue
        cmd, _, rest = line.partition(" ")
        m = next((re.fullmatch(g, rest) for c, g in GRAMMAR if c == cmd
                  and re.fullmatch(g, rest)), None)
        ok &= check(m is not None, f"{what}:{n}: '{line}' is not a documented command form")
        if m is None:
            continue
        if cmd == "open":
            ok &= check(os.path.isfile(os.path.join(base, m["path"])),
                        f"{what}:{n}: {m['path']} exists beside the script")
            models += "structureModel" not in rest
        for k in re.findall(r"#(\d+(?:,\d+)*)", rest):
            ok &= check(all(1 <= int(x) <= models for x in k.split(",")),
                        f"{what}:{n}: model #{k} is one the script opened ({models})")
    return models if ok else -1


def test_morph_and_track(tmp):
    work = os.path.join(tmp, "w")
    os.makedirs(os.path.join(work, "sub"))
    a, b = data_abs("adk/adk_closed.pdb"), data_abs("adk/adk_open.pdb")
    p = run("morph", a, b, "--frames", "6", "-o", "m.pdb", "--track", "tm.json", "--track-pdb",
            "tm.pdb", "--probe", "1.4", "--pymol", "m.pml", "--chimerax", "m.cxc", "-q",
            cwd=work)
    check(p.returncode == 0, f"morph --pymol: {p.stderr.decode()[-300:]}")
    p = run("track", "m.pdb", "--pdb", "t.pdb", "--json", "-o", "t.json", "--pymol",
            "sub/t.pml", "--chimerax", "sub/t.cxc", "-q", cwd=work)
    check(p.returncode == 0, f"track --pymol: {p.stderr.decode()[-300:]}")
    first = open(os.path.join(work, "sub/t.pml"), "rb").read()
    run("track", "m.pdb", "--pdb", "t.pdb", "--json", "-o", "t.json", "--pymol", "sub/t.pml",
        "-q", cwd=work)
    check(open(os.path.join(work, "sub/t.pml"), "rb").read() == first, "rerun: same script bytes")
    # the scripts name their files relative to themselves: move the folder
    moved = os.path.join(tmp, "moved")
    os.rename(work, moved)
    view, png = pymol_scene(os.path.join(moved, "m.pml"), tmp)
    if view:
        check(view["states"]["protein"] == 6, f"morph: {view['states']['protein']} protein states")
        check(view["cartoon"] == view["protein_atoms"] > 1000, "morph: protein drawn as cartoon")
        check_tracks(view, json.load(open(os.path.join(moved, "tm.json"))), "morph --track-pdb")
        check_render(png, "morph scene")
    view, png = pymol_scene(os.path.join(moved, "sub/t.pml"), tmp)
    if view:
        check(view["states"]["protein"] == 6, "track: the morph's 6 models as protein states")
        check_tracks(view, json.load(open(os.path.join(moved, "t.json"))), "track --pdb")
        check_render(png, "track scene")
    check(check_cxc(os.path.join(moved, "m.cxc"), "m.cxc") == 2, "m.cxc opens two models")
    check(check_cxc(os.path.join(moved, "sub/t.cxc"), "t.cxc") == 2, "t.cxc opens two models")


def test_trajectory(tmp):
    """A DCD with its topology: PyMOL loads the frames onto the topology."""
    work = os.path.join(tmp, "dcd")
    os.makedirs(work)
    for f in ("adk/adk_closed.pdb", "adk/adk_dims_excerpt.dcd"):
        shutil.copy(data(f), work)
    p = run("track", "adk_dims_excerpt.dcd", "--top", "adk_closed.pdb", "--pdb", "d.pdb",
            "--json", "-o", "d.json", "--pymol", "d.pml", "--chimerax", "d.cxc", "-q", cwd=work)
    check(p.returncode == 0, f"track dcd --pymol: {p.stderr.decode()[-300:]}")
    rep = json.load(open(os.path.join(work, "d.json")))
    view, png = pymol_scene(os.path.join(work, "d.pml"), tmp)
    if view:
        check(view["states"]["protein"] == len(rep["frames"]),
              f"dcd: {view['states']['protein']} protein states, {len(rep['frames'])} frames")
        check_tracks(view, rep, "track dcd")
    check(check_cxc(os.path.join(work, "d.cxc"), "d.cxc") == 2, "d.cxc opens two models")
    text = open(os.path.join(work, "d.cxc")).read()
    check("open adk_dims_excerpt.dcd structureModel #1" in text, "d.cxc: the DCD onto #1")
    # a morph written as XTC: the frames go onto the topology written beside it
    p = run("morph", "adk_closed.pdb", data_abs("adk/adk_open.pdb"), "--frames", "5", "-o",
            "md.xtc", "--pymol", "md.pml", "--chimerax", "md.cxc", "-q", cwd=work)
    check(p.returncode == 0, f"morph -o md.xtc --pymol: {p.stderr.decode()[-300:]}")
    view, png = pymol_scene(os.path.join(work, "md.pml"), tmp)
    if view:
        check(view["states"]["protein"] == 5, f"xtc morph: {view['states']['protein']} states")
        check(view["cartoon"] == view["protein_atoms"] > 1000, "xtc morph: cartoon")
    check(check_cxc(os.path.join(work, "md.cxc"), "md.cxc") == 1, "md.cxc opens one model")


def test_voids(tmp):
    work = os.path.join(tmp, "v")
    os.makedirs(work)
    p = run("voids", data_abs("pdb/1ATP.pdb"), "--pdb", "v.pdb", "--json", "-o", "v.json", "--pymol",
            "v.pml", "--chimerax", "v.cxc", "-q", cwd=work)
    check(p.returncode == 0, f"voids --pymol: {p.stderr.decode()[-300:]}")
    rep = json.load(open(os.path.join(work, "v.json")))
    view, png = pymol_scene(os.path.join(work, "v.pml"), tmp)
    if view:
        atoms = view["per_state"][0]["atoms"]
        vol = {v["id"]: v["ms_volume"] for v in rep["voids"]}
        check(sorted(a[0] for a in atoms) == sorted(vol), f"voids: one pseudo-atom per void")
        check(all(abs(a[3] - radius(vol[a[0]])) <= 0.006 for a in atoms),
              "voids: sphere radii are the radii of the void MS volumes")
        check(view["per_state"][0]["spheres"] == len(vol), "voids: every void drawn as a sphere")
        check(view["cartoon"] == view["protein_atoms"] > 2000, "voids: protein as cartoon")
        check_render(png, "voids scene")
    check(check_cxc(os.path.join(work, "v.cxc"), "v.cxc") == 1, "v.cxc opens one model")


def test_errors(tmp):
    work = os.path.join(tmp, "e")
    os.makedirs(work)
    a = data_abs("adk/adk_closed.pdb")
    cases = [("voids", a, "--pymol", "x.pml"),
             ("track", a, "--chimerax", "x.cxc"),
             ("morph", a, a, "--frames", "2", "--pymol", "x.pml"),
             ("voids", a, "--pdb", "v.pdb", "--pymol", "-")]
    for c in cases:
        p = run(*c, cwd=work)
        check(p.returncode != 0 and b"--pymol" in p.stderr, f"{' '.join(c[:1] + c[2:])}: "
              f"usage error ({p.returncode}, {p.stderr.decode()[:200]})")
    shutil.copy(a, os.path.join(work, "my protein.pdb"))
    p = run("voids", "my protein.pdb", "--pdb", "v w.pdb", "--pymol", "x.pml", cwd=work)
    check(p.returncode == 2 and b"v w.pdb" in p.stderr, f"path with a space: exit 2, named")
    p = run("track", a, "--pdb", "t.pdb", "--pymol", "nodir/x.pml", cwd=work)
    check(p.returncode != 0, "a script that cannot be written fails the run")
    check(sorted(os.listdir(work)) == ["my protein.pdb"],
          f"failed runs leave nothing behind: {os.listdir(work)}")


def main():
    if shutil.which("pymol", path="/usr/bin:/bin") is None:
        print("skipped: pymol not installed")
        return report()
    with tempfile.TemporaryDirectory() as tmp:
        test_morph_and_track(tmp)
        test_trajectory(tmp)
        test_voids(tmp)
        test_errors(tmp)
    return report()


if __name__ == "__main__":
    sys.exit(main())
