# Shared by the tests/apps check scripts: run a dempc command expecting success or refusal, and
# fail the test with a message that says what was expected.
# SPDX-License-Identifier: MIT
import subprocess


def run(command, expect_ok=True):
    """Runs `command`; fails unless it exits 0 (expect_ok) or non-zero (not expect_ok).
    Returns its stderr."""
    done = subprocess.run(command, capture_output=True, text=True)
    if (done.returncode == 0) != expect_ok:
        raise SystemExit("unexpected exit %d: %s\n%s" % (done.returncode, " ".join(command),
                                                         done.stderr))
    return done.stderr


def expect(condition, what):
    if not condition:
        raise SystemExit("FAILED: " + what)
