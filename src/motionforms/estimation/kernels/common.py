"""What the kernels share: the kind codes and the floating-point licences of the scoring loops."""

from __future__ import annotations

from ...kind import KINDS

#: ``kind`` as the kernels take it.
KIND = {k: K.code for k, K in KINDS.items()}

#: Floating-point licences of the scoring loops; no licence to assume finite values, and none to
#: reassociate: LLVM's vectorised loop and its scalar fallback (taken when a run-time check
#: cannot rule out that two arrays overlap, which depends on where the allocator put them) would
#: add the same terms in different orders, and the same input would give costs that differ in
#: the last bit from one call to the next. The sums over matches keep their own order
#: (:func:`.residuals._lanes`), which vectorises as well.
FAST = {"nsz", "arcp", "contract", "afn"}
