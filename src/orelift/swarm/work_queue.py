"""A shared counter that threads take work from as each comes free (dynamic scheduling: the
parallel loop's own split is static), by an atomic fetch-and-add (LLVM ``atomicrmw``)."""

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def take_next(typingctx, counter):
    """counter[0] += 1, atomically; returns the value before (the index of the work taken)."""
    sig = types.int64(counter)

    def codegen(context, builder, signature, args):
        ty = signature.args[0]
        ary = context.make_array(ty)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, ty, ary, [context.get_constant(types.intp, 0)])
        return builder.atomic_rmw("add", ptr, context.get_constant(types.int64, 1), "seq_cst")

    return sig, codegen
