"""Executes the example notebook tests/notebooks/molmorph_example.ipynb
headless, as `make test` must: Debian's installed set has no jupyter or
nbconvert, so this runner reads the .ipynb JSON (nbformat 4) and runs its
code cells in order in one namespace, the way a kernel would, rendering
each cell's last expression through _repr_html_ / _repr_png_ / repr as
Jupyter displays it.  Checks: the notebook is committed with its outputs
stripped, every cell runs, and the rich representations exist.  The
notebook's own numbers are checked against the CLI by tests/test_python.py."""
import ast
import json
import os
import sys
import warnings

from oracle import check, report, BUILD, LOCAL  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NOTEBOOK = os.path.join(ROOT, "tests", "notebooks", "molmorph_example.ipynb")
sys.path.insert(0, os.path.join(BUILD, "python"))
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ["MM_TEST_DATA"] = LOCAL
warnings.simplefilter("ignore")


def display(value):
    """What Jupyter shows for a cell's value: the richest representation."""
    for name in ("_repr_html_", "_repr_png_"):
        f = getattr(value, name, None)
        if f is not None:
            out = f()
            if out:
                return name, out
    return "repr", repr(value)


def run_cell(source, ns):
    """Runs a cell; returns its last expression's value (None if none)."""
    tree = ast.parse(source)
    last = tree.body.pop() if tree.body and isinstance(tree.body[-1], ast.Expr) else None
    exec(compile(tree, "<cell>", "exec"), ns)
    if last is None:
        return None
    return eval(compile(ast.Expression(last.value), "<cell>", "eval"), ns)


def main():
    nb = json.load(open(NOTEBOOK))
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    check(nb.get("nbformat") == 4 and code, "notebook: nbformat 4 with code cells")
    check(all(not c.get("outputs") and c.get("execution_count") is None for c in code),
          "notebook: committed with its outputs stripped")
    ns = {"__name__": "__main__"}
    kinds = []
    for k, c in enumerate(code):
        src = "".join(c["source"])
        try:
            value = run_cell(src, ns)
        except Exception as e:  # noqa: BLE001
            check(False, "notebook cell %d raised %s: %s" % (k + 1, type(e).__name__, e))
            break
        if value is not None:
            kinds.append(display(value)[0])
    else:
        check(True, "notebook: all %d code cells ran" % len(code))
    check("_repr_html_" in kinds, "notebook: a result shows as an HTML table (%s)" % kinds)
    v = ns.get("v")
    check(v is not None and v.betti[2] == len(v.voids) > 0, "notebook: voids of 1ATP found")
    t = ns.get("t")
    check(t is not None and t._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n",
          "notebook: the tracking result has a PNG representation")


if __name__ == "__main__" and BUILD.rstrip("/").endswith("-san"):
    # the extension built with AddressSanitizer cannot load into Debian's python3
    print("note: the Python package under SAN=1 is not loaded (python3 has no "
          "AddressSanitizer runtime)")
    sys.exit(report())
if __name__ == "__main__":
    main()
    sys.exit(report())
