"""One module per problem. Each module defines

  NAME: str                      solver name (CONVENTIONS.md)
  VARIABLES: tuple[str, ...]     names of the unknowns of the reduced system
  def equations(rng, p) -> list[Poly]
      the problem's polynomial system for one random instance over Z_p, built
      exactly as the C++ equation builder builds it from data (same variable
      order, generic support).
  def variants() -> list[templategen.template.Variant]
      the template headers to emit for this problem (first = the default).

scripts/gen_templates.py imports every module listed in PROBLEMS below.
"""

PROBLEMS = ["f_l1l2_9pt", "e_l_6pt", "e_l_6pt_e32", "f_l_8pt", "f_l_8pt_f32", "f_l1l2_9pt_f32"]
