#!/usr/bin/python3
"""tests/test_render_cavities.py: `render --cavities` and strip captions.

Images are compared with reference images committed in tests/data/render
with OpenImageIO's idiff (a per-pixel tolerance and a share of pixels allowed
over it, as tests/test_cartoon.py does), and judged by content: C60's one
void (the demo builder's closed cage) is drawn in the void's colour at the
centre of the image and nowhere near the rim; the nanotube's one tunnel runs
along the tube's long axis (its colour spans most of the image width, in a
band about the tube's inner diameter high).  Each comparison is shown to be
able to fail (the C60 reference does not pass for the nanotube).  A --strip
frame carries a caption (dark text in its top left corner), a single image
none.  Regenerate a reference
after an intentional change with MM_UPDATE_REFS=1 and look at it first.
"""
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

from oracle import check, report, skipped, BUILD  # noqa: E402,F401

MOLMORPH = os.environ.get("MOLMORPH", "bin/molmorph")
HERE = os.path.dirname(os.path.abspath(__file__))
REFS = os.path.join(HERE, "data", "render")
TMP = tempfile.mkdtemp(prefix="mm_cavities_")
UPDATE = os.environ.get("MM_UPDATE_REFS") == "1"
DEMO = os.path.join(TMP, "demo")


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
    return np.frombuffer(parts[3], dtype=np.uint8)[: w * h * 3].reshape(h, w, 3).astype(int)


def idiff(ref, new):
    """At most 2% of the pixels may differ by more than 0.1 of full scale."""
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


def tinted(px):
    """Pixels that are not grey (atoms are drawn as faint grey ghosts over a
    white background; cavities are coloured)."""
    return (px.max(axis=2) - px.min(axis=2)) > 10


def test_c60_void():
    out = os.path.join(TMP, "c60_void.png")
    p = run("render", os.path.join(DEMO, "c60.pdb"), "--cavities", "--size", "320x240",
            "-o", out)
    if not check(p.returncode == 0, f"render c60 --cavities: {p.stderr}"):
        return
    px = pixels(out)
    t = tinted(px)
    ys, xs = np.nonzero(t)
    check(t.sum() > 400, f"the void surface covers {t.sum()} tinted pixels")
    if t.sum():
        cy, cx = ys.mean(), xs.mean()
        check(abs(cx - 160) < 12 and abs(cy - 120) < 12, f"the void is central ({cx:.0f}, {cy:.0f})")
        # The cage spans about 200 px here; the probe-swept void (radius about
        # 1.9 Å of the cage's 5.3 Å outer radius) well under half of that.
        check(xs.max() - xs.min() < 100, f"the void is inside the cage: {xs.max() - xs.min()} px")
    compare_ref("c60_void.png", out)
    # A single image has no caption: no dark text in its top left corner.
    check(int((px[:22, :120].max(axis=2) < 90).sum()) == 0, "a single image has no caption")


def test_nanotube_tunnel():
    out = os.path.join(TMP, "cnt_tunnel.png")
    p = run("render", os.path.join(DEMO, "cnt66.pdb"), "--cavities", "--size", "320x240",
            "-o", out)
    if not check(p.returncode == 0, f"render cnt66 --cavities: {p.stderr}"):
        return
    px = pixels(out)
    t = tinted(px)
    ys, xs = np.nonzero(t)
    check(t.sum() > 1000, f"the tunnel covers {t.sum()} tinted pixels")
    if t.sum():
        # The tube lies along the image's width (the best view puts the axis
        # of most spread horizontal): the tunnel spans most of it, in a band
        # narrower than the tube.
        check(xs.max() - xs.min() > 200, f"the tunnel runs along the tube: {xs.max() - xs.min()} px")
        check(ys.max() - ys.min() < 110, f"the tunnel is inside the tube: {ys.max() - ys.min()} px")
    compare_ref("cnt_tunnel.png", out)
    # The comparison can fail: the void render of C60 is not the tunnel.
    ok, _ = idiff(os.path.join(REFS, "c60_void.png"), out)
    check(not ok, "idiff tells the C60 void from the nanotube tunnel")


def test_strip_captions():
    out = os.path.join(TMP, "strip.png")
    src = [os.path.join(DEMO, "ala12_helix.pdb"), os.path.join(DEMO, "ala12_strand.pdb")]
    p = run("render", *src, "--strip", "--style", "cartoon", "--size", "200x150", "-o", out)
    if not check(p.returncode == 0, f"render --strip: {p.stderr}"):
        return
    px = pixels(out)
    check(px.shape == (150, 400, 3), f"strip of two frames: {px.shape}")
    # The caption ("1/2  ...ala12_helix.pdb") is dark text in the top left
    # corner of each frame; the single image has none there.
    dark = lambda a: int((a[:22, :120].max(axis=2) < 90).sum())  # noqa: E731
    check(dark(px[:, :200]) > 40 and dark(px[:, 200:]) > 40,
          f"each frame has a caption: {dark(px[:, :200])}, {dark(px[:, 200:])} dark pixels")


def test_errors():
    c60 = os.path.join(DEMO, "c60.pdb")
    for extra, what in ((["--color", "void"], "--color void"), (["--lod", "1"], "--lod"),
                        (["--style", "skeleton"], "skeleton"), (["--probe", "0"], "--probe 0")):
        p = run("render", c60, "--cavities", *extra, "-o", os.path.join(TMP, "x.png"))
        check(p.returncode == 1 and "cavities" in p.stderr,
              f"--cavities with {what} is refused: {p.returncode} {p.stderr.strip()}")


def main():
    os.makedirs(DEMO)
    p = run("build-demo", DEMO)
    if check(p.returncode == 0, f"build-demo: {p.stderr}"):
        # Under the sanitizers (a slow build) only the smallest case runs.
        san = BUILD.rstrip("/").endswith("-san")
        for t in ((test_c60_void, test_errors) if san else
                  (test_c60_void, test_nanotube_tunnel, test_strip_captions, test_errors)):
            try:
                t()
            except Exception as e:  # a crash in one test is a failure, not an abort
                check(False, f"{t.__name__} raised {e!r}")
    shutil.rmtree(TMP, ignore_errors=True)
    return report()


if __name__ == "__main__":
    sys.exit(main())
