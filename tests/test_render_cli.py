#!/usr/bin/python3
"""tests/test_render_cli.py: `molmorph render`, `view` and `plot` end to end.

Images are judged by content, never against stored images: PNG files are
checked with our own reader of the PNG chunk structure (zlib, CRCs) and with
OpenImageIO's iinfo/oiiotool (pixels converted to PPM), colours against the
conventions they must follow (CPK grey/red/blue, the plot's documented series
colours), the geometry against the input files (the atom a pick must name is
worked out here from the coordinates), and images against each other (matched
pairs coloured alike in A and B, one camera for a whole trajectory).  Every
headless run has DISPLAY unset, so molmorph starts and removes its own Xvfb.
"""
import json
import os
import re
import resource
import shutil
import struct
import subprocess
import sys
import tempfile
import threading
import time
import zlib

import numpy as np
from oracle import data, RUN_TAG, tagged_processes  # noqa: E402

MOLMORPH = os.environ.get("MOLMORPH", "bin/molmorph")
HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(os.path.dirname(HERE), "data")
ADK_OPEN = data("adk/adk_open.pdb")
ADK_CLOSED = data("adk/adk_closed.pdb")
HELIX = os.path.join(DATA, "ala12_helix.pdb")
STRAND = os.path.join(DATA, "ala12_strand.pdb")
C60 = os.path.join(DATA, "c60.pdb")

passed = 0
failed = 0
TMP = tempfile.mkdtemp(prefix="mm_render_")


def check(cond, what):
    global passed, failed
    if cond:
        passed += 1
    else:
        failed += 1
        print("FAIL: " + what, file=sys.stderr)
    return cond


def headless_env(**extra):
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    env.update(extra)
    return env




def orphaned_servers(tag):
    """X servers a finished molmorph run left running: molmorph stops and
    reaps its own server before it exits, so any process still carrying the
    run's tag is one it left behind."""
    return [p for p in tagged_processes(tag) if p[1].startswith("Xvfb")]


def run(*args, env=None, timeout=120, preexec_fn=None):
    """Runs molmorph headless; also checks it left no X server behind.  A
    run that outlives `timeout` is killed and returns exit status None.  Under
    `make test SAN=1`, LeakSanitizer's own tracer now and then crashes while
    stopping llvmpipe's threads at exit ("LeakSanitizer has encountered a
    fatal error", no report): that run, and only that, is repeated once."""
    tag = "%d-%s" % (os.getpid(), os.urandom(6).hex())
    env = dict(env or headless_env())
    env[RUN_TAG] = tag
    for attempt in range(2):
        try:
            p = subprocess.run([MOLMORPH] + [str(a) for a in args], capture_output=True,
                               text=True, env=env, timeout=timeout, preexec_fn=preexec_fn)
        except subprocess.TimeoutExpired as e:
            out = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
            err = e.stderr.decode() if isinstance(e.stderr, bytes) else (e.stderr or "")
            p = subprocess.CompletedProcess(e.cmd, None, out, err)
        if "LeakSanitizer has encountered a fatal error" not in p.stderr:
            break
    left = orphaned_servers(tag)
    check(not left, "X server left behind by %s: %s" % (" ".join(map(str, args)), left))
    for pid, _ in left:
        try:
            os.kill(pid, 9)
        except OSError:
            pass
    return p


def tmp(name):
    return os.path.join(TMP, name)


# ------------------------------------------------------------------ images

