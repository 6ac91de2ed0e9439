"""The library as an outside program meets it: `make install DESTDIR=...`,
then tests/example/voids_example.c built against the INSTALLED tree with
pkg-config, as C11 and as C++17, shared and static; its voids must be those
the molmorph binary reports for the same files.  Also: libmolmorph.so
exports exactly the functions the public headers declare (all mm_*), every
installed header compiles on its own as C11 and C++17, the installed
binary finds its library and its plugin without LD_LIBRARY_PATH, the plugin
loads into a program that is not molmorph, the man page renders, and
`make uninstall` removes everything."""
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from oracle import check, report, MOLMORPH, BUILD, data  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PREFIX = "/usr/local"
SAN = BUILD.rstrip("/").endswith("-san")
SANFLAGS = ["-fsanitize=address,undefined", "-fno-omit-frame-pointer"] if SAN else []
EXAMPLE = os.path.join(ROOT, "tests", "example", "voids_example.c")


def run(cmd, env=None, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, env=env, **kw)


def make(target, dest, prefix=PREFIX):
    """make TARGET in a clean environment (no jobserver of an outer make)."""
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
    cmd = ["make", "-s", "-C", ROOT, target, "DESTDIR=" + dest, "PREFIX=" + prefix]
    return run(cmd + (["SAN=1"] if SAN else []), env=env)


def pkg_config(dest, *args):
    env = dict(os.environ, PKG_CONFIG_PATH=dest + PREFIX + "/lib/pkgconfig",
               PKG_CONFIG_SYSROOT_DIR=dest)
    p = run(["pkg-config", *args, "molmorph"], env=env)
    check(p.returncode == 0, f"pkg-config {' '.join(args)}: {p.stderr}")
    return p.stdout.split()


def exported(lib):
    p = run(["nm", "-D", "--defined-only", lib])
    return {l.split()[-1] for l in p.stdout.splitlines() if l.strip()}


def declared(dest, tmp):
    """The non-static functions the installed headers declare (gcc -aux-info
    lists every prototype with the file it comes from)."""
    inc = dest + PREFIX + "/include/molmorph"
    src = os.path.join(tmp, "all.c")
    with open(src, "w") as f:
        f.write("#include <molmorph.h>\n")
    info = os.path.join(tmp, "aux.txt")
    p = run(["gcc", "-std=c11", "-I" + inc, "-fsyntax-only", "-aux-info", info, src])
    check(p.returncode == 0, f"aux-info: {p.stderr}")
    names = set()
    for line in open(info):
        m = re.match(r"/\* (\S+):\d+:\w+ \*/ (.*)", line)
        if m and m.group(1).startswith(inc) and not m.group(2).startswith("static"):
            names.add(re.search(r"\b(mm_\w+) \(", m.group(2)).group(1))
    return names


def resolved(ldd, name):
    """The file ldd says name resolves to, as a real path ('' when none)."""
    m = re.search(re.escape(name) + r" => (\S+)", ldd)
    return os.path.realpath(m.group(1)) if m else ""


def check_files(dest):
    p = dest + PREFIX
    for f in ["bin/molmorph", "lib/molmorph/molmorph-viz.so", "lib/libmolmorph.a",
              "lib/libmolmorph.so", "lib/libmolmorph.so.0", "include/molmorph/molmorph.h",
              "lib/pkgconfig/molmorph.pc", "share/man/man1/molmorph.1"]:
        check(os.path.exists(os.path.join(p, f)), f"installed {f}")
    real = glob.glob(p + "/lib/libmolmorph.so.*.*.*")
    check(len(real) == 1 and os.path.realpath(p + "/lib/libmolmorph.so") == real[0],
          f"libmolmorph.so -> .so.0 -> {real}")
    dyn = run(["readelf", "-d", p + "/lib/libmolmorph.so"]).stdout
    check("Library soname: [libmolmorph.so.0]" in dyn, "soname libmolmorph.so.0")


