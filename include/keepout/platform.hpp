#pragma once
// Portable spellings of the few compiler hints keepout uses, so that no
// GNU-only construct appears in the code itself. Flight compilers (g++ and
// clang for Cortex-M and aarch64, and the host's) all take the GNU forms; any
// other compiler gets the plain, standard meaning.

// KEEPOUT_ALWAYS_INLINE: an inline function that the compiler must inline.
// Used only where a measured call on the control path's chain cost time
// (docs/performance.md names each one); the meaning without the hint is the
// same, only slower.
// KEEPOUT_NOINLINE: a function kept out of its callers, where it is a rare
// branch whose inlined copy would cost the common path registers
// (box_rows_qp.hpp's refactorisation after a drop).
#if defined(__GNUC__) || defined(__clang__)
#define KEEPOUT_ALWAYS_INLINE [[gnu::always_inline]] inline
#define KEEPOUT_NOINLINE [[gnu::noinline]] inline
#else
#define KEEPOUT_ALWAYS_INLINE inline
#define KEEPOUT_NOINLINE inline
#endif