def png_header(path):
    """(width, height, colour type) from our own walk over the PNG chunks:
    signature, every chunk's CRC, IHDR, and the inflated size of the IDATs."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return None
    pos, idat, ihdr = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        crc = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])[0]
        if zlib.crc32(kind + body) & 0xffffffff != crc:
            return None
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, ctype = ihdr[0], ihdr[1], ihdr[2], ihdr[3]
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[ctype]
    raw = zlib.decompress(idat)
    if depth != 8 or len(raw) != h * (1 + w * channels):
        return None
    return w, h, ctype


def iinfo(path):
    p = subprocess.run(["iinfo", "-v", path], capture_output=True, text=True)
    return p.stdout


def pixels(path, subimage=None):
    """RGB pixels (h, w, 3) through oiiotool, as a PPM."""
    out = tmp("px.ppm")
    cmd = ["oiiotool", path]
    if subimage is not None:
        cmd += ["--subimage", str(subimage)]
    subprocess.run(cmd + ["--ch", "R,G,B", "-d", "uint8", "-o", out], check=True,
                   capture_output=True)
    with open(out, "rb") as f:
        data = f.read()
    tokens, pos = [], 0
    while len(tokens) < 4:
        m = re.compile(rb"\s*(#[^\n]*\n\s*)*(\S+)").match(data, pos)
        tokens.append(m.group(2))
        pos = m.end()
    w, h = int(tokens[1]), int(tokens[2])
    return np.frombuffer(data[pos + 1:pos + 1 + w * h * 3], np.uint8).reshape(h, w, 3)


def foreground(px):
    return np.any(np.abs(px.astype(int) - 255) > 6, axis=2)


def bbox(mask):
    ys, xs = np.nonzero(mask)
    return (xs.min(), ys.min(), xs.max(), ys.max()) if len(xs) else None


def classes(px):
    """Masks of CPK carbon grey, oxygen red and nitrogen blue under shading."""
    p = px.astype(int)
    r, g, b = p[..., 0], p[..., 1], p[..., 2]
    grey = (np.abs(r - g) < 12) & (np.abs(g - b) < 12) & (r > 40) & (r < 225)
    red = (r > g + 80) & (r > b + 80)
    blue = (b > r + 60) & (b > g + 40)
    return grey, red, blue


def near_colour(px, rgb, tol=14):
    return np.all(np.abs(px.astype(int) - np.array(rgb)) <= tol, axis=2)


def atoms_of(path):
    """(serial, name, resname, chain, resseq, x, y, z) of the ATOM/HETATM
    records of the first model, heavy atoms only (molmorph's default)."""
    out = []
    for line in open(path):
        if line.startswith("ENDMDL"):
            break
        if line.startswith(("ATOM", "HETATM")):
            element = line[76:78].strip() or line[12:14].strip()[0]
            if element in ("H", "D"):
                continue
            out.append((int(line[6:11]), line[12:16].strip(), line[17:21].strip(),
                        line[21].strip(), int(line[22:26]), float(line[30:38]),
                        float(line[38:46]), float(line[46:54])))
    return out


# ------------------------------------------------------------------ tests

def test_adk_png():
    out = tmp("a.png")
    p = run("render", ADK_OPEN, "--size", "800x600", "-o", out)
    if not check(p.returncode == 0, "render AdK: exit %d: %s" % (p.returncode, p.stderr)):
        return
    check(png_header(out) == (800, 600, 6) or png_header(out) == (800, 600, 2),
          "PNG structure/size: %s" % (png_header(out),))
    check("800 x  600" in iinfo(out), "iinfo size: " + iinfo(out))
    px = pixels(out)
    fg = foreground(px)
    frac = fg.mean()
    check(0.2 < frac < 0.9, "AdK covers %.2f of the image" % frac)
    x0, y0, x1, y1 = bbox(fg)
    check(x0 > 0 and y0 > 0 and x1 < 799 and y1 < 599, "AdK touches the border: %s" %
          ((x0, y0, x1, y1),))
    grey, red, blue = (m[fg].mean() for m in classes(px))
    check(grey > 0.15 and red > 0.05 and blue > 0.02,
          "CPK colours: grey %.3f red %.3f blue %.3f" % (grey, red, blue))
    elements = [a[1][0] for a in atoms_of(ADK_OPEN)]
    check(elements.count("C") > elements.count("O") > elements.count("N") and grey > blue,
          "carbon grey must outweigh nitrogen blue (C %d, N %d)" %
          (elements.count("C"), elements.count("N")))
    check(oct(os.stat(out).st_mode & 0o777) != "0o600", "image is private (mode 0600)")


def morph(a, b, frames, name):
    out, rep = tmp(name + ".pdb"), tmp(name + ".json")
    p = run("morph", a, b, "--frames", frames, "-o", out, "--report", rep, "-q")
    check(p.returncode == 0, "morph %s: %s" % (name, p.stderr))
    return out, rep


def test_trajectory_gif_and_strip():
    traj, _ = morph(HELIX, STRAND, 6, "ala")
    gif = tmp("m.gif")
    p = run("render", traj, "-o", gif, "--size", "320x240", "-q")
    if not check(p.returncode == 0, "render GIF: %s" % p.stderr):
        return
    info = iinfo(gif)
    check("6 subimages" in info, "GIF frames: " + info)
    check(p.stderr == "", "-q is silent: %r" % p.stderr)
    frames = [pixels(gif, k) for k in range(6)]
    masks = [foreground(f) for f in frames]
    for k, m in enumerate(masks):
        b = bbox(m)
        check(b and b[0] > 0 and b[1] > 0 and b[2] < 319 and b[3] < 239,
              "frame %d clipped: %s" % (k + 1, b))
    change = np.mean(masks[0] != masks[5])
    check(change > 0.05, "helix and strand frames look alike (%.3f)" % change)
    strip = tmp("strip.png")
    p = run("render", traj, "-o", strip, "--size", "320x240", "--strip", "-q")
    check(p.returncode == 0 and png_header(strip)[:2] == (1920, 240),
          "strip: %s %s" % (p.stderr, png_header(strip) if os.path.exists(strip) else None))
    # One camera for the trajectory: frame 1 alone fills more of its image
    # than it does in the strip, whose camera holds the stretched strand too.
    one = tmp("f1.png")
    run("render", traj, "--frame", "1", "-o", one, "--size", "320x240")
    alone, shared = foreground(pixels(one)).mean(), foreground(pixels(strip)[:, :320]).mean()
    check(alone > 1.2 * shared, "frame 1 alone %.3f vs in the strip %.3f" % (alone, shared))
    p = run("render", traj, "-o", tmp("six.png"))
    check(p.returncode == 1 and not os.path.exists(tmp("six.png")),
          "6 frames into one PNG must be refused: %d" % p.returncode)


def reversed_copy(src, dst):
    lines = open(src).read().splitlines()
    atoms = [l for l in lines if l.startswith(("ATOM", "HETATM"))]
    rest = [l for l in lines if l.startswith(("REMARK", "CRYST1"))]
    open(dst, "w").write("\n".join(rest + atoms[::-1] + ["END"]) + "\n")


def test_match_colours():
    """B is A with its atoms in reverse order, so pair k is (k, n-1-k): A
    coloured by side a and B by side b must look the same; B coloured as if it
    were side a must not; the morph's particles (colour k) must match A."""
    b = tmp("rev.pdb")
    reversed_copy(HELIX, b)
    traj, rep = morph(HELIX, b, 2, "revmorph")
    pairs = json.load(open(rep))["pairs"]
    n = len(pairs)
    check(pairs == [[i, n - 1 - i] for i in range(n)], "reversed pairs: %s" % pairs[:3])
    common = ["--color", "match", "--view", "z", "--size", "400x300"]
    ia, ib, iw, im = (tmp(x) for x in ("ma.png", "mb.png", "mw.png", "mm.png"))
    runs = [run("render", HELIX, "--report", rep, "--side", "a", "-o", ia, *common),
            run("render", b, "--report", rep, "--side", "b", "-o", ib, *common),
            run("render", b, "--report", rep, "--side", "a", "-o", iw, *common),
            run("render", traj, "--frame", "1", "-o", im, *common)]
    if not check(all(p.returncode == 0 for p in runs),
                 "match renders: %s" % [p.stderr for p in runs]):
        return
    pa, pb, pw, pm = (pixels(x).astype(int) for x in (ia, ib, iw, im))

    def differ(x, y):
        return np.mean(np.any(np.abs(x - y) > 30, axis=2))
    check(differ(pa, pb) < 0.01, "A side a vs B side b differ on %.3f" % differ(pa, pb))
    check(differ(pa, pw) > 0.1, "B with the wrong side looks like A (%.3f)" % differ(pa, pw))
    check(differ(pa, pm) < 0.01, "morph particles vs A differ on %.3f" % differ(pa, pm))
    many = len({tuple(c) for c in pa[foreground(pa)][::7].tolist()})
    check(many > 100, "match colours: only %d distinct colours" % many)
    p = run("render", C60, "--color", "match", "--report", tmp("missing.json"), "-o", tmp("x.png"))
    check(p.returncode == 2, "missing report: exit %d" % p.returncode)
    p = run("render", HELIX, "--report", rep, "-o", tmp("x.png"))
    check(p.returncode == 1, "--report without --color match: exit %d" % p.returncode)


def test_skeleton_and_voids():
    sph, skel, void = tmp("c60.png"), tmp("c60s.png"), tmp("c60v.png")
    ok = run("render", C60, "-o", sph, "--size", "400x300").returncode == 0
    ok &= run("render", C60, "--style", "skeleton", "-o", skel, "--size", "400x300").returncode == 0
    ok &= run("render", C60, "--color", "void", "-o", void, "--size", "400x300").returncode == 0
    if not check(ok, "c60 renders"):
        return
    ps, pk, pv = pixels(sph), pixels(skel), pixels(void)
    fs, fk = foreground(ps), foreground(pk)
    check(fk.mean() < 0.8 * fs.mean(), "skeleton covers %.3f, spheres %.3f" %
          (fk.mean(), fs.mean()))
    s0, k0 = bbox(fs), bbox(fk)
    check(k0[0] >= s0[0] and k0[1] >= s0[1] and k0[2] <= s0[2] and k0[3] <= s0[3],
          "skeleton %s outside the spheres' %s" % (k0, s0))
    p = pk.astype(int)
    r, g, b = p[..., 0], p[..., 1], p[..., 2]
    faces = np.mean((b > r + 25) & fk)
    edges = np.mean((r < 90) & (np.abs(r - g) < 15) & (np.abs(g - b) < 15) & fk)
    check(faces > 0.01, "translucent steel-blue triangles: %.3f" % faces)
    check(edges > 0.002, "dark edges: %.4f" % edges)
    # C60 has one void (molmorph voids, checked against GUDHI elsewhere): it
    # must show magenta inside gold lining atoms.
    q = pv.astype(int)
    magenta = np.mean((q[..., 0] > q[..., 1] + 80) & (q[..., 2] > q[..., 1] + 60))
    gold = np.mean((q[..., 0] > q[..., 2] + 100) & (q[..., 1] > q[..., 2] + 50))
    check(magenta > 0.005 and gold > 0.1, "void %.3f lining %.3f" % (magenta, gold))


def test_lod_level():
    out = tmp("lod.png")
    p = run("render", ADK_OPEN, "--lod", "3", "--color", "level", "-o", out, "--size", "400x300")
    if not check(p.returncode == 0, "lod: %s" % p.stderr):
        return
    px = pixels(out).astype(float)
    fg = foreground(px.astype(np.uint8)) & (px.sum(axis=2) > 60)
    c = px[fg]
    # one level, one colour: every pixel a shade of it (unit vectors agree)
    u = c / np.linalg.norm(c, axis=1, keepdims=True)
    spread = np.linalg.norm(u - u.mean(axis=0), axis=1)
    check(np.percentile(spread, 90) < 0.12, "level colour spread %.3f" %
          np.percentile(spread, 90))


def picked_atom_oracle(path):
    """The atoms a click at the image centre may hit under --view z: the
    camera looks down -z at the centre of the spheres' bounds, so the ray is
    the z axis through it; the nearest atoms whose discs (radius 1.70 for
    carbon, Bondi) cover it, as serials (C60 is symmetric: ties are real)."""
    atoms = atoms_of(path)
    xyz = np.array([a[5:8] for a in atoms])
    lo, hi = (xyz - 1.7).min(axis=0), (xyz + 1.7).max(axis=0)
    c = (lo + hi) / 2
    d2 = ((xyz[:, :2] - c[:2]) ** 2).sum(axis=1)
    hit = np.nonzero(d2 < 1.7 ** 2 - 0.05)[0]
    depth = xyz[hit, 2] + np.sqrt(1.7 ** 2 - d2[hit])
    return {atoms[i][0] for i, z in zip(hit, depth) if z > depth.max() - 0.02}


def test_view():
    traj = tmp("ala.pdb")
    p = run("view", traj, "--script", "h n n p plus q", timeout=60)
    check(p.returncode == 0, "view: exit %d: %s" % (p.returncode, p.stderr))
    lines = p.stdout.splitlines()
    frames = [l for l in lines if l.startswith("frame ")]
    check(frames == ["frame 1/6", "frame 2/6", "frame 3/6", "frame 2/6"],
          "frames stepped: %s" % frames)
    check(any(l.startswith("level 1/") for l in lines), "plus: next level: %s" % lines)
    check("n, Right" in p.stdout and "q, Escape" in p.stdout, "help lists the keys")
    p = run("view", C60, "--view", "z", "--size", "400x300", "--script", "pick:200,150 q",
            timeout=60)
    want = picked_atom_oracle(C60)
    pick = [l for l in p.stdout.splitlines() if l.startswith("pick: ")]
    m = re.search(r"chain (\S+) residue (\S+) (-?\d+) atom (\S+) serial (\d+)", pick[0]) \
        if pick else None
    check(p.returncode == 0 and m is not None, "pick printed: %s %s" % (p.stdout, p.stderr))
    if m:
        check(int(m.group(5)) in want and len(want) < 5,
              "picked %s, the front atoms on the centre ray are %s" % (pick[0], want))


def test_plot():
    traj, _ = morph(ADK_CLOSED, ADK_OPEN, 4, "adk4")
    rep = tmp("track.json")
    p = run("track", traj, "--probe", "1.4", "--json", "-o", rep, "-q")
    if not check(p.returncode == 0, "track: %s" % p.stderr):
        return
    out = tmp("plot.png")
    p = run("plot", rep, "-o", out, "--size", "800x600")
    if not check(p.returncode == 0, "plot: %s" % p.stderr):
        return
    check(png_header(out)[:2] == (800, 600), "plot size")
    px = pixels(out)
    check(foreground(px).mean() > 0.01, "plot is blank")
    report = json.load(open(rep))
    series = {"beta1 blue": (31, 119, 180), "beta2 red": (214, 39, 40),
              "total volume green": (44, 160, 44)}
    if report["tracks"]:
        series["largest track purple"] = (148, 103, 189)
    for name, rgb in series.items():
        n = int(near_colour(px, rgb).sum())
        check(n > 50, "%s: %d pixels" % (name, n))
    top, bottom = px[:300], px[300:]
    check(near_colour(top, series["beta1 blue"]).sum() > 50 and
          near_colour(bottom, series["total volume green"]).sum() > 50,
          "betti numbers on top, volumes below")
    direct = tmp("track_plot.png")
    p = run("track", traj, "--probe", "1.4", "-q", "-o", tmp("track.txt"), "--plot", direct)
    check(p.returncode == 0 and os.path.exists(direct), "track --plot: %s" % p.stderr)
    if p.returncode == 0:
        check(near_colour(pixels(direct), series["beta1 blue"]).sum() > 50,
              "track --plot draws the same chart")
    check(not [f for f in os.listdir("/tmp") if f.startswith("molmorph-track-")],
          "track --plot leaves no temporary report")
    bad = tmp("bad.json")
    open(bad, "w").write('{"frames": [{"frame": 1}]}')
    p = run("plot", bad, "-o", tmp("bad.png"))
    check(p.returncode == 2 and not os.path.exists(tmp("bad.png")), "bad report: %d" % p.returncode)


def test_headless_errors():
    empty = tmp("nopath")
    os.makedirs(empty, exist_ok=True)
    out = tmp("noxvfb.png")
    p = run("render", C60, "-o", out, env=headless_env(PATH=empty))
    check(p.returncode == 2, "no Xvfb: exit %d" % p.returncode)
    check("apt-get install xvfb" in p.stderr, "no Xvfb: message %r" % p.stderr)
    check(not os.path.exists(out), "no Xvfb: no output file")
    p = run("view", C60, "--script", "q", env=headless_env(PATH=empty))
    check(p.returncode == 2 and "apt-get install xvfb" in p.stderr, "view without Xvfb")
    p = run("render", tmp("missing.pdb"), "-o", out)
    check(p.returncode == 2 and "missing.pdb" in p.stderr, "missing input: %d" % p.returncode)
    garbage = tmp("garbage.pdb")
    open(garbage, "w").write("this is not a molecule\n")
    p = run("render", garbage, "-o", out)
    check(p.returncode == 2, "garbage input: %d" % p.returncode)
    p = run("render", C60, "-o", out, "--frame", "3")
    check(p.returncode == 2, "--frame past the end: %d" % p.returncode)
    p = run("render", C60, "-o", out, "--color", "plaid")
    check(p.returncode == 1, "bad --color: %d" % p.returncode)
    p = run("render", C60, "-o", out, "--size", "80")
    check(p.returncode == 1, "bad --size: %d" % p.returncode)
    check(not [f for f in os.listdir(TMP) if ".tmp" in f], "temporary files left behind")


def private_xvfb(*extra):
    """A server of our own for the GL tests, its display taken with
    -displayfd (no race with other servers).  Returns (process, ":N"), or
    (None, None) when it does not start."""
    r, w = os.pipe()
    proc = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", "640x480x24",
                             "-nolisten", "tcp"] + list(extra), pass_fds=(w,),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(w)
    with os.fdopen(r, "rb") as f:
        line = f.readline().decode().strip()
    if not line.isdigit():
        proc.kill()
        proc.wait()
        return None, None
    return proc, ":" + line


