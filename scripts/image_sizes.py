#!/usr/bin/python3
"""Who fills a bare-metal image: the bytes of each output section (.text,
.data, .bss) by the library or object its input sections came from, read
from the GNU linker's map file (make flight, scripts/flight.sh).

Usage: image_sizes.py IMAGE.map
"""

import collections
import os
import re
import sys

OUTPUT = {".isr_vector": "text", ".text": "text", ".ARM.exidx": "text", ".data": "data", ".bss": "bss"}
# An input section: its name, then (on the same line or the next) address, size and file.
INPUT = re.compile(r"^ (\S+)\s+0x[0-9a-f]+\s+0x([0-9a-f]+)\s+(\S.*)$")
NAME_ONLY = re.compile(r"^ (\.\S+)$")
ADDR_SIZE_FILE = re.compile(r"^\s+0x[0-9a-f]+\s+0x([0-9a-f]+)\s+(\S.*)$")


def origin(path):
    base = os.path.basename(path)
    m = re.match(r"(lib[^.(]+)\.a\(", base)
    if m:
        return {"libkeepout_control": "keepout (core, control, C interface)", "libm": "newlib libm",
                "libc_nano": "newlib-nano libc", "libgcc": "libgcc", "libstdc++_nano": "libstdc++",
                "libsupc++_nano": "libsupc++", "libnosys": "nosys"}.get(m.group(1), m.group(1))
    return "the image's own main.c and startup.c" if base.endswith(".c.o") else base


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sizes = collections.defaultdict(collections.Counter)
    section, pending = None, False
    started = False
    with open(sys.argv[1]) as f:
        for line in f:
            line = line.rstrip("\n")
            if line.startswith("Linker script and memory map"):
                started = True
                continue
            if not started:
                continue
            head = re.match(r"^(\.\S+)\s", line + " ")
            if head and not line.startswith(" "):
                section = OUTPUT.get(head.group(1))
                pending = False
                continue
            if section is None:
                continue
            m = INPUT.match(line)
            if m and not m.group(1).startswith("*"):
                sizes[section][origin(m.group(3))] += int(m.group(2), 16)
                pending = False
                continue
            if NAME_ONLY.match(line):
                pending = True
                continue
            m = ADDR_SIZE_FILE.match(line)
            if pending and m:
                sizes[section][origin(m.group(2))] += int(m.group(1), 16)
            pending = False
    for section in ("text", "data", "bss"):
        parts = ", ".join(f"{who} {n}" for who, n in sizes[section].most_common() if n > 0)
        print(f"  .{section} by origin [bytes]: {parts or 'none'}")


if __name__ == "__main__":
    main()
