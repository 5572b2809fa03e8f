"""Test-session setup.

One BLAS thread: on this 2-core class of machine OpenBLAS threads fighting the other pytest
process made a 360×360 ``eig`` take 8.9 s instead of 0.14 s (measured). Set before numpy loads.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")
