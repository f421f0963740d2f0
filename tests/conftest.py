"""Test session set-up: numpy's AVX-512 loops are kept out of the bit-for-bit checks.

The compiled kernels (numba, the ``fast`` extra) mirror the numpy code operation by
operation, and ``tests/test_near_optimal_kernel.py`` (among others) checks that they
agree to the bit. On a CPU with AVX-512, numpy dispatches some float64 functions to
its own AVX-512 loops, which round differently in the last bit from the C library
the compiled code calls (seen on an AMD EPYC with AVX-512, numpy 2.4: ``arctan2``,
``arctan``, ``exp``, ``log`` and ``tan``; 1 of 120 least distances of a kernel test
off by 1.8e-12 m). The tests therefore run numpy on its AVX2 and older loops, where
the two agree; the variable must be set before numpy is first imported, which this
file (loaded before any test module) does.
Outside the tests nothing is pinned: on such a CPU the compiled and numpy paths may
differ by a rounding (see ``docs/near-optimal.md``, "Speed: the compiled step").
"""

from __future__ import annotations

import os
import sys
import warnings

# numpy 2.x names the AVX-512 group X86_V4 (and AVX512_ICL, AVX512_SPR beyond it);
# numpy 1.26 names each AVX-512 feature. Names a machine or version lacks are ignored.
_AVX512 = (
    "X86_V4 AVX512_ICL AVX512_SPR AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX "
    "AVX512_CLX AVX512_CNL"
)

if "numpy" not in sys.modules:
    os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", _AVX512)
else:  # (a plugin imported it first: on an AVX-512 CPU the bit-for-bit checks may fail)
    warnings.warn(
        "numpy was imported before tests/conftest.py: NPY_DISABLE_CPU_FEATURES not set",
        stacklevel=1,
    )
