#!/usr/bin/python3
"""tests/test_cartoon.py: `render --style cartoon`, `--color rainbow|match`
and `--side-by-side`.

The secondary structure of viz/cartoon.c is compared with DSSP (mkdssp, the
Debian `dssp` package) residue by residue in three states (helix, strand,
coil); images are compared with reference images committed in
tests/data/render with OpenImageIO's idiff (a per-pixel tolerance and a
share of pixels allowed over it), and judged by content: the helix demo's
ribbon is red (helix colour), a rainbow runs from blue at the N-terminus to
red at the C-terminus, and the A and B halves of a side-by-side image share
their camera (A fitted onto B overlaps B's outline).  Regenerate a reference
after an intentional change with MM_UPDATE_REFS=1 and look at it first.
"""
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

from oracle import check, report, data, skipped, BUILD  # noqa: E402

MOLMORPH = os.environ.get("MOLMORPH", "bin/molmorph")
HERE = os.path.dirname(os.path.abspath(__file__))
REFS = os.path.join(HERE, "data", "render")
HELIX = os.path.join(os.path.dirname(HERE), "data", "ala12_helix.pdb")
STRAND = os.path.join(os.path.dirname(HERE), "data", "ala12_strand.pdb")
TMP = tempfile.mkdtemp(prefix="mm_cartoon_")
UPDATE = os.environ.get("MM_UPDATE_REFS") == "1"


def run(*args):
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    return subprocess.run([MOLMORPH] + [str(a) for a in args], capture_output=True, text=True,
                          env=env, timeout=300)


def pixels(path):
    ppm = os.path.join(TMP, "px.ppm")
    subprocess.run(["oiiotool", path, "--ch", "R,G,B", "-d", "uint8", "-o", ppm], check=True,
                   capture_output=True)
    with open(ppm, "rb") as fh:
        raw = fh.read()
    parts = raw.split(b"\n", 3)
    w, h = map(int, parts[1].split())
    return np.frombuffer(parts[3], dtype=np.uint8)[: w * h * 3].reshape(h, w, 3)


def idiff(ref, new):
    """OpenImageIO's idiff: at most 2% of the pixels may differ by more than
    0.1 (of full scale); software GL is deterministic here, the tolerance
    is for other Mesa versions."""
    p = subprocess.run(["idiff", "-fail", "0.1", "-failpercent", "2", "-warn", "0.05",
                        "-warnpercent", "100", ref, new], capture_output=True, text=True)
    return p.returncode in (0, 1), p.stdout.strip().splitlines()[-1:] or [p.stderr]


def compare_ref(name, new):
    ref = os.path.join(REFS, name)
    if UPDATE:
        shutil.copy(new, ref)
    if not check(os.path.exists(ref), f"reference {ref} exists"):
        return
    ok, why = idiff(ref, new)
    check(ok, f"{name}: idiff against the reference: {why}")


def foreground(px):
    return np.abs(px.astype(int) - 255).sum(axis=2) > 30


# ------------------------------------------------------------ DSSP oracle

def dssp_states(path):
    """Three-state DSSP (H, G, I -> H; E -> E; the rest C) per residue, and
    the Cα / O trace, both from the same file read by gemmi."""
    import gemmi
    st = gemmi.read_structure(path)
    for c in st[0]:
        if not c.name.strip():
            c.name = "A"
    st.remove_waters()
    st.remove_hydrogens()
    pdb, out = os.path.join(TMP, "x.pdb"), os.path.join(TMP, "x.dssp")
    rename = {"HSD": "HIS", "HSE": "HIS", "HSP": "HIS"}
    body = [l[:17] + rename.get(l[17:20], l[17:20]) + l[20:]
            for l in st.make_minimal_pdb().splitlines() if l.startswith("ATOM")]
    with open(pdb, "w") as fh:  # mkdssp wants a HEADER and a CRYST1 record
        fh.write("HEADER    TEST" + " " * 36 + "01-JAN-00   XXXX\n")
        fh.write("CRYST1    1.000    1.000    1.000  90.00  90.00  90.00 P 1           1\n")
        fh.write("\n".join(body) + "\nEND\n")
    subprocess.run(["mkdssp", "--output-format", "dssp", pdb, out], check=True,
                   capture_output=True)
    lines = open(out).read().splitlines()
    k = next(i for i, l in enumerate(lines) if l.startswith("  #  RESIDUE"))
    ss = {(l[11], int(l[5:10]), l[10]): l[16] for l in lines[k + 1:] if l[13] != "!"}
    trace, prev = [], None
    for c in st[0]:
        for r in c:
            ca, o = r.find_atom("CA", "*"), r.find_atom("O", "*")
            if not ca:
                continue
            brk = prev is None or prev[0] != c.name or ca.pos.dist(prev[1]) > 4.3
            trace.append(((c.name, r.seqid.num, r.seqid.icode or " "), ca.pos, o.pos if o else ca.pos,
                          1 if o else 0, 1 if brk else 0))
            prev = (c.name, ca.pos)
    three = {"H": "H", "G": "H", "I": "H", "E": "E"}
    return "".join(three.get(ss.get(t[0], " "), "C") for t in trace), trace


