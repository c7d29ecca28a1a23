#pragma once
// Portable spellings of the few compiler hints keepout uses, so that no
// GNU-only construct appears in the code itself. Flight compilers (g++ and
// clang for Cortex-M and aarch64, and the host's) all take the GNU forms; any
// other compiler gets the plain, standard meaning.

// KEEPOUT_ALWAYS_INLINE: an inline function that the compiler must inline.
// Used only where a measured call on the control path's chain cost time
// (docs/performance.md names each one); the meaning without the hint is the
// same, only slower.
#if defined(__GNUC__) || defined(__clang__)
#define KEEPOUT_ALWAYS_INLINE [[gnu::always_inline]] inline
#else
#define KEEPOUT_ALWAYS_INLINE inline
#endif
