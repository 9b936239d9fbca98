"""What the command-line test scripts share: running keypose-cli, counting checks ('N passed,
N failed' closes every run), and finding real clips (a missing clip fails, never skips)."""
import os
import subprocess
import sys

_cli = None
_mocap = None
_passed = 0


def configure(cli, mocap):
    global _cli, _mocap
    _cli, _mocap = cli, mocap


def run(*args, env=None, prefix=()):
    return subprocess.run([*prefix, _cli, *args], capture_output=True, text=True, timeout=300,
                          env=env)


def check(name, cond, detail=""):
    global _passed
    if not cond:
        print("FAIL:", name, detail)
        print("%d passed, 1 failed" % _passed)
        sys.exit(1)
    _passed += 1
    print("ok:", name)


def clip(rel):
    p = os.path.join(_mocap, rel)
    if not os.path.exists(p):
        print("missing real clip", p)
        sys.exit(1)  # never a skip: the data is part of the test
    return p


def finish():
    print("%d passed, 0 failed" % _passed)