def ours(trace):
    inp = f"{len(trace)}\n" + "".join(
        f"{ca.x} {ca.y} {ca.z} {o.x} {o.y} {o.z} {h} {b}\n" for _, ca, o, h, b in trace)
    p = subprocess.run([os.path.join(BUILD, "tools", "cartoon_ss")], input=inp,
                       capture_output=True, text=True)
    return p.stdout.strip()


def test_dssp():
    if not shutil.which("mkdssp"):
        return skipped("mkdssp not installed (apt-get install dssp)")
    files = [(HELIX, HELIX, None)] + [(f, data(f), q) for f, q in
                                      (("adk/adk_open.pdb", 0.78), ("adk/adk_closed.pdb", 0.72),
                                       ("pdb/1ATP.pdb", 0.75), ("pdb/2P0R.pdb", 0.62))]
    for name, path, floor in files:
        if not path or not os.path.exists(path):
            skipped("%s (DSSP comparison)" % name)
            continue
        ref, trace = dssp_states(path)
        got = ours(trace)
        if not check(len(got) == len(ref), f"{path}: {len(got)} states for {len(ref)} residues"):
            continue
        q3 = sum(a == b for a, b in zip(ref, got)) / len(ref)
        print(f"{os.path.basename(path)}: Q3 against DSSP {q3:.3f} ({len(ref)} residues)")
        if floor is None:
            # DSSP leaves the first and last residue of an ideal helix as coil
            # (no H-bond partner); the interior must be helix in both.
            check(ref[1:-1] == "H" * (len(ref) - 2) and got[1:-1] == ref[1:-1],
                  f"helix demo: DSSP {ref}, ours {got}")
        else:
            check(q3 >= floor, f"{path}: Q3 {q3:.3f} < {floor}")
    # An isolated strand has no sheet partner: DSSP and we both say coil.
    ref, trace = dssp_states(STRAND)
    check(ours(trace) == ref == "C" * len(ref), f"strand demo: DSSP {ref}, ours {ours(trace)}")


# ------------------------------------------------------------ images

def test_helix_cartoon():
    out = os.path.join(TMP, "helix_cartoon.png")
    p = run("render", HELIX, "--style", "cartoon", "--size", "320x240", "-o", out)
    if not check(p.returncode == 0, f"render helix cartoon: {p.stderr}"):
        return
    px = pixels(out)
    fg = foreground(px)
    red = fg & (px[..., 0] > px[..., 1] + 60) & (px[..., 0] > px[..., 2] + 60)
    check(fg.sum() > 3000, f"the ribbon covers {fg.sum()} pixels")
    check(red.sum() > 0.8 * fg.sum(), f"helix ribbon is red: {red.sum()} of {fg.sum()}")
    compare_ref("helix_cartoon.png", out)
    # The comparison can fail: the sphere render of the same helix is not it.
    sph = os.path.join(TMP, "helix_spheres.png")
    run("render", HELIX, "--size", "320x240", "-o", sph)
    ok, _ = idiff(os.path.join(REFS, "helix_cartoon.png"), sph)
    check(not ok, "idiff tells spheres from the cartoon")


