#!/usr/bin/env python3
"""The layering of design/amcgen/ (design/CMakeLists.txt): an include may point into its own layer or
one below it, never upward or sideways; control/ (the flight code's reference) uses no design-time
library. ident/ sits beside synthesis/: on numerics/ and model/ only, and no other layer includes it.

Usage: check_layers.py SOURCE_DIR. Prints every violation as FILE:LINE: ... and exits 1 if any."""
import pathlib
import re
import sys

ORDER = ["numerics", "model", "control", "synthesis", "sim"]
# The layers each may include, besides its own: those below it in ORDER; ident/ only numerics/, model/.
BELOW = {layer: set(ORDER[:i]) for i, layer in enumerate(ORDER)}
BELOW["ident"] = {"numerics", "model"}
# Headers the flight code's reference must not use: formatting, files, optimisers, I/O.
CONTROL_FORBIDDEN = re.compile(r"#include\s*<(fmt/|yaml-cpp/|nlohmann/|nlopt|coin/|Ipopt|CLI/|kainjow/|iostream|fstream|filesystem|regex)")
INCLUDE = re.compile(r'#include\s*"amcgen/([a-z_]+)/')


def violations(root):
    base = root / "design" / "amcgen"
    for path in sorted(base.rglob("*")):
        if path.suffix not in (".h", ".cc"):
            continue
        layer = path.relative_to(base).parts[0]
        if layer not in BELOW:
            yield f"{path}:1: file outside a layer folder ({', '.join(BELOW)})"
            continue
        for n, line in enumerate(path.read_text().splitlines(), 1):
            m = INCLUDE.search(line)
            if m:
                target = m.group(1)
                if target not in BELOW:
                    yield f"{path}:{n}: includes unknown layer '{target}'"
                elif target != layer and target not in BELOW[layer]:
                    yield f"{path}:{n}: {layer}/ includes {target}/ (not a layer below it): {line.strip()}"
            if layer == "control" and CONTROL_FORBIDDEN.search(line):
                yield f"{path}:{n}: control/ (flight-code reference) uses a design-time library: {line.strip()}"


def main():
    root = pathlib.Path(sys.argv[1])
    bad = list(violations(root))
    for v in bad:
        print(v)
    print(f"layering: {len(bad)} violation(s)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
