#!/usr/bin/python3
"""script/sweep-presets's search and leave-one-out on a hand-worked case (no keypose-cli): three
clips A, B, C and one parameter whose only values with a score are 1 (the start) and 2; every
other value the grids try scores 0 on every clip.

    F per clip   A    B    C    mean
    x = 1       1.0  0.0  0.6   0.533
    x = 2       0.0  0.9  0.5   0.467

Tuned on all three: x = 1 (0.533 > 0.467), mean F 0.533.
Leave A out: on B, C x = 1 gives 0.3, x = 2 gives 0.7 -> picks 2; A with x = 2: 0.0.
Leave B out: on A, C 0.8 against 0.25 -> picks 1; B with x = 1: 0.0.
Leave C out: on A, B 0.5 against 0.45 -> picks 1; C with x = 1: 0.6.
Mean left-out F (0.0 + 0.0 + 0.6) / 3 = 0.2, far below the 0.533 tuned on all.
"""
import importlib.machinery
import importlib.util
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "script", "sweep-presets")

loader = importlib.machinery.SourceFileLoader("sweep_presets", SCRIPT)
spec = importlib.util.spec_from_loader("sweep_presets", loader)
sp = importlib.util.module_from_spec(spec)
loader.exec_module(sp)

TABLE = {1.0: [1.0, 0.0, 0.6], 2.0: [0.0, 0.9, 0.5]}
calls = []


def per_clip(s):
    calls.append(s["x"])
    return TABLE.get(s["x"], [0.0, 0.0, 0.0])


failures = 0


def check(what, got, want):
    global failures
    ok = got == want if not isinstance(want, float) else abs(got - want) < 1e-12
    print("%s %s: %r (want %r)" % ("ok  " if ok else "FAIL", what, got, want))
    failures += not ok


best, f = sp.coordinate_search({"x": 1.0}, lambda s: sp.mean(per_clip(s)), passes=2, log=None)
check("tuned on all: x", best, {"x": 1.0})
check("tuned on all: mean F", f, (1.0 + 0.0 + 0.6) / 3)
check("the search tried x = 2", 2.0 in calls, True)

folds = sp.leave_one_out({"x": 1.0}, per_clip, 3, passes=2)
check("folds", len(folds), 3)
check("leave A out picks", folds[0][1], {"x": 2.0})
check("leave A out: fit on B, C", folds[0][2], (0.9 + 0.5) / 2)
check("leave A out: A's F", folds[0][3], 0.0)
check("leave B out picks", folds[1][1], {"x": 1.0})
check("leave B out: B's F", folds[1][3], 0.0)
check("leave C out picks", folds[2][1], {"x": 1.0})
check("leave C out: fit on A, B", folds[2][2], (1.0 + 0.0) / 2)
check("leave C out: C's F", folds[2][3], 0.6)
check("mean left-out F", sp.mean([fold[3] for fold in folds]), 0.6 / 3)

# A tie keeps the current value: with x = 2 scoring exactly x = 1's mean, the fold keeps 1.
TABLE[2.0] = [0.6, 0.0, 1.0]
best, f = sp.coordinate_search({"x": 1.0}, lambda s: sp.mean(per_clip(s)), passes=2, log=None)
check("a tie keeps the start", best, {"x": 1.0})
# --markdown: the section goes before "## Comparison", and writing it again replaces it (the
# text around it is kept byte for byte).
import tempfile  # noqa: E402
with tempfile.TemporaryDirectory() as tmp:
    md = os.path.join(tmp, "results.md")
    before, after = "# Results\n\n## Synthetic\n\ntext\n\n", "## Comparison\n\ntable\n"
    open(md, "w").write(before + after)
    table = sp.markdown_table([("walk", "m", {}, 0.9, 12, 0.8, 0.95)])
    check("the table's row", table.splitlines()[-1], "| walk | m | 12 | 0.950 | 0.900 | 0.800 |")
    sp.write_section(md, table)
    once = open(md).read()
    check("inserted before the comparison", once.startswith(before + sp.HEADING)
          and once.endswith("\n\n" + after), True)
    sp.write_section(md, sp.markdown_table([("walk", "m", {}, 0.9, 12, 0.7, 0.95)]))
    twice = open(md).read()
    check("one section after a second write", twice.count(sp.HEADING), 1)
    check("the second write's figures", "| 0.700 |" in twice and "| 0.800 |" not in twice, True)
    check("the text around it kept", twice.startswith(before) and twice.endswith(after), True)
sys.exit(1 if failures else 0)
