#!/usr/bin/env python3
"""Checks the relative links of the documentation (issue 32).

  scripts/check-links.py [FILE.md ...]

Without arguments: README.md, every docs/*.md and server/API.md. For each Markdown link and
image ([text](target), ![alt](target), [label]: target) outside code:

  - a relative file target must exist, its path taken relative to the file that links it, and
    stay inside the repository;
  - an #anchor (same-file "#x" or "file.md#x") must be the id of a heading of the target, as
    mkdocs' toc extension makes it: markdown.extensions.toc.slugify (NFKD, non-ASCII dropped,
    punctuation stripped, lowercase, spaces to '-'), with "_1", "_2" for repeated headings;
  - network links (http:, https:, mailto:, ...) are not checked.

It also checks that every docs/*.md is listed in mkdocs.yml's nav and every nav entry exists
(mkdocs 1.4 only notes a page missing from nav). An anchor whose GitHub slug differs from the
mkdocs one is reported as a warning (it works in the site, not on GitHub).

Prints every broken link as FILE:LINE: ..., then a one-line summary; exit status 1 when
anything is broken, 0 otherwise. Standard library only; uses python3-markdown's slugify when
importable (Debian's mkdocs depends on it), else the same function written out.
"""
import difflib
import os
import re
import sys
import unicodedata

try:
    from markdown.extensions.toc import slugify as _md_slugify  # type: ignore

    SLUGIFY_SOURCE = "markdown.extensions.toc.slugify"

    def slugify(text):
        return _md_slugify(text, "-")
except ImportError:  # the same as Python-Markdown 3.4's toc.slugify(value, '-')
    SLUGIFY_SOURCE = "built-in copy of markdown's toc.slugify"

    def slugify(text):
        text = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")
        text = re.sub(r"[^\w\s-]", "", text).strip().lower()
        return re.sub(r"[-\s]+", "-", text)


def github_slug(text):
    """GitHub's heading anchors: lowercase, punctuation dropped (letters of any script kept),
    each space a '-'."""
    text = text.strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


ROOT = os.path.realpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:|^//")
FENCE = re.compile(r"^\s{0,3}(`{3,}|~{3,})")
LIST_ITEM = re.compile(r"^\s*([-*+]|\d+[.)])\s")
ATX = re.compile(r"^\s{0,3}(#{1,6})\s+(.*?)\s*#*\s*$")
SETEXT = re.compile(r"^\s{0,3}(=+|-+)\s*$")
REF_DEF = re.compile(r"^\s{0,3}\[([^\]]+)\]:\s*(\S+)")
HTML_ID = re.compile(r"""<a\s+(?:[^>]*?\s)?(?:id|name)\s*=\s*["']([^"']+)["']""", re.I)


def code_lines(lines):
    """The indices of lines inside fenced or indented code blocks."""
    code = set()
    fence = None
    prev_blank = True
    prev_text_in_list = False  # the last text line before the blank belonged to a list
    in_indented = False
    for i, line in enumerate(lines):
        m = FENCE.match(line)
        if fence:
            code.add(i)
            if m and m.group(1)[0] == fence[0] and len(m.group(1)) >= len(fence):
                fence = None
            continue
        if m:
            fence = m.group(1)
            code.add(i)
            in_indented = False
            continue
        blank = not line.strip()
        indented = len(line) - len(line.lstrip(" ")) >= 4 and not blank
        if indented and (in_indented or (prev_blank and not prev_text_in_list)):
            code.add(i)
            in_indented = True
        elif not blank:
            in_indented = False
            prev_text_in_list = bool(LIST_ITEM.match(line)) or (
                line.startswith("  ") and prev_text_in_list)
        prev_blank = blank
    return code


def strip_code_spans(text):
    """Text with its `code spans` blanked (so their brackets are no links)."""
    out, i = [], 0
    while i < len(text):
        if text[i] == "`":
            j = i
            while j < len(text) and text[j] == "`":
                j += 1
            ticks = text[i:j]
            end = text.find(ticks, j)
            if end < 0:
                out.append(text[i:j])
                i = j
                continue
            out.append(" " * (end + len(ticks) - i))
            i = end + len(ticks)
        else:
            out.append(text[i])
            i += 1
    return "".join(out)


def heading_text(raw):
    """A heading's text as its rendered HTML would read: code spans kept as their content,
    links as their text, images dropped, emphasis markers and HTML tags removed."""
    text = re.sub(r"`+([^`]*)`+", r"\1", raw)
    text = re.sub(r"!\[[^\]]*\]\([^)]*\)", "", text)
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)
    text = re.sub(r"<[^>]+>", "", text)
    text = re.sub(r"(\*\*|__|\*|(?<!\w)_|_(?!\w))", "", text)
    text = text.replace("&amp;", "&").replace("&lt;", "<").replace("&gt;", ">")
    return text


_anchor_cache = {}


