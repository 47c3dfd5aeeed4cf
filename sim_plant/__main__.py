import os
import sys

# The plant is single-threaded and makes no BLAS call per scan: OpenBLAS's thread pool would only
# cost start-up (about half of numpy's import CPU on 2 cores, and the demo starts two plants at
# once in a TCG VM).  Must precede the first numpy import; a value the user set is kept.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from .cli import main  # noqa: E402

sys.exit(main())
