#!/usr/bin/env python3
"""keypose-cli edit --script end to end (issue 14): clip names with spaces, quotes and
backslashes, comments and blank lines, and errors that name the line and column and say what was
expected (a frame number out of int range, trailing text, an unterminated quote); the lines
before a bad line stay stored. Runs on a temporary library of real clips copied under such names.

    test_edit_script_cli.py PATH/TO/keypose-cli

Exits non-zero on the first failure; prints 'N passed, 0 failed' at the end."""
import json
import os
import shutil
import sys
import tempfile
from cli_check import check, clip, configure, finish, run  # noqa: E402

CLI = os.path.abspath(sys.argv[1])
MOCAP = os.environ.get("KEYPOSE_MOCAP_DIR") or os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "mocap")
configure(CLI, MOCAP)

SPACED = "walk 01.bvh"
ODD = 'odd "q" \\ name.bvh'  # a double quote and a backslash in a legal file name


def clips(lib):
    r = run("list", lib, "--json", "-")
    check("list --json exits 0", r.returncode == 0, r.stderr)
    return {c["path"]: c for c in json.loads(r.stdout)["clips"]}


def script(lib, name, text):
    path = os.path.join(os.path.dirname(lib), name)
    with open(path, "w") as fh:
        fh.write(text)
    return run("edit", lib, "--script", path), path


tmp = tempfile.mkdtemp(prefix="keypose-edit-script-")
try:
    lib = os.path.join(tmp, "lib")
    os.makedirs(lib)
    shutil.copy(clip("bvh/07_01.bvh"), os.path.join(lib, SPACED))
    shutil.copy(clip("bvh/05_20.bvh"), os.path.join(lib, ODD))
    r = run("index", lib)
    check("index exits 0", r.returncode == 0, r.stderr)
    before = clips(lib)
    check("both clips indexed", set(before) == {SPACED, ODD}, str(list(before)))
    auto = before[SPACED]["keyposes"]  # no edits yet: the automatic ones
    odd_auto = before[ODD]["keyposes"]
    free = [f for f in range(1, 200) if f not in auto][:3]  # frames that are not keyposes

    # Quoted names, escapes, a comment line, a blank line and a trailing comment.
    r, _ = script(lib, "s1.txt", '# edits for the spaced clip\n'
                  '"walk 01.bvh" +%d\n'
                  '\n'
                  '"odd \\"q\\" \\\\ name.bvh"\t-%d   # drop the first\n'
                  '  "walk 01.bvh"   +%d\r\n' % (free[0], odd_auto[0], free[1]))
    check("quoted script exits 0", r.returncode == 0, r.stderr)
    check("ok after each stored line, by line number", r.stdout == "ok 2\nok 4\nok 5\n", r.stdout)
    now = clips(lib)
    check("spaced clip got both frames", now[SPACED]["edits"]["added"] == sorted(free[:2]),
          str(now[SPACED]["edits"]))
    check("odd name lost its first keypose", now[ODD]["edits"]["removed"] == [odd_auto[0]]
          and odd_auto[0] not in now[ODD]["keyposes"], str(now[ODD]["edits"]))

    # A frame number beyond int: the line and column, what was expected; line 1 stays stored.
    r, path = script(lib, "s2.txt", '"walk 01.bvh" +%d\n"walk 01.bvh" +99999999999\n'
                     '"walk 01.bvh" reset\n' % free[2])
    check("out-of-range frame: exit 2", r.returncode == 2, r.stderr)
    check("out-of-range frame: says where and what",
          "%s:2:16: error: expected a frame number, got '99999999999' (frame number out of "
          "range (0–2147483647))" % path in r.stderr, r.stderr)
    check("no 'stoi' in the message", "stoi" not in r.stderr, r.stderr)
    check("line 1 acknowledged, nothing after", r.stdout == "ok 1\n", r.stdout)
    check("line 1 stored, line 3 never ran",
          clips(lib)[SPACED]["edits"]["added"] == sorted(free), str(clips(lib)[SPACED]["edits"]))

    # Trailing text and an unterminated quote are errors, not ignored.
    r, path = script(lib, "s3.txt", '"walk 01.bvh" -%d -%d\n' % (free[0], free[1]))
    check("trailing text: exit 2 at its column",
          r.returncode == 2 and "%s:1:%d: error: expected the end of the line or a '#' "
          "comment" % (path, len('"walk 01.bvh" -%d ' % free[0]) + 1) in r.stderr, r.stderr)
    r, path = script(lib, "s4.txt", '"walk 01.bvh -%d\n' % free[0])
    check("unterminated quote: exit 2, says so",
          r.returncode == 2 and "%s:1:%d: error: expected '\"' closing the clip name opened at "
          "column 1, got end of line" % (path, len('"walk 01.bvh -%d' % free[0]) + 1)
          in r.stderr, r.stderr)
    check("failed scripts stored nothing",
          clips(lib)[SPACED]["edits"]["added"] == sorted(free), str(clips(lib)[SPACED]["edits"]))

    # Unquoted, the spaced name is two words: the second is not an action.
    r, path = script(lib, "s5.txt", 'walk 01.bvh +1\n')
    check("unquoted spaced name: expected an action",
          r.returncode == 2 and "%s:1:6: error: expected '+FRAME', '-FRAME' or 'reset' after "
          "the clip name, got '01.bvh'" % path in r.stderr, r.stderr)
    r = run("edit", lib, "--script", os.path.join(tmp, "no-such-script.txt"))
    check("a script that cannot be read: exit 2", r.returncode == 2
          and "cannot read the edit script" in r.stderr, r.stderr)
finally:
    shutil.rmtree(tmp, ignore_errors=True)
finish()
