"""Give every exercise statement a notebook cell of its own (jupytext's ``+++`` cell breaks).

A cell break goes before each ``{exercise}`` and ``{solution-start}`` directive and after each
``{solution-end}``, unless a code cell or a break is already there. Run once per chapter:
``python tools/split_exercise_cells.py book/*.md``; it rewrites only what needs a break.
"""

import sys
from pathlib import Path


def split(text):
    lines = text.split("\n")
    out = []
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("```{exercise}") or line.startswith("```{solution-start}"):
            prev = next((l for l in reversed(out) if l.strip()), "")
            if prev != "+++" and not prev.startswith("```{code-cell}"):
                out += ["+++", ""]
        out.append(line)
        if line.startswith("```{solution-end}"):
            out.append(lines[i + 1])  # the closing fence
            i += 1
            rest = next((l for l in lines[i + 1:] if l.strip()), None)
            if rest is not None and rest != "+++" and not rest.startswith("```{code-cell}") \
                    and not rest.startswith("```{exercise}"):
                out += ["", "+++"]
        i += 1
    return "\n".join(out)


if __name__ == "__main__":
    for name in sys.argv[1:]:
        path = Path(name)
        text = path.read_text(encoding="utf8")
        new = split(text)
        if new != text:
            path.write_text(new, encoding="utf8")
            print("split", path)