def check_symbols(dest, tmp):
    syms = exported(dest + PREFIX + "/lib/libmolmorph.so")
    others = sorted(s for s in syms if not s.startswith("mm_"))
    check(syms and not others, f"libmolmorph.so exports only mm_ symbols, also: {others[:10]}")
    decl = declared(dest, tmp)
    check(len(decl) > 50, f"functions found in the public headers: {len(decl)}")
    check(decl - syms == set(), f"declared but not exported: {sorted(decl - syms)}")
    check(syms - decl == set(), f"exported but in no public header: {sorted(syms - decl)}")
    plugin = exported(dest + PREFIX + "/lib/molmorph/molmorph-viz.so")
    check(plugin == {"mm_viz_plugin"}, f"the plugin exports only mm_viz_plugin: {sorted(plugin)}")


def check_headers(dest, tmp):
    """Each installed header alone, as C11 and as C++17, warnings as errors."""
    inc = dest + PREFIX + "/include/molmorph"
    hdrs = sorted(os.path.relpath(h, inc) for h in glob.glob(inc + "/**/*.h", recursive=True))
    check(len(hdrs) > 20, f"installed headers: {hdrs}")
    for lang, cc, std in (("c", "gcc", "-std=c11"), ("c++", "g++", "-std=c++17")):
        bad = []
        for h in hdrs:
            src = os.path.join(tmp, "one." + ("c" if lang == "c" else "cpp"))
            with open(src, "w") as f:
                f.write(f'#include "{h}"\n#include "{h}"\ntypedef int mm_one_header;\n')
            p = run([cc, std, "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-I" + inc,
                     "-fsyntax-only", src])
            if p.returncode:
                bad.append((h, p.stderr[:300]))
        check(not bad, f"headers that do not compile alone as {lang}: {bad}")
    internal = [h for h in hdrs if os.path.basename(h) in
                ("match_impl.h", "ballgrid.h", "ballvol.h", "unionfind.h")]
    check(not internal, f"internal headers installed: {internal}")


def build_example(dest, tmp, lang, static):
    out = os.path.join(tmp, f"ex_{lang}{'_static' if static else ''}")
    if lang == "c":
        cmd = ["gcc", "-std=c11", "-Wall", "-Wextra", "-Werror", EXAMPLE]
    else:
        cmd = ["g++", "-x", "c++", "-std=c++17", "-Wall", "-Wextra", "-Werror", EXAMPLE,
               "-x", "none"]
    cflags = pkg_config(dest, "--cflags")
    libs = pkg_config(dest, *(["--static", "--libs"] if static else ["--libs"]))
    if static:
        # -lmolmorph would pick the .so beside the .a: name the archive.
        check("-lmolmorph" in libs, f"pkg-config --static --libs: {libs}")
        libs = ["-l:libmolmorph.a" if a == "-lmolmorph" else a for a in libs]
    p = run(cmd[:1] + SANFLAGS + cmd[1:] + cflags + ["-o", out] + libs)
    check(p.returncode == 0, f"build the example ({lang}, static={static}): {p.stderr[-2000:]}")
    return out


def parse_example(text):
    lines = [l.split() for l in text.splitlines()]
    betti = [int(x) for l in lines if l[0] == "betti" for x in l[1:]]
    voids = [(float(l[2]), float(l[3]), float(l[4]), int(l[5])) for l in lines if l[0] == "void"]
    return betti, voids


def same_voids(ours, cli, what):
    betti, voids = ours
    check(betti == cli["betti"], f"{what}: betti {betti} vs molmorph voids {cli['betti']}")
    ref = [(v["volume"], v["area"], v["clearance"], len(v["atoms"])) for v in cli["voids"]]
    check(len(voids) == len(ref), f"{what}: {len(voids)} voids vs {len(ref)}")
    close = all(abs(a - b) <= 1e-6 * max(1.0, abs(b)) for v, r in zip(voids, ref)
                for a, b in zip(v[:3], r[:3]))
    check(close and [v[3] for v in voids] == [r[3] for r in ref],
          f"{what}: voids {voids[:3]} vs {ref[:3]}")