def anchors_of(path):
    """{id: github_slug} for every heading (and HTML id) of a Markdown file."""
    if path in _anchor_cache:
        return _anchor_cache[path]
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    code = code_lines(lines)
    ids, used = {}, set()

    def add(text):
        base = slugify(text)
        ident, k = base, 1
        while ident in used:
            ident = f"{base}_{k}"
            k += 1
        used.add(ident)
        ids[ident] = github_slug(text)

    for i, line in enumerate(lines):
        if i in code:
            continue
        m = ATX.match(line)
        if m:
            add(heading_text(m.group(2)))
        elif (SETEXT.match(line) and i > 0 and i - 1 not in code and lines[i - 1].strip()
              and not LIST_ITEM.match(lines[i - 1]) and not ATX.match(lines[i - 1])
              and not lines[i - 1].lstrip().startswith("|")):
            add(heading_text(lines[i - 1].strip()))
        for h in HTML_ID.findall(line):
            used.add(h)
            ids[h] = h
    _anchor_cache[path] = ids
    return ids


def links_in(path):
    """(line number, target) of every link and image outside code."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    code = code_lines(lines)
    found = []
    for i, line in enumerate(lines):
        if i in code:
            continue
        m = REF_DEF.match(line)
        if m:
            found.append((i + 1, m.group(2)))
            continue
        text = strip_code_spans(line)
        k = 0
        while True:
            k = text.find("](", k)
            if k < 0:
                break
            # the target runs to the matching ')' (balanced parentheses, as CommonMark)
            j, depth = k + 2, 1
            while j < len(text) and depth:
                depth += {"(": 1, ")": -1}.get(text[j], 0)
                j += 1
            if depth == 0 and text.rfind("[", 0, k) >= 0:
                target = text[k + 2:j - 1].strip()
                if target.startswith("<") and ">" in target:
                    target = target[1:target.index(">")]
                else:
                    target = re.split(r"\s+[\"'(]", target, maxsplit=1)[0]
                found.append((i + 1, target))
            k = j
    return found


def check_file(path, problems, warnings, counts):
    rel = os.path.relpath(path, ROOT)
    for line, target in links_in(path):
        if not target or SCHEME.match(target):
            continue
        counts["links"] += 1
        file_part, _, anchor = target.partition("#")
        if file_part:
            dest = os.path.realpath(os.path.join(os.path.dirname(path), file_part))
            if not (dest == ROOT or dest.startswith(ROOT + os.sep)):
                problems.append(f"{rel}:{line}: link '{target}' leaves the repository")
                continue
            if not os.path.exists(dest):
                problems.append(f"{rel}:{line}: link '{target}': no such file "
                                f"{os.path.relpath(dest, ROOT)}")
                continue
        else:
            dest = path
        if not anchor:
            continue
        if not dest.endswith(".md") or os.path.isdir(dest):
            continue
        counts["anchors"] += 1
        ids = anchors_of(dest)
        if anchor not in ids:
            near = difflib.get_close_matches(anchor, list(ids), n=3, cutoff=0.5)
            hint = f" (headings like it: {', '.join(near[:3])})" if near else ""
            problems.append(f"{rel}:{line}: link '{target}': no heading "
                            f"#{anchor} in {os.path.relpath(dest, ROOT)}{hint}")
        elif ids[anchor] != anchor:
            warnings.append(f"{rel}:{line}: link '{target}': on GitHub this heading's "
                            f"anchor is #{ids[anchor]}")


def check_nav(problems):
    """Every docs/*.md in mkdocs.yml's nav, every nav entry a file."""
    cfg = os.path.join(ROOT, "mkdocs.yml")
    docs = os.path.join(ROOT, "docs")
    if not os.path.exists(cfg) or not os.path.isdir(docs):
        return
    with open(cfg, encoding="utf-8") as f:
        text = f.read()
    nav, in_nav = [], False
    for n, line in enumerate(text.split("\n"), 1):
        if re.match(r"^nav\s*:", line):
            in_nav = True
            continue
        if in_nav and line and not line[0].isspace() and not line.startswith("#"):
            in_nav = False
        if in_nav:
            m = re.search(r"([\w./-]+\.md)\s*$", line)
            if m:
                nav.append((n, m.group(1)))
    listed = set()
    for n, page in nav:
        listed.add(os.path.normpath(page))
        if not os.path.exists(os.path.join(docs, page)):
            problems.append(f"mkdocs.yml:{n}: nav names docs/{page}, which does not exist")
    for dirpath, _, files in os.walk(docs):
        for name in sorted(files):
            if name.endswith(".md"):
                page = os.path.normpath(os.path.relpath(os.path.join(dirpath, name), docs))
                if page not in listed:
                    problems.append(f"docs/{page}: not listed in mkdocs.yml's nav")


def main(argv):
    if argv:
        files = [os.path.realpath(a) for a in argv]
    else:
        files = [os.path.join(ROOT, "README.md")]
        docs = os.path.join(ROOT, "docs")
        for dirpath, _, names in sorted(os.walk(docs)):
            files += [os.path.join(dirpath, n) for n in sorted(names) if n.endswith(".md")]
        api = os.path.join(ROOT, "server", "API.md")
        if os.path.exists(api):
            files.append(api)
    problems, warnings = [], []
    counts = {"links": 0, "anchors": 0}
    for path in files:
        if not os.path.exists(path):
            problems.append(f"{path}: no such file")
            continue
        check_file(path, problems, warnings, counts)
    if not argv:
        check_nav(problems)
    for w in warnings:
        print(f"warning: {w}")
    for p in problems:
        print(p)
    print(f"check-links: {len(files)} files, {counts['links']} relative links "
          f"({counts['anchors']} with an anchor), {len(problems)} broken, "
          f"{len(warnings)} warnings; slugs by {SLUGIFY_SOURCE}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
