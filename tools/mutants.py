"""Test the tests: apply one deliberate error ("mutant") of the physics at a time to a copy of the
repository and run the test suite on it; every mutant must make the suite fail.

    python tools/mutants.py [--only NAME ...] [--rev REV] [--pytest-args "..."] [--list]

Each mutant is a snippet of the package's code and its wrong replacement; the snippet is looked
for in every module of ``gallopkit/`` (so a file moved or renamed keeps its mutants) and every
occurrence is mutated (a formula written twice is wrong twice). The copy is a ``git worktree`` of
HEAD plus the working tree's changes (or of commit REV as it was, to compare with an earlier
suite), in a temporary folder, removed afterwards; the suite runs there with ``-x`` (it
stops at the first failure) on the project's virtual environment, the mutant's first test files
first (a failure there is a failure of the suite; the whole suite runs only when they pass). A mutant the suite does not
catch is a missing test. Prints one line a mutant (caught by which test, or SURVIVED) and exits
1 if any survived.
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: name -> (what it breaks, code as written, the mutant, the test files to run first)
MUTANTS = {
    "power_exponent_halved": (
        "the power-profile exponent halved",
        "return (np.asarray(h, dtype=float) / reference_height) ** exponent",
        "return (np.asarray(h, dtype=float) / reference_height) ** (0.5 * exponent)",
        "tests/test_wind_aero.py tests/test_fe.py"),
    "rotation_transposed": (
        "R C R^T transposed to R^T C R (Eq. 23 rotated to the wind angle)",
        "return R @ C @ R.T",
        "return R.T @ C @ R",
        "tests/test_wind_aero.py tests/test_system.py"),
    "sag_sign": (
        "the sign of the sag's rank-one stiffness (docs/theory.md (F3))",
        "border = sp.coo_matrix((np.concatenate([a * b[b != 0], a * b[b != 0], [-c.tension / L]]),",
        "border = sp.coo_matrix((np.concatenate([a * b[b != 0], a * b[b != 0], [c.tension / L]]),",
        "tests/test_femodes.py"),
    "hermite_slope_sign": (
        "the sign of a Hermite slope shape function",
        "N = [(-6 * x + 6 * x**2) / h, 1 - 4 * x + 3 * x**2, (6 * x - 6 * x**2) / h, 3 * x**2 - 2 * x]",
        "N = [(-6 * x + 6 * x**2) / h, -(1 - 4 * x + 3 * x**2), (6 * x - 6 * x**2) / h, 3 * x**2 - 2 * x]",
        "tests/test_femodes.py"),
    "g_factor_2": (
        "the factor 2 of g_k (Eq. A.8)",
        "return 2.0 * m * lam * I2 + slope * self.damper_value() ** 2 + inherent",
        "return 1.0 * m * lam * I2 + slope * self.damper_value() ** 2 + inherent",
        "tests/test_modes.py"),
    "eq13_damper_term": (
        "the damper term of Eq. (13)",
        "return n * np.pi * (1.0 + a * 1j * kappa / (1.0 + 1j * kappa))",
        "return n * np.pi * (1.0 + a * 1j * kappa / (1.0 - 1j * kappa))",
        "tests/test_modes.py"),
    "yaw_chi_sign": (
        "the sign of the flow direction chi in the section (docs/theory.md (W3))",
        "ux, uy = sb, -st * cb",
        "ux, uy = sb, st * cb",
        "tests/test_wind_direction.py"),
    "den_hartog_sign": (
        "the sign of Den Hartog's galloping factor",
        "return _out(-(cd + cl), drag, lift_slope)",
        "return _out(cd + cl, drag, lift_slope)",
        "tests/test_criteria.py"),
    "scruton_definition": (
        "the Scruton number m zeta/(rho D^2) with D instead of D^2",
        "return _out(m * z / (rho * d ** 2), mass_per_length, damping_ratio, air_density, diameter)",
        "return _out(m * z / (rho * d), mass_per_length, damping_ratio, air_density, diameter)",
        "tests/test_criteria.py"),
    "bridge_governing_swapped": (
        "the bridge sizing's governing criterion, galloping and Scruton swapped",
        'np.array("both" if not (g_lo or s_lo) else "galloping" if not g_lo else "scruton",',
        'np.array("both" if not (g_lo or s_lo) else "scruton" if not g_lo else "galloping",',
        "tests/test_bridges.py"),
}


def _locate(snippet: str, tree: Path) -> list[Path]:
    hits = [p for p in sorted((tree / "gallopkit").rglob("*.py")) if snippet in p.read_text()]
    if not hits:
        raise SystemExit(f"mutant snippet not found in gallopkit/: {snippet!r}")
    return hits


def _copy(tmp: Path, rev: str) -> Path:
    """A worktree of `rev`; of HEAD with the working tree's changes to tracked and new files."""
    tree = tmp / "tree"
    subprocess.run(["git", "worktree", "add", "--detach", "-q", str(tree), rev], cwd=ROOT, check=True)
    if rev != "HEAD":
        return tree
    changed = subprocess.run(["git", "ls-files", "-m", "-o", "--exclude-standard"], cwd=ROOT, capture_output=True,
                             text=True, check=True).stdout.split()
    for rel in changed:
        src, dst = ROOT / rel, tree / rel
        if src.is_file():
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst)
    return tree


