"""Regenerate docs/predicates.md from the registry: `.venv/bin/python scripts/gen_predicates_doc.py`."""

from pathlib import Path

from iras.logic.registry import PROVIDERS, table_markdown

HEADER = """# Python predicates that Prolog may call

Prolog reaches Python only through `bridge:iras_call(+Name, +Args, -Result)` (and
`bridge:iras_true(+Name, +Args)` for tests that succeed or fail), which calls
`iras.logic.registry.dispatch`. This table is generated from the registry by
`scripts/gen_predicates_doc.py`; `tests/logic/test_registry.py` fails when it is out of date.

Providers: {providers}.

"""


def render() -> str:
    """Return the whole page."""
    providers = ", ".join(f"`{p}`" for p in PROVIDERS)
    return HEADER.format(providers=providers) + table_markdown()


if __name__ == "__main__":
    out = Path(__file__).resolve().parents[1] / "docs" / "predicates.md"
    out.write_text(render())
    print(f"wrote {out}")
