"""MkDocs hook: the docstrings' Sphinx roles (``:func:`x```) read as code.

The docstrings cite other objects with reST roles (they also serve ``help()``
and IDEs); mkdocstrings renders the role's name as text before the code span.
This drops the name, so ":func:`points`" shows as ``points``.
"""

from __future__ import annotations

import re
from typing import Any

_ROLE = re.compile(r":(?:func|class|mod|meth|attr|data|exc|obj|const):(?=<code>)")


def on_page_content(html: str, **_: Any) -> str:
    return _ROLE.sub("", html)