def check_examples(dest, tmp):
    libdir = dest + PREFIX + "/lib"
    env = dict(os.environ, LD_LIBRARY_PATH=libdir)
    inputs = [os.path.join(ROOT, "data", "c60.pdb")]
    big = data("pdb/1ATP.pdb")
    if big:
        inputs.append(big)
    installed = dest + PREFIX + "/bin/molmorph"
    for lang, static in (("c", False), ("c++", False), ("c", True)):
        exe = build_example(dest, tmp, lang, static)
        if not os.path.exists(exe):
            continue
        ldd = run(["ldd", exe], env=env).stdout
        if static:
            check("libmolmorph" not in ldd, f"static example links no libmolmorph.so: {ldd}")
        else:
            lib = os.path.realpath(libdir + "/libmolmorph.so.0")
            check(resolved(ldd, "libmolmorph.so.0") == lib,
                  f"example uses the installed library: {ldd}")
        for path in inputs:
            p = run([exe, path], env=env)
            check(p.returncode == 0, f"example {lang} on {path}: {p.stderr}")
            check(p.stdout.startswith("version " + "%s %s" % ((version(installed),) * 2)),
                  f"example prints the version: {p.stdout[:40]}")
            for bin_ in (MOLMORPH, installed):
                cli = run([bin_, "voids", "--probe", "0", "--json", path])
                check(cli.returncode == 0, f"{bin_} voids --json {path}: {cli.stderr}")
                if cli.returncode == 0:
                    same_voids(parse_example(p.stdout), json.loads(cli.stdout),
                               f"{lang}{' static' if static else ''} {os.path.basename(path)}")
    # A hollow shell of 60 balls: one component, one enclosed void (analytic).
    ours = parse_example(run([exe, inputs[0]], env=env).stdout)
    check(ours[0][:1] == [1] and ours[0][2:] == [1], f"C60: b0 = 1 and b2 = 1, got {ours[0]}")


def version(binary):
    out = run([binary, "--version"]).stdout.split()
    return out[1] if len(out) == 2 else "?"


def check_binary(dest):
    """The installed binary needs no LD_LIBRARY_PATH and finds the installed
    plugin (nothing lies beside it), not the build tree's."""
    env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
    exe = dest + PREFIX + "/bin/molmorph"
    ldd = run(["ldd", exe], env=env).stdout
    lib = os.path.realpath(dest + PREFIX + "/lib/libmolmorph.so.0")
    check(resolved(ldd, "libmolmorph.so.0") == lib, f"installed binary's library: {ldd}")
    check(version(exe) == version(MOLMORPH), "installed --version")
    p = run([exe, "render", "--help"], env=dict(env, LD_DEBUG="files"))
    check(p.returncode == 0 and "usage: molmorph render" in p.stdout,
          f"render --help: {p.stderr[-500:]}")
    plugin = dest + PREFIX + "/lib/molmorph/molmorph-viz.so"
    loaded = re.findall(r"file=(\S*molmorph-viz\.so) \[0\];\s+dynamically loaded", p.stderr)
    check([os.path.realpath(f) for f in loaded] == [os.path.realpath(plugin)],
          f"the installed binary loads the installed plugin: {loaded}")


