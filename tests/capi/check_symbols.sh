#!/usr/bin/env bash
# No symbol of exception handling or of the heap in a binary: the C
# interface's objects in the library built with -fno-exceptions (make test),
# or the Cortex-M7 image (make flight, scripts/flight.sh). Undefined and
# defined symbols alike: an undefined one would be linked in.
#   usage: check_symbols.sh NM FILE [MEMBER.o ...]
# With members, only those objects of the archive FILE are read. Prints each
# symbol found and exits 1, or prints what it checked and exits 0.
set -euo pipefail
nm=$1 file=$2
shift 2
# malloc and free (and newlib's reentrant _malloc_r, ...), every operator
# new and delete, the throw and catch of the C++ runtime, its personality
# routine and unwinder, and libstdc++'s std::__throw_* helpers.
forbidden='^(malloc|free|calloc|realloc|_malloc_r|_free_r|_calloc_r|_realloc_r|_Znw.*|_Zna.*|_Zdl.*|_Zda.*|'
forbidden+='__cxa_throw|__cxa_allocate_exception|__cxa_begin_catch|__cxa_rethrow|__gxx_personality_v0|'
forbidden+='_Unwind_Resume|_ZSt[0-9]+__throw_.*)$'
symbols=$("$nm" -A "$file" 2>/dev/null || true)
if [ $# -gt 0 ]; then
  members=$(printf '%s\n' "$@" | sed 's/[.]/[.]/g' | paste -sd'|')
  symbols=$(printf '%s\n' "$symbols" | grep -E "^[^:]*:($members):" || true)
  [ -n "$symbols" ] || { echo "check_symbols: none of $* in $file" >&2; exit 1; }
fi
found=$(printf '%s\n' "$symbols" | awk '{print $NF}' | grep -E "$forbidden" | sort -u || true)
if [ -n "$found" ]; then
  echo "check_symbols: $file${*:+ ($*)} references:" >&2
  printf '  %s\n' $found >&2
  exit 1
fi
n=$(printf '%s\n' "$symbols" | wc -l)
echo "check_symbols: $file${*:+ ($*)}: $n symbols, none of malloc, free, operator new/delete, __cxa_throw," \
  "the personality routine, the unwinder or std::__throw_*"
