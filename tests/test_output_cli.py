"""Where outputs go and what is left when writing fails or is interrupted:
devices, FIFOs and symbolic links as -o (private device nodes made with
mknod, never the system's), kept file modes, a full disk (a 64 KiB tmpfs)
for text and PNG outputs, SIGINT/SIGTERM/SIGHUP at random moments of a long
morph and of a GIF render (no temporary left, outputs either all old or all
new, checked with gemmi and json), exit codes of usage errors and of a
process that cannot start its threads, and CSV quoting (Python's csv)."""
import csv
import glob
import io
import json
import os
import random
import resource
import signal
import stat
import subprocess
import sys
import tempfile
import time
from oracle import check, report, BUILD, MOLMORPH, data  # noqa: E402

CLOSED = data("adk/adk_closed.pdb")
OPEN = data("adk/adk_open.pdb")
SMALL = data("pdb/1ATP.pdb")



def default_signals():
    """A child started from a background job of a non-interactive shell
    (CI scripts, `make test &`) inherits SIGINT ignored, and molmorph keeps
    an ignored signal ignored, as it should: the signal tests give their
    child the default actions so they test what a terminal's ^C does."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, signal.SIG_DFL)

def run(*args, **kw):
    return subprocess.run([MOLMORPH, *args], capture_output=True, **kw)


def leftovers(d):
    return [f for f in os.listdir(d) if ".tmp" in f]


def expected_spheres():
    return run("spheres", CLOSED).stdout


def node(d, name, minor):
    """A private character device: 1,3 is a null device, 1,7 a full one."""
    path = os.path.join(d, name)
    os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, minor))
    os.chmod(path, 0o666)
    return path


def test_devices(d):
    null, full = node(d, "null", 3), node(d, "full", 7)
    p = run("spheres", CLOSED, "-o", null)
    st = os.stat(null)
    check(p.returncode == 0 and stat.S_ISCHR(st.st_mode) and st.st_rdev == os.makedev(1, 3),
          f"-o a null device writes to it and leaves it a device (exit {p.returncode})")
    for args in (["spheres", CLOSED], ["voids", SMALL, "--json"],
                 ["morph", CLOSED, OPEN, "--frames", "3"], ["track", SMALL, SMALL, "--csv"]):
        p = run(*args, "-o", full)
        msg = p.stderr.decode()
        check(p.returncode == 2 and f"{full}: write error: No space left on device" in msg,
              f"{args[0]} -o a full device: exit 2 and 'PATH: write error: reason' "
              f"(exit {p.returncode}, {msg.strip()!r})")
        check(stat.S_ISCHR(os.stat(full).st_mode), f"{args[0]}: the full device stays a device")
    p = run("morph", CLOSED, OPEN, "--frames", "3", "-o", os.path.join(d, "m.pdb"),
            "--report", full)
    check(p.returncode == 2 and f"{full}: write error" in p.stderr.decode()
          and not os.path.exists(os.path.join(d, "m.pdb")),
          f"morph --report on a full device: exit 2, and the trajectory is not committed either "
          f"({p.stderr.decode().strip()!r})")
    # As a user who may not create files next to the device (non-root).
    os.chmod(d, 0o755)
    p = subprocess.run([MOLMORPH, "spheres", CLOSED, "-o", null], capture_output=True,
                       preexec_fn=lambda: (os.setgid(65534), os.setuid(65534)))
    check(p.returncode == 0, f"non-root -o a null device works ({p.stderr.decode().strip()!r})")
    check(not leftovers(d), f"no temporaries after device writes: {leftovers(d)}")


def test_fifo(d):
    fifo = os.path.join(d, "fifo")
    os.mkfifo(fifo)
    reader = subprocess.Popen(["cat", fifo], stdout=subprocess.PIPE)
    p = run("spheres", CLOSED, "-o", fifo, timeout=60)
    try:
        got = reader.communicate(timeout=10)[0]
    except subprocess.TimeoutExpired:
        # The FIFO was replaced: nobody ever writes to the reader.
        reader.kill()
        got = reader.communicate()[0]
    check(p.returncode == 0 and got == expected_spheres(), "-o a FIFO: the reader gets it all")
    check(stat.S_ISFIFO(os.stat(fifo).st_mode), "the FIFO stays a FIFO")


def test_links_and_modes(d):
    sub = os.path.join(d, "sub")
    os.mkdir(sub)
    target = os.path.join(sub, "target.xyzr")
    with open(target, "w") as f:
        f.write("old\n")
    os.chmod(target, 0o600)
    link = os.path.join(d, "link.xyzr")
    os.symlink("sub/target.xyzr", link)
    p = run("spheres", CLOSED, "-o", link)
    check(p.returncode == 0 and os.path.islink(link) and os.readlink(link) == "sub/target.xyzr",
          "-o a symbolic link keeps the link")
    with open(target, "rb") as f:
        check(f.read() == expected_spheres(), "the link's target holds the output")
    check(stat.S_IMODE(os.stat(target).st_mode) == 0o600, "the replaced target keeps mode 600")
    dang = os.path.join(d, "dangling.xyzr")
    os.symlink("sub/new.xyzr", dang)
    p = run("spheres", CLOSED, "-o", dang)
    check(p.returncode == 0 and os.path.islink(dang)
          and os.path.isfile(os.path.join(sub, "new.xyzr")),
          "a dangling link: its target is created, the link stays")
    plain = os.path.join(d, "plain.xyzr")
    with open(plain, "w") as f:
        f.write("old\n")
    os.chmod(plain, 0o640)
    run("spheres", CLOSED, "-o", plain)
    check(stat.S_IMODE(os.stat(plain).st_mode) == 0o640, "a replaced file keeps mode 640")
    fresh = os.path.join(d, "fresh.xyzr")
    subprocess.run([MOLMORPH, "spheres", CLOSED, "-o", fresh], preexec_fn=lambda: os.umask(0o027))
    check(stat.S_IMODE(os.stat(fresh).st_mode) == 0o640, "a new file gets 0666 less the umask")
    p = run("spheres", CLOSED, "-o", sub)
    check(p.returncode == 2 and os.path.isdir(sub), "-o a directory: exit 2, folder untouched")
    check(not leftovers(d) and not leftovers(sub), "no temporaries beside links and targets")


def render(out, *extra):
    return run("render", SMALL, "-o", out, "--size", "160x120", *extra)


def test_images(d):
    null, full = node(d, "null.png", 3), node(d, "full.png", 7)
    p = render(null)
    check(p.returncode == 0 and stat.S_ISCHR(os.stat(null).st_mode),
          f"render -o a null device: exit 0, still a device ({p.stderr.decode().strip()!r})")
    p = render(full)
    check(p.returncode == 2 and f"{full}: write error: No space left on device" in
          p.stderr.decode(), f"render -o a full device: exit 2 with the reason "
          f"({p.returncode}, {p.stderr.decode().strip()!r})")
    target = os.path.join(d, "pic-target.png")
    with open(target, "w") as f:
        f.write("old")
    os.chmod(target, 0o604)
    link = os.path.join(d, "pic.png")
    os.symlink("pic-target.png", link)
    p = render(link)
    with open(target, "rb") as f:
        head = f.read(8)
    check(p.returncode == 0 and os.path.islink(link) and head == b"\x89PNG\r\n\x1a\n"
          and stat.S_IMODE(os.stat(target).st_mode) == 0o604,
          "render through a symbolic link: the target is the PNG, mode kept, link kept")
    check(not leftovers(d), f"no image temporaries left: {leftovers(d)}")


def png_complete(path):
    with open(path, "rb") as f:
        return f.read()[-8:-4] == b"IEND"


def test_disk_full(d):
    small = os.path.join(d, "small")
    os.mkdir(small)
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", small]).returncode:
        print("SKIP: cannot mount a tmpfs; disk full tested on a full device only",
              file=sys.stderr)
        return
    try:
        traj = os.path.join(d, "traj.pdb")
        run("morph", CLOSED, OPEN, "--frames", "3", "-o", traj)
        rep = os.path.join(d, "rep.json")
        run("track", traj, "--json", "-o", rep)
        cases = [("text", ["morph", CLOSED, OPEN, "--frames", "5", "-o"], "m.pdb"),
                 ("png", ["render", CLOSED, "--size", "1000x1000", "-o"], "a.png"),
                 ("strip", ["render", traj, "--strip", "--size", "400x400", "-o"], "s.png"),
                 ("plot", ["plot", rep, "--size", "1600x1200", "-o"], "p.png")]
        for what, args, name in cases:
            out = os.path.join(small, name)
            # Leave 16 KiB: every one of these outputs is larger.
            filler = os.path.join(small, "filler")
            with open(filler, "wb") as f:
                f.write(b"x" * (48 << 10))
            p = run(*args, out)
            os.unlink(filler)
            msg = p.stderr.decode()
            check(p.returncode == 2 and f"{out}: write error: No space left on device" in msg,
                  f"disk full, {what}: exit 2 and 'PATH: write error: reason' "
                  f"(exit {p.returncode}, {msg.strip()!r})")
            check(not os.path.exists(out), f"disk full, {what}: nothing under the final name")
            check(not os.listdir(small), f"disk full, {what}: nothing left: {os.listdir(small)}")
        # What fits is written whole.
        out = os.path.join(small, "ok.png")
        p = render(out)
        check(p.returncode == 0 and png_complete(out), "a PNG that fits ends with IEND")
    finally:
        subprocess.run(["umount", small])


def models(path):
    import gemmi
    return len(gemmi.read_structure(path))


def wait_for_temporary(d, proc, limit=30.0):
    """Polls until a temporary file appears in d (the output is being
    written) or proc ends."""
    end = time.monotonic() + limit
    while time.monotonic() < end and proc.poll() is None and not leftovers(d):
        time.sleep(0.002)


def test_signals(d):
    traj, rep = os.path.join(d, "sig.pdb"), os.path.join(d, "sig.json")
    # Old outputs (3 frames) that a killed run must leave untouched, or
    # replace both.
    old = ["morph", CLOSED, OPEN, "--frames", "3", "-o", traj, "--report", rep, "--no-timing"]
    run(*old)
    rng = random.Random(17)
    seen = set()
    for k in range(9):
        sig = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)[k % 3]
        p = subprocess.Popen([MOLMORPH, "morph", CLOSED, OPEN, "--frames", "400", "-o", traj,
                              "--report", rep, "--no-timing", "-q"], stderr=subprocess.PIPE,
                             preexec_fn=default_signals)
        # Every other kill lands while the outputs are written; the others
        # at any moment.
        if k % 2 == 0:
            wait_for_temporary(d, p)
            time.sleep(rng.uniform(0, 0.4))
        else:
            time.sleep(rng.uniform(0.05, 2.0))
        p.send_signal(sig)
        p.communicate()
        seen.add(p.returncode)
        check(p.returncode in (0, -sig), f"killed by {sig.name}: status {p.returncode}")
        check(not leftovers(d), f"{sig.name}: no temporaries left: {leftovers(d)}")
        n_rep = json.load(open(rep))["frames"]
        n_traj = models(traj)
        check(n_rep == n_traj and n_rep in (3, 400),
              f"{sig.name}: trajectory ({n_traj} models) and report ({n_rep} frames) "
              "are both old or both new")
        for f in leftovers(d):
            os.unlink(os.path.join(d, f))
        run(*old)
    check(any(s < 0 for s in seen), f"at least one run was killed: {seen}")
    run("morph", CLOSED, OPEN, "--frames", "40", "-o", traj)
    gif = os.path.join(d, "movie.gif")
    for sig in (signal.SIGINT, signal.SIGTERM):
        # on a loaded machine the render can finish before the signal is
        # sent: that run proves nothing, so it is tried again (at most 5)
        for _ in range(5):
            p = subprocess.Popen([MOLMORPH, "render", traj, "-o", gif, "--size", "320x240"],
                                 stderr=subprocess.PIPE, preexec_fn=default_signals)
            wait_for_temporary(d, p)
            time.sleep(0.1)
            raced = p.poll() is not None
            if not raced:
                p.send_signal(sig)
            p.communicate()
            if not raced:
                break
        check(p.returncode == -sig, f"render killed by {sig.name}: {p.returncode}")
        check(not leftovers(d), f"render {sig.name}: no hidden GIF temporary: {leftovers(d)}")


def test_exit_codes(d):
    p = run("morph", CLOSED, OPEN, "--pair", "garbage")
    check(p.returncode == 1, f"--pair with a malformed value is a usage error: {p.returncode}")
    p = run("morph", CLOSED, OPEN, "--pair", "A:A/9999/CA=B:A/1/CA", "-o", "-")
    check(p.returncode == 2, f"--pair naming an atom that is not there is bad input: "
          f"{p.returncode}")
    if BUILD.rstrip("/").endswith("-san"):
        # AddressSanitizer's shadow memory alone exceeds the address-space
        # limit this check needs.
        print("SKIP: thread start-up check under the sanitizers", file=sys.stderr)
        return
    dcd = data("adk/adk_dims.dcd") or data("adk/adk_dims_excerpt.dcd")
    args = ["track", dcd, "--top", CLOSED, "--json", "-q"]
    want = run(*args).stdout

    def starved():
        # Each thread's stack as big as the limit on all memory: no second
        # thread can start.
        resource.setrlimit(resource.RLIMIT_STACK, (1 << 30, 1 << 30))
        resource.setrlimit(resource.RLIMIT_AS, (200 << 20, 200 << 20))
    p = subprocess.run([MOLMORPH, *args], capture_output=True, preexec_fn=starved,
                       env=dict(os.environ, OMP_NUM_THREADS="2"))
    check(p.returncode == 0 and p.stdout == want,
          f"threads that cannot start: one thread, same output (exit {p.returncode}, "
          f"{p.stderr.decode().strip()[:120]!r})")


def test_csv(d):
    src = os.path.join(d, 'a"b,c.pdb')
    with open(SMALL, "rb") as f, open(src, "wb") as g:
        g.write(f.read())
    p = run("track", src, src, "--csv")
    rows = list(csv.reader(io.StringIO(p.stdout.decode())))
    check(len(rows) > 2, f"track --csv gives rows: {len(rows)}")
    check(all(len(r) == 19 for r in rows), f"every CSV row has 19 fields: "
          f"{sorted(set(len(r) for r in rows))}")
    check(all(r[1] == src for r in rows[1:]), "the label reads back with its quote and comma")


def main():
    if os.geteuid() != 0:
        print("SKIP: needs root for mknod and mount", file=sys.stderr)
        return report()
    for t in (test_devices, test_fifo, test_links_and_modes, test_images, test_disk_full,
              test_signals, test_exit_codes, test_csv):
        with tempfile.TemporaryDirectory() as d:
            t(d)
    return report()


if __name__ == "__main__":
    sys.exit(main())
