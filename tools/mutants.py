"""Mutation testing of the C templates: which small deliberate bugs does the test suite miss?

    python tools/mutants.py [--only NAME ...] [--limit N] [--lines A-B[,C...]] [--list] [--jobs J]

For each template of :data:`TARGETS`, every line of C code (comments, preprocessor lines and string literals
left alone) yields the mutants of :data:`OPERATORS` that apply to it: a relational operator turned into its
neighbour (``>=`` → ``>``), an arithmetic or logical operator swapped, a small integer constant changed, an
error status returned as success.  Each mutant is applied, one at a time, to a copy of the repository (the
working tree is never touched), and the tests that cover that template are run against the copy
(``PYTHONPATH`` puts the copy's packages first).  A mutant the tests do not fail on *survives*; the run prints
every survivor (file, line, the change) and a table per template, and exits 1 if any survives in a template
marked ``strict`` (the FMI layer, the channel, the plant: none may survive there).  Mutants shown to change
nothing observable are listed in :data:`EQUIVALENT` with the reason, and reported as such.

A full run takes hours (each mutant rebuilds FMUs); ``--limit`` samples the mutants of each template evenly,
``--only`` picks templates by name, ``--lines A-B,C`` the mutants of those lines only (before sampling;
e.g. to re-run survivors).  Each result is printed as it comes (``killed``/``survived``) on stderr.  ``make mutants``
runs a sample.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: seconds one mutant's tests may take (a mutant that hangs them, e.g. an endless loop, counts as killed); the
#: slowest list takes about 2 minutes on a loaded 2-core machine
TIMEOUT = 900

#: name → (template, the tests that cover it, strict: no survivor allowed)
TARGETS: dict[str, tuple[str, tuple[str, ...], bool]] = {
    "channel": (
        "templates/models/channel/channel.c.j2",
        ("tests/test_channel_boundaries.py", "tests/test_channel_fmu.py"),
        True,
    ),
    "plant": (
        "templates/models/manipulator/plant.c.j2",
        (
            "tests/test_plant_fmu.py",
            "tests/test_plant_h1.py",
            "tests/test_plant_parameter_checks.py",  # the checks at their boundaries
            "tests/test_motor_constants.py",  # the voltage plant (DC motors, Eq. 45)
            "tests/test_motor_drive.py",
            "tests/test_fmu_step_bounds.py",
        ),
        True,
    ),
    "fmu_core": (
        "templates/fmu/fmu_core.c",
        (
            "tests/test_fmi_layer_contract.py",  # first: fast, and most mutants of the layer fail it
            "tests/test_plant_fmu.py",
            "tests/test_fmu_step_bounds.py",
            "tests/test_channel_fmu.py",
        ),
        True,
    ),
    "slotine_li": (
        "templates/models/manipulator/slotine_li.c.j2",
        ("tests/test_controller_fmus.py",),
        False,
    ),
    "four_channel": (
        "templates/models/teleop/four_channel.c.j2",
        ("tests/test_teleop_controllers.py", "tests/test_scenario_f.py"),
        False,
    ),
}

#: (name, pattern, replacement): applied to one occurrence at a time
OPERATORS: tuple[tuple[str, str, str], ...] = (
    ("ge→gt", r">=", ">"),
    ("gt→ge", r"(?<![->])>(?![>=])", ">="),
    ("le→lt", r"<=", "<"),
    ("lt→le", r"(?<!<)<(?![<=])", "<="),
    ("eq→ne", r"==", "!="),
    ("ne→eq", r"!=", "=="),
    ("and→or", r"&&", "||"),
    ("or→and", r"\|\|", "&&"),
    ("plus→minus", r"(?<=\s)\+(?=\s)", "-"),
    ("minus→plus", r"(?<=\s)-(?=\s)", "+"),
    ("times→div", r"(?<=\s)\*(?=\s)", "/"),
    ("one→two", r"(?<![\w.])1(?![\w.])", "2"),
    ("two→one", r"(?<![\w.])2(?![\w.])", "1"),
    ("error→ok", r"\bFMU_ERROR\b", "FMU_OK"),
)

#: mutants that change no observable behaviour, with the reason: (target, operator, the line before, stripped), or
#: the line after (stripped) where only some mutants of one operator on a line are equivalent
EQUIVALENT: dict[tuple[str, str, str], str] = {
    (
        "channel",
        "gt→ge",
        "if (rec[0] + rec[1] <= threshold && rec[0] > r.stamp) {",
    ): "a buffered record with the stamp of the sample already shown is that same sample: the same values",
    (
        "channel",
        "one→two",
        "r.now = 1;",
    ): "Received.now is only tested for truth (if (rx[FWD].now) ...): 1 and 2 mean the same",
    (
        "channel",
        "times→div",
        "for (k = 0; k < 2 * REC; k++) x->shown[k] = 0.0;",
    ): (
        "the state is all zero whenever initialization runs (calloc at instantiation, the defaults restored by "
        "Reset, and nothing writes it between entering and leaving initialization mode): the loop writes zeros "
        "over zeros, however far it runs"
    ),
    (
        "channel",
        "two→one",
        "for (k = 0; k < 2 * REC; k++) x->shown[k] = 0.0;",
    ): "as for times→div on this line: the state is zero whenever initialization runs",
    (
        "channel",
        "gt→ge",
        "if (rx[dir].stamp > -HUGE_VAL) { /* the receiver keeps the newest sample it has seen */",
    ): (
        "the stamp is -HUGE_VAL only while nothing has arrived; the receiver then keeps stamp -HUGE_VAL and the "
        "initial value, which is exactly what an empty receiver shows (initial_value is fixed), and drops no "
        "record (none is stamped <= -HUGE_VAL)"
    ),
    (
        "plant",
        "one→two",
        "if (rt_cholesky_solve(M, rhs, N) != 0) return -1;",
    ): "every caller tests the result against 0 only",
    (
        "plant",
        "gt→ge",
        "dx[2 * N + i] = par->h3_time_constant > 0.0 ? (tau[i] - x3[i]) / par->h3_time_constant : 0.0;",
    ): (
        "with h3_time_constant = 0 the lag state x3 is never read (lag = tau[i] above) and is no FMU variable: its "
        "derivative, 0 or a division by 0, is unobservable"
    ),
    (
        "plant",
        "gt→ge",
        "dx[3 * N + i] = par->h1_time_constant > 0.0 ? (par->h1_gain * qd[i] - x1[i]) / par->h1_time_constant : 0.0;",
    ): (
        "with h1_time_constant = 0 the H1 state x1 is never read (h1 = h1_gain qd[i] above) and is no FMU variable: "
        "its derivative, 0 or a division by 0, is unobservable"
    ),
    (
        "fmu_core",
        "or→and",
        "if (instance == NULL || instance->logger == NULL) return;",
    ): (
        "every call has a live instance (the entry points, fmu_allowed and fmu_refuse test NULL first) whose logger is "
        "fmi2_logger or fmi3_logger, never NULL: both operands are always false, so || and && agree"
    ),
    (
        "fmu_core",
        "one→two",
        "if ((int)instance->state & states) return 1;",
    ): "every caller tests !fmu_allowed(...): any non-zero value means the same",
    (
        "fmu_core",
        "one→two",
        "instance = (FmuInstance *)calloc_fn(1, sizeof(FmuInstance));",
    ): (
        "room for two instances is requested and the first used, all of it freed by fmu_free: the same behaviour,"
        " only more of the host's memory (FMI sets no rule on how much an FMU allocates)"
    ),
    (
        "fmu_core",
        "one→two",
        "return -1;",
    ): "hex_value's callers only test the result < 0 (high < 0 ? ..., high < 0 || low < 0)",
    (
        "fmu_core",
        "one→two",
        "return 1;",
    ): "starts_with_nocase's callers only test it for non-zero",
    (
        "fmu_core",
        "one→two",
        "int high = hex_value(p[1]), low = high < 0 ? -2 : hex_value(p[2]);",
    ): "low is only tested < 0",
    (
        "fmu_core",
        "ge→gt",
        'if (n + 1 >= size) return "its path is too long";',
    ): (
        "unreachable: the location has < FMU_PATH_MAX bytes (else RESOURCE_TOO_LONG), so the decoded path of a "
        "file: URI has at most FMU_PATH_MAX - 6 bytes, and the only caller (operator_csv_model.c.j2) passes size "
        "= FMU_PATH_MAX: n + 1 <= size - 6 always"
    ),
    (
        "fmu_core",
        "one→two",
        'if (n + 1 >= size) return "its path is too long";',
    ): "unreachable, as for ge→gt on this line: n + 2 <= size - 5 always",
    (
        "fmu_core",
        "error→ok",
        "if (size == 0) return FMU_ERROR;",
    ): "unreachable: the only caller passes size = FMU_PATH_MAX",
    (
        "fmu_core",
        "ge→gt",
        "if (strlen(instance->resource_location) >= size) {",
    ): (
        "a directory location has at most FMU_PATH_MAX - 1 bytes (else RESOURCE_TOO_LONG) and size is "
        "FMU_PATH_MAX (the only caller): strlen < size always"
    ),
    (
        "fmu_core",
        "one→two",
        "if (n + 1 >= size) {",
    ): (
        "differs at n = size - 2 only: the mutant refuses there, the original appends '/' and refuses one line "
        "later with the same message ('its path is too long'), the only caller's file name (force_table.csv) "
        "not being empty"
    ),
    (
        "fmu_core",
        "one→two",
        ": rt_printable(shown, sizeof shown, instance->resource_location, 1));",
    ): "rt_printable only tests keep_tail for non-zero",
    (
        "fmu_core",
        "gt→ge",
        "if (status > FMU_WARNING && instance->state != STATE_FATAL) instance->state = STATE_ERROR;",
    ): (
        "settle_state gets FMU_ERROR from fmu_refuse, and FMU_OK or FMU_ERROR from model_initialize, model_outputs "
        "and model_step (templates/fmu/model.c.j2): > and >= FMU_WARNING agree on both"
    ),
    (
        "fmu_core",
        "gt→ge",
        "if (status > FMU_WARNING) return status;",
    ): (
        "model_initialize, model_outputs and model_step return FMU_OK or FMU_ERROR only "
        "(templates/fmu/model.c.j2): > and >= FMU_WARNING agree on both"
    ),
    (
        "fmu_core",
        "error→ok",
        'if (!fmu_allowed(instance, "Reset", STATES_ANY)) return FMU_ERROR;',
    ): "STATE_FATAL is never set, so fmu_allowed(..., STATES_ANY) never refuses: the branch is unreachable",
    (
        "fmu_core",
        "error→ok",
        "if (!fmu_allowed(instance, function, STATES_ANY)) return FMU_ERROR;",
    ): "STATE_FATAL is never set, so fmu_allowed(..., STATES_ANY) never refuses: the branch is unreachable",
    (
        "fmu_core",
        "one→two",
        "settable = 1;",
    ): "settable is only tested for non-zero",
    (
        "fmu_core",
        "one→two",
        "instance->inputs_changed = 1;",
    ): "inputs_changed is only tested for non-zero (fmu_get_real, model_step in model.c.j2)",
    (
        "fmu_core",
        "error→ok",
        "if (instance == NULL) return FMU_ERROR;",
    ): (
        "unreachable (fmu_refuse, fmu_not_available): every caller returns before for a NULL instance "
        "(CHECK_INSTANCE in fmi2_functions.c and fmi3_functions.c, fmu_allowed's own test; find_real and "
        "scalar_counts run on a live one)"
    ),
}

_SKIP = re.compile(r"^\s*(#|/\*|\*|//|\{#|\{%|$)")
_STRING = re.compile(r'"(?:[^"\\]|\\.)*"')


@dataclass(frozen=True)
class Mutant:
    target: str
    line: int  # 1-based
    operator: str
    before: str
    after: str


def mutants(name: str) -> list[Mutant]:
    """Every mutant of target ``name`` (see the module docstring)."""
    template = TARGETS[name][0]
    out = []
    for number, text in enumerate((ROOT / template).read_text().splitlines(), start=1):
        if _SKIP.match(text) or "{{" in text:
            continue
        code = text.split("//")[0].split("/*")[0]
        masked = _STRING.sub(lambda m: "\0" * len(m.group()), code)
        for op, pattern, replacement in OPERATORS:
            for m in re.finditer(pattern, masked):
                after = text[: m.start()] + replacement + text[m.end() :]
                out.append(Mutant(name, number, op, text, after))
    return out


def _equivalence(m: Mutant) -> str | None:
    """Why ``m`` is equivalent (:data:`EQUIVALENT`, by the line before or after), or None."""
    for text in (m.before.strip(), m.after.strip()):
        if (m.target, m.operator, text) in EQUIVALENT:
            return EQUIVALENT[m.target, m.operator, text]
    return None


def _sample(items: list[Mutant], limit: int | None) -> list[Mutant]:
    if limit is None or len(items) <= limit:
        return items
    stride = len(items) / limit
    return [items[int(k * stride)] for k in range(limit)]


def _copy_repository(dest: Path) -> None:
    ignore = shutil.ignore_patterns(".venv", ".git", "generated", "__pycache__", "*.egg-info", ".ruff_cache")
    shutil.copytree(ROOT, dest, ignore=ignore, symlinks=True)


def _line_ranges(text: str) -> list[tuple[int, int]]:
    """``A-B,C,D-E``: the line ranges (a single line C is C-C)."""
    ranges = []
    for part in text.split(","):
        first, _, last = part.strip().partition("-")
        try:
            ranges.append((int(first), int(last or first)))
        except ValueError:
            expected = "A-B, A or a comma-separated list of them"
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
    return ranges


def survives(mutant: Mutant, work: Path) -> bool:
    """Apply ``mutant`` in a fresh copy under ``work`` and run its tests there: True if they all pass."""
    # a folder of its own: two mutants of one operator on one line (two '*' on it) may run at the same time
    copy = Path(
        tempfile.mkdtemp(prefix=f"{mutant.target}-{mutant.line}-{mutant.operator}-".replace("→", "-"), dir=work)
    )
    copy.rmdir()
    _copy_repository(copy)
    template = copy / TARGETS[mutant.target][0]
    lines = template.read_text().splitlines(keepends=True)
    newline = "\n" if lines[mutant.line - 1].endswith("\n") else ""
    lines[mutant.line - 1] = mutant.after + newline
    template.write_text("".join(lines))
    env = {**os.environ, "PYTHONPATH": str(copy)}
    tests = [str(copy / t) for t in TARGETS[mutant.target][1]]
    note = ""
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-p", "no:logging", *tests],
            cwd=copy,
            env=env,
            capture_output=True,
            text=True,
            timeout=TIMEOUT,
        )
        passed = proc.returncode == 0
    except subprocess.TimeoutExpired:  # the mutant hangs the tests (an endless loop): found, so killed
        passed, note = False, f"  (the tests hung: stopped after {TIMEOUT} s)"
    finally:
        shutil.rmtree(copy, ignore_errors=True)
    verdict = "survived" if passed else "killed"
    print(
        f"{verdict:<9}{TARGETS[mutant.target][0]}:{mutant.line}: {mutant.operator}: {mutant.after.strip()}{note}",
        file=sys.stderr,
        flush=True,
    )
    return passed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", nargs="*", choices=sorted(TARGETS), help="templates to mutate (default: all)")
    parser.add_argument("--limit", type=int, help="at most N mutants per template, sampled evenly")
    parser.add_argument(
        "--lines",
        type=_line_ranges,
        metavar="A-B[,C...]",
        help="only the mutants of these lines (ranges A-B and lines C, comma-separated; before --limit)",
    )
    parser.add_argument("--jobs", type=int, default=1, help="mutants tested at once (default 1)")
    parser.add_argument("--list", action="store_true", help="list the mutants, run nothing")
    args = parser.parse_args(argv)
    names = args.only or sorted(TARGETS)
    ranges = args.lines or [(1, sys.maxsize)]
    chosen = {
        name: _sample([m for m in mutants(name) if any(a <= m.line <= b for a, b in ranges)], args.limit)
        for name in names
    }
    if args.list:
        for name, items in chosen.items():
            for m in items:
                print(f"{TARGETS[name][0]}:{m.line}: {m.operator}: {m.after.strip()}")
        return 0
    failed_strict = False
    rows = []
    with tempfile.TemporaryDirectory(prefix="mutants-") as tmp:
        for name, items in chosen.items():
            with ThreadPoolExecutor(max_workers=max(args.jobs, 1)) as pool:
                results = list(pool.map(lambda m: survives(m, Path(tmp)), items))
            alive = [m for m, survived in zip(items, results) if survived]
            equivalent = [m for m in alive if _equivalence(m) is not None]
            survivors = [m for m in alive if m not in equivalent]
            for m in equivalent:
                reason = _equivalence(m)
                print(f"equivalent {TARGETS[name][0]}:{m.line}: {m.operator}: {m.before.strip()}  ({reason})")
            for m in survivors:
                print(f"SURVIVED {TARGETS[name][0]}:{m.line}: {m.operator}: {m.before.strip()}  →  {m.after.strip()}")
            killed = len(items) - len(alive)
            rows.append((name, len(mutants(name)), len(items), killed, len(equivalent), len(survivors)))
            failed_strict |= TARGETS[name][2] and bool(survivors)
    print(f"\n{'template':<14}{'mutants':>9}{'run':>6}{'killed':>8}{'equivalent':>12}{'survived':>10}")
    for name, total, run, killed, same, alive in rows:
        print(f"{name:<14}{total:>9}{run:>6}{killed:>8}{same:>12}{alive:>10}")
    return 1 if failed_strict else 0


if __name__ == "__main__":
    raise SystemExit(main())
