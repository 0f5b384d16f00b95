"""The report's HTML, rendered from the Jinja2 templates in ``templates/`` (autoescaped).

:func:`render` fills one template with a context; every value is escaped unless it is
``markupsafe.Markup``. The filters and tests below are what the templates use to format
numbers and table cells; the page's structure and prose live in the templates.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from ..base.deps import require

jinja2 = require("jinja2", "to build the HTML report")
from markupsafe import Markup  # noqa: E402 (jinja2's dependency, after the check)

__all__ = ["Badge", "render", "DASH", "is_numeric"]

#: An en dash as HTML, for a table cell or value that has no number.
DASH = Markup("&ndash;")


class Badge(NamedTuple):
    """A coloured verdict in a table cell: ``ok`` True (green), False (red), None (grey)."""

    ok: bool | None
    text: str


def is_numeric(cell) -> bool:
    """True if a table cell reads as a number (right-aligned), e.g. ``0.25``, ``< 1``,
    ``+8.1 %``, ``0 – 10``; text cells get the class ``t`` (left-aligned)."""
    text = str(cell)
    numeric = text.replace("–", "").replace("<", "").replace("%", "").strip()
    try:
        float(numeric.split()[0] if numeric else "x")
    except ValueError:
        return False
    return True


def fixed(value, digits: int = 3):
    """``value`` with ``digits`` decimals; an en dash for None, ``n/a`` if not finite."""
    if value is None:
        return DASH
    if isinstance(value, float) and not math.isfinite(value):
        return "n/a"
    return f"{value:.{digits}f}"


_ENV = jinja2.Environment(
    loader=jinja2.PackageLoader("skidsteer.report", "templates"),
    autoescape=True, undefined=jinja2.StrictUndefined, trim_blocks=True,
    lstrip_blocks=True, keep_trailing_newline=True)
_ENV.filters["f"] = fixed
_ENV.filters["name"] = lambda path: path.name
_ENV.tests["badge"] = lambda c: isinstance(c, Badge)
_ENV.tests["markup"] = lambda c: isinstance(c, Markup)
_ENV.tests["numeric"] = is_numeric


def render(template: str, **context) -> str:
    """Render ``templates/<template>`` with ``context``; return the HTML text."""
    return _ENV.get_template(template).render(**context)
