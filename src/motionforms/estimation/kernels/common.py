"""What the kernels share: the kind codes and the floating-point licences of the scoring loops."""

from __future__ import annotations

from ...kind import KINDS

#: ``kind`` as the kernels take it.
KIND = {k: K.code for k, K in KINDS.items()}

#: Floating-point licences of the scoring loops: reassociation lets LLVM vectorise the sums
#: over matches (about 5x); no licence to assume finite values.
FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}
