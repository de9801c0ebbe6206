#!/usr/bin/env python3
"""Tree rules CI checks (exit 1 naming each breach):

1. No file includes another module's private header: headers under src/<m>/ are private to
   module <m> (its .cpp files); everything else includes public headers (include/hemline/...).
2. The project speaks of the project: no "session <number>" in any tracked file (name a commit
   or a date instead).
"""
import os
import re
import subprocess
import sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
files = subprocess.check_output(["git", "ls-files"], cwd=root, text=True).split()
bad = []

include = re.compile(r'^\s*#\s*include\s*"([^"]+)"')
for f in files:
    if not f.endswith((".cpp", ".hpp", ".h", ".cc")):
        continue
    parts = f.split("/")
    own = parts[1] if parts[0] == "src" and len(parts) > 2 else None
    with open(os.path.join(root, f), encoding="utf-8", errors="replace") as fh:
        for n, line in enumerate(fh, 1):
            m = include.match(line)
            if not m:
                continue
            inc = m.group(1)
            # Where the include resolves: next to the file, else on the include path.
            here = os.path.normpath(os.path.join(os.path.dirname(f), inc))
            target = here if os.path.exists(os.path.join(root, here)) else inc
            tp = target.split("/")
            if tp[0] == "src" and len(tp) > 2 and tp[1] != own:
                bad.append(f"{f}:{n}: includes {inc}, a private header of module '{tp[1]}'")

session = re.compile(r"\bsession\s+[0-9]", re.IGNORECASE)
for f in files:
    if f == "scripts/check_tree.py":
        continue
    try:
        with open(os.path.join(root, f), encoding="utf-8") as fh:
            text = fh.read()
    except (UnicodeDecodeError, IsADirectoryError):
        continue
    for n, line in enumerate(text.splitlines(), 1):
        if session.search(line):
            bad.append(f"{f}:{n}: says 'session N' (name a commit or a date): {line.strip()[:100]}")

for b in bad:
    print(b)
print(f"check_tree: {len(bad)} problem(s) in {len(files)} files")
sys.exit(1 if bad else 0)
