"""Regenerate every elimination-template header under cpp/radialinit/templates/.

    python scripts/gen_templates.py [--problem NAME] [--check]

Each problem module in scripts/templategen/problems/ lists its variants; each
variant becomes ``cpp/radialinit/templates/<variant>.h``. The random instance
over Z_p is seeded, so the output is deterministic. ``--check`` writes nothing
and exits with status 1 if a checked-in header differs from what would be
generated. numpy only.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from templategen import emit, template, zp  # noqa: E402
from templategen.problems import PROBLEMS  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
OUT_DIR = ROOT / "cpp" / "radialinit" / "templates"
COMMAND = "python scripts/gen_templates.py"
SEED = 20100101

log = logging.getLogger("gen_templates")


def problem_module(name: str):
    return importlib.import_module(f"templategen.problems.{name}")


def instance(module, prime: int = zp.DEFAULT_PRIME):
    """The seeded random instance over Z_p every template of `module` is built on."""
    return module.equations(np.random.default_rng(SEED), prime)


def generate(name: str) -> dict[str, tuple[template.Template, str]]:
    """{variant name: (template, header text)} for one problem."""
    module = problem_module(name)
    eqs = instance(module)
    out = {}
    for v in module.variants():
        t0 = time.perf_counter()
        t = template.build(v, eqs)
        text = emit.header(t, v.name, COMMAND, v.doc, v.basis == "selection")
        log.info("%s: %d x %d (E %d, R %d, P %d) in %.1f s", v.name, *t.shape,
                 t.num_e, t.num_r, t.num_p, time.perf_counter() - t0)
        out[v.name] = (t, text)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", choices=PROBLEMS, help="only this problem")
    ap.add_argument("--check", action="store_true", help="compare with the checked-in headers")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    stale = []
    for name in [args.problem] if args.problem else PROBLEMS:
        for vname, (_, text) in generate(name).items():
            path = OUT_DIR / f"{vname}.h"
            if args.check:
                if not path.exists() or path.read_text() != text:
                    stale.append(path)
            else:
                path.write_text(text)
                log.info("wrote %s", path.relative_to(ROOT))
    for path in stale:
        log.error("stale: %s (run %s)", path.relative_to(ROOT), COMMAND)
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
