"""The thesis' cells that `npst bench cgda` prints beside ours, in one place.

The project knows only the thesis values that issues 4 and 14 quote. Every other cell of a thesis
table (the PSO, AFFG-PSO and FI-PSO rows, the FTE and IET rows of Table 9, every standard deviation
and repetition count of Tables 3, 4 and 9) prints as :data:`NOT_IN_ISSUE` rather than a guess.
"""

from __future__ import annotations

from dataclasses import dataclass

NOT_IN_ISSUE = "n/a (not in the issue)"


@dataclass(frozen=True)
class ThesisCell:
    """One thesis cell: its mean and, where an issue quotes it, its standard deviation."""

    mean: float | None = None
    sd: float | None = None
    digits: int = 1
    unit: str = ""

    def text(self) -> str:
        if self.mean is None:
            return NOT_IN_ISSUE
        sd = "n/a" if self.sd is None else f"{self.sd:.{self.digits}f}"
        return f"{self.mean:.{self.digits}f} ± {sd}{self.unit}"


UNKNOWN = ThesisCell()

TABLES: dict[str, dict[str, dict[str, ThesisCell]]] = {
    # Table 4, paint, IET with each optimiser (issue 4: SST 539 / 7.25 / 94.4 %; issue 14: FI-PSO 87.88 %).
    "4": {
        "SST": {"evaluations": ThesisCell(539, digits=0), "discrepancy": ThesisCell(7.25, digits=2),
                "painted": ThesisCell(94.4, digits=1)},
        "PSO": {},
        "AFFG-PSO": {},
        "FI-PSO": {"painted": ThesisCell(87.88, digits=2)},
    },
    # Table 3, wax, IET with each optimiser (issue 4: SST 9679 evaluations).
    "3": {"SST": {"evaluations": ThesisCell(9679, digits=0)}, "PSO": {}, "AFFG-PSO": {}, "FI-PSO": {}},
    # Table 9, paint strategies with SST (issue 4: OET 1603 / 40.19 / 4 s / 89.58 %). IE is ours (extra).
    "9": {
        "FTE": {},
        "IE (extra)": {},
        "IET": {},
        "OET": {"evaluations": ThesisCell(1603, digits=0), "discrepancy": ThesisCell(40.19, digits=2),
                "rit": ThesisCell(4.0, digits=1, unit=" s"), "painted": ThesisCell(89.58, digits=2)},
    },
}

SWEEP_EVALUATIONS: dict[str, dict[float | None, ThesisCell]] = {
    # Table 5, wax with the spatial constraint (issue 14); Tables 6-8 quote no thesis cell.
    "5": {value: ThesisCell(count, digits=0) for value, count in
          {0.01: 3212, 0.05: 3163, 0.1: 2993, 0.2: 4960, 0.3: 5722, None: 9679}.items()},
    "6": {}, "7": {}, "8": {},
}

DEMONSTRATIONS = {
    "paint": {"d_time": 130.2, "t_min": 10.0, "n": 13},
    "iron": {"d_time": 28.1, "t_min": 3.0, "n": 9},
}


def cell(table: str, row: str, column: str) -> str:
    """The printed thesis cell of ``table``'s ``row`` and ``column`` (the row must be one of the table's)."""
    return TABLES[table][row].get(column, UNKNOWN).text()


def legend(table: str) -> str:
    """The line printed under a table: what the thesis cells are and what is not known."""
    return (f"  thesis: mean ± sd as the issues quote them, {NOT_IN_ISSUE} where they quote none (no sd or "
            f"repetition count of Table {table} is quoted); ours: mean ± sd (population) over reps")
