#!/usr/bin/python3
"""The worst-case stack depth of functions of a bare-metal image, from the
compiler's own numbers (make flight, scripts/flight.sh; docs/c_api.md).

Usage: stack_depth.py OBJDUMP IMAGE CI_DIR ROOT [ROOT ...]
  ROOT is a symbol, or ENTRY/CALLEE: ENTRY's depth through its call of CALLEE
  (and its other callees, except those named in other ENTRY/... roots).

The objects of the image were compiled with -fstack-usage
-fcallgraph-info=su, so each translation unit left a .ci file: every
function it defines, with its frame in bytes (the -fstack-usage figure,
"static" or "dynamic,bounded"), and every call it makes after inlining.
The depth of a function is its frame plus the deepest depth among its
callees; a root's depth is the chain's, not one frame.

Functions the .ci files do not define come from the C and C++ runtime
libraries (newlib's libm and libc, libgcc), which were not compiled with
those flags. For them the frame is read from the linked image itself: the
sum of its push (4 bytes a register), vpush (8 bytes a double register)
and sub sp, #n instructions, and the calls from its bl and b.w
instructions (a branch to another function's start). Counting a tail call
as a call, and every push of every path, can only overstate the depth.

A recursion, an unbounded dynamic frame, an indirect call (blx to a
register) or a stack pointer moved by a register in a library function
makes the depth unknown: the script says so and exits 1. Prints, for each root, its depth and its deepest chain.
"""

import glob
import os
import re
import subprocess
import sys

NODE = re.compile(r'node: \{ title: "([^"]+)" label: "((?:[^"\\]|\\.)*)"(.*)\}')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
FRAME = re.compile(r'\\n(\d+) bytes \(([a-z,]+)\)$')


def symbol_of(title):
    """A .ci title is FILE:SYMBOL for a function local to its unit, SYMBOL otherwise."""
    return title.rsplit(":", 1)[-1] if ":" in title and not title.startswith("_Z") else title


def read_callgraph(ci_dir):
    for obj in glob.glob(os.path.join(ci_dir, "*.o")):
        if not os.path.exists(obj[:-2] + ".ci"):
            sys.exit(f"stack_depth: {obj} has no .ci beside it: compile with -fcallgraph-info=su")
    frames, names, calls = {}, {}, {}
    for path in sorted(glob.glob(os.path.join(ci_dir, "*.ci"))):
        with open(path) as f:
            for line in f:
                m = NODE.match(line)
                if m:
                    title, label = m.group(1), m.group(2)
                    fm = FRAME.search(label)
                    if fm:
                        if "dynamic" in fm.group(2) and "bounded" not in fm.group(2):
                            sys.exit(f"stack_depth: {label.split(chr(92))[0]}: an unbounded dynamic frame")
                        frames[title] = int(fm.group(1))
                        names[title] = label.split("\\n")[0]
                    continue
                m = EDGE.match(line)
                if m:
                    calls.setdefault(m.group(1), set()).add(m.group(2))
    return frames, names, calls


def read_image(objdump, image):
    """Frame and callees of every function in the image, from its disassembly.

    The frame is the sum of every push, vpush and sub sp, #n in the body, not
    only the first instructions': the library's functions save registers
    after their early returns (shrink-wrapping), and a sum can only overstate.
    """
    out = subprocess.run([objdump, "-d", "--no-show-raw-insn", image], capture_output=True, text=True,
                         check=True).stdout
    frames, calls, unknown = {}, {}, {}
    current = None
    for line in out.splitlines():
        m = re.match(r"^[0-9a-f]+ <([^>]+)>:$", line)
        if m:
            current = m.group(1)
            frames[current], calls[current] = 0, set()
            continue
        if current is None or "\t" not in line:
            continue
        insn = line.split("\t", 1)[1].strip()
        op = insn.split()[0] if insn else ""
        regs = re.search(r"\{([^}]*)\}", insn)
        if op.startswith("push") or (op.startswith("stmdb") and insn.split()[1].startswith("sp!")):
            frames[current] += 4 * count_registers(regs.group(1))
        elif op.startswith("vpush"):
            frames[current] += (8 if "d" in regs.group(1) else 4) * count_registers(regs.group(1))
        elif re.match(r"subw?(\.w)?\s+sp, (sp, )?#\d+", insn):
            frames[current] += int(re.search(r"#(\d+)", insn).group(1))
        elif re.match(r"(sub|add|mov)\S*\s+sp, (sp, )?r\d+", insn):
            unknown[current] = "moves sp by a register"
        elif re.match(r"blx\s+r\d+", insn):
            unknown[current] = "calls through a pointer"
        call = re.match(r"(bl|b\.w|b)\s+[0-9a-f]+ <([^>+]+)>", insn)
        if call and call.group(2) != current and (call.group(1) == "bl" or "+" not in insn.split("<", 1)[1]):
            calls[current].add(call.group(2))
    return frames, calls, unknown


