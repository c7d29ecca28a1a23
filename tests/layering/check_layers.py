#!/usr/bin/python3
"""The layering contract, checked on the real compile lines of the build.

Usage: check_layers.py BUILD_DIR LAYER [LAYER ...]   (bottom layer first)

The build gives each layer's target an include root, BUILD_DIR/layers/<layer>,
that holds links to its own header folders and those of the layers below
(cmake/KeepoutLayers.cmake). For every layer this test takes the compile
line of one of the layer's own sources from compile_commands.json and
1. compiles each of the layer's headers alone with it: every header must be
   self-contained and build against the layers below alone;
2. compiles, with the same line, a file that includes a header of each layer
   above: every such upward include must fail to build, with the compiler
   reporting the header as not found.
So adding an upward #include to any header or source of a layer breaks that
layer's build, and this test fails if the build ever stops enforcing it.
"""

import json
import os
import shlex
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor


def layer_entries(build, layer):
    root = os.path.join(build, "layers", layer, "keepout")
    if not os.path.isdir(root):
        sys.exit(f"check_layers: {root} is missing: configure the build first")
    return set(os.listdir(root))


def headers_of(build, layer, entries):
    root = os.path.join(build, "layers", layer, "keepout")
    out = []
    for e in sorted(entries):
        path = os.path.join(root, e)
        if os.path.isfile(path):
            out.append(e)
            continue
        for dirpath, _, files in os.walk(path, followlinks=True):
            rel = os.path.relpath(dirpath, root)
            out += [os.path.join(rel, f) for f in sorted(files) if f.endswith(".hpp")]
    return out


def compile_line(commands, build, layer):
    """The real command of one source of the layer's target, as a list, without -o/-c."""
    marker = f"CMakeFiles/keepout_{layer}.dir/"
    for entry in commands:
        args = entry.get("arguments") or shlex.split(entry["command"])
        if any(marker in a for a in args):
            kept, skip = [], False
            for a in args:
                if skip:
                    skip = False
                    continue
                if a in ("-o", "-c", "-MF", "-MT", "-MQ"):
                    skip = True
                    continue
                if a in ("-MD", "-MMD"):
                    continue
                kept.append(a)
            return kept, entry["directory"]
    sys.exit(f"check_layers: no compile line of keepout_{layer} in {build}/compile_commands.json")


def try_compile(line, cwd, text):
    with tempfile.NamedTemporaryFile("w", suffix=".cpp", delete=False) as f:
        f.write(text)
        path = f.name
    try:
        r = subprocess.run(line + ["-fsyntax-only", path], cwd=cwd, capture_output=True, text=True)
        return r.returncode, r.stderr
    finally:
        os.unlink(path)


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    build, layers = argv[1], argv[2:]
    with open(os.path.join(build, "compile_commands.json")) as f:
        commands = json.load(f)
    entries = {l: layer_entries(build, l) for l in layers}
    own = {}
    below = set()
    for l in layers:
        if not below <= entries[l]:
            sys.exit(f"check_layers: layer {l} does not see every header folder of the layers below it")
        own[l] = headers_of(build, l, entries[l] - below)
        below = entries[l]

    jobs = []  # (description, layer, text, must_build)
    for i, l in enumerate(layers):
        for h in own[l]:
            jobs.append((f"{l}: keepout/{h} builds against the layers below alone", l, f'#include "keepout/{h}"\n', True))
        for upper in layers[i + 1:]:
            if own[upper]:
                h = own[upper][0]
                jobs.append((f"{l}: an upward include of keepout/{h} ({upper}) fails to build", l,
                             f'#include "keepout/{h}"\n', False))
    lines = {l: compile_line(commands, build, l) for l in layers}

    def run(job):
        desc, l, text, must_build = job
        line, cwd = lines[l]
        rc, err = try_compile(line, cwd, text)
        # the missing header, in g++'s words or clang's (make sanitize)
        missing = "No such file or directory" in err or "file not found" in err
        ok = (rc == 0) if must_build else (rc != 0 and missing)
        return desc, ok, err

    failures = 0
    with ThreadPoolExecutor(max_workers=max(1, os.cpu_count() or 1)) as pool:
        for desc, ok, err in pool.map(run, jobs):
            print(("ok     " if ok else "FAILED ") + desc)
            if not ok:
                failures += 1
                errors = [e for e in err.splitlines() if "error" in e] or ["(it built, but must not)"]
                print("       " + errors[0])
    print(f"{len(jobs) - failures} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