def test_rainbow_side_by_side():
    a, b = data("adk/adk_closed.pdb"), data("adk/adk_open.pdb")
    if not os.path.exists(a):
        return skipped("adk data")
    out = os.path.join(TMP, "adk_rainbow_sbs.png")
    p = run("render", a, b, "--side-by-side", "--style", "cartoon", "--color", "rainbow",
            "--size", "320x240", "-o", out)
    if not check(p.returncode == 0, f"side-by-side: {p.stderr}"):
        return
    px = pixels(out)
    check(px.shape[:2] == (240, 640), f"two 320x240 views side by side: {px.shape}")
    left, right = foreground(px[:, :320]), foreground(px[:, 320:])
    # One camera, A fitted onto B: the CORE domain overlaps, so the two
    # silhouettes share most of their pixels (different cameras or no fit
    # would not).
    both = (left & right).sum() / max(1, min(left.sum(), right.sum()))
    check(both > 0.4, f"A and B overlap after the fit: {both:.2f}")
    blue = foreground(px) & (px[..., 2] > 150) & (px[..., 0] < 80) & (px[..., 1] < 120)
    red = foreground(px) & (px[..., 0] > 150) & (px[..., 1] < 80) & (px[..., 2] < 80)
    check(blue.sum() > 100 and red.sum() > 100,
          f"rainbow shows blue (N) and red (C): {blue.sum()} {red.sum()}")
    compare_ref("adk_rainbow_sbs.png", out)


def test_match_side_by_side():
    a, b = data("adk/adk_closed.pdb"), data("adk/adk_open.pdb")
    if not os.path.exists(a):
        return skipped("adk data")
    rep = os.path.join(TMP, "m.json")
    p = run("morph", a, b, "--frames", "3", "-o", os.path.join(TMP, "m.pdb"), "--report", rep,
            "-q")
    if not check(p.returncode == 0, f"morph: {p.stderr}"):
        return
    out = os.path.join(TMP, "adk_match_sbs.png")
    p = run("render", a, b, "--side-by-side", "--color", "match", "--report", rep,
            "--size", "320x240", "-o", out)
    if not check(p.returncode == 0, f"match side-by-side: {p.stderr}"):
        return
    px = pixels(out)
    fg = foreground(px)
    cols = {tuple(c) for c in px[fg][::7]}
    # A smooth rainbow, not one colour per pair: far fewer distinct colours
    # than the 1,656 pairs would give after shading
    check(len(cols) > 50, f"{len(cols)} colours")
    compare_ref("adk_match_sbs.png", out)
    p = run("render", a, "--side-by-side", "-o", out)
    check(p.returncode == 1 and "two inputs" in p.stderr, f"one input refused: {p.stderr}")


def test_radii_bfactor():
    """--radii bfactor: two carbons with B-factors 5 and 1 are drawn as discs
    whose radii are 5:1 (without it, both have carbon's Bondi radius)."""
    pdb = os.path.join(TMP, "two.pdb")
    with open(pdb, "w") as fh:
        for k, (x, b) in enumerate(((-10.0, 5.0), (10.0, 1.0))):
            fh.write("ATOM  %5d  C   ALA A%4d    %8.3f%8.3f%8.3f  1.00%6.2f           C\n"
                     % (k + 1, k + 1, x, 0.0, 0.0, b))
        fh.write("END\n")
    widths = {}
    for mode in ("bfactor", "element"):
        out = os.path.join(TMP, f"two_{mode}.png")
        p = run("render", pdb, "--radii", mode, "--view", "z", "--size", "400x200", "-o", out)
        if not check(p.returncode == 0, f"render --radii {mode}: {p.stderr}"):
            return
        fg = foreground(pixels(out))
        cols = np.where(fg.any(axis=0))[0]
        split = (cols.min() + cols.max()) // 2
        left, right = fg[:, :split].any(axis=1).sum(), fg[:, split:].any(axis=1).sum()
        widths[mode] = left / max(1, right)
    check(4.0 < widths["bfactor"] < 6.0, f"B 5 vs B 1: disc heights {widths['bfactor']:.2f}")
    check(0.9 < widths["element"] < 1.1, f"element radii alike: {widths['element']:.2f}")