def stop_xvfb(proc):
    proc.terminate()
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def no_core():
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


def c60_models(n):
    """C60 as an n-model PDB (the same model n times)."""
    path = tmp("c60x%d.pdb" % n)
    atoms = [l for l in open(C60) if l.startswith(("ATOM", "HETATM"))]
    with open(path, "w") as f:
        for m in range(n):
            f.write("MODEL     %4d\n" % (m + 1))
            f.writelines(atoms)
            f.write("ENDMDL\n")
        f.write("END\n")
    return path


def numbered_xvfb():
    """An old-style server on a numbered display with a lock file, as
    xvfb-run and other programs start them (the kind the harness once
    blamed on molmorph).  Returns (process, display)."""
    for d in range(900, 1000):
        if os.path.exists("/tmp/.X%d-lock" % d) or os.path.exists("/tmp/.X11-unix/X%d" % d):
            continue
        proc = subprocess.Popen(["Xvfb", ":%d" % d, "-nolisten", "tcp"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(200):
            if os.path.exists("/tmp/.X11-unix/X%d" % d) or proc.poll() is not None:
                break
            time.sleep(0.02)
        if proc.poll() is None:
            return proc, ":%d" % d
    return None, None


def test_left_behind_check():
    """The harness's own check: a server of another program started while
    molmorph runs is not blamed on it, and a server a run really left
    behind is found."""
    foreign = []
    starter = threading.Timer(0.3, lambda: foreign.append(numbered_xvfb()))
    starter.start()
    p = run("render", C60, "-o", tmp("attr.png"), "--size", "64x48")
    starter.join()
    check(p.returncode == 0, "render beside a foreign server: %s" % p.stderr)
    for proc, _ in foreign:
        if proc:
            stop_xvfb(proc)
    tag = "leftover-%s" % os.urandom(4).hex()
    left = subprocess.Popen(["Xvfb", "-displayfd", "1", "-nolisten", "tcp"],
                            env=dict(os.environ, **{RUN_TAG: tag}),
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    left.stdout.readline()
    check(orphaned_servers(tag) == [(left.pid, "Xvfb")], "a tagged leftover server is found")
    stop_xvfb(left)


def test_view_script_end():
    p = run("view", C60, "--size", "200x150", "--script", "h r", timeout=60)
    check(p.returncode == 0, "view --script without q ends: exit %s" % p.returncode)
    check("q, Escape" in p.stdout, "the script ran before the end: %r" % p.stdout[:200])
    p = run("view", C60, "--size", "200x150", "--script", "", timeout=60)
    check(p.returncode == 0, "view with an empty script ends: exit %s" % p.returncode)


def test_lod_range():
    h = run("hierarchy", C60, "--json")
    levels = json.loads(h.stdout)["levels_count"] if h.returncode == 0 else 0
    bad = run("hierarchy", C60, "--level", "999", "-o", tmp("l999.xyzr"))
    want = "no level 999 (the hierarchy has %d)" % levels
    check(bad.returncode == 2 and want in bad.stderr, "hierarchy --level 999: %s" % bad.stderr)
    out = tmp("lod999.png")
    p = run("render", C60, "--lod", "999", "-o", out, "--size", "64x48")
    check(p.returncode == bad.returncode and p.stderr.strip() == "molmorph render: " + want,
          "render --lod 999: exit %s %r" % (p.returncode, p.stderr))
    check(not os.path.exists(out), "render --lod 999 wrote nothing")
    p = run("view", C60, "--lod", "999", "--script", "q", timeout=60)
    check(p.returncode == 2 and p.stderr.strip() == "molmorph view: " + want,
          "view --lod 999: exit %s %r" % (p.returncode, p.stderr))
    p = run("render", C60, "--lod", str(levels - 1), "-o", out, "--size", "64x48")
    check(p.returncode == 0, "render --lod %d (the top level): %s" % (levels - 1, p.stderr))


def test_strip_cap():
    src = c60_models(12)
    out = tmp("huge_strip.png")
    p = run("render", src, "--strip", "--size", "8192x8192", "-o", out, timeout=120)
    check(p.returncode == 2 and "over the limit of 2 GiB" in p.stderr,
          "12 x 8192x8192 strip refused: exit %s %r" % (p.returncode, p.stderr[-300:]))
    check(not os.path.exists(out), "refused strip: no output")
    p = run("render", src, "--strip", "--size", "64x48", "-o", out)
    check(p.returncode == 0 and png_header(out)[:2] == (64 * 10, 48 * 2),
          "a small strip of the same frames: %s" % p.stderr)


def test_no_glx():
    proc, display = private_xvfb("-extension", "GLX")
    if not check(proc is not None, "a private Xvfb without GLX starts"):
        return
    try:
        env = dict(os.environ, DISPLAY=display)
        rep = tmp("c60_track.json")
        t = run("track", c60_models(3), "--json", "-o", rep, "-q")
        cases = [("render", C60, "-o", tmp("noglx.png"), "--size", "64x48"),
                 ("view", C60, "--script", "q"),
                 ("plot", rep, "-o", tmp("noglx_plot.png"))]
        check(t.returncode == 0, "track for the plot: %s" % t.stderr)
        for args in cases:
            p = run(*args, env=env, preexec_fn=no_core, timeout=60)
            check(p.returncode == 2 and "no GLX extension" in p.stderr,
                  "%s without GLX: exit %s %r" % (args[0], p.returncode, p.stderr[-300:]))
        check(not os.path.exists(tmp("noglx.png")) and not os.path.exists(tmp("noglx_plot.png")),
              "nothing written without GLX")
    finally:
        stop_xvfb(proc)


def test_low_ulimit():
    if os.environ.get("MM_BUILD", "build").rstrip("/").endswith("-san"):
        # AddressSanitizer's shadow memory alone exceeds the limit under test.
        print("skipped: render under a low ulimit -v (not under the sanitizers)", file=sys.stderr)
        return

    def limit():
        no_core()
        resource.setrlimit(resource.RLIMIT_AS, (600 << 20, 600 << 20))
    out = tmp("ulimit.png")
    for args in (("render", C60, "-o", out, "--size", "64x48"), ("view", C60, "--script", "q")):
        p = run(*args, preexec_fn=limit, timeout=60)
        check(p.returncode == 2 and "ulimit -v" in p.stderr,
              "%s under ulimit -v 600 MiB: exit %s %r" % (args[0], p.returncode, p.stderr[-300:]))
    check(not os.path.exists(out), "nothing written under a low ulimit -v")


def test_x_server_lost():
    """The X server going away mid-session ends molmorph with status 2 and
    a message, not Xlib's exit(1)."""
    proc, display = private_xvfb()
    if not check(proc is not None, "a private Xvfb starts"):
        return
    env = dict(os.environ, DISPLAY=display)
    view = subprocess.Popen([MOLMORPH, "view", C60, "--size", "200x150", "--script",
                             " ".join(["r"] * 600)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, preexec_fn=no_core)
    first = view.stdout.readline()
    time.sleep(0.5)
    stop_xvfb(proc)
    try:
        out, err = view.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        view.kill()
        out, err = view.communicate()
    check(first.startswith("frame 1/1"), "view started: %r" % first)
    check(view.returncode == 2 and "lost the connection to X display" in err,
          "X server lost: exit %s %r" % (view.returncode, err[-300:]))


def main():
    for t in (test_adk_png, test_trajectory_gif_and_strip, test_match_colours,
              test_skeleton_and_voids, test_lod_level, test_view, test_plot,
              test_headless_errors, test_left_behind_check, test_view_script_end,
              test_lod_range, test_strip_cap, test_no_glx, test_low_ulimit,
              test_x_server_lost):
        try:
            t()
        except Exception as e:  # a crash in one test is a failure, not an abort
            check(False, "%s raised %r" % (t.__name__, e))
    shutil.rmtree(TMP, ignore_errors=True)
    print("%d passed, %d failed" % (passed, failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
