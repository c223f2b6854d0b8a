"""Array views without a reference count, for the compiled hot loop.

Every array that numba passes to a function that it does not inline is reference counted with
an atomic increment and decrement (the NRT meminfo); without them the collision benchmark runs in
33 ms instead of 40 ms. A view whose meminfo is null skips them. Such a view does not keep its
memory alive: take it only of an array that a caller up the stack holds for the whole call (an
argument of the function taking the view).
"""

from numba import carray, types
from numba.extending import intrinsic

from orelift._jit import kernel


@intrinsic
def _data_pointer(typingctx, arr):
    def codegen(context, builder, signature, args):
        return context.make_array(signature.args[0])(context, builder, args[0]).data

    return types.CPointer(arr.dtype)(arr), codegen


@kernel(inline="always")
def borrowed(a):
    """A C-contiguous view of ``a`` that is not reference counted (see the module note)."""
    return carray(_data_pointer(a), a.shape)


@intrinsic
def _record_pointer(typingctx, record):
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], context.get_value_type(types.CPointer(types.float64)))

    return types.CPointer(types.float64)(record), codegen


@intrinsic
def _record_words(typingctx, record):
    words = record.size // 8

    def codegen(context, builder, signature, args):
        return context.get_constant(types.intp, words)

    return types.intp(record), codegen


@kernel(inline="always")
def record_words(record):
    """The 8-byte fields of ``record`` as a float64 view, to copy or fill the record whole (an
    integer field's bits travel unchanged: a copy does no arithmetic). Not reference counted
    (see the module note)."""
    return carray(_record_pointer(record), _record_words(record))
