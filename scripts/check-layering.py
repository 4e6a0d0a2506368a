#!/usr/bin/env python3
"""Checks petune's layering (docs/design.md §4.1): every #include "petune/X/..."
in a folder's sources and headers names a room that folder may depend on,
and no library below cli includes CLI11. Exit status 1 with one line per
offending include. Run by ctest (test `layering`).

    scripts/check-layering.py [ROOT]
"""
import os
import re
import sys

# The rooms each folder may include (its own and what lies below it).
BELOW = {
    "core": {"core"},
    "io": {"io", "core"},
    "theory": {"theory", "core"},
    "generate": {"generate", "theory", "core"},
    "objectives": {"objectives", "io", "theory", "core"},
    "codegen": {"codegen", "io", "core"},
    "design": {"design", "theory", "io", "core"},
    "report": {"report", "io", "core"},
    "search": {"search", "objectives", "io", "theory", "core"},
    "tuning": {"tuning", "search", "objectives", "io", "theory", "core"},
    "mpi": {"mpi", "tuning", "search", "objectives", "io", "theory", "core"},
}
EVERY_LIBRARY = set().union(*BELOW.values())
BELOW["api"] = EVERY_LIBRARY - {"mpi"}
BELOW["python"] = EVERY_LIBRARY
BELOW["cli"] = EVERY_LIBRARY
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]petune/([a-z_]+)/')
CLI11 = re.compile(r'^\s*#\s*include\s*[<"]CLI/')


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                           os.path.join(os.path.dirname(__file__), ".."))
    problems, files = [], 0
    for folder, allowed in sorted(BELOW.items()):
        for base, dirs, names in os.walk(os.path.join(root, folder)):
            dirs[:] = [d for d in dirs if not d.startswith("build")]
            for name in names:
                if not name.endswith((".cpp", ".hpp", ".h", ".cc")):
                    continue
                path = os.path.join(base, name)
                files += 1
                with open(path, encoding="utf-8", errors="replace") as f:
                    for number, line in enumerate(f, 1):
                        where = f"{os.path.relpath(path, root)}:{number}"
                        m = INCLUDE.match(line)
                        if m and m.group(1) not in allowed:
                            problems.append(f"{where}: {folder} includes petune/{m.group(1)}/ "
                                            f"(it may include {', '.join(sorted(allowed))})")
                        if CLI11.match(line) and folder != "cli":
                            problems.append(f"{where}: only cli includes CLI11")
    for p in problems:
        print(p)
    print(f"layering: {files} files, {len(problems)} upward includes")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