def check_plugin_elsewhere(dest):
    """dlopen the installed plugin from Python, which has no molmorph in it:
    every symbol must resolve (RTLD_NOW) and the table must work."""
    if SAN:
        return  # an ASan library cannot load into an uninstrumented Python
    plugin = dest + PREFIX + "/lib/molmorph/molmorph-viz.so"
    code = f"""
import ctypes
lib = ctypes.CDLL({plugin!r})
class Table(ctypes.Structure):
    _fields_ = [("abi", ctypes.c_int), ("render", ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_int,
                ctypes.POINTER(ctypes.c_char_p), ctypes.c_void_p))]
lib.mm_viz_plugin.restype = ctypes.POINTER(Table)
t = lib.mm_viz_plugin().contents
argv = (ctypes.c_char_p * 3)(b"render", b"--help", None)
print("abi", t.abi, flush=True)
t.render(2, argv, None)
"""
    env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
    p = run(["/usr/bin/python3", "-c", code], env=env)
    with open(os.path.join(ROOT, "molmorph", "viz_commands.h")) as fh:
        abi = re.search(r"#define MM_CLI_VIZ_ABI (\d+)", fh.read()).group(1)
    check(p.returncode == 0 and f"abi {abi}\n" in p.stdout and "usage: molmorph render" in p.stdout,
          f"plugin dlopened from Python: {p.stdout[:200]} {p.stderr[-500:]}")


def check_man(dest):
    page = dest + PREFIX + "/share/man/man1/molmorph.1"
    p = run(["groff", "-man", "-ww", "-z", "-K", "utf8", page])
    check(p.returncode == 0 and not p.stderr, f"groff warnings: {p.stderr[:500]}")
    p = run(["man", "-P", "cat", "-l", page], env=dict(os.environ, MANWIDTH="100"))
    check(p.returncode == 0 and "MOLMORPH(1)" in p.stdout, f"man -l renders: {p.stderr[:300]}")
    cmds = run([MOLMORPH, "--help"]).stdout.split("commands:\n", 1)[1].split("\n\n", 1)[0]
    for c in [l.split()[0] for l in cmds.splitlines() if l.strip()]:
        first = run([MOLMORPH, c, "--help"]).stdout.splitlines()[0]
        check(first in p.stdout, f"man page has the help of {c}: {first}")


def check_other_prefix(tmp):
    """PREFIX without DESTDIR: molmorph.pc names that prefix, and the binary
    run from there finds its library and plugin."""
    prefix = os.path.join(tmp, "opt")
    p = make("install", "", prefix)
    if not check(p.returncode == 0, f"make install PREFIX={prefix}: {p.stderr[-1000:]}"):
        return
    env = dict(os.environ, PKG_CONFIG_PATH=prefix + "/lib/pkgconfig")
    libs = run(["pkg-config", "--libs", "molmorph"], env=env).stdout.split()
    check(libs[:1] == ["-L" + prefix + "/lib"], f"molmorph.pc of PREFIX={prefix}: {libs}")
    exe = prefix + "/bin/molmorph"
    p = run([exe, "plot", "--help"])
    check(p.returncode == 0 and "usage: molmorph plot" in p.stdout,
          f"{exe} plot --help: {p.stderr}")
    p = make("uninstall", "", prefix)
    left = [os.path.join(d, f) for d, _, fs in os.walk(prefix) for f in fs]
    check(p.returncode == 0 and not left, f"make uninstall PREFIX={prefix} leaves {left[:5]}")


def main():
    tmp = tempfile.mkdtemp(prefix="mm-install-")
    try:
        dest = os.path.join(tmp, "root")
        p = make("install", dest)
        if not check(p.returncode == 0, f"make install: {p.stderr[-2000:]}"):
            return report()
        check_files(dest)
        check_symbols(dest, tmp)
        check_headers(dest, tmp)
        check_examples(dest, tmp)
        check_binary(dest)
        check_plugin_elsewhere(dest)
        check_man(dest)
        p = make("uninstall", dest)
        left = [os.path.join(d, f) for d, _, fs in os.walk(dest) for f in fs]
        check(p.returncode == 0 and not left, f"make uninstall leaves {left[:5]} {p.stderr}")
        check_other_prefix(tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return report()


if __name__ == "__main__":
    sys.exit(main())
