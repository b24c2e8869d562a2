#!/usr/bin/env python3
"""Checks the built book's internal links: every relative href or src of every page
names a file that exists, and every #fragment an id on that page. Outside links
(http, https, mailto) are not followed. Each MARKDOWN file given after the book (the
README) has its relative links checked too: the file must exist, and a link to a
page of the book (docs/NAME.md#anchor) must name an anchor of the built page.
Usage: check-book-links.py BOOK_DIR [MARKDOWN...]"""
import html.parser
import os
import re
import sys
import urllib.parse


class Page(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids, self.links = set(), []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "a" and "name" in a:
            self.ids.add(a["name"])
        for key in ("href", "src"):
            if a.get(key) and tag in ("a", "img", "link", "script"):
                self.links.append(a[key])


def main(root, markdown):
    # The book's sources: docs/ beside this script's directory.
    docs = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs")
    pages = {}
    for d, _, files in os.walk(root):
        for f in files:
            if f.endswith(".html"):
                p = os.path.join(d, f)
                page = Page()
                with open(p, encoding="utf-8") as fh:
                    page.feed(fh.read())
                pages[os.path.normpath(p)] = page
    bad, checked = [], 0
    for path, page in sorted(pages.items()):
        for link in page.links:
            url = urllib.parse.urlsplit(link)
            if url.scheme or link.startswith("//"):
                continue
            checked += 1
            target = path
            if url.path:
                target = os.path.normpath(
                    os.path.join(os.path.dirname(path), urllib.parse.unquote(url.path)))
                if os.path.isdir(target):
                    target = os.path.join(target, "index.html")
                if not os.path.exists(target):
                    bad.append(f"{os.path.relpath(path, root)}: {link}: no such file")
                    continue
            if url.fragment and target.endswith(".html"):
                ids = pages[os.path.normpath(target)].ids
                if urllib.parse.unquote(url.fragment) not in ids:
                    bad.append(f"{os.path.relpath(path, root)}: {link}: no such anchor")
    for md in markdown:
        with open(md, encoding="utf-8") as fh:
            text = re.sub(r"```.*?```", "", fh.read(), flags=re.S)
        for link in re.findall(r"\]\(([^)\s]+)\)", text):
            url = urllib.parse.urlsplit(link)
            if url.scheme or link.startswith("//"):
                continue
            checked += 1
            target = os.path.abspath(os.path.join(os.path.dirname(md), url.path))
            if url.path and not os.path.exists(target):
                bad.append(f"{md}: {link}: no such file")
                continue
            if url.fragment and target.endswith(".md"):
                page = os.path.normpath(os.path.join(
                    root, os.path.relpath(target, os.path.abspath(docs))[:-3] + ".html"))
                if page not in pages or url.fragment not in pages[page].ids:
                    bad.append(f"{md}: {link}: no such anchor in the built book")
    for b in bad:
        print(b, file=sys.stderr)
    print(f"{checked} internal links in {len(pages)} pages and {len(markdown)} files, "
          f"{len(bad)} broken")
    return 1 if bad or not pages else 0


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2:]))
