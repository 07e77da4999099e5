"""What the kernels share: the kind codes and the floating-point licences of the scoring loops."""

from __future__ import annotations

#: ``kind`` as the kernels take it.
KIND = {"H": 0, "F": 1}

#: Floating-point licences of the scoring loops: reassociation lets LLVM vectorise the sums
#: over matches (about 5x); no licence to assume finite values.
FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}