def hue_groups(px):
    """Hue bins (20° each) that hold at least 5% of the coloured
    foreground pixels."""
    a = px.astype(float) / 255
    mx, mn = a.max(axis=2), a.min(axis=2)
    sat = foreground(px) & (mx - mn > 0.12)
    r, g, b = a[..., 0][sat], a[..., 1][sat], a[..., 2][sat]
    h = np.degrees(np.arctan2(np.sqrt(3) * (g - b), 2 * r - g - b)) % 360
    counts = np.bincount((h // 20).astype(int), minlength=18)
    return int((counts >= 0.05 * max(1, sat.sum())).sum())


def test_domain_colours():
    """--color domain with a `morph --domains` report: AdK's three domains
    (CORE, LID, NMP) give three hues; --color chain gives one."""
    a, b = data("adk/adk_closed.pdb"), data("adk/adk_open.pdb")
    if not os.path.exists(a):
        return skipped("adk data")
    rep = os.path.join(TMP, "dom.json")
    p = run("morph", a, b, "--frames", "3", "--domains", "-o", os.path.join(TMP, "d.pdb"),
            "--report", rep, "-q")
    if not check(p.returncode == 0, f"morph --domains: {p.stderr}"):
        return
    import json
    ndom = len(json.load(open(rep))["domains"]["domains"])
    out, one = os.path.join(TMP, "dom.png"), os.path.join(TMP, "chain.png")
    p = run("render", a, "--style", "cartoon", "--color", "domain", "--report", rep,
            "--size", "320x240", "-o", out)
    if not check(p.returncode == 0, f"render --color domain: {p.stderr}"):
        return
    run("render", a, "--style", "cartoon", "--color", "chain", "--size", "320x240", "-o", one)
    got, base = hue_groups(pixels(out)), hue_groups(pixels(one))
    check(got >= min(ndom, 3) and base == 1, f"{ndom} domains: {got} hues (chain: {base})")
    p = run("render", a, "--color", "domain", "-o", out)
    check(p.returncode == 1 and "--report" in p.stderr, f"domain needs --report: {p.stderr}")


def light_edges(px):
    """The share of the silhouette's pixels (foreground next to white) that
    are light: blended with the background, as anti-aliasing makes them."""
    a = px.astype(int)
    bg = a.sum(axis=2) >= 750
    nb = np.zeros_like(bg)
    nb[1:] |= bg[:-1]
    nb[:-1] |= bg[1:]
    nb[:, 1:] |= bg[:, :-1]
    nb[:, :-1] |= bg[:, 1:]
    edge = ~bg & nb
    return (edge & (a.mean(axis=2) > 150)).sum() / max(1, edge.sum())


def test_gif_antialias():
    """A GIF gets FXAA: its silhouettes blend into the background, where the
    PNG's (no anti-aliasing) jump from ribbon to white."""
    gif, png = os.path.join(TMP, "h.gif"), os.path.join(TMP, "h.png")
    for out in (gif, png):
        p = run("render", HELIX, "--style", "cartoon", "--size", "320x240", "-o", out)
        if not check(p.returncode == 0, f"render {out}: {p.stderr}"):
            return
    g, q = light_edges(pixels(gif)), light_edges(pixels(png))
    check(g > 0.25 and q < 0.05, f"light silhouette pixels: GIF {g:.2f}, PNG {q:.2f}")


def test_errors():
    """Usage errors exit with status 1 (molmorph/cli.h, MM_CLI_EXIT_USAGE)."""
    p = run("render", HELIX, "--style", "cartoon", "--lod", "1", "-o", os.path.join(TMP, "x.png"))
    check(p.returncode == 1 and "cartoon" in p.stderr, f"cartoon with --lod refused: {p.stderr}")
    p = run("render", HELIX, "--style", "ribbon", "-o", os.path.join(TMP, "x.png"))
    check(p.returncode == 1 and "cartoon" in p.stderr, f"unknown style lists cartoon: {p.stderr}")


def main():
    for t in (test_dssp, test_helix_cartoon, test_rainbow_side_by_side, test_match_side_by_side,
              test_radii_bfactor, test_gif_antialias, test_domain_colours, test_errors):
        try:
            t()
        except Exception as e:  # a crash in one test is a failure, not an abort
            check(False, f"{t.__name__} raised {e!r}")
    shutil.rmtree(TMP, ignore_errors=True)
    return report()


if __name__ == "__main__":
    sys.exit(main())