def count_registers(spec):
    n = 0
    for part in spec.split(","):
        part = part.strip()
        r = re.match(r"([rsd])(\d+)-[rsd](\d+)", part)
        n += int(r.group(3)) - int(r.group(2)) + 1 if r else 1
    return n


def main():
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    objdump, image, ci_dir, roots = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
    frames, names, calls = read_callgraph(ci_dir)
    img_frames, img_calls, unknown = read_image(objdump, image)
    by_symbol = {}
    for title in frames:
        by_symbol.setdefault(symbol_of(title), title)

    def resolve(title):
        if title in frames:
            return ("ci", title)
        s = symbol_of(title)
        if s in by_symbol:
            return ("ci", by_symbol[s])
        if s in img_frames:
            return ("image", s)
        return None

    memo, active = {}, set()

    def depth(node):
        if node in memo:
            return memo[node]
        if node in active:
            sys.exit(f"stack_depth: recursion through {node[1]}: no bound")
        active.add(node)
        kind, key = node
        if kind == "ci":
            own, callees = frames[key], calls.get(key, ())
        else:
            if key in unknown:
                sys.exit(f"stack_depth: {key} {unknown[key]}: no bound")
            own, callees = img_frames[key], img_calls.get(key, ())
        best, chain = 0, []
        for c in callees:
            r = resolve(c)
            if r is None:  # not linked: a call the linker resolved away (an unused weak symbol)
                continue
            d, ch = depth(r)
            if d > best:
                best, chain = d, ch
        active.discard(node)
        memo[node] = (own + best, [(key, own, kind)] + chain)
        return memo[node]

    # ENTRY/CALLEE: ENTRY's depth through CALLEE, leaving out the other
    # callees named after ENTRY/ in the same run (the update's other laws).
    through = {}
    for root in roots:
        if "/" in root:
            entry, callee = root.split("/", 1)
            through.setdefault(entry, set()).add(callee)
    for root in roots:
        entry, callee = root.split("/", 1) if "/" in root else (root, None)
        r = resolve(entry)
        for name in (entry, callee):
            if name is not None and resolve(name) is None:
                sys.exit(f"stack_depth: {name} is in neither the call graph nor the image")
        if callee is None:
            d, chain = depth(r)
        else:
            kind, key = r
            own = frames[key] if kind == "ci" else img_frames[key]
            callees = calls.get(key, ()) if kind == "ci" else img_calls.get(key, ())
            best, chain = 0, []
            for c in callees:
                if symbol_of(c) in through[entry] - {callee}:
                    continue
                rc = resolve(c)
                if rc is None:
                    continue
                dc, ch = depth(rc)
                if dc > best:
                    best, chain = dc, ch
            d, chain = own + best, [(key, own, kind)] + chain
        label = names.get(resolve(callee)[1], callee) if callee else None
        print(f"{entry}{' through ' + label.split('(')[0] if label else ''}: {d} bytes")
        for key, own, kind in chain:
            name = names.get(key, key) if kind == "ci" else key + " (library, from the image)"
            print(f"    {own:5d}  {name[:110]}")

if __name__ == "__main__":
    main()
