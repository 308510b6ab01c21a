"""Fail if a built documentation page would fetch a script, style, image or frame from the net.

Formulas included: the docs render them with a packaged MathJax (sphinx-mathjax-offline), and
this keeps a CDN from creeping back in. Ordinary links (``<a href>``) are not fetched, so not
checked. Usage: ``python .ci/docs_offline.py docs/_build/html``.
"""

import pathlib
import re
import sys

FETCHED = re.compile(
    r"<(?:script|link|img|iframe|source)\b[^>]*\b(?:src|href)=[\"']((?:https?:)?//[^\"']+)"
)

root = pathlib.Path(sys.argv[1])
pages = list(root.rglob("*.html"))
found = [(str(page), url) for page in pages for url in FETCHED.findall(page.read_text("utf-8"))]
if not pages or found:
    sys.exit(f"{len(pages)} pages; loads from the network: {found[:5]}")
print(f"{len(pages)} pages, none loads a script, style, image or frame from the network")
