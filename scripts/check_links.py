#!/usr/bin/env python3
"""Checks that every relative link and image in README.md (and the other top-level Markdown
files named on the command line) points to a file or folder that exists in the repository.
Links inside docs/ are checked by `mkdocs build --strict` (test cli:docs-site). Standard library
only; exit status 1 and one line per broken link. Test: cli:readme-links.

    python3 scripts/check_links.py [FILE.md ...]    # default README.md
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)|<img[^>]*\ssrc=\"([^\"]+)\"")
FENCE = re.compile(r"^(```|~~~)")


def targets(text):
    inside = False
    for number, line in enumerate(text.splitlines(), 1):
        if FENCE.match(line.strip()):
            inside = not inside
            continue
        if inside:
            continue
        for m in LINK.finditer(re.sub(r"`[^`]*`", "", line)):
            yield number, m.group(1) or m.group(2)


def main(argv):
    files = [ROOT / f for f in argv[1:]] or [ROOT / "README.md"]
    broken = 0
    for md in files:
        for number, target in targets(md.read_text()):
            if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
                continue  # a URL or an anchor in the same page
            path = (md.parent / target.split("#", 1)[0]).resolve()
            if not path.exists():
                broken += 1
                print(f"{md.relative_to(ROOT)}:{number}: broken link {target}")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
