"""The thesis-vs-computed table printed by the main job (``python -m thesis``).

Each part of the harness contributes rows through a function ``thesis_rows(figdir) -> list[Row]``
(:mod:`thesis.sets`, :mod:`thesis.linear`, :mod:`thesis.nonlinear`), which also writes that
part's figures into ``figdir``.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Row", "format_table"]


@dataclass(frozen=True)
class Row:
    """One line of the table: what is compared, the thesis' value, ours, and whether they agree.

    ``claim=True`` marks a claim of an application chapter (5-7) whose reproduction rests on
    substitutes for gaps of the thesis' text (a torque map, gains, references; see
    ``applications/*/NOTES.md``): when it is not reproduced it is shown as ``≠`` and counted,
    but it does not make the main job fail.  Every other row is a check the toolkit must pass
    (``✗`` and exit status 1 when it does not).
    """

    quantity: str
    thesis: str
    computed: str
    ok: bool
    claim: bool = False

    @property
    def mark(self) -> str:
        return "✓" if self.ok else ("≠" if self.claim else "✗")


def format_table(rows: list[Row]) -> str:
    """Plain-text table ``quantity · thesis · computed · ✓/✗/≠`` (see :class:`Row`)."""
    w0 = max([len("quantity")] + [len(r.quantity) for r in rows])
    w1 = max([len("thesis")] + [len(r.thesis) for r in rows])
    w2 = max([len("computed")] + [len(r.computed) for r in rows])
    lines = [f"{'quantity':<{w0}}  {'thesis':<{w1}}  {'computed':<{w2}}  ok",
             f"{'-' * w0}  {'-' * w1}  {'-' * w2}  --"]
    for r in rows:
        lines.append(f"{r.quantity:<{w0}}  {r.thesis:<{w1}}  {r.computed:<{w2}}  {r.mark}")
    return "\n".join(lines)
