#!/usr/bin/python3
"""tests/test_movie.py: `molmorph render -o OUT.mp4|OUT.webm` (viz/movie.c,
FFmpeg's libraries), judged by programs we did not write: ffprobe reports
the codec (h264, vp9), the size (odd sizes padded to even), the pixel format
and the frame count (decoded, -count_frames) and rate; ffmpeg decodes frames
to RGB, which must match molmorph's own PNG render of the same frame within
the loss of a yuv420p encode (a strip of the same frames, one camera); the same input gives the same bytes; a failed
encode (a file-size limit) leaves the old file and no temporary.
"""
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile

import numpy as np
from oracle import check, report, skipped  # noqa: E402

MOLMORPH = os.environ.get("MOLMORPH", "bin/molmorph")
HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(os.path.dirname(HERE), "data")
TMP = tempfile.mkdtemp(prefix="mm_movie_")


def run(*args, preexec=None):
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    return subprocess.run([MOLMORPH] + [str(a) for a in args], capture_output=True, text=True,
                          env=env, timeout=600, preexec_fn=preexec)


def probe(path):
    p = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                        "-show_entries", "stream=codec_name,width,height,pix_fmt,"
                        "nb_read_frames,r_frame_rate", "-of", "default=nw=1", path],
                       capture_output=True, text=True, timeout=120)
    return dict(l.split("=", 1) for l in p.stdout.split("\n") if "=" in l)


def ppm(path):
    """Pixels of an image file through ffmpeg (a decoder we did not write)."""
    p = subprocess.run(["ffmpeg", "-v", "error", "-i", path, "-frames:v", "1", "-f", "rawvideo",
                        "-pix_fmt", "rgb24", "-"], capture_output=True, timeout=120)
    return p.stdout


def frame_of(movie, k, w, h):
    p = subprocess.run(["ffmpeg", "-v", "error", "-i", movie, "-vf", f"select=eq(n\\,{k})",
                        "-frames:v", "1", "-f", "rawvideo", "-pix_fmt", "rgb24", "-"],
                       capture_output=True, timeout=120)
    return np.frombuffer(p.stdout, np.uint8).reshape(h, w, 3).astype(float)


def test_movies(morph):
    for ext, codec in ((".mp4", "h264"), (".webm", "vp9")):
        out, again = os.path.join(TMP, "m" + ext), os.path.join(TMP, "again" + ext)
        p = run("render", morph, "-o", out, "--size", "320x240", "--fps", "12", "-q")
        if not check(p.returncode == 0, f"render {ext}: {p.stderr}"):
            continue
        info = probe(out)
        print(f"{ext}: {info}")
        check(info.get("codec_name") == codec, f"{ext}: codec {info.get('codec_name')}")
        check(info.get("width") == "320" and info.get("height") == "240", f"{ext}: size")
        check(info.get("pix_fmt") == "yuv420p", f"{ext}: pixel format {info.get('pix_fmt')}")
        check(info.get("nb_read_frames") == "12", f"{ext}: 12 frames decoded: {info}")
        check(info.get("r_frame_rate") == "12/1", f"{ext}: 12 fps: {info}")
        run("render", morph, "-o", again, "--size", "320x240", "--fps", "12", "-q")
        check(open(out, "rb").read() == open(again, "rb").read(), f"{ext}: same bytes twice")
        # The strip draws every frame under the movie's one camera.
        png = os.path.join(TMP, "strip.png")
        p = run("render", morph, "--strip", "--columns", "12", "-o", png, "--size", "320x240",
                "-q")
        if check(p.returncode == 0, f"strip: {p.stderr}"):
            strip = np.frombuffer(ppm(png), np.uint8).reshape(240, 12 * 320, 3).astype(float)
            got = frame_of(out, 5, 320, 240)
            err = np.abs(strip[:, 5 * 320:6 * 320] - got).mean()
            nxt = np.abs(strip[:, 4 * 320:5 * 320] - got).mean()
            print(f"{ext}: frame 6 vs the strip's frame 6: mean abs difference {err:.2f} "
                  f"levels (vs frame 5: {nxt:.2f})")
            check(err < 3.0 and err < nxt / 3, f"{ext}: frame 6 matches its strip cell "
                  f"({err:.2f} levels; frame 5 {nxt:.2f})")

def test_odd_size_and_failure(morph):
    out = os.path.join(TMP, "odd.mp4")
    p = run("render", morph, "-o", out, "--size", "161x121", "-q")
    info = probe(out) if p.returncode == 0 else {}
    check(info.get("width") == "162" and info.get("height") == "122",
          f"odd size padded to even: {info} {p.stderr}")
    d = tempfile.mkdtemp(dir=TMP)
    keep = os.path.join(d, "keep.mp4")
    with open(keep, "w") as f:
        f.write("OLD\n")

    def lim():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))
    # Our own X server, unlimited (Xvfb writes its keymap).
    rfd, wfd = os.pipe()
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(wfd), "-screen", "0", "1280x1024x24",
                             "-nolisten", "tcp"], pass_fds=(wfd,), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    os.close(wfd)
    with os.fdopen(rfd) as f:
        display = f.readline().strip()
    try:
        env = dict(os.environ, DISPLAY=":" + display)
        p = subprocess.run([MOLMORPH, "render", morph, "-o", keep, "--size", "320x240", "-q"],
                           capture_output=True, text=True, env=env, timeout=600, preexec_fn=lim)
    finally:
        xvfb.terminate()
        xvfb.wait()
    check(p.returncode != 0, f"a cut-short movie fails: {p.returncode} {p.stderr!r}")
    check(open(keep).read() == "OLD\n", "the old file survives a failed encode")
    check(os.listdir(d) == ["keep.mp4"], f"no temporary left: {os.listdir(d)}")


def main():
    if not shutil.which("ffprobe"):
        skipped("ffprobe (apt-get install ffmpeg)")
        return report()
    morph = os.path.join(TMP, "morph.pdb")
    p = run("morph", os.path.join(DATA, "ala12_helix.pdb"), os.path.join(DATA, "ala12_strand.pdb"),
            "-o", morph, "--frames", "12", "-q")
    if check(p.returncode == 0, f"morph: {p.stderr}"):
        for t in (test_movies, test_odd_size_and_failure):
            try:
                t(morph)
            except Exception as e:  # a crash in one test is a failure, not an abort
                check(False, f"{t.__name__} raised {e!r}")
    shutil.rmtree(TMP, ignore_errors=True)
    return report()


if __name__ == "__main__":
    sys.exit(main())
