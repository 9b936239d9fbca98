#!/usr/bin/env python3
"""`keypose --help` / `--version` with no display at all (issue 15: they aborted, the
QApplication needing a display before the options were read). DISPLAY, WAYLAND_DISPLAY,
XAUTHORITY and QT_QPA_PLATFORM are taken out of the child's environment, no Xvfb.

    test_gui_help.py PATH/TO/keypose

Exits non-zero on the first failure; prints 'N passed, 0 failed' at the end."""
import os
import sys

from cli_check import check, configure, finish, run  # noqa: E402

APP = os.path.abspath(sys.argv[1])
configure(APP, None)
NO_DISPLAY = {k: v for k, v in os.environ.items()
              if k not in ("DISPLAY", "WAYLAND_DISPLAY", "XAUTHORITY", "QT_QPA_PLATFORM")}

for flag in ("--help", "-h"):
    r = run(flag, env=NO_DISPLAY)
    check(flag + " exits 0 with no display", r.returncode == 0,
          "exit %d, stderr: %s" % (r.returncode, r.stderr[-400:]))
    # The usage line and options that only main_gui.cpp defines: the app's own help.
    check(flag + " prints the usage", "Usage:" in r.stdout and "keypose" in r.stdout, r.stdout)
    for option in ("--screenshot", "--demo-clip", "--asf"):
        check(flag + " lists " + option, option in r.stdout, r.stdout)

r = run("--version", env=NO_DISPLAY)
check("--version exits 0 with no display", r.returncode == 0,
      "exit %d, stderr: %s" % (r.returncode, r.stderr[-400:]))
check("--version names the app and a version", r.stdout.startswith("keypose ")
      and any(c.isdigit() for c in r.stdout), r.stdout)

finish()
