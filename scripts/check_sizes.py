#!/usr/bin/env python3
"""make lint: no function over 100 lines and no file over 600 lines in src/,
include/ and apps/ (docs/testing.md, "Sizes").

How it counts:
- a file's lines are its physical lines (wc -l);
- a function's lines run from the line of its opening brace to the line of
  its closing brace, both included, as clang-tidy's
  readability-function-size counts them. A function is a brace block, at
  namespace or class scope, whose head (the text since the last ';', '{' or
  '}' at that scope) ends with ')' and optional qualifiers (const, noexcept,
  override, final, a trailing return type, a constructor's initialiser
  list). Lambdas and local classes count toward the function they are in.
Comments, string and character literals are blanked first, so braces in them
do not count.

Usage: check_sizes.py [--max-function N] [--max-file N] [paths...]
Exit 1 when something is over, with one line per finding.
"""
import argparse
import os
import re
import sys

SOURCE_EXT = (".cpp", ".hpp", ".h", ".c", ".cc")


def blank(text):
    """Comments and literals replaced by spaces, newlines kept."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == 'R' and text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == '_')):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if m:
                end = text.find(")" + m.group(1) + '"', i)
                end = n if end < 0 else end + len(m.group(1)) + 2
                out.append(re.sub(r"[^\n]", " ", text[i:end]))
                i = end
            else:
                out.append(c)
                i += 1
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():  # a digit separator: 1'000
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(" " * (min(j + 1, n) - i))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


QUALIFIERS = re.compile(r"(\s*(const|noexcept(\s*\([^)]*\))?|override|final|mutable|&|&&|volatile))*\s*$")
CONTROL = re.compile(r"\b(if|for|while|switch|catch)\s*\($")


def is_function_head(head):
    h = head.strip()
    if not h or h.startswith("#"):
        return False
    h = re.sub(r"->\s*[\w:<>,\s\*&]+$", "", h)  # trailing return type
    # a constructor's initialiser list: "X(...) : a(b), c{d}"
    h = re.sub(r"\)\s*:\s*[\w:]+\s*[({].*$", ")", h, flags=re.S)
    h = QUALIFIERS.sub("", h)
    if not h.endswith(")"):
        return False
    # find the matching '(' and check what precedes it
    depth, k = 0, len(h) - 1
    while k >= 0:
        if h[k] == ")":
            depth += 1
        elif h[k] == "(":
            depth -= 1
            if depth == 0:
                break
        k -= 1
    before = h[:k].rstrip()
    if not before or CONTROL.search(before + "("):
        return False
    name = re.search(r"([\w:~]+|operator\s*\S+)\s*$", before)
    if not name:
        return False
    word = name.group(1).split("::")[-1]
    return word not in {"if", "for", "while", "switch", "catch", "return", "sizeof", "alignof", "decltype",
                        "static_assert", "requires"}


def functions(text):
    """(name, first line, last line) of each function body."""
    src = blank(text)
    found = []
    stack = []  # (kind, start line, name)
    head_start = 0
    line = 1
    for i, c in enumerate(src):
        if c == "\n":
            line += 1
        elif c == "{":
            head = src[head_start:i]
            in_function = any(k == "fn" for k, _, _ in stack)
            if not in_function and is_function_head(head):
                name = re.sub(r"\s+", " ", head.strip())[-80:]
                stack.append(("fn", line, name))
            else:
                stack.append(("block", line, ""))
            head_start = i + 1
        elif c == "}":
            if stack:
                kind, start, name = stack.pop()
                if kind == "fn":
                    found.append((name, start, line))
            head_start = i + 1
        elif c == ";":
            head_start = i + 1
    return found


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--max-function", type=int, default=100)
    ap.add_argument("--max-file", type=int, default=600)
    ap.add_argument("paths", nargs="*", default=["src", "include", "apps"])
    a = ap.parse_args()
    bad = 0
    for root in a.paths:
        for d, _, files in os.walk(root):
            for f in sorted(files):
                if not f.endswith(SOURCE_EXT):
                    continue
                p = os.path.join(d, f)
                text = open(p, encoding="utf-8").read()
                n = text.count("\n")
                if n > a.max_file:
                    print(f"{p}: {n} lines, over {a.max_file}")
                    bad += 1
                for name, s, e in functions(text):
                    if e - s + 1 > a.max_function:
                        print(f"{p}:{s}: function of {e - s + 1} lines, over {a.max_function}: {name}")
                        bad += 1
    if bad:
        print(f"check_sizes: {bad} over the limits")
        return 1
    print(f"check_sizes: no function over {a.max_function} lines, no file over {a.max_file}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
