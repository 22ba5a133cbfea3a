"""Pass/fail counting shared by the consumer checks."""

import sys

_counts = {"passed": 0, "failed": 0}


def check(ok, what):
    """Counts one check; prints what failed."""
    if ok:
        _counts["passed"] += 1
    else:
        _counts["failed"] += 1
        print("FAILED:", what)


def finish(label):
    """Prints 'LABEL: N passed, M failed' and exits non-zero on any failure."""
    print(f"{label}: {_counts['passed']} passed, {_counts['failed']} failed")
    sys.exit(1 if _counts["failed"] else 0)
