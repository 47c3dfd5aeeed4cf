#!/usr/bin/env python3
"""make bench-control: control methods x plant cases (cranebench.bench_control, also `crane-bench-control`)."""
import sys

from cranebench.bench_control import main

if __name__ == "__main__":
    sys.exit(main())