def _run(tree: Path, pytest_args: list[str]) -> tuple[bool, str, float]:
    env = {**os.environ, "PYTHONPATH": str(tree)}  # the copy's gallopkit before the editable install's
    t0 = time.monotonic()
    r = subprocess.run([str(ROOT / ".venv" / "bin" / "python"), "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                        *pytest_args], cwd=tree, env=env, capture_output=True, text=True)
    failed = re.findall(r"^(?:FAILED|ERROR) (\S+)", r.stdout, re.M)
    last = r.stdout.strip().splitlines()[-1] if r.stdout.strip() else r.stderr.strip()[-200:]
    return r.returncode != 0, failed[0] if failed else last, time.monotonic() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="+", choices=sorted(MUTANTS), help="these mutants only")
    ap.add_argument("--pytest-args", default="-n 2 --dist loadgroup", help="passed to pytest (default: %(default)s)")
    ap.add_argument("--rev", default="HEAD", help="the commit whose suite runs (default: HEAD and the working tree)")
    ap.add_argument("--whole", action="store_true",
                    help="run the whole suite for each mutant (default: its first test files, the whole suite only "
                         "when they do not catch it; a failure of any part is a failure of the suite)")
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
    args = ap.parse_args(argv)
    if args.list:
        for name, (what, _, _, _) in MUTANTS.items():
            print(f"{name}: {what}")
        return 0
    names = args.only or list(MUTANTS)
    survived = []
    with tempfile.TemporaryDirectory(prefix="gallopkit-mutants-") as tmp:
        tree = _copy(Path(tmp), args.rev)
        try:
            for name in names:
                what, good, bad, first = MUTANTS[name]
                paths = _locate(good, tree)
                texts = [p.read_text() for p in paths]
                for p, text in zip(paths, texts):
                    p.write_text(text.replace(good, bad))
                try:
                    caught, by, seconds = False, "", 0.0
                    if not args.whole:
                        caught, by, seconds = _run(tree, [*args.pytest_args.split(), *first.split()])
                    if not caught:
                        caught, by, more = _run(tree, args.pytest_args.split())
                        seconds += more
                finally:
                    for p, text in zip(paths, texts):
                        p.write_text(text)
                rel = ", ".join(str(p.relative_to(tree)) for p in paths)
                print(f"{name} ({rel}): {'caught by ' + by if caught else 'SURVIVED'} [{seconds:.0f} s]", flush=True)
                if not caught:
                    survived.append(name)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT, check=False)
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
